//! SHC-based Movement Primitives: a Lotka-Volterra saddle network (eqs. 5-7).
//!
//! `K` saddles compete: `ȧ_i = a_i (α_i − Σ_j M_ij a_j)` plus noise. Written in this "usual
//! form", the script's chain uses `M = ρᵀ` (it multiplies the row vector `a ρ`, spec a.2), and
//! SHCTools' cycle uses `M = ρ` built with the sub-diagonal band (spec d). Either way `M` is a
//! rank-2 matrix plus a diagonal and one band, so `M a` costs `O(K)`: see [`SaddleNetwork`].

use alloc::vec;
use alloc::vec::Vec;

use rand::Rng;

use crate::activations::Activations;
use crate::error::{Error, Result, ensure_finite, ensure_len, ensure_positive};
use crate::math;
use crate::normals::NormalSource;
use crate::system::TransformationSystem;
use crate::weights::ensure_kernel_count;

#[cfg(all(feature = "std", target_arch = "x86_64"))]
mod avx512;
mod fast_step;
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
mod simd128;

/// How the saddles are linked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Topology {
    /// The paper's open chain 1 → 2 → … → K; the last saddle is a sink (the script's `ρ`).
    #[default]
    Chain,
    /// SHCTools' closed cycle 1 → 2 → … → K → 1 (`shc_lv_createcycle`).
    Cycle,
}

/// The bounds the script puts on every activation after each step (spec a.4).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Clamp {
    /// Lower bound (script: 0.0005). It, not the noise, sets the channel's timing (spec a.8).
    pub lower: f64,
    /// Upper bound (script: 1).
    pub upper: f64,
}

impl Default for Clamp {
    fn default() -> Self {
        Self {
            lower: 0.0005,
            upper: 1.0,
        }
    }
}

/// An SMP's kernels: the saddle network of eqs. (6) and (7) with per-saddle `α`, `β`, `ν`, `ε`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Smp {
    /// Growth rates `α_i` (paper: 10).
    pub alpha: Vec<f64>,
    /// Saddle magnitudes `β_i` (paper: 1).
    pub beta: Vec<f64>,
    /// Saddle values `ν_i` (paper: 1.2).
    pub nu: Vec<f64>,
    /// Noise magnitudes `ε_i` (paper: 1e-9); the noise is additive, `ε_i √dt N(0, 1)` (spec b.4).
    pub epsilon: Vec<f64>,
    /// Chain (the paper's) or cycle.
    pub topology: Topology,
    /// Bounds applied after each step, or `None` for none.
    pub clamp: Option<Clamp>,
    /// Initial activations (script: `[1, 0.1, 1e-9, …]`, not clamped).
    pub a0: Vec<f64>,
}

/// Which matrix-vector product a step uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Product {
    /// The exact `O(K)` product: two running sums plus diagonal and band corrections.
    Fast,
    /// The plain `O(K²)` product with the dense `M` (the test oracle).
    Dense,
}

impl Smp {
    /// The paper's SMP with `K` saddles: `α = 10, β = 1, ν = 1.2, ε = 1e-9`, chain, clamp
    /// `[0.0005, 1]`, `a_0 = [1, 0.1, 1e-9, …]`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `K` out of range.
    pub fn paper(kernels: usize) -> Result<Self> {
        Self::uniform(kernels, 10.0, 1.0, 1.2, 1e-9)
    }

    /// `K` identical saddles with the script's clamp and `a_0`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `K` out of range or bad values.
    pub fn uniform(kernels: usize, alpha: f64, beta: f64, nu: f64, epsilon: f64) -> Result<Self> {
        ensure_kernel_count(kernels)?;
        let smp = Self {
            alpha: vec![alpha; kernels],
            beta: vec![beta; kernels],
            nu: vec![nu; kernels],
            epsilon: vec![epsilon; kernels],
            topology: Topology::Chain,
            clamp: Some(Clamp::default()),
            a0: reference_a0(kernels),
        };
        smp.validate()?;
        Ok(smp)
    }

    /// `K`.
    #[must_use]
    pub fn kernels(&self) -> usize {
        self.alpha.len()
    }

