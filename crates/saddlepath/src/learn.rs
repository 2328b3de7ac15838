//! Batch learning of the weights: the script's least squares (`docs/reference.md` §2.7) and a rollout fit.

use alloc::vec;
use alloc::vec::Vec;

use nalgebra::DMatrix;
use saddlepath_linalg::least_squares;

use crate::activations::Activations;
use crate::cost::sample_in_time;
use crate::dmp::Dmp;
use crate::error::{Error, Result, all_finite, ensure_len};
use crate::grid::linspace;
use crate::kernels::exp;
use crate::kernels::smp::ChannelInPieces;
use crate::linear::LinearRollout;
use crate::math;
use crate::rollout::Task;
use crate::smp::Smp;
use crate::system::TransformationSystem;
use crate::trajectory::Trajectory;
use crate::weights::Weights;
use crate::work::Resumable;

mod in_steps;
mod refit;
mod routes;

pub use in_steps::LearningInPieces;
pub use refit::Factored;
pub use routes::{RouteDemo, RoutesLearned, routes_fit};

/// A learner's least squares gave no finite solution.
const NOT_FINITE: Error = Error::Degenerate {
    reason: "the least-squares solution is not finite",
};

/// A learning problem with a value that is not finite.
const NOT_FINITE_PROBLEM: Error = Error::Degenerate {
    reason: "the learning problem holds non-finite values (is the path too fast for dt?)",
};

/// Learned weights and how well they fit the learning problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Learned {
    /// The weights, `D × K`.
    pub weights: Weights,
    /// `‖A W − b‖²_F` of the least-squares problem (the script's "meanerror" for the DMP).
    pub residual: f64,
    /// The numerical rank of the design matrix (`< K` means a minimum-norm solution was taken).
    pub rank: usize,
}

/// The path resampled at every step of `system` (`N + 1` points, moving linearly between the
/// given ones, each reached at `t_j = linspace(0, N·dt, L)`), with the same goal: a learning
/// grid as fine as the rollout's, for the batch learners.
///
/// The script learns on the path's own `L` points (`docs/reference.md` §2.7). With designed
/// timing a saddle may last only a few of those samples, and the least squares then never sees
/// the handovers between them (where the activations' sum dips), so the learned SMP grows
/// worse as `K` grows; on the step grid it improves (tests: the circle and heart at K = 10, 20,
/// 40).
///
/// # Errors
/// As [`Trajectory::new`] (for a path too short or degenerate) or a system's validation.
pub fn step_grid(trajectory: &Trajectory, system: &TransformationSystem) -> Result<Trajectory> {
    system.validate()?;
    let flat = sample_in_time(trajectory, system.steps, system.dt_secs);
    Trajectory::new(trajectory.dimensions(), flat, trajectory.goal().to_vec())
}

/// The learning grid: one equal time step per point, `t_j = linspace(0, N·dt, L)`.
#[must_use]
pub fn learning_times(system: &TransformationSystem, points: usize) -> Vec<f64> {
    linspace(0.0, system.duration_secs(), points)
}

/// The desired forcing `fd_j = τ ÿd_j − α_y (β_y (g − p_j) − ẏd_j)`, row-major `L × D`, from
/// backward differences with `ẏd_1 = ÿd_1 = 0` (`docs/reference.md` §2.7; `ÿd_2` spikes, as in the script).
#[must_use]
pub fn desired_forcing(system: &TransformationSystem, trajectory: &Trajectory) -> Vec<f64> {
    let dims = trajectory.dimensions();
    let t = learning_times(system, trajectory.len());
    let (points, goal) = (trajectory.as_flat(), trajectory.goal());
    let (alpha, beta, tau) = (system.alpha_y, system.beta_y, system.tau);
    let mut forcing = vec![0.0; points.len()];
    // Row j needs the velocities of rows j and j − 1; both come from three consecutive points.
    let mut velocity_before = vec![0.0; dims];
    for (j, (row, p)) in forcing
        .chunks_exact_mut(dims)
        .zip(points.chunks_exact(dims))
        .enumerate()
    {
        let h = if j == 0 { 0.0 } else { t[j] - t[j - 1] };
        let previous = if j == 0 {
            p
        } else {
            &points[(j - 1) * dims..j * dims]
        };
        for ((((f, y), y_before), g), v_before) in row
            .iter_mut()
            .zip(p)
            .zip(previous)
            .zip(goal)
            .zip(velocity_before.iter_mut())
        {
            let (velocity, acceleration) = if j == 0 {
                (0.0, 0.0)
            } else {
                let v = (y - y_before) / h;
                (v, (v - *v_before) / h)
            };
            *v_before = velocity;
            *f = tau * acceleration - alpha * (beta * (g - y) - velocity);
        }
    }
    forcing
}

