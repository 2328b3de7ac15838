//! Every edit of the [`Document`] is a [`Command`]; [`History`] keeps undo and redo, with a whole
//! drag merged into one step.

use saddlepath::{ModelKind, Preset, Trajectory};

use crate::derived::same_inputs;
use crate::document::{DIMENSIONS, Document, Params, PathSource};
use crate::error::{AppError, AppResult};
use crate::fit::{WeightAction, weights_for};
use crate::pose_doc::PoseDoc;
use crate::timing;
use saddlepath::TimingChoice;
use saddlepath::pose::Pose;

/// Which models a weight action applies to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// The DMP only.
    Dmp,
    /// The SMP only.
    Smp,
    /// Both models.
    Both,
}

impl Target {
    /// The models this target names.
    #[must_use]
    pub const fn kinds(self) -> &'static [ModelKind] {
        match self {
            Self::Dmp => &[ModelKind::Dmp],
            Self::Smp => &[ModelKind::Smp],
            Self::Both => &[ModelKind::Dmp, ModelKind::Smp],
        }
    }
}

/// Where to put the goal of the current path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GoalPlacement {
    /// At the path's last point (the default for a drawn stroke).
    End,
    /// At the path's first point (for closed strokes).
    Start,
    /// At the origin (for closed strokes; the paper's circle has `g = 0`).
    Origin,
}

/// One edit of the document.
#[derive(Debug, Clone, PartialEq)]
// A few commands a frame at most: boxing the parameters would buy nothing.
#[allow(clippy::large_enum_variant)]
pub enum Command {
    /// Replace the path with a preset (goal included) and learn both models.
    LoadPreset(Preset),
    /// Replace the path with drawn points (already resampled), goal at the end, and learn.
    SetPath(Vec<[f64; 2]>),
    /// Move the goal `g`; re-learn if the document says so.
    SetGoal([f64; 2]),
    /// Put the goal at the path's end, start or the origin.
    PlaceGoal(GoalPlacement),
    /// Move kernel `kernel`'s handle to `point`: `w_i = (p − g) α_y β_y` (both dimensions).
    SetHandle {
        /// Which model's weight.
        model: ModelKind,
        /// The kernel index `i` (0-based).
        kernel: usize,
        /// The handle's new position in task space.
        point: [f64; 2],
    },
    /// Set weights by one of the paper's choices.
    Weights {
        /// Which models.
        target: Target,
        /// How.
        action: WeightAction,
    },
    /// Replace every parameter; re-learn if K changed, or, if the document says so, the models
    /// whose learning the change touches (an SMP-only change re-learns only the SMP).
    SetParams(Params),
    /// Replace the whole document (import, link).
    Replace(Box<Document>),
    /// Make the document a pose document of this demonstration (a pose CSV or preset): the
    /// planar models learn its x-y projection, the pose models the whole pose.
    LoadPoses(Box<PoseDoc>),
    /// Place SMP saddle `kernel`'s keyframe at `pose` (a 3-D drag or a ring turn in a pose
    /// document).
    SetSaddlePose {
        /// The saddle (0-based).
        kernel: usize,
        /// Its new keyframe.
        pose: Pose,
    },
    /// Add a second route branching off the path (replacing any branch): both routes are
    /// learned by the SMP's network ([`crate::routes`]); the DMP keeps the first route.
    SetBranch(crate::routes::Branch),
    /// Remove the branch: one route again.
    RemoveBranch,
}

/// What a command's edit leaves to do: which models to re-learn (their weights are then set by
/// the [`crate::rebuild::Rebuild`] that brings the derived state up to date).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Edit {
    /// The models whose weights are learned next.
    pub learn: &'static [ModelKind],
    /// The SMP's timing was reset to saddles fitted to the duration, which fall back to the
    /// paper's parameters if they cannot be designed
    /// ([`saddlepath::ModelParams::default_timing`]).
    pub timing_fallback: bool,
}

impl Edit {
    /// Nothing to learn.
    pub const NONE: Self = Self {
        learn: &[],
        timing_fallback: false,
    };
    /// Both models to learn.
    pub const LEARN_BOTH: Self = Self {
        learn: Target::Both.kinds(),
        timing_fallback: false,
    };
}

