//! The 3-D view of the canvas area: the path, both rollouts and the SMP saddles in task space,
//! seen through an orbit camera ([`camera`]) and painted with egui's painter ([`paint`]), with
//! saddles dragged on a plane and turned with ring handles ([`handles`]).
//!
//! A planar document is shown in the plane `z = 0` with every orientation the identity; its
//! saddles move in that plane. Each SMP saddle is drawn where the movement settles while it is
//! active, `p_i = g + w_i / (α_y β_y)` (eqs. 1 and 5), with an axis triad. Every edit goes
//! through the session's commands, so undo and the rebuild work as on the 2-D canvas.

pub mod camera;
pub mod handles;
pub mod paint;

use egui::{Color32, Pos2, Rect, Sense, Stroke, Ui, Vec2};
use glam::{DQuat, DVec3};
use saddlepath::ModelKind;

use self::camera::{OrbitCamera, Projector, ViewPreset, Viewport};
use self::handles::{RingGrip, RingOnScreen, SaddleOnScreen};
use self::paint::{Disc, DrawList};
use super::{PATH_COLOUR, ViewState, kernel_colour, model_colour};
use crate::command::{Command, GestureId};
use crate::error::{AppError, AppResult};
use crate::pose_doc::PoseDoc;
use crate::pose_view::{PoseCache, PoseView};
use crate::session::Session;

/// The most rollout segments drawn per model (longer rollouts are drawn at a stride).
pub const MAX_ROLLOUT_SEGMENTS: usize = 400;
/// How many orientation triads are drawn along each rollout.
pub const TRIADS_PER_ROLLOUT: usize = 12;
/// Saddles are numbered on the view up to this `K` (beyond, only the hovered one is).
pub const LABELLED_SADDLES: usize = 30;

/// What the canvas area shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CanvasMode {
    /// The 2-D canvas (planar paths, drawing).
    #[default]
    Flat,
    /// The 3-D view.
    Space,
}

/// A position and an orientation in task space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose3 {
    /// Where.
    pub position: DVec3,
    /// Turned how (a unit quaternion).
    pub orientation: DQuat,
}

impl Pose3 {
    /// A point of a planar document: `z = 0`, no turn.
    #[must_use]
    pub fn planar(p: [f64; 2]) -> Self {
        Self {
            position: DVec3::new(p[0], p[1], 0.0),
            orientation: DQuat::IDENTITY,
        }
    }
}

/// A model's rollout as the view draws it.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneRollout {
    /// Which model.
    pub model: ModelKind,
    /// Poses at a stride through the rollout.
    pub poses: Vec<Pose3>,
    /// The sample index of each pose.
    pub samples: Vec<usize>,
}

/// What the 3-D view shows, in task space (built each frame from the session; cheap).
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// The desired path.
    pub path: Vec<Pose3>,
    /// The rollouts (DMP, SMP).
    pub rollouts: Vec<SceneRollout>,
    /// Each SMP saddle's pose.
    pub saddles: Vec<Pose3>,
    /// The goal.
    pub goal: Pose3,
    /// True when the document is planar (orientations are the identity; no rings).
    pub planar: bool,
}

impl Scene {
    /// The scene of the session's document: a pose document's pose models when they are
    /// ready (`poses`), else the planar document at `z = 0`.
    #[must_use]
    pub fn of(session: &Session, poses: &PoseCache) -> Self {
        match (&session.document().pose, poses.ready()) {
            (Some(pose), Some(view)) => Self::of_poses(session, pose, view),
            _ => Self::planar(session),
        }
    }