/// The script's DMP learning: `A = x̂ ⊙ Ψ`, `b = (Σ_i Ψ_i) fd`, `W = A \ b`, with the continuous
/// phase `x̂_j = x_0 exp(−α_x t_j / τ)` (`docs/reference.md` §2.7).
///
/// # Errors
/// Validation errors; [`Error::Degenerate`] when the problem has no usable solution.
///
/// When the Gaussians are local ([`crate::dmp::KernelWidths::Local`], or few enough to barely
/// overlap) and `K` is larger than the dense solvers handle fast, the problem is built as
/// banded rows and solved by Givens QR in `O(L W²)` for `W` kernels a sample
/// (`docs/reference.md` §7.2); a problem that is not clearly of full rank there goes to the dense
/// minimum-norm solver as every other does.
pub fn reference_dmp(
    system: &TransformationSystem,
    dmp: &Dmp,
    trajectory: &Trajectory,
) -> Result<Learned> {
    LearningInPieces::dmp_reference(system, dmp, trajectory)?.finish()
}

/// The script's DMP learning problem with a ridge term: `min ‖A W − b‖² + λ ‖W‖²` with
/// `λ = (ridge · max_i ‖A_i‖)²` (`A_i` the design matrix's columns), so `ridge` is relative to
/// the problem's scale. Well posed at any `K` (more kernels than samples included), where the
/// minimum-norm solution of [`reference_dmp`] depends on where the rank is cut; banded and linear
/// in `K` with local Gaussians; with wide ones (the paper's widths) the ridge is applied to the
/// leading part of the pivoted QR (columns' remainders below the rank tolerance dropped, as the
/// minimum-norm solver drops them), `O(L K r)`. The weights differ from [`reference_dmp`]'s by
/// the ridge's bias (about `ridge²` relative on a well-conditioned problem).
///
/// # Errors
/// As [`reference_dmp`]; [`Error::InvalidParameter`] for a negative or non-finite `ridge`.
pub fn ridge_dmp(
    system: &TransformationSystem,
    dmp: &Dmp,
    trajectory: &Trajectory,
    ridge: f64,
) -> Result<Learned> {
    LearningInPieces::dmp_ridge(system, dmp, trajectory, ridge)?.finish()
}

/// The relative ridge the app, the command line and the benchmarks use with [`ridge_dmp`]:
/// small enough that a well-conditioned problem's weights move by about `10⁻¹²` relative.
pub const DEFAULT_RIDGE: f64 = 1e-6;

/// From this many kernels on, [`reference_dmp`] tries the banded problem first: below it the
/// dense solvers are as fast and keep the script's results bit for bit.
const BANDED_FROM_KERNELS: usize = 64;

/// The banded problem is worth building when a sample sees at most `K / this` kernels on average.
const BANDED_MIN_SPARSITY: usize = 2;

/// A Gaussian is dropped from a sample's row where its exponent is below `−this`: `e⁻⁴⁰ ≈ 4·10⁻¹⁸`
/// of its peak, below the rounding of the entries kept.
const NEGLIGIBLE_EXPONENT: f64 = 40.0;

/// The rank tolerance of every learner, `max(L, K) ε`, for `L` samples and `K` kernels.
fn rank_tolerance(rows: usize, kernels: usize) -> f64 {
    (rows.max(kernels) as f64) * f64::EPSILON
}

