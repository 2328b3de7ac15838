//! Dynamic Movement Primitives (DMPs) and SHC-based Movement Primitives (SMPs).
//!
//! Both drive the same transformation system, `τ ÿ = α_y (β_y (g − y) − ẏ) + f` (eq. 1). A DMP's
//! forcing term `f` is a normalised sum of Gaussian kernels over a decaying phase (eqs. 2-4); an
//! SMP's is the plain sum `Σ a_i w_i` of the activations of a stable heteroclinic channel, a chain
//! of Lotka-Volterra saddles (eqs. 5-7). An SMP weight is therefore the point in task space the
//! system heads for while its saddle is active: `p_i = g + w_i / (α_y β_y)`.
//!
//! The paper: N. A. Rouse and K. A. Daltorio, "Visualization of Stable Heteroclinic Channel-Based
//! Movement Primitives", *IEEE Robotics and Automation Letters* 6, 2343–2348 (2021). Equation
//! numbers (eq. 1-9) are the paper's; `docs/reference.md` in the repository describes the
//! authors' script, which the reference mode follows, and every place where it departs from the
//! paper, in numbered sections (`§N`) that the documentation cites.
//!
//! # Conventions
//! - Time is discrete: `N` steps of `dt_secs` (default 1000 × 0.01 s). Positions and velocities have
//!   `N + 1` samples (step 0 is the start), accelerations, forcing and activations `N`.
//! - Indices are 0-based; `docs/reference.md` follows the script's 1-based ones (§1.4).
//! - Weights are `D × K`: one row per dimension, one column per kernel.
//! - "Reference mode" is the authors' script, followed exactly: the semi-implicit Euler step,
//!   kernels at the updated phase, the script's cost ([`cost::script_cost`]), learning grid and
//!   sampling rule ([`learn::reference_dmp`], [`learn::reference_smp`]). Better-engineered
//!   options stand beside it ([`learn::rollout_fit`], [`smp::Topology::Cycle`], stable kernel
//!   normalisation) and are named as such.
//! - Randomness always comes from a caller-given generator or seed ([`noise::seeded`]).
//! - Poses (a 3-D position and a unit quaternion) are [`pose`]'s: both models with `6 × K`
//!   weights, the orientation by the quaternion log and exp maps (`docs/reference.md` §9).
//! - The maths is `libm` or straight-line kernels of our own (a private module, and the
//!   `saddlepath-linalg` crate for the learners' least squares; each kernel held to the plain
//!   definition by tests), never fused and independent of the vector width, so native (at any
//!   width) and WebAssembly results are identical.
//!
//! # Example
//! ```
//! use saddlepath::{Experiment, Preset, Task, TransformationSystem, Weights, cost, rollout, Model, ModelKind};
//!
//! let path = Preset::Circle.trajectory();
//! let system = TransformationSystem::default();
//! let smp = Model::paper(ModelKind::Smp, 10)?;
//! let learned = smp.learn_reference(&system, &path, 1)?;
//! let activations = smp.activations(&system, 1)?;
//! let run = rollout(&system, &activations, &learned.weights, &Task::reference(&path))?;
//! let c = cost::script_cost(&run, &path)?;
//! assert!(c.total < 1000.0);
//! // Each SMP weight sits near the path: the point its saddle pulls toward.
//! let handle_x = path.goal()[0] + learned.weights.get(0, 3) / (system.alpha_y * system.beta_y);
//! assert!(handle_x.abs() < 1.0);
//! # Ok::<(), saddlepath::Error>(())
//! ```
#![no_std]

extern crate alloc;
#[cfg(feature = "std")]
extern crate std;

pub mod system;

pub mod dmp;
pub mod smp;

pub mod activations;
pub mod compat;
pub mod cost;
pub mod learn;
pub mod linear;
mod rollout;
pub mod runner;
pub mod weights;
pub mod work;

pub mod error;
pub(crate) mod grid;
pub mod model;
pub mod noise;
pub mod params;
pub mod pose;
pub mod trajectory;

pub mod paper;

#[doc(hidden)]
pub mod internals;
mod kernels;
mod math;

pub use activations::Activations;
pub use compat::{CompatDmp, CompatLearner, CompatRollout, CompatSchedule};
pub use cost::{CostBreakdown, CostKind};
pub use dmp::{Dmp, KernelSpacing, KernelWidths};
pub use error::{Error, Result};
pub use learn::Learned;
pub use linear::LinearRollout;
pub use model::{Model, ModelKind};
pub use paper::experiment::{CostTable, Experiment, ModelCosts};
pub use paper::presets::Preset;
pub use params::{DmpParams, LearningGrid, ModelParams, Models, SmpParams, TimingChoice};
pub use rollout::{REFERENCE_START_OFFSET, Rollout, Task, rollout};
pub use runner::{Input, Runner};
pub use smp::{
    Bias, Clamp, Decision, DwellRequest, Graph, Hold, Route, SaddleTiming, Smp, StepRule, Timing,
    Topology,
};
pub use system::TransformationSystem;
pub use trajectory::Trajectory;
pub use weights::Weights;
pub use work::Resumable;

/// The README's Rust snippets, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;
