//! Picking and dragging in the 3-D view: a saddle moves on a plane through it (the plane facing
//! the camera, or the path's own plane for a planar document), and turns with three rings about
//! its own axes (the pointer's ray meets the ring's plane; the angle round the axis is the
//! rotation, [`super::camera::ring_angle`]).

use egui::Pos2;
use glam::{DQuat, DVec3};

use super::camera::{Projector, angle_change, ring_angle};

/// Pointer distance (points) within which a saddle or a ring is grabbed.
pub const GRAB_RADIUS: f32 = 10.0;

/// A saddle as drawn this frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SaddleOnScreen {
    /// Saddle index (0-based).
    pub kernel: usize,
    /// Centre on the screen (points).
    pub pos: Pos2,
    /// Depth (larger is farther).
    pub depth: f64,
}

/// One ring handle as drawn this frame.
#[derive(Debug, Clone, PartialEq)]
pub struct RingOnScreen {
    /// The saddle it turns.
    pub kernel: usize,
    /// Which of the saddle's axes it turns about (0 = x, 1 = y, 2 = z).
    pub axis: usize,
    /// The ring's projected points (a closed polyline).
    pub points: Vec<Pos2>,
}

impl RingOnScreen {
    /// The ring's point farthest from its screen centre: where it is easiest to press (the
    /// web hook reports it).
    #[must_use]
    pub fn grip(&self) -> Option<Pos2> {
        let n = self.points.len().saturating_sub(1).max(1);
        let centre = self
            .points
            .iter()
            .take(n)
            .fold(egui::Vec2::ZERO, |a, p| a + p.to_vec2())
            / n as f32;
        self.points
            .iter()
            .take(n)
            .max_by(|a, b| {
                (a.to_vec2() - centre)
                    .length()
                    .total_cmp(&(b.to_vec2() - centre).length())
            })
            .copied()
    }
}

/// The saddle nearest the pointer within [`GRAB_RADIUS`], the nearest to the eye among ties.
#[must_use]
pub fn pick_saddle(saddles: &[SaddleOnScreen], pointer: Pos2) -> Option<usize> {
    saddles
        .iter()
        .filter(|s| s.pos.distance(pointer) <= GRAB_RADIUS)
        .min_by(|a, b| {
            let (da, db) = (a.pos.distance(pointer), b.pos.distance(pointer));
            da.total_cmp(&db).then(a.depth.total_cmp(&b.depth))
        })
        .map(|s| s.kernel)
}

/// The ring nearest the pointer within [`GRAB_RADIUS`]: `(saddle, axis)`.
#[must_use]
pub fn pick_ring(rings: &[RingOnScreen], pointer: Pos2) -> Option<(usize, usize)> {
    rings
        .iter()
        .map(|r| (r, distance_to_polyline(&r.points, pointer)))
        .filter(|(_, d)| *d <= GRAB_RADIUS)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(r, _)| (r.kernel, r.axis))
}

/// The shortest distance from `p` to the polyline through `points`.
#[must_use]
pub fn distance_to_polyline(points: &[Pos2], p: Pos2) -> f32 {
    points
        .windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            let ab = b - a;
            let len2 = ab.length_sq();
            let t = if len2 > 0.0 {
                ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (a + ab * t).distance(p)
        })
        .fold(f32::INFINITY, f32::min)
}

/// The plane a saddle moves on: through `at`, with normal the camera's view direction, or
/// `z = at.z` for a planar document unless the camera sees that plane edge-on.
#[must_use]
pub fn drag_plane(projector: &Projector, at: DVec3, planar: bool) -> (DVec3, DVec3) {
    let forward = projector.forward();
    if planar && forward.z.abs() > 0.25 {
        (at, DVec3::Z)
    } else {
        (at, forward)
    }
}

/// A ring drag in progress: what it started from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RingGrip {
    /// The saddle's position (the ring's centre).
    pub centre: DVec3,
    /// The ring's axis in task space (the saddle's own axis at the press).
    pub axis: DVec3,
    /// The saddle's orientation at the press.
    pub start: DQuat,
    /// The pointer's angle round the axis at the press.
    pub start_angle: f64,
}

impl RingGrip {
    /// A grip on `orientation`'s axis `axis` (0 = x, 1 = y, 2 = z) at `centre`, pressed where
    /// `ray_point` (a point the pointer's ray meets on the ring's plane) is.
    #[must_use]
    pub fn new(centre: DVec3, orientation: DQuat, axis: usize, ray_point: DVec3) -> Self {
        let local = [DVec3::X, DVec3::Y, DVec3::Z][axis.min(2)];
        let axis = (orientation * local).normalize_or(local);
        Self {
            centre,
            axis,
            start: orientation,
            start_angle: ring_angle(centre, axis, ray_point),
        }
    }