/// The script's DMP learning problem ([`dmp_problem`]) as banded rows: each sample's row holds
/// only the kernels whose exponent there is above `−`[`NEGLIGIBLE_EXPONENT`], computed with the
/// same operations as the dense problem. `None` when the Gaussians are too wide for that to save
/// work (a sample sees more than `K /`[`BANDED_MIN_SPARSITY`] of them on average, as with the
/// paper's widths at large `K`). With the rows, each row's sum of the Gaussians it keeps (for
/// [`band_targets`]).
fn dmp_band(
    system: &TransformationSystem,
    dmp: &Dmp,
    trajectory: &Trajectory,
) -> Option<(least_squares::banded::BandedRows, Vec<f64>)> {
    let (l, k, dims) = (trajectory.len(), dmp.kernels(), trajectory.dimensions());
    let phase = learning_phase(system, dmp, l);
    // The samples each kernel reaches: the phase falls with time, so they are a run of rows.
    let inverse = dmp.inverse_twice_variances();
    let mut reached = Vec::with_capacity(k);
    let mut entries = 0;
    for (c, w) in dmp.centres.iter().zip(&inverse) {
        let radius = math::sqrt(NEGLIGIBLE_EXPONENT / w);
        let start = phase.partition_point(|x| *x >= c + radius);
        let end = phase.partition_point(|x| *x > c - radius);
        entries += end.saturating_sub(start);
        reached.push(start..end.max(start));
    }
    if entries * BANDED_MIN_SPARSITY > l * k {
        return None;
    }
    // Each row's run of kernels: from the first that reaches it to the last.
    let (mut first, mut last) = (vec![k; l], vec![0; l]);
    for (i, rows) in reached.iter().enumerate() {
        for j in rows.clone() {
            first[j] = first[j].min(i);
            last[j] = last[j].max(i + 1);
        }
    }
    let mut exponents = Vec::with_capacity(entries);
    let mut offsets = Vec::with_capacity(l + 1);
    offsets.push(0);
    for (j, x) in phase.iter().enumerate() {
        let run = first[j]..last[j].max(first[j]);
        for (c, w) in dmp.centres[run.clone()].iter().zip(&inverse[run]) {
            exponents.push(-(x - c) * (x - c) * w);
        }
        offsets.push(exponents.len());
    }
    exp::exp_in_place(&mut exponents);
    let mut sums = Vec::with_capacity(l);
    for (j, x) in phase.iter().enumerate() {
        let row = &mut exponents[offsets[j]..offsets[j + 1]];
        let mut sum = 0.0;
        for v in row.iter_mut() {
            sum += *v;
            *v *= x;
        }
        sums.push(sum);
    }
    let b = band_targets(system, trajectory, &sums);
    let mut band = least_squares::banded::BandedRows::new(k, dims);
    for (j, right) in b.chunks_exact(dims).enumerate() {
        let row = &exponents[offsets[j]..offsets[j + 1]];
        band.push(first[j].min(k), row, right);
    }
    Some((band, sums))
}

/// The targets `b = (Σ_i Ψ_i) fd` (row-major `L × D`) from the sums of the Gaussians at each
/// sample: those each row of [`dmp_band`] keeps, or all of them ([`dmp_targets`]).
pub(crate) fn band_targets(
    system: &TransformationSystem,
    trajectory: &Trajectory,
    sums: &[f64],
) -> Vec<f64> {
    let dims = trajectory.dimensions();
    let mut b = desired_forcing(system, trajectory);
    for (right, sum) in b.chunks_exact_mut(dims.max(1)).zip(sums) {
        for r in right {
            *r *= sum;
        }
    }
    b
}

/// The Euclidean norm of each column of a banded problem.
fn column_norms(band: &least_squares::banded::BandedRows) -> Vec<f64> {
    let mut squares = vec![0.0; band.cols];
    for j in 0..band.rows() {
        for (s, v) in squares[band.first[j]..].iter_mut().zip(band.row(j)) {
            *s += v * v;
        }
    }
    squares.into_iter().map(math::sqrt).collect()
}

/// [`Error::Degenerate`] unless the problem is finite and `A` is not all zero (`A`'s two
/// questions in one pass, in the widest vector unit).
fn ensure_usable(a: &[f64], b: &[f64]) -> Result<()> {
    let (finite, zero) = crate::kernels::vector_width::widest(
        #[inline(always)]
        || {
            a.iter().fold((true, true), |(finite, zero), v| {
                (finite & v.is_finite(), zero & (*v == 0.0))
            })
        },
    );
    if !finite || !all_finite(b) {
        return Err(NOT_FINITE_PROBLEM);
    }
    if zero {
        return Err(Error::Degenerate {
            reason: "every kernel is zero on the learning grid",
        });
    }
    Ok(())
}

