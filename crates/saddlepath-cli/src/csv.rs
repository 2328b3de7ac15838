//! A small reader for numeric CSV: one row per line, comma-separated, with an optional header.
//!
//! Rules: blank lines and lines starting with `#` are skipped; cells are trimmed; the first
//! remaining line is a header when none of its cells is a number; every other cell must be a
//! finite number, and every row must have the same number of cells. Line numbers are 1-based and
//! count every line of the text.

use std::fmt;

/// A parsed table: every row has `columns` finite numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The number of cells per row.
    pub columns: usize,
    /// The rows, in file order.
    pub rows: Vec<Vec<f64>>,
    /// The 1-based line of each row.
    pub lines: Vec<usize>,
    /// The header's cells, if the table has one.
    pub header: Option<Vec<String>>,
}

/// What is wrong with a CSV text.
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum CsvError {
    /// A cell that does not parse as a number.
    NotANumber {
        /// Its line.
        line: usize,
        /// The cell, trimmed (shortened if long).
        cell: String,
    },
    /// A cell that parses as NaN or an infinity.
    NotFinite {
        /// Its line.
        line: usize,
        /// The cell, trimmed.
        cell: String,
    },
    /// A cell with nothing in it.
    EmptyCell {
        /// Its line.
        line: usize,
        /// Its 1-based column.
        column: usize,
    },
    /// A row with another number of cells than the first row (or the header).
    Ragged {
        /// Its line.
        line: usize,
        /// Cells on this line.
        found: usize,
        /// Cells on the first row or the header.
        expected: usize,
        /// The line that set `expected`.
        first_line: usize,
    },
    /// No data rows at all (the text is blank, or only a header and comments).
    NoRows,
}

impl CsvError {
    /// The line at fault, if the problem is on one line.
    #[must_use]
    pub fn line(&self) -> Option<usize> {
        match self {
            Self::NotANumber { line, .. }
            | Self::NotFinite { line, .. }
            | Self::EmptyCell { line, .. }
            | Self::Ragged { line, .. } => Some(*line),
            Self::NoRows => None,
        }
    }
}

impl fmt::Display for CsvError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotANumber { cell, .. } if cell.contains([';', '\t']) => write!(
                f,
                "{cell:?} is not a number (columns are separated by commas)"
            ),
            Self::NotANumber { cell, .. } => write!(f, "{cell:?} is not a number"),
            Self::NotFinite { cell, .. } => write!(f, "{cell:?} is not a finite number"),
            Self::EmptyCell { column, .. } => write!(f, "cell {column} is empty"),
            Self::Ragged {
                found,
                expected,
                first_line,
                ..
            } => write!(
                f,
                "{found} {} where line {first_line} has {expected}",
                plural(*found, "column", "columns")
            ),
            Self::NoRows => f.write_str("no data rows"),
        }
    }
}

impl std::error::Error for CsvError {}

fn plural(n: usize, one: &'static str, many: &'static str) -> &'static str {
    if n == 1 { one } else { many }
}

/// The longest cell quoted in an error message.
const MAX_QUOTED_CELL: usize = 40;

/// Parses one cell as a finite number.
///
/// # Errors
/// [`CsvError::EmptyCell`], [`CsvError::NotANumber`] or [`CsvError::NotFinite`].
pub fn parse_number(cell: &str, line: usize, column: usize) -> Result<f64, CsvError> {
    let cell = cell.trim();
    if cell.is_empty() {
        return Err(CsvError::EmptyCell { line, column });
    }
    match cell.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(CsvError::NotFinite {
            line,
            cell: shorten(cell),
        }),
        Err(_) => Err(CsvError::NotANumber {
            line,
            cell: shorten(cell),
        }),
    }
}

fn shorten(cell: &str) -> String {
    if cell.chars().count() <= MAX_QUOTED_CELL {
        cell.to_owned()
    } else {
        let mut s: String = cell.chars().take(MAX_QUOTED_CELL).collect();
        s.push('…');
        s
    }
}

/// Parses a numeric CSV text (see the module docs for the rules).
///
/// # Errors
/// The first problem found, with its line.
pub fn parse(text: &str) -> Result<Table, CsvError> {
    let mut table = Table {
        columns: 0,
        rows: Vec::new(),
        lines: Vec::new(),
        header: None,
    };
    let mut first_line = 0;
    for (index, raw) in text.lines().enumerate() {
        let line = index + 1;
        let content = raw.trim();
        if content.is_empty() || content.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = content.split(',').collect();
        if table.columns == 0 {
            table.columns = cells.len();
            first_line = line;
            if table.header.is_none() && is_header(&cells) {
                table.header = Some(cells.iter().map(|c| c.trim().to_owned()).collect());
                continue;
            }
        }
        if cells.len() != table.columns {
            return Err(CsvError::Ragged {
                line,
                found: cells.len(),
                expected: table.columns,
                first_line,
            });
        }
        let row = cells
            .iter()
            .enumerate()
            .map(|(c, cell)| parse_number(cell, line, c + 1))
            .collect::<Result<Vec<f64>, CsvError>>()?;
        table.rows.push(row);
        table.lines.push(line);
    }
    if table.rows.is_empty() {
        return Err(CsvError::NoRows);
    }
    Ok(table)
}

