//! The authors' script as fixtures: its trajectories and the Fig. 4 experiment (`docs/reference.md`
//! §2), built on the crate's Octave grids (`grid.rs`).

pub mod decision;
pub mod experiment;
pub mod presets;
