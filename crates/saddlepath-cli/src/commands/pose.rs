//! `--pose`: reading a pose file and learning it, `learn`, `eval` and `timing`'s keyframes on a
//! pose demonstration (position and orientation, `saddlepath::pose`, `docs/reference.md` §9;
//! `rollout` is `pose_rollout.rs`). A pose run starts at rest at the demonstration's first pose
//! (no offset) and is pulled to its goal pose.

use std::path::{Path, PathBuf};

use saddlepath::learn::Learned;
use saddlepath::pose::{self, Accuracy, POSE_DIMENSIONS, Pose, PoseCost, PoseTask, PoseTrajectory};
use saddlepath::{LearningGrid, Model, ModelKind, Smp, TransformationSystem};
use serde::Serialize;

use crate::cli::{EvalArgs, Format, LearnArgs, MethodArg};
use crate::commands::learn::method_name;
use crate::csv;
use crate::error::{CliError, CliResult};
use crate::input::read_text;
use crate::output;
use crate::params::{self, check_work};
use crate::weights_file;

/// A pose demonstration read from a file, and what was repaired on the way in.
#[derive(Debug, Clone)]
pub struct PoseDemo {
    /// The demonstration, with its goal.
    pub demo: PoseTrajectory,
    /// The file.
    pub path: PathBuf,
    /// The parser's warnings, one line each (`line N: …`).
    pub warnings: Vec<String>,
}

impl PoseDemo {
    /// An error of a computation on this demonstration, naming its file.
    pub(crate) fn blame(&self, e: impl std::fmt::Display) -> CliError {
        CliError::in_file(&self.path, e)
    }

    /// Writes the warnings to stderr (`warning: FILE: line N: …`): the output itself stays the
    /// data asked for.
    pub(crate) fn report(&self) {
        for w in &self.warnings {
            eprintln!("warning: {}: {w}", self.path.display());
        }
    }
}

/// Reads a pose file (the library's parser, `saddlepath::pose::csv`), with `--goal` as
/// `x,y,z` (the last orientation kept) or `x,y,z,qw,qx,qy,qz`.
///
/// # Errors
/// A [`CliError`] naming the file and line, or the `--goal` flag.
pub fn read(path: &Path, goal: Option<&str>) -> CliResult<PoseDemo> {
    let text = read_text(path)?;
    let parsed = pose::csv::parse(&text).map_err(|e| CliError::in_file(path, e))?;
    let mut demo = parsed
        .trajectory()
        .map_err(|e| CliError::in_file(path, e))?;
    if let Some(g) = goal {
        demo = demo
            .clone()
            .with_goal(parse_goal(g, demo.goal())?)
            .map_err(|e| CliError::flag("--goal", g, e))?;
    }
    Ok(PoseDemo {
        demo,
        path: path.to_owned(),
        warnings: parsed.warnings.iter().map(ToString::to_string).collect(),
    })
}

/// `--goal` for a pose: 3 or 7 numbers.
fn parse_goal(text: &str, last: Pose) -> CliResult<Pose> {
    let v = csv::parse_list(text).map_err(|e| CliError::flag("--goal", text, e))?;
    let bad = |why: &str| CliError::flag("--goal", text, why);
    let position = match v.get(..3) {
        Some([x, y, z]) => pose::DVec3::new(*x, *y, *z),
        _ => return Err(bad("a pose goal is x,y,z or x,y,z,qw,qx,qy,qz")),
    };
    match v.len() {
        3 => Pose::new(position, last.orientation),
        7 => Pose::new(position, pose::DQuat::from_xyzw(v[4], v[5], v[6], v[3])),
        _ => return Err(bad("a pose goal is x,y,z or x,y,z,qw,qx,qy,qz")),
    }
    .map_err(|e| CliError::flag("--goal", text, e))
}

/// Learns a pose model's `6 × K` weights with `method` (`ridge` is the N-D DMP's only).
///
/// # Errors
/// A library failure, or `--method ridge`.
pub fn learn_pose(
    model: &Model,
    system: &TransformationSystem,
    demo: &PoseTrajectory,
    grid: LearningGrid,
    seed: u64,
    method: MethodArg,
) -> CliResult<Learned> {
    Ok(match method {
        MethodArg::Reference => pose::learn_reference(system, model, demo, grid, seed)?,
        MethodArg::RolloutFit => {
            let activations = model.activations(system, seed)?;
            pose::learn_rollout_fit(system, &activations, &PoseTask::demonstrated(demo), demo)?
        }
        MethodArg::Ridge => {
            return Err(CliError::flag(
                "--method",
                "ridge",
                "the ridge learner is for paths, not poses: use reference or rollout-fit",
            ));
        }
    })
}

