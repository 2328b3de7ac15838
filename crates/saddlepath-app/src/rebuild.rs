//! Bringing the [`Derived`] state to a new document, one stage at a time, so that work longer
//! than a frame can be spread over frames (WebAssembly has no threads).
//!
//! A [`Rebuild`] plans only what the change needs, model by model: a model is built (and so
//! checked) once, and only when a parameter it depends on changed
//! ([`crate::derived::same_inputs`]: an SMP-only change such as a dwell builds no DMP), as are
//! its activations; learning runs only for the models a command re-learns; a rollout keeps its
//! unit responses when the activations and the path are unchanged, and a model none of whose
//! inputs, weights or path changed runs no stage at all. Each stage is one library call, except the DMP's batch learning
//! (`saddlepath::learn::LearningInPieces`) and a new view's unit responses
//! (`saddlepath::linear::LinearRolloutInPieces`), which run in pieces of bounded work, so that at
//! `K = 1000` or with a long duration no piece holds a frame for long; a slice lasts at least
//! one stage or piece.

use saddlepath::Resumable;
use saddlepath::learn::Factored;
use saddlepath::noise::{Stream, seeded};
use saddlepath::smp::{ActivationsInPieces, DesignInPieces};
use saddlepath::{Activations, Model, ModelKind, Models, TimingChoice, Trajectory};

use crate::clock::now_ms;
use crate::command::Edit;
use crate::derived::{Derived, Designs, ModelView, ViewInPieces, same_inputs};
use crate::document::Document;
use crate::error::AppResult;
use crate::fit::WeightsInPieces;

/// Derives everything for `doc` from scratch, at once.
///
/// # Errors
/// When a model cannot be built or its rollout diverges.
pub fn build(doc: &Document) -> AppResult<Derived> {
    let mut counts = BuildCounts::default();
    Ok(Rebuild::new(doc.clone(), Edit::NONE, None, &mut counts)?
        .complete(&mut counts)?
        .1)
}

/// How often models and their activations were built (for tests and the status line).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BuildCounts {
    /// Models built from parameters, each model counted (a parameter change builds two).
    pub models: u64,
    /// Rollout activations computed, each model counted.
    pub activations: u64,
    /// Batch learnings that factored their design matrix (the pivoted QR, more than 64
    /// kernels), each model counted.
    pub factorisations: u64,
    /// Batch learnings that reused the factors of the one before (a change of the gains, the
    /// goal or the path on the same samples).
    pub refits: u64,
    /// SMP designs run to their end (not found among the remembered ones).
    pub designs: u64,
    /// Stages run for each model (`[DMP, SMP]`): its design, activations, learning and view.
    pub stages: [u64; 2],
}

/// One stage of a rebuild: one library call.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stage {
    /// The SMP's timing designed for the document's choice ([`DesignInPieces`]).
    Design,
    /// The model's rollout activations (eq. 3-4 or eqs. 6-7).
    Activations(ModelKind),
    /// The model's weights, learned with the document's learner.
    Learn(ModelKind),
    /// The model's rollout, unit responses and cost.
    View(ModelKind),
}

impl Stage {
    fn kind(self) -> ModelKind {
        match self {
            Self::Design => ModelKind::Smp,
            Self::Activations(k) | Self::Learn(k) | Self::View(k) => k,
        }
    }

    fn label(self) -> String {
        let (what, kind) = match self {
            Self::Design => ("timing design", ModelKind::Smp),
            Self::Activations(k) => ("activations", k),
            Self::Learn(k) => ("learning", k),
            Self::View(k) => ("rollout", k),
        };
        format!("{} {what}", kind.name().to_uppercase())
    }
}

const KINDS: [ModelKind; 2] = [ModelKind::Dmp, ModelKind::Smp];

fn slot(kind: ModelKind) -> usize {
    match kind {
        ModelKind::Dmp => 0,
        ModelKind::Smp => 1,
    }
}

/// The derived state of one document, being computed.
#[derive(Debug, Clone)]
pub struct Rebuild {
    doc: Document,
    /// The models; the SMP is the untimed one until its design (the first stage) is done.
    models: Models,
    /// The SMP's design in progress, between its simulations.
    designing: Option<DesignInPieces>,
    /// The designs computed so far (the current state's, and this rebuild's).
    designs: Designs,
    /// A design that fails falls back to the paper's parameters ([`Edit::timing_fallback`]).
    timing_fallback: bool,
    stages: Vec<Stage>,
    next: usize,
    activations: [Option<Activations>; 2],
    /// The current views, when they can be kept (same activations and path).
    reusable: [Option<ModelView>; 2],
    views: [Option<ModelView>; 2],
    /// The SMP's activations in progress, between their pieces.
    activating: Option<ActivationsInPieces>,
    /// The learning stage in progress, between its pieces.
    learning: Option<WeightsInPieces>,
    /// Each model's learning problem's factors: the current ones until a learning replaces
    /// them.
    factored: [Option<Factored>; 2],
    /// Each model's last learning's rank (`[DMP, SMP]`), while the models are the ones it
    /// learned.
    ranks: [Option<usize>; 2],
    /// The view stage in progress, between its pieces.
    viewing: Option<ViewInPieces>,
    spent_ms: f64,
    /// The longest single stage or piece so far, in milliseconds, and its stage.
    longest_piece_ms: f64,
    longest_stage: Option<Stage>,
    /// The generation of the result: one more than `current`'s.
    generation: u64,
    /// The current state's routes, kept when nothing they depend on changed.
    routes: Option<crate::routes::RoutesView>,
}

