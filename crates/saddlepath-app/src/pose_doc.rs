//! A pose document's own part: the demonstration (positions and unit quaternions, from a pose
//! CSV parsed by the library's `saddlepath::pose::csv`) and the SMP saddles placed by hand as
//! keyframe poses. The 2-D models (and every 2-D figure) work on the demonstration's x-y
//! projection; the pose models ([`crate::pose_view`]) learn the whole pose.
//!
//! A saddle's keyframe is where the SMP settles while that saddle is active: position
//! `g + w_i / (α_y β_y)` (eqs. 1 and 5, as for planar paths) and orientation
//! `exp(ω_i / (2 α_y β_y)) ⊗ g` (`docs/reference.md` §9), so placing a saddle at a pose sets its
//! six weights ([`weights_for_keyframe`]).

use std::collections::BTreeMap;

use glam::{DQuat, DVec3};
use saddlepath::pose::{Pose, PoseTrajectory, quat};
use saddlepath::{Trajectory, TransformationSystem};

use crate::document::MAX_PATH_POINTS;
use crate::error::{AppError, AppResult};

/// The pose presets: the repository's `examples/poses/` files, built into the app.
pub const POSE_PRESETS: [(&str, &str); 3] = [
    (
        "pick-and-place",
        include_str!("../../../examples/poses/pick-and-place.csv"),
    ),
    (
        "pouring",
        include_str!("../../../examples/poses/pouring.csv"),
    ),
    (
        "screw-in",
        include_str!("../../../examples/poses/screw-in.csv"),
    ),
];

/// The pose preset named `name`, as a pose document.
///
/// # Errors
/// For an unknown name (the known ones are listed).
pub fn pose_preset(name: &str) -> AppResult<PoseDoc> {
    let (name, text) = POSE_PRESETS
        .iter()
        .find(|(n, _)| n.eq_ignore_ascii_case(name))
        .ok_or_else(|| {
            AppError::Invalid(format!(
                "unknown pose preset `{name}`: expected pick-and-place, pouring or screw-in"
            ))
        })?;
    Ok(parse_pose_csv(name, text)?.0)
}

/// The most points of the x-y path made from a pose demonstration (longer ones are resampled).
pub const MAX_PROJECTED_POINTS: usize = 500;

/// The pose part of a document.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseDoc {
    /// Where it came from (a file name or a preset's name).
    pub name: String,
    /// The demonstration; its goal is the pose both models are pulled to.
    pub demo: PoseTrajectory,
    /// SMP saddles placed by hand (0-based saddle → keyframe pose). Learning the SMP again
    /// clears them, as it replaces a planar document's dragged weights.
    pub saddles: BTreeMap<usize, Pose>,
}

impl PoseDoc {
    /// A pose document of `demo`, nothing placed by hand.
    #[must_use]
    pub fn new(name: impl Into<String>, demo: PoseTrajectory) -> Self {
        Self {
            name: name.into(),
            demo,
            saddles: BTreeMap::new(),
        }
    }

    /// The x-y projection the 2-D models learn: at most [`MAX_PROJECTED_POINTS`] points at equal
    /// times, ending at the goal's x, y.
    ///
    /// # Errors
    /// When the demonstration does not move in x-y (nothing for the planar models to learn).
    pub fn projected(&self) -> AppResult<Trajectory> {
        let limit = MAX_PROJECTED_POINTS.min(MAX_PATH_POINTS);
        let demo = if self.demo.len() > limit {
            self.demo.resampled(limit)?
        } else {
            self.demo.clone()
        };
        let flat: Vec<f64> = demo
            .poses()
            .iter()
            .flat_map(|p| [p.position.x, p.position.y])
            .collect();
        let g = self.demo.goal().position;
        Trajectory::new(2, flat, vec![g.x, g.y]).map_err(|e| {
            AppError::Invalid(format!(
                "the poses do not move in x-y, which the planar figures need ({e})"
            ))
        })
    }

    /// Moves the goal's x, y (a goal dragged on the 2-D canvas); its z and orientation stay.
    ///
    /// # Errors
    /// For a non-finite goal.
    pub fn set_goal_xy(&mut self, goal: [f64; 2]) -> AppResult<()> {
        let mut g = self.demo.goal();
        g.position.x = goal[0];
        g.position.y = goal[1];
        self.demo = self.demo.clone().with_goal(g)?;
        Ok(())
    }
}

/// The six weights that put an SMP saddle's keyframe at `pose` (the inverse of
/// `saddlepath::pose::keyframe` at activation 1): `w_p = (p − g) α_y β_y` and
/// `w_r = 2 log(q ⊗ ḡ) α_y β_y`.
#[must_use]
pub fn weights_for_keyframe(system: &TransformationSystem, goal: &Pose, pose: &Pose) -> [f64; 6] {
    let s = system.alpha_y * system.beta_y;
    let p = (pose.position - goal.position) * s;
    let r = quat::rotation_vector(quat::mul(
        pose.orientation,
        quat::conjugate(goal.orientation),
    )) * s;
    [p.x, p.y, p.z, r.x, r.y, r.z]
}

