//! Branching networks (`docs/reference.md` §8): a Y learned from one demonstration per route
//! against the same paths learned as separate chains, the join, decisions and bad input.

use saddlepath::learn::{self, RouteDemo};
use saddlepath::noise::{Stream, seeded};
use saddlepath::{
    Decision, Error, Graph, Smp, Task, Trajectory, TransformationSystem, cost, rollout,
};

/// Saddles on the shared stem and on each arm.
const STEM: usize = 5;
const ARM: usize = 5;
const SEED: u64 = 3;

/// A Y: `0 → … → 4`, then `4 → 5 → … → 9` (arm A) and `4 → 10 → … → 14` (arm B).
fn y_network() -> Smp {
    let k = STEM + 2 * ARM;
    let mut edges: Vec<(usize, usize)> = (1..STEM + ARM).map(|i| (i - 1, i)).collect();
    edges.push((STEM - 1, STEM + ARM));
    edges.extend((STEM + ARM + 1..k).map(|i| (i - 1, i)));
    let mut smp = Smp::paper(k).expect("valid");
    smp.graph = Some(Graph::new(k, edges).expect("a Y"));
    smp
}

fn route(arm: usize) -> Vec<usize> {
    let first = STEM + arm * ARM;
    (0..STEM).chain(first..first + ARM).collect()
}

/// The two demonstrations: the same straight first half, then up or down.
fn y_paths() -> [Trajectory; 2] {
    [1.0, -1.0].map(|side: f64| {
        let rows: Vec<Vec<f64>> = (0..=100)
            .map(|j| {
                let s = f64::from(j) / 100.0;
                if s <= 0.5 {
                    vec![2.0 * s, 0.0]
                } else {
                    let u = 2.0 * (s - 0.5);
                    vec![1.0 + u, side * u * u]
                }
            })
            .collect();
        let goal = rows[100].clone();
        Trajectory::from_rows(&rows, goal).expect("a path")
    })
}

/// Each path's start, one goal for both (the mean of the ends): the routes share the
/// transformation system's goal, and each end is reached through its own last saddles
/// (`docs/reference.md` §8.3).
fn shared_goal_tasks(paths: &[Trajectory; 2]) -> [Task; 2] {
    let mean: Vec<f64> = (0..2)
        .map(|d| 0.5 * (paths[0].goal()[d] + paths[1].goal()[d]))
        .collect();
    paths.each_ref().map(|p| Task {
        goal: mean.clone(),
        ..Task::reference(p)
    })
}

/// Both routes of the Y learned from `paths` with `tasks`.
fn learn_both(
    system: &TransformationSystem,
    smp: &Smp,
    paths: &[Trajectory; 2],
    tasks: &[Task; 2],
) -> learn::RoutesLearned {
    let routes = [route(0), route(1)];
    let demos: Vec<RouteDemo<'_>> = (0..2)
        .map(|r| RouteDemo {
            route: &routes[r],
            trajectory: &paths[r],
            task: &tasks[r],
        })
        .collect();
    learn::routes_fit(system, smp, &demos, SEED).expect("learns")
}

/// One route learned as a chain of its own (`STEM + ARM` saddles): its script cost.
fn chain_cost(system: &TransformationSystem, path: &Trajectory) -> f64 {
    let smp = Smp::paper(STEM + ARM).expect("valid");
    let act = smp
        .activations(system, &mut seeded(SEED, Stream::RolloutNoise))
        .expect("runs");
    let task = Task::reference(path);
    let learned = learn::rollout_fit(system, &act, &task, path).expect("learns");
    let run = rollout(system, &act, &learned.weights, &task).expect("rolls out");
    cost::script_cost(&run, path).expect("cost").total
}

