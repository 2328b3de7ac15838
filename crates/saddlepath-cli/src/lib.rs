//! The `saddlepath` command as a library: argument types, input parsing, the subcommands, the
//! benchmark cases and the machine description they are reported with.
//!
//! The binary (`src/main.rs`) only parses the arguments, calls [`run`] and prints: a command
//! returns its whole output or a [`CliError`], so nothing reaches stdout when it fails, and the
//! error is one line on stderr with exit status 2.
//!
//! # Example
//! ```
//! use clap::Parser;
//! use saddlepath_cli::{Cli, run};
//!
//! let cli = Cli::try_parse_from([
//!     "saddlepath", "learn", "--model", "dmp", "--trajectory", "convex", "--format", "json",
//! ])?;
//! let out = run(&cli)?;
//! assert!(out.starts_with("{\"weights\":[["));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod bench;
pub mod cli;
pub mod commands;
pub mod csv;
pub mod error;
pub mod input;
pub mod machine;
pub mod network_file;
pub mod output;
pub mod params;
pub mod timing;
pub mod weights_file;

pub use cli::{Cli, Command, Format};
pub use error::{CliError, CliResult};

/// Runs the parsed command and returns everything it prints on stdout.
///
/// # Errors
/// A one-line [`CliError`] naming the file, line or flag at fault.
pub fn run(cli: &Cli) -> CliResult<String> {
    match &cli.command {
        Command::Reproduce(args) => commands::reproduce::run(args, cli.format),
        Command::Learn(args) => commands::learn::run(args, cli.format),
        Command::Eval(args) => commands::eval::run(args, cli.format),
        Command::Rollout(args) => commands::rollout::run(args, cli.format),
        Command::Timing(args) => commands::timing::run(args, cli.format),
        Command::Decide(args) => commands::decide::run(args, cli.format),
        Command::Bench(args) => commands::bench::run(args, cli.format),
    }
}
