//! Dwell times: how long each saddle leads, predicted, measured and designed
//! (`docs/reference.md` §6).
//!
//! The *dwell* of saddle `i` is the time during which `a_i` is the largest activation; it
//! *enters* when it first becomes the largest. Measured dwells come from a run's activations,
//! with each handover placed between two steps where the two activations cross (linear
//! interpolation), so they are not rounded to whole steps.
//!
//! Predictions (`docs/reference.md` §6.2, §6.3), with the unstable eigenvalue `λ_u = α_i/ν_i`,
//! the stable one `λ_s = α_i`, the neighbourhood `δ = κ β` (`κ = 0.1`) and the transition
//! `T_t = 2 ln(1/κ − 1)/α_i`:
//! - with a clamp floor `a_min > 0` (the script's 0.0005): the successor starts each escape at
//!   the floor, so `T = ln(δ/a_min)/λ_u + T_t`. At the paper's parameters this is 1.075 s against
//!   about 1.10 s measured (2 % off); it drifts further from the truth as `ν` grows (about 11 %
//!   at `ν = 2`) and at large `α dt`, where the Euler steps are coarse;
//! - without a floor, the noise sets the escape (Stone and Holmes):
//!   `T = (1/(2λ_u)) [ln(4λ_u) − ln(1 + λ_u/λ_s) + γ_E + 2 ln(δ/ε)] + T_t`, 2.86 s at the paper's
//!   parameters; a run scatters around it from saddle to saddle and seed to seed.
//!
//! Neither formula is used as the answer. [`Smp::designed`] (`super::design`) starts from them and then solves for
//! the `α_i` whose *measured* dwells match the request, by simulating the channel with the
//! system's own step: at fixed `ν` the dwell scales as `1/α` (both terms above do), so each
//! iteration rescales every `α_i` by its measured-over-requested ratio until all agree.

use alloc::vec;
use alloc::vec::Vec;

use super::Smp;
use crate::activations::{Activations, largest};
use crate::error::Result;
use crate::math;
use crate::noise::{Stream, seeded};
use crate::system::TransformationSystem;

/// `κ`: the saddle's neighbourhood as a fraction of `β` (SHCTools' `δ = 0.1 β`).
pub const NEIGHBOURHOOD: f64 = 0.1;

/// The Euler-Mascheroni constant `γ_E`.
const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;

/// The dwell times asked of a channel.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum DwellRequest {
    /// The `K` saddles fill the system's duration: every dwell is `duration / K`.
    Auto,
    /// Every saddle dwells this long (seconds).
    Uniform(f64),
    /// Saddle `i` dwells `dwells[i]` seconds (`K` values).
    PerSaddle(Vec<f64>),
}

impl DwellRequest {
    /// The requested dwell of every saddle, in seconds.
    ///
    /// # Errors
    /// [`crate::error::Error::InvalidParameter`] for a dwell that is not finite and positive, or
    /// [`crate::error::Error::SizeMismatch`] when a per-saddle list is not `K` long.
    pub fn dwells_s(&self, kernels: usize, duration_s: f64) -> Result<Vec<f64>> {
        let dwells = match self {
            Self::Auto => vec![duration_s / kernels.max(1) as f64; kernels],
            Self::Uniform(t) => vec![*t; kernels],
            Self::PerSaddle(list) => {
                crate::error::ensure_len("dwell times (one per saddle)", kernels, list.len())?;
                list.clone()
            }
        };
        for t in &dwells {
            crate::error::ensure_positive("dwell", *t)?;
        }
        Ok(dwells)
    }
}

/// One saddle's timing: its parameters, predicted and measured dwell, and when it enters.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SaddleTiming {
    /// The saddle, 0-based.
    pub index: usize,
    /// `α_i`.
    pub alpha: f64,
    /// `β_i`.
    pub beta: f64,
    /// `ν_i`.
    pub nu: f64,
    /// When it first has the largest activation (s); `None` if it never does.
    pub enter_s: Option<f64>,
    /// The dwell the formulas predict (s). For the last saddle of a chain (a sink, it never
    /// hands over) the time from its predicted entry to the end of the run.
    pub predicted_s: f64,
    /// The measured dwell (s), averaged over its visits; 0 when it is never the largest.
    pub measured_s: f64,
}

/// Every saddle's timing in one run.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Timing {
    /// The run's duration (s).
    pub duration_s: f64,
    /// One entry per saddle, in order.
    pub saddles: Vec<SaddleTiming>,
}

