//! The 3-D view's orbit camera: a glam look-at view (yaw, pitch, distance, target) times a
//! perspective or orthographic projection, then the viewport. Pure maths, no egui state: the
//! projection, the pointer's ray, a ray onto a plane and the angle round a ring axis.
//!
//! Task space is right-handed with z up. Yaw turns the eye about z (0 looks from +x), pitch lifts
//! it towards +z; the screen's y grows downwards, as egui's.

use glam::{DMat4, DVec3, DVec4};

/// The vertical field of view of the perspective projection (radians).
pub const FOV_Y: f64 = 0.7;
/// The closest the eye comes to the target, as a share of the scene's size.
pub const MIN_DISTANCE: f64 = 1e-3;
/// The farthest the eye goes from the target.
pub const MAX_DISTANCE: f64 = 1e6;

/// How points are projected.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Projection {
    /// Perspective, with [`FOV_Y`].
    #[default]
    Perspective,
    /// Orthographic, as wide at the target as the perspective would be.
    Orthographic,
}

/// The preset views of the 3-D view's buttons.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ViewPreset {
    /// Looking down z: x to the right, y up (orthographic).
    Xy,
    /// Looking along +y: x to the right, z up (orthographic).
    Xz,
    /// Looking along −x: y to the right, z up (orthographic).
    Yz,
    /// An oblique perspective from above.
    Perspective,
}

impl ViewPreset {
    /// Every preset, in button order.
    pub const ALL: [Self; 4] = [Self::Perspective, Self::Xy, Self::Xz, Self::Yz];

    /// The button's label (also the name the web hook takes).
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::Xy => "XY",
            Self::Xz => "XZ",
            Self::Yz => "YZ",
            Self::Perspective => "Perspective",
        }
    }

    /// The preset with `label`, ignoring case.
    #[must_use]
    pub fn named(label: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|p| p.label().eq_ignore_ascii_case(label))
    }

    /// Yaw, pitch (radians) and projection of the preset.
    #[must_use]
    pub fn angles(self) -> (f64, f64, Projection) {
        use core::f64::consts::FRAC_PI_2;
        match self {
            Self::Xy => (-FRAC_PI_2, FRAC_PI_2, Projection::Orthographic),
            Self::Xz => (-FRAC_PI_2, 0.0, Projection::Orthographic),
            Self::Yz => (0.0, 0.0, Projection::Orthographic),
            Self::Perspective => (-1.1, 0.6, Projection::Perspective),
        }
    }
}

/// A ray from `origin` along the unit vector `direction`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    /// Where it starts (on the near plane).
    pub origin: DVec3,
    /// Unit direction, away from the eye.
    pub direction: DVec3,
}

impl Ray {
    /// Where the ray meets the plane through `point` with normal `normal`, if it does in
    /// front of its origin (`None` for a ray parallel to the plane or pointing away).
    #[must_use]
    pub fn onto_plane(&self, point: DVec3, normal: DVec3) -> Option<DVec3> {
        let denom = self.direction.dot(normal);
        if !denom.is_finite() || denom.abs() < 1e-9 {
            return None;
        }
        let s = (point - self.origin).dot(normal) / denom;
        (s.is_finite() && s >= 0.0).then(|| self.origin + self.direction * s)
    }
}

/// A point on the screen with its depth (distance along the view direction; larger is farther).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projected {
    /// Screen x, y (points).
    pub screen: [f64; 2],
    /// Distance in front of the eye, along the view direction.
    pub depth: f64,
}

/// The orbit camera and the screen rectangle it draws into.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitCamera {
    /// The point the camera looks at and orbits.
    pub target: DVec3,
    /// Rotation of the eye about z (radians; 0 looks from +x).
    pub yaw: f64,
    /// Elevation of the eye above the xy plane (radians, within ±π/2).
    pub pitch: f64,
    /// Eye–target distance.
    pub distance: f64,
    /// Perspective or orthographic.
    pub projection: Projection,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        let (yaw, pitch, projection) = ViewPreset::Perspective.angles();
        Self {
            target: DVec3::ZERO,
            yaw,
            pitch,
            distance: 3.0,
            projection,
        }
    }
}

