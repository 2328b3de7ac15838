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
    /// The targets these results allow checking ([`targets`]).
    pub targets: Vec<Target>,
}

/// A performance target checked on one run's results: what it asks, the value measured and
/// whether it holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Target {
    /// The target, for example `"pipeline dmp K=1000 / K=10 <= 150"`.
    pub what: String,
    /// The measured value, as printed (a duration or a ratio).
    pub value: String,
    /// Whether the value meets the target.
    pub met: bool,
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
            targets: targets(&results),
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

/// The table, then the targets the results allow checking.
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
    let targets = targets(results);
    if !targets.is_empty() {
        s.push_str("\ntargets\n");
        for t in targets {
            s.push_str(&format!(
                "  {:<44}{:>12}  {}\n",
                t.what,
                t.value,
                if t.met { "met" } else { "MISSED" }
            ));
        }
    }
    s
}

/// The pipelines whose growth in `K` is held to [`LARGEST_GROWTH`] and whose `K = 200` run to
/// [`K_200_BUDGET_NS`]: the paper's DMP and SMP with the script's learners, and the DMP with
/// local widths and the ridge learner (`pipeline_local`).
pub const SCALING_PIPELINES: [(CaseKind, ModelKind); 3] = [
    (CaseKind::Pipeline, ModelKind::Dmp),
    (CaseKind::Pipeline, ModelKind::Smp),
    (CaseKind::PipelineLocal, ModelKind::Dmp),
];

/// The most a pipeline at `K = 1000` may take, as a multiple of the same pipeline at `K = 10`
/// (linear growth would be 100).
pub const LARGEST_GROWTH: f64 = 150.0;

/// The most a pipeline at `K = 200` may take, in nanoseconds.
pub const K_200_BUDGET_NS: u64 = 10_000_000;

/// The targets `results` allow checking: the `K = 10` pipelines, the drag update and the
/// channel's growth from `K = 100` to `1000` (the speed work's), and for many kernels each of
/// [`SCALING_PIPELINES`] at `K = 200`, under [`K_200_BUDGET_NS`], and at `K = 1000` against
/// `K = 10`, at most [`LARGEST_GROWTH`] times (ratios within this one run, so that they compare
/// on any machine). The browser benchmark checks its own results with it too.
#[must_use]
pub fn targets(results: &[Measurement]) -> Vec<Target> {
    let within = |kind, model, k, budget_ns| {
        let m = find(results, kind, model, k)?;
        Some((duration(m.median_ns), m.median_ns < budget_ns))
    };
    let grows = |kind, model, from, to, most: f64| {
        let ratio = growth(results, kind, model, from, to)?;
        Some((ratio, ratio <= most))
    };
    let mut checked: Vec<(String, Option<(String, bool)>)> = Vec::new();
    for model in [ModelKind::Dmp, ModelKind::Smp] {
        checked.push((
            format!("pipeline {model} K=10 < 100 µs"),
            within(CaseKind::Pipeline, model, 10, 100_000),
        ));
    }
    checked.push((
        "canonical_fast K=1000 / K=100 <= 12".to_owned(),
        grows(CaseKind::CanonicalFast, ModelKind::Smp, 100, 1000, 12.0)
            .map(|(ratio, met)| (format!("{ratio:.2}"), met)),
    ));
    for model in [ModelKind::Dmp, ModelKind::Smp] {
        checked.push((
            format!("drag_update {model} K=50 < 50 µs"),
            within(CaseKind::DragUpdate, model, bench::DRAG_KERNELS, 50_000),
        ));
    }
    for (kind, model) in SCALING_PIPELINES {
        let name = kind.name();
        checked.push((
            format!("{name} {model} K=1000 / K=10 <= {LARGEST_GROWTH}"),
            grows(kind, model, 10, 1000, LARGEST_GROWTH)
                .map(|(ratio, met)| (format!("{ratio:.0}×"), met)),
        ));
        checked.push((
            format!("{name} {model} K=200 < {} ms", K_200_BUDGET_NS / 1_000_000),
            within(kind, model, 200, K_200_BUDGET_NS),
        ));
    }
    // A target whose cases did not run is not checked.
    checked
        .into_iter()
        .filter_map(|(what, result)| result.map(|(value, met)| Target { what, value, met }))
        .collect()
}

/// The median of `kind` for `model` at `K = to` over its median at `K = from`.
fn growth(
    results: &[Measurement],
    kind: CaseKind,
    model: ModelKind,
    from: usize,
    to: usize,
) -> Option<f64> {
    let (lo, hi) = (
        find(results, kind, model, from)?,
        find(results, kind, model, to)?,
    );
    Some(hi.median_ns as f64 / lo.median_ns.max(1) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::CaseSpec;

    fn measured(kind: CaseKind, model: ModelKind, kernels: usize, median_ns: u64) -> Measurement {
        Measurement {
            spec: CaseSpec {
                kind,
                model,
                kernels,
            },
            median_ns,
            min_ns: median_ns,
            runs: 1,
        }
    }

    fn verdict<'a>(targets: &'a [Target], what: &str) -> Option<&'a Target> {
        targets.iter().find(|t| t.what == what)
    }

    #[test]
    fn the_scaling_targets_are_ratios_within_the_run_and_the_k_200_budget() {
        use CaseKind::{Pipeline, PipelineLocal};
        use ModelKind::{Dmp, Smp};
        let results = [
            measured(Pipeline, Dmp, 10, 100_000),
            measured(Pipeline, Dmp, 200, 10_000_000),
            measured(Pipeline, Dmp, 1000, 15_100_000),
            measured(Pipeline, Smp, 10, 200_000),
            measured(Pipeline, Smp, 200, 9_999_999),
            measured(Pipeline, Smp, 1000, 30_000_000),
            measured(PipelineLocal, Dmp, 10, 100_000),
            measured(PipelineLocal, Dmp, 1000, 15_000_000),
        ];
        let targets = targets(&results);
        let check = |what: &str| verdict(&targets, what).map(|t| (t.value.as_str(), t.met));
        assert_eq!(
            check("pipeline dmp K=1000 / K=10 <= 150"),
            Some(("151×", false))
        );
        assert_eq!(
            check("pipeline dmp K=200 < 10 ms"),
            Some(("10.00 ms", false))
        );
        assert_eq!(
            check("pipeline smp K=1000 / K=10 <= 150"),
            Some(("150×", true))
        );
        assert_eq!(
            check("pipeline smp K=200 < 10 ms"),
            Some(("10.00 ms", true))
        );
        assert_eq!(
            check("pipeline_local dmp K=1000 / K=10 <= 150"),
            Some(("150×", true))
        );
        // No K = 200 run of `pipeline_local`: nothing to check, rather than a verdict.
        assert_eq!(check("pipeline_local dmp K=200 < 10 ms"), None);
        let text = text(&results);
        assert!(text.contains("pipeline dmp K=1000 / K=10 <= 150") && text.contains("MISSED"));
    }
}
