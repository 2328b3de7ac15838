//! Least squares for the problems of batch learning (`docs/reference.md` §2.7): [`solve`] for a
//! dense `A`, [`SolveInPieces`] for it (or its ridge) in pieces with the factors kept, [`banded`] for a
//! banded `A`.
//!
//! The learning problems are `L × K` with `L` samples (1000 for the script) and few kernels
//! (`K = 10` in the paper), plus `D` right-hand sides. [`solve`] tries the corrected
//! semi-normal equations first (`semi_normal.rs`: three passes over `A`) when the problem is tall
//! and well conditioned, and Householder QR otherwise.
//!
//! Householder's whole cost is the reflections, each a dot product and an update along one long
//! column, so it works on contiguous column-major slices with loops the compiler vectorises (the
//! dot products keep sixteen partial sums). It is the textbook algorithm (Golub and Van Loan,
//! §5.3): for column `j`, the reflection `H = I − 2 v vᵀ / vᵀv` with `v = x − α e₁`,
//! `α = −sign(x₁) ‖x‖`, is applied to the later columns and to `B`; then `R X = (Qᵀ B)_{0..K}` by
//! back substitution, and the residual is `‖(Qᵀ B)_{K..L}‖²`.
//!
//! [`solve`] takes those two for problems of at most 16 columns (the paper's `K = 10`), and the
//! rank-revealing solver (`rank_revealing.rs`) for wider ones and for any problem those two
//! refuses: column-pivoted QR and a complete orthogonal decomposition, which gives the
//! minimum-norm solution of a rank-deficient problem in `O(L K r)` (`r` the rank) where an SVD
//! takes `O(L K²)` and more. Its full-rank paths return `None` when a diagonal entry of `R` is
//! negligible, and undo their reflections first, so no copy of the problem is needed.

use alloc::boxed::Box;
use alloc::vec;
use alloc::vec::Vec;

use crate::math;

#[cfg(all(feature = "std", target_arch = "x86_64"))]
mod avx512;
pub mod banded;
mod block_reflector;
mod rank_revealing;
mod repeated;
mod semi_normal;

pub use rank_revealing::Factors;
/// Column-pivoted QR's minimum-norm solution alone, whatever the problem's size (for the tests
/// that hold [`solve`]'s paths to one another).
#[doc(hidden)]
pub use rank_revealing::solve as rank_revealing_solve;

/// The most columns for which [`solve`] tries the full-rank paths before the pivoted QR:
/// up to here a full-rank problem is the common case and Householder without pivots its fastest
/// answer; wider learning problems are rank-deficient more often than not (the paper's DMP from
/// `K ≈ 90` on 1000 samples), and pivoted QR handles both.
const SMALL_COLUMNS: usize = 16;

/// The most columns for which [`solve`] tries Householder QR before the pivoted QR on a tall
/// problem without repeated columns.
const HOUSEHOLDER_FIRST_COLUMNS: usize = 64;

/// The solution of a least-squares problem, its residual and the numerical rank of `A`.
#[derive(Debug, Clone, PartialEq)]
pub struct Solved {
    /// `X`, column-major `K × D`: column `d` is the weights of dimension `d`.
    pub solution: Vec<f64>,
    /// `‖A X − B‖²_F`.
    pub residual: f64,
    /// The numerical rank of `A` (`K` when a full-rank path took it: the semi-normal equations,
    /// Householder, the banded QR).
    pub rank: usize,
}

