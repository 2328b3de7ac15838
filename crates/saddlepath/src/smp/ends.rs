//! Where a network's routes end, and each end's own goal (`docs/reference.md` §8.3).
//!
//! Eq. (1) with eq. (5) puts saddle `i`'s handle at `h_i = g + w_i/(α_y β_y)`: the weights
//! are offsets from the goal. In a network every end (a saddle with no successor) has a goal
//! of its own, and the saddles whose every walk leads to that end (its *arm*) are offsets from
//! it: moving the end's goal by `Δ` moves its arm's handles by `Δ`, and nothing else. The goal
//! `g` the transformation system is rolled out with stays the network's one (the routes share
//! it where the activations' sum dips, before a decision as after), so moving an end is adding
//! `α_y β_y Δ` to its arm's weights ([`Smp::retarget_end`]). A route's run ends near, not at,
//! its last handle; for fixed activations the rollout is affine in the weights, so
//! [`Smp::place_end`] finds the `Δ` that puts the run's end exactly at a point.

use alloc::vec;
use alloc::vec::Vec;

use super::Smp;
use crate::activations::Activations;
use crate::error::{Error, Result, ensure_finite, ensure_len};
use crate::rollout::{Task, rollout};
use crate::system::TransformationSystem;
use crate::weights::Weights;

impl Smp {
    /// The saddles with no successor, where a route can end (the last saddle of a chain; none
    /// in a cycle).
    #[must_use]
    pub fn ends(&self) -> Vec<usize> {
        (0..self.kernels())
            .filter(|&i| self.successors(i).next().is_none())
            .collect()
    }

    /// `end`'s arm: the saddles from which `end` is the only end a walk can reach, `end` itself
    /// among them, in saddle order. For a chain it is every saddle; on a Y, one arm's saddles.
    ///
    /// # Errors
    /// [`Error::InvalidSaddle`] when `end` is not an end (it has a successor, or is `≥ K`).
    pub fn arm(&self, end: usize) -> Result<Vec<usize>> {
        if end >= self.kernels() {
            return Err(Error::InvalidSaddle {
                saddle: end,
                reason: "the network has no such saddle",
            });
        }
        let ends = self.ends();
        if !ends.contains(&end) {
            return Err(Error::InvalidSaddle {
                saddle: end,
                reason: "not an end of the network (it hands over to another saddle)",
            });
        }
        let k = self.kernels();
        // For each saddle, whether it reaches `end`, and whether it reaches another end.
        let reaching = |to: usize| {
            let mut seen = vec![false; k];
            let mut stack = vec![to];
            seen[to] = true;
            while let Some(j) = stack.pop() {
                for (i, seen_i) in seen.iter_mut().enumerate() {
                    if !*seen_i && self.hands_over(i, j) {
                        *seen_i = true;
                        stack.push(i);
                    }
                }
            }
            seen
        };
        let mine = reaching(end);
        let mut other = vec![false; k];
        for &e in ends.iter().filter(|&&e| e != end) {
            for (o, r) in other.iter_mut().zip(reaching(e)) {
                *o |= r;
            }
        }
        Ok((0..k).filter(|&i| mine[i] && !other[i]).collect())
    }

    /// The weights that move end `end`'s goal by `delta` (one value per dimension): `α_y β_y Δ`
    /// added to the weights of its [`Smp::arm`], the rest unchanged. Rolled out with the same
    /// goal, the arm's part of every route through `end` moves by about `Δ` and arrives `Δ`
    /// further; the routes that do not pass the arm are unchanged but for its saddles' activity
    /// at the clamp's floor.
    ///
    /// # Errors
    /// As [`Smp::arm`]; [`Error::SizeMismatch`] for `delta` or `weights` of the wrong size;
    /// [`Error::InvalidParameter`] for a `delta` that is not finite. Nothing is changed then.
    pub fn retarget_end(
        &self,
        system: &TransformationSystem,
        weights: &Weights,
        end: usize,
        delta: &[f64],
    ) -> Result<Weights> {
        ensure_len("weights per dimension", self.kernels(), weights.kernels())?;
        ensure_len("goal dimensions", weights.dimensions(), delta.len())?;
        ensure_finite("goal change", delta)?;
        shift_arm(system, weights, &self.arm(end)?, delta)
    }

