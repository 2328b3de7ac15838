//! Poses: 3-D position and orientation (a unit quaternion) for both models
//! (`docs/reference.md` §9).
//!
//! The position is today's transformation system (eq. 1) in three dimensions, driven by the
//! same activations as ever (a DMP's kernels, eqs. 2-4, or an SMP's saddles, eqs. 5-7). The
//! orientation follows the same law with the rotation vector `2 log(g ⊗ q̄)` (the turn that
//! takes `q` to the goal `g`) in place of `g − y`, integrated on the sphere by the exponential
//! map, after Ude, Nemec, Petrič and Morimoto, "Orientation in Cartesian space dynamic movement
//! primitives" (ICRA 2014). The weights are `6 × K`: rows 0-2 the position's, rows 3-5 the
//! orientation's, each column a rotation vector's three components. An SMP saddle's six
//! weights are a keyframe pose ([`keyframe`]), where a held saddle parks.
//!
//! - [`quat`]: the rotations' arithmetic; [`PoseTrajectory`]: a demonstration at given times;
//!   [`csv`]: the pose CSV format, parsed from text.
//! - [`rollout()`]: the batch rollout; [`PoseRunner`]: the same a step at a time.
//! - [`learn_reference`], [`learn_rollout_fit`]: the script's learner and the rollout fit, one least-squares
//!   problem with six right-hand sides; [`accuracy`] and [`cost`]: how well a rollout follows.
//!
//! # Example
//! ```
//! use saddlepath::pose::{self, PoseTask};
//! use saddlepath::{ModelKind, ModelParams};
//!
//! // A pose file: a quarter turn about z while moving along x (any quaternion sign).
//! let text = "t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n1,0.2,0,0,0.92388,0,0,0.38268\n\
//!             2,0.4,0,0,0.70711,0,0,0.70711\n";
//! let parsed = pose::csv::parse(text).expect("a pose file");
//! // Rounded to five digits, the last two quaternions are not unit: normalised, and said so.
//! assert_eq!(parsed.warnings.len(), 2);
//! let demo = parsed.trajectory().expect("a demonstration");
//! let p = ModelParams::paper(10);
//! let model = p.model(ModelKind::Dmp)?;
//! let activations = model.activations(&p.system, p.seed)?;
//! let task = PoseTask::demonstrated(&demo);
//! let learned = pose::learn_rollout_fit(&p.system, &activations, &task, &demo)?;
//! let run = pose::rollout(&p.system, &activations, &learned.weights, &task)?;
//! let end = run.end();
//! assert!((end.position.x - 0.4).abs() < 1e-2);
//! assert!(pose::quat::angle_between(end.orientation, demo.goal().orientation) < 1e-2);
//! # Ok::<(), saddlepath::Error>(())
//! ```

/// glam's vector and quaternion types, which poses are made of (re-exported so that front ends
/// need no glam of their own).
pub use glam::{DQuat, DVec3};

use crate::error::{Error, Result};

pub mod csv;
mod fit;
mod integrate;
pub mod quat;
mod runner;
mod score;
mod trajectory;

pub use fit::{learn_reference, learn_rollout_fit};
pub use integrate::{PoseRollout, PoseTask, keyframe, rollout};
pub use runner::PoseRunner;
pub use score::{Accuracy, PoseCost, accuracy, cost};
pub use trajectory::{PoseTrajectory, UNIT_TOLERANCE};

/// The number of weight rows of a pose model: three for the position, three for the
/// orientation's rotation vector.
pub const POSE_DIMENSIONS: usize = 6;

/// A position and an orientation (a unit quaternion, `w` first in files: `qw, qx, qy, qz`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// `x, y, z`.
    pub position: DVec3,
    /// The orientation, a unit quaternion (either sign: `q` and `−q` are the same rotation).
    pub orientation: DQuat,
}

impl Pose {
    /// A pose with its quaternion normalised.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a NaN or infinite value; [`Error::InvalidParameter`] for a zero
    /// quaternion or coordinates beyond ±1e12.
    pub fn new(position: DVec3, orientation: DQuat) -> Result<Self> {
        let n = quat::norm(orientation);
        if !n.is_finite() || !orientation.is_finite() {
            return Err(Error::NonFinite {
                what: "pose orientation",
                index: 0,
            });
        }
        if n == 0.0 {
            return Err(ZERO_QUATERNION);
        }
        let pose = Self {
            position,
            orientation: orientation / n,
        };
        pose.validate()?;
        Ok(pose)
    }

    /// The identity orientation at `position`.
    #[must_use]
    pub fn at(position: DVec3) -> Self {
        Self {
            position,
            orientation: DQuat::IDENTITY,
        }
    }

    /// Checks the pose: finite, within ±1e12, a unit quaternion (to [`UNIT_TOLERANCE`]).
    ///
    /// # Errors
    /// As [`Pose::new`], and [`Error::InvalidParameter`] for a quaternion that is not unit.
    pub fn validate(&self) -> Result<()> {
        let p = self.position.to_array();
        crate::error::ensure_finite("pose position", &p)?;
        crate::error::ensure_finite("pose orientation", &self.orientation.to_array())?;
        if p.iter().any(|v| crate::error::diverged(*v)) {
            return Err(Error::InvalidParameter {
                name: "pose position",
                reason: "coordinates must lie within ±1e12",
            });
        }
        let n = quat::norm(self.orientation);
        if n == 0.0 {
            return Err(ZERO_QUATERNION);
        }
        if (n - 1.0).abs() > UNIT_TOLERANCE {
            return Err(Error::InvalidParameter {
                name: "pose orientation",
                reason: "must be a unit quaternion",
            });
        }
        Ok(())
    }

    /// This pose turned by `rotation` about the origin (position and orientation).
    #[must_use]
    pub fn rotated(&self, rotation: DQuat) -> Self {
        Self {
            position: quat::rotate(rotation, self.position),
            orientation: quat::mul(rotation, self.orientation),
        }
    }

    /// The seven numbers of a pose row: `x, y, z, qw, qx, qy, qz`.
    #[must_use]
    pub fn to_row(&self) -> [f64; 7] {
        let (p, q) = (self.position, self.orientation);
        [p.x, p.y, p.z, q.w, q.x, q.y, q.z]
    }
}

const ZERO_QUATERNION: Error = Error::InvalidParameter {
    name: "pose orientation",
    reason: "a zero quaternion is no rotation",
};
