//! The Cholesky factorisation `G = L Lᵀ` of a symmetric positive definite matrix: the crate's one,
//! for the semi-normal equations' `AᵀA` ([`crate::least_squares::solve`] on small tall problems)
//! and the ridge's `M Mᵀ + λ I` ([`crate::least_squares::SolveInPieces`] with a ridge).
//!
//! Column by column (Golub and Van Loan §4.2.5, the dot-product form): for `j = 0, 1, …`,
//! `L_jj = √(G_jj − Σ_{k<j} L_jk²)`, then `L_ij = (G_ij − Σ_{k<j} L_ik L_jk) / L_jj` for `i > j`,
//! each sum subtracted term by term in increasing `k`. A fixed order, so the factor is the same
//! bits in every vector width.

use alloc::vec::Vec;

use crate::math;

/// The Cholesky factor `L` of `G = L Lᵀ`, for `G` symmetric, row-major `n × n` (only its lower
/// triangle, the diagonal included, is read): `L` lower triangular, row-major `n × n` with its
/// strict upper triangle zero, computed in place of `g` in the order of the module doc.
///
/// `None` when the shape does not fit or a pivot `G_jj − Σ_{k<j} L_jk²` is not positive (or
/// NaN): `G` is not positive definite, or rounding made it singular. A pivot of `+∞` (an
/// overflowing `G`) is taken, and gives `L_jj = ∞`; a caller that cannot use that checks the
/// diagonal (the semi-normal equations refuse it, the ridge's solve finds its solution not
/// finite).
#[must_use]
pub fn cholesky(mut g: Vec<f64>, n: usize) -> Option<Vec<f64>> {
    if g.len() != n.checked_mul(n)? {
        return None;
    }
    for j in 0..n {
        let mut d = g[j * n + j];
        for k in 0..j {
            d -= g[j * n + k] * g[j * n + k];
        }
        if d.is_nan() || d <= 0.0 {
            return None;
        }
        let d = math::sqrt(d);
        g[j * n + j] = d;
        for i in j + 1..n {
            let mut v = g[i * n + j];
            for k in 0..j {
                v -= g[i * n + k] * g[j * n + k];
            }
            g[i * n + j] = v / d;
        }
        // `G`'s upper triangle, where a caller gave it, is not `L`'s.
        g[j * n + j + 1..(j + 1) * n].fill(0.0);
    }
    Some(g)
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec;

    #[test]
    fn the_factor_recomposes_its_matrix_and_ignores_the_upper_triangle() {
        // G = B Bᵀ + I for a sample B: symmetric positive definite.
        let n = 9;
        let b = crate::support::sample(n, n, 17);
        let mut g = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                g[i * n + j] = (0..n).map(|k| b[i * n + k] * b[j * n + k]).sum::<f64>();
            }
            g[i * n + i] += 1.0;
        }
        let l = cholesky(g.clone(), n).expect("positive definite");
        let mut lower_only = g.clone();
        for i in 0..n {
            lower_only[i * n + i + 1..(i + 1) * n].fill(f64::NAN);
        }
        assert_eq!(
            cholesky(lower_only, n),
            Some(l.clone()),
            "reads the lower triangle"
        );
        for i in 0..n {
            for j in 0..n {
                if j > i {
                    assert_eq!(l[i * n + j], 0.0, "({i}, {j}) above the diagonal");
                }
                let product: f64 = (0..n).map(|k| l[i * n + k] * l[j * n + k]).sum();
                assert!(
                    (product - g[i * n + j]).abs() <= 1e-13 * g[i * n + i].max(g[j * n + j]),
                    "({i}, {j}): {product} vs {}",
                    g[i * n + j]
                );
            }
        }
    }

    #[test]
    fn matrices_that_are_not_positive_definite_and_bad_shapes_are_refused() {
        assert!(
            cholesky(vec![1.0, 2.0, 2.0, 1.0], 2).is_none(),
            "indefinite"
        );
        assert!(cholesky(vec![0.0; 4], 2).is_none(), "singular");
        assert!(cholesky(vec![f64::NAN, 0.0, 0.0, 1.0], 2).is_none(), "NaN");
        assert!(cholesky(vec![1.0; 3], 2).is_none(), "shape");
        assert_eq!(cholesky(Vec::new(), 0), Some(Vec::new()), "empty");
        let infinite = cholesky(vec![f64::INFINITY, 0.0, 0.0, 4.0], 2).expect("taken");
        assert_eq!(infinite, [f64::INFINITY, 0.0, 0.0, 2.0]);
    }
}
