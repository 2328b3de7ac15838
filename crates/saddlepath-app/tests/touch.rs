//! Touch, as the browser delivers it (eframe's web runner): a press with no hover before it,
//! `PointerMoved` per finger move, and on release `PointerGone` after the button, with the
//! `Touch` events beside them. Drags of a saddle, the goal, a timeline boundary and the view,
//! one finger each; two fingers pan and pinch the view without editing the document.

#![cfg(not(target_arch = "wasm32"))]

use egui::{Event, Modifiers, PointerButton, Pos2, TouchDeviceId, TouchId, TouchPhase, Vec2};
use egui_kittest::Harness;
use saddlepath::ModelKind;
use saddlepath_app::SaddlepathApp;
use saddlepath_app::session::Session;
use saddlepath_app::views::transform::ScreenFromModel;

/// A harness of `size` points. Each `run` is up to four frames of a quarter second, so a finger
/// that rests on a handle between events rests there a second: longer than egui's press-and-hold
/// (0.8 s), which on a clickable widget turns the press into a click and cancels the drag.
fn harness(size: Vec2) -> Harness<'static, SaddlepathApp> {
    let app = SaddlepathApp::with_session(Session::with_default_document().expect("default"));
    let mut h = Harness::builder()
        .with_size(size)
        .build_ui_state(|ui, app: &mut SaddlepathApp| app.show(ui), app);
    h.run();
    h
}

fn touch(id: u64, phase: TouchPhase, pos: Pos2) -> Event {
    Event::Touch {
        device_id: TouchDeviceId(0),
        id: TouchId(id),
        phase,
        pos,
        force: None,
    }
}

/// One browser event's worth of egui events, delivered in one frame (as eframe does; the
/// harness's own `event` would give each its own frame).
fn frame(h: &mut Harness<'_, SaddlepathApp>, events: impl IntoIterator<Item = Event>) {
    h.input_mut().events.extend(events);
    h.run();
}

fn button(pos: Pos2, pressed: bool) -> Event {
    Event::PointerButton {
        pos,
        button: PointerButton::Primary,
        pressed,
        modifiers: Modifiers::NONE,
    }
}

fn finger_down(h: &mut Harness<'_, SaddlepathApp>, pos: Pos2) {
    frame(h, [button(pos, true), touch(1, TouchPhase::Start, pos)]);
}

fn finger_move(h: &mut Harness<'_, SaddlepathApp>, pos: Pos2) {
    frame(
        h,
        [Event::PointerMoved(pos), touch(1, TouchPhase::Move, pos)],
    );
}

fn finger_up(h: &mut Harness<'_, SaddlepathApp>, pos: Pos2) {
    frame(
        h,
        [
            button(pos, false),
            Event::PointerGone,
            touch(1, TouchPhase::End, pos),
        ],
    );
}

/// One finger from `from` by `by` in `moves` steps.
fn finger_drag(h: &mut Harness<'_, SaddlepathApp>, from: Pos2, by: Vec2, moves: usize) {
    finger_down(h, from);
    for i in 1..=moves {
        finger_move(h, from + by * (i as f32 / moves as f32));
    }
    finger_up(h, from + by);
}

fn smp_handle(h: &Harness<'_, SaddlepathApp>, kernel: usize) -> Pos2 {
    h.state()
        .view()
        .canvas
        .handles
        .iter()
        .find(|x| x.model == ModelKind::Smp && x.kernel == kernel)
        .map(|x| x.pos)
        .expect("the SMP handle is on the canvas")
}

fn two_fingers(h: &mut Harness<'_, SaddlepathApp>, a: [Pos2; 2], b: [Pos2; 2], moves: usize) {
    frame(
        h,
        [
            button(a[0], true),
            touch(1, TouchPhase::Start, a[0]),
            touch(2, TouchPhase::Start, a[1]),
        ],
    );
    for i in 1..=moves {
        let f = i as f32 / moves as f32;
        let (p, q) = (a[0].lerp(b[0], f), a[1].lerp(b[1], f));
        frame(
            h,
            [
                Event::PointerMoved(p),
                touch(1, TouchPhase::Move, p),
                touch(2, TouchPhase::Move, q),
            ],
        );
    }
    frame(h, [touch(2, TouchPhase::End, b[1])]);
    finger_up(h, b[0]);
}

const DESKTOP: Vec2 = Vec2::new(1400.0, 900.0);
const PHONE: Vec2 = Vec2::new(390.0, 844.0);

#[test]
fn one_finger_drags_a_saddle_every_time() {
    for size in [DESKTOP, PHONE] {
        let mut h = harness(size);
        for kernel in 0..6 {
            let before = h
                .state()
                .session()
                .document()
                .handle(ModelKind::Smp, kernel);
            let from = smp_handle(&h, kernel);
            finger_drag(&mut h, from, Vec2::new(0.0, -30.0), 10);
            let after = h
                .state()
                .session()
                .document()
                .handle(ModelKind::Smp, kernel);
            assert!(
                after[1] > before[1] + 1e-3,
                "{size:?}, try {kernel}: saddle {kernel} went from {before:?} to {after:?}"
            );
        }
        assert!(h.state().view().canvas.touch, "the input was seen as touch");
    }
}

