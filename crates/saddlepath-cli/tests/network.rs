//! `--network`, `--decide` and `decide`: branching SMPs from the command line
//! (`docs/reference.md` §8).

mod support;

use support::*;

fn example(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/networks")
        .join(name)
        .display()
        .to_string()
}

/// A JSON array of whole numbers (a route, its entry steps).
fn numbers(v: &Value) -> Vec<u64> {
    v.as_array()
        .map(|a| a.iter().filter_map(Value::as_u64).collect())
        .unwrap_or_default()
}

/// `command --model smp` on the Y with both arms' paths, `extra` flags after them.
fn with_both_arms(command: &str, extra: &[&str]) -> Output {
    let (y, up, down) = (
        example("y.json"),
        example("y-up.csv"),
        example("y-down.csv"),
    );
    let mut args = vec![
        command,
        "--model",
        "smp",
        "--network",
        &y,
        "--input",
        &up,
        "--input",
        &down,
    ];
    args.extend_from_slice(extra);
    run(&args)
}

/// Learns the Y from both arms into a weights file; returns its path.
fn learned_y() -> String {
    let out = with_both_arms("learn", &["--format", "json"]);
    let v = json(&out, "learn --network");
    assert_eq!(v["weights"].as_array().map(Vec::len), Some(2), "two rows");
    let path = temp_path("y-weights.json");
    std::fs::write(&path, &out.stdout).expect("writes");
    path.display().to_string()
}

#[test]
fn a_decision_picks_the_arm_and_the_route_is_reported() {
    let weights = learned_y();
    for (saddle, arm) in [("5", 5), ("10", 10)] {
        let spec = format!("{saddle}@0.5:20");
        let out = rollout_y(
            &weights,
            &["--decide", &spec, "--bias", "0.5", "--format", "json"],
        );
        let v = json(&out, "rollout --decide");
        let route = numbers(&v["route"]);
        assert_eq!(route[..6], [0, 1, 2, 3, 4, arm], "decided for {saddle}");
        let active = v["active"].as_array().expect("the active column");
        assert_eq!(active.len(), 1000);
        assert_eq!(active.last().and_then(Value::as_u64), route.last().copied());
        // The arm taken sets where it ends: up for 5, down for 10.
        let y_end = end_of(&v)[1];
        assert!(
            if arm == 5 { y_end > 0.5 } else { y_end < -0.5 },
            "{saddle}: ends at {y_end}"
        );
    }
}

#[test]
fn the_learned_routes_cost_about_what_two_chains_cost() {
    let weights = learned_y();
    let out = with_both_arms("eval", &["--weights", &weights, "--format", "json"]);
    let v = json(&out, "eval --network");
    let total = number(&v, &["total"]);
    let mut chains = 0.0;
    for path in ["y-up.csv", "y-down.csv"] {
        let w = temp_path(&format!("chain-{path}.json"));
        let learn = run(&[
            "learn",
            "--model",
            "smp",
            "--kernels",
            "10",
            "--method",
            "rollout-fit",
            "--input",
            &example(path),
            "--format",
            "json",
        ]);
        std::fs::write(&w, &learn.stdout).expect("writes");
        let out = run(&[
            "eval",
            "--model",
            "smp",
            "--input",
            &example(path),
            "--weights",
            &w.display().to_string(),
            "--format",
            "json",
        ]);
        chains += number(&json(&out, "eval chain"), &["cost", "total"]);
    }
    assert!(total <= 1.1 * chains, "network {total}, chains {chains}");
}

#[test]
fn timing_of_a_network_follows_its_plain_route() {
    let out = run(&[
        "timing",
        "--network",
        &example("decision.json"),
        "--dt",
        "0.1",
        "--steps",
        "199",
        "--format",
        "json",
    ]);
    let v = json(&out, "timing --network");
    let route = numbers(&v["route"]);
    assert_eq!(route[0], 0);
    assert!(route[1] == 1 || route[1] == 2, "{route:?}");
    assert_eq!(route[2], 3, "{route:?}");
}

#[test]
fn decide_prints_the_grid_in_json() {
    let out = run(&["decide", "--trials", "5", "--seed", "2", "--format", "json"]);
    let v = json(&out, "decide");
    assert_eq!(v["mode"], "script");
    let matches = v["matches"].as_array().expect("matches");
    assert_eq!(matches.len(), 6, "durations");
    assert_eq!(matches[0].as_array().map(Vec::len), Some(5), "biases");
    assert_eq!(
        matches[0][0].as_array().map(Vec::len),
        Some(9),
        "thresholds"
    );
    let intended = json(
        &run(&[
            "decide", "--mode", "intended", "--trials", "5", "--format", "json",
        ]),
        "intended",
    );
    // The largest bias held 50 steps decides every trial.
    assert_eq!(intended["matches"][5][4][0], 10);
}

