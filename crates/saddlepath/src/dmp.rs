//! Dynamic Movement Primitives: the canonical phase (eq. 3) and Gaussian kernels (eqs. 2 and 4).

use alloc::vec::Vec;

use crate::activations::Activations;
use crate::error::{Error, Result, ensure_finite, ensure_len, ensure_positive};
use crate::grid::logspace;
use crate::kernels::exp;
use crate::math;
use crate::system::TransformationSystem;
use crate::weights::ensure_kernel_count;

/// A DMP's kernels: the decaying phase `x` and `K` Gaussians `ψ_i` over it.
///
/// The phase follows `τ ẋ = −α_x x` (the paper prints `+α_x x`, which would grow; `docs/reference.md` §3.3),
/// stepped with explicit Euler from `x_0`. The forcing term is `f = Σ ψ_i w_i x / Σ ψ_i` (eq. 2),
/// with `ψ_i = exp(−(x − c_i)² / (2σ_i²))` (eq. 4) evaluated at the updated phase (`docs/reference.md` §2.3).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Dmp {
    /// Phase decay `α_x` (paper: 0.5).
    pub alpha_x: f64,
    /// Initial phase `x_0` (script: 1).
    pub x0: f64,
    /// Kernel centres `c_i` in phase units.
    pub centres: Vec<f64>,
    /// Kernel widths `σ_i` in phase units.
    pub widths: Vec<f64>,
}

/// How DMP kernel centres and widths are spaced over the phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum KernelSpacing {
    /// The paper's: `c = logspace(0, −2, K)`, `σ = logspace(log10 .3, log10 .002, K)`.
    #[default]
    Logarithmic,
    /// Centres at equal times: `c_i = exp(−α_x t_i/τ)` for `t_i` evenly spaced over the duration,
    /// widths from the paper's logarithmic widths.
    EqualTime,
}

/// How wide the DMP's Gaussians are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum KernelWidths {
    /// The paper's: `σ = logspace(log10 .3, log10 .002, K)`, whatever `K` is. The Gaussians then
    /// overlap more as `K` grows (at `K = 1000` every sample sees hundreds of them), and the
    /// learning problem keeps a rank of about 87 (`docs/reference.md` §7).
    #[default]
    Paper,
    /// Each Gaussian as wide as [`LOCAL_WIDTH_PER_SPACING`] times the mean distance to its
    /// neighbouring centres (the common rule of DMP libraries, `h_i = 1/Δc_i²`): every sample
    /// sees a dozen or so kernels at any `K`, the learning problem is banded and is solved in
    /// time linear in `K` (`crate::learn`).
    Local,
}

/// `σ_i / Δc_i` for [`KernelWidths::Local`]: `1/√2`, so that `ψ_i = exp(−(x − c_i)²/Δc_i²)` and a
/// neighbour's centre sits where `ψ_i = e⁻¹`.
pub const LOCAL_WIDTH_PER_SPACING: f64 = core::f64::consts::FRAC_1_SQRT_2;

/// [`KernelWidths::Local`]'s widths for `centres`; the paper's first width for a single kernel.
fn local_widths(centres: &[f64]) -> Vec<f64> {
    let gap = |i: usize, j: usize| math::abs(centres[i] - centres[j]);
    let k = centres.len();
    (0..k)
        .map(|i| {
            let spacing = match (i > 0, i + 1 < k) {
                (true, true) => 0.5 * (gap(i, i - 1) + gap(i, i + 1)),
                (true, false) => gap(i, i - 1),
                (false, true) => gap(i, i + 1),
                (false, false) => return 0.3,
            };
            LOCAL_WIDTH_PER_SPACING * spacing
        })
        .collect()
}

impl Dmp {
    /// The paper's DMP with `K` kernels (`α_x = 0.5`, `x_0 = 1`, logarithmic spacing).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `K` out of range.
    pub fn paper(kernels: usize) -> Result<Self> {
        Self::spaced(
            kernels,
            0.5,
            KernelSpacing::Logarithmic,
            &TransformationSystem::default(),
        )
    }

    /// A DMP with `K` kernels placed by `spacing`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `K` out of range or a bad `α_x`.
    pub fn spaced(
        kernels: usize,
        alpha_x: f64,
        spacing: KernelSpacing,
        system: &TransformationSystem,
    ) -> Result<Self> {
        Self::with_widths(kernels, alpha_x, spacing, KernelWidths::Paper, system)
    }

