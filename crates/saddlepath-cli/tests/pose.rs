//! `--pose` (`docs/reference.md` §9): the pose presets in `examples/poses/` (generated here), the
//! bad pose files of `tests/fixtures/bad-poses/`, and `learn`, `eval`, `rollout`, `timing` on a
//! pose file.

mod support;

use std::f64::consts::PI;

use saddlepath::pose::{self, DQuat, DVec3, Pose, quat};
use support::*;

/// Minimum-jerk progress `s(u)` from 0 to 1.
fn smooth(u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    u * u * u * (10.0 - 15.0 * u + 6.0 * u * u)
}

/// The progress of the phase `[a, b]` of the motion at `u`.
fn phase(u: f64, a: f64, b: f64) -> f64 {
    smooth((u - a) / (b - a))
}

fn about(axis: DVec3, angle: f64) -> DQuat {
    quat::from_rotation_vector(axis * angle)
}

/// The samples of each preset.
const SAMPLES: usize = 201;

/// A pick-and-place: down onto the part, lift, carry it across turning the wrist a quarter
/// turn about the vertical, set it down; the gripper points down throughout. 4 s at a constant
/// pace (no `t` column).
fn pick_and_place() -> (Option<Vec<f64>>, Vec<Pose>) {
    let down = about(DVec3::X, PI);
    let poses = (0..SAMPLES)
        .map(|j| {
            let u = j as f64 / (SAMPLES - 1) as f64;
            let carry = phase(u, 0.25, 0.8);
            let lift = phase(u, 0.15, 0.35) - phase(u, 0.7, 0.9);
            let approach = 1.0 - phase(u, 0.0, 0.15);
            let position = DVec3::new(
                0.35,
                -0.2 + 0.45 * carry,
                0.05 + 0.2 * lift + 0.1 * approach,
            );
            Pose {
                position,
                orientation: quat::mul(about(DVec3::Z, 0.5 * PI * carry), down),
            }
        })
        .collect();
    (None, poses)
}

/// Pouring: carry a cup over a glass, tip it 110 degrees about its side axis, tip it back to
/// 20 degrees; recorded with a `t` column at a varying pace (slower while pouring).
fn pouring() -> (Option<Vec<f64>>, Vec<Pose>) {
    let mut times = Vec::with_capacity(SAMPLES);
    let poses = (0..SAMPLES)
        .map(|j| {
            let u = j as f64 / (SAMPLES - 1) as f64;
            // A robot's clock: 5 s, with the samples denser in time around the pour.
            times.push(5.0 * (u + 0.05 * (2.0 * PI * u).sin()));
            let carry = phase(u, 0.0, 0.4);
            let tip = 110.0_f64.to_radians() * phase(u, 0.4, 0.7)
                - 90.0_f64.to_radians() * phase(u, 0.7, 1.0);
            let position = DVec3::new(
                0.2 + 0.25 * carry,
                0.1 * (PI * carry).sin(),
                0.3 + 0.05 * phase(u, 0.4, 0.7),
            );
            Pose {
                position,
                orientation: about(DVec3::Y, tip),
            }
        })
        .collect();
    (Some(times), poses)
}

/// A screw-in: a helix of 1.25 turns descending 4 cm about a vertical axis, the gripper
/// turning 144 degrees about it (within half a turn of the goal, as the log map needs),
/// pointing down; 3 s at a constant pace.
fn screw_in() -> (Option<Vec<f64>>, Vec<Pose>) {
    let down = about(DVec3::X, PI);
    let poses = (0..SAMPLES)
        .map(|j| {
            let u = j as f64 / (SAMPLES - 1) as f64;
            let s = smooth(u);
            let angle = 2.5 * PI * s;
            let position = DVec3::new(
                0.4 + 0.02 * angle.cos(),
                0.02 * angle.sin(),
                0.12 - 0.04 * s,
            );
            Pose {
                position,
                orientation: quat::mul(about(DVec3::Z, 0.8 * PI * s), down),
            }
        })
        .collect();
    (None, poses)
}

type Generator = fn() -> (Option<Vec<f64>>, Vec<Pose>);

const PRESETS: [(&str, Generator); 3] = [
    ("pick-and-place.csv", pick_and_place),
    ("pouring.csv", pouring),
    ("screw-in.csv", screw_in),
];

fn preset_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/poses")
}

fn bad_dir() -> PathBuf {
    fixtures().join("bad-poses")
}

