//! Painting the 3-D scene with egui's painter: segments projected by the camera, sorted back to
//! front and faded with distance, a ground grid, axis triads and an axis gizmo. Nothing here
//! needs a GPU callback (so no `unsafe`), and anything that does not project (behind the eye,
//! not finite) is left out rather than drawn.

use egui::{Align2, Color32, FontId, Painter, Pos2, Stroke, pos2};
use glam::{DQuat, DVec3};

use super::camera::{OrbitCamera, Projected, Projector};

/// The three axis colours: x red, y green, z blue.
pub const AXIS_COLOURS: [Color32; 3] = [
    Color32::from_rgb(210, 50, 50),
    Color32::from_rgb(40, 160, 60),
    Color32::from_rgb(40, 90, 220),
];
/// The view's background.
pub const BACKGROUND: Color32 = Color32::from_rgb(250, 250, 247);
/// How much of its colour the farthest segment loses to the background.
pub const FADE: f32 = 0.55;

/// Depth spans below this share of the distance to the eye are not faded (see
/// [`DrawList::paint`]).
pub const FLAT_DEPTH: f64 = 0.25;

/// One segment in task space, with its colour and width.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Start.
    pub a: DVec3,
    /// End.
    pub b: DVec3,
    /// Colour before fading.
    pub colour: Color32,
    /// Width in points.
    pub width: f32,
}

/// A disc (a handle or a dot) in task space.
#[derive(Debug, Clone, PartialEq)]
pub struct Disc {
    /// Centre.
    pub at: DVec3,
    /// Radius in points.
    pub radius: f32,
    /// Fill.
    pub fill: Color32,
    /// Outline.
    pub outline: Stroke,
    /// A label drawn beside it, if any.
    pub label: Option<String>,
}

/// A polyline piece in task space, sorted as one shape (its mean depth).
#[derive(Debug, Clone, PartialEq)]
pub struct Strip {
    /// Its points (two or more).
    pub points: Vec<DVec3>,
    /// Colour before fading.
    pub colour: Color32,
    /// Width in points.
    pub width: f32,
}

/// The most segments of one [`Strip`]: short enough for the depth sort, long enough to keep
/// the number of shapes down.
pub const STRIP_SEGMENTS: usize = 12;

/// Everything one frame draws, in task space; [`DrawList::paint`] projects and sorts it.
#[derive(Debug, Clone, Default)]
pub struct DrawList {
    /// The ground grid, drawn first, under everything.
    pub ground: Vec<Segment>,
    /// Lines.
    pub segments: Vec<Segment>,
    /// Polylines, in pieces of at most [`STRIP_SEGMENTS`].
    pub strips: Vec<Strip>,
    /// Discs, drawn above the lines (each among the others by depth).
    pub discs: Vec<Disc>,
}

impl DrawList {
    /// A polyline, in pieces for the depth sort.
    pub fn polyline(&mut self, points: &[DVec3], colour: Color32, width: f32) {
        self.polyline_coloured(points, width, |_| colour);
    }

    /// A polyline whose segments take their colour from `colour(i)` (segment `i` from point
    /// `i`), in pieces of one colour.
    pub fn polyline_coloured(
        &mut self,
        points: &[DVec3],
        width: f32,
        colour: impl Fn(usize) -> Color32,
    ) {
        let mut start = 0;
        while start + 1 < points.len() {
            let c = colour(start);
            let mut end = start + 1;
            while end + 1 < points.len() && end - start < STRIP_SEGMENTS && colour(end) == c {
                end += 1;
            }
            self.strips.push(Strip {
                points: points[start..=end].to_vec(),
                colour: c,
                width,
            });
            start = end;
        }
    }

    /// An axis triad at `at` turned by `orientation`: x red, y green, z blue, each `size` long.
    pub fn triad(&mut self, at: DVec3, orientation: DQuat, size: f64, width: f32) {
        for (axis, colour) in [DVec3::X, DVec3::Y, DVec3::Z].into_iter().zip(AXIS_COLOURS) {
            self.segments.push(Segment {
                a: at,
                b: at + orientation * axis * size,
                colour,
                width,
            });
        }
    }

    /// A ring of `radius` about `axis` through `centre`, as `pieces` segments.
    pub fn ring(
        &mut self,
        centre: DVec3,
        axis: DVec3,
        radius: f64,
        pieces: usize,
        colour: Color32,
        width: f32,
    ) {
        let points = ring_points(centre, axis, radius, pieces);
        self.polyline(&points, colour, width);
    }

