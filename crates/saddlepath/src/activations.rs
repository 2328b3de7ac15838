//! Kernel activations over time: what multiplies each weight in the forcing term.

use alloc::vec;
use alloc::vec::Vec;

use crate::error::{Result, ensure_len};
use crate::weights::Weights;

/// `φ_i(k)` for every kernel `i` and step `k`, so that the forcing term is `f_d(k) = Σ_i w_{d,i} φ_i(k)`.
///
/// For a DMP `φ_i = ψ_i x / Σ_j ψ_j` (eq. 2) at the updated phase; for an SMP `φ_i = a_i` (eq. 5),
/// the saddle activation after the step. They do not depend on the weights, which is what makes
/// a rollout linear in `w`. Stored kernel-major: kernel `i`'s time series is contiguous.
#[derive(Debug, Clone, PartialEq)]
pub struct Activations {
    kernels: usize,
    steps: usize,
    values: Vec<f64>,
}

impl Activations {
    /// Zeroed storage for `kernels × steps` values.
    pub(crate) fn zeroed(kernels: usize, steps: usize) -> Self {
        Self {
            kernels,
            steps,
            values: vec![0.0; kernels * steps],
        }
    }

    /// Builds activations from a kernel-major buffer of `kernels × steps` values.
    ///
    /// # Errors
    /// [`Error::SizeMismatch`](crate::error::Error::SizeMismatch) if the buffer has the wrong length;
    /// [`Error::NonFinite`](crate::error::Error::NonFinite) for NaN or infinite values.
    pub fn from_kernel_major(kernels: usize, steps: usize, values: Vec<f64>) -> Result<Self> {
        crate::weights::ensure_kernel_count(kernels)?;
        ensure_len("activation values", kernels * steps, values.len())?;
        crate::error::ensure_finite("activations", &values)?;
        Ok(Self {
            kernels,
            steps,
            values,
        })
    }

    /// `K`.
    #[must_use]
    pub fn kernels(&self) -> usize {
        self.kernels
    }

    /// The number of steps `N`.
    #[must_use]
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Kernel `i`'s activation at every step.
    ///
    /// # Panics
    /// If `i ≥ K`.
    #[must_use]
    pub fn kernel(&self, i: usize) -> &[f64] {
        &self.values[i * self.steps..(i + 1) * self.steps]
    }

    /// A writer that fills these activations a step (every kernel's value) at a time.
    pub(crate) fn by_steps(&mut self) -> StepWriter<'_> {
        let held = if self.kernels > HOLD_FROM_KERNELS {
            STEPS_HELD * self.kernels
        } else {
            0
        };
        StepWriter {
            held: vec![0.0; held],
            activations: self,
            first: 0,
            count: 0,
        }
    }

    /// `φ_i(k)`.
    ///
    /// # Panics
    /// If `i ≥ K` or `k ≥ N`.
    #[must_use]
    pub fn at(&self, step: usize, kernel: usize) -> f64 {
        self.values[kernel * self.steps + step]
    }

    /// The kernel with the largest activation at `step` (the colour of the paper's rollouts).
    #[must_use]
    pub fn dominant(&self, step: usize) -> usize {
        largest((0..self.kernels).map(|i| self.at(step, i)))
    }

    /// [`Activations::dominant`] at every step, read kernel by kernel in storage order (one
    /// pass over the `K × N` values instead of `K` strided reads a step).
    #[must_use]
    pub fn dominant_all(&self) -> Vec<usize> {
        let mut best = vec![f64::NEG_INFINITY; self.steps];
        let mut dominant = vec![0; self.steps];
        for i in 0..self.kernels {
            for ((b, d), v) in best.iter_mut().zip(&mut dominant).zip(self.kernel(i)) {
                // Strictly larger, so the first of equal values stays, as in `largest`.
                if *v > *b {
                    *b = *v;
                    *d = i;
                }
            }
        }
        dominant
    }

    /// The forcing term of one dimension, `f(k) = Σ_i w_i φ_i(k)`, written into `out` (`N` values).
    ///
    /// Each step's value is [`forcing_at`] of that step's activations, summed in the same order
    /// (kernel by kernel, zero weights left out), so the same bits; here the sum runs over every
    /// step at once, one kernel's whole series at a time.
    #[inline(always)]
    pub(crate) fn forcing_into(&self, weights: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for (i, &w) in weights.iter().enumerate() {
            if w == 0.0 {
                continue;
            }
            for (o, a) in out.iter_mut().zip(self.kernel(i)) {
                *o += w * a;
            }
        }
    }

    /// The forcing term `D × N` for the given weights, row-major by dimension.
    ///
    /// # Errors
    /// [`Error::SizeMismatch`](crate::error::Error::SizeMismatch) when the weights have another `K`.
    pub fn forcing(&self, weights: &Weights) -> Result<Vec<f64>> {
        ensure_len("weights per dimension", self.kernels, weights.kernels())?;
        let mut out = vec![0.0; weights.dimensions() * self.steps];
        for (d, chunk) in out.chunks_exact_mut(self.steps).enumerate() {
            self.forcing_into(weights.row(d), chunk);
        }
        Ok(out)
    }
}

