//! A DMP in the form of the Python library movement_primitives (its `DMP` class), beside the
//! paper's ([`crate::Dmp`]), so that code written for that library gives the same numbers here.
//!
//! It differs from the paper's DMP (eqs. 1-4) in every constant and in its time base:
//! - the transformation system is `ÿ = (α_y (β_y (g − y) − T ẏ) + f) / T²`, with `T` the
//!   execution time and the gains `α_y = 25`, `β_y = 6.25` (critically damped, `β_y = α_y / 4`),
//!   where the paper has `τ ÿ = α_y (β_y (g − y) − ẏ) + f` with `α_y = 4`, `β_y = 1`, `τ = 1`;
//! - the phase is `z(t) = exp(−α_z t / T)` in closed form (the paper steps eq. 3 with Euler), with
//!   `α_z = −ln 0.01` so that `z(T) = 0.01`;
//! - the `K` Gaussians sit at the phase of `K` equally spaced times, `c_i = z(i T / (K − 1))`,
//!   and are as wide as puts each one at `0.8` of its peak at the next centre:
//!   `ψ_i(z) = exp(−h_i (z − c_i)²)` with `h_i = −ln 0.8 / (c_{i+1} − c_i)²` (the last one as
//!   wide as the one before);
//! - the forcing term is `f = z Σ_i w_i ψ_i / Σ_j ψ_j` (eq. 2's form);
//! - its open loop samples the times `0, dt, 2 dt, …` up to the execution time, and integrates
//!   between two samples with semi-implicit Euler in sub-steps of at most `int_dt` (0.001 s), the
//!   forcing taken at the end of each sub-step.
//!
//! The paper's DMP and its defaults are unchanged: this is a separate type.

use alloc::vec;
use alloc::vec::Vec;

use crate::error::{Error, Result, ensure_finite, ensure_len, ensure_positive};
use crate::kernels::exp;
use crate::math;
use crate::system::MAX_STEPS;
use crate::weights::{MAX_KERNELS, Weights};
use saddlepath_linalg::least_squares;

/// movement_primitives' damping `α_y`.
pub const COMPAT_ALPHA_Y: f64 = 25.0;
/// movement_primitives' stiffness `β_y` (`α_y / 4`: critically damped).
pub const COMPAT_BETA_Y: f64 = 6.25;
/// The value each Gaussian has at its neighbour's centre.
pub const COMPAT_OVERLAP: f64 = 0.8;
/// The phase at the end of the execution time, which sets `α_z = −ln` of it.
pub const COMPAT_GOAL_PHASE: f64 = 0.01;
/// The longest Euler sub-step of the integration (seconds).
pub const COMPAT_INT_DT: f64 = 0.001;

/// The most Euler sub-steps one open loop may take (keeps memory and time bounded).
const MAX_SUB_STEPS: f64 = 1e7;

/// movement_primitives' DMP (see the module documentation): its kernels and constants.
#[derive(Debug, Clone, PartialEq)]
pub struct CompatDmp {
    /// The execution time `T` (seconds): the phase reaches 0.01 then.
    pub execution_time: f64,
    /// The time between two samples of the open loop (seconds).
    pub dt: f64,
    /// The longest Euler sub-step (seconds).
    pub int_dt: f64,
    /// Damping `α_y`.
    pub alpha_y: f64,
    /// Stiffness `β_y`.
    pub beta_y: f64,
    /// The phase's decay `α_z`.
    pub alpha_z: f64,
    /// Kernel centres `c_i` in phase units.
    pub centres: Vec<f64>,
    /// Kernel precisions `h_i` (`ψ_i = exp(−h_i (z − c_i)²)`).
    pub widths: Vec<f64>,
}

/// An open loop: the sample times and the states there.
#[derive(Debug, Clone, PartialEq)]
pub struct CompatRollout {
    /// The sample times `0, dt, 2 dt, …` (seconds).
    pub times: Vec<f64>,
    /// The positions, row-major: one row of `D` values per sample.
    pub positions: Vec<f64>,
    /// The velocities, row-major as the positions.
    pub velocities: Vec<f64>,
}

/// How [`CompatDmp::imitate`] chooses the weights.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CompatLearner {
    /// The weights whose open loop comes closest to the demonstration at the open loop's own
    /// samples (least squares over the rollout, which is linear in the weights): no finite
    /// differences of the demonstration, and the integrator's own error is fitted too.
    #[default]
    RolloutFit,
    /// movement_primitives' own: the forces the demonstration needs (from `numpy.gradient`
    /// differences, the last velocity and acceleration set to zero), regressed on the kernels
    /// at the demonstration's times, with the ridge `λ` of `(X Xᵀ + λ I)⁺ X F`.
    Forces,
}

