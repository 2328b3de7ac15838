//! The step-by-step API: one movement primitive advanced a step at a time in a control loop,
//! with inputs that arrive live.
//!
//! A [`Runner`] holds the state of the transformation system (eq. 1) and of its kernels (the
//! DMP's phase, eq. 3 as the script integrates it, or the SMP's channel, eq. 6), and
//! [`Runner::step`] advances both by a `dt` of the caller's choosing. Stepped with the system's
//! fixed `dt` it gives the batch [`crate::rollout()`] bit for bit; the goal may move between
//! steps (positions and velocities stay continuous: the goal enters only the acceleration), `dt`
//! may vary, and an SMP takes eq. (6)'s input live: a hold ([`Input::hold`], see
//! [`crate::Hold`]) or any additive input per saddle ([`Input::drive`]).
//!
//! Time scaling: `τ` divides every rate, the transformation system's (eq. 1), the DMP phase's
//! (eq. 3) and the SMP channel's (eq. 6, whose `τ` the script leaves out; with the paper's
//! `τ = 1` the two agree).

use alloc::vec;
use alloc::vec::Vec;

use crate::activations::{forcing_at, largest};
use crate::dmp::Dmp;
use crate::error::{Error, Result, ensure_finite, ensure_len};
use crate::kernels::smp::{Channel, SaddleNetwork};
use crate::model::Model;
use crate::noise::{Stream, seeded};
use crate::rollout::Task;
use crate::smp::{Bias, Route, Smp, add_hold, ensure_input, ensure_saddle, ensure_successor};
use crate::system::TransformationSystem;
use crate::weights::Weights;

/// The inputs of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Input<'a> {
    /// Hold the SMP's channel at this saddle (0-based) during the step. Not for a DMP.
    pub hold: Option<usize>,
    /// An additive input `u_i` per saddle (eq. 6's input term, added as `u_i dt`): empty for
    /// none, or `K` finite values. Not for a DMP.
    pub drive: &'a [f64],
}

impl Input<'static> {
    /// No input.
    pub const NONE: Self = Self {
        hold: None,
        drive: &[],
    };

    /// Hold saddle `saddle`.
    #[must_use]
    pub const fn hold(saddle: usize) -> Self {
        Self {
            hold: Some(saddle),
            drive: &[],
        }
    }
}

/// The kernels' own state.
// A runner holds exactly one of these: boxing the larger variant would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
enum Kernels {
    Dmp {
        dmp: Dmp,
        inverse_twice_variances: Vec<f64>,
        phase: f64,
    },
    Smp {
        smp: Smp,
        network: SaddleNetwork,
        channel: Channel,
        /// Scratch for the inputs of a step.
        inputs: Vec<f64>,
        /// A live bias for the next step ([`Runner::bias`]).
        bias: Option<Bias>,
        /// The saddles passed so far.
        route: Route,
    },
}

/// A movement primitive stepped in a control loop (see the module documentation).
#[derive(Debug, Clone)]
pub struct Runner {
    kernels: Kernels,
    weights: Weights,
    task: Task,
    system: TransformationSystem,
    seed: u64,
    position: Vec<f64>,
    velocity: Vec<f64>,
    acceleration: Vec<f64>,
    activations: Vec<f64>,
    steps: usize,
    time_s: f64,
}

impl Runner {
    /// A runner for `model` with `weights` on `task`, with `system`'s `α_y`, `β_y`, `τ` (its
    /// `dt` and step count are only the defaults of a batch run: [`Runner::step`] takes `dt`).
    /// An SMP's noise is `seed`'s rollout stream, as in [`Model::activations`].
    ///
    /// # Errors
    /// Validation errors of any part, and size mismatches between them.
    pub fn new(
        model: &Model,
        weights: &Weights,
        task: &Task,
        system: &TransformationSystem,
        seed: u64,
    ) -> Result<Self> {
        system.validate()?;
        task.validate()?;
        ensure_len(
            "weight rows (dimensions)",
            task.dimensions(),
            weights.dimensions(),
        )?;
        ensure_len("weights per dimension", model.kernels(), weights.kernels())?;
        let kernels = Self::fresh_kernels(model, seed)?;
        let k = model.kernels();
        let d = task.dimensions();
        let mut runner = Self {
            kernels,
            weights: weights.clone(),
            task: task.clone(),
            system: *system,
            seed,
            position: task.start.clone(),
            velocity: task.start_velocity.clone(),
            acceleration: vec![0.0; d],
            activations: vec![0.0; k],
            steps: 0,
            time_s: 0.0,
        };
        runner.reset();
        Ok(runner)
    }

