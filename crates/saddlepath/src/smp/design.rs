//! DesignInPieces dwells (`docs/reference.md` §6): the `α_i` whose *measured* dwells match a request,
//! found by simulating the channel with the system's own step. At fixed `ν` a dwell scales as
//! `1/α` (both of [`super::timing`]'s formulas do), so each simulation rescales every `α_i` by
//! its measured-over-requested ratio, starting from the formulas inverted, until all agree.
//!
//! Each simulation is a run of the whole channel over the requested time, so a design with many
//! saddles over a long time is long work: [`DesignInPieces`] does it one simulation at a time, for a
//! caller that must keep its thread responsive, and [`Smp::designed`] is it run to the end.

use alloc::vec;
use alloc::vec::Vec;

use super::span;
use super::timing::{VisitTracker, Visits, alpha_estimate, escape_start, visits};
use super::{DwellRequest, Smp, Topology};
use crate::error::{Error, Result};
use crate::kernels::smp::run_channel;
use crate::math;
use crate::noise::{Stream, seeded};
use crate::system::TransformationSystem;
use crate::work::Resumable;

/// The largest `α dt` a design may reach: the step's logistic part stays stable up to 2, and
/// its decays stop changing sign near 1.
const MAX_ALPHA_DT: f64 = 1.8;

/// How close every measured dwell must come to its request before a design stops (relative).
const DESIGN_TOLERANCE: f64 = 0.002;

/// How far off a design may be and still be returned (relative); beyond it, an error.
const ACCEPTED_ERROR: f64 = 0.05;

/// The largest saddle value a design raises `ν` to.
const MAX_NU: f64 = 50.0;

/// At most this many routes of a graph are designed along.
const MAX_DESIGN_ROUTES: usize = 64;

/// At most this many simulations per design.
const DESIGN_ITERATIONS: usize = 60;

/// A design stops after this many simulations in a row that did not beat its best error (the
/// designs that succeed take 3 to 10 simulations in all).
const STALLED_ITERATIONS: usize = 8;

impl Smp {
    /// The same channel with `α_i` (and, where the channel needs it, `ν_i`) chosen so that the
    /// measured dwells in `system` match `request`; `a_0` starts at the first saddle (`β_0`,
    /// the others at the floor), and on a cycle it is the state in which the first saddle takes
    /// over again, so every period is alike. `β`, `ε`, the clamp and the topology are kept, `ν`
    /// is the starting point.
    ///
    /// Found by simulation (see the module documentation), with the noise off when a clamp
    /// floor sets the timing, and with seed 0's noise otherwise. The last saddle of a chain
    /// never hands over: it leads from its entry to the end of the run, so only its entry is
    /// designed. A [`DesignInPieces`] run to its end.
    ///
    /// # Errors
    /// Validation errors; [`Error::UnreachableDwell`] naming the first saddle whose dwell the
    /// system cannot produce within 5 % (too short for the step `dt`, for one);
    /// [`Error::InvalidParameter`] for a network with a graph.
    pub fn designed(&self, request: &DwellRequest, system: &TransformationSystem) -> Result<Smp> {
        DesignInPieces::start(self, request, system)?.finish()
    }
}

/// A design ([`Smp::designed`]) in progress, one simulation of the channel a piece.
///
/// ```
/// use saddlepath::smp::DesignInPieces;
/// use saddlepath::{DwellRequest, Resumable, Smp, TransformationSystem};
///
/// let system = TransformationSystem::default();
/// let smp = Smp::paper(10).unwrap();
/// let mut design = DesignInPieces::start(&smp, &DwellRequest::Auto, &system).unwrap();
/// while !design.advance() {
///     // draw a frame, handle input...
/// }
/// let designed = design.finish().unwrap();
/// assert_eq!(designed, smp.designed(&DwellRequest::Auto, &system).unwrap());
/// ```
#[derive(Debug, Clone)]
pub struct DesignInPieces {
    /// The channel being designed.
    smp: Smp,
    /// Its copy that is simulated (noise off when a clamp floor sets the timing).
    probe: Smp,
    dwells: Vec<f64>,
    dt_secs: f64,
    /// The simulations' system: long enough for every requested dwell plus slack.
    design_system: TransformationSystem,
    designed_saddles: Vec<usize>,
    /// On a graph, the routes to its ends: each simulation runs every one, steered along it.
    routes: Option<Vec<Vec<usize>>>,
    max_alpha: f64,
    /// The saddle furthest from its request in the last simulation, and how far (relative).
    worst: (usize, f64),
    best_error: f64,
    since_best: usize,
    simulations: usize,
    /// `None` while simulating; then how the simulations ended.
    ended: Option<Result<()>>,
}

