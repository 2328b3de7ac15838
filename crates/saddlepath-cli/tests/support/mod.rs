//! What the `saddlepath` binary's integration tests share: running it, reading its JSON and CSV,
//! and the shape of a bad-input error. Each test file takes it in with `mod support;`.
#![allow(dead_code)] // each test file uses a different part

pub use std::ffi::OsStr;
pub use std::path::{Path, PathBuf};
use std::process::Command;

pub use serde_json::Value;

pub const BIN: &str = env!("CARGO_BIN_EXE_saddlepath");

pub struct Output {
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
}

pub fn run<S: AsRef<OsStr>>(args: &[S]) -> Output {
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

pub fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures")
}

pub fn temp_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("cli-{}-{name}", std::process::id()))
}

/// Exit status 2, nothing on stdout, one stderr line `error: ...` containing every fragment.
pub fn assert_bad(out: &Output, what: &str, fragments: &[&str]) {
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

pub fn json(out: &Output, what: &str) -> Value {
    assert_eq!(
        out.code,
        Some(0),
        "{what}: exit status (stderr: {})",
        out.stderr
    );
    serde_json::from_str(&out.stdout).expect("valid JSON on stdout")
}

pub fn number(v: &Value, path: &[&str]) -> f64 {
    path.iter()
        .fold(v, |v, key| &v[*key])
        .as_f64()
        .unwrap_or_else(|| panic!("{path:?} is a number"))
}

pub fn assert_relative(found: f64, expected: f64, tolerance: f64, what: &str) {
    let rel = ((found - expected) / expected).abs();
    assert!(
        rel <= tolerance,
        "{what}: {found} vs {expected} (relative {rel:e})"
    );
}

/// A CSV output as its header and rows of cells.
pub fn csv_table(out: &Output, what: &str) -> (Vec<String>, Vec<Vec<String>>) {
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
pub fn column<'a>(header: &[String], rows: &'a [Vec<String>], name: &str) -> Vec<&'a str> {
    let c = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    rows.iter().map(|r| r[c].as_str()).collect()
}

/// The keys of a JSON object, sorted.
pub fn keys(v: &Value) -> Vec<String> {
    let mut k: Vec<String> = v.as_object().expect("an object").keys().cloned().collect();
    k.sort();
    k
}
