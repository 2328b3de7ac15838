//! The pivoted QR's tests: against nalgebra's SVD and the normal equations, the pieces against
//! the solve in one go, the kept factors against a fresh solve.

use super::*;
use crate::support::{assert_close, low_rank, normal_equations_ridge, sample, svd_minimum_norm};
use alloc::format;
use nalgebra::DMatrix;

/// `min ‖A X − B‖²_F + λ ‖X‖²_F` with `A` replaced by its rank-revealing factor's leading part
/// `Q₁ [R₁₁ R₁₂] Pᵀ` (the columns' remainders below `tolerance` dropped, as [`solve`] drops
/// them): with `M = [R₁₁ R₁₂]` (`r × K`), `X = P Mᵀ (M Mᵀ + λ I)⁻¹ Q₁ᵀ B`, an `r × r` Cholesky
/// solve after the `O(L K r)` factorisation, where the ridge's own normal equations are `K × K`.
/// Repeated columns merge exactly here too (their merged weight pays the same penalty).
/// `None` for a negative or non-finite `λ`, as [`solve`] otherwise. A solver for the tests:
/// the learners take it in pieces ([`PivotedQrInPieces`]); this is it in one go.
fn solve_ridge(
    a: &[f64],
    b: &[f64],
    rows: usize,
    cols: usize,
    tolerance: f64,
    lambda: f64,
) -> Option<Solved> {
    solve_with(a, b, rows, cols, tolerance, Some(lambda))
}

#[test]
fn full_rank_problems_give_the_least_squares_solution() {
    for (rows, cols, rhs) in [
        (1, 1, 1),
        (7, 3, 2),
        (1000, 10, 2),
        (53, 53, 1),
        (300, 200, 2),
    ] {
        let (a, b) = (sample(rows, cols, 3), sample(rows, rhs, 5));
        let ours = solve(&a, &b, rows, cols, 1e-13).expect("solves");
        let (reference, rank) = svd_minimum_norm(&a, &b, rows, cols, 1e-13);
        assert_eq!((ours.rank, rank), (cols, cols), "{rows}x{cols}");
        assert_close(&ours.solution, &reference, 1e-9, &format!("{rows}x{cols}"));
    }
}

/// Whether `x` is the minimum-norm least-squares solution of `A = U V` (`V` is
/// `rank × cols`, column-major) for `b`: `Aᵀ(A x − b) = 0` (it minimises the residual) and
/// `x` lies in the row space of `V`, which is `A`'s (it is the shortest minimiser).
fn assert_minimum_norm(a: &[f64], v: &[f64], b: &[f64], x: &[f64], rank: usize, what: &str) {
    let rows = b.len();
    let cols = x.len();
    let (am, bm) = (
        DMatrix::from_column_slice(rows, cols, a),
        DMatrix::from_column_slice(rows, 1, b),
    );
    let (vm, xm) = (
        DMatrix::from_column_slice(rank, cols, v),
        DMatrix::from_column_slice(cols, 1, x),
    );
    let gradient = am.transpose() * (&am * &xm - &bm);
    let scale = am.norm() * (am.norm() * xm.norm() + bm.norm());
    assert!(gradient.norm() <= 1e-10 * scale, "{what}: not a minimiser");
    let gram = (&vm * vm.transpose())
        .try_inverse()
        .expect("V has full row rank");
    let projected = vm.transpose() * (gram * (&vm * &xm));
    assert!(
        (&xm - projected).norm() <= 1e-9 * xm.norm(),
        "{what}: not in the row space"
    );
}

#[test]
fn exactly_rank_deficient_problems_give_the_minimum_norm_solution() {
    for (rows, cols, rank) in [(50, 20, 7), (200, 300, 40), (30, 30, 1), (1000, 400, 90)] {
        let (a, v) = low_rank(rows, cols, rank, 11);
        let b = sample(rows, 1, 12);
        let ours = solve(&a, &b, rows, cols, 1e-12).expect("solves");
        let what = format!("{rows}x{cols} of rank {rank}");
        assert_eq!(ours.rank, rank, "{what}");
        assert_minimum_norm(&a, &v, &b, &ours.solution, rank, &what);
        // nalgebra's SVD agrees where it resolves the null space cleanly.
        let (reference, svd_rank) = svd_minimum_norm(&a, &b, rows, cols, 1e-12);
        if rank > 1 {
            assert_eq!(svd_rank, rank, "{what}");
            assert_close(&ours.solution, &reference, 1e-8, &what);
        }
    }
}