/// The dense least-squares problem: `min ‖A X − B‖_F`, the minimum-norm solution when `A` is
/// rank-deficient to `tolerance` (relative to its largest column norm, or `R`'s largest diagonal
/// entry), for `A` (`rows × cols`, column-major) and `B` (`rows × rhs`, column-major).
///
/// How: for tall problems of at most 16 columns, the corrected semi-normal equations when `A`
/// is at least twice as tall as wide and well conditioned (a Cholesky factor of `AᵀA` and one
/// refinement), else Householder QR; for tall ones of at most 64 columns without repeated
/// columns, Householder QR; for the rest and for what those refuse (a negligible diagonal entry
/// of `R`), column-pivoted QR with a complete orthogonal decomposition, after merging the
/// columns that repeat exactly. `A` and `B` are as they were afterwards (to rounding). `None`
/// when the shapes do not fit or the solution is not finite.
pub fn solve(
    a: &mut [f64],
    b: &mut [f64],
    rows: usize,
    cols: usize,
    tolerance: f64,
) -> Option<Solved> {
    let full_rank = |solved: FullRank| Solved {
        solution: solved.solution,
        residual: solved.residual,
        rank: cols,
    };
    if rows >= cols && cols <= SMALL_COLUMNS && a.len() == rows * cols {
        if rows >= SEMI_NORMAL_ASPECT * cols
            && cols <= SEMI_NORMAL_MAX_COLUMNS
            && let Some(solved) = semi_normal::solve(a, b, rows, cols)
        {
            return Some(full_rank(solved));
        }
        // Householder gives `A` back only to rounding when it refuses, and the pivoted QR must
        // see repeated columns exactly: it gets a copy (small at this size).
        let original = (a.to_vec(), b.to_vec());
        if let Some(solved) = householder(a, b, rows, cols, tolerance) {
            return Some(full_rank(solved));
        }
        return rank_revealing::solve(&original.0, &original.1, rows, cols, tolerance);
    }
    // Up to `HOUSEHOLDER_FIRST_COLUMNS`, a tall problem without repeated columns is usually of
    // full rank (the DMP's up to K ≈ 80 on 1000 samples), and Householder without pivots is
    // cheaper than the pivoted QR there; repeated columns (the SMP's inactive saddles) mean rank
    // deficiency, and go straight to the pivoted QR.
    if rows >= cols
        && cols <= HOUSEHOLDER_FIRST_COLUMNS
        && a.len() == rows * cols
        && repeated::Repeated::of(a, rows, cols).len() == cols
        && let Some(solved) = householder(a, b, rows, cols, tolerance)
    {
        return Some(full_rank(solved));
    }
    rank_revealing::solve(a, b, rows, cols, tolerance)
}

/// The dense problem of [`solve`] (`ridge: None`) or its ridge (`ridge: Some(λ)`) in progress,
/// owning the problem, with `A`'s factors kept for new right-hand sides
/// ([`SolveInPieces::finish_factored`]); for a caller that must not hold its thread for the whole
/// solve (the app draws a frame between pieces).
///
/// Without a ridge: [`solve`]'s results bit for bit, in pieces of bounded work
/// ([`SolveInPieces::advance`]). Problems [`solve`] gives to Householder or the semi-normal equations
/// (at most 64 columns) are one piece; the pivoted QR's are its steps: the pivoting among a
/// sample of columns, the catch-up of the others a block of columns at a time, the rest of the
/// pivoting, the solution.
///
/// With `λ`: `min ‖A X − B‖²_F + λ ‖X‖²_F` with `A` replaced by its rank-revealing factor's
/// leading part `Q₁ [R₁₁ R₁₂] Pᵀ` (the columns' remainders below the tolerance dropped, as
/// [`solve`] drops them). With `M = [R₁₁ R₁₂]` (`r × K`), `X = P Mᵀ (M Mᵀ + λ I)⁻¹ Q₁ᵀ B`: an
/// `r × r` [`cholesky`](crate::cholesky::cholesky) solve after the pivoted QR's `O(L K r)`,
/// where the ridge's own normal equations are `K × K`. Repeated columns merge exactly here too
/// (their merged weight pays the same penalty). `docs/reference.md` §7.3 is the learner that
/// uses it.
#[derive(Clone)]
pub struct SolveInPieces(SolveState);

