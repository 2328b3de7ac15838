//! The better learner beside the reference one: `rollout_fit` must beat the script's batch least
//! squares on the script's own cost, on every preset and for both models.

use saddlepath::{Model, ModelKind, Preset, Task, TransformationSystem, cost, learn, rollout};

#[test]
fn rollout_fit_beats_the_reference_learner_on_every_preset() {
    let system = TransformationSystem::default();
    for preset in Preset::ALL {
        let path = preset.trajectory();
        let task = Task::reference(&path);
        for kind in [ModelKind::Dmp, ModelKind::Smp] {
            let model = Model::paper(kind, 10).expect("model");
            let act = model.activations(&system, 1).expect("activations");
            let eval = |w: &saddlepath::Weights| {
                cost::script_cost(&rollout(&system, &act, w, &task).expect("rollout"), &path)
                    .expect("cost")
                    .total
            };
            let reference = eval(
                &model
                    .learn_reference(&system, &path, 1)
                    .expect("reference")
                    .weights,
            );
            let fitted = eval(
                &learn::rollout_fit(&system, &act, &task, &path)
                    .expect("fit")
                    .weights,
            );
            println!(
                "{preset:>16} {kind}: reference {reference:10.3}  rollout-fit {fitted:10.3}  ratio {:.3}",
                fitted / reference
            );
            assert!(
                fitted < reference,
                "{preset} {kind}: rollout fit {fitted} is not below the reference {reference}"
            );
        }
    }
}

/// The DMP learned with `params` on `path` (its grid), and its script cost on `path`.
fn learned_dmp(
    params: &saddlepath::ModelParams,
    path: &saddlepath::Trajectory,
) -> (saddlepath::Weights, f64) {
    let system = params.system;
    let dmp = params.model(ModelKind::Dmp).expect("DMP");
    let samples = params.learning_path(path).expect("the grid");
    let weights = dmp
        .learn_reference(&system, &samples, params.seed)
        .expect("learns")
        .weights;
    let act = dmp.activations(&system, params.seed).expect("activations");
    let run = rollout(&system, &act, &weights, &Task::reference(path)).expect("rollout");
    let total = cost::script_cost(&run, path).expect("cost").total;
    (weights, total)
}

#[test]
fn the_dmps_learning_does_not_depend_on_the_smps_timing() {
    use saddlepath::{ModelParams, TimingChoice, Topology};
    let path = Preset::Heart.trajectory();
    for kernels in [10, 100] {
        let base = ModelParams::paper(kernels).with_defaults();
        let (weights, _) = learned_dmp(&base, &path);
        for timing in [
            TimingChoice::Parameters,
            TimingChoice::FitDuration,
            TimingChoice::Uniform(0.5),
            TimingChoice::PerSaddle(vec![0.2; kernels]),
        ] {
            for topology in [Topology::Chain, Topology::Cycle] {
                let mut p = base.clone();
                p.smp.timing = timing.clone();
                p.smp.topology = topology;
                p.smp.nu = 1.4;
                assert_eq!(
                    learned_dmp(&p, &path).0,
                    weights,
                    "K = {kernels}, {timing:?}, {topology:?}"
                );
            }
        }
    }
}

#[test]
fn the_hearts_dmp_at_k_100_and_170_fits_on_the_default_grid() {
    use saddlepath::{LearningGrid, ModelParams};
    let path = Preset::Heart.trajectory();
    for kernels in [100, 170] {
        let params = ModelParams::paper(kernels).with_defaults();
        assert_eq!(params.grid, LearningGrid::Steps, "K = {kernels}");
        let (_, total) = learned_dmp(&params, &path);
        // 170 kernels on the heart's 78 points is underdetermined: the script's grid costs
        // about 10^5 there.
        let mut script = params.clone();
        script.grid = LearningGrid::Script;
        let (_, on_points) = learned_dmp(&script, &path);
        println!(
            "heart DMP K = {kernels}: default grid {total:.1}, the path's points {on_points:.1}"
        );
        assert!(
            (1_000.0..10_000.0).contains(&total),
            "K = {kernels}: cost {total} on the step grid"
        );
        assert!(
            on_points > 50_000.0,
            "K = {kernels}: {on_points} on the points"
        );
    }
}
