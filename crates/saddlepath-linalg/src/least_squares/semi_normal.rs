//! Least squares by the corrected semi-normal equations, for tall, thin, well-conditioned
//! problems.
//!
//! `AᵀA = RᵀR` by Cholesky ([`crate::cholesky`], `R = Lᵀ`), `X₀ = R⁻¹ R⁻ᵀ AᵀB`, then one step of refinement on the residual:
//! `E = B − A X₀`, `X = X₀ + R⁻¹ R⁻ᵀ AᵀE` (Björck, *Numerical Methods for Least Squares
//! Problems*, §2.5.2, the corrected semi-normal equations). The first solution is off by about
//! `κ(A)² u`; the refinement multiplies that error by about `κ(A)² u` again, which leaves it at
//! the size of the Householder solution's once `κ(A)² u` is small. So [`solve`] refuses a
//! problem when its condition estimate exceeds [`CONDITION_LIMIT`], and the caller takes
//! Householder QR instead.
//!
//! The reason to have it: it reads `A` three times (for the Gram matrix, the residual and `AᵀE`),
//! where Householder reads each later column once per reflection, about 65 times for the
//! learning problems (`1000 × 10`), and is the faster of the two there (the measurement is in
//! `docs/performance.md`). The products go through in tiles ([`super::dot_tile`]), each the crate's one [`dot`](super::dot),
//! so every vector width gives the same bits.

use alloc::vec;
use alloc::vec::Vec;

use super::{FullRank, dot, dot_tile, subtract_scaled};
use crate::math;

/// The largest condition estimate `κ₁(R) = ‖R‖₁ ‖R⁻¹‖₁` (which is `κ₁` of `A`'s triangular
/// factor) taken: `κ² u ≈ 2·10⁻⁸`, so one refinement brings the error to rounding.
pub(super) const CONDITION_LIMIT: f64 = 1e4;

/// The Gram matrix's tiles: `LEFT` columns of `A` against `RIGHT` columns of `[A B]` at a time.
const LEFT: usize = 2;
/// See [`LEFT`].
const RIGHT: usize = 4;

/// `min ‖A X − B‖_F` for `A` (`rows × cols`, column-major) and `B` (`rows × rhs`, column-major),
/// or `None` when the Cholesky factor of `AᵀA` breaks down or its condition estimate exceeds
/// [`CONDITION_LIMIT`]. Neither `A` nor `B` is changed.
pub(super) fn solve(a: &[f64], b: &[f64], rows: usize, cols: usize) -> Option<FullRank> {
    if rows == 0 || cols == 0 || a.len() != rows * cols || !b.len().is_multiple_of(rows) {
        return None;
    }
    let (gram, atb) = gram(a, b, rows, cols);
    let r = upper_factor(gram, cols)?;
    let inverse = upper_inverse(&r, cols);
    if one_norm(&r, cols) * one_norm(&inverse, cols) > CONDITION_LIMIT {
        return None;
    }
    let mut solution: Vec<f64> = atb
        .chunks_exact(cols)
        .flat_map(|c| normal_solve(&inverse, c, cols))
        .collect();
    let refinement = refine(a, b, rows, cols, &solution);
    let mut residual = 0.0;
    for (d, x) in solution.chunks_exact_mut(cols).enumerate() {
        let s = &refinement.correlation[d * cols..(d + 1) * cols];
        let dx = normal_solve(&inverse, s, cols);
        // ‖E − A dx‖² = ‖E‖² − 2 dxᵀ AᵀE + ‖R dx‖², with R dx from the factor (A dx has the
        // same norm).
        let r_dx = upper_times(&r, &dx, cols);
        let change = 2.0 * dot_small(&dx, s) - dot_small(&r_dx, &r_dx);
        residual += (refinement.squares[d] - change).max(0.0);
        for (x, dx) in x.iter_mut().zip(&dx) {
            *x += dx;
        }
    }
    if !residual.is_finite() || solution.iter().any(|x| !x.is_finite()) {
        return None;
    }
    Some(FullRank { solution, residual })
}

