//! The SMP channel's fast kernels and the dispatch between them. Each computes the step of
//! [`crate::smp`]'s definition ([`StepRule::Definition`], eq. 6 with the dense product) with the
//! `O(K)` product instead, in one fixed order of operations:
//! - [`step`]: the portable fast step, the arithmetic every other kernel follows;
//! - `avx512`: the same step for `K ≤ 16` with the whole channel in AVX-512 registers and the
//!   next steps' normal draws made in the same loop;
//! - `simd128`: the same step in the browser, in `⌈K/2⌉` two-lane WebAssembly registers.
//!
//! The fast step agrees with the definition to rounding (tests: 1e-12 over whole runs); the
//! vector kernels give the portable step's bits (tests below and in `tests/wasm.rs`).

use rand::Rng;

#[cfg(any(
    all(feature = "std", target_arch = "x86_64"),
    all(target_arch = "wasm32", target_feature = "simd128")
))]
use super::normals::NormalSource;
use crate::error::Result;
use crate::smp::{Channel, SaddleNetwork, Smp, StepRule};
use crate::system::TransformationSystem;

#[cfg(all(feature = "std", target_arch = "x86_64"))]
mod avx512;
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
mod simd128;
pub(crate) mod step;

/// Runs `smp`'s channel through every step of `system`, handing each state `a_{k+1}` to
/// `sink(k, a)`. With the fast product and `K ≤ 16` on a processor with AVX-512F, the vector
/// kernel (`avx512`) runs it; otherwise a [`Channel`] in the widest vector unit. Both give the
/// same bits.
///
/// # Errors
/// [`Error::Diverged`](crate::Error::Diverged) as [`Channel::step`].
pub(crate) fn run_channel<R: Rng + ?Sized>(
    smp: &Smp,
    network: &SaddleNetwork,
    system: &TransformationSystem,
    rng: &mut R,
    rule: StepRule,
    sink: &mut impl FnMut(usize, &[f64]),
) -> Result<()> {
    // The kernels own the run's source of draws, seeded as a `Channel` seeds its own.
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    {
        let small = network.kernels() <= avx512::MAX_KERNELS;
        if rule == StepRule::Fast && small && std::is_x86_feature_detected!("avx512f") {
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
    if rule == StepRule::Fast && network.kernels() <= simd128::MAX_KERNELS {
        let normals = network.noisy.then(|| NormalSource::from_rng(rng));
        let (a0, dt, steps) = (&smp.a0, system.dt_secs, system.steps);
        return simd128::run(network, a0, dt, steps, normals, sink);
    }
    run_portable(smp, network, system, rng, rule, sink)
}

/// [`run_channel`] (fast product) in pieces, for a caller that must keep its thread
/// responsive: a run that a vector kernel takes (few saddles: short) is done in the first
/// piece, as [`run_channel`] does it; any other steps a [`Channel`] a bounded number of steps a
/// piece. The same states in the same order as [`run_channel`], so the same bits.
#[derive(Clone)]
pub(crate) struct ChannelInPieces {
    network: SaddleNetwork,
    system: TransformationSystem,
    stepping: Option<(Channel, usize)>,
}

/// About how many saddle-steps one piece of [`ChannelInPieces`] runs.
pub(crate) const CHANNEL_PIECE: usize = 1 << 18;

impl ChannelInPieces {
    /// Starts the run of `smp` (its noise seeded from `rng` now, as [`run_channel`] seeds it);
    /// when a vector kernel takes the run, the whole run happens here, into `sink`.
    ///
    /// # Errors
    /// As [`run_channel`].
    pub(crate) fn start<R: Rng + ?Sized>(
        smp: &Smp,
        system: &TransformationSystem,
        rng: &mut R,
        sink: &mut impl FnMut(usize, &[f64]),
    ) -> Result<Self> {
        let network = smp.network()?;
        let stepping = if takes_a_vector_kernel(&network) {
            run_channel(smp, &network, system, rng, StepRule::Fast, sink)?;
            None
        } else {
            Some((Channel::new(&network, smp, rng), 0))
        };
        Ok(Self {
            network,
            system: *system,
            stepping,
        })
    }

    /// The fraction of the steps run, in `[0, 1]`.
    pub(crate) fn progress(&self) -> f32 {
        match &self.stepping {
            Some((_, next)) => *next as f32 / self.system.steps.max(1) as f32,
            None => 1.0,
        }
    }

    /// Runs the next steps into `sink` (`sink(k, a_{k+1})` as [`run_channel`]); `true` once
    /// every step has run.
    ///
    /// # Errors
    /// As [`run_channel`].
    pub(crate) fn advance(&mut self, sink: &mut impl FnMut(usize, &[f64])) -> Result<bool> {
        let Some((channel, next)) = self.stepping.as_mut() else {
            return Ok(true);
        };
        let (network, system) = (&self.network, &self.system);
        let per_piece = (CHANNEL_PIECE / network.kernels().max(1)).max(1);
        let to = (*next + per_piece).min(system.steps);
        let from = *next;
        super::vector_width::widest(
            #[inline(always)]
            || {
                for step in from..to {
                    channel.step(network, system.dt_secs, StepRule::Fast, step)?;
                    sink(step, channel.state());
                }
                Ok(())
            },
        )?;
        *next = to;
        Ok(to >= system.steps)
    }
}

/// Whether [`run_channel`] with the fast product gives `network`'s run to a vector kernel.
#[allow(clippy::missing_const_for_fn, unused_variables)]
fn takes_a_vector_kernel(network: &SaddleNetwork) -> bool {
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    if network.kernels() <= avx512::MAX_KERNELS && std::is_x86_feature_detected!("avx512f") {
        return true;
    }
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    if network.kernels() <= simd128::MAX_KERNELS {
        return true;
    }
    false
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
    rule: StepRule,
    sink: &mut impl FnMut(usize, &[f64]),
) -> Result<()> {
    let mut channel = Channel::new(network, smp, rng);
    super::vector_width::widest(
        #[inline(always)]
        || {
            for step in 0..system.steps {
                channel.step(network, system.dt_secs, rule, step)?;
                sink(step, channel.state());
            }
            Ok(())
        },
    )
}

#[cfg(test)]
mod tests {
    use alloc::vec::Vec;

    use super::*;
    use crate::smp::Topology;

    /// Every state of a run, as bits, stepped by a [`Channel`] (the portable path).
    #[inline(always)]
    fn portable_bits(smp: &Smp, system: &TransformationSystem, seed: u64) -> Vec<u64> {
        let network = smp.network().expect("valid");
        let mut rng = crate::noise::seeded(seed, crate::noise::Stream::RolloutNoise);
        let mut channel = Channel::new(&network, smp, &mut rng);
        let mut bits = Vec::new();
        for step in 0..system.steps {
            if channel
                .step(&network, system.dt_secs, StepRule::Fast, step)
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
        if run_channel(smp, &network, system, &mut rng, StepRule::Fast, &mut sink).is_err() {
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
