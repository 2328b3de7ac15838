//! `rollout --pose`: a pose rollout's every step as CSV or JSON, or a summary
//! (`docs/reference.md` §9).

use saddlepath::pose::{self, Accuracy, POSE_DIMENSIONS, PoseCost, PoseRollout, PoseTask};
use saddlepath::{Activations, ModelKind, Weights};
use serde::Serialize;

use crate::cli::{Format, RolloutArgs};
use crate::commands::pose::{PoseDemo, input_of, learn_pose, read};
use crate::commands::rollout::{RolloutSetup, rollout_setup};
use crate::error::{CliError, CliResult};
use crate::output;
use crate::params;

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
    let RolloutSetup {
        file_weights,
        kernels,
        kind,
        plan,
        run_system,
        model,
    } = rollout_setup(args, &system, POSE_DIMENSIONS, demo.demo.len())?;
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
