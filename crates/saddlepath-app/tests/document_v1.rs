//! Version-1, version-2 and version-3 documents (kept in `tests/fixtures/`) still load, with
//! the same path, parameters and weights, and are written back as the current version.

use saddlepath::{Clamp, KernelSpacing, ModelKind, Preset, Topology};
use saddlepath_app::document::{Document, Learner, Params, PathSource};
use saddlepath_app::format::DOCUMENT_VERSION;
use serde_json::Value;

fn read(name: &str) -> String {
    std::fs::read_to_string(format!(
        "{}/tests/fixtures/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .expect("fixture")
}

fn fixture(name: &str) -> (Document, Value) {
    let text = read(name);
    let raw: Value = serde_json::from_str(&text).expect("JSON");
    assert_eq!(raw["version"], 1, "a version-1 file");
    (Document::from_json(&text).expect("loads"), raw)
}

fn numbers(v: &Value) -> Vec<f64> {
    match v {
        Value::Array(a) => a.iter().flat_map(numbers).collect(),
        other => vec![other.as_f64().expect("a number")],
    }
}

/// The path, goal and weights are the file's numbers, bit for bit.
fn same_numbers(doc: &Document, raw: &Value) {
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(
        bits(doc.trajectory.as_flat()),
        bits(&numbers(&raw["trajectory"]["points"])),
        "points"
    );
    assert_eq!(
        bits(doc.trajectory.goal()),
        bits(&numbers(&raw["trajectory"]["goal"])),
        "goal"
    );
    for (kind, field) in [
        (ModelKind::Dmp, "dmp_weights"),
        (ModelKind::Smp, "smp_weights"),
    ] {
        let w = doc.weights(kind);
        assert_eq!(w.dimensions(), 2, "{field} rows");
        assert_eq!(bits(w.as_flat()), bits(&numbers(&raw[field])), "{field}");
    }
}

/// Written back, a loaded document is the current version and reads back as itself.
fn round_trips(doc: &Document) {
    let text = doc.to_json().expect("writes");
    let raw: Value = serde_json::from_str(&text).expect("JSON");
    assert_eq!(
        raw["version"],
        u64::from(DOCUMENT_VERSION),
        "written as the current version"
    );
    assert_eq!(
        DOCUMENT_VERSION, 4,
        "the current version (4: poses, an optional branch)"
    );
    assert_eq!(
        &Document::from_json(&text).expect("reads back"),
        doc,
        "round trip"
    );
}

#[test]
fn the_default_version_1_document_loads() {
    let (doc, raw) = fixture("v1-default.json");
    assert_eq!(doc.source, PathSource::Preset(Preset::Circle), "source");
    assert_eq!(doc.trajectory, Preset::Circle.trajectory(), "the circle");
    assert_eq!(doc.params, Params::default(), "the default parameters");
    assert!(
        doc.smp_weights.as_flat().iter().any(|w| *w != 0.0),
        "learned weights"
    );
    same_numbers(&doc, &raw);
    round_trips(&doc);
}

#[test]
fn a_version_1_document_with_every_parameter_changed_loads() {
    let (doc, raw) = fixture("v1-heart-custom.json");
    assert_eq!(doc.source, PathSource::Preset(Preset::Heart), "source");
    assert_eq!(
        doc.trajectory.as_flat(),
        Preset::Heart.trajectory().as_flat(),
        "the heart's points"
    );
    assert_eq!(doc.goal(), [0.25, -0.5], "the moved goal");
    let p = &doc.params;
    let s = &p.model.system;
    assert_eq!(p.model.kernels, 12, "K");
    assert_eq!(
        (s.alpha_y, s.beta_y, s.tau, s.dt_secs, s.steps),
        (5.0, 1.25, 1.5, 0.005, 1600),
        "system"
    );
    assert_eq!(
        (p.model.dmp.alpha_x, p.model.dmp.spacing),
        (0.75, KernelSpacing::EqualTime),
        "DMP"
    );
    let m = &p.model.smp;
    assert_eq!(
        (m.alpha, m.beta, m.nu, m.epsilon, m.topology),
        (8.0, 1.5, 1.4, 1e-8, Topology::Cycle),
        "SMP"
    );
    assert_eq!(
        m.clamp,
        Some(Clamp::default()),
        "version 1 always had the script's clamp"
    );
    assert_eq!(p.model.seed, 7, "seed");
    assert_eq!(
        (p.learner, p.stroke_points, p.relearn),
        (Learner::RolloutFit, 80, false),
        "app settings"
    );
    let handle = doc.handle(ModelKind::Smp, 3);
    assert!(
        (handle[0] - 0.4).abs() < 1e-12 && (handle[1] - 0.1).abs() < 1e-12,
        "the moved SMP handle: {handle:?}"
    );
    same_numbers(&doc, &raw);
    round_trips(&doc);
}

#[test]
fn a_drawn_version_1_document_loads() {
    let (doc, raw) = fixture("v1-drawn.json");
    assert_eq!(doc.source, PathSource::Drawn, "source");
    assert_eq!(doc.trajectory.len(), 20, "the stroke's points");
    same_numbers(&doc, &raw);
    round_trips(&doc);
}

#[test]
fn a_damaged_version_1_document_is_refused() {
    let text = read("v1-default.json");
    let bad = text.replacen("\"nu\": 1.2", "\"nu\": -1.2", 1);
    assert_ne!(bad, text, "the edit applies");
    assert!(Document::from_json(&bad).is_err(), "negative nu");
    let short = text.replacen("\"smp_weights\"", "\"smp_weight\"", 1);
    assert!(Document::from_json(&short).is_err(), "a missing field");
}

#[test]
fn a_version_2_document_loads_with_the_grid_it_learned_on() {
    let text = read("v2-fitted.json");
    let raw: Value = serde_json::from_str(&text).expect("JSON");
    assert_eq!(raw["version"], 2, "a version-2 file");
    assert!(raw.get("grid").is_none(), "version 2 has no grid");
    let doc = Document::from_json(&text).expect("loads");
    assert_eq!(doc.params.model.kernels, 12, "K");
    assert_eq!(
        doc.params.model.smp.timing,
        saddlepath::TimingChoice::FitDuration,
        "its timing"
    );
    assert_eq!(
        doc.params.model.grid,
        saddlepath::LearningGrid::Steps,
        "version 2 learned a designed timing on the step grid"
    );
    round_trips(&doc);
    let written: Value = serde_json::from_str(&doc.to_json().expect("writes")).expect("JSON");
    assert_eq!(written["grid"], "steps", "written with its grid");
}

#[test]
fn a_version_3_document_loads_as_a_planar_document() {
    let text = read("v3-fitted.json");
    let raw: Value = serde_json::from_str(&text).expect("JSON");
    assert_eq!(raw["version"], 3, "a version-3 file");
    let doc = Document::from_json(&text).expect("loads");
    assert_eq!(doc.params.model.kernels, 12, "K");
    assert_eq!(doc.params.model.grid, saddlepath::LearningGrid::Steps);
    assert!(doc.pose.is_none(), "version 3 had no poses");
    same_weights_as(&doc, &raw);
    round_trips(&doc);
    let written: Value = serde_json::from_str(&doc.to_json().expect("writes")).expect("JSON");
    assert!(
        written.get("pose").is_none(),
        "a planar document writes no pose part"
    );
}

/// The weights are the version-3 file's numbers, bit for bit.
fn same_weights_as(doc: &Document, raw: &Value) {
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for (kind, field) in [(ModelKind::Dmp, "dmp"), (ModelKind::Smp, "smp")] {
        assert_eq!(
            bits(doc.weights(kind).as_flat()),
            bits(&numbers(&raw["weights"][field])),
            "{field}"
        );
    }
}