impl DesignInPieces {
    /// Checks the request and prepares the design (the formulas' starting point); no
    /// simulation runs yet.
    ///
    /// # Errors
    /// As [`Smp::designed`], for what can be told before simulating.
    pub fn start(smp: &Smp, request: &DwellRequest, system: &TransformationSystem) -> Result<Self> {
        smp.validate()?;
        system.validate()?;
        let routes = match &smp.graph {
            Some(graph) if !graph.is_acyclic() => {
                // A route round a cycle has no end to design to (`docs/reference.md` §8.5).
                return Err(Error::InvalidParameter {
                    name: "topology",
                    reason: "dwells are designed for chains, cycles and graphs without a cycle; \
                             set a cyclic graph's alpha per saddle (smp::floor_alpha_estimate)",
                });
            }
            Some(graph) => Some(graph.end_routes(MAX_DESIGN_ROUTES)),
            None => None,
        };
        let k = smp.kernels();
        let dwells = match (request, &routes) {
            // On a graph the time is shared along the longest route, not by every saddle.
            (DwellRequest::Auto, Some(routes)) => {
                let longest = routes.iter().map(Vec::len).max().unwrap_or(1);
                DwellRequest::Uniform(system.duration_secs() / longest as f64)
                    .dwells_s(k, system.duration_secs())?
            }
            _ => request.dwells_s(k, system.duration_secs())?,
        };
        let base = smp;
        let mut smp = base.clone();
        let floor = escape_start(base);
        // Start at the first saddle, the others at the floor (or near the noise without one).
        for (i, a) in smp.a0.iter_mut().enumerate() {
            *a = if i == 0 {
                base.beta[0]
            } else {
                floor.unwrap_or(1e-9)
            };
        }
        for (i, dwell) in dwells.iter().enumerate() {
            smp.alpha[i] = alpha_estimate(&smp, i, *dwell);
        }
        keep_channel_valid(&mut smp);
        let total: f64 = match &routes {
            // A graph's runs pass one route at a time: the longest in time sets their length.
            Some(routes) => routes
                .iter()
                .map(|r| r.iter().map(|&i| dwells[i]).sum::<f64>())
                .fold(0.0, f64::max),
            None => dwells.iter().sum(),
        };
        let periods = if smp.topology == Topology::Cycle {
            2.0
        } else {
            1.0
        };
        let design_steps = math::floor((periods * total * 1.3 + 1.0) / system.dt_secs) + 1.0;
        if !(design_steps.is_finite() && design_steps <= crate::system::MAX_STEPS as f64) {
            return Err(Error::InvalidParameter {
                name: "dwell",
                reason: "the requested dwells need more steps than a run may have",
            });
        }
        let design_system = TransformationSystem {
            steps: design_steps as usize,
            ..*system
        };
        let mut probe = smp.clone();
        if floor.is_some() {
            probe.epsilon.fill(0.0);
        }
        Ok(Self {
            designed_saddles: designed_saddles(&smp),
            routes,
            max_alpha: MAX_ALPHA_DT / system.dt_secs,
            dt_secs: system.dt_secs,
            smp,
            probe,
            dwells,
            design_system,
            worst: (0, f64::INFINITY),
            best_error: f64::INFINITY,
            since_best: 0,
            simulations: 0,
            ended: None,
        })
    }

