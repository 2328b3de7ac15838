//! `saddlepath decide`: the decision experiment's match-rate table (`docs/reference.md` §8.4).

use saddlepath::paper::decision::{self, DecisionMode, DecisionTable};
use serde::Serialize;

use crate::cli::{DecideArgs, DecideMode, Format};
use crate::error::{CliError, CliResult};
use crate::output;

/// The most trials per successor and cell (each trial is 199 steps of a 4-saddle channel).
pub const MAX_TRIALS: usize = 100_000;

/// `decide`'s JSON: the grid, and each cell's matches out of `2 × trials`.
#[derive(Debug, Clone, Serialize)]
pub struct DecideJson {
    /// `"script"` or `"intended"`.
    pub mode: &'static str,
    /// Trials per successor and cell.
    pub trials: usize,
    /// The seed.
    pub seed: u64,
    /// The biases (the increment a step).
    pub biases: Vec<f64>,
    /// The thresholds.
    pub thresholds: Vec<f64>,
    /// The durations, in steps.
    pub durations: Vec<usize>,
    /// `matches[duration][bias][threshold]`, out of `2 × trials`.
    pub matches: Vec<Vec<Vec<usize>>>,
}

/// Runs `decide`.
///
/// # Errors
/// For a trial count of 0 or above [`MAX_TRIALS`], or `--format csv`.
pub fn run(args: &DecideArgs, format: Format) -> CliResult<String> {
    output::no_csv(format, "decide")?;
    if args.trials == 0 || args.trials > MAX_TRIALS {
        return Err(CliError::flag(
            "--trials",
            args.trials,
            format_args!("give 1 to {MAX_TRIALS} trials per successor and cell"),
        ));
    }
    let mode = match args.mode {
        DecideMode::Script => DecisionMode::Script,
        DecideMode::Intended => DecisionMode::Intended,
    };
    let table = decision::run(mode, args.trials, args.seed)?;
    let name = match mode {
        DecisionMode::Script => "script",
        DecisionMode::Intended => "intended",
    };
    Ok(match format {
        Format::Json => output::json(&DecideJson {
            mode: name,
            trials: table.trials,
            seed: table.seed,
            biases: table.biases.clone(),
            thresholds: table.thresholds.clone(),
            durations: table.durations.clone(),
            matches: nested(&table),
        })?,
        _ => text(&table, name),
    })
}

fn nested(table: &DecisionTable) -> Vec<Vec<Vec<usize>>> {
    (0..table.durations.len())
        .map(|d| {
            (0..table.biases.len())
                .map(|b| {
                    (0..table.thresholds.len())
                        .map(|t| table.count(d, b, t))
                        .collect()
                })
                .collect()
        })
        .collect()
}

fn text(table: &DecisionTable, name: &str) -> String {
    let n = 2 * table.trials;
    let mut s = format!(
        "# decision experiment, {name} mode: match rate (%) of {n} trials a cell \
         ({} per successor), seed {}\n",
        table.trials, table.seed
    );
    for (d, duration) in table.durations.iter().enumerate() {
        s.push_str(&format!("\nduration {duration} steps\n{:>8}", "bias"));
        for t in &table.thresholds {
            s.push_str(&format!(" {:>5}", format!("@{t}")));
        }
        s.push('\n');
        for (b, bias) in table.biases.iter().enumerate() {
            s.push_str(&format!("{:>8}", format!("{bias:e}")));
            for t in 0..table.thresholds.len() {
                let rate = 100.0 * table.count(d, b, t) as f64 / n as f64;
                s.push_str(&format!(" {rate:>5.1}"));
            }
            s.push('\n');
        }
    }
    s
}
