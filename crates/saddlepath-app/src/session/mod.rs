//! A session: the document, what is derived from it, undo history, and the status line.
//!
//! [`Session::apply`] is the one way the document changes. A moved handle goes straight to the
//! derived rollout ([`Derived::set_handle_weight`]); every other command edits a copy of the
//! document and a [`Rebuild`] brings the derived state to it; only if both succeed does the copy
//! replace the document. A refused command leaves the last good state and says why.
//!
//! With a frame budget ([`Session::set_frame_budget`], the app's), work longer than the budget
//! goes on in later frames ([`Session::poll`]) while the last good state stays on screen, and
//! [`Session::progress`] says how far it is. Commands given meanwhile wait in order; a gesture's
//! later moves replace its earlier ones that have not started, so a drag never queues more than
//! one step of work and catches up when it ends. Without a budget (tests, the test hook) every
//! call finishes its work before it returns.

use std::collections::VecDeque;

use saddlepath::{ModelKind, Preset};

use crate::clock::now_ms;
use crate::command::{Command, Edit, GestureId, History};
use crate::derived::Derived;
use crate::document::{Document, Params, PathSource};
use crate::error::{AppError, AppResult};
use crate::rebuild::{BuildCounts, Rebuild};

/// What the status line says.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Status {
    /// Something worked.
    Info(String),
    /// Something was refused or failed; the document kept its last good state.
    Error(String),
}

/// How far the work in progress is.
#[derive(Debug, Clone, PartialEq)]
pub struct Progress {
    /// The fraction of the current change's stages done, in `[0, 1]`.
    pub fraction: f32,
    /// What runs next (`"SMP learning"`).
    pub stage: String,
    /// Commands waiting behind it.
    pub queued: usize,
}

/// Why a rebuild runs.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)] // holds a command; one at a time
enum Cause {
    /// A command of the user.
    Command(Command, Option<GestureId>),
    /// Undo or redo (the history already moved).
    Restore(&'static str),
}

/// Work waiting for its turn.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)] // at most one waits
enum Queued {
    Command(Command, Option<GestureId>),
    EndGesture,
}

/// The document and everything around it, without any UI.
#[derive(Debug, Clone)]
pub struct Session {
    doc: Document,
    derived: Derived,
    history: History,
    revision: u64,
    last_update_ms: f64,
    /// The longest stage or piece of the last change, in milliseconds, and its stage.
    last_longest_piece_ms: f64,
    last_longest_stage: String,
    status: Status,
    needs_save: bool,
    work: Option<(Rebuild, Cause)>,
    queue: VecDeque<Queued>,
    frame_budget_ms: Option<f64>,
    counts: BuildCounts,
}

/// The first document: the circle, learned by both models, `K = 10`.
///
/// # Errors
/// Only if the library's defaults were refused.
pub fn default_document() -> AppResult<Document> {
    Ok(default_state(&mut BuildCounts::default())?.0)
}

fn default_state(counts: &mut BuildCounts) -> AppResult<(Document, Derived)> {
    let doc = Document::unlearned(
        PathSource::Preset(Preset::Circle),
        Preset::Circle.trajectory(),
        Params::default(),
    )?;
    Rebuild::new(doc, Edit::LEARN_BOTH, None, counts)?.complete(counts)
}

impl Session {
    /// A session on `doc` (checked and derived first, at once).
    ///
    /// # Errors
    /// When the document is invalid or cannot be rolled out.
    pub fn new(doc: Document) -> AppResult<Self> {
        doc.check_shape()?;
        let mut counts = BuildCounts::default();
        let start = now_ms();
        let (doc, derived) =
            Rebuild::new(doc, Edit::NONE, None, &mut counts)?.complete(&mut counts)?;
        Ok(Self::around(doc, derived, counts, now_ms() - start))
    }

    /// A session on the default document.
    ///
    /// # Errors
    /// Only if the library's defaults were refused.
    pub fn with_default_document() -> AppResult<Self> {
        let mut counts = BuildCounts::default();
        let start = now_ms();
        let (doc, derived) = default_state(&mut counts)?;
        Ok(Self::around(doc, derived, counts, now_ms() - start))
    }

    fn around(doc: Document, derived: Derived, counts: BuildCounts, ms: f64) -> Self {
        Self {
            doc,
            derived,
            history: History::default(),
            revision: 0,
            last_update_ms: ms,
            last_longest_piece_ms: ms,
            last_longest_stage: "the first build".into(),
            status: Status::Info("Drag a numbered SMP saddle to reshape the movement".into()),
            needs_save: false,
            work: None,
            queue: VecDeque::new(),
            frame_budget_ms: None,
            counts,
        }
    }