    /// A DMP with `K` kernels placed by `spacing`, as wide as `widths` says.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `K` out of range, a bad `α_x`, or centres that coincide
    /// (local widths of zero).
    pub fn with_widths(
        kernels: usize,
        alpha_x: f64,
        spacing: KernelSpacing,
        widths: KernelWidths,
        system: &TransformationSystem,
    ) -> Result<Self> {
        ensure_kernel_count(kernels)?;
        ensure_positive("alpha_x", alpha_x)?;
        let centres = match spacing {
            KernelSpacing::Logarithmic => logspace(0.0, -2.0, kernels),
            KernelSpacing::EqualTime => crate::grid::linspace(0.0, system.duration_secs(), kernels)
                .into_iter()
                .map(|t| math::exp(-alpha_x * t / system.tau))
                .collect(),
        };
        let widths = match widths {
            KernelWidths::Paper => logspace(math::log10(0.3), math::log10(0.002), kernels),
            KernelWidths::Local => local_widths(&centres),
        };
        let dmp = Self {
            alpha_x,
            x0: 1.0,
            centres,
            widths,
        };
        dmp.validate()?;
        Ok(dmp)
    }

    /// `K`.
    #[must_use]
    pub fn kernels(&self) -> usize {
        self.centres.len()
    }

    /// Checks the parameters.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for non-positive `α_x`, `x_0` or widths, or `K` out of range;
    /// [`Error::SizeMismatch`] when centres and widths differ in number; [`Error::NonFinite`].
    pub fn validate(&self) -> Result<()> {
        ensure_kernel_count(self.centres.len())?;
        ensure_len("kernel widths", self.centres.len(), self.widths.len())?;
        ensure_positive("alpha_x", self.alpha_x)?;
        ensure_positive("x0", self.x0)?;
        ensure_finite("kernel centres", &self.centres)?;
        if self.widths.iter().any(|s| !s.is_finite() || *s <= 0.0) {
            return Err(Error::InvalidParameter {
                name: "sigma",
                reason: "every kernel width must be finite and greater than zero",
            });
        }
        Ok(())
    }

    /// The phase after each step: `x_{k+1} = x_k − α_x x_k / τ · dt` for `k = 0 .. N`.
    ///
    /// `/ τ` is a multiplication by `1/τ`: the same bits for the paper's `τ = 1`, and no division
    /// in the chain from one step to the next.
    #[must_use]
    pub fn phase(&self, system: &TransformationSystem) -> Vec<f64> {
        let mut x = self.x0;
        let inverse_tau = 1.0 / system.tau;
        (0..system.steps)
            .map(|_| {
                x = self.phase_step(x, inverse_tau, system.dt_secs);
                x
            })
            .collect()
    }

    /// One step of eq. (3) as the script integrates it: `x + (−α_x x / τ) dt` (explicit Euler,
    /// `docs/reference.md` §2.3), with `1/τ` given.
    #[must_use]
    #[inline(always)]
    pub fn phase_step(&self, x: f64, inverse_tau: f64, dt_secs: f64) -> f64 {
        x + -self.alpha_x * x * inverse_tau * dt_secs
    }

    /// `1 / (2σ_i²)` for every kernel: the exponent of eq. (4) is `−(x − c_i)² · this`.
    #[must_use]
    pub fn inverse_twice_variances(&self) -> Vec<f64> {
        self.widths.iter().map(|s| 1.0 / (2.0 * s * s)).collect()
    }

    /// The normalised kernels `ψ_i(x) x / Σ_j ψ_j(x)` at one phase value, into `out` (`K` values).
    ///
    /// The Gaussians are scaled by the largest one before normalising, which leaves the ratio
    /// unchanged but keeps it defined when every `ψ_i` underflows.
    pub fn normalised_kernels(&self, x: f64, out: &mut [f64]) {
        self.normalised_kernels_with(x, &self.inverse_twice_variances(), out);
    }

    /// [`Dmp::normalised_kernels`] with [`Dmp::inverse_twice_variances`] precomputed.
    pub fn normalised_kernels_with(
        &self,
        x: f64,
        inverse_twice_variances: &[f64],
        out: &mut [f64],
    ) {
        let mut max_exponent = f64::NEG_INFINITY;
        for ((o, c), w) in out
            .iter_mut()
            .zip(&self.centres)
            .zip(inverse_twice_variances)
        {
            let e = -(x - c) * (x - c) * w;
            *o = e;
            max_exponent = max_exponent.max(e);
        }
        let mut sum = 0.0;
        for o in out.iter_mut() {
            *o = exp::exp(*o - max_exponent);
            sum += *o;
        }
        let scale = x / sum;
        for o in out.iter_mut() {
            *o *= scale;
        }
    }

