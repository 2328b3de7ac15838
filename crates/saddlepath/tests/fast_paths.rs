//! The fast paths against the plain ones: the exact O(K) saddle step against the dense O(K²)
//! product, and the incremental single-weight update against a full rollout.

use rand::{Rng, SeedableRng};
use saddlepath::Resumable;
use saddlepath::StepRule;
use saddlepath::noise::{SeededRng, Stream, seeded};
use saddlepath::{
    LinearRollout, Preset, Smp, Task, Topology, TransformationSystem, Weights, rollout,
};

fn random_smp(rng: &mut SeededRng, kernels: usize, topology: Topology) -> Smp {
    let mut smp = Smp::paper(kernels).expect("paper SMP");
    for i in 0..kernels {
        smp.alpha[i] = rng.random_range(2.0..20.0);
        smp.beta[i] = rng.random_range(0.5..2.0);
        smp.nu[i] = rng.random_range(1.05..3.0);
        smp.epsilon[i] = rng.random_range(0.0..1e-4);
    }
    // A cycle needs at least 3 saddles.
    smp.topology = if kernels < 3 {
        Topology::Chain
    } else {
        topology
    };
    smp.raise_saddle_values();
    smp
}

#[test]
fn fast_product_equals_the_printed_rho_for_random_parameters() {
    let mut rng = SeededRng::seed_from_u64(7);
    for topology in [Topology::Chain, Topology::Cycle] {
        for kernels in [1, 2, 3, 10, 37] {
            let smp = random_smp(&mut rng, kernels, topology);
            let net = saddlepath::internals::network(&smp).expect("valid network");
            let rho = saddlepath::smp::model::rho(&smp);
            let a: Vec<f64> = (0..kernels).map(|_| rng.random_range(0.0..1.0)).collect();
            let (mut fast, mut plain) = (vec![0.0; kernels], vec![0.0; kernels]);
            net.product_fast(&a, &mut fast);
            saddlepath::smp::model::rho_times(&rho, &a, &mut plain);
            for i in 0..kernels {
                let scale = plain[i].abs().max(1.0);
                assert!(
                    (fast[i] - plain[i]).abs() <= 1e-12 * scale,
                    "{topology:?} K={kernels} row {i}: {} vs {}",
                    fast[i],
                    plain[i]
                );
            }
        }
    }
}

#[test]
fn fast_and_dense_channels_agree_over_a_whole_run() {
    let system = TransformationSystem::default();
    let mut rng = SeededRng::seed_from_u64(11);
    for topology in [Topology::Chain, Topology::Cycle] {
        let smp = random_smp(&mut rng, 12, topology);
        let fast = smp
            .activations_with(
                &system,
                &mut seeded(3, Stream::RolloutNoise),
                StepRule::Fast,
            )
            .expect("fast");
        let dense = smp
            .activations_with(
                &system,
                &mut seeded(3, Stream::RolloutNoise),
                StepRule::Definition,
            )
            .expect("dense");
        for i in 0..12 {
            for (k, (f, d)) in fast.kernel(i).iter().zip(dense.kernel(i)).enumerate() {
                assert!(
                    (f - d).abs() <= 1e-12,
                    "{topology:?} kernel {i} step {k}: {f} vs {d}"
                );
            }
        }
    }
}

#[test]
fn incremental_updates_equal_a_full_rollout() {
    let system = TransformationSystem::default();
    let path = Preset::Heart.trajectory();
    let task = Task::reference(&path);
    let mut rng = SeededRng::seed_from_u64(5);
    for model in [saddlepath::ModelKind::Dmp, saddlepath::ModelKind::Smp] {
        let m = saddlepath::Model::paper(model, 10).expect("model");
        let act = m.activations(&system, 1).expect("activations");
        let start = Weights::random_uniform(2, 10, (-5.0, 5.0), &mut rng).expect("weights");
        let mut live =
            LinearRollout::new(system, act.clone(), start, task.clone()).expect("linear");
        for _ in 0..200 {
            let (d, i) = (rng.random_range(0..2), rng.random_range(0..10));
            live.set_weight(d, i, rng.random_range(-50.0..50.0))
                .expect("update");
        }
        let full = rollout(&system, &act, live.weights(), &task).expect("full rollout");
        for d in 0..2 {
            for (name, a, b) in [
                ("position", live.rollout().position(d), full.position(d)),
                ("velocity", live.rollout().velocity(d), full.velocity(d)),
                (
                    "acceleration",
                    live.rollout().acceleration(d),
                    full.acceleration(d),
                ),
                ("forcing", live.rollout().forcing(d), full.forcing(d)),
            ] {
                let scale = b.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                for (k, (x, y)) in a.iter().zip(b).enumerate() {
                    assert!(
                        (x - y).abs() <= 1e-12 * scale,
                        "{model} {name} d={d} step {k}: {x} vs {y}"
                    );
                }
            }
        }
    }
}