    /// Lets each call compute for about `budget_ms` and leave the rest to [`Session::poll`]
    /// (`None`: every call finishes its work).
    pub fn set_frame_budget(&mut self, budget_ms: Option<f64>) {
        self.frame_budget_ms = budget_ms.filter(|b| b.is_finite() && *b > 0.0);
    }

    /// The document (the last committed state: work in progress is not in it yet).
    #[must_use]
    pub fn document(&self) -> &Document {
        &self.doc
    }

    /// The derived state (rollouts, costs, activations) of [`Session::document`].
    #[must_use]
    pub fn derived(&self) -> &Derived {
        &self.derived
    }

    /// The derived state, for lazily computed parts (the Fig. 4 table).
    pub fn derived_mut(&mut self) -> &mut Derived {
        &mut self.derived
    }

    /// How many models and activations were built since the session started.
    #[must_use]
    pub fn build_counts(&self) -> BuildCounts {
        self.counts
    }

    /// Counts every change of the document (each drag move included).
    #[must_use]
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// How long the last change took to compute, in milliseconds (spread over frames or not).
    #[must_use]
    pub fn last_update_ms(&self) -> f64 {
        self.last_update_ms
    }

    /// The longest single stage or piece of the last change, in milliseconds: with a frame
    /// budget, the most a frame spent computing beyond it (about).
    #[must_use]
    pub fn last_longest_piece_ms(&self) -> f64 {
        self.last_longest_piece_ms
    }

    /// The stage of [`Session::last_longest_piece_ms`] (`"DMP learning"`).
    #[must_use]
    pub fn last_longest_stage(&self) -> &str {
        &self.last_longest_stage
    }

    /// The status line.
    #[must_use]
    pub fn status(&self) -> &Status {
        &self.status
    }

    /// Sets the status line (for messages from outside the document, e.g. an export).
    pub fn set_status(&mut self, status: Status) {
        self.status = status;
    }

    /// Reports an error on the status line and passes it on.
    pub fn report<T>(&mut self, result: AppResult<T>) -> Option<T> {
        match result {
            Ok(v) => Some(v),
            Err(e) => {
                self.status = Status::Error(e.to_string());
                None
            }
        }
    }

    /// The undo history.
    #[must_use]
    pub fn history(&self) -> &History {
        &self.history
    }

    /// Whether a change is being computed or waits.
    #[must_use]
    pub fn is_busy(&self) -> bool {
        self.work.is_some() || !self.queue.is_empty()
    }

    /// How far the change in progress is, or `None` when there is none.
    #[must_use]
    pub fn progress(&self) -> Option<Progress> {
        let queued = self
            .queue
            .iter()
            .filter(|q| matches!(q, Queued::Command(..)))
            .count();
        match &self.work {
            Some((rebuild, _)) => Some(Progress {
                fraction: rebuild.progress(),
                stage: rebuild.stage_label(),
                queued,
            }),
            None if queued > 0 => Some(Progress {
                fraction: 0.0,
                stage: "waiting".into(),
                queued,
            }),
            None => None,
        }
    }

    /// Applies `command`; commands sharing a `gesture` id form one undo step. With a frame
    /// budget the work may go on in [`Session::poll`]; while other work is in progress the
    /// command waits its turn (replacing a waiting move of the same gesture).
    ///
    /// # Errors
    /// Why the command was refused (also shown on the status line); nothing changed then. With
    /// a frame budget, failures found in later frames are shown on the status line only.
    pub fn apply(&mut self, command: Command, gesture: Option<GestureId>) -> AppResult<()> {
        if self.is_busy() {
            // It runs in its turn, from `poll`.
            self.enqueue(command, gesture);
            return Ok(());
        }
        self.start(command, gesture)?;
        self.run_budget()
    }

    /// Goes on with the work in progress for one frame's budget (everything, without a budget).
    /// Returns whether work is left.
    pub fn poll(&mut self) -> bool {
        // Failures are on the status line.
        self.run_budget().ok();
        self.is_busy()
    }

    /// Finishes all work in progress and waiting, now.
    ///
    /// # Errors
    /// The first failure (also on the status line).
    pub fn finish(&mut self) -> AppResult<()> {
        self.run_until(None)
    }

    fn run_budget(&mut self) -> AppResult<()> {
        let deadline = self.frame_budget_ms.map(|b| now_ms() + b);
        self.run_until(deadline)
    }

    fn enqueue(&mut self, command: Command, gesture: Option<GestureId>) {
        if let Some(Queued::Command(last, last_gesture)) = self.queue.back_mut()
            && gesture.is_some()
            && *last_gesture == gesture
            && replaces(last, &command)
        {
            *last = command;
            return;
        }
        self.queue.push_back(Queued::Command(command, gesture));
    }