    /// Checks the parameters.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless `α, β, ν > 0`, `ε ≥ 0`, `0 ≤ lower < upper` and all are
    /// finite; [`Error::SizeMismatch`] when the vectors differ in length.
    pub fn validate(&self) -> Result<()> {
        let k = self.alpha.len();
        ensure_kernel_count(k)?;
        ensure_len("saddle magnitudes (beta)", k, self.beta.len())?;
        ensure_len("saddle values (nu)", k, self.nu.len())?;
        ensure_len("noise magnitudes (epsilon)", k, self.epsilon.len())?;
        ensure_len("initial activations (a0)", k, self.a0.len())?;
        for (name, values) in [
            ("alpha", &self.alpha),
            ("beta", &self.beta),
            ("nu", &self.nu),
        ] {
            for v in values {
                ensure_positive(name, *v)?;
            }
        }
        if self.epsilon.iter().any(|e| !e.is_finite() || *e < 0.0) {
            return Err(Error::InvalidParameter {
                name: "epsilon",
                reason: "noise must be finite and at least 0",
            });
        }
        ensure_finite("initial activations (a0)", &self.a0)?;
        if let Some(c) = self.clamp {
            let ordered = c.lower.is_finite() && c.upper.is_finite() && c.lower < c.upper;
            if !ordered || c.lower < 0.0 {
                return Err(Error::InvalidParameter {
                    name: "clamp",
                    reason: "bounds must satisfy 0 <= lower < upper, finite",
                });
            }
        }
        Ok(())
    }

    /// The network's interaction structure (validates first).
    ///
    /// # Errors
    /// As [`Smp::validate`].
    pub fn network(&self) -> Result<SaddleNetwork> {
        self.validate()?;
        Ok(SaddleNetwork::new(self))
    }

    /// The activations `a_{k+1}` after every step (spec a.4). The noise comes from a
    /// [`NormalSource`] seeded from `rng` (nothing is drawn when every `ε_i` is 0).
    ///
    /// # Errors
    /// Validation errors, or [`Error::Diverged`] when an activation leaves the finite range
    /// (possible without a clamp, or with a large `dt`).
    pub fn activations<R: Rng + ?Sized>(
        &self,
        system: &TransformationSystem,
        rng: &mut R,
    ) -> Result<Activations> {
        self.activations_with(system, rng, Product::Fast)
    }

    /// As [`Smp::activations`], with the product chosen explicitly.
    ///
    /// # Errors
    /// As [`Smp::activations`].
    pub fn activations_with<R: Rng + ?Sized>(
        &self,
        system: &TransformationSystem,
        rng: &mut R,
        product: Product,
    ) -> Result<Activations> {
        system.validate()?;
        let network = self.network()?;
        let mut act = Activations::zeroed(self.kernels(), system.steps);
        let mut writer = act.by_steps();
        let mut sink = |step: usize, state: &[f64]| writer.push(step, state);
        run_channel(self, &network, system, rng, product, &mut sink)?;
        writer.finish();
        Ok(act)
    }
}

/// Runs `smp`'s channel through every step of `system`, handing each state `a_{k+1}` to
/// `sink(k, a)`. With the fast product and `K ≤ 16` on a processor with AVX-512F, the vector
/// kernel (`avx512`) runs it; otherwise a [`Channel`] in the widest vector unit. Both give the
/// same bits.
///
/// # Errors
/// [`Error::Diverged`] as [`Channel::step`].
pub(crate) fn run_channel<R: Rng + ?Sized>(
    smp: &Smp,
    network: &SaddleNetwork,
    system: &TransformationSystem,
    rng: &mut R,
    product: Product,
    sink: &mut impl FnMut(usize, &[f64]),
) -> Result<()> {
    // The kernels own the run's source of draws, seeded as a `Channel` seeds its own.
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    {
        let small = network.kernels() <= avx512::MAX_KERNELS;
        if product == Product::Fast && small && std::is_x86_feature_detected!("avx512f") {
            let (a0, dt, steps) = (&smp.a0, system.dt_secs, system.steps);
            let normals = network.noisy.then(|| NormalSource::from_rng(rng));
            let two_blocks = network.kernels() > avx512::MAX_KERNELS / 2;
            // SAFETY: the processor has AVX-512F, checked above.
            #[allow(unsafe_code)]
            return unsafe {
                match (normals.is_some(), two_blocks) {
                    (true, true) => {
                        avx512::run::<true, true>(network, a0, dt, steps, normals, sink)
                    }
                    (true, false) => {
                        avx512::run::<true, false>(network, a0, dt, steps, normals, sink)
                    }
                    (false, true) => {
                        avx512::run::<false, true>(network, a0, dt, steps, normals, sink)
                    }
                    (false, false) => {
                        avx512::run::<false, false>(network, a0, dt, steps, normals, sink)
                    }
                }
            };
        }
    }
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    if product == Product::Fast && network.kernels() <= simd128::MAX_KERNELS {
        let normals = network.noisy.then(|| NormalSource::from_rng(rng));
        let (a0, dt, steps) = (&smp.a0, system.dt_secs, system.steps);
        return simd128::run(network, a0, dt, steps, normals, sink);
    }
    run_portable(smp, network, system, rng, product, sink)
}

