//! The evolving state of a saddle network and its fast step (eq. 6 as the script integrates it,
//! `docs/reference.md` §2.4, with the `O(K)` product), and the standard normal draws that feed
//! it, `K` a step in order. `crate::smp::model` steps the printed definition from the same draws.

use alloc::vec;
use alloc::vec::Vec;

use rand::Rng;

use super::SaddleNetwork;
use super::step as fast_step;
use crate::error::{Error, Result};
use crate::kernels::normals::NormalSource;

/// About how many draws a [`Draws`] makes at a time (a whole number of steps' worth, at least
/// one step's).
const DRAWS_PER_REFILL: usize = 256;

/// The standard normal draws `z` of a run, `K` per step in order, made a few steps at a time.
#[derive(Debug, Clone)]
pub(crate) struct Draws {
    /// Draws for the next few steps (see [`DRAWS_PER_REFILL`]); this step's start at `next`.
    buffer: Vec<f64>,
    /// Where this step's draws start in `buffer`; at its end, the buffer is refilled.
    next: usize,
    /// Where the draws come from (`None` without noise: the buffer's zeros stand in).
    normals: Option<NormalSource>,
}

impl Draws {
    /// Draws for `kernels` saddles, seeded from `rng` when `noisy` (nothing is drawn from `rng`
    /// otherwise).
    pub(crate) fn new<R: Rng + ?Sized>(kernels: usize, noisy: bool, rng: &mut R) -> Self {
        // Without noise, one step's zeros stand in for the draws.
        let steps_per_refill = if noisy {
            (DRAWS_PER_REFILL / kernels.max(1)).max(1)
        } else {
            1
        };
        Self {
            buffer: vec![0.0; kernels * steps_per_refill],
            next: usize::MAX,
            normals: noisy.then(|| NormalSource::from_rng(rng)),
        }
    }

    /// Whether the draws are real (some `ε_i` is not 0).
    pub(crate) fn noisy(&self) -> bool {
        self.normals.is_some()
    }

    /// The next step's `K` draws (`kernels` as given to [`Draws::new`]).
    #[inline(always)]
    pub(crate) fn next_step(&mut self, kernels: usize) -> &[f64] {
        // The draws come from a pass of their own every few steps: they do not depend on the
        // state, and one long `fill` costs less than many short ones.
        let mut first = 0;
        if let Some(normals) = &mut self.normals {
            if self.next >= self.buffer.len() {
                normals.fill(&mut self.buffer);
                self.next = 0;
            }
            first = self.next;
            self.next += kernels;
        }
        // The buffer holds a whole number of steps' draws, so this is always `K` of them.
        &self.buffer[first..first + kernels]
    }
}

/// The evolving state of a saddle network: `a` plus scratch space, stepped in place by the fast
/// step.
#[derive(Debug, Clone)]
pub(crate) struct Channel {
    a: Vec<f64>,
    /// The next state, written while `a` is read; the two swap after each step.
    next: Vec<f64>,
    /// A graph's extra edges' terms for this step (empty for a chain or cycle).
    extra: Vec<f64>,
    draws: Draws,
}

impl Channel {
    /// A channel at `a0`, its noise seeded from `rng` (nothing is drawn from `rng` when the
    /// network has no noise).
    #[must_use]
    pub(crate) fn new<R: Rng + ?Sized>(network: &SaddleNetwork, a0: &[f64], rng: &mut R) -> Self {
        let k = network.kernels();
        Self {
            a: a0.to_vec(),
            next: vec![0.0; k],
            extra: if network.sparse() {
                vec![0.0; k]
            } else {
                Vec::new()
            },
            draws: Draws::new(k, network.noisy, rng),
        }
    }

    /// The current activations.
    #[must_use]
    pub(crate) fn state(&self) -> &[f64] {
        &self.a
    }

    /// One step (`docs/reference.md` §2.4): `a ← clamp(a + a ⊙ (α − M a) dt + ε ⊙ √dt N(0, 1))`.
    ///
    /// # Errors
    /// [`Error::Diverged`] naming `step` when an activation is not finite or beyond 1e12.
    #[inline(always)]
    pub(crate) fn step(&mut self, network: &SaddleNetwork, dt: f64, step: usize) -> Result<()> {
        self.step_with::<false>(network, dt, step, &[])
    }

    /// One step with an input `u` per saddle (eq. 6's input term `C z`, added as `u_i dt`
    /// before the clamp). `u` has `K` values (the caller checks them).
    ///
    /// # Errors
    /// As [`Channel::step`].
    #[inline(always)]
    pub(crate) fn step_driven(
        &mut self,
        network: &SaddleNetwork,
        dt: f64,
        step: usize,
        u: &[f64],
    ) -> Result<()> {
        self.step_with::<true>(network, dt, step, u)
    }

    #[inline(always)]
    fn step_with<const DRIVEN: bool>(
        &mut self,
        network: &SaddleNetwork,
        dt: f64,
        step: usize,
        u: &[f64],
    ) -> Result<()> {
        let k = self.a.len();
        let noisy = self.draws.noisy();
        let z = self.draws.next_step(k);
        let u = if DRIVEN { u } else { z };
        let (a, next) = (&self.a, &mut self.next);
        let bad = if network.sparse() {
            network.extra_terms(a, &mut self.extra);
            let e = &self.extra;
            if noisy {
                fast_step::advance::<true, DRIVEN, true>(network, dt, a, z, u, e, next)
            } else {
                fast_step::advance::<false, DRIVEN, true>(network, dt, a, z, u, e, next)
            }
        } else if noisy {
            fast_step::advance::<true, DRIVEN, false>(network, dt, a, z, u, z, next)
        } else {
            fast_step::advance::<false, DRIVEN, false>(network, dt, a, z, u, z, next)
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
