//! The learners' least squares on the learners' own problems: the presets' DMP and SMP learning
//! problems at `K = 10, 50, 200`, solved as the learners solve them
//! (`saddlepath_linalg::least_squares::solve`), give nalgebra's QR solution at full rank, the
//! SVD's minimum-norm solution wherever that is well defined (a gap in the singular values at
//! the rank tolerance), and otherwise a solution with the same fit. The solvers' own tests
//! against nalgebra, on random problems, are `saddlepath-linalg`'s.
//!
//! nalgebra's SVD is itself occasionally inaccurate (dimforge/nalgebra#1172), so every
//! comparison with it first checks that it recomposes `A`.
#![cfg(not(target_arch = "wasm32"))]

#[path = "../../saddlepath-linalg/tests/support/mod.rs"]
mod support;

use saddlepath::internals::dmp_learning_problem;
use saddlepath::noise::{Stream, seeded};
use saddlepath::{Dmp, Preset, Smp, Trajectory, TransformationSystem, learn};
use support::{close, gradient, qr, residual, svd, tolerance};

/// The learners' least squares on copies of `A` and `B`, as `(X, residual, rank)`.
fn least_squares(
    a: &[f64],
    b: &[f64],
    rows: usize,
    cols: usize,
    tolerance: f64,
) -> Option<(Vec<f64>, f64, usize)> {
    let (mut a, mut b) = (a.to_vec(), b.to_vec());
    saddlepath_linalg::least_squares::solve(&mut a, &mut b, rows, cols, tolerance)
        .map(|s| (s.solution, s.residual, s.rank))
}

/// A smooth path of `points` samples (a quarter turn with a bump), goal the last point.
fn smooth_path(points: usize) -> Trajectory {
    let mut xy = Vec::with_capacity(2 * points);
    for j in 0..points {
        let u = j as f64 / (points - 1) as f64;
        let s = u * u * (3.0 - 2.0 * u);
        xy.push((s * std::f64::consts::FRAC_PI_2).sin() + 0.2 * (3.0 * s).sin());
        xy.push(1.0 - (s * std::f64::consts::FRAC_PI_2).cos());
    }
    let goal = xy[2 * points - 2..].to_vec();
    Trajectory::new(2, xy, goal).expect("valid path")
}

/// The SMP's learning problem from its activations: `E_j = a^{(m_j)}`, `b = fd`.
fn smp_problem(
    system: &TransformationSystem,
    smp: &Smp,
    path: &Trajectory,
) -> (Vec<f64>, Vec<f64>) {
    let activations = smp
        .activations(system, &mut seeded(1, Stream::LearningNoise))
        .expect("runs");
    let samples = learn::smp_sample_steps(system.steps, path.len());
    let mut e = Vec::with_capacity(path.len() * smp.kernels());
    for i in 0..smp.kernels() {
        for m in &samples {
            e.push(if *m == 0 {
                smp.a0[i]
            } else {
                activations.at(m - 1, i)
            });
        }
    }
    let fd = learn::desired_forcing(system, path);
    let dims = path.dimensions();
    let b = (0..dims)
        .flat_map(|d| fd.iter().skip(d).step_by(dims).copied())
        .collect();
    (e, b)
}

#[test]
fn the_learning_problems_of_the_presets_agree_with_nalgebra() {
    let system = TransformationSystem::default();
    let paths = [
        ("convex", Preset::Convex.trajectory()),
        ("circle", Preset::Circle.trajectory()),
        ("heart", Preset::Heart.trajectory()),
        ("1000-sample path", smooth_path(1000)),
    ];
    // Cases: full rank, rank-deficient with a gap, with a smooth spectrum, SVD not sound.
    let mut counts = [0; 4];
    for (name, path) in &paths {
        for k in [10, 50, 200] {
            let dmp = Dmp::paper(k).expect("valid");
            let smp = Smp::paper(k).expect("valid");
            let problems = [
                (
                    "DMP",
                    dmp_learning_problem(&system, &dmp, path).expect("valid"),
                ),
                ("SMP", smp_problem(&system, &smp, path)),
            ];
            for (model, (a, b)) in problems {
                let rows = path.len();
                let what = format!("{name}, {model}, K = {k}");
                let tolerance = tolerance(rows, k);
                let (x, found_residual, found_rank) =
                    least_squares(&a, &b, rows, k, tolerance).expect("solves");
                // Always: a least-squares minimiser (backward stable: the gradient is rounding).
                assert!(
                    gradient(&a, &b, rows, k, &x) < 1e-10,
                    "{what}: not a minimiser"
                );
                assert!(x.iter().all(|w| w.is_finite()), "{what}: finite");
                if found_rank == k && rows >= k {
                    // Full rank: nalgebra's QR solution.
                    assert!(
                        close(&x, &qr(&a, &b, rows, k), 1e-6),
                        "{what}: vs nalgebra's QR"
                    );
                    counts[0] += 1;
                    continue;
                }
                let by_svd = svd(&a, &b, rows, k, tolerance);
                if !by_svd.sound {
                    // nalgebra's SVD does not recompose A here: nothing to compare with.
                    counts[3] += 1;
                    continue;
                }
                let (reference, rank, gap) = (&by_svd.solution, by_svd.rank, by_svd.gap);
                let expected_residual = residual(&a, &b, rows, k, reference);
                let fit = b.iter().map(|v| v * v).sum::<f64>();
                assert!(
                    (found_residual - expected_residual).abs() <= 1e-7 * fit,
                    "{what}: residual {found_residual} vs the SVD's {expected_residual}"
                );
                if gap > 1e6 {
                    // The minimum-norm answer is well defined: the same weights.
                    assert_eq!(found_rank, rank, "{what}: rank");
                    assert!(
                        close(&x, reference, 1e-6),
                        "{what}: weights differ from the SVD's (rank {rank}, gap {gap:e})"
                    );
                    counts[1] += 1;
                } else {
                    // Singular values fall smoothly through the cut (the DMP's overlapping
                    // Gaussians): the two truncate different parts of the spectrum, so the ranks
                    // and weights differ. Both are minimisers, of comparable size.
                    assert!(
                        found_rank.abs_diff(rank) <= rank / 4 + 2,
                        "{what}: rank {found_rank} vs the SVD's {rank}"
                    );
                    let norm = |v: &[f64]| v.iter().map(|w| w * w).sum::<f64>().sqrt();
                    assert!(
                        norm(&x) <= 10.0 * norm(reference) + 1e-9,
                        "{what}: ‖w‖ {} vs the SVD's {}",
                        norm(&x),
                        norm(reference)
                    );
                    counts[2] += 1;
                }
            }
        }
    }
    eprintln!("full rank, gapped, smooth, SVD unsound: {counts:?}");
    assert!(
        counts[..3].iter().all(|c| *c > 0),
        "every kind of case is met: {counts:?}"
    );
}