/// The generator of `examples/poses/`: this test checks the files against it, and with
/// `SADDLEPATH_WRITE_POSE_PRESETS=1` writes them.
#[test]
fn the_pose_presets_are_what_the_generator_makes() {
    for (name, generate) in PRESETS {
        let (times, poses) = generate();
        let path = preset_dir().join(name);
        if std::env::var_os("SADDLEPATH_WRITE_POSE_PRESETS").is_some() {
            let text = pose::csv::write(times.as_deref(), &poses);
            std::fs::write(&path, text).expect("writes the preset");
        }
        let text = std::fs::read_to_string(&path).expect("the preset exists");
        let parsed = pose::csv::parse(&text).expect("parses");
        assert!(parsed.warnings.is_empty(), "{name}: {:?}", parsed.warnings);
        assert_eq!(parsed.times.is_some(), times.is_some(), "{name}");
        assert_eq!(parsed.poses.len(), poses.len(), "{name}");
        for (a, b) in parsed.poses.iter().zip(&poses) {
            assert!((a.position - b.position).length() < 1e-12, "{name}");
            assert!(
                quat::angle_between(a.orientation, b.orientation) < 1e-12,
                "{name}"
            );
        }
        for (a, b) in parsed.times.iter().flatten().zip(times.iter().flatten()) {
            assert!((a - b).abs() < 1e-12, "{name}");
        }
        let demo = parsed.trajectory().expect("a demonstration");
        // Within half a turn of the goal everywhere: the log map's range.
        let goal = demo.goal().orientation;
        let widest = demo
            .poses()
            .iter()
            .map(|p| quat::angle_between(p.orientation, goal))
            .fold(0.0, f64::max);
        assert!(widest < 0.9 * PI, "{name}: {widest} rad from the goal");
    }
}

/// Each bad pose file and what its one-line error says.
const BAD_POSE_FIXTURES: &[(&str, &str)] = &[
    ("zero-quaternion.csv", "line 3: the quaternion is zero"),
    ("nan-quaternion.csv", "line 2: the quaternion is not finite"),
    (
        "infinite-position.csv",
        "line 3: cell 2 is not a finite number",
    ),
    (
        "wrong-columns.csv",
        "line 3: 6 cells where a pose row has 7",
    ),
    (
        "mixed-2d.csv",
        "line 4: 2 cells, a point of a path, in a file of poses (line 2 is a pose): the file mixes 2-D points and poses",
    ),
    ("planar.csv", "line 2: 2 cells where a pose row has 7"),
    (
        "times-not-increasing.csv",
        "line 4: the time is not later than the one before",
    ),
    (
        "times-without-header.csv",
        "start the file with the header t,x,y,z,qw,qx,qy,qz",
    ),
    ("bad-header.csv", "line 1: a header of 3 cells"),
    ("not-a-number.csv", "line 2: \"abc\" is not a number"),
    ("one-position.csv", "not a usable demonstration"),
    ("empty.csv", "the file is empty"),
    ("comments-only.csv", "no pose rows"),
];

#[test]
fn every_bad_pose_file_is_listed_and_fails_with_one_line_naming_file_and_line() {
    let mut on_disk: Vec<String> = std::fs::read_dir(bad_dir())
        .expect("tests/fixtures/bad-poses exists")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    on_disk.sort();
    let mut listed: Vec<String> = BAD_POSE_FIXTURES
        .iter()
        .map(|(f, _)| (*f).to_owned())
        .collect();
    listed.sort();
    assert_eq!(on_disk, listed, "the files in bad-poses/ and the list");
    for (name, problem) in BAD_POSE_FIXTURES {
        let path = bad_dir().join(name);
        for command in ["learn", "rollout"] {
            let out = run(&[
                OsStr::new(command),
                OsStr::new("--model"),
                OsStr::new("smp"),
                OsStr::new("--pose"),
                OsStr::new("--input"),
                path.as_os_str(),
            ]);
            assert_bad(&out, name, &[name, problem]);
        }
    }
}

fn preset(name: &str) -> PathBuf {
    preset_dir().join(name)
}

