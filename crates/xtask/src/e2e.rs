//! The end-to-end test: serve `dist/` on a free local port and drive it with the Playwright script
//! in `tests/e2e/` (Node, `playwright-core` from `tools/web`, headless Chromium).

use std::path::Path;
use std::process::{Command, Stdio};
use std::thread;
use std::time::{Duration, Instant};

use crate::setup::Browser;
use crate::{Result, cmd, serve};

/// The script's own waits are bounded (its watchdog fires at 900 s); this is the backstop if
/// Node itself hangs.
const DEADLINE: Duration = Duration::from_secs(930);

/// Runs `tests/e2e/<script>` against `dist`, served on `127.0.0.1` at a free port.
pub fn run_script(root: &Path, dist: &Path, browser: &Browser, script: &str) -> Result {
    if !dist.join("index.html").exists() {
        return Err(format!(
            "{} has no index.html: run `cargo xtask dist` first",
            dist.display()
        ));
    }
    let addr = serve::spawn(dist, 0)?;
    let url = format!("http://{addr}/");
    let artifacts = root.join("tests").join("artifacts");
    let mut command = Command::new("node");
    command
        .arg(root.join("tests").join("e2e").join(script))
        .arg(&url)
        .env("CHROMIUM", &browser.chromium)
        .env("E2E_ARTIFACTS", &artifacts)
        .stdin(Stdio::null());
    println!("$ {}", cmd::display(&command));
    let mut child = command
        .spawn()
        .map_err(|error| format!("could not start node (is Node.js installed?): {error}"))?;
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().map_err(|error| error.to_string())? {
            break status;
        }
        if started.elapsed() > DEADLINE {
            // Only our own child is stopped.
            child.kill().map_err(|error| error.to_string())?;
            return Err(format!(
                "{script} did not finish within {} s",
                DEADLINE.as_secs()
            ));
        }
        thread::sleep(Duration::from_millis(100));
    };
    println!(
        "screenshots and the browser console log are in {}",
        artifacts.display()
    );
    if status.success() {
        Ok(())
    } else {
        Err(format!("{script} failed ({status})"))
    }
}

/// Runs the end-to-end test `tests/e2e/e2e.mjs`.
pub fn run(root: &Path, dist: &Path, browser: &Browser) -> Result {
    run_script(root, dist, browser, "e2e.mjs")
}