    /// How many simulations have run.
    #[must_use]
    pub fn simulations(&self) -> usize {
        self.simulations
    }
}

impl Resumable for DesignInPieces {
    type Output = Smp;
    type Error = Error;

    /// About how far the design is, in `[0, 1]`: the designs that succeed take 3 to 10
    /// simulations, so each counts a tenth until the end.
    fn progress(&self) -> f32 {
        if self.ended.is_some() {
            1.0
        } else {
            (self.simulations.min(9) as f32) / 10.0
        }
    }

    /// Runs the next simulation and rescales the `α_i`; `true` once the design has ended
    /// (then [`DesignInPieces::finish`] returns at once).
    fn advance(&mut self) -> bool {
        if self.ended.is_none() {
            self.ended = self.simulate().err().map(Err);
            if self.ended.is_none() && self.stop() {
                self.ended = Some(Ok(()));
            }
        }
        self.ended.is_some()
    }

    /// The designed channel (running what is left first).
    ///
    /// # Errors
    /// As [`Smp::designed`].
    fn finish(mut self) -> Result<Smp> {
        while !self.advance() {}
        if let Some(Err(e)) = self.ended {
            return Err(e);
        }
        let (smp, dwells, max_alpha) = (self.smp, self.dwells, self.max_alpha);
        if self.worst.1 > ACCEPTED_ERROR {
            let (i, requested_s) = (self.worst.0, dwells[self.worst.0]);
            let reason = if smp.alpha[i] >= max_alpha {
                "too short for the integration step: use a smaller dt"
            } else if smp.successors(i).any(|j| smp.alpha[j] > 4.0 * smp.alpha[i]) {
                "much longer than the next saddle's: through the clamp floor, a much faster \
                 next saddle cuts it short (bring neighbouring dwells closer)"
            } else {
                "the channel does not settle on it (try other saddle values nu)"
            };
            return Err(Error::UnreachableDwell {
                saddle: i,
                requested_s,
                reason,
            });
        }
        if let Some(i) = (0..smp.kernels()).find(|&i| smp.alpha[i] > max_alpha) {
            return Err(Error::UnreachableDwell {
                saddle: i,
                requested_s: dwells[i],
                reason: "too short for the integration step: use a smaller dt",
            });
        }
        smp.validate()?;
        Ok(smp)
    }
}

impl DesignInPieces {
    /// One simulation: measures every designed dwell and rescales its `α_i`.
    fn simulate(&mut self) -> Result<()> {
        let (smp, probe, dwells) = (&mut self.smp, &mut self.probe, &self.dwells);
        probe.alpha.clone_from(&smp.alpha);
        probe.nu.clone_from(&smp.nu);
        probe.a0.clone_from(&smp.a0);
        self.simulations += 1;
        let max_alpha = self.max_alpha;
        let unreachable = |e: Error| match e {
            // The cap on α (the step) or on ν left the channel unable to hand over.
            Error::InvalidSaddle { saddle, .. } => Error::UnreachableDwell {
                saddle,
                requested_s: dwells[saddle],
                reason: if smp.alpha.iter().any(|a| *a >= max_alpha) {
                    "too short for the integration step: use a smaller dt"
                } else {
                    "the neighbouring dwells differ too much for a valid channel"
                },
            },
            other => other,
        };
        self.design_system.validate()?;
        let (measured, second_period) = match &self.routes {
            Some(routes) => (
                route_dwells(probe, routes, &self.design_system).map_err(unreachable)?,
                None,
            ),
            None => {
                // The run's states go straight into the measurement, as `Smp::activations`
                // would give them.
                let network = probe.network().map_err(unreachable)?;
                let mut tracker = VisitTracker::new(probe.kernels(), self.dt_secs);
                let mut sink = |_: usize, state: &[f64]| tracker.push(state);
                let rng = &mut seeded(0, Stream::RolloutNoise);
                run_channel(
                    &network,
                    &probe.a0,
                    span(&self.design_system),
                    rng,
                    &mut sink,
                )
                .map_err(unreachable)?;
                let (visits, second_period) = tracker.finish();
                let dwells = visits.iter().map(Visits::complete_dwell_s).collect();
                (dwells, second_period)
            }
        };
        let mut worst = (0, 0.0);
        for &i in &self.designed_saddles {
            // Only a visit that ended in a handover is a whole dwell: a saddle not reached,
            // or still leading at the end of the run, waits for the saddles upstream.
            let Some(dwell) = measured[i] else {
                worst = (i, f64::INFINITY);
                continue;
            };
            let ratio = dwell / dwells[i];
            let error = (ratio - 1.0).abs();
            if error > worst.1 {
                worst = (i, error);
            }
            // The dwell scales as 1/α: rescale by the ratio (bounded per iteration, and
            // within what the step can integrate).
            smp.alpha[i] = (smp.alpha[i] * ratio.clamp(0.5, 2.0)).min(max_alpha);
        }
        if smp.topology == Topology::Cycle
            && let Some(state) = second_period
        {
            smp.a0 = state;
        }
        keep_channel_valid(smp);
        self.worst = worst;
        Ok(())
    }

