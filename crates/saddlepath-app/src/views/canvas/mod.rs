//! The task-space canvas: the desired path, both rollouts coloured by their dominant kernel, and
//! draggable weight handles (numbered), the goal, and freehand drawing.
//!
//! Handles are stored in model space (the document's weights) and mapped to the screen every
//! frame through [`ScreenFromModel`], like egui's `paint_bezier` demo. Input is handled before
//! painting, so a drag's update shows in the same frame.

use egui::{Align2, Color32, FontId, Pos2, Rect, Sense, Shape, Stroke, StrokeKind, Ui, Vec2, pos2};
use saddlepath::ModelKind;

use super::edge_markers::edge_markers;
use super::transform::{ModelRect, ScreenFromModel};
use super::{HandleOnScreen, PATH_COLOUR, Tool, ViewState, kernel_colour, model_name};
use crate::command::{Command, GestureId};
use crate::session::Session;
use crate::stroke;

mod paint;
use paint::*;

/// Pointer distance (points) within which a handle is grabbed with a mouse.
pub const GRAB_RADIUS: f32 = 12.0;
/// Finger distance (points) within which a handle is grabbed by touch: a fingertip covers
/// about 9 mm, some 35 points, and hides the handle under it.
pub const TOUCH_GRAB_RADIUS: f32 = 24.0;
/// The shortest accepted stroke, in screen points.
pub const MIN_STROKE_POINTS_LENGTH: f32 = 8.0;

/// The canvas's own state: view, drag in progress, and where the handles were drawn.
#[derive(Debug, Clone, Default)]
pub struct CanvasState {
    /// The visible task-space rectangle (refit when the path or parameters change).
    pub view: Option<ModelRect>,
    /// The path and `K` the view was fitted to (a new path or K refits; a goal move or a
    /// weight edit does not, so the view never jumps under the pointer).
    pub fitted_to: Option<(Vec<f64>, usize)>,
    /// The drag in progress.
    pub drag: Option<Drag>,
    /// Handles drawn this frame, in drawing order (topmost last).
    pub handles: Vec<HandleOnScreen>,
    /// Where the goal was drawn this frame (press there to drag it).
    pub goal: Option<Pos2>,
    /// Where the branch's end was drawn this frame, inside the canvas (press there to drag it).
    pub branch_end: Option<Pos2>,
    /// The canvas rectangle this frame.
    pub rect: Option<Rect>,
    /// Set to refit on the next frame.
    pub refit: bool,
    /// Set to fit the DMP weights too on the next frame.
    pub fit_all: bool,
    /// Where the legend was drawn; it stays there while a drag is in progress, so it does not
    /// jump away from a handle dragged towards it.
    pub legend: Option<Rect>,
    /// Whether the last pointer input was a touch (handles are grabbed from further away).
    pub touch: bool,
    /// The handle whose values are shown (a tap on a handle: the touch form of its tooltip).
    pub info: Option<(ModelKind, usize)>,
    /// Whether the press in progress has moved beyond [`TAP_DISTANCE`] (a drag, not a tap).
    pub press_moved: bool,
    /// The fingers down, for a two-finger pan and pinch.
    pub pinch: Pinch,
}

/// What a drag on the canvas is doing.
#[derive(Debug, Clone, PartialEq)]
pub enum Drag {
    /// Moving a weight handle; `offset` is handle − pointer at the press, in model units.
    Handle {
        /// Which model.
        model: ModelKind,
        /// Which kernel.
        kernel: usize,
        /// The gesture's id (one undo step).
        gesture: GestureId,
        /// Handle minus pointer, model units.
        offset: [f64; 2],
    },
    /// Moving the goal.
    Goal {
        /// The gesture's id.
        gesture: GestureId,
        /// Goal minus pointer, model units.
        offset: [f64; 2],
    },
    /// Moving the branch's end (the second route's own goal), the stroke bent to follow.
    BranchEnd {
        /// The gesture's id (one undo step).
        gesture: GestureId,
        /// The branch as it was at the press.
        from: crate::routes::Branch,
        /// The end minus the pointer at the press, model units.
        offset: [f64; 2],
    },
    /// Panning the view.
    Pan,
    /// Drawing a stroke (model-space samples).
    Stroke(Vec<[f64; 2]>),
    /// Two fingers on the canvas: they pan and zoom the view (never the document) until every
    /// finger is lifted.
    Pinch,
}

