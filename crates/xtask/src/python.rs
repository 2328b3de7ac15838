//! `cargo xtask test`'s Python steps: the `saddlepath` wheel (`crates/saddlepath-py`) built with
//! maturin and tested with pytest, beside movement_primitives, in a virtual environment of its
//! own (`target/python-venv`) holding the pinned tools of the crate's `requirements-test.txt`.
//!
//! The wheel is built with the `wheel` cargo profile (thin LTO, 16 codegen units: see the
//! workspace `Cargo.toml`), so the step adds little to a CI run. It needs a `python3` (3.9 or
//! newer, with `venv` and `pip`) on `PATH` and the package index reachable.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::steps::Steps;
use crate::{Result, cmd};

/// The crate of the Python package.
const CRATE_DIR: &str = "crates/saddlepath-py";

/// Its pinned test tools.
const REQUIREMENTS: &str = "requirements-test.txt";

/// Builds the wheel, installs it into the environment and runs the package's tests.
pub fn test(steps: &mut Steps, root: &Path) -> Result {
    let target = root.join("target");
    let venv = target.join("python-venv");
    let python = venv.join("bin").join("python");
    let crate_dir = root.join(CRATE_DIR);
    steps.run("setup: Python environment", || {
        setup(&venv, &python, &crate_dir)
    })?;
    let wheels = target.join("python-wheels");
    let wheel = steps.run("Python wheel (maturin)", || {
        build_wheel(&venv, &python, &crate_dir, &wheels)
    })?;
    steps.run("Python tests (pytest)", || {
        cmd::run(
            Command::new(&python)
                .args([
                    "-m",
                    "pip",
                    "install",
                    "--quiet",
                    "--no-deps",
                    "--force-reinstall",
                ])
                .arg(&wheel),
        )?;
        cmd::run(
            Command::new(&python)
                .args(["-m", "pytest", "-p", "no:cacheprovider"])
                .arg(crate_dir.join("tests"))
                .current_dir(&crate_dir),
        )
    })
}

/// Makes the environment if it is missing and installs the pinned tools when the requirements
/// changed since the last install (a copy of them is kept in the environment as its stamp).
fn setup(venv: &Path, python: &Path, crate_dir: &Path) -> Result {
    if !python.exists() {
        let interpreter = cmd::find_on_path("python3").ok_or(
            "`python3` is not on PATH: the Python package's tests need CPython 3.9 or newer",
        )?;
        cmd::run(Command::new(interpreter).args(["-m", "venv"]).arg(venv))?;
    }
    let requirements = crate_dir.join(REQUIREMENTS);
    let wanted = fs::read_to_string(&requirements)
        .map_err(|e| format!("cannot read {}: {e}", requirements.display()))?;
    let stamp = venv.join("installed-requirements.txt");
    if fs::read_to_string(&stamp).ok().as_deref() == Some(wanted.as_str()) {
        println!("pinned Python tools already installed");
        return Ok(());
    }
    cmd::run(
        Command::new(python)
            .args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "--disable-pip-version-check",
                "-r",
            ])
            .arg(&requirements),
    )?;
    fs::write(&stamp, wanted).map_err(|e| format!("cannot write {}: {e}", stamp.display()))
}

/// `maturin build` into a fresh `wheels` folder; returns the wheel's path.
fn build_wheel(venv: &Path, python: &Path, crate_dir: &Path, wheels: &Path) -> Result<PathBuf> {
    if wheels.exists() {
        fs::remove_dir_all(wheels)
            .map_err(|e| format!("cannot clear {}: {e}", wheels.display()))?;
    }
    cmd::run(
        Command::new(venv.join("bin").join("maturin"))
            .args(["build", "--locked", "--interpreter"])
            .arg(python)
            .arg("--out")
            .arg(wheels)
            .arg("--manifest-path")
            .arg(crate_dir.join("Cargo.toml")),
    )?;
    let entries =
        fs::read_dir(wheels).map_err(|e| format!("cannot list {}: {e}", wheels.display()))?;
    entries
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .find(|path| path.extension().is_some_and(|ext| ext == "whl"))
        .ok_or_else(|| format!("maturin left no wheel in {}", wheels.display()))
}
