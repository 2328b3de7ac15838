//! The pose models of a pose document: both models learn the whole pose (the library's
//! `saddlepath::pose` learners, with six right-hand sides) on the same activations as the
//! planar figures, and roll out in 3-D with orientation (`docs/reference.md` §9). Kept in a
//! cache: learning runs when the demonstration or the models change, a rollout when a saddle is
//! placed by hand (a drag or a ring turn is one SMP rollout, no learning).

use saddlepath::pose::{Pose, PoseRollout, PoseTask, keyframe};
use saddlepath::{ModelKind, ModelParams, Weights};

use crate::document::Learner;
use crate::pose_doc::{PoseDoc, weights_for_keyframe};
use crate::session::Session;

/// Both pose models of the current pose document.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseView {
    /// The learned weights (`6 × K`), DMP then SMP.
    pub learned: [Weights; 2],
    /// The SMP's weights with the saddles placed by hand.
    pub smp_weights: Weights,
    /// The rollouts, DMP then SMP.
    pub rollouts: [PoseRollout; 2],
    /// Each SMP saddle's keyframe pose.
    pub saddles: Vec<Pose>,
    /// The goal pose.
    pub goal: Pose,
    /// The task both rollouts run (the demonstration's start, at rest, and its goal).
    pub task: PoseTask,
}

impl PoseView {
    /// The SMP a step at a time (for a hold), the same as its batch rollout.
    ///
    /// # Errors
    /// When the library refuses the model.
    pub fn smp_runner(
        &self,
        session: &Session,
    ) -> crate::error::AppResult<saddlepath::pose::PoseRunner> {
        let derived = session.derived();
        Ok(saddlepath::pose::PoseRunner::new(
            &derived.models().model(ModelKind::Smp),
            &self.smp_weights,
            &self.task,
            &derived.params().system,
            derived.params().seed,
        )?)
    }

    /// One model's rollout.
    #[must_use]
    pub fn rollout(&self, kind: ModelKind) -> &PoseRollout {
        &self.rollouts[usize::from(kind == ModelKind::Smp)]
    }
}

/// The pose models, kept until what they were made from changes.
#[derive(Debug, Clone, Default)]
pub struct PoseCache {
    learned_for: Option<(ModelParams, Learner, PoseDoc)>,
    view: Option<Result<PoseView, String>>,
}

impl PoseCache {
    /// The pose models, if the document has poses and they could be made (else why not).
    #[must_use]
    pub fn view(&self) -> Option<&Result<PoseView, String>> {
        self.view.as_ref()
    }

    /// The pose models when they are ready.
    #[must_use]
    pub fn ready(&self) -> Option<&PoseView> {
        self.view.as_ref().and_then(|v| v.as_ref().ok())
    }

    /// Brings the pose models up to date with the session: nothing for a planar document;
    /// learning again when the demonstration or the models changed; otherwise only the SMP
    /// rollout, when a saddle was placed. While the session is still computing a change, the
    /// last models stay.
    pub fn refresh(&mut self, session: &Session) {
        let doc = session.document();
        let Some(pose) = &doc.pose else {
            self.learned_for = None;
            self.view = None;
            return;
        };
        if session.is_busy() {
            return;
        }
        let derived = session.derived();
        let params = derived.params();
        let same = |(p, l, d): &(ModelParams, Learner, PoseDoc)| {
            p == params && *l == doc.params.learner && d.demo == pose.demo && d.name == pose.name
        };
        let relearn = !self.learned_for.as_ref().is_some_and(same);
        if !relearn
            && self
                .learned_for
                .as_ref()
                .is_some_and(|(_, _, d)| d.saddles == pose.saddles)
        {
            return;
        }
        let made = match self.view.take() {
            // Only the saddles placed by hand changed: the DMP and the learning stay.
            Some(Ok(mut v)) if !relearn => roll_out_smp(session, pose, &mut v).map(|()| v),
            _ => learn(session, pose).and_then(|learned| roll_out(session, pose, learned)),
        };
        self.view = Some(made);
        self.learned_for = Some((params.clone(), doc.params.learner, pose.clone()));
    }
}

fn learn(session: &Session, pose: &PoseDoc) -> Result<[Weights; 2], String> {
    let doc = session.document();
    let derived = session.derived();
    let params = derived.params();
    let system = &params.system;
    let task = PoseTask::demonstrated(&pose.demo);
    let one = |kind: ModelKind| -> Result<Weights, String> {
        let learned = match doc.params.learner {
            Learner::RolloutFit => saddlepath::pose::learn_rollout_fit(
                system,
                derived.model(kind).activations(),
                &task,
                &pose.demo,
            ),
            Learner::Reference | Learner::Ridge => saddlepath::pose::learn_reference(
                system,
                &derived.models().model(kind),
                &pose.demo,
                params.grid,
                params.seed,
            ),
        };
        learned.map(|l| l.weights).map_err(|e| {
            format!(
                "the {} could not learn the poses: {e}",
                kind.name().to_uppercase()
            )
        })
    };
    Ok([one(ModelKind::Dmp)?, one(ModelKind::Smp)?])
}

fn roll_out(session: &Session, pose: &PoseDoc, learned: [Weights; 2]) -> Result<PoseView, String> {
    let derived = session.derived();
    let system = &derived.params().system;
    let task = PoseTask::demonstrated(&pose.demo);
    let dmp = saddlepath::pose::rollout(
        system,
        derived.model(ModelKind::Dmp).activations(),
        &learned[0],
        &task,
    )
    .map_err(|e| format!("the DMP pose rollout failed: {e}"))?;
    let mut view = PoseView {
        smp_weights: learned[1].clone(),
        rollouts: [dmp.clone(), dmp],
        learned,
        saddles: Vec::new(),
        goal: pose.demo.goal(),
        task,
    };
    roll_out_smp(session, pose, &mut view)?;
    Ok(view)
}

/// The SMP's weights with the saddles placed by hand, its rollout and keyframes, into `view`.
fn roll_out_smp(session: &Session, pose: &PoseDoc, view: &mut PoseView) -> Result<(), String> {
    let derived = session.derived();
    let system = &derived.params().system;
    let goal = pose.demo.goal();
    let mut smp_weights = view.learned[1].clone();
    for (&saddle, at) in &pose.saddles {
        if saddle < smp_weights.kernels() {
            let w = weights_for_keyframe(system, &goal, at);
            for (d, v) in w.into_iter().enumerate() {
                smp_weights.set(d, saddle, v).map_err(|e| e.to_string())?;
            }
        }
    }
    let smp = saddlepath::pose::rollout(
        system,
        derived.model(ModelKind::Smp).activations(),
        &smp_weights,
        &view.task,
    )
    .map_err(|e| format!("the SMP pose rollout failed: {e}"))?;
    view.saddles = (0..smp_weights.kernels())
        .map(|i| keyframe(system, &smp_weights, &goal, i, 1.0))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| e.to_string())?;
    view.rollouts[1] = smp;
    view.smp_weights = smp_weights;
    view.goal = goal;
    Ok(())
}