/// The screen rectangle a camera draws into: top-left corner and size, in points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Viewport {
    /// Left edge.
    pub left: f64,
    /// Top edge.
    pub top: f64,
    /// Width (positive).
    pub width: f64,
    /// Height (positive).
    pub height: f64,
}

impl Viewport {
    fn aspect(&self) -> f64 {
        (self.width / self.height.max(1e-9)).max(1e-9)
    }
}

impl OrbitCamera {
    /// A camera at `preset` that frames a sphere of `radius` round `centre`.
    #[must_use]
    pub fn framing(preset: ViewPreset, centre: DVec3, radius: f64) -> Self {
        let mut c = Self {
            target: centre,
            ..Self::default()
        };
        c.set_preset(preset);
        c.frame(centre, radius);
        c
    }

    /// Turns the camera to `preset` (target and distance stay).
    pub fn set_preset(&mut self, preset: ViewPreset) {
        let (yaw, pitch, projection) = preset.angles();
        self.yaw = yaw;
        self.pitch = pitch;
        self.projection = projection;
    }

    /// Looks at `centre` from far enough to see a sphere of `radius` round it.
    pub fn frame(&mut self, centre: DVec3, radius: f64) {
        let r = if radius.is_finite() && radius > 0.0 {
            radius
        } else {
            1.0
        };
        if centre.is_finite() {
            self.target = centre;
        }
        self.distance = (r / (0.5 * FOV_Y).sin()).clamp(MIN_DISTANCE, MAX_DISTANCE);
    }

    /// Orbits by `d_yaw`, `d_pitch` radians (pitch stays within ±π/2).
    pub fn orbit(&mut self, d_yaw: f64, d_pitch: f64) {
        use core::f64::consts::{FRAC_PI_2, TAU};
        if d_yaw.is_finite() {
            self.yaw = (self.yaw + d_yaw).rem_euclid(TAU);
        }
        if d_pitch.is_finite() {
            self.pitch = (self.pitch + d_pitch).clamp(-FRAC_PI_2, FRAC_PI_2);
        }
    }

    /// Zooms by `factor` (> 1 comes closer).
    pub fn zoom(&mut self, factor: f64) {
        if factor.is_finite() && factor > 0.0 {
            self.distance = (self.distance / factor).clamp(MIN_DISTANCE, MAX_DISTANCE);
        }
    }

    /// Moves the target by a screen drag of `dx`, `dy` points in a viewport `height` points tall
    /// (the point under the pointer follows it at the target's depth).
    pub fn pan(&mut self, dx: f64, dy: f64, height: f64) {
        let per_point = 2.0 * self.half_height() / height.max(1.0);
        let (right, up) = (self.right(), self.up());
        let step = (right * -dx + up * dy) * per_point;
        if step.is_finite() {
            self.target += step;
        }
    }

    /// The unit vector from the target to the eye.
    #[must_use]
    pub fn back(&self) -> DVec3 {
        let (sp, cp) = self.pitch.sin_cos();
        let (sy, cy) = self.yaw.sin_cos();
        DVec3::new(cp * cy, cp * sy, sp)
    }

    /// The screen's right direction in task space.
    #[must_use]
    pub fn right(&self) -> DVec3 {
        let (sy, cy) = self.yaw.sin_cos();
        DVec3::new(-sy, cy, 0.0)
    }

    /// The screen's up direction in task space.
    #[must_use]
    pub fn up(&self) -> DVec3 {
        self.back().cross(self.right())
    }

    /// The unit view direction (eye towards the target): the normal of a plane facing the camera.
    #[must_use]
    pub fn forward(&self) -> DVec3 {
        -self.back()
    }

    /// Where the eye is.
    #[must_use]
    pub fn eye(&self) -> DVec3 {
        self.target + self.back() * self.distance
    }

    /// Half the view's height at the target's depth (task-space units).
    #[must_use]
    pub fn half_height(&self) -> f64 {
        self.distance * (0.5 * FOV_Y).tan()
    }

