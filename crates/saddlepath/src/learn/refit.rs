//! Learning again on a design matrix factored before: the batch learners' design matrix
//! (`docs/reference.md` §2.7: the DMP's `A = x̂ ⊙ Ψ`, the SMP's `E` from its learning channel)
//! depends on the kernels, `τ`, `dt`, the steps, the number of samples and (for the SMP) the
//! learning channel's seed, never on the path's positions or the gains `α_y`, `β_y`, which
//! shape only the targets `b`. A change of the gains, of the goal, or a new path on the same
//! samples (the step grid of designed timing has `N + 1` whatever the path) needs only
//! `Qᵀ b` and the back substitution from the factors: `O(L r D + L K D)` against the pivoted
//! QR's `O(L K r)`, `O(L W D)` against the banded QR's `O(L W²)` (local widths).

use alloc::boxed::Box;
use alloc::sync::Arc;
use alloc::vec::Vec;

use saddlepath_linalg::least_squares;

use super::{
    Learned, NOT_FINITE, NOT_FINITE_PROBLEM, band_targets, dmp_targets, learned, smp_targets,
};
use crate::dmp::Dmp;
use crate::error::{Result, all_finite};
use crate::smp::Smp;
use crate::system::TransformationSystem;
use crate::trajectory::Trajectory;

/// The factors of a batch learning's design matrix, kept by
/// [`super::LearningInPieces::finish_factored`] so that a later learning of the same problem
/// with other targets ([`super::LearningInPieces::reusing`]) skips the factorisation. Such a
/// learning gives the same bits as learning from scratch. The pivoted QR's solves (more than 64
/// kernels, or the ridge learner) and the banded solver's (local widths) have factors; a dense
/// problem of at most 64 kernels has none (its learning is cheap anyway). Cloning shares the
/// factors (at `K = 1000` on 1000 samples the pivoted QR's hold about 9 MB, mostly `A`
/// itself, kept for the residual; the banded solver's a few hundred kB).
#[derive(Clone)]
pub struct Factored(Arc<Inner>);

struct Inner {
    design: Design,
    factors: Factors,
    kernels: usize,
}

/// The solver's factors, with what the targets are built from.
pub(super) enum Factors {
    /// The dense problem's pivoted QR, and the DMP's `Σ_i ψ_i` at each sample (its targets are
    /// `Σψ ⊙ f_d`; none for the SMP).
    Dense {
        factors: Box<least_squares::Factors>,
        sums: Option<Vec<f64>>,
    },
    /// The banded problem's Givens QR, and each row's sum of the Gaussians it keeps.
    Banded {
        factors: Box<least_squares::banded::Factors>,
        sums: Vec<f64>,
    },
}

impl core::fmt::Debug for Factored {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Factored")
            .field("kernels", &self.0.kernels)
            .field("bytes", &self.bytes())
            .finish_non_exhaustive()
    }
}

impl Factored {
    pub(super) fn new(design: Design, factors: Factors, kernels: usize) -> Self {
        Self(Arc::new(Inner {
            design,
            factors,
            kernels,
        }))
    }

    /// Whether `other` is these very factors (a learning that reused them keeps them).
    #[must_use]
    pub fn shares(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }

    /// About how many bytes the factors hold.
    #[must_use]
    pub fn bytes(&self) -> usize {
        match &self.0.factors {
            Factors::Dense { factors, sums } => {
                factors.bytes() + 8 * sums.as_ref().map_or(0, Vec::len)
            }
            Factors::Banded { factors, sums } => factors.bytes() + 8 * sums.len(),
        }
    }

    /// Whether these are the factors of `design`'s matrix.
    pub(super) fn fits(&self, design: &Design) -> bool {
        self.0.design.same_matrix(design)
    }

    /// The learning of `trajectory` with `system`'s gains on these factors: the targets built
    /// as the learner builds them, then solved ([`least_squares::Factors::solve`],
    /// [`least_squares::banded::Factors::solve`]). `None` where learning from scratch would
    /// take another path than these factors (the banded solve of the new targets not finite:
    /// from scratch the dense solver would have had the problem).
    ///
    /// # Errors
    /// As the learner's: non-finite targets, or no finite solution.
    pub(super) fn learn(
        &self,
        system: &TransformationSystem,
        trajectory: &Trajectory,
    ) -> Option<Result<Learned>> {
        let solved = match &self.0.factors {
            Factors::Dense { factors, sums } => {
                let b = match sums {
                    Some(sums) => dmp_targets(system, trajectory, sums),
                    None => smp_targets(system, trajectory),
                };
                // `A` was checked when it was factored; the targets are new.
                if !all_finite(b.as_slice()) {
                    return Some(Err(NOT_FINITE_PROBLEM));
                }
                factors.solve(b.as_slice())
            }
            Factors::Banded { factors, sums } => {
                // Where the targets are not finite or the banded solve fails, learning from
                // scratch goes on to the dense solver (the reference learner) or reports the
                // non-finite problem (the ridge): it decides.
                let b = band_targets(system, trajectory, sums);
                if !all_finite(&b) {
                    return None;
                }
                Some(factors.solve(&b)?)
            }
        };
        Some(
            solved
                .ok_or(NOT_FINITE)
                .and_then(|solved| learned(solved, self.0.kernels, trajectory.dimensions())),
        )
    }
}

/// Which learning problem, with what it needs besides the system and the samples.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Learner {
    Dmp { dmp: Dmp, ridge: Option<f64> },
    Smp { smp: Smp, seed: u64 },
}

/// What a learning problem's design matrix is a function of: the learner (its model, ridge or
/// seed), the system and the number of samples.
#[derive(Debug, Clone)]
pub(super) struct Design {
    pub(super) learner: Learner,
    pub(super) system: TransformationSystem,
    pub(super) samples: usize,
}

impl Design {
    /// Whether the two give the same design matrix, bit for bit (and the same solver): the
    /// same learner and samples, and systems that differ at most in the gains.
    fn same_matrix(&self, other: &Self) -> bool {
        self.learner == other.learner
            && self.samples == other.samples
            && self.system.same_apart_from_gains(&other.system)
    }
}
