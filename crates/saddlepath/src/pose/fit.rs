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
use crate::rollout::{Rollout, Task};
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
/// §9.2): the positions and the orientation side by side as one 6-D path sampled at every step,
/// fitted by the unit responses of eq. (1) with `activations` from `task`'s start: one
/// least-squares problem, six right-hand sides.
///
/// The orientation enters as `ẽ`, its turns integrated from the first sample's offset from the
/// goal, `ẽ_0 = 2 log(q_0 ⊗ ḡ)`, `ẽ_{k+1} = ẽ_k + 2 log(q_{k+1} ⊗ q̄_k)`: a path of eq. (1)
/// towards 0 whose velocity is the demonstration's angular velocity. Where the turn keeps its
/// axis, `ẽ` is the offset `e = 2 log(q ⊗ ḡ)` itself and the orientation's law is eq. (1) in
/// `e`; where it does not, the spring of the orientation's law pulls on `e`, not `ẽ`, and the
/// difference is a known forcing `α_y β_y (ẽ − e)`, whose response is taken off the targets.
/// A learned model that follows the targets exactly then follows the demonstration exactly.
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
    system.validate()?;
    let samples = demo.on_grid(Some(system))?;
    let n = system.steps;
    let goal = task.goal;
    let inverse_goal = quat::conjugate(goal.orientation);
    let offset = |q| quat::rotation_vector(quat::mul(q, inverse_goal));
    let poses = samples.poses();
    // ẽ and the offsets e at every step.
    let mut integrated = Vec::with_capacity(n + 1);
    let mut offsets = Vec::with_capacity(n + 1);
    for (k, pose) in poses.iter().enumerate() {
        let e = offset(pose.orientation);
        let turned = match k {
            0 => e,
            _ => {
                let turn = quat::rotation_vector(quat::mul(
                    pose.orientation,
                    quat::conjugate(poses[k - 1].orientation),
                ));
                integrated[k - 1] + turn
            }
        };
        integrated.push(turned);
        offsets.push(e);
    }
    // The response of eq. (1) (towards 0, from rest at 0) to the forcing `α_y β_y (ẽ − e)`.
    let stiffness = system.alpha_y * system.beta_y;
    let mut forcing = alloc::vec![0.0; 3 * n];
    for (c, series) in forcing.chunks_exact_mut(n).enumerate() {
        for (f, (a, b)) in series.iter_mut().zip(integrated.iter().zip(&offsets)) {
            *f = stiffness * (a[c] - b[c]);
        }
    }
    let mut response = Rollout::zeroed(3, n, system.dt_secs);
    let diverged = response.integrate_dimensions(system, 0, 3, &[(0.0, 0.0); 3], &[0.0; 3], |c| {
        &forcing[c * n..(c + 1) * n]
    });
    if let Some(step) = diverged {
        return Err(crate::Error::Diverged {
            step,
            quantity: "the orientation's spring correction",
        });
    }
    let mut flat = Vec::with_capacity(6 * (n + 1));
    for (k, (pose, turned)) in poses.iter().zip(&integrated).enumerate() {
        flat.extend_from_slice(&pose.position.to_array());
        flat.extend((0..3).map(|c| turned[c] - response.position(c)[k]));
    }
    // The goal row: at the goal orientation, `e_N = 0`, which in `ẽ` is `ẽ_N − e_N`.
    let mut goal6 = goal.position.to_array().to_vec();
    for c in 0..3 {
        goal6.push(integrated[n][c] - offsets[n][c] - response.position(c)[n]);
    }
    let path = Trajectory::new(6, flat, goal6)?;
    let mut start = task.start.position.to_array().to_vec();
    start.extend_from_slice(&offset(task.start.orientation).to_array());
    let mut start_velocity = task.start_velocity.to_array().to_vec();
    start_velocity.extend_from_slice(&task.start_angular_velocity.to_array());
    let mut dynamics_goal = goal.position.to_array().to_vec();
    dynamics_goal.extend_from_slice(&[0.0; 3]);
    let task6 = Task {
        start,
        start_velocity,
        goal: dynamics_goal,
    };
    learn::rollout_fit(system, activations, &task6, &path)
}
