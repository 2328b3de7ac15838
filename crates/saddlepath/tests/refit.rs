//! `learn::Factored`: a batch learning again on a design matrix factored before. A change that
//! leaves the design matrix as it was (the gains, the goal, the path's positions on the same
//! samples) learns in one piece from the factors, with the same bits as learning from
//! scratch; any other change learns from scratch.

use saddlepath::Resumable;
use saddlepath::learn::{self, Factored, LearningInPieces};
use saddlepath::{
    Dmp, DwellRequest, KernelSpacing, KernelWidths, Smp, Trajectory, TransformationSystem,
};

/// A smooth two-dimensional demonstration of `points` samples, bent by `bend`, ending at `goal`.
fn demonstration(points: usize, bend: f64, goal: [f64; 2]) -> Trajectory {
    let mut values = Vec::with_capacity(2 * points);
    for j in 0..points {
        let s = j as f64 / (points - 1) as f64;
        values.push(s * goal[0] + bend * (2.0 * std::f64::consts::PI * s).sin());
        values.push((std::f64::consts::PI * s).sin() + s * goal[1]);
    }
    Trajectory::new(2, values, goal.to_vec()).expect("trajectory")
}

fn bits(learned: &learn::Learned) -> Vec<u64> {
    let mut bits: Vec<u64> = learned
        .weights
        .as_flat()
        .iter()
        .map(|v| v.to_bits())
        .collect();
    bits.push(learned.residual.to_bits());
    bits.push(learned.rank as u64);
    bits
}

/// Runs to the end: the pieces it took and the result with its factors.
fn run(mut learning: LearningInPieces) -> (usize, learn::Learned, Option<Factored>) {
    let mut pieces = 1;
    while !learning.advance() {
        pieces += 1;
    }
    let (learned, factored) = learning.finish_factored().expect("learns");
    (pieces, learned, factored)
}

/// Runs to the end: whether it learned on the factors it was given.
fn reused(mut learning: LearningInPieces) -> bool {
    assert!(!learning.reused(), "not before it has run");
    while !learning.advance() {}
    learning.reused()
}

/// A learner of one problem: the DMP's (with its ridge) or the SMP's (with its seed).
#[derive(Clone)]
enum Learner {
    Dmp(Dmp, Option<f64>),
    Smp(Smp, u64),
}

impl Learner {
    fn start(&self, system: &TransformationSystem, path: &Trajectory) -> LearningInPieces {
        match self {
            Self::Dmp(dmp, None) => LearningInPieces::dmp_reference(system, dmp, path),
            Self::Dmp(dmp, Some(ridge)) => LearningInPieces::dmp_ridge(system, dmp, path, *ridge),
            Self::Smp(smp, seed) => LearningInPieces::smp_reference(system, smp, path, *seed),
        }
        .expect("starts")
    }
}

#[test]
fn new_targets_on_the_same_samples_learn_in_one_piece_with_the_same_bits() {
    let system = TransformationSystem::default();
    let path = demonstration(1000, 0.3, [1.0, 0.5]);
    // The goal moved, the path bent otherwise, the gains changed: the same samples.
    let moved = demonstration(1000, 0.3, [1.4, -0.2]);
    let bent = demonstration(1000, -0.5, [1.0, 0.5]);
    let gains = TransformationSystem {
        alpha_y: 4.5,
        beta_y: 1.5,
        ..system
    };
    let long = TransformationSystem {
        steps: 4000,
        ..system
    };
    let fitted = Smp::paper(100)
        .expect("smp")
        .designed(&DwellRequest::Auto, &long)
        .expect("0.4 s a saddle can be designed");
    let grid = learn::step_grid(&path, &long).expect("grid");
    let grid_moved = learn::step_grid(&moved, &long).expect("grid");
    let local = |k| {
        Dmp::with_widths(
            k,
            Dmp::paper(10).expect("dmp").alpha_x,
            KernelSpacing::Logarithmic,
            KernelWidths::Local,
            &system,
        )
        .expect("dmp")
    };
    let cases = [
        (
            Learner::Dmp(Dmp::paper(100).expect("dmp"), None),
            system,
            &path,
            &moved,
            "DMP K = 100",
        ),
        (
            Learner::Dmp(Dmp::paper(300).expect("dmp"), None),
            gains,
            &path,
            &bent,
            "DMP K = 300",
        ),
        (
            Learner::Dmp(Dmp::paper(200).expect("dmp"), Some(learn::DEFAULT_RIDGE)),
            system,
            &path,
            &moved,
            "DMP K = 200, ridge",
        ),
        (
            // Banded rows, solved by Givens QR.
            Learner::Dmp(local(400), None),
            system,
            &path,
            &moved,
            "DMP K = 400, local widths",
        ),
        (
            Learner::Dmp(local(1000), Some(learn::DEFAULT_RIDGE)),
            gains,
            &path,
            &bent,
            "DMP K = 1000, local widths, ridge",
        ),
        (
            // Its inactive saddles repeat one column.
            Learner::Smp(Smp::paper(100).expect("smp"), 3),
            system,
            &path,
            &bent,
            "paper SMP K = 100",
        ),
        (
            Learner::Smp(fitted, 3),
            long,
            &grid,
            &grid_moved,
            "fitted SMP K = 100, step grid",
        ),
    ];
    for (learner, base, first, second, what) in cases {
        let (_, _, factored) = run(learner.start(&base, first));
        let factored = factored.unwrap_or_else(|| panic!("{what}: factors kept"));
        assert!(factored.bytes() > 0);
        for (system, path, change) in [(gains, second, "gains and path"), (base, second, "path")] {
            let system = TransformationSystem {
                steps: base.steps,
                ..system
            };
            let (again, learned, kept) = run(learner.start(&system, path).reusing(&factored));
            let (_, scratch, _) = run(learner.start(&system, path));
            assert_eq!(again, 1, "{what}, {change}: one piece");
            let kept = kept.unwrap_or_else(|| panic!("{what}, {change}: the factors stay"));
            assert!(kept.shares(&factored), "{what}, {change}: learned on them");
            assert!(reused(learner.start(&system, path).reusing(&factored)));
            assert_eq!(bits(&learned), bits(&scratch), "{what}, {change}");
        }
        // The same problem again: the same result as the first time.
        let (_, first_again, _) = run(learner.start(&base, first).reusing(&factored));
        let (_, first_scratch, _) = run(learner.start(&base, first));
        assert_eq!(bits(&first_again), bits(&first_scratch), "{what}");
    }
}

