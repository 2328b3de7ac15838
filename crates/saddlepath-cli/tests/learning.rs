//! The `saddlepath` binary's good paths: the reference numbers, learn → eval round trips, the
//! learners' options, rollout CSV and JSON, the good fixtures, the bench and extreme flag values.

mod support;

use support::*;

/// `docs/reference.md` §4.1, convex path, K = 10, noise 0: the DMP's learned cost (to 1e-12 relative)...
const CONVEX_DMP_LEARNED: f64 = 164.891_491_907_333_57;
/// ...and the SMP's learned cost with the noise off (to 1e-9 relative).
const CONVEX_SMP_LEARNED_NOISE0: f64 = 165.769_497_377_162_25;

#[test]
fn reproduce_convex_without_noise_matches_the_reference() {
    let out = run(&[
        "reproduce",
        "--trajectory",
        "convex",
        "--noise",
        "0",
        "--format",
        "json",
    ]);
    let v = json(&out, "reproduce");
    assert_eq!(v["trajectory"], "convex", "trajectory");
    assert_eq!(v["kernels"], 10, "kernels");
    assert_eq!(v["seed"], 1, "seed");
    assert_eq!(number(&v, &["noise"]), 0.0, "noise");
    assert_relative(
        number(&v, &["dmp", "learned"]),
        CONVEX_DMP_LEARNED,
        1e-12,
        "DMP learned",
    );
    assert_relative(
        number(&v, &["smp", "learned"]),
        CONVEX_SMP_LEARNED_NOISE0,
        1e-9,
        "SMP learned",
    );
    for model in ["dmp", "smp"] {
        for key in [
            "zero",
            "random_uniform",
            "random_normal",
            "scaled",
            "eq9",
            "learned",
        ] {
            assert!(
                number(&v, &[model, key]) > 0.0,
                "{model}.{key} is a positive cost"
            );
        }
        let w = v[model]["learned_weights"]
            .as_array()
            .expect("weights array");
        assert_eq!(w.len(), 2, "{model}: D rows");
        assert!(
            w.iter().all(|r| r.as_array().map(Vec::len) == Some(10)),
            "{model}: K columns"
        );
    }
    assert_eq!(
        number(&v, &["dmp", "zero"]),
        number(&v, &["smp", "zero"]),
        "zero weights roll out the same for both models"
    );
}

#[test]
fn reproduce_all_gives_one_object_per_preset_and_text_is_a_table() {
    let v = json(&run(&["reproduce", "--format", "json"]), "reproduce all");
    let names: Vec<&str> = v
        .as_array()
        .expect("an array for all")
        .iter()
        .map(|t| t["trajectory"].as_str().expect("name"))
        .collect();
    assert_eq!(
        names,
        ["convex", "concave", "circle", "heart", "elongated-heart"],
        "presets"
    );
    let out = run(&["reproduce", "--trajectory", "circle"]);
    assert_eq!(out.code, Some(0), "text table");
    assert!(out.stdout.starts_with("circle: K = 10"), "{}", out.stdout);
    assert!(out.stdout.contains("learned"), "has the learned row");
}

#[test]
fn learned_weights_round_trip_through_eval() {
    let reproduce = json(
        &run(&["reproduce", "--trajectory", "convex", "--format", "json"]),
        "reproduce",
    );
    for model in ["dmp", "smp"] {
        let learned = run(&[
            "learn",
            "--model",
            model,
            "--trajectory",
            "convex",
            "--format",
            "json",
        ]);
        let weights = json(&learned, "learn");
        assert_eq!(
            weights["weights"], reproduce[model]["learned_weights"],
            "{model}: learn prints the weights reproduce learns"
        );
        let path = temp_path(&format!("{model}-weights.json"));
        std::fs::write(&path, &learned.stdout).expect("write weights");
        let eval = json(
            &run(&[
                OsStr::new("eval"),
                OsStr::new("--model"),
                OsStr::new(model),
                OsStr::new("--trajectory"),
                OsStr::new("convex"),
                OsStr::new("--weights"),
                path.as_os_str(),
                OsStr::new("--format"),
                OsStr::new("json"),
            ]),
            "eval",
        );
        let total = number(&eval, &["cost", "total"]);
        assert_relative(total, number(&reproduce, &[model, "learned"]), 1e-12, model);
        assert_eq!(
            total,
            number(&reproduce, &[model, "learned"]),
            "{model}: bit for bit"
        );
        let terms: f64 = ["goal", "velocity", "acceleration", "trajectory"]
            .iter()
            .map(|k| number(&eval, &["cost", k]))
            .sum();
        assert_relative(terms, total, 1e-12, "terms add up to the total");
        // The text form of `learn` is itself a CSV weights file.
        let text = run(&["learn", "--model", model, "--trajectory", "convex"]);
        let csv_path = temp_path(&format!("{model}-weights.csv"));
        std::fs::write(&csv_path, &text.stdout).expect("write weights");
        let eval_csv = json(
            &run(&[
                OsStr::new("eval"),
                OsStr::new("--model"),
                OsStr::new(model),
                OsStr::new("--trajectory"),
                OsStr::new("convex"),
                OsStr::new("--weights"),
                csv_path.as_os_str(),
                OsStr::new("--format"),
                OsStr::new("json"),
            ]),
            "eval csv",
        );
        assert_eq!(
            number(&eval_csv, &["cost", "total"]),
            total,
            "{model}: CSV = JSON"
        );
    }
}

