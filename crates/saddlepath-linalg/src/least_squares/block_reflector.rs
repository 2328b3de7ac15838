//! Householder reflections applied as one block, `H_0 ⋯ H_{s−1} = I − V T Vᵀ` (the compact WY
//! form: Schreiber and Van Loan 1989; Golub and Van Loan §5.1.7), for bringing many columns up
//! to date with many reflections at once (the pivoted QR's catch-up, [`super::rank_revealing`]).
//!
//! Applied one after another, each reflection is a dot product and an update per column, each
//! pass reading the whole column and the whole reflection vector for two flops per pair read.
//! As a block, `Qᵀ A = A − V (Tᵀ (Vᵀ A))` is two matrix products, whose tiles ([`TILE_VECTORS`]
//! vectors against [`TILE_COLUMNS`] columns) reuse every value loaded several times. The
//! products are plain Rust in a fixed order of operations (partial sums of [`LANES`] lanes,
//! added pairwise), so they vectorise in every width and give the same bits in all of them, and
//! in WebAssembly.

use alloc::vec;
use alloc::vec::Vec;

/// Partial sums per dot product in [`transposed_product`]: one AVX2 register, two SSE2 or
/// WebAssembly SIMD ones.
const LANES: usize = 4;
/// Reflection vectors per tile (the update in [`subtract_product`] is written out for four).
const TILE_VECTORS: usize = 4;
/// Columns per tile.
const TILE_COLUMNS: usize = 2;

/// The reflections `H_j = I − τ_j v_j v_jᵀ` (`τ_j = 2 / v_jᵀv_j`, `v_j` zero above row `j`) as
/// one block.
#[derive(Clone)]
pub(super) struct BlockReflector {
    rows: usize,
    /// `V`, column-major `rows × s`, zero above the diagonal.
    v: Vec<f64>,
    /// `T`, row-major `s × s`: upper triangular.
    t: Vec<f64>,
    count: usize,
}

impl BlockReflector {
    /// The block of the reflections whose vectors `vectors[j]` start at row `j` (their entries
    /// from row `j` down) with `v_jᵀv_j = vv[j]`.
    #[inline(always)]
    pub(super) fn new(vectors: &[&[f64]], vv: &[f64], rows: usize) -> Self {
        let count = vectors.len();
        let mut v = vec![0.0; rows * count];
        for (j, vector) in vectors.iter().enumerate() {
            v[j * rows + j..(j + 1) * rows].copy_from_slice(vector);
        }
        // VᵀV, then T column by column: T_jj = τ_j, T_{0..j, j} = −τ_j T_{0..j, 0..j} (Vᵀ v_j)
        // (LAPACK's xLARFT, forward and columnwise).
        let gram = transposed_product(&v, &v, rows, count, count, Part::AboveDiagonal);
        let mut t = vec![0.0; count * count];
        for j in 0..count {
            let tau = 2.0 / vv[j];
            t[j * count + j] = tau;
            for i in 0..j {
                let mut sum = 0.0;
                for k in i..j {
                    sum += t[k * count + i] * gram[j * count + k];
                }
                t[j * count + i] = -tau * sum;
            }
        }
        Self {
            rows,
            v,
            t: (0..count * count)
                .map(|e| t[(e % count) * count + e / count])
                .collect(),
            count,
        }
    }

    /// `A ← H_{s−1} ⋯ H_0 A = A − V Tᵀ Vᵀ A` for the columns of `a` (column-major, `rows` each).
    #[inline(always)]
    pub(super) fn apply_transpose(&self, a: &mut [f64]) {
        let (rows, s) = (self.rows, self.count);
        let cols = a.len() / rows;
        if s == 0 || cols == 0 {
            return;
        }
        let w = transposed_product(&self.v, a, rows, s, cols, Part::Whole);
        // Tᵀ W, column by column: (Tᵀ w)_i = Σ_{k ≤ i} T_ki w_k, as updates by T's rows.
        let mut tw = vec![0.0; s * cols];
        for (w, tw) in w.chunks_exact(s).zip(tw.chunks_exact_mut(s)) {
            for (k, wk) in w.iter().enumerate() {
                let row = &self.t[k * s + k..(k + 1) * s];
                for (out, t) in tw[k..].iter_mut().zip(row) {
                    *out += t * wk;
                }
            }
        }
        subtract_product(a, &self.v, &tw, rows, s);
    }
}

/// Which entries of [`transposed_product`] are wanted.
#[derive(Clone, Copy, PartialEq)]
enum Part {
    Whole,
    /// Only `(k, c)` with `k < c` (`VᵀV`'s part that `T` is built from): about half the work;
    /// the other entries are zero or, near the diagonal, computed all the same.
    AboveDiagonal,
}