/// Eqs. (2) and (5): one step's forcing `f = Σ_i w_i φ_i` from one dimension's weights and the
/// kernel values of the step (a DMP's normalised kernels, an SMP's activations), summed in
/// kernel order from `+0`, zero weights left out.
#[must_use]
#[inline]
pub fn forcing_at(weights: &[f64], phi: &[f64]) -> f64 {
    let mut forcing = 0.0;
    for (w, a) in weights.iter().zip(phi) {
        if *w != 0.0 {
            forcing += w * a;
        }
    }
    forcing
}

/// The index of the largest value (the first of equal ones; 0 when there are none).
pub(crate) fn largest(values: impl Iterator<Item = f64>) -> usize {
    let mut best = 0;
    let mut best_value = f64::NEG_INFINITY;
    for (i, v) in values.enumerate() {
        if v > best_value {
            best = i;
            best_value = v;
        }
    }
    best
}

/// The steps a [`StepWriter`] holds before it writes them out: a cache line of each series.
const STEPS_HELD: usize = 8;

/// A [`StepWriter`] holds steps back only above this `K`: below it, the `K` lines a step touches
/// stay in the first-level cache, and the copy would cost more than it saves; above it, the
/// writes of a step touch as many pages as kernels (the benchmarks in `docs/performance.md`).
const HOLD_FROM_KERNELS: usize = 256;

/// Fills [`Activations`] a step at a time, in order. Kernel `i`'s value at a step belongs in its
/// own series, `N` values from kernel `i + 1`'s, so writing each step straight away touches `K`
/// cache lines (and at `K = 1000`, as many pages) per step; the writer holds [`STEPS_HELD`] steps
/// and writes them into each series together (for `K` above [`HOLD_FROM_KERNELS`]).
/// [`finish`](Self::finish) writes what is held.
pub(crate) struct StepWriter<'a> {
    activations: &'a mut Activations,
    /// Up to [`STEPS_HELD`] steps, step-major (`K` values each); empty when steps are not held
    /// back.
    held: Vec<f64>,
    /// The step of the first held row.
    first: usize,
    /// How many steps are held.
    count: usize,
}

impl StepWriter<'_> {
    /// Every kernel's value at `step` (the steps come in order; a step out of order, or out of
    /// range, writes out what is held first).
    #[inline(always)]
    pub(crate) fn push(&mut self, step: usize, column: &[f64]) {
        if self.held.is_empty() {
            // By index: `chunks_exact_mut(steps)` would divide by `steps` on every call.
            let steps = self.activations.steps;
            if step < steps {
                for (i, v) in column.iter().enumerate() {
                    if let Some(value) = self.activations.values.get_mut(i * steps + step) {
                        *value = *v;
                    }
                }
            }
            return;
        }
        if self.count == STEPS_HELD || step != self.first + self.count {
            self.write_out();
            self.first = step;
        }
        let k = self.activations.kernels;
        if let Some(row) = self.held.get_mut(self.count * k..(self.count + 1) * k) {
            for (h, v) in row.iter_mut().zip(column) {
                *h = *v;
            }
            self.count += 1;
        }
    }

    /// Writes out what is held.
    pub(crate) fn finish(mut self) {
        self.write_out();
    }

    fn write_out(&mut self) {
        let (k, steps) = (self.activations.kernels, self.activations.steps);
        let (first, count) = (self.first, core::mem::take(&mut self.count));
        if count == 0 || first + count > steps {
            return;
        }
        let held = &self.held;
        for (i, series) in self.activations.values.chunks_exact_mut(steps).enumerate() {
            for (r, v) in series[first..first + count].iter_mut().enumerate() {
                *v = held[r * k + i];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A distinct value for every kernel and step.
    fn value(kernel: usize, step: usize) -> f64 {
        (kernel * 1000 + step) as f64 + 0.5
    }

    fn written(kernels: usize, steps: usize, order: &[usize]) -> Activations {
        let mut act = Activations::zeroed(kernels, steps);
        let mut writer = act.by_steps();
        for &step in order {
            let column: Vec<f64> = (0..kernels).map(|i| value(i, step)).collect();
            writer.push(step, &column);
        }
        writer.finish();
        act
    }

    #[test]
    fn the_step_writer_puts_every_value_in_its_series_held_back_or_not() {
        // Below and above `HOLD_FROM_KERNELS`, with a last group shorter than `STEPS_HELD`.
        for kernels in [1, 10, HOLD_FROM_KERNELS, HOLD_FROM_KERNELS + 1, 300] {
            let steps = 3 * STEPS_HELD + 5;
            let order: Vec<usize> = (0..steps).collect();
            let act = written(kernels, steps, &order);
            for i in 0..kernels {
                for k in 0..steps {
                    assert_eq!(
                        act.at(k, i),
                        value(i, k),
                        "K = {kernels}, kernel {i}, step {k}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_step_writer_takes_steps_out_of_order_and_out_of_range_without_loss() {
        let (kernels, steps) = (300, 20);
        // A jump back, a repeat and a step past the end, which is dropped.
        let order = [0, 1, 2, 9, 10, 3, 3, 4, 25, 5];
        let act = written(kernels, steps, &order);
        for i in [0, 150, 299] {
            for k in 0..steps {
                let expected = if order.contains(&k) { value(i, k) } else { 0.0 };
                assert_eq!(act.at(k, i), expected, "kernel {i}, step {k}");
            }
        }
    }
}