    /// Starts `command`: a handle move is made at once; anything else becomes the work.
    fn start(&mut self, command: Command, gesture: Option<GestureId>) -> AppResult<()> {
        let start = now_ms();
        if let Command::SetHandle {
            model,
            kernel,
            point,
        } = command
        {
            let result = self.move_handle(model, kernel, point, gesture);
            self.last_update_ms = now_ms() - start;
            return result.inspect_err(|e| self.refuse(&command, e));
        }
        if let Command::SetSaddlePose { .. } = &command {
            // Only the pose part changes: the planar models and their views stay as they are.
            let mut candidate = self.doc.clone();
            let result = command.edit(&mut candidate).map(|_| {
                if candidate != self.doc {
                    self.history.record(&self.doc, gesture);
                    self.doc = candidate;
                    self.changed(command.describe(), gesture.is_none());
                }
            });
            self.last_update_ms = now_ms() - start;
            return result.inspect_err(|e| self.refuse(&command, e));
        }
        let mut candidate = self.doc.clone();
        let planned = command.edit(&mut candidate).and_then(|edit| {
            if edit.learn.is_empty() && candidate == self.doc {
                return Ok(None);
            }
            Rebuild::new(candidate, edit, Some(&self.derived), &mut self.counts).map(Some)
        });
        match planned {
            Ok(Some(rebuild)) => {
                self.work = Some((rebuild, Cause::Command(command, gesture)));
                Ok(())
            }
            Ok(None) => {
                // Nothing changed: no revision, no undo step.
                self.last_update_ms = now_ms() - start;
                Ok(())
            }
            Err(e) => {
                self.refuse(&command, &e);
                Err(e)
            }
        }
    }

    /// `w_i = (p − g) α_y β_y` into the rollout (`O(N)`, checked alone) and the document.
    fn move_handle(
        &mut self,
        model: ModelKind,
        kernel: usize,
        point: [f64; 2],
        gesture: Option<GestureId>,
    ) -> AppResult<()> {
        if !point.iter().all(|v| v.is_finite()) {
            return Err(AppError::Invalid(
                "the handle position is not finite".into(),
            ));
        }
        let w = self.doc.weight_for_handle(point);
        if !self.derived.set_handle_weight(model, kernel, w)? {
            return Ok(());
        }
        self.history.record(&self.doc, gesture);
        let weights = self.doc.weights_mut(model);
        weights.set(0, kernel, w[0])?;
        weights.set(1, kernel, w[1])?;
        self.changed(
            Command::SetHandle {
                model,
                kernel,
                point,
            }
            .describe(),
            gesture.is_none(),
        );
        Ok(())
    }

    fn changed(&mut self, what: String, save: bool) {
        self.revision += 1;
        self.status = Status::Info(what);
        self.needs_save |= save;
    }

    fn refuse(&mut self, command: &Command, e: &AppError) {
        self.status = Status::Error(format!("{}: {e}", refused(command)));
    }

    /// Runs the work and then the queue until both are empty or the clock passes `deadline`.
    fn run_until(&mut self, deadline: Option<f64>) -> AppResult<()> {
        let mut first_error = Ok(());
        loop {
            if self.work.is_none() {
                match self.queue.pop_front() {
                    Some(Queued::Command(command, gesture)) => {
                        if let Err(e) = self.start(command, gesture) {
                            first_error = first_error.and(Err(e));
                        }
                    }
                    Some(Queued::EndGesture) => self.close_gesture(),
                    None => break,
                }
            } else if let Some((rebuild, _)) = self.work.as_mut() {
                match rebuild.run(deadline, &mut self.counts) {
                    Ok(true) => {
                        if let Err(e) = self.commit() {
                            first_error = first_error.and(Err(e));
                        }
                    }
                    Ok(false) => break,
                    Err(e) => {
                        if let Some((_, cause)) = self.work.take() {
                            self.fail(&cause, &e);
                        }
                        first_error = first_error.and(Err(e));
                    }
                }
            }
            if deadline.is_some_and(|d| now_ms() >= d) {
                break;
            }
        }
        first_error
    }

    fn fail(&mut self, cause: &Cause, e: &AppError) {
        match cause {
            Cause::Command(command, _) => self.refuse(command, e),
            Cause::Restore(_) => self.status = Status::Error(format!("cannot restore: {e}")),
        }
    }

    /// Makes the finished work the document.
    fn commit(&mut self) -> AppResult<()> {
        let Some((rebuild, cause)) = self.work.take() else {
            return Ok(());
        };
        let (spent, longest) = (rebuild.spent_ms(), rebuild.longest_piece_ms());
        let longest_stage = rebuild.longest_stage_label();
        let (doc, derived) = match rebuild.finish() {
            Ok(done) => done,
            Err(e) => {
                self.fail(&cause, &e);
                return Err(e);
            }
        };
        self.derived = derived;
        self.last_update_ms = spent;
        self.last_longest_piece_ms = longest;
        self.last_longest_stage = longest_stage;
        match cause {
            Cause::Command(command, gesture) => {
                if doc != self.doc {
                    self.history.record(&self.doc, gesture);
                    self.doc = doc;
                    self.changed(command.describe(), gesture.is_none());
                }
            }
            Cause::Restore(what) => {
                self.doc = doc;
                self.changed(what.into(), true);
            }
        }
        Ok(())
    }

