//! The dense least squares held to nalgebra on random problems: the column-pivoted QR that takes
//! the wide and rank-deficient problems, and the dispatcher ([`least_squares::solve`]), give
//! nalgebra's QR solution at full rank and the SVD's minimum-norm solution wherever that is well
//! defined (a gap in the singular values at the rank tolerance). `saddlepath`'s
//! `tests/learning_problems.rs` holds them to nalgebra on the presets' learning problems.
//!
//! The property suites run `PROPTEST_CASES / 10` cases (1000 by default).
#![cfg(not(target_arch = "wasm32"))]

mod support;

use proptest::prelude::*;
use saddlepath_linalg::least_squares;
use support::{bumps, close, gradient, qr, residual, svd, tolerance, uniform};

fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse::<u32>().ok())
        .map_or(1000, |c| (c / 10).max(1));
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// The dispatcher on copies of `A` and `B`, as `(X, residual, rank)`.
fn dispatcher(
    a: &[f64],
    b: &[f64],
    rows: usize,
    cols: usize,
    tolerance: f64,
) -> Option<(Vec<f64>, f64, usize)> {
    let (mut a, mut b) = (a.to_vec(), b.to_vec());
    least_squares::solve(&mut a, &mut b, rows, cols, tolerance)
        .map(|s| (s.solution, s.residual, s.rank))
}

/// The column-pivoted QR alone, as `(X, residual, rank)`.
fn pivoted(
    a: &[f64],
    b: &[f64],
    rows: usize,
    cols: usize,
    tolerance: f64,
) -> Option<(Vec<f64>, f64, usize)> {
    least_squares::rank_revealing_solve(a, b, rows, cols, tolerance)
        .map(|s| (s.solution, s.residual, s.rank))
}

proptest! {
    #![proptest_config(config())]

    /// Banded problems of full rank and moderate condition: the pivoted QR and the dispatcher
    /// give nalgebra's QR solution, and the SVD's where it recomposes `A`.
    #[test]
    fn banded_full_rank_problems_give_nalgebras_solution(
        rows in 20usize..240,
        columns_per_row in 0.05f64..0.5,
        half_width in 1usize..8,
        with_floor in any::<bool>(),
        seed in any::<u64>(),
    ) {
        let cols = ((rows as f64 * columns_per_row) as usize).max(1);
        let floor = if with_floor { 5e-4 } else { 0.0 };
        let (a, b) = bumps(rows, cols, half_width, floor, seed);
        let tolerance = tolerance(rows, cols);
        let am = nalgebra::DMatrix::from_column_slice(rows, cols, &a);
        let values = am.singular_values();
        let condition = values.max() / values.min();
        prop_assume!(condition < 1e6);
        let reference = qr(&a, &b, rows, cols);
        let by_svd = svd(&a, &b, rows, cols, tolerance);
        if by_svd.sound {
            prop_assert!(close(&by_svd.solution, &reference, 1e-8), "nalgebra's SVD and QR");
        }
        for (name, solved) in [
            ("pivoted QR", pivoted(&a, &b, rows, cols, tolerance)),
            ("dispatcher", dispatcher(&a, &b, rows, cols, tolerance)),
        ] {
            let (x, found_residual, found_rank) = solved.expect("solves");
            prop_assert_eq!(found_rank, cols, "{}", name);
            prop_assert!(close(&x, &reference, 1e-8), "{}: {:?} vs {:?}", name, x, reference);
            let expected = residual(&a, &b, rows, cols, &reference);
            prop_assert!((found_residual - expected).abs() <= 1e-9 * (1.0 + expected), "{}", name);
        }
    }

    /// Columns repeated at random: the solution minimises the residual and shares a repeated
    /// column's weight equally (so it lies in `A`'s row space: it is the minimum-norm one), and it
    /// is the SVD's where that recomposes `A`.
    #[test]
    fn repeated_columns_give_the_minimum_norm_solution(
        rows in 12usize..120,
        distinct in 1usize..10,
        picks in proptest::collection::vec(0usize..10, 1..60),
        seed in any::<u64>(),
    ) {
        let distinct = distinct.min(rows / 2);
        let base: Vec<f64> = (0..rows * distinct).map(|i| uniform(seed, i as u64) - 0.5).collect();
        let picks: Vec<usize> = picks.iter().map(|p| p % distinct).collect();
        let a: Vec<f64> = picks
            .iter()
            .flat_map(|&p| base[p * rows..(p + 1) * rows].iter().copied())
            .collect();
        let b: Vec<f64> = (0..rows).map(|r| uniform(seed ^ 7, r as u64) - 0.5).collect();
        let cols = picks.len();
        let tolerance = tolerance(rows, cols);
        let (x, _, found_rank) = dispatcher(&a, &b, rows, cols, tolerance).expect("solves");
        let used = {
            let mut used = picks.clone();
            used.sort_unstable();
            used.dedup();
            used.len()
        };
        prop_assert_eq!(found_rank, used);
        prop_assert!(gradient(&a, &b, rows, cols, &x) < 1e-12, "a minimiser");
        for (i, p) in picks.iter().enumerate() {
            let first = picks.iter().position(|q| q == p).expect("present");
            prop_assert_eq!(x[i].to_bits(), x[first].to_bits(), "repeats of column {}", p);
        }
        let by_svd = svd(&a, &b, rows, cols, tolerance);
        if by_svd.sound && by_svd.rank == used && by_svd.gap > 1e6 {
            prop_assert!(close(&x, &by_svd.solution, 1e-8), "{:?} vs {:?}", x, by_svd.solution);
        }
    }
}