/// [`run_channel`] without the vector kernel: a [`Channel`] in the widest vector unit.
///
/// # Errors
/// As [`run_channel`].
fn run_portable<R: Rng + ?Sized>(
    smp: &Smp,
    network: &SaddleNetwork,
    system: &TransformationSystem,
    rng: &mut R,
    product: Product,
    sink: &mut impl FnMut(usize, &[f64]),
) -> Result<()> {
    let mut channel = Channel::new(network, smp, rng);
    crate::vector_width::widest(
        #[inline(always)]
        || {
            for step in 0..system.steps {
                channel.step(network, system.dt_secs, product, step)?;
                sink(step, channel.state());
            }
            Ok(())
        },
    )
}

/// The script's `a_0 = [1, 0.1, 1e-9, …, 1e-9]` for `K` saddles.
#[must_use]
pub fn reference_a0(kernels: usize) -> Vec<f64> {
    (0..kernels)
        .map(|i| match i {
            0 => 1.0,
            1 => 0.1,
            _ => 1e-9,
        })
        .collect()
}

/// `M`'s structure, precomputed: `M_ij = r_i (α_i + α_j) s_j` off the band, where the chain has
/// `r_i = 1/β_i, s_j = 1` and the cycle `r_i = 1, s_j = 1/β_j`; plus a correction on the diagonal
/// and on one band entry per row, which comes from the preceding saddle `i − 1` (mod `K`). So
/// `(M a)_i = r_i (α_i Σ_j s_j a_j + Σ_j α_j s_j a_j) + diagonal_i a_i + band_i a_{i−1}`:
/// exactly `O(K)`.
#[derive(Debug, Clone, PartialEq)]
pub struct SaddleNetwork {
    alpha: Vec<f64>,
    row_scale: Vec<f64>,
    column_scale: Vec<f64>,
    diagonal: Vec<f64>,
    /// Row `i`'s entry for saddle `i − 1` (mod `K`), 0 where there is none (the chain's first
    /// row, or `K = 1`).
    band: Vec<f64>,
    /// `r_i α_i`.
    row_alpha: Vec<f64>,
    /// `α_j s_j`.
    weighted_scale: Vec<f64>,
    noise: Vec<f64>,
    /// Whether any `ε_i` is non-zero (no draws at all otherwise).
    noisy: bool,
    clamp: Option<Clamp>,
}

impl SaddleNetwork {
    fn new(smp: &Smp) -> Self {
        let k = smp.kernels();
        let (alpha, beta, nu) = (&smp.alpha, &smp.beta, &smp.nu);
        let (row_scale, column_scale): (Vec<f64>, Vec<f64>) = match smp.topology {
            Topology::Chain => (beta.iter().map(|b| 1.0 / b).collect(), vec![1.0; k]),
            Topology::Cycle => (vec![1.0; k], beta.iter().map(|b| 1.0 / b).collect()),
        };
        let generic = |i: usize, j: usize| row_scale[i] * (alpha[i] + alpha[j]) * column_scale[j];
        let mut diagonal = Vec::with_capacity(k);
        let mut band = Vec::with_capacity(k);
        for i in 0..k {
            diagonal.push(alpha[i] / beta[i] - generic(i, i));
            // The band entry of row i comes from the saddle that hands over to i, `j = i − 1`.
            let j = (i + k - 1) % k;
            let value = match smp.topology {
                // Script: ρ_{i−1,i} = (α_{i−1} − α_i/ν_i)/β_i, read transposed.
                Topology::Chain if i > 0 => Some((alpha[j] - alpha[i] / nu[i]) / beta[i]),
                // SHCTools: ρ_{i,j} = max(0, (α_i − α_j/ν_j)/β_j) for i = j + 1 (mod K).
                Topology::Cycle if k > 1 => {
                    Some(((alpha[i] - alpha[j] / nu[j]) / beta[j]).max(0.0))
                }
                _ => None,
            };
            band.push(value.map_or(0.0, |v| v - generic(i, j)));
        }
        Self {
            alpha: alpha.clone(),
            row_alpha: row_scale.iter().zip(alpha).map(|(r, a)| r * a).collect(),
            weighted_scale: alpha
                .iter()
                .zip(&column_scale)
                .map(|(a, s)| a * s)
                .collect(),
            row_scale,
            column_scale,
            diagonal,
            band,
            noise: smp.epsilon.clone(),
            noisy: smp.epsilon.iter().any(|e| *e != 0.0),
            clamp: smp.clamp,
        }
    }

