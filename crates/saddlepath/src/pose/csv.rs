//! The pose CSV format, parsed from text (no I/O: the command line and the app read the file).
//!
//! One pose a line, `x,y,z,qw,qx,qy,qz` (`w` first), comma-separated, cells trimmed; blank lines
//! and lines starting with `#` are skipped; the first remaining line is a header when one of its
//! cells is not a number. A header whose first cell is `t` adds a first column of times in
//! seconds (strictly increasing): the demonstration is then taken at those times. Any sign of a
//! quaternion is accepted (the signs are made continuous); a quaternion whose norm is not 1 is
//! normalised and reported in [`PoseCsv::warnings`]. Line numbers are 1-based and count every
//! line of the text.

use alloc::string::String;
use alloc::vec::Vec;
use core::fmt;

use glam::{DQuat, DVec3};

use super::{Pose, PoseTrajectory, quat};
use crate::trajectory::MAX_POINTS;

/// The columns of a pose row.
pub const POSE_COLUMNS: usize = 7;

/// How far from 1 a quaternion's norm may be before it is reported as normalised.
pub const REPORTED_NORM_ERROR: f64 = 1e-9;

/// A parsed pose file.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseCsv {
    /// The times of the `t` column (seconds), if the header has one.
    pub times: Option<Vec<f64>>,
    /// The poses in file order, each quaternion normalised (signs as in the file).
    pub poses: Vec<Pose>,
    /// The 1-based line of each pose.
    pub lines: Vec<usize>,
    /// What was repaired on the way in.
    pub warnings: Vec<PoseCsvWarning>,
}

/// Something repaired on the way in, for the front ends to say.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PoseCsvWarning {
    /// A quaternion whose norm was not 1 (within [`REPORTED_NORM_ERROR`]) was normalised.
    Normalised {
        /// Its line.
        line: usize,
        /// Its norm in the file.
        norm: f64,
    },
}

impl fmt::Display for PoseCsvWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Normalised { line, norm } => write!(
                f,
                "line {line}: the quaternion's norm is {norm}, not 1: normalised"
            ),
        }
    }
}

/// What is wrong with a pose file, and on which line.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum PoseCsvError {
    /// No pose rows at all.
    NoRows,
    /// A header other than `x,y,z,qw,qx,qy,qz` or `t,x,y,z,qw,qx,qy,qz` in length.
    Header {
        /// Its line.
        line: usize,
        /// Its number of cells.
        found: usize,
    },
    /// A row with the wrong number of cells.
    Columns {
        /// Its line.
        line: usize,
        /// Cells on this line.
        found: usize,
        /// Cells a row needs (7, or 8 with a `t` column).
        expected: usize,
    },
    /// A row of a planar (or 3-D point) path in a file of poses, or the other way round.
    Mixed {
        /// Its line.
        line: usize,
        /// Cells on this line.
        found: usize,
        /// The line of a pose row.
        pose_line: usize,
    },
    /// A cell that is not a number.
    NotANumber {
        /// Its line.
        line: usize,
        /// The cell, trimmed (shortened if long).
        cell: String,
    },
    /// A NaN or infinite position or time.
    NonFinite {
        /// Its line.
        line: usize,
        /// Its 1-based column.
        column: usize,
    },
    /// A quaternion with a NaN or infinite component.
    NonFiniteQuaternion {
        /// Its line.
        line: usize,
    },
    /// A quaternion of all zeros, which is no rotation.
    ZeroQuaternion {
        /// Its line.
        line: usize,
    },
    /// A time not later than the one before.
    TimesNotIncreasing {
        /// Its line.
        line: usize,
    },
    /// More than 100000 poses.
    TooManyRows,
    /// The poses are valid one by one but not as a demonstration (all at one position, or a
    /// coordinate beyond ±1e12).
    Demonstration(crate::error::Error),
}

impl PoseCsvError {
    /// The line at fault, if the problem is on one line.
    #[must_use]
    pub fn line(&self) -> Option<usize> {
        match self {
            Self::Header { line, .. }
            | Self::Columns { line, .. }
            | Self::Mixed { line, .. }
            | Self::NotANumber { line, .. }
            | Self::NonFinite { line, .. }
            | Self::NonFiniteQuaternion { line }
            | Self::ZeroQuaternion { line }
            | Self::TimesNotIncreasing { line } => Some(*line),
            Self::NoRows | Self::TooManyRows | Self::Demonstration(_) => None,
        }
    }
}

