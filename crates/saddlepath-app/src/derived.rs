//! What the views show, derived from the [`crate::document::Document`]: both models (each built once
//! per set of the parameters it depends on), their activations, kept-current rollouts and costs,
//! and the Fig. 4 table.
//!
//! A rollout is linear in the weights, so a moved handle updates it in `O(N)` through
//! [`LinearRollout::set_weight`] ([`Derived::set_handle_weight`]): a drag never re-simulates,
//! builds no model and checks nothing but the one value. Everything else is rebuilt by a
//! [`crate::rebuild::Rebuild`], in slices when it takes longer than a frame. The Fig. 4 table is
//! the library's [`Experiment`], computed only when a view asks for it. The SMP designs already
//! computed are remembered here too ([`Designs`]).

use saddlepath::Resumable;
use saddlepath::learn::Factored;
use saddlepath::linear::LinearRolloutInPieces;
use saddlepath::{
    Activations, CostBreakdown, CostKind, CostTable, Experiment, LinearRollout, ModelCosts,
    ModelKind, ModelParams, Models, Smp, SmpParams, Task, Trajectory, Weights, cost,
};

use crate::document::DIMENSIONS;
use crate::error::AppResult;

/// Whether `a` and `b` give `kind` the same model, activations and unit responses: the same
/// `K`, system (eq. 1 and its time grid) and seed, and the model's own parameters (the DMP's
/// `α_x`, spacing and widths; the SMP's `α, β, ν, ε`, clamp, topology and timing). The
/// learning grid, the path and the goal shape only the learning, which a command asks for.
#[must_use]
pub fn same_inputs(kind: ModelKind, a: &ModelParams, b: &ModelParams) -> bool {
    let shared = a.kernels == b.kernels && a.system == b.system && a.seed == b.seed;
    shared
        && match kind {
            ModelKind::Dmp => a.dmp == b.dmp,
            ModelKind::Smp => a.smp == b.smp,
        }
}

/// How many designs [`Designs`] remembers.
const DESIGNS_KEPT: usize = 6;

/// What an SMP design depends on: `K`, the SMP's parameters (its timing choice included) and
/// the time grid (`dt`, steps). Not the DMP's parameters, the gains `α_y, β_y, τ`, the seed
/// (a design draws its own noise) or the learning grid.
#[derive(Debug, Clone, PartialEq)]
struct DesignKey {
    kernels: usize,
    smp: SmpParams,
    dt_bits: u64,
    steps: usize,
}

impl DesignKey {
    fn of(params: &ModelParams) -> Self {
        Self {
            kernels: params.kernels,
            smp: params.smp.clone(),
            dt_bits: params.system.dt_secs.to_bits(),
            steps: params.system.steps,
        }
    }
}

/// The SMP designs already computed (or found impossible), keyed by what they depend on, so
/// that going back to a timing, or changing only the DMP or the gains, designs nothing again.
#[derive(Debug, Clone, Default)]
pub struct Designs {
    kept: Vec<(DesignKey, saddlepath::Result<Smp>)>,
}

impl Designs {
    /// The design of `params`' SMP, if it was computed.
    #[must_use]
    pub fn get(&self, params: &ModelParams) -> Option<&saddlepath::Result<Smp>> {
        let key = DesignKey::of(params);
        self.kept.iter().find(|(k, _)| *k == key).map(|(_, v)| v)
    }

    /// Remembers the design of `params`' SMP (the oldest one goes when there are too many).
    pub fn remember(&mut self, params: &ModelParams, designed: saddlepath::Result<Smp>) {
        let key = DesignKey::of(params);
        self.kept.retain(|(k, _)| *k != key);
        if self.kept.len() >= DESIGNS_KEPT {
            drop(self.kept.remove(0));
        }
        self.kept.push((key, designed));
    }
}

/// One model's derived state: its kept-current rollout, cost and dominant kernels.
#[derive(Debug, Clone)]
pub struct ModelView {
    /// DMP or SMP.
    pub kind: ModelKind,
    /// The rollout with its cached unit responses (eq. 1 driven by eq. 2 or eq. 5).
    pub linear: LinearRollout,
    /// The script's cost of the current rollout (`docs/reference.md` §2.5).
    pub cost: CostBreakdown,
    /// The kernel with the largest activation at each step (the colour of the paper's rollouts).
    pub dominant: Vec<usize>,
}