impl Command {
    /// Makes the command's cheap part of the change on `doc` and says what is left (learning).
    /// The new parameters are checked against the app's limits here and by the library when
    /// the models are built, once, in the rebuild. A [`Command::SetHandle`] is made by
    /// [`crate::session::Session`] directly on the derived state and is refused here.
    /// On error `doc` may be partly changed: callers edit a copy.
    ///
    /// # Errors
    /// Why the command was refused.
    pub fn edit(&self, doc: &mut Document) -> AppResult<Edit> {
        match self {
            Self::LoadPreset(preset) => {
                doc.trajectory = preset.trajectory();
                doc.source = PathSource::Preset(*preset);
                doc.pose = None;
                doc.routes = None;
                Ok(Edit::LEARN_BOTH)
            }
            Self::LoadPoses(pose) => {
                doc.trajectory = pose.projected()?;
                doc.source = PathSource::Drawn;
                let mut pose = (**pose).clone();
                pose.saddles.clear();
                doc.pose = Some(pose);
                doc.routes = None;
                Ok(Edit::LEARN_BOTH)
            }
            Self::SetSaddlePose { kernel, pose } => {
                let k = doc.params.kernels();
                let p = doc.pose.as_mut().ok_or_else(|| {
                    AppError::Invalid("a planar document's saddles have no pose".into())
                })?;
                if *kernel >= k {
                    return Err(AppError::Invalid(format!(
                        "saddle {} is out of range: K = {k}",
                        kernel + 1
                    )));
                }
                pose.validate()?;
                p.saddles.insert(*kernel, *pose);
                Ok(Edit::NONE)
            }
            Self::SetPath(points) => {
                let last = points
                    .last()
                    .ok_or_else(|| AppError::Stroke("the stroke has no points".into()))?;
                doc.trajectory = Trajectory::new(
                    DIMENSIONS,
                    points.iter().flatten().copied().collect(),
                    last.to_vec(),
                )?;
                doc.source = PathSource::Drawn;
                doc.pose = None;
                doc.routes = None;
                Ok(Edit::LEARN_BOTH)
            }
            Self::SetGoal(goal) => set_goal(doc, *goal),
            Self::PlaceGoal(placement) => {
                let t = &doc.trajectory;
                let goal = match placement {
                    GoalPlacement::End => t.point(t.len() - 1),
                    GoalPlacement::Start => t.point(0),
                    GoalPlacement::Origin => &[0.0, 0.0],
                };
                set_goal(doc, [goal[0], goal[1]])
            }
            Self::SetHandle { .. } => Err(AppError::Invalid(
                "a handle is moved on the derived state, not by an edit".into(),
            )),
            Self::Weights { target, action } => {
                let mut learn = Edit::NONE;
                for kind in target.kinds() {
                    match weights_for(*action, *kind, &doc.params, &doc.trajectory)? {
                        Some(w) => *doc.weights_mut(*kind) = w,
                        None => {
                            learn = Edit {
                                learn: target.kinds(),
                                timing_fallback: false,
                            }
                        }
                    }
                }
                if target.kinds().contains(&ModelKind::Smp) {
                    clear_placed_saddles(doc);
                }
                Ok(learn)
            }
            Self::SetParams(params) => {
                let mut params = params.clone();
                let old = &doc.params;
                let mut timing_fallback = false;
                if params.model.smp.timing == old.model.smp.timing
                    && timing::resets(&old.model.smp.timing, &old.model, &params.model)
                {
                    // Not a timing edit: the timing follows K and the duration (`crate::timing`);
                    // whether fitted saddles can be designed, the rebuild finds out.
                    params.model.smp.timing = params.model.default_timing();
                    timing_fallback = params.model.smp.timing == TimingChoice::FitDuration;
                }
                if params.model.grid == old.model.grid
                    && timing::resets_grid(old.model.grid, &old.model, &params.model)
                {
                    params.model.grid = params.model.default_grid();
                }
                params.check_limits()?;
                let target = if params.kernels() != old.kernels() {
                    Some(Target::Both)
                } else if params.relearn {
                    let shared = params.model.grid != old.model.grid
                        || params.learner != old.learner
                        || !old.relearn;
                    let touched = |kind| shared || !same_inputs(kind, &old.model, &params.model);
                    match (touched(ModelKind::Dmp), touched(ModelKind::Smp)) {
                        (true, true) => Some(Target::Both),
                        (true, false) => Some(Target::Dmp),
                        (false, true) => Some(Target::Smp),
                        (false, false) => None,
                    }
                } else {
                    None
                };
                let k_changed = params.kernels() != old.kernels();
                doc.params = params;
                if k_changed || target.is_some_and(|t| t.kinds().contains(&ModelKind::Smp)) {
                    clear_placed_saddles(doc);
                }
                Ok(Edit {
                    learn: target.map_or(&[], Target::kinds),
                    timing_fallback,
                })
            }
            Self::Replace(new) => {
                new.check_shape()?;
                *doc = (**new).clone();
                Ok(Edit::NONE)
            }
            Self::SetBranch(branch) => {
                if doc.pose.is_some() {
                    return Err(AppError::Invalid(
                        "a branch is drawn on a planar path: this is a pose document".into(),
                    ));
                }
                branch.check(&doc.trajectory)?;
                doc.routes = Some(branch.clone());
                Ok(Edit::NONE)
            }
            Self::RemoveBranch => {
                if doc.routes.is_none() {
                    return Err(AppError::Invalid("there is no branch to remove".into()));
                }
                doc.routes = None;
                Ok(Edit::NONE)
            }
        }
    }

