//! Which arrangement of panels the window gets, and which panels the user opened.
//!
//! The canvas and the timeline are the app; the parameter panel and the figures make room for
//! them as the window narrows. [`Layout::for_window`] is a pure function of the window's size in
//! egui points (CSS pixels on the web), so each arrangement is chosen the same way on every
//! frame and in tests. Which panels are open ([`Panels`]) is view state, saved with the canvas's
//! pan and zoom under [`VIEW_PREFS_KEY`] ([`ViewPrefs`]); an absent or older entry reads as the
//! defaults, never as an error.

use serde::{Deserialize, Serialize};

/// The storage key of the view preferences (open panels, the canvas's view).
pub const VIEW_PREFS_KEY: &str = "saddlepath.view";

/// From this width up, both panels stand beside the canvas (the desktop layout).
pub const WIDE_MIN_WIDTH: f32 = 1200.0;
/// From this width up (below [`WIDE_MIN_WIDTH`]), the parameters stay beside the canvas and the
/// figures become a drawer.
pub const MEDIUM_MIN_WIDTH: f32 = 900.0;
/// Below this width the window always gets one column.
pub const COLUMN_MAX_WIDTH: f32 = 600.0;
/// Below [`MEDIUM_MIN_WIDTH`], a window at least this many times as tall as wide (a tablet or a
/// phone held upright) gets one column.
pub const COLUMN_ASPECT: f32 = 1.3;

/// How the panels are arranged around the canvas.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Layout {
    /// Parameters on the left, figures on the right, the canvas between (the desktop layout).
    #[default]
    Wide,
    /// Parameters on the left; the figures in a drawer over the canvas's right side, opened from
    /// the toolbar.
    Medium,
    /// Both panels in drawers over the canvas, opened from the toolbar.
    Narrow,
    /// One column: the canvas, the timeline, then the panels as tabs below them.
    Column,
}

impl Layout {
    /// The layout for a window of `size` egui points.
    #[must_use]
    pub fn for_window(size: egui::Vec2) -> Self {
        let (w, h) = (size.x, size.y);
        if !(w.is_finite() && h.is_finite()) || w >= WIDE_MIN_WIDTH {
            Self::Wide
        } else if w >= MEDIUM_MIN_WIDTH {
            Self::Medium
        } else if w < COLUMN_MAX_WIDTH || h >= COLUMN_ASPECT * w {
            Self::Column
        } else {
            Self::Narrow
        }
    }

    /// The name the web test hook reports (`wide`, `medium`, `narrow`, `column`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Wide => "wide",
            Self::Medium => "medium",
            Self::Narrow => "narrow",
            Self::Column => "column",
        }
    }

    /// Whether the parameter panel stands beside the canvas.
    #[must_use]
    pub fn parameters_beside(self) -> bool {
        matches!(self, Self::Wide | Self::Medium)
    }

    /// Whether the figure panel stands beside the canvas.
    #[must_use]
    pub fn figures_beside(self) -> bool {
        self == Self::Wide
    }
}

/// The panel a one-column layout shows below the timeline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ColumnTab {
    /// No panel: the canvas takes the room.
    None,
    /// The parameter panel.
    #[default]
    Parameters,
    /// The figures.
    Figures,
}

/// Which panels are open where they can be closed (drawers and the column's tabs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct Panels {
    /// The parameter drawer (the narrow layout).
    pub parameters: bool,
    /// The figure drawer (the medium and narrow layouts).
    pub figures: bool,
    /// The one-column layout's tab.
    pub column_tab: ColumnTab,
}

/// The canvas's visible task-space rectangle, kept for the path and `K` it was chosen on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SavedView {
    /// The visible rectangle's corners, `[min_x, min_y, max_x, max_y]`.
    pub rect: [f64; 4],
    /// [`path_fingerprint`] of the path and `K` it was chosen on: another document refits.
    pub fingerprint: u64,
}

/// The view preferences that persist: open panels and the canvas's pan and zoom (not part of
/// the document, not undoable).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct ViewPrefs {
    /// Which panels are open.
    pub panels: Panels,
    /// The canvas's view, when the user panned or zoomed it.
    pub canvas: Option<SavedView>,
}

impl ViewPrefs {
    /// Reads saved preferences; missing fields take their defaults, and anything unreadable or
    /// not finite gives the defaults.
    #[must_use]
    pub fn from_json(text: &str) -> Self {
        let mut prefs = serde_json::from_str::<Self>(text).unwrap_or_default();
        if let Some(saved) = prefs.canvas {
            let [x0, y0, x1, y1] = saved.rect;
            let ok = saved.rect.iter().all(|v| v.is_finite()) && x1 > x0 && y1 > y0;
            if !ok {
                prefs.canvas = None;
            }
        }
        prefs
    }