#[test]
fn a_new_task_on_the_unit_responses_is_the_linear_rollout_built_for_it() {
    let system = TransformationSystem::default();
    let (circle, heart) = (Preset::Circle.trajectory(), Preset::Heart.trajectory());
    let mut rng = SeededRng::seed_from_u64(8);
    for model in [saddlepath::ModelKind::Dmp, saddlepath::ModelKind::Smp] {
        let m = saddlepath::Model::paper(model, 12).expect("model");
        let act = m.activations(&system, 2).expect("activations");
        let first = Weights::random_uniform(2, 12, (-5.0, 5.0), &mut rng).expect("weights");
        let second = Weights::random_uniform(2, 12, (-5.0, 5.0), &mut rng).expect("weights");
        let mut moved = LinearRollout::new(system, act.clone(), first, Task::reference(&circle))
            .expect("linear");
        let task = Task::reference(&heart);
        moved
            .set_task_and_weights(task.clone(), second.clone())
            .expect("new task");
        let built = LinearRollout::new(system, act.clone(), second, task.clone()).expect("linear");
        assert_eq!(moved.rollout(), built.rollout(), "{model}: the rollout");
        assert_eq!(moved.task(), &task, "{model}: the task");
        for i in 0..12 {
            assert_eq!(moved.unit_position(i), built.unit_position(i), "{model}");
        }
        // A single-weight edit after it moves both alike.
        let mut built = built;
        moved.set_weight(1, 4, 7.5).expect("edit");
        built.set_weight(1, 4, 7.5).expect("edit");
        assert_eq!(moved.rollout(), built.rollout(), "{model}: after an edit");
        // A task of another dimension is refused and changes nothing.
        let before = moved.rollout().clone();
        let line = Task {
            start: vec![0.0],
            start_velocity: vec![0.0],
            goal: vec![1.0],
        };
        assert!(
            moved
                .set_task_and_weights(line, moved.weights().clone())
                .is_err()
        );
        assert_eq!(moved.rollout(), &before, "{model}: unchanged");
    }
}

#[test]
fn an_update_that_would_diverge_changes_nothing() {
    let system = TransformationSystem::default();
    let path = Preset::Circle.trajectory();
    let act = saddlepath::Model::paper(saddlepath::ModelKind::Smp, 10)
        .expect("model")
        .activations(&system, 1)
        .expect("act");
    let mut live = LinearRollout::new(
        system,
        act,
        Weights::zeros(2, 10).expect("zeros"),
        Task::reference(&path),
    )
    .expect("linear");
    let before = live.rollout().clone();
    assert!(
        live.set_weight(0, 3, 1e300).is_err(),
        "a weight of 1e300 is refused"
    );
    assert!(live.set_weight(0, 3, f64::NAN).is_err(), "NaN is refused");
    assert!(
        live.set_weight(5, 3, 1.0).is_err(),
        "dimension out of range"
    );
    assert_eq!(live.rollout(), &before, "the rollout is unchanged");
    assert_eq!(live.weights().get(0, 3), 0.0, "the weight is unchanged");
}

