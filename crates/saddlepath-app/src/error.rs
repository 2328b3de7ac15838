//! The app's one error type: why a command, an import or a save was refused.

use core::fmt;

/// Why something the user asked for did not happen. The document is unchanged whenever one of
/// these is returned.
#[derive(Debug, Clone, PartialEq)]
pub enum AppError {
    /// The library refused a value (out of range, diverged, degenerate learning problem).
    Model(saddlepath::Error),
    /// A value the app itself limits (K out of the slider's range, too many steps, not 2-D).
    Invalid(String),
    /// A stroke that cannot be a path (a click, NaN, too short).
    Stroke(String),
    /// A document file or link that could not be read.
    Import(String),
    /// A document of a format version this app does not read.
    Version {
        /// The file's `version`.
        found: u64,
        /// The version this app writes.
        supported: u32,
    },
    /// Saving, exporting or copying failed.
    Io(String),
}

impl fmt::Display for AppError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Model(e) => write!(f, "{e}"),
            Self::Invalid(m) | Self::Stroke(m) | Self::Import(m) | Self::Io(m) => f.write_str(m),
            Self::Version { found, supported } => write!(
                f,
                "document format version {found} is not supported (this app reads version {supported})"
            ),
        }
    }
}

impl std::error::Error for AppError {}

impl From<saddlepath::Error> for AppError {
    fn from(e: saddlepath::Error) -> Self {
        Self::Model(e)
    }
}

/// The app's result type.
pub type AppResult<T> = Result<T, AppError>;