/// How far (points) a press may move and still count as a tap, not a drag.
pub const TAP_DISTANCE: f32 = 6.0;

/// The grab radius for the current pointer: larger under a finger.
#[must_use]
pub fn grab_radius(view: &ViewState) -> f32 {
    if view.canvas.touch {
        TOUCH_GRAB_RADIUS
    } else {
        GRAB_RADIUS
    }
}

/// Notes whether the pointer is a finger: a `Touch` event (eframe sends one beside every
/// pointer event it makes from a finger) says yes; a pointer that moves with no button down and
/// no finger on the screen (a mouse hovering: a finger never hovers) says no. A press alone says
/// neither: the browser's `pointerdown` reaches egui as a press of its own, a frame before the
/// finger's `touchstart`. The fingers on the screen are followed for a two-finger pan and pinch
/// ([`Pinch`]).
pub fn note_touch(ui: &Ui, view: &mut ViewState) {
    let (events, down) = ui.input(|i| (i.events.clone(), i.pointer.any_down() || i.any_touches()));
    let touch = events
        .iter()
        .any(|e| matches!(e, egui::Event::Touch { .. }));
    let hover = events
        .iter()
        .any(|e| matches!(e, egui::Event::PointerMoved(_)));
    if touch {
        view.canvas.touch = true;
    } else if hover && !down {
        view.canvas.touch = false;
    }
    view.canvas.pinch.follow(&events);
}

/// The fingers on the screen, in the order they came down, and where the first two were when
/// the second came down: a pinch is measured from there, so no move is lost when one frame
/// delivers a finger's arrival and its first moves together.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Pinch {
    /// Each finger down: its id and where it is now.
    pub fingers: Vec<(u64, Pos2)>,
    /// Where the first two fingers were when the second came down, and the view then (taken
    /// by the canvas on the frame the pinch begins).
    pub start: Option<([Pos2; 2], Option<ModelRect>)>,
}

impl Pinch {
    /// Follows this frame's touch events, in order.
    pub fn follow(&mut self, events: &[egui::Event]) {
        for e in events {
            let egui::Event::Touch { id, phase, pos, .. } = e else {
                continue;
            };
            let id = id.0;
            match phase {
                egui::TouchPhase::Start | egui::TouchPhase::Move => {
                    match self.fingers.iter_mut().find(|(f, _)| *f == id) {
                        Some(finger) => finger.1 = *pos,
                        None => self.fingers.push((id, *pos)),
                    }
                    if self.start.is_none() && self.fingers.len() >= 2 {
                        self.start = Some(([self.fingers[0].1, self.fingers[1].1], None));
                    }
                }
                egui::TouchPhase::End | egui::TouchPhase::Cancel => {
                    self.fingers.retain(|(f, _)| *f != id);
                    if self.fingers.len() < 2 {
                        self.start = None;
                    }
                }
            }
        }
    }

    /// While two fingers are down: their centre now, how far it moved since the pinch began,
    /// and the zoom since then (their distance now over their distance then).
    #[must_use]
    pub fn gesture(&self) -> Option<(Pos2, Vec2, f64)> {
        let ([a0, b0], _) = self.start?;
        let (a, b) = (self.fingers.first()?.1, self.fingers.get(1)?.1);
        let (c0, c) = (a0.lerp(b0, 0.5), a.lerp(b, 0.5));
        let (d0, d) = (a0.distance(b0), a.distance(b));
        let zoom = if d0 > 1.0 { f64::from(d / d0) } else { 1.0 };
        Some((c, c - c0, zoom))
    }
}

