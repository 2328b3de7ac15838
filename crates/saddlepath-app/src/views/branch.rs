//! A branch on the canvas (`crate::routes`): drawing one from the path, the route taken and the
//! route not taken (a ghost), picking a route with a click, a key or the pointer ("let state
//! decide"), and the branch's moments on the timeline.
//!
//! Deciding is view state, like the playback time: no undo step, nothing saved. Drawing and
//! removing a branch are commands (undoable).

use egui::{Align2, Color32, FontId, Key, Modifiers, Painter, Pos2, Rect, Shape, Stroke, Ui, pos2};

use super::ViewState;
use super::transform::ScreenFromModel;
use crate::command::Command;
use crate::error::{AppError, AppResult};
use crate::routes::{Branch, RouteRun, RoutesView, branch_point};
use crate::session::{Session, Status};

/// Pointer distance (points) from the path within which a stroke's start branches off it: a
/// handle's grab radius.
pub const BRANCH_RADIUS: f32 = super::canvas::GRAB_RADIUS;

/// Pointer distance (points) within which a click picks a route.
pub const PICK_RADIUS: f32 = 14.0;

/// The colour of the route taken.
pub const TAKEN_COLOUR: Color32 = Color32::from_rgb(120, 40, 160);
/// The colour of the route not taken (the ghost).
pub const GHOST_COLOUR: Color32 = Color32::from_rgba_premultiplied(110, 110, 110, 150);

/// The run on screen: the one decided during playback, or route 1 decided from the start.
#[must_use]
pub fn shown_run<'a>(session: &'a Session, view: &'a ViewState) -> Option<&'a RouteRun> {
    let derived = session.derived();
    let routes = derived.routes.as_ref()?;
    match &view.routes.run {
        Some(run) if view.routes.generation == derived.generation => Some(run),
        _ => Some(&routes.runs[0]),
    }
}

/// The command a finished stroke makes: a branch when it starts on the path (within
/// [`BRANCH_RADIUS`] of a point past the start, leaving room after it), otherwise a new path.
#[must_use]
pub fn stroke_command(
    session: &Session,
    raw_start: Option<[f64; 2]>,
    points: Vec<[f64; 2]>,
    t: &ScreenFromModel,
) -> Command {
    let doc = session.document();
    let radius = f64::from(BRANCH_RADIUS) / t.scale;
    match raw_start.and_then(|s| branch_point(&doc.trajectory, s, radius)) {
        Some(at) => {
            // The branch starts exactly at the path's point.
            let p = doc.trajectory.point(at);
            let mut points = points;
            if let Some(first) = points.first_mut() {
                *first = [p[0], p[1]];
            }
            Command::SetBranch(Branch { at, points })
        }
        None => Command::SetPath(points),
    }
}

/// The branch and its end, when the end is within `radius` (points) of `pos`: a press there
/// drags the second route's own goal.
#[must_use]
pub fn end_near(
    session: &Session,
    t: &ScreenFromModel,
    pos: Pos2,
    radius: f32,
) -> Option<(Branch, [f64; 2])> {
    session.derived().routes.as_ref()?;
    let branch = session.document().routes.clone()?;
    let end = branch.end()?;
    (t.screen(end).distance(pos) <= radius).then_some((branch, end))
}

/// Decides `route` (0 or 1) at the playback time, as a click on it, its key or the hook's
/// `decide`. A decision that can no longer change the route is refused; the status line says
/// why, and nothing changes.
///
/// # Errors
/// No branch, no such route, or too late.
pub fn decide(session: &mut Session, view: &mut ViewState, route: usize) -> AppResult<()> {
    let derived = session.derived();
    let Some(routes) = derived.routes.as_ref() else {
        let e = AppError::Invalid(
            "there is no branch to decide: draw a stroke that starts on the path".into(),
        );
        session.set_status(Status::Error(format!("Cannot decide: {e}")));
        return Err(e);
    };
    view.routes.sync(derived.generation, Some(routes));
    let system = &session.document().params.model.system;
    let sample = view.playback.sample(system.dt_secs, system.steps);
    match view.routes.decide(routes, route, sample) {
        Ok(()) => {
            let text = format!(
                "Route {} decided at t = {:.2} s: saddle {} gets the bias while saddle {} leads",
                route + 1,
                sample as f64 * routes.dt_secs(),
                routes.network.choice(route).map_or(0, |s| s + 1),
                routes.network.branch_saddle + 1,
            );
            session.set_status(Status::Info(text));
            Ok(())
        }
        Err(e) => {
            session.set_status(Status::Error(format!("Decision refused: {e}")));
            Err(e)
        }
    }
}