/// The continuous phase on the learning grid, `x̂_j = x_0 exp(−α_x t_j / τ)` for `L` samples,
/// with the batch `exp`.
fn learning_phase(system: &TransformationSystem, dmp: &Dmp, points: usize) -> Vec<f64> {
    let mut phase: Vec<f64> = learning_times(system, points)
        .into_iter()
        .map(|t| -dmp.alpha_x * t / system.tau)
        .collect();
    exp::exp_in_place(&mut phase);
    for x in &mut phase {
        *x *= dmp.x0;
    }
    phase
}

/// The script's DMP learning problem `A = x̂ ⊙ Ψ`, `b = (Σ_i Ψ_i) fd` (`docs/reference.md` §2.7),
/// as [`reference_dmp`] solves it.
pub(crate) fn dmp_problem(
    system: &TransformationSystem,
    dmp: &Dmp,
    trajectory: &Trajectory,
) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let (a, sums) = dmp_design(system, dmp, trajectory)?;
    Ok((a, dmp_targets(system, trajectory, &sums)))
}

/// The design matrix `A = x̂ ⊙ Ψ` of [`dmp_problem`] and `Σ_i Ψ_i` at each sample: both depend on
/// the kernels, `τ`, the duration and the number of samples only, not on the path's positions
/// or the gains.
pub(crate) fn dmp_design(
    system: &TransformationSystem,
    dmp: &Dmp,
    trajectory: &Trajectory,
) -> Result<(DMatrix<f64>, Vec<f64>)> {
    dmp.validate()?;
    system.validate()?;
    let (l, k) = (trajectory.len(), dmp.kernels());
    // The continuous phase and the Gaussians, column by column (`A` is column-major), with the
    // batch `exp`; `Σ_i ψ_i` accumulates in kernel order.
    let phase = learning_phase(system, dmp, l);
    let mut a = DMatrix::<f64>::zeros(l, k);
    let mut sums = vec![0.0; l];
    let inverse = dmp.inverse_twice_variances();
    crate::kernels::vector_width::widest(
        #[inline(always)]
        || {
            let kernels = dmp.centres.iter().zip(&inverse);
            // Each column in three passes (exponents, one batch `exp`, then the sums and `× x`),
            // so the batch `exp` runs over a whole column; the same operations as one pass.
            for (column, (c, w)) in a.as_mut_slice().chunks_exact_mut(l).zip(kernels) {
                for (v, x) in column.iter_mut().zip(&phase) {
                    *v = -(x - c) * (x - c) * w;
                }
                exp::exp_each(column);
                for ((v, x), s) in column.iter_mut().zip(&phase).zip(&mut sums) {
                    *s += *v;
                    *v *= x;
                }
            }
        },
    );
    Ok((a, sums))
}

/// The targets `b = (Σ_i Ψ_i) fd` of [`dmp_problem`] (`L × D`) from the sums of [`dmp_design`]:
/// [`band_targets`]'s, as a matrix.
pub(crate) fn dmp_targets(
    system: &TransformationSystem,
    trajectory: &Trajectory,
    sums: &[f64],
) -> DMatrix<f64> {
    let (l, dims) = (trajectory.len(), trajectory.dimensions());
    DMatrix::from_row_slice(l, dims, &band_targets(system, trajectory, sums))
}

/// The targets `F_d` of the SMP's learning problem (`L × D`), as [`reference_smp`] and
/// [`reference_smp_run`] build them.
pub(crate) fn smp_targets(system: &TransformationSystem, trajectory: &Trajectory) -> DMatrix<f64> {
    let fd = desired_forcing(system, trajectory);
    DMatrix::from_row_slice(trajectory.len(), trajectory.dimensions(), &fd)
}

/// The steps whose states fill the script's SMP design matrix: `m_1 = 0` (the row is `a_0`) and
/// `m_j = ceil(N (j − 1)/(L − 1))` for `j ≥ 2` (`docs/reference.md` §2.7: the state after the last loop step with
/// `t < t_j`).
#[must_use]
pub fn smp_sample_steps(steps: usize, points: usize) -> Vec<usize> {
    let span = points.saturating_sub(1).max(1);
    // `N j = q · span + r` kept up to date by adding `N` each row, instead of dividing per row.
    let (whole, part) = (steps / span, steps % span);
    let (mut q, mut r) = (0, 0);
    (0..points)
        .map(|_| {
            let m = q + usize::from(r > 0);
            q += whole;
            r += part;
            if r >= span {
                r -= span;
                q += 1;
            }
            m
        })
        .collect()
}

