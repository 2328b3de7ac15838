//! `saddlepath eval`: the cost of given weights.

use saddlepath::{
    Activations, CostBreakdown, CostKind, ModelKind, Task, TransformationSystem, Weights, cost,
    rollout,
};
use serde::Serialize;

use crate::cli::{EvalArgs, Format};
use crate::commands::{blame, load};
use crate::error::CliResult;
use crate::output;
use crate::params::{self, check_work};
use crate::weights_file;

/// `eval`'s JSON: `{"cost": {"total", "goal", "velocity", "acceleration", "trajectory"}}`.
#[derive(Debug, Clone, Serialize)]
pub struct EvalJson {
    /// The cost and its terms.
    pub cost: CostBreakdown,
}

/// Rolls out `weights` driven by `activations` from the script's start and costs the result.
///
/// # Errors
/// A library failure (mismatched sizes, a diverging rollout).
pub fn evaluate(
    system: &TransformationSystem,
    activations: &Activations,
    trajectory: &saddlepath::Trajectory,
    weights: &Weights,
    kind: CostKind,
) -> CliResult<CostBreakdown> {
    let run = rollout(system, activations, weights, &Task::reference(trajectory))?;
    Ok(cost::evaluate(kind, &run, trajectory)?)
}

/// Runs `eval`.
///
/// # Errors
/// For bad flags or input, or a failure of the library.
pub fn run(args: &EvalArgs, format: Format) -> CliResult<String> {
    if args.task.pose {
        return crate::commands::pose::eval(args, format);
    }
    output::no_csv(format, "eval")?;
    if let Some(path) = &args.network {
        return super::network::eval(
            super::network::NetworkFile {
                path,
                dwell: args.timing.dwell.as_deref(),
            },
            &args.task.source,
            args.task.goal.as_deref(),
            args.task.model,
            &args.weights,
            &args.params,
            format,
        );
    }
    if let Some(k) = args.kernels {
        params::kernels(k)?;
    }
    let system = args.params.system()?;
    let desired = load(&args.task.source, args.task.goal.as_deref())?;
    let weights = weights_file::read(&args.weights, desired.trajectory.dimensions(), args.kernels)?;
    let kernels = weights.kernels();
    let model_kind = ModelKind::from(args.task.model);
    let mut plan = args.timing.plan(
        model_kind,
        &args.params.checked(model_kind, kernels, &system)?,
    )?;
    let run_system = plan.run_system(&system)?;
    check_work(kernels, run_system.steps, desired.trajectory.len())?;
    let model = plan.model(model_kind)?;
    let activations = plan.activations(&model, &run_system, args.params.seed)?;
    let kind = CostKind::from(args.cost);
    let c = evaluate(
        &run_system,
        &activations,
        &desired.trajectory,
        &weights,
        kind,
    )
    .map_err(|e| blame(Some(&args.weights), e))?;
    Ok(match format {
        Format::Json => output::json_pretty(&EvalJson { cost: c })?,
        _ => {
            let name = match kind {
                CostKind::Script => "script cost",
                CostKind::PaperEq8 => "eq. (8) cost",
            };
            format!(
                "{name} of {} for the {} (K = {kernels}) on {}\n  total         {:>14.6}\n  goal          {:>14.6}\n  velocity      {:>14.6}\n  acceleration  {:>14.6}\n  trajectory    {:>14.6}\n",
                args.weights.display(),
                model.kind().name().to_uppercase(),
                desired.label,
                c.total,
                c.goal,
                c.velocity,
                c.acceleration,
                c.trajectory
            )
        }
    })
}
