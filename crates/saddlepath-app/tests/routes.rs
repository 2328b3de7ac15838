//! egui_kittest drives a branch: draw it from the path with the mouse, decide with keys and
//! clicks, a late decision refused, undo and removal.

#![cfg(not(target_arch = "wasm32"))]

use egui::{Pos2, Vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use saddlepath::ModelKind;
use saddlepath_app::SaddlepathApp;
use saddlepath_app::session::{Session, Status};
use saddlepath_app::views::canvas::GRAB_RADIUS;
use saddlepath_app::views::transform::ScreenFromModel;

fn harness() -> Harness<'static, SaddlepathApp> {
    let app = SaddlepathApp::with_session(Session::with_default_document().expect("default"));
    let mut h = Harness::builder()
        .with_size(Vec2::new(1280.0, 800.0))
        .build_ui_state(|ui, app: &mut SaddlepathApp| app.show(ui), app);
    h.run();
    h
}

fn transform(h: &Harness<'_, SaddlepathApp>) -> ScreenFromModel {
    let view = &h.state().view().canvas;
    ScreenFromModel::new(
        view.view.expect("fitted"),
        view.rect.expect("drawn").shrink(8.0),
    )
}

fn drag(h: &mut Harness<'_, SaddlepathApp>, from: Pos2, by: Vec2, moves: usize) {
    h.hover_at(from);
    h.run();
    h.drag_at(from);
    h.run();
    for i in 1..=moves {
        h.hover_at(from + by * (i as f32 / moves as f32));
        h.run();
    }
    h.drop_at(from + by);
    h.run();
}

/// Draws a stroke from the circle's middle point outwards (away from the centre).
fn draw_branch(h: &mut Harness<'_, SaddlepathApp>) -> usize {
    h.get_by_label("Draw").click();
    h.run();
    let t = transform(h);
    let path = &h.state().session().document().trajectory;
    let at = path.len() / 2;
    let p = path.point(at);
    let start = t.screen([p[0], p[1]]);
    let centre = t.screen([0.0, 0.0]);
    let out = (start - centre).normalized() * 150.0;
    drag(h, start + Vec2::new(2.0, 1.0), out, 25);
    at
}

/// A press and a release without moving.
fn click(h: &mut Harness<'_, SaddlepathApp>, p: Pos2) {
    h.drag_at(p);
    h.run();
    h.drop_at(p);
    h.run();
}

fn taken(h: &Harness<'_, SaddlepathApp>) -> Option<usize> {
    let app = h.state();
    saddlepath_app::views::branch::shown_run(app.session(), app.view()).and_then(|r| r.taken)
}

fn is_error(h: &Harness<'_, SaddlepathApp>) -> bool {
    matches!(h.state().session().status(), Status::Error(_))
}

#[test]
fn a_stroke_from_the_path_is_a_branch_and_undo_redo_take_it_back_and_forth() {
    let mut h = harness();
    let before = h.state().session().document().clone();
    let at = draw_branch(&mut h);
    let doc = h.state().session().document().clone();
    assert_eq!(doc.trajectory, before.trajectory, "the path stays");
    let branch = doc.routes.as_ref().expect("a branch");
    assert!(
        branch.at.abs_diff(at) <= 1,
        "from point {at}: {}",
        branch.at
    );
    let routes = h
        .state()
        .session()
        .derived()
        .routes
        .as_ref()
        .expect("learned");
    assert_eq!(routes.runs[0].taken, Some(0));
    assert_eq!(routes.runs[1].taken, Some(1));
    assert_eq!(taken(&h), Some(0), "route 1 shown first");
    h.get_by_label("Remove branch");
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run();
    assert_eq!(h.state().session().document(), &before, "undone");
    assert!(h.state().session().derived().routes.is_none());
    assert!(h.query_by_label("Remove branch").is_none(), "no routes bar");
    h.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::Z,
    );
    h.run();
    assert_eq!(h.state().session().document(), &doc, "redone");
    assert!(h.state().session().derived().routes.is_some());
}

