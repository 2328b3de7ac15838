//! egui_kittest drives the 3-D view: the 2-D | 3-D switch, preset views, orbiting, and a saddle
//! dragged in the path's plane as one undo step.

#![cfg(not(target_arch = "wasm32"))]

use egui::{Pos2, Vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use saddlepath::ModelKind;
use saddlepath_app::SaddlepathApp;
use saddlepath_app::session::Session;
use saddlepath_app::views::view3d::camera::ViewPreset;
use saddlepath_app::views::view3d::{CanvasMode, preset_of};

fn harness_3d() -> Harness<'static, SaddlepathApp> {
    let app = SaddlepathApp::with_session(Session::with_default_document().expect("default"));
    let mut h = Harness::builder()
        .with_size(Vec2::new(1280.0, 800.0))
        .build_ui_state(|ui, app: &mut SaddlepathApp| app.show(ui), app);
    h.run();
    h.get_by_label("3-D").click();
    h.run();
    h.run();
    h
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

fn saddle_on_screen(h: &Harness<'_, SaddlepathApp>, kernel: usize) -> Pos2 {
    h.state()
        .view()
        .view3d
        .saddles
        .iter()
        .find(|s| s.kernel == kernel)
        .map(|s| s.pos)
        .expect("the saddle is drawn")
}

#[test]
fn the_switch_shows_every_saddle_in_the_3d_view() {
    let h = harness_3d();
    let view = h.state().view();
    assert_eq!(view.canvas_mode, CanvasMode::Space);
    let rect = view.view3d.rect.expect("the view is on screen");
    let k = h.state().session().document().params.kernels();
    assert_eq!(view.view3d.saddles.len(), k);
    for s in &view.view3d.saddles {
        assert!(rect.contains(s.pos), "saddle {} at {:?}", s.kernel, s.pos);
    }
    assert!(
        view.view3d.segments > 100,
        "{} segments",
        view.view3d.segments
    );
    assert_eq!(
        preset_of(&view.view3d.camera),
        Some(ViewPreset::Perspective)
    );
}

#[test]
fn presets_and_orbiting_move_the_camera_but_not_the_document() {
    let mut h = harness_3d();
    let revision = h.state().session().revision();
    h.get_by_label("XY").click();
    h.run();
    h.run();
    assert_eq!(
        preset_of(&h.state().view().view3d.camera),
        Some(ViewPreset::Xy)
    );
    // Seen from above: task-space x to the right, y up (the screen's y grows downwards).
    let rect = h.state().view().view3d.rect.expect("rect");
    let doc = h.state().session().document();
    let (a, b) = (doc.handle(ModelKind::Smp, 0), doc.handle(ModelKind::Smp, 3));
    let (sa, sb) = (saddle_on_screen(&h, 0), saddle_on_screen(&h, 3));
    assert_eq!(a[0] < b[0], sa.x < sb.x, "x to the right");
    assert_eq!(a[1] < b[1], sa.y > sb.y, "y up");
    // Orbit from an empty corner of the view.
    let yaw = h.state().view().view3d.camera.yaw;
    drag(
        &mut h,
        rect.left_top() + Vec2::new(20.0, 20.0),
        Vec2::new(80.0, 0.0),
        4,
    );
    let camera = h.state().view().view3d.camera;
    assert!(
        (camera.yaw - yaw).abs() > 0.1,
        "orbited: {yaw} → {}",
        camera.yaw
    );
    assert_eq!(preset_of(&camera), None);
    assert_eq!(h.state().session().revision(), revision, "no edit");
}

#[test]
fn a_saddle_drags_in_the_path_plane_and_undoes_in_one_step() {
    let mut h = harness_3d();
    h.get_by_label("XY").click();
    h.run();
    h.run();
    let before = h.state().session().document().handle(ModelKind::Smp, 2);
    let from = saddle_on_screen(&h, 2);
    drag(&mut h, from, Vec2::new(40.0, -30.0), 6);
    let after = h.state().session().document().handle(ModelKind::Smp, 2);
    // Right on the screen is +x, up is +y in the XY view.
    assert!(after[0] > before[0] + 1e-3, "{before:?} → {after:?}");
    assert!(after[1] > before[1] + 1e-3, "{before:?} → {after:?}");
    let to = saddle_on_screen(&h, 2);
    assert!(
        (to - (from + Vec2::new(40.0, -30.0))).length() < 1.5,
        "follows the pointer: {from:?} → {to:?}"
    );
    assert_eq!(h.state().view().view3d.selected, Some(2));
    h.get_by_label("Undo").click();
    h.run();
    let undone = h.state().session().document().handle(ModelKind::Smp, 2);
    assert_eq!(undone, before, "one undo step takes the whole drag back");
}