/// The script's SMP learning: `E_j = a^{(m_j)}` from a separate run of the channel
/// (`learning_activations`, with its own noise), `W = E \ fd` (`docs/reference.md` §2.7).
///
/// # Errors
/// Size mismatches; [`Error::Degenerate`] when the problem has no usable solution.
pub fn reference_smp(
    system: &TransformationSystem,
    smp: &Smp,
    trajectory: &Trajectory,
    learning_activations: &Activations,
) -> Result<Learned> {
    smp.validate()?;
    system.validate()?;
    ensure_len(
        "steps of the learning activations",
        system.steps,
        learning_activations.steps(),
    )?;
    ensure_len(
        "kernels of the learning activations",
        smp.kernels(),
        learning_activations.kernels(),
    )?;
    let (l, k) = (trajectory.len(), smp.kernels());
    let samples = smp_sample_steps(system.steps, l);
    let mut e = DMatrix::<f64>::zeros(l, k);
    // Column by column: E's column i is kernel i's series at the sampled steps.
    let columns = e.as_mut_slice().chunks_exact_mut(l);
    for (i, (column, a0)) in columns.zip(&smp.a0).enumerate() {
        let series = learning_activations.kernel(i);
        for (v, m) in column.iter_mut().zip(&samples) {
            // The samples are at most N (`smp_sample_steps`), so `m − 1` is a step.
            *v = m
                .checked_sub(1)
                .map_or(*a0, |step| series.get(step).copied().unwrap_or(f64::NAN));
        }
    }
    solve(e, smp_targets(system, trajectory))
}

/// [`reference_smp`] with the learning channel run here from `rng`: only the sampled states are
/// kept, written straight into `E`, instead of all `K × N` activations. The same numbers as
/// running [`Smp::activations`] with `rng` and passing them to [`reference_smp`].
///
/// # Errors
/// As [`Smp::activations`] and [`reference_smp`].
pub fn reference_smp_run<R: rand::Rng + ?Sized>(
    system: &TransformationSystem,
    smp: &Smp,
    trajectory: &Trajectory,
    rng: &mut R,
) -> Result<Learned> {
    let (e, b) = smp_problem(system, smp, trajectory, rng)?;
    solve(e, b)
}

/// The SMP's learning problem `(E, F_d)` of [`reference_smp_run`], the channel run from `rng`.
pub(crate) fn smp_problem<R: rand::Rng + ?Sized>(
    system: &TransformationSystem,
    smp: &Smp,
    trajectory: &Trajectory,
    rng: &mut R,
) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let mut problem = SmpProblemInPieces::start(system, smp, trajectory, rng)?;
    while !problem.advance()? {}
    Ok(problem.finish())
}

/// [`smp_problem`] in pieces: `E`'s rows filled as the learning channel runs, a bounded number
/// of saddle-steps a piece ([`crate::kernels::smp::ChannelInPieces`]).
#[derive(Clone)]
pub(super) struct SmpProblemInPieces {
    e: DMatrix<f64>,
    b: DMatrix<f64>,
    samples: Vec<usize>,
    /// The next row of `E` to fill.
    row: usize,
    run: ChannelInPieces,
}

impl SmpProblemInPieces {
    /// The problem's start: `F_d`, the rows at `a_0`, and the channel seeded from `rng` (run
    /// whole here when a vector kernel takes it).
    pub(super) fn start<R: rand::Rng + ?Sized>(
        system: &TransformationSystem,
        smp: &Smp,
        trajectory: &Trajectory,
        rng: &mut R,
    ) -> Result<Self> {
        system.validate()?;
        smp.validate()?;
        let (l, k) = (trajectory.len(), smp.kernels());
        let mut e = DMatrix::<f64>::zeros(l, k);
        let samples = smp_sample_steps(system.steps, l);
        let mut row = 0;
        take_sampled(&mut e, &samples, &mut row, 0, &smp.a0);
        let mut sink = |step: usize, state: &[f64]| {
            take_sampled(&mut e, &samples, &mut row, step + 1, state);
        };
        let run = smp.channel_in_pieces(system, rng, &mut sink)?;
        Ok(Self {
            e,
            b: smp_targets(system, trajectory),
            samples,
            row,
            run,
        })
    }

