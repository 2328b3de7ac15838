//! `saddlepath rollout`: the state at every step.

use saddlepath::{
    Activations, Model, ModelKind, Rollout, Task, TransformationSystem, Weights, cost, rollout,
};
use serde::Serialize;

use crate::cli::{Format, RolloutArgs};
use crate::commands::learn::learn;
use crate::commands::{blame, load};
use crate::error::{CliError, CliResult};
use crate::output;
use crate::params::{self, check_work};
use crate::timing::Plan;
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
    /// An SMP's active saddle (the largest activation) at steps `0..N`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub active: Option<Vec<usize>>,
    /// With `--activations`: each kernel's value at steps `0..N`, one array per kernel.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub activations: Option<Vec<Vec<f64>>>,
}

/// The kernel columns of a rollout besides its state: an SMP's active saddle and, on request,
/// every kernel's value. Like the forcing, they belong to the steps `0..N`.
#[derive(Debug, Clone, Copy)]
pub struct KernelColumns<'a> {
    /// The activations the rollout was driven by.
    pub activations: &'a Activations,
    /// Whether to give the active saddle (SMPs).
    pub active: bool,
    /// Whether to give every kernel's value.
    pub values: bool,
}

impl KernelColumns<'_> {
    /// The active saddle at every step, if asked for.
    #[must_use]
    pub fn active_series(&self) -> Option<Vec<usize>> {
        self.active.then(|| self.activations.dominant_all())
    }

    /// Every kernel's series, if asked for.
    fn values(&self) -> Option<Vec<Vec<f64>>> {
        self.values.then(|| {
            (0..self.activations.kernels())
                .map(|i| self.activations.kernel(i).to_vec())
                .collect()
        })
    }
}

/// Runs `rollout`.
///
/// # Errors
/// For bad flags or input, or a failure of the library.
pub fn run(args: &RolloutArgs, format: Format) -> CliResult<String> {
    if let Some(path) = &args.network {
        let request = super::network::RolloutRequest {
            file: super::network::NetworkFile {
                path,
                dwell: args.timing.dwell.as_deref(),
            },
            source: &args.task.source,
            goal: args.task.goal.as_deref(),
            model: args.task.model,
            weights: args.weights.as_ref(),
            learn: args.learn,
            decide: &args.decide,
            route: args.route.as_deref(),
            end_goals: &args.end_goal,
            bias: args.bias,
            values: args.activations,
            params: &args.params,
        };
        return super::network::rollout_network(&request, format);
    }
    if args.task.pose {
        return crate::commands::pose_rollout::rollout(args, format);
    }
    if let Some(k) = args.kernels {
        params::kernels(k)?;
    }
    let system = args.params.system()?;
    let desired = load(&args.task.source, args.task.goal.as_deref())?;
    let dims = desired.trajectory.dimensions();
    let RolloutSetup {
        file_weights,
        kernels,
        kind,
        plan,
        run_system,
        model,
    } = rollout_setup(args, &system, dims, desired.trajectory.len())?;
    let weights = match file_weights {
        Some(w) => w,
        None if args.learn => {
            // On one period, without the holds.
            let path = plan
                .learning_path(&desired.trajectory)
                .map_err(|e| desired.blame(e))?;
            learn(&model, &system, &path, args.params.seed, args.method)
                .map_err(|e| desired.blame(e))?
                .weights
        }
        None => Weights::zeros(dims, kernels)?,
    };
    let activations = plan.activations(&model, &run_system, args.params.seed)?;
    let columns = KernelColumns {
        activations: &activations,
        active: kind == ModelKind::Smp,
        values: args.activations,
    };
    let run = rollout(
        &run_system,
        &activations,
        &weights,
        &Task::reference(&desired.trajectory),
    )
    .map_err(|e| match &args.weights {
        Some(path) => blame(Some(path), e),
        None => desired.blame(e),
    })?;
    match format {
        Format::Csv => Ok(csv(&run, &columns)),
        Format::Json => output::json(&json_form(
            &run,
            &columns,
            model.kind().name(),
            &weights,
            &run_system,
        )),
        Format::Text => {
            let c = cost::script_cost(&run, &desired.trajectory).map_err(CliError::from)?;
            Ok(text(
                &run,
                columns.active_series().as_deref(),
                &desired.label,
                model.kind().name(),
                kernels,
                c.total,
            ))
        }
    }
}