impl Rebuild {
    /// Plans the rebuild for `doc`, re-learning the models in `edit.learn`, reusing what
    /// `current` (the state of the document shown now, if any) already has. Each model is built
    /// here only when a parameter it depends on differs from `current`'s
    /// ([`same_inputs`]): that is the one check of the library's parameters. An SMP timing
    /// that needs a design not done before is the first stage; with `edit.timing_fallback`,
    /// one that cannot be designed becomes the paper's parameters.
    ///
    /// # Errors
    /// When a value is out of the app's limits or the library refuses the parameters.
    pub fn new(
        mut doc: Document,
        edit: Edit,
        current: Option<&Derived>,
        counts: &mut BuildCounts,
    ) -> AppResult<Self> {
        doc.params.check_limits()?;
        let kept =
            KINDS.map(|kind| current.filter(|c| same_inputs(kind, c.params(), &doc.params.model)));
        let designs = current.map(|c| c.designs().clone()).unwrap_or_default();
        let dmp = match kept[0] {
            Some(c) => c.models().dmp.clone(),
            None => {
                counts.models += 1;
                doc.params.model.dmp()?
            }
        };
        let mut designing = None;
        let smp = match kept[1] {
            Some(c) => c.models().smp.clone(),
            None => {
                counts.models += 1;
                let model = &doc.params.model;
                match model.smp_to_design()? {
                    (smp, None) => smp,
                    (base, Some(request)) => match designs.get(model) {
                        Some(Ok(smp)) => smp.clone(),
                        Some(Err(_)) if edit.timing_fallback => {
                            doc.params.model.smp.timing = TimingChoice::Parameters;
                            base
                        }
                        Some(Err(e)) => return Err(e.clone().into()),
                        None => {
                            designing =
                                Some(DesignInPieces::start(&base, &request, &model.system)?);
                            base
                        }
                    },
                }
            }
        };
        let models = Models { dmp, smp };
        // Only the gains α_y, β_y changed: the same model, so the same activations.
        let same_activations = KINDS.map(|kind| {
            current.filter(|c| {
                (kind == ModelKind::Dmp || designing.is_none())
                    && c.models().model(kind) == models.model(kind)
                    && c.params().seed == doc.params.model.seed
                    && c.params()
                        .system
                        .same_apart_from_gains(&doc.params.model.system)
            })
        });
        let mut stages = Vec::new();
        if designing.is_some() {
            stages.push(Stage::Design);
        }
        let mut activations = [None, None];
        let mut reusable = [None, None];
        let mut views = [None, None];
        let mut factored = [None, None];
        let mut ranks = [None, None];
        for kind in KINDS {
            let i = slot(kind);
            let learn = edit.learn.contains(&kind);
            match (kept[i], same_activations[i]) {
                // The kept view has them.
                (Some(_), _) => {}
                // The new rollout with other gains needs them.
                (None, Some(c)) => {
                    activations[i] = Some(c.model(kind).activations().clone());
                }
                (None, None) => stages.push(Stage::Activations(kind)),
            }
            // The factors stay with the document until a learning replaces them (a learning
            // reuses them only when they are of its problem).
            if learn || kept[i].is_some() {
                factored[i] = current.and_then(|c| c.factored(kind).cloned());
            }
            if let Some(c) = kept[i] {
                // The rank is the learning problem's: it holds while the model is the same.
                ranks[i] = c.learned_rank(kind);
                // The same model: the view's unit responses hold for any path and weights.
                let view = c.model(kind).clone();
                let untouched = !learn
                    && c.trajectory() == &doc.trajectory
                    && view.linear.weights() == doc.weights(kind);
                if untouched {
                    // Nothing of this model changed: its view is the result, no stage runs.
                    views[i] = Some(view);
                    continue;
                }
                reusable[i] = Some(view);
            }
            if learn {
                stages.push(Stage::Learn(kind));
            }
            stages.push(Stage::View(kind));
        }
        Ok(Self {
            doc,
            models,
            designing,
            designs,
            timing_fallback: edit.timing_fallback,
            stages,
            next: 0,
            activations,
            reusable,
            views,
            activating: None,
            learning: None,
            factored,
            ranks,
            viewing: None,
            spent_ms: 0.0,
            longest_piece_ms: 0.0,
            longest_stage: None,
            generation: current.map_or(0, |c| c.generation + 1),
            routes: current.and_then(|c| c.routes.clone()),
        })
    }