    fn of_poses(session: &Session, pose: &PoseDoc, view: &PoseView) -> Self {
        let to3 = |p: &saddlepath::pose::Pose| Pose3 {
            position: p.position,
            orientation: p.orientation,
        };
        let rollouts = [ModelKind::Dmp, ModelKind::Smp]
            .into_iter()
            .map(|model| {
                let r = view.rollout(model);
                let samples = stride_samples(r.steps());
                let poses = samples.iter().map(|&s| to3(&r.pose(s))).collect();
                SceneRollout {
                    model,
                    poses,
                    samples,
                }
            })
            .collect();
        let demo = pose.demo.poses();
        let every = (demo.len() / 1000).max(1);
        let _ = session;
        Self {
            path: demo.iter().step_by(every).map(to3).collect(),
            rollouts,
            saddles: view.saddles.iter().map(to3).collect(),
            goal: to3(&view.goal),
            planar: false,
        }
    }

    fn planar(session: &Session) -> Self {
        let doc = session.document();
        let derived = session.derived();
        let k = doc.params.kernels();
        let rollouts = [ModelKind::Dmp, ModelKind::Smp]
            .into_iter()
            .map(|model| {
                let r = derived.model(model).linear.rollout();
                let samples = stride_samples(r.steps());
                let (x, y) = (r.position(0), r.position(1));
                let poses = samples
                    .iter()
                    .map(|&s| Pose3::planar([x[s], y[s]]))
                    .collect();
                SceneRollout {
                    model,
                    poses,
                    samples,
                }
            })
            .collect();
        Self {
            path: doc
                .trajectory
                .points()
                .map(|p| Pose3::planar([p[0], p[1]]))
                .collect(),
            rollouts,
            saddles: (0..k)
                .map(|i| Pose3::planar(doc.handle(ModelKind::Smp, i)))
                .collect(),
            goal: Pose3::planar(doc.goal()),
            planar: true,
        }
    }

    /// The centre and radius of a sphere round the path, the goal and the saddles near it.
    #[must_use]
    pub fn bounds(&self) -> (DVec3, f64) {
        let base: Vec<DVec3> = self
            .path
            .iter()
            .chain([&self.goal])
            .map(|p| p.position)
            .filter(|p| p.is_finite())
            .collect();
        let (lo, hi) = extent(base.iter().copied());
        let size = (hi - lo).max_element().max(1e-3);
        // Saddles far off the path do not shrink it to a dot (as the 2-D canvas's fit).
        let reach = super::canvas::FIT_REACH * size;
        let near =
            self.saddles.iter().map(|p| p.position).filter(|p| {
                p.is_finite() && p.cmpge(lo - reach).all() && p.cmple(hi + reach).all()
            });
        let (lo, hi) = extent(base.iter().copied().chain(near));
        let centre = 0.5 * (lo + hi);
        let radius = (0.5 * (hi - lo).length()).max(1e-3) * 1.1;
        (centre, radius)
    }
}

/// Samples `0..=steps` at a stride of at most [`MAX_ROLLOUT_SEGMENTS`] segments, the last one
/// included.
fn stride_samples(steps: usize) -> Vec<usize> {
    let stride = super::plot_stride(steps, MAX_ROLLOUT_SEGMENTS);
    let mut samples: Vec<usize> = (0..=steps).step_by(stride).collect();
    if samples.last() != Some(&steps) {
        samples.push(steps);
    }
    samples
}

fn extent(points: impl Iterator<Item = DVec3>) -> (DVec3, DVec3) {
    let (lo, hi) = points.fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(p), hi.max(p)),
    );
    if lo.cmple(hi).all() {
        (lo, hi)
    } else {
        (DVec3::splat(-1.0), DVec3::splat(1.0))
    }
}

/// A drag in the 3-D view.
#[derive(Debug, Clone, PartialEq)]
pub enum Drag3 {
    /// Orbiting the camera.
    Orbit,
    /// Moving the camera's target.
    Pan,
    /// Moving a saddle on a plane.
    Saddle {
        /// Which saddle.
        kernel: usize,
        /// The gesture (one undo step).
        gesture: GestureId,
        /// A point of the plane and its normal.
        plane: (DVec3, DVec3),
        /// Saddle minus the pointer's point on the plane at the press.
        offset: DVec3,
    },
    /// Turning a saddle with one of its rings.
    Ring {
        /// Which saddle.
        kernel: usize,
        /// Which of its axes (0 = x, 1 = y, 2 = z).
        axis: usize,
        /// The gesture (one undo step).
        gesture: GestureId,
        /// What the drag started from.
        grip: RingGrip,
    },
}