impl ModelView {
    /// This view with all weights replaced, on `trajectory` (its start and goal may have
    /// moved): one full rollout, the unit responses kept (they depend on neither the weights
    /// nor the task), and the cost on `trajectory`.
    ///
    /// # Errors
    /// When the rollout diverges or the cost cannot be computed.
    pub fn with_weights(&self, weights: &Weights, trajectory: &Trajectory) -> AppResult<Self> {
        let mut next = self.clone();
        let task = Task::reference(trajectory);
        if *next.linear.task() != task {
            next.linear.set_task_and_weights(task, weights.clone())?;
        } else if next.linear.weights() != weights {
            next.linear.set_weights(weights.clone())?;
        }
        next.cost = cost::script_cost(next.linear.rollout(), trajectory)?;
        Ok(next)
    }

    /// The activations `φ_i(k)` (Fig. 2).
    #[must_use]
    pub fn activations(&self) -> &Activations {
        self.linear.activations()
    }
}

/// A [`ModelView`] being built, for a rebuild that spreads its work over frames: the rollout
/// and colours when it starts, then the unit responses a group of kernels at a time
/// ([`LinearRolloutInPieces`]: at `K = 1000`, or with a long duration, they are millions of
/// integration steps), then the cost.
#[derive(Debug, Clone)]
pub struct ViewInPieces {
    kind: ModelKind,
    dominant: Vec<usize>,
    linear: LinearRolloutInPieces,
    /// The path the view's cost is taken on.
    trajectory: Trajectory,
}

impl ViewInPieces {
    /// Rolls out `weights` on `activations` for `trajectory` and computes the colours.
    ///
    /// # Errors
    /// When the rollout diverges.
    pub fn start(
        kind: ModelKind,
        params: &ModelParams,
        activations: Activations,
        weights: &Weights,
        trajectory: &Trajectory,
    ) -> AppResult<Self> {
        let dominant = activations.dominant_all();
        let linear = LinearRolloutInPieces::start(
            params.system,
            activations,
            weights.clone(),
            Task::reference(trajectory),
        )?;
        Ok(Self {
            kind,
            dominant,
            linear,
            trajectory: trajectory.clone(),
        })
    }
}

impl Resumable for ViewInPieces {
    type Output = ModelView;
    type Error = crate::error::AppError;

    /// Runs the next piece; `true` once the unit responses are done.
    fn advance(&mut self) -> bool {
        self.linear.advance()
    }

    fn progress(&self) -> f32 {
        self.linear.progress()
    }

    /// The view, with its cost on the path it was started with (running what is left first).
    ///
    /// # Errors
    /// When a unit response diverges or the cost cannot be computed.
    fn finish(self) -> AppResult<ModelView> {
        let linear = self.linear.finish()?;
        let cost = cost::script_cost(linear.rollout(), &self.trajectory)?;
        Ok(ModelView {
            kind: self.kind,
            linear,
            cost,
            dominant: self.dominant,
        })
    }
}

/// The costs of Fig. 4 for one model: each weight choice's cost on the current path.
#[derive(Debug, Clone, PartialEq)]
pub struct ChoiceCosts {
    /// `(label, cost)` for zero, uniform random, normal random, scaled, eq. (9) and learned
    /// weights: the rows of `saddlepath reproduce`.
    pub bars: Vec<(&'static str, CostBreakdown)>,
}

impl From<&ModelCosts> for ChoiceCosts {
    fn from(c: &ModelCosts) -> Self {
        Self {
            bars: vec![
                ("zero", c.zero),
                ("U(−5, 5)", c.random_uniform),
                ("N(5, 10)", c.random_normal),
                ("scaled", c.scaled),
                ("eq. 9", c.eq9),
                ("learned", c.learned),
            ],
        }
    }
}

/// Everything derived from one document.
#[derive(Debug, Clone)]
pub struct Derived {
    /// Goes up each time the models or the path are rebuilt (not for a moved handle): views
    /// key their caches of per-parameter-set computations (timing, Fig. 7) on it.
    pub generation: u64,
    params: ModelParams,
    models: Models,
    trajectory: Trajectory,
    /// The DMP's rollout, cost and colours.
    pub dmp: ModelView,
    /// The SMP's rollout, cost and colours.
    pub smp: ModelView,
    /// Each model's learning problem's factors, from the last learning that kept them
    /// (`[DMP, SMP]`): a learning of the same problem with other targets reuses them.
    pub(crate) factored: [Option<Factored>; 2],
    /// Each model's last learning's numerical rank (`[DMP, SMP]`), while the models are the
    /// ones it learned ([`Derived::learned_rank`]).
    pub(crate) ranks: [Option<usize>; 2],
    cost_table: Option<Result<CostTable, String>>,
    /// The SMP designs computed so far.
    pub(crate) designs: Designs,
    /// The branch's network, weights and runs, when the document has a branch
    /// ([`crate::routes`]).
    pub routes: Option<crate::routes::RoutesView>,
}

impl Derived {
    /// Puts together what a [`crate::rebuild::Rebuild`] computed.
    #[must_use]
    pub fn new(
        params: ModelParams,
        models: Models,
        trajectory: Trajectory,
        dmp: ModelView,
        smp: ModelView,
    ) -> Self {
        Self {
            generation: 0,
            params,
            models,
            trajectory,
            dmp,
            smp,
            factored: [None, None],
            ranks: [None, None],
            cost_table: None,
            designs: Designs::default(),
            routes: None,
        }
    }