#[test]
fn a_linear_rollout_built_in_pieces_has_each_kernels_own_unit_response() {
    // 20 000 steps: 13 kernels' worth of work a piece, so 12 kernels (the integrator's groups
    // of four) and four pieces for 37 kernels, the last one short.
    let system = TransformationSystem {
        steps: 20_000,
        ..TransformationSystem::default()
    };
    let kernels = 37;
    let act = saddlepath::Model::paper(saddlepath::ModelKind::Dmp, kernels)
        .expect("model")
        .activations(&system, 1)
        .expect("activations");
    let path = Preset::Circle.trajectory();
    let mut rng = SeededRng::seed_from_u64(9);
    let weights = Weights::random_uniform(2, kernels, (-5.0, 5.0), &mut rng).expect("weights");
    let task = Task::reference(&path);
    let mut build = saddlepath::linear::LinearRolloutInPieces::start(
        system,
        act.clone(),
        weights.clone(),
        task.clone(),
    )
    .expect("starts");
    let (mut pieces, mut progress) = (0, 0.0);
    while !build.advance() {
        pieces += 1;
        assert!(build.progress() > progress, "progress moves on");
        progress = build.progress();
    }
    assert_eq!(pieces + 1, 4, "four pieces");
    assert_eq!(build.progress(), 1.0);
    let built = build.finish().expect("built");
    let full = rollout(&system, &act, &weights, &task).expect("rollout");
    assert_eq!(built.rollout(), &full, "the weights' rollout");
    // G_i is the one-dimensional rollout of weight 1 on kernel i from rest at 0, goal 0.
    let at_rest = Task {
        start: vec![0.0],
        start_velocity: vec![0.0],
        goal: vec![0.0],
    };
    for i in 0..kernels {
        let mut one = Weights::zeros(1, kernels).expect("zeros");
        one.set(0, i, 1.0).expect("set");
        let own = rollout(&system, &act, &one, &at_rest).expect("unit rollout");
        assert_eq!(built.unit_position(i), own.position(0), "kernel {i}");
    }
}

#[test]
fn the_dominant_kernels_in_one_pass_are_each_steps_own() {
    let system = TransformationSystem::default();
    for (kind, kernels) in [
        (saddlepath::ModelKind::Smp, 10),
        (saddlepath::ModelKind::Dmp, 37),
    ] {
        let act = saddlepath::Model::paper(kind, kernels)
            .expect("model")
            .activations(&system, 2)
            .expect("activations");
        let each: Vec<usize> = (0..act.steps()).map(|k| act.dominant(k)).collect();
        assert_eq!(act.dominant_all(), each, "{kind}");
    }
    // Ties go to the first kernel.
    let act = saddlepath::Activations::from_kernel_major(
        3,
        3,
        vec![1.0, 0.0, 0.0, 1.0, 2.0, 0.0, 0.5, 2.0, 0.0],
    )
    .expect("valid");
    let each: Vec<usize> = (0..3).map(|k| act.dominant(k)).collect();
    assert_eq!(each, vec![0, 1, 0]);
    assert_eq!(act.dominant_all(), each);
}

#[test]
fn an_smps_activations_in_pieces_are_the_one_go_run() {
    // 100 saddles over 10 000 steps: a million saddle-steps, several pieces; and a few saddles
    // (a vector kernel's run where there is one, done when the build starts).
    let system = TransformationSystem {
        steps: 10_000,
        ..TransformationSystem::default()
    };
    let mut rng = SeededRng::seed_from_u64(13);
    for (kernels, topology) in [
        (100, Topology::Chain),
        (60, Topology::Cycle),
        (8, Topology::Chain),
    ] {
        let smp = random_smp(&mut rng, kernels, topology);
        let mut build = saddlepath::smp::ActivationsInPieces::start(
            &smp,
            &system,
            &mut seeded(4, Stream::RolloutNoise),
        )
        .expect("starts");
        let mut pieces = 1;
        while !build.advance() {
            pieces += 1;
        }
        if kernels > 16 {
            assert!(
                pieces >= kernels * system.steps / (1 << 18),
                "K = {kernels}: {pieces}"
            );
        }
        let one_go = smp
            .activations(&system, &mut seeded(4, Stream::RolloutNoise))
            .expect("runs");
        assert_eq!(build.finish().expect("done"), one_go, "K = {kernels}");
    }
}