    /// `K`.
    #[must_use]
    pub fn kernels(&self) -> usize {
        self.alpha.len()
    }

    /// The dense interaction matrix `M` (row-major `K × K`), for inspection and as the oracle.
    #[must_use]
    pub fn dense_matrix(&self) -> Vec<f64> {
        let k = self.kernels();
        let mut m = vec![0.0; k * k];
        for i in 0..k {
            for j in 0..k {
                m[i * k + j] =
                    self.row_scale[i] * (self.alpha[i] + self.alpha[j]) * self.column_scale[j];
            }
            m[i * k + i] += self.diagonal[i];
            m[i * k + (i + k - 1) % k] += self.band[i];
        }
        m
    }

    /// `(M a)` into `out` in `O(K)`, with the fast step's sums.
    pub fn product_fast(&self, a: &[f64], out: &mut [f64]) {
        let (sum, weighted) = fast_step::sums(self, a);
        let k = a.len();
        for (i, o) in out.iter_mut().enumerate().take(k) {
            let before = a[(i + k - 1) % k];
            *o = self.row_scale[i] * (self.alpha[i] * sum + weighted)
                + self.diagonal[i] * a[i]
                + self.band[i] * before;
        }
    }

    /// The clamp bounds (infinite without a clamp).
    fn bounds(&self) -> (f64, f64) {
        self.clamp
            .map_or((f64::NEG_INFINITY, f64::INFINITY), |c| (c.lower, c.upper))
    }

    /// `(M a)` into `out` with the dense matrix (`matrix` from [`SaddleNetwork::dense_matrix`]).
    pub fn product_dense(matrix: &[f64], a: &[f64], out: &mut [f64]) {
        let k = a.len();
        for (i, o) in out.iter_mut().enumerate() {
            *o = matrix[i * k..(i + 1) * k]
                .iter()
                .zip(a)
                .map(|(m, x)| m * x)
                .sum();
        }
    }
}

/// About how many draws a [`Channel`] makes at a time (a whole number of steps' worth, at least
/// one step's).
const DRAWS_PER_REFILL: usize = 256;

/// The evolving state of a saddle network: `a` plus scratch space, stepped in place.
#[derive(Debug, Clone)]
pub struct Channel {
    a: Vec<f64>,
    /// The next state, written while `a` is read; the two swap after each step.
    next: Vec<f64>,
    /// Standard normal draws for the next few steps, `K` per step in order (see
    /// [`DRAWS_PER_REFILL`]); this step's `z_i` start at `next_draw`.
    draws: Vec<f64>,
    /// Where this step's draws start in `draws`; at its end, the buffer is refilled.
    next_draw: usize,
    /// Where the standard normal draws `z` come from (`None` when every `ε_i` is 0).
    normals: Option<NormalSource>,
    product: Vec<f64>,
    dense: Option<Vec<f64>>,
}

impl Channel {
    /// A channel at the SMP's `a_0`, its noise seeded from `rng` (nothing is drawn from `rng`
    /// when every `ε_i` is 0).
    #[must_use]
    pub fn new<R: Rng + ?Sized>(network: &SaddleNetwork, smp: &Smp, rng: &mut R) -> Self {
        let k = network.kernels();
        // Without noise, one step's zeros stand in for the draws.
        let steps_per_refill = if network.noisy {
            (DRAWS_PER_REFILL / k.max(1)).max(1)
        } else {
            1
        };
        Self {
            a: smp.a0.clone(),
            next: vec![0.0; k],
            draws: vec![0.0; k * steps_per_refill],
            next_draw: usize::MAX,
            normals: network.noisy.then(|| NormalSource::from_rng(rng)),
            product: vec![0.0; k],
            dense: None,
        }
    }

