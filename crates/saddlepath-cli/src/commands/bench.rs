//! `saddlepath bench`: times the cases of [`crate::bench`] in-process, and says on what machine.

use saddlepath::ModelKind;
use serde::Serialize;

use crate::bench::{self, Budget, CaseKind, Measurement, Prepared};
use crate::cli::{BenchArgs, Format};
use crate::error::{CliError, CliResult};
use crate::machine::Machine;
use crate::output;

/// The whole report in JSON: the machine, then every measurement.
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    /// Where the cases ran.
    pub machine: Machine,
    /// One entry per case, model and `K`, in report order.
    pub results: Vec<BenchJson>,
}

/// One measurement in JSON.
#[derive(Debug, Clone, Serialize)]
pub struct BenchJson {
    /// The case's name.
    pub case: &'static str,
    /// `"dmp"` or `"smp"`.
    pub model: &'static str,
    /// `K`.
    pub kernels: usize,
    /// Steps per rollout.
    pub steps: usize,
    /// The median run, in nanoseconds.
    pub median_ns: u64,
    /// The fastest run, in nanoseconds.
    pub min_ns: u64,
    /// Timed runs.
    pub runs: usize,
}

impl From<&Measurement> for BenchJson {
    fn from(m: &Measurement) -> Self {
        Self {
            case: m.spec.kind.name(),
            model: m.spec.model.name(),
            kernels: m.spec.kernels,
            steps: bench::STEPS,
            median_ns: m.median_ns,
            min_ns: m.min_ns,
            runs: m.runs,
        }
    }
}

/// Times every selected case.
///
/// # Errors
/// A library error from a case (a bug for these fixed inputs).
pub fn measure_all(args: &BenchArgs) -> CliResult<Vec<Measurement>> {
    let kinds: Vec<CaseKind> = match args.case {
        Some(kind) => vec![kind],
        None => CaseKind::ALL.to_vec(),
    };
    let (specs, budget) = if args.quick {
        (bench::quick_specs(&kinds), Budget::QUICK)
    } else {
        (bench::specs(&kinds), Budget::DEFAULT)
    };
    let model = args.model.map(ModelKind::from);
    let specs: Vec<_> = specs
        .into_iter()
        .filter(|s| model.is_none_or(|m| s.model == m))
        .filter(|s| args.kernels.is_none_or(|k| s.kernels == k))
        .collect();
    if specs.is_empty() {
        return Err(CliError::new(
            "bench: no case matches --case, --model and --kernels (see saddlepath bench --help)",
        ));
    }
    specs
        .into_iter()
        .map(|spec| {
            let mut case = Prepared::new(spec)
                .map_err(|e| CliError::new(format_args!("bench {spec}: {e}")))?;
            bench::measure(&mut case, &budget)
                .map_err(|e| CliError::new(format_args!("bench {spec}: {e}")))
        })
        .collect()
}

/// Runs `bench`.
///
/// # Errors
/// As [`measure_all`]; `--format csv` is refused.
pub fn run(args: &BenchArgs, format: Format) -> CliResult<String> {
    output::no_csv(format, "bench")?;
    let results = measure_all(args)?;
    let machine = Machine::detect();
    match format {
        Format::Json => output::json_pretty(&BenchReport {
            machine,
            results: results.iter().map(BenchJson::from).collect(),
        }),
        _ => Ok(format!("machine: {machine}\n\n{}", text(&results))),
    }
}

/// A duration in nanoseconds as a readable string (`"12.3 µs"`).
#[must_use]
pub fn duration(ns: u64) -> String {
    let ns = ns as f64;
    if ns < 1e3 {
        format!("{ns:.0} ns")
    } else if ns < 1e6 {
        format!("{:.2} µs", ns / 1e3)
    } else if ns < 1e9 {
        format!("{:.2} ms", ns / 1e6)
    } else {
        format!("{:.2} s", ns / 1e9)
    }
}

fn find(
    results: &[Measurement],
    kind: CaseKind,
    model: ModelKind,
    k: usize,
) -> Option<&Measurement> {
    results
        .iter()
        .find(|m| m.spec.kind == kind && m.spec.model == model && m.spec.kernels == k)
}

/// The table, then the targets where the results allow checking them.
fn text(results: &[Measurement]) -> String {
    let mut s = format!(
        "{:<20}{:<6}{:>6}{:>14}{:>14}{:>9}\n",
        "case", "model", "K", "median", "min", "runs"
    );
    for m in results {
        s.push_str(&format!(
            "{:<20}{:<6}{:>6}{:>14}{:>14}{:>9}\n",
            m.spec.kind.name(),
            m.spec.model.name(),
            m.spec.kernels,
            duration(m.median_ns),
            duration(m.min_ns),
            m.runs
        ));
    }
    let mut targets = Vec::new();
    for model in [ModelKind::Dmp, ModelKind::Smp] {
        if let Some(m) = find(results, CaseKind::Pipeline, model, 10) {
            targets.push(check(
                &format!("pipeline {model} K=10 < 100 µs"),
                duration(m.median_ns),
                m.median_ns < 100_000,
            ));
        }
    }
    if let (Some(hi), Some(lo)) = (
        find(results, CaseKind::CanonicalFast, ModelKind::Smp, 1000),
        find(results, CaseKind::CanonicalFast, ModelKind::Smp, 100),
    ) {
        let ratio = hi.median_ns as f64 / lo.median_ns.max(1) as f64;
        targets.push(check(
            "canonical_fast K=1000 / K=100 <= 12",
            format!("{ratio:.2}"),
            ratio <= 12.0,
        ));
    }
    for model in [ModelKind::Dmp, ModelKind::Smp] {
        if let Some(m) = find(results, CaseKind::DragUpdate, model, bench::DRAG_KERNELS) {
            targets.push(check(
                &format!("drag_update {model} K=50 < 50 µs"),
                duration(m.median_ns),
                m.median_ns < 50_000,
            ));
        }
    }
    if !targets.is_empty() {
        s.push_str("\ntargets\n");
        for t in targets {
            s.push_str(&t);
        }
    }
    s
}

fn check(what: &str, value: String, met: bool) -> String {
    format!(
        "  {what:<40}{value:>12}  {}\n",
        if met { "met" } else { "MISSED" }
    )
}
