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
    /// [`Error::SizeMismatch`](crate::Error::SizeMismatch) if the buffer has the wrong length;
    /// [`Error::NonFinite`](crate::Error::NonFinite) for NaN or infinite values.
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

    /// Writes every kernel's value at one step.
    #[inline(always)]
    pub(crate) fn set_column(&mut self, step: usize, column: &[f64]) {
        for (series, v) in self.values.chunks_exact_mut(self.steps).zip(column) {
            series[step] = *v;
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
        let mut best = 0;
        let mut best_value = f64::NEG_INFINITY;
        for i in 0..self.kernels {
            let v = self.at(step, i);
            if v > best_value {
                best = i;
                best_value = v;
            }
        }
        best
    }

    /// The forcing term of one dimension, `f(k) = Σ_i w_i φ_i(k)`, written into `out` (`N` values).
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
    /// [`Error::SizeMismatch`](crate::Error::SizeMismatch) when the weights have another `K`.
    pub fn forcing(&self, weights: &Weights) -> Result<Vec<f64>> {
        ensure_len("weights per dimension", self.kernels, weights.kernels())?;
        let mut out = vec![0.0; weights.dimensions() * self.steps];
        for (d, chunk) in out.chunks_exact_mut(self.steps).enumerate() {
            self.forcing_into(weights.row(d), chunk);
        }
        Ok(out)
    }
}