#[test]
fn bad_network_runs_are_one_line_errors() {
    let y = example("y.json");
    let up = example("y-up.csv");
    let not_a_successor = run(&[
        "rollout",
        "--model",
        "smp",
        "--network",
        &y,
        "--input",
        &up,
        "--decide",
        "0",
    ]);
    assert_bad(
        &not_a_successor,
        "--decide 0",
        &["saddle 0", "no saddle hands over"],
    );
    let one_demo = run(&["learn", "--model", "smp", "--network", &y, "--input", &up]);
    assert_bad(
        &one_demo,
        "one path for two routes",
        &["one --input per route", "has 2"],
    );
    let dmp = run(&["rollout", "--model", "dmp", "--network", &y, "--input", &up]);
    assert_bad(&dmp, "a DMP network", &["--model smp"]);
    let spec = run(&[
        "rollout",
        "--model",
        "smp",
        "--network",
        &y,
        "--input",
        &up,
        "--decide",
        "5@x",
    ]);
    assert_bad(&spec, "--decide 5@x", &["--decide 5@x", "THRESHOLD"]);
    let trials = run(&["decide", "--trials", "0"]);
    assert_bad(&trials, "--trials 0", &["--trials 0"]);
    let two_inputs = run(&["learn", "--model", "smp", "--input", &up, "--input", &up]);
    assert_bad(
        &two_inputs,
        "two inputs without a network",
        &["--input", "--network"],
    );
}

#[test]
fn a_saddle_s_dwell_sets_its_alpha_and_alpha_with_dwell_is_refused() {
    let file = temp_path("dwell-network.json");
    std::fs::write(
        &file,
        r#"{"saddles": [{"dwell": 1.0}, {"dwell": 0.8}, {"dwell": 0.6}, {"dwell": 0.6}, {"dwell": 0.5}],
            "edges": [[0, 1], [1, 2], [1, 3], [2, 4], [3, 4]]}"#,
    )
    .expect("writes");
    let v = json(
        &run(&[
            "timing",
            "--network",
            &file.display().to_string(),
            "--format",
            "json",
        ]),
        "timing with dwells",
    );
    let alpha: Vec<f64> = v["alpha"]
        .as_array()
        .expect("alpha")
        .iter()
        .filter_map(Value::as_f64)
        .collect();
    // Shorter dwells, larger rates: α ∝ 1/T at fixed ν and β (`docs/reference.md` §6.3).
    assert!((alpha[0] * 1.0 - alpha[1] * 0.8).abs() < 1e-9, "{alpha:?}");
    assert!(alpha[4] > alpha[2] && alpha[2] > alpha[1], "{alpha:?}");
    // Saddle 1 (not the first, whose successor starts above the floor) dwells about as asked.
    let dwell = v["dwell_s"][1].as_f64().expect("a dwell");
    assert!((dwell - 0.8).abs() < 0.15, "saddle 1 dwells {dwell} s");
    let both = temp_path("alpha-and-dwell.json");
    std::fs::write(
        &both,
        r#"{"saddles": [{"alpha": 10, "dwell": 1}, {}], "edges": [[0, 1]]}"#,
    )
    .expect("writes");
    let out = run(&["timing", "--network", &both.display().to_string()]);
    assert_bad(
        &out,
        "alpha and dwell",
        &["saddle 0: give alpha or dwell, not both"],
    );
}

#[test]
fn flags_the_network_file_sets_are_refused_beside_it() {
    let y = example("y.json");
    let up = example("y-up.csv");
    let down = example("y-down.csv");
    let learn = [
        "learn",
        "--model",
        "smp",
        "--network",
        &y,
        "--input",
        &up,
        "--input",
        &down,
    ];
    let rollout = ["rollout", "--model", "smp", "--network", &y, "--input", &up];
    let timing = ["timing", "--network", &y];
    let cases: [(&[&str], &[&str]); 7] = [
        (&learn, &["--kernels", "20"]),
        (&learn, &["--method", "reference"]),
        (&learn, &["--topology", "cycle"]),
        (&rollout, &["--hold", "2@1:2"]),
        (&rollout, &["--periods", "2"]),
        (&rollout, &["--grid", "steps"]),
        (&timing, &["--kernels", "5"]),
    ];
    for (command, extra) in cases {
        let args: Vec<&str> = command.iter().chain(extra).copied().collect();
        let out = run(&args);
        assert_eq!(out.code, Some(2), "{args:?}: {}", out.stderr);
        assert!(out.stdout.is_empty(), "{args:?}: nothing on stdout");
        assert!(
            out.stderr.contains("--network") && out.stderr.contains(extra[0]),
            "{args:?}: the refusal names both flags: {}",
            out.stderr
        );
    }
    // The same commands without the refused flags run.
    let out = run(&learn);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
}

/// `rollout --network` of the Y with `weights`, `extra` flags after the common ones.
fn rollout_y(weights: &str, extra: &[&str]) -> Output {
    let (y, up) = (example("y.json"), example("y-up.csv"));
    let mut args = vec![
        "rollout",
        "--model",
        "smp",
        "--network",
        &y,
        "--input",
        &up,
        "--weights",
        weights,
    ];
    args.extend_from_slice(extra);
    run(&args)
}