/// `Xᵀ Y` (`m × n`, column-major) for `X` (`rows × m`) and `Y` (`rows × n`), both column-major,
/// or its `part`. Each entry is the same bits whichever part is asked for.
#[inline(always)]
fn transposed_product(
    x: &[f64],
    y: &[f64],
    rows: usize,
    m: usize,
    n: usize,
    part: Part,
) -> Vec<f64> {
    fn column(data: &[f64], rows: usize, c: usize) -> &[f64] {
        &data[c * rows..(c + 1) * rows]
    }
    let mut out = vec![0.0; m * n];
    let mut c = 0;
    while c < n {
        let width = TILE_COLUMNS.min(n - c);
        // The rows this tile of columns needs: all, or those above its last column.
        let end = match part {
            Part::Whole => m,
            Part::AboveDiagonal => (c + width - 1).min(m),
        };
        let mut j = 0;
        while j < end {
            let height = TILE_VECTORS.min(end - j);
            if width == TILE_COLUMNS && height == TILE_VECTORS {
                let dots: [[f64; TILE_COLUMNS]; TILE_VECTORS] = dot_tile(
                    core::array::from_fn(|k| column(x, rows, j + k)),
                    core::array::from_fn(|l| column(y, rows, c + l)),
                );
                for (k, row) in dots.iter().enumerate() {
                    for (l, d) in row.iter().enumerate() {
                        out[(c + l) * m + j + k] = *d;
                    }
                }
            } else {
                for k in 0..height {
                    for l in 0..width {
                        let [[d]] = dot_tile([column(x, rows, j + k)], [column(y, rows, c + l)]);
                        out[(c + l) * m + j + k] = d;
                    }
                }
            }
            j += height;
        }
        c += width;
    }
    out
}

/// `left[k] · right[l]` for every pair, in one pass: [`LANES`] partial sums each, added
/// pairwise, then the tail.
#[inline(always)]
fn dot_tile<const K: usize, const L: usize>(
    left: [&[f64]; K],
    right: [&[f64]; L],
) -> [[f64; L]; K] {
    let rows = left.first().map_or(0, |x| x.len());
    fn split(x: &[f64], rows: usize) -> (&[[f64; LANES]], &[f64]) {
        x[..rows].as_chunks::<LANES>()
    }
    let left: [(&[[f64; LANES]], &[f64]); K] = core::array::from_fn(|k| split(left[k], rows));
    let right: [(&[[f64; LANES]], &[f64]); L] = core::array::from_fn(|l| split(right[l], rows));
    let chunks = rows / LANES;
    // Every body exactly `chunks` long, so the loop's indexing needs no checks.
    let xs_body: [&[[f64; LANES]]; K] = core::array::from_fn(|k| &left[k].0[..chunks]);
    let ys_body: [&[[f64; LANES]]; L] = core::array::from_fn(|l| &right[l].0[..chunks]);
    let mut partial = [[[0.0; LANES]; L]; K];
    for i in 0..chunks {
        let xs: [[f64; LANES]; K] = core::array::from_fn(|k| xs_body[k][i]);
        let ys: [[f64; LANES]; L] = core::array::from_fn(|l| ys_body[l][i]);
        for k in 0..K {
            for l in 0..L {
                for lane in 0..LANES {
                    partial[k][l][lane] += xs[k][lane] * ys[l][lane];
                }
            }
        }
    }
    core::array::from_fn(|k| {
        core::array::from_fn(|l| {
            let p = &partial[k][l];
            let tail: f64 = left[k].1.iter().zip(right[l].1).map(|(x, y)| x * y).sum();
            ((p[0] + p[2]) + (p[1] + p[3])) + tail
        })
    })
}

