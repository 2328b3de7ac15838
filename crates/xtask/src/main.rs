//! `cargo xtask`: Saddlepath's build, test and serve automation.
//!
//! Every command first sets up what is missing (the wasm32 target, `wasm-bindgen-cli`, the npm tools,
//! Chromium), then shells out to the real tools. Run `cargo xtask help` for the list of commands.

mod checks;
mod cmd;
mod e2e;
mod json;
mod lockfile;
mod performance;
mod python;
mod serve;
mod setup;
mod site;
mod steps;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The error type of every xtask step: a message for the person at the terminal.
pub type Result<T = ()> = std::result::Result<T, String>;

/// The port `cargo xtask serve` listens on unless `--port` says otherwise.
const DEFAULT_PORT: u16 = 8080;

const HELP: &str = "\
Saddlepath's build, test and serve automation.

USAGE:
    cargo xtask serve [--port N]   set up, build the web app into dist/ and serve it (default port 8080)
    cargo xtask test [--long]      set up and run every check, fastest first (--long: many more test cases)
    cargo xtask dist               set up and build the static site into dist/
    cargo xtask bench [--quick]    run the benchmarks, write their table into docs/performance.md
                                   (--quick: a smoke run of a few runs each, no browser)
    cargo xtask e2e                run only the end-to-end browser test against the dist/ already built
    cargo xtask fuzz               build the fuzz targets and run each for 20 s (the end of test --long)
    cargo xtask setup [--long]     only install what the commands above need (--long: also
                                   nightly and cargo-fuzz, for test --long)
    cargo xtask help               print this message
";

/// A parsed command line.
#[derive(Debug, PartialEq, Eq)]
enum Command {
    Serve { port: u16 },
    Test { long: bool },
    Dist,
    Bench { quick: bool },
    E2e,
    Fuzz,
    Setup { long: bool },
    Help,
}

/// Parses the arguments after `cargo xtask`.
fn parse_args(args: &[String]) -> Result<Command> {
    let Some((name, rest)) = args.split_first() else {
        return Ok(Command::Help);
    };
    let rest: Vec<&str> = rest.iter().map(String::as_str).collect();
    let command = match (name.as_str(), rest.as_slice()) {
        ("serve", []) => Command::Serve { port: DEFAULT_PORT },
        ("serve", ["--port", port]) => Command::Serve {
            port: port
                .parse()
                .map_err(|_| format!("`--port {port}` is not a port number"))?,
        },
        ("test", []) => Command::Test { long: false },
        ("test", ["--long"]) => Command::Test { long: true },
        ("dist", []) => Command::Dist,
        ("bench", []) => Command::Bench { quick: false },
        ("bench", ["--quick"]) => Command::Bench { quick: true },
        ("e2e", []) => Command::E2e,
        ("fuzz", []) => Command::Fuzz,
        ("setup", []) => Command::Setup { long: false },
        ("setup", ["--long"]) => Command::Setup { long: true },
        ("help" | "--help" | "-h", _) => Command::Help,
        _ => return Err(format!("unknown arguments `{}`\n\n{HELP}", args.join(" "))),
    };
    Ok(command)
}

/// The workspace root of the checkout `cargo xtask` runs in: the nearest directory, from the
/// current one up, whose `Cargo.toml` has a `[workspace]` table. Found at run time, not from the
/// path xtask was compiled at: with a target directory shared between checkouts, one xtask
/// binary serves them all.
fn workspace_root() -> Result<PathBuf> {
    let here = std::env::current_dir()
        .map_err(|error| format!("cannot read the current directory: {error}"))?;
    find_workspace_root(&here)
}

/// The nearest directory from `start` up whose `Cargo.toml` declares a workspace.
fn find_workspace_root(start: &Path) -> Result<PathBuf> {
    start
        .ancestors()
        .find(|dir| {
            std::fs::read_to_string(dir.join("Cargo.toml"))
                .is_ok_and(|manifest| declares_workspace(&manifest))
        })
        .map(Path::to_path_buf)
        .ok_or_else(|| {
            format!(
                "no Cargo.toml with a [workspace] in {} or above: run `cargo xtask` inside the \
                 Saddlepath checkout",
                start.display()
            )
        })
}

/// Whether a manifest's text has a `[workspace]` table (or one of its `[workspace.…]` tables).
fn declares_workspace(manifest: &str) -> bool {
    manifest.lines().any(|line| {
        let line = line.trim();
        line == "[workspace]" || line.starts_with("[workspace.")
    })
}