    /// Whether every stage has run.
    #[must_use]
    pub fn is_done(&self) -> bool {
        self.next >= self.stages.len()
    }

    /// The fraction of stages done, in `[0, 1]` (a learning stage in progress counts by its
    /// pieces).
    #[must_use]
    pub fn progress(&self) -> f32 {
        if self.stages.is_empty() {
            return 1.0;
        }
        let partial = [
            self.designing.as_ref().map(DesignInPieces::progress),
            self.activating.as_ref().map(ActivationsInPieces::progress),
            self.learning.as_ref().map(WeightsInPieces::progress),
            self.viewing.as_ref().map(ViewInPieces::progress),
        ]
        .into_iter()
        .flatten()
        .next()
        .unwrap_or(0.0);
        (self.next as f32 + partial) / self.stages.len() as f32
    }

    /// What runs next (`"SMP learning"`), or `"done"`.
    #[must_use]
    pub fn stage_label(&self) -> String {
        self.stages
            .get(self.next)
            .map_or_else(|| "done".into(), |s| s.label())
    }

    /// The time spent computing so far, in milliseconds (not counting the frames in between).
    #[must_use]
    pub fn spent_ms(&self) -> f64 {
        self.spent_ms
    }

    /// The longest single stage or learning piece so far, in milliseconds: the least time a
    /// frame that computes must take.
    #[must_use]
    pub fn longest_piece_ms(&self) -> f64 {
        self.longest_piece_ms
    }

    /// The stage of [`Rebuild::longest_piece_ms`] (`"SMP rollout"`), or `"none"`.
    #[must_use]
    pub fn longest_stage_label(&self) -> String {
        self.longest_stage
            .map_or_else(|| "none".into(), Stage::label)
    }

    /// Runs stages until all are done or the clock passes `deadline_ms` (at least one stage per
    /// call; `None`: no deadline). Returns whether all are done.
    ///
    /// # Errors
    /// The first stage that failed (the rebuild cannot go on then).
    pub fn run(&mut self, deadline_ms: Option<f64>, counts: &mut BuildCounts) -> AppResult<bool> {
        let start = now_ms();
        let result = self.run_stages(deadline_ms, counts);
        self.spent_ms += now_ms() - start;
        result
    }

    fn run_stages(
        &mut self,
        deadline_ms: Option<f64>,
        counts: &mut BuildCounts,
    ) -> AppResult<bool> {
        while let Some(&stage) = self.stages.get(self.next) {
            let start = now_ms();
            let done = self.step(stage, counts)?;
            let spent = now_ms() - start;
            if spent >= self.longest_piece_ms {
                self.longest_piece_ms = spent;
                self.longest_stage = Some(stage);
            }
            if done {
                self.next += 1;
                counts.stages[slot(stage.kind())] += 1;
            }
            if deadline_ms.is_some_and(|d| now_ms() >= d) {
                break;
            }
        }
        Ok(self.is_done())
    }

    /// Runs `stage`, or its next piece; whether the stage is done.
    fn step(&mut self, stage: Stage, counts: &mut BuildCounts) -> AppResult<bool> {
        match stage {
            Stage::Design => self.design(counts),
            Stage::Activations(kind) => self.activate(kind, counts),
            Stage::Learn(kind) => self.learn(kind, counts),
            Stage::View(kind) => self.view(kind),
        }
    }

    /// The activations of `kind`'s model, or their next piece; whether they are done.
    fn activate(&mut self, kind: ModelKind, counts: &mut BuildCounts) -> AppResult<bool> {
        let params = &self.doc.params;
        let mut activating = match (self.activating.take(), self.model(kind)) {
            (Some(activating), _) => activating,
            // The SMP's channel runs in pieces (`K × N` saddle-steps).
            (None, Model::Smp(smp)) => {
                counts.activations += 1;
                let rng = &mut seeded(params.model.seed, Stream::RolloutNoise);
                ActivationsInPieces::start(&smp, &params.model.system, rng)?
            }
            (None, dmp @ Model::Dmp(_)) => {
                counts.activations += 1;
                let act = dmp.activations(&params.model.system, params.model.seed)?;
                self.activations[slot(kind)] = Some(act);
                return Ok(true);
            }
        };
        if !activating.advance() {
            self.activating = Some(activating);
            return Ok(false);
        }
        self.activations[slot(kind)] = Some(activating.finish()?);
        Ok(true)
    }

