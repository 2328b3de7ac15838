//! `cargo xtask test` and `cargo xtask bench`: every check in order, fastest first, each one timed;
//! the first failure stops the run. Tools are set up just before the first step that needs them.
//! `test --long` adds many more property-test cases and the fuzz targets.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::setup::{self, WASM_TARGET, WebTools};
use crate::steps::Steps;
use crate::{Result, cmd, e2e, lockfile, performance, site};

/// Test-size knobs for `--long` (the property suites read `PROPTEST_CASES`). Without `--long`
/// nothing is set: the tests pick their own defaults.
const LONG_ENV: [(&str, &str); 1] = [("PROPTEST_CASES", "100000")];

/// Seconds each fuzz target runs in `cargo xtask test --long`.
const FUZZ_SECONDS: u32 = 20;

/// The nested workspace of the fuzz targets.
const FUZZ_DIR: &str = "fuzz";

/// The nested workspace of the `no_std` probe.
const NO_STD_PROBE_DIR: &str = "tests/no_std_probe";

/// The `cargo xtask test` pipeline. Every cargo build, check, test, clippy and doc runs with
/// `--locked`, so CI builds exactly the versions in `Cargo.lock`.
pub fn test(root: &Path, long: bool) -> Result {
    let mut steps = Steps::new();
    let runtime_dir = RuntimeDir::create(root)?;
    let cargo = |args: &[&str]| {
        let mut command = cmd::cargo();
        command.args(args).current_dir(root);
        command
    };
    let with_test_env = |mut command: Command| {
        command.env("XDG_RUNTIME_DIR", &runtime_dir.0);
        if long {
            command.envs(LONG_ENV);
        }
        command
    };

    steps.run("setup: rustfmt, clippy", || setup::rust_components(root))?;
    steps.run("fmt", || cmd::run(&mut cargo(&["fmt", "--all", "--check"])))?;
    steps.run("clippy (host)", || {
        cmd::run(&mut cargo(&[
            "clippy",
            "--locked",
            "--workspace",
            "--all-targets",
            "--",
            "-D",
            "warnings",
        ]))
    })?;
    steps.run("setup: wasm32 target", || setup::wasm_target(root))?;
    steps.run("clippy (wasm32)", || {
        cmd::run(&mut cargo(&[
            "clippy",
            "--locked",
            "-p",
            "saddlepath",
            "-p",
            "saddlepath-linalg",
            "-p",
            "saddlepath-app",
            "--target",
            WASM_TARGET,
            "--",
            "-D",
            "warnings",
        ]))
    })?;
    steps.run("doc", || {
        cmd::run(
            cargo(&["doc", "--locked", "--workspace", "--no-deps"])
                .env("RUSTDOCFLAGS", "-D warnings"),
        )
    })?;
    let browser = steps.run("setup: Chromium", setup::browser)?;
    steps.run("native tests", || {
        cmd::run(&mut with_test_env(cargo(&[
            "test",
            "--locked",
            "--workspace",
        ])))
    })?;
    crate::python::test(&mut steps, root)?;
    steps.run("library without default features", || {
        cmd::run(&mut with_test_env(cargo(&[
            "test",
            "--locked",
            "-p",
            "saddlepath",
            "--no-default-features",
        ])))
    })?;
    steps.run("no_std probe (wasm32)", || {
        lockfile::seed_nested(root, NO_STD_PROBE_DIR)?;
        cmd::run(
            cargo(&[
                "check",
                "--locked",
                "--target",
                WASM_TARGET,
                "--manifest-path",
            ])
            .arg(root.join(NO_STD_PROBE_DIR).join("Cargo.toml")),
        )
    })?;
    let wasm_bindgen = steps.run("setup: wasm-bindgen-cli", || setup::wasm_bindgen(root))?;
    steps.run("wasm tests (headless Chromium)", || {
        let mut command = cargo(&[
            "test",
            "--locked",
            "-p",
            "saddlepath",
            "-p",
            "saddlepath-app",
            "--target",
            WASM_TARGET,
        ]);
        // The default 20 s is tight for a first Chromium start on a loaded 2-core machine.
        with_browser_test_env(&mut command, root, &wasm_bindgen, &browser, 120);
        command.env("XDG_RUNTIME_DIR", &runtime_dir.0);
        cmd::run(&mut command)
    })?;
    // `--bench '*'`: only the bench targets. Plain `--workspace` would also build every lib and bin
    // as a bench harness, with dev-dependencies (egui_kittest, wgpu) in release: minutes for nothing.
    steps.run("benches compile", || {
        cmd::run(&mut cargo(&[
            "bench",
            "--locked",
            "--workspace",
            "--bench",
            "*",
            "--no-run",
        ]))
    })?;
    let wasm_opt = steps.run("setup: npm tools", || setup::npm_tools(root))?;
    let tools = WebTools {
        wasm_bindgen: wasm_bindgen.cli,
        wasm_opt,
    };
    let dist = steps.run("build dist/", || site::build(root, &tools))?;
    steps.run("end-to-end test", || e2e::run(root, &dist, &browser))?;
    if long {
        fuzz(&mut steps, root)?;
    }

    steps.print_summary();
    println!("\nall checks passed");
    Ok(())
}