#[test]
fn local_widths_and_the_ridge_learner_from_the_command_line() {
    // K = 400 local kernels on the circle: more kernels than samples, so the ridge is what
    // makes the problem well posed; the weights must come back finite.
    let learn = |widths: &str, method: &str| {
        json(
            &run(&[
                "learn",
                "--model",
                "dmp",
                "--trajectory",
                "circle",
                "-k",
                "400",
                "--dmp-widths",
                widths,
                "--method",
                method,
                "--format",
                "json",
            ]),
            "learn",
        )
    };
    let ridge = learn("local", "ridge");
    let rows = ridge["weights"].as_array().expect("weights");
    assert_eq!(rows.len(), 2, "two dimensions");
    for row in rows {
        let row = row.as_array().expect("a row");
        assert_eq!(row.len(), 400);
        assert!(row.iter().all(|w| w.as_f64().is_some_and(f64::is_finite)));
    }
    assert_ne!(
        ridge["weights"],
        learn("paper", "ridge")["weights"],
        "--dmp-widths reaches the model"
    );
    assert_ne!(
        ridge["weights"],
        learn("local", "reference")["weights"],
        "--method ridge is not the minimum-norm solution"
    );
    let smp = run(&[
        "learn",
        "--model",
        "smp",
        "--trajectory",
        "circle",
        "--method",
        "ridge",
    ]);
    assert_bad(&smp, "ridge for the SMP", &["--method ridge", "DMP"]);
    let bad = run(&[
        "learn",
        "--model",
        "dmp",
        "--trajectory",
        "circle",
        "--dmp-widths",
        "narrow",
    ]);
    assert_eq!(bad.code, Some(2), "an unknown width rule is a usage error");
}

#[test]
fn rollout_csv_has_a_header_and_1001_rows() {
    let out = run(&[
        "rollout",
        "--model",
        "smp",
        "--trajectory",
        "circle",
        "--learn",
        "--format",
        "csv",
    ]);
    assert_eq!(out.code, Some(0), "rollout: {}", out.stderr);
    let lines: Vec<&str> = out.stdout.lines().collect();
    assert_eq!(lines[0], "t,y0,y1,v0,v1,f0,f1,active", "header");
    assert_eq!(lines.len(), 1 + 1001, "header + steps 0..=1000");
    let first: Vec<f64> = lines[1]
        .split(',')
        .map(|c| c.parse().expect("number"))
        .collect();
    assert_eq!(
        first[..5],
        [0.0, 0.001, 0.001, 0.0, 0.0],
        "t, y_0 = p_1 + 0.001, v_0 = 0"
    );
    let last: Vec<&str> = lines[1001].split(',').collect();
    assert_eq!(last.len(), 8, "eight cells");
    assert_eq!(last[0].parse::<f64>().expect("t"), 10.0, "t = N dt");
    assert_eq!(
        last[5..],
        ["", "", ""],
        "no forcing or active saddle after the last step"
    );
}

#[test]
fn rollout_json_series_have_the_right_lengths() {
    let v = json(
        &run(&[
            "rollout",
            "--model",
            "dmp",
            "--trajectory",
            "convex",
            "--steps",
            "200",
            "--format",
            "json",
        ]),
        "rollout json",
    );
    assert_eq!(v["t"].as_array().map(Vec::len), Some(201), "t");
    assert_eq!(
        v["position"][1].as_array().map(Vec::len),
        Some(201),
        "position"
    );
    assert_eq!(
        v["forcing"][0].as_array().map(Vec::len),
        Some(200),
        "forcing"
    );
    assert!(
        v["forcing"][0]
            .as_array()
            .expect("forcing")
            .iter()
            .all(|f| f == 0.0),
        "without --weights or --learn the weights are zero"
    );
}

