//! The CLI's path CSV parser, then the library's trajectory validation and a short learn and
//! rollout on whatever it accepts: nothing may panic, and accepted input gives finite numbers.
#![no_main]

use libfuzzer_sys::fuzz_target;
use saddlepath::{Model, ModelKind, Task, Trajectory, TransformationSystem, rollout};
use saddlepath_cli::csv;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(table) = csv::parse(text) else { return };
    let goal = table.rows.last().cloned().unwrap_or_default();
    let Ok(path) = Trajectory::from_rows(&table.rows, goal) else { return };
    let system = TransformationSystem { steps: 50, ..TransformationSystem::default() };
    for kind in [ModelKind::Dmp, ModelKind::Smp] {
        let model = Model::paper(kind, 4).expect("valid model");
        let (Ok(learned), Ok(act)) = (model.learn_reference(&system, &path, 1), model.activations(&system, 1)) else {
            continue;
        };
        assert!(learned.weights.as_flat().iter().all(|w| w.is_finite()), "finite weights");
        if let Ok(r) = rollout(&system, &act, &learned.weights, &Task::reference(&path)) {
            assert!(r.end().iter().all(|v| v.is_finite()), "finite rollout");
        }
    }
});
