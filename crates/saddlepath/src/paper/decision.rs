//! The authors' decision experiment (`docs/reference.md` §8.4): a cycle with a branch and a
//! merge, `0 → {1, 2} → 3 → 0` (α = β = ν = 1, so the hand-over entries are 0 and the rest 2;
//! `dt = 0.1`, `ε = 1e-3`, 199 steps, the clamp `[0.0005, 1]`), where a small bias given to
//! saddle 1 or 2 decides which one the state goes to. The match-rate table runs every cell of
//! the experiment's grid (biases × thresholds × durations) for both successors.
//!
//! Two modes: [`DecisionMode::Script`] computes as the script does (its threshold on the
//! successors, its bias given at the first step and at the crossing only, and its 0.8
//! neighbourhood match); [`DecisionMode::Intended`] gives the input the experiment describes
//! (threshold on the branch saddle, bias held for the duration, the route judged by which
//! successor becomes the largest activation after the branch).

use alloc::vec;
use alloc::vec::Vec;

use crate::error::{Error, Result};
use crate::kernels::smp::Channel;
use crate::noise::{SeededRng, Stream, seeded};
use crate::smp::{Clamp, Decision, Graph, Smp};
use crate::system::TransformationSystem;

/// The experiment's biases: the increment added to the favoured saddle's activation in a step
/// it is given (eq. 6's input `u = b / dt`).
pub const BIASES: [f64; 5] = [1e-5, 1e-4, 1e-3, 1e-2, 1e-1];
/// The experiment's thresholds.
pub const THRESHOLDS: [f64; 9] = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9];
/// The experiment's durations, in steps.
pub const DURATIONS: [usize; 6] = [1, 10, 20, 30, 40, 50];
/// The experiment's trials per successor and cell.
pub const TRIALS: usize = 50;
/// Its step (s).
pub const DT: f64 = 0.1;
/// Its steps (`Nt − 1`).
pub const STEPS: usize = 199;
/// Its noise magnitude.
pub const EPSILON: f64 = 1e-3;
/// Its decision neighbourhood: the script counts a match when the favoured saddle reaches it.
pub const NEIGHBOURHOOD: f64 = 0.8;

/// How the experiment is run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum DecisionMode {
    /// As the script computes: `a_0 = [0, 0.1, 0.1, 0]`, the threshold on saddles 1 and 2 (its
    /// `find(x0)`), the bias given at the first step (its `i == any(dur)`) and at the step the
    /// threshold is crossed, a match when the favoured saddle ever reaches 0.8.
    Script,
    /// As the experiment intends: the state arriving at the branch saddle (`a_0 = [0.1, 0.0005,
    /// 0.0005, 0.0005]`), the threshold on it, the bias held for the duration, a match when the
    /// favoured successor is the first of the two to become the largest activation.
    Intended,
}

/// The match counts of every cell: `matches[(duration × biases + bias) × thresholds +
/// threshold]`, each out of `2 × trials` (both successors).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DecisionTable {
    /// The mode run.
    pub mode: DecisionMode,
    /// Trials per successor and cell.
    pub trials: usize,
    /// The seed of the noise.
    pub seed: u64,
    /// [`BIASES`].
    pub biases: Vec<f64>,
    /// [`THRESHOLDS`].
    pub thresholds: Vec<f64>,
    /// [`DURATIONS`].
    pub durations: Vec<usize>,
    /// The counts (layout above).
    pub matches: Vec<usize>,
}

impl DecisionTable {
    /// The count of one cell (indices into the grid), out of `2 × trials`.
    #[must_use]
    pub fn count(&self, duration: usize, bias: usize, threshold: usize) -> usize {
        let index = (duration * self.biases.len() + bias) * self.thresholds.len() + threshold;
        self.matches.get(index).copied().unwrap_or(0)
    }
}

/// The experiment's network: `0 → {1, 2} → 3 → 0`, α = β = ν = 1, ε = 1e-3, the script's clamp.
///
/// # Errors
/// None in practice (the parameters are fixed and valid).
pub fn network(mode: DecisionMode) -> Result<Smp> {
    let mut smp = Smp::uniform(4, 1.0, 1.0, 1.0, EPSILON)?;
    smp.graph = Some(Graph::new(4, vec![(0, 1), (0, 2), (1, 3), (2, 3), (3, 0)])?);
    smp.clamp = Some(Clamp::default());
    smp.a0 = match mode {
        DecisionMode::Script => vec![0.0, 0.1, 0.1, 0.0],
        DecisionMode::Intended => vec![0.1, 0.0005, 0.0005, 0.0005],
    };
    smp.validate()?;
    Ok(smp)
}

