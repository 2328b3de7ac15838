//! The benchmark cases in the browser: the same `bench` cases as `saddlepath bench` and the
//! criterion benches, timed with `performance.now()` in headless Chromium.
//!
//! A benchmark, not a test: it is `#[ignore]`d, so the wasm test run skips it, and
//! `cargo xtask bench` runs it with `--include-ignored`. Chromium rounds `performance.now()` to
//! 0.1 ms, so each sample times a batch of runs long enough to make that rounding negligible,
//! after a warm-up that lets V8 tier up to optimised code.
#![cfg(target_arch = "wasm32")]

use saddlepath::ModelKind;
use saddlepath_cli::bench::{CaseKind, CaseSpec, Measurement, Prepared};
use saddlepath_cli::commands::bench::targets;
use wasm_bindgen_test::{console_log, wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_browser);

fn now_ms() -> f64 {
    web_sys::window()
        .and_then(|w| w.performance())
        .map_or(0.0, |p| p.now())
}

/// The median per-run time in nanoseconds over `samples` batches of `batch` runs of `run`.
fn median_ns(mut run: impl FnMut() -> f64, batch: usize, samples: usize) -> f64 {
    // Warm up for a second: V8 first runs wasm through its baseline compiler and only later
    // switches to optimised code.
    let warm_up_until = now_ms() + 1000.0;
    while now_ms() < warm_up_until {
        std::hint::black_box(run());
    }
    let mut per_run: Vec<f64> = (0..samples)
        .map(|_| {
            let start = now_ms();
            for _ in 0..batch {
                std::hint::black_box(run());
            }
            (now_ms() - start) * 1e6 / batch as f64
        })
        .collect();
    per_run.sort_by(f64::total_cmp);
    per_run[per_run.len() / 2]
}

/// Timed batches per case.
const SAMPLES: usize = 15;

#[wasm_bindgen_test]
#[ignore = "a benchmark: run by `cargo xtask bench`"]
fn browser_benchmarks() {
    let cases = [
        (CaseKind::Pipeline, ModelKind::Dmp, 10, 20),
        (CaseKind::Pipeline, ModelKind::Smp, 10, 20),
        (CaseKind::PipelineLocal, ModelKind::Dmp, 10, 20),
        (CaseKind::Pipeline, ModelKind::Dmp, 100, 2),
        (CaseKind::Pipeline, ModelKind::Smp, 100, 2),
        (CaseKind::PipelineLocal, ModelKind::Dmp, 100, 2),
        (CaseKind::Pipeline, ModelKind::Dmp, 200, 1),
        (CaseKind::Pipeline, ModelKind::Smp, 200, 1),
        (CaseKind::PipelineLocal, ModelKind::Dmp, 200, 1),
        (CaseKind::Pipeline, ModelKind::Dmp, 1000, 1),
        (CaseKind::Pipeline, ModelKind::Smp, 1000, 1),
        (CaseKind::PipelineLocal, ModelKind::Dmp, 1000, 1),
        (CaseKind::RelearnGoal, ModelKind::Dmp, 100, 20),
        (CaseKind::RelearnGoal, ModelKind::Smp, 100, 20),
        (CaseKind::RelearnGoal, ModelKind::Dmp, 1000, 2),
        (CaseKind::RelearnGoal, ModelKind::Smp, 1000, 2),
        (CaseKind::RelearnGoalLocal, ModelKind::Dmp, 1000, 2),
        (CaseKind::Rollout, ModelKind::Smp, 10, 20),
        (CaseKind::DragUpdate, ModelKind::Smp, 50, 2000),
        (CaseKind::DragUpdate, ModelKind::Dmp, 50, 2000),
        (CaseKind::CanonicalFast, ModelKind::Smp, 100, 10),
    ];
    let mut measured = Vec::new();
    for (kind, model, kernels, batch) in cases {
        let spec = CaseSpec {
            kind,
            model,
            kernels,
        };
        let mut case = Prepared::new(spec).expect("case builds");
        let ns = median_ns(|| case.run().expect("timed run"), batch, SAMPLES);
        console_log!(
            "browser-bench {kind} {model} K={kernels}: median {:.1} µs per run",
            ns / 1e3
        );
        // Only medians are kept here (each sample is a batch of runs).
        measured.push(Measurement {
            spec,
            median_ns: ns as u64,
            min_ns: ns as u64,
            runs: SAMPLES * batch,
        });
    }
    // The targets as `saddlepath bench` checks them, on these results.
    for t in targets(&measured) {
        console_log!(
            "browser-bench target {}: {} ({})",
            t.what,
            t.value,
            verdict(t.met)
        );
    }
    parameter_change(CaseKind::Pipeline, PARAMETER_CHANGE_KERNELS);
    parameter_change(CaseKind::PipelineLocal, PARAMETER_CHANGE_KERNELS);
    goal_move(PARAMETER_CHANGE_KERNELS);
}

fn verdict(met: bool) -> &'static str {
    if met { "met" } else { "MISSED" }
}

/// A goal drag's move in the app re-learns both models on the last learnings' factors and rolls
/// both out: the two `relearn_goal` cases back to back.
fn goal_move(kernels: usize) {
    let case = |model| {
        Prepared::new(CaseSpec {
            kind: CaseKind::RelearnGoal,
            model,
            kernels,
        })
        .expect("case builds")
    };
    let (mut dmp, mut smp) = (case(ModelKind::Dmp), case(ModelKind::Smp));
    let ns = median_ns(
        || dmp.run().expect("DMP") + smp.run().expect("SMP"),
        10,
        SAMPLES,
    );
    console_log!(
        "browser-bench goal_move K={kernels}: median {:.1} µs per run ({} within 16 ms)",
        ns / 1e3,
        verdict(ns < 16e6)
    );
}

/// `K` of the parameter-change case: what a slider drag must redo within a frame (16 ms).
const PARAMETER_CHANGE_KERNELS: usize = 100;

/// A parameter change in the app re-learns both models and rolls both out: here the DMP's
/// `dmp_case` (`pipeline`: the reference learner; `pipeline_local`: local kernels and the ridge
/// learner) and the SMP's pipeline back to back, learning from the 1000-sample demonstration
/// (longer than any preset).
fn parameter_change(dmp_case: CaseKind, kernels: usize) {
    let pipeline = |kind, model| {
        Prepared::new(CaseSpec {
            kind,
            model,
            kernels,
        })
        .expect("case builds")
    };
    let mut dmp = pipeline(dmp_case, ModelKind::Dmp);
    let mut smp = pipeline(CaseKind::Pipeline, ModelKind::Smp);
    let ns = median_ns(
        || dmp.run().expect("DMP pipeline") + smp.run().expect("SMP pipeline"),
        2,
        SAMPLES,
    );
    console_log!(
        "browser-bench parameter_change {dmp_case} K={kernels}: median {:.1} µs per run ({} within 16 ms)",
        ns / 1e3,
        verdict(ns < 16e6)
    );
}