/// Keys 1 and 2 decide (while no text field has the keyboard).
pub fn shortcuts(ui: &Ui, session: &mut Session, view: &mut ViewState) {
    if session.derived().routes.is_none() || ui.ctx().egui_wants_keyboard_input() {
        return;
    }
    for (key, route) in [(Key::Num1, 0), (Key::Num2, 1)] {
        if ui.input_mut(|i| i.consume_key(Modifiers::NONE, key)) {
            // A refusal is on the status line.
            decide(session, view, route).ok();
        }
    }
}

/// The routes row above the canvas, when there is a branch: the route taken (click to decide),
/// "let state decide", and removing the branch.
pub fn routes_bar(ui: &mut Ui, session: &mut Session, view: &mut ViewState) {
    let Some(routes) = session.derived().routes.as_ref() else {
        return;
    };
    let taken = shown_run(session, view).and_then(|r| r.taken);
    let deadline_s = routes.deadline_step as f64 * routes.dt_secs();
    let mut clicked = None;
    let mut remove = false;
    ui.horizontal_wrapped(|ui| {
        ui.label("Route:");
        for r in 0..2 {
            let label = format!("{} ({})", r + 1, if r == 0 { "path" } else { "branch" });
            if ui
                .selectable_label(taken == Some(r), label)
                .on_hover_text(format!(
                    "Key {}: decide this route now (until t = {deadline_s:.2} s)",
                    r + 1
                ))
                .clicked()
            {
                clicked = Some(r);
            }
        }
        ui.checkbox(&mut view.routes.by_state, "let state decide")
            .on_hover_text(
                "During playback the branch nearest the pointer gets the bias: state-dependent \
                 feedback, live",
            );
        if ui.button("Remove branch").clicked() {
            remove = true;
        }
        ui.weak("the DMP learns the first route only");
    });
    if let Some(r) = clicked {
        decide(session, view, r).ok();
    }
    if remove {
        session.apply(Command::RemoveBranch, None).ok();
    }
}

/// The divergent part of a run on the screen: its points from the step the routes part.
fn divergent(run: &RouteRun, from: usize, t: &ScreenFromModel) -> Vec<Pos2> {
    run.positions
        .iter()
        .skip(from.saturating_sub(1))
        .map(|p| t.screen(*p))
        .collect()
}

/// The screen distance from `pos` to the polyline `pts`.
#[must_use]
pub fn distance_to(pts: &[Pos2], pos: Pos2) -> f32 {
    if pts.len() == 1 {
        return pts[0].distance(pos);
    }
    pts.windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            let ab = b - a;
            let len2 = ab.length_sq();
            let u = if len2 > 0.0 {
                ((pos - a).dot(ab) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (a + ab * u).distance(pos)
        })
        .fold(f32::INFINITY, f32::min)
}

