//! `cargo xtask test` and `cargo xtask bench`: every check in order, fastest first, each one timed;
//! the first failure stops the run. Tools are set up just before the first step that needs them.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::setup::{self, WASM_TARGET, WebTools};
use crate::steps::Steps;
use crate::{Result, cmd, e2e, site};

/// Test-size knobs for `--long` (the property suites read `PROPTEST_CASES`). Without `--long`
/// nothing is set: the tests pick their own defaults.
const LONG_ENV: [(&str, &str); 1] = [("PROPTEST_CASES", "100000")];

/// The `cargo xtask test` pipeline.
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

    steps.run("setup: rustfmt, clippy", setup::rust_components)?;
    steps.run("fmt", || cmd::run(&mut cargo(&["fmt", "--all", "--check"])))?;
    steps.run("clippy (host)", || {
        cmd::run(&mut cargo(&[
            "clippy",
            "--workspace",
            "--all-targets",
            "--",
            "-D",
            "warnings",
        ]))
    })?;
    steps.run("setup: wasm32 target", setup::wasm_target)?;
    steps.run("clippy (wasm32)", || {
        cmd::run(&mut cargo(&[
            "clippy",
            "-p",
            "saddlepath",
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
        cmd::run(cargo(&["doc", "--workspace", "--no-deps"]).env("RUSTDOCFLAGS", "-D warnings"))
    })?;
    let browser = steps.run("setup: Chromium", setup::browser)?;
    steps.run("native tests", || {
        cmd::run(&mut with_test_env(cargo(&["test", "--workspace"])))
    })?;
    steps.run("library without default features", || {
        cmd::run(&mut with_test_env(cargo(&[
            "test",
            "-p",
            "saddlepath",
            "--no-default-features",
        ])))
    })?;
    steps.run("no_std probe (wasm32)", || {
        cmd::run(&mut cargo(&[
            "check",
            "--manifest-path",
            "tests/no_std_probe/Cargo.toml",
            "--target",
            WASM_TARGET,
        ]))
    })?;
    let wasm_bindgen = steps.run("setup: wasm-bindgen-cli", || setup::wasm_bindgen(root))?;
    steps.run("wasm tests (headless Chromium)", || {
        let mut command = cargo(&[
            "test",
            "-p",
            "saddlepath",
            "-p",
            "saddlepath-app",
            "--target",
            WASM_TARGET,
        ]);
        with_browser_test_env(&mut command, root, &wasm_bindgen, &browser);
        command.env("XDG_RUNTIME_DIR", &runtime_dir.0);
        cmd::run(&mut command)
    })?;
    // `--bench '*'`: only the bench targets. Plain `--workspace` would also build every lib and bin
    // as a bench harness, with dev-dependencies (egui_kittest, wgpu) in release: minutes for nothing.
    steps.run("benches compile", || {
        cmd::run(&mut cargo(&[
            "bench",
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

    steps.print_summary();
    println!("\nall checks passed");
    Ok(())
}

/// The `cargo xtask bench` command: every criterion bench target in the workspace (the library's
/// benchmark cases live with the CLI, which shares them with `saddlepath bench`), then the same
/// cases compiled to wasm in headless Chromium (`crates/saddlepath-cli/tests/browser_bench.rs`),
/// then the page benchmark (`tests/e2e/bench.mjs`) if there is one.
pub fn bench(root: &Path) -> Result {
    let mut steps = Steps::new();
    steps.run("cargo bench", || {
        cmd::run(
            cmd::cargo()
                .args(["bench", "--workspace", "--bench", "*"])
                .current_dir(root),
        )
    })?;
    let browser = steps.run("setup: Chromium", setup::browser)?;
    let wasm_bindgen = steps.run("setup: wasm-bindgen-cli", || setup::wasm_bindgen(root))?;
    steps.run("browser benchmark (wasm, headless Chromium)", || {
        let mut command = cmd::cargo();
        command.current_dir(root).args([
            "test",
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
        with_browser_test_env(&mut command, root, &wasm_bindgen, &browser);
        cmd::run(&mut command)
    })?;
    if root.join("tests/e2e/bench.mjs").exists() {
        let tools = setup::web_tools(&mut steps, root)?;
        let dist = steps.run("build dist/", || site::build(root, &tools))?;
        steps.run("browser benchmark", || {
            e2e::run_script(root, &dist, &browser, "bench.mjs")
        })?;
    }
    steps.print_summary();
    Ok(())
}

/// Points `cargo test --target wasm32-unknown-unknown` at wasm-bindgen-test-runner and headless
/// Chromium.
fn with_browser_test_env(
    command: &mut std::process::Command,
    root: &Path,
    wasm_bindgen: &setup::WasmBindgen,
    browser: &setup::Browser,
) {
    command
        .env(
            "CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER",
            &wasm_bindgen.test_runner,
        )
        .env("CHROMEDRIVER", &browser.chromedriver)
        .env(
            "WASM_BINDGEN_TEST_WEBDRIVER_JSON",
            root.join("webdriver.json"),
        );
    if std::env::var_os("WASM_BINDGEN_TEST_TIMEOUT").is_none() {
        // The default 20 s is tight for a first Chromium start on a loaded 2-core machine.
        command.env("WASM_BINDGEN_TEST_TIMEOUT", "120");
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