    /// A short description for the status line.
    #[must_use]
    pub fn describe(&self) -> String {
        match self {
            Self::LoadPreset(p) => format!("Loaded the {p} path and learned both models"),
            Self::SetPath(points) => format!(
                "Drew a path of {} points; both models learned it",
                points.len()
            ),
            Self::SetGoal(_) | Self::PlaceGoal(_) => "Moved the goal".into(),
            Self::SetHandle { model, kernel, .. } => {
                format!(
                    "Moved {} weight {}",
                    model.name().to_uppercase(),
                    kernel + 1
                )
            }
            Self::Weights { target, action } => format!(
                "{} weights for {}",
                action.label(),
                match target {
                    Target::Dmp => "the DMP",
                    Target::Smp => "the SMP",
                    Target::Both => "both models",
                }
            ),
            Self::SetParams(_) => "Changed the parameters".into(),
            Self::Replace(_) => "Loaded a document".into(),
            Self::LoadPoses(p) => format!(
                "Loaded {} poses from {}; both models learned them",
                p.demo.len(),
                p.name
            ),
            Self::SetSaddlePose { kernel, .. } => format!("Placed SMP saddle {}", kernel + 1),
            Self::SetBranch(branch) => format!(
                "Drew a branch from path point {}: the SMP learned both routes (press 1 or 2, \
                 or click a route, to decide); the DMP learns the first route only",
                branch.at + 1
            ),
            Self::RemoveBranch => "Removed the branch: one route again".into(),
        }
    }
}

/// A new SMP learning replaces the saddles a pose document placed by hand.
fn clear_placed_saddles(doc: &mut Document) {
    if let Some(p) = &mut doc.pose {
        p.saddles.clear();
    }
}

fn set_goal(doc: &mut Document, goal: [f64; 2]) -> AppResult<Edit> {
    doc.trajectory = doc.trajectory.with_goal(goal.to_vec())?;
    if let Some(p) = &mut doc.pose {
        p.set_goal_xy(goal)?;
    }
    Ok(if doc.params.relearn {
        Edit::LEARN_BOTH
    } else {
        Edit::NONE
    })
}

/// An id shared by every command of one gesture (a drag), so undo takes the gesture back whole.
pub type GestureId = u64;

/// Undo and redo stacks of whole documents (documents are small: a path and `2 × 2K` weights).
#[derive(Debug, Clone, Default)]
pub struct History {
    undo: Vec<Document>,
    redo: Vec<Document>,
    open_gesture: Option<GestureId>,
}

/// How many steps undo remembers.
pub const HISTORY_LIMIT: usize = 200;

impl History {
    /// Records `before` as an undo step, unless it continues the open gesture.
    pub fn record(&mut self, before: &Document, gesture: Option<GestureId>) {
        if gesture.is_some() && gesture == self.open_gesture {
            return;
        }
        self.undo.push(before.clone());
        if self.undo.len() > HISTORY_LIMIT {
            self.undo.remove(0);
        }
        self.redo.clear();
        self.open_gesture = gesture;
    }

    /// Closes the open gesture: the next command starts a new undo step.
    pub fn end_gesture(&mut self) {
        self.open_gesture = None;
    }

    /// The document to go back to, given the current one.
    pub fn undo(&mut self, current: &Document) -> Option<Document> {
        let previous = self.undo.pop()?;
        self.redo.push(current.clone());
        self.open_gesture = None;
        Some(previous)
    }

    /// The document to go forward to, given the current one.
    pub fn redo(&mut self, current: &Document) -> Option<Document> {
        let next = self.redo.pop()?;
        self.undo.push(current.clone());
        self.open_gesture = None;
        Some(next)
    }

    /// True when there is something to undo.
    #[must_use]
    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    /// True when there is something to redo.
    #[must_use]
    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }
}
