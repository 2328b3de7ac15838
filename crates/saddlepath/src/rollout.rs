//! Rollouts of the transformation system driven by a forcing term (eq. 1).

use alloc::vec;
use alloc::vec::Vec;

use crate::activations::Activations;
use crate::error::{Error, Result, ensure_finite, ensure_len};
use crate::system::{Trace, TransformationSystem};
use crate::trajectory::Trajectory;
use crate::weights::Weights;

/// Where a movement starts and where it is pulled to.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Task {
    /// `y_0`.
    pub start: Vec<f64>,
    /// `ẏ_0`.
    pub start_velocity: Vec<f64>,
    /// `g`.
    pub goal: Vec<f64>,
}

/// The script starts 0.001 away from the first desired point, in every coordinate (`docs/reference.md` §2.1).
pub const REFERENCE_START_OFFSET: f64 = 0.001;

impl Task {
    /// The script's task for a trajectory: `y_0 = p_1 + 0.001`, `ẏ_0 = 0`, the trajectory's goal.
    #[must_use]
    pub fn reference(trajectory: &Trajectory) -> Self {
        Self {
            start: trajectory
                .point(0)
                .iter()
                .map(|p| p + REFERENCE_START_OFFSET)
                .collect(),
            start_velocity: vec![0.0; trajectory.dimensions()],
            goal: trajectory.goal().to_vec(),
        }
    }

    /// `D`.
    #[must_use]
    pub fn dimensions(&self) -> usize {
        self.goal.len()
    }

    /// Checks sizes and finiteness.
    ///
    /// # Errors
    /// [`Error::SizeMismatch`] or [`Error::NonFinite`].
    pub fn validate(&self) -> Result<()> {
        let d = self.goal.len();
        if d == 0 {
            return Err(Error::InvalidParameter {
                name: "dimensions",
                reason: "must be at least 1",
            });
        }
        ensure_len("start coordinates", d, self.start.len())?;
        ensure_len("start velocity coordinates", d, self.start_velocity.len())?;
        ensure_finite("start", &self.start)?;
        ensure_finite("start velocity", &self.start_velocity)?;
        ensure_finite("goal", &self.goal)
    }
}

/// A simulated movement: position and velocity at steps `0..=N`, acceleration and forcing at
/// steps `0..N`, each stored dimension-major (dimension `d`'s series is contiguous).
#[derive(Debug, Clone, PartialEq)]
pub struct Rollout {
    pub(crate) dimensions: usize,
    pub(crate) steps: usize,
    pub(crate) dt_secs: f64,
    pub(crate) position: Vec<f64>,
    pub(crate) velocity: Vec<f64>,
    pub(crate) acceleration: Vec<f64>,
    pub(crate) forcing: Vec<f64>,
}

impl Rollout {
    /// `D`.
    #[must_use]
    pub fn dimensions(&self) -> usize {
        self.dimensions
    }

    /// `N`, the number of steps (positions have `N + 1` samples).
    #[must_use]
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The step in seconds.
    #[must_use]
    pub fn dt_secs(&self) -> f64 {
        self.dt_secs
    }

    /// `y_d` at steps `0..=N`.
    #[must_use]
    pub fn position(&self, d: usize) -> &[f64] {
        &self.position[d * (self.steps + 1)..(d + 1) * (self.steps + 1)]
    }

    /// `ẏ_d` at steps `0..=N`.
    #[must_use]
    pub fn velocity(&self, d: usize) -> &[f64] {
        &self.velocity[d * (self.steps + 1)..(d + 1) * (self.steps + 1)]
    }

    /// `ÿ_d` at steps `0..N`.
    #[must_use]
    pub fn acceleration(&self, d: usize) -> &[f64] {
        &self.acceleration[d * self.steps..(d + 1) * self.steps]
    }

    /// `f_d` at steps `0..N`.
    #[must_use]
    pub fn forcing(&self, d: usize) -> &[f64] {
        &self.forcing[d * self.steps..(d + 1) * self.steps]
    }

    /// The position at step `k` as a point.
    #[must_use]
    pub fn point(&self, k: usize) -> Vec<f64> {
        (0..self.dimensions).map(|d| self.position(d)[k]).collect()
    }

    /// The last position `y_N`.
    #[must_use]
    pub fn end(&self) -> Vec<f64> {
        self.point(self.steps)
    }

    pub(crate) fn zeroed(dimensions: usize, steps: usize, dt_secs: f64) -> Self {
        Self {
            dimensions,
            steps,
            dt_secs,
            position: vec![0.0; dimensions * (steps + 1)],
            velocity: vec![0.0; dimensions * (steps + 1)],
            acceleration: vec![0.0; dimensions * steps],
            forcing: vec![0.0; dimensions * steps],
        }
    }

    /// The responses of `dimensions` to forcing kept elsewhere (the unit responses, whose
    /// forcing is the activations': [`Rollout::forcing`] is not for them), their storage
    /// reserved but holding none yet: the first `d` dimensions become usable (zero) with
    /// [`Rollout::zero_up_to`]`(d)`, so responses filled a few at a time touch their memory as
    /// they go.
    pub(crate) fn reserved_responses(dimensions: usize, steps: usize, dt_secs: f64) -> Self {
        let (m, n) = (dimensions * (steps + 1), dimensions * steps);
        Self {
            dimensions,
            steps,
            dt_secs,
            position: Vec::with_capacity(m),
            velocity: Vec::with_capacity(m),
            acceleration: Vec::with_capacity(n),
            forcing: Vec::new(),
        }
    }