    /// The activations `ψ_i x / Σ ψ` at every step, at the updated phase (`docs/reference.md` §2.3).
    ///
    /// Computed kernel-major in whole-series passes (exponents and their maximum per step, one
    /// batch `exp`, the sums, the scale), which gives the same bits as
    /// [`Dmp::normalised_kernels_with`] at every step, in a fraction of the time.
    ///
    /// # Errors
    /// Any validation error of the DMP or the system.
    pub fn activations(&self, system: &TransformationSystem) -> Result<Activations> {
        self.validate()?;
        system.validate()?;
        let (k, n) = (self.kernels(), system.steps);
        let phase = self.phase(system);
        let inverse = self.inverse_twice_variances();
        let mut values = alloc::vec![0.0; k * n];
        crate::kernels::vector_width::widest(
            #[inline(always)]
            || normalised_kernel_major(&self.centres, &inverse, &phase, &mut values),
        );
        Activations::from_kernel_major(k, n, values)
    }
}

/// `ψ_i x / Σ_j ψ_j` for every kernel (centres, `1/(2σ²)`) and phase value, kernel-major into
/// `values` (`K × N`): exponents and their maximum per step, one batch `exp`, the sums, the
/// scale. The same operations in the same order as [`Dmp::normalised_kernels_with`].
#[inline(always)]
fn normalised_kernel_major(centres: &[f64], inverse: &[f64], phase: &[f64], values: &mut [f64]) {
    let n = phase.len();
    let mut largest = alloc::vec![f64::NEG_INFINITY; n];
    for (series, (c, w)) in values.chunks_exact_mut(n).zip(centres.iter().zip(inverse)) {
        for ((v, x), m) in series.iter_mut().zip(phase).zip(&mut largest) {
            let e = -(x - c) * (x - c) * w;
            *v = e;
            *m = m.max(e);
        }
    }
    for series in values.chunks_exact_mut(n) {
        exp::exp_of_difference(series, &largest);
    }
    // `largest` becomes the scale `x / Σ ψ`, summed in kernel order as in the pointwise form.
    let mut sums = alloc::vec![0.0; n];
    for series in values.chunks_exact(n) {
        for (s, v) in sums.iter_mut().zip(series) {
            *s += v;
        }
    }
    for ((scale, x), s) in largest.iter_mut().zip(phase).zip(&sums) {
        *scale = x / s;
    }
    for series in values.chunks_exact_mut(n) {
        for (v, scale) in series.iter_mut().zip(&largest) {
            *v *= scale;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_dmp_has_the_spec_constants() {
        let dmp = Dmp::paper(10).expect("valid");
        assert_eq!(dmp.centres[0], 1.0, "c_1");
        assert!((dmp.centres[9] - 0.01).abs() < 1e-17, "c_10");
        assert!((dmp.widths[0] - 0.3).abs() < 1e-16, "sigma_1");
        let x = dmp.phase(&TransformationSystem::default());
        assert!(
            (x[999] - 0.995f64.powi(1000)).abs() < 1e-15,
            "Euler phase 0.995^1000"
        );
    }

    #[test]
    fn batch_activations_are_the_pointwise_kernels_bit_for_bit() {
        let system = TransformationSystem::default();
        for k in [1, 10, 57] {
            let dmp = Dmp::paper(k).expect("valid");
            let act = dmp.activations(&system).expect("valid");
            let inverse = dmp.inverse_twice_variances();
            let mut column = alloc::vec![0.0; k];
            for (step, x) in dmp.phase(&system).into_iter().enumerate() {
                dmp.normalised_kernels_with(x, &inverse, &mut column);
                for (i, expected) in column.iter().enumerate() {
                    assert_eq!(
                        act.at(step, i).to_bits(),
                        expected.to_bits(),
                        "K={k} step {step} kernel {i}"
                    );
                }
            }
        }
    }

    #[test]
    fn normalised_kernels_sum_to_the_phase() {
        let dmp = Dmp::paper(10).expect("valid");
        let mut out = [0.0; 10];
        for x in [1.0, 0.5, 0.01, 1e-3, 50.0] {
            dmp.normalised_kernels(x, &mut out);
            let s: f64 = out.iter().sum();
            assert!((s - x).abs() < 1e-12 * x.max(1.0), "sum at x = {x}: {s}");
        }
    }
}
