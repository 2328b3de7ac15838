//! A pose demonstration: poses at given times, with the quaternions' signs made continuous.

use alloc::vec::Vec;

use glam::{DQuat, DVec3};

use super::{Pose, quat};
use crate::error::{Error, Result};
use crate::system::TransformationSystem;
use crate::trajectory::{MAX_POINTS, Trajectory};

/// A demonstration of poses: `L ≥ 2` poses at strictly increasing times (seconds), the goal
/// pose (the last, unless set), the orientations unit quaternions with no sign flip between
/// neighbours ([`quat::make_continuous`]).
///
/// Learning maps the demonstration's time span onto the system's duration
/// ([`PoseTrajectory::on_grid`]): a demonstration recorded at a varying pace is learned at that
/// pace, stretched to the movement's duration.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseTrajectory {
    times: Vec<f64>,
    poses: Vec<Pose>,
    goal: Pose,
}

/// How far from 1 a quaternion's norm may be before [`PoseTrajectory::new`] refuses it (it
/// normalises anything closer).
pub const UNIT_TOLERANCE: f64 = 1e-6;

impl PoseTrajectory {
    /// A validated demonstration; the orientations' signs are made continuous, the goal is the
    /// last pose.
    ///
    /// # Errors
    /// [`Error::SizeMismatch`] unless there is one time per pose; [`Error::TooFewPoints`] for
    /// fewer than two poses or positions that are all the same; [`Error::NonFinite`] for a NaN
    /// or infinite value; [`Error::InvalidParameter`] for more than 100000 poses, times that do
    /// not increase, coordinates beyond ±1e12, or a quaternion whose norm is not 1 within
    /// [`UNIT_TOLERANCE`].
    pub fn new(times: Vec<f64>, mut poses: Vec<Pose>) -> Result<Self> {
        crate::error::ensure_len("pose times", poses.len(), times.len())?;
        if poses.len() < 2 {
            return Err(Error::TooFewPoints {
                distinct: poses.len(),
            });
        }
        if poses.len() > MAX_POINTS {
            return Err(Error::InvalidParameter {
                name: "poses",
                reason: "at most 100000 poses",
            });
        }
        crate::error::ensure_finite("pose times", &times)?;
        if times.windows(2).any(|w| w[1] <= w[0]) {
            return Err(Error::InvalidParameter {
                name: "pose times",
                reason: "times must increase strictly from one pose to the next",
            });
        }
        for (j, pose) in poses.iter().enumerate() {
            pose.validate().map_err(|e| match e {
                Error::NonFinite { what, .. } => Error::NonFinite { what, index: j },
                other => other,
            })?;
        }
        let mut orientations: Vec<DQuat> = poses.iter().map(|p| p.orientation).collect();
        quat::make_continuous(&mut orientations);
        for (p, q) in poses.iter_mut().zip(orientations) {
            p.orientation = q;
        }
        let first = poses[0].position;
        if poses.iter().all(|p| p.position == first) {
            return Err(Error::TooFewPoints { distinct: 1 });
        }
        let goal = poses[poses.len() - 1];
        Ok(Self { times, poses, goal })
    }

    /// A demonstration at a constant pace: pose `j` at `j` seconds.
    ///
    /// # Errors
    /// As [`PoseTrajectory::new`].
    pub fn uniform(poses: Vec<Pose>) -> Result<Self> {
        let times = (0..poses.len()).map(|j| j as f64).collect();
        Self::new(times, poses)
    }

    /// The same demonstration with another goal pose.
    ///
    /// # Errors
    /// As [`Pose::validate`].
    pub fn with_goal(mut self, goal: Pose) -> Result<Self> {
        goal.validate()?;
        self.goal = goal;
        Ok(self)
    }

    /// `L`.
    #[must_use]
    pub fn len(&self) -> usize {
        self.poses.len()
    }

    /// Always false: a demonstration has at least two poses.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The times, seconds.
    #[must_use]
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The poses.
    #[must_use]
    pub fn poses(&self) -> &[Pose] {
        &self.poses
    }

    /// The goal pose.
    #[must_use]
    pub fn goal(&self) -> Pose {
        self.goal
    }