    /// The preferences as JSON.
    #[must_use]
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }
}

/// A fingerprint of a path (its coordinates' bits, in order) and `K` (FNV-1a, the same on every
/// target), so a saved view is restored only onto the document it was chosen on.
#[must_use]
pub fn path_fingerprint(flat_path: &[f64], kernels: usize) -> u64 {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    let bytes = flat_path
        .iter()
        .flat_map(|v| v.to_bits().to_le_bytes())
        .chain((kernels as u64).to_le_bytes());
    for b in bytes {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(0x0100_0000_01b3);
    }
    hash
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui::vec2;

    #[test]
    fn the_five_test_windows_get_their_layouts() {
        assert_eq!(Layout::for_window(vec2(1920.0, 1080.0)), Layout::Wide);
        assert_eq!(Layout::for_window(vec2(1280.0, 720.0)), Layout::Wide);
        assert_eq!(Layout::for_window(vec2(1024.0, 768.0)), Layout::Medium);
        assert_eq!(Layout::for_window(vec2(820.0, 1180.0)), Layout::Column);
        assert_eq!(Layout::for_window(vec2(390.0, 844.0)), Layout::Column);
    }

    #[test]
    fn the_thresholds_fall_where_documented() {
        assert_eq!(Layout::for_window(vec2(1200.0, 800.0)), Layout::Wide);
        assert_eq!(Layout::for_window(vec2(1199.0, 800.0)), Layout::Medium);
        assert_eq!(Layout::for_window(vec2(900.0, 2000.0)), Layout::Medium);
        assert_eq!(Layout::for_window(vec2(899.0, 700.0)), Layout::Narrow);
        // A landscape phone or a small window: drawers, not a column.
        assert_eq!(Layout::for_window(vec2(844.0, 390.0)), Layout::Narrow);
        assert_eq!(Layout::for_window(vec2(700.0, 909.0)), Layout::Narrow);
        assert_eq!(Layout::for_window(vec2(700.0, 910.0)), Layout::Column);
        assert_eq!(Layout::for_window(vec2(599.0, 300.0)), Layout::Column);
        assert_eq!(
            Layout::for_window(vec2(f32::NAN, 800.0)),
            Layout::Wide,
            "a size not known yet keeps the desktop layout"
        );
    }

    #[test]
    fn only_the_wide_layout_keeps_both_panels_beside_the_canvas() {
        let all = [Layout::Wide, Layout::Medium, Layout::Narrow, Layout::Column];
        let beside: Vec<(bool, bool)> = all
            .iter()
            .map(|l| (l.parameters_beside(), l.figures_beside()))
            .collect();
        assert_eq!(
            beside,
            [(true, true), (true, false), (false, false), (false, false)]
        );
        let names: Vec<&str> = all.iter().map(|l| l.name()).collect();
        assert_eq!(names, ["wide", "medium", "narrow", "column"]);
    }

    #[test]
    fn prefs_round_trip_and_old_or_bad_entries_read_as_defaults() {
        let prefs = ViewPrefs {
            panels: Panels {
                parameters: true,
                figures: false,
                column_tab: ColumnTab::Figures,
            },
            canvas: Some(SavedView {
                rect: [-1.0, -2.0, 3.0, 4.0],
                fingerprint: 7,
            }),
        };
        assert_eq!(ViewPrefs::from_json(&prefs.to_json()), prefs);
        // An entry from before a field existed keeps what it has and defaults the rest.
        let old = ViewPrefs::from_json(r#"{"panels":{"figures":true}}"#);
        assert!(old.panels.figures && !old.panels.parameters);
        assert_eq!(old.panels.column_tab, ColumnTab::Parameters);
        assert_eq!(old.canvas, None);
        assert_eq!(ViewPrefs::from_json("not json"), ViewPrefs::default());
        assert_eq!(ViewPrefs::from_json("{}"), ViewPrefs::default());
        let inverted = r#"{"canvas":{"rect":[1.0,0.0,0.0,1.0],"fingerprint":1}}"#;
        assert_eq!(ViewPrefs::from_json(inverted).canvas, None, "an empty view");
    }

    #[test]
    fn the_fingerprint_tells_paths_and_k_apart() {
        let a = path_fingerprint(&[0.0, 1.0, 2.0, 3.0], 10);
        assert_eq!(a, path_fingerprint(&[0.0, 1.0, 2.0, 3.0], 10));
        assert_ne!(a, path_fingerprint(&[0.0, 1.0, 2.0, 3.5], 10));
        assert_ne!(a, path_fingerprint(&[0.0, 1.0, 2.0, 3.0], 11));
        assert_ne!(
            path_fingerprint(&[0.0], 1),
            path_fingerprint(&[-0.0], 1),
            "bits, not values"
        );
    }
}