/// Draws the canvas and applies what the pointer does to it.
pub fn canvas_ui(ui: &mut Ui, session: &mut Session, view: &mut ViewState) {
    let size = ui.available_size().max(Vec2::splat(100.0));
    // Drag only, no click: a press is the drag's start at once (a handle follows the first
    // move), and egui's press-and-hold on a clickable widget (a touch screen's right click)
    // cannot end a drag that waited still for a moment. A tap is a drag that did not move.
    let (response, painter) = ui.allocate_painter(size, Sense::drag());
    let rect = response.rect;
    view.canvas.rect = Some(rect);
    painter.rect_filled(rect, 4.0, Color32::from_rgb(252, 252, 250));

    let doc = session.document();
    let fitted = view.canvas.fitted_to.as_ref().is_some_and(|(path, k)| {
        *k == doc.params.kernels() && path.as_slice() == doc.trajectory.as_flat()
    });
    if view.canvas.view.is_none() || view.canvas.refit || (!fitted && view.canvas.drag.is_none()) {
        view.canvas.view = Some(fit(session, false));
        view.canvas.fitted_to = Some((doc.trajectory.as_flat().to_vec(), doc.params.kernels()));
        view.canvas.refit = false;
    }
    if view.canvas.fit_all {
        view.canvas.view = Some(fit(session, true));
        view.canvas.fit_all = false;
    }
    let Some(mut model_rect) = view.canvas.view else {
        return;
    };
    let mut t = ScreenFromModel::new(model_rect, rect.shrink(8.0));

    // Two fingers: pan and pinch-zoom the view, measured from where the pinch began.
    if let Some((centre, moved, zoom)) = view.canvas.pinch.gesture()
        && rect.contains(centre - moved)
    {
        match view.canvas.drag.take() {
            // A one-finger edit in progress keeps what it did (one undo step) and ends.
            Some(Drag::Handle { .. } | Drag::Goal { .. } | Drag::BranchEnd { .. }) => {
                session.end_gesture();
            }
            Some(Drag::Stroke(_) | Drag::Pan | Drag::Pinch) | None => {}
        }
        view.canvas.drag = Some(Drag::Pinch);
        let from = match &mut view.canvas.pinch.start {
            Some((_, Some(from))) => *from,
            Some((_, from)) => *from.insert(model_rect),
            None => model_rect,
        };
        let t0 = ScreenFromModel::new(from, rect.shrink(8.0));
        model_rect = zoomed(&t0, centre, moved, zoom);
        view.canvas.view = Some(model_rect);
        t = ScreenFromModel::new(model_rect, rect.shrink(8.0));
    } else if response.hovered() && view.canvas.drag != Some(Drag::Pinch) {
        // Zoom around the pointer.
        let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
        let factor = f64::from(zoom) * (f64::from(scroll) / 400.0).exp();
        if (factor - 1.0).abs() > 1e-6
            && let Some(p) = response.hover_pos()
        {
            model_rect = zoomed(&t, p, Vec2::ZERO, factor);
            view.canvas.view = Some(model_rect);
            t = ScreenFromModel::new(model_rect, rect.shrink(8.0));
        }
    }

    let handles = handle_positions(session, view, &t);
    handle_input(ui, &response, session, view, &t, &handles);
    super::branch::canvas_input(&response, session, view, &t);
    // The view may have moved (pan) and the document changed: map again before painting.
    if let Some(m) = view.canvas.view {
        t = ScreenFromModel::new(m, rect.shrink(8.0));
    }
    let handles = handle_positions(session, view, &t);

    let painter = painter.with_clip_rect(rect);
    paint_grid(&painter, &t);
    // Under the scene, so it never hides a handle; in the corner that covers the least.
    let kept = view
        .canvas
        .legend
        .filter(|legend| view.canvas.drag.is_some() && rect.contains_rect(*legend));
    let legend = kept.unwrap_or_else(|| {
        let occupied: Vec<(Pos2, f32)> = handles
            .iter()
            .map(|h| (h.pos, HANDLE_WEIGHT))
            .chain(
                session
                    .document()
                    .trajectory
                    .points()
                    .map(|p| (t.screen([p[0], p[1]]), 1.0)),
            )
            .collect();
        legend_box(rect, &occupied)
    });
    view.canvas.legend = Some(legend);
    paint_legend(&painter, legend, view);
    paint_scene(&painter, session, view, &t);
    if view.layers.smp {
        super::branch::paint(&painter, session, view, &t);
    }
    let hovered = hovered_handle(&response, &handles, view);
    paint_handles(&painter, session, view, &handles, hovered);
    paint_now(&painter, session, view, &t, &handles);
    view.canvas.goal = Some(paint_goal(&painter, session, &t));
    view.canvas.branch_end = session
        .document()
        .routes
        .as_ref()
        .and_then(crate::routes::Branch::end)
        .filter(|_| view.layers.smp && session.derived().routes.is_some())
        .map(|end| t.screen(end))
        .filter(|p| rect.contains(*p));
    if let Some(Drag::Stroke(samples)) = &view.canvas.drag {
        let pts: Vec<Pos2> = samples.iter().map(|p| t.screen(*p)).collect();
        painter.add(Shape::line(
            pts,
            Stroke::new(2.5, Color32::from_rgb(120, 40, 160)),
        ));
    }
    paint_offscreen(&painter, session, rect, &handles);
    view.canvas.handles = handles
        .into_iter()
        .filter(|h| rect.contains(h.pos))
        .collect();

    info_ui(ui, session, view, rect);
    if let Some(h) = hovered {
        if view.canvas.drag.is_none() {
            let idle = !super::ever_active(session, view)
                .get(h.kernel)
                .copied()
                .unwrap_or(true);
            response.on_hover_ui_at_pointer(|ui| handle_tooltip(ui, session, h, idle));
        }
    } else if view.tool == Tool::Draw {
        response.on_hover_cursor(egui::CursorIcon::Crosshair);
    }
}

