//! `saddlepath learn`: learned weights for a path.

use saddlepath::learn::{DEFAULT_RIDGE, Learned, ridge_dmp, rollout_fit};
use saddlepath::{Model, ModelKind, Task, Trajectory, TransformationSystem};

use crate::cli::{Format, LearnArgs, MethodArg};
use crate::commands::load;
use crate::error::{CliError, CliResult};
use crate::output;
use crate::params::{self, check_work};
use crate::weights_file;

/// Learns `model`'s weights for `trajectory` with `method`; an SMP draws its noise from `seed`.
///
/// # Errors
/// A library failure (a degenerate problem, a diverging rollout); `--method ridge` for an SMP.
pub fn learn(
    model: &Model,
    system: &TransformationSystem,
    trajectory: &Trajectory,
    seed: u64,
    method: MethodArg,
) -> CliResult<Learned> {
    Ok(match method {
        MethodArg::Reference => model.learn_reference(system, trajectory, seed)?,
        MethodArg::RolloutFit => {
            let activations = model.activations(system, seed)?;
            rollout_fit(
                system,
                &activations,
                &Task::reference(trajectory),
                trajectory,
            )?
        }
        MethodArg::Ridge => match model {
            Model::Dmp(dmp) => ridge_dmp(system, dmp, trajectory, DEFAULT_RIDGE)?,
            Model::Smp(_) => {
                return Err(CliError::flag(
                    "--method",
                    "ridge",
                    "the ridge learner is the DMP's: use reference or rollout-fit for the SMP",
                ));
            }
        },
    })
}

/// The method's name in text output.
#[must_use]
pub fn method_name(method: MethodArg) -> &'static str {
    match method {
        MethodArg::Reference => "reference learning",
        MethodArg::RolloutFit => "rollout fit",
        MethodArg::Ridge => "reference learning with a 1e-6 ridge",
    }
}

/// Runs `learn`.
///
/// # Errors
/// For bad flags or input, or a failure of the library.
pub fn run(args: &LearnArgs, format: Format) -> CliResult<String> {
    if let Some(path) = &args.network {
        return super::network::learn(
            super::network::NetworkFile {
                path,
                dwell: args.timing.dwell.as_deref(),
            },
            &args.task.source,
            args.task.goal.as_deref(),
            args.task.model,
            &args.params,
            format,
        );
    }
    if args.task.pose {
        return crate::commands::pose::learn(args, format);
    }
    let kernels = params::kernels(args.kernels)?;
    let system = args.params.system()?;
    let desired = load(&args.task.source, args.task.goal.as_deref())?;
    let kind = ModelKind::from(args.task.model);
    let mut plan = args
        .timing
        .plan(kind, &args.params.checked(kind, kernels, &system)?)?;
    if !plan.holds.is_empty() {
        return Err(CliError::new(
            "--hold: holds shape a run (rollout, eval, timing); learning uses the channel \
             without them",
        ));
    }
    check_work(kernels, system.steps, desired.trajectory.len())?;
    let model = plan.model(kind)?;
    // On one period: --periods only lengthens runs.
    let path = plan
        .learning_path(&desired.trajectory)
        .map_err(|e| desired.blame(e))?;
    let learned = learn(&model, &system, &path, args.params.seed, args.method)
        .map_err(|e| desired.blame(e))?;
    let timing_note = plan.learning_note(kind);
    let rows: Vec<String> = learned.weights.rows().map(output::csv_row).collect();
    Ok(match format {
        Format::Json => {
            let mut s = weights_file::to_json(&learned.weights)?;
            s.push('\n');
            s
        }
        Format::Csv => rows.join("\n") + "\n",
        Format::Text => format!(
            "# {} weights for {}: K = {kernels}, {}{timing_note}, seed {}; least-squares residual {}, rank {}\n\
             # one row per dimension (this output is itself a CSV weights file)\n{}\n",
            model.kind().name().to_uppercase(),
            desired.label,
            method_name(args.method),
            args.params.seed,
            output::number(learned.residual),
            learned.rank,
            rows.join("\n")
        ),
    })
}