impl fmt::Display for PoseCsvError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NoRows => f.write_str("no pose rows (x,y,z,qw,qx,qy,qz)"),
            Self::Header { line, found } => write!(
                f,
                "line {line}: a header of {found} cells: a pose file has x,y,z,qw,qx,qy,qz or t,x,y,z,qw,qx,qy,qz"
            ),
            Self::Columns {
                line,
                found,
                expected,
            } if *found == POSE_COLUMNS + 1 && *expected == POSE_COLUMNS => write!(
                f,
                "line {line}: 8 cells where a pose row has 7 (x,y,z,qw,qx,qy,qz): to give times, start the file with the header t,x,y,z,qw,qx,qy,qz"
            ),
            Self::Columns {
                line,
                found,
                expected,
            } => write!(
                f,
                "line {line}: {found} cells where a pose row has {expected}"
            ),
            Self::Mixed {
                line,
                found,
                pose_line,
            } => write!(
                f,
                "line {line}: {found} cells, a point of a path, in a file of poses (line {pose_line} is a pose): the file mixes 2-D points and poses"
            ),
            Self::NotANumber { line, cell } => write!(f, "line {line}: {cell:?} is not a number"),
            Self::NonFinite { line, column } => {
                write!(f, "line {line}: cell {column} is not a finite number")
            }
            Self::NonFiniteQuaternion { line } => {
                write!(f, "line {line}: the quaternion is not finite")
            }
            Self::ZeroQuaternion { line } => {
                write!(
                    f,
                    "line {line}: the quaternion is zero, which is no rotation"
                )
            }
            Self::TimesNotIncreasing { line } => write!(
                f,
                "line {line}: the time is not later than the one before (times must increase)"
            ),
            Self::TooManyRows => f.write_str("more than 100000 poses"),
            Self::Demonstration(e) => write!(f, "not a usable demonstration: {e}"),
        }
    }
}

impl core::error::Error for PoseCsvError {}

/// The longest cell quoted in an error message.
const MAX_QUOTED_CELL: usize = 40;

/// Parses a pose file (see the module documentation).
///
/// # Errors
/// A [`PoseCsvError`] naming the line: wrong number of cells, a file mixing 2-D points and
/// poses, a cell that is not a number, a non-finite value, a zero or non-finite quaternion,
/// times that do not increase; or no rows, or too many.
pub fn parse(text: &str) -> Result<PoseCsv, PoseCsvError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'))
        .peekable();
    let mut timed = false;
    if let Some(&(line, first)) = lines.peek() {
        let cells: Vec<&str> = first.split(',').map(str::trim).collect();
        if cells.iter().any(|c| c.parse::<f64>().is_err()) {
            timed = cells.first().is_some_and(|c| c.eq_ignore_ascii_case("t"));
            let wanted = if timed {
                POSE_COLUMNS + 1
            } else {
                POSE_COLUMNS
            };
            if cells.len() != wanted {
                return Err(PoseCsvError::Header {
                    line,
                    found: cells.len(),
                });
            }
            lines.next();
        }
    }
    let expected = if timed {
        POSE_COLUMNS + 1
    } else {
        POSE_COLUMNS
    };
    let mut out = PoseCsv {
        times: timed.then(Vec::new),
        poses: Vec::new(),
        lines: Vec::new(),
        warnings: Vec::new(),
    };
    for (line, text) in lines {
        let cells: Vec<&str> = text.split(',').map(str::trim).collect();
        if cells.len() != expected {
            let is_point = matches!(cells.len(), 2 | 3);
            return Err(match out.lines.first() {
                Some(&pose_line) if is_point => PoseCsvError::Mixed {
                    line,
                    found: cells.len(),
                    pose_line,
                },
                _ => PoseCsvError::Columns {
                    line,
                    found: cells.len(),
                    expected,
                },
            });
        }
        if out.poses.len() == MAX_POINTS {
            return Err(PoseCsvError::TooManyRows);
        }
        let mut values = [0.0; POSE_COLUMNS + 1];
        for (column, (cell, v)) in cells.iter().zip(values.iter_mut()).enumerate() {
            *v = cell.parse::<f64>().map_err(|_| PoseCsvError::NotANumber {
                line,
                cell: cell.chars().take(MAX_QUOTED_CELL).collect(),
            })?;
            let in_quaternion = column >= expected - 4;
            if !v.is_finite() && !in_quaternion {
                return Err(PoseCsvError::NonFinite {
                    line,
                    column: column + 1,
                });
            }
        }
        let (time, row) = if timed {
            (Some(values[0]), &values[1..])
        } else {
            (None, &values[..POSE_COLUMNS])
        };
        if let (Some(t), Some(times)) = (time, out.times.as_mut()) {
            if times.last().is_some_and(|before| t <= *before) {
                return Err(PoseCsvError::TimesNotIncreasing { line });
            }
            times.push(t);
        }
        let q = DQuat::from_xyzw(row[4], row[5], row[6], row[3]);
        if !q.is_finite() {
            return Err(PoseCsvError::NonFiniteQuaternion { line });
        }
        let largest = q.to_array().iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if largest == 0.0 {
            return Err(PoseCsvError::ZeroQuaternion { line });
        }
        // Scaled by its largest component first, so that huge or tiny components neither
        // overflow nor underflow the norm.
        let scaled = q / largest;
        let norm = quat::norm(scaled) * largest;
        if (norm - 1.0).abs() > REPORTED_NORM_ERROR {
            out.warnings.push(PoseCsvWarning::Normalised { line, norm });
        }
        let orientation = if norm == 1.0 {
            q
        } else {
            scaled / quat::norm(scaled)
        };
        out.poses.push(Pose {
            position: DVec3::new(row[0], row[1], row[2]),
            orientation,
        });
        out.lines.push(line);
    }
    if out.poses.is_empty() {
        return Err(PoseCsvError::NoRows);
    }
    Ok(out)
}