    /// The current activations.
    #[must_use]
    pub fn state(&self) -> &[f64] {
        &self.a
    }

    /// One step (spec a.4): `a ← clamp(a + a ⊙ (α − M a) dt + ε ⊙ √dt N(0, 1))`.
    ///
    /// # Errors
    /// [`Error::Diverged`] naming `step` when an activation is not finite or beyond 1e12.
    #[inline(always)]
    pub fn step(
        &mut self,
        network: &SaddleNetwork,
        dt: f64,
        product: Product,
        step: usize,
    ) -> Result<()> {
        // The draws come from a pass of their own every few steps: they do not depend on the
        // state, and one long `fill` costs less than many short ones.
        // Without noise the buffer stays zero and its first `K` stand in for the draws.
        let k = self.a.len();
        let mut first = 0;
        if let Some(normals) = &mut self.normals {
            if self.next_draw >= self.draws.len() {
                normals.fill(&mut self.draws);
                self.next_draw = 0;
            }
            first = self.next_draw;
            self.next_draw += k;
        }
        // The buffer holds a whole number of steps' draws, so this is always `K` of them.
        let z = &self.draws[first..first + k];
        let noisy = self.normals.is_some();
        let (a, next) = (&self.a, &mut self.next);
        let bad = match (product, noisy) {
            (Product::Fast, true) => fast_step::advance::<true>(network, dt, a, z, next),
            (Product::Fast, false) => fast_step::advance::<false>(network, dt, a, z, next),
            (Product::Dense, _) => {
                let matrix = self.dense.get_or_insert_with(|| network.dense_matrix());
                SaddleNetwork::product_dense(matrix, a, &mut self.product);
                let (lower, upper) = network.bounds();
                let sqrt_dt = math::sqrt(dt);
                let mut bad = false;
                let rows = next.iter_mut().zip(a).zip(&self.product);
                let noise = network.noise.iter().zip(z);
                for (((next, a), p), (alpha, (epsilon, z))) in
                    rows.zip(network.alpha.iter().zip(noise))
                {
                    // The script's update, as written (spec a.4).
                    let drift = a + a * (alpha - p) * dt;
                    let value = if noisy {
                        drift + epsilon * sqrt_dt * z
                    } else {
                        drift
                    };
                    *next = value.clamp(lower, upper);
                    bad |= crate::error::diverged(*next);
                }
                bad
            }
        };
        core::mem::swap(&mut self.a, &mut self.next);
        if bad {
            return Err(Error::Diverged {
                step,
                quantity: "saddle activation",
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chain_matrix_is_the_transposed_script_rho() {
        let net = Smp::paper(4).expect("valid").network().expect("valid");
        let m = net.dense_matrix();
        let k = 4;
        for i in 0..k {
            for j in 0..k {
                let expected = if i == j {
                    10.0
                } else if i == j + 1 {
                    10.0 - 10.0 / 1.2
                } else {
                    20.0
                };
                assert!(
                    (m[i * k + j] - expected).abs() < 1e-12,
                    "M[{i}][{j}] = {}",
                    m[i * k + j]
                );
            }
        }
    }

    #[test]
    fn cycle_wraps_around() {
        let mut smp = Smp::paper(3).expect("valid");
        smp.topology = Topology::Cycle;
        let m = smp.network().expect("valid").dense_matrix();
        assert!(
            (m[2] - (10.0 - 10.0 / 1.2)).abs() < 1e-12,
            "M[0][2]: saddle 3 hands over to 1"
        );
        assert!((m[3] - (10.0 - 10.0 / 1.2)).abs() < 1e-12, "M[1][0]");
    }

    #[test]
    fn an_overflowing_network_is_an_error_not_a_clamped_nan() {
        // α = 1e308: the product overflows to ∞ − ∞ = NaN, which the clamp must not hide.
        let smp = Smp::uniform(3, 1e308, 1.0, 1.2, 0.0).expect("valid parameters");
        let result = smp.activations(
            &TransformationSystem::default(),
            &mut crate::noise::seeded(1, crate::noise::Stream::RolloutNoise),
        );
        assert!(
            matches!(result, Err(Error::Diverged { .. })),
            "diverged, got {result:?}"
        );
    }

    /// Every state of a run, as bits, stepped by a [`Channel`] (the portable path).
    #[inline(always)]
    fn portable_bits(smp: &Smp, system: &TransformationSystem, seed: u64) -> Vec<u64> {
        let network = smp.network().expect("valid");
        let mut rng = crate::noise::seeded(seed, crate::noise::Stream::RolloutNoise);
        let mut channel = Channel::new(&network, smp, &mut rng);
        let mut bits = Vec::new();
        for step in 0..system.steps {
            if channel
                .step(&network, system.dt_secs, Product::Fast, step)
                .is_err()
            {
                bits.push(u64::MAX);
                break;
            }
            bits.extend(channel.state().iter().map(|v| v.to_bits()));
        }
        bits
    }

    /// The same through [`run_channel`], which takes the vector kernel where it can.
    fn dispatched_bits(smp: &Smp, system: &TransformationSystem, seed: u64) -> Vec<u64> {
        let network = smp.network().expect("valid");
        let mut rng = crate::noise::seeded(seed, crate::noise::Stream::RolloutNoise);
        let mut bits = Vec::new();
        let mut sink = |_: usize, state: &[f64]| bits.extend(state.iter().map(|v| v.to_bits()));
        if run_channel(smp, &network, system, &mut rng, Product::Fast, &mut sink).is_err() {
            bits.push(u64::MAX);
        }
        bits
    }

    #[test]
    fn every_vector_width_and_the_kernel_give_the_same_channel() {
        let system = TransformationSystem::default();
        for k in [1, 7, 8, 9, 10, 16, 17, 57] {
            for topology in [Topology::Chain, Topology::Cycle] {
                let mut smp = Smp::paper(k).expect("valid");
                smp.topology = topology;
                let results = crate::vector_width::in_every_width(
                    #[inline(always)]
                    || portable_bits(&smp, &system, 4),
                );
                let (_, baseline) = &results[0];
                for (width, bits) in &results {
                    assert_eq!(bits, baseline, "K = {k}, {topology:?}: {width}");
                }
                assert_eq!(
                    &dispatched_bits(&smp, &system, 4),
                    baseline,
                    "K = {k}, {topology:?}: run_channel"
                );
            }
        }
    }

    #[test]
    fn the_kernel_gives_the_portable_bits_on_random_networks() {
        use rand::Rng;
        let mut rng = crate::noise::seeded(21, crate::noise::Stream::Weights);
        let system = TransformationSystem::default();
        for case in 0..200 {
            let k = rng.random_range(1..=16);
            let mut smp = Smp::uniform(k, 1.0, 1.0, 1.2, 0.0).expect("valid");
            for i in 0..k {
                smp.alpha[i] = rng.random_range(1.0..20.0);
                smp.beta[i] = rng.random_range(0.5..2.0);
                smp.nu[i] = rng.random_range(1.05..3.0);
                smp.epsilon[i] = if case % 3 == 0 {
                    0.0
                } else {
                    rng.random_range(0.0..1e-3)
                };
                smp.a0[i] = rng.random_range(0.0..1.0);
            }
            smp.topology = if case % 2 == 0 {
                Topology::Chain
            } else {
                Topology::Cycle
            };
            if case % 5 == 0 {
                smp.clamp = None;
            }
            let seed = rng.random();
            assert_eq!(
                dispatched_bits(&smp, &system, seed),
                portable_bits(&smp, &system, seed),
                "case {case}: {smp:?}"
            );
        }
    }

    #[test]
    fn bad_parameters_are_refused() {
        let mut smp = Smp::paper(3).expect("valid");
        smp.nu[1] = 0.0;
        assert!(smp.validate().is_err(), "nu = 0");
        let mut smp = Smp::paper(3).expect("valid");
        smp.epsilon[0] = -1.0;
        assert!(smp.validate().is_err(), "negative noise");
        let mut smp = Smp::paper(3).expect("valid");
        smp.beta.pop();
        assert!(smp.validate().is_err(), "ragged vectors");
    }
}