impl CompatDmp {
    /// movement_primitives' `DMP(n_dims, execution_time, dt, n_weights_per_dim)` with its default
    /// gains and sub-step.
    ///
    /// # Errors
    /// As [`CompatDmp::with_gains`].
    pub fn new(kernels: usize, execution_time: f64, dt: f64) -> Result<Self> {
        Self::with_gains(
            kernels,
            execution_time,
            dt,
            COMPAT_INT_DT,
            COMPAT_ALPHA_Y,
            COMPAT_BETA_Y,
        )
    }

    /// The DMP with every constant given.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `K` below 2 or above 5000, or a time or gain that is not
    /// finite and positive, or one that would need more than 10⁶ samples or 10⁷ sub-steps.
    pub fn with_gains(
        kernels: usize,
        execution_time: f64,
        dt: f64,
        int_dt: f64,
        alpha_y: f64,
        beta_y: f64,
    ) -> Result<Self> {
        if !(2..=MAX_KERNELS).contains(&kernels) {
            return Err(Error::InvalidParameter {
                name: "K",
                reason: "the number of weights per dimension must be between 2 and 5000",
            });
        }
        ensure_positive("execution_time", execution_time)?;
        ensure_positive("dt", dt)?;
        ensure_positive("int_dt", int_dt)?;
        ensure_positive("alpha_y", alpha_y)?;
        ensure_positive("beta_y", beta_y)?;
        if execution_time / dt > MAX_STEPS as f64 {
            return Err(Error::InvalidParameter {
                name: "dt",
                reason: "execution_time / dt must be at most 1000000 samples",
            });
        }
        if execution_time / int_dt > MAX_SUB_STEPS {
            return Err(Error::InvalidParameter {
                name: "int_dt",
                reason: "execution_time / int_dt must be at most 10000000 sub-steps",
            });
        }
        let alpha_z = -math::ln(COMPAT_GOAL_PHASE);
        let mut dmp = Self {
            execution_time,
            dt,
            int_dt,
            alpha_y,
            beta_y,
            alpha_z,
            centres: vec![0.0; kernels],
            widths: vec![0.0; kernels],
        };
        // movement_primitives' `ForcingTerm._init_rbfs`, in its order of operations.
        let log_overlap = -math::ln(COMPAT_OVERLAP);
        let step = execution_time / (kernels - 1) as f64;
        dmp.centres[0] = dmp.phase(0.0);
        for i in 1..kernels {
            dmp.centres[i] = dmp.phase(i as f64 * step);
            let diff = dmp.centres[i] - dmp.centres[i - 1];
            dmp.widths[i - 1] = log_overlap / (diff * diff);
        }
        dmp.widths[kernels - 1] = dmp.widths[kernels - 2];
        Ok(dmp)
    }

    /// `K`.
    #[must_use]
    pub fn kernels(&self) -> usize {
        self.centres.len()
    }

    /// The phase `z(t) = exp(−α_z t / T)`.
    #[must_use]
    pub fn phase(&self, t: f64) -> f64 {
        exp::exp(-self.alpha_z * t / self.execution_time)
    }

    /// The normalised Gaussians `ψ_i(z) / Σ_j ψ_j(z)` at phase `z`, into `out` (`K` values).
    pub fn normalised_kernels(&self, z: f64, out: &mut [f64]) {
        let mut sum = 0.0;
        for ((o, c), h) in out.iter_mut().zip(&self.centres).zip(&self.widths) {
            let d = z - c;
            *o = exp::exp(-h * (d * d));
            sum += *o;
        }
        for o in out.iter_mut() {
            *o /= sum;
        }
    }

    /// The sample times of an open loop that runs `run_t` seconds: `i dt` for
    /// `i < ⌈(run_t + dt) / dt⌉` (numpy's `arange(0, run_t + dt, dt)`).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a `run_t` that is not finite and positive, or that would
    /// need more than 10⁶ samples or 10⁷ sub-steps.
    pub fn times(&self, run_t: f64) -> Result<Vec<f64>> {
        ensure_positive("run_t", run_t)?;
        let count = libm::ceil((run_t + self.dt) / self.dt);
        if count > MAX_STEPS as f64 || run_t / self.int_dt > MAX_SUB_STEPS {
            return Err(Error::InvalidParameter {
                name: "run_t",
                reason: "the run would need more than 1000000 samples or 10000000 sub-steps",
            });
        }
        Ok((0..count as usize).map(|i| i as f64 * self.dt).collect())
    }