    /// The ground grid in the plane `z = height`: lines every `step` over `[min, max]` in x and
    /// y, drawn before (under) everything else.
    pub fn grid(&mut self, min: [f64; 2], max: [f64; 2], step: f64, height: f64) {
        if !(step > 0.0 && step.is_finite()) {
            return;
        }
        let minor = Color32::from_gray(222);
        let axis = Color32::from_gray(170);
        let lines = |lo: f64, hi: f64| {
            let first = (lo / step).floor() as i64;
            let last = (hi / step).ceil() as i64;
            (first..=last.min(first + 200)).map(move |i| i as f64 * step)
        };
        let (x0, x1) = (
            (min[0] / step).floor() * step,
            (max[0] / step).ceil() * step,
        );
        let (y0, y1) = (
            (min[1] / step).floor() * step,
            (max[1] / step).ceil() * step,
        );
        for x in lines(min[0], max[0]) {
            let colour = if x.abs() < step * 1e-6 { axis } else { minor };
            self.ground.push(Segment {
                a: DVec3::new(x, y0, height),
                b: DVec3::new(x, y1, height),
                colour,
                width: 1.0,
            });
        }
        for y in lines(min[1], max[1]) {
            let colour = if y.abs() < step * 1e-6 { axis } else { minor };
            self.ground.push(Segment {
                a: DVec3::new(x0, y, height),
                b: DVec3::new(x1, y, height),
                colour,
                width: 1.0,
            });
        }
    }

    /// Projects everything, sorts it back to front, fades it with depth and paints it (the
    /// ground first). Returns how many shapes were drawn.
    pub fn paint(&self, painter: &Painter, projector: &Projector) -> usize {
        let project_segment = |s: &Segment| {
            let (a, b) = (projector.project(s.a)?, projector.project(s.b)?);
            Some((
                0.5 * (a.depth + b.depth),
                vec![pos(&a), pos(&b)],
                s.colour,
                s.width,
            ))
        };
        let ground: Vec<_> = self.ground.iter().filter_map(project_segment).collect();
        let mut lines: Vec<(f64, Vec<Pos2>, Color32, f32)> =
            self.segments.iter().filter_map(project_segment).collect();
        lines.extend(self.strips.iter().filter_map(|s| {
            let projected: Option<Vec<_>> =
                s.points.iter().map(|p| projector.project(*p)).collect();
            let projected = projected?;
            let depth = projected.iter().map(|p| p.depth).sum::<f64>() / projected.len() as f64;
            Some((
                depth,
                projected.iter().map(pos).collect(),
                s.colour,
                s.width,
            ))
        }));
        let discs: Vec<(f64, Pos2, &Disc)> = self
            .discs
            .iter()
            .filter_map(|d| {
                let p = projector.project(d.at)?;
                Some((p.depth, pos(&p), d))
            })
            .collect();
        let (near, far) = lines
            .iter()
            .chain(&ground)
            .map(|l| l.0)
            .chain(discs.iter().map(|d| d.0))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), d| {
                (lo.min(d), hi.max(d))
            });
        // A scene seen edge-on in depth (an orthographic view of a plane) has no depth to fade
        // by: the span is measured against the distance, so rounding never fades it.
        let span = (far - near).max(FLAT_DEPTH * near.abs().max(far.abs()));
        let fade = |depth: f64, c: Color32| {
            let t = if span > 0.0 {
                ((depth - near) / span) as f32
            } else {
                0.0
            };
            fade_towards(c, BACKGROUND, FADE * t.clamp(0.0, 1.0))
        };
        for (depth, pts, colour, width) in &ground {
            painter.line_segment([pts[0], pts[1]], Stroke::new(*width, fade(*depth, *colour)));
        }
        lines.sort_by(|a, b| b.0.total_cmp(&a.0));
        let shapes = ground.len() + lines.len() + discs.len();
        for (depth, pts, colour, width) in lines {
            let stroke = Stroke::new(width, fade(depth, colour));
            if pts.len() == 2 {
                painter.line_segment([pts[0], pts[1]], stroke);
            } else {
                painter.add(egui::Shape::line(pts, stroke));
            }
        }
        let mut discs = discs;
        discs.sort_by(|a, b| b.0.total_cmp(&a.0));
        for (depth, p, d) in discs {
            painter.circle(
                p,
                d.radius,
                fade(depth, d.fill),
                Stroke::new(d.outline.width, fade(depth, d.outline.color)),
            );
            if let Some(label) = &d.label {
                painter.text(
                    p + egui::vec2(d.radius + 2.0, -d.radius - 1.0),
                    Align2::LEFT_BOTTOM,
                    label,
                    FontId::proportional(11.0),
                    Color32::from_gray(60),
                );
            }
        }
        shapes
    }
}

/// The screen point of a projection.
#[must_use]
pub fn pos(p: &Projected) -> Pos2 {
    pos2(p.screen[0] as f32, p.screen[1] as f32)
}

