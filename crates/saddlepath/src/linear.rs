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

/// A rollout kept current under single-weight edits, with the unit responses cached.
#[derive(Debug, Clone)]
pub struct LinearRollout {
    system: TransformationSystem,
    task: Task,
    activations: Activations,
    weights: Weights,
    /// `G_i` for every kernel, stored as a rollout whose "dimension" `i` is kernel `i`.
    unit: Rollout,
    /// The largest magnitude in each `G_i` (position, velocity or acceleration).
    unit_peak: alloc::vec::Vec<f64>,
    current: Rollout,
}

impl LinearRollout {
    /// Caches the unit responses (`K` scalar rollouts) and rolls out `weights`.
    ///
    /// # Errors
    /// As [`rollout`].
    pub fn new(
        system: TransformationSystem,
        activations: Activations,
        weights: Weights,
        task: Task,
    ) -> Result<Self> {
        let current = rollout(&system, &activations, &weights, &task)?;
        let k = activations.kernels();
        let n = system.steps;
        let mut unit = Rollout::zeroed(k, n, system.dt_secs);
        for i in 0..k {
            unit.forcing[i * n..(i + 1) * n].copy_from_slice(activations.kernel(i));
        }
        if let Some(step) =
            unit.integrate_all(&system, &alloc::vec![(0.0, 0.0); k], &alloc::vec![0.0; k])
        {
            return Err(Error::Diverged {
                step,
                quantity: "unit response",
            });
        }
        let peak = |s: &[f64]| s.iter().fold(0.0f64, |m, v| m.max(math::abs(*v)));
        let unit_peak = (0..k)
            .map(|i| {
                peak(unit.position(i))
                    .max(peak(unit.velocity(i)))
                    .max(peak(unit.acceleration(i)))
            })
            .collect();
        Ok(Self {
            system,
            task,
            activations,
            weights,
            unit,
            unit_peak,
            current,
        })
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
}