    /// Checks weights against this DMP and `D`.
    fn ensure_weights(&self, weights: &Weights, dims: usize) -> Result<()> {
        ensure_len("weight rows (dimensions)", dims, weights.dimensions())?;
        ensure_len("weights per dimension", self.kernels(), weights.kernels())
    }

    /// Integrates from `last_t` to `t` (movement_primitives' `dmp_step_euler`): sub-steps of
    /// `int_dt`, the last one shorter so that it ends at `t`, each taking the acceleration at the
    /// current state with the forcing at the sub-step's end, then `ẏ += ÿ δ`, `y += ẏ δ`.
    /// Nothing happens for `t ≤ 0` (the start).
    ///
    /// # Errors
    /// Size mismatches; [`Error::NonFinite`] for a non-finite time, goal or state;
    /// [`Error::Diverged`] when the state leaves the finite range.
    pub fn step(
        &self,
        weights: &Weights,
        last_t: f64,
        t: f64,
        goal: &[f64],
        position: &mut [f64],
        velocity: &mut [f64],
    ) -> Result<()> {
        let mut table = CompatSchedule::default();
        self.step_reusing(&mut table, weights, last_t, t, goal, position, velocity)
    }

    /// [`CompatDmp::step`] without the checks.
    #[allow(clippy::too_many_arguments)]
    fn integrate(
        &self,
        weights: &Weights,
        last_t: f64,
        t: f64,
        goal: &[f64],
        position: &mut [f64],
        velocity: &mut [f64],
        kernels: &mut [f64],
        scratch: &mut Scratch,
    ) {
        if t <= 0.0 {
            return;
        }
        let mut current = last_t;
        while current < t {
            let dt = if t - current < self.int_dt {
                t - current
            } else {
                self.int_dt
            };
            current += dt;
            let z = scratch.kernels_at(self, current, kernels);
            self.euler_substep(weights, z, kernels, dt, goal, position, velocity);
        }
    }

    /// The open loop from `start` (at rest) toward `goal` for `run_t` seconds (the execution time
    /// if `None`): movement_primitives' `open_loop(step_function="euler")`.
    ///
    /// # Errors
    /// As [`CompatDmp::times`] and [`CompatDmp::step`].
    pub fn open_loop(
        &self,
        weights: &Weights,
        start: &[f64],
        goal: &[f64],
        run_t: Option<f64>,
    ) -> Result<CompatRollout> {
        let dims = goal.len();
        self.ensure_weights(weights, dims)?;
        ensure_len("start coordinates", dims, start.len())?;
        ensure_finite("start", start)?;
        ensure_finite("goal", goal)?;
        if let Ok(schedule) = self.schedule(run_t) {
            return self.open_loop_scheduled(&schedule, weights, start, goal);
        }
        let times = self.times(run_t.unwrap_or(self.execution_time))?;
        let mut positions = Vec::with_capacity(times.len() * dims);
        let mut velocities = Vec::with_capacity(times.len() * dims);
        let mut y = start.to_vec();
        let mut yd = vec![0.0; dims];
        positions.extend_from_slice(&y);
        velocities.extend_from_slice(&yd);
        let mut kernels = vec![0.0; self.kernels()];
        let mut scratch = Scratch::new(self.kernels());
        for pair in times.windows(2) {
            self.integrate(
                weights,
                pair[0],
                pair[1],
                goal,
                &mut y,
                &mut yd,
                &mut kernels,
                &mut scratch,
            );
            positions.extend_from_slice(&y);
            velocities.extend_from_slice(&yd);
        }
        checked_rollout(times, positions, velocities, dims)
    }

    /// Weights for a demonstration: `times` (`L` increasing values) and `points` (row-major
    /// `L × D`), by `learner`; the movement then starts at the first point and ends at the last.
    /// The demonstration's span is mapped onto the execution time (as movement_primitives does).
    /// `regularization` is the ridge `λ` of [`CompatLearner::Forces`], and for
    /// [`CompatLearner::RolloutFit`] the same `λ` on `‖W‖²` relative to the problem's scale.
    ///
    /// # Errors
    /// [`Error::SizeMismatch`] for `points` that are not `L × D`; [`Error::NonFinite`];
    /// [`Error::InvalidParameter`] for fewer than two samples, times that do not increase, or a
    /// negative `regularization`; [`Error::Degenerate`] when the least squares has no solution.
    pub fn imitate(
        &self,
        times: &[f64],
        points: &[f64],
        dims: usize,
        regularization: f64,
        learner: CompatLearner,
    ) -> Result<Weights> {
        check_demonstration(times, points, dims, regularization)?;
        match learner {
            CompatLearner::Forces => self.imitate_forces(times, points, dims, regularization),
            CompatLearner::RolloutFit => {
                let schedule = self.schedule(None)?;
                self.fit_rollout(&schedule, times, points, dims, regularization)
            }
        }
    }

