//! SHC-based Movement Primitives: a Lotka-Volterra saddle network (eqs. 5-7).
//!
//! `K` saddles compete: `ȧ_i = a_i (α_i − Σ_j ρ_ij a_j)` plus noise. [`model`] writes eqs.
//! (5)-(7) as printed, the definition; this module holds the parameters ([`Smp`]) and their
//! checks, and runs the channel by the fast kernels (`ρ` is a rank-2 matrix plus a diagonal and
//! one band, so `ρ a` costs `O(K)`), which the tests hold to the definition.

use alloc::vec;
use alloc::vec::Vec;

use rand::Rng;

use crate::activations::Activations;
use crate::error::{Error, Result, ensure_finite, ensure_len, ensure_positive};
use crate::kernels::smp::{ChannelInPieces, Coefficients, SaddleNetwork, Span, run_channel};
use crate::system::TransformationSystem;
use crate::weights::ensure_kernel_count;
use crate::work::Resumable;

mod decision;
mod design;
mod ends;
mod graph;
mod input;
pub mod model;
pub mod timing;

pub(crate) use decision::ensure_successor;
pub use decision::{Bias, Decision, ROUTE_BIAS, Route};
pub use design::DesignInPieces;
pub use graph::{Graph, GraphData};
pub use input::{HOLD_GAIN, Hold};
pub(crate) use input::{add_hold, ensure_input, ensure_saddle};
pub use timing::{DwellRequest, SaddleTiming, Timing, floor_alpha_estimate, measure_dwells};

/// Which form of the channel's step a run takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepRule {
    /// The fast kernels: the exact `O(K)` product (two running sums plus the diagonal and band
    /// corrections; the same quantity as the definition, rounded differently), in the widest
    /// vector unit.
    Fast,
    /// Eq. (6) as printed, with the dense `ρ` of eq. (7) ([`model::step`]): the definition.
    Definition,
}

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

