//! `cargo xtask`: Saddlepath's build, test and serve automation.
//!
//! Every command first sets up what is missing (the wasm32 target, `wasm-bindgen-cli`, the npm tools,
//! Chromium), then shells out to the real tools. Run `cargo xtask help` for the list of commands.

mod checks;
mod cmd;
mod e2e;
mod lockfile;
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
    cargo xtask bench              run the library benchmarks (and the browser benchmark, if there is one)
    cargo xtask e2e                run only the end-to-end browser test against the dist/ already built
    cargo xtask setup              only install what the commands above need
    cargo xtask help               print this message
";

/// A parsed command line.
#[derive(Debug, PartialEq, Eq)]
enum Command {
    Serve { port: u16 },
    Test { long: bool },
    Dist,
    Bench,
    E2e,
    Setup,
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
        ("bench", []) => Command::Bench,
        ("e2e", []) => Command::E2e,
        ("setup", []) => Command::Setup,
        ("help" | "--help" | "-h", _) => Command::Help,
        _ => return Err(format!("unknown arguments `{}`\n\n{HELP}", args.join(" "))),
    };
    Ok(command)
}

/// The workspace root: two levels above this crate's manifest.
fn workspace_root() -> PathBuf {
    let manifest_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest_dir
        .ancestors()
        .nth(2)
        .unwrap_or(manifest_dir)
        .to_path_buf()
}

fn run(command: Command) -> Result {
    let root = workspace_root();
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
        Command::Bench => checks::bench(&root),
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
        Command::Setup => {
            let mut steps = steps::Steps::new();
            steps.run("setup: rustfmt, clippy", setup::rust_components)?;
            setup::web_tools(&mut steps, &root)?;
            steps.run("setup: Chromium", setup::browser)?;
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
    use super::{Command, parse_args};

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
        assert_eq!(parse("bench"), Ok(Command::Bench));
        assert_eq!(parse("e2e"), Ok(Command::E2e));
        assert_eq!(parse("setup"), Ok(Command::Setup));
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
}
