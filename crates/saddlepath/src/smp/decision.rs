//! Deciding a branch (`docs/reference.md` §8.2): a bias on one successor of the active saddle,
//! eq. (6)'s input term `u_s = b` (added as `b dt`), which tips the competition between rivals
//! toward it; and the route the channel took, read from its activations.

use alloc::vec::Vec;

use rand::Rng;

use super::Smp;
use crate::activations::{Activations, largest};
use crate::error::{Error, Result};
use crate::kernels::smp::Channel;
use crate::system::TransformationSystem;

/// How strongly a demonstration's route is steered while learning ([`Smp::route_decisions`]):
/// the bias on the route's successor is this fraction of its natural growth at the clamp's
/// floor, `(α_b/ν_b) · lower` for branch saddle `b`: enough to decide the rivals (the favoured
/// one starts as if from a floor this much higher), little enough to leave the hand-over's
/// timing about a chain's (the dwell shortens by `ln(1 + 0.5)/(α_b/ν_b)`).
pub const ROUTE_BIAS: f64 = 0.5;

/// The floor a channel without a clamp is taken to grow from, for [`ROUTE_BIAS`].
const UNCLAMPED_FLOOR: f64 = 1e-9;

/// A decision at a branch: from the step at which the active saddle is a predecessor of
/// `saddle` and its activation is at least `threshold` (or has peaked below it: a threshold
/// above the saddle's peak counts as reached at the peak), `saddle` gets the input `bias` for
/// `steps` steps (or, with `None`, for as long as that branch saddle stays the active one). It
/// is given once.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Decision {
    /// The successor favoured, 0-based.
    pub saddle: usize,
    /// The branch saddle's activation at which the bias starts (0: as soon as it is active).
    pub threshold: f64,
    /// How many steps the bias lasts; `None` while the branch saddle stays active.
    pub steps: Option<usize>,
    /// The input `u` given to `saddle` (eq. 6, per second: `u dt` a step).
    pub bias: f64,
}

impl Decision {
    /// Checks the decision against `smp`'s network.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a saddle `≥ K`, a bias or threshold that is not finite,
    /// or a threshold below 0; [`Error::InvalidSaddle`] when no saddle hands over to `saddle`
    /// (no branch can be decided for it).
    pub fn validate(&self, smp: &Smp) -> Result<()> {
        let k = smp.kernels();
        if self.saddle >= k {
            return Err(Error::InvalidParameter {
                name: "decision",
                reason: "the saddle index must be below K",
            });
        }
        if !self.bias.is_finite() || !self.threshold.is_finite() || self.threshold < 0.0 {
            return Err(Error::InvalidParameter {
                name: "decision",
                reason: "the bias and threshold must be finite, the threshold at least 0",
            });
        }
        if !(0..k).any(|j| smp.hands_over(j, self.saddle)) {
            return Err(Error::InvalidSaddle {
                saddle: self.saddle,
                reason: "no saddle hands over to this one, so no decision can choose it",
            });
        }
        Ok(())
    }
}

/// A live bias for one step ([`crate::Runner::bias`]): `bias` on `saddle`, which must be a
/// successor of the active saddle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bias {
    /// The successor favoured, 0-based.
    pub saddle: usize,
    /// The input `u` (eq. 6, per second).
    pub bias: f64,
}

/// Checks that `saddle` is a successor of `active` in `smp`.
///
/// # Errors
/// [`Error::InvalidSaddle`] naming `saddle` otherwise.
pub(crate) fn ensure_successor(smp: &Smp, active: usize, saddle: usize) -> Result<()> {
    if smp.hands_over(active, saddle) {
        Ok(())
    } else {
        Err(Error::InvalidSaddle {
            saddle,
            reason: "not a successor of the active saddle, so a bias cannot choose it now",
        })
    }
}

/// The saddles a run passed through: each saddle that became the largest activation, in order
/// (a saddle that stays largest counts once), with the step after which it first was.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Route {
    /// The saddles, 0-based, in the order they became active.
    pub saddles: Vec<usize>,
    /// For each, the step (0-based) whose state it first led.
    pub entered: Vec<usize>,
}

impl Route {
    /// The route of a run's activations (the largest activation at every step).
    #[must_use]
    pub fn of(activations: &Activations) -> Self {
        let mut route = Self::default();
        for (step, active) in activations.dominant_all().into_iter().enumerate() {
            route.visit(step, active);
        }
        route
    }

    /// Notes that `active` leads after `step`.
    pub fn visit(&mut self, step: usize, active: usize) {
        if self.saddles.last() != Some(&active) {
            self.saddles.push(active);
            self.entered.push(step);
        }
    }

    /// The saddle the run ended at (the route's last), if any step ran.
    #[must_use]
    pub fn end(&self) -> Option<usize> {
        self.saddles.last().copied()
    }

