//! `saddlepath`: see `saddlepath --help`. The work is in the `saddlepath_cli` library.

use std::io::{self, Write};
use std::process::ExitCode;

use clap::Parser;
use saddlepath_cli::{Cli, run};

/// The exit status of bad input (the same as clap's usage errors).
const BAD_INPUT: u8 = 2;
/// The exit status when the output cannot be written.
const OUTPUT_FAILED: u8 = 1;

fn main() -> ExitCode {
    // Prints usage errors and exits with status 2, or prints --help / --version and exits with 0.
    let cli = Cli::parse();
    match run(&cli) {
        Ok(out) => {
            let mut stdout = io::stdout().lock();
            match stdout
                .write_all(out.as_bytes())
                .and_then(|()| stdout.flush())
            {
                Ok(()) => ExitCode::SUCCESS,
                // A closed pipe (`saddlepath ... | head`) is the reader's choice, not a failure.
                Err(e) if e.kind() == io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
                Err(e) => {
                    report(&format!("error: cannot write the output: {e}"));
                    ExitCode::from(OUTPUT_FAILED)
                }
            }
        }
        Err(e) => {
            report(&format!("error: {e}"));
            ExitCode::from(BAD_INPUT)
        }
    }
}

/// Writes one line to stderr; if stderr itself is closed there is nowhere left to report to.
fn report(line: &str) {
    let mut stderr = io::stderr().lock();
    if writeln!(stderr, "{line}").is_err() {
        // The exit status still tells the caller.
    }
}