#[test]
fn a_y_learned_from_both_routes_costs_what_two_chains_cost_and_joins_smoothly() {
    let system = TransformationSystem::default();
    let smp = y_network();
    let paths = y_paths();
    let tasks = shared_goal_tasks(&paths);
    let routes = [route(0), route(1)];
    let learned = learn_both(&system, &smp, &paths, &tasks);
    let mut branching = 0.0;
    let mut runs = Vec::new();
    for r in 0..2 {
        assert_eq!(learned.routes[r].saddles, routes[r], "route {r} taken");
        let run = rollout(
            &system,
            &learned.activations[r],
            &learned.weights[r],
            &tasks[r],
        )
        .expect("rolls out");
        branching += cost::script_cost(&run, &paths[r]).expect("cost").total;
        runs.push(run);
    }
    let chains = chain_cost(&system, &paths[0]) + chain_cost(&system, &paths[1]);
    assert!(
        branching <= 1.1 * chains,
        "both routes in one network cost {branching}, two chains {chains}"
    );

    // The join: the branch is the step the first arm saddle leads. Around it, no step changes
    // the position or velocity by more than the largest change anywhere else in the run.
    for (r, run) in runs.iter().enumerate() {
        let at = learned.routes[r].entered[STEM];
        let window = at.saturating_sub(30)..(at + 30).min(system.steps);
        for d in 0..2 {
            for series in [run.position(d), run.velocity(d)] {
                let jump = |k: usize| (series[k + 1] - series[k]).abs();
                let near = window.clone().map(jump).fold(0.0, f64::max);
                let elsewhere = (5..system.steps)
                    .filter(|k| !window.contains(k))
                    .map(jump)
                    .fold(0.0, f64::max);
                assert!(
                    near <= elsewhere,
                    "route {r}, dimension {d}: {near} vs {elsewhere}"
                );
            }
        }
    }
    // Before the branch both routes move alike (the shared saddles fit both demonstrations).
    let branch = learned.routes[0].entered[STEM].min(learned.routes[1].entered[STEM]);
    for k in 0..branch.saturating_sub(20) {
        let (a, b) = (runs[0].position(1)[k], runs[1].position(1)[k]);
        assert!((a - b).abs() < 0.05, "step {k}: {a} vs {b}");
    }
    // After it they part: each ends near its own goal.
    for (r, run) in runs.iter().enumerate() {
        let end = run.end();
        let goal = paths[r].goal();
        assert!(
            (end[1] - goal[1]).abs() < 0.1,
            "route {r} ends at {end:?}, goal {goal:?}"
        );
    }
}

#[test]
fn demonstrations_that_do_not_fit_the_routes_are_refused() {
    let system = TransformationSystem::default();
    let smp = y_network();
    let paths = y_paths();
    let tasks = paths.each_ref().map(Task::reference);
    let good = route(0);
    let not_a_walk = vec![0, 1, 2, 3, 4, 9];
    let from_elsewhere = vec![1, 2, 3];
    for bad in [&not_a_walk, &from_elsewhere] {
        let demos = [RouteDemo {
            route: bad,
            trajectory: &paths[0],
            task: &tasks[0],
        }];
        let error = learn::routes_fit(&system, &smp, &demos, SEED).expect_err("refused");
        assert!(
            matches!(error, Error::InvalidParameter { name: "route", .. }),
            "{error}"
        );
    }
    let twice = [0, 0].map(|r| RouteDemo {
        route: &good,
        trajectory: &paths[r],
        task: &tasks[r],
    });
    assert!(
        learn::routes_fit(&system, &smp, &twice, SEED).is_err(),
        "one route twice"
    );
    assert!(
        learn::routes_fit(&system, &smp, &[], SEED).is_err(),
        "no demonstration"
    );
    let line = Trajectory::from_rows(&[vec![0.0], vec![1.0]], vec![1.0]).expect("1-D");
    let line_task = Task::reference(&line);
    let mixed = [
        RouteDemo {
            route: &good,
            trajectory: &paths[0],
            task: &tasks[0],
        },
        RouteDemo {
            route: &route(1),
            trajectory: &line,
            task: &line_task,
        },
    ];
    assert!(matches!(
        learn::routes_fit(&system, &smp, &mixed, SEED),
        Err(Error::SizeMismatch { .. })
    ));
}

#[test]
fn a_decision_chooses_the_arm_and_no_decision_changes_nothing() {
    let system = TransformationSystem::default();
    let smp = y_network();
    let rng = || seeded(SEED, Stream::RolloutNoise);
    for arm in 0..2 {
        let decision = Decision {
            saddle: STEM + arm * ARM,
            threshold: 0.5,
            steps: Some(10),
            bias: 0.5,
        };
        let (_, taken) = smp
            .activations_deciding(&system, &mut rng(), &[decision])
            .expect("runs");
        assert_eq!(taken.saddles, route(arm), "arm {arm}");
    }
    let plain = smp.activations(&system, &mut rng()).expect("runs");
    let (same, _) = smp
        .activations_deciding(&system, &mut rng(), &[])
        .expect("runs");
    assert_eq!(plain, same);
}