    /// [`CompatDmp::imitate`] with [`CompatLearner::RolloutFit`] on this DMP's precomputed
    /// [`CompatDmp::schedule`]`(None)` (the same weights).
    ///
    /// # Errors
    /// As [`CompatDmp::imitate`].
    pub fn imitate_scheduled(
        &self,
        schedule: &CompatSchedule,
        times: &[f64],
        points: &[f64],
        dims: usize,
        regularization: f64,
    ) -> Result<Weights> {
        check_demonstration(times, points, dims, regularization)?;
        self.fit_rollout(schedule, times, points, dims, regularization)
    }

    /// movement_primitives' `dmp_imitate` (see [`CompatLearner::Forces`]).
    fn imitate_forces(
        &self,
        times: &[f64],
        points: &[f64],
        dims: usize,
        regularization: f64,
    ) -> Result<Weights> {
        let l = times.len();
        let k = self.kernels();
        let span = times[l - 1] - times[0];
        let dt = gradient(times);
        let (start, goal) = (&points[..dims], &points[(l - 1) * dims..]);
        // F, column-major `L × D`.
        let mut forces = vec![0.0; l * dims];
        for d in 0..dims {
            let y: Vec<f64> = (0..l).map(|j| points[j * dims + d]).collect();
            let mut yd: Vec<f64> = gradient(&y).iter().zip(&dt).map(|(g, h)| g / h).collect();
            yd[l - 1] = 0.0;
            let mut ydd: Vec<f64> = gradient(&yd).iter().zip(&dt).map(|(g, h)| g / h).collect();
            ydd[l - 1] = 0.0;
            for j in 0..l {
                forces[d * l + j] = span * span * ydd[j]
                    - self.alpha_y * (self.beta_y * (goal[d] - y[j]) - yd[j] * span);
            }
        }
        let _ = start;
        // X, `K × L`: the kernels at the demonstration's phase, times the phase.
        let mut x = vec![0.0; k * l];
        let mut column = vec![0.0; k];
        for (j, t) in times.iter().enumerate() {
            let z = math::exp(-self.alpha_z * (t - times[0]) / span);
            self.normalised_kernels(z, &mut column);
            for i in 0..k {
                x[i * l + j] = z * column[i];
            }
        }
        // (X Xᵀ + λ I) W = X F, column-major `K × K` and `K × D`.
        let mut a = vec![0.0; k * k];
        for r in 0..k {
            for c in 0..k {
                let dot: f64 = (0..l).map(|j| x[r * l + j] * x[c * l + j]).sum();
                a[c * k + r] = dot + if r == c { regularization } else { 0.0 };
            }
        }
        let mut b = vec![0.0; k * dims];
        for d in 0..dims {
            for r in 0..k {
                b[d * k + r] = (0..l).map(|j| x[r * l + j] * forces[d * l + j]).sum();
            }
        }
        solved_weights(&mut a, &mut b, k, k, dims)
    }