    /// Whether the route starts with `prefix`.
    #[must_use]
    pub fn follows(&self, prefix: &[usize]) -> bool {
        self.saddles.starts_with(prefix)
    }
}

/// A [`Decision`] in the course of a run.
#[derive(Debug, Clone)]
pub(crate) struct Deciding {
    decision: Decision,
    /// The branch saddle and the step the bias started at, once it has.
    started: Option<(usize, usize)>,
    /// The active saddle and its activation at the step before (to see a peak).
    before: Option<(usize, f64)>,
    over: bool,
}

impl Deciding {
    pub(crate) fn new(decision: Decision) -> Self {
        Self {
            decision,
            started: None,
            before: None,
            over: false,
        }
    }

    /// The input this decision gives `u` for the step `step` from the state `a` (adds to it).
    pub(crate) fn add_input(&mut self, smp: &Smp, step: usize, a: &[f64], u: &mut [f64]) -> bool {
        if self.over {
            return false;
        }
        let active = largest(a.iter().copied());
        let d = self.decision;
        let (branch, from) = match self.started {
            Some(started) => started,
            None => {
                let peaked = self
                    .before
                    .is_some_and(|(saddle, value)| saddle == active && a[active] < value);
                self.before = Some((active, a[active]));
                let ready =
                    smp.hands_over(active, d.saddle) && (a[active] >= d.threshold || peaked);
                if !ready {
                    return false;
                }
                self.started = Some((active, step));
                (active, step)
            }
        };
        let lasting = match d.steps {
            Some(n) => step < from + n,
            None => active == branch,
        };
        if !lasting {
            self.over = true;
            return false;
        }
        if let Some(u) = u.get_mut(d.saddle) {
            *u += d.bias;
        }
        true
    }
}

impl Smp {
    /// The activations after every step (as [`Smp::activations`]) with `decisions` given in
    /// order (each arms once the one before it is over), and the route taken. Steps no decision drives are the plain step, so with no decisions the
    /// activations are [`Smp::activations`]' bit for bit.
    ///
    /// # Errors
    /// Validation errors (of the SMP, the system or a decision), or [`Error::Diverged`].
    pub fn activations_deciding<R: Rng + ?Sized>(
        &self,
        system: &TransformationSystem,
        rng: &mut R,
        decisions: &[Decision],
    ) -> Result<(Activations, Route)> {
        if decisions.is_empty() {
            let act = self.activations(system, rng)?;
            let route = Route::of(&act);
            return Ok((act, route));
        }
        system.validate()?;
        let network = self.network()?;
        for d in decisions {
            d.validate(self)?;
        }
        let k = self.kernels();
        let mut deciding: Vec<Deciding> = decisions.iter().copied().map(Deciding::new).collect();
        let mut channel = Channel::new(&network, &self.a0, rng);
        let mut act = Activations::zeroed(k, system.steps);
        let mut writer = act.by_steps();
        let mut u: Vec<f64> = alloc::vec![0.0; k];
        let mut route = Route::default();
        for step in 0..system.steps {
            u.fill(0.0);
            let mut driven = false;
            // In order: each decision arms once the one before it is over.
            for d in &mut deciding {
                driven |= d.add_input(self, step, channel.state(), &mut u);
                if !d.over {
                    break;
                }
            }
            if driven {
                channel.step_driven(&network, system.dt_secs, step, &u)?;
            } else {
                channel.step(&network, system.dt_secs, step)?;
            }
            route.visit(step, largest(channel.state().iter().copied()));
            writer.push(step, channel.state());
        }
        writer.finish();
        Ok((act, route))
    }

    /// The decisions that steer the channel along `route` (a walk from saddle 0): at each
    /// saddle `b` of it with more than one successor, a bias of [`ROUTE_BIAS`] `· (α_b/ν_b) ·
    /// lower` on the route's next saddle while `b` is active.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] when `route` is not a walk along the network's edges from
    /// saddle 0.
    pub fn route_decisions(&self, route: &[usize]) -> Result<Vec<Decision>> {
        let walk =
            route.first() == Some(&0) && route.windows(2).all(|w| self.hands_over(w[0], w[1]));
        if !walk {
            return Err(Error::InvalidParameter {
                name: "route",
                reason: "a route must start at saddle 0 and follow the network's edges",
            });
        }
        let floor = self
            .clamp
            .map_or(UNCLAMPED_FLOOR, |c| c.lower.max(UNCLAMPED_FLOOR));
        Ok(route
            .windows(2)
            .filter(|w| self.successors(w[0]).count() > 1)
            .map(|w| Decision {
                saddle: w[1],
                threshold: 0.0,
                steps: None,
                bias: ROUTE_BIAS * (self.alpha[w[0]] / self.nu[w[0]]) * floor,
            })
            .collect())
    }
}
