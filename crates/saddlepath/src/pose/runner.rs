//! [`PoseRunner`]: a pose movement stepped in a control loop, the position by the library's
//! [`Runner`] and the orientation by the same step as the batch [`super::rollout()`].

use alloc::vec::Vec;

use glam::{DQuat, DVec3};

use super::integrate::orientation_step;
use super::{POSE_DIMENSIONS, Pose, PoseTask};
use crate::activations::forcing_at;
use crate::error::{Error, Result, ensure_len};
use crate::model::Model;
use crate::runner::{Input, Runner};
use crate::system::TransformationSystem;
use crate::weights::Weights;

/// A pose movement a step at a time: stepped with the system's `dt` it gives the batch
/// [`super::rollout()`] bit for bit. The inputs (an SMP's holds and drives), the goal and `τ`
/// work as for [`Runner`].
#[derive(Debug, Clone)]
pub struct PoseRunner {
    position: Runner,
    /// The orientation's weights, rows 3-5.
    rotation_weights: [Vec<f64>; 3],
    system: TransformationSystem,
    task: PoseTask,
    orientation: DQuat,
    angular_velocity: DVec3,
    angular_acceleration: DVec3,
}

impl PoseRunner {
    /// A runner for `model` with `6 × K` `weights` on `task` (see [`Runner::new`]).
    ///
    /// # Errors
    /// As [`Runner::new`] and [`PoseTask::validate`]; [`Error::SizeMismatch`] unless the weights
    /// have six rows.
    pub fn new(
        model: &Model,
        weights: &Weights,
        task: &PoseTask,
        system: &TransformationSystem,
        seed: u64,
    ) -> Result<Self> {
        task.validate()?;
        ensure_len(
            "weight rows (a pose has 6)",
            POSE_DIMENSIONS,
            weights.dimensions(),
        )?;
        let rows: Vec<Vec<f64>> = weights.rows().map(<[f64]>::to_vec).collect();
        let position = Runner::new(
            model,
            &Weights::from_rows(&rows[..3])?,
            &task.position_task(),
            system,
            seed,
        )?;
        Ok(Self {
            position,
            rotation_weights: [rows[3].clone(), rows[4].clone(), rows[5].clone()],
            system: *system,
            task: *task,
            orientation: task.start.orientation,
            angular_velocity: task.start_angular_velocity,
            angular_acceleration: DVec3::ZERO,
        })
    }

    /// Back to the start (see [`Runner::reset`]); the goal stays where it is.
    pub fn reset(&mut self) {
        self.position.reset();
        self.orientation = self.task.start.orientation;
        self.angular_velocity = self.task.start_angular_velocity;
        self.angular_acceleration = DVec3::ZERO;
    }

    /// Moves the goal pose.
    ///
    /// # Errors
    /// As [`Pose::validate`]; the goal is then unchanged.
    pub fn set_goal(&mut self, goal: Pose) -> Result<()> {
        goal.validate()?;
        self.position.set_goal(&goal.position.to_array())?;
        self.task.goal = goal;
        Ok(())
    }

    /// Sets `τ` (see [`Runner::set_tau`]).
    ///
    /// # Errors
    /// As [`Runner::set_tau`].
    pub fn set_tau(&mut self, tau: f64) -> Result<()> {
        self.position.set_tau(tau)?;
        self.system.tau = tau;
        Ok(())
    }

    /// Advances by `dt_secs` with `input` (see [`Runner::step`]).
    ///
    /// # Errors
    /// As [`Runner::step`]; [`Error::Diverged`] when the angular velocity leaves the finite
    /// range.
    pub fn step(&mut self, dt_secs: f64, input: &Input<'_>) -> Result<()> {
        let step = self.position.steps();
        self.position.step(dt_secs, input)?;
        let phi = self.position.activations();
        let [a, b, c] = &self.rotation_weights;
        let forcing = DVec3::new(forcing_at(a, phi), forcing_at(b, phi), forcing_at(c, phi));
        self.angular_acceleration = orientation_step(
            &self.system,
            1.0 / self.system.tau,
            (&mut self.orientation, &mut self.angular_velocity),
            self.task.goal.orientation,
            forcing,
            dt_secs,
        );
        let w = self.angular_velocity;
        if !w.is_finite() || w.to_array().iter().any(|v| crate::error::diverged(*v)) {
            return Err(Error::Diverged {
                step,
                quantity: "angular velocity",
            });
        }
        Ok(())
    }

    /// The pose now.
    #[must_use]
    pub fn pose(&self) -> Pose {
        let p = self.position.position();
        Pose {
            position: DVec3::new(p[0], p[1], p[2]),
            orientation: self.orientation,
        }
    }

    /// `ẏ` now.
    #[must_use]
    pub fn velocity(&self) -> DVec3 {
        let v = self.position.velocity();
        DVec3::new(v[0], v[1], v[2])
    }

    /// `ω` now (rad/s, space frame).
    #[must_use]
    pub fn angular_velocity(&self) -> DVec3 {
        self.angular_velocity
    }

    /// `ω̇` of the last step.
    #[must_use]
    pub fn angular_acceleration(&self) -> DVec3 {
        self.angular_acceleration
    }

    /// The position's runner: time, steps, activations, the active saddle, the phase.
    #[must_use]
    pub fn position_runner(&self) -> &Runner {
        &self.position
    }

    /// The goal pose now.
    #[must_use]
    pub fn goal(&self) -> Pose {
        self.task.goal
    }
}
