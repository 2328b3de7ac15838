//! Weight linearity: a rollout is `y = y_free + Σ_i G_i w_i`, so one changed weight costs `O(N·D)`.
//!
//! The activations do not depend on the weights and eq. (1) is linear, so the response to a
//! change `Δ` of `w_{d,i}` is `Δ` times the response `G_i` of a system started at rest at 0 with
//! goal 0 and forcing `φ_i`. [`LinearRollout`] caches every `G_i` and keeps a rollout current.

use crate::activations::Activations;
use crate::error::{Error, Result, ensure_finite, ensure_len};
use crate::math;
use crate::rollout::{Rollout, Task, rollout};
use crate::system::TransformationSystem;
use crate::weights::Weights;
use crate::work::Resumable;
use alloc::sync::Arc;
use alloc::vec;
use alloc::vec::Vec;

/// A rollout kept current under single-weight edits, with the unit responses cached. The
/// activations and the unit responses (at `K = 1000` over 1000 steps, 8 MB and 24 MB: each
/// response keeps its positions, velocities and accelerations, its forcing is the activations)
/// are shared by the clones, which copy only the current rollout and weights.
#[derive(Debug, Clone)]
pub struct LinearRollout {
    system: TransformationSystem,
    task: Task,
    activations: Arc<Activations>,
    weights: Weights,
    /// `G_i` for every kernel, stored as a rollout whose "dimension" `i` is kernel `i`.
    unit: Arc<Rollout>,
    /// The largest magnitude in each `G_i` (position, velocity or acceleration).
    unit_peak: Vec<f64>,
    current: Rollout,
}

impl LinearRollout {
    /// Caches the unit responses (`K` scalar rollouts) and rolls out `weights`: a
    /// [`LinearRolloutInPieces`] run to its end.
    ///
    /// # Errors
    /// As [`rollout`].
    pub fn new(
        system: TransformationSystem,
        activations: Activations,
        weights: Weights,
        task: Task,
    ) -> Result<Self> {
        LinearRolloutInPieces::start(system, activations, weights, task)?.finish()
    }

    /// The current rollout.
    #[must_use]
    pub fn rollout(&self) -> &Rollout {
        &self.current
    }

    /// The current weights.
    #[must_use]
    pub fn weights(&self) -> &Weights {
        &self.weights
    }

    /// The cached activations.
    #[must_use]
    pub fn activations(&self) -> &Activations {
        &self.activations
    }

    /// The task.
    #[must_use]
    pub fn task(&self) -> &Task {
        &self.task
    }

    /// The system.
    #[must_use]
    pub fn system(&self) -> &TransformationSystem {
        &self.system
    }

    /// The response `G_i` of the position to a unit weight on kernel `i` (`N + 1` values).
    #[must_use]
    pub fn unit_position(&self, kernel: usize) -> &[f64] {
        self.unit.position(kernel)
    }

    /// Sets `w_{d,i}` and updates the rollout in `O(N)`: `y_d += Δ·G_i` (and the same for
    /// velocity, acceleration and forcing).
    ///
    /// # Errors
    /// [`Error::SizeMismatch`] or [`Error::NonFinite`] for a bad index or value;
    /// [`Error::Diverged`] when the result would exceed 1e12 (nothing changes then).
    pub fn set_weight(&mut self, d: usize, i: usize, value: f64) -> Result<()> {
        ensure_len(
            "dimension index",
            1,
            usize::from(d < self.weights.dimensions()),
        )?;
        ensure_len("kernel index", 1, usize::from(i < self.weights.kernels()))?;
        ensure_finite("weight", &[value])?;
        let delta = value - self.weights.get(d, i);
        if math::abs(delta) * self.unit_peak[i] > crate::error::DIVERGENCE_LIMIT {
            return Err(Error::Diverged {
                step: 0,
                quantity: "position after the weight change",
            });
        }
        self.weights.set(d, i, value)?;
        if delta == 0.0 {
            return Ok(());
        }
        let (n, m) = (self.current.steps, self.current.steps + 1);
        let axpy = |y: &mut [f64], g: &[f64]| {
            for (y, g) in y.iter_mut().zip(g) {
                *y += delta * g;
            }
        };
        axpy(
            &mut self.current.position[d * m..(d + 1) * m],
            self.unit.position(i),
        );
        axpy(
            &mut self.current.velocity[d * m..(d + 1) * m],
            self.unit.velocity(i),
        );
        axpy(
            &mut self.current.acceleration[d * n..(d + 1) * n],
            self.unit.acceleration(i),
        );
        axpy(
            &mut self.current.forcing[d * n..(d + 1) * n],
            self.activations.kernel(i),
        );
        Ok(())
    }

    /// Replaces every weight with one full rollout (also clears accumulated rounding).
    ///
    /// # Errors
    /// As [`rollout`]; nothing changes on error.
    pub fn set_weights(&mut self, weights: Weights) -> Result<()> {
        self.current = rollout(&self.system, &self.activations, &weights, &self.task)?;
        self.weights = weights;
        Ok(())
    }

