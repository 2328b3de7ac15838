//! Reading input files safely: size limit, UTF-8, and the trajectory CSV format.

use std::fs::File;
use std::io::{self, Read};
use std::path::Path;

use saddlepath::Trajectory;

use crate::csv;
use crate::error::{CliError, CliResult, counted};

/// The largest input file the command reads.
pub const MAX_FILE_BYTES: u64 = 16 * 1024 * 1024;

/// Reads a whole text file, refusing missing, unreadable, empty, oversized and non-UTF-8 files.
///
/// A leading byte-order mark is dropped.
///
/// # Errors
/// A [`CliError`] naming the file (and the line of the first invalid UTF-8 byte).
pub fn read_text(path: &Path) -> CliResult<String> {
    let file = File::open(path).map_err(|e| CliError::in_file(path, describe_io(&e)))?;
    let metadata = file
        .metadata()
        .map_err(|e| CliError::in_file(path, describe_io(&e)))?;
    if metadata.is_dir() {
        return Err(CliError::in_file(path, "is a directory, not a file"));
    }
    if metadata.len() > MAX_FILE_BYTES {
        return Err(too_large(path));
    }
    let mut bytes = Vec::new();
    // `take` also bounds files that grow while being read, and pipes.
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| CliError::in_file(path, describe_io(&e)))?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(too_large(path));
    }
    if bytes.is_empty() {
        return Err(CliError::in_file(path, "the file is empty"));
    }
    match String::from_utf8(bytes) {
        Ok(mut text) => {
            if text.starts_with('\u{feff}') {
                text.drain(..'\u{feff}'.len_utf8());
            }
            Ok(text)
        }
        Err(e) => {
            let valid = e.utf8_error().valid_up_to();
            let line = 1 + e.as_bytes()[..valid]
                .iter()
                .filter(|b| **b == b'\n')
                .count();
            Err(CliError::at_line(path, line, "is not valid UTF-8 text"))
        }
    }
}

fn too_large(path: &Path) -> CliError {
    CliError::in_file(
        path,
        format_args!(
            "the file is larger than the {} MiB limit",
            MAX_FILE_BYTES / (1024 * 1024)
        ),
    )
}

/// A short description of an I/O error, without the OS error number.
#[must_use]
pub fn describe_io(e: &io::Error) -> String {
    match e.kind() {
        io::ErrorKind::NotFound => "no such file".to_owned(),
        io::ErrorKind::PermissionDenied => "permission denied".to_owned(),
        io::ErrorKind::IsADirectory => "is a directory, not a file".to_owned(),
        _ => e.to_string(),
    }
}

/// Reads a trajectory CSV: one point per line (`D` columns), an optional header, blank lines
/// ignored. The goal is `goal` when given (it must have `D` coordinates), else the last point.
///
/// # Errors
/// A [`CliError`] naming the file and line, or the `--goal` flag.
pub fn read_trajectory(path: &Path, goal: Option<&str>) -> CliResult<Trajectory> {
    let text = read_text(path)?;
    let table = csv::parse(&text).map_err(|e| CliError::in_file_at(path, e.line(), &e))?;
    let goal = match goal {
        Some(g) => parse_goal(g, table.columns, &path.display().to_string())?,
        None => table.rows.last().cloned().unwrap_or_default(),
    };
    Trajectory::from_rows(&table.rows, goal).map_err(|e| CliError::in_file(path, e))
}

/// Parses `--goal X,Y,...` for a path with `dimensions` coordinates.
///
/// # Errors
/// A [`CliError`] naming the flag.
pub fn parse_goal(text: &str, dimensions: usize, path_label: &str) -> CliResult<Vec<f64>> {
    let goal = csv::parse_list(text).map_err(|e| CliError::flag("--goal", text, e))?;
    let limit = saddlepath::error::DIVERGENCE_LIMIT;
    if goal.iter().any(|g| g.abs() > limit) {
        return Err(CliError::flag(
            "--goal",
            text,
            format_args!("coordinates must lie within ±{limit:e}"),
        ));
    }
    if goal.len() != dimensions {
        return Err(CliError::flag(
            "--goal",
            text,
            format_args!(
                "has {}, the trajectory {path_label} has {dimensions}",
                counted(goal.len(), "coordinate", "coordinates")
            ),
        ));
    }
    Ok(goal)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_file(name: &str, bytes: &[u8]) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("saddlepath-cli-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join(name);
        std::fs::write(&path, bytes).expect("write temp file");
        path
    }

    #[test]
    fn invalid_utf8_names_its_line() {
        let path = temp_file("latin1.csv", b"0,0\n1,1\n2,\xe9\n");
        let e = read_text(&path).expect_err("invalid UTF-8");
        assert!(
            e.message()
                .ends_with("latin1.csv line 3: is not valid UTF-8 text"),
            "{e}"
        );
    }

    #[test]
    fn missing_and_empty_files_are_refused() {
        let e = read_text(Path::new("no/such/file.csv")).expect_err("missing");
        assert_eq!(e.message(), "no/such/file.csv: no such file", "missing");
        let path = temp_file("empty.csv", b"");
        let e = read_text(&path).expect_err("empty");
        assert!(e.message().ends_with("empty.csv: the file is empty"), "{e}");
    }

    #[test]
    fn a_byte_order_mark_is_dropped() {
        let path = temp_file("bom.csv", "\u{feff}x,y\n0,0\n1,2\n".as_bytes());
        let t = read_trajectory(&path, None).expect("valid");
        assert_eq!(t.goal(), [1.0, 2.0], "goal is the last point");
    }

    #[test]
    fn the_goal_flag_overrides_the_last_point() {
        let path = temp_file("goal.csv", b"0,0\n1,2\n");
        let t = read_trajectory(&path, Some("3,4")).expect("valid");
        assert_eq!(t.goal(), [3.0, 4.0], "goal from the flag");
        let e = read_trajectory(&path, Some("1e13,0")).expect_err("too far");
        assert!(
            e.message()
                .starts_with("--goal 1e13,0: coordinates must lie within"),
            "{e}"
        );
        let e = read_trajectory(&path, Some("3")).expect_err("wrong size");
        assert!(
            e.message().starts_with("--goal 3: has 1 coordinate,"),
            "{e}"
        );
    }

    #[test]
    fn a_single_distinct_point_is_refused_with_the_file_name() {
        let path = temp_file("single.csv", b"1,1\n1,1\n");
        let e = read_trajectory(&path, None).expect_err("one point");
        assert!(
            e.message()
                .contains("single.csv: a trajectory needs at least 2 distinct points"),
            "{e}"
        );
    }
}