    /// The orientation when the pointer's ray meets the ring's plane at `point`: the start
    /// turned about the ring's axis by the change of angle.
    #[must_use]
    pub fn turned_to(&self, point: DVec3) -> DQuat {
        let delta = angle_change(self.start_angle, ring_angle(self.centre, self.axis, point));
        (DQuat::from_axis_angle(self.axis, delta) * self.start).normalize()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::views::view3d::camera::{OrbitCamera, ViewPreset, Viewport};
    use egui::pos2;

    const VIEW: Viewport = Viewport {
        left: 0.0,
        top: 0.0,
        width: 600.0,
        height: 400.0,
    };

    #[test]
    fn the_nearest_saddle_within_reach_is_picked() {
        let s = |kernel, x: f32, depth| SaddleOnScreen {
            kernel,
            pos: pos2(x, 100.0),
            depth,
        };
        let saddles = [s(0, 100.0, 2.0), s(1, 104.0, 1.0), s(2, 104.0, 3.0)];
        assert_eq!(pick_saddle(&saddles, pos2(103.0, 100.0)), Some(1));
        assert_eq!(pick_saddle(&saddles, pos2(99.0, 100.0)), Some(0));
        assert_eq!(pick_saddle(&saddles, pos2(300.0, 100.0)), None);
    }

    #[test]
    fn polyline_distance_and_ring_picking() {
        let square = vec![
            pos2(0.0, 0.0),
            pos2(10.0, 0.0),
            pos2(10.0, 10.0),
            pos2(0.0, 10.0),
            pos2(0.0, 0.0),
        ];
        assert!((distance_to_polyline(&square, pos2(5.0, -3.0)) - 3.0).abs() < 1e-6);
        assert!((distance_to_polyline(&square, pos2(5.0, 4.0)) - 4.0).abs() < 1e-6);
        let rings = [RingOnScreen {
            kernel: 4,
            axis: 2,
            points: square,
        }];
        assert_eq!(pick_ring(&rings, pos2(5.0, 1.0)), Some((4, 2)));
        assert_eq!(pick_ring(&rings, pos2(50.0, 50.0)), None);
        assert!(rings[0].grip().is_some());
    }

    #[test]
    fn a_saddle_dragged_on_its_plane_follows_the_pointer() {
        for preset in ViewPreset::ALL {
            let c = OrbitCamera::framing(preset, DVec3::ZERO, 1.0);
            let pr = c.projector(VIEW);
            let at = DVec3::new(0.2, 0.1, 0.0);
            let (point, normal) = drag_plane(&pr, at, true);
            let s = pr.project(at).expect("in front");
            let ray = pr.ray(s.screen[0] + 20.0, s.screen[1] - 10.0).expect("ray");
            let hit = ray.onto_plane(point, normal).expect("meets");
            let back = pr.project(hit).expect("in front");
            assert!(
                (back.screen[0] - s.screen[0] - 20.0).abs() < 1e-6,
                "{preset:?}"
            );
            assert!(
                (back.screen[1] - s.screen[1] + 10.0).abs() < 1e-6,
                "{preset:?}"
            );
            if normal == DVec3::Z {
                assert!(hit.z.abs() < 1e-12, "stays in the path's plane");
            }
        }
    }

    #[test]
    fn a_ring_drag_turns_about_the_saddles_axis() {
        let centre = DVec3::new(0.1, 0.2, 0.3);
        let start = DQuat::from_rotation_x(0.5);
        for axis in 0..3 {
            // The pointer swept by 0.3 rad round the ring.
            let local = [DVec3::X, DVec3::Y, DVec3::Z][axis];
            let from = centre + (start * local).any_orthonormal_vector();
            let g = RingGrip::new(centre, start, axis, from);
            let to = centre + DQuat::from_axis_angle(g.axis, 0.3) * (from - centre);
            let turned = g.turned_to(to);
            let expected = DQuat::from_axis_angle(g.axis, 0.3) * start;
            assert!(turned.angle_between(expected) < 1e-9, "axis {axis}");
            assert!((turned.length() - 1.0).abs() < 1e-12);
            // The ring's own axis does not move.
            assert!(((turned * local) - g.axis).length() < 1e-9);
        }
    }
}
