//! The SMP channel's fast kernels and the dispatch between them. Each computes the step of the
//! printed definition (`crate::smp::model`, eq. 6 with the dense `ρ` of eq. 7) with the `O(K)`
//! product of [`SaddleNetwork`] instead, in one fixed order of operations:
//! - [`step`]: the portable fast step, the arithmetic every other kernel follows;
//! - `avx512`: the same step for `K ≤ 16` with the whole channel in AVX-512 registers and the
//!   next steps' normal draws made in the same loop;
//! - `simd128`: the same step in the browser, in `⌈K/2⌉` two-lane WebAssembly registers.
//!
//! The kernels take plain coefficients ([`Coefficients`]) and know nothing of the models. The
//! fast step agrees with the definition to rounding (tests in `crate::smp::model`: 1e-12 over
//! whole runs, with random per-saddle `α`, `β`, `ν`); the vector kernels give the portable
//! step's bits (tests in `crate::smp` and `tests/wasm.rs`).

use rand::Rng;

#[cfg(any(
    all(feature = "std", target_arch = "x86_64"),
    all(target_arch = "wasm32", target_feature = "simd128")
))]
use super::normals::NormalSource;
use crate::error::Result;

#[cfg(all(feature = "std", target_arch = "x86_64"))]
mod avx512;
mod channel;
mod network;
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
mod simd128;
pub(crate) mod step;

pub(crate) use channel::{Channel, Draws};
pub use network::{Coefficients, SaddleNetwork};

/// A run's length: `steps` steps of `dt` seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Span {
    /// The step (s).
    pub dt: f64,
    /// How many steps.
    pub steps: usize,
}

/// Runs the channel from `a0` through every step of `span` with the fast product, handing each
/// state `a_{k+1}` to `sink(k, a)`. With `K ≤ 16` (and no edges beyond the band: a chain or
/// cycle) on a processor with AVX-512F the vector kernel (`avx512`) runs it; in the browser with `K ≤ 16` the WebAssembly one; otherwise a [`Channel`]
/// in the widest vector unit. All give the same bits.
///
/// # Errors
/// [`Error::Diverged`](crate::error::Error::Diverged) as [`Channel::step`].
pub(crate) fn run_channel<R: Rng + ?Sized>(
    network: &SaddleNetwork,
    a0: &[f64],
    span: Span,
    rng: &mut R,
    sink: &mut impl FnMut(usize, &[f64]),
) -> Result<()> {
    // The kernels own the run's source of draws, seeded as a `Channel` seeds its own.
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    {
        let small = network.kernels() <= avx512::MAX_KERNELS && !network.sparse();
        if small && std::is_x86_feature_detected!("avx512f") {
            let Span { dt, steps } = span;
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
    if network.kernels() <= simd128::MAX_KERNELS && !network.sparse() {
        let normals = network.noisy.then(|| NormalSource::from_rng(rng));
        return simd128::run(network, a0, span.dt, span.steps, normals, sink);
    }
    run_portable(network, a0, span, rng, sink)
}

/// [`run_channel`] in pieces, for a caller that must keep its thread responsive: a run that a
/// vector kernel takes (few saddles: short) is done in the first piece, as [`run_channel`] does
/// it; any other steps a [`Channel`] a bounded number of steps a piece. The same states in the
/// same order as [`run_channel`], so the same bits.
#[derive(Clone)]
pub(crate) struct ChannelInPieces {
    network: SaddleNetwork,
    span: Span,
    stepping: Option<(Channel, usize)>,
}

/// About how many saddle-steps one piece of [`ChannelInPieces`] runs.
pub(crate) const CHANNEL_PIECE: usize = 1 << 18;

impl ChannelInPieces {
    /// Starts the run from `a0` (its noise seeded from `rng` now, as [`run_channel`] seeds it);
    /// when a vector kernel takes the run, the whole run happens here, into `sink`.
    ///
    /// # Errors
    /// As [`run_channel`].
    pub(crate) fn start<R: Rng + ?Sized>(
        network: SaddleNetwork,
        a0: &[f64],
        span: Span,
        rng: &mut R,
        sink: &mut impl FnMut(usize, &[f64]),
    ) -> Result<Self> {
        let stepping = if takes_a_vector_kernel(&network) {
            run_channel(&network, a0, span, rng, sink)?;
            None
        } else {
            Some((Channel::new(&network, a0, rng), 0))
        };
        Ok(Self {
            network,
            span,
            stepping,
        })
    }

    /// The fraction of the steps run, in `[0, 1]`.
    pub(crate) fn progress(&self) -> f32 {
        match &self.stepping {
            Some((_, next)) => *next as f32 / self.span.steps.max(1) as f32,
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
        let (network, span) = (&self.network, self.span);
        let per_piece = (CHANNEL_PIECE / network.kernels().max(1)).max(1);
        let to = (*next + per_piece).min(span.steps);
        let from = *next;
        super::vector_width::widest(
            #[inline(always)]
            || {
                for step in from..to {
                    channel.step(network, span.dt, step)?;
                    sink(step, channel.state());
                }
                Ok(())
            },
        )?;
        *next = to;
        Ok(to >= span.steps)
    }
}

/// Whether [`run_channel`] gives `network`'s run to a vector kernel.
#[allow(clippy::missing_const_for_fn, unused_variables)]
fn takes_a_vector_kernel(network: &SaddleNetwork) -> bool {
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    if network.kernels() <= avx512::MAX_KERNELS
        && !network.sparse()
        && std::is_x86_feature_detected!("avx512f")
    {
        return true;
    }
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    if network.kernels() <= simd128::MAX_KERNELS && !network.sparse() {
        return true;
    }
    false
}

/// [`run_channel`] without the vector kernel: a [`Channel`] in the widest vector unit.
///
/// # Errors
/// As [`run_channel`].
pub(crate) fn run_portable<R: Rng + ?Sized>(
    network: &SaddleNetwork,
    a0: &[f64],
    span: Span,
    rng: &mut R,
    sink: &mut impl FnMut(usize, &[f64]),
) -> Result<()> {
    let mut channel = Channel::new(network, a0, rng);
    super::vector_width::widest(
        #[inline(always)]
        || {
            for step in 0..span.steps {
                channel.step(network, span.dt, step)?;
                sink(step, channel.state());
            }
            Ok(())
        },
    )
}