/// The 3-D view's state (not saved with the document).
#[derive(Debug, Clone, Default)]
pub struct View3dState {
    /// The camera.
    pub camera: OrbitCamera,
    /// The path and `K` the camera was framed for (a new path or `K` frames it again).
    pub framed_to: Option<(Vec<f64>, usize)>,
    /// Set to frame the scene on the next frame.
    pub reframe: bool,
    /// The drag in progress.
    pub drag: Option<Drag3>,
    /// The saddle whose rings are shown (the last one pressed).
    pub selected: Option<usize>,
    /// The saddles as drawn this frame.
    pub saddles: Vec<SaddleOnScreen>,
    /// The ring handles as drawn this frame.
    pub rings: Vec<RingOnScreen>,
    /// The view's rectangle this frame.
    pub rect: Option<Rect>,
    /// How many shapes the last frame drew.
    pub segments: usize,
}

impl View3dState {
    /// Turns the camera to a preset view.
    pub fn set_preset(&mut self, preset: ViewPreset) {
        self.camera.set_preset(preset);
    }
}

/// Which preset the camera is at, if any.
#[must_use]
pub fn preset_of(camera: &OrbitCamera) -> Option<ViewPreset> {
    ViewPreset::ALL.into_iter().find(|p| {
        let (yaw, pitch, projection) = p.angles();
        let same = |a: f64, b: f64| camera::angle_change(a, b).abs() < 1e-9;
        same(camera.yaw, yaw) && same(camera.pitch, pitch) && camera.projection == projection
    })
}

/// The preset buttons and the hint line above the view; a pose preset's button loads it
/// (one command).
fn toolbar_ui(ui: &mut Ui, session: &mut Session, state: &mut View3dState) {
    ui.horizontal_wrapped(|ui| {
        ui.label("Poses:");
        for (name, _) in crate::pose_doc::POSE_PRESETS {
            if ui
                .button(name)
                .on_hover_text(
                    "A pose demonstration (position and orientation); both models learn it",
                )
                .clicked()
            {
                let loaded = crate::pose_doc::pose_preset(name)
                    .and_then(|p| session.apply(Command::LoadPoses(Box::new(p)), None));
                // A refusal is on the status line.
                if loaded.is_ok() {
                    state.reframe = true;
                }
            }
        }
        if let Some(p) = &session.document().pose {
            ui.weak(format!("{} · {} poses", p.name, p.demo.len()));
        }
    });
    ui.horizontal_wrapped(|ui| {
        ui.label("View:");
        let current = preset_of(&state.camera);
        for preset in ViewPreset::ALL {
            if ui
                .selectable_label(current == Some(preset), preset.label())
                .clicked()
            {
                state.set_preset(preset);
            }
        }
        if ui
            .button("Frame")
            .on_hover_text("Look at the path and its saddles")
            .clicked()
        {
            state.reframe = true;
        }
        ui.weak("drag: orbit · right-drag or Shift: pan · scroll: zoom");
    });
}

