//! The app's Fig. 4 table and `saddlepath reproduce` show the same numbers for the same path, K
//! and seed: both are the library's `Experiment`.

#![cfg(not(target_arch = "wasm32"))]

use clap::Parser as _;
use saddlepath::Preset;
use saddlepath::TimingChoice;
use saddlepath_app::command::Command;
use saddlepath_app::session::Session;
use saddlepath_cli::{Cli, run};
use serde_json::Value;

/// `saddlepath reproduce` for one preset, as JSON.
fn reproduce(preset: &str, kernels: usize, seed: u64) -> Value {
    let cli = Cli::try_parse_from([
        "saddlepath",
        "reproduce",
        "--trajectory",
        preset,
        "--kernels",
        &kernels.to_string(),
        "--seed",
        &seed.to_string(),
        "--format",
        "json",
    ])
    .expect("valid flags");
    serde_json::from_str(&run(&cli).expect("runs")).expect("JSON")
}

/// The app's bars for `preset` with `K` kernels and `seed`, DMP then SMP.
fn app_table(preset: Preset, kernels: usize, seed: u64) -> [Vec<f64>; 2] {
    let mut s = Session::with_default_document().expect("default");
    s.apply(Command::LoadPreset(preset), None).expect("preset");
    let mut p = s.document().params.clone();
    p.model.kernels = kernels;
    p.model.seed = seed;
    s.apply(Command::SetParams(p), None).expect("parameters");
    // Away from K = 10 the app fits the saddles to the duration; `reproduce` has the paper's
    // parameters: one click back to them (a timing edit, kept as given).
    let mut p = s.document().params.clone();
    if p.model.smp.timing != TimingChoice::Parameters {
        p.model.smp.timing = TimingChoice::Parameters;
        s.apply(Command::SetParams(p), None)
            .expect("the paper's parameters");
    }
    let bars = s.derived_mut().cost_bars().expect("the table");
    bars.map(|m| m.bars.iter().map(|(_, c)| c.total).collect())
}

/// `reproduce`'s JSON keys in the order of the app's bars.
const ROWS: [&str; 6] = [
    "zero",
    "random_uniform",
    "random_normal",
    "scaled",
    "eq9",
    "learned",
];

#[test]
fn the_apps_fig4_is_saddlepath_reproduce() {
    for (preset, kernels, seed) in [(Preset::Circle, 10, 1), (Preset::Heart, 17, 42)] {
        let cli = reproduce(preset.name(), kernels, seed);
        let app = app_table(preset, kernels, seed);
        for (row, model) in [(&app[0], "dmp"), (&app[1], "smp")] {
            let expected: Vec<f64> = ROWS
                .iter()
                .map(|k| cli[model][k].as_f64().expect("a number"))
                .collect();
            assert_eq!(
                row.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                expected.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                "{preset} K = {kernels} seed {seed} {model}: app {row:?}, CLI {expected:?}"
            );
        }
    }
}
