//! The app's side of the 3-D view's test hook: switching the canvas area, the camera presets,
//! selecting and turning a saddle as its ring would, and the view's part of `state()`.

use glam::DVec3;
use serde_json::{Value, json};

use super::SaddlepathApp;
use crate::command::Command;
use crate::error::AppError;
use crate::session::Status;
use crate::views::view3d::camera::ViewPreset;
use crate::views::view3d::{self, CanvasMode, Scene, handles::RingGrip};

/// Whether an imported file is a pose CSV rather than a document: a `.csv` name, or text that
/// does not start as JSON does.
#[must_use]
pub fn is_pose_file(name: &str, text: &str) -> bool {
    name.to_ascii_lowercase().ends_with(".csv")
        || !text.trim_start().starts_with('{') && !text.trim().is_empty()
}

impl SaddlepathApp {
    /// Imports a pose CSV (`x,y,z,qw,qx,qy,qz` rows, an optional header, a `t` column for
    /// times) through the library's parser and makes it the document, as dropping the file or
    /// the Import button: one undoable command; the 3-D view shows it. A refused file (its line
    /// named on the status line) changes nothing; normalised quaternions are said.
    ///
    /// # Errors
    /// The parser's error, or a demonstration the models refuse.
    pub fn import_pose_csv(&mut self, name: &str, text: &str) -> Result<(), AppError> {
        if text.len() > crate::document::MAX_DOCUMENT_BYTES * 4 {
            let e = AppError::Import(format!(
                "{name} is {} KB; a pose file may have at most {} KB",
                text.len() / 1024,
                crate::document::MAX_DOCUMENT_BYTES * 4 / 1024
            ));
            self.session
                .set_status(Status::Error(format!("Pose file refused: {e}")));
            return Err(e);
        }
        let (pose, warnings) = match crate::pose_doc::parse_pose_csv(name, text) {
            Ok(parsed) => parsed,
            Err(e) => {
                self.session
                    .set_status(Status::Error(format!("Pose file refused: {e}")));
                return Err(e);
            }
        };
        let count = pose.demo.len();
        let result = self
            .session
            .apply(Command::LoadPoses(Box::new(pose)), None)
            .and_then(|()| self.session.finish());
        self.changed();
        result?;
        self.view.canvas_mode = CanvasMode::Space;
        self.view.view3d.reframe = true;
        let mut note = format!("Imported {count} poses from {name}; both models learned them");
        if let Some(first) = warnings.first() {
            note.push_str(&format!(
                " ({} quaternion(s) normalised; {first})",
                warnings.len()
            ));
        }
        self.session.set_status(Status::Info(note));
        Ok(())
    }

    /// Shows the 2-D canvas (`"2d"`) or the 3-D view (`"3d"`), as the switch above the canvas.
    ///
    /// # Errors
    /// For another name.
    pub fn set_view(&mut self, mode: &str) -> Result<(), AppError> {
        self.view.canvas_mode = match mode.to_ascii_lowercase().as_str() {
            "2d" | "2-d" => CanvasMode::Flat,
            "3d" | "3-d" => CanvasMode::Space,
            other => {
                return Err(AppError::Invalid(format!(
                    "unknown view `{other}`: expected 2d or 3d"
                )));
            }
        };
        self.repaint();
        Ok(())
    }

    /// Turns the 3-D view's camera to a preset: `XY`, `XZ`, `YZ` or `Perspective`, as its
    /// buttons.
    ///
    /// # Errors
    /// For another name.
    pub fn set_camera(&mut self, preset: &str) -> Result<(), AppError> {
        let p = ViewPreset::named(preset).ok_or_else(|| {
            AppError::Invalid(format!(
                "unknown camera preset `{preset}`: expected XY, XZ, YZ or Perspective"
            ))
        })?;
        self.view.view3d.set_preset(p);
        self.repaint();
        Ok(())
    }

    /// Selects SMP saddle `saddle` (0-based) in the 3-D view, as clicking it: its rings show.
    ///
    /// # Errors
    /// For a saddle out of range.
    pub fn select_saddle(&mut self, saddle: usize) -> Result<(), AppError> {
        let k = self.session.document().params.kernels();
        if saddle >= k {
            return Err(AppError::Invalid(format!(
                "saddle {saddle} is out of range: K = {k} (0-based)"
            )));
        }
        self.view.view3d.selected = Some(saddle);
        self.repaint();
        Ok(())
    }

