//! The task-space ↔ screen mapping of the canvas: equal scale on both axes, y up.

use egui::{Pos2, Rect, pos2};

/// A rectangle in task space (model units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelRect {
    /// The lower-left corner.
    pub min: [f64; 2],
    /// The upper-right corner.
    pub max: [f64; 2],
}

impl ModelRect {
    /// The smallest rectangle holding every point, grown by `margin` of its size on each side
    /// (and at least a small absolute size, so a single point still gives a view).
    #[must_use]
    pub fn around(points: impl IntoIterator<Item = [f64; 2]>, margin: f64) -> Option<Self> {
        let mut min = [f64::INFINITY; 2];
        let mut max = [f64::NEG_INFINITY; 2];
        for p in points {
            if p.iter().all(|v| v.is_finite()) {
                for d in 0..2 {
                    min[d] = min[d].min(p[d]);
                    max[d] = max[d].max(p[d]);
                }
            }
        }
        if !(min[0] <= max[0] && min[1] <= max[1]) {
            return None;
        }
        let span = (max[0] - min[0]).max(max[1] - min[1]).max(1e-3);
        let pad = span * margin;
        Some(Self {
            min: [min[0] - pad, min[1] - pad],
            max: [max[0] + pad, max[1] + pad],
        })
    }

    fn centre(&self) -> [f64; 2] {
        [
            0.5 * (self.min[0] + self.max[0]),
            0.5 * (self.min[1] + self.max[1]),
        ]
    }
}

/// Maps task space into a screen rectangle, fitting the model rectangle with equal x and y
/// scale and centring it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScreenFromModel {
    /// Screen points per model unit.
    pub scale: f64,
    centre_model: [f64; 2],
    centre_screen: Pos2,
    /// The screen rectangle.
    pub screen: Rect,
}

impl ScreenFromModel {
    /// The mapping that shows `model` inside `screen`.
    #[must_use]
    pub fn new(model: ModelRect, screen: Rect) -> Self {
        let w = (model.max[0] - model.min[0]).max(1e-9);
        let h = (model.max[1] - model.min[1]).max(1e-9);
        let scale = (f64::from(screen.width()) / w)
            .min(f64::from(screen.height()) / h)
            .max(1e-9);
        Self {
            scale,
            centre_model: model.centre(),
            centre_screen: screen.center(),
            screen,
        }
    }

    /// Screen position of a task-space point.
    #[must_use]
    pub fn screen(&self, p: [f64; 2]) -> Pos2 {
        pos2(
            self.centre_screen.x + ((p[0] - self.centre_model[0]) * self.scale) as f32,
            self.centre_screen.y - ((p[1] - self.centre_model[1]) * self.scale) as f32,
        )
    }

    /// Task-space point under a screen position.
    #[must_use]
    pub fn model(&self, pos: Pos2) -> [f64; 2] {
        [
            self.centre_model[0] + f64::from(pos.x - self.centre_screen.x) / self.scale,
            self.centre_model[1] - f64::from(pos.y - self.centre_screen.y) / self.scale,
        ]
    }

    /// The task-space rectangle the whole screen rectangle shows.
    #[must_use]
    pub fn visible(&self) -> ModelRect {
        let a = self.model(self.screen.left_bottom());
        let b = self.model(self.screen.right_top());
        ModelRect { min: a, max: b }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_and_screen_round_trip() {
        let t = ScreenFromModel::new(
            ModelRect {
                min: [-1.0, -0.5],
                max: [1.0, 0.5],
            },
            Rect::from_min_max(pos2(10.0, 20.0), pos2(410.0, 220.0)),
        );
        let p = [0.25, -0.3];
        let q = t.model(t.screen(p));
        assert!(
            (p[0] - q[0]).abs() < 1e-5 && (p[1] - q[1]).abs() < 1e-5,
            "{q:?}"
        );
        assert!(t.screen([0.0, 1.0]).y < t.screen([0.0, 0.0]).y, "y is up");
    }
}