    fn fresh_kernels(model: &Model, seed: u64) -> Result<Kernels> {
        Ok(match model {
            Model::Dmp(dmp) => {
                dmp.validate()?;
                Kernels::Dmp {
                    inverse_twice_variances: dmp.inverse_twice_variances(),
                    phase: dmp.x0,
                    dmp: dmp.clone(),
                }
            }
            Model::Smp(smp) => {
                let network = smp.network()?;
                let channel =
                    Channel::new(&network, &smp.a0, &mut seeded(seed, Stream::RolloutNoise));
                Kernels::Smp {
                    inputs: vec![0.0; smp.kernels()],
                    bias: None,
                    route: Route::default(),
                    smp: smp.clone(),
                    network,
                    channel,
                }
            }
        })
    }

    /// Back to the start: the task's start position and velocity, the kernels' initial state
    /// (the SMP's noise from the start of its stream), time 0. The goal stays where it is.
    pub fn reset(&mut self) {
        self.position.clone_from(&self.task.start);
        self.velocity.clone_from(&self.task.start_velocity);
        self.acceleration.fill(0.0);
        self.activations.fill(0.0);
        self.steps = 0;
        self.time_s = 0.0;
        match &mut self.kernels {
            Kernels::Dmp { dmp, phase, .. } => *phase = dmp.x0,
            Kernels::Smp {
                smp,
                network,
                channel,
                bias,
                route,
                ..
            } => {
                *bias = None;
                *route = Route::default();
                *channel = Channel::new(
                    network,
                    &smp.a0,
                    &mut seeded(self.seed, Stream::RolloutNoise),
                );
            }
        }
    }

    /// Moves the goal `g`; the next steps pull toward it.
    ///
    /// # Errors
    /// [`Error::SizeMismatch`] or [`Error::NonFinite`]; the goal is then unchanged.
    pub fn set_goal(&mut self, goal: &[f64]) -> Result<()> {
        ensure_len("goal coordinates", self.task.dimensions(), goal.len())?;
        ensure_finite("goal", goal)?;
        self.task.goal.copy_from_slice(goal);
        Ok(())
    }

    /// Sets the temporal scale `τ` (larger is slower).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless finite and positive; `τ` is then unchanged.
    pub fn set_tau(&mut self, tau: f64) -> Result<()> {
        crate::error::ensure_positive("tau", tau)?;
        self.system.tau = tau;
        Ok(())
    }