/// The view after the fingers' centre moved by `moved` to `centre` and the view was zoomed by
/// `factor` around it: what was under the centre stays under it, `factor` times larger (the
/// scroll wheel's zoom is the same with nothing moved).
#[must_use]
pub fn zoomed(t: &ScreenFromModel, centre: Pos2, moved: Vec2, factor: f64) -> ModelRect {
    let factor = if factor.is_finite() && factor > 0.0 {
        factor
    } else {
        1.0
    };
    let anchor = t.model(centre - moved);
    let here = t.model(centre);
    let visible = t.visible();
    let map = |v: f64, d: usize| anchor[d] + (v - here[d]) / factor;
    ModelRect {
        min: [map(visible.min[0], 0), map(visible.min[1], 1)],
        max: [map(visible.max[0], 0), map(visible.max[1], 1)],
    }
}

/// How far beyond the path's own box (in multiples of its size) an SMP saddle or the SMP rollout
/// still widens the fitted view; anything further is shown at the edge instead, so one far-off
/// weight never shrinks the path to a dot.
pub const FIT_REACH: f64 = 0.5;

/// The view that shows the path and the goal, with the SMP handles and the SMP rollout as far as
/// they stay within [`FIT_REACH`] of the path (all of them, DMP weights too, with `with_all`).
fn fit(session: &Session, with_all: bool) -> ModelRect {
    let doc = session.document();
    let k = doc.params.kernels();
    let smp = session.derived().smp.linear.rollout();
    let stride = super::plot_stride(smp.steps(), 200);
    let path: Vec<[f64; 2]> = doc
        .trajectory
        .points()
        .map(|p| [p[0], p[1]])
        .chain([doc.goal()])
        // A branch's stroke, with its end (the second route's goal, dragged like the goal).
        .chain(doc.routes.iter().flat_map(|b| b.points.iter().copied()))
        .collect();
    let fallback = ModelRect {
        min: [-1.0, -1.0],
        max: [1.0, 1.0],
    };
    let base = ModelRect::around(path.iter().copied(), 0.0).unwrap_or(fallback);
    let reach = FIT_REACH * (base.max[0] - base.min[0]).max(base.max[1] - base.min[1]);
    let near = |p: &[f64; 2]| {
        with_all
            || (p[0] >= base.min[0] - reach
                && p[0] <= base.max[0] + reach
                && p[1] >= base.min[1] - reach
                && p[1] <= base.max[1] + reach)
    };
    let points = path
        .iter()
        .copied()
        .chain((0..k).map(|i| doc.handle(ModelKind::Smp, i)).filter(near))
        .chain((0..if with_all { k } else { 0 }).map(|i| doc.handle(ModelKind::Dmp, i)))
        .chain(
            (0..=smp.steps())
                .step_by(stride)
                .map(|s| [smp.position(0)[s], smp.position(1)[s]])
                .filter(near),
        );
    ModelRect::around(points, 0.08).unwrap_or(fallback)
}

