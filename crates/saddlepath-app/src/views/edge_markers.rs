//! Markers on the canvas's border for the handles outside the view: one per stretch of the
//! border, pointing at the handles beyond it. A marker for one handle carries its kernel's
//! number; where several fall on one stretch (hundreds of idle saddles and DMP weights at
//! `K = 1000`) one marker says how many, instead of a pile of numbers nobody can read. The
//! models share the stretches: a marker for one handle takes its kernel's colour, one for
//! several its model's, or grey where both models' handles fall together.

use egui::{Color32, Pos2, Rect, Vec2};
use saddlepath::ModelKind;

use super::{HandleOnScreen, kernel_colour, model_colour};

/// How long a stretch of the border one marker stands for, in points: a marker and its label
/// fit in it.
pub const STRETCH: f32 = 24.0;

/// One marker: where it sits, which way it points and what it stands for.
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeMarker {
    /// The first one's kernel (0-based), in the order the handles came.
    pub kernel: usize,
    /// How many handles it stands for...
    pub count: usize,
    /// ...and how many of them are SMP saddles.
    pub saddles: usize,
    /// Where the ray from the view's centre towards the first handle leaves `inner`.
    pub at: Pos2,
    /// The ray's direction (unit length).
    pub outwards: Vec2,
}

impl EdgeMarker {
    /// The kernel's number (1-based) for one handle, `×n` for `n` together.
    #[must_use]
    pub fn label(&self) -> String {
        if self.count == 1 {
            format!("{}", self.kernel + 1)
        } else {
            format!("×{}", self.count)
        }
    }

    /// Its fill: the kernel's colour (of `kernels`) for one handle, the model's for several of
    /// one model, grey for both models'.
    #[must_use]
    pub fn colour(&self, kernels: usize) -> Color32 {
        match (self.count, self.only_model()) {
            (1, _) => kernel_colour(self.kernel, kernels),
            (_, Some(model)) => model_colour(model),
            (_, None) => Color32::from_gray(150),
        }
    }

    /// The model all its handles belong to; `None` for both.
    #[must_use]
    pub fn only_model(&self) -> Option<ModelKind> {
        match self.saddles {
            0 => Some(ModelKind::Dmp),
            n if n == self.count => Some(ModelKind::Smp),
            _ => None,
        }
    }
}

/// The markers for the handles outside `view`, placed on `inner` (a rectangle inside it), in
/// border order, each at least [`STRETCH`] along the border from the next: going round the
/// border, a marker stands for its handle and those within a stretch after it. Handles inside
/// the view, or at no finite place, get none.
#[must_use]
pub fn edge_markers(view: Rect, inner: Rect, handles: &[HandleOnScreen]) -> Vec<EdgeMarker> {
    let centre = inner.center();
    let mut around: Vec<(f32, EdgeMarker)> = handles
        .iter()
        .filter(|h| !view.contains(h.pos))
        .filter_map(|h| {
            let dir = h.pos - centre;
            if !(dir.x.is_finite() && dir.y.is_finite()) || dir.length() < 1e-3 {
                return None;
            }
            let (at, along) = exit(inner, dir)?;
            let marker = EdgeMarker {
                kernel: h.kernel,
                count: 1,
                saddles: usize::from(h.model == ModelKind::Smp),
                at,
                outwards: dir.normalized(),
            };
            Some((along, marker))
        })
        .collect();
    around.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut markers: Vec<(f32, EdgeMarker)> = Vec::new();
    for (along, marker) in around {
        match markers.last_mut() {
            Some((start, last)) if along - *start < STRETCH => {
                last.count += 1;
                last.saddles += marker.saddles;
            }
            _ => markers.push((along, marker)),
        }
    }
    // The border is a loop: a last marker within a stretch of the first joins it.
    let perimeter = 2.0 * (inner.width() + inner.height());
    if markers.len() > 1 {
        let (first, last) = (markers[0].0, markers[markers.len() - 1].0);
        if first + perimeter - last < STRETCH {
            let (_, joined) = markers.pop().expect("more than one marker");
            markers[0].1.count += joined.count;
            markers[0].1.saddles += joined.saddles;
        }
    }
    markers.into_iter().map(|(_, m)| m).collect()
}

