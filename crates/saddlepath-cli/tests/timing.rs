//! The `saddlepath` binary's SMP timing: designed dwells, holds, activations, cycles and their
//! flags.

mod support;

use support::*;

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
