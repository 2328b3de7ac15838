//! Poses (`docs/reference.md` §9): accuracy on a held-out demonstration, |q| after 10⁵ steps, the
//! runner against the batch rollout, equivariance under a global rotation, holds at keyframes.

use glam::{DQuat, DVec3};
use saddlepath::pose::{
    self, Pose, PoseRunner, PoseTask, PoseTrajectory, learn_reference, learn_rollout_fit, quat,
};
use saddlepath::{
    Input, LearningGrid, Model, ModelKind, ModelParams, TransformationSystem, Weights,
};

/// A smooth 3-D move with a quarter turn about z, 1001 samples (no preset has this shape): a
/// minimum-jerk progress along a bent path about 0.5 long, turning about the space z axis from
/// a tilted start.
fn quarter_turn() -> PoseTrajectory {
    let n = 1001;
    let tilt = quat::from_rotation_vector(DVec3::new(0.3, -0.2, 0.0));
    let poses = (0..n)
        .map(|j| {
            let u = j as f64 / (n - 1) as f64;
            let s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
            let position = DVec3::new(
                0.35 * s,
                0.15 * (std::f64::consts::PI * s).sin(),
                0.2 * s * s,
            );
            let turn =
                quat::from_rotation_vector(DVec3::new(0.0, 0.0, 0.5 * std::f64::consts::PI * s));
            Pose {
                position,
                orientation: quat::mul(turn, tilt),
            }
        })
        .collect();
    PoseTrajectory::uniform(poses).expect("valid")
}

fn params(kernels: usize) -> ModelParams {
    ModelParams::paper(kernels).with_defaults()
}

fn fitted(kind: ModelKind, kernels: usize, demo: &PoseTrajectory) -> (Weights, pose::PoseRollout) {
    let p = params(kernels);
    let model = p.model(kind).expect("valid");
    let activations = model.activations(&p.system, p.seed).expect("runs");
    let task = PoseTask::demonstrated(demo);
    let learned = learn_rollout_fit(&p.system, &activations, &task, demo).expect("learns");
    let run = pose::rollout(&p.system, &activations, &learned.weights, &task).expect("rolls out");
    (learned.weights, run)
}

#[test]
fn both_models_follow_a_held_out_quarter_turn_within_1e_3_at_k_50() {
    let demo = quarter_turn();
    assert!((demo.size() - 0.5).abs() < 0.1, "size {}", demo.size());
    for kind in [ModelKind::Dmp, ModelKind::Smp] {
        let (_, run) = fitted(kind, 50, &demo);
        let a = pose::accuracy(&run, &demo);
        eprintln!("{kind}: {a:?}");
        assert!(a.position_relative <= 1e-3, "{kind}: position {a:?}");
        assert!(a.orientation_rad <= 1e-3, "{kind}: orientation {a:?}");
    }
}

#[test]
fn the_reference_learner_learns_the_orientation_too() {
    let demo = quarter_turn();
    for kind in [ModelKind::Dmp, ModelKind::Smp] {
        let p = params(50);
        let model = p.model(kind).expect("valid");
        let learned =
            learn_reference(&p.system, &model, &demo, LearningGrid::Steps, p.seed).expect("learns");
        let activations = model.activations(&p.system, p.seed).expect("runs");
        let task = PoseTask::demonstrated(&demo);
        let run = pose::rollout(&p.system, &activations, &learned.weights, &task).expect("runs");
        let a = pose::accuracy(&run, &demo);
        let unforced = pose::rollout(
            &p.system,
            &activations,
            &Weights::zeros(6, 50).expect("valid"),
            &task,
        )
        .expect("runs");
        let b = pose::accuracy(&unforced, &demo);
        eprintln!("{kind} reference: {a:?}, unforced {b:?}");
        assert!(
            a.orientation_rad < 0.2 * b.orientation_rad,
            "{kind}: {a:?} vs {b:?}"
        );
        assert!(
            a.position_relative < 0.2 * b.position_relative,
            "{kind}: {a:?} vs {b:?}"
        );
        let c = pose::cost(&run, &demo).expect("cost");
        let d = pose::cost(&unforced, &demo).expect("cost");
        assert!(
            c.orientation < d.orientation && c.total < d.total,
            "{c:?} vs {d:?}"
        );
    }
}