    /// Makes the first `dimensions` responses of [`Rollout::reserved_responses`] usable, zero
    /// where they were not yet.
    pub(crate) fn zero_up_to(&mut self, dimensions: usize) {
        let d = dimensions.min(self.dimensions);
        let (m, n) = (self.steps + 1, self.steps);
        for (values, per) in [
            (&mut self.position, m),
            (&mut self.velocity, m),
            (&mut self.acceleration, n),
        ] {
            if values.len() < d * per {
                values.resize(d * per, 0.0);
            }
        }
    }

    /// Integrates every dimension from its stored forcing, up to four at a time
    /// ([`TransformationSystem::integrate_lanes`]); returns the first diverged step.
    ///
    /// `start[d]` is dimension `d`'s position and velocity at step 0, `goal[d]` its goal.
    pub(crate) fn integrate_all(
        &mut self,
        system: &TransformationSystem,
        start: &[(f64, f64)],
        goal: &[f64],
    ) -> Option<usize> {
        let forcing = core::mem::take(&mut self.forcing);
        let n = self.steps;
        let dimensions = self.dimensions;
        let bad = self.integrate_dimensions(system, 0, dimensions, start, goal, |d| {
            &forcing[d * n..(d + 1) * n]
        });
        self.forcing = forcing;
        bad
    }

    /// [`Rollout::integrate_all`] for the dimensions `from..to` only (`start` and `goal` are
    /// still indexed by dimension), dimension `d` driven by `forcing(d)` (`N` values). With
    /// `from` a multiple of four, and `to` too unless it is the last dimension, the dimensions go
    /// in the same groups of four as in one call for all, so they get the same bits.
    pub(crate) fn integrate_dimensions<'f>(
        &mut self,
        system: &TransformationSystem,
        from: usize,
        to: usize,
        start: &[(f64, f64)],
        goal: &[f64],
        forcing: impl Fn(usize) -> &'f [f64],
    ) -> Option<usize> {
        let to = to.min(self.dimensions).min(start.len()).min(goal.len());
        let mut first_bad: Option<usize> = None;
        let mut d = from;
        while d < to {
            let (lanes, bad) = match to - d {
                1 => (
                    1,
                    self.integrate_block::<1>(system, d, start, goal, &forcing),
                ),
                2 | 3 => (
                    2,
                    self.integrate_block::<2>(system, d, start, goal, &forcing),
                ),
                _ => (
                    4,
                    self.integrate_block::<4>(system, d, start, goal, &forcing),
                ),
            };
            d += lanes;
            first_bad = match (first_bad, bad) {
                (Some(a), Some(b)) => Some(a.min(b)),
                (a, b) => a.or(b),
            };
        }
        first_bad
    }

    /// Integrates dimensions `first .. first + L` together.
    fn integrate_block<'f, const L: usize>(
        &mut self,
        system: &TransformationSystem,
        first: usize,
        start: &[(f64, f64)],
        goal: &[f64],
        forcing: &impl Fn(usize) -> &'f [f64],
    ) -> Option<usize> {
        let (n, m) = (self.steps, self.steps + 1);
        let mut positions = self.position[first * m..(first + L) * m].chunks_exact_mut(m);
        let mut velocities = self.velocity[first * m..(first + L) * m].chunks_exact_mut(m);
        let mut accelerations = self.acceleration[first * n..(first + L) * n].chunks_exact_mut(n);
        let traces: [Trace<'_>; L] = core::array::from_fn(|_| Trace {
            position: positions.next().unwrap_or_default(),
            velocity: velocities.next().unwrap_or_default(),
            acceleration: accelerations.next().unwrap_or_default(),
        });
        system.integrate_lanes(
            core::array::from_fn(|l| start[first + l]),
            core::array::from_fn(|l| goal[first + l]),
            core::array::from_fn(|l| forcing(first + l)),
            traces,
        )
    }
}

/// Rolls out `f_d(k) = Σ_i w_{d,i} φ_i(k)` through eq. (1) (`docs/reference.md` §2.3 and §2.4).
///
/// # Errors
/// Size mismatches between the weights, activations and task; validation errors; or
/// [`Error::Diverged`] naming the first step whose position or velocity is not finite or beyond
/// 1e12.
pub fn rollout(
    system: &TransformationSystem,
    activations: &Activations,
    weights: &Weights,
    task: &Task,
) -> Result<Rollout> {
    system.validate()?;
    task.validate()?;
    ensure_len(
        "steps of the activations",
        system.steps,
        activations.steps(),
    )?;
    ensure_len(
        "weight rows (dimensions)",
        task.dimensions(),
        weights.dimensions(),
    )?;
    ensure_len(
        "weights per dimension",
        activations.kernels(),
        weights.kernels(),
    )?;
    let mut out = Rollout::zeroed(task.dimensions(), system.steps, system.dt_secs);
    let n = system.steps;
    crate::kernels::vector_width::widest(
        #[inline(always)]
        || {
            for (d, forcing) in out.forcing.chunks_exact_mut(n).enumerate() {
                activations.forcing_into(weights.row(d), forcing);
            }
        },
    );
    let start: Vec<(f64, f64)> = task
        .start
        .iter()
        .zip(&task.start_velocity)
        .map(|(y, v)| (*y, *v))
        .collect();
    let first_bad = out.integrate_all(system, &start, &task.goal);
    match first_bad {
        Some(step) => Err(Error::Diverged {
            step,
            quantity: "position or velocity",
        }),
        None => Ok(out),
    }
}