#[test]
fn repeated_columns_share_their_weight_as_the_minimum_norm_solution_does() {
    let rows = 40;
    let base = sample(rows, 5, 21);
    // Columns 0..5, then column 1 four more times and column 3 twice more, interleaved.
    let picks = [0, 1, 2, 1, 3, 4, 1, 3, 1];
    let a: Vec<f64> = picks
        .iter()
        .flat_map(|&p| base[p * rows..(p + 1) * rows].iter().copied())
        .collect();
    let b = sample(rows, 2, 22);
    let ours = solve(&a, &b, rows, picks.len(), 1e-13).expect("solves");
    let (reference, rank) = svd_minimum_norm(&a, &b, rows, picks.len(), 1e-13);
    assert_eq!((ours.rank, rank), (5, 5));
    assert_close(&ours.solution, &reference, 1e-10, "repeats");
    for d in 0..2 {
        let w = &ours.solution[d * picks.len()..(d + 1) * picks.len()];
        assert_eq!(w[1], w[3], "the repeats of one column weigh the same");
        assert_eq!(w[1], w[8]);
    }
}

#[test]
fn the_ridge_solution_is_the_normal_equations_at_full_and_low_rank_and_with_repeats() {
    for (rows, cols, rank, lambda) in [
        (60, 20, 20, 1e-3),
        (300, 200, 200, 0.5),
        (50, 120, 8, 1e-2),
        (200, 400, 30, 1.0),
    ] {
        let a = if rank == cols {
            sample(rows, cols, 41)
        } else {
            low_rank(rows, cols, rank, 43).0
        };
        let b = sample(rows, 2, 45);
        let ours = solve_ridge(&a, &b, rows, cols, 1e-13, lambda).expect("solves");
        let reference = normal_equations_ridge(&a, &b, rows, cols, lambda);
        assert_close(
            &ours.solution,
            &reference,
            1e-8,
            &format!("{rows}x{cols} rank {rank}"),
        );
    }
    let rows = 40;
    let base = sample(rows, 5, 51);
    let picks = [0, 1, 2, 1, 3, 4, 1];
    let a: Vec<f64> = picks
        .iter()
        .flat_map(|&p| base[p * rows..(p + 1) * rows].iter().copied())
        .collect();
    let b = sample(rows, 1, 52);
    let ours = solve_ridge(&a, &b, rows, picks.len(), 1e-13, 0.1).expect("solves");
    let reference = normal_equations_ridge(&a, &b, rows, picks.len(), 0.1);
    assert_close(&ours.solution, &reference, 1e-10, "repeats");
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        assert!(
            solve_ridge(&a, &b, rows, picks.len(), 1e-13, bad).is_none(),
            "λ = {bad}"
        );
    }
}

#[test]
fn the_pivoting_paused_and_resumed_is_the_pivoting_in_one_go() {
    // A tall problem (a long duration's learning grid): every step updates about
    // `rows × cols` entries, so a piece of `PIVOT_PIECE` takes a few steps.
    let (rows, cols) = (6000, 90);
    for (a, what) in [
        (sample(rows, cols, 41), "full rank"),
        (low_rank(rows, cols, 40, 42).0, "rank 40"),
    ] {
        let b = sample(rows, 2, 43);
        let factor = || Pivoted::new(a.clone(), b.clone(), rows, cols, (0..cols).collect());
        let mut one_go = factor();
        let cut = 1e-12 * one_go.largest_norm();
        assert!(one_go.pivot(cols, cut, usize::MAX), "{what}");
        let mut paused = factor();
        let mut pieces = 1;
        while !paused.pivot(cols, cut, PIVOT_PIECE) {
            pieces += 1;
        }
        // Each piece but the last does at least `PIVOT_PIECE` and less than one more step.
        let work: usize = (0..one_go.steps).map(|j| (rows - j) * (cols - j)).sum();
        assert!(
            pieces <= work / PIVOT_PIECE + 1 && pieces >= work / (PIVOT_PIECE + rows * cols),
            "{what}: {pieces} pieces for {work} entries"
        );
        assert!(pieces > 1, "{what}");
        assert_eq!(paused.steps, one_go.steps, "{what}");
        for (name, x, y) in [
            ("a", &paused.a, &one_go.a),
            ("qtb", &paused.qtb, &one_go.qtb),
            ("diagonal", &paused.diagonal, &one_go.diagonal),
            ("norms", &paused.norms, &one_go.norms),
        ] {
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(x), bits(y), "{what}: {name}");
        }
        assert_eq!(paused.order, one_go.order, "{what}");
    }
}