#[test]
fn a_stroke_off_the_path_draws_a_new_path_as_before() {
    let mut h = harness();
    h.get_by_label("Draw").click();
    h.run();
    let t = transform(&h);
    // From the circle's centre: far from every path point.
    let start = t.screen([0.0, 0.0]);
    drag(&mut h, start, Vec2::new(200.0, -120.0), 25);
    let doc = h.state().session().document();
    assert!(doc.routes.is_none(), "no branch");
    assert_eq!(doc.source, saddlepath_app::document::PathSource::Drawn);
    assert_eq!(doc.trajectory.len(), doc.params.stroke_points, "a new path");
}

#[test]
fn keys_decide_until_the_deadline_and_a_late_decision_is_refused() {
    let mut h = harness();
    draw_branch(&mut h);
    h.get_by_label("Edit").click();
    h.run();
    h.key_press(egui::Key::Num2);
    h.run();
    assert_eq!(taken(&h), Some(1), "key 2 at t = 0");
    assert!(!is_error(&h), "{:?}", h.state().session().status());
    let (deadline, dt) = {
        let r = h
            .state()
            .session()
            .derived()
            .routes
            .as_ref()
            .expect("routes");
        (r.deadline_step, r.dt_secs())
    };
    // Just before the deadline: key 1 still decides.
    h.state_mut().seek((deadline as f64 - 0.4) * dt);
    h.run();
    h.key_press(egui::Key::Num1);
    h.run();
    assert_eq!(taken(&h), Some(0), "key 1 before the deadline");
    // Past it: refused, the route stays, the status line says why.
    h.state_mut().seek((deadline as f64 + 2.0) * dt);
    h.run();
    let revision = h.state().session().revision();
    h.key_press(egui::Key::Num2);
    h.run();
    assert_eq!(taken(&h), Some(0), "too late: route 1 stays");
    assert!(is_error(&h), "refused on the status line");
    let Status::Error(text) = h.state().session().status() else {
        unreachable!()
    };
    assert!(text.contains("too late"), "{text}");
    assert_eq!(h.state().session().revision(), revision, "not an edit");
}

/// A point of route `r`'s run inside the canvas, well away from the other route and from every
/// handle (a press on a handle grabs the handle: a tap there shows its values).
fn point_on_route(h: &Harness<'_, SaddlepathApp>, r: usize) -> Pos2 {
    let t = transform(h);
    let doc = h.state().session().document();
    let handles: Vec<Pos2> = [ModelKind::Dmp, ModelKind::Smp]
        .into_iter()
        .flat_map(|kind| (0..doc.params.kernels()).map(move |k| (kind, k)))
        .map(|(kind, k)| t.screen(doc.handle(kind, k)))
        .collect();
    let rect = h.state().view().canvas.rect.expect("drawn").shrink(20.0);
    let routes = h
        .state()
        .session()
        .derived()
        .routes
        .as_ref()
        .expect("routes");
    let other: Vec<Pos2> = routes.runs[1 - r]
        .positions
        .iter()
        .map(|p| t.screen(*p))
        .collect();
    routes.runs[r]
        .positions
        .iter()
        .skip(routes.part_step)
        .map(|p| t.screen(*p))
        .find(|p| {
            rect.contains(*p)
                && handles.iter().all(|q| q.distance(*p) > GRAB_RADIUS + 4.0)
                && saddlepath_app::views::branch::distance_to(&other, *p)
                    > 3.0 * saddlepath_app::views::branch::PICK_RADIUS
        })
        .expect("a point of the route in sight")
}

#[test]
fn a_click_on_a_route_decides_it() {
    let mut h = harness();
    draw_branch(&mut h);
    h.get_by_label("Edit").click();
    h.run();
    let p = point_on_route(&h, 1);
    h.hover_at(p);
    h.run();
    click(&mut h, p);
    assert_eq!(taken(&h), Some(1), "{:?}", h.state().session().status());
    // The ghost is now route 1: a click on it takes it back.
    let q = point_on_route(&h, 0);
    h.hover_at(q);
    h.run();
    click(&mut h, q);
    assert_eq!(taken(&h), Some(0), "{:?}", h.state().session().status());
}

