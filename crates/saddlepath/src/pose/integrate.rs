//! The pose rollout: the position by eq. (1) in 3-D (the N-D rollout itself), the orientation by
//! its quaternion counterpart on the sphere (`docs/reference.md` §9.1).

use alloc::vec;
use alloc::vec::Vec;

use glam::{DQuat, DVec3};

use super::{POSE_DIMENSIONS, Pose, PoseTrajectory, quat};
use crate::activations::Activations;
use crate::error::{Error, Result, ensure_finite, ensure_len};
use crate::rollout::{Rollout, Task};
use crate::system::TransformationSystem;
use crate::weights::Weights;

/// Where a pose movement starts and where it is pulled to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseTask {
    /// The start pose.
    pub start: Pose,
    /// `ẏ_0`.
    pub start_velocity: DVec3,
    /// `ω_0`, the start's angular velocity (rad/s, space frame).
    pub start_angular_velocity: DVec3,
    /// The goal pose `g`.
    pub goal: Pose,
}

impl PoseTask {
    /// At rest at the demonstration's first pose, pulled to its goal.
    #[must_use]
    pub fn demonstrated(demo: &PoseTrajectory) -> Self {
        Self {
            start: demo.poses()[0],
            start_velocity: DVec3::ZERO,
            start_angular_velocity: DVec3::ZERO,
            goal: demo.goal(),
        }
    }

    /// Checks the poses and velocities.
    ///
    /// # Errors
    /// As [`Pose::validate`]; [`Error::NonFinite`] for a velocity.
    pub fn validate(&self) -> Result<()> {
        self.start.validate()?;
        self.goal.validate()?;
        ensure_finite("start velocity", &self.start_velocity.to_array())?;
        ensure_finite(
            "start angular velocity",
            &self.start_angular_velocity.to_array(),
        )
    }

    /// The position part as an N-D task (3 dimensions).
    #[must_use]
    pub fn position_task(&self) -> Task {
        Task {
            start: self.start.position.to_array().to_vec(),
            start_velocity: self.start_velocity.to_array().to_vec(),
            goal: self.goal.position.to_array().to_vec(),
        }
    }
}

/// A simulated pose movement: the position part is an N-D [`Rollout`] of three dimensions;
/// orientations and angular velocities at steps `0..=N`, angular accelerations and the
/// orientation's forcing at steps `0..N`.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseRollout {
    pub(crate) position: Rollout,
    pub(crate) orientation: Vec<DQuat>,
    pub(crate) angular_velocity: Vec<DVec3>,
    pub(crate) angular_acceleration: Vec<DVec3>,
    pub(crate) orientation_forcing: Vec<DVec3>,
}

impl PoseRollout {
    /// `N` (poses have `N + 1` samples).
    #[must_use]
    pub fn steps(&self) -> usize {
        self.position.steps()
    }

    /// The step in seconds.
    #[must_use]
    pub fn dt_secs(&self) -> f64 {
        self.position.dt_secs()
    }

    /// The position part: positions, velocities, accelerations and forcing of `x, y, z`.
    #[must_use]
    pub fn positions(&self) -> &Rollout {
        &self.position
    }

    /// The pose at step `k` (`0..=N`).
    ///
    /// # Panics
    /// If `k > N`.
    #[must_use]
    pub fn pose(&self, k: usize) -> Pose {
        let p = &self.position;
        Pose {
            position: DVec3::new(p.position(0)[k], p.position(1)[k], p.position(2)[k]),
            orientation: self.orientation[k],
        }
    }

    /// The velocity `ẏ` at step `k` (`0..=N`).
    ///
    /// # Panics
    /// If `k > N`.
    #[must_use]
    pub fn velocity(&self, k: usize) -> DVec3 {
        let p = &self.position;
        DVec3::new(p.velocity(0)[k], p.velocity(1)[k], p.velocity(2)[k])
    }

    /// The orientations at steps `0..=N`.
    #[must_use]
    pub fn orientations(&self) -> &[DQuat] {
        &self.orientation
    }

    /// The angular velocities `ω` (rad/s, space frame) at steps `0..=N`.
    #[must_use]
    pub fn angular_velocities(&self) -> &[DVec3] {
        &self.angular_velocity
    }

    /// The angular accelerations `ω̇` at steps `0..N`.
    #[must_use]
    pub fn angular_accelerations(&self) -> &[DVec3] {
        &self.angular_acceleration
    }

    /// The orientation's forcing `f` at steps `0..N`.
    #[must_use]
    pub fn orientation_forcing(&self) -> &[DVec3] {
        &self.orientation_forcing
    }

    /// The last pose.
    #[must_use]
    pub fn end(&self) -> Pose {
        self.pose(self.steps())
    }
}

