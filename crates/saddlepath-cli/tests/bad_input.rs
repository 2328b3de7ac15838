//! The `saddlepath` binary on bad input: the corpus of bad files in `tests/fixtures/bad` (each
//! fails with one line naming the file), missing and oversized files, bad flag values, usage errors.

mod support;

use support::*;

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
    (
        "network-self-edge.json",
        "saddle 1: an edge from a saddle to itself",
    ),
    (
        "network-unreachable.json",
        "saddle 3: no route from the start",
    ),
    ("network-bad-route.json", "route 1 is not a walk"),
    ("network-unknown-field.json", "unknown field `links`"),
    ("network-edge-out-of-range.json", "beyond the network's K"),
    (
        "network-slow-successor.json",
        "saddle 0: the next saddle's alpha",
    ),
];

/// The command a bad fixture is run with.
fn bad_command(file: &Path) -> Vec<String> {
    let name = file.file_name().and_then(OsStr::to_str).unwrap_or_default();
    let file = file.display().to_string();
    let args: &[&str] = if name.starts_with("network-") {
        &[
            "rollout",
            "--model",
            "smp",
            "--trajectory",
            "convex",
            "--network",
        ]
    } else if name.starts_with("weights-") {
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