#[test]
fn bad_graphs_and_decisions_are_typed_errors() {
    assert!(matches!(
        Graph::new(3, vec![(0, 1), (1, 1)]),
        Err(Error::InvalidSaddle { saddle: 1, .. })
    ));
    assert!(matches!(
        Graph::new(4, vec![(0, 1), (0, 2)]),
        Err(Error::InvalidSaddle { saddle: 3, .. })
    ));
    let smp = y_network();
    let system = TransformationSystem::default();
    // Saddle 0 is nobody's successor in the Y: no decision can choose it.
    let decision = Decision {
        saddle: 0,
        threshold: 0.0,
        steps: None,
        bias: 1.0,
    };
    let error = smp
        .activations_deciding(&system, &mut seeded(1, Stream::RolloutNoise), &[decision])
        .expect_err("refused");
    assert!(
        matches!(error, Error::InvalidSaddle { saddle: 0, .. }),
        "{error}"
    );
    let mut wrong_size = smp.clone();
    wrong_size.alpha.pop();
    wrong_size.beta.pop();
    wrong_size.nu.pop();
    wrong_size.epsilon.pop();
    wrong_size.a0.pop();
    assert!(wrong_size.validate().is_err(), "a graph of another K");
}

#[test]
fn a_live_bias_decides_the_arm_and_a_bias_off_the_branch_is_refused() {
    let system = TransformationSystem::default();
    let smp = y_network();
    let model = saddlepath::Model::Smp(smp.clone());
    let path = &y_paths()[0];
    let weights = saddlepath::Weights::zeros(2, smp.kernels()).expect("weights");
    let task = Task::reference(path);
    for arm in 0..2 {
        let mut runner =
            saddlepath::Runner::new(&model, &weights, &task, &system, SEED).expect("runner");
        let target = STEM + arm * ARM;
        // At the start saddle 0 leads: saddle 5 is not its successor.
        let error = runner
            .bias(target, 0.5)
            .expect_err("not a successor of the active saddle");
        assert!(matches!(error, Error::InvalidSaddle { .. }), "{error}");
        for _ in 0..system.steps {
            if runner.active() == STEM - 1 {
                runner
                    .bias(target, 0.5)
                    .expect("a successor of the branch saddle");
            }
            runner
                .step(system.dt_secs, &saddlepath::Input::NONE)
                .expect("steps");
        }
        let route = runner.route().expect("an SMP's route");
        assert_eq!(route.saddles, self::route(arm), "arm {arm}");
    }
}

#[test]
fn a_hold_at_a_branch_holds_every_rival() {
    let system = TransformationSystem::default();
    let smp = y_network();
    let holds = [saddlepath::Hold {
        saddle: STEM - 1,
        from_s: 0.0,
        until_s: system.duration_secs(),
    }];
    let act = smp
        .activations_with_holds(&system, &mut seeded(SEED, Stream::RolloutNoise), &holds)
        .expect("runs");
    let route = saddlepath::Route::of(&act);
    assert_eq!(route.end(), Some(STEM - 1), "held at the branch: {route:?}");
}

/// Each saddle's dwell along `route` (seconds from its entry to the next one's), steered as
/// learning steers it.
fn dwells_along(smp: &Smp, system: &TransformationSystem, route: &[usize]) -> Vec<f64> {
    let decisions = smp.route_decisions(route).expect("a route");
    let (_, taken) = smp
        .activations_deciding(system, &mut seeded(SEED, Stream::RolloutNoise), &decisions)
        .expect("runs");
    assert_eq!(taken.saddles, route, "the route taken");
    taken
        .entered
        .windows(2)
        .map(|w| (w[1] - w[0]) as f64 * system.dt_secs)
        .collect()
}

