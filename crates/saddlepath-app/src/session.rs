//! A session: the document, what is derived from it, undo history, and the status line.
//!
//! [`Session::apply`] is the one way the document changes: the command runs on a copy, the
//! derived state is brought up to date, and only if both succeed does the copy replace the
//! document. A refused command leaves the last good state and says why.

use saddlepath::Preset;

use crate::clock::now_ms;
use crate::command::{Command, GestureId, History};
use crate::derived::Derived;
use crate::document::{Document, Params, PathSource};
use crate::error::AppResult;

/// What the status line says.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Status {
    /// Something worked.
    Info(String),
    /// Something was refused or failed; the document kept its last good state.
    Error(String),
}

/// The document and everything around it, without any UI.
#[derive(Debug, Clone)]
pub struct Session {
    doc: Document,
    derived: Derived,
    history: History,
    revision: u64,
    last_update_ms: f64,
    status: Status,
    needs_save: bool,
}

/// The first document: the circle, learned by both models, `K = 10`.
///
/// # Errors
/// Only if the library's defaults were refused.
pub fn default_document() -> AppResult<Document> {
    let mut doc = Document::unlearned(
        PathSource::Preset(Preset::Circle),
        Preset::Circle.trajectory(),
        Params::default(),
    )?;
    Command::LoadPreset(Preset::Circle).apply(&mut doc)?;
    Ok(doc)
}

impl Session {
    /// A session on `doc` (validated and derived first).
    ///
    /// # Errors
    /// When the document is invalid or cannot be rolled out.
    pub fn new(doc: Document) -> AppResult<Self> {
        doc.validate()?;
        let start = now_ms();
        let derived = Derived::build(&doc)?;
        Ok(Self {
            doc,
            derived,
            history: History::default(),
            revision: 0,
            last_update_ms: now_ms() - start,
            status: Status::Info("Drag a numbered SMP saddle to reshape the movement".into()),
            needs_save: false,
        })
    }

    /// A session on the default document.
    ///
    /// # Errors
    /// Only if the library's defaults were refused.
    pub fn with_default_document() -> AppResult<Self> {
        Self::new(default_document()?)
    }

    /// The document.
    #[must_use]
    pub fn document(&self) -> &Document {
        &self.doc
    }

    /// The derived state (rollouts, costs, activations).
    #[must_use]
    pub fn derived(&self) -> &Derived {
        &self.derived
    }

    /// The derived state, for lazily computed parts (the Fig. 4 table).
    pub fn derived_mut(&mut self) -> &mut Derived {
        &mut self.derived
    }

    /// Counts every change of the document (each drag move included).
    #[must_use]
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// How long the last recompute took, in milliseconds.
    #[must_use]
    pub fn last_update_ms(&self) -> f64 {
        self.last_update_ms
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

    /// Applies `command`; commands sharing a `gesture` id form one undo step.
    ///
    /// # Errors
    /// Why the command was refused (also shown on the status line); nothing changed then.
    pub fn apply(&mut self, command: Command, gesture: Option<GestureId>) -> AppResult<()> {
        let start = now_ms();
        let mut candidate = self.doc.clone();
        let result = command
            .apply(&mut candidate)
            .and_then(|()| candidate.validate())
            .and_then(|()| self.derived.sync(&candidate));
        match result {
            Ok(_) => {
                self.history.record(&self.doc, gesture);
                self.doc = candidate;
                self.revision += 1;
                self.last_update_ms = now_ms() - start;
                self.status = Status::Info(command.describe());
                if gesture.is_none() {
                    self.needs_save = true;
                }
                Ok(())
            }
            Err(e) => {
                self.status = Status::Error(format!("{}: {e}", refused(&command)));
                Err(e)
            }
        }
    }

    /// Ends a gesture (a drag): the next command is a new undo step; the document is saved.
    pub fn end_gesture(&mut self) {
        self.history.end_gesture();
        self.needs_save = true;
    }

    /// Goes back one step. Returns false when there is nothing to undo.
    pub fn undo(&mut self) -> bool {
        match self.history.undo(&self.doc) {
            Some(previous) => self.restore(previous, "Undone"),
            None => false,
        }
    }

    /// Goes forward one step. Returns false when there is nothing to redo.
    pub fn redo(&mut self) -> bool {
        match self.history.redo(&self.doc) {
            Some(next) => self.restore(next, "Redone"),
            None => false,
        }
    }

    fn restore(&mut self, doc: Document, what: &str) -> bool {
        let start = now_ms();
        match self.derived.sync(&doc) {
            Ok(_) => {
                self.doc = doc;
                self.revision += 1;
                self.last_update_ms = now_ms() - start;
                self.status = Status::Info(what.into());
                self.needs_save = true;
                true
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

fn refused(command: &Command) -> &'static str {
    match command {
        Command::LoadPreset(_) => "Cannot load the preset",
        Command::SetPath(_) => "Stroke refused",
        Command::SetGoal(_) | Command::PlaceGoal(_) => "Goal refused",
        Command::SetHandle { .. } => "Weight refused",
        Command::Weights { .. } => "Weights refused",
        Command::SetParams(_) => "Value refused",
        Command::Replace(_) => "Document refused",
    }
}