    /// The learning of `kind`'s model (on the last learning's factors when they fit), or its
    /// next piece; whether it is done.
    fn learn(&mut self, kind: ModelKind, counts: &mut BuildCounts) -> AppResult<bool> {
        let mut learning = match self.learning.take() {
            Some(learning) => learning,
            None => WeightsInPieces::start(
                &self.model(kind),
                self.activations_of(kind)?,
                &self.doc.params,
                &self.doc.trajectory,
                self.factored[slot(kind)].as_ref(),
            )?,
        };
        if !learning.advance() {
            self.learning = Some(learning);
            return Ok(false);
        }
        let learnt = learning.finish()?;
        if learnt.reused {
            counts.refits += 1;
        } else if learnt.factored.is_some() {
            counts.factorisations += 1;
        }
        self.factored[slot(kind)] = learnt.factored;
        self.ranks[slot(kind)] = Some(learnt.rank);
        *self.doc.weights_mut(kind) = learnt.weights;
        Ok(true)
    }

    /// The view of `kind`'s model (the kept one with new weights or path, or a new one in
    /// pieces); whether it is done.
    fn view(&mut self, kind: ModelKind) -> AppResult<bool> {
        let weights = self.doc.weights(kind);
        let mut viewing = match (self.viewing.take(), self.reusable[slot(kind)].take()) {
            (Some(viewing), _) => viewing,
            (None, Some(v)) => {
                let view = v.with_weights(weights, &self.doc.trajectory)?;
                self.views[slot(kind)] = Some(view);
                return Ok(true);
            }
            (None, None) => {
                let act = self.activations[slot(kind)]
                    .take()
                    .ok_or_else(|| missing(kind))?;
                // The rollout and colours are a piece of their own.
                self.viewing = Some(ViewInPieces::start(
                    kind,
                    &self.doc.params.model,
                    act,
                    weights,
                    &self.doc.trajectory,
                )?);
                return Ok(false);
            }
        };
        if !viewing.advance() {
            self.viewing = Some(viewing);
            return Ok(false);
        }
        self.views[slot(kind)] = Some(viewing.finish()?);
        Ok(true)
    }

    /// The design's next simulation; at its end the SMP (the design remembered for later), or
    /// the fallback to the paper's parameters.
    fn design(&mut self, counts: &mut BuildCounts) -> AppResult<bool> {
        let Some(designing) = self.designing.as_mut() else {
            return Ok(true);
        };
        if !designing.advance() {
            return Ok(false);
        }
        let designed = self.designing.take().map(DesignInPieces::finish);
        let Some(designed) = designed else {
            return Ok(true);
        };
        counts.designs += 1;
        let model = &mut self.doc.params.model;
        self.designs.remember(model, designed.clone());
        match designed {
            Ok(smp) => self.models.smp = smp,
            Err(_) if self.timing_fallback => {
                model.smp.timing = TimingChoice::Parameters;
            }
            Err(e) => return Err(e.into()),
        }
        Ok(true)
    }

    fn model(&self, kind: ModelKind) -> Model {
        self.models.model(kind)
    }

    fn activations_of(&self, kind: ModelKind) -> AppResult<&Activations> {
        let kept = self.reusable[slot(kind)]
            .as_ref()
            .map(ModelView::activations);
        self.activations[slot(kind)]
            .as_ref()
            .or(kept)
            .ok_or_else(|| missing(kind))
    }

    /// The document (with its learned weights) and its derived state, once every stage ran.
    ///
    /// # Errors
    /// When stages are left, or the result does not fit together (weights of the wrong shape).
    pub fn finish(self) -> AppResult<(Document, Derived)> {
        self.doc.check_shape()?;
        let [Some(dmp), Some(smp)] = self.views else {
            return Err(crate::error::AppError::Invalid(
                "the derived state is not complete".into(),
            ));
        };
        let trajectory: Trajectory = self.doc.trajectory.clone();
        let mut derived = Derived::new(
            self.doc.params.model.clone(),
            self.models,
            trajectory,
            dmp,
            smp,
        );
        derived.generation = self.generation;
        derived.designs = self.designs;
        derived.factored = self.factored;
        derived.ranks = self.ranks;
        // Both routes of a branch, learned by one network (or the current ones, unchanged).
        derived.routes = crate::routes::derive(&self.doc, &derived, self.routes.as_ref())?;
        Ok((self.doc, derived))
    }

    /// Runs every stage now and finishes.
    ///
    /// # Errors
    /// As [`Rebuild::run`] and [`Rebuild::finish`].
    pub fn complete(mut self, counts: &mut BuildCounts) -> AppResult<(Document, Derived)> {
        self.run(None, counts)?;
        self.finish()
    }
}

fn missing(kind: ModelKind) -> crate::error::AppError {
    crate::error::AppError::Invalid(format!(
        "the {} activations are missing",
        kind.name().to_uppercase()
    ))
}
