//! Each entry point of the crate, through its public API, held to the problem its documentation
//! names: the dense solve to nalgebra's SVD, its pieces ([`least_squares::SolveInPieces`]) to the solve in
//! one go and its kept factors to a fresh solve (bit for bit, which the learners' staged and
//! refitted learnings rely on), the ridge and the banded problem to their normal equations, the
//! Cholesky to nalgebra's; and bad input to `None`.

mod support;

use nalgebra::DMatrix;
use saddlepath_linalg::cholesky::cholesky;
use saddlepath_linalg::least_squares::{self, SolveInPieces, Solved, banded};
use support::{assert_close, low_rank, normal_equations_ridge, sample, svd_minimum_norm};

/// The bits of a solution, its residual and its rank.
fn bits(solved: &Solved) -> Vec<u64> {
    let mut bits: Vec<u64> = solved.solution.iter().map(|v| v.to_bits()).collect();
    bits.push(solved.residual.to_bits());
    bits.push(solved.rank as u64);
    bits
}

/// [`least_squares::solve`] on copies.
fn solve(a: &[f64], b: &[f64], rows: usize, cols: usize, tolerance: f64) -> Option<Solved> {
    let (mut a, mut b) = (a.to_vec(), b.to_vec());
    least_squares::solve(&mut a, &mut b, rows, cols, tolerance)
}

/// [`SolveInPieces`] run piece by piece to its end.
fn in_pieces(
    a: &[f64],
    b: &[f64],
    rows: usize,
    cols: usize,
    tolerance: f64,
    ridge: Option<f64>,
) -> (Option<Solved>, Option<Box<least_squares::Factors>>) {
    let mut solving = SolveInPieces::new(a.to_vec(), b.to_vec(), rows, cols, tolerance, ridge);
    let mut progress = solving.progress();
    while !solving.advance() {
        assert!(solving.progress() >= progress, "progress goes back");
        progress = solving.progress();
    }
    assert_eq!(solving.progress(), 1.0);
    solving.finish_factored()
}

#[test]
fn the_dense_solve_is_the_minimum_norm_solution_and_its_pieces_give_its_bits() {
    // Tall and small (the semi-normal equations), tall up to 64 columns (Householder), wide at
    // low rank and with repeated columns (the pivoted QR, whose factors are kept).
    let rows = 300;
    let mut repeats = sample(rows, 90, 3);
    repeats.copy_within(7 * rows..8 * rows, 40 * rows);
    for (a, rank, what) in [
        (sample(rows, 10, 1), 10, "semi-normal"),
        (sample(rows, 50, 2), 50, "Householder"),
        (low_rank(rows, 200, 30, 4).0, 30, "pivoted QR, rank 30"),
        (repeats, 89, "pivoted QR, a repeated column"),
    ] {
        let cols = a.len() / rows;
        let b = sample(rows, 2, 5);
        let tolerance = 1e-12;
        let solved = solve(&a, &b, rows, cols, tolerance).expect("solves");
        assert_eq!(solved.rank, rank, "{what}");
        let (reference, _) = svd_minimum_norm(&a, &b, rows, cols, tolerance);
        assert_close(&solved.solution, &reference, 1e-8, what);
        let (pieces, factors) = in_pieces(&a, &b, rows, cols, tolerance, None);
        assert_eq!(bits(&pieces.expect("solves")), bits(&solved), "{what}");
        // Factors only where the pivoted QR solved it (more than 64 columns).
        assert_eq!(factors.is_some(), cols > 64, "{what}");
        if let Some(factors) = factors {
            let other = sample(rows, 3, 6);
            let again = factors.solve(&other).expect("solves");
            let afresh = solve(&a, &other, rows, cols, tolerance).expect("solves");
            assert_eq!(bits(&again), bits(&afresh), "{what}: another B");
            assert!(
                factors.bytes() >= 8 * a.len() / 2,
                "{what}: the factored matrix"
            );
        }
    }
}