/// The experiment's system: only its step and number of steps matter to the channel.
fn system() -> TransformationSystem {
    TransformationSystem {
        dt_secs: DT,
        steps: STEPS,
        ..TransformationSystem::default()
    }
}

/// Runs the experiment over the whole grid: `trials` trials per successor and cell, the noise
/// drawn from `seed` in a fixed order (cell by cell as the script loops: duration, bias,
/// threshold, successor, trial).
///
/// # Errors
/// [`Error::InvalidParameter`] for no trials; [`Error::Diverged`] (not seen in practice).
pub fn run(mode: DecisionMode, trials: usize, seed: u64) -> Result<DecisionTable> {
    if trials == 0 {
        return Err(Error::InvalidParameter {
            name: "trials",
            reason: "must be at least 1",
        });
    }
    let smp = network(mode)?;
    let mut rng = seeded(seed, Stream::RolloutNoise);
    let mut matches = Vec::with_capacity(DURATIONS.len() * BIASES.len() * THRESHOLDS.len());
    for &duration in &DURATIONS {
        for &bias in &BIASES {
            for &threshold in &THRESHOLDS {
                let mut count = 0;
                for favoured in [1, 2] {
                    for _ in 0..trials {
                        let cell = Cell {
                            favoured,
                            bias,
                            threshold,
                            duration,
                        };
                        let matched = match mode {
                            DecisionMode::Script => script_trial(&smp, cell, &mut rng)?,
                            DecisionMode::Intended => intended_trial(&smp, cell, &mut rng)?,
                        };
                        count += usize::from(matched);
                    }
                }
                matches.push(count);
            }
        }
    }
    Ok(DecisionTable {
        mode,
        trials,
        seed,
        biases: BIASES.to_vec(),
        thresholds: THRESHOLDS.to_vec(),
        durations: DURATIONS.to_vec(),
        matches,
    })
}

/// One trial's settings.
#[derive(Debug, Clone, Copy)]
struct Cell {
    /// The successor the bias favours (1 or 2).
    favoured: usize,
    /// The increment a step.
    bias: f64,
    threshold: f64,
    duration: usize,
}

/// One trial as the script computes it; whether the favoured saddle reached the neighbourhood.
fn script_trial(smp: &Smp, cell: Cell, rng: &mut SeededRng) -> Result<bool> {
    let network = smp.network()?;
    let mut channel = Channel::new(&network, &smp.a0, rng);
    let mut crossed = false;
    let mut reached = smp.a0[cell.favoured] >= NEIGHBOURHOOD;
    // The script adds the bias to the step's increment: the input `b / dt`, times `dt`.
    let input = cell.bias / DT;
    for step in 0..STEPS {
        let a = channel.state();
        let mut given = 0.0;
        // `any(x(i, find(x0)) >= act)`: the threshold on saddles 1 and 2, once.
        if !crossed && (a[1] >= cell.threshold || a[2] >= cell.threshold) {
            crossed = true;
            given += input;
        }
        // `i == any(dur)` is `i == 1`: the first step, in every trial (`dur` is left from the
        // trial before, or set at this very step in the first).
        if step == 0 {
            given += input;
        }
        if given == 0.0 {
            channel.step(&network, DT, step)?;
        } else {
            let mut u = [0.0; 4];
            u[cell.favoured] = given;
            channel.step_driven(&network, DT, step, &u)?;
        }
        reached |= channel.state()[cell.favoured] >= NEIGHBOURHOOD;
    }
    Ok(reached)
}

/// One trial with the intended input: whether the favoured successor led first.
fn intended_trial(smp: &Smp, cell: Cell, rng: &mut SeededRng) -> Result<bool> {
    let decision = Decision {
        saddle: cell.favoured,
        threshold: cell.threshold,
        steps: Some(cell.duration),
        bias: cell.bias / DT,
    };
    let (_, route) = smp.activations_deciding(&system(), rng, &[decision])?;
    let first_successor = route.saddles.iter().find(|s| **s == 1 || **s == 2);
    Ok(first_successor == Some(&cell.favoured))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_trials_is_an_error() {
        assert!(run(DecisionMode::Script, 0, 1).is_err());
    }

    #[test]
    fn the_network_is_the_scripts() {
        let smp = network(DecisionMode::Script).expect("valid");
        let rho = crate::smp::model::rho(&smp);
        // Rivals 1 and 2 inhibit each other strongly; 0 hands over to both weakly.
        assert_eq!((rho[4 + 2], rho[2 * 4 + 1]), (2.0, 2.0));
        assert_eq!((rho[4], rho[2 * 4]), (0.0, 0.0));
        assert_eq!(rho[3 * 4 + 1], 0.0, "1 hands over to 3");
    }
}