/// Draws the 3-D view and applies what the pointer does to it.
pub fn view3d_ui(ui: &mut Ui, session: &mut Session, view: &mut ViewState) {
    toolbar_ui(ui, session, &mut view.view3d);
    let size = ui.available_size().max(Vec2::splat(100.0));
    let (response, painter) = ui.allocate_painter(size, Sense::click_and_drag());
    let rect = response.rect;
    let state = &mut view.view3d;
    state.rect = Some(rect);
    painter.rect_filled(rect, 4.0, paint::BACKGROUND);

    let doc = session.document();
    let framed = state.framed_to.as_ref().is_some_and(|(path, k)| {
        *k == doc.params.kernels() && path.as_slice() == doc.trajectory.as_flat()
    });
    let mut scene = Scene::of(session, &view.poses);
    if state.reframe || (!framed && state.drag.is_none()) {
        let (centre, radius) = scene.bounds();
        state.camera.frame(centre, radius);
        state.framed_to = Some((doc.trajectory.as_flat().to_vec(), doc.params.kernels()));
        state.reframe = false;
        if state.selected.is_some_and(|s| s >= scene.saddles.len()) {
            state.selected = None;
        }
    }

    if response.hovered() {
        let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
        let factor = f64::from(zoom) * (f64::from(scroll) / 400.0).exp();
        if (factor - 1.0).abs() > 1e-6 {
            state.camera.zoom(factor);
        }
    }
    let viewport = viewport_of(rect);
    let projector = state.camera.projector(viewport);
    if handle_input(ui, &response, session, view, &scene, &projector) {
        view.poses.refresh(session);
        scene = Scene::of(session, &view.poses);
    }
    let state = &mut view.view3d;
    let projector = state.camera.projector(viewport);

    let hovered = match &state.drag {
        Some(Drag3::Saddle { kernel, .. } | Drag3::Ring { kernel, .. }) => Some(*kernel),
        _ => response
            .hover_pos()
            .and_then(|p| handles::pick_saddle(&state.saddles, p)),
    };
    let now = super::now(session, view);
    // A hold of a pose document: the SMP's pose stepped live.
    let live_pose = view
        .live
        .as_ref()
        .and_then(crate::live::LiveRun::pose)
        .map(|p| Pose3 {
            position: p.position,
            orientation: p.orientation,
        });
    let state = &mut view.view3d;
    let list = draw_list(
        &scene,
        session,
        &view.layers,
        state,
        hovered,
        &now,
        live_pose,
    );
    let painter = painter.with_clip_rect(rect);
    state.segments = list.paint(&painter, &projector);
    state.saddles = saddles_on_screen(&scene, &projector);
    state.rings = rings_on_screen(&scene, state.selected, &projector);
    paint::gizmo(
        &painter,
        &state.camera,
        rect.left_bottom() + egui::vec2(34.0, -34.0),
        22.0,
    );
    if let Some(i) = hovered
        && state.drag.is_none()
        && let Some(p) = scene.saddles.get(i)
    {
        let text = saddle_text(i, p, scene.planar);
        response.on_hover_ui_at_pointer(|ui| {
            ui.label(text);
        });
    }
}

fn saddle_text(i: usize, p: &Pose3, planar: bool) -> String {
    let x = p.position;
    let mut s = format!("SMP saddle {}: ({:.3}, {:.3}, {:.3})", i + 1, x.x, x.y, x.z);
    if !planar {
        let q = p.orientation;
        s.push_str(&format!(
            "\norientation (w, x, y, z) = ({:.3}, {:.3}, {:.3}, {:.3})",
            q.w, q.x, q.y, q.z
        ));
    } else {
        s.push_str("\ndrag to move it in the path's plane");
    }
    s
}

/// The camera's viewport for a screen rectangle.
#[must_use]
pub fn viewport_of(rect: Rect) -> Viewport {
    Viewport {
        left: f64::from(rect.left()),
        top: f64::from(rect.top()),
        width: f64::from(rect.width()).max(1.0),
        height: f64::from(rect.height()).max(1.0),
    }
}

/// The length of the triads and the rings' radius for a scene of `radius`.
fn triad_size(radius: f64) -> f64 {
    radius * 0.09
}