/// The bounds the script puts on every activation after each step (`docs/reference.md` §2.4).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Clamp {
    /// Lower bound (script: 0.0005). It, not the noise, sets the channel's timing (`docs/reference.md` §2.8).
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
    /// Noise magnitudes `ε_i` (paper: 1e-9); the noise is additive, `ε_i √dt N(0, 1)` (`docs/reference.md` §3.4).
    pub epsilon: Vec<f64>,
    /// Chain (the paper's) or cycle.
    pub topology: Topology,
    /// A graph of saddles with branches and merges ([`Graph`], `docs/reference.md` §8), which
    /// takes `topology`'s place when set; `None` (the default) for the chain or cycle of
    /// `topology`.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub graph: Option<Graph>,
    /// Bounds applied after each step, or `None` for none.
    pub clamp: Option<Clamp>,
    /// Initial activations (script: `[1, 0.1, 1e-9, …]`, not clamped).
    pub a0: Vec<f64>,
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
            graph: None,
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

    /// The saddle that saddle `i` hands over to: `i + 1`, or 0 after the last in a cycle; none
    /// after the last saddle of a chain (a sink) or for `i ≥ K`. On a graph, its one successor
    /// (none for a sink or a branch: see [`Smp::successors`]).
    #[must_use]
    pub fn successor(&self, i: usize) -> Option<usize> {
        let k = self.kernels();
        if let Some(graph) = &self.graph {
            return match graph.successors(i) {
                [one] => Some(*one),
                _ => None,
            };
        }
        match self.topology {
            _ if i >= k => None,
            Topology::Chain => (i + 1 < k).then_some(i + 1),
            Topology::Cycle => (k > 1).then_some((i + 1) % k),
        }
    }

    /// Every saddle that saddle `i` hands over to, in order (the graph's successors, or
    /// [`Smp::successor`] on a chain or cycle).
    pub fn successors(&self, i: usize) -> impl Iterator<Item = usize> + '_ {
        let (listed, single): (&[usize], _) = match &self.graph {
            Some(graph) => (graph.successors(i), None),
            None => (&[], self.successor(i)),
        };
        listed.iter().copied().chain(single)
    }

    /// Whether `from` hands over to `to`.
    #[must_use]
    pub fn hands_over(&self, from: usize, to: usize) -> bool {
        self.successors(from).any(|s| s == to)
    }

    /// Raises each `ν_i` just enough that its successors' `α` are at least `α_i / ν_i`, the
    /// condition [`Smp::validate`] checks (for parameters set by hand or drawn at random).
    pub fn raise_saddle_values(&mut self) {
        let edges: Vec<(usize, usize)> = (0..self.kernels())
            .flat_map(|i| self.successors(i).map(move |j| (i, j)))
            .collect();
        for (i, j) in edges {
            let (alpha_i, alpha_j) = (self.alpha[i], self.alpha[j]);
            if alpha_j > 0.0 && alpha_j < alpha_i / self.nu[i] {
                let mut nu = alpha_i / alpha_j;
                while alpha_j < alpha_i / nu {
                    nu = nu.next_up();
                }
                self.nu[i] = nu;
            }
        }
    }

    /// Checks the parameters.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless `α, β, ν > 0`, `ε ≥ 0`, `0 ≤ lower < upper` and all are
    /// finite; [`Error::SizeMismatch`] when the vectors differ in length;
    /// [`Error::InvalidSaddle`] naming the first saddle `i` whose successor `j` has
    /// `α_j < α_i / ν_i` (for every edge of a graph); a cycle of fewer than 3 saddles;
    /// [`Error::SizeMismatch`] for a graph of another `K`.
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
        if let Some(graph) = &self.graph {
            ensure_len("saddles of the graph", k, graph.kernels())?;
        } else if self.topology == Topology::Cycle && k < 3 {
            // With two saddles each one's way out is the other's way in: no heteroclinic
            // cycle exists, and the channel would stall at the second saddle.
            return Err(Error::InvalidParameter {
                name: "topology",
                reason: "a cycle needs at least 3 saddles",
            });
        }
        for saddle in 0..k {
            for next in self.successors(saddle) {
                // SHCTools' `shc_lv_params` condition (`docs/reference.md` §6.6): below it the
                // band entry would be negative (the chain) or clipped to 0 (the cycle), and the
                // successor would no longer grow at α_i/ν_i near saddle i.
                if self.alpha[next] < self.alpha[saddle] / self.nu[saddle] {
                    return Err(Error::InvalidSaddle {
                        saddle,
                        reason: "the next saddle's alpha is below this saddle's alpha / nu, so \
                                 the channel would not leave it as designed (raise the next \
                                 alpha or this nu)",
                    });
                }
            }
        }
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

    /// The network's interaction structure for the fast kernels (validates first).
    ///
    /// # Errors
    /// As [`Smp::validate`].
    pub(crate) fn network(&self) -> Result<SaddleNetwork> {
        self.validate()?;
        Ok(SaddleNetwork::new(&Coefficients {
            alpha: &self.alpha,
            beta: &self.beta,
            nu: &self.nu,
            epsilon: &self.epsilon,
            cycle: self.topology == Topology::Cycle,
            graph: self.graph.as_ref().map(Graph::edges),
            bounds: self
                .clamp
                .map_or((f64::NEG_INFINITY, f64::INFINITY), |c| (c.lower, c.upper)),
        }))
    }

    /// The activations `a_{k+1}` after every step (`docs/reference.md` §2.4). The noise comes from a
    /// `NormalSource` (the crate's block normal generator) seeded from `rng` (nothing is drawn when every `ε_i` is 0).
    ///
    /// # Errors
    /// Validation errors, or [`Error::Diverged`] when an activation leaves the finite range
    /// (possible without a clamp, or with a large `dt`).
    pub fn activations<R: Rng + ?Sized>(
        &self,
        system: &TransformationSystem,
        rng: &mut R,
    ) -> Result<Activations> {
        self.activations_with(system, rng, StepRule::Fast)
    }

    /// As [`Smp::activations`], with the step rule chosen explicitly (the definition is the
    /// tests' oracle for the fast kernels).
    ///
    /// # Errors
    /// As [`Smp::activations`].
    #[doc(hidden)]
    pub fn activations_with<R: Rng + ?Sized>(
        &self,
        system: &TransformationSystem,
        rng: &mut R,
        rule: StepRule,
    ) -> Result<Activations> {
        system.validate()?;
        let network = self.network()?;
        let mut act = Activations::zeroed(self.kernels(), system.steps);
        let mut writer = act.by_steps();
        let mut sink = |step: usize, state: &[f64]| writer.push(step, state);
        match rule {
            StepRule::Fast => run_channel(&network, &self.a0, span(system), rng, &mut sink)?,
            StepRule::Definition => model::run(self, system, rng, &mut sink)?,
        }
        writer.finish();
        Ok(act)
    }
}