/// The route whose divergent part is nearest `pos` on the screen, with its distance.
#[must_use]
pub fn nearest_route(routes: &RoutesView, pos: Pos2, t: &ScreenFromModel) -> Option<(usize, f32)> {
    (0..2)
        .map(|r| {
            let pts = divergent(&routes.runs[r], routes.part_step, t);
            (r, distance_to(&pts, pos))
        })
        .filter(|(_, d)| d.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// A tap (a press that did not move: a click or a finger's tap) at `pos` on the canvas in the
/// Edit tool, away from every handle: within [`PICK_RADIUS`] of a route it decides that route.
/// Returns whether it did.
pub fn tap(session: &mut Session, view: &mut ViewState, pos: Pos2, t: &ScreenFromModel) -> bool {
    if view.tool != super::Tool::Edit {
        return false;
    }
    let Some(routes) = session.derived().routes.as_ref() else {
        return false;
    };
    match nearest_route(routes, pos, t) {
        Some((route, d)) if d <= PICK_RADIUS => {
            decide(session, view, route).ok();
            true
        }
        _ => false,
    }
}

/// What the pointer does to the routes: in the Edit tool a click on a route decides it; with
/// "let state decide", while playing, the route nearest the pointer is decided as it changes.
pub fn canvas_input(
    response: &egui::Response,
    session: &mut Session,
    view: &mut ViewState,
    t: &ScreenFromModel,
) {
    let Some(routes) = session.derived().routes.as_ref() else {
        return;
    };
    if view.routes.by_state
        && view.playback.playing
        && let Some(pos) = response.hover_pos()
        && let Some((route, _)) = nearest_route(routes, pos, t)
    {
        let system = &session.document().params.model.system;
        let sample = view.playback.sample(system.dt_secs, system.steps);
        let taken = shown_run(session, view).and_then(|r| r.taken);
        if taken != Some(route) && sample <= routes.deadline_step {
            decide(session, view, route).ok();
        }
    }
}

/// The routes on the canvas: the route not taken as a ghost (dashed, grey), the route taken
/// (solid), the branch point, each route's end, the branch's own goal (a square to drag) and
/// the network's branch saddles (rings).
pub fn paint(painter: &Painter, session: &Session, view: &ViewState, t: &ScreenFromModel) {
    let Some(routes) = session.derived().routes.as_ref() else {
        return;
    };
    let Some(run) = shown_run(session, view) else {
        return;
    };
    let taken = run.taken.unwrap_or(0);
    let ghost = &routes.runs[1 - taken];
    let ghost_pts = divergent(ghost, routes.part_step, t);
    painter.extend(Shape::dashed_line(
        &ghost_pts,
        Stroke::new(2.0, GHOST_COLOUR),
        6.0,
        4.0,
    ));
    let pts: Vec<Pos2> = run.positions.iter().map(|p| t.screen(*p)).collect();
    painter.add(Shape::line(pts, Stroke::new(3.0, TAKEN_COLOUR)));
    // The branch's own saddles (the network's places p_i = g + w_i / (α_y β_y), eq. 5).
    let stiffness = session.document().params.stiffness();
    let g = routes.task.goal.clone();
    let k = session.document().params.kernels();
    for i in k..routes.weights.kernels() {
        let p = [
            g[0] + routes.weights.get(0, i) / stiffness,
            g[1] + routes.weights.get(1, i) / stiffness,
        ];
        painter.circle_stroke(t.screen(p), 5.0, Stroke::new(1.5, TAKEN_COLOUR));
    }
    let b = t.screen(routes.branch_point());
    painter.circle(b, 5.5, Color32::WHITE, Stroke::new(2.0, TAKEN_COLOUR));
    // The branch's end, its own goal: a square to drag, like the goal's.
    if let Some(end) = session.document().routes.as_ref().and_then(Branch::end) {
        let square = Rect::from_center_size(t.screen(end), egui::vec2(9.0, 9.0));
        painter.rect(
            square,
            1.0,
            Color32::WHITE,
            Stroke::new(2.0, TAKEN_COLOUR),
            egui::StrokeKind::Middle,
        );
    }
    for (r, run) in routes.runs.iter().enumerate() {
        if let Some(end) = run.positions.last() {
            let colour = if r == taken {
                TAKEN_COLOUR
            } else {
                Color32::from_gray(110)
            };
            painter.text(
                t.screen(*end) + egui::vec2(8.0, -8.0),
                Align2::LEFT_BOTTOM,
                format!("route {}", r + 1),
                FontId::proportional(12.0),
                colour,
            );
        }
    }
}

/// The branch's moments on the timeline strip `rect` (`duration_s` wide): where the branch
/// saddle starts to lead (the branch point), and the latest moment a decision still changes the
/// route (a red bar).
pub fn timeline_marks(painter: &Painter, rect: Rect, duration_s: f64, session: &Session) {
    let Some(routes) = session.derived().routes.as_ref() else {
        return;
    };
    let x_of = |step: usize| {
        let t = step as f64 * routes.dt_secs();
        rect.left() + (t / duration_s.max(1e-9)) as f32 * rect.width()
    };
    let b = x_of(routes.branch_step);
    painter.line_segment(
        [pos2(b, rect.top()), pos2(b, rect.bottom())],
        Stroke::new(2.0, TAKEN_COLOUR),
    );
    painter.text(
        pos2(b + 2.0, rect.top() + 1.0),
        Align2::LEFT_TOP,
        "branch",
        FontId::proportional(9.0),
        Color32::WHITE,
    );
    let d = x_of(routes.deadline_step);
    painter.line_segment(
        [pos2(d, rect.top() - 3.0), pos2(d, rect.bottom() + 3.0)],
        Stroke::new(2.5, Color32::from_rgb(200, 30, 30)),
    );
    painter.text(
        pos2(d + 2.0, rect.bottom() - 1.0),
        Align2::LEFT_BOTTOM,
        "decide by",
        FontId::proportional(9.0),
        Color32::WHITE,
    );
}

/// The test hook's `routes`: `null` without a branch, else the network (`saddles`, `edges`),
/// the `route` shown (its saddles), `taken` (1 or 2), the branch (`at`, `saddle`, 0-based) and
/// its moments in seconds (`branch_s`, `part_s`, `deadline_s`), and each route's end.
#[must_use]
pub fn state_json(session: &Session, view: &ViewState) -> serde_json::Value {
    let Some(routes) = session.derived().routes.as_ref() else {
        return serde_json::Value::Null;
    };
    let run = shown_run(session, view);
    let graph = routes.network.smp.graph.as_ref();
    let dt = routes.dt_secs();
    let at = session.document().routes.as_ref().map(|b| b.at);
    let sample = view.playback.sample(dt, routes.runs[0].dominant.len());
    let position = run.map(|r| r.position(sample));
    serde_json::json!({
        "saddles": routes.network.smp.kernels(),
        "edges": graph.map(|g| g.edges().to_vec()).unwrap_or_default(),
        "routes": routes.network.routes,
        "route": run.map(|r| r.saddles.clone()),
        "taken": run.and_then(|r| r.taken).map(|r| r + 1),
        "by_state": view.routes.by_state,
        "at": at,
        "saddle": routes.network.branch_saddle,
        "branch_s": routes.branch_step as f64 * dt,
        "part_s": routes.part_step as f64 * dt,
        "deadline_s": routes.deadline_step as f64 * dt,
        "ends": routes.runs.iter().map(|r| r.positions.last().copied()).collect::<Vec<_>>(),
        "position": position,
    })
}

/// A stroke given in task-space coordinates, finished as the Draw tool finishes one (the test
/// hook's `stroke`): a branch when it starts on the path, else a new path; the work is done
/// before it returns.
///
/// # Errors
/// Before the canvas was drawn, or when the stroke or its command is refused (the status line
/// says why; nothing changes).
pub fn stroke(session: &mut Session, view: &ViewState, samples: &[[f64; 2]]) -> AppResult<()> {
    let (Some(model), Some(rect)) = (view.canvas.view, view.canvas.rect) else {
        return Err(AppError::Invalid(
            "the canvas has not been drawn yet".into(),
        ));
    };
    let t = ScreenFromModel::new(model, rect.shrink(8.0));
    let count = session.document().params.stroke_points;
    let min_length = f64::from(super::canvas::MIN_STROKE_POINTS_LENGTH) / t.scale;
    let points = match crate::stroke::resample(samples, count, min_length) {
        Ok(points) => points,
        Err(e) => {
            session.set_status(Status::Error(e.to_string()));
            return Err(e);
        }
    };
    let command = stroke_command(session, samples.first().copied(), points, &t);
    session.apply(command, None)?;
    session.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::views::transform::ModelRect;

    #[test]
    fn the_distance_to_a_polyline_is_to_its_nearest_segment() {
        let pts = [pos2(0.0, 0.0), pos2(10.0, 0.0), pos2(10.0, 10.0)];
        assert_eq!(distance_to(&pts, pos2(5.0, 3.0)), 3.0, "above the first");
        assert_eq!(distance_to(&pts, pos2(12.0, 5.0)), 2.0, "beside the second");
        assert_eq!(distance_to(&pts, pos2(-3.0, -4.0)), 5.0, "past the start");
        assert_eq!(distance_to(&pts[..1], pos2(3.0, 4.0)), 5.0, "one point");
        assert!(distance_to(&[], pos2(0.0, 0.0)).is_infinite(), "none");
    }

    #[test]
    fn a_click_picks_the_route_whose_own_part_is_nearest() {
        let doc = crate::routes::tests::circle_with_branch();
        let derived = crate::rebuild::build(&doc).expect("builds");
        let routes = derived.routes.as_ref().expect("routes");
        let t = ScreenFromModel::new(
            ModelRect {
                min: [-2.0, -2.0],
                max: [2.0, 2.0],
            },
            Rect::from_min_max(pos2(0.0, 0.0), pos2(400.0, 400.0)),
        );
        for r in 0..2 {
            let end = t.screen(*routes.runs[r].positions.last().expect("a run"));
            let (picked, d) = nearest_route(routes, end, &t).expect("a route");
            assert_eq!(picked, r, "at route {}'s end", r + 1);
            assert!(d < 1e-3, "{d}");
        }
    }
}
