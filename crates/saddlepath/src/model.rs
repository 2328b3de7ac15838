//! A DMP or an SMP behind one type, for callers that treat both alike.

use core::fmt;
use core::str::FromStr;

use crate::activations::Activations;
use crate::dmp::Dmp;
use crate::error::Result;
use crate::learn::{self, Learned};
use crate::noise::{Stream, seeded};
use crate::smp::Smp;
use crate::system::TransformationSystem;
use crate::trajectory::Trajectory;
use crate::work::Resumable;

/// Which family of movement primitive.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum ModelKind {
    /// Dynamic Movement Primitive (Gaussian kernels over a decaying phase).
    Dmp,
    /// SHC-based Movement Primitive (Lotka-Volterra saddles).
    Smp,
}

impl ModelKind {
    /// `"dmp"` or `"smp"`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Dmp => "dmp",
            Self::Smp => "smp",
        }
    }
}

impl fmt::Display for ModelKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ModelKind {
    type Err = &'static str;
    fn from_str(s: &str) -> core::result::Result<Self, Self::Err> {
        match s {
            "dmp" => Ok(Self::Dmp),
            "smp" => Ok(Self::Smp),
            _ => Err("unknown model: expected dmp or smp"),
        }
    }
}

/// A model's kernels.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Model {
    /// A DMP.
    Dmp(Dmp),
    /// An SMP.
    Smp(Smp),
}

impl Model {
    /// The paper's model of the given kind with `K` kernels.
    ///
    /// # Errors
    /// For `K` out of range.
    pub fn paper(kind: ModelKind, kernels: usize) -> Result<Self> {
        Ok(match kind {
            ModelKind::Dmp => Self::Dmp(Dmp::paper(kernels)?),
            ModelKind::Smp => Self::Smp(Smp::paper(kernels)?),
        })
    }

    /// Its kind.
    #[must_use]
    pub fn kind(&self) -> ModelKind {
        match self {
            Self::Dmp(_) => ModelKind::Dmp,
            Self::Smp(_) => ModelKind::Smp,
        }
    }

    /// `K`.
    #[must_use]
    pub fn kernels(&self) -> usize {
        match self {
            Self::Dmp(m) => m.kernels(),
            Self::Smp(m) => m.kernels(),
        }
    }

    /// The rollout activations; an SMP draws its noise from `seed`'s rollout stream.
    ///
    /// # Errors
    /// As [`Dmp::activations`] and [`Smp::activations`].
    pub fn activations(&self, system: &TransformationSystem, seed: u64) -> Result<Activations> {
        match self {
            Self::Dmp(m) => m.activations(system),
            Self::Smp(m) => m.activations(system, &mut seeded(seed, Stream::RolloutNoise)),
        }
    }

    /// The script's batch learning; an SMP runs its learning channel with `seed`'s learning
    /// stream (the script's separate learning loop, `docs/reference.md` §2.7).
    ///
    /// # Errors
    /// As [`learn::reference_dmp`] and [`learn::reference_smp`].
    pub fn learn_reference(
        &self,
        system: &TransformationSystem,
        trajectory: &Trajectory,
        seed: u64,
    ) -> Result<Learned> {
        match self {
            Self::Dmp(m) => learn::reference_dmp(system, m, trajectory),
            Self::Smp(m) => {
                learn::LearningInPieces::smp_reference(system, m, trajectory, seed)?.finish()
            }
        }
    }
}