/// A pose from the file form `[x, y, z, qw, qx, qy, qz]`.
///
/// # Errors
/// For a non-finite value or a zero quaternion.
pub fn pose_from_row(row: &[f64; 7]) -> AppResult<Pose> {
    Ok(Pose::new(
        DVec3::new(row[0], row[1], row[2]),
        DQuat::from_xyzw(row[4], row[5], row[6], row[3]),
    )?)
}

/// Parses a pose CSV with the library's parser into a pose document named `name`; the
/// normalisation warnings come back to be said.
///
/// # Errors
/// The parser's error, naming the line.
pub fn parse_pose_csv(name: &str, text: &str) -> AppResult<(PoseDoc, Vec<String>)> {
    let parsed = saddlepath::pose::csv::parse(text)
        .map_err(|e| AppError::Invalid(format!("{name}: {e}")))?;
    let demo = parsed
        .trajectory()
        .map_err(|e| AppError::Invalid(format!("{name}: {e}")))?;
    let warnings = parsed.warnings.iter().map(ToString::to_string).collect();
    Ok((PoseDoc::new(name, demo), warnings))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quarter_turn() -> PoseTrajectory {
        let poses = (0..=20)
            .map(|i| {
                let s = f64::from(i) / 20.0;
                Pose::new(
                    DVec3::new(0.5 * s, 0.2 * s * s, 0.3 * s),
                    DQuat::from_rotation_z(core::f64::consts::FRAC_PI_2 * s),
                )
                .expect("pose")
            })
            .collect();
        PoseTrajectory::uniform(poses).expect("demo")
    }

    #[test]
    fn keyframe_weights_round_trip_through_the_librarys_keyframe() {
        let system = TransformationSystem::default();
        let demo = quarter_turn();
        let goal = demo.goal();
        let target = Pose::new(
            DVec3::new(0.1, -0.2, 0.4),
            DQuat::from_rotation_x(0.7) * DQuat::from_rotation_y(-0.3),
        )
        .expect("pose");
        let w = weights_for_keyframe(&system, &goal, &target);
        let weights = saddlepath::Weights::from_rows(
            &w.iter().map(|v| vec![0.0, *v, 0.0]).collect::<Vec<_>>(),
        )
        .expect("weights");
        let back = saddlepath::pose::keyframe(&system, &weights, &goal, 1, 1.0).expect("keyframe");
        assert!((back.position - target.position).length() < 1e-12);
        assert!(quat::angle_between(back.orientation, target.orientation) < 1e-12);
    }

    #[test]
    fn a_pose_file_parses_and_its_projection_is_the_x_y_path() {
        let text = "x,y,z,qw,qx,qy,qz\n0,0,0,1,0,0,0\n0.5,0.25,0.1,0,0,0,2\n";
        let (doc, warnings) = parse_pose_csv("move.csv", text).expect("parses");
        assert_eq!(doc.demo.len(), 2);
        assert_eq!(
            warnings.len(),
            1,
            "the second quaternion was normalised: {warnings:?}"
        );
        let t = doc.projected().expect("moves in x-y");
        assert_eq!(t.dimensions(), 2);
        assert_eq!(t.goal(), &[0.5, 0.25]);
    }

    #[test]
    fn every_pose_preset_parses_and_moves_in_x_y() {
        for (name, _) in POSE_PRESETS {
            let doc = pose_preset(name).expect("parses");
            assert!(doc.demo.len() > 100, "{name}");
            doc.projected().expect("moves in x-y");
        }
        assert!(pose_preset("juggling").is_err());
    }

    #[test]
    fn bad_pose_files_are_refused_naming_the_line() {
        for (text, line) in [
            (
                "x,y,z,qw,qx,qy,qz\n0,0,0,1,0,0,0\n1,0,0,0,0,0,0\n",
                "line 3",
            ),
            ("0,0,0,1,0,0,0\n1,2\n", "line 2"),
            ("0,0,0,1,0,0,0\n1,0,0,NaN,0,0,0\n", "line 2"),
        ] {
            let e = parse_pose_csv("bad.csv", text).expect_err("refused");
            assert!(e.to_string().contains(line), "{text:?}: {e}");
        }
        // Moving only in z: nothing for the planar figures.
        let (doc, _) = parse_pose_csv("up.csv", "0,0,0,1,0,0,0\n0,0,1,1,0,0,0\n").expect("parses");
        assert!(doc.projected().is_err());
    }
}