#[test]
fn the_ridge_is_its_normal_equations_and_its_factors_solve_again_bit_for_bit() {
    let (rows, cols, lambda) = (120, 80, 1e-3);
    let a = sample(rows, cols, 7);
    let b = sample(rows, 2, 8);
    let (solved, factors) = in_pieces(&a, &b, rows, cols, 1e-13, Some(lambda));
    let solved = solved.expect("solves");
    let reference = normal_equations_ridge(&a, &b, rows, cols, lambda);
    assert_close(&solved.solution, &reference, 1e-8, "ridge");
    let other = sample(rows, 1, 9);
    let again = factors.expect("factors").solve(&other).expect("solves");
    let (afresh, _) = in_pieces(&a, &other, rows, cols, 1e-13, Some(lambda));
    assert_eq!(bits(&again), bits(&afresh.expect("solves")));
}

#[test]
fn the_banded_problem_is_its_normal_equations_and_its_factors_solve_again() {
    // A band of three columns a row, with a ridge, and its dense copy.
    let (rows, cols, rhs, ridge) = (60, 20, 2, 1e-4);
    let values = sample(rows, 3, 10);
    let right = sample(rows, rhs, 11);
    let mut problem = banded::BandedRows::new(cols, rhs);
    let mut dense = vec![0.0; rows * cols];
    let mut dense_b = vec![0.0; rows * rhs];
    for j in 0..rows {
        let first = (j * cols / rows).min(cols - 3);
        let row = [values[j], values[rows + j], values[2 * rows + j]];
        let b = [right[j], right[rows + j]];
        problem.push(first, &row, &b);
        for (o, v) in row.iter().enumerate() {
            dense[(first + o) * rows + j] = *v;
        }
        for (d, v) in b.iter().enumerate() {
            dense_b[d * rows + j] = *v;
        }
    }
    assert_eq!(problem.rows(), rows);
    let factors = banded::factor(problem.clone(), ridge, 1e-12).expect("well posed");
    let solved = factors.solve_own().expect("solves");
    let reference = normal_equations_ridge(&dense, &dense_b, rows, cols, ridge);
    assert_close(&solved.solution, &reference, 1e-9, "banded");
    assert_eq!(solved.rank, cols);
    // Another B, as factoring afresh with it.
    let other = sample(rows * rhs, 1, 12);
    let mut again = problem.clone();
    again.b.clone_from(&other);
    let afresh = banded::factor(again, ridge, 1e-12).and_then(|f| f.solve_own());
    assert_eq!(factors.solve(&other), afresh);
    assert!(factors.bytes() > 8 * problem.values.len());
}

#[test]
fn the_cholesky_factor_is_nalgebras() {
    let n = 12;
    let m = DMatrix::from_column_slice(n, n, &sample(n, n, 13));
    let g = &m * m.transpose() + DMatrix::identity(n, n);
    // Row-major is column-major of the transpose, and `G` is symmetric.
    let ours = cholesky(g.as_slice().to_vec(), n).expect("positive definite");
    let theirs = g.cholesky().expect("positive definite").l();
    let theirs_row_major: Vec<f64> = theirs.transpose().as_slice().to_vec();
    assert_close(&ours, &theirs_row_major, 1e-13, "L");
}

#[test]
fn bad_input_gives_none() {
    let (rows, cols) = (20, 5);
    let (a, b) = (sample(rows, cols, 14), sample(rows, 1, 15));
    assert!(solve(&a[1..], &b, rows, cols, 1e-12).is_none(), "A's shape");
    assert!(solve(&a, &b[1..], rows, cols, 1e-12).is_none(), "B's shape");
    for ridge in [None, Some(1.0)] {
        assert!(in_pieces(&a[1..], &b, rows, cols, 1e-12, ridge).0.is_none());
    }
    for ridge in [-1.0, f64::NAN, f64::INFINITY] {
        assert!(
            in_pieces(&a, &b, rows, cols, 1e-12, Some(ridge))
                .0
                .is_none()
        );
        let mut problem = banded::BandedRows::new(2, 1);
        problem.push(0, &[1.0, 2.0], &[1.0]);
        assert!(
            banded::factor(problem, ridge, 1e-12).is_none(),
            "λ = {ridge}"
        );
    }
    let mut past_the_end = banded::BandedRows::new(2, 1);
    past_the_end.push(1, &[1.0, 2.0], &[1.0]);
    assert!(
        banded::factor(past_the_end, 1.0, 1e-12).is_none(),
        "a run past the last column"
    );
    assert!(cholesky(vec![1.0; 5], 2).is_none(), "the Cholesky's shape");
    assert!(
        cholesky(vec![1.0, 2.0, 2.0, 1.0], 2).is_none(),
        "indefinite"
    );
}
