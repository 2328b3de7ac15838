//! The subcommands; each returns its whole output, so nothing reaches stdout on error.

pub mod bench;
pub mod decide;
pub mod eval;
pub mod learn;
pub mod network;
pub mod pose;
pub mod pose_rollout;
pub mod reproduce;
pub mod rollout;
pub mod timing;

use std::path::{Path, PathBuf};

use saddlepath::{Preset, Trajectory};

use crate::cli::Source;
use crate::error::{CliError, CliResult};
use crate::input;

/// A desired path and how to call it in messages and tables.
#[derive(Debug, Clone)]
pub struct Desired {
    /// The path and its goal.
    pub trajectory: Trajectory,
    /// The preset's name or the file's path.
    pub label: String,
    /// The file it was read from, if any.
    pub file: Option<PathBuf>,
}

impl Desired {
    /// An error of a computation on this path, naming the file it came from (if any).
    #[must_use]
    pub fn blame(&self, e: impl Into<CliError>) -> CliError {
        blame(self.file.as_deref(), e)
    }
}

/// `e`, prefixed with `file` when there is one: the input that led to a failed computation.
#[must_use]
pub fn blame(file: Option<&Path>, e: impl Into<CliError>) -> CliError {
    let e = e.into();
    match file {
        Some(path) => CliError::in_file(path, e),
        None => e,
    }
}

/// Loads `--trajectory` or `--input`, with `--goal` overriding the goal.
///
/// # Errors
/// A [`CliError`] naming the file or flag.
pub fn load(source: &Source, goal: Option<&str>) -> CliResult<Desired> {
    if source.input.len() > 1 {
        return Err(CliError::new(
            "--input: give one path (several only with --network, one per route)",
        ));
    }
    match (&source.trajectory, source.input.first()) {
        (Some(preset), _) => {
            let preset = Preset::from(*preset);
            let mut trajectory = preset.trajectory();
            if let Some(g) = goal {
                let goal = input::parse_goal(g, trajectory.dimensions(), preset.name())?;
                trajectory = trajectory.with_goal(goal)?;
            }
            Ok(Desired {
                trajectory,
                label: preset.name().to_owned(),
                file: None,
            })
        }
        (None, Some(path)) => Ok(Desired {
            trajectory: input::read_trajectory(path, goal)?,
            label: path.display().to_string(),
            file: Some(path.to_path_buf()),
        }),
        (None, None) => Err(CliError::new(
            "give a path with --trajectory NAME or --input FILE.csv",
        )),
    }
}