#[test]
fn good_fixtures_are_accepted() {
    let good = fixtures().join("good");
    for (name, dims) in [("arc.csv", 2), ("windows.csv", 2), ("helix-3d.csv", 3)] {
        let path = good.join(name);
        for model in ["dmp", "smp"] {
            let args = [
                OsStr::new("learn"),
                OsStr::new("--model"),
                OsStr::new(model),
                OsStr::new("--input"),
                path.as_os_str(),
                OsStr::new("--format"),
                OsStr::new("json"),
            ];
            let v = json(&run(&args), name);
            assert_eq!(
                v["weights"].as_array().map(Vec::len),
                Some(dims),
                "{name}: D rows"
            );
        }
    }
    let arc = good.join("arc.csv");
    let mut totals = Vec::new();
    for weights in ["weights.json", "weights.csv"] {
        let w = good.join(weights);
        let args = [
            OsStr::new("eval"),
            OsStr::new("--model"),
            OsStr::new("smp"),
            OsStr::new("--input"),
            arc.as_os_str(),
            OsStr::new("--goal"),
            OsStr::new("1,0"),
            OsStr::new("--weights"),
            w.as_os_str(),
            OsStr::new("--format"),
            OsStr::new("json"),
        ];
        totals.push(number(&json(&run(&args), weights), &["cost", "total"]));
    }
    assert_eq!(
        totals[0], totals[1],
        "the JSON and CSV weights files hold the same weights"
    );
}

#[test]
fn bench_quick_reports_every_case() {
    let v = json(
        &run(&["bench", "--quick", "--format", "json"]),
        "bench --quick",
    );
    let machine = &v["machine"];
    assert!(
        !machine["cpu"].as_str().expect("the CPU model").is_empty(),
        "{machine}: cpu"
    );
    assert!(number(machine, &["cores"]) >= 1.0, "{machine}: cores");
    assert!(
        ["AVX-512F", "AVX2", "SSE2", "baseline"]
            .contains(&machine["vector_unit"].as_str().expect("the vector unit")),
        "{machine}: vector_unit"
    );
    let rows = v["results"].as_array().expect("an array of results");
    let case = |r: &Value| r["case"].as_str().expect("case").to_owned();
    for name in [
        "rollout",
        "rollout_cost",
        "learn",
        "pipeline",
        "canonical_fast",
        "canonical_dense",
        "drag_update",
    ] {
        assert!(
            rows.iter().any(|r| case(r) == name),
            "case {name} is reported"
        );
    }
    for r in rows {
        let (median, min) = (number(r, &["median_ns"]), number(r, &["min_ns"]));
        assert!(min > 0.0 && min <= median, "{r}: 0 < min <= median");
        assert!(number(r, &["runs"]) >= 3.0, "{r}: runs");
        assert_eq!(r["steps"], 1000, "{r}: steps");
        assert!(
            ["dmp", "smp"].contains(&r["model"].as_str().expect("model")),
            "{r}: model"
        );
    }
    let one = json(
        &run(&[
            "bench",
            "--quick",
            "--case",
            "drag_update",
            "--format",
            "json",
        ]),
        "one case",
    );
    assert!(
        one["results"]
            .as_array()
            .expect("array")
            .iter()
            .all(|r| r["case"] == "drag_update"),
        "--case filters"
    );
    let text = run(&[
        "bench",
        "--quick",
        "--case",
        "drag_update",
        "--model",
        "dmp",
    ]);
    assert_eq!(text.code, Some(0), "{}", text.stderr);
    let first = text.stdout.lines().next().unwrap_or_default();
    assert!(
        first.starts_with("machine: ") && first.contains(" cores, "),
        "the text report names the machine first: {first}"
    );
}

#[test]
fn extreme_flag_values_fail_cleanly_or_succeed() {
    let base = [
        "--trajectory",
        "convex",
        "--steps",
        "50",
        "--format",
        "json",
    ];
    let extremes: &[&[&str]] = &[
        &["--dt", "1e-300"],
        &["--dt", "1e300"],
        &["--tau", "1e-300"],
        &["--alpha-y", "1e300"],
        &["--beta-y", "1e-300"],
        &["--alpha-x", "1e300"],
        &["--smp-alpha", "1e300"],
        &["--smp-beta", "1e-300"],
        &["--smp-nu", "1e-300"],
        &["--noise", "1e300"],
        &["--topology", "cycle", "--kernels", "1"],
        &["--kernels", "1", "--dt", "10"],
        &["--goal", "1e300,-1e300"],
        &["--goal", "1e13,0"],
    ];
    for extra in extremes {
        for (command, model) in [("learn", "dmp"), ("learn", "smp"), ("rollout", "smp")] {
            let mut args = vec![command, "--model", model];
            args.extend_from_slice(&base);
            args.extend_from_slice(extra);
            if command == "rollout" {
                args.push("--learn");
            }
            let out = run(&args);
            let what = args.join(" ");
            assert!(
                !out.stderr.contains("panicked"),
                "{what}: panicked: {}",
                out.stderr
            );
            match out.code {
                Some(0) => {
                    assert!(out.stderr.is_empty(), "{what}: quiet on success");
                    let v: Value = serde_json::from_str(&out.stdout).expect("valid JSON");
                    assert!(v.is_object(), "{what}: a JSON object");
                }
                Some(2) => assert_bad(&out, &what, &[]),
                other => panic!("{what}: exit status {other:?}, stderr {}", out.stderr),
            }
        }
    }
}