/// [`Smp::activations`] in pieces of bounded work (a few hundred thousand saddle-steps each),
/// for a caller that must keep its thread responsive: the same states, so the same bits. A run
/// that a vector kernel takes (few saddles) is done when it starts.
///
/// ```
/// use saddlepath::noise::{Stream, seeded};
/// use saddlepath::Resumable;
/// use saddlepath::smp::ActivationsInPieces;
/// use saddlepath::{Smp, TransformationSystem};
///
/// let system = TransformationSystem::default();
/// let smp = Smp::paper(40).unwrap();
/// let mut build =
///     ActivationsInPieces::start(&smp, &system, &mut seeded(1, Stream::RolloutNoise)).unwrap();
/// while !build.advance() {
///     // draw a frame, handle input...
/// }
/// let one_go = smp.activations(&system, &mut seeded(1, Stream::RolloutNoise)).unwrap();
/// assert_eq!(build.finish().unwrap(), one_go);
/// ```
#[derive(Clone)]
pub struct ActivationsInPieces {
    activations: Activations,
    run: ChannelInPieces,
    /// The error that ended the run, if one did.
    failed: Option<Error>,
}

impl core::fmt::Debug for ActivationsInPieces {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("ActivationsInPieces")
            .field("progress", &self.run.progress())
            .finish_non_exhaustive()
    }
}

impl ActivationsInPieces {
    /// Checks `smp` and `system` and seeds the channel's noise from `rng`, as
    /// [`Smp::activations`] does.
    ///
    /// # Errors
    /// As [`Smp::activations`].
    pub fn start<R: Rng + ?Sized>(
        smp: &Smp,
        system: &TransformationSystem,
        rng: &mut R,
    ) -> Result<Self> {
        system.validate()?;
        let mut activations = Activations::zeroed(smp.kernels(), system.steps);
        let mut writer = activations.by_steps();
        let mut sink = |step: usize, state: &[f64]| writer.push(step, state);
        let run = smp.channel_in_pieces(system, rng, &mut sink)?;
        writer.finish();
        Ok(Self {
            activations,
            run,
            failed: None,
        })
    }
}

impl Resumable for ActivationsInPieces {
    type Output = Activations;
    type Error = Error;

    /// Runs the next steps of the channel (about `2^18` saddle-steps); `true` once every step
    /// has run or the channel diverged.
    fn advance(&mut self) -> bool {
        if self.failed.is_some() {
            return true;
        }
        let mut writer = self.activations.by_steps();
        let mut sink = |step: usize, state: &[f64]| writer.push(step, state);
        let done = self.run.advance(&mut sink);
        writer.finish();
        done.unwrap_or_else(|error| {
            self.failed = Some(error);
            true
        })
    }

    fn progress(&self) -> f32 {
        if self.failed.is_some() {
            1.0
        } else {
            self.run.progress()
        }
    }

