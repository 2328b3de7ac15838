//! Choosing weights: learning (`docs/reference.md` §2.7 or the rollout fit), eq. (9) sampling,
//! scaling, random and zero, for the weight commands. (Fig. 4 is the library's `Experiment`.)

use saddlepath::Resumable;
use saddlepath::learn::Factored;
use saddlepath::noise::{Stream, seeded};
use saddlepath::{Activations, Model, ModelKind, Task, Trajectory, Weights, learn};

use crate::document::{Learner, Params};
use crate::error::AppResult;

/// A way to set a model's weights.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WeightAction {
    /// Fit the weights to the path with the document's learner.
    Learn,
    /// Eq. (9): the path sampled at `K` points, scaled by the curvature-and-speed factor.
    SampleEq9,
    /// The path sampled at `K` points, scaled by `α_y + β_y` (the script's scaled start, `docs/reference.md` §2.6).
    Scale,
    /// The script's random start `U(−5, 5)`, from this seed.
    Random {
        /// The seed of the draw.
        seed: u64,
    },
    /// All zero (the unforced system).
    Zero,
}

impl WeightAction {
    /// A short label for buttons and messages.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::Learn => "Learn",
            Self::SampleEq9 => "Sample (eq. 9)",
            Self::Scale => "Scale",
            Self::Random { .. } => "Random",
            Self::Zero => "Zero",
        }
    }
}

/// The weights `action` gives `kind` for this path and these parameters, or `None` for
/// [`WeightAction::Learn`], which needs the built model: see [`learn_weights`].
///
/// # Errors
/// When the library refuses the parameters or the path.
pub fn weights_for(
    action: WeightAction,
    kind: ModelKind,
    params: &Params,
    trajectory: &Trajectory,
) -> AppResult<Option<Weights>> {
    let (d, k) = (trajectory.dimensions(), params.kernels());
    let system = &params.model.system;
    Ok(Some(match action {
        WeightAction::Learn => return Ok(None),
        WeightAction::SampleEq9 => Weights::sampled_eq9(trajectory, k, system)?,
        WeightAction::Scale => {
            Weights::scaled_from_trajectory(trajectory, k, system.alpha_y + system.beta_y)?
        }
        WeightAction::Random { seed } => {
            let salt = match kind {
                ModelKind::Dmp => 0,
                ModelKind::Smp => 1,
            };
            Weights::random_uniform(
                d,
                k,
                (-5.0, 5.0),
                &mut seeded(seed.wrapping_mul(2).wrapping_add(salt), Stream::Weights),
            )?
        }
        WeightAction::Zero => Weights::zeros(d, k)?,
    }))
}

/// Weights for `model` learned with the document's learner; `activations` are the model's
/// rollout activations (the rollout fit works on them; the reference learner runs its own grid).
///
/// # Errors
/// When the learning problem is degenerate or a rollout diverges.
pub fn learn_weights(
    model: &Model,
    activations: &Activations,
    params: &Params,
    trajectory: &Trajectory,
) -> AppResult<Weights> {
    Ok(
        WeightsInPieces::start(model, activations, params, trajectory, None)?
            .finish()?
            .weights,
    )
}

/// A finished [`WeightsInPieces`]: the weights, and the factors of the learning problem's design
/// matrix when the learner keeps them (`saddlepath::learn::Factored`: the next learning of
/// the same problem with other targets, after a change of the gains or the goal, reuses them).
#[derive(Debug, Clone)]
pub struct Learnt {
    /// The learned weights.
    pub weights: Weights,
    /// The design matrix's factors, if any.
    pub factored: Option<Factored>,
    /// Whether the factors given to [`WeightsInPieces::start`] were used (no factorisation ran).
    pub reused: bool,
    /// The numerical rank of the learning problem's design matrix: below `K`, some kernels
    /// add nothing the others do not, and the minimum-norm weights were taken.
    pub rank: usize,
}

/// A model's learning in progress, for a rebuild that spreads its work over frames: the
/// script's learners (and the DMP's ridge learner) in pieces of bounded work
/// (`saddlepath::learn::LearningInPieces`: at `K = 1000` with the paper's widths, or on a long
/// duration's step grid, the whole learning is far longer than a frame), the rollout fit in
/// one piece when it starts.
#[derive(Debug, Clone)]
pub enum WeightsInPieces {
    /// The batch learning, piece by piece.
    Batch(Box<learn::LearningInPieces>),
    /// Learned already.
    Done(Box<learn::Learned>),
}

impl WeightsInPieces {
    /// Starts learning `model` with the document's learner (see [`learn_weights`]), on
    /// `earlier`'s factors when they are of this learning problem (the batch learners: see
    /// `saddlepath::learn::LearningInPieces::reusing`; the same weights either way).
    ///
    /// # Errors
    /// When the library refuses the parameters or the path, or (for a learner that runs in one
    /// piece) the learning fails.
    pub fn start(
        model: &Model,
        activations: &Activations,
        params: &Params,
        trajectory: &Trajectory,
        earlier: Option<&Factored>,
    ) -> AppResult<Self> {
        let m = &params.model;
        Ok(match params.learner {
            Learner::Reference | Learner::Ridge => {
                // On the document's learning grid, the same for both models (the path's own
                // points, or the path at every step: `saddlepath::LearningGrid`).
                let grid = m.learning_path(trajectory)?;
                let samples = &grid;
                let learning = match (params.learner, model) {
                    (Learner::Ridge, Model::Dmp(dmp)) => learn::LearningInPieces::dmp_ridge(
                        &m.system,
                        dmp,
                        samples,
                        learn::DEFAULT_RIDGE,
                    )?,
                    (_, Model::Dmp(dmp)) => {
                        learn::LearningInPieces::dmp_reference(&m.system, dmp, samples)?
                    }
                    (_, Model::Smp(smp)) => {
                        learn::LearningInPieces::smp_reference(&m.system, smp, samples, m.seed)?
                    }
                };
                let learning = match earlier {
                    Some(factored) => learning.reusing(factored),
                    None => learning,
                };
                Self::Batch(Box::new(learning))
            }
            Learner::RolloutFit => Self::Done(Box::new(learn::rollout_fit(
                &m.system,
                activations,
                &Task::reference(trajectory),
                trajectory,
            )?)),
        })
    }
}

impl Resumable for WeightsInPieces {
    type Output = Learnt;
    type Error = crate::error::AppError;

    /// Runs the next piece; `true` once the weights are ready.
    fn advance(&mut self) -> bool {
        match self {
            Self::Batch(learning) => learning.advance(),
            Self::Done(_) => true,
        }
    }

    /// The fraction done, in `[0, 1]`.
    fn progress(&self) -> f32 {
        match self {
            Self::Batch(learning) => learning.progress(),
            Self::Done(_) => 1.0,
        }
    }

    /// The learned weights and factors (running what is left first).
    ///
    /// # Errors
    /// When the learning problem is degenerate.
    fn finish(self) -> AppResult<Learnt> {
        Ok(match self {
            Self::Batch(mut learning) => {
                while !learning.advance() {}
                let reused = learning.reused();
                let (learned, factored) = learning.finish_factored()?;
                Learnt {
                    weights: learned.weights,
                    factored,
                    reused,
                    rank: learned.rank,
                }
            }
            Self::Done(learned) => Learnt {
                weights: learned.weights,
                factored: None,
                reused: false,
                rank: learned.rank,
            },
        })
    }
}
