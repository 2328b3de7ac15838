//! End-to-end tests of the `saddlepath` binary: the bad-input corpus, flag errors, and the good
//! paths (the reference numbers, learn → eval round trips, rollout CSV, bench).

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

const BIN: &str = env!("CARGO_BIN_EXE_saddlepath");

/// `docs/reference.md` §4.1, convex path, K = 10, noise 0: the DMP's learned cost (to 1e-12 relative)...
const CONVEX_DMP_LEARNED: f64 = 164.891_491_907_333_57;
/// ...and the SMP's learned cost with the noise off (to 1e-9 relative).
const CONVEX_SMP_LEARNED_NOISE0: f64 = 165.769_497_377_162_25;

/// Every stored bad fixture and a fragment of the one-line error it must cause.
const BAD_FIXTURES: &[(&str, &str)] = &[
    ("input-empty.csv", "the file is empty"),
    ("input-blank.csv", "no data rows"),
    ("input-header-only.csv", "no data rows"),
    ("input-not-a-number.csv", "line 3: \"abc\" is not a number"),
    ("input-nan.csv", "line 3: \"NaN\" is not a finite number"),
    (
        "input-infinity.csv",
        "line 2: \"inf\" is not a finite number",
    ),
    ("input-empty-cell.csv", "line 2: cell 2 is empty"),
    ("input-ragged.csv", "line 3: 3 columns where line 1 has 2"),
    (
        "input-header-mismatch.csv",
        "line 2: 2 columns where line 1 has 3",
    ),
    (
        "input-single-point.csv",
        "at least 2 distinct points, found 1",
    ),
    ("input-invalid-utf8.csv", "line 3: is not valid UTF-8"),
    ("input-semicolons.csv", "separated by commas"),
    ("input-too-many-columns.csv", "dimensions"),
    ("input-overflow.csv", "1e12"),
    ("input-directory.csv", "is a directory"),
    (
        "weights-flat.json",
        "line 1: not a weights file: invalid type: integer",
    ),
    ("weights-bare-array.json", "found an array"),
    ("weights-truncated.json", "line 4: not a weights file: EOF"),
    ("weights-unknown-field.json", "unknown field `w`"),
    (
        "weights-string.json",
        "line 4: not a weights file: invalid type: string",
    ),
    (
        "weights-ragged.json",
        "row 2 has 9 weights where row 1 has 10",
    ),
    ("weights-no-kernels.json", "row 1 has no weights"),
    (
        "weights-one-row.json",
        "has 1 row of weights, the trajectory has 2 dimensions",
    ),
    (
        "weights-nine.csv",
        "has 9 weights per dimension, the model has K = 10",
    ),
    ("weights-nan.csv", "line 2: \"NaN\" is not a finite number"),
    ("weights-out-of-range.json", "number out of range"),
    ("weights-diverging.json", "diverged"),
];

struct Output {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

fn run<S: AsRef<OsStr>>(args: &[S]) -> Output {
    let out = Command::new(BIN)
        .args(args)
        .output()
        .expect("the saddlepath binary runs");
    Output {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures")
}

fn temp_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("cli-{}-{name}", std::process::id()))
}

/// The command a bad fixture is run with.
fn bad_command(file: &Path) -> Vec<String> {
    let name = file.file_name().and_then(OsStr::to_str).unwrap_or_default();
    let file = file.display().to_string();
    let args: &[&str] = if name.starts_with("weights-") {
        &[
            "eval",
            "--model",
            "dmp",
            "--trajectory",
            "convex",
            "--kernels",
            "10",
            "--weights",
        ]
    } else {
        &["learn", "--model", "dmp", "--input"]
    };
    args.iter().map(|s| (*s).to_owned()).chain([file]).collect()
}