    /// The last time minus the first, seconds.
    #[must_use]
    pub fn duration_secs(&self) -> f64 {
        self.times[self.times.len() - 1] - self.times[0]
    }

    /// The path's size: the largest distance of a position from the first (what position
    /// errors are measured against).
    #[must_use]
    pub fn size(&self) -> f64 {
        let first = self.poses[0].position;
        self.poses
            .iter()
            .map(|p| (p.position - first).length())
            .fold(0.0, f64::max)
    }

    /// The positions as a 3-D [`Trajectory`] with the goal's position.
    ///
    /// # Errors
    /// As [`Trajectory::new`] (a path spanning less than 1e-12).
    pub fn positions(&self) -> Result<Trajectory> {
        let flat: Vec<f64> = self
            .poses
            .iter()
            .flat_map(|p| p.position.to_array())
            .collect();
        Trajectory::new(3, flat, self.goal.position.to_array().to_vec())
    }

    /// The pose at `time_s` (clamped to the demonstration's span): positions linearly and
    /// orientations by [`quat::slerp`] between the two poses around it.
    #[must_use]
    pub fn sample(&self, time_s: f64) -> Pose {
        let last = self.times.len() - 1;
        let seg = self
            .times
            .partition_point(|t| *t <= time_s)
            .saturating_sub(1)
            .min(last - 1);
        let (t0, t1) = (self.times[seg], self.times[seg + 1]);
        let u = ((time_s - t0) / (t1 - t0)).clamp(0.0, 1.0);
        let (a, b) = (self.poses[seg], self.poses[seg + 1]);
        Pose {
            position: a.position + (b.position - a.position) * u,
            orientation: quat::slerp(a.orientation, b.orientation, u),
        }
    }

    /// `count ≥ 2` poses at equal times over the demonstration's span (the first and last pose
    /// exactly), as a demonstration at times `0, 1, …` with the same goal.
    ///
    /// # Errors
    /// As [`PoseTrajectory::new`] (for `count < 2`, or a resampled path that is still).
    pub fn resampled(&self, count: usize) -> Result<Self> {
        let (t0, span) = (self.times[0], self.duration_secs());
        let denominator = count.saturating_sub(1).max(1) as f64;
        let poses = (0..count)
            .map(|j| {
                if j + 1 == count {
                    self.poses[self.poses.len() - 1]
                } else {
                    self.sample(t0 + span * (j as f64 / denominator))
                }
            })
            .collect();
        Self::uniform(poses)?.with_goal(self.goal)
    }

    /// The samples a learner fits, at equal times (the script's learning grid assumes them,
    /// `docs/reference.md` §2.7): the demonstration's own `L` poses when `steps` is `None`
    /// (resampled to equal times if they were not), or `N + 1` samples, one per step of the
    /// system, with `Some(system)`.
    ///
    /// # Errors
    /// As [`PoseTrajectory::resampled`].
    pub fn on_grid(&self, steps: Option<&TransformationSystem>) -> Result<Self> {
        match steps {
            Some(system) => self.resampled(system.steps + 1),
            None if self.is_uniform() => Ok(self.clone()),
            None => self.resampled(self.len()),
        }
    }

    /// Whether the times are equally spaced (to 1e-9 of the step).
    fn is_uniform(&self) -> bool {
        let step = self.duration_secs() / (self.len() - 1) as f64;
        self.times
            .windows(2)
            .all(|w| ((w[1] - w[0]) - step).abs() <= 1e-9 * step)
    }

    /// The demonstration turned by `rotation` about the origin: every position and orientation
    /// and the goal (for checks of equivariance, and to move a demonstration into a robot's
    /// frame).
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::InvalidParameter`] for a rotation that is not a finite
    /// unit quaternion.
    pub fn rotated(&self, rotation: DQuat) -> Result<Self> {
        Pose {
            position: DVec3::ZERO,
            orientation: rotation,
        }
        .validate()?;
        let turn = |p: &Pose| p.rotated(rotation);
        let poses = self.poses.iter().map(turn).collect();
        Self::new(self.times.clone(), poses)?.with_goal(turn(&self.goal))
    }
}