#[test]
fn the_catch_up_is_the_column_by_column_reflection() {
    // More columns than candidates, full rank: every column is pivoted on eventually, some
    // after the catch-up. The same problem with all columns as candidates (stride 1) goes
    // through `pivot` alone, in another order; both must be the least-squares solution.
    let (rows, cols) = (400, 3 * CANDIDATES);
    let (a, b) = (sample(rows, cols, 31), sample(rows, 1, 32));
    let ours = solve(&a, &b, rows, cols, 1e-13).expect("solves");
    let (reference, _) = svd_minimum_norm(&a, &b, rows, cols, 1e-13);
    assert_eq!(ours.rank, cols);
    assert_close(&ours.solution, &reference, 1e-8, "wide sample");
    // The block update against `reflect`, one reflection after another, at full rank and
    // at low rank (where the later columns' remainders are what the rank test reads).
    for (a, what) in [
        (a, "full rank"),
        (low_rank(rows, cols, 60, 33).0, "rank 60"),
    ] {
        let mut f = Pivoted::new(a.clone(), b.clone(), rows, cols, (0..cols).collect());
        assert!(f.pivot(CANDIDATES, 1e-12 * f.largest_norm(), usize::MAX));
        assert!(f.steps > 0, "{what}");
        let mut by_reflect = f.a.clone();
        let mut qtb = b.clone();
        for j in 0..f.steps {
            let (done, rest) = by_reflect.split_at_mut((j + 1) * rows);
            let (_, later) = rest.split_at_mut((CANDIDATES - j - 1) * rows);
            let v = &done[j * rows + j..];
            super::super::reflect(v, f.vv[j], j, later, &mut qtb, rows);
        }
        let reflector = f.reflector();
        f.catch_up(&reflector, CANDIDATES, cols);
        let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (c, (x, e)) in f.a[CANDIDATES * rows..]
            .iter()
            .zip(&by_reflect[CANDIDATES * rows..])
            .enumerate()
        {
            assert!(
                (x - e).abs() <= 1e-12 * scale,
                "{what}: entry {c}: {x} vs {e}"
            );
        }
        for c in CANDIDATES..cols {
            let tail = &by_reflect[c * rows + f.steps..(c + 1) * rows];
            let n = dot(tail, tail);
            assert!(
                (f.norms[c] - n).abs() <= 1e-12 * scale * scale * rows as f64,
                "{what}: remaining norm of column {c}"
            );
        }
    }
}

