//! The live SMP run that shows a hold (eq. 6's input term): the library's step API
//! ([`saddlepath::Runner`]) stepped with the playback time, holding the channel at a saddle while
//! the user holds it. The DMP has no such input: it goes on along its batch rollout.
//!
//! A live run starts from the batch rollout's state at the current time (the runner replays the
//! same steps, which give the batch rollout bit for bit), and ends when the time goes back (a
//! scrub, or a loop starting again) or the document changes; the SMP is then shown from the batch
//! rollout again.

use saddlepath::{Input, ModelKind, Runner, Task};

use crate::error::AppResult;
use crate::session::Session;

/// The most trail points kept (one per step).
pub const MAX_TRAIL: usize = 20_000;

/// A live SMP run and the saddle it holds, if any.
#[derive(Debug, Clone)]
pub struct LiveRun {
    runner: Runner,
    /// A pose document's SMP, stepped in step with `runner` (the same saddles and noise).
    pose: Option<saddlepath::pose::PoseRunner>,
    held: Option<usize>,
    revision: u64,
    dt_secs: f64,
    trail: Vec<[f64; 2]>,
}

impl LiveRun {
    /// A run of the session's SMP, stepped to rollout sample `sample` without input.
    ///
    /// # Errors
    /// When the model cannot be built or a step fails.
    pub fn start(session: &Session, sample: usize) -> AppResult<Self> {
        let doc = session.document();
        let params = &doc.params;
        let system = params.model.system;
        let runner = Runner::new(
            &session.derived().models().model(ModelKind::Smp),
            &doc.smp_weights,
            &Task::reference(&doc.trajectory),
            &system,
            params.model.seed,
        )?;
        let mut live = Self {
            runner,
            pose: None,
            held: None,
            revision: session.revision(),
            dt_secs: system.dt_secs,
            trail: Vec::new(),
        };
        live.advance_to(sample)?;
        live.trail.clear();
        live.trail.push(live.position());
        Ok(live)
    }

    /// Steps a pose document's SMP along with this run (from the start to where the run is), so
    /// a hold parks it at the held saddle's pose too.
    ///
    /// # Errors
    /// When a step fails (the state diverged).
    pub fn with_pose(mut self, mut runner: saddlepath::pose::PoseRunner) -> AppResult<Self> {
        let input = Input {
            hold: None,
            drive: &[],
        };
        while runner.position_runner().steps() < self.runner.steps() {
            runner.step(self.dt_secs, &input)?;
        }
        self.pose = Some(runner);
        Ok(self)
    }

    /// The pose document's SMP pose now, when the run has one.
    #[must_use]
    pub fn pose(&self) -> Option<saddlepath::pose::Pose> {
        self.pose.as_ref().map(saddlepath::pose::PoseRunner::pose)
    }

    /// Holds the channel at `saddle` from the next step on.
    pub fn hold(&mut self, saddle: usize) {
        self.held = Some(saddle);
    }

    /// Lets the channel go on from where it is.
    pub fn release(&mut self) {
        self.held = None;
    }

    /// The held saddle.
    #[must_use]
    pub fn held(&self) -> Option<usize> {
        self.held
    }

    /// The session revision the run was made for.
    #[must_use]
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// Steps taken so far (the rollout sample the run is at).
    #[must_use]
    pub fn steps(&self) -> usize {
        self.runner.steps()
    }

    /// Steps (holding the held saddle, if any) until the run is at rollout sample `sample`.
    ///
    /// # Errors
    /// When a step fails (the state diverged).
    pub fn advance_to(&mut self, sample: usize) -> AppResult<()> {
        let input = Input {
            hold: self.held,
            drive: &[],
        };
        while self.runner.steps() < sample {
            self.runner.step(self.dt_secs, &input)?;
            if let Some(pose) = &mut self.pose {
                pose.step(self.dt_secs, &input)?;
            }
            if self.trail.len() < MAX_TRAIL {
                let p = self.position();
                self.trail.push(p);
            }
        }
        Ok(())
    }

    /// The SMP end effector now.
    #[must_use]
    pub fn position(&self) -> [f64; 2] {
        let p = self.runner.position();
        [
            p.first().copied().unwrap_or(0.0),
            p.get(1).copied().unwrap_or(0.0),
        ]
    }

    /// The saddle with the largest activation now.
    #[must_use]
    pub fn active(&self) -> usize {
        self.runner.active()
    }

    /// The end effector's path since the run was shown.
    #[must_use]
    pub fn trail(&self) -> &[[f64; 2]] {
        &self.trail
    }
}