fn draw_list(
    scene: &Scene,
    session: &Session,
    layers: &super::Layers,
    state: &View3dState,
    hovered: Option<usize>,
    now: &super::Now,
    live_pose: Option<Pose3>,
) -> DrawList {
    let mut list = DrawList::default();
    let (centre, radius) = scene.bounds();
    let size = triad_size(radius);
    let step = paint::nice_step(radius / 4.0);
    let floor = scene
        .path
        .iter()
        .map(|p| p.position.z)
        .filter(|z| z.is_finite())
        .fold(f64::INFINITY, f64::min);
    let floor = if floor.is_finite() {
        floor.min(0.0)
    } else {
        0.0
    };
    list.grid(
        [centre.x - 1.3 * radius, centre.y - 1.3 * radius],
        [centre.x + 1.3 * radius, centre.y + 1.3 * radius],
        step,
        floor,
    );
    if layers.path {
        let pts: Vec<DVec3> = scene.path.iter().map(|p| p.position).collect();
        list.polyline(&pts, PATH_COLOUR, 1.5);
    }
    let k = scene.saddles.len();
    let dominant = &session.derived().smp.dominant;
    for r in &scene.rollouts {
        let shown = match r.model {
            ModelKind::Dmp => layers.dmp,
            ModelKind::Smp => layers.smp,
        };
        if !shown {
            continue;
        }
        let pts: Vec<DVec3> = r.poses.iter().map(|p| p.position).collect();
        match r.model {
            ModelKind::Smp => list.polyline_coloured(&pts, 2.5, |i| {
                let s = r.samples.get(i).copied().unwrap_or(0);
                dominant
                    .get(s)
                    .map_or(model_colour(ModelKind::Smp), |&d| kernel_colour(d, k))
            }),
            ModelKind::Dmp => list.polyline(&pts, model_colour(ModelKind::Dmp), 2.0),
        }
        let every = (r.poses.len() / TRIADS_PER_ROLLOUT).max(1);
        for p in r.poses.iter().step_by(every) {
            list.triad(p.position, p.orientation, size * 0.6, 1.2);
        }
        // The end effector now.
        if let Some(at) = sample_pose(r, now.sample) {
            let at = match (r.model, scene.planar, live_pose) {
                (ModelKind::Smp, true, _) => Pose3::planar(now.smp),
                (ModelKind::Smp, false, Some(p)) => p,
                _ => at,
            };
            list.triad(at.position, at.orientation, size, 2.0);
            list.discs.push(Disc {
                at: at.position,
                radius: 5.0,
                fill: model_colour(r.model),
                outline: Stroke::new(1.5, Color32::WHITE),
                label: None,
            });
        }
    }
    list.discs.push(Disc {
        at: scene.goal.position,
        radius: 6.0,
        fill: Color32::from_rgb(40, 170, 90),
        outline: Stroke::new(1.5, Color32::from_rgb(20, 90, 40)),
        label: Some("g".into()),
    });
    if layers.smp_handles {
        for (i, p) in scene.saddles.iter().enumerate() {
            list.triad(p.position, p.orientation, size, 1.6);
            let active = now.active == i;
            let chosen = hovered == Some(i) || state.selected == Some(i);
            list.discs.push(Disc {
                at: p.position,
                radius: if chosen { 8.0 } else { 6.0 },
                fill: kernel_colour(i, k),
                outline: if active {
                    Stroke::new(2.5, Color32::BLACK)
                } else {
                    Stroke::new(1.0, Color32::from_gray(40))
                },
                label: (k <= LABELLED_SADDLES || chosen).then(|| (i + 1).to_string()),
            });
        }
        if !scene.planar
            && let Some(sel) = state.selected
            && let Some(p) = scene.saddles.get(sel)
        {
            for (axis, colour) in paint::AXIS_COLOURS.into_iter().enumerate() {
                let a = p.orientation * [DVec3::X, DVec3::Y, DVec3::Z][axis];
                list.ring(p.position, a, size * 1.6, 48, colour, 2.0);
            }
        }
    }
    list
}

/// The pose of `r` nearest sample `sample` (the rollout is drawn at a stride).
fn sample_pose(r: &SceneRollout, sample: usize) -> Option<Pose3> {
    let i = r.samples.partition_point(|&s| s < sample);
    r.poses.get(i.min(r.poses.len().saturating_sub(1))).copied()
}