#[test]
fn another_design_matrix_learns_from_scratch() {
    let system = TransformationSystem::default();
    let path = demonstration(1000, 0.3, [1.0, 0.5]);
    let dmp = Dmp::paper(100).expect("dmp");
    let (_, _, factored) =
        run(LearningInPieces::dmp_reference(&system, &dmp, &path).expect("starts"));
    let factored = factored.expect("factors");
    let slower = TransformationSystem { tau: 1.5, ..system };
    let longer = TransformationSystem {
        steps: 1200,
        ..system
    };
    let fewer = demonstration(900, 0.3, [1.0, 0.5]);
    let other_dmp = Dmp {
        alpha_x: 0.6,
        ..dmp.clone()
    };
    let smp = Smp::paper(100).expect("smp");
    let changes: [(&str, LearningInPieces); 6] = [
        (
            "τ",
            LearningInPieces::dmp_reference(&slower, &dmp, &path).expect("starts"),
        ),
        (
            "steps",
            LearningInPieces::dmp_reference(&longer, &dmp, &path).expect("starts"),
        ),
        (
            "samples",
            LearningInPieces::dmp_reference(&system, &dmp, &fewer).expect("starts"),
        ),
        (
            "α_x",
            LearningInPieces::dmp_reference(&system, &other_dmp, &path).expect("starts"),
        ),
        (
            "ridge",
            LearningInPieces::dmp_ridge(&system, &dmp, &path, 1e-3).expect("starts"),
        ),
        (
            "model",
            LearningInPieces::smp_reference(&system, &smp, &path, 0).expect("starts"),
        ),
    ];
    for (what, learning) in changes {
        let scratch = learning.clone().finish().expect("learns");
        assert!(!reused(learning.clone().reusing(&factored)), "{what}");
        let (pieces, learned, _) = run(learning.reusing(&factored));
        assert!(pieces > 1, "{what}: learned from scratch");
        assert_eq!(bits(&learned), bits(&scratch), "{what}");
    }
    // The SMP's factors are its learning channel's: another seed is another matrix.
    let (_, _, smp_factored) =
        run(LearningInPieces::smp_reference(&system, &smp, &path, 0).expect("starts"));
    let smp_factored = smp_factored.expect("factors");
    let (pieces, _, _) = run(LearningInPieces::smp_reference(&system, &smp, &path, 1)
        .expect("starts")
        .reusing(&smp_factored));
    assert!(pieces > 1, "seed: learned from scratch");
}

#[test]
fn small_dense_problems_keep_no_factors() {
    let system = TransformationSystem::default();
    let path = demonstration(1000, 0.3, [1.0, 0.5]);
    for k in [10, 50] {
        let dmp = Dmp::paper(k).expect("dmp");
        let learning = LearningInPieces::dmp_reference(&system, &dmp, &path).expect("starts");
        let (_, factored) = learning.finish_factored().expect("learns");
        assert!(factored.is_none(), "K = {k}");
    }
}

#[test]
fn targets_that_are_not_finite_are_the_same_error_as_from_scratch() {
    let system = TransformationSystem::default();
    let path = demonstration(1000, 0.3, [1.0, 0.5]);
    let huge = TransformationSystem {
        alpha_y: f64::MAX,
        beta_y: f64::MAX,
        ..system
    };
    let local = Dmp::with_widths(
        400,
        Dmp::paper(10).expect("dmp").alpha_x,
        KernelSpacing::Logarithmic,
        KernelWidths::Local,
        &system,
    )
    .expect("dmp");
    let paper = Dmp::paper(100).expect("dmp");
    for (what, dmp, ridge) in [
        ("paper's widths", &paper, None),
        ("local widths", &local, None),
        ("local widths, ridge", &local, Some(learn::DEFAULT_RIDGE)),
    ] {
        let start = |system: &TransformationSystem| match ridge {
            None => LearningInPieces::dmp_reference(system, dmp, &path),
            Some(ridge) => LearningInPieces::dmp_ridge(system, dmp, &path, ridge),
        };
        let (_, _, factored) = run(start(&system).expect("starts"));
        let factored = factored.expect("factors");
        assert!(!reused(start(&huge).expect("starts").reusing(&factored)));
        let again = start(&huge).expect("starts").reusing(&factored).finish();
        let scratch = start(&huge).expect("starts").finish();
        assert!(again.is_err(), "{what}: {again:?}");
        assert_eq!(format!("{again:?}"), format!("{scratch:?}"), "{what}");
    }
}