    /// Advances by `dt_secs` with `input`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a `dt` that is not finite and positive, a hold of a saddle
    /// out of range, or an input given to a DMP; [`Error::SizeMismatch`]/[`Error::NonFinite`]
    /// for a bad drive. Nothing changes then. [`Error::Diverged`] when the state leaves the
    /// finite range (the runner must then be reset).
    pub fn step(&mut self, dt_secs: f64, input: &Input<'_>) -> Result<()> {
        crate::error::ensure_positive("dt", dt_secs)?;
        let inverse_tau = 1.0 / self.system.tau;
        let step = self.steps;
        match &mut self.kernels {
            Kernels::Dmp {
                dmp,
                inverse_twice_variances,
                phase,
            } => {
                if input.hold.is_some() || !input.drive.is_empty() {
                    return Err(Error::InvalidParameter {
                        name: "input",
                        reason: "a DMP has no saddles to hold or drive",
                    });
                }
                // The script's Euler phase (`Dmp::phase`), then the kernels at the new phase.
                *phase = dmp.phase_step(*phase, inverse_tau, dt_secs);
                dmp.normalised_kernels_with(*phase, inverse_twice_variances, &mut self.activations);
            }
            Kernels::Smp {
                smp,
                network,
                channel,
                inputs,
                bias,
                route,
            } => {
                let k = smp.kernels();
                if !input.drive.is_empty() {
                    ensure_input(k, input.drive)?;
                }
                if let Some(saddle) = input.hold {
                    ensure_saddle(k, saddle)?;
                }
                let dt = dt_secs * inverse_tau;
                let biased = bias.take();
                if input.hold.is_none() && input.drive.is_empty() && biased.is_none() {
                    channel.step(network, dt, step)?;
                } else {
                    inputs.fill(0.0);
                    if !input.drive.is_empty() {
                        inputs.copy_from_slice(input.drive);
                    }
                    if let Some(saddle) = input.hold {
                        add_hold(smp, channel.state(), saddle, inputs);
                    }
                    if let Some(b) = biased {
                        inputs[b.saddle] += b.bias;
                    }
                    channel.step_driven(network, dt, step, inputs)?;
                }
                route.visit(step, largest(channel.state().iter().copied()));
                self.activations.copy_from_slice(channel.state());
            }
        }
        // Eq. (1), as the batch rollout integrates it (`TransformationSystem::integrate_lanes`).
        let mut diverged = false;
        for (d, (y, yd)) in self
            .position
            .iter_mut()
            .zip(self.velocity.iter_mut())
            .enumerate()
        {
            let forcing = forcing_at(self.weights.row(d), &self.activations);
            let ydd =
                self.system
                    .acceleration_with(inverse_tau, *y, *yd, self.task.goal[d], forcing);
            *yd += ydd * dt_secs;
            *y += *yd * dt_secs;
            self.acceleration[d] = ydd;
            diverged |= crate::error::diverged(*y) || crate::error::diverged(*yd);
        }
        self.steps += 1;
        self.time_s += dt_secs;
        if diverged {
            return Err(Error::Diverged {
                step,
                quantity: "position or velocity",
            });
        }
        Ok(())
    }

    /// Decides a branch live: the next step gives `saddle` the input `bias` (eq. 6, per
    /// second, `docs/reference.md` §8.2). Call it every step to hold the bias.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a DMP or a bias that is not finite;
    /// [`Error::InvalidSaddle`] when `saddle` is not a successor of the active saddle (the
    /// largest activation now). Nothing changes then.
    pub fn bias(&mut self, saddle: usize, bias: f64) -> Result<()> {
        let Kernels::Smp {
            smp,
            channel,
            bias: pending,
            ..
        } = &mut self.kernels
        else {
            return Err(Error::InvalidParameter {
                name: "input",
                reason: "a DMP has no saddles to bias",
            });
        };
        if !bias.is_finite() {
            return Err(Error::InvalidParameter {
                name: "bias",
                reason: "must be finite",
            });
        }
        let active = largest(channel.state().iter().copied());
        ensure_successor(smp, active, saddle)?;
        *pending = Some(Bias { saddle, bias });
        Ok(())
    }

    /// The SMP's route so far: the saddles that led, in order ([`Route`]); `None` for a DMP.
    #[must_use]
    pub fn route(&self) -> Option<&Route> {
        match &self.kernels {
            Kernels::Smp { route, .. } => Some(route),
            Kernels::Dmp { .. } => None,
        }
    }

    /// The time stepped so far (s).
    #[must_use]
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// The steps taken so far.
    #[must_use]
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// `y` now.
    #[must_use]
    pub fn position(&self) -> &[f64] {
        &self.position
    }

    /// `ẏ` now.
    #[must_use]
    pub fn velocity(&self) -> &[f64] {
        &self.velocity
    }

    /// `ÿ` of the last step.
    #[must_use]
    pub fn acceleration(&self) -> &[f64] {
        &self.acceleration
    }

    /// The kernel values `φ_i` of the last step (DMP: `ψ_i x / Σ ψ`; SMP: `a_i`).
    #[must_use]
    pub fn activations(&self) -> &[f64] {
        &self.activations
    }

    /// The DMP's phase `x` now; `None` for an SMP.
    #[must_use]
    pub fn phase(&self) -> Option<f64> {
        match &self.kernels {
            Kernels::Dmp { phase, .. } => Some(*phase),
            Kernels::Smp { .. } => None,
        }
    }

    /// The index of the largest activation of the last step (0 before the first step).
    #[must_use]
    pub fn active(&self) -> usize {
        crate::activations::largest(self.activations.iter().copied())
    }

    /// The goal `g` now.
    #[must_use]
    pub fn goal(&self) -> &[f64] {
        &self.task.goal
    }
}