/// Exit status 2, nothing on stdout, one stderr line `error: ...` containing every fragment.
fn assert_bad(out: &Output, what: &str, fragments: &[&str]) {
    assert_eq!(
        out.code,
        Some(2),
        "{what}: exit status (stderr: {})",
        out.stderr
    );
    assert!(
        out.stdout.is_empty(),
        "{what}: stdout must be empty, got {:?}",
        out.stdout
    );
    assert!(
        !out.stderr.contains("panicked"),
        "{what}: panicked: {}",
        out.stderr
    );
    let lines: Vec<&str> = out.stderr.lines().collect();
    assert_eq!(
        lines.len(),
        1,
        "{what}: exactly one stderr line, got {:?}",
        out.stderr
    );
    assert!(lines[0].starts_with("error: "), "{what}: {:?}", lines[0]);
    for fragment in fragments {
        assert!(
            lines[0].contains(fragment),
            "{what}: {:?} lacks {fragment:?}",
            lines[0]
        );
    }
}

#[test]
fn every_bad_fixture_is_listed_and_there_are_at_least_15() {
    let dir = fixtures().join("bad");
    let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
        .expect("tests/fixtures/bad exists")
        .map(|e| {
            e.expect("directory entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    on_disk.sort();
    let mut listed: Vec<String> = BAD_FIXTURES.iter().map(|(f, _)| (*f).to_owned()).collect();
    listed.sort();
    assert_eq!(
        on_disk, listed,
        "the files in bad/ and the list in this test"
    );
    assert!(
        on_disk.len() >= 15,
        "at least 15 bad fixtures, found {}",
        on_disk.len()
    );
}

#[test]
fn every_bad_fixture_fails_with_one_line_naming_the_file() {
    for (name, problem) in BAD_FIXTURES {
        let path = fixtures().join("bad").join(name);
        let out = run(&bad_command(&path));
        assert_bad(&out, name, &[name, problem]);
    }
}

#[test]
fn a_missing_file_is_named() {
    let path = fixtures().join("bad/no-such-file.csv");
    let out = run(&bad_command(&path));
    assert_bad(&out, "missing input", &["no-such-file.csv: no such file"]);
    let out = run(&[
        "eval",
        "--model",
        "smp",
        "--trajectory",
        "circle",
        "--weights",
        "no-such-weights.json",
    ]);
    assert_bad(
        &out,
        "missing weights",
        &["no-such-weights.json: no such file"],
    );
}

#[test]
fn a_file_over_16_mib_is_refused_before_parsing() {
    let path = temp_path("huge.csv");
    let row = "0.125,0.25\n";
    let rows = 17 * 1024 * 1024 / row.len() + 1;
    std::fs::write(&path, row.repeat(rows)).expect("write the huge file");
    let out = run(&bad_command(&path));
    assert_bad(
        &out,
        "huge file",
        &["huge.csv", "larger than the 16 MiB limit"],
    );
    std::fs::remove_file(&path).expect("remove the huge file");
}

#[test]
fn bad_flag_values_name_the_flag() {
    let cases: &[(&[&str], &str)] = &[
        (
            &["reproduce", "--trajectory", "convex", "--kernels", "0"],
            "--kernels 0",
        ),
        (
            &[
                "learn",
                "--model",
                "smp",
                "--trajectory",
                "convex",
                "--noise",
                "-1",
            ],
            "--noise -1",
        ),
        (
            &[
                "learn",
                "--model",
                "dmp",
                "--trajectory",
                "convex",
                "--dt",
                "0",
            ],
            "--dt 0",
        ),
        (
            &[
                "learn",
                "--model",
                "dmp",
                "--trajectory",
                "convex",
                "--steps",
                "0",
            ],
            "--steps 0",
        ),
        (
            &[
                "learn",
                "--model",
                "dmp",
                "--trajectory",
                "convex",
                "--kernels",
                "5001",
            ],
            "--kernels 5001",
        ),
        (
            &[
                "learn",
                "--model",
                "dmp",
                "--trajectory",
                "convex",
                "--goal",
                "1,2,3",
            ],
            "--goal 1,2,3",
        ),
        (
            &[
                "learn",
                "--model",
                "dmp",
                "--trajectory",
                "convex",
                "--goal",
                "1,x",
            ],
            "--goal 1,x",
        ),
        (
            &[
                "learn",
                "--model",
                "smp",
                "--trajectory",
                "convex",
                "--smp-nu",
                "nan",
            ],
            "--smp-nu NaN",
        ),
        (
            &["reproduce", "--trajectory", "convex", "--format", "csv"],
            "--format csv",
        ),
        (
            &[
                "learn",
                "--model",
                "dmp",
                "--trajectory",
                "convex",
                "--kernels",
                "5000",
                "--steps",
                "100000",
            ],
            "too large",
        ),
    ];
    for (args, fragment) in cases {
        assert_bad(&run(args), &args.join(" "), &[fragment]);
    }
}

#[test]
fn usage_errors_exit_2_and_help_exits_0() {
    for args in [
        &["frobnicate"][..],
        &["learn", "--trajectory", "convex"],
        &["learn", "--model", "dmp"],
    ] {
        let out = run(args);
        assert_eq!(out.code, Some(2), "{args:?}: clap usage error");
        assert!(out.stdout.is_empty(), "{args:?}: no stdout");
        assert!(!out.stderr.contains("panicked"), "{args:?}: no panic");
    }
    let out = run(&[
        "learn",
        "--model",
        "dmp",
        "--trajectory",
        "convex",
        "--input",
        "x.csv",
    ]);
    assert_eq!(out.code, Some(2), "--trajectory and --input conflict");
    let out = run(&["--help"]);
    assert_eq!(out.code, Some(0), "--help");
    assert!(
        out.stdout.contains("reproduce"),
        "help lists the subcommands"
    );
}

fn json(out: &Output, what: &str) -> Value {
    assert_eq!(
        out.code,
        Some(0),
        "{what}: exit status (stderr: {})",
        out.stderr
    );
    serde_json::from_str(&out.stdout).expect("valid JSON on stdout")
}

fn number(v: &Value, path: &[&str]) -> f64 {
    path.iter()
        .fold(v, |v, key| &v[*key])
        .as_f64()
        .unwrap_or_else(|| panic!("{path:?} is a number"))
}

fn assert_relative(found: f64, expected: f64, tolerance: f64, what: &str) {
    let rel = ((found - expected) / expected).abs();
    assert!(
        rel <= tolerance,
        "{what}: {found} vs {expected} (relative {rel:e})"
    );
}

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

/// A CSV output as its header and rows of cells.
fn csv_table(out: &Output, what: &str) -> (Vec<String>, Vec<Vec<String>>) {
    assert_eq!(out.code, Some(0), "{what}: {}", out.stderr);
    let mut lines = out.stdout.lines();
    let header = lines
        .next()
        .expect("a header")
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect();
    (header, rows)
}

/// The column `name` of a CSV table.
fn column<'a>(header: &[String], rows: &'a [Vec<String>], name: &str) -> Vec<&'a str> {
    let c = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    rows.iter().map(|r| r[c].as_str()).collect()
}

/// The keys of a JSON object, sorted.
fn keys(v: &Value) -> Vec<String> {
    let mut k: Vec<String> = v.as_object().expect("an object").keys().cloned().collect();
    k.sort();
    k
}

#[test]
fn timing_of_the_paper_channel_is_about_1_1_s_a_saddle() {
    let v = json(
        &run(&["timing", "--kernels", "10", "--format", "json"]),
        "timing json",
    );
    assert_eq!(keys(&v), ["duration_s", "saddles"], "top-level keys");
    assert_eq!(number(&v, &["duration_s"]), 10.0, "duration");
    let saddles = v["saddles"].as_array().expect("saddles");
    assert_eq!(saddles.len(), 10, "one entry per saddle");
    for (i, s) in saddles.iter().enumerate() {
        assert_eq!(
            keys(s),
            [
                "alpha",
                "beta",
                "enter_s",
                "index",
                "measured_s",
                "nu",
                "predicted_s"
            ],
            "saddle keys"
        );
        assert_eq!(s["index"], i, "index");
        assert_eq!(
            (s["alpha"].as_f64(), s["beta"].as_f64(), s["nu"].as_f64()),
            (Some(10.0), Some(1.0), Some(1.2)),
            "the paper's parameters"
        );
    }
    // `docs/reference.md` §6: handovers every 1.10 s, the floor estimate 1.075 s.
    for s in &saddles[1..9] {
        let measured = number(s, &["measured_s"]);
        assert!((measured - 1.10).abs() < 0.02, "measured {measured}");
        let predicted = number(s, &["predicted_s"]);
        assert!((predicted - 1.075).abs() < 0.005, "predicted {predicted}");
    }
    let sum: f64 = saddles.iter().map(|s| number(s, &["measured_s"])).sum();
    assert!((sum - 10.0).abs() < 1e-9, "the dwells fill the run: {sum}");

    // The text form: an aligned row per saddle with the same measured dwell.
    let out = run(&["timing", "--kernels", "10"]);
    assert_eq!(out.code, Some(0), "timing text: {}", out.stderr);
    let rows: Vec<Vec<&str>> = out
        .stdout
        .lines()
        .map(|l| l.split_whitespace().collect::<Vec<_>>())
        .filter(|cells| cells.len() == 7 && cells[0].parse::<usize>().is_ok())
        .collect();
    assert_eq!(rows.len(), 10, "ten rows: {}", out.stdout);
    for row in &rows[1..9] {
        assert_eq!(row[6], "1.097", "measured dwell in the table");
    }
    let widths: Vec<usize> = out.stdout.lines().skip(1).take(11).map(str::len).collect();
    assert!(
        widths.iter().all(|w| *w == widths[0]),
        "aligned: {widths:?}"
    );
}

#[test]
fn timing_with_auto_dwells_gives_20_saddles_half_a_second_each() {
    let v = json(
        &run(&[
            "timing",
            "--kernels",
            "20",
            "--dwell",
            "auto",
            "--format",
            "json",
        ]),
        "timing auto",
    );
    let saddles = v["saddles"].as_array().expect("saddles");
    assert_eq!(saddles.len(), 20, "20 saddles");
    for s in saddles {
        assert!(s["enter_s"].is_f64(), "every saddle leads: {s}");
    }
    // The last saddle of a chain is a sink: only its entry is designed.
    for s in &saddles[..19] {
        let measured = number(s, &["measured_s"]);
        assert!(
            (measured / 0.5 - 1.0).abs() < 0.05,
            "saddle {}: {measured} s",
            s["index"]
        );
    }
    let enter = number(&saddles[19], &["enter_s"]);
    assert!(
        (enter - 9.5).abs() < 0.25,
        "the last saddle enters at {enter}"
    );
    // Away from K = 10 the default is `auto`.
    let default = json(
        &run(&["timing", "--kernels", "20", "--format", "json"]),
        "timing K = 20",
    );
    assert_eq!(default, v, "the default at K = 20 is auto");
    // With --dwell paper, the paper's saddles: only about nine of the 20 ever lead.
    let paper = json(
        &run(&[
            "timing",
            "--kernels",
            "20",
            "--dwell",
            "paper",
            "--format",
            "json",
        ]),
        "timing paper K = 20",
    );
    let never = paper["saddles"]
        .as_array()
        .expect("saddles")
        .iter()
        .filter(|s| s["enter_s"].is_null())
        .count();
    assert!(never >= 5, "the paper's pace leaves saddles idle: {never}");
}

/// `rollout` of the circle, learned, with designed one-second dwells and `extra` flags, as CSV.
fn designed_rollout(extra: &[&str]) -> (Vec<String>, Vec<Vec<String>>) {
    let mut args = vec![
        "rollout",
        "--model",
        "smp",
        "--trajectory",
        "circle",
        "--learn",
        "--dwell",
        "auto",
        "--format",
        "csv",
    ];
    args.extend_from_slice(extra);
    csv_table(&run(&args), &args.join(" "))
}

#[test]
fn a_held_saddle_stays_active_in_the_rollout_and_release_moves_on() {
    let (header, rows) = designed_rollout(&["--hold", "4@4.5:7.5"]);
    let t = column(&header, &rows, "t");
    let active = column(&header, &rows, "active");
    let (free_header, free_rows) = designed_rollout(&[]);
    let free_active = column(&free_header, &free_rows, "active");
    for (k, (t, a)) in t.iter().zip(&active).enumerate() {
        let t: f64 = t.parse().expect("t");
        if (4.5..7.5).contains(&t) {
            assert_eq!(*a, "4", "held at saddle 4 at {t} s");
        }
        if t < 4.5 {
            assert_eq!(*a, free_active[k], "the same run before the hold, {t} s");
        }
    }
    assert_eq!(
        free_active[650], "6",
        "without the hold saddle 6 leads at 6.5 s"
    );
    let next = active[750..]
        .iter()
        .position(|a| *a == "5")
        .expect("saddle 5 takes over after the release");
    assert!(
        next < 150,
        "within about one dwell of the release: {next} steps"
    );
}

#[test]
fn activations_columns_are_k_kernels_and_agree_with_active() {
    let out = run(&[
        "rollout",
        "--model",
        "smp",
        "--trajectory",
        "circle",
        "--kernels",
        "7",
        "--activations",
        "--format",
        "csv",
    ]);
    let (header, rows) = csv_table(&out, "rollout --activations");
    let names: Vec<String> = (0..7).map(|i| format!("a{i}")).collect();
    assert_eq!(
        header[..8],
        ["t", "y0", "y1", "v0", "v1", "f0", "f1", "active"]
    );
    assert_eq!(header[8..], names[..], "a0..a6 after the existing columns");
    assert_eq!(rows.len(), 1001, "steps 0..=N");
    let active = column(&header, &rows, "active");
    for (k, row) in rows[..1000].iter().enumerate() {
        assert_eq!(row.len(), 15, "row {k}");
        let a: Vec<f64> = row[8..].iter().map(|c| c.parse().expect("a_i")).collect();
        let largest = (0..7)
            .max_by(|&i, &j| a[i].total_cmp(&a[j]))
            .expect("seven values");
        assert_eq!(
            active[k],
            largest.to_string(),
            "row {k}: active is the largest a_i"
        );
    }
    assert!(
        rows[1000][7..].iter().all(String::is_empty),
        "no kernels after the last step"
    );

    // JSON: the same data, and nothing new for a DMP without the flag.
    let v = json(
        &run(&[
            "rollout",
            "--model",
            "smp",
            "--trajectory",
            "circle",
            "--kernels",
            "7",
            "--activations",
            "--format",
            "json",
        ]),
        "rollout json --activations",
    );
    assert_eq!(
        v["activations"].as_array().map(Vec::len),
        Some(7),
        "K series"
    );
    assert_eq!(
        v["activations"][6].as_array().map(Vec::len),
        Some(1000),
        "N values"
    );
    assert_eq!(v["active"].as_array().map(Vec::len), Some(1000), "active");
    assert_eq!(
        v["active"][999],
        active[999].parse::<u64>().expect("index"),
        "CSV = JSON"
    );
    let dmp = json(
        &run(&[
            "rollout",
            "--model",
            "dmp",
            "--trajectory",
            "convex",
            "--format",
            "json",
        ]),
        "dmp json",
    );
    assert!(
        dmp.get("active").is_none() && dmp.get("activations").is_none(),
        "DMP unchanged"
    );
}

#[test]
fn a_cycle_over_3_periods_has_3_times_the_rows_and_repeats() {
    let (header, rows) = designed_rollout(&["--topology", "cycle", "--periods", "3"]);
    assert_eq!(rows.len(), 3001, "steps 0..=3N");
    let t = column(&header, &rows, "t");
    assert_eq!(t[3000].parse::<f64>().expect("t"), 30.0, "three periods");
    let active = column(&header, &rows, "active");
    let (y0, y1) = (column(&header, &rows, "y0"), column(&header, &rows, "y1"));
    let point =
        |k: usize| -> (f64, f64) { (y0[k].parse().expect("y0"), y1[k].parse().expect("y1")) };
    let mut worst: f64 = 0.0;
    for k in 0..1000 {
        let (a, b) = (point(1000 + k), point(2000 + k));
        worst = worst.max((a.0 - b.0).hypot(a.1 - b.1));
    }
    assert!(
        worst < 0.01,
        "period 3 repeats period 2 within 1 % of the circle: {worst}"
    );
    assert_eq!(active[1500], active[2500], "the same saddle a period later");
    assert_eq!(active[2950], "9", "the last saddle closes each period");
    assert_eq!(active[2050], "0", "the first opens the next");
}

/// The largest rms distance between the positions of two consecutive periods after the first
/// (which starts from rest), over the size of the path (its bounding box's diagonal), of the
/// learned circle on a cycle run for 4 periods with `extra` flags.
fn period_drift(extra: &[&str]) -> f64 {
    let mut args = vec![
        "rollout",
        "--model",
        "smp",
        "--trajectory",
        "circle",
        "--learn",
        "--topology",
        "cycle",
        "--periods",
        "4",
        "--format",
        "csv",
    ];
    args.extend_from_slice(extra);
    let (header, rows) = csv_table(&run(&args), &args.join(" "));
    let parse = |c: &[&str]| c.iter().map(|v| v.parse().expect("a number")).collect();
    let y0: Vec<f64> = parse(&column(&header, &rows, "y0"));
    let y1: Vec<f64> = parse(&column(&header, &rows, "y1"));
    let n = 1000;
    let extent = |v: &[f64]| {
        v[..n].iter().copied().fold(f64::MIN, f64::max)
            - v[..n].iter().copied().fold(f64::MAX, f64::min)
    };
    let size = extent(&y0).hypot(extent(&y1));
    (1..3)
        .map(|p| {
            let sum: f64 = (0..n)
                .map(|k| {
                    let (a, b) = (p * n + k, (p + 1) * n + k);
                    (y0[a] - y0[b]).powi(2) + (y1[a] - y1[b]).powi(2)
                })
                .sum();
            (sum / n as f64).sqrt() / size
        })
        .fold(0.0, f64::max)
}

#[test]
fn a_learned_cycle_repeats_its_period_by_default() {
    // A cycle's default timing is fitted: its period is the demonstration's.
    let default = period_drift(&[]);
    let paper = period_drift(&["--dwell", "paper", "--grid", "script"]);
    assert!(default < 0.002, "period-to-period drift {default}");
    assert!(
        paper > 0.05,
        "the paper's timing does not fit a 10 s period: {paper}"
    );
    assert_eq!(
        run(&[
            "rollout",
            "--model",
            "smp",
            "--trajectory",
            "circle",
            "--learn",
            "--topology",
            "cycle",
            "--format",
            "csv"
        ])
        .stdout,
        run(&[
            "rollout",
            "--model",
            "smp",
            "--trajectory",
            "circle",
            "--learn",
            "--topology",
            "cycle",
            "--format",
            "csv",
            "--dwell",
            "auto",
            "--grid",
            "script"
        ])
        .stdout,
        "the default of a cycle at K = 10: fitted, on the path's points"
    );
}

#[test]
fn the_defaults_are_flags_and_the_dmp_ignores_the_smps() {
    let learn = |extra: &[&str]| {
        let mut args = vec!["learn", "--trajectory", "heart", "--format", "json"];
        args.extend_from_slice(extra);
        let out = run(&args);
        assert_eq!(out.code, Some(0), "{args:?}: {}", out.stderr);
        out.stdout
    };
    let smp = ["--model", "smp"];
    let dmp = ["--model", "dmp"];
    for (k, timing, grid) in [
        ("10", "paper", "script"),
        ("100", "auto", "steps"),
        // 170 saddles cannot fill 10 s: the default falls back to the paper's parameters.
        ("170", "paper", "steps"),
    ] {
        let kernels = ["--kernels", k];
        assert_eq!(
            learn(&[&smp[..], &kernels].concat()),
            learn(&[&smp[..], &kernels, &["--dwell", timing, "--grid", grid]].concat()),
            "SMP, K = {k}"
        );
        assert_eq!(
            learn(&[&dmp[..], &kernels].concat()),
            learn(&[&dmp[..], &kernels, &["--grid", grid]].concat()),
            "DMP, K = {k}"
        );
        // The same DMP whatever the SMP's topology (whose default timing differs).
        assert_eq!(
            learn(&[&dmp[..], &kernels].concat()),
            learn(
                &[
                    &dmp[..],
                    &kernels,
                    &["--topology", "cycle", "--smp-nu", "1.5"]
                ]
                .concat()
            ),
            "DMP, K = {k}, other SMP settings"
        );
    }
    // An explicit timing that cannot be designed is refused, not replaced.
    let out = run(&[
        "learn",
        "--model",
        "smp",
        "--trajectory",
        "heart",
        "--kernels",
        "170",
        "--dwell",
        "auto",
    ]);
    assert_eq!(out.code, Some(2), "refused");
    // The heart's DMP at K = 100 and 170 on the default grid: thousands, not 10^5.
    for k in ["100", "170"] {
        let out = run(&[
            "rollout",
            "--model",
            "dmp",
            "--trajectory",
            "heart",
            "--learn",
            "--kernels",
            k,
        ]);
        let cost: f64 = out
            .stdout
            .lines()
            .next()
            .and_then(|l| l.rsplit(' ').next())
            .and_then(|c| c.parse().ok())
            .expect("the script cost");
        assert!((1_000.0..10_000.0).contains(&cost), "K = {k}: {cost}");
    }
}

#[test]
fn bad_timing_flags_exit_2_with_one_line() {
    let smp: &[&str] = &["--model", "smp", "--trajectory", "circle"];
    let dmp: &[&str] = &["--model", "dmp", "--trajectory", "circle"];
    let cases: &[(&str, &[&str], &[&str], &str)] = &[
        (
            "rollout",
            dmp,
            &["--dwell", "auto"],
            "--dwell: a DMP has no saddles",
        ),
        (
            "learn",
            dmp,
            &["--dwell", "0.5"],
            "--dwell: a DMP has no saddles",
        ),
        (
            "rollout",
            dmp,
            &["--hold", "1@0:1"],
            "--hold: a DMP has no saddles",
        ),
        ("rollout", smp, &["--hold", "3@2:1"], "--hold 3@2:1: "),
        ("rollout", smp, &["--hold", "10@1:2"], "--hold 10@1:2: "),
        (
            "rollout",
            smp,
            &["--hold", "3"],
            "--hold 3: expected I@T0:T1",
        ),
        ("rollout", smp, &["--dwell", "0"], "--dwell 0: "),
        (
            "learn",
            smp,
            &["--dwell", "1,2"],
            "--dwell 1,2: wrong number",
        ),
        ("rollout", smp, &["--dwell", "soon"], "--dwell soon: "),
        ("rollout", smp, &["--periods", "0"], "--periods 0: "),
        (
            "rollout",
            smp,
            &["--topology", "cycle", "--kernels", "2"],
            "at least 3 saddles",
        ),
        (
            "learn",
            smp,
            &["--hold", "1@0:1"],
            "--hold: holds shape a run",
        ),
        ("rollout", smp, &["--dwell", "0.05"], "--dwell 0.05: saddle"),
    ];
    for (command, task, extra, fragment) in cases {
        let mut args = vec![*command];
        args.extend_from_slice(task);
        args.extend_from_slice(extra);
        assert_bad(&run(&args), &args.join(" "), &[fragment]);
    }
    let w = temp_path("timing-weights.json");
    std::fs::write(&w, format!("{{\"weights\": [{0:?}, {0:?}]}}", [0.0; 10])).expect("write");
    let w = w.display().to_string();
    for extra in [
        &["--dwell", "1,2"][..],
        &["--hold", "3@2:1"],
        &["--periods", "0"],
    ] {
        let mut args = vec![
            "eval",
            "--model",
            "smp",
            "--trajectory",
            "circle",
            "--weights",
            &w,
        ];
        args.extend_from_slice(extra);
        assert_bad(&run(&args), &args.join(" "), &[extra[0]]);
    }
    for extra in [
        &["--dwell", "0"][..],
        &["--kernels", "2", "--topology", "cycle"],
        &["--format", "csv"],
        &["--kernels", "0"],
    ] {
        let mut args = vec!["timing"];
        args.extend_from_slice(extra);
        assert_bad(&run(&args), &args.join(" "), &[]);
    }
}