/// `AᵀA` (`cols × cols`, row-major, both triangles) and `AᵀB` (`cols × rhs`, column-major),
/// each entry exactly [`dot`](super::dot) of its two columns.
fn gram(a: &[f64], b: &[f64], rows: usize, cols: usize) -> (Vec<f64>, Vec<f64>) {
    let left: Vec<&[f64]> = a.chunks_exact(rows).collect();
    let right: Vec<&[f64]> = a.chunks_exact(rows).chain(b.chunks_exact(rows)).collect();
    let n = right.len();
    let products = cross_products(&left, &right, true);
    let upper = |p: usize, q: usize| products[p.min(q) * n + p.max(q)];
    let gram = (0..cols * cols)
        .map(|e| upper(e / cols, e % cols))
        .collect();
    (gram, transpose(&products, cols, n, cols))
}

/// `left[p] · right[q]` for every pair (row-major, `left.len() × right.len()`), each exactly
/// [`dot`](super::dot), in tiles of [`LEFT`] × [`RIGHT`]. With `upper_only`, the pairs `q < p`
/// are left at 0 where a tile allows (those of a symmetric product, which the caller mirrors).
fn cross_products(left: &[&[f64]], right: &[&[f64]], upper_only: bool) -> Vec<f64> {
    let (m, n) = (left.len(), right.len());
    let mut products = vec![0.0; m * n];
    for p in (0..m).step_by(LEFT) {
        let first = if upper_only { p - p % RIGHT } else { 0 };
        for q in (first..n).step_by(RIGHT) {
            let tile = dot_tile(
                tile_columns::<LEFT>(left, p),
                tile_columns::<RIGHT>(right, q),
            );
            for (i, row) in tile.iter().enumerate().take(m - p) {
                let out = &mut products[(p + i) * n + q..(p + i + 1) * n];
                for (o, product) in out.iter_mut().zip(row) {
                    *o = *product;
                }
            }
        }
    }
    products
}

/// `N` of `columns` from `from` on; a tile at the edge repeats the last column where they run
/// out (the caller drops those products).
fn tile_columns<'a, const N: usize>(columns: &[&'a [f64]], from: usize) -> [&'a [f64]; N] {
    core::array::from_fn(|i| columns[(from + i).min(columns.len() - 1)])
}

/// Columns `from..` of a row-major `rows × n` matrix, column-major (`rows × (n − from)`).
fn transpose(m: &[f64], rows: usize, n: usize, from: usize) -> Vec<f64> {
    (from..n)
        .flat_map(|q| (0..rows).map(move |p| m[p * n + q]))
        .collect()
}

/// The upper triangular `R` (row-major, `cols × cols`) with `RᵀR = G`: `Lᵀ` for the Cholesky
/// factor `L` of the symmetric `G` ([`crate::cholesky::cholesky`]), or `None` when a pivot is
/// not positive and finite (an infinite one gives an infinite diagonal entry, refused here).
fn upper_factor(gram: Vec<f64>, cols: usize) -> Option<Vec<f64>> {
    let l = crate::cholesky::cholesky(gram, cols)?;
    if (0..cols).any(|j| !l[j * cols + j].is_finite()) {
        return None;
    }
    // `L`'s strict upper triangle is zero, so the transpose's strict lower one is too.
    Some(
        (0..cols * cols)
            .map(|e| l[(e % cols) * cols + e / cols])
            .collect(),
    )
}

/// `R⁻¹` of an upper triangular `R` with a non-zero diagonal (row-major), column by column by
/// back substitution.
fn upper_inverse(r: &[f64], cols: usize) -> Vec<f64> {
    let mut inverse = vec![0.0; cols * cols];
    for c in 0..cols {
        for i in (0..=c).rev() {
            let mut sum = if i == c { 1.0 } else { 0.0 };
            for k in i + 1..=c {
                sum -= r[i * cols + k] * inverse[k * cols + c];
            }
            inverse[i * cols + c] = sum / r[i * cols + i];
        }
    }
    inverse
}