fn saddles_on_screen(scene: &Scene, projector: &Projector) -> Vec<SaddleOnScreen> {
    scene
        .saddles
        .iter()
        .enumerate()
        .filter_map(|(kernel, p)| {
            let s = projector.project(p.position)?;
            Some(SaddleOnScreen {
                kernel,
                pos: paint::pos(&s),
                depth: s.depth,
            })
        })
        .collect()
}

fn rings_on_screen(
    scene: &Scene,
    selected: Option<usize>,
    projector: &Projector,
) -> Vec<RingOnScreen> {
    let (Some(sel), false) = (selected, scene.planar) else {
        return Vec::new();
    };
    let Some(p) = scene.saddles.get(sel) else {
        return Vec::new();
    };
    let size = triad_size(scene.bounds().1);
    (0..3)
        .filter_map(|axis| {
            let a = p.orientation * [DVec3::X, DVec3::Y, DVec3::Z][axis];
            let points: Option<Vec<Pos2>> = paint::ring_points(p.position, a, size * 1.6, 48)
                .into_iter()
                .map(|q| projector.project(q).map(|s| paint::pos(&s)))
                .collect();
            Some(RingOnScreen {
                kernel: sel,
                axis,
                points: points?,
            })
        })
        .collect()
}

/// Applies the pointer's press, drag and release; returns whether the document changed.
fn handle_input(
    ui: &Ui,
    response: &egui::Response,
    session: &mut Session,
    view: &mut ViewState,
    scene: &Scene,
    projector: &Projector,
) -> bool {
    let mut changed = false;
    if response.drag_started() {
        let origin = ui
            .input(|i| i.pointer.press_origin())
            .or_else(|| response.interact_pointer_pos());
        let secondary = ui.input(|i| {
            i.pointer.button_down(egui::PointerButton::Secondary)
                || i.pointer.button_down(egui::PointerButton::Middle)
                || i.modifiers.shift
        });
        if let Some(origin) = origin {
            let drag = press(view, scene, projector, origin, secondary);
            view.view3d.drag = Some(drag);
        }
    }
    if response.dragged()
        && let Some(pos) = response.interact_pointer_pos()
    {
        let state = &mut view.view3d;
        match &state.drag {
            Some(Drag3::Orbit) => {
                let d = response.drag_delta();
                state
                    .camera
                    .orbit(-f64::from(d.x) * 0.01, f64::from(d.y) * 0.01);
            }
            Some(Drag3::Pan) => {
                let d = response.drag_delta();
                let h = projector.viewport.height;
                state.camera.pan(f64::from(d.x), f64::from(d.y), h);
            }
            Some(Drag3::Saddle {
                kernel,
                gesture,
                plane,
                offset,
            }) => {
                if let Some(hit) = projector
                    .ray(f64::from(pos.x), f64::from(pos.y))
                    .and_then(|r| r.onto_plane(plane.0, plane.1))
                {
                    let to = hit + *offset;
                    changed |= move_saddle(session, scene, *kernel, to, *gesture);
                }
            }
            Some(Drag3::Ring {
                kernel,
                gesture,
                grip,
                ..
            }) => {
                if let Some(hit) = projector
                    .ray(f64::from(pos.x), f64::from(pos.y))
                    .and_then(|r| r.onto_plane(grip.centre, grip.axis))
                {
                    // A refused turn keeps the last good state; the status line says why.
                    changed |= turn_saddle(session, scene, *kernel, grip.turned_to(hit), *gesture)
                        .unwrap_or(false);
                }
            }
            None => {}
        }
    }
    if response.drag_stopped() {
        match view.view3d.drag.take() {
            Some(Drag3::Saddle { .. } | Drag3::Ring { .. }) => session.end_gesture(),
            Some(Drag3::Orbit | Drag3::Pan) | None => {}
        }
    } else if response.clicked()
        && let Some(p) = response.interact_pointer_pos()
    {
        view.view3d.selected = handles::pick_saddle(&view.view3d.saddles, p)
            .or_else(|| handles::pick_ring(&view.view3d.rings, p).map(|(k, _)| k));
    }
    changed
}