    /// Runs the next steps of the channel; `true` once it has run every step (the last sample
    /// is `m = N`, so every step runs, as in `Smp::activations`).
    pub(super) fn advance(&mut self) -> Result<bool> {
        let Self {
            e,
            samples,
            row,
            run,
            ..
        } = self;
        run.advance(&mut |step: usize, state: &[f64]| {
            take_sampled(e, samples, row, step + 1, state);
        })
    }

    /// The fraction of the channel's steps run, in `[0, 1]`.
    pub(super) fn progress(&self) -> f32 {
        self.run.progress()
    }

    /// `(E, F_d)`.
    pub(super) fn finish(self) -> (DMatrix<f64>, DMatrix<f64>) {
        (self.e, self.b)
    }
}

/// Row `j` of `E` is the state after `m_j` steps (`a_0` for `m_j = 0`); the samples never
/// decrease, so the state after `after` steps fills the rows from `row` on whose sample it is.
fn take_sampled(
    e: &mut DMatrix<f64>,
    samples: &[usize],
    row: &mut usize,
    after: usize,
    state: &[f64],
) {
    let l = e.nrows();
    while samples.get(*row) == Some(&after) {
        let e = e.as_mut_slice();
        for (i, v) in state.iter().enumerate() {
            if let Some(x) = e.get_mut(i * l + *row) {
                *x = *v;
            }
        }
        *row += 1;
    }
}

/// The weight of the goal row in [`rollout_fit`], relative to one time step's row.
pub const ROLLOUT_FIT_GOAL_WEIGHT: f64 = 10.0;

/// A better-engineered learner: fits the rollout itself to the path.
///
/// The rollout is linear in the weights (see [`LinearRollout`]), so the positions at every step
/// are `y_free + G w`; this solves `min Σ_k ‖y_k − ŷ(t_k)‖² + λ² ‖y_N − g‖²` by least squares on
/// the rollout's own time grid, with the same integrator, activations and start state that the
/// rollout uses. `ŷ` is the path sampled in time like the script's learning grid, and
/// `λ = ROLLOUT_FIT_GOAL_WEIGHT`. Unlike the script's learner it needs no finite differences of
/// the path, so it has no `ÿd_2` spike and no phase mismatch (Euler vs `exp`).
///
/// # Errors
/// As [`LinearRollout::new`]; [`Error::Degenerate`] when the problem has no usable solution.
pub fn rollout_fit(
    system: &TransformationSystem,
    activations: &Activations,
    task: &Task,
    trajectory: &Trajectory,
) -> Result<Learned> {
    let (a, b) = rollout_fit_problem(system, activations, task, trajectory)?;
    solve(a, b)
}

/// [`rollout_fit`]'s least-squares problem `(A, B)`: `N + 1` rows, the last the goal's.
pub(crate) fn rollout_fit_problem(
    system: &TransformationSystem,
    activations: &Activations,
    task: &Task,
    trajectory: &Trajectory,
) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let (k, dims, n) = (activations.kernels(), trajectory.dimensions(), system.steps);
    ensure_len("task dimensions", dims, task.dimensions())?;
    let free = LinearRollout::new(
        *system,
        activations.clone(),
        Weights::zeros(dims, k)?,
        task.clone(),
    )?;
    let desired = sample_in_time(trajectory, n, system.dt_secs);
    let rows = n + 1;
    let mut a = DMatrix::<f64>::zeros(rows, k);
    let mut b = DMatrix::<f64>::zeros(rows, dims);
    for i in 0..k {
        let g = free.unit_position(i);
        for step in 1..=n {
            a[(step - 1, i)] = g[step];
        }
        a[(n, i)] = ROLLOUT_FIT_GOAL_WEIGHT * g[n];
    }
    for d in 0..dims {
        let y = free.rollout().position(d);
        for step in 1..=n {
            b[(step - 1, d)] = desired[step * dims + d] - y[step];
        }
        b[(n, d)] = ROLLOUT_FIT_GOAL_WEIGHT * (trajectory.goal()[d] - y[n]);
    }
    Ok((a, b))
}