impl Timing {
    /// The saddles that never have the largest activation.
    pub fn never_active(&self) -> impl Iterator<Item = usize> + '_ {
        self.saddles
            .iter()
            .filter(|s| s.enter_s.is_none())
            .map(|s| s.index)
    }
}

/// Each saddle's entry time (its first time as the largest activation, `None` if never) and its
/// dwell: the mean of its visits that ended in a handover, or, if none did, the time it leads
/// until the end of the run (the sink at the end of a chain). Sample `k` is the state at
/// `(k + 1) dt`; the state before the first sample leads from time 0.
#[must_use]
pub fn measure_dwells(activations: &Activations, dt_secs: f64) -> Vec<(Option<f64>, f64)> {
    visits(activations, dt_secs)
        .into_iter()
        .map(|v| (v.enter_s, v.complete_dwell_s().unwrap_or(v.open)))
        .collect()
}

/// One saddle's visits in a run.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct Visits {
    /// When it first leads.
    pub(super) enter_s: Option<f64>,
    /// Visits that ended in a handover, and their total time.
    complete: usize,
    complete_s: f64,
    /// The time of a visit still going at the end of the run (0 if none).
    open: f64,
}

impl Visits {
    /// The mean dwell of the visits that ended in a handover.
    pub(super) fn complete_dwell_s(&self) -> Option<f64> {
        (self.complete > 0).then(|| self.complete_s / self.complete as f64)
    }
}

/// The visits of every saddle, handovers placed where the two activations cross.
pub(super) fn visits(activations: &Activations, dt_secs: f64) -> Vec<Visits> {
    let k = activations.kernels();
    let mut tracker = VisitTracker::new(k, dt_secs);
    let mut state = vec![0.0; k];
    for step in 0..activations.steps() {
        for (i, v) in state.iter_mut().enumerate() {
            *v = activations.at(step, i);
        }
        tracker.push(&state);
    }
    tracker.finish().0
}

/// [`visits`] of a run taken a state at a time, as the channel makes them (no `K × N`
/// activations stored, and each state read in order), and on a cycle the first state in which
/// the first saddle leads again after the last one has (the start of the second period).
#[derive(Debug, Clone)]
pub(super) struct VisitTracker {
    out: Vec<Visits>,
    dt_secs: f64,
    /// The states seen so far; the last one.
    steps: usize,
    previous: Vec<f64>,
    leader: usize,
    since: f64,
    seen_last: bool,
    second_period: Option<Vec<f64>>,
}

impl VisitTracker {
    /// A tracker for `kernels` saddles sampled every `dt_secs`.
    pub(super) fn new(kernels: usize, dt_secs: f64) -> Self {
        Self {
            out: vec![Visits::default(); kernels],
            dt_secs,
            steps: 0,
            previous: vec![0.0; kernels],
            leader: 0,
            since: 0.0,
            seen_last: false,
            second_period: None,
        }
    }