/// The largest column sum of `|M|` (row-major, `cols × cols`).
fn one_norm(m: &[f64], cols: usize) -> f64 {
    (0..cols)
        .map(|c| (0..cols).map(|i| math::abs(m[i * cols + c])).sum::<f64>())
        .fold(0.0, f64::max)
}

/// `R⁻¹ R⁻ᵀ c` = `(AᵀA)⁻¹ c`, from `R⁻¹`.
fn normal_solve(inverse: &[f64], c: &[f64], cols: usize) -> Vec<f64> {
    // y = R⁻ᵀ c: row i of R⁻ᵀ is column i of R⁻¹ (its entries 0..=i).
    let y: Vec<f64> = (0..cols)
        .map(|i| (0..=i).map(|k| inverse[k * cols + i] * c[k]).sum())
        .collect();
    (0..cols)
        .map(|i| (i..cols).map(|k| inverse[i * cols + k] * y[k]).sum())
        .collect()
}

/// `R x` for an upper triangular `R` (row-major).
fn upper_times(r: &[f64], x: &[f64], cols: usize) -> Vec<f64> {
    (0..cols)
        .map(|i| (i..cols).map(|k| r[i * cols + k] * x[k]).sum())
        .collect()
}

/// `Σ xᵢ yᵢ` of two short vectors, in order.
fn dot_small(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(x, y)| x * y).sum()
}

/// The residual of a first solution and what the refinement needs from it.
struct Refinement {
    /// `AᵀE`, column-major `cols × rhs`, with `E = B − A X₀`.
    correlation: Vec<f64>,
    /// `‖E_d‖²` for each right-hand side `d`.
    squares: Vec<f64>,
}

