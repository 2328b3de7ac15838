//! `saddlepath rollout`: the state at every step.

use saddlepath::{Rollout, Task, Weights, cost, rollout};
use serde::Serialize;

use crate::cli::{Format, RolloutArgs};
use crate::commands::learn::learn;
use crate::commands::{blame, load};
use crate::error::{CliError, CliResult};
use crate::output;
use crate::params::{self, check_work};
use crate::weights_file;

/// The default number of kernels when neither `--kernels` nor a weights file sets it.
pub const DEFAULT_KERNELS: usize = 10;

/// `rollout`'s JSON: the time grid and every series, one array per dimension.
#[derive(Debug, Clone, Serialize)]
pub struct RolloutJson {
    /// `"dmp"` or `"smp"`.
    pub model: &'static str,
    /// `K`.
    pub kernels: usize,
    /// The step in seconds.
    pub dt: f64,
    /// `N`.
    pub steps: usize,
    /// The weights used, `D` rows of `K`.
    pub weights: Vec<Vec<f64>>,
    /// `k·dt` for `k = 0..=N`.
    pub t: Vec<f64>,
    /// `y_d` at steps `0..=N`, per dimension.
    pub position: Vec<Vec<f64>>,
    /// `ẏ_d` at steps `0..=N`, per dimension.
    pub velocity: Vec<Vec<f64>>,
    /// `f_d` at steps `0..N`, per dimension.
    pub forcing: Vec<Vec<f64>>,
    /// `ÿ_d` at steps `0..N`, per dimension.
    pub acceleration: Vec<Vec<f64>>,
}

/// Runs `rollout`.
///
/// # Errors
/// For bad flags or input, or a failure of the library.
pub fn run(args: &RolloutArgs, format: Format) -> CliResult<String> {
    if let Some(k) = args.kernels {
        params::kernels(k)?;
    }
    let system = args.params.system()?;
    let desired = load(&args.task.source, args.task.goal.as_deref())?;
    let dims = desired.trajectory.dimensions();
    let file_weights = match &args.weights {
        Some(path) => Some(weights_file::read(path, dims, args.kernels)?),
        None => None,
    };
    let kernels = file_weights
        .as_ref()
        .map_or(args.kernels.unwrap_or(DEFAULT_KERNELS), Weights::kernels);
    check_work(kernels, system.steps, desired.trajectory.len())?;
    let model = args
        .params
        .model(args.task.model.into(), kernels, &system)?;
    let weights = match file_weights {
        Some(w) => w,
        None if args.learn => {
            learn(
                &model,
                &system,
                &desired.trajectory,
                args.params.seed,
                args.method,
            )
            .map_err(|e| desired.blame(e))?
            .weights
        }
        None => Weights::zeros(dims, kernels)?,
    };
    let activations = model.activations(&system, args.params.seed)?;
    let run = rollout(
        &system,
        &activations,
        &weights,
        &Task::reference(&desired.trajectory),
    )
    .map_err(|e| match &args.weights {
        Some(path) => blame(Some(path), e),
        None => desired.blame(e),
    })?;
    match format {
        Format::Csv => Ok(csv(&run)),
        Format::Json => output::json(&RolloutJson {
            model: model.kind().name(),
            kernels,
            dt: system.dt_secs,
            steps: system.steps,
            weights: weights.rows().map(<[f64]>::to_vec).collect(),
            t: (0..=run.steps()).map(|k| time(&run, k)).collect(),
            position: series(&run, Rollout::position),
            velocity: series(&run, Rollout::velocity),
            forcing: series(&run, Rollout::forcing),
            acceleration: series(&run, Rollout::acceleration),
        }),
        Format::Text => {
            let c = cost::script_cost(&run, &desired.trajectory).map_err(CliError::from)?;
            Ok(text(
                &run,
                &desired.label,
                model.kind().name(),
                kernels,
                c.total,
            ))
        }
    }
}

fn time(run: &Rollout, k: usize) -> f64 {
    k as f64 * run.dt_secs()
}

fn series(run: &Rollout, get: fn(&Rollout, usize) -> &[f64]) -> Vec<Vec<f64>> {
    (0..run.dimensions())
        .map(|d| get(run, d).to_vec())
        .collect()
}

/// The CSV form: a header `t,y0,…,v0,…,f0,…` and one row per step `0..=N`. The forcing acts
/// during a step, so the last row (the end state) leaves its forcing cells empty.
#[must_use]
pub fn csv(run: &Rollout) -> String {
    let dims = run.dimensions();
    let names = |prefix: char| (0..dims).map(move |d| format!("{prefix}{d}"));
    let header: Vec<String> = std::iter::once("t".to_owned())
        .chain(names('y'))
        .chain(names('v'))
        .chain(names('f'))
        .collect();
    let mut s = header.join(",");
    s.push('\n');
    for k in 0..=run.steps() {
        let mut cells = vec![output::number(time(run, k))];
        cells.extend((0..dims).map(|d| output::number(run.position(d)[k])));
        cells.extend((0..dims).map(|d| output::number(run.velocity(d)[k])));
        cells.extend((0..dims).map(|d| {
            run.forcing(d)
                .get(k)
                .map_or_else(String::new, |f| output::number(*f))
        }));
        s.push_str(&cells.join(","));
        s.push('\n');
    }
    s
}

/// The readable form: the end state and cost, then every 100th step (about ten rows).
fn text(run: &Rollout, label: &str, model: &str, kernels: usize, total: f64) -> String {
    let dims = run.dimensions();
    let fmt_point = |k: usize| {
        (0..dims)
            .map(|d| format!("{:.5}", run.position(d)[k]))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut s = format!(
        "{} rollout on {label}: K = {kernels}, {} steps of {} s; ends at ({}), script cost {:.6}\n",
        model.to_uppercase(),
        run.steps(),
        output::number(run.dt_secs()),
        fmt_point(run.steps()),
        total
    );
    s.push_str(&format!("  {:>8}  {}\n", "t", "position"));
    let every = (run.steps() / 10).max(1);
    for k in (0..=run.steps()).step_by(every) {
        s.push_str(&format!("  {:>8.3}  ({})\n", time(run, k), fmt_point(k)));
    }
    s
}
