//! Weights files: JSON `{"weights": [[w_11, …, w_1K], …]}` or CSV with one row per dimension.
//!
//! The format is chosen by content: a file whose first non-blank character is `{` or `[` is
//! JSON, anything else is CSV (read with [`crate::csv`], so `#` comments and blank lines are allowed).

use std::fmt;
use std::path::Path;

use saddlepath::Weights;
use serde::{Deserialize, Serialize};

use crate::csv::{self, CsvError};
use crate::error::{CliError, CliResult, counted};
use crate::input::read_text;

/// The JSON form of a weights file, as `learn --format json` prints it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "an object {\"weights\": [[...], ...]} with one array of weights per dimension"
)]
pub struct WeightsJson {
    /// One array of `K` weights per dimension.
    pub weights: Vec<Vec<f64>>,
}

/// What is wrong with a weights file's text.
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum WeightsFileError {
    /// The JSON does not parse or has the wrong shape.
    Json {
        /// The 1-based line serde reports, if any.
        line: Option<usize>,
        /// serde's message, without its position suffix.
        message: String,
    },
    /// The CSV does not parse.
    Csv(CsvError),
    /// No rows.
    NoRows,
    /// A row with no weights.
    EmptyRow {
        /// The 1-based row.
        row: usize,
    },
    /// Rows of different lengths.
    Ragged {
        /// The 1-based row that differs.
        row: usize,
        /// Its number of weights.
        found: usize,
        /// The first row's number of weights.
        expected: usize,
        /// The row's line, when known (CSV).
        line: Option<usize>,
    },
}

impl WeightsFileError {
    /// The line at fault, if known.
    #[must_use]
    pub fn line(&self) -> Option<usize> {
        match self {
            Self::Json { line, .. } | Self::Ragged { line, .. } => *line,
            Self::Csv(e) => e.line(),
            Self::NoRows | Self::EmptyRow { .. } => None,
        }
    }
}

impl fmt::Display for WeightsFileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Json { message, .. } => write!(f, "not a weights file: {message}"),
            Self::Csv(e) => e.fmt(f),
            Self::NoRows => f.write_str("no rows of weights"),
            Self::EmptyRow { row } => write!(f, "row {row} has no weights"),
            Self::Ragged {
                row,
                found,
                expected,
                ..
            } => write!(
                f,
                "row {row} has {} where row 1 has {expected}",
                counted(*found, "weight", "weights")
            ),
        }
    }
}

impl std::error::Error for WeightsFileError {}

/// Parses a weights file's text into one row per dimension (validated: rectangular, finite).
///
/// # Errors
/// The first problem found.
pub fn parse(text: &str) -> Result<Vec<Vec<f64>>, WeightsFileError> {
    let start = text.trim_start();
    if start.starts_with('[') {
        let line = 1 + text[..text.len() - start.len()].matches('\n').count();
        return Err(WeightsFileError::Json {
            line: Some(line),
            message: "expected an object {\"weights\": [[...], ...]}, found an array".to_owned(),
        });
    }
    let (rows, lines) = if start.starts_with('{') {
        let parsed: WeightsJson = serde_json::from_str(text).map_err(json_error)?;
        (parsed.weights, None)
    } else {
        let table = csv::parse(text).map_err(|e| match e {
            CsvError::NoRows => WeightsFileError::NoRows,
            other => WeightsFileError::Csv(other),
        })?;
        (table.rows, Some(table.lines))
    };
    let first = rows.first().ok_or(WeightsFileError::NoRows)?;
    if first.is_empty() {
        return Err(WeightsFileError::EmptyRow { row: 1 });
    }
    for (r, row) in rows.iter().enumerate() {
        if row.len() != first.len() {
            return Err(WeightsFileError::Ragged {
                row: r + 1,
                found: row.len(),
                expected: first.len(),
                line: lines.as_ref().and_then(|l| l.get(r).copied()),
            });
        }
    }
    Ok(rows)
}

/// serde_json's error as ours: its line, and its message without the " at line … column …" tail.
fn json_error(e: serde_json::Error) -> WeightsFileError {
    let full = e.to_string();
    let suffix = format!(" at line {} column {}", e.line(), e.column());
    let message = full.strip_suffix(&suffix).unwrap_or(&full).to_owned();
    WeightsFileError::Json {
        line: (e.line() > 0).then_some(e.line()),
        message,
    }
}

