//! Property tests: random valid and invalid inputs never panic, results are finite or the typed
//! error the input calls for, failures are counted (an operation that always errs fails the
//! suite), and the fast paths agree with the plain ones.
//!
//! Each suite runs `PROPTEST_CASES` cases (10 000 by default; `cargo xtask test --long` raises it).
#![cfg(not(target_arch = "wasm32"))]

use std::cell::Cell;

use proptest::prelude::*;
use proptest::test_runner::{TestCaseError, TestRunner};
use saddlepath::StepRule;
use saddlepath::error::DIVERGENCE_LIMIT;
use saddlepath::noise::{Stream, seeded};
use saddlepath::system::MAX_STEPS;
use saddlepath::trajectory::{MAX_DIMENSIONS, MIN_SPAN};
use saddlepath::weights::MAX_KERNELS;
use saddlepath::{
    Decision, Dmp, Error, Graph, KernelSpacing, LinearRollout, Rollout, Smp, Task, Topology,
    Trajectory, TransformationSystem, Weights, cost, learn, rollout,
};

fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10_000);
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// A small system: short rollouts keep 10^4 cases fast; `dt` reaches 2 s, where runs diverge.
fn system() -> impl Strategy<Value = TransformationSystem> {
    (
        0.1f64..20.0,
        0.1f64..5.0,
        0.2f64..5.0,
        1e-4f64..2.0,
        1usize..60,
    )
        .prop_map(
            |(alpha_y, beta_y, tau, dt_secs, steps)| TransformationSystem {
                alpha_y,
                beta_y,
                tau,
                dt_secs,
                steps,
            },
        )
}

/// A trajectory in `D` dimensions with coordinates that repeat often (degenerate geometry).
fn trajectory() -> impl Strategy<Value = (usize, Vec<f64>, Vec<f64>)> {
    (1usize..4, 2usize..24).prop_flat_map(|(d, l)| {
        let coordinate = prop_oneof![3 => -10.0f64..10.0, 1 => Just(0.0), 1 => Just(1.0)];
        (
            Just(d),
            prop::collection::vec(coordinate.clone(), d * l),
            prop::collection::vec(coordinate, d),
        )
    })
}

