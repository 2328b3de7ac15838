//! `--pose`: `learn`, `eval`, `rollout` and `timing` on a pose demonstration (position and
//! orientation, `saddlepath::pose`, `docs/reference.md` §9). A pose run starts at rest at the
//! demonstration's first pose (no offset) and is pulled to its goal pose.

use std::path::{Path, PathBuf};

use saddlepath::learn::Learned;
use saddlepath::pose::{
    self, Accuracy, POSE_DIMENSIONS, Pose, PoseCost, PoseRollout, PoseTask, PoseTrajectory,
};
use saddlepath::{Activations, LearningGrid, Model, ModelKind, Smp, TransformationSystem, Weights};
use serde::Serialize;

use crate::cli::{EvalArgs, Format, LearnArgs, MethodArg, RolloutArgs};
use crate::commands::learn::method_name;
use crate::commands::rollout::DEFAULT_KERNELS;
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
    fn blame(&self, e: impl std::fmt::Display) -> CliError {
        CliError::in_file(&self.path, e)
    }

    /// Writes the warnings to stderr (`warning: FILE: line N: …`): the output itself stays the
    /// data asked for.
    fn report(&self) {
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
fn input_of(input: &Option<PathBuf>) -> CliResult<&Path> {
    input
        .as_deref()
        .ok_or_else(|| CliError::new("--pose reads a file: give it with --input FILE.csv"))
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

/// `rollout --pose`'s JSON: the time grid and one array per column of the CSV form.
#[derive(Debug, Clone, Serialize)]
pub struct PoseRolloutJson {
    /// `"dmp"` or `"smp"`.
    pub model: &'static str,
    /// `K`.
    pub kernels: usize,
    /// The step in seconds.
    pub dt: f64,
    /// `N`.
    pub steps: usize,
    /// The weights used, 6 rows of `K`.
    pub weights: Vec<Vec<f64>>,
    /// `k·dt` for `k = 0..=N`.
    pub t: Vec<f64>,
    /// The position at steps `0..=N`.
    pub x: Vec<f64>,
    /// See `x`.
    pub y: Vec<f64>,
    /// See `x`.
    pub z: Vec<f64>,
    /// The orientation (a unit quaternion, `w` first) at steps `0..=N`.
    pub qw: Vec<f64>,
    /// See `qw`.
    pub qx: Vec<f64>,
    /// See `qw`.
    pub qy: Vec<f64>,
    /// See `qw`.
    pub qz: Vec<f64>,
    /// The velocity at steps `0..=N`.
    pub vx: Vec<f64>,
    /// See `vx`.
    pub vy: Vec<f64>,
    /// See `vx`.
    pub vz: Vec<f64>,
    /// The angular velocity (rad/s, space frame) at steps `0..=N`.
    pub wx: Vec<f64>,
    /// See `wx`.
    pub wy: Vec<f64>,
    /// See `wx`.
    pub wz: Vec<f64>,
    /// An SMP's active saddle at steps `0..N`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub active: Option<Vec<usize>>,
    /// With `--activations`: each kernel's value at steps `0..N`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub activations: Option<Vec<Vec<f64>>>,
    /// What the parser repaired.
    pub warnings: Vec<String>,
}

/// The columns of a pose rollout at step `k`: `x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz`.
fn state(run: &PoseRollout, k: usize) -> [f64; 13] {
    let (p, v, w) = (run.pose(k), run.velocity(k), run.angular_velocities()[k]);
    let r = p.to_row();
    [
        r[0], r[1], r[2], r[3], r[4], r[5], r[6], v.x, v.y, v.z, w.x, w.y, w.z,
    ]
}

/// The CSV header of a pose rollout's state columns.
pub const STATE_COLUMNS: [&str; 13] = [
    "x", "y", "z", "qw", "qx", "qy", "qz", "vx", "vy", "vz", "wx", "wy", "wz",
];

/// `rollout --pose`.
///
/// # Errors
/// For bad flags or input, or a failure of the library.
pub fn rollout(args: &RolloutArgs, format: Format) -> CliResult<String> {
    if let Some(k) = args.kernels {
        params::kernels(k)?;
    }
    let system = args.params.system()?;
    let demo = read(
        input_of(&args.task.source.input)?,
        args.task.goal.as_deref(),
    )?;
    let file_weights = match &args.weights {
        Some(path) => Some(weights_file::read(path, POSE_DIMENSIONS, args.kernels)?),
        None => None,
    };
    let kernels = file_weights
        .as_ref()
        .map_or(args.kernels.unwrap_or(DEFAULT_KERNELS), Weights::kernels);
    let kind = ModelKind::from(args.task.model);
    let mut plan = args
        .timing
        .plan(kind, &args.params.checked(kind, kernels, &system)?)?;
    let run_system = plan.run_system(&system)?;
    check_work(kernels, run_system.steps, demo.demo.len())?;
    let model = plan.model(kind)?;
    let weights = match file_weights {
        Some(w) => w,
        None if args.learn => {
            learn_pose(
                &model,
                &system,
                &demo.demo,
                plan.params.grid,
                args.params.seed,
                args.method,
            )
            .map_err(|e| demo.blame(e))?
            .weights
        }
        None => Weights::zeros(POSE_DIMENSIONS, kernels)?,
    };
    let activations = plan.activations(&model, &run_system, args.params.seed)?;
    let task = PoseTask::demonstrated(&demo.demo);
    let run = pose::rollout(&run_system, &activations, &weights, &task).map_err(|e| match &args
        .weights
    {
        Some(path) => CliError::in_file(path, e),
        None => demo.blame(e),
    })?;
    demo.report();
    let active = (kind == ModelKind::Smp).then(|| activations.dominant_all());
    let values = args.activations.then(|| kernel_series(&activations));
    let dt = run_system.dt_secs;
    Ok(match format {
        Format::Csv => csv_form(&run, active.as_deref(), values.as_deref()),
        Format::Json => {
            let n = run.steps();
            let column = |c: usize| (0..=n).map(|k| state(&run, k)[c]).collect::<Vec<f64>>();
            output::json(&PoseRolloutJson {
                model: kind.name(),
                kernels,
                dt,
                steps: n,
                weights: weights.rows().map(<[f64]>::to_vec).collect(),
                t: (0..=n).map(|k| k as f64 * dt).collect(),
                x: column(0),
                y: column(1),
                z: column(2),
                qw: column(3),
                qx: column(4),
                qy: column(5),
                qz: column(6),
                vx: column(7),
                vy: column(8),
                vz: column(9),
                wx: column(10),
                wy: column(11),
                wz: column(12),
                active,
                activations: values,
                warnings: demo.warnings.clone(),
            })?
        }
        Format::Text => {
            let c = pose::cost(&run, &demo.demo).map_err(|e| demo.blame(e))?;
            let a = pose::accuracy(&run, &demo.demo);
            text_form(&run, kind, kernels, &demo, &c, &a)
        }
    })
}

fn kernel_series(activations: &Activations) -> Vec<Vec<f64>> {
    (0..activations.kernels())
        .map(|i| activations.kernel(i).to_vec())
        .collect()
}

/// The CSV form: `t,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz`, then `active` (an SMP's) and
/// `a0,…` (with `--activations`), one row per step `0..=N` (the kernels' cells empty on the
/// last, the end state).
fn csv_form(run: &PoseRollout, active: Option<&[usize]>, values: Option<&[Vec<f64>]>) -> String {
    let mut header: Vec<String> = std::iter::once("t")
        .chain(STATE_COLUMNS)
        .map(str::to_owned)
        .collect();
    if active.is_some() {
        header.push("active".to_owned());
    }
    header.extend((0..values.map_or(0, <[Vec<f64>]>::len)).map(|i| format!("a{i}")));
    let mut s = header.join(",");
    s.push('\n');
    for k in 0..=run.steps() {
        let mut cells = vec![output::number(k as f64 * run.dt_secs())];
        cells.extend(state(run, k).iter().map(|v| output::number(*v)));
        if let Some(active) = active {
            cells.push(active.get(k).map_or_else(String::new, usize::to_string));
        }
        for series in values.into_iter().flatten() {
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

fn text_form(
    run: &PoseRollout,
    kind: ModelKind,
    kernels: usize,
    demo: &PoseDemo,
    c: &PoseCost,
    a: &Accuracy,
) -> String {
    let row = |k: usize| {
        let r = run.pose(k).to_row();
        format!(
            "  {:>8.3}  ({:.5}, {:.5}, {:.5})  ({:.5}, {:.5}, {:.5}, {:.5})\n",
            k as f64 * run.dt_secs(),
            r[0],
            r[1],
            r[2],
            r[3],
            r[4],
            r[5],
            r[6]
        )
    };
    let mut s = format!(
        "{} pose rollout on {}: K = {kernels}, {} steps of {} s; cost {:.6} (orientation {:.6}); \
         largest errors {} ({} of the path's size) and {} rad\n",
        kind.name().to_uppercase(),
        demo.path.display(),
        run.steps(),
        output::number(run.dt_secs()),
        c.total,
        c.orientation,
        output::number(a.position),
        output::number(a.position_relative),
        output::number(a.orientation_rad),
    );
    s.push_str(&format!(
        "  {:>8}  {}  {}\n",
        "t", "position (x, y, z)", "orientation (qw, qx, qy, qz)"
    ));
    let every = (run.steps() / 10).max(1);
    for k in (0..=run.steps()).step_by(every) {
        s.push_str(&row(k));
    }
    s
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