#[test]
fn the_quaternion_stays_unit_to_1e_12_after_1e5_steps() {
    let system = TransformationSystem::new(4.0, 1.0, 1.0, 0.001, 100_000).expect("valid");
    let p = ModelParams {
        system,
        ..ModelParams::paper(10)
    };
    let model = p.model(ModelKind::Dmp).expect("valid");
    let mut weights = Weights::zeros(6, 10).expect("valid");
    for i in 0..10 {
        for d in 3..6 {
            weights
                .set(d, i, 40.0 * ((i + d) as f64).sin())
                .expect("finite");
        }
    }
    let task = PoseTask {
        start: Pose::at(DVec3::ZERO),
        start_velocity: DVec3::ZERO,
        start_angular_velocity: DVec3::new(3.0, -2.0, 5.0),
        goal: Pose {
            position: DVec3::X,
            orientation: quat::from_rotation_vector(DVec3::new(2.0, 1.0, -0.5)),
        },
    };
    let activations = model.activations(&system, 1).expect("runs");
    let run = pose::rollout(&system, &activations, &weights, &task).expect("runs");
    let worst = run
        .orientations()
        .iter()
        .map(|q| (quat::norm(*q) - 1.0).abs())
        .fold(0.0, f64::max);
    eprintln!("largest | |q| - 1 | over 1e5 steps: {worst:e}");
    assert!(worst <= 1e-12, "{worst:e}");
    let turned: f64 = run
        .angular_velocities()
        .iter()
        .map(|w| w.length())
        .sum::<f64>()
        * 0.001;
    assert!(turned > 10.0, "it really turns: {turned} rad");
}

#[test]
fn the_runner_gives_the_batch_rollout_bit_for_bit() {
    let demo = quarter_turn();
    for kind in [ModelKind::Dmp, ModelKind::Smp] {
        let p = params(20);
        let model = p.model(kind).expect("valid");
        let (weights, run) = fitted(kind, 20, &demo);
        let task = PoseTask::demonstrated(&demo);
        let mut runner =
            PoseRunner::new(&model, &weights, &task, &p.system, p.seed).expect("valid");
        for k in 1..=p.system.steps {
            runner.step(p.system.dt_secs, &Input::NONE).expect("steps");
            let (got, want) = (runner.pose(), run.pose(k));
            assert_eq!(
                got.position.to_array().map(f64::to_bits),
                want.position.to_array().map(f64::to_bits),
                "{kind} step {k}"
            );
            assert_eq!(
                got.orientation.to_array().map(f64::to_bits),
                want.orientation.to_array().map(f64::to_bits),
                "{kind} step {k}"
            );
            assert_eq!(
                runner.angular_velocity().to_array().map(f64::to_bits),
                run.angular_velocities()[k].to_array().map(f64::to_bits)
            );
        }
        runner.reset();
        assert_eq!(runner.pose(), task.start);
    }
}

fn rotate_rows(weights: &Weights, r: DQuat) -> Weights {
    let k = weights.kernels();
    let mut out = weights.clone();
    for i in 0..k {
        for block in [0, 3] {
            let v = DVec3::new(
                weights.get(block, i),
                weights.get(block + 1, i),
                weights.get(block + 2, i),
            );
            let turned = quat::rotate(r, v);
            for c in 0..3 {
                out.set(block + c, i, turned[c]).expect("finite");
            }
        }
    }
    out
}

