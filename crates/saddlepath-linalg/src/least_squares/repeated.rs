//! Repeated columns of a design matrix, found exactly, so a rank-deficient problem shrinks before
//! it is factored.
//!
//! An SMP saddle that never leaves the clamp's floor on the learning grid has the column
//! `[a_0,i, a_min, …, a_min]`, the same for every such saddle (the paper's SMP with `K = 1000`
//! has three distinct columns among its thousand). Columns that are equal bit for bit are one
//! column `v` repeated `m` times, and the minimum-norm solution shares their weight equally:
//! `Σ_{i∈G} w_i` is all the fit sees, and `‖w_G‖²` is least, `s²/m`, when each `w_i = s/m`. So the
//! problem with the one column `√m v` in their place has the same fit and the same singular
//! values, and its minimum-norm weight `u` gives `w_i = u/√m` for each repeat.

use alloc::vec::Vec;

/// The distinct columns of a matrix, in the order of their first appearance.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Repeated {
    /// For each distinct column: its first index in the matrix.
    pub first: Vec<usize>,
    /// For each distinct column: how many times it appears.
    pub count: Vec<usize>,
    /// For each column of the matrix: which distinct column it is.
    pub group: Vec<usize>,
}

impl Repeated {
    /// Groups the columns of `a` (`rows × cols`, column-major) that are equal bit for bit.
    pub(super) fn of(a: &[f64], rows: usize, cols: usize) -> Self {
        let column = |c: usize| &a[c * rows..(c + 1) * rows];
        // Sorting by a hash of the bits puts equal columns side by side; equal hashes are then
        // compared in full, so a collision only costs a comparison.
        let mut by_hash: Vec<(u64, usize)> = (0..cols).map(|c| (hash(column(c)), c)).collect();
        by_hash.sort_unstable();
        let mut representative: Vec<usize> = (0..cols).collect();
        let mut run = 0;
        while run < by_hash.len() {
            let end = run
                + by_hash[run..]
                    .iter()
                    .take_while(|(h, _)| *h == by_hash[run].0)
                    .count();
            // Within a run of equal hashes (in column order), each column joins the first
            // earlier column equal to it.
            for i in run..end {
                let c = by_hash[i].1;
                if let Some(&(_, earlier)) = by_hash[run..i]
                    .iter()
                    .find(|(_, e)| representative[*e] == *e && same_bits(column(*e), column(c)))
                {
                    representative[c] = earlier;
                }
            }
            run = end;
        }
        let mut first = Vec::new();
        let mut count = Vec::new();
        let mut group = Vec::with_capacity(cols);
        let mut index_of = alloc::vec![usize::MAX; cols];
        for c in 0..cols {
            let r = representative[c];
            if r == c {
                index_of[c] = first.len();
                first.push(c);
                count.push(0);
            }
            let g = index_of[r];
            count[g] += 1;
            group.push(g);
        }
        Self {
            first,
            count,
            group,
        }
    }

    /// How many distinct columns.
    pub(super) fn len(&self) -> usize {
        self.first.len()
    }
}

/// Whether two columns are equal bit for bit.
fn same_bits(x: &[f64], y: &[f64]) -> bool {
    x.iter().zip(y).all(|(a, b)| a.to_bits() == b.to_bits())
}

/// A 64-bit hash of a column's bits: FxHash's multiply-rotate step in four independent lanes
/// (so the multiplications overlap), then the lanes folded.
fn hash(x: &[f64]) -> u64 {
    const MIX: u64 = 0x51_7c_c1_b7_27_22_0a_95;
    let step = |h: u64, v: &f64| (h.rotate_left(5) ^ v.to_bits()).wrapping_mul(MIX);
    let mut lanes = [0u64; 4];
    let chunks = x.chunks_exact(4);
    let tail = chunks.remainder();
    for chunk in chunks {
        for (h, v) in lanes.iter_mut().zip(chunk) {
            *h = step(*h, v);
        }
    }
    let folded = lanes
        .iter()
        .fold(0u64, |h, lane| step(h, &f64::from_bits(*lane)));
    tail.iter().fold(folded, step)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_columns_are_grouped_in_order_of_first_appearance() {
        let rows = 3;
        // Columns: p, q, p, r, q, p.
        let (p, q, r) = ([1.0, 2.0, 3.0], [0.5, 0.5, 0.5], [1.0, 2.0, 3.5]);
        let a: Vec<f64> = [p, q, p, r, q, p].concat();
        let repeated = Repeated::of(&a, rows, 6);
        assert_eq!(repeated.first, [0, 1, 3]);
        assert_eq!(repeated.count, [3, 2, 1]);
        assert_eq!(repeated.group, [0, 1, 0, 2, 1, 0]);
    }

    #[test]
    fn columns_that_differ_in_one_bit_stay_apart() {
        let rows = 4;
        let x: [f64; 4] = [0.1, 0.2, 0.3, 0.4];
        let mut y = x;
        y[3] = f64::from_bits(y[3].to_bits() + 1);
        let a: Vec<f64> = [x, y, x].concat();
        let repeated = Repeated::of(&a, rows, 3);
        assert_eq!(repeated.len(), 2);
        assert_eq!(repeated.group, [0, 1, 0]);
    }

    #[test]
    fn colliding_hashes_are_told_apart_by_the_full_comparison() {
        // Every column a different value: whatever the hash does, nothing is merged.
        let rows = 2;
        let a: Vec<f64> = (0..200).map(|i| f64::from(i / 2) * 0.25).collect();
        let repeated = Repeated::of(&a, rows, 100);
        assert_eq!(repeated.len(), 100);
        assert!(repeated.count.iter().all(|c| *c == 1));
    }
}
