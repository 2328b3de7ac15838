//! The library's pose CSV parser, then a short pose learning and rollout on whatever it accepts:
//! nothing may panic, and accepted input gives unit quaternions and finite numbers.
#![no_main]

use libfuzzer_sys::fuzz_target;
use saddlepath::pose::{self, PoseTask, quat};
use saddlepath::{LearningGrid, Model, ModelKind, TransformationSystem};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(parsed) = pose::csv::parse(text) else { return };
    for p in &parsed.poses {
        assert!((quat::norm(p.orientation) - 1.0).abs() < 1e-12, "normalised");
    }
    let Ok(demo) = parsed.trajectory() else { return };
    let system = TransformationSystem { steps: 50, ..TransformationSystem::default() };
    let task = PoseTask::demonstrated(&demo);
    for kind in [ModelKind::Dmp, ModelKind::Smp] {
        let model = Model::paper(kind, 4).expect("valid model");
        let Ok(act) = model.activations(&system, 1) else { continue };
        let learned = [
            pose::learn_reference(&system, &model, &demo, LearningGrid::Script, 1),
            pose::learn_rollout_fit(&system, &act, &task, &demo),
        ];
        for learned in learned.into_iter().flatten() {
            assert!(learned.weights.as_flat().iter().all(|w| w.is_finite()), "finite weights");
            if let Ok(r) = pose::rollout(&system, &act, &learned.weights, &task) {
                let end = r.end();
                assert!(end.position.is_finite() && end.orientation.is_finite(), "finite rollout");
            }
        }
    }
});