    /// The rollout fit (see [`CompatLearner::RolloutFit`]).
    fn fit_rollout(
        &self,
        schedule: &CompatSchedule,
        times: &[f64],
        points: &[f64],
        dims: usize,
        regularization: f64,
    ) -> Result<Weights> {
        let l = times.len();
        let k = self.kernels();
        let samples = schedule.times.clone();
        let rows = samples.len() - 1;
        let (start, goal) = (&points[..dims], &points[(l - 1) * dims..]);
        // The open loop is linear in the weights: `y = y_free + Σ_i w_i G_i`, with `G_i` the
        // response to a unit weight on kernel `i` from rest at 0 toward 0 (the same for every
        // dimension).
        let mut a = vec![0.0; (rows + k) * k];
        let time = self.execution_time;
        let time_squared = time * time;
        // All `K` responses advance together: independent chains, so the steps pipeline.
        let (mut y, mut yd) = (vec![0.0; k], vec![0.0; k]);
        let mut from = 0;
        for (r, end) in schedule.ends.iter().enumerate() {
            for s in from..*end {
                let (z, dt) = (schedule.phases[s], schedule.steps[s]);
                let column = &schedule.kernels[s * k..(s + 1) * k];
                for ((y, yd), v) in y.iter_mut().zip(yd.iter_mut()).zip(column) {
                    let f = z * v;
                    let ydd =
                        (self.alpha_y * (self.beta_y * (0.0 - *y) - time * *yd) + f) / time_squared;
                    *yd += dt * ydd;
                    *y += dt * *yd;
                }
            }
            from = *end;
            for (i, v) in y.iter().enumerate() {
                a[i * (rows + k) + r] = *v;
            }
        }
        let free = Weights::zeros(dims, k)?;
        let free_run = self.open_loop_scheduled(schedule, &free, start, goal)?;
        let mut b = vec![0.0; (rows + k) * dims];
        let span = times[l - 1] - times[0];
        for (r, t) in samples.iter().skip(1).enumerate() {
            // The demonstration at the same fraction of its span.
            let s = times[0] + (t / self.execution_time).min(1.0) * span;
            let j = times.partition_point(|v| *v <= s).clamp(1, l - 1);
            let u = ((s - times[j - 1]) / (times[j] - times[j - 1])).clamp(0.0, 1.0);
            for d in 0..dims {
                let p = points[(j - 1) * dims + d] * (1.0 - u) + points[j * dims + d] * u;
                b[d * (rows + k) + r] = p - free_run.positions[(r + 1) * dims + d];
            }
        }
        // The ridge rows `√λ s I`, `s` the largest column norm.
        if regularization > 0.0 {
            let scale = (0..k)
                .map(|i| {
                    math::sqrt(
                        a[i * (rows + k)..i * (rows + k) + rows]
                            .iter()
                            .map(|v| v * v)
                            .sum::<f64>(),
                    )
                })
                .fold(0.0, f64::max);
            for i in 0..k {
                a[i * (rows + k) + rows + i] = math::sqrt(regularization) * scale;
            }
        }
        solved_weights(&mut a, &mut b, rows + k, k, dims)
    }
}

/// The Euler sub-steps of a run between given sample times, with the phase and normalised
/// kernels at the end of each: computed once, they serve every dimension and every unit
/// response of a fit. The numbers are those of integrating step by step.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CompatSchedule {
    /// The sample times.
    times: Vec<f64>,
    /// Where each sample's sub-steps end in `steps` (sample `i + 1`'s are
    /// `ends[i - 1]..ends[i]`, the first from 0).
    ends: Vec<usize>,
    /// Each sub-step's length.
    steps: Vec<f64>,
    /// Each sub-step's phase at its end.
    phases: Vec<f64>,
    /// The normalised kernels at the end of each sub-step, `K` a sub-step.
    kernels: Vec<f64>,
}

impl CompatSchedule {
    /// The sample times.
    #[must_use]
    pub fn times(&self) -> &[f64] {
        &self.times
    }
}

/// The largest schedule kept in memory (values), about 64 MB.
const MAX_SCHEDULE_VALUES: usize = 8_000_000;

impl CompatDmp {
    /// The sub-steps of an open loop of `run_t` seconds (the execution time if `None`).
    ///
    /// # Errors
    /// As [`CompatDmp::times`], and [`Error::InvalidParameter`] for a run whose schedule would
    /// hold more than 8·10⁶ values.
    pub fn schedule(&self, run_t: Option<f64>) -> Result<CompatSchedule> {
        let times = self.times(run_t.unwrap_or(self.execution_time))?;
        self.tabulate(times)
    }

    /// The sub-steps between consecutive `times` (see [`CompatDmp::schedule`]).
    fn tabulate(&self, times: Vec<f64>) -> Result<CompatSchedule> {
        let mut schedule = CompatSchedule {
            times,
            ..CompatSchedule::default()
        };
        self.tabulate_into(&mut schedule)?;
        Ok(schedule)
    }

    /// Fills `schedule`'s sub-steps for its `times`, reusing its storage.
    fn tabulate_into(&self, schedule: &mut CompatSchedule) -> Result<()> {
        let k = self.kernels();
        let times = &schedule.times;
        let span = times.last().copied().unwrap_or(0.0) - times.first().copied().unwrap_or(0.0);
        let estimate = (span / self.int_dt) as usize + times.len();
        if estimate.saturating_mul(k + 2) > MAX_SCHEDULE_VALUES {
            return Err(Error::InvalidParameter {
                name: "run_t",
                reason: "the run is too long to tabulate: step it instead",
            });
        }
        schedule.ends.clear();
        schedule.steps.clear();
        schedule.phases.clear();
        schedule.kernels.clear();
        // The sub-steps, as `step` takes them, and the exponents of their end phases.
        for i in 1..schedule.times.len() {
            let (last_t, t) = (schedule.times[i - 1], schedule.times[i]);
            if t > 0.0 {
                let mut current = last_t;
                while current < t {
                    let dt = if t - current < self.int_dt {
                        t - current
                    } else {
                        self.int_dt
                    };
                    current += dt;
                    schedule.steps.push(dt);
                    schedule
                        .phases
                        .push(-self.alpha_z * current / self.execution_time);
                }
            }
            schedule.ends.push(schedule.steps.len());
        }
        // The phases and the kernels in whole-series passes (one batch `exp` each): the same
        // operations on each value as `phase` and `normalised_kernels`.
        exp::exp_in_place(&mut schedule.phases);
        schedule.kernels.resize(schedule.phases.len() * k, 0.0);
        for (column, z) in schedule.kernels.chunks_exact_mut(k).zip(&schedule.phases) {
            for ((v, c), h) in column.iter_mut().zip(&self.centres).zip(&self.widths) {
                let d = z - c;
                *v = -h * (d * d);
            }
        }
        exp::exp_in_place(&mut schedule.kernels);
        for column in schedule.kernels.chunks_exact_mut(k) {
            let mut sum = 0.0;
            for v in column.iter() {
                sum += *v;
            }
            for v in column.iter_mut() {
                *v /= sum;
            }
        }
        Ok(())
    }

