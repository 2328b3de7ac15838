//! The paper's Fig. 4 comparison: the cost of each way of choosing weights, for both models.

use crate::cost::{self, CostBreakdown, CostKind};
use crate::error::Result;
use crate::learn::Learned;
use crate::model::{Model, ModelKind};
use crate::noise::{Stream, seeded};
use crate::params::{ModelParams, Models};
use crate::rollout::{Task, rollout};
use crate::system::TransformationSystem;
use crate::trajectory::Trajectory;
use crate::weights::Weights;

/// One model's row of the Fig. 4 table.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelCosts {
    /// Zero weights.
    pub zero: CostBreakdown,
    /// `U(−5, 5)` weights.
    pub random_uniform: CostBreakdown,
    /// `N(5, 10)` weights.
    pub random_normal: CostBreakdown,
    /// `(α_y + β_y)·p` weights.
    pub scaled: CostBreakdown,
    /// Eq. (9) weights.
    pub eq9: CostBreakdown,
    /// Batch-learned weights.
    pub learned: CostBreakdown,
    /// The learned weights and their fit.
    pub learned_weights: Learned,
}

/// Both models' rows.
#[derive(Debug, Clone, PartialEq)]
pub struct CostTable {
    /// The DMP row.
    pub dmp: ModelCosts,
    /// The SMP row.
    pub smp: ModelCosts,
}

/// The settings of a Fig. 4 run.
#[derive(Debug, Clone, PartialEq)]
pub struct Experiment {
    /// The transformation system.
    pub system: TransformationSystem,
    /// The DMP.
    pub dmp: Model,
    /// The SMP.
    pub smp: Model,
    /// The seed of every random draw (weights and SMP noise).
    pub seed: u64,
    /// Which cost definition.
    pub cost: CostKind,
}

impl Experiment {
    /// The paper's settings with `K` kernels, the given seed and SMP noise `ε`.
    ///
    /// # Errors
    /// For `K` out of range or a bad noise level.
    pub fn paper(kernels: usize, seed: u64, noise: f64) -> Result<Self> {
        let mut smp = crate::smp::Smp::paper(kernels)?;
        smp.epsilon.iter_mut().for_each(|e| *e = noise);
        smp.validate()?;
        Ok(Self {
            system: TransformationSystem::default(),
            dmp: Model::paper(ModelKind::Dmp, kernels)?,
            smp: Model::Smp(smp),
            seed,
            cost: CostKind::Script,
        })
    }

    /// The Fig. 4 experiment with `params`' models and `cost`.
    ///
    /// # Errors
    /// As [`ModelParams::models`].
    pub fn from_params(params: &ModelParams, cost: CostKind) -> Result<Self> {
        Ok(Self::with_models(params, params.models()?, cost))
    }

    /// The experiment for `params` with its already built `models` (from
    /// [`ModelParams::models`]) and `cost`.
    #[must_use]
    pub fn with_models(params: &ModelParams, models: Models, cost: CostKind) -> Self {
        Self {
            system: params.system,
            dmp: Model::Dmp(models.dmp),
            smp: Model::Smp(models.smp),
            seed: params.seed,
            cost,
        }
    }

    /// Costs every weight choice for both models on `trajectory`, from the script's start.
    ///
    /// Each model's rollouts share one noise realisation (the seed's rollout stream), so the bars
    /// differ only by their weights; the random weights come from the seed's weight stream, the
    /// DMP's drawn before the SMP's, as in the script.
    ///
    /// # Errors
    /// Any learning, rollout or validation error.
    pub fn cost_table(&self, trajectory: &Trajectory) -> Result<CostTable> {
        let mut rng = seeded(self.seed, Stream::Weights);
        let (d, k) = (trajectory.dimensions(), self.dmp.kernels());
        let uniform_dmp = Weights::random_uniform(d, k, (-5.0, 5.0), &mut rng)?;
        let uniform_smp = Weights::random_uniform(d, self.smp.kernels(), (-5.0, 5.0), &mut rng)?;
        let normal_dmp = Weights::random_normal(d, k, (5.0, 10.0), &mut rng)?;
        let normal_smp = Weights::random_normal(d, self.smp.kernels(), (5.0, 10.0), &mut rng)?;
        Ok(CostTable {
            dmp: self.model_costs(&self.dmp, trajectory, uniform_dmp, normal_dmp)?,
            smp: self.model_costs(&self.smp, trajectory, uniform_smp, normal_smp)?,
        })
    }

    /// The cost of `weights` for `model` on `trajectory`.
    ///
    /// # Errors
    /// As [`rollout`].
    pub fn evaluate(
        &self,
        model: &Model,
        trajectory: &Trajectory,
        weights: &Weights,
    ) -> Result<CostBreakdown> {
        let act = model.activations(&self.system, self.seed)?;
        let r = rollout(&self.system, &act, weights, &Task::reference(trajectory))?;
        cost::evaluate(self.cost, &r, trajectory)
    }

    fn model_costs(
        &self,
        model: &Model,
        trajectory: &Trajectory,
        uniform: Weights,
        normal: Weights,
    ) -> Result<ModelCosts> {
        let act = model.activations(&self.system, self.seed)?;
        let task = Task::reference(trajectory);
        let eval = |w: &Weights| -> Result<CostBreakdown> {
            cost::evaluate(
                self.cost,
                &rollout(&self.system, &act, w, &task)?,
                trajectory,
            )
        };
        let (d, k) = (trajectory.dimensions(), model.kernels());
        let factor = self.system.alpha_y + self.system.beta_y;
        let learned = model.learn_reference(&self.system, trajectory, self.seed)?;
        Ok(ModelCosts {
            zero: eval(&Weights::zeros(d, k)?)?,
            random_uniform: eval(&uniform)?,
            random_normal: eval(&normal)?,
            scaled: eval(&Weights::scaled_from_trajectory(trajectory, k, factor)?)?,
            eq9: eval(&Weights::sampled_eq9(trajectory, k, &self.system)?)?,
            learned: eval(&learned.weights)?,
            learned_weights: learned,
        })
    }
}
