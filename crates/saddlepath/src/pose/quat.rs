//! Unit quaternions as rotations: the product, the log and exp maps (the short way round), the
//! angle between two orientations, sign continuity and angular velocity from samples
//! (`docs/reference.md` §9).
//!
//! The arithmetic is written out here, in a fixed order and with `libm`, rather than taken from
//! glam's operators, so that every target gives the same bits (glam is the storage and the API).

use glam::{DQuat, DVec3};

use crate::math;

/// The Hamilton product `a ⊗ b` (rotate by `b`, then by `a`).
#[must_use]
#[inline]
pub fn mul(a: DQuat, b: DQuat) -> DQuat {
    DQuat::from_xyzw(
        a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
        a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
        a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
        a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
    )
}

/// The conjugate `q̄` (the inverse of a unit quaternion).
#[must_use]
#[inline]
pub fn conjugate(q: DQuat) -> DQuat {
    DQuat::from_xyzw(-q.x, -q.y, -q.z, q.w)
}

/// `q · p`, the four-component dot product.
#[must_use]
#[inline]
pub fn dot(q: DQuat, p: DQuat) -> f64 {
    q.w * p.w + q.x * p.x + q.y * p.y + q.z * p.z
}

/// `‖q‖`.
#[must_use]
#[inline]
pub fn norm(q: DQuat) -> f64 {
    math::sqrt(dot(q, q))
}

/// `2 log(q)`: the rotation vector (axis × angle, radians) of `q`, the short way round (`q` and
/// `−q` give the same vector, of length at most `π`); zero for the identity.
#[must_use]
pub fn rotation_vector(q: DQuat) -> DVec3 {
    let (w, x, y, z) = if q.w < 0.0 {
        (-q.w, -q.x, -q.y, -q.z)
    } else {
        (q.w, q.x, q.y, q.z)
    };
    let s = math::sqrt(x * x + y * y + z * z);
    if s == 0.0 {
        return DVec3::ZERO;
    }
    let scale = 2.0 * libm::atan2(s, w) / s;
    DVec3::new(scale * x, scale * y, scale * z)
}

/// `exp(r / 2)`: the unit quaternion of the rotation vector `r` (axis × angle); the identity for
/// `r = 0`. The inverse of [`rotation_vector`] for `‖r‖ ≤ π`.
#[must_use]
pub fn from_rotation_vector(r: DVec3) -> DQuat {
    let angle = math::sqrt(r.x * r.x + r.y * r.y + r.z * r.z);
    if angle == 0.0 {
        return DQuat::IDENTITY;
    }
    let half = 0.5 * angle;
    let scale = math::sin(half) / angle;
    DQuat::from_xyzw(scale * r.x, scale * r.y, scale * r.z, math::cos(half))
}

/// The angle (radians, in `[0, π]`) of the rotation from `a` to `b`, either sign of each.
#[must_use]
pub fn angle_between(a: DQuat, b: DQuat) -> f64 {
    let r = rotation_vector(mul(b, conjugate(a)));
    math::sqrt(r.x * r.x + r.y * r.y + r.z * r.z)
}

/// Negates each quaternion whose dot product with the one before is negative, so that the
/// sequence never jumps between `q` and `−q` (the same rotations, now a continuous path).
pub fn make_continuous(orientations: &mut [DQuat]) {
    for j in 1..orientations.len() {
        if dot(orientations[j], orientations[j - 1]) < 0.0 {
            let q = orientations[j];
            orientations[j] = DQuat::from_xyzw(-q.x, -q.y, -q.z, -q.w);
        }
    }
}

/// The (space-frame) angular velocity that turns `from` into `to` in `dt_secs`:
/// `2 log(to ⊗ from̄) / dt`.
#[must_use]
pub fn angular_velocity(from: DQuat, to: DQuat, dt_secs: f64) -> DVec3 {
    let r = rotation_vector(mul(to, conjugate(from)));
    DVec3::new(r.x / dt_secs, r.y / dt_secs, r.z / dt_secs)
}

/// The orientation a fraction `u ∈ [0, 1]` of the way from `a` to `b` along the shortest
/// rotation (spherical linear interpolation): `a` itself at `u = 0` and `b` at `u = 1`.
#[must_use]
pub fn slerp(a: DQuat, b: DQuat, u: f64) -> DQuat {
    if u <= 0.0 {
        return a;
    }
    if u >= 1.0 {
        return b;
    }
    let r = rotation_vector(mul(b, conjugate(a)));
    let turn = from_rotation_vector(DVec3::new(u * r.x, u * r.y, u * r.z));
    let q = mul(turn, a);
    // The same hemisphere as `a`, so that a sequence of samples stays continuous.
    if dot(q, a) < 0.0 { -q } else { q }
}

/// Rotates the vector `v` by the unit quaternion `q` (`q ⊗ v ⊗ q̄`).
#[must_use]
pub fn rotate(q: DQuat, v: DVec3) -> DVec3 {
    let p = mul(mul(q, DQuat::from_xyzw(v.x, v.y, v.z, 0.0)), conjugate(q));
    DVec3::new(p.x, p.y, p.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_and_exp_are_inverse_the_short_way_round() {
        for r in [
            DVec3::new(0.3, -0.2, 0.9),
            DVec3::new(0.0, 0.0, 3.0),
            DVec3::new(1e-9, 0.0, 0.0),
            DVec3::ZERO,
        ] {
            let q = from_rotation_vector(r);
            assert!((norm(q) - 1.0).abs() < 1e-15, "unit");
            let back = rotation_vector(q);
            assert!((back - r).length() < 1e-14, "{r:?} came back as {back:?}");
            let negated = rotation_vector(-q);
            assert!((negated - r).length() < 1e-14, "-q is the same rotation");
        }
        // A turn of 3π/2 about z is a quarter turn the other way.
        let long = from_rotation_vector(DVec3::new(0.0, 0.0, 1.5 * core::f64::consts::PI));
        let short = rotation_vector(long);
        assert!(
            (short.z + 0.5 * core::f64::consts::PI).abs() < 1e-14,
            "{short:?}"
        );
    }

    #[test]
    fn a_flipped_sequence_is_made_continuous_and_slerp_ends_at_its_ends() {
        let a = from_rotation_vector(DVec3::new(0.0, 0.0, 0.1));
        let b = from_rotation_vector(DVec3::new(0.0, 0.0, 0.2));
        let mut seq = [a, -b, b];
        make_continuous(&mut seq);
        assert!(dot(seq[0], seq[1]) > 0.0 && dot(seq[1], seq[2]) > 0.0);
        assert_eq!(slerp(a, b, 0.0), a);
        assert_eq!(slerp(a, b, 1.0), b);
        let mid = slerp(a, b, 0.5);
        assert!((angle_between(a, mid) - 0.05).abs() < 1e-15);
        let w = angular_velocity(a, b, 0.5);
        assert!((w - DVec3::new(0.0, 0.0, 0.2)).length() < 1e-14, "{w:?}");
    }

    #[test]
    fn the_product_is_glams() {
        let a = from_rotation_vector(DVec3::new(0.3, -0.2, 0.9));
        let b = from_rotation_vector(DVec3::new(-1.1, 0.4, 0.2));
        let ours = mul(a, b);
        let glams = a * b;
        assert!((ours - glams).length() < 1e-15, "{ours:?} vs {glams:?}");
        let v = DVec3::new(0.2, 0.5, -0.7);
        assert!((rotate(a, v) - a * v).length() < 1e-15);
    }
}