#[derive(Clone)]
enum SolveState {
    /// Not started: the first piece looks at the problem (its repeated columns, its norms).
    Start {
        a: Vec<f64>,
        b: Vec<f64>,
        rows: usize,
        cols: usize,
        tolerance: f64,
        ridge: Option<f64>,
    },
    Pivoted(Box<rank_revealing::PivotedQrInPieces>),
    /// The solution, with the factors when the pivoted QR found it.
    Done(Option<Solved>, Option<Box<Factors>>),
}

impl SolveInPieces {
    /// The solve of `A` (`rows × cols`) and `B` (`rows × D`), column-major, with the rank
    /// tolerance and, for the ridge, `λ`; nothing is computed yet. Bad shapes, or a negative or
    /// non-finite `λ`, give no solution when it is finished.
    #[must_use]
    pub fn new(
        a: Vec<f64>,
        b: Vec<f64>,
        rows: usize,
        cols: usize,
        tolerance: f64,
        ridge: Option<f64>,
    ) -> Self {
        Self(SolveState::Start {
            a,
            b,
            rows,
            cols,
            tolerance,
            ridge,
        })
    }

    /// Runs the next piece; `true` once the solve is done.
    pub fn advance(&mut self) -> bool {
        let state = core::mem::replace(&mut self.0, SolveState::Done(None, None));
        self.0 = match state {
            SolveState::Start {
                mut a,
                mut b,
                rows,
                cols,
                tolerance,
                ridge: None,
            } if cols <= HOUSEHOLDER_FIRST_COLUMNS => {
                SolveState::Done(solve(&mut a, &mut b, rows, cols, tolerance), None)
            }
            SolveState::Start {
                a,
                b,
                rows,
                cols,
                tolerance,
                ridge,
            } => match rank_revealing::PivotedQrInPieces::new(a, b, rows, cols, tolerance, ridge) {
                Some(pivoted) => SolveState::Pivoted(Box::new(pivoted)),
                None => SolveState::Done(None, None),
            },
            SolveState::Pivoted(mut pivoted) => {
                if pivoted.advance() {
                    let (solved, factors) = pivoted.finish_factored();
                    SolveState::Done(solved, factors.map(Box::new))
                } else {
                    SolveState::Pivoted(pivoted)
                }
            }
            done @ SolveState::Done(..) => done,
        };
        matches!(self.0, SolveState::Done(..))
    }

    /// The fraction done, in `[0, 1]`.
    #[must_use]
    pub fn progress(&self) -> f32 {
        match &self.0 {
            SolveState::Start { .. } => 0.0,
            SolveState::Pivoted(pivoted) => pivoted.progress(),
            SolveState::Done(..) => 1.0,
        }
    }

    /// The solution (running what is left first): as [`solve`] gives it, or the ridge's, with
    /// `A`'s factors when the pivoted QR solved it (more than 64 columns, or the ridge):
    /// [`Factors::solve`] then solves `A` with another `B` as this would, bit for bit, without
    /// factoring `A` again. `None` for the solution when the shapes or the ridge do not fit or
    /// it is not finite.
    #[must_use]
    pub fn finish_factored(mut self) -> (Option<Solved>, Option<Box<Factors>>) {
        while !self.advance() {}
        match self.0 {
            SolveState::Done(solved, factors) => (solved, factors),
            _ => (None, None),
        }
    }
}

/// How many times taller than wide a problem must be for [`solve`] to try the semi-normal
/// equations first (fewer passes over `A`), before Householder.
const SEMI_NORMAL_ASPECT: usize = 2;

/// The most columns for which [`solve`] tries the semi-normal equations first. Wider
/// problems are where the learning problems get ill-conditioned (the DMP's at `K = 50`, 1000
/// samples: `κ₁(R) ≈ 1.2·10⁸`), and there a refused Gram matrix cost more than it could save
/// (the DMP K = 50 pipeline was slower than with Householder alone: `docs/performance.md`).
const SEMI_NORMAL_MAX_COLUMNS: usize = 16;