#[test]
fn in_steps_is_the_solve_in_one_go_bit_for_bit() {
    // Wide enough for several catch-up pieces, at low rank and at full rank, with and
    // without the ridge, and with repeated columns.
    let rows = 300;
    let bits = |m: &Solved| {
        let mut b: Vec<u64> = m.solution.iter().map(|v| v.to_bits()).collect();
        b.push(m.residual.to_bits());
        b.push(m.rank as u64);
        b
    };
    let low = low_rank(rows, 5 * CATCH_UP_PIECE, 70, 71).0;
    let full = sample(rows, 2 * CANDIDATES, 72);
    let mut repeats = full.clone();
    repeats[5 * rows..6 * rows].copy_from_slice(&full[9 * rows..10 * rows]);
    let b = sample(rows, 2, 73);
    for (a, ridge, what) in [
        (&low, None, "low rank"),
        (&low, Some(1e-3), "low rank, ridge"),
        (&full, None, "full rank"),
        (&repeats, Some(0.5), "repeats, ridge"),
    ] {
        let cols = a.len() / rows;
        let one_go = solve_with(a, &b, rows, cols, 1e-12, ridge).expect("solves");
        let mut staged =
            PivotedQrInPieces::new(a.clone(), b.clone(), rows, cols, 1e-12, ridge).expect("starts");
        let (mut pieces, mut progress) = (1, staged.progress());
        assert_eq!(progress, 0.0, "{what}");
        while !staged.advance() {
            pieces += 1;
            assert!(staged.progress() >= progress, "{what}: progress goes back");
            progress = staged.progress();
        }
        assert_eq!(staged.progress(), 1.0, "{what}");
        let catch_up_pieces = (cols - CANDIDATES.min(cols)).div_ceil(CATCH_UP_PIECE);
        assert!(pieces >= 3 + catch_up_pieces, "{what}: {pieces} pieces");
        let (staged, factors) = staged.finish_factored();
        assert_eq!(bits(&staged.expect("solves")), bits(&one_go), "{what}");
        // Another right-hand side on the factors: the solve from scratch, bit for bit.
        let factors = factors.expect("factors");
        let other = sample(rows, 3, 74);
        let again = factors.solve(&other).expect("solves");
        let scratch = solve_with(a, &other, rows, cols, 1e-12, ridge).expect("solves");
        assert_eq!(bits(&again), bits(&scratch), "{what}, another B");
        assert!(factors.solve(&other[1..]).is_none(), "{what}: B's shape");
    }
    assert!(PivotedQrInPieces::new(low.clone(), b.clone(), rows, 5, 1e-12, None).is_none());
    assert!(PivotedQrInPieces::new(low, b, rows, 5 * CATCH_UP_PIECE, 1e-12, Some(-1.0)).is_none());
}

/// `‖A X − B‖²_F` from `A` itself.
fn direct_residual(a: &[f64], b: &[f64], rows: usize, x: &[f64]) -> f64 {
    let cols = a.len() / rows;
    b.chunks_exact(rows)
        .zip(x.chunks_exact(cols))
        .map(|(b, x)| {
            let mut e = b.to_vec();
            for (column, w) in a.chunks_exact(rows).zip(x) {
                subtract_scaled(&mut e, *w, column);
            }
            dot(&e, &e)
        })
        .sum()
}

#[test]
fn the_residual_from_the_factors_is_the_residual_of_a_itself() {
    // The catch-up's path (more columns than candidates) at low and full rank, repeated
    // columns, the ridge, a right-hand side in A's range (a residual of rounding only),
    // and the factors' solve of another B.
    let rows = 300;
    let low = low_rank(rows, 2 * CANDIDATES + 7, 70, 81).0;
    let full = sample(rows, 90, 82);
    let mut repeats = low.clone();
    repeats[5 * rows..6 * rows].copy_from_slice(&low[200 * rows..201 * rows]);
    repeats[9 * rows..10 * rows].copy_from_slice(&low[200 * rows..201 * rows]);
    let fitted: Vec<f64> = {
        let w = sample(low.len() / rows, 1, 83);
        let mut y = vec![0.0; rows];
        for (column, w) in low.chunks_exact(rows).zip(&w) {
            subtract_scaled(&mut y, -*w, column);
        }
        y
    };
    let noisy = sample(rows, 2, 84);
    for (a, b, ridge, what) in [
        (&low, &noisy, None, "low rank"),
        (&low, &fitted, None, "low rank, b in the range"),
        (&full, &noisy, None, "full rank"),
        (&repeats, &noisy, None, "repeats"),
        (&repeats, &noisy, Some(1e-2), "repeats, ridge"),
        (&low, &fitted, Some(1e-6), "low rank, ridge"),
    ] {
        let cols = a.len() / rows;
        let scale = dot(b, b);
        let solved = solve_with(a, b, rows, cols, 1e-12, ridge).expect("solves");
        let direct = direct_residual(a, b, rows, &solved.solution);
        assert!(
            (solved.residual - direct).abs() <= 1e-12 * scale,
            "{what}: {} vs {direct} (‖b‖² {scale})",
            solved.residual
        );
        let mut staged =
            PivotedQrInPieces::new(a.clone(), b.clone(), rows, cols, 1e-12, ridge).expect("starts");
        while !staged.advance() {}
        let other = sample(rows, 3, 85);
        let again = staged
            .finish_factored()
            .1
            .expect("factors")
            .solve(&other)
            .expect("solves");
        let direct = direct_residual(a, &other, rows, &again.solution);
        assert!(
            (again.residual - direct).abs() <= 1e-12 * dot(&other, &other),
            "{what}, another B: {} vs {direct}",
            again.residual
        );
    }
    // In the range: only rounding is left.
    let solved = solve_with(&low, &fitted, rows, low.len() / rows, 1e-12, None).expect("x");
    assert!(
        solved.residual <= 1e-20 * dot(&fitted, &fitted),
        "{}",
        solved.residual
    );
}