#[test]
fn a_finger_beside_a_saddle_still_grabs_it_and_a_mouse_there_does_not() {
    let mut h = harness(DESKTOP);
    let from = smp_handle(&h, 4) + Vec2::new(18.0, 0.0);
    let before = h.state().session().document().handle(ModelKind::Smp, 4);
    finger_drag(&mut h, from, Vec2::new(0.0, 30.0), 6);
    let after = h.state().session().document().handle(ModelKind::Smp, 4);
    assert!(
        after[1] < before[1] - 1e-3,
        "18 points off, a finger grabs it"
    );
    let mut m = harness(DESKTOP);
    let from = smp_handle(&m, 4) + Vec2::new(18.0, 0.0);
    let revision = m.state().session().revision();
    m.hover_at(from);
    m.run();
    m.drag_at(from);
    m.run();
    m.drop_at(from + Vec2::new(0.0, 30.0));
    m.run();
    let doc = m.state().session().document();
    assert_eq!(
        doc.handle(ModelKind::Smp, 4),
        before,
        "a mouse pans instead"
    );
    assert_eq!(m.state().session().revision(), revision);
}

#[test]
fn a_tap_on_a_saddle_shows_its_values_and_edits_nothing() {
    let mut h = harness(PHONE);
    let revision = h.state().session().revision();
    let at = smp_handle(&h, 2);
    finger_down(&mut h, at);
    finger_up(&mut h, at);
    assert_eq!(h.state().session().revision(), revision, "no edit");
    assert_eq!(h.state().view().canvas.info, Some((ModelKind::Smp, 2)));
    finger_down(&mut h, at);
    finger_up(&mut h, at);
    assert_eq!(h.state().view().canvas.info, None, "a second tap hides it");
}

#[test]
fn two_fingers_pinch_and_pan_the_view_not_the_document() {
    let mut h = harness(PHONE);
    let rect = h.state().view().canvas.rect.expect("the canvas");
    let (c, revision) = (rect.center(), h.state().session().revision());
    // A first tap: the app sees a finger and grows its rows (the canvas shrinks a little).
    finger_down(&mut h, c);
    finger_up(&mut h, c);
    let c = h.state().view().canvas.rect.expect("the canvas").center();
    // Points per task-space unit.
    let spread = |h: &Harness<'_, SaddlepathApp>| {
        let canvas = &h.state().view().canvas;
        let (view, rect) = (
            canvas.view.expect("a view"),
            canvas.rect.expect("the canvas"),
        );
        ScreenFromModel::new(view, rect.shrink(8.0)).scale
    };
    let before = spread(&h);
    // Fingers 60 points apart move to 120 apart: twice the size.
    let a = [c - Vec2::new(30.0, 0.0), c + Vec2::new(30.0, 0.0)];
    let b = [c - Vec2::new(60.0, 0.0), c + Vec2::new(60.0, 0.0)];
    two_fingers(&mut h, a, b, 6);
    let ratio = spread(&h) / before;
    assert!((ratio - 2.0).abs() < 0.2, "zoomed in about 2x: {ratio}");
    assert_eq!(
        h.state().session().revision(),
        revision,
        "the document did not change"
    );
    // Both fingers move 50 points right: the view pans.
    let before = h.state().view().canvas.view.expect("a view");
    let shift = Vec2::new(50.0, 0.0);
    two_fingers(&mut h, a, [a[0] + shift, a[1] + shift], 5);
    let after = h.state().view().canvas.view.expect("a view");
    assert!(
        after.min[0] < before.min[0],
        "panned: {before:?} -> {after:?}"
    );
    assert_eq!(h.state().session().revision(), revision, "still no edit");
}

#[test]
fn one_finger_drags_a_timeline_boundary_and_scrubs() {
    let mut h = harness(PHONE);
    let view = h.state().view();
    let (saddle, x) = view.timeline.boundaries[2];
    let y = view.timeline.rect.expect("the strip").center().y;
    let dwell = |h: &Harness<'_, SaddlepathApp>| {
        h.state().view().smp_timing().expect("timing").saddles[saddle].measured_s
    };
    let (before, revision) = (dwell(&h), h.state().session().revision());
    finger_drag(&mut h, egui::pos2(x, y), Vec2::new(25.0, 0.0), 5);
    assert!(h.state().session().revision() > revision, "one edit");
    assert!(dwell(&h) > before + 0.1, "dwell {before} -> {}", dwell(&h));
    // Scrub: a finger on a segment, moved along the strip (taller now a finger was seen).
    h.state_mut()
        .session_mut()
        .finish()
        .expect("the design finishes");
    h.run();
    let rect = h.state().view().timeline.rect.expect("the strip");
    let (y, revision) = (rect.center().y, h.state().session().revision());
    let b = h.state().view().timeline.boundaries.clone();
    // From the middle of one segment to the middle of another, away from every boundary.
    let from = egui::pos2(0.5 * (b[0].1 + b[1].1), y);
    let to = 0.5 * (b[2].1 + b[3].1);
    finger_drag(&mut h, from, Vec2::new(to - from.x, 0.0), 5);
    let t = h.state().view().playback.time_s;
    assert!(
        rect.right() <= PHONE.x,
        "the strip fits the window: {rect:?}"
    );
    let expected = f64::from((to - rect.left()) / rect.width()) * 10.0;
    assert!(
        (t - expected).abs() < 0.05,
        "scrubbed to {t}, expected {expected}"
    );
    assert_eq!(
        h.state().session().revision(),
        revision,
        "scrubbing is no edit"
    );
}

#[test]
fn one_finger_drags_the_goal() {
    let mut h = harness(DESKTOP);
    let before = h.state().session().document().goal();
    let at = h.state().view().canvas.goal.expect("the goal");
    finger_drag(&mut h, at, Vec2::new(30.0, 0.0), 5);
    h.state_mut()
        .session_mut()
        .finish()
        .expect("the re-learning finishes");
    let after = h.state().session().document().goal();
    assert!(after[0] > before[0] + 1e-3, "goal {before:?} -> {after:?}");
}