/// `cargo +nightly fuzz`: builds every fuzz target, then runs each for [`FUZZ_SECONDS`]
/// (`cargo xtask fuzz`, and the end of `cargo xtask test --long`).
pub fn fuzz(steps: &mut Steps, root: &Path) -> Result {
    steps.run("setup: nightly, cargo-fuzz", setup::fuzz_tools)?;
    let dir = root.join(FUZZ_DIR);
    let cargo_fuzz = |args: &[&str]| {
        let mut command = Command::new("rustup");
        command
            .args(["run", setup::FUZZ_TOOLCHAIN, "cargo", "fuzz"])
            .args(args)
            .current_dir(&dir);
        command
    };
    steps.run("fuzz targets build", || {
        lockfile::seed_nested(root, FUZZ_DIR)?;
        cmd::run(&mut cargo_fuzz(&["build"]))
    })?;
    let targets = fuzz_targets(&setup::read(&dir.join("Cargo.toml"))?);
    if targets.is_empty() {
        return Err(format!("{FUZZ_DIR}/Cargo.toml names no fuzz targets"));
    }
    for target in targets {
        steps.run(&format!("fuzz {target} ({FUZZ_SECONDS} s)"), || {
            cmd::run(&mut cargo_fuzz(&[
                "run",
                &target,
                "--",
                &format!("-max_total_time={FUZZ_SECONDS}"),
            ]))
        })?;
    }
    Ok(())
}

/// The `name`s of the `[[bin]]` tables in the fuzz workspace's manifest: one per target.
fn fuzz_targets(manifest: &str) -> Vec<String> {
    manifest
        .split("[[bin]]")
        .skip(1)
        .filter_map(|table| {
            table.lines().find_map(|line| {
                let value = line
                    .trim()
                    .strip_prefix("name")?
                    .trim_start()
                    .strip_prefix('=')?;
                Some(value.trim().trim_matches('"').to_owned())
            })
        })
        .collect()
}