/// `A ← A − V W` for `A` (`rows × n`), `V` (`rows × s`) and `W` (`s × n`), all column-major:
/// each entry loses its products in the order of `V`'s columns.
#[inline(always)]
fn subtract_product(a: &mut [f64], v: &[f64], w: &[f64], rows: usize, s: usize) {
    let mut columns = a.chunks_exact_mut(rows).enumerate();
    loop {
        let (Some((c0, a0)), second) = (columns.next(), columns.next()) else {
            return;
        };
        let w0 = &w[c0 * s..(c0 + 1) * s];
        match second {
            Some((c1, a1)) => {
                let w1 = &w[c1 * s..(c1 + 1) * s];
                let mut j = 0;
                while j + TILE_VECTORS <= s {
                    let vs: [&[f64]; TILE_VECTORS] =
                        core::array::from_fn(|k| &v[(j + k) * rows..(j + k + 1) * rows]);
                    let (s0, s1): ([f64; TILE_VECTORS], [f64; TILE_VECTORS]) = (
                        core::array::from_fn(|k| w0[j + k]),
                        core::array::from_fn(|k| w1[j + k]),
                    );
                    let [v0, v1, v2, v3] = vs;
                    let lanes = a0
                        .iter_mut()
                        .zip(a1.iter_mut())
                        .zip(v0)
                        .zip(v1)
                        .zip(v2)
                        .zip(v3);
                    for (((((x0, x1), v0), v1), v2), v3) in lanes {
                        *x0 = (((*x0 - v0 * s0[0]) - v1 * s0[1]) - v2 * s0[2]) - v3 * s0[3];
                        *x1 = (((*x1 - v0 * s1[0]) - v1 * s1[1]) - v2 * s1[2]) - v3 * s1[3];
                    }
                    j += TILE_VECTORS;
                }
                for k in j..s {
                    let vk = &v[k * rows..(k + 1) * rows];
                    for ((x0, x1), vk) in a0.iter_mut().zip(a1.iter_mut()).zip(vk) {
                        *x0 -= vk * w0[k];
                        *x1 -= vk * w1[k];
                    }
                }
            }
            None => {
                for (k, s) in w0.iter().enumerate() {
                    let vk = &v[k * rows..(k + 1) * rows];
                    for (x, vk) in a0.iter_mut().zip(vk) {
                        *x -= vk * s;
                    }
                }
                return;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::support::sample;

    /// `count` reflections of `rows`-long columns from a sample matrix, as Householder QR would
    /// make them: vectors from row `j` down and their `vᵀv`.
    fn reflections(rows: usize, count: usize) -> (Vec<Vec<f64>>, Vec<f64>) {
        let raw = sample(rows, count, 61);
        let vectors: Vec<Vec<f64>> = (0..count)
            .map(|j| raw[j * rows + j..(j + 1) * rows].to_vec())
            .collect();
        let vv = vectors
            .iter()
            .map(|v| v.iter().map(|x| x * x).sum())
            .collect();
        (vectors, vv)
    }

    #[test]
    fn the_block_is_the_reflections_one_after_another() {
        // Shapes that leave partial tiles and partial row blocks, and one reflection alone.
        for (rows, count, cols) in [(300, 7, 5), (1000, 88, 9), (517, 1, 3), (40, 13, 1)] {
            let (vectors, vv) = reflections(rows, count);
            let slices: Vec<&[f64]> = vectors.iter().map(Vec::as_slice).collect();
            let mut block = sample(rows, cols, 62);
            let mut one_by_one = block.clone();
            BlockReflector::new(&slices, &vv, rows).apply_transpose(&mut block);
            for (j, v) in vectors.iter().enumerate() {
                for column in one_by_one.chunks_exact_mut(rows) {
                    let x = &mut column[j..];
                    let d: f64 = v.iter().zip(&*x).map(|(v, x)| v * x).sum();
                    for (x, v) in x.iter_mut().zip(v) {
                        *x -= 2.0 * d / vv[j] * v;
                    }
                }
            }
            let scale = one_by_one.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for (i, (x, e)) in block.iter().zip(&one_by_one).enumerate() {
                assert!(
                    (x - e).abs() <= 1e-12 * scale,
                    "{rows}x{cols}, {count} reflections, entry {i}: {x} vs {e}"
                );
            }
        }
    }

    #[test]
    fn the_part_above_the_diagonal_is_the_whole_products_bit_for_bit() {
        // Odd and even counts, so the tiles of columns straddle the diagonal both ways.
        for (rows, count) in [(301, 9), (64, 12), (1000, 90), (7, 1)] {
            let v = sample(rows, count, 64);
            let whole = transposed_product(&v, &v, rows, count, count, Part::Whole);
            let above = transposed_product(&v, &v, rows, count, count, Part::AboveDiagonal);
            for c in 0..count {
                for k in 0..c {
                    let (w, a) = (whole[c * count + k], above[c * count + k]);
                    assert_eq!(w.to_bits(), a.to_bits(), "{rows}x{count}: ({k}, {c})");
                }
            }
        }
    }

    #[test]
    fn every_vector_width_gives_the_same_bits() {
        let (rows, count, cols) = (700, 30, 11);
        let (vectors, vv) = reflections(rows, count);
        let slices: Vec<&[f64]> = vectors.iter().map(Vec::as_slice).collect();
        let columns = sample(rows, cols, 63);
        let results = crate::vector_width::in_every_width(
            #[inline(always)]
            || {
                let mut a = columns.clone();
                BlockReflector::new(&slices, &vv, rows).apply_transpose(&mut a);
                a.iter().map(|x| x.to_bits()).collect::<Vec<u64>>()
            },
        );
        let (_, baseline) = &results[0];
        for (width, bits) in &results {
            assert_eq!(bits, baseline, "{width}");
        }
    }
}