/// The solution of `min ‖A X − B‖_F` with `A` of full column rank.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct FullRank {
    /// `X`, column-major `K × D`: column `d` is the weights of dimension `d`.
    pub solution: Vec<f64>,
    /// `‖A X − B‖²_F`.
    pub residual: f64,
}

/// `Σ xᵢ yᵢ` with [`PARTIAL_SUMS`] partial sums, so the loop vectorises and is not held up by
/// the latency of one long chain of additions.
#[inline(always)]
fn dot(x: &[f64], y: &[f64]) -> f64 {
    let mut partial = [0.0; PARTIAL_SUMS];
    let (xs, ys) = (x.chunks_exact(PARTIAL_SUMS), y.chunks_exact(PARTIAL_SUMS));
    let (x_tail, y_tail) = (xs.remainder(), ys.remainder());
    for (a, b) in xs.zip(ys) {
        for ((p, x), y) in partial.iter_mut().zip(a).zip(b) {
            *p += x * y;
        }
    }
    let tail: f64 = x_tail.iter().zip(y_tail).map(|(a, b)| a * b).sum();
    pairwise_tree(&mut partial);
    partial[0] + tail
}

/// Adds the partial sums pairwise into `partial[0]`: a fixed tree, the same in every vector width.
#[inline(always)]
fn pairwise_tree(partial: &mut [f64; PARTIAL_SUMS]) {
    let mut width = PARTIAL_SUMS;
    while width > 1 {
        width /= 2;
        for l in 0..width {
            partial[l] += partial[l + width];
        }
    }
}

/// Partial sums of [`dot`]: two AVX-512 registers, four AVX2 or eight SSE2 ones.
const PARTIAL_SUMS: usize = 16;

/// `y ← y − s x`.
#[inline(always)]
fn subtract_scaled(y: &mut [f64], s: f64, x: &[f64]) {
    for (y, x) in y.iter_mut().zip(x) {
        *y -= s * x;
    }
}

/// The full-rank solve by Householder QR alone (the shapes already checked): `None` when `A` is
/// not of full column rank to the tolerance `tolerance · max |R_ii|`, with `A` and `B` then as
/// they were (to rounding: the reflections are undone, so the common case needs no copy).
fn householder(
    a: &mut [f64],
    b: &mut [f64],
    rows: usize,
    cols: usize,
    tolerance: f64,
) -> Option<FullRank> {
    if !b.len().is_multiple_of(rows) {
        return None;
    }
    let mut diagonal = vec![0.0; cols];
    let factored = crate::vector_width::widest(
        #[inline(always)]
        || factor(a, b, rows, &mut diagonal),
    );
    if factored < cols {
        restore(a, b, rows, &diagonal[..factored]);
        return None;
    }
    let largest = diagonal.iter().fold(0.0f64, |m, r| m.max(math::abs(*r)));
    if diagonal
        .iter()
        .any(|r| math::abs(*r) <= tolerance * largest)
    {
        restore(a, b, rows, &diagonal);
        return None;
    }
    Some(back_substitute(a, b, rows, &diagonal))
}

/// Householder QR in place: `v_j` on and below the diagonal of column `j`, `R`'s strict upper
/// part above it, `R_jj` in `diagonal[j]`, and `B ← Qᵀ B`. Returns how many columns it
/// factored: fewer than all when a column is zero or not finite below the diagonal.
#[inline(always)]
fn factor(a: &mut [f64], b: &mut [f64], rows: usize, diagonal: &mut [f64]) -> usize {
    for (j, r_jj) in diagonal.iter_mut().enumerate() {
        let (done, rest) = a.split_at_mut((j + 1) * rows);
        let v = &mut done[j * rows + j..];
        let norm = math::sqrt(dot(v, v));
        if norm == 0.0 || !norm.is_finite() {
            return j;
        }
        let alpha = if v[0] > 0.0 { -norm } else { norm };
        *r_jj = alpha;
        v[0] -= alpha;
        // vᵀv = ‖x‖² − x₁² + (x₁ − α)² = 2‖x‖(‖x‖ + |x₁|) with α = −sign(x₁)‖x‖.
        let vv = 2.0 * norm * math::abs(v[0]);
        reflect(v, vv, j, rest, b, rows);
    }
    diagonal.len()
}

