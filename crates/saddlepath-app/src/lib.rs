//! Saddlepath's app: DMPs and SMPs side by side, in the browser (WebAssembly) and natively.
//!
//! The paper's point, at a glance: an SMP weight `w_i` is a place in task space,
//! `p_i = g + w_i / (α_y β_y)` (eqs. 1 and 5), where the movement settles while saddle `i` is
//! active, so its weights lie on the path; a DMP's weights (eq. 2) lie far from it (Fig. 6).
//!
//! # Shape
//! - [`document`]: the persisted [`document::Document`] (no egui types); [`format`](mod@format): its versioned
//!   file form, the app's own serde types.
//! - [`command`]: every edit is a [`command::Command`]; undo merges a whole drag.
//! - [`derived`]: activations, rollouts and costs, rebuilt only as far as a change needs.
//! - [`session`]: document + derived + history; the one place edits are applied.
//! - [`pose_doc`], [`pose_view`]: a pose document's demonstration and hand-placed saddles, and
//!   its pose models (learned and rolled out by the library's `pose` module).
//! - [`routes`]: a branch drawn from the path, both routes learned by one saddle network, and
//!   the route decided live.
//! - [`live`]: the SMP stepped live by the library's `Runner`, to show a hold.
//! - [`playback`]: the current time, play/pause, speed and loop (view state, not an edit).
//! - [`views`]: small egui functions, one per panel and figure; [`layout`]: which panels stand
//!   where at each window size, and which the user opened.
//! - [`app`]: the eframe glue; `web` (wasm32 only): `WebHandle` and the test hook.

pub mod app;
pub mod clock;
pub mod command;
pub mod derived;
pub mod document;
pub mod error;
pub mod export;
pub mod fig7;
pub mod fit;
pub mod format;
pub mod layout;
pub mod live;
pub mod platform;
pub mod playback;
pub mod pose_doc;
pub mod pose_view;
pub mod rebuild;
pub mod routes;
pub mod session;
pub mod stroke;
pub mod timing;
pub mod views;
#[cfg(target_arch = "wasm32")]
pub mod web;

pub use app::SaddlepathApp;