/// The `cargo xtask bench` command: `saddlepath bench` in release, whose medians go into the
/// table in `docs/performance.md` (with the machine and the date), then the same cases compiled
/// to wasm in headless Chromium (`crates/saddlepath-cli/tests/browser_bench.rs`), which print
/// their medians. `quick` is a smoke run: a few runs of the two smallest `K`, no browser, and
/// a table that says so. The criterion benches (`cargo bench -p saddlepath-cli`) time the same
/// cases with statistics, for comparing two versions of the code.
pub fn bench(root: &Path, quick: bool) -> Result {
    let mut steps = Steps::new();
    let report = steps.run("saddlepath bench (release)", || {
        let mut command = cmd::cargo();
        command.current_dir(root).args([
            "run",
            "--locked",
            "--release",
            "-p",
            "saddlepath-cli",
            "--bin",
            "saddlepath",
            "--",
            "bench",
            "--format",
            "json",
        ]);
        if quick {
            command.arg("--quick");
        }
        cmd::capture(&mut command)
    })?;
    steps.run("write docs/performance.md", || {
        let date = performance::today()?;
        let table = performance::render(&report, &date, quick)?;
        let path = root.join(performance::DOC);
        let doc = setup::read(&path)?;
        let updated = performance::replace_table(&doc, &table)?;
        fs::write(&path, updated)
            .map_err(|error| format!("cannot write {}: {error}", path.display()))?;
        print!("{table}");
        Ok(())
    })?;
    if !quick {
        let browser = steps.run("setup: Chromium", setup::browser)?;
        steps.run("setup: wasm32 target", || setup::wasm_target(root))?;
        let wasm_bindgen = steps.run("setup: wasm-bindgen-cli", || setup::wasm_bindgen(root))?;
        steps.run("browser benchmark (wasm, headless Chromium)", || {
            let mut command = cmd::cargo();
            command.current_dir(root).args([
                "test",
                "--locked",
                "--release",
                "-p",
                "saddlepath-cli",
                "--target",
                WASM_TARGET,
                "--test",
                "browser_bench",
                "--",
                "--include-ignored",
                "--nocapture",
            ]);
            // Every case warms up for a second and is timed fifteen times: about two minutes
            // in all, more on a busy machine.
            with_browser_test_env(&mut command, root, &wasm_bindgen, &browser, 600);
            cmd::run(&mut command)
        })?;
    }
    steps.print_summary();
    Ok(())
}

/// Points `cargo test --target wasm32-unknown-unknown` at wasm-bindgen-test-runner and headless
/// Chromium, with the environment `wasm-pack test --headless --chrome` sets (`ONLY_WEB`: every
/// test runs in the browser) and the Chrome flags of `webdriver.json`, with a run allowed
/// `timeout_s` seconds unless `WASM_BINDGEN_TEST_TIMEOUT` says otherwise.
fn with_browser_test_env(
    command: &mut std::process::Command,
    root: &Path,
    wasm_bindgen: &setup::WasmBindgen,
    browser: &setup::Browser,
    timeout_s: u32,
) {
    command
        .env(
            "CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER",
            &wasm_bindgen.test_runner,
        )
        .env("CHROMEDRIVER", &browser.chromedriver)
        .env("WASM_BINDGEN_TEST_ONLY_WEB", "1")
        .env(
            "WASM_BINDGEN_TEST_WEBDRIVER_JSON",
            root.join("webdriver.json"),
        );
    if std::env::var_os("CARGO_PROFILE_DEV_DEBUG").is_none() {
        // Full debug info makes each wasm test binary about 160 MB, and the wasm linker crashed
        // linking one on a CI machine; line tables (about 50 MB) still name the panicking line.
        command.env("CARGO_PROFILE_DEV_DEBUG", "line-tables-only");
    }
    if std::env::var_os("WASM_BINDGEN_TEST_TIMEOUT").is_none() {
        command.env("WASM_BINDGEN_TEST_TIMEOUT", timeout_s.to_string());
    }
}

/// A private `XDG_RUNTIME_DIR` (mode 0700) for the test processes. It lives at a fixed place under
/// `target/` so that its path, which build scripts may watch, is the same on every run.
struct RuntimeDir(PathBuf);

impl RuntimeDir {
    fn create(root: &Path) -> Result<Self> {
        let dir = root.join("target").join("xdg-runtime");
        fs::create_dir_all(&dir)
            .map_err(|error| format!("cannot create {}: {error}", dir.display()))?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            fs::set_permissions(&dir, fs::Permissions::from_mode(0o700))
                .map_err(|error| format!("cannot make {} private: {error}", dir.display()))?;
        }
        Ok(Self(dir))
    }
}

#[cfg(test)]
mod tests {
    use super::fuzz_targets;

    #[test]
    fn lists_the_fuzz_targets() {
        let manifest = "[package]\nname = \"saddlepath-fuzz\"\n\n[[bin]]\nname = \"csv\"\npath = \"fuzz_targets/csv.rs\"\n\n[profile.release]\ndebug = 1\n\n[[bin]]\nname = \"document\"\ntest = false\n";
        assert_eq!(fuzz_targets(manifest), ["csv", "document"]);
        assert!(fuzz_targets("[package]\nname = \"x\"\n").is_empty());
    }
}
