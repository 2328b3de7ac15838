//! `saddlepath timing`: each saddle's parameters, predicted and measured dwell
//! (`docs/reference.md` §6).

use saddlepath::{ModelKind, Timing};
use serde::Serialize;

use crate::commands::pose::KeyframeJson;

use crate::cli::{Format, TimingCommandArgs};
use crate::error::CliResult;
use crate::output;
use crate::params::{self, check_work};
use crate::timing::Plan;

/// Runs `timing`.
///
/// # Errors
/// For bad flags, or a dwell the system cannot produce.
pub fn run(args: &TimingCommandArgs, format: Format) -> CliResult<String> {
    output::no_csv(format, "timing")?;
    if let Some(path) = &args.network {
        let file = super::network::NetworkFile {
            path,
            dwell: args.timing.dwell.as_deref(),
        };
        return super::network::timing(file, &args.params, format);
    }
    let kernels = params::kernels(args.kernels)?;
    let system = args.params.system()?;
    let mut plan = args.timing.plan(
        ModelKind::Smp,
        &args.params.checked(ModelKind::Smp, kernels, &system)?,
    )?;
    let run_system = plan.run_system(&system)?;
    check_work(kernels, run_system.steps, 0)?;
    let smp = plan.smp()?;
    let activations = plan.smp_activations(&smp, &run_system, args.params.seed)?;
    let timing = smp.timing_of(&activations, &run_system);
    let keyframes = match (&args.input, args.pose) {
        (Some(path), true) => Some(crate::commands::pose::keyframes(
            path,
            &smp,
            &system,
            plan.params.grid,
            args.params.seed,
            args.method,
        )?),
        _ => None,
    };
    match (format, keyframes) {
        (Format::Json, None) => output::json(&timing),
        (Format::Json, Some(keyframes)) => output::json(&TimingWithKeyframes {
            timing: &timing,
            keyframes,
        }),
        (_, keyframes) => {
            let mut s = text(&timing, &heading(args, &plan, &run_system));
            if let Some(keyframes) = keyframes {
                s.push_str(&keyframe_text(&keyframes));
            }
            Ok(s)
        }
    }
}

/// `timing --pose --format json`: the timing's fields and each saddle's keyframe pose.
#[derive(Debug, Clone, Serialize)]
pub struct TimingWithKeyframes<'a> {
    /// The timing.
    #[serde(flatten)]
    pub timing: &'a Timing,
    /// Each saddle's keyframe pose.
    pub keyframes: Vec<KeyframeJson>,
}

/// The keyframes' table: one row per saddle.
fn keyframe_text(keyframes: &[KeyframeJson]) -> String {
    let mut s = format!(
        "  keyframe poses (where a held saddle parks):\n  {:>6}  {}  {}\n",
        "saddle", "position (x, y, z)", "orientation (qw, qx, qy, qz)"
    );
    for k in keyframes {
        let p = &k.pose;
        s.push_str(&format!(
            "  {:>6}  ({:.5}, {:.5}, {:.5})  ({:.5}, {:.5}, {:.5}, {:.5})\n",
            k.saddle, p[0], p[1], p[2], p[3], p[4], p[5], p[6]
        ));
    }
    s
}

/// What was run, for the text form's first line.
fn heading(
    args: &TimingCommandArgs,
    plan: &Plan,
    run_system: &saddlepath::TransformationSystem,
) -> String {
    let design = plan
        .dwell_words()
        .unwrap_or_else(|| "the paper's parameters".to_owned());
    let topology = match args.params.topology {
        crate::cli::TopologyArg::Chain => "chain",
        crate::cli::TopologyArg::Cycle => "cycle",
    };
    let holds = match args.timing.hold.len() {
        0 => String::new(),
        n => format!(", {}", crate::error::counted(n, "hold", "holds")),
    };
    format!(
        "SMP timing: K = {}, {topology}, {design}{holds}; {} steps of {} s, seed {}, noise {}",
        args.kernels,
        run_system.steps,
        output::number(run_system.dt_secs),
        args.params.seed,
        output::number(args.params.noise),
    )
}

/// The readable form: one aligned row per saddle.
#[must_use]
pub fn text(timing: &Timing, heading: &str) -> String {
    let mut s = format!("{heading}\n");
    s.push_str(&format!(
        "  {:>6}  {:>10}  {:>8}  {:>8}  {:>9}  {:>13}  {:>12}\n",
        "saddle", "alpha", "beta", "nu", "enter (s)", "predicted (s)", "measured (s)"
    ));
    for t in &timing.saddles {
        let enter = t
            .enter_s
            .map_or_else(|| "never".to_owned(), |e| format!("{e:.3}"));
        s.push_str(&format!(
            "  {:>6}  {:>10.4}  {:>8.4}  {:>8.4}  {enter:>9}  {:>13.3}  {:>12.3}\n",
            t.index, t.alpha, t.beta, t.nu, t.predicted_s, t.measured_s
        ));
    }
    let never = timing.never_active().count();
    s.push_str(&format!(
        "  {} s in all; {}\n",
        output::number(timing.duration_s),
        match never {
            0 => "every saddle leads in turn".to_owned(),
            n => format!(
                "{} never the largest activation",
                crate::error::counted(n, "saddle is", "saddles are")
            ),
        }
    ));
    s
}