fn handle_positions(
    session: &Session,
    view: &ViewState,
    t: &ScreenFromModel,
) -> Vec<HandleOnScreen> {
    let doc = session.document();
    let mut out = Vec::new();
    for (kind, shown) in [
        (ModelKind::Dmp, view.layers.dmp_handles),
        (ModelKind::Smp, view.layers.smp_handles),
    ] {
        if !shown {
            continue;
        }
        for kernel in 0..doc.params.kernels() {
            out.push(HandleOnScreen {
                model: kind,
                kernel,
                pos: t.screen(doc.handle(kind, kernel)),
            });
        }
    }
    out
}

fn nearest_handle(handles: &[HandleOnScreen], pos: Pos2, radius: f32) -> Option<HandleOnScreen> {
    // The nearest within reach; on a tie the topmost (drawn last: SMP handles above DMP ones).
    handles
        .iter()
        .rev()
        .filter(|h| h.pos.distance(pos) <= radius)
        .min_by(|a, b| a.pos.distance(pos).total_cmp(&b.pos.distance(pos)))
        .copied()
}

fn hovered_handle(
    response: &egui::Response,
    handles: &[HandleOnScreen],
    view: &ViewState,
) -> Option<HandleOnScreen> {
    if let Some(Drag::Handle { model, kernel, .. }) = &view.canvas.drag {
        return handles
            .iter()
            .find(|h| h.model == *model && h.kernel == *kernel)
            .copied();
    }
    if view.tool == Tool::Draw || view.canvas.touch {
        // A finger does not hover: a tap shows a handle's values instead.
        return None;
    }
    response
        .hover_pos()
        .and_then(|p| nearest_handle(handles, p, GRAB_RADIUS))
}

fn near_goal(session: &Session, t: &ScreenFromModel, pos: Pos2, radius: f32) -> bool {
    t.screen(session.document().goal()).distance(pos) <= radius
}

/// What the press at `origin` grabs: a handle, else the goal, else the view (or, drawing, a new
/// stroke). Hit-tested at the press itself, against the handles drawn this frame: not where
/// the pointer is once it has moved, and never through a hover that a finger does not have.
fn grab(
    session: &Session,
    view: &mut ViewState,
    t: &ScreenFromModel,
    handles: &[HandleOnScreen],
    origin: Pos2,
) -> Drag {
    let pointer = t.model(origin);
    let radius = grab_radius(view);
    if view.tool == Tool::Draw {
        Drag::Stroke(vec![pointer])
    } else if let Some(h) = nearest_handle(handles, origin, radius) {
        let p = session.document().handle(h.model, h.kernel);
        Drag::Handle {
            model: h.model,
            kernel: h.kernel,
            gesture: view.new_gesture(),
            offset: [p[0] - pointer[0], p[1] - pointer[1]],
        }
    } else if near_goal(session, t, origin, radius) {
        let g = session.document().goal();
        Drag::Goal {
            gesture: view.new_gesture(),
            offset: [g[0] - pointer[0], g[1] - pointer[1]],
        }
    } else if let Some((from, end)) =
        super::branch::end_near(session, t, origin, radius).filter(|_| view.layers.smp)
    {
        Drag::BranchEnd {
            gesture: view.new_gesture(),
            from,
            offset: [end[0] - pointer[0], end[1] - pointer[1]],
        }
    } else {
        Drag::Pan
    }
}