#[test]
fn learning_and_rollout_are_equivariant_under_a_global_rotation() {
    let demo = quarter_turn();
    let r = quat::from_rotation_vector(DVec3::new(0.7, -1.2, 0.4));
    let turned_demo = demo.rotated(r).expect("unit");
    for kind in [ModelKind::Dmp, ModelKind::Smp] {
        let (w, run) = fitted(kind, 30, &demo);
        let (w_turned, run_turned) = fitted(kind, 30, &turned_demo);
        let expected = rotate_rows(&w, r);
        let scale = w.as_flat().iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for (a, b) in w_turned.as_flat().iter().zip(expected.as_flat()) {
            assert!((a - b).abs() <= 1e-9 * scale, "{kind}: weight {a} vs {b}");
        }
        for k in 0..=run.steps() {
            let want = run.pose(k).rotated(r);
            let got = run_turned.pose(k);
            assert!(
                (got.position - want.position).length() <= 1e-10,
                "{kind} step {k}"
            );
            assert!(
                quat::angle_between(got.orientation, want.orientation) <= 1e-10,
                "{kind} step {k}"
            );
        }
        // The reference learner too.
        let p = params(30);
        let model = p.model(kind).expect("valid");
        let a = learn_reference(&p.system, &model, &demo, LearningGrid::Script, p.seed)
            .expect("learns");
        let b = learn_reference(
            &p.system,
            &model,
            &turned_demo,
            LearningGrid::Script,
            p.seed,
        )
        .expect("learns");
        let expected = rotate_rows(&a.weights, r);
        let scale = a
            .weights
            .as_flat()
            .iter()
            .fold(0.0_f64, |m, v| m.max(v.abs()));
        for (x, y) in b.weights.as_flat().iter().zip(expected.as_flat()) {
            assert!(
                (x - y).abs() <= 1e-8 * scale,
                "{kind} reference: {x} vs {y}"
            );
        }
    }
}

#[test]
fn a_held_saddle_parks_at_its_keyframe_pose() {
    let demo = quarter_turn();
    let p = params(8);
    let model = p.model(ModelKind::Smp).expect("valid");
    let Model::Smp(smp) = &model else {
        unreachable!()
    };
    let (weights, _) = fitted(ModelKind::Smp, 8, &demo);
    let task = PoseTask::demonstrated(&demo);
    let mut runner = PoseRunner::new(&model, &weights, &task, &p.system, p.seed).expect("valid");
    let saddle = 3;
    // Run until the saddle is active, then hold it for long enough to settle.
    while runner.position_runner().active() != saddle {
        runner.step(p.system.dt_secs, &Input::NONE).expect("steps");
    }
    for _ in 0..3000 {
        runner
            .step(p.system.dt_secs, &Input::hold(saddle))
            .expect("steps");
    }
    let a = runner.position_runner().activations()[saddle];
    assert!(a > 0.95 * smp.beta[saddle], "held near its magnitude: {a}");
    let key = pose::keyframe(&p.system, &weights, &task.goal, saddle, a).expect("valid");
    let here = runner.pose();
    // The keyframe leaves out the other saddles' small activations: close, not exact.
    assert!(
        (here.position - key.position).length() < 2e-3 * demo.size(),
        "{here:?} vs {key:?}"
    );
    assert!(
        quat::angle_between(here.orientation, key.orientation) < 5e-3,
        "{here:?} vs {key:?}"
    );
    // With every activation, the balance of eq. (1)'s spring and the forcing is where it parks.
    let phi = runner.position_runner().activations();
    let stiffness = p.system.alpha_y * p.system.beta_y;
    let sum = |d: usize| (0..8).map(|i| weights.get(d, i) * phi[i]).sum::<f64>() / stiffness;
    let position = task.goal.position + DVec3::new(sum(0), sum(1), sum(2));
    let orientation = quat::mul(
        quat::from_rotation_vector(DVec3::new(sum(3), sum(4), sum(5))),
        task.goal.orientation,
    );
    assert!(
        (here.position - position).length() < 1e-9,
        "{here:?} vs {position:?}"
    );
    assert!(
        quat::angle_between(here.orientation, orientation) < 1e-9,
        "{here:?} vs {orientation:?}"
    );
    assert!(runner.angular_velocity().length() < 1e-9, "at rest");
}

/// A turn whose axis moves: a half turn about x while turning a quarter about z.
fn moving_axis() -> PoseTrajectory {
    let n = 1001;
    let poses = (0..n)
        .map(|j| {
            let u = j as f64 / (n - 1) as f64;
            let s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
            let position = DVec3::new(0.4 * s, 0.1 * (std::f64::consts::PI * s).sin(), 0.0);
            let a =
                quat::from_rotation_vector(DVec3::new(0.5 * std::f64::consts::PI * s, 0.0, 0.0));
            let b =
                quat::from_rotation_vector(DVec3::new(0.0, 0.0, 0.5 * std::f64::consts::PI * s));
            Pose {
                position,
                orientation: quat::mul(b, a),
            }
        })
        .collect();
    PoseTrajectory::uniform(poses).expect("valid")
}

