//! Small formatting helpers shared by the commands.

use serde::Serialize;

use crate::cli::Format;
use crate::error::{CliError, CliResult};

/// A number as short as possible and still exact: plain decimals for ordinary magnitudes,
/// exponent notation for tiny and huge ones (both round-trip).
#[must_use]
pub fn number(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-4..1e15).contains(&a) || !v.is_finite() {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Compact JSON with a final newline.
///
/// # Errors
/// Only if serialisation fails (it cannot for the command's plain data).
pub fn json(value: &impl Serialize) -> CliResult<String> {
    let mut s = serde_json::to_string(value).map_err(CliError::new)?;
    s.push('\n');
    Ok(s)
}

/// Indented JSON with a final newline.
///
/// # Errors
/// As [`json`].
pub fn json_pretty(value: &impl Serialize) -> CliResult<String> {
    let mut s = serde_json::to_string_pretty(value).map_err(CliError::new)?;
    s.push('\n');
    Ok(s)
}

/// Refuses `--format csv` for commands that have no CSV form.
///
/// # Errors
/// For [`Format::Csv`].
pub fn no_csv(format: Format, command: &str) -> CliResult<()> {
    if format == Format::Csv {
        Err(CliError::flag(
            "--format",
            "csv",
            format_args!("{command} prints text or json; csv is for learn and rollout"),
        ))
    } else {
        Ok(())
    }
}

/// Comma-joined numbers (see [`number`]).
#[must_use]
pub fn csv_row(values: &[f64]) -> String {
    values
        .iter()
        .map(|v| number(*v))
        .collect::<Vec<_>>()
        .join(",")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip_and_stay_short() {
        for v in [
            0.0,
            1.0,
            -2.5,
            1e-17,
            6.02e23,
            0.1 + 0.2,
            164.891_491_907_333_57,
        ] {
            let s = number(v);
            assert_eq!(s.parse::<f64>().expect("parses"), v, "round trip of {s}");
            assert!(s.len() < 25, "short: {s}");
        }
        assert_eq!(number(1e-17), "1e-17", "exponent for tiny values");
        assert_eq!(number(0.25), "0.25", "plain for ordinary values");
    }
}
