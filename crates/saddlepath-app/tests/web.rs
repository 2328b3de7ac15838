//! The app's document logic in the browser: commands, undo, JSON round trip, links, and the
//! drag's incremental update against a full rollout. Run with
//! `cargo test -p saddlepath-app --target wasm32-unknown-unknown` (headless Chromium).

#![cfg(target_arch = "wasm32")]

use saddlepath::{ModelKind, Preset, Task, rollout};
use saddlepath_app::command::Command;
use saddlepath_app::document::{Document, PathSource};
use saddlepath_app::export::{document_from_fragment, share_fragment};
use saddlepath_app::session::Session;
use wasm_bindgen_test::{wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_browser);

fn session() -> Session {
    Session::with_default_document().expect("default document")
}

#[wasm_bindgen_test]
fn commands_apply_and_undo() {
    let mut s = session();
    let before = s.document().clone();
    s.apply(Command::LoadPreset(Preset::Heart), None)
        .expect("preset");
    assert_eq!(
        s.document().source,
        PathSource::Preset(Preset::Heart),
        "heart"
    );
    assert!(s.undo(), "undo");
    assert_eq!(s.document(), &before, "undo restores");
    let mut p = before.params.clone();
    p.model.kernels = saddlepath_app::document::MAX_KERNELS + 1;
    assert!(
        s.apply(Command::SetParams(p), None).is_err(),
        "K out of range refused"
    );
    assert_eq!(s.document(), &before, "nothing changed");
}

#[wasm_bindgen_test]
fn json_and_links_restore_exactly() {
    let mut s = session();
    let point = [0.1 + 0.2, -1.0 / 3.0];
    s.apply(
        Command::SetHandle {
            model: ModelKind::Smp,
            kernel: 5,
            point,
        },
        Some(1),
    )
    .expect("drag");
    let doc = s.document().clone();
    let json = doc.to_json().expect("json");
    assert_eq!(
        Document::from_json(&json).expect("reads"),
        doc,
        "JSON round trip"
    );
    let link = share_fragment(&doc).expect("link");
    assert_eq!(
        document_from_fragment(&link).expect("decodes"),
        Some(doc),
        "link round trip"
    );
    assert!(
        Document::from_json("{\"version\": 99}").is_err(),
        "newer version refused"
    );
}

#[wasm_bindgen_test]
fn a_drag_updates_incrementally_like_a_full_rollout() {
    let mut s = session();
    let builds = s.build_counts();
    for i in 0..20 {
        let point = [0.02 * f64::from(i), 0.4];
        s.apply(
            Command::SetHandle {
                model: ModelKind::Smp,
                kernel: 3,
                point,
            },
            Some(9),
        )
        .expect("drag");
    }
    // Speed is the browser benchmark's to measure; here: the drag built nothing.
    assert_eq!(
        s.build_counts(),
        builds,
        "a drag builds no model and no activations"
    );
    let doc = s.document();
    let fresh = saddlepath_app::rebuild::build(doc).expect("builds");
    let full = rollout(
        &doc.params.model.system,
        fresh.smp.activations(),
        &doc.smp_weights,
        &Task::reference(&doc.trajectory),
    )
    .expect("rolls out");
    let incremental = s.derived().smp.linear.rollout();
    for d in 0..2 {
        for (a, b) in incremental.position(d).iter().zip(full.position(d)) {
            assert!((a - b).abs() < 1e-9, "incremental {a} vs full {b}");
        }
    }
}