/// `learn --pose`.
///
/// # Errors
/// For bad flags or input, or a failure of the library.
pub fn learn(args: &LearnArgs, format: Format) -> CliResult<String> {
    let kernels = params::kernels(args.kernels)?;
    let system = args.params.system()?;
    let demo = read(
        input_of(&args.task.source.input)?,
        args.task.goal.as_deref(),
    )?;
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
    check_work(kernels, system.steps, demo.demo.len())?;
    let model = plan.model(kind)?;
    let learned = learn_pose(
        &model,
        &system,
        &demo.demo,
        plan.params.grid,
        args.params.seed,
        args.method,
    )
    .map_err(|e| demo.blame(e))?;
    demo.report();
    let rows: Vec<String> = learned.weights.rows().map(output::csv_row).collect();
    Ok(match format {
        Format::Json => {
            let mut s = weights_file::to_json(&learned.weights)?;
            s.push('\n');
            s
        }
        Format::Csv => rows.join("\n") + "\n",
        Format::Text => format!(
            "# {} pose weights for {}: K = {kernels}, {}{}, seed {}; least-squares residual {}, rank {}\n\
             # rows x, y, z, then the orientation's rotation vector rx, ry, rz (this output is itself a CSV weights file)\n{}\n",
            kind.name().to_uppercase(),
            demo.path.display(),
            method_name(args.method),
            plan.learning_note(kind),
            args.params.seed,
            output::number(learned.residual),
            learned.rank,
            rows.join("\n")
        ),
    })
}

/// The input file behind `--pose` (clap requires it).
pub(crate) fn input_of(input: &[PathBuf]) -> CliResult<&Path> {
    match input {
        [one] => Ok(one),
        [] => Err(CliError::new(
            "--pose reads a file: give it with --input FILE.csv",
        )),
        _ => Err(CliError::new("--pose reads one file: give one --input")),
    }
}

/// `eval --pose`'s JSON.
#[derive(Debug, Clone, Serialize)]
pub struct PoseEvalJson {
    /// The cost with its orientation term.
    pub cost: PoseCost,
    /// The largest time-aligned errors.
    pub accuracy: Accuracy,
    /// What the parser repaired.
    pub warnings: Vec<String>,
}

/// `eval --pose`.
///
/// # Errors
/// For bad flags or input, or a failure of the library.
pub fn eval(args: &EvalArgs, format: Format) -> CliResult<String> {
    output::no_csv(format, "eval")?;
    if let Some(k) = args.kernels {
        params::kernels(k)?;
    }
    let system = args.params.system()?;
    let demo = read(
        input_of(&args.task.source.input)?,
        args.task.goal.as_deref(),
    )?;
    let weights = weights_file::read(&args.weights, POSE_DIMENSIONS, args.kernels)?;
    let kernels = weights.kernels();
    let kind = ModelKind::from(args.task.model);
    let mut plan = args
        .timing
        .plan(kind, &args.params.checked(kind, kernels, &system)?)?;
    let run_system = plan.run_system(&system)?;
    check_work(kernels, run_system.steps, demo.demo.len())?;
    let model = plan.model(kind)?;
    let activations = plan.activations(&model, &run_system, args.params.seed)?;
    let task = PoseTask::demonstrated(&demo.demo);
    let run = pose::rollout(&run_system, &activations, &weights, &task)
        .map_err(|e| CliError::in_file(&args.weights, e))?;
    let c = pose::cost(&run, &demo.demo).map_err(|e| demo.blame(e))?;
    let a = pose::accuracy(&run, &demo.demo);
    demo.report();
    Ok(match format {
        Format::Json => output::json_pretty(&PoseEvalJson {
            cost: c,
            accuracy: a,
            warnings: demo.warnings.clone(),
        })?,
        _ => format!(
            "pose cost of {} for the {} (K = {kernels}) on {}\n  total         {:>14.6}\n  position      {:>14.6}\n  orientation   {:>14.6}\n  largest position error     {} ({} of the path's size)\n  largest orientation error  {} rad\n",
            args.weights.display(),
            kind.name().to_uppercase(),
            demo.path.display(),
            c.total,
            c.position.total,
            c.orientation,
            output::number(a.position),
            output::number(a.position_relative),
            output::number(a.orientation_rad),
        ),
    })
}

/// A saddle's keyframe pose (`saddlepath::pose::keyframe`) for `timing --pose`.
#[derive(Debug, Clone, Serialize)]
pub struct KeyframeJson {
    /// The saddle, 0-based.
    pub saddle: usize,
    /// `x, y, z, qw, qx, qy, qz`.
    pub pose: [f64; 7],
}

/// Each saddle's keyframe pose, the SMP learned on the pose file with `method` (at activation
/// `β_i`, where a held saddle sits).
///
/// # Errors
/// For a bad file or a failure of the library.
pub fn keyframes(
    path: &Path,
    smp: &Smp,
    system: &TransformationSystem,
    grid: LearningGrid,
    seed: u64,
    method: MethodArg,
) -> CliResult<Vec<KeyframeJson>> {
    let demo = read(path, None)?;
    check_work(smp.kernels(), system.steps, demo.demo.len())?;
    let model = Model::Smp(smp.clone());
    let learned =
        learn_pose(&model, system, &demo.demo, grid, seed, method).map_err(|e| demo.blame(e))?;
    demo.report();
    let goal = demo.demo.goal();
    (0..smp.kernels())
        .map(|i| {
            let pose = pose::keyframe(system, &learned.weights, &goal, i, smp.beta[i])?;
            Ok(KeyframeJson {
                saddle: i,
                pose: pose.to_row(),
            })
        })
        .collect()
}
