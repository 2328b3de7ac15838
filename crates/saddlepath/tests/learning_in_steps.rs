//! `learn::LearningInPieces`: batch learning in pieces, for callers that must stay responsive.
//! The pieces give `reference_dmp`'s, `ridge_dmp`'s and the SMP's `reference_smp_run`'s
//! results, and no piece does the whole work when the problem is large.

use saddlepath::Resumable;
use saddlepath::learn::{self, LearningInPieces};
use saddlepath::noise::{Stream, seeded};
use saddlepath::{
    Dmp, DwellRequest, Error, KernelSpacing, KernelWidths, Model, Preset, Smp, Trajectory,
    TransformationSystem,
};

/// A smooth two-dimensional demonstration of `points` samples.
fn demonstration(points: usize) -> Trajectory {
    let mut values = Vec::with_capacity(2 * points);
    for j in 0..points {
        let s = j as f64 / (points - 1) as f64;
        values.push(s + 0.3 * (2.0 * std::f64::consts::PI * s).sin());
        values.push((std::f64::consts::PI * s).sin() + 0.5 * s * s);
    }
    let goal = values[2 * points - 2..].to_vec();
    Trajectory::new(2, values, goal).expect("trajectory")
}

fn bits(learned: &learn::Learned) -> Vec<u64> {
    let mut bits: Vec<u64> = (0..learned.weights.dimensions())
        .flat_map(|d| {
            learned
                .weights
                .row(d)
                .iter()
                .map(|v| v.to_bits())
                .collect::<Vec<_>>()
        })
        .collect();
    bits.push(learned.residual.to_bits());
    bits
}

/// Advances to the end, counting pieces and checking the progress only grows.
fn run(mut learning: LearningInPieces) -> (usize, learn::Learned) {
    let mut pieces = 1;
    let mut progress = learning.progress();
    while !learning.advance() {
        pieces += 1;
        assert!(learning.progress() >= progress, "progress went back");
        progress = learning.progress();
    }
    assert_eq!(learning.progress(), 1.0);
    (pieces, learning.finish().expect("learns"))
}

#[test]
fn pieces_give_the_learners_results_and_large_problems_take_many() {
    let system = TransformationSystem::default();
    let path = demonstration(1000);
    // (kernels, widths, ridge, at least this many pieces)
    let cases = [
        (10, KernelWidths::Paper, None, 1),
        (200, KernelWidths::Paper, None, 4),
        (1000, KernelWidths::Paper, None, 9),
        (1000, KernelWidths::Paper, Some(learn::DEFAULT_RIDGE), 9),
        (400, KernelWidths::Local, None, 1),
        (400, KernelWidths::Local, Some(learn::DEFAULT_RIDGE), 1),
    ];
    for (k, widths, ridge, at_least) in cases {
        let paper = Dmp::paper(k).expect("dmp");
        let dmp = Dmp::with_widths(
            k,
            paper.alpha_x,
            KernelSpacing::Logarithmic,
            widths,
            &system,
        )
        .expect("dmp with widths");
        let what = format!("K = {k}, {widths:?} widths, ridge {ridge:?}");
        let (learning, whole) = match ridge {
            None => (
                LearningInPieces::dmp_reference(&system, &dmp, &path),
                learn::reference_dmp(&system, &dmp, &path),
            ),
            Some(r) => (
                LearningInPieces::dmp_ridge(&system, &dmp, &path, r),
                learn::ridge_dmp(&system, &dmp, &path, r),
            ),
        };
        let (pieces, staged) = run(learning.expect("starts"));
        assert!(pieces >= at_least, "{what}: {pieces} pieces");
        assert_eq!(bits(&staged), bits(&whole.expect("learns")), "{what}");
    }
}

#[test]
fn the_smps_pieces_give_its_learners_results_and_a_long_step_grid_takes_many() {
    // The paper's SMP on the script's grid, and saddles fitted to a 100 s run learned on its
    // step grid (10 001 samples, the app's learning with designed timing).
    let short = TransformationSystem::default();
    let long = TransformationSystem {
        steps: 10_000,
        ..short
    };
    let path = demonstration(1000);
    let fitted = Smp::paper(100)
        .expect("smp")
        .designed(&DwellRequest::Auto, &long)
        .expect("1 s a saddle can be designed");
    let grid = learn::step_grid(&path, &long).expect("step grid");
    let cases = [
        (
            short,
            Smp::paper(10).expect("smp"),
            &path,
            1,
            "paper, K = 10",
        ),
        (
            short,
            Smp::paper(200).expect("smp"),
            &path,
            2,
            "paper, K = 200",
        ),
        (long, fitted, &grid, 4, "fitted, K = 100, step grid"),
    ];
    for (system, smp, samples, at_least, what) in cases {
        let seed = 5;
        let (pieces, staged) =
            run(LearningInPieces::smp_reference(&system, &smp, samples, seed).expect("starts"));
        assert!(pieces >= at_least, "{what}: {pieces} pieces");
        let streamed = learn::reference_smp_run(
            &system,
            &smp,
            samples,
            &mut seeded(seed, Stream::LearningNoise),
        )
        .expect("learns");
        assert_eq!(bits(&staged), bits(&streamed), "{what}");
        let model = Model::Smp(smp.clone())
            .learn_reference(&system, samples, seed)
            .expect("learns");
        assert_eq!(bits(&staged), bits(&model), "{what}");
        // The channel run in one go (its activations stored), then learned from.
        let activations = smp
            .activations(&system, &mut seeded(seed, Stream::LearningNoise))
            .expect("runs");
        let stored = learn::reference_smp(&system, &smp, samples, &activations).expect("learns");
        assert_eq!(bits(&staged), bits(&stored), "{what}");
    }
}

#[test]
fn bad_input_is_an_error_from_the_start_or_at_the_end() {
    let system = TransformationSystem::default();
    let dmp = Dmp::paper(10).expect("dmp");
    let path = Preset::Circle.trajectory();
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            LearningInPieces::dmp_ridge(&system, &dmp, &path, bad),
            Err(Error::InvalidParameter { name: "ridge", .. })
        ));
    }
    let bad_system = TransformationSystem {
        dt_secs: -1.0,
        ..system
    };
    assert!(LearningInPieces::dmp_reference(&bad_system, &dmp, &path).is_err());
    let smp = Smp::paper(10).expect("smp");
    assert!(LearningInPieces::smp_reference(&bad_system, &smp, &path, 0).is_err());
    let mut bad_smp = smp.clone();
    bad_smp.alpha[3] = f64::NAN;
    assert!(LearningInPieces::smp_reference(&system, &bad_smp, &path, 0).is_err());
    // A path far too fast for the step (its accelerations overflow): found when the problem is
    // built, as `reference_dmp` finds it.
    let fast = Trajectory::new(1, vec![0.0, 1e12, -1e12, 1e12], vec![1e12]).expect("path");
    let tiny_steps = TransformationSystem {
        dt_secs: 1e-300,
        ..system
    };
    let staged = LearningInPieces::dmp_reference(&tiny_steps, &dmp, &fast)
        .expect("starts")
        .finish();
    let whole = learn::reference_dmp(&tiny_steps, &dmp, &fast);
    assert!(staged.is_err(), "{staged:?}");
    assert_eq!(format!("{staged:?}"), format!("{whole:?}"));
}