#[test]
fn let_state_decide_gives_the_branch_nearest_the_pointer_the_bias() {
    let mut h = harness();
    draw_branch(&mut h);
    h.get_by_label("Edit").click();
    h.run();
    h.get_by_label("let state decide").click();
    h.run();
    assert!(h.state().view().routes.by_state);
    let p = point_on_route(&h, 1);
    h.state_mut().play();
    h.hover_at(p);
    // Playing repaints every frame: step, do not wait to settle.
    h.run_steps(2);
    assert!(h.state().view().playback.playing);
    assert_eq!(taken(&h), Some(1), "the pointer near route 2 decides it");
    let q = point_on_route(&h, 0);
    h.hover_at(q);
    h.run_steps(2);
    assert_eq!(taken(&h), Some(0), "and near route 1, route 1");
    h.state_mut().pause();
    h.run();
}

#[test]
fn remove_branch_is_one_undoable_command() {
    let mut h = harness();
    draw_branch(&mut h);
    let with = h.state().session().document().clone();
    h.get_by_label("Remove branch").click();
    h.run();
    assert!(h.state().session().document().routes.is_none());
    assert_eq!(
        h.state().session().document().trajectory,
        with.trajectory,
        "the path stays"
    );
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run();
    assert_eq!(h.state().session().document(), &with, "undone");
}

#[test]
fn dragging_the_branchs_end_moves_route_2s_goal_live_and_undoes_in_one_step() {
    let mut h = harness();
    draw_branch(&mut h);
    h.get_by_label("Edit").click();
    // The view fits the branch too (its end was drawn off the path's view).
    h.state_mut().view_mut().canvas.refit = true;
    h.run();
    let with = h.state().session().document().clone();
    let branch = with.routes.clone().expect("a branch");
    let end = branch.end().expect("an end");
    let route_end = |h: &Harness<'_, SaddlepathApp>, r: usize| {
        let routes = h
            .state()
            .session()
            .derived()
            .routes
            .clone()
            .expect("learned");
        *routes.runs[r].positions.last().expect("a run")
    };
    let (first_before, second_before) = (route_end(&h, 0), route_end(&h, 1));
    let t = transform(&h);
    let by = Vec2::new(40.0, -30.0);
    drag(&mut h, t.screen(end), by, 10);
    let doc = h.state().session().document().clone();
    let moved = doc.routes.clone().expect("still a branch");
    // The end follows the pointer; the stroke still leaves the path where it did.
    let delta = [f64::from(by.x) / t.scale, -f64::from(by.y) / t.scale];
    let new_end = moved.end().expect("an end");
    for d in 0..2 {
        assert!(
            (new_end[d] - end[d] - delta[d]).abs() < 1e-6,
            "the end moved to {new_end:?} from {end:?}, asked {delta:?}"
        );
    }
    assert_eq!(moved.at, branch.at);
    assert_eq!(moved.points[0], branch.points[0]);
    assert_eq!(doc.trajectory, with.trajectory, "the path stays");
    // Route 2 arrives about `delta` further; route 1's end stays (its saddles are its own).
    let (first_after, second_after) = (route_end(&h, 0), route_end(&h, 1));
    for d in 0..2 {
        let shift = second_after[d] - second_before[d];
        assert!(
            (shift - delta[d]).abs() < 0.15 * delta[d].abs().max(0.05),
            "route 2's end moved {shift}, the branch's {}",
            delta[d]
        );
        assert!(
            (first_after[d] - first_before[d]).abs() < 0.02,
            "route 1's end moved: {first_before:?} to {first_after:?}"
        );
    }
    assert!(!is_error(&h), "{:?}", h.state().session().status());
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run();
    assert_eq!(h.state().session().document(), &with, "one undo step");
}