    /// The world-to-view matrix (glam's right-handed look-at).
    #[must_use]
    pub fn view(&self) -> DMat4 {
        DMat4::look_at_rh(self.eye(), self.target, self.up())
    }

    /// The view-to-clip matrix for a viewport of `aspect` = width / height.
    #[must_use]
    pub fn projection_matrix(&self, aspect: f64) -> DMat4 {
        let near = self.distance * 1e-3;
        let far = self.distance * 1e3;
        match self.projection {
            Projection::Perspective => DMat4::perspective_rh(FOV_Y, aspect, near, far),
            Projection::Orthographic => {
                let h = self.half_height();
                let w = h * aspect;
                DMat4::orthographic_rh(-w, w, -h, h, -far, far)
            }
        }
    }

    /// World to clip space.
    #[must_use]
    pub fn clip_from_world(&self, viewport: &Viewport) -> DMat4 {
        self.projection_matrix(viewport.aspect()) * self.view()
    }

    /// A projector for this frame (the matrices made once).
    #[must_use]
    pub fn projector(&self, viewport: Viewport) -> Projector {
        let clip = self.clip_from_world(&viewport);
        Projector {
            clip,
            world_from_clip: clip.inverse(),
            viewport,
            eye: self.eye(),
            forward: self.forward(),
            orthographic: self.projection == Projection::Orthographic,
        }
    }
}

/// A camera's matrices for one frame: world → screen and screen → ray.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projector {
    clip: DMat4,
    world_from_clip: DMat4,
    /// The screen rectangle.
    pub viewport: Viewport,
    eye: DVec3,
    forward: DVec3,
    orthographic: bool,
}

impl Projector {
    /// `p` on the screen with its depth; `None` behind the eye, for a non-finite point, or (in
    /// perspective) closer than the near plane.
    #[must_use]
    pub fn project(&self, p: DVec3) -> Option<Projected> {
        if !p.is_finite() {
            return None;
        }
        let c = self.clip * DVec4::new(p.x, p.y, p.z, 1.0);
        if c.w.is_nan() || c.w <= 1e-12 {
            return None;
        }
        let depth = (p - self.eye).dot(self.forward);
        if !self.orthographic && c.z < 0.0 {
            return None;
        }
        let (x, y) = (c.x / c.w, c.y / c.w);
        let v = &self.viewport;
        let screen = [
            v.left + (x + 1.0) * 0.5 * v.width,
            v.top + (1.0 - y) * 0.5 * v.height,
        ];
        (screen[0].is_finite() && screen[1].is_finite()).then_some(Projected { screen, depth })
    }

    /// The ray through screen point `(x, y)`, from the near plane away from the eye.
    #[must_use]
    pub fn ray(&self, x: f64, y: f64) -> Option<Ray> {
        let v = &self.viewport;
        let nx = 2.0 * (x - v.left) / v.width - 1.0;
        let ny = 1.0 - 2.0 * (y - v.top) / v.height;
        let near = self.world_from_clip.project_point3(DVec3::new(nx, ny, 0.0));
        let far = self.world_from_clip.project_point3(DVec3::new(nx, ny, 1.0));
        let d = far - near;
        let len = d.length();
        (near.is_finite() && len.is_finite() && len > 0.0).then(|| Ray {
            origin: near,
            direction: d / len,
        })
    }

    /// The unit view direction: a plane with this normal faces the camera.
    #[must_use]
    pub fn forward(&self) -> DVec3 {
        self.forward
    }
}

/// Two unit vectors `(u, v)` that with `axis` make a right-handed orthonormal frame
/// (`u × v = axis`): the ring about `axis` is `cos θ u + sin θ v`.
#[must_use]
pub fn ring_basis(axis: DVec3) -> (DVec3, DVec3) {
    let a = axis.normalize_or(DVec3::Z);
    let helper = if a.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let u = (helper - a * helper.dot(a)).normalize_or(DVec3::Y);
    let v = a.cross(u);
    (u, v)
}

