//! What the tests of the least squares share: deterministic test problems, the reference
//! answers nalgebra gives, and the comparisons with their tolerances. One file for the crate's
//! unit tests (`src/lib.rs` includes it), its integration tests and `saddlepath`'s test of its
//! learning problems; it names nothing of either crate, only nalgebra and `libm`.
//!
//! nalgebra's SVD is itself occasionally inaccurate (dimforge/nalgebra#1172: `U Σ Vᵀ` off from
//! `A` by far more than rounding, found on banded problems), so [`svd`] says whether it
//! recomposes `A` ([`Svd::sound`]), for the comparisons that rest on it.
#![allow(dead_code, reason = "each test binary uses its own part")]

use std::vec;
use std::vec::Vec;

use nalgebra::DMatrix;

/// The learners' rank tolerance for an `rows × cols` problem, `max(L, K) ε`.
pub fn tolerance(rows: usize, cols: usize) -> f64 {
    (rows.max(cols) as f64) * f64::EPSILON
}

/// A deterministic, well-conditioned test matrix (`rows × cols`, column-major), entries in
/// `[−0.5, 0.5)` from a linear congruential generator seeded with `seed`.
pub fn sample(rows: usize, cols: usize, seed: u64) -> Vec<f64> {
    let mut state = seed;
    (0..rows * cols)
        .map(|_| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect()
}

/// A deterministic uniform draw in `[0, 1)` from a counter (SplitMix64 of `seed` and `i`).
pub fn uniform(seed: u64, i: u64) -> f64 {
    let mut z = seed
        .wrapping_add(i.wrapping_mul(0x9e37_79b9_7f4a_7c15))
        .wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    (z ^ (z >> 31)) as f64 / 2f64.powi(64)
}

/// `A = U V` with `U` `rows × rank`, `V` `rank × cols` ([`sample`]s): rank `rank` exactly, with a
/// gap. Returns `A` and `V`, column-major.
pub fn low_rank(rows: usize, cols: usize, rank: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let (u, v) = (sample(rows, rank, seed), sample(rank, cols, seed + 1));
    let mut a = vec![0.0; rows * cols];
    for c in 0..cols {
        for k in 0..rank {
            let w = v[c * rank + k];
            for r in 0..rows {
                a[c * rows + r] += u[k * rows + r] * w;
            }
        }
    }
    (a, v)
}

/// A `rows × cols` matrix (column-major) whose columns are Gaussians along `[0, 1]`, each as
/// wide as `width`: wider Gaussians overlap more, and the problem is worse conditioned (like
/// the DMP's learning problems).
pub fn gaussians(rows: usize, cols: usize, width: f64) -> Vec<f64> {
    (0..cols)
        .flat_map(|c| {
            let centre = c as f64 / (cols - 1) as f64;
            (0..rows).map(move |r| {
                let t = r as f64 / (rows - 1) as f64;
                libm::exp(-(t - centre) * (t - centre) / (2.0 * width * width))
            })
        })
        .collect()
}

/// A banded problem like the learning problems: column `c` is a bump over rows around
/// `c · rows / cols`, `half_width` rows to each side, plus `floor` everywhere (the SMP's clamp
/// floor); column-major `A` and one right-hand side.
pub fn bumps(
    rows: usize,
    cols: usize,
    half_width: usize,
    floor: f64,
    seed: u64,
) -> (Vec<f64>, Vec<f64>) {
    let mut a = vec![floor; rows * cols];
    for c in 0..cols {
        let centre = (c * rows) / cols;
        let (from, to) = (
            centre.saturating_sub(half_width),
            (centre + half_width + 1).min(rows),
        );
        for r in from..to {
            let distance = r.abs_diff(centre) as f64 / (half_width as f64 + 1.0);
            a[c * rows + r] +=
                (1.0 - distance * distance) * (0.5 + uniform(seed, (c * rows + r) as u64));
        }
    }
    let b = (0..rows)
        .map(|r| uniform(seed ^ 0xb, r as u64) - 0.5)
        .collect();
    (a, b)
}

/// nalgebra's SVD of `A`: the minimum-norm solution with singular values at most
/// `tolerance · σ_max` dropped, the rank, the gap `σ_r / σ_{r+1}` at the cut (∞ at full rank),
/// and whether the decomposition recomposes `A` (to `10⁻¹²` relative).
pub struct Svd {
    /// The minimum-norm solution, column-major `K × D`.
    pub solution: Vec<f64>,
    /// How many singular values are above the cut.
    pub rank: usize,
    /// `σ_r / σ_{r+1}`.
    pub gap: f64,
    /// Whether `U Σ Vᵀ` is `A`.
    pub sound: bool,
}

/// [`Svd`] of `A` (`rows × cols`) and `B`, column-major.
pub fn svd(a: &[f64], b: &[f64], rows: usize, cols: usize, tolerance: f64) -> Svd {
    let am = DMatrix::from_column_slice(rows, cols, a);
    let bm = DMatrix::from_column_slice(rows, b.len() / rows, b);
    let svd = am.clone().svd(true, true);
    let sound = svd
        .clone()
        .recompose()
        .is_ok_and(|m| (m - &am).norm() <= 1e-12 * am.norm().max(f64::MIN_POSITIVE));
    let cut = tolerance * svd.singular_values.max();
    let mut values: Vec<f64> = svd.singular_values.iter().copied().collect();
    values.sort_by(|x, y| y.total_cmp(x));
    let rank = values.iter().filter(|s| **s > cut).count();
    let gap = match values.get(rank) {
        Some(next) if rank > 0 => values[rank - 1] / next.max(f64::MIN_POSITIVE),
        _ => f64::INFINITY,
    };
    let x = svd.solve(&bm, cut).expect("svd solves");
    Svd {
        solution: x.as_slice().to_vec(),
        rank,
        gap,
        sound,
    }
}

/// [`svd`]'s minimum-norm solution and rank alone.
pub fn svd_minimum_norm(
    a: &[f64],
    b: &[f64],
    rows: usize,
    cols: usize,
    tolerance: f64,
) -> (Vec<f64>, usize) {
    let svd = svd(a, b, rows, cols, tolerance);
    (svd.solution, svd.rank)
}

/// nalgebra's Householder QR solution `R⁻¹ Qᵀ b` of a tall problem of full column rank.
pub fn qr(a: &[f64], b: &[f64], rows: usize, cols: usize) -> Vec<f64> {
    let am = DMatrix::from_column_slice(rows, cols, a);
    let bm = DMatrix::from_column_slice(rows, b.len() / rows, b);
    let qr = am.qr();
    let x = qr
        .r()
        .solve_upper_triangular(&(qr.q().transpose() * bm))
        .expect("full rank");
    x.as_slice().to_vec()
}

/// The ridge solution by the normal equations `(AᵀA + λI) X = AᵀB` (nalgebra's Cholesky).
pub fn normal_equations_ridge(
    a: &[f64],
    b: &[f64],
    rows: usize,
    cols: usize,
    lambda: f64,
) -> Vec<f64> {
    let am = DMatrix::from_column_slice(rows, cols, a);
    let bm = DMatrix::from_column_slice(rows, b.len() / rows, b);
    let gram = am.transpose() * &am + DMatrix::identity(cols, cols) * lambda;
    let x = gram
        .cholesky()
        .expect("positive definite")
        .solve(&(am.transpose() * bm));
    x.as_slice().to_vec()
}

/// `‖Aᵀ(A x − b)‖` relative to `‖A‖ (‖A‖ ‖x‖ + ‖b‖)`: zero at a least-squares minimiser.
pub fn gradient(a: &[f64], b: &[f64], rows: usize, cols: usize, x: &[f64]) -> f64 {
    let am = DMatrix::from_column_slice(rows, cols, a);
    let bm = DMatrix::from_column_slice(rows, b.len() / rows, b);
    let xm = DMatrix::from_column_slice(cols, b.len() / rows, x);
    let g = am.transpose() * (&am * &xm - &bm);
    g.norm() / (am.norm() * (am.norm() * xm.norm() + bm.norm())).max(f64::MIN_POSITIVE)
}

/// `‖A x − b‖²`.
pub fn residual(a: &[f64], b: &[f64], rows: usize, cols: usize, x: &[f64]) -> f64 {
    let am = DMatrix::from_column_slice(rows, cols, a);
    let bm = DMatrix::from_column_slice(rows, b.len() / rows, b);
    let xm = DMatrix::from_column_slice(cols, b.len() / rows, x);
    (am * xm - bm).norm_squared()
}

/// `max |xᵢ|`.
pub fn largest(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// Whether every entry of `found` is within `tolerance · max |expected|` of `expected`.
pub fn close(found: &[f64], expected: &[f64], tolerance: f64) -> bool {
    let scale = largest(expected);
    found
        .iter()
        .zip(expected)
        .all(|(x, e)| (x - e).abs() <= tolerance * scale)
}

/// Asserts [`close`], naming the first entry that is not.
pub fn assert_close(found: &[f64], expected: &[f64], tolerance: f64, what: &str) {
    let scale = largest(expected);
    for (x, e) in found.iter().zip(expected) {
        assert!(
            (x - e).abs() <= tolerance * scale,
            "{what}: {x} vs {e} (scale {scale})"
        );
    }
}