fn handle_input(
    ui: &Ui,
    response: &egui::Response,
    session: &mut Session,
    view: &mut ViewState,
    t: &ScreenFromModel,
    handles: &[HandleOnScreen],
) {
    let origin = ui.input(|i| i.pointer.press_origin());
    if response.drag_started()
        && view.canvas.drag != Some(Drag::Pinch)
        && let Some(origin) = origin.or_else(|| response.interact_pointer_pos())
    {
        view.canvas.drag = Some(grab(session, view, t, handles, origin));
        view.canvas.press_moved = false;
    }
    // Moved beyond a tap since the press: a handle or the goal follows only then, so a tap is
    // no edit.
    if let (Some(o), Some(p)) = (origin, response.interact_pointer_pos())
        && o.distance(p) > TAP_DISTANCE
    {
        view.canvas.press_moved = true;
    }
    let moved = view.canvas.press_moved;
    if response.dragged()
        && let Some(pos) = response.interact_pointer_pos()
    {
        let pointer = t.model(pos);
        match &mut view.canvas.drag {
            Some(Drag::Handle {
                model,
                kernel,
                gesture,
                offset,
            }) if moved => {
                let point = [pointer[0] + offset[0], pointer[1] + offset[1]];
                let command = Command::SetHandle {
                    model: *model,
                    kernel: *kernel,
                    point,
                };
                // A refused move (it would diverge) keeps the last good state; the status
                // line says why.
                session.apply(command, Some(*gesture)).ok();
            }
            Some(Drag::Goal { gesture, offset }) if moved => {
                let goal = [pointer[0] + offset[0], pointer[1] + offset[1]];
                session.apply(Command::SetGoal(goal), Some(*gesture)).ok();
            }
            Some(Drag::BranchEnd {
                gesture,
                from,
                offset,
            }) if moved => {
                let end = from.end().unwrap_or(pointer);
                let delta = [
                    pointer[0] + offset[0] - end[0],
                    pointer[1] + offset[1] - end[1],
                ];
                // A refused end (the routes cannot be learned) keeps the last good one.
                let command = Command::SetBranch(from.with_end_moved(delta));
                session.apply(command, Some(*gesture)).ok();
            }
            Some(Drag::Pan) => {
                let delta = response.drag_delta();
                if let Some(m) = view.canvas.view.as_mut() {
                    let dx = f64::from(delta.x) / t.scale;
                    let dy = f64::from(delta.y) / t.scale;
                    m.min = [m.min[0] - dx, m.min[1] + dy];
                    m.max = [m.max[0] - dx, m.max[1] + dy];
                }
            }
            Some(Drag::Stroke(samples)) if samples.len() < 50_000 => samples.push(pointer),
            Some(
                Drag::Handle { .. }
                | Drag::Goal { .. }
                | Drag::BranchEnd { .. }
                | Drag::Stroke(_)
                | Drag::Pinch,
            )
            | None => {}
        }
    }
    if response.drag_stopped() {
        let tap = !moved;
        match view.canvas.drag.take() {
            Some(Drag::Handle { model, kernel, .. }) if tap => {
                // A tap on a handle shows (or hides) its values: the touch form of the tooltip.
                session.end_gesture();
                view.canvas.info = if view.canvas.info == Some((model, kernel)) {
                    None
                } else {
                    Some((model, kernel))
                };
            }
            Some(Drag::Handle { .. } | Drag::Goal { .. } | Drag::BranchEnd { .. }) => {
                session.end_gesture();
            }
            Some(Drag::Stroke(samples)) => {
                // A tap with no movement is refused by the resampling: the status line says why.
                finish_stroke(session, &samples, t);
            }
            Some(Drag::Pan) if tap => {
                // A tap off the handles: on a route it decides it, elsewhere it hides values.
                let on_route = response
                    .interact_pointer_pos()
                    .or_else(|| ui.input(|i| i.pointer.latest_pos()))
                    .is_some_and(|pos| super::branch::tap(session, view, pos, t));
                if !on_route {
                    view.canvas.info = None;
                }
            }
            Some(Drag::Pan | Drag::Pinch) | None => {}
        }
    }
}

