//! The command's one error type: a single line that names the file, line or flag at fault.

use std::fmt;
use std::path::Path;

/// Why a command failed. It displays as one line (newlines in the parts are replaced), which the
/// binary prints after `error: ` on stderr before it exits with status 2.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CliError {
    message: String,
}

impl CliError {
    /// An error with a free-form message.
    #[must_use]
    pub fn new(message: impl fmt::Display) -> Self {
        Self {
            message: one_line(&message.to_string()),
        }
    }

    /// A problem with a whole file: `path: problem`.
    #[must_use]
    pub fn in_file(path: &Path, problem: impl fmt::Display) -> Self {
        Self::new(format_args!("{}: {problem}", path.display()))
    }

    /// A problem on one line of a file (1-based): `path line N: problem`.
    #[must_use]
    pub fn at_line(path: &Path, line: usize, problem: impl fmt::Display) -> Self {
        Self::new(format_args!("{} line {line}: {problem}", path.display()))
    }

    /// A problem on one line of a file if the line is known, else with the whole file.
    #[must_use]
    pub fn in_file_at(path: &Path, line: Option<usize>, problem: impl fmt::Display) -> Self {
        match line {
            Some(line) => Self::at_line(path, line, problem),
            None => Self::in_file(path, problem),
        }
    }

    /// A bad flag value: `--flag value: problem`.
    #[must_use]
    pub fn flag(flag: &str, value: impl fmt::Display, problem: impl fmt::Display) -> Self {
        Self::new(format_args!("{flag} {value}: {problem}"))
    }

    /// The message, without the `error: ` prefix.
    #[must_use]
    pub fn message(&self) -> &str {
        &self.message
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for CliError {}

impl From<saddlepath::Error> for CliError {
    fn from(e: saddlepath::Error) -> Self {
        Self::new(e)
    }
}

/// Replaces line breaks and other control characters, so a message is always one line.
fn one_line(s: &str) -> String {
    s.chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect()
}

/// `"1 point"`, `"2 points"`: a count with its noun.
#[must_use]
pub fn counted(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// The command's result type.
pub type CliResult<T> = Result<T, CliError>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_are_one_line_and_name_their_source() {
        let e = CliError::at_line(Path::new("a\nb.csv"), 3, "\"x\" is not a number");
        assert_eq!(
            e.to_string(),
            "a b.csv line 3: \"x\" is not a number",
            "line breaks in a path are flattened"
        );
        let e = CliError::flag("--kernels", 0, "must be at least 1");
        assert_eq!(e.message(), "--kernels 0: must be at least 1", "flag form");
    }
}