    /// The next sample's state (`K` values).
    pub(super) fn push(&mut self, state: &[f64]) {
        let k = self.out.len();
        if k == 0 || state.len() != k {
            return;
        }
        let next = largest(state.iter().copied());
        if self.steps == 0 {
            self.leader = next;
            self.out[next].enter_s = Some(0.0);
        } else if next != self.leader {
            let leader = self.leader;
            // The two cross between samples `step − 1` and `step` (times `step dt`,
            // `(step + 1) dt`).
            let before = self.previous[leader] - self.previous[next];
            let after = state[leader] - state[next];
            let fraction = if before - after > 0.0 {
                (before / (before - after)).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let crossing = (self.steps as f64 + fraction) * self.dt_secs;
            self.out[leader].complete += 1;
            self.out[leader].complete_s += crossing - self.since;
            self.since = crossing;
            self.leader = next;
            self.out[next].enter_s.get_or_insert(crossing);
        }
        if k >= 2 && self.second_period.is_none() {
            if next == k - 1 {
                self.seen_last = true;
            } else if self.seen_last && next == 0 {
                // A run from this state starts as saddle 0 takes over.
                self.second_period = Some(state.to_vec());
            }
        }
        self.previous.copy_from_slice(state);
        self.steps += 1;
    }

    /// Every saddle's visits, and the second period's first state if every saddle led and
    /// the run got there.
    pub(super) fn finish(mut self) -> (Vec<Visits>, Option<Vec<f64>>) {
        if self.steps > 0 {
            let leader = self.leader;
            self.out[leader].open = self.steps as f64 * self.dt_secs - self.since;
        }
        let all_led = self.out.iter().all(|v| v.enter_s.is_some());
        (self.out, self.second_period.filter(|_| all_led))
    }
}

/// Where the successor of a saddle starts its escape: the clamp floor, or (without one) the
/// noise's scale.
pub(super) fn escape_start(smp: &Smp) -> Option<f64> {
    match smp.clamp {
        Some(c) if c.lower > 0.0 => Some(c.lower),
        _ => None,
    }
}

/// The predicted dwell of saddle `i` (`docs/reference.md` §6.2, §6.3), or `None` for a saddle
/// without a successor (the last of a chain) and when nothing would ever move it (no floor and
/// no noise).
#[must_use]
pub fn predicted_dwell_s(smp: &Smp, i: usize) -> Option<f64> {
    // On a branch, the first successor (the rivals' parameters are usually alike).
    let next = smp.successors(i).next()?;
    let (alpha, nu) = (smp.alpha[i], smp.nu[i]);
    let unstable = alpha / nu;
    let neighbourhood = NEIGHBOURHOOD * smp.beta[next];
    let transition = 2.0 * math::ln(1.0 / NEIGHBOURHOOD - 1.0) / alpha;
    let escape = match escape_start(smp) {
        Some(floor) => {
            // The first saddle's successor starts from `a_0`, the others' from the floor.
            let start = if i == 0 {
                smp.a0[next].max(floor)
            } else {
                floor
            };
            math::ln(neighbourhood / start).max(0.0) / unstable
        }
        None => {
            let epsilon = smp.epsilon[next];
            if epsilon <= 0.0 {
                return None;
            }
            let bracket = math::ln(4.0 * unstable) - math::ln(1.0 + unstable / alpha)
                + EULER_GAMMA
                + 2.0 * math::ln(neighbourhood / epsilon);
            (bracket / (2.0 * unstable)).max(0.0)
        }
    };
    // The first saddle has no handover into it: half a transition less.
    let transition = if i == 0 { transition / 2.0 } else { transition };
    Some(escape + transition)
}

/// The floor estimate of §6.3 inverted (`docs/reference.md`): the `α` that gives a saddle with
/// saddle value `nu`, whose successor has magnitude `beta`, a dwell of about `dwell_s` when the
/// clamp's floor is `floor`, `α ≈ [ν ln(κβ/a_min) + 2 ln(1/κ − 1)]/T`. An estimate (about 2 %
/// off at ν = 1.2), for a network's saddles set by hand; `Smp::designed` designs chains by
/// simulation. Not finite for a `dwell_s` or `floor` that is not positive.
#[must_use]
pub fn floor_alpha_estimate(nu: f64, beta: f64, floor: f64, dwell_s: f64) -> f64 {
    (nu * math::ln(NEIGHBOURHOOD * beta / floor) + 2.0 * math::ln(1.0 / NEIGHBOURHOOD - 1.0))
        / dwell_s
}

/// The `α` whose predicted dwell is `dwell_s` at fixed `ν`, `β` (the formulas inverted; the
/// design's starting point).
pub(super) fn alpha_estimate(smp: &Smp, i: usize, dwell_s: f64) -> f64 {
    let mut trial = smp.clone();
    // The dwell falls as α grows: bisect on ln α.
    let (mut low, mut high) = (math::ln(1e-3), math::ln(1e5));
    for _ in 0..80 {
        let mid = 0.5 * (low + high);
        trial.alpha[i] = math::exp(mid);
        match predicted_dwell_s(&trial, i) {
            Some(t) if t > dwell_s => low = mid,
            Some(_) => high = mid,
            None => return smp.alpha[i],
        }
    }
    math::exp(0.5 * (low + high))
}

impl Smp {
    /// Per-saddle parameters, predicted and measured dwells and entry times of a run in
    /// `system`, its noise from `seed`'s rollout stream.
    ///
    /// # Errors
    /// As [`Smp::activations`].
    pub fn timing(&self, system: &TransformationSystem, seed: u64) -> Result<Timing> {
        let activations = self.activations(system, &mut seeded(seed, Stream::RolloutNoise))?;
        Ok(self.timing_of(&activations, system))
    }