    /// The numerical rank of `kind`'s last learning problem (`None`: no learning since the
    /// models last changed). Below `K`, the kernels are not all independent on the samples
    /// (the paper's DMP widths at large `K`, `docs/reference.md` §7.1; SMP saddles that never
    /// become active), and the learner took the minimum-norm weights.
    #[must_use]
    pub fn learned_rank(&self, kind: ModelKind) -> Option<usize> {
        match kind {
            ModelKind::Dmp => self.ranks[0],
            ModelKind::Smp => self.ranks[1],
        }
    }

    /// The factors of `kind`'s learning problem, if a learning kept them.
    #[must_use]
    pub fn factored(&self, kind: ModelKind) -> Option<&Factored> {
        match kind {
            ModelKind::Dmp => self.factored[0].as_ref(),
            ModelKind::Smp => self.factored[1].as_ref(),
        }
    }

    /// One model's derived state.
    #[must_use]
    pub fn model(&self, kind: ModelKind) -> &ModelView {
        match kind {
            ModelKind::Dmp => &self.dmp,
            ModelKind::Smp => &self.smp,
        }
    }

    /// Both models, as built for [`Derived::params`].
    #[must_use]
    pub fn models(&self) -> &Models {
        &self.models
    }

    /// The path these were derived for.
    #[must_use]
    pub fn trajectory(&self) -> &Trajectory {
        &self.trajectory
    }

    /// The model parameters these were derived for.
    #[must_use]
    pub fn params(&self) -> &ModelParams {
        &self.params
    }

    /// The SMP designs computed so far.
    #[must_use]
    pub fn designs(&self) -> &Designs {
        &self.designs
    }

    /// Sets kernel `kernel`'s weight of `kind` to `w` (both dimensions) in `O(N)`, checking only
    /// that value (finite, and a rollout that stays within bounds). Returns whether anything
    /// changed; on error nothing did.
    ///
    /// # Errors
    /// For a kernel out of range, a non-finite weight or a diverging rollout.
    pub fn set_handle_weight(
        &mut self,
        kind: ModelKind,
        kernel: usize,
        w: [f64; DIMENSIONS],
    ) -> AppResult<bool> {
        let view = match kind {
            ModelKind::Dmp => &mut self.dmp,
            ModelKind::Smp => &mut self.smp,
        };
        let k = view.linear.weights().kernels();
        if kernel >= k {
            return Err(crate::error::AppError::Invalid(format!(
                "there is no kernel {} (K = {k})",
                kernel + 1
            )));
        }
        let old = [
            view.linear.weights().get(0, kernel),
            view.linear.weights().get(1, kernel),
        ];
        if old[0].to_bits() == w[0].to_bits() && old[1].to_bits() == w[1].to_bits() {
            return Ok(false);
        }
        view.linear.set_weight(0, kernel, w[0])?;
        if let Err(e) = view.linear.set_weight(1, kernel, w[1]) {
            // Going back to the value that was valid a moment ago cannot fail.
            view.linear.set_weight(0, kernel, old[0]).ok();
            return Err(e.into());
        }
        view.cost = cost::script_cost(view.linear.rollout(), &self.trajectory)?;
        Ok(true)
    }

    /// Fig. 4 as `saddlepath reproduce` computes it: the library's [`Experiment`] with these
    /// models, seed and the script's cost, on this path. Computed on first use after each
    /// rebuild.
    pub fn cost_table(&mut self) -> &Result<CostTable, String> {
        let table = self.cost_table.get_or_insert_with(|| {
            Experiment::with_models(&self.params, self.models.clone(), CostKind::Script)
                .cost_table(&self.trajectory)
                .map_err(|e| e.to_string())
        });
        &*table
    }

    /// Whether the Fig. 4 table is already computed.
    #[must_use]
    pub fn has_cost_table(&self) -> bool {
        self.cost_table.is_some()
    }

    /// The table as the views' bars: `[DMP, SMP]`.
    pub fn cost_bars(&mut self) -> Result<[ChoiceCosts; 2], String> {
        self.cost_table()
            .as_ref()
            .map(|t| [ChoiceCosts::from(&t.dmp), ChoiceCosts::from(&t.smp)])
            .map_err(Clone::clone)
    }
}