/// `pieces + 1` points round a ring (the last equals the first).
#[must_use]
pub fn ring_points(centre: DVec3, axis: DVec3, radius: f64, pieces: usize) -> Vec<DVec3> {
    let (u, v) = super::camera::ring_basis(axis);
    let n = pieces.max(3);
    (0..=n)
        .map(|i| {
            let (s, c) = (core::f64::consts::TAU * i as f64 / n as f64).sin_cos();
            centre + (u * c + v * s) * radius
        })
        .collect()
}

/// `c` moved towards `to` by `t` in [0, 1].
#[must_use]
pub fn fade_towards(c: Color32, to: Color32, t: f32) -> Color32 {
    let mix = |a: u8, b: u8| (f32::from(a) + (f32::from(b) - f32::from(a)) * t).round() as u8;
    Color32::from_rgba_unmultiplied(
        mix(c.r(), to.r()),
        mix(c.g(), to.g()),
        mix(c.b(), to.b()),
        c.a(),
    )
}

/// The axis gizmo: where x, y and z point for `camera`, drawn at `origin`, `length` points long
/// (an axis pointing at the viewer is short).
pub fn gizmo(painter: &Painter, camera: &OrbitCamera, origin: Pos2, length: f32) {
    let (right, up, forward) = (camera.right(), camera.up(), camera.forward());
    let mut axes: Vec<(f64, egui::Vec2, Color32, &str)> = [DVec3::X, DVec3::Y, DVec3::Z]
        .into_iter()
        .zip(AXIS_COLOURS)
        .zip(["x", "y", "z"])
        .map(|((axis, colour), name)| {
            let d = egui::vec2(axis.dot(right) as f32, -axis.dot(up) as f32);
            (axis.dot(forward), d * length, colour, name)
        })
        .collect();
    // Farthest first.
    axes.sort_by(|a, b| b.0.total_cmp(&a.0));
    painter.circle_filled(origin, length * 1.35, Color32::from_white_alpha(200));
    for (_, d, colour, name) in axes {
        painter.line_segment([origin, origin + d], Stroke::new(2.0, colour));
        painter.text(
            origin + d * 1.2,
            Align2::CENTER_CENTER,
            name,
            FontId::proportional(11.0),
            colour,
        );
    }
}

/// A step of 1, 2 or 5 times a power of ten near `raw`.
#[must_use]
pub fn nice_step(raw: f64) -> f64 {
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    p * if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ring_points_lie_on_the_ring() {
        let c = DVec3::new(0.5, 0.0, -1.0);
        let axis = DVec3::new(0.0, 1.0, 1.0).normalize();
        let pts = ring_points(c, axis, 0.3, 24);
        assert_eq!(pts.len(), 25);
        for p in &pts {
            assert!(((*p - c).length() - 0.3).abs() < 1e-12);
            assert!((*p - c).dot(axis).abs() < 1e-12);
        }
        assert!((pts[0] - pts[24]).length() < 1e-12, "closed");
    }

    #[test]
    fn polylines_are_cut_into_pieces_of_one_colour() {
        let points: Vec<DVec3> = (0..30)
            .map(|i| DVec3::new(f64::from(i), 0.0, 0.0))
            .collect();
        let mut list = DrawList::default();
        list.polyline_coloured(&points, 1.0, |i| {
            if i < 5 { Color32::RED } else { Color32::BLUE }
        });
        // 29 segments: 5 red, then 24 blue in pieces of at most STRIP_SEGMENTS.
        let lens: Vec<usize> = list.strips.iter().map(|s| s.points.len() - 1).collect();
        assert_eq!(lens.iter().sum::<usize>(), 29);
        assert_eq!(lens[0], 5);
        assert!(
            lens.iter().all(|&n| (1..=STRIP_SEGMENTS).contains(&n)),
            "{lens:?}"
        );
        assert!(
            list.strips
                .windows(2)
                .all(|w| w[0].points.last() == w[1].points.first()),
            "joined"
        );
        assert_eq!(list.strips[0].colour, Color32::RED);
        assert!(list.strips[1..].iter().all(|s| s.colour == Color32::BLUE));
    }

    #[test]
    fn steps_are_round() {
        assert!((nice_step(0.13) - 0.1).abs() < 1e-12);
        assert!((nice_step(0.3) - 0.2).abs() < 1e-12);
        assert!((nice_step(4.0) - 5.0).abs() < 1e-12);
        assert!((nice_step(f64::NAN) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn fading_goes_towards_the_background() {
        let c = Color32::from_rgb(0, 100, 200);
        assert_eq!(fade_towards(c, BACKGROUND, 0.0), c);
        assert_eq!(fade_towards(c, BACKGROUND, 1.0), BACKGROUND);
    }
}