#[test]
fn a_graphs_dwells_are_designed_along_its_routes_and_a_cyclic_graph_is_refused() {
    let system = TransformationSystem::default();
    let smp = y_network();
    // The floor estimate alone is a few percent off; the design is within a step or two.
    let cases = [
        (saddlepath::DwellRequest::Uniform(0.8), 0.8),
        (
            saddlepath::DwellRequest::Auto,
            system.duration_secs() / (STEM + ARM) as f64,
        ),
    ];
    for (request, want) in cases {
        let designed = smp.designed(&request, &system).expect("designs");
        for arm in 0..2 {
            for (n, dwell) in dwells_along(&designed, &system, &route(arm))
                .iter()
                .enumerate()
            {
                assert!(
                    (dwell - want).abs() <= 0.03 * want,
                    "{request:?}, arm {arm}, saddle {n}: {dwell} s, asked {want} s"
                );
            }
        }
    }
    let per_saddle: Vec<f64> = (0..STEM + 2 * ARM).map(|i| 0.5 + 0.05 * i as f64).collect();
    let designed = smp
        .designed(
            &saddlepath::DwellRequest::PerSaddle(per_saddle.clone()),
            &system,
        )
        .expect("designs");
    for arm in 0..2 {
        let r = route(arm);
        for (n, dwell) in dwells_along(&designed, &system, &r).iter().enumerate() {
            let want = per_saddle[r[n]];
            assert!(
                (dwell - want).abs() <= 0.03 * want,
                "arm {arm}, saddle {}: {dwell} s, asked {want} s",
                r[n]
            );
        }
    }
    let mut cyclic = Smp::paper(4).expect("valid");
    cyclic.graph =
        Some(Graph::new(4, vec![(0, 1), (0, 2), (1, 3), (2, 3), (3, 0)]).expect("valid"));
    let error = cyclic
        .designed(&saddlepath::DwellRequest::Auto, &system)
        .expect_err("a cycle has no end to design to");
    assert!(
        matches!(
            error,
            Error::InvalidParameter {
                name: "topology",
                ..
            }
        ),
        "{error}"
    );
}

#[test]
fn moving_one_ends_goal_moves_its_arm_and_leaves_the_other_route_alone() {
    let system = TransformationSystem::default();
    let smp = y_network();
    let paths = y_paths();
    let tasks = shared_goal_tasks(&paths);
    let learned = learn_both(&system, &smp, &paths, &tasks);
    let weights = &learned.weights[0];
    let end_b = STEM + 2 * ARM - 1;
    assert_eq!(smp.ends(), vec![STEM + ARM - 1, end_b]);
    let delta = [0.3, -0.5];
    let moved = smp
        .retarget_end(&system, weights, end_b, &delta)
        .expect("an end");
    let run = |w: &saddlepath::Weights, r: usize| {
        rollout(&system, &learned.activations[r], w, &tasks[r]).expect("rolls out")
    };
    // Route B arrives `delta` further (within the 5 % the run's last steps leave unsettled);
    // until the branch saddle leads it is as it was but for the arm's activity at the clamp's
    // floor (5 saddles at 0.0005 pull by about 0.25 % of `delta`).
    let (before, after) = (run(weights, 1), run(&moved, 1));
    for (d, asked) in delta.iter().enumerate() {
        let shift = after.end()[d] - before.end()[d];
        assert!(
            (shift - asked).abs() < 0.05 * asked.abs(),
            "dimension {d}: the end moved {shift}, asked {asked}"
        );
    }
    let branch = learned.routes[1].entered[STEM - 1];
    for k in 0..branch {
        for d in 0..2 {
            let (a, b) = (before.position(d)[k], after.position(d)[k]);
            assert!((a - b).abs() < 5e-3, "step {k}, dimension {d}: {a} vs {b}");
        }
    }
    // Placed at a point, route B's run ends there; route A's activations do not reach the arm.
    let point = [2.4, -1.3];
    let placed = smp
        .place_end(
            &system,
            &learned.activations[1],
            weights,
            &tasks[1],
            end_b,
            &point,
        )
        .expect("placed");
    let end = run(&placed, 1).end();
    for d in 0..2 {
        assert!(
            (end[d] - point[d]).abs() < 1e-9,
            "ends at {end:?}, not {point:?}"
        );
    }
    assert!(matches!(
        smp.place_end(
            &system,
            &learned.activations[0],
            weights,
            &tasks[0],
            end_b,
            &point
        ),
        Err(Error::InvalidParameter {
            name: "activations",
            ..
        })
    ));
    // Route A does not pass the arm: it is unchanged but for what the losing rival's brief
    // rise at the branch and the floor activity carry (at most 6 % of `delta` on the way, under
    // 0.5 % at the end).
    let (a_before, a_after) = (run(weights, 0), run(&moved, 0));
    let size = delta.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    for k in 0..system.steps {
        for d in 0..2 {
            let (a, b) = (a_before.position(d)[k], a_after.position(d)[k]);
            assert!((a - b).abs() < 0.06 * size, "route A, step {k}: {a} vs {b}");
        }
    }
    for d in 0..2 {
        let (a, b) = (a_before.end()[d], a_after.end()[d]);
        assert!((a - b).abs() < 0.005 * size, "route A's end: {a} vs {b}");
    }
}