/// Reads a weights file and checks it against the model: `dimensions` rows and, when given,
/// `kernels` weights per row.
///
/// # Errors
/// A [`CliError`] naming the file (and line where known).
pub fn read(path: &Path, dimensions: usize, kernels: Option<usize>) -> CliResult<Weights> {
    let text = read_text(path)?;
    let rows = parse(&text).map_err(|e| CliError::in_file_at(path, e.line(), &e))?;
    if rows.len() != dimensions {
        return Err(CliError::in_file(
            path,
            format_args!(
                "has {} of weights, the trajectory has {}",
                counted(rows.len(), "row", "rows"),
                counted(dimensions, "dimension", "dimensions")
            ),
        ));
    }
    if let Some(k) = kernels {
        let found = rows.first().map_or(0, Vec::len);
        if found != k {
            return Err(CliError::in_file(
                path,
                format_args!(
                    "has {} per dimension, the model has K = {k} (--kernels)",
                    counted(found, "weight", "weights")
                ),
            ));
        }
    }
    Weights::from_rows(&rows).map_err(|e| CliError::in_file(path, e))
}

/// The JSON text of a weights file for `weights` (the inverse of [`parse`]).
///
/// # Errors
/// Only if serialisation fails, which plain numbers cannot make happen.
pub fn to_json(weights: &Weights) -> CliResult<String> {
    let file = WeightsJson {
        weights: weights.rows().map(<[f64]>::to_vec).collect(),
    };
    serde_json::to_string(&file).map_err(CliError::new)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_and_csv_give_the_same_rows() {
        let json = parse("{\"weights\": [[1, 2.5], [-3, 4e-1]]}").expect("json");
        let csv = parse("# comment\n1,2.5\n-3,0.4\n").expect("csv");
        assert_eq!(json, vec![vec![1.0, 2.5], vec![-3.0, 0.4]], "json rows");
        assert_eq!(json, csv, "same rows");
    }

    #[test]
    fn wrong_json_shapes_are_refused_with_a_line() {
        let e = parse("{\n  \"weights\": [1, 2, 3]\n}").expect_err("flat array");
        assert_eq!(e.line(), Some(2), "line of the bad value");
        assert!(e.to_string().contains("expected a sequence"), "{e}");
        let e = parse("{\"w\": [[1]]}").expect_err("unknown field");
        assert!(e.to_string().contains("unknown field `w`"), "{e}");
        let e = parse("\n[[1, 2]]").expect_err("bare array");
        assert!(e.to_string().contains("found an array"), "{e}");
        assert_eq!(e.line(), Some(2), "line of the array");
        let e = parse("{\"weights\": [[1, \"a\"]]}").expect_err("string");
        assert!(e.to_string().contains("invalid type: string"), "{e}");
        assert!(
            matches!(
                parse("{\"weights\": [[1, 2]"),
                Err(WeightsFileError::Json { .. })
            ),
            "truncated"
        );
        assert_eq!(
            parse("{\"weights\": []}"),
            Err(WeightsFileError::NoRows),
            "no rows"
        );
        assert_eq!(
            parse("{\"weights\": [[], []]}"),
            Err(WeightsFileError::EmptyRow { row: 1 }),
            "K = 0"
        );
    }

    #[test]
    fn ragged_rows_are_refused() {
        let e = parse("{\"weights\": [[1, 2], [3]]}").expect_err("ragged json");
        assert_eq!(
            e.to_string(),
            "row 2 has 1 weight where row 1 has 2",
            "json"
        );
        let e = parse("1,2\n3\n").expect_err("ragged csv");
        assert_eq!(e.line(), Some(2), "csv line");
    }

    #[test]
    fn printed_json_parses_back_exactly() {
        let w = Weights::from_rows(&[vec![0.1, 1.0 / 3.0], vec![-2e-300, 7.0]]).expect("valid");
        let text = to_json(&w).expect("json");
        let back = Weights::from_rows(&parse(&text).expect("parse")).expect("valid");
        assert_eq!(back, w, "bit-exact round trip");
    }
}