/// A first line is a header when none of its cells is a number (and none is empty).
fn is_header(cells: &[&str]) -> bool {
    cells
        .iter()
        .all(|c| !c.trim().is_empty() && c.trim().parse::<f64>().is_err())
}

/// Parses a comma-separated list of finite numbers given on the command line (`--goal 1,0`).
///
/// # Errors
/// As [`parse_number`], with line 1.
pub fn parse_list(text: &str) -> Result<Vec<f64>, CsvError> {
    text.split(',')
        .enumerate()
        .map(|(c, cell)| parse_number(cell, 1, c + 1))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_rows_with_a_header_blank_lines_and_comments() {
        let t = parse("x,y\n\n0,0\r\n# a comment\n 1.5 , -2e-3 \n").expect("valid");
        assert_eq!(t.columns, 2, "columns");
        assert_eq!(t.rows, vec![vec![0.0, 0.0], vec![1.5, -0.002]], "rows");
        assert_eq!(t.lines, vec![3, 5], "line numbers count every line");
        assert_eq!(
            t.header,
            Some(vec!["x".to_owned(), "y".to_owned()]),
            "header"
        );
    }

    #[test]
    fn any_number_of_columns() {
        let t = parse("1\n2\n3").expect("one column");
        assert_eq!(t.columns, 1, "one column");
        let t = parse("1,2,3\n4,5,6").expect("three columns");
        assert_eq!((t.columns, t.header), (3, None), "no header when numeric");
    }

    #[test]
    fn names_the_line_of_a_bad_cell() {
        assert_eq!(
            parse("0,0\n1,1\n2,abc\n"),
            Err(CsvError::NotANumber {
                line: 3,
                cell: "abc".to_owned()
            }),
            "non-numeric cell"
        );
        let e = parse("0,0\nNaN,1\n").expect_err("NaN");
        assert_eq!(e.line(), Some(2), "NaN line");
        assert_eq!(
            e.to_string(),
            "\"NaN\" is not a finite number",
            "NaN message"
        );
        assert!(
            matches!(
                parse("0,0\n1,inf"),
                Err(CsvError::NotFinite { line: 2, .. })
            ),
            "infinity"
        );
        assert_eq!(
            parse("0,0\n1,\n"),
            Err(CsvError::EmptyCell { line: 2, column: 2 }),
            "empty cell"
        );
    }

    #[test]
    fn other_separators_get_a_hint() {
        let e = parse("x;y\n0;0\n1;1\n").expect_err("semicolon");
        assert!(
            e.to_string().ends_with("(columns are separated by commas)"),
            "{e}"
        );
    }

    #[test]
    fn a_mixed_first_line_is_data_not_a_header() {
        assert!(
            matches!(
                parse("1,abc\n2,3"),
                Err(CsvError::NotANumber { line: 1, .. })
            ),
            "mixed first line"
        );
    }

    #[test]
    fn ragged_rows_are_refused() {
        let e = parse("x,y\n0,0\n1,1,1\n").expect_err("ragged");
        assert_eq!(
            e,
            CsvError::Ragged {
                line: 3,
                found: 3,
                expected: 2,
                first_line: 1
            },
            "ragged"
        );
        assert_eq!(e.to_string(), "3 columns where line 1 has 2", "message");
    }

    #[test]
    fn no_rows_is_an_error() {
        assert_eq!(parse(""), Err(CsvError::NoRows), "empty");
        assert_eq!(parse("\n\n  \n"), Err(CsvError::NoRows), "blank");
        assert_eq!(parse("x,y\n"), Err(CsvError::NoRows), "header only");
    }

    #[test]
    fn long_cells_are_shortened_in_messages() {
        let long = "a".repeat(100);
        let e = parse(&format!("0,{long}")).expect_err("bad");
        assert!(e.to_string().chars().count() < 60, "shortened: {e}");
    }

    #[test]
    fn lists_parse_like_cells() {
        assert_eq!(
            parse_list("1, -0.5").expect("valid"),
            vec![1.0, -0.5],
            "list"
        );
        assert!(parse_list("1,").is_err(), "trailing comma");
        assert!(parse_list("1,x").is_err(), "not a number");
    }
}