    /// Whether the simulations should stop: every dwell within the tolerance, the error no
    /// longer falling, or the most simulations run.
    fn stop(&mut self) -> bool {
        if self.worst.1 <= DESIGN_TOLERANCE || self.simulations >= DESIGN_ITERATIONS {
            return true;
        }
        // A design that has stopped getting better will not: say so now, not after every
        // iteration (a channel that never reaches a saddle took 60 long runs to fail).
        if self.worst.1 < self.best_error {
            (self.best_error, self.since_best) = (self.worst.1, 0);
            false
        } else {
            self.since_best += 1;
            self.since_best >= STALLED_ITERATIONS
        }
    }
}

/// The saddles whose dwell a design controls: all of a cycle's, all but a chain's last, all
/// but a graph's ends.
fn designed_saddles(smp: &Smp) -> Vec<usize> {
    (0..smp.kernels())
        .filter(|&i| smp.successors(i).next().is_some())
        .collect()
}

/// Each saddle's whole dwell on a graph, averaged over the runs steered along `routes` that
/// pass it (`None` for a saddle no run handed over from).
fn route_dwells(
    probe: &Smp,
    routes: &[Vec<usize>],
    system: &TransformationSystem,
) -> Result<Vec<Option<f64>>> {
    let k = probe.kernels();
    let (mut sum, mut count) = (vec![0.0; k], vec![0usize; k]);
    for route in routes {
        let decisions = probe.route_decisions(route)?;
        let rng = &mut seeded(0, Stream::RolloutNoise);
        let (activations, _) = probe.activations_deciding(system, rng, &decisions)?;
        let measured = visits(&activations, system.dt_secs);
        for &i in route {
            if let Some(dwell) = measured[i].complete_dwell_s() {
                sum[i] += dwell;
                count[i] += 1;
            }
        }
    }
    Ok((0..k)
        .map(|i| (count[i] > 0).then(|| sum[i] / count[i] as f64))
        .collect())
}

/// Keeps `α_j ≥ α_i/ν_i` for every saddle `i` and its successor `j` (`docs/reference.md`
/// §6.6). Where it fails, the successor's `α_j` and `ν_j` grow by the same factor: that keeps
/// its escape rate `α_j/ν_j`, so its dwell changes only through the (shorter) transition, which
/// the next iteration corrects.
fn keep_channel_valid(smp: &mut Smp) {
    for i in 0..smp.kernels() {
        let next: Vec<usize> = smp.successors(i).collect();
        for j in next {
            let needed = smp.alpha[i] / smp.nu[i];
            if smp.alpha[j] < needed {
                let factor = (needed / smp.alpha[j] * (1.0 + 1e-9)).min(MAX_NU / smp.nu[j]);
                smp.alpha[j] *= factor;
                smp.nu[j] *= factor;
            }
        }
    }
}