/// Resamples a finished stroke and makes it the path, or a branch when it starts on the path
/// (refused strokes leave the path as it was).
pub fn finish_stroke(session: &mut Session, samples: &[[f64; 2]], t: &ScreenFromModel) {
    let count = session.document().params.stroke_points;
    let min_length = f64::from(MIN_STROKE_POINTS_LENGTH) / t.scale;
    let result = stroke::resample(samples, count, min_length);
    if let Some(points) = session.report(result) {
        // A stroke that starts on the path is a branch.
        let command = super::branch::stroke_command(session, samples.first().copied(), points, t);
        session.apply(command, None).ok();
    }
}

/// The values of the handle a tap chose, beside it (the touch form of the hover tooltip), until
/// another tap.
fn info_ui(ui: &Ui, session: &Session, view: &mut ViewState, canvas: Rect) {
    let Some((model, kernel)) = view.canvas.info else {
        return;
    };
    let Some(h) = view
        .canvas
        .handles
        .iter()
        .find(|h| h.model == model && h.kernel == kernel)
        .copied()
    else {
        view.canvas.info = None;
        return;
    };
    let idle = !super::ever_active(session, view)
        .get(kernel)
        .copied()
        .unwrap_or(true);
    // Beside the handle, on the side with more room, so the finger does not cover it.
    let right = h.pos.x < canvas.center().x;
    let (pivot, at) = if right {
        (Align2::LEFT_TOP, h.pos + Vec2::new(TOUCH_GRAB_RADIUS, 8.0))
    } else {
        (
            Align2::RIGHT_TOP,
            h.pos + Vec2::new(-TOUCH_GRAB_RADIUS, 8.0),
        )
    };
    egui::Area::new(egui::Id::unique("handle_info"))
        .order(egui::Order::Foreground)
        .pivot(pivot)
        .fixed_pos(at)
        .constrain_to(canvas)
        .interactable(false)
        .show(ui.ctx(), |ui| {
            egui::Frame::popup(ui.style()).show(ui, |ui| {
                ui.set_max_width((canvas.width() - 24.0).min(360.0));
                handle_tooltip(ui, session, h, idle);
                ui.weak("Tap the handle again to hide this.");
            });
        });
}

fn handle_tooltip(ui: &mut Ui, session: &Session, h: HandleOnScreen, idle: bool) {
    let doc = session.document();
    let p = doc.handle(h.model, h.kernel);
    let w = doc.weights(h.model);
    let (wx, wy) = (w.get(0, h.kernel), w.get(1, h.kernel));
    let i = h.kernel + 1;
    ui.strong(format!("{} weight {i}", model_name(h.model)));
    ui.label(format!("w_{i} = ({wx:.3}, {wy:.3})"));
    ui.label(format!(
        "p_{i} = g + w_{i} / (α_y·β_y) = ({:.3}, {:.3})",
        p[0], p[1]
    ));
    match h.model {
        ModelKind::Smp if idle => {
            ui.label(format!(
                "Saddle {i} is never active in this movement: its activation never becomes the largest,\nso its weight barely moves the SMP (hollow). Fit the saddles to the duration to give it time."
            ))
        }
        ModelKind::Smp => ui.label(format!(
            "While saddle {i} is active (a_{i} ≈ 1) the system settles at p_{i}.\nDrag to move it: the SMP rollout follows at once."
        )),
        ModelKind::Dmp => ui.label(format!(
            "A DMP weight is not a place: kernel {i} is scaled by the decaying phase x,\nso its weight sits far from the path (Fig. 6). Drag to change it."
        )),
    };
}