impl PoseCsv {
    /// The demonstration: at the file's times, or at a constant pace without a `t` column.
    ///
    /// # Errors
    /// [`PoseCsvError::Demonstration`] as [`PoseTrajectory::new`] (fewer than two poses, all at
    /// one position, coordinates beyond ±1e12).
    pub fn trajectory(&self) -> Result<PoseTrajectory, PoseCsvError> {
        match &self.times {
            Some(times) => PoseTrajectory::new(times.clone(), self.poses.clone()),
            None => PoseTrajectory::uniform(self.poses.clone()),
        }
        .map_err(PoseCsvError::Demonstration)
    }
}

/// Writes poses as a pose file (with a `t` column when `times` are given), the inverse of
/// [`parse`]: shortest round-trip decimals.
#[must_use]
pub fn write(times: Option<&[f64]>, poses: &[Pose]) -> String {
    use core::fmt::Write;
    let mut out = String::new();
    out.push_str(if times.is_some() {
        "t,x,y,z,qw,qx,qy,qz\n"
    } else {
        "x,y,z,qw,qx,qy,qz\n"
    });
    for (j, pose) in poses.iter().enumerate() {
        let t = times.and_then(|t| t.get(j)).copied();
        for (c, v) in t.into_iter().chain(pose.to_row()).enumerate() {
            if c > 0 {
                out.push(',');
            }
            // Plain decimals for ordinary magnitudes, exponents for tiny and huge ones (both
            // exact).
            let _ = if v == 0.0 || (1e-4..1e15).contains(&v.abs()) {
                write!(out, "{v}")
            } else {
                write!(out, "{v:e}")
            };
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_headers_times_signs_and_norms() {
        let text = "# a comment\nt,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n\n0.5,1,0,0,-2,0,0,0\n2,1,1,0,0.6,0,0,0.8\n";
        let parsed = parse(text).expect("valid");
        assert_eq!(parsed.times.as_deref(), Some(&[0.0, 0.5, 2.0][..]));
        assert_eq!(parsed.lines, [3, 5, 6]);
        assert_eq!(
            parsed.warnings,
            [PoseCsvWarning::Normalised { line: 5, norm: 2.0 }]
        );
        assert_eq!(
            parsed.poses[1].orientation,
            DQuat::from_xyzw(0.0, 0.0, 0.0, -1.0)
        );
        let demo = parsed.trajectory().expect("a demonstration");
        // The sign flip of line 5 is made continuous.
        assert_eq!(demo.poses()[1].orientation, DQuat::IDENTITY);
        let untimed = parse("1,2,3,1,0,0,0\n2,2,3,1,0,0,0").expect("valid");
        assert_eq!(untimed.times, None);
        let again = parse(&write(Some(&[0.0, 0.5, 2.0]), &parsed.poses)).expect("round trip");
        assert_eq!(again.poses, parsed.poses);
    }

    #[test]
    fn bad_files_name_the_line() {
        let cases: [(&str, Option<usize>, &str); 9] = [
            ("0,0,0,1,0,0,0\n0,0,0,0,0,0,0\n", Some(2), "zero"),
            ("0,0,0,1,0,0,0\n0,0,0,NaN,0,0,0\n", Some(2), "not finite"),
            ("0,0,0,1,0,0,0\n0,0,0,1,0,0\n", Some(2), "6 cells"),
            ("0,0,0,1,0,0,0\n0.5,0.5\n", Some(2), "mixes"),
            ("x,y\n0,0\n1,1\n", Some(1), "header"),
            ("0,0\n1,1\n", Some(1), "2 cells"),
            ("0,0,0,0,1,0,0,0\n", Some(1), "header t,x,y"),
            (
                "t,x,y,z,qw,qx,qy,qz\n1,0,0,0,1,0,0,0\n1,1,0,0,1,0,0,0\n",
                Some(3),
                "later",
            ),
            ("0,inf,0,1,0,0,0\n", Some(1), "cell 2"),
        ];
        for (text, line, says) in cases {
            let error = parse(text).expect_err(text);
            assert_eq!(error.line(), line, "{text:?}: {error}");
            let message = alloc::format!("{error}");
            assert!(message.contains(says), "{text:?}: {message}");
        }
        assert_eq!(parse("# nothing\n"), Err(PoseCsvError::NoRows));
        // Huge and tiny quaternions are normalised, not lost to overflow or underflow.
        for scale in [1e300, 1e-300] {
            let text = alloc::format!("0,0,0,{scale},0,0,{scale}\n1,0,0,{scale},0,0,0\n");
            let parsed = parse(&text).expect("valid");
            let q = parsed.poses[0].orientation;
            assert!(
                (quat::norm(q) - 1.0).abs() < 1e-15 && (q.w - q.z).abs() < 1e-15,
                "{q:?}"
            );
            assert_eq!(parsed.warnings.len(), 2);
        }
        assert!(matches!(
            parse("0,0,0,1,0,0,0\n").expect("one row").trajectory(),
            Err(PoseCsvError::Demonstration(_))
        ));
    }
}