    /// Replaces the task (start and goal) and every weight with one full rollout, keeping the
    /// unit responses: each `G_i` starts at rest at 0 with goal 0, so none depends on the task.
    /// The same as [`LinearRollout::new`] with `task` and `weights` on these activations, in
    /// `O(K N)` for the rollout instead of `K` more integrations.
    ///
    /// # Errors
    /// As [`rollout`]; nothing changes on error.
    pub fn set_task_and_weights(&mut self, task: Task, weights: Weights) -> Result<()> {
        self.current = rollout(&self.system, &self.activations, &weights, &task)?;
        self.task = task;
        self.weights = weights;
        Ok(())
    }
}

/// About how many kernel-steps (unit responses times steps) one piece of a
/// [`LinearRolloutInPieces`] integrates: a few milliseconds, whatever `K` and the duration.
pub const PIECE_KERNEL_STEPS: usize = 1 << 18;

/// A [`LinearRollout`] being built in pieces of bounded work, for a caller that must keep its
/// thread responsive (the app draws a frame between pieces): the rollout of the weights when it
/// starts, then the unit responses `G_i` a group of kernels at a time (about
/// [`PIECE_KERNEL_STEPS`] kernel-steps each). [`LinearRollout::new`] is this run to its end, so
/// the pieces give its result bit for bit.
///
/// ```
/// use saddlepath::linear::LinearRolloutInPieces;
/// use saddlepath::{Dmp, LinearRollout, Model, Preset, Resumable, Task, TransformationSystem, Weights};
///
/// let system = TransformationSystem::default();
/// let activations = Model::Dmp(Dmp::paper(10).unwrap()).activations(&system, 0).unwrap();
/// let weights = Weights::zeros(2, 10).unwrap();
/// let task = Task::reference(&Preset::Circle.trajectory());
/// let mut build =
///     LinearRolloutInPieces::start(system, activations.clone(), weights.clone(), task.clone())
///         .unwrap();
/// while !build.advance() {
///     // draw a frame, handle input...
/// }
/// let built = build.finish().unwrap();
/// let one_go = LinearRollout::new(system, activations, weights, task).unwrap();
/// assert_eq!(built.rollout(), one_go.rollout());
/// ```
#[derive(Debug, Clone)]
pub struct LinearRolloutInPieces {
    system: TransformationSystem,
    task: Task,
    activations: Activations,
    weights: Weights,
    current: Rollout,
    unit: Rollout,
    unit_peak: Vec<f64>,
    /// The first kernel whose unit response is still to come.
    next: usize,
    /// The first diverged step of a unit response so far.
    diverged: Option<usize>,
}

impl LinearRolloutInPieces {
    /// Rolls out `weights` (checking everything, as [`rollout`]) and prepares the unit responses.
    ///
    /// # Errors
    /// As [`rollout`].
    pub fn start(
        system: TransformationSystem,
        activations: Activations,
        weights: Weights,
        task: Task,
    ) -> Result<Self> {
        let current = rollout(&system, &activations, &weights, &task)?;
        let k = activations.kernels();
        Ok(Self {
            // Filled a group of kernels a piece, its memory touched as it goes.
            unit: Rollout::reserved_responses(k, system.steps, system.dt_secs),
            unit_peak: Vec::with_capacity(k),
            system,
            task,
            activations,
            weights,
            current,
            next: 0,
            diverged: None,
        })
    }

    /// How many kernels one piece takes: a multiple of four (the integrator's groups), so that
    /// the pieces group the kernels as one call for all does.
    fn kernels_per_piece(&self) -> usize {
        let per = PIECE_KERNEL_STEPS / self.system.steps.max(1);
        (per / 4).max(1) * 4
    }
}

impl Resumable for LinearRolloutInPieces {
    type Output = LinearRollout;
    type Error = Error;

    /// Integrates the next group of unit responses; `true` once every one is done.
    fn advance(&mut self) -> bool {
        let k = self.activations.kernels();
        if self.next >= k {
            return true;
        }
        let (from, to) = (self.next, (self.next + self.kernels_per_piece()).min(k));
        self.unit.zero_up_to(to);
        let (start, goal) = (vec![(0.0, 0.0); to], vec![0.0; to]);
        let activations = &self.activations;
        let bad = self
            .unit
            .integrate_dimensions(&self.system, from, to, &start, &goal, |i| {
                activations.kernel(i)
            });
        self.diverged = match (self.diverged, bad) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        let peak = |s: &[f64]| s.iter().fold(0.0f64, |m, v| m.max(math::abs(*v)));
        self.unit_peak.extend((from..to).map(|i| {
            peak(self.unit.position(i))
                .max(peak(self.unit.velocity(i)))
                .max(peak(self.unit.acceleration(i)))
        }));
        self.next = to;
        to >= k
    }

    /// The fraction of the unit responses done, in `[0, 1]`.
    fn progress(&self) -> f32 {
        let k = self.activations.kernels();
        if k == 0 {
            1.0
        } else {
            self.next as f32 / k as f32
        }
    }

    /// The linear rollout (running what is left first).
    ///
    /// # Errors
    /// [`Error::Diverged`] when a unit response diverges, as [`LinearRollout::new`].
    fn finish(mut self) -> Result<LinearRollout> {
        while !self.advance() {}
        if let Some(step) = self.diverged {
            return Err(Error::Diverged {
                step,
                quantity: "unit response",
            });
        }
        Ok(LinearRollout {
            system: self.system,
            task: self.task,
            activations: Arc::new(self.activations),
            weights: self.weights,
            unit: Arc::new(self.unit),
            unit_peak: self.unit_peak,
            current: self.current,
        })
    }
}