/// The JSON of the Y's rollout along `route`, with `extra` flags.
fn replay(weights: &str, route: &str, extra: &[&str]) -> Value {
    let mut args = vec!["--route", route, "--format", "json"];
    args.extend_from_slice(extra);
    json(&rollout_y(weights, &args), "rollout --route")
}

fn end_of(v: &Value) -> [f64; 2] {
    [0, 1].map(|d| {
        v["position"][d]
            .as_array()
            .and_then(|p| p.last())
            .and_then(Value::as_f64)
            .expect("an end")
    })
}

#[test]
fn a_route_is_replayed_and_an_end_given_its_own_goal_moves_only_that_arm() {
    let weights = learned_y();
    let down = "0,1,2,3,4,10,11,12,13,14";
    let up = "0,1,2,3,4,5,6,7,8,9";
    for route in [up, down] {
        let v = replay(&weights, route, &[]);
        let taken: Vec<String> = v["route"]
            .as_array()
            .expect("a route")
            .iter()
            .map(|s| s.to_string())
            .collect();
        assert_eq!(taken.join(","), route, "replayed as given");
    }
    let before = [replay(&weights, up, &[]), replay(&weights, down, &[])].map(|v| end_of(&v));
    let moved = ["--end-goal", "14=2.5,-1.5"];
    let after = [replay(&weights, up, &moved), replay(&weights, down, &moved)].map(|v| end_of(&v));
    // The down arm now ends at (2.5, -1.5); the up arm's end stays where it was (its run
    // passes the moved saddles only at the clamp's floor).
    let asked = [2.5, -1.5];
    for d in 0..2 {
        assert!(
            (after[1][d] - asked[d]).abs() < 1e-6,
            "the down arm ends at {:?}",
            after[1]
        );
        assert!(
            (after[0][d] - before[0][d]).abs() < 0.01,
            "the up arm's end moved: {:?} to {:?}",
            before[0],
            after[0]
        );
    }
}

#[test]
fn bad_routes_and_end_goals_are_one_line_errors() {
    let weights = learned_y();
    let cases: [(&[&str], &str, &[&str]); 6] = [
        (
            &["--route", "0,1,x"],
            "a route that is not numbers",
            &["--route", "indices"],
        ),
        (
            &["--route", "0,2,3"],
            "a route that is not a walk",
            &["--route", "0,2,3"],
        ),
        (
            &["--end-goal", "4=1,1"],
            "an end goal on a branch saddle",
            &["--end-goal", "not an end"],
        ),
        (
            &["--end-goal", "14=1"],
            "a point of the wrong size",
            &["--end-goal", "coordinates"],
        ),
        (
            &["--end-goal", "99=1,1"],
            "a saddle beyond K",
            &["--end-goal", "no such saddle"],
        ),
        (
            &["--end-goal", "14"],
            "no point",
            &["--end-goal", "SADDLE=X,Y"],
        ),
    ];
    for (extra, what, words) in cases {
        assert_bad(&rollout_y(&weights, extra), what, words);
    }
}

#[test]
fn dwell_designs_a_networks_saddles_along_its_routes() {
    let weights = learned_y();
    // Every saddle of the replayed route leads for 0.8 s (80 steps), give or take a step.
    for route in ["0,1,2,3,4,5,6,7,8,9", "0,1,2,3,4,10,11,12,13,14"] {
        let v = replay(&weights, route, &["--dwell", "0.8"]);
        let entered = numbers(&v["entered"]);
        assert_eq!(entered.len(), 10, "{route}: {entered:?}");
        for w in entered.windows(2) {
            assert!((w[1] - w[0]).abs_diff(80) <= 1, "{route}: {entered:?}");
        }
    }
    // Beside a file that times its saddles, and on a network with a cycle: refused.
    let decision = example("decision.json");
    let timed = run(&["timing", "--network", &decision, "--dwell", "auto"]);
    assert_bad(
        &timed,
        "a timed file",
        &["--dwell auto", "saddle 0", "not both"],
    );
    let cyclic = temp_path("cyclic-network.json");
    std::fs::write(
        &cyclic,
        r#"{"saddles": 4, "edges": [[0, 1], [0, 2], [1, 3], [2, 3], [3, 0]]}"#,
    )
    .expect("writes");
    let cyclic = cyclic.display().to_string();
    let out = run(&["timing", "--network", &cyclic, "--dwell", "0.5"]);
    assert_bad(
        &out,
        "a cyclic network",
        &["--dwell 0.5", "without a cycle"],
    );
    let paper = run(&[
        "timing",
        "--network",
        &decision,
        "--dwell",
        "paper",
        "--format",
        "json",
    ]);
    assert_eq!(
        paper.code,
        Some(0),
        "--dwell paper keeps the file's: {}",
        paper.stderr
    );
}
