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
