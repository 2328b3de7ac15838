//! Why a drag is fast at K = 50 and 1000 steps: it never re-simulates. Every drag frame keeps both
//! models' activations and unit responses (the same buffers, not rebuilt copies) and updates the
//! rollout through `LinearRollout::set_weight`, and the result is still the full rollout.
//!
//! The time an update takes is a benchmark, not a test: `saddlepath bench --case drag_update`.

#![cfg(not(target_arch = "wasm32"))]

use saddlepath::ModelKind;
use saddlepath_app::command::Command;
use saddlepath_app::session::Session;

/// Where each model's cached simulation lives: its activations and its first unit response.
/// A rebuild makes new buffers while the old ones still exist, so they cannot share an address.
fn buffers(s: &Session) -> [*const f64; 4] {
    let d = s.derived();
    [
        d.dmp.activations().kernel(0).as_ptr(),
        d.dmp.linear.unit_position(0).as_ptr(),
        d.smp.activations().kernel(0).as_ptr(),
        d.smp.linear.unit_position(0).as_ptr(),
    ]
}

#[test]
fn a_drag_at_k50_does_not_resimulate() {
    let mut s = Session::with_default_document().expect("default");
    let before_k = buffers(&s);
    let mut p = s.document().params.clone();
    p.model.kernels = 50;
    s.apply(Command::SetParams(p), None).expect("K = 50");
    assert_eq!(s.document().params.model.system.steps, 1000, "1000 steps");
    let cached = buffers(&s);
    for (i, (old, new)) in before_k.iter().zip(&cached).enumerate() {
        assert_ne!(
            old, new,
            "buffer {i}: a parameter change rebuilds (the probe sees rebuilds)"
        );
    }

    let dmp_weights = s.document().dmp_weights.clone();
    let revision = s.revision();
    let moves: u32 = 200;
    for i in 0..moves {
        let point = [0.001 * f64::from(i + 1), 0.3];
        s.apply(
            Command::SetHandle {
                model: ModelKind::Smp,
                kernel: 20,
                point,
            },
            Some(1),
        )
        .expect("drag");
        assert_eq!(
            buffers(&s),
            cached,
            "drag frame {i}: activations and unit responses kept, nothing re-simulated"
        );
    }
    assert_eq!(
        s.revision(),
        revision + u64::from(moves),
        "every frame moved the weight"
    );
    assert_eq!(
        s.document().dmp_weights,
        dmp_weights,
        "the DMP is untouched"
    );

    let fresh = saddlepath_app::rebuild::build(s.document()).expect("a full rebuild");
    let (a, b) = (s.derived().smp.linear.rollout(), fresh.smp.linear.rollout());
    for d in 0..2 {
        for (x, y) in a.position(d).iter().zip(b.position(d)) {
            assert!((x - y).abs() < 1e-9, "incremental {x} vs full {y}");
        }
    }
    assert!(
        (s.derived().smp.cost.total - fresh.smp.cost.total).abs() < 1e-6,
        "the same cost as a full rebuild"
    );
}
