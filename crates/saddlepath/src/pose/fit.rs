//! Learning a pose demonstration: both learners solve one least-squares problem with six
//! right-hand sides (the position's three, the orientation's three) on the design matrix of the
//! N-D learners (`docs/reference.md` §9.2).

use alloc::vec::Vec;

use glam::DVec3;
use nalgebra::DMatrix;

use super::{PoseTask, PoseTrajectory, quat};
use crate::activations::Activations;
use crate::error::Result;
use crate::learn::{self, Learned};
use crate::model::Model;
use crate::noise::{Stream, seeded};
use crate::params::LearningGrid;
use crate::rollout::Task;
use crate::system::TransformationSystem;
use crate::trajectory::Trajectory;

/// The orientation's desired forcing at the samples of `samples` (`L × 3`, row-major), as
/// [`learn::desired_forcing`] for positions: with the learning grid's times `t_j`, backward
/// differences `ω_j = 2 log(q_j ⊗ q̄_{j−1}) / h`, `ω̇_j = (ω_j − ω_{j−1}) / h` (both zero at the
/// first sample) and `f_j = τ ω̇_j − α_y (β_y · 2 log(g ⊗ q̄_j) − ω_j)`.
fn orientation_forcing(system: &TransformationSystem, samples: &PoseTrajectory) -> Vec<f64> {
    let t = learn::learning_times(system, samples.len());
    let (alpha, beta, tau) = (system.alpha_y, system.beta_y, system.tau);
    let goal = samples.goal().orientation;
    let mut forcing = Vec::with_capacity(3 * samples.len());
    let mut velocity_before = DVec3::ZERO;
    let poses = samples.poses();
    for (j, pose) in poses.iter().enumerate() {
        let (velocity, acceleration) = if j == 0 {
            (DVec3::ZERO, DVec3::ZERO)
        } else {
            let h = t[j] - t[j - 1];
            let v = quat::angular_velocity(poses[j - 1].orientation, pose.orientation, h);
            (v, (v - velocity_before) / h)
        };
        velocity_before = velocity;
        let error = quat::rotation_vector(quat::mul(goal, quat::conjugate(pose.orientation)));
        for c in 0..3 {
            forcing.push(tau * acceleration[c] - alpha * (beta * error[c] - velocity[c]));
        }
    }
    forcing
}

/// The script's learner on a pose demonstration (`docs/reference.md` §2.7 and §9.2): the
/// DMP's `A = x̂ ⊙ Ψ` and `b = (Σ_i Ψ_i) fd`, or the SMP's sampled learning channel `E` and
/// `b = fd` (its noise from `seed`'s learning stream, as [`Model::learn_reference`]), with the
/// position's and the orientation's desired forcing side by side in `b` (`L × 6`). `grid`
/// chooses the samples: the demonstration's own (at equal times) or one per step.
///
/// The problem is solved dense (the N-D DMP learner's banded path for local kernels at large
/// `K` is not taken here).
///
/// # Errors
/// Validation errors; [`crate::Error::Degenerate`] when the problem has no usable solution.
pub fn learn_reference(
    system: &TransformationSystem,
    model: &Model,
    demo: &PoseTrajectory,
    grid: LearningGrid,
    seed: u64,
) -> Result<Learned> {
    system.validate()?;
    let samples = demo.on_grid(match grid {
        LearningGrid::Script => None,
        LearningGrid::Steps => Some(system),
    })?;
    let positions = samples.positions()?;
    let l = samples.len();
    let position = learn::desired_forcing(system, &positions);
    let orientation = orientation_forcing(system, &samples);
    let mut fd = Vec::with_capacity(6 * l);
    for (p, r) in position.chunks_exact(3).zip(orientation.chunks_exact(3)) {
        fd.extend_from_slice(p);
        fd.extend_from_slice(r);
    }
    let (a, b) = match model {
        Model::Dmp(dmp) => {
            let (a, sums) = learn::dmp_design(system, dmp, &positions)?;
            for (row, sum) in fd.chunks_exact_mut(6).zip(&sums) {
                for v in row {
                    *v *= sum;
                }
            }
            (a, DMatrix::from_row_slice(l, 6, &fd))
        }
        Model::Smp(smp) => {
            let rng = &mut seeded(seed, Stream::LearningNoise);
            let (e, _) = learn::smp_problem(system, smp, &positions, rng)?;
            (e, DMatrix::from_row_slice(l, 6, &fd))
        }
    };
    learn::solve(a, b)
}

/// The rollout fit ([`learn::rollout_fit`]) on a pose demonstration (`docs/reference.md`
/// §9.2): the positions and the orientation's offsets from the goal, `e = 2 log(q ⊗ ḡ)`, side
/// by side as one 6-D path sampled at every step, fitted by the unit responses of eq. (1) with
/// `activations` from `task`'s start. In `e` the orientation's law is eq. (1) towards `e = 0`
/// wherever the turn keeps its axis (then `ė = ω` exactly), so the fit is the rollout's own;
/// where the axis moves, it is the fit of the linearised motion.
///
/// # Errors
/// As [`learn::rollout_fit`].
pub fn learn_rollout_fit(
    system: &TransformationSystem,
    activations: &Activations,
    task: &PoseTask,
    demo: &PoseTrajectory,
) -> Result<Learned> {
    task.validate()?;
    let samples = demo.on_grid(Some(system))?;
    let goal = task.goal;
    let inverse_goal = quat::conjugate(goal.orientation);
    let offset = |q| quat::rotation_vector(quat::mul(q, inverse_goal));
    let mut flat = Vec::with_capacity(6 * samples.len());
    for pose in samples.poses() {
        flat.extend_from_slice(&pose.position.to_array());
        flat.extend_from_slice(&offset(pose.orientation).to_array());
    }
    let mut goal6 = goal.position.to_array().to_vec();
    goal6.extend_from_slice(&[0.0; 3]);
    let path = Trajectory::new(6, flat, goal6.clone())?;
    let mut start = task.start.position.to_array().to_vec();
    start.extend_from_slice(&offset(task.start.orientation).to_array());
    let mut start_velocity = task.start_velocity.to_array().to_vec();
    start_velocity.extend_from_slice(&task.start_angular_velocity.to_array());
    let task6 = Task {
        start,
        start_velocity,
        goal: goal6,
    };
    learn::rollout_fit(system, activations, &task6, &path)
}