    /// [`CompatDmp::step`] with `table`'s storage reused for the step's sub-steps (for a
    /// control loop: no allocation once the table has grown to a step's size).
    ///
    /// # Errors
    /// As [`CompatDmp::step`].
    #[allow(clippy::too_many_arguments)]
    pub fn step_reusing(
        &self,
        table: &mut CompatSchedule,
        weights: &Weights,
        last_t: f64,
        t: f64,
        goal: &[f64],
        position: &mut [f64],
        velocity: &mut [f64],
    ) -> Result<()> {
        let dims = goal.len();
        self.ensure_weights(weights, dims)?;
        ensure_len("position coordinates", dims, position.len())?;
        ensure_len("velocity coordinates", dims, velocity.len())?;
        ensure_finite("times", &[last_t, t])?;
        ensure_finite("goal", goal)?;
        ensure_finite("position", position)?;
        ensure_finite("velocity", velocity)?;
        table.times.clear();
        table.times.extend_from_slice(&[last_t, t]);
        self.tabulate_into(table)?;
        self.advance(table, 0, weights, goal, position, velocity);
        if position
            .iter()
            .chain(velocity.iter())
            .any(|v| crate::error::diverged(*v))
        {
            return Err(Error::Diverged {
                step: 0,
                quantity: "position or velocity",
            });
        }
        Ok(())
    }

    /// One Euler sub-step of `dt` of movement_primitives' transformation system, every
    /// dimension: `T² ÿ = α_y (β_y (g − y) − T ẏ) + z Σ_i w_i ψ_i` with the phase `z` and the
    /// kernel values `kernels` at the sub-step's end, then `ẏ += dt ÿ`, `y += dt ẏ`.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn euler_substep(
        &self,
        weights: &Weights,
        z: f64,
        kernels: &[f64],
        dt: f64,
        goal: &[f64],
        position: &mut [f64],
        velocity: &mut [f64],
    ) {
        let time = self.execution_time;
        let time_squared = time * time;
        for (d, (y, yd)) in position.iter_mut().zip(velocity.iter_mut()).enumerate() {
            let mut dot = 0.0;
            for (w, k) in weights.row(d).iter().zip(kernels) {
                dot += w * k;
            }
            let f = z * dot;
            let ydd =
                (self.alpha_y * (self.beta_y * (goal[d] - *y) - time * *yd) + f) / time_squared;
            *yd += dt * ydd;
            *y += dt * *yd;
        }
    }

    /// Integrates sample `sample`'s sub-steps of `schedule` from the state given.
    fn advance(
        &self,
        schedule: &CompatSchedule,
        sample: usize,
        weights: &Weights,
        goal: &[f64],
        position: &mut [f64],
        velocity: &mut [f64],
    ) {
        let k = self.kernels();
        let from = match sample {
            0 => 0,
            _ => schedule.ends.get(sample - 1).copied().unwrap_or(0),
        };
        let end = schedule.ends.get(sample).copied().unwrap_or(from);
        for s in from..end {
            let (z, dt) = (schedule.phases[s], schedule.steps[s]);
            let column = &schedule.kernels[s * k..(s + 1) * k];
            self.euler_substep(weights, z, column, dt, goal, position, velocity);
        }
    }

    /// [`CompatDmp::open_loop`] on a precomputed [`CompatDmp::schedule`] (the same numbers).
    ///
    /// # Errors
    /// As [`CompatDmp::open_loop`].
    pub fn open_loop_scheduled(
        &self,
        schedule: &CompatSchedule,
        weights: &Weights,
        start: &[f64],
        goal: &[f64],
    ) -> Result<CompatRollout> {
        let dims = goal.len();
        self.ensure_weights(weights, dims)?;
        ensure_len("start coordinates", dims, start.len())?;
        ensure_finite("start", start)?;
        ensure_finite("goal", goal)?;
        let samples = schedule.times.len();
        let mut positions = Vec::with_capacity(samples * dims);
        let mut velocities = Vec::with_capacity(samples * dims);
        let (mut y, mut yd) = (start.to_vec(), vec![0.0; dims]);
        positions.extend_from_slice(&y);
        velocities.extend_from_slice(&yd);
        for sample in 0..schedule.ends.len() {
            self.advance(schedule, sample, weights, goal, &mut y, &mut yd);
            positions.extend_from_slice(&y);
            velocities.extend_from_slice(&yd);
        }
        checked_rollout(schedule.times.clone(), positions, velocities, dims)
    }
}