/// `E = B − A X₀`, then `AᵀE` and `‖E‖²`, each entry exactly [`dot`](super::dot) of its two
/// columns: one pass over `A` for `E`, then `AᵀE` in tiles like the Gram matrix.
fn refine(a: &[f64], b: &[f64], rows: usize, cols: usize, x0: &[f64]) -> Refinement {
    let mut residuals = b.to_vec();
    crate::vector_width::widest(
        #[inline(always)]
        || {
            for (c, column) in a.chunks_exact(rows).enumerate() {
                let per_rhs = residuals.chunks_exact_mut(rows).zip(x0.chunks_exact(cols));
                for (e, x) in per_rhs {
                    subtract_scaled(e, x[c], column);
                }
            }
        },
    );
    let residuals: Vec<&[f64]> = residuals.chunks_exact(rows).collect();
    let columns: Vec<&[f64]> = a.chunks_exact(rows).collect();
    Refinement {
        // Row d of `EᵀA` is column d of `AᵀE`.
        correlation: cross_products(&residuals, &columns, false),
        squares: residuals.iter().map(|e| dot(e, e)).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::support::{gaussians, sample};
    use alloc::format;

    /// Householder's answer, from copies.
    fn householder(a: &[f64], b: &[f64], rows: usize, cols: usize) -> FullRank {
        let (mut a, mut b) = (a.to_vec(), b.to_vec());
        let mut diagonal = vec![0.0; cols];
        assert_eq!(
            super::super::factor(&mut a, &mut b, rows, &mut diagonal),
            cols
        );
        super::super::back_substitute(&a, &b, rows, &diagonal)
    }

    fn assert_close(found: &FullRank, expected: &FullRank, tolerance: f64, what: &str) {
        crate::support::assert_close(&found.solution, &expected.solution, tolerance, what);
        assert!(
            (found.residual - expected.residual).abs() <= tolerance * expected.residual.max(1e-300),
            "{what}: residual {} vs {}",
            found.residual,
            expected.residual
        );
    }

    #[test]
    fn agrees_with_householder_on_well_conditioned_problems() {
        for (rows, cols, rhs) in [
            (1000, 10, 2),
            (1000, 10, 1),
            (1001, 7, 3),
            (300, 40, 3),
            (27, 10, 2),
            (7, 3, 2),
            (2, 1, 1),
        ] {
            let (a, b) = (sample(rows, cols, 21), sample(rows, rhs, 22));
            let ours = solve(&a, &b, rows, cols).expect("well conditioned");
            assert_close(
                &ours,
                &householder(&a, &b, rows, cols),
                1e-13,
                &format!("{rows}x{cols}"),
            );
        }
    }

    #[test]
    fn the_refinement_keeps_moderately_conditioned_problems_at_householders_accuracy() {
        // κ₁(R) from about 10 up to the limit: the first solution alone is off by about κ² u.
        let (rows, cols) = (1000, 10);
        let b = sample(rows, 2, 3);
        let mut taken = 0;
        for width in [0.02, 0.05, 0.08, 0.1, 0.12] {
            let a = gaussians(rows, cols, width);
            let Some(ours) = solve(&a, &b, rows, cols) else {
                continue;
            };
            taken += 1;
            assert_close(
                &ours,
                &householder(&a, &b, rows, cols),
                1e-11,
                &format!("width {width}"),
            );
        }
        assert!(taken >= 3, "only {taken} of the widths were taken");
    }

    #[test]
    fn ill_conditioned_problems_are_refused_and_go_to_householder() {
        let (rows, cols) = (1000, 10);
        let a = gaussians(rows, cols, 0.5);
        let b = sample(rows, 2, 4);
        assert!(
            solve(&a, &b, rows, cols).is_none(),
            "κ far beyond the limit"
        );
        // The dispatcher falls back: exactly Householder's answer.
        let (mut a2, mut b2) = (a.clone(), b.clone());
        let solved = super::super::tests::solve_full_rank(&mut a2, &mut b2, rows, cols, 1e-13)
            .expect("still full rank for Householder");
        assert_eq!(solved, householder(&a, &b, rows, cols));
    }

    #[test]
    fn rank_deficient_problems_are_refused_unchanged() {
        let (rows, cols) = (40, 4);
        let mut a = sample(rows, cols, 5);
        let first = a[..rows].to_vec();
        a[3 * rows..].copy_from_slice(&first);
        let b = sample(rows, 1, 6);
        let (a0, b0) = (a.clone(), b.clone());
        assert!(solve(&a, &b, rows, cols).is_none());
        assert_eq!((a, b), (a0, b0), "inputs untouched");
        assert!(solve(&[0.0; 8], &[1.0; 4], 4, 2).is_none(), "zero matrix");
        assert!(solve(&[1.0; 7], &[1.0; 4], 4, 2).is_none(), "bad shape");
    }

    #[test]
    fn exact_systems_are_solved_exactly() {
        let (rows, cols) = (64, 5);
        let a = sample(rows, cols, 7);
        let x = [2.0, -1.0, 0.25, 4.0, -3.0];
        let mut b = vec![0.0; rows];
        for (c, xc) in x.iter().enumerate() {
            for (r, b) in b.iter_mut().enumerate() {
                *b += a[c * rows + r] * xc;
            }
        }
        let solved = solve(&a, &b, rows, cols).expect("well conditioned");
        for (found, expected) in solved.solution.iter().zip(x) {
            assert!((found - expected).abs() < 1e-13, "{found} vs {expected}");
        }
        assert!(solved.residual < 1e-24, "residual {}", solved.residual);
    }

    #[test]
    fn every_vector_width_gives_the_same_bits() {
        let (rows, cols) = (1000, 10);
        let (a, b) = (sample(rows, cols, 31), sample(rows, 2, 32));
        let results = crate::vector_width::in_every_width(
            #[inline(always)]
            || solve(&a, &b, rows, cols).expect("well conditioned"),
        );
        let (_, baseline) = &results[0];
        for (width, result) in &results {
            assert_eq!(result, baseline, "{width}");
        }
    }
}
