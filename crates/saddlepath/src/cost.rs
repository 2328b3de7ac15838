//! The cost of a rollout against a desired trajectory: the script's (`docs/reference.md` §2.5) and the paper's
//! printed eq. (8).

use crate::error::{Result, ensure_len};
use crate::grid::linspace;
use crate::math;
use crate::rollout::Rollout;
use crate::trajectory::Trajectory;

/// A cost and its four terms.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CostBreakdown {
    /// The sum of the four terms.
    pub total: f64,
    /// Goal error term.
    pub goal: f64,
    /// Velocity term.
    pub velocity: f64,
    /// Acceleration term (0 in eq. 8, which has none).
    pub acceleration: f64,
    /// Trajectory-following term.
    pub trajectory: f64,
}

/// Which definition of the cost.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum CostKind {
    /// What the script computes and what the paper's figures show (`docs/reference.md` §2.5).
    #[default]
    Script,
    /// Eq. (8) as printed (see [`paper_eq8`]).
    PaperEq8,
}

/// The weight of the goal term in the script's cost.
pub const SCRIPT_GOAL_WEIGHT: f64 = 100.0;
/// The weight of the trajectory term in the script's cost.
pub const SCRIPT_TRAJECTORY_WEIGHT: f64 = 1000.0;

/// The cost of the given kind.
///
/// # Errors
/// As [`script_cost`].
pub fn evaluate(
    kind: CostKind,
    rollout: &Rollout,
    trajectory: &Trajectory,
) -> Result<CostBreakdown> {
    match kind {
        CostKind::Script => script_cost(rollout, trajectory),
        CostKind::PaperEq8 => paper_eq8(rollout, trajectory),
    }
}

/// The script's cost (`docs/reference.md` §2.5):
///
/// `100 Σ_d |y_N,d − g_d|` (goal) `+ dt Σ_d √(Σ_{k=0}^{N} ẏ_{k,d}²)` (velocity)
/// `+ dt Σ_{k<N} ‖ÿ_k‖₂` (acceleration) `+ 1000 Σ_j min_{k ≥ 1} ‖y_k − p_j‖` (trajectory: each
/// desired point's distance to the nearest rollout point, leaving out `y_0`).
///
/// # Errors
/// [`Error::SizeMismatch`](crate::error::Error::SizeMismatch) when the rollout and trajectory differ in
/// dimensions.
pub fn script_cost(rollout: &Rollout, trajectory: &Trajectory) -> Result<CostBreakdown> {
    ensure_same_dimensions(rollout, trajectory)?;
    let (d_count, dt) = (rollout.dimensions(), rollout.dt_secs());
    let goal_term = goal_error(rollout, trajectory);
    let velocity_term: f64 = (0..d_count)
        .map(|d| math::sqrt(rollout.velocity(d).iter().map(|v| v * v).sum()))
        .sum::<f64>()
        * dt;
    let acceleration_term = acceleration_norm_sum(rollout) * dt;
    let trajectory_term = nearest_distance_sum(rollout, trajectory);
    let goal = SCRIPT_GOAL_WEIGHT * goal_term;
    let trajectory = SCRIPT_TRAJECTORY_WEIGHT * trajectory_term;
    Ok(CostBreakdown {
        total: goal + velocity_term + acceleration_term + trajectory,
        goal,
        velocity: velocity_term,
        acceleration: acceleration_term,
        trajectory,
    })
}

/// `Σ_d |y_N,d − g_d|`: the L1 distance of the last position from the goal.
fn goal_error(rollout: &Rollout, trajectory: &Trajectory) -> f64 {
    let n = rollout.steps();
    (0..rollout.dimensions())
        .map(|d| math::abs(rollout.position(d)[n] - trajectory.goal()[d]))
        .sum()
}

/// `x²` (`f64::powi` is not in `core`).
fn square(x: f64) -> f64 {
    x * x
}

fn ensure_same_dimensions(rollout: &Rollout, trajectory: &Trajectory) -> Result<()> {
    ensure_len(
        "rollout dimensions",
        trajectory.dimensions(),
        rollout.dimensions(),
    )
}