/// One step of the orientation (`docs/reference.md` §9.1), as eq. (1)'s semi-implicit Euler:
/// `ω̇ = (α_y (β_y · 2 log(g ⊗ q̄) − ω) + f) / τ`, `ω ← ω + ω̇ dt`, `q ← exp(ω dt / 2) ⊗ q`.
/// Returns `ω̇`.
#[inline]
pub(crate) fn orientation_step(
    system: &TransformationSystem,
    inverse_tau: f64,
    state: (&mut DQuat, &mut DVec3),
    goal: DQuat,
    forcing: DVec3,
    dt_secs: f64,
) -> DVec3 {
    let (q, omega) = state;
    let error = quat::rotation_vector(quat::mul(goal, quat::conjugate(*q)));
    let accel = |e: f64, w: f64, f: f64| system.acceleration_with(inverse_tau, 0.0, w, e, f);
    let alpha = DVec3::new(
        accel(error.x, omega.x, forcing.x),
        accel(error.y, omega.y, forcing.y),
        accel(error.z, omega.z, forcing.z),
    );
    omega.x += alpha.x * dt_secs;
    omega.y += alpha.y * dt_secs;
    omega.z += alpha.z * dt_secs;
    let turn = DVec3::new(omega.x * dt_secs, omega.y * dt_secs, omega.z * dt_secs);
    *q = quat::mul(quat::from_rotation_vector(turn), *q);
    alpha
}

/// Rolls a pose movement out: the forcing of row `d` is `Σ_i w_{d,i} φ_i(k)` as in
/// [`crate::rollout()`], rows 0-2 driving the position (that very rollout, in 3-D) and rows 3-5
/// the orientation (`docs/reference.md` §9.1).
///
/// # Errors
/// Size mismatches (the weights must be `6 × K`), validation errors, or [`Error::Diverged`].
pub fn rollout(
    system: &TransformationSystem,
    activations: &Activations,
    weights: &Weights,
    task: &PoseTask,
) -> Result<PoseRollout> {
    task.validate()?;
    ensure_len(
        "weight rows (a pose has 6)",
        POSE_DIMENSIONS,
        weights.dimensions(),
    )?;
    let rows: Vec<Vec<f64>> = weights.rows().map(<[f64]>::to_vec).collect();
    let position_weights = Weights::from_rows(&rows[..3])?;
    let position = crate::rollout(
        system,
        activations,
        &position_weights,
        &task.position_task(),
    )?;
    let n = system.steps;
    let mut forcing = vec![0.0; 3 * n];
    for (c, series) in forcing.chunks_exact_mut(n).enumerate() {
        activations.forcing_into(weights.row(3 + c), series);
    }
    let orientation_forcing: Vec<DVec3> = (0..n)
        .map(|k| DVec3::new(forcing[k], forcing[n + k], forcing[2 * n + k]))
        .collect();
    let mut q = task.start.orientation;
    let mut omega = task.start_angular_velocity;
    let mut orientation = Vec::with_capacity(n + 1);
    let mut angular_velocity = Vec::with_capacity(n + 1);
    let mut angular_acceleration = Vec::with_capacity(n);
    orientation.push(q);
    angular_velocity.push(omega);
    let inverse_tau = 1.0 / system.tau;
    for (k, f) in orientation_forcing.iter().enumerate() {
        let alpha = orientation_step(
            system,
            inverse_tau,
            (&mut q, &mut omega),
            task.goal.orientation,
            *f,
            system.dt_secs,
        );
        if !omega.is_finite() || omega.to_array().iter().any(|v| crate::error::diverged(*v)) {
            return Err(Error::Diverged {
                step: k,
                quantity: "angular velocity",
            });
        }
        orientation.push(q);
        angular_velocity.push(omega);
        angular_acceleration.push(alpha);
    }
    Ok(PoseRollout {
        position,
        orientation,
        angular_velocity,
        angular_acceleration,
        orientation_forcing,
    })
}

/// The pose an SMP settles at while saddle `saddle` is held with activation `activation` (the
/// saddle's `β_i` at a hold) and the others are near zero: position `g + a w_i / (α_y β_y)`
/// (as for N-D paths) and orientation `exp(a ω_i / (2 α_y β_y)) ⊗ g`, with `ω_i` the saddle's
/// orientation weights (a rotation vector): where eq. (1)'s spring and the forcing balance.
///
/// # Errors
/// [`Error::SizeMismatch`] for weights that are not `6 × K`; [`Error::InvalidParameter`] for a
/// saddle out of range or a bad goal; [`Error::NonFinite`] for a non-finite activation.
pub fn keyframe(
    system: &TransformationSystem,
    weights: &Weights,
    goal: &Pose,
    saddle: usize,
    activation: f64,
) -> Result<Pose> {
    ensure_len(
        "weight rows (a pose has 6)",
        POSE_DIMENSIONS,
        weights.dimensions(),
    )?;
    crate::smp::ensure_saddle(weights.kernels(), saddle)?;
    goal.validate()?;
    ensure_finite("keyframe activation", &[activation])?;
    let scale = activation / (system.alpha_y * system.beta_y);
    let w = |d: usize| weights.get(d, saddle) * scale;
    Ok(Pose {
        position: goal.position + DVec3::new(w(0), w(1), w(2)),
        orientation: quat::mul(
            quat::from_rotation_vector(DVec3::new(w(3), w(4), w(5))),
            goal.orientation,
        ),
    })
}