fn run(command: Command) -> Result {
    let root = workspace_root()?;
    match command {
        Command::Serve { port } => {
            let mut steps = steps::Steps::new();
            let tools = setup::web_tools(&mut steps, &root)?;
            let dist = steps.run("build dist/", || site::build(&root, &tools))?;
            steps.print_summary();
            serve::serve_forever(&dist, port)
        }
        Command::Test { long } => checks::test(&root, long),
        Command::Dist => {
            let mut steps = steps::Steps::new();
            let tools = setup::web_tools(&mut steps, &root)?;
            steps.run("build dist/", || site::build(&root, &tools).map(drop))?;
            steps.print_summary();
            Ok(())
        }
        Command::Bench { quick } => checks::bench(&root, quick),
        Command::E2e => {
            let mut steps = steps::Steps::new();
            let browser = steps.run("setup: Chromium", setup::browser)?;
            steps.run("setup: npm tools", || setup::npm_tools(&root).map(drop))?;
            steps.run("end-to-end test", || {
                e2e::run(&root, &root.join("dist"), &browser)
            })?;
            steps.print_summary();
            Ok(())
        }
        Command::Fuzz => {
            let mut steps = steps::Steps::new();
            checks::fuzz(&mut steps, &root)?;
            steps.print_summary();
            Ok(())
        }
        Command::Setup { long } => {
            let mut steps = steps::Steps::new();
            steps.run("setup: rustfmt, clippy", || setup::rust_components(&root))?;
            setup::web_tools(&mut steps, &root)?;
            steps.run("setup: Chromium", setup::browser)?;
            if long {
                steps.run("setup: nightly, cargo-fuzz", setup::fuzz_tools)?;
            }
            steps.print_summary();
            Ok(())
        }
        Command::Help => {
            print!("{HELP}");
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match parse_args(&args).and_then(run) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("xtask: error: {message}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use std::fs;
    use std::path::PathBuf;

    use super::{Command, declares_workspace, find_workspace_root, parse_args};

    fn parse(line: &str) -> Result<Command, String> {
        let args: Vec<String> = line.split_whitespace().map(String::from).collect();
        parse_args(&args)
    }

    #[test]
    fn parses_every_command() {
        assert_eq!(parse(""), Ok(Command::Help));
        assert_eq!(parse("serve"), Ok(Command::Serve { port: 8080 }));
        assert_eq!(
            parse("serve --port 9000"),
            Ok(Command::Serve { port: 9000 })
        );
        assert_eq!(parse("test"), Ok(Command::Test { long: false }));
        assert_eq!(parse("test --long"), Ok(Command::Test { long: true }));
        assert_eq!(parse("dist"), Ok(Command::Dist));
        assert_eq!(parse("bench"), Ok(Command::Bench { quick: false }));
        assert_eq!(parse("bench --quick"), Ok(Command::Bench { quick: true }));
        assert_eq!(parse("e2e"), Ok(Command::E2e));
        assert_eq!(parse("fuzz"), Ok(Command::Fuzz));
        assert_eq!(parse("setup"), Ok(Command::Setup { long: false }));
        assert_eq!(parse("setup --long"), Ok(Command::Setup { long: true }));
    }

    #[test]
    fn rejects_bad_arguments() {
        assert!(
            parse("serve --port eighty").is_err(),
            "a non-numeric port must be refused"
        );
        assert!(
            parse("serve --port 70000").is_err(),
            "a port above 65535 must be refused"
        );
        assert!(
            parse("test --short").is_err(),
            "unknown flags must be refused"
        );
        assert!(parse("deploy").is_err(), "unknown commands must be refused");
    }

    /// A fresh directory under the system's temporary directory, removed on drop.
    struct TempTree(PathBuf);

    impl TempTree {
        fn new(name: &str) -> Self {
            let dir = std::env::temp_dir().join(format!("xtask-{name}-{}", std::process::id()));
            let _ = fs::remove_dir_all(&dir);
            fs::create_dir_all(&dir).expect("create the temporary directory");
            Self(dir)
        }

        fn write(&self, relative: &str, text: &str) {
            let path = self.0.join(relative);
            fs::create_dir_all(path.parent().expect("a parent")).expect("create directories");
            fs::write(path, text).expect("write");
        }
    }

    impl Drop for TempTree {
        fn drop(&mut self) {
            let _ = fs::remove_dir_all(&self.0);
        }
    }

    #[test]
    fn finds_the_workspace_root_from_any_directory_inside_it() {
        let tree = TempTree::new("root");
        tree.write(
            "checkout/Cargo.toml",
            "[workspace]\nmembers = [\"crates/a\"]\n",
        );
        tree.write(
            "checkout/crates/a/Cargo.toml",
            "[package]\nname = \"a\"\n\n[dependencies]\n",
        );
        tree.write("checkout/crates/a/src/lib.rs", "");
        let checkout = tree.0.join("checkout");
        for start in ["", "crates", "crates/a", "crates/a/src"] {
            assert_eq!(
                find_workspace_root(&checkout.join(start)),
                Ok(checkout.clone()),
                "from {start:?}"
            );
        }
        // A second checkout beside it is its own root: the path xtask was built at plays no part.
        tree.write(
            "other/Cargo.toml",
            "[package]\nname = \"b\"\n\n[workspace]\n",
        );
        tree.write("other/src/main.rs", "");
        assert_eq!(
            find_workspace_root(&tree.0.join("other/src")),
            Ok(tree.0.join("other"))
        );
    }

    #[test]
    fn no_workspace_above_is_an_error() {
        let tree = TempTree::new("none");
        tree.write("crate/Cargo.toml", "[package]\nname = \"c\"\n");
        // Unless the system's temporary directory itself sits in a workspace, nothing is found.
        if find_workspace_root(&std::env::temp_dir()).is_err() {
            assert!(find_workspace_root(&tree.0.join("crate")).is_err());
        }
    }

    #[test]
    fn recognises_workspace_tables() {
        assert!(declares_workspace("[workspace]\nmembers = []\n"));
        assert!(declares_workspace(
            "[package]\nname = \"x\"\n\n[workspace.package]\n"
        ));
        assert!(!declares_workspace(
            "[package]\nname = \"x\"\n# [workspace]\n"
        ));
        assert!(!declares_workspace("[package]\nworkspace = \"../..\"\n"));
    }
}