#[test]
fn a_non_unit_quaternion_is_normalised_and_said_so() {
    let path = temp_path("pose-non-unit.csv");
    std::fs::write(
        &path,
        "x,y,z,qw,qx,qy,qz\n0,0,0,1,0,0,0\n0.1,0,0,2,0,0,0\n0.2,0.1,0,0.9,0,0,0.1\n",
    )
    .expect("writes");
    let out = run(&[
        OsStr::new("rollout"),
        OsStr::new("--model"),
        OsStr::new("dmp"),
        OsStr::new("--pose"),
        OsStr::new("--input"),
        path.as_os_str(),
        OsStr::new("--learn"),
        OsStr::new("--format"),
        OsStr::new("json"),
    ]);
    let v = json(&out, "non-unit");
    let warnings = v["warnings"].as_array().expect("warnings");
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    assert!(
        warnings[0]
            .as_str()
            .is_some_and(|w| w.contains("line 3") && w.contains("normalised"))
    );
    assert!(
        out.stderr.contains("warning:") && out.stderr.contains("line 4"),
        "{}",
        out.stderr
    );
    let _ = std::fs::remove_file(&path);
}

#[test]
fn rollout_csv_and_json_have_the_pose_columns_and_follow_the_demonstration() {
    let file = preset("pick-and-place.csv");
    let args = |format: &str| {
        vec![
            OsStr::new("rollout").to_owned(),
            "--model".into(),
            "smp".into(),
            "--pose".into(),
            "--input".into(),
            file.clone().into_os_string(),
            "--learn".into(),
            "--method".into(),
            "rollout-fit".into(),
            "-k".into(),
            "20".into(),
            "--activations".into(),
            "--format".into(),
            format.into(),
        ]
    };
    let out = run(&args("csv"));
    let (header, rows) = csv_table(&out, "pose csv");
    let mut expected: Vec<String> = "t,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz,active"
        .split(',')
        .map(str::to_owned)
        .collect();
    expected.extend((0..20).map(|i| format!("a{i}")));
    assert_eq!(header, expected);
    assert_eq!(rows.len(), 1001, "steps 0..=N");
    let v = json(&run(&args("json")), "pose json");
    for key in [
        "t", "x", "y", "z", "qw", "qx", "qy", "qz", "vx", "vy", "vz", "wx", "wy", "wz",
    ] {
        assert_eq!(v[key].as_array().map(Vec::len), Some(1001), "{key}");
    }
    assert_eq!(
        v["weights"].as_array().map(Vec::len),
        Some(6),
        "6 rows of weights"
    );
    assert_eq!(v["activations"].as_array().map(Vec::len), Some(20));
    // The CSV and the JSON agree, and the end is near the goal pose.
    let qz = column(&header, &rows, "qz");
    assert_eq!(
        qz[1000].parse::<f64>().expect("number"),
        v["qz"][1000].as_f64().expect("number")
    );
    let text = std::fs::read_to_string(&file).expect("reads");
    let goal = *pose::csv::parse(&text)
        .expect("parses")
        .poses
        .last()
        .expect("rows");
    let n = 1000;
    let end = Pose {
        position: DVec3::new(
            v["x"][n].as_f64().expect("x"),
            v["y"][n].as_f64().expect("y"),
            v["z"][n].as_f64().expect("z"),
        ),
        orientation: DQuat::from_xyzw(
            v["qx"][n].as_f64().expect("qx"),
            v["qy"][n].as_f64().expect("qy"),
            v["qz"][n].as_f64().expect("qz"),
            v["qw"][n].as_f64().expect("qw"),
        ),
    };
    assert!(
        (end.position - goal.position).length() < 5e-3,
        "{end:?} vs {goal:?}"
    );
    assert!(
        quat::angle_between(end.orientation, goal.orientation) < 1e-2,
        "{end:?} vs {goal:?}"
    );
}

#[test]
fn learn_then_eval_and_timing_keyframes_on_every_preset() {
    for (name, _) in PRESETS {
        let file = preset(name);
        for model in ["dmp", "smp"] {
            let weights = temp_path(&format!("pose-weights-{model}-{name}.json"));
            let out = run(&[
                OsStr::new("learn"),
                OsStr::new("--model"),
                OsStr::new(model),
                OsStr::new("--pose"),
                OsStr::new("--input"),
                file.as_os_str(),
                OsStr::new("--method"),
                OsStr::new("rollout-fit"),
                OsStr::new("-k"),
                OsStr::new("30"),
                OsStr::new("--format"),
                OsStr::new("json"),
            ]);
            let v = json(&out, name);
            assert_eq!(v["weights"].as_array().map(Vec::len), Some(6), "{name}");
            std::fs::write(&weights, &out.stdout).expect("writes");
            let out = run(&[
                OsStr::new("eval"),
                OsStr::new("--model"),
                OsStr::new(model),
                OsStr::new("--pose"),
                OsStr::new("--input"),
                file.as_os_str(),
                OsStr::new("--weights"),
                weights.as_os_str(),
                OsStr::new("--format"),
                OsStr::new("json"),
            ]);
            let v = json(&out, name);
            let position = number(&v, &["accuracy", "position_relative"]);
            let orientation = number(&v, &["accuracy", "orientation_rad"]);
            eprintln!("{name} {model}: {position:e} of the size, {orientation:e} rad");
            assert!(position < 2e-2 && orientation < 2e-2, "{name} {model}: {v}");
            assert!(number(&v, &["cost", "orientation"]) >= 0.0);
            let _ = std::fs::remove_file(&weights);
        }
        let out = run(&[
            OsStr::new("timing"),
            OsStr::new("-k"),
            OsStr::new("8"),
            OsStr::new("--pose"),
            OsStr::new("--input"),
            file.as_os_str(),
            OsStr::new("--format"),
            OsStr::new("json"),
        ]);
        let v = json(&out, name);
        let keyframes = v["keyframes"].as_array().expect("keyframes");
        assert_eq!(keyframes.len(), 8, "{name}");
        assert_eq!(
            v["saddles"].as_array().map(Vec::len),
            Some(8),
            "the timing too"
        );
    }
}

