//! How well a pose rollout follows a demonstration: time-aligned errors and the cost with an
//! orientation term (`docs/reference.md` §9.3).

use super::{PoseRollout, PoseTrajectory, quat};
use crate::cost::{CostBreakdown, SCRIPT_GOAL_WEIGHT, SCRIPT_TRAJECTORY_WEIGHT, script_cost};
use crate::error::Result;

/// The largest time-aligned errors of a rollout against a demonstration.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Accuracy {
    /// The largest distance between the rollout's position and the demonstration's at the same
    /// time.
    pub position: f64,
    /// [`Accuracy::position`] over the path's size ([`PoseTrajectory::size`]).
    pub position_relative: f64,
    /// The largest angle (radians) between the rollout's orientation and the demonstration's
    /// at the same time.
    pub orientation_rad: f64,
}

/// The time-aligned errors: the demonstration stretched over the rollout's duration and
/// sampled at every step `0..=N` ([`PoseTrajectory::sample`]).
#[must_use]
pub fn accuracy(rollout: &PoseRollout, demo: &PoseTrajectory) -> Accuracy {
    let n = rollout.steps();
    let (t0, span) = (demo.times()[0], demo.duration_secs());
    let (mut position, mut orientation_rad) = (0.0_f64, 0.0_f64);
    for k in 0..=n {
        let want = demo.sample(t0 + span * (k as f64 / n.max(1) as f64));
        let got = rollout.pose(k);
        position = position.max((got.position - want.position).length());
        orientation_rad =
            orientation_rad.max(quat::angle_between(got.orientation, want.orientation));
    }
    let size = demo.size();
    Accuracy {
        position,
        position_relative: if size > 0.0 {
            position / size
        } else {
            position
        },
        orientation_rad,
    }
}

/// A pose rollout's cost: the script's cost of its positions, and an orientation term.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PoseCost {
    /// `position.total + orientation`.
    pub total: f64,
    /// The script's cost of the positions ([`script_cost`]).
    pub position: CostBreakdown,
    /// `s (100 θ(q_N, g) + 1000 Σ_j θ(q_{k_j}, q_j))`: angles in radians, `k_j` the step whose
    /// position is nearest demonstrated pose `j`'s (the script's trajectory term's pairing),
    /// `s` the path's size ([`PoseTrajectory::size`]), so that a radian weighs as much as the
    /// whole path's extent.
    pub orientation: f64,
}

/// The cost of a pose rollout (`docs/reference.md` §9.3).
///
/// # Errors
/// As [`PoseTrajectory::positions`].
pub fn cost(rollout: &PoseRollout, demo: &PoseTrajectory) -> Result<PoseCost> {
    let positions = demo.positions()?;
    let position = script_cost(rollout.positions(), &positions)?;
    let n = rollout.steps();
    let goal = quat::angle_between(rollout.orientations()[n], demo.goal().orientation);
    let mut along = 0.0;
    let p = rollout.positions();
    for pose in demo.poses() {
        let (mut best, mut best_k) = (f64::INFINITY, 1);
        for k in 1..=n {
            let d = (0..3)
                .map(|c| {
                    let e = p.position(c)[k] - pose.position[c];
                    e * e
                })
                .sum::<f64>();
            if d < best {
                (best, best_k) = (d, k);
            }
        }
        along += quat::angle_between(rollout.orientations()[best_k], pose.orientation);
    }
    let orientation = demo.size() * (SCRIPT_GOAL_WEIGHT * goal + SCRIPT_TRAJECTORY_WEIGHT * along);
    Ok(PoseCost {
        total: position.total + orientation,
        position,
        orientation,
    })
}