fn all_finite(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

/// Counts of one learner's outcomes over a suite (cells: a case's closure is `Fn`).
#[derive(Default)]
struct Tally {
    /// Cases where it returned weights.
    learned: Cell<usize>,
    /// Cases where those weights also rolled out.
    rolled_out: Cell<usize>,
}

fn bump(counter: &Cell<usize>) {
    counter.set(counter.get() + 1);
}

/// The learners of [`learning_and_rollouts_are_finite_or_an_error`], in the order they run.
const LEARNERS: [&str; 5] = [
    "learn::reference_dmp",
    "learn::reference_smp",
    "learn::rollout_fit",
    "Weights::random_uniform",
    "Weights::sampled_eq9",
];

/// The models whose activations the learners use.
const MODELS: [&str; 2] = ["DMP", "SMP"];

/// Whether eq. (1)'s integrator (semi-implicit Euler: velocity, then position) is stable for
/// this system: with damping `c = α_y/τ` and stiffness `k = α_y β_y/τ`, the step's matrix has
/// determinant `1 − dt c` and trace `2 − dt c − dt² k`, so both eigenvalues lie in the unit disc
/// when `dt c ≤ 1` and `dt² k ≤ 1`. Bounded forcing then gives bounded runs.
fn integrator_is_stable(system: &TransformationSystem) -> bool {
    let (dt, tau) = (system.dt_secs, system.tau);
    dt * system.alpha_y / tau <= 1.0 && dt * dt * system.alpha_y * system.beta_y / tau <= 1.0
}

/// What [`learn::rollout_fit`] minimises: `Σ_k ‖y_k − ŷ(t_k)‖² + λ² ‖y_N − g‖²`, with `ŷ` the
/// path sampled in time on the rollout's grid.
fn rollout_fit_objective(r: &Rollout, desired: &[f64], goal: &[f64]) -> f64 {
    let (dims, n) = (goal.len(), r.steps());
    let mut total = 0.0;
    for (d, g) in goal.iter().enumerate() {
        let y = r.position(d);
        for k in 1..=n {
            let e = y[k] - desired[k * dims + d];
            total += e * e;
        }
        let e = learn::ROLLOUT_FIT_GOAL_WEIGHT * (y[n] - g);
        total += e * e;
    }
    total
}

/// Every learner on both models' activations from random systems and (often degenerate) paths.
/// A failure counts instead of being skipped: each step either succeeds, with finite numbers,
/// or fails with the typed error that step may give (a run that diverges at a large `dt`, a
/// least-squares problem without a usable solution, a path of equal points), and
/// - where the integrator is stable ([`integrator_is_stable`]) the rollout fit must learn and
///   roll out, no worse than zero weights by its own objective, and bounded random weights must
///   roll out;
/// - over the suite every learner must learn and roll out in a good share of the cases (about
///   40 % roll out: most large steps diverge), so a learner or a rollout that always errs fails.
#[test]
fn learning_and_rollouts_are_finite_or_an_error() {
    let strategy = (
        system(),
        trajectory(),
        1usize..16,
        any::<u64>(),
        any::<bool>(),
        prop_oneof![Just(0.0), 1e-3f64..1e3],
    );
    let paths = Cell::new(0usize);
    let stable = Cell::new(0usize);
    let tallies: [[Tally; 5]; 2] = Default::default();
    let mut runner = TestRunner::new(config());
    let result = runner.run(
        &strategy,
        |(system, (d, points, goal), kernels, seed, cycle, weight_scale)| {
            let all_equal = points.chunks_exact(d).all(|p| p == &points[..d]);
            let path = match Trajectory::new(d, points, goal) {
                Ok(path) => path,
                Err(Error::TooFewPoints { .. }) if all_equal => return Ok(()),
                Err(e) => {
                    return Err(TestCaseError::fail(format!(
                        "a path of {d}-dimensional points refused: {e:?}"
                    )));
                }
            };
            prop_assert!(!all_equal, "a path of equal points accepted");
            bump(&paths);
            let is_stable = integrator_is_stable(&system);
            if is_stable {
                bump(&stable);
            }
            let task = Task::reference(&path);
            let desired = cost::sample_in_time(&path, system.steps, system.dt_secs);
            let dmp =
                Dmp::spaced(kernels, 0.5, KernelSpacing::Logarithmic, &system).expect("valid DMP");
            let mut smp = Smp::paper(kernels).expect("valid SMP");
            if cycle && kernels >= 3 {
                smp.topology = Topology::Cycle;
            }
            let mut rng = seeded(seed, Stream::Weights);
            let random =
                Weights::random_uniform(d, kernels, (-weight_scale, weight_scale), &mut rng)
                    .expect("weights");
            let zeros = Weights::zeros(d, kernels).expect("zeros");

            let activations = [
                dmp.activations(&system),
                smp.activations(&system, &mut seeded(seed, Stream::RolloutNoise)),
            ];
            for (model, (act, tallies)) in activations.into_iter().zip(&tallies).enumerate() {
                // Both phases stay finite over at most 60 steps of this system.
                let act = act.map_err(|e| {
                    TestCaseError::fail(format!("{} activations: {e:?}", MODELS[model]))
                })?;
                prop_assert!(
                    all_finite(act.kernel(kernels - 1)),
                    "activations are finite"
                );
                let free = rollout(&system, &act, &zeros, &task);
                if is_stable {
                    prop_assert!(free.is_ok(), "the unforced run diverged: {free:?}");
                }
                let learned = [
                    learn::reference_dmp(&system, &dmp, &path).map(|l| l.weights),
                    learn::reference_smp(&system, &smp, &path, &act).map(|l| l.weights),
                    learn::rollout_fit(&system, &act, &task, &path).map(|l| l.weights),
                    Ok(random.clone()),
                    Weights::sampled_eq9(&path, kernels, &system),
                ];
                for (learner, (weights, tally)) in learned.into_iter().zip(tallies).enumerate() {
                    let what = format!("{} on {} activations", LEARNERS[learner], MODELS[model]);
                    let must_roll_out = is_stable && (learner == 2 || learner == 3);
                    let weights = match weights {
                        Ok(weights) => weights,
                        // A problem with non-finite numbers (a diverged phase or forcing) or
                        // unit responses that diverge has no usable solution.
                        Err(Error::Degenerate { .. } | Error::Diverged { .. })
                            if !must_roll_out =>
                        {
                            continue;
                        }
                        Err(e) => {
                            return Err(TestCaseError::fail(format!("{what}: {e:?}")));
                        }
                    };
                    bump(&tally.learned);
                    prop_assert_eq!(
                        (weights.dimensions(), weights.kernels()),
                        (d, kernels),
                        "{}: the weights' shape",
                        what
                    );
                    prop_assert!(all_finite(weights.as_flat()), "{what}: weights are finite");
                    let r = match rollout(&system, &act, &weights, &task) {
                        Ok(r) => r,
                        Err(Error::Diverged { .. }) if !must_roll_out => continue,
                        Err(e) => {
                            return Err(TestCaseError::fail(format!("{what}, rollout: {e:?}")));
                        }
                    };
                    bump(&tally.rolled_out);
                    prop_assert_eq!(r.steps(), system.steps, "{}: the rollout's steps", what);
                    for dim in 0..d {
                        prop_assert!(all_finite(r.position(dim)), "{what}: positions are finite");
                    }
                    let c = cost::script_cost(&r, &path).expect("sizes match");
                    prop_assert!(c.total.is_finite() && c.total >= 0.0, "{what}: cost {c:?}");
                    let c8 = cost::paper_eq8(&r, &path).expect("sizes match");
                    prop_assert!(c8.total.is_finite(), "{what}: eq. 8 cost {c8:?}");
                    let largest = weights.as_flat().iter().fold(0.0f64, |m, w| m.max(w.abs()));
                    if learner == 2 && largest <= 1e12 {
                        // A least-squares fit is no worse than the zero weights it could pick
                        // (with weights beyond ±1e12, where the crate's numbers stop meaning
                        // anything, the rollout's rounding alone can exceed that).
                        let Ok(free) = &free else {
                            return Err(TestCaseError::fail(format!(
                                "{what}: learned where the unforced run diverged"
                            )));
                        };
                        let fitted = rollout_fit_objective(&r, &desired, path.goal());
                        let unforced = rollout_fit_objective(free, &desired, path.goal());
                        prop_assert!(
                            fitted <= unforced + 1e-9 * (1.0 + unforced),
                            "{what}: objective {fitted:e} above the zero weights' {unforced:e}"
                        );
                    }
                }
            }
            Ok(())
        },
    );
    if let Err(e) = result {
        panic!("{e}");
    }
    let (paths, stable) = (paths.get(), stable.get());
    // About 18 % of the systems integrate stably: the checks above that need it ran. (The
    // bounds below sit far enough under the shares that 100 cases do not fail by chance.)
    assert!(
        stable * 25 >= paths,
        "{stable} of {paths} cases with a stable integrator"
    );
    for (model, tallies) in tallies.iter().enumerate() {
        for (learner, t) in tallies.iter().enumerate() {
            let (learned, rolled_out) = (t.learned.get(), t.rolled_out.get());
            let what = format!("{} on {} activations", LEARNERS[learner], MODELS[model]);
            // At least 42 % of the paths learn and 34 % roll out for every learner.
            assert!(
                learned * 5 >= paths,
                "{what}: learned in {learned} of {paths} cases"
            );
            assert!(
                rolled_out * 7 >= paths,
                "{what}: rolled out in {rolled_out} of {paths} cases"
            );
        }
    }
}

/// What [`Trajectory::new`] must answer, rule by rule in the order it documents them: the
/// variant of the first rule broken, or `Ok`.
fn trajectory_verdict(d: usize, values: &[f64], goal: &[f64]) -> Result<(), Error> {
    let invalid = |name| Error::InvalidParameter { name, reason: "" };
    if d == 0 || d > MAX_DIMENSIONS {
        return Err(invalid("dimensions"));
    }
    if goal.len() != d || !values.len().is_multiple_of(d) {
        return Err(Error::SizeMismatch {
            what: "",
            expected: 0,
            found: 0,
        });
    }
    if values.is_empty() {
        return Err(Error::TooFewPoints { distinct: 0 });
    }
    if !values.iter().chain(goal).all(|v| v.is_finite()) {
        return Err(Error::NonFinite { what: "", index: 0 });
    }
    if values
        .iter()
        .chain(goal)
        .any(|v| v.abs() > DIVERGENCE_LIMIT)
    {
        return Err(invalid("trajectory points"));
    }
    let first = &values[..d];
    let points = || values.chunks_exact(d).skip(1);
    if points().all(|p| p == first) {
        return Err(Error::TooFewPoints { distinct: 1 });
    }
    let distance = |p: &[f64]| {
        p.iter()
            .zip(first)
            .map(|(x, y)| (x - y) * (x - y))
            .sum::<f64>()
            .sqrt()
    };
    if points().map(distance).fold(0.0, f64::max) < MIN_SPAN {
        return Err(invalid("trajectory points"));
    }
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn the_fast_channel_agrees_with_the_dense_one(
        kernels in 1usize..30,
        params in prop::collection::vec((2.0f64..20.0, 0.5f64..2.0, 1.01f64..3.0, 0.0f64..1e-3), 30),
        cycle in any::<bool>(),
        seed in any::<u64>(),
    ) {
        let system = TransformationSystem { steps: 200, ..TransformationSystem::default() };
        let mut smp = Smp::paper(kernels).expect("valid SMP");
        for (i, (a, b, n, e)) in params.into_iter().take(kernels).enumerate() {
            smp.alpha[i] = a; smp.beta[i] = b; smp.nu[i] = n; smp.epsilon[i] = e;
        }
        if cycle && kernels >= 3 { smp.topology = Topology::Cycle; }
        smp.raise_saddle_values();
        let fast = smp.activations_with(&system, &mut seeded(seed, Stream::RolloutNoise), StepRule::Fast);
        let dense = smp.activations_with(&system, &mut seeded(seed, Stream::RolloutNoise), StepRule::Definition);
        // Saddles with `ν > 1` and small noise, raised to valid saddle values, at the default
        // step: a channel that works, so both rules must run it.
        let (f, d) = match (fast, dense) {
            (Ok(f), Ok(d)) => (f, d),
            (f, d) => return Err(TestCaseError::fail(format!("fast {f:?}, dense {d:?}"))),
        };
        for i in 0..kernels {
            for (x, y) in f.kernel(i).iter().zip(d.kernel(i)) {
                prop_assert!((x - y).abs() <= 1e-12, "kernel {i}: {x} vs {y}");
            }
        }
    }

    #[test]
    fn incremental_updates_agree_with_full_rollouts(
        kernels in 1usize..20,
        edits in prop::collection::vec((0usize..2, 0usize..20, -100.0f64..100.0), 1..30),
        smp_model in any::<bool>(),
    ) {
        let system = TransformationSystem { steps: 300, ..TransformationSystem::default() };
        let path = saddlepath::Preset::Concave.trajectory();
        let task = Task::reference(&path);
        let act = if smp_model {
            Smp::paper(kernels).expect("smp").activations(&system, &mut seeded(1, Stream::RolloutNoise)).expect("act")
        } else {
            Dmp::paper(kernels).expect("dmp").activations(&system).expect("act")
        };
        let mut live = LinearRollout::new(system, act.clone(), Weights::zeros(2, kernels).expect("zeros"), task.clone()).expect("live");
        for (d, i, w) in edits {
            live.set_weight(d, i % kernels, w).expect("finite edit");
        }
        let full = rollout(&system, &act, live.weights(), &task).expect("full");
        for d in 0..2 {
            let scale = full.position(d).iter().fold(1.0f64, |m, v| m.max(v.abs()));
            for (x, y) in live.rollout().position(d).iter().zip(full.position(d)) {
                prop_assert!((x - y).abs() <= 1e-12 * scale, "{x} vs {y}");
            }
        }
    }

    #[test]
    fn constructors_refuse_bad_numbers_without_panicking(
        d in 0usize..5,
        // Bad numbers anywhere, or clean ones (often repeated) so that valid inputs occur too.
        values in prop_oneof![
            prop::collection::vec(prop_oneof![any::<f64>(), Just(f64::NAN), Just(f64::INFINITY), -1e3f64..1e3], 0..40),
            prop::collection::vec(prop_oneof![-1e3f64..1e3, Just(0.0), Just(1e-13)], 0..40),
        ],
        goal in prop_oneof![
            prop::collection::vec(any::<f64>(), 0..5),
            prop::collection::vec(-1e3f64..1e3, 0..5),
        ],
        kernels in 0usize..6000,
        dt in any::<f64>(),
        steps in 0usize..2_000_000,
    ) {
        let expected = trajectory_verdict(d, &values, &goal);
        match (Trajectory::new(d, values.clone(), goal), expected) {
            (Ok(t), Ok(())) => {
                prop_assert!(all_finite(t.as_flat()) && t.len() >= 2, "a valid trajectory is finite");
                prop_assert!(t.mean_curvature().is_finite() && t.path_length().is_finite(), "geometry is finite");
            }
            (Err(e), Err(expected)) => prop_assert_eq!(
                std::mem::discriminant(&e), std::mem::discriminant(&expected),
                "refused as {:?}, expected {:?}", e, expected
            ),
            (found, expected) => prop_assert!(false, "trajectory {found:?}, expected {expected:?}"),
        }

        let system = TransformationSystem::new(4.0, 1.0, 1.0, dt, steps);
        let valid = dt.is_finite() && dt > 0.0 && (1..=MAX_STEPS).contains(&steps);
        match system {
            Ok(s) => prop_assert!(valid && s.dt_secs == dt && s.steps == steps, "accepted {s:?}"),
            Err(e) => prop_assert!(
                !valid && matches!(e, Error::InvalidParameter { name: "dt" | "steps", .. }),
                "dt {dt}, {steps} steps refused: {e:?}"
            ),
        }

        let kernels_valid = (1..=MAX_KERNELS).contains(&kernels);
        let refused_k = |r: &Result<(), Error>| {
            matches!(r, Err(Error::InvalidParameter { name: "K", .. }))
        };
        let zeros = Weights::zeros(2, kernels).map(|w| {
            assert_eq!((w.dimensions(), w.kernels()), (2, kernels), "the zeros' shape");
            assert!(w.as_flat().iter().all(|v| *v == 0.0), "zero weights");
        });
        prop_assert!(if kernels_valid { zeros.is_ok() } else { refused_k(&zeros) }, "K = {kernels}: {zeros:?}");
        let smp = Smp::paper(kernels).map(|s| assert_eq!(s.kernels(), kernels, "the SMP's K"));
        prop_assert!(if kernels_valid { smp.is_ok() } else { refused_k(&smp) }, "K = {kernels}: {smp:?}");

        let finite = values.iter().all(|v| v.is_finite());
        match Weights::from_rows(std::slice::from_ref(&values)) {
            Ok(w) => prop_assert!(
                !values.is_empty() && finite && w.as_flat() == values.as_slice(),
                "weights {values:?} accepted as {w:?}"
            ),
            Err(Error::InvalidParameter { name: "K", .. }) => {
                prop_assert!(values.is_empty(), "{} weights refused as K", values.len());
            }
            Err(Error::NonFinite { what: "weights", index }) => prop_assert!(
                !values.is_empty() && !values[index].is_finite() && values[..index].iter().all(|v| v.is_finite()),
                "NonFinite at {index} for {values:?}"
            ),
            Err(e) => prop_assert!(false, "weights {values:?} refused: {e:?}"),
        }
    }
}

/// Whether every saddle of a `k`-saddle graph with `edges` is reached from saddle 0.
fn all_reached(k: usize, edges: &[(usize, usize)]) -> bool {
    let mut seen = vec![false; k];
    let mut stack = vec![0];
    seen[0] = true;
    while let Some(j) = stack.pop() {
        for &(from, to) in edges {
            if from == j && !seen[to] {
                seen[to] = true;
                stack.push(to);
            }
        }
    }
    seen.into_iter().all(|s| s)
}

proptest! {
    #![proptest_config(config())]

    /// Random graphs (edges that may leave the network, repeat or loop): a graph is built exactly
    /// when §8.1 allows it; a built one runs with any decision, or refuses the decision, and
    /// reports its leaders in time order; its ends' arms are disjoint and moving an end changes
    /// only its arm's weights.
    #[test]
    fn graphs_are_built_as_allowed_and_run_or_refuse_decisions(
        k in 1usize..8,
        extra in prop::collection::vec((0usize..9, 0usize..9), 0..5),
        from_a_chain in any::<bool>(),
        decision in (0usize..9, 0.0f64..1.2, prop::option::of(0usize..60), -2.0f64..2.0),
        seed in any::<u64>(),
    ) {
        // Half the cases add the extra edges to a chain, so that most graphs are valid.
        let mut edges: Vec<(usize, usize)> =
            if from_a_chain { (1..k).map(|i| (i - 1, i)).collect() } else { Vec::new() };
        // Folded onto `0..=k`: an edge leaves the network now and then, not in most cases.
        edges.extend(extra.into_iter().map(|(f, t)| (f % (k + 1), t % (k + 1))));
        let allowed = edges.iter().all(|&(f, t)| f < k && t < k && f != t)
            && edges.iter().enumerate().all(|(n, e)| !edges[..n].contains(e))
            && all_reached(k, &edges);
        let graph = match (Graph::new(k, edges.clone()), allowed) {
            (Ok(g), true) => g,
            (Err(Error::InvalidParameter { .. } | Error::InvalidSaddle { .. }), false) => return Ok(()),
            (other, _) => return Err(TestCaseError::fail(format!("{edges:?} in {k}: {other:?}, allowed {allowed}"))),
        };
        let mut smp = Smp::paper(k).expect("valid SMP");
        smp.graph = Some(graph);
        let system = TransformationSystem { steps: 200, ..TransformationSystem::default() };
        let (saddle, threshold, steps, bias) = decision;
        let decision = Decision { saddle, threshold, steps, bias };
        match smp.activations_deciding(&system, &mut seeded(seed, Stream::RolloutNoise), &[decision]) {
            Ok((act, route)) => {
                prop_assert!((0..k).all(|i| all_finite(act.kernel(i))), "finite activations");
                // The route is what the run did, not a promise: a bias, or rivals left level,
                // may let a saddle lead out of the graph's order, so it need not be a walk.
                prop_assert_eq!(route.saddles.first().copied(), Some(0), "routes start at 0");
                prop_assert_eq!(route.saddles.len(), route.entered.len());
                prop_assert!(route.saddles.iter().all(|&s| s < k), "saddles of the network");
                prop_assert!(route.saddles.windows(2).all(|p| p[0] != p[1]), "each a change of leader");
                prop_assert!(route.entered.windows(2).all(|e| e[0] < e[1]), "in time order");
            }
            Err(e) => prop_assert!(
                matches!(e, Error::InvalidSaddle { .. } | Error::InvalidParameter { .. }),
                "refused as {e:?}"
            ),
        }
        let ends = smp.ends();
        let arms: Vec<Vec<usize>> = ends.iter().map(|&e| smp.arm(e).expect("an end")).collect();
        for (n, arm) in arms.iter().enumerate() {
            prop_assert!(arm.contains(&ends[n]), "an arm holds its end");
            prop_assert!(arms[..n].iter().all(|other| other.iter().all(|i| !arm.contains(i))), "arms are disjoint");
        }
        let weights = Weights::zeros(1, k).expect("zeros");
        for (end, arm) in ends.iter().zip(&arms) {
            let moved = smp.retarget_end(&system, &weights, *end, &[1.0]).expect("an end moves");
            for i in 0..k {
                prop_assert_eq!(moved.get(0, i) != 0.0, arm.contains(&i), "saddle {}", i);
            }
        }
    }
}