/// A rollout of `times` with its positions and velocities (row-major, `dims` a row), or the
/// first sample where either diverged.
fn checked_rollout(
    times: Vec<f64>,
    positions: Vec<f64>,
    velocities: Vec<f64>,
    dims: usize,
) -> Result<CompatRollout> {
    if let Some(index) = positions
        .iter()
        .chain(velocities.iter())
        .position(|v| crate::error::diverged(*v))
    {
        return Err(Error::Diverged {
            step: (index % positions.len()) / dims.max(1),
            quantity: "position or velocity",
        });
    }
    Ok(CompatRollout {
        times,
        positions,
        velocities,
    })
}

/// The phase and normalised kernels of the last sub-step's time, kept so that the unit
/// responses of a fit and every dimension of a step share them.
struct Scratch {
    time: f64,
    phase: f64,
    kernels: Vec<f64>,
}

impl Scratch {
    fn new(k: usize) -> Self {
        Self {
            time: f64::NAN,
            phase: 0.0,
            kernels: vec![0.0; k],
        }
    }

    /// The phase at `t`, with the normalised kernels there written to `out`.
    fn kernels_at(&mut self, dmp: &CompatDmp, t: f64, out: &mut [f64]) -> f64 {
        if t.to_bits() != self.time.to_bits() {
            self.time = t;
            self.phase = dmp.phase(t);
            dmp.normalised_kernels(self.phase, &mut self.kernels);
        }
        out.copy_from_slice(&self.kernels);
        self.phase
    }
}

/// The checks of [`CompatDmp::imitate`].
fn check_demonstration(
    times: &[f64],
    points: &[f64],
    dims: usize,
    regularization: f64,
) -> Result<()> {
    if dims == 0 {
        return Err(Error::InvalidParameter {
            name: "dimensions",
            reason: "must be at least 1",
        });
    }
    ensure_len(
        "demonstration values (samples × dimensions)",
        times.len() * dims,
        points.len(),
    )?;
    ensure_finite("times", times)?;
    ensure_finite("positions", points)?;
    if times.len() < 2 {
        return Err(Error::InvalidParameter {
            name: "T",
            reason: "a demonstration needs at least two samples",
        });
    }
    if times.windows(2).any(|w| w[1] <= w[0]) {
        return Err(Error::InvalidParameter {
            name: "T",
            reason: "the times must increase strictly",
        });
    }
    if !(regularization >= 0.0 && regularization.is_finite()) {
        return Err(Error::InvalidParameter {
            name: "regularization_coefficient",
            reason: "must be finite and at least 0",
        });
    }
    Ok(())
}

/// numpy's `gradient` with unit spacing: one-sided at the ends, central inside.
fn gradient(values: &[f64]) -> Vec<f64> {
    let n = values.len();
    (0..n)
        .map(|j| match j {
            0 => values[1] - values[0],
            _ if j == n - 1 => values[n - 1] - values[n - 2],
            _ => (values[j + 1] - values[j - 1]) / 2.0,
        })
        .collect()
}