#[test]
fn pose_flags_are_checked() {
    let file = preset("screw-in.csv");
    // --pose needs a file; ridge is not for poses; a pose goal has 3 or 7 numbers.
    let out = run(&[
        "learn",
        "--model",
        "dmp",
        "--pose",
        "--trajectory",
        "circle",
    ]);
    assert_eq!(out.code, Some(2), "{}", out.stderr);
    let out = run(&[
        OsStr::new("learn"),
        OsStr::new("--model"),
        OsStr::new("dmp"),
        OsStr::new("--pose"),
        OsStr::new("--input"),
        file.as_os_str(),
        OsStr::new("--method"),
        OsStr::new("ridge"),
    ]);
    assert_bad(&out, "ridge", &["--method ridge", "not poses"]);
    let out = run(&[
        OsStr::new("learn"),
        OsStr::new("--model"),
        OsStr::new("dmp"),
        OsStr::new("--pose"),
        OsStr::new("--input"),
        file.as_os_str(),
        OsStr::new("--goal"),
        OsStr::new("1,2"),
    ]);
    assert_bad(&out, "goal", &["--goal 1,2", "x,y,z or x,y,z,qw,qx,qy,qz"]);
    let out = run(&[
        OsStr::new("learn"),
        OsStr::new("--model"),
        OsStr::new("dmp"),
        OsStr::new("--pose"),
        OsStr::new("--input"),
        file.as_os_str(),
        OsStr::new("--goal"),
        OsStr::new("0,0,0,0,0,0,0"),
    ]);
    assert_bad(&out, "zero goal", &["--goal", "zero quaternion"]);
}

#[test]
fn designed_timing_holds_and_cycles_run_poses_too() {
    let file = preset("screw-in.csv");
    let base = [
        "rollout", "--model", "smp", "--pose", "--learn", "-k", "12", "--format", "csv",
    ];
    let with = |extra: &[&str]| {
        let mut args: Vec<std::ffi::OsString> = base.iter().map(|a| (*a).into()).collect();
        args.push("--input".into());
        args.push(file.clone().into_os_string());
        args.extend(extra.iter().map(|a| (*a).into()));
        run(&args)
    };
    let (header, rows) = csv_table(
        &with(&["--topology", "cycle", "--periods", "2"]),
        "a cycle twice",
    );
    assert_eq!(rows.len(), 2001, "two periods of 1000 steps");
    let qw = column(&header, &rows, "qw");
    assert!(
        qw.iter()
            .all(|v| v.parse::<f64>().is_ok_and(f64::is_finite))
    );
    // A hold of saddle 5 parks the gripper: the pose barely moves in the last second of it.
    let (header, rows) = csv_table(&with(&["--dwell", "0.8", "--hold", "5@4:9"]), "a hold");
    let cells = |name: &str| -> Vec<f64> {
        column(&header, &rows, name)
            .iter()
            .map(|v| v.parse().expect("number"))
            .collect()
    };
    let (x, qz) = (cells("x"), cells("qz"));
    assert!(
        (x[900] - x[800]).abs() < 1e-4,
        "parked: {} vs {}",
        x[800],
        x[900]
    );
    assert!(
        (qz[900] - qz[800]).abs() < 1e-4,
        "parked: {} vs {}",
        qz[800],
        qz[900]
    );
    let active = column(&header, &rows, "active");
    assert_eq!(active[850], "5", "the held saddle leads");
}