/// What a press at `origin` starts: a ring, a saddle, or the camera.
fn press(
    view: &mut ViewState,
    scene: &Scene,
    projector: &Projector,
    origin: Pos2,
    secondary: bool,
) -> Drag3 {
    if secondary {
        return Drag3::Pan;
    }
    let ray = projector.ray(f64::from(origin.x), f64::from(origin.y));
    if let Some((kernel, axis)) = handles::pick_ring(&view.view3d.rings, origin)
        && let Some(p) = scene.saddles.get(kernel)
    {
        let a = p.orientation * [DVec3::X, DVec3::Y, DVec3::Z][axis];
        if let Some(hit) = ray.and_then(|r| r.onto_plane(p.position, a)) {
            return Drag3::Ring {
                kernel,
                axis,
                gesture: view.new_gesture(),
                grip: RingGrip::new(p.position, p.orientation, axis, hit),
            };
        }
    }
    if view.layers.smp_handles
        && let Some(kernel) = handles::pick_saddle(&view.view3d.saddles, origin)
        && let Some(p) = scene.saddles.get(kernel)
    {
        view.view3d.selected = Some(kernel);
        let plane = handles::drag_plane(projector, p.position, scene.planar);
        let offset = ray
            .and_then(|r| r.onto_plane(plane.0, plane.1))
            .map_or(DVec3::ZERO, |hit| p.position - hit);
        return Drag3::Saddle {
            kernel,
            gesture: view.new_gesture(),
            plane,
            offset,
        };
    }
    Drag3::Orbit
}

/// Moves SMP saddle `kernel` to `to` (one step of `gesture`): in a planar document its weight
/// (the path's plane), in a pose document its keyframe (the orientation stays). A refused move
/// (the status line says why) keeps the last good state. Returns whether the document changed.
pub fn move_saddle(
    session: &mut Session,
    scene: &Scene,
    kernel: usize,
    to: DVec3,
    gesture: GestureId,
) -> bool {
    if !to.is_finite() {
        return false;
    }
    let before = session.revision();
    let command = if scene.planar {
        Command::SetHandle {
            model: ModelKind::Smp,
            kernel,
            point: [to.x, to.y],
        }
    } else {
        let Some(p) = scene.saddles.get(kernel) else {
            return false;
        };
        Command::SetSaddlePose {
            kernel,
            pose: saddlepath::pose::Pose {
                position: to,
                orientation: p.orientation,
            },
        }
    };
    session.apply(command, Some(gesture)).ok();
    session.revision() != before
}

/// Turns SMP saddle `kernel` of a pose document to `orientation` (one step of `gesture`; its
/// position stays); returns whether the document changed.
///
/// # Errors
/// A planar document has no orientations; or the edit was refused (the status line says why).
pub fn turn_saddle(
    session: &mut Session,
    scene: &Scene,
    kernel: usize,
    orientation: DQuat,
    gesture: GestureId,
) -> AppResult<bool> {
    if scene.planar {
        return Err(AppError::Invalid(
            "a planar document's saddles have no orientation: import a pose file first".into(),
        ));
    }
    let p = scene.saddles.get(kernel).ok_or_else(|| {
        AppError::Invalid(format!(
            "saddle {kernel} is out of range: K = {} (0-based)",
            scene.saddles.len()
        ))
    })?;
    let before = session.revision();
    let command = Command::SetSaddlePose {
        kernel,
        pose: saddlepath::pose::Pose {
            position: p.position,
            orientation: orientation.normalize(),
        },
    };
    session.apply(command, Some(gesture))?;
    Ok(session.revision() != before)
}