/// The angle (radians, in (−π, π]) of `point` round the ring of `axis` centred at `centre`,
/// measured from [`ring_basis`]'s `u` towards `v` (so a positive change turns about `axis`
/// by the right-hand rule).
#[must_use]
pub fn ring_angle(centre: DVec3, axis: DVec3, point: DVec3) -> f64 {
    let (u, v) = ring_basis(axis);
    let d = point - centre;
    d.dot(v).atan2(d.dot(u))
}

/// The change of angle from `from` to `to`, wrapped into (−π, π].
#[must_use]
pub fn angle_change(from: f64, to: f64) -> f64 {
    use core::f64::consts::{PI, TAU};
    let d = (to - from).rem_euclid(TAU);
    if d > PI { d - TAU } else { d }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DQuat;

    const VIEW: Viewport = Viewport {
        left: 10.0,
        top: 20.0,
        width: 640.0,
        height: 480.0,
    };

    fn cameras() -> Vec<OrbitCamera> {
        let mut out: Vec<_> = ViewPreset::ALL
            .into_iter()
            .map(|p| OrbitCamera::framing(p, DVec3::new(0.3, -0.2, 0.1), 1.5))
            .collect();
        let mut c = OrbitCamera::framing(ViewPreset::Perspective, DVec3::ZERO, 2.0);
        c.orbit(2.0, -0.9);
        out.push(c);
        out
    }

    #[test]
    fn the_target_projects_to_the_viewport_centre() {
        for c in cameras() {
            let p = c.projector(VIEW).project(c.target).expect("in front");
            assert!((p.screen[0] - 330.0).abs() < 1e-9, "{c:?}: {p:?}");
            assert!((p.screen[1] - 260.0).abs() < 1e-9, "{c:?}: {p:?}");
            assert!((p.depth - c.distance).abs() < 1e-9);
        }
    }

    #[test]
    fn a_ray_through_a_projected_point_passes_through_it() {
        for c in cameras() {
            let pr = c.projector(VIEW);
            for p in [
                DVec3::new(0.5, 0.4, -0.3),
                DVec3::new(-1.0, 0.2, 0.7),
                c.target + c.right() * 0.8,
            ] {
                let s = pr.project(p).expect("in front");
                let ray = pr.ray(s.screen[0], s.screen[1]).expect("a ray");
                // The point lies on the ray: its distance from the line is rounding.
                let off = (p - ray.origin).reject_from(ray.direction).length();
                assert!(off < 1e-9, "{c:?} {p}: {off}");
                assert!((p - ray.origin).dot(ray.direction) > 0.0, "in front");
            }
        }
    }

    #[test]
    fn a_ray_onto_the_plane_facing_the_camera_finds_the_point() {
        for c in cameras() {
            let pr = c.projector(VIEW);
            let handle = DVec3::new(0.2, -0.4, 0.3);
            let s = pr.project(handle).expect("in front");
            // The pointer 30 points right of the handle lands on the camera-facing plane
            // through it, to the camera's right, at the handle's depth.
            let ray = pr.ray(s.screen[0] + 30.0, s.screen[1]).expect("a ray");
            let hit = ray
                .onto_plane(handle, pr.forward())
                .expect("meets the plane");
            let back = pr.project(hit).expect("in front");
            assert!(
                (back.screen[0] - s.screen[0] - 30.0).abs() < 1e-6,
                "{back:?}"
            );
            assert!((back.screen[1] - s.screen[1]).abs() < 1e-6);
            assert!(
                (hit - handle).dot(pr.forward()).abs() < 1e-9,
                "on the plane"
            );
            assert!((hit - handle).dot(c.right()) > 0.0, "to the right");
        }
        let parallel = Ray {
            origin: DVec3::ZERO,
            direction: DVec3::X,
        };
        assert_eq!(parallel.onto_plane(DVec3::Z, DVec3::Z), None);
        let away = Ray {
            origin: DVec3::ZERO,
            direction: -DVec3::Z,
        };
        assert_eq!(away.onto_plane(DVec3::Z, DVec3::Z), None);
    }

    #[test]
    fn presets_put_the_named_axes_on_the_screen() {
        let c = |p| OrbitCamera::framing(p, DVec3::ZERO, 1.0);
        let xy = c(ViewPreset::Xy);
        assert!((xy.right() - DVec3::X).length() < 1e-12);
        assert!((xy.up() - DVec3::Y).length() < 1e-12);
        let xz = c(ViewPreset::Xz);
        assert!((xz.right() - DVec3::X).length() < 1e-12);
        assert!((xz.up() - DVec3::Z).length() < 1e-12);
        let yz = c(ViewPreset::Yz);
        assert!((yz.right() - DVec3::Y).length() < 1e-12);
        assert!((yz.up() - DVec3::Z).length() < 1e-12);
        // +x goes right and +y up on the screen of the XY view.
        let pr = xy.projector(VIEW);
        let o = pr.project(DVec3::ZERO).expect("o");
        let x = pr.project(DVec3::X * 0.5).expect("x");
        let y = pr.project(DVec3::Y * 0.5).expect("y");
        assert!(x.screen[0] > o.screen[0] + 1.0 && (x.screen[1] - o.screen[1]).abs() < 1e-9);
        assert!(y.screen[1] < o.screen[1] - 1.0 && (y.screen[0] - o.screen[0]).abs() < 1e-9);
        assert_eq!(ViewPreset::named("xz"), Some(ViewPreset::Xz));
        assert_eq!(ViewPreset::named("top"), None);
    }

    #[test]
    fn points_behind_the_eye_or_not_finite_are_not_drawn() {
        let c = OrbitCamera::framing(ViewPreset::Perspective, DVec3::ZERO, 1.0);
        let pr = c.projector(VIEW);
        assert_eq!(pr.project(c.eye() + c.back()), None);
        assert_eq!(pr.project(DVec3::new(f64::NAN, 0.0, 0.0)), None);
        assert!(pr.project(DVec3::ZERO).is_some());
    }

    #[test]
    fn zoom_orbit_and_pan_stay_in_range() {
        let mut c = OrbitCamera::default();
        c.zoom(2.0);
        assert!((c.distance - 1.5).abs() < 1e-12);
        c.zoom(f64::NAN);
        c.zoom(0.0);
        assert!((c.distance - 1.5).abs() < 1e-12);
        c.orbit(0.0, 10.0);
        assert!((c.pitch - core::f64::consts::FRAC_PI_2).abs() < 1e-12);
        c.orbit(f64::INFINITY, f64::NAN);
        assert!(c.yaw.is_finite() && c.pitch.is_finite());
        // A pan of the viewport's full height moves the target by the view's height.
        let before = c.target;
        c.pan(0.0, 480.0, 480.0);
        assert!(((c.target - before).length() - 2.0 * c.half_height()).abs() < 1e-9);
    }

    #[test]
    fn ring_angles_turn_by_the_right_hand_rule() {
        let centre = DVec3::new(1.0, 2.0, 3.0);
        for axis in [
            DVec3::X,
            DVec3::Y,
            DVec3::Z,
            DVec3::new(1.0, 1.0, 0.5).normalize(),
        ] {
            let (u, v) = ring_basis(axis);
            assert!(u.dot(axis).abs() < 1e-12 && v.dot(axis).abs() < 1e-12);
            assert!((u.cross(v) - axis).length() < 1e-12, "right-handed");
            let start = centre + u * 0.7;
            let a0 = ring_angle(centre, axis, start);
            assert!(a0.abs() < 1e-12);
            // Turning the point by +0.4 rad about the axis adds 0.4 to its angle.
            let turned = centre + DQuat::from_axis_angle(axis, 0.4) * (start - centre);
            let a1 = ring_angle(centre, axis, turned);
            assert!((angle_change(a0, a1) - 0.4).abs() < 1e-12, "{axis}: {a1}");
        }
        assert!((angle_change(3.0, -3.0) - (core::f64::consts::TAU - 6.0)).abs() < 1e-12);
        assert!((angle_change(-3.0, 3.0) + (core::f64::consts::TAU - 6.0)).abs() < 1e-12);
    }
}