/// The least squares `A X = B` (column-major `rows × k`, `rows × dims`) as `D × K` weights.
fn solved_weights(
    a: &mut [f64],
    b: &mut [f64],
    rows: usize,
    k: usize,
    dims: usize,
) -> Result<Weights> {
    let tolerance = (rows.max(k) as f64) * f64::EPSILON;
    let solved = least_squares::solve(a, b, rows, k, tolerance).ok_or(Error::Degenerate {
        reason: "the least-squares solution is not finite",
    })?;
    if solved.solution.iter().any(|v| !v.is_finite()) {
        return Err(Error::Degenerate {
            reason: "the least-squares solution is not finite",
        });
    }
    let rows_out: Vec<Vec<f64>> = solved
        .solution
        .chunks_exact(k)
        .take(dims)
        .map(<[f64]>::to_vec)
        .collect();
    Weights::from_rows(&rows_out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernels_are_placed_as_movement_primitives_places_them() {
        let dmp = CompatDmp::new(10, 1.0, 0.01).expect("valid");
        assert!((dmp.alpha_z - 4.605_170_185_988_091).abs() < 1e-15);
        assert_eq!(dmp.centres[0], 1.0);
        assert!((dmp.centres[9] - 0.01).abs() < 1e-15, "last centre at z(T)");
        assert!((dmp.widths[0] - 1.391_057_70).abs() < 1e-7, "h_1");
        assert_eq!(dmp.widths[9], dmp.widths[8]);
    }

    #[test]
    fn open_loop_samples_every_dt_up_to_the_execution_time() {
        let dmp = CompatDmp::new(10, 1.0, 0.01).expect("valid");
        let w = Weights::zeros(2, 10).expect("valid");
        let run = dmp
            .open_loop(&w, &[0.0, 1.0], &[1.0, 0.0], None)
            .expect("runs");
        assert_eq!(run.times.len(), 101);
        assert_eq!(run.positions.len(), 202);
        let end = &run.positions[200..];
        assert!(
            (end[0] - 1.0).abs() < 0.01 && end[1].abs() < 0.01,
            "{end:?}"
        );
    }

    #[test]
    fn rollout_fit_follows_a_demonstration() {
        let dmp = CompatDmp::new(10, 1.0, 0.01).expect("valid");
        let n = 1000;
        let times: Vec<f64> = (0..n).map(|j| j as f64 / (n - 1) as f64).collect();
        let points: Vec<f64> = times
            .iter()
            .flat_map(|t| {
                let s = math::sin(core::f64::consts::PI * t);
                [0.5 * math::cos(2.0 * core::f64::consts::PI * t), s * s]
            })
            .collect();
        for learner in [CompatLearner::RolloutFit, CompatLearner::Forces] {
            let w = dmp.imitate(&times, &points, 2, 0.0, learner).expect("fits");
            let run = dmp
                .open_loop(&w, &points[..2], &points[2 * (n - 1)..], None)
                .expect("runs");
            let worst = run
                .times
                .iter()
                .enumerate()
                .map(|(r, t)| {
                    let j = math::round(t * (n - 1) as f64) as usize;
                    let j = j.min(n - 1);
                    (0..2)
                        .map(|d| math::abs(run.positions[r * 2 + d] - points[j * 2 + d]))
                        .fold(0.0, f64::max)
                })
                .fold(0.0, f64::max);
            assert!(worst < 0.02, "{learner:?}: largest error {worst}");
        }
    }

    #[test]
    fn the_tabulated_open_loop_is_the_stepped_one_bit_for_bit() {
        let dmp = CompatDmp::new(7, 1.3, 0.013).expect("valid");
        let rows: Vec<Vec<f64>> = (0..2)
            .map(|d| {
                (0..7)
                    .map(|i| (i as f64 - 3.0) * (d as f64 + 1.5) * 40.0)
                    .collect()
            })
            .collect();
        let w = Weights::from_rows(&rows).expect("valid");
        let (start, goal) = ([0.2, -0.4], [1.0, 0.5]);
        let run = dmp.open_loop(&w, &start, &goal, None).expect("runs");
        let (mut y, mut yd) = (start.to_vec(), vec![0.0; 2]);
        for (i, pair) in run.times.windows(2).enumerate() {
            dmp.step(&w, pair[0], pair[1], &goal, &mut y, &mut yd)
                .expect("steps");
            for (d, value) in y.iter().enumerate() {
                assert_eq!(
                    value.to_bits(),
                    run.positions[(i + 1) * 2 + d].to_bits(),
                    "sample {i} dimension {d}"
                );
            }
        }
    }

    #[test]
    fn bad_input_is_refused() {
        assert!(CompatDmp::new(1, 1.0, 0.01).is_err(), "K = 1");
        assert!(CompatDmp::new(10, -1.0, 0.01).is_err(), "negative time");
        assert!(CompatDmp::new(10, 1.0, f64::NAN).is_err(), "NaN dt");
        let dmp = CompatDmp::new(10, 1.0, 0.01).expect("valid");
        let w = Weights::zeros(2, 10).expect("valid");
        assert!(
            dmp.open_loop(&w, &[0.0], &[1.0], None).is_err(),
            "1-D task, 2-D weights"
        );
        assert!(
            dmp.imitate(&[0.0, 0.0], &[0.0, 1.0], 1, 0.0, CompatLearner::Forces)
                .is_err(),
            "times that do not increase"
        );
    }
}