/// Where the ray from `inner`'s centre along `dir` leaves it, and how far along the border that
/// is (clockwise from the top left corner).
fn exit(inner: Rect, dir: Vec2) -> Option<(Pos2, f32)> {
    let half = inner.size() / 2.0;
    let sx = if dir.x.abs() > 1e-6 {
        half.x / dir.x.abs()
    } else {
        f32::INFINITY
    };
    let sy = if dir.y.abs() > 1e-6 {
        half.y / dir.y.abs()
    } else {
        f32::INFINITY
    };
    let s = sx.min(sy);
    if !s.is_finite() {
        return None;
    }
    let at = inner.center() + dir * s;
    let (w, h) = (inner.width(), inner.height());
    let along = if sy <= sx && dir.y < 0.0 {
        at.x - inner.left()
    } else if sx < sy && dir.x > 0.0 {
        w + (at.y - inner.top())
    } else if sy <= sx {
        w + h + (inner.right() - at.x)
    } else {
        2.0 * w + h + (inner.bottom() - at.y)
    };
    Some((at, along))
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui::{pos2, vec2};

    fn view() -> Rect {
        Rect::from_min_size(pos2(0.0, 0.0), vec2(600.0, 500.0))
    }

    fn handle(model: ModelKind, kernel: usize, pos: Pos2) -> HandleOnScreen {
        HandleOnScreen { model, kernel, pos }
    }

    #[test]
    fn one_handle_off_to_the_right_gets_its_number_on_the_right_edge() {
        let inner = view().shrink(14.0);
        let markers = edge_markers(
            view(),
            inner,
            &[
                handle(ModelKind::Smp, 6, pos2(900.0, 250.0)),
                handle(ModelKind::Smp, 2, pos2(300.0, 250.0)),
            ],
        );
        assert_eq!(markers.len(), 1, "{markers:?}");
        let m = &markers[0];
        assert_eq!((m.kernel, m.count, m.label()), (6, 1, "7".to_owned()));
        assert_eq!(m.only_model(), Some(ModelKind::Smp));
        assert!((m.at.x - inner.right()).abs() < 1e-3 && (m.at.y - 250.0).abs() < 1e-3);
        assert!((m.outwards - vec2(1.0, 0.0)).length() < 1e-6);
    }

    #[test]
    fn a_thousand_handles_far_off_share_a_few_markers_that_count_them_all() {
        // Both models' handles on a far circle, as at K = 1000 with the paper's timing.
        let inner = view().shrink(14.0);
        let far = |i: usize| {
            let a = i as f32 * 0.0063;
            view().center() + 5000.0 * vec2(a.cos(), a.sin())
        };
        let handles: Vec<HandleOnScreen> = [ModelKind::Dmp, ModelKind::Smp]
            .into_iter()
            .flat_map(|model| (0..1000).map(move |i| handle(model, i, far(i))))
            .collect();
        let markers = edge_markers(view(), inner, &handles);
        let perimeter = 2.0 * (inner.width() + inner.height());
        assert!(
            markers.len() <= (perimeter / STRETCH).ceil() as usize + 1,
            "{markers:?}"
        );
        assert_eq!(markers.iter().map(|m| m.count).sum::<usize>(), 2000);
        assert_eq!(markers.iter().map(|m| m.saddles).sum::<usize>(), 1000);
        // Both models' handles lie on the same circle: their markers hold both.
        assert!(
            markers.iter().all(|m| m.only_model().is_none()),
            "{markers:?}"
        );
        assert!(
            markers
                .iter()
                .any(|m| m.count > 1 && m.label().starts_with('×'))
        );
        for m in &markers {
            let on_border = (m.at.x - inner.left()).abs() < 1e-2
                || (m.at.x - inner.right()).abs() < 1e-2
                || (m.at.y - inner.top()).abs() < 1e-2
                || (m.at.y - inner.bottom()).abs() < 1e-2;
            assert!(on_border && inner.expand(1e-2).contains(m.at), "{m:?}");
        }
        // Neighbours in border order are a stretch apart or more, round the loop too (none
        // piled on another).
        let along: Vec<f32> = markers
            .iter()
            .map(|m| exit(inner, m.outwards).map_or(f32::NAN, |(_, s)| s))
            .collect();
        for pair in along.windows(2) {
            assert!(pair[1] - pair[0] >= STRETCH - 1e-3, "{along:?}");
        }
        assert!(along[0] + perimeter - along[along.len() - 1] >= STRETCH - 1e-3);
    }

    #[test]
    fn one_models_handles_together_are_one_marker_of_that_model() {
        let inner = view().shrink(14.0);
        let handles: Vec<HandleOnScreen> = (0..10)
            .map(|i| handle(ModelKind::Dmp, 40 + i, pos2(300.0 + i as f32, -900.0)))
            .collect();
        let markers = edge_markers(view(), inner, &handles);
        assert_eq!(markers.len(), 1, "{markers:?}");
        let m = &markers[0];
        assert_eq!((m.count, m.saddles, m.label()), (10, 0, "×10".to_owned()));
        assert_eq!(m.only_model(), Some(ModelKind::Dmp));
        assert!(
            (m.at.y - inner.top()).abs() < 1e-3,
            "on the top edge: {m:?}"
        );
    }

    #[test]
    fn the_border_is_measured_clockwise_from_the_top_left() {
        let inner = Rect::from_min_size(pos2(0.0, 0.0), vec2(200.0, 100.0));
        let along = |dir: Vec2| exit(inner, dir).map(|(_, s)| s);
        let close = |a: Option<f32>, b: f32| a.is_some_and(|a| (a - b).abs() < 1e-3);
        assert!(close(along(vec2(0.0, -1.0)), 100.0), "top middle");
        assert!(close(along(vec2(1.0, 0.0)), 200.0 + 50.0), "right middle");
        assert!(close(along(vec2(0.0, 1.0)), 300.0 + 100.0), "bottom middle");
        assert!(close(along(vec2(-1.0, 0.0)), 500.0 + 50.0), "left middle");
    }

    #[test]
    fn handles_inside_or_nowhere_get_no_marker() {
        let inner = view().shrink(14.0);
        let handles = [
            handle(ModelKind::Dmp, 0, pos2(f32::NAN, 10.0)),
            handle(ModelKind::Dmp, 1, pos2(f32::INFINITY, f32::INFINITY)),
            handle(ModelKind::Smp, 2, pos2(20.0, 20.0)),
        ];
        assert!(edge_markers(view(), inner, &handles).is_empty());
    }
}