#[test]
fn a_turn_whose_axis_moves_is_learned_within_1e_3_too() {
    let demo = moving_axis();
    for kind in [ModelKind::Dmp, ModelKind::Smp] {
        let (_, run) = fitted(kind, 50, &demo);
        let a = pose::accuracy(&run, &demo);
        eprintln!("moving axis {kind}: {a:?}");
        // Without the spring's correction (ẽ − e) this was 0.137 rad for both.
        assert!(a.position_relative <= 1e-3, "{kind}: position {a:?}");
        assert!(a.orientation_rad <= 1e-3, "{kind}: orientation {a:?}");
    }
}

#[test]
fn a_demonstration_at_a_varying_pace_is_learned_at_that_pace() {
    // The quarter turn recorded with samples bunched in time: the same motion at the same
    // times, so the learned rollouts agree with the constant-pace recording's.
    let uniform = quarter_turn();
    let m = 700;
    let times: Vec<f64> = (0..m)
        .map(|j| {
            let u = j as f64 / (m - 1) as f64;
            10.0 * (u + 0.08 * (2.0 * std::f64::consts::PI * u).sin())
        })
        .collect();
    // `uniform` is at times 0..=1000 (one a sample).
    let poses = times.iter().map(|t| uniform.sample(t * 100.0)).collect();
    let varying = PoseTrajectory::new(times, poses).expect("valid");
    for kind in [ModelKind::Dmp, ModelKind::Smp] {
        let (_, a) = fitted(kind, 50, &uniform);
        let (_, b) = fitted(kind, 50, &varying);
        for k in 0..=a.steps() {
            let (p, q) = (a.pose(k), b.pose(k));
            assert!((p.position - q.position).length() < 1e-4, "{kind} step {k}");
            assert!(
                quat::angle_between(p.orientation, q.orientation) < 1e-3,
                "{kind} step {k}"
            );
        }
    }
    // Times that do not increase are refused.
    let two = vec![Pose::at(DVec3::ZERO), Pose::at(DVec3::X)];
    assert!(PoseTrajectory::new(vec![1.0, 1.0], two.clone()).is_err());
    assert!(PoseTrajectory::new(vec![0.0, f64::NAN], two).is_err());
}

#[test]
fn a_hold_in_the_runner_is_the_batch_hold_bit_for_bit() {
    use saddlepath::Hold;
    use saddlepath::noise::{Stream, seeded};
    let demo = quarter_turn();
    let p = params(10);
    let model = p.model(ModelKind::Smp).expect("valid");
    let Model::Smp(smp) = &model else {
        unreachable!()
    };
    let (weights, _) = fitted(ModelKind::Smp, 10, &demo);
    let hold = Hold {
        saddle: 4,
        from_s: 4.5,
        until_s: 7.0,
    };
    let activations = smp
        .activations_with_holds(
            &p.system,
            &mut seeded(p.seed, Stream::RolloutNoise),
            &[hold],
        )
        .expect("runs");
    let task = PoseTask::demonstrated(&demo);
    let batch = pose::rollout(&p.system, &activations, &weights, &task).expect("runs");
    let mut runner = PoseRunner::new(&model, &weights, &task, &p.system, p.seed).expect("valid");
    for k in 0..p.system.steps {
        let t = k as f64 * p.system.dt_secs;
        let input = if hold.covers(t) {
            Input::hold(4)
        } else {
            Input::NONE
        };
        runner.step(p.system.dt_secs, &input).expect("steps");
        let (got, want) = (runner.pose(), batch.pose(k + 1));
        assert_eq!(
            bits(got.orientation.to_array()),
            bits(want.orientation.to_array()),
            "step {k}"
        );
        assert_eq!(
            bits(got.position.to_array()),
            bits(want.position.to_array()),
            "step {k}"
        );
    }
}

fn bits<const N: usize>(v: [f64; N]) -> [u64; N] {
    v.map(f64::to_bits)
}