/// The JSON form of a rollout.
#[must_use]
pub fn json_form(
    run: &Rollout,
    columns: &KernelColumns<'_>,
    model: &'static str,
    weights: &Weights,
    system: &saddlepath::TransformationSystem,
) -> RolloutJson {
    RolloutJson {
        model,
        kernels: weights.kernels(),
        dt: system.dt_secs,
        steps: system.steps,
        weights: weights.rows().map(<[f64]>::to_vec).collect(),
        t: (0..=run.steps()).map(|k| time(run, k)).collect(),
        position: series(run, Rollout::position),
        velocity: series(run, Rollout::velocity),
        forcing: series(run, Rollout::forcing),
        acceleration: series(run, Rollout::acceleration),
        active: columns.active_series(),
        activations: columns.values(),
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

/// The CSV form: a header `t,y0,…,v0,…,f0,…`, then `active` (an SMP's) and `a0,…` (with
/// `--activations`), and one row per step `0..=N`. The forcing and the kernels act during a
/// step, so the last row (the end state) leaves their cells empty.
#[must_use]
pub fn csv(run: &Rollout, columns: &KernelColumns<'_>) -> String {
    let dims = run.dimensions();
    let names = |prefix: char, n: usize| (0..n).map(move |d| format!("{prefix}{d}"));
    let active = columns.active_series();
    let values = columns.values();
    let header: Vec<String> = std::iter::once("t".to_owned())
        .chain(names('y', dims))
        .chain(names('v', dims))
        .chain(names('f', dims))
        .chain(active.is_some().then(|| "active".to_owned()))
        .chain(names('a', values.as_ref().map_or(0, Vec::len)))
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
        if let Some(active) = &active {
            cells.push(active.get(k).map_or_else(String::new, usize::to_string));
        }
        for series in values.iter().flatten() {
            cells.push(
                series
                    .get(k)
                    .map_or_else(String::new, |a| output::number(*a)),
            );
        }
        s.push_str(&cells.join(","));
        s.push('\n');
    }
    s
}

/// The readable form: the end state and cost, then about ten rows (with an SMP's active saddle).
#[must_use]
pub fn text(
    run: &Rollout,
    active: Option<&[usize]>,
    label: &str,
    model: &str,
    kernels: usize,
    total: f64,
) -> String {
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
    let saddle = |k: usize| match active {
        Some(a) => format!(
            "{:>6}  ",
            a.get(k).map_or_else(String::new, usize::to_string)
        ),
        None => String::new(),
    };
    let saddle_heading = if active.is_some() {
        format!("{:>6}  ", "saddle")
    } else {
        String::new()
    };
    s.push_str(&format!("  {:>8}  {saddle_heading}{}\n", "t", "position"));
    let every = (run.steps() / 10).max(1);
    for k in (0..=run.steps()).step_by(every) {
        s.push_str(&format!(
            "  {:>8.3}  {}({})\n",
            time(run, k),
            saddle(k),
            fmt_point(k)
        ));
    }
    s
}

/// What a rollout settles from its flags before it runs, planar or pose alike: the weights file
/// (if any), `K` (the file's, else `--kernels`, else the default), the model, its timing plan,
/// the system the run takes and the model built.
pub(crate) struct RolloutSetup {
    pub file_weights: Option<Weights>,
    pub kernels: usize,
    pub kind: ModelKind,
    pub plan: Plan,
    pub run_system: TransformationSystem,
    pub model: Model,
}

/// [`RolloutSetup`] for a demonstration of `samples` points in `dims` dimensions.
///
/// # Errors
/// A bad weights file or flag, or more work than the command allows.
pub(crate) fn rollout_setup(
    args: &RolloutArgs,
    system: &TransformationSystem,
    dims: usize,
    samples: usize,
) -> CliResult<RolloutSetup> {
    let file_weights = match &args.weights {
        Some(path) => Some(weights_file::read(path, dims, args.kernels)?),
        None => None,
    };
    let kernels = file_weights
        .as_ref()
        .map_or(args.kernels.unwrap_or(DEFAULT_KERNELS), Weights::kernels);
    let kind = ModelKind::from(args.task.model);
    let mut plan = args
        .timing
        .plan(kind, &args.params.checked(kind, kernels, system)?)?;
    let run_system = plan.run_system(system)?;
    check_work(kernels, run_system.steps, samples)?;
    let model = plan.model(kind)?;
    Ok(RolloutSetup {
        file_weights,
        kernels,
        kind,
        plan,
        run_system,
        model,
    })
}
