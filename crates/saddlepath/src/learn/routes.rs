//! Learning a branching SMP from several demonstrations, one per route, in one least-squares
//! problem (`docs/reference.md` §8.3): each demonstration's rows are [`super::rollout_fit`]'s,
//! with the channel steered along its route ([`Smp::route_decisions`]) and its own task (so each
//! branch end has its own goal); the rows are stacked, so a saddle shared by several routes is
//! fitted to every demonstration that passes it.
//!
//! What the routes share is not the weights but the points the saddles pull toward: eq. (1)
//! with eq. (5) is `τ ÿ = α_y β_y (Σ_i a_i h_i − y) − α_y ẏ + α_y β_y g (1 − Σ_i a_i)` for the
//! handles `h_i = g + w_i/(α_y β_y)`, which do not depend on the goal where one saddle leads
//! (`Σ a_i ≈ 1`). So the unknowns are `q = w + α_y β_y g` (the same for every route), and
//! route `r`'s weights are `q − α_y β_y g_r`. With one route this is `rollout_fit` itself.

use alloc::vec::Vec;

use nalgebra::DMatrix;

use super::{Learned, rollout_fit_problem, solve};
use crate::activations::Activations;
use crate::error::{Error, Result, ensure_len};
use crate::noise::{Stream, seeded};
use crate::rollout::Task;
use crate::smp::{Route, Smp};
use crate::system::TransformationSystem;
use crate::trajectory::Trajectory;
use crate::weights::Weights;

/// One demonstration and the route it shows.
#[derive(Debug, Clone, Copy)]
pub struct RouteDemo<'a> {
    /// The saddles it passes, from saddle 0 along the network's edges.
    pub route: &'a [usize],
    /// The demonstrated path (its goal is this route's end).
    pub trajectory: &'a Trajectory,
    /// Where the movement starts and its goal.
    pub task: &'a Task,
}

/// Weights learned from several routes, and the channel's run for each.
#[derive(Debug, Clone, PartialEq)]
pub struct RoutesLearned {
    /// The shared unknowns `q = w + α_y β_y g` (`D × K`, see the module documentation), the
    /// residual of the one least-squares problem and its rank.
    pub learned: Learned,
    /// Each demonstration's weights, `q − α_y β_y g_r` with its goal `g_r` (to be rolled out
    /// with that goal).
    pub weights: Vec<Weights>,
    /// Each demonstration's activations (the channel steered along its route).
    pub activations: Vec<Activations>,
    /// The route each run took (it starts with the demonstration's route).
    pub routes: Vec<Route>,
}

/// Learns one set of weights for every route of `smp`'s network from `demos`. Each route's
/// channel runs from `seed`'s rollout stream with the route's decisions, as a rollout with the
/// same seed and [`Smp::route_decisions`] runs it.
///
/// # Errors
/// [`Error::InvalidParameter`] for no demonstration, a route that is not a walk from saddle 0
/// or is given twice, or a run that does not take its route (named "route");
/// [`Error::SizeMismatch`] for demonstrations of different dimensions; validation, divergence
/// and least-squares errors as [`super::rollout_fit`]. Nothing is learned then.
pub fn routes_fit(
    system: &TransformationSystem,
    smp: &Smp,
    demos: &[RouteDemo<'_>],
    seed: u64,
) -> Result<RoutesLearned> {
    let Some(first) = demos.first() else {
        return Err(Error::InvalidParameter {
            name: "demonstrations",
            reason: "at least one demonstration is needed",
        });
    };
    let dims = first.trajectory.dimensions();
    for (n, demo) in demos.iter().enumerate() {
        ensure_len(
            "demonstration dimensions",
            dims,
            demo.trajectory.dimensions(),
        )?;
        if demos[..n].iter().any(|d| d.route == demo.route) {
            return Err(Error::InvalidParameter {
                name: "route",
                reason: "two demonstrations show the same route",
            });
        }
    }
    let c = system.alpha_y * system.beta_y;
    let mut problems = Vec::with_capacity(demos.len());
    let (mut activations, mut routes) = (Vec::new(), Vec::new());
    for demo in demos {
        let decisions = smp.route_decisions(demo.route)?;
        let mut rng = seeded(seed, Stream::RolloutNoise);
        let (act, taken) = smp.activations_deciding(system, &mut rng, &decisions)?;
        if !taken.follows(demo.route) {
            return Err(Error::InvalidParameter {
                name: "route",
                reason: "the channel, steered along a demonstration's route, did not take it \
                         (its saddles run out before the route ends)",
            });
        }
        let (a, mut b) = rollout_fit_problem(system, &act, demo.task, demo.trajectory)?;
        // `A w = B` with `w = q − c g 1ᵀ` is `A q = B + c (A 1) gᵀ`.
        let row_sums: Vec<f64> = a.row_iter().map(|row| row.iter().sum()).collect();
        for (d, g) in demo.task.goal.iter().enumerate() {
            for (row, sum) in row_sums.iter().enumerate() {
                b[(row, d)] += c * g * sum;
            }
        }
        problems.push((a, b));
        activations.push(act);
        routes.push(taken);
    }
    let rows: usize = problems.iter().map(|(a, _)| a.nrows()).sum();
    let k = smp.kernels();
    let mut a = DMatrix::<f64>::zeros(rows, k);
    let mut b = DMatrix::<f64>::zeros(rows, dims);
    let mut at = 0;
    for (pa, pb) in &problems {
        a.rows_mut(at, pa.nrows()).copy_from(pa);
        b.rows_mut(at, pb.nrows()).copy_from(pb);
        at += pa.nrows();
    }
    let learned = solve(a, b)?;
    let weights = demos
        .iter()
        .map(|demo| {
            let mut w = learned.weights.clone();
            for (d, g) in demo.task.goal.iter().enumerate() {
                for i in 0..k {
                    w.set(d, i, learned.weights.get(d, i) - c * g)?;
                }
            }
            Ok(w)
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(RoutesLearned {
        learned,
        weights,
        activations,
        routes,
    })
}