    /// The weights whose rollout with `activations` and `task` ends at `point`: end `end`'s
    /// arm moved ([`Smp::retarget_end`]) by the `Δ` that puts it there. The run is affine in
    /// the weights, so one trial run with `Δ = 1` gives each dimension's gain `m` (how far the
    /// end follows its arm) and `Δ = (point − end)/m` is exact up to rounding.
    ///
    /// # Errors
    /// As [`Smp::retarget_end`] and [`rollout`]; [`Error::InvalidParameter`] named
    /// "activations" when the run does not end on the arm (its end follows the arm by less
    /// than half: the activations are another route's, or the run stops before the arm leads).
    pub fn place_end(
        &self,
        system: &TransformationSystem,
        activations: &Activations,
        weights: &Weights,
        task: &Task,
        end: usize,
        point: &[f64],
    ) -> Result<Weights> {
        ensure_len("weights per dimension", self.kernels(), weights.kernels())?;
        ensure_len("goal dimensions", weights.dimensions(), point.len())?;
        ensure_finite("end goal", point)?;
        let arm = self.arm(end)?;
        let now = rollout(system, activations, weights, task)?.end();
        let trial = shift_arm(system, weights, &arm, &vec![1.0; point.len()])?;
        let shifted = rollout(system, activations, &trial, task)?.end();
        let mut delta = Vec::with_capacity(point.len());
        for d in 0..point.len() {
            let gain = shifted[d] - now[d];
            if gain.is_nan() || gain < 0.5 {
                return Err(Error::InvalidParameter {
                    name: "activations",
                    reason: "the run does not end on this end's arm (take the activations of a \
                             run along a route to it)",
                });
            }
            delta.push((point[d] - now[d]) / gain);
        }
        shift_arm(system, weights, &arm, &delta)
    }
}

/// `weights` with `α_y β_y delta` added to the saddles of `arm` (a handle moved by `delta`).
fn shift_arm(
    system: &TransformationSystem,
    weights: &Weights,
    arm: &[usize],
    delta: &[f64],
) -> Result<Weights> {
    let c = system.alpha_y * system.beta_y;
    let mut moved = weights.clone();
    for (d, shift) in delta.iter().enumerate() {
        for &i in arm {
            moved.set(d, i, weights.get(d, i) + c * shift)?;
        }
    }
    Ok(moved)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::smp::Graph;

    /// A Y: `0 → 1 → 2`, then `2 → 3 → 4` and `2 → 5 → 6`.
    fn y() -> Smp {
        let mut smp = Smp::paper(7).expect("valid");
        smp.graph =
            Some(Graph::new(7, vec![(0, 1), (1, 2), (2, 3), (3, 4), (2, 5), (5, 6)]).expect("a Y"));
        smp
    }

    #[test]
    fn a_ys_ends_have_their_own_arms_and_the_stem_is_shared() {
        let smp = y();
        assert_eq!(smp.ends(), vec![4, 6]);
        assert_eq!(smp.arm(4).expect("an end"), vec![3, 4]);
        assert_eq!(smp.arm(6).expect("an end"), vec![5, 6]);
        assert!(matches!(
            smp.arm(2),
            Err(Error::InvalidSaddle { saddle: 2, .. })
        ));
        assert!(smp.arm(7).is_err(), "beyond K");
    }

    #[test]
    fn a_chains_arm_is_every_saddle_and_a_cycle_has_no_end() {
        let chain = Smp::paper(4).expect("valid");
        assert_eq!(chain.ends(), vec![3]);
        assert_eq!(chain.arm(3).expect("the end"), vec![0, 1, 2, 3]);
        let mut merge = Smp::paper(4).expect("valid");
        merge.graph = Some(Graph::new(4, vec![(0, 1), (0, 2), (1, 3), (2, 3)]).expect("valid"));
        assert_eq!(merge.arm(3).expect("the end"), vec![0, 1, 2, 3]);
        let mut cycle = Smp::paper(4).expect("valid");
        cycle.topology = crate::smp::Topology::Cycle;
        assert!(cycle.ends().is_empty());
    }

    #[test]
    fn retargeting_an_end_shifts_only_its_arm_and_refuses_bad_input() {
        let smp = y();
        let system = TransformationSystem::default();
        let weights = Weights::zeros(2, 7).expect("valid");
        let moved = smp
            .retarget_end(&system, &weights, 6, &[0.0, -2.0])
            .expect("moves");
        let c = system.alpha_y * system.beta_y;
        for i in 0..7 {
            let expected = if i >= 5 { -2.0 * c } else { 0.0 };
            assert_eq!(
                (moved.get(0, i), moved.get(1, i)),
                (0.0, expected),
                "saddle {i}"
            );
        }
        assert!(smp.retarget_end(&system, &weights, 6, &[1.0]).is_err());
        assert!(
            smp.retarget_end(&system, &weights, 6, &[f64::NAN, 0.0])
                .is_err()
        );
        assert!(smp.retarget_end(&system, &weights, 3, &[0.0, 0.0]).is_err());
    }
}