/// `Σ_k ‖ÿ_k‖₂` over the steps.
fn acceleration_norm_sum(rollout: &Rollout) -> f64 {
    (0..rollout.steps())
        .map(|k| {
            math::sqrt(
                (0..rollout.dimensions())
                    .map(|d| rollout.acceleration(d)[k] * rollout.acceleration(d)[k])
                    .sum(),
            )
        })
        .sum()
}

/// `Σ_j min_{k=1..N} ‖y_k − p_j‖`: the time-free nearest-point error of the script.
fn nearest_distance_sum(rollout: &Rollout, trajectory: &Trajectory) -> f64 {
    let n = rollout.steps();
    let mut total = 0.0;
    let mut best = alloc::vec![f64::INFINITY; n];
    for p in trajectory.points() {
        best.iter_mut().for_each(|b| *b = 0.0);
        for (d, pd) in p.iter().enumerate() {
            for (b, y) in best.iter_mut().zip(&rollout.position(d)[1..]) {
                *b += (y - pd) * (y - pd);
            }
        }
        let nearest = best.iter().copied().fold(f64::INFINITY, f64::min);
        total += math::sqrt(nearest);
    }
    total
}

/// Eq. (8) as the paper prints it, read as literally as its garbling allows:
///
/// `100 Σ_d √(Σ_k (y_{k,d} − ŷ_{k,d})²)` (trajectory, time-aligned) `+ 1000 Σ_d |y_N,d − g_d|`
/// (goal) `+ dt Σ_k ‖ẏ_k‖₂` (velocity: the unspecified `Σ ẏ`, read as the path length), no
/// acceleration term. `ŷ` is the desired path sampled at the rollout's steps, with the script's
/// assumption of one equal time step per point (`t_j = linspace(0, T, L)`, linear in between).
///
/// # Errors
/// As [`script_cost`].
pub fn paper_eq8(rollout: &Rollout, trajectory: &Trajectory) -> Result<CostBreakdown> {
    ensure_same_dimensions(rollout, trajectory)?;
    let (d_count, n, dt) = (rollout.dimensions(), rollout.steps(), rollout.dt_secs());
    let desired = sample_in_time(trajectory, n, dt);
    let trajectory_term: f64 = (0..d_count)
        .map(|d| {
            let y = rollout.position(d);
            math::sqrt(
                (0..=n)
                    .map(|k| square(y[k] - desired[k * d_count + d]))
                    .sum(),
            )
        })
        .sum();
    let goal_term = goal_error(rollout, trajectory);
    let velocity_term: f64 = (0..=n)
        .map(|k| math::sqrt((0..d_count).map(|d| square(rollout.velocity(d)[k])).sum()))
        .sum::<f64>()
        * dt;
    let trajectory = 100.0 * trajectory_term;
    let goal = 1000.0 * goal_term;
    Ok(CostBreakdown {
        total: trajectory + goal + velocity_term,
        goal,
        velocity: velocity_term,
        acceleration: 0.0,
        trajectory,
    })
}

/// The desired path at times `k·dt`, `k = 0..=N`, row-major `(N+1) × D`, assuming point `j` is
/// reached at `t_j = linspace(0, N·dt, L)` and moving linearly in between.
#[must_use]
pub fn sample_in_time(trajectory: &Trajectory, steps: usize, dt: f64) -> alloc::vec::Vec<f64> {
    let l = trajectory.len();
    let d_count = trajectory.dimensions();
    let duration = steps as f64 * dt;
    let times = linspace(0.0, duration, l);
    let mut out = alloc::vec::Vec::with_capacity((steps + 1) * d_count);
    let mut seg = 0;
    for k in 0..=steps {
        let t = k as f64 * dt;
        while seg + 2 < l && times[seg + 1] <= t {
            seg += 1;
        }
        let (t0, t1) = (times[seg], times[seg + 1]);
        let u = if t1 > t0 {
            ((t - t0) / (t1 - t0)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (a, b) = (trajectory.point(seg), trajectory.point(seg + 1));
        out.extend(a.iter().zip(b).map(|(a, b)| a + u * (b - a)));
    }
    out
}