#[test]
fn the_distinct_columns_are_gathered_in_place_as_a_copy_would_be() {
    let rows = 7;
    let cols = 3 * CANDIDATES + 5;
    let mut a = sample(rows, cols, 86);
    for (to, from) in [(4, 300), (11, 300), (12, 2), (cols - 1, 0)] {
        let column = a[from * rows..(from + 1) * rows].to_vec();
        a[to * rows..(to + 1) * rows].copy_from_slice(&column);
    }
    let repeated = Repeated::of(&a, rows, cols);
    assert_eq!(repeated.len(), cols - 4);
    let (gathered, order, candidates) = distinct_columns(a.clone(), rows, &repeated);
    assert_eq!(gathered.len(), rows * repeated.len());
    assert_eq!(
        candidates,
        repeated.len().div_ceil(repeated.len().div_ceil(CANDIDATES))
    );
    let mut seen = order.clone();
    seen.sort_unstable();
    assert_eq!(seen, (0..repeated.len()).collect::<Vec<_>>(), "each once");
    for (column, &g) in gathered.chunks_exact(rows).zip(&order) {
        let source = repeated.first[g];
        let scale = math::sqrt(repeated.count[g] as f64);
        let expected: Vec<u64> = a[source * rows..(source + 1) * rows]
            .iter()
            .map(|v| (v * scale).to_bits())
            .collect();
        let found: Vec<u64> = column.iter().map(|v| v.to_bits()).collect();
        assert_eq!(found, expected, "distinct column {g}");
    }
}

#[test]
fn every_vector_width_gives_the_same_bits() {
    let (rows, cols) = (300, 260);
    let (a, _) = low_rank(rows, cols, 70, 41);
    let b = sample(rows, 2, 42);
    let results = crate::vector_width::in_every_width(
        #[inline(always)]
        || {
            let mut work =
                Work::start(a.clone(), b.clone(), rows, cols, 1e-12, None).expect("shapes fit");
            let mut phase = Phase::Candidates;
            let solved = loop {
                phase = match work.step(phase) {
                    Phase::Done(solved) => break solved.expect("finite"),
                    next => next,
                };
            };
            (
                work.factor.steps,
                solved
                    .solution
                    .iter()
                    .chain([&solved.residual])
                    .map(|v| v.to_bits())
                    .collect::<Vec<u64>>(),
            )
        },
    );
    let (_, baseline) = &results[0];
    for (width, result) in &results {
        assert_eq!(result, baseline, "{width}");
    }
}

#[test]
fn bad_shapes_and_zero_matrices_give_none() {
    assert!(solve(&[1.0; 7], &[1.0; 4], 4, 2, 1e-12).is_none(), "shape");
    assert!(solve(&[], &[], 0, 0, 1e-12).is_none(), "empty");
    let zero = solve(&[0.0; 8], &[1.0; 4], 4, 2, 1e-12).expect("zero matrix");
    assert_eq!(zero.rank, 0);
    assert_eq!(
        zero.solution,
        [0.0, 0.0],
        "the minimum-norm answer for A = 0"
    );
}