/// Applies `H = I − 2 v vᵀ / vv` to rows `j..` of every column of `rest` and `b`.
#[inline(always)]
fn reflect(v: &[f64], vv: f64, j: usize, rest: &mut [f64], b: &mut [f64], rows: usize) {
    let mut columns = rest
        .chunks_exact_mut(rows)
        .chain(b.chunks_exact_mut(rows))
        .map(|column| &mut column[j..]);
    // `target ← H target`, given `v · target`.
    let apply = |target: &mut [f64], dot: f64| subtract_scaled(target, 2.0 * dot / vv, v);
    // Four columns' dot products at a time, so `v` is read once for the four.
    loop {
        let group: [Option<&mut [f64]>; 4] = core::array::from_fn(|_| columns.next());
        let [Some(c0), Some(c1), Some(c2), Some(c3)] = group else {
            for target in group.into_iter().flatten() {
                let d = dot(v, target);
                apply(target, d);
            }
            return;
        };
        let [dots] = dot_tile([v], [&*c0, &*c1, &*c2, &*c3]);
        for (target, d) in [c0, c1, c2, c3].into_iter().zip(dots) {
            apply(target, d);
        }
    }
}

/// `left[l] · right[r]` for every pair, each exactly [`dot`]; on AVX-512F in one pass over the
/// columns ([`avx512::dots`]). `L · R` at most 8.
#[inline(always)]
fn dot_tile<const L: usize, const R: usize>(
    left: [&[f64]; L],
    right: [&[f64]; R],
) -> [[f64; R]; L] {
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    if std::is_x86_feature_detected!("avx512f") {
        // SAFETY: the processor has AVX-512F, checked on the line above.
        #[allow(unsafe_code)]
        return unsafe { avx512::dots(left, right) };
    }
    core::array::from_fn(|l| core::array::from_fn(|r| dot(left[l], right[r])))
}

/// Undoes the first `diagonal.len()` reflections of [`factor`], the last one first:
/// `A = H_0 ⋯ H_{j−1} R` and `B = H_0 ⋯ H_{j−1} (Qᵀ B)`.
fn restore(a: &mut [f64], b: &mut [f64], rows: usize, diagonal: &[f64]) {
    for (j, r_jj) in diagonal.iter().enumerate().rev() {
        let (done, rest) = a.split_at_mut((j + 1) * rows);
        let v = &mut done[j * rows + j..];
        let vv = dot(v, v);
        reflect(v, vv, j, rest, b, rows);
        // Column j of R is r_jj e_1 from row j down, and H_j (r_jj e_1) = r_jj e_1 − (2 r_jj v_1/vᵀv) v.
        let scale = 2.0 * r_jj * v[0] / vv;
        for x in v.iter_mut() {
            *x *= -scale;
        }
        v[0] += r_jj;
    }
}

