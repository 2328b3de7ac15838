//! The paper's desired trajectories (`docs/reference.md` §2.1 and §5), exactly as the script builds them.

use alloc::vec::Vec;
use core::f64::consts::PI;
use core::fmt;
use core::str::FromStr;

use crate::grid::{linspace, range};
use crate::math;
use crate::trajectory::Trajectory;

/// A named preset path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Preset {
    /// A straight diagonal into a convex quarter arc; goal (1, 0). 27 points.
    Convex,
    /// A straight diagonal into a concave quarter arc; goal (1, 0). 27 points.
    Concave,
    /// A vertical line from the origin into 1.05 turns of a circle of radius 0.5; goal (0, 0). 77 points.
    Circle,
    /// The heart curve `x = 16 sin³t`, `y = 17 + 13 cos t − 5 cos 2t − 2 cos 3t − cos 4t`; 78 points,
    /// starting and ending at its bottom tip (the goal).
    Heart,
    /// The later script's elongated heart `x = sin t cos t log10|t|`, `y = |t|^0.3 √cos t`, first point
    /// dropped; 49 points, goal = last point.
    ElongatedHeart,
}

impl Preset {
    /// Every preset, in the paper's order.
    pub const ALL: [Self; 5] = [
        Self::Convex,
        Self::Concave,
        Self::Circle,
        Self::Heart,
        Self::ElongatedHeart,
    ];

    /// The preset's kebab-case name (`"elongated-heart"`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Convex => "convex",
            Self::Concave => "concave",
            Self::Circle => "circle",
            Self::Heart => "heart",
            Self::ElongatedHeart => "elongated-heart",
        }
    }

    /// The path and its goal.
    #[must_use]
    pub fn trajectory(self) -> Trajectory {
        let (x, y, goal) = match self {
            Self::Convex => {
                let theta = range(PI / 2.0, -0.1, 0.0);
                let line = range(0.0, 0.05, 0.5);
                let x = concat(&line, theta.iter().map(|t| 0.5 * math::cos(*t) + 0.5));
                let y = concat(&line, theta.iter().map(|t| 0.5 * math::sin(*t)));
                (x, y, [1.0, 0.0])
            }
            Self::Concave => {
                let theta = range(-PI / 2.0, -0.1, -PI);
                let line = range(0.0, 0.05, 0.5);
                let x = concat(&line, theta.iter().rev().map(|t| 0.5 * math::cos(*t) + 1.0));
                let y = concat(&line, theta.iter().rev().map(|t| 0.5 * math::sin(*t) + 0.5));
                (x, y, [1.0, 0.0])
            }
            Self::Circle => {
                let theta = range(PI / 2.0, 0.1, 2.6 * PI);
                let line = range(0.0, 0.05, 0.5);
                let zeros: Vec<f64> = line.iter().map(|v| 0.0 * v).collect();
                let x = concat(&zeros, theta.iter().map(|t| 0.5 * math::cos(*t)));
                let y = concat(&line, theta.iter().map(|t| 0.5 * math::sin(*t)));
                (x, y, [0.0, 0.0])
            }
            Self::Heart => {
                let t = linspace(-PI, PI, 78);
                let x: Vec<f64> = t
                    .iter()
                    .map(|t| 16.0 * math::pow(math::sin(*t), 3.0))
                    .collect();
                let y: Vec<f64> = t
                    .iter()
                    .map(|t| {
                        17.0 + 13.0 * math::cos(*t)
                            - 5.0 * math::cos(2.0 * t)
                            - 2.0 * math::cos(3.0 * t)
                            - math::cos(4.0 * t)
                    })
                    .collect();
                let goal = [x[77], y[77]];
                (x, y, goal)
            }
            Self::ElongatedHeart => {
                let t = linspace(-1.0, 1.0, 50);
                let x: Vec<f64> = t
                    .iter()
                    .skip(1)
                    .map(|t| math::sin(*t) * math::cos(*t) * math::log10(math::abs(*t)))
                    .collect();
                let y: Vec<f64> = t
                    .iter()
                    .skip(1)
                    .map(|t| math::pow(math::abs(*t), 0.3) * math::sqrt(math::cos(*t)))
                    .collect();
                let n = x.len();
                let goal = [x[n - 1], y[n - 1]];
                (x, y, goal)
            }
        };
        let points = x.iter().zip(&y).flat_map(|(a, b)| [*a, *b]).collect();
        Trajectory::new(2, points, goal.to_vec()).unwrap_or_else(|_| unreachable_preset())
    }
}

/// The presets are fixed finite paths with distinct points; failing to build one is a bug.
#[cold]
fn unreachable_preset() -> Trajectory {
    panic!("a built-in preset failed validation")
}

fn concat(head: &[f64], tail: impl Iterator<Item = f64>) -> Vec<f64> {
    head.iter().copied().chain(tail).collect()
}

impl fmt::Display for Preset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The error of parsing an unknown preset name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownPreset;

impl fmt::Display for UnknownPreset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(
            "unknown trajectory: expected convex, concave, circle, heart or elongated-heart",
        )
    }
}

impl core::error::Error for UnknownPreset {}

impl FromStr for Preset {
    type Err = UnknownPreset;
    fn from_str(s: &str) -> core::result::Result<Self, UnknownPreset> {
        Self::ALL
            .into_iter()
            .find(|p| p.name() == s || (s == "elongated_heart" && *p == Self::ElongatedHeart))
            .ok_or(UnknownPreset)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_and_goals_match_the_spec() {
        let sizes = [
            (Preset::Convex, 27),
            (Preset::Concave, 27),
            (Preset::Circle, 77),
            (Preset::Heart, 78),
            (Preset::ElongatedHeart, 49),
        ];
        for (preset, len) in sizes {
            let t = preset.trajectory();
            assert_eq!(t.len(), len, "{preset} length");
        }
        let convex = Preset::Convex.trajectory();
        assert_eq!(convex.goal(), [1.0, 0.0], "convex goal");
        assert_eq!(
            convex.point(10),
            convex.point(11),
            "convex repeats the corner point"
        );
        let last = convex.point(26);
        assert!(
            (last[0] - 0.99875).abs() < 1e-5 && (last[1] - 0.03537).abs() < 1e-5,
            "convex ends short of its goal"
        );
        let heart = Preset::Heart.trajectory();
        assert!(
            heart.goal()[0].abs() < 1e-40 && heart.goal()[1].abs() < 1e-12,
            "heart goal is its tip"
        );
    }

    #[test]
    fn names_round_trip() {
        for p in Preset::ALL {
            assert_eq!(p.name().parse::<Preset>(), Ok(p), "{p}");
        }
        assert!("square".parse::<Preset>().is_err(), "unknown name");
    }
}