    /// [`Smp::timing`] for activations already computed in `system`.
    #[must_use]
    pub fn timing_of(&self, activations: &Activations, system: &TransformationSystem) -> Timing {
        let duration_s = system.duration_secs();
        let measured = measure_dwells(activations, system.dt_secs);
        let mut predicted_enter = 0.0;
        let saddles = (0..self.kernels())
            .map(|i| {
                let predicted_s = predicted_dwell_s(self, i)
                    .unwrap_or_else(|| (duration_s - predicted_enter).max(0.0));
                predicted_enter += predicted_s;
                let (enter_s, measured_s) = measured.get(i).copied().unwrap_or((None, 0.0));
                SaddleTiming {
                    index: i,
                    alpha: self.alpha[i],
                    beta: self.beta[i],
                    nu: self.nu[i],
                    enter_s,
                    predicted_s,
                    measured_s,
                }
            })
            .collect();
        Timing {
            duration_s,
            saddles,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_channel_s_predictions_are_the_known_anchors() {
        let smp = Smp::paper(10).expect("valid");
        let floor = predicted_dwell_s(&smp, 3).expect("has a successor");
        assert!((floor - 1.075).abs() < 0.005, "floor estimate {floor}");
        let mut free = smp.clone();
        free.clamp = None;
        let noise = predicted_dwell_s(&free, 3).expect("has a successor");
        assert!((noise - 2.86).abs() < 0.01, "Stone-Holmes estimate {noise}");
        assert_eq!(
            predicted_dwell_s(&smp, 9),
            None,
            "the chain's last saddle is a sink"
        );
    }

    #[test]
    fn the_tracker_places_handovers_where_the_activations_cross() {
        // Three saddles leading in turn, 0 -> 1 -> 2 -> 0, sampled every 0.1 s (sample k at
        // (k + 1) dt): saddle 0 falls 1, 0.7, 0.4 while saddle 1 rises 0, 0.3, 0.6, so their
        // difference goes 0.4 -> -0.2 between samples 1 and 2: they cross two thirds of the way
        // from t = 0.2 s to 0.3 s.
        let states = [
            [1.0, 0.0, 0.0],
            [0.7, 0.3, 0.0],
            [0.4, 0.6, 0.0],
            [0.1, 0.5, 0.2],
            [0.0, 0.2, 0.9],
            [0.6, 0.0, 0.1],
            [0.9, 0.0, 0.0],
        ];
        let mut tracker = VisitTracker::new(3, 0.1);
        for s in &states {
            tracker.push(s);
        }
        let (tracked, second_period) = tracker.finish();
        let first = (2.0 + 2.0 / 3.0) * 0.1;
        assert!((tracked[1].enter_s.expect("leads") - first).abs() < 1e-12);
        assert_eq!(tracked[0].enter_s, Some(0.0));
        assert_eq!(
            (
                tracked[0].complete,
                tracked[1].complete,
                tracked[2].complete
            ),
            (1, 1, 1)
        );
        assert!((tracked[0].complete_s - first).abs() < 1e-12);
        // Saddle 0 leads again from sample 5 on, after the last saddle led: the second period
        // starts in that state; the visit still going at the end is open.
        assert_eq!(second_period, Some(states[5].to_vec()));
        assert!(tracked[0].open > 0.0 && tracked[0].open < 0.2);
        // The same states stored as activations give the same visits.
        let kernel_major = (0..3)
            .flat_map(|i| states.iter().map(move |s| s[i]))
            .collect();
        let act = Activations::from_kernel_major(3, states.len(), kernel_major).expect("valid");
        let stored = visits(&act, 0.1);
        assert_eq!(stored, tracked);
    }

    #[test]
    fn measured_dwells_of_the_paper_channel_are_its_handovers() {
        let system = TransformationSystem::default();
        let smp = Smp::paper(10).expect("valid");
        let timing = smp.timing(&system, 1).expect("runs");
        // Handovers at steps 27, 137, 246, … (1-based, `docs/reference.md` §4.3): about 1.10 s.
        for s in &timing.saddles[1..9] {
            assert!(
                (s.measured_s - 1.10).abs() < 0.02,
                "saddle {}: {}",
                s.index,
                s.measured_s
            );
        }
        let enter = timing.saddles[1].enter_s.expect("saddle 1 leads");
        assert!((enter - 0.265).abs() < 0.01, "saddle 1 enters at {enter}");
        let sum: f64 = timing.saddles.iter().map(|s| s.measured_s).sum();
        assert!(
            (sum - 10.0).abs() < 1e-9,
            "the dwells partition the run: {sum}"
        );
    }
}