/// Least squares `A X = B` (`L × K`, `L × D`): the semi-normal equations or Householder QR for
/// small problems of full column rank, otherwise column-pivoted QR's minimum-norm solution
/// (`saddlepath_linalg::least_squares`). Returns `Xᵀ` as weights.
///
/// Where `A` is rank-deficient and its singular values fall smoothly through the rank
/// tolerance (the paper's DMP from about `K = 90` on 1000 samples), the pivoted QR truncates a
/// slightly different part of the spectrum than an SVD would: the fit is the same to within the
/// tolerance, the weights are not (`docs/performance.md` has the comparison).
pub(crate) fn solve(mut a: DMatrix<f64>, mut b: DMatrix<f64>) -> Result<Learned> {
    ensure_usable(a.as_slice(), b.as_slice())?;
    let ((rows, k), dims) = (a.shape(), b.ncols());
    let solved = least_squares::solve(
        a.as_mut_slice(),
        b.as_mut_slice(),
        rows,
        k,
        rank_tolerance(rows, k),
    )
    .ok_or(NOT_FINITE)?;
    learned(solved, k, dims)
}

/// A solution (column-major `K × D`) as [`Learned`] weights.
fn learned(solved: least_squares::Solved, k: usize, dims: usize) -> Result<Learned> {
    if solved.solution.iter().any(|v| !v.is_finite()) {
        return Err(NOT_FINITE);
    }
    let rows_out: Vec<Vec<f64>> = solved
        .solution
        .chunks_exact(k)
        .take(dims)
        .map(<[f64]>::to_vec)
        .collect();
    Ok(Learned {
        weights: Weights::from_rows(&rows_out)?,
        residual: solved.residual,
        rank: solved.rank,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_streamed_smp_learner_is_the_activations_one_bit_for_bit() {
        use crate::noise::{Stream, seeded};
        let system = TransformationSystem::default();
        for preset in [
            crate::paper::presets::Preset::Convex,
            crate::paper::presets::Preset::Circle,
        ] {
            let path = preset.trajectory();
            for k in [1, 10, 37] {
                let smp = Smp::paper(k).expect("valid");
                let act = smp
                    .activations(&system, &mut seeded(5, Stream::LearningNoise))
                    .expect("runs");
                let stored = reference_smp(&system, &smp, &path, &act).expect("learns");
                let streamed =
                    reference_smp_run(&system, &smp, &path, &mut seeded(5, Stream::LearningNoise))
                        .expect("learns");
                assert_eq!(stored, streamed, "{preset:?}, K = {k}");
            }
        }
    }

    fn local_dmp(k: usize, spacing: crate::dmp::KernelSpacing) -> Dmp {
        let system = TransformationSystem::default();
        Dmp::with_widths(k, 0.5, spacing, crate::dmp::KernelWidths::Local, &system).expect("valid")
    }

    /// A 1000-sample demonstration (the benchmarks' shape: minimum jerk with a wiggle).
    fn demonstration() -> Trajectory {
        let n = 1000;
        let mut points = Vec::with_capacity(2 * n);
        for j in 0..n {
            let u = j as f64 / (n - 1) as f64;
            let s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
            points.push(s + 0.3 * libm::sin(2.0 * core::f64::consts::PI * s));
            points.push(libm::sin(core::f64::consts::PI * s) + 0.5 * s * s);
        }
        let goal = points[2 * n - 2..].to_vec();
        Trajectory::new(2, points, goal).expect("valid")
    }

    #[test]
    fn the_banded_dmp_learner_is_the_dense_one_where_both_are_full_rank() {
        let system = TransformationSystem::default();
        let path = demonstration();
        for spacing in [
            crate::dmp::KernelSpacing::Logarithmic,
            crate::dmp::KernelSpacing::EqualTime,
        ] {
            for k in [65, 100, 200, 400] {
                let dmp = local_dmp(k, spacing);
                let (band, _) = dmp_band(&system, &dmp, &path).expect("local kernels are banded");
                let tolerance = rank_tolerance(band.rows(), band.cols);
                let banded = least_squares::banded::factor(band, 0.0, tolerance)
                    .and_then(|factors| factors.solve_own())
                    .expect("full rank");
                let (a, b) = dmp_problem(&system, &dmp, &path).expect("valid");
                let dense = solve(a, b).expect("solves");
                assert_eq!(
                    dense.rank, k,
                    "{spacing:?} K = {k}: the dense solver sees full rank"
                );
                let learned = reference_dmp(&system, &dmp, &path).expect("learns");
                let scale = dense
                    .weights
                    .as_flat()
                    .iter()
                    .fold(1.0_f64, |m, v| m.max(v.abs()));
                for (got, want) in learned
                    .weights
                    .as_flat()
                    .iter()
                    .zip(dense.weights.as_flat())
                {
                    assert!(
                        (got - want).abs() <= 1e-7 * scale,
                        "{spacing:?} K = {k}: {got} against the dense {want}"
                    );
                }
                let banded_first = banded.solution[0];
                assert_eq!(
                    banded_first,
                    learned.weights.get(0, 0),
                    "the banded path was taken"
                );
                assert!(
                    (learned.residual - dense.residual).abs() <= 1e-9 * dense.residual.max(1.0),
                    "residuals {} and {}",
                    learned.residual,
                    dense.residual
                );
            }
        }
    }

    #[test]
    fn the_papers_wide_gaussians_are_not_banded_and_learn_as_before() {
        let system = TransformationSystem::default();
        let path = demonstration();
        let dmp = Dmp::paper(200).expect("valid");
        assert!(dmp_band(&system, &dmp, &path).is_none());
        let (a, b) = dmp_problem(&system, &dmp, &path).expect("valid");
        assert_eq!(reference_dmp(&system, &dmp, &path), solve(a, b));
    }

    #[test]
    fn the_ridge_learner_solves_its_normal_equations_at_any_k() {
        let system = TransformationSystem::default();
        let path = demonstration();
        for (dmp, ridge) in [
            (
                local_dmp(1000, crate::dmp::KernelSpacing::Logarithmic),
                1e-6,
            ),
            (local_dmp(1500, crate::dmp::KernelSpacing::EqualTime), 1e-4),
            (Dmp::paper(120).expect("valid"), 1e-6),
        ] {
            let k = dmp.kernels();
            let learned = ridge_dmp(&system, &dmp, &path, ridge).expect("well posed");
            let (a, b) = dmp_problem(&system, &dmp, &path).expect("valid");
            let largest = (0..k).map(|i| a.column(i).norm()).fold(0.0, f64::max);
            let lambda = (ridge * largest).powi(2);
            let w = DMatrix::from_row_slice(2, k, learned.weights.as_flat()).transpose();
            let gram = a.transpose() * &a + DMatrix::identity(k, k) * lambda;
            let right = a.transpose() * &b;
            let optimality = (&gram * &w - &right).amax();
            let scale = gram.amax() * w.amax() + right.amax();
            assert!(
                optimality <= 1e-9 * scale,
                "K = {k}: off by {optimality:e} of {scale:e}"
            );
            let residual = (&a * &w - &b).norm_squared();
            assert!((learned.residual - residual).abs() <= 1e-9 * residual.max(1.0));
        }
        let dmp = local_dmp(10, crate::dmp::KernelSpacing::Logarithmic);
        for bad in [-1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                ridge_dmp(&system, &dmp, &path, bad),
                Err(Error::InvalidParameter { name: "ridge", .. })
            ));
        }
    }

    #[test]
    fn smp_sample_steps_are_the_ceiling_of_n_j_over_l_minus_1() {
        for steps in [1usize, 7, 999, 1000, 1001, 4096] {
            for points in [1usize, 2, 3, 27, 999, 1000, 1001, 2500] {
                let span = points.saturating_sub(1).max(1);
                let expected: Vec<usize> =
                    (0..points).map(|j| (steps * j).div_ceil(span)).collect();
                assert_eq!(
                    smp_sample_steps(steps, points),
                    expected,
                    "N = {steps}, L = {points}"
                );
            }
        }
    }

    #[test]
    fn smp_sample_steps_follow_the_integer_rule() {
        let m = smp_sample_steps(1000, 27);
        assert_eq!(m[0], 0, "first row is a0");
        assert_eq!(m[1], 39, "ceil(1000/26)");
        assert_eq!(m[13], 500, "t = 5 exactly");
        assert_eq!(m[26], 1000, "last row");
    }
}