    /// The activations (running what is left first).
    ///
    /// # Errors
    /// As [`Smp::activations`] ([`Error::Diverged`]).
    fn finish(mut self) -> Result<Activations> {
        while !self.advance() {}
        match self.failed {
            Some(error) => Err(error),
            None => Ok(self.activations),
        }
    }
}

impl Smp {
    /// The fast kernels' run of this channel over `system`'s steps, in pieces
    /// ([`ActivationsInPieces`] and the SMP's learning use it; validates first).
    pub(crate) fn channel_in_pieces<R: Rng + ?Sized>(
        &self,
        system: &TransformationSystem,
        rng: &mut R,
        sink: &mut impl FnMut(usize, &[f64]),
    ) -> Result<ChannelInPieces> {
        ChannelInPieces::start(self.network()?, &self.a0, span(system), rng, sink)
    }
}

/// A system's steps as the kernels take them.
pub(crate) fn span(system: &TransformationSystem) -> Span {
    Span {
        dt: system.dt_secs,
        steps: system.steps,
    }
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

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn a_diverging_channel_in_pieces_ends_with_the_one_go_error() {
        let smp = Smp::uniform(40, 1e308, 1.0, 1.2, 0.0).expect("valid parameters");
        let system = TransformationSystem::default();
        let rng = || crate::noise::seeded(1, crate::noise::Stream::RolloutNoise);
        let one_go = smp.activations(&system, &mut rng()).expect_err("diverges");
        let mut build = ActivationsInPieces::start(&smp, &system, &mut rng()).expect("starts");
        while !build.advance() {}
        assert_eq!(build.progress(), 1.0, "an ended build is done");
        assert_eq!(build.finish().expect_err("diverges"), one_go);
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

    /// Every state of a run, as bits, stepped by the portable kernel.
    #[inline(always)]
    fn portable_bits(smp: &Smp, system: &TransformationSystem, seed: u64) -> Vec<u64> {
        let network = smp.network().expect("valid");
        let mut rng = crate::noise::seeded(seed, crate::noise::Stream::RolloutNoise);
        let mut bits = Vec::new();
        let mut sink = |_: usize, state: &[f64]| bits.extend(state.iter().map(|v| v.to_bits()));
        if crate::kernels::smp::run_portable(&network, &smp.a0, span(system), &mut rng, &mut sink)
            .is_err()
        {
            bits.push(u64::MAX);
        }
        bits
    }

    /// The same through [`run_channel`], which takes the vector kernel where it can.
    fn dispatched_bits(smp: &Smp, system: &TransformationSystem, seed: u64) -> Vec<u64> {
        let network = smp.network().expect("valid");
        let mut rng = crate::noise::seeded(seed, crate::noise::Stream::RolloutNoise);
        let mut bits = Vec::new();
        let mut sink = |_: usize, state: &[f64]| bits.extend(state.iter().map(|v| v.to_bits()));
        if run_channel(&network, &smp.a0, span(system), &mut rng, &mut sink).is_err() {
            bits.push(u64::MAX);
        }
        bits
    }

    #[test]
    fn every_vector_width_and_the_kernel_give_the_same_channel() {
        let system = TransformationSystem::default();
        for k in [1, 7, 8, 9, 10, 16, 17, 57] {
            for topology in [Topology::Chain, Topology::Cycle] {
                if topology == Topology::Cycle && k < 3 {
                    continue; // no cycle of fewer than 3 saddles
                }
                let mut smp = Smp::paper(k).expect("valid");
                smp.topology = topology;
                let results = crate::kernels::vector_width::in_every_width(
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
            let smp = crate::internals::random_network(&mut rng, k, case);
            let seed = rng.random();
            assert_eq!(
                dispatched_bits(&smp, &system, seed),
                portable_bits(&smp, &system, seed),
                "case {case}: {smp:?}"
            );
        }
    }
}