/// `R X = (Qᵀ B)_{0..K}` by back substitution, and the residual `‖(Qᵀ B)_{K..L}‖²`.
fn back_substitute(a: &[f64], qtb: &[f64], rows: usize, diagonal: &[f64]) -> FullRank {
    let cols = diagonal.len();
    let mut solution = vec![0.0; cols * (qtb.len() / rows)];
    let mut residual = 0.0;
    for (qtb, x) in qtb.chunks_exact(rows).zip(solution.chunks_exact_mut(cols)) {
        for i in (0..cols).rev() {
            let mut sum = qtb[i];
            for c in i + 1..cols {
                sum -= a[c * rows + i] * x[c];
            }
            x[i] = sum / diagonal[i];
        }
        residual += dot(&qtb[cols..], &qtb[cols..]);
    }
    FullRank { solution, residual }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::support::sample;
    use nalgebra::DMatrix;

    /// The full-rank paths of [`solve`] on their own, a solver for the tests: solves
    /// `min ‖A X − B‖_F` for `A` (`rows × cols`, column-major, `rows ≥ cols`) and `B`
    /// (`rows × rhs`, column-major): by the semi-normal equations when `A` is at least
    /// [`SEMI_NORMAL_ASPECT`] times taller than wide, has at most [`SEMI_NORMAL_MAX_COLUMNS`]
    /// columns, and they take it (condition estimate at most
    /// [`semi_normal::CONDITION_LIMIT`], far inside any rank tolerance), else by Householder QR.
    /// `None` when `A` is not of full column rank to the tolerance `tolerance · max |R_ii|`, or
    /// when the shapes do not fit; `A` and `B` are then as they were (to rounding: the
    /// reflections are undone, so the common case needs no copy).
    pub(super) fn solve_full_rank(
        a: &mut [f64],
        b: &mut [f64],
        rows: usize,
        cols: usize,
        tolerance: f64,
    ) -> Option<FullRank> {
        if rows < cols || cols == 0 || a.len() != rows * cols || !b.len().is_multiple_of(rows) {
            return None;
        }
        if rows >= SEMI_NORMAL_ASPECT * cols
            && cols <= SEMI_NORMAL_MAX_COLUMNS
            && let Some(solved) = semi_normal::solve(a, b, rows, cols)
        {
            return Some(solved);
        }
        householder(a, b, rows, cols, tolerance)
    }

    #[test]
    fn agrees_with_nalgebra_on_random_problems() {
        for (rows, cols, rhs) in [
            (1, 1, 1),
            (7, 3, 2),
            (1000, 10, 2),
            (53, 53, 1),
            (300, 40, 3),
        ] {
            let a = sample(rows, cols, 3);
            let b = sample(rows, rhs, 5);
            let (mut a2, mut b2) = (a.clone(), b.clone());
            let ours = solve_full_rank(&mut a2, &mut b2, rows, cols, 1e-12).expect("full rank");
            let am = DMatrix::from_column_slice(rows, cols, &a);
            let bm = DMatrix::from_column_slice(rows, rhs, &b);
            let reference = am.clone().svd(true, true).solve(&bm, 1e-14).expect("svd");
            for (x, r) in ours.solution.iter().zip(reference.as_slice()) {
                assert!(
                    (x - r).abs() <= 1e-9 * (1.0 + r.abs()),
                    "{rows}x{cols}: {x} vs {r}"
                );
            }
            let residual = (&am * &reference - &bm).norm_squared();
            assert!(
                (ours.residual - residual).abs() <= 1e-9 * (1.0 + residual),
                "residual {} vs {residual}",
                ours.residual
            );
        }
    }

    #[test]
    fn every_vector_width_gives_the_same_factorisation() {
        let (rows, cols) = (1000, 10);
        let (a, b) = (sample(rows, cols, 12), sample(rows, 2, 13));
        let results = crate::vector_width::in_every_width(
            #[inline(always)]
            || {
                let (mut a, mut b, mut d) = (a.clone(), b.clone(), vec![0.0; cols]);
                let factored = factor(&mut a, &mut b, rows, &mut d);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
                (factored, [bits(&a), bits(&b), bits(&d)])
            },
        );
        let (_, baseline) = &results[0];
        assert_eq!(baseline.0, cols, "factors every column");
        for (width, result) in &results {
            assert_eq!(result, baseline, "{width}");
        }
    }

    #[test]
    fn a_tile_of_dot_products_is_each_dot_product_bit_for_bit() {
        // Lengths around the sixteen partial sums, so the tails are exercised too.
        for rows in [0, 1, 15, 16, 17, 31, 1000, 1001] {
            let columns = sample(rows, 6, 40 + rows as u64);
            let column = |c: usize| &columns[c * rows..(c + 1) * rows];
            let bits = |x: f64| x.to_bits();
            let tile = dot_tile(
                [column(0), column(1)],
                [column(2), column(3), column(4), column(5)],
            );
            for (l, row) in tile.iter().enumerate() {
                for (r, product) in row.iter().enumerate() {
                    assert_eq!(
                        bits(*product),
                        bits(dot(column(l), column(2 + r))),
                        "{rows} rows"
                    );
                }
            }
            let [single] = dot_tile([column(5)], [column(0), column(1), column(2), column(3)]);
            for (r, product) in single.iter().enumerate() {
                assert_eq!(
                    bits(*product),
                    bits(dot(column(5), column(r))),
                    "{rows} rows"
                );
            }
        }
    }

    #[test]
    fn exact_systems_have_zero_residual() {
        // A X = B exactly solvable: the residual is rounding only.
        let (rows, cols) = (40, 4);
        let a = sample(rows, cols, 9);
        let x = [1.0, -2.0, 0.5, 3.0];
        let mut b = vec![0.0; rows];
        for (c, xc) in x.iter().enumerate() {
            for r in 0..rows {
                b[r] += a[c * rows + r] * xc;
            }
        }
        let mut a2 = a.clone();
        let solved = solve_full_rank(&mut a2, &mut b, rows, cols, 1e-12).expect("full rank");
        for (found, expected) in solved.solution.iter().zip(x) {
            assert!((found - expected).abs() < 1e-12, "{found} vs {expected}");
        }
        assert!(solved.residual < 1e-24, "residual {}", solved.residual);
    }

    #[test]
    fn a_refused_problem_is_given_back_unchanged() {
        // Rank-deficient: the last column repeats the first, so R's last diagonal entry is ~0.
        let (rows, cols) = (30, 4);
        let mut a = sample(rows, cols, 4);
        let first = a[..rows].to_vec();
        a[(cols - 1) * rows..].copy_from_slice(&first);
        let b = sample(rows, 2, 6);
        let (mut a2, mut b2) = (a.clone(), b.clone());
        assert!(
            solve_full_rank(&mut a2, &mut b2, rows, cols, 1e-12).is_none(),
            "refused"
        );
        for (found, original) in a2.iter().zip(&a).chain(b2.iter().zip(&b)) {
            assert!((found - original).abs() < 1e-14, "{found} vs {original}");
        }
        // A zero column part-way: the reflections done so far are undone too.
        let mut a = sample(rows, cols, 8);
        a[2 * rows..3 * rows].fill(0.0);
        let (mut a2, mut b2) = (a.clone(), b.clone());
        assert!(
            solve_full_rank(&mut a2, &mut b2, rows, cols, 1e-12).is_none(),
            "zero column"
        );
        for (found, original) in a2.iter().zip(&a).chain(b2.iter().zip(&b)) {
            assert!((found - original).abs() < 1e-14, "{found} vs {original}");
        }
    }

    #[test]
    fn rank_deficiency_and_bad_shapes_give_none() {
        let (rows, cols) = (20, 3);
        let mut a = sample(rows, cols, 1);
        let (first, second) = a.split_at_mut(rows);
        second[..rows].copy_from_slice(first);
        let mut b = sample(rows, 1, 2);
        assert!(
            solve_full_rank(&mut a, &mut b, rows, cols, 1e-12).is_none(),
            "repeated column"
        );
        let mut zeros = vec![0.0; rows * cols];
        let mut b = sample(rows, 1, 2);
        assert!(
            solve_full_rank(&mut zeros, &mut b, rows, cols, 1e-12).is_none(),
            "zero matrix"
        );
        let mut wide = sample(2, 3, 1);
        let mut b = sample(2, 1, 1);
        assert!(
            solve_full_rank(&mut wide, &mut b, 2, 3, 1e-12).is_none(),
            "more columns than rows"
        );
    }
}