    /// Ends a gesture (a drag): the next command is a new undo step; the document is saved.
    /// With work waiting, this happens after it.
    pub fn end_gesture(&mut self) {
        if self.is_busy() {
            self.queue.push_back(Queued::EndGesture);
        } else {
            self.close_gesture();
        }
    }

    fn close_gesture(&mut self) {
        self.history.end_gesture();
        self.needs_save = true;
    }

    /// Goes back one step; with a change in progress, drops it (and what waits) instead.
    /// Returns false when there is nothing to undo.
    pub fn undo(&mut self) -> bool {
        if self.cancel() {
            return true;
        }
        match self.history.undo(&self.doc) {
            Some(previous) => self.restore(previous, "Undone"),
            None => false,
        }
    }

    /// Goes forward one step. Returns false when there is nothing to redo.
    pub fn redo(&mut self) -> bool {
        if self.is_busy() {
            return false;
        }
        match self.history.redo(&self.doc) {
            Some(next) => self.restore(next, "Redone"),
            None => false,
        }
    }

    /// Drops the change in progress and every waiting one. Returns whether there was any.
    pub fn cancel(&mut self) -> bool {
        if !self.is_busy() {
            return false;
        }
        self.work = None;
        if self.queue.iter().any(|q| matches!(q, Queued::EndGesture)) {
            self.history.end_gesture();
        }
        self.queue.clear();
        self.status = Status::Info("Cancelled the change in progress".into());
        true
    }

    fn restore(&mut self, doc: Document, what: &'static str) -> bool {
        match Rebuild::new(doc, Edit::NONE, Some(&self.derived), &mut self.counts) {
            Ok(rebuild) => {
                self.work = Some((rebuild, Cause::Restore(what)));
                self.run_budget().is_ok()
            }
            Err(e) => {
                self.status = Status::Error(format!("cannot restore: {e}"));
                false
            }
        }
    }

    /// True once after every committed change that should be saved.
    pub fn take_needs_save(&mut self) -> bool {
        std::mem::take(&mut self.needs_save)
    }

    /// Loads a preset by name (the test hook's `load_preset`).
    ///
    /// # Errors
    /// For an unknown name.
    pub fn load_preset_named(&mut self, name: &str) -> AppResult<()> {
        match crate::document::preset_named(name) {
            Ok(preset) => self.apply(Command::LoadPreset(preset), None),
            Err(e) => {
                self.status = Status::Error(e.to_string());
                Err(e)
            }
        }
    }

    /// Replaces the document with one read from JSON (import or link), validated first.
    ///
    /// # Errors
    /// Why the document was refused; the current one stays.
    pub fn import_json(&mut self, text: &str) -> AppResult<()> {
        match Document::from_json(text) {
            Ok(doc) => self.apply(Command::Replace(Box::new(doc)), None),
            Err(e) => {
                self.status = Status::Error(format!("Import refused: {e}"));
                Err(e)
            }
        }
    }
}

/// Whether `next`, of the same gesture, makes a waiting `last` pointless: both set the same
/// thing to an absolute value.
fn replaces(last: &Command, next: &Command) -> bool {
    match (last, next) {
        (Command::SetGoal(_), Command::SetGoal(_))
        | (Command::SetParams(_), Command::SetParams(_)) => true,
        (
            Command::SetHandle {
                model: m1,
                kernel: k1,
                ..
            },
            Command::SetHandle {
                model: m2,
                kernel: k2,
                ..
            },
        ) => m1 == m2 && k1 == k2,
        (Command::SetSaddlePose { kernel: k1, .. }, Command::SetSaddlePose { kernel: k2, .. }) => {
            k1 == k2
        }
        _ => false,
    }
}

fn refused(command: &Command) -> &'static str {
    match command {
        Command::LoadPreset(_) => "Cannot load the preset",
        Command::SetPath(_) => "Stroke refused",
        Command::SetGoal(_) | Command::PlaceGoal(_) => "Goal refused",
        Command::SetHandle { .. } => "Weight refused",
        Command::Weights { .. } => "Weights refused",
        Command::SetParams(_) => "Value refused",
        Command::Replace(_) => "Document refused",
        Command::LoadPoses(_) => "Pose file refused",
        Command::SetSaddlePose { .. } => "Saddle pose refused",
        Command::SetBranch(_) => "Branch refused",
        Command::RemoveBranch => "Cannot remove the branch",
    }
}

#[cfg(test)]
mod tests;