    /// Turns SMP saddle `saddle` by `radians` about its own axis `axis` (0 = x, 1 = y, 2 = z),
    /// as dragging that ring round by the angle: one undoable command.
    ///
    /// # Errors
    /// For a saddle or axis out of range, a non-finite angle, a planar document (its saddles
    /// have no orientation), or an edit the document refuses.
    pub fn turn_saddle(
        &mut self,
        saddle: usize,
        axis: usize,
        radians: f64,
    ) -> Result<(), AppError> {
        let scene = Scene::of(&self.session, &self.view.poses);
        let pose = scene.saddles.get(saddle).copied().ok_or_else(|| {
            AppError::Invalid(format!(
                "saddle {saddle} is out of range: K = {} (0-based)",
                scene.saddles.len()
            ))
        })?;
        if axis > 2 || !radians.is_finite() {
            return Err(AppError::Invalid(format!(
                "expected an axis 0, 1 or 2 and a finite angle, got {axis} and {radians}"
            )));
        }
        let grip = RingGrip::new(
            pose.position,
            pose.orientation,
            axis,
            pose.position + (pose.orientation * [DVec3::Y, DVec3::Z, DVec3::X][axis]),
        );
        let (u, v) = view3d::camera::ring_basis(grip.axis);
        let (s, c) = (grip.start_angle + radians).sin_cos();
        let to = grip.turned_to(grip.centre + u * c + v * s);
        let gesture = self.view.new_gesture();
        view3d::turn_saddle(&mut self.session, &scene, saddle, to, gesture)?;
        self.session.end_gesture();
        self.session.finish()?;
        self.changed();
        Ok(())
    }

    /// Loads a pose preset (`pick-and-place`, `pouring`, `screw-in`), as its button in the 3-D
    /// view: one undoable command, finished before it returns.
    ///
    /// # Errors
    /// For an unknown name, or a preset the models refuse.
    pub fn load_pose_preset(&mut self, name: &str) -> Result<(), AppError> {
        let pose = crate::pose_doc::pose_preset(name)?;
        let result = self
            .session
            .apply(Command::LoadPoses(Box::new(pose)), None)
            .and_then(|()| self.session.finish());
        self.changed();
        result?;
        self.view.canvas_mode = CanvasMode::Space;
        self.view.view3d.reframe = true;
        Ok(())
    }

    /// The 3-D view's part of the hook's `state()` (CSS pixels relative to the page, as the
    /// canvas's handles).
    pub(super) fn view3d_json(&self, offset: [f64; 2], zoom: f64) -> Value {
        let v = &self.view.view3d;
        let css = |p: egui::Pos2| {
            json!({
                "x": offset[0] + f64::from(p.x) * zoom,
                "y": offset[1] + f64::from(p.y) * zoom,
            })
        };
        let c = &v.camera;
        let scene = Scene::of(&self.session, &self.view.poses);
        let pose = |p: &view3d::Pose3| {
            let q = p.orientation;
            json!({
                "position": p.position.to_array(),
                "orientation": [q.w, q.x, q.y, q.z],
            })
        };
        let now = crate::views::now(&self.session, &self.view);
        json!({
            "mode": match self.view.canvas_mode {
                CanvasMode::Flat => "2d",
                CanvasMode::Space => "3d",
            },
            "planar": scene.planar,
            "camera": {
                "yaw": c.yaw, "pitch": c.pitch, "distance": c.distance,
                "target": c.target.to_array(),
                "projection": match c.projection {
                    view3d::camera::Projection::Perspective => "perspective",
                    view3d::camera::Projection::Orthographic => "orthographic",
                },
                "preset": view3d::preset_of(c).map(ViewPreset::label),
            },
            "selected": v.selected,
            "segments": v.segments,
            "saddles": v.saddles.iter().map(|s| {
                let mut o = css(s.pos);
                o["saddle"] = json!(s.kernel);
                o
            }).collect::<Vec<_>>(),
            "rings": v.rings.iter().filter_map(|r| {
                let mut o = css(r.grip()?);
                o["saddle"] = json!(r.kernel);
                o["axis"] = json!(r.axis);
                Some(o)
            }).collect::<Vec<_>>(),
            "saddle_poses": scene.saddles.iter().map(pose).collect::<Vec<_>>(),
            "active_saddle_pose": scene.saddles.get(now.active).map(pose),
            "smp_pose": self.smp_pose_now(&scene).as_ref().map(pose),
        })
    }

    /// The SMP's pose at the playback time: stepped live during a hold of a pose document,
    /// else the rollout's (`z = 0` and no turn for a planar document).
    #[must_use]
    pub fn smp_pose_now(&self, scene: &Scene) -> Option<view3d::Pose3> {
        if let Some(p) = self.view.live.as_ref().and_then(crate::live::LiveRun::pose) {
            return Some(view3d::Pose3 {
                position: p.position,
                orientation: p.orientation,
            });
        }
        let now = crate::views::now(&self.session, &self.view);
        if scene.planar {
            return Some(view3d::Pose3::planar(now.smp));
        }
        let r = self.view.poses.ready()?.rollout(saddlepath::ModelKind::Smp);
        let p = r.pose(now.sample.min(r.steps()));
        Some(view3d::Pose3 {
            position: p.position,
            orientation: p.orientation,
        })
    }
}
