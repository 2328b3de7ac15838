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

/// A smooth 3-D move with a quarter turn about z, `n` rows with a `t` column.
fn quarter_turn_csv(n: usize) -> String {
    let mut out = String::from("t,x,y,z,qw,qx,qy,qz\n");
    for i in 0..n {
        let s = i as f64 / (n - 1) as f64;
        let e = s * s * (3.0 - 2.0 * s);
        let a = core::f64::consts::FRAC_PI_4 * e;
        out.push_str(&format!(
            "{},{},{},{},{},0,0,{}\n",
            2.0 * s,
            0.5 * e,
            0.2 * (core::f64::consts::PI * s).sin(),
            0.3 * e,
            a.cos(),
            a.sin()
        ));
    }
    out
}

#[test]
fn a_bad_pose_file_changes_nothing_and_names_its_line() {
    let mut h = harness_3d();
    let before = h.state().session().document().clone();
    let bad = "x,y,z,qw,qx,qy,qz\n0,0,0,1,0,0,0\n0.1,0,0,1,0\n";
    let e = h
        .state_mut()
        .import_pose_csv("bad.csv", bad)
        .expect_err("refused");
    assert!(e.to_string().contains("line 3"), "{e}");
    h.run();
    assert_eq!(h.state().session().document(), &before, "nothing changed");
    h.get_by_label_contains("line 3");
}

#[test]
fn a_pose_file_is_shown_in_3d_and_a_ring_drag_turns_a_saddle_in_one_undo_step() {
    let mut h = harness_3d();
    h.state_mut()
        .import_pose_csv("turn.csv", &quarter_turn_csv(201))
        .expect("imports");
    h.run();
    h.run();
    let app = h.state();
    assert!(app.session().document().pose.is_some(), "a pose document");
    let view = app.view().poses.ready().expect("the pose models learned");
    let k = app.session().document().params.kernels();
    assert_eq!(view.saddles.len(), k);
    // The last saddles are turned about z towards the goal's quarter turn.
    let last = view.saddles[k - 1].orientation;
    assert!(last.z.abs() > 0.2, "{last:?}");
    for s in &view.saddles {
        assert!((s.orientation.length() - 1.0).abs() < 1e-12);
    }
    h.state_mut().select_saddle(4).expect("saddle 5");
    h.run();
    h.run();
    let rings = h.state().view().view3d.rings.clone();
    assert_eq!(rings.len(), 3, "three rings on the selected saddle");
    let before = h.state().view().poses.ready().expect("ready").saddles[4];
    let revision = h.state().session().revision();
    // Sweep round the saddle on the screen from the z ring's grip.
    let ring = rings.iter().find(|r| r.axis == 2).expect("z ring");
    let grip = ring.grip().expect("grip");
    let centre = h
        .state()
        .view()
        .view3d
        .saddles
        .iter()
        .find(|s| s.kernel == 4)
        .expect("saddle 5 drawn")
        .pos;
    let (r0, a0) = ((grip - centre).length(), (grip - centre).angle());
    h.hover_at(grip);
    h.run();
    h.drag_at(grip);
    h.run();
    for i in 1..=10 {
        let a = a0 + 0.08 * i as f32;
        h.hover_at(centre + Vec2::angled(a) * r0);
        h.run();
    }
    h.drop_at(centre + Vec2::angled(a0 + 0.8) * r0);
    h.run();
    h.run();
    let after = h.state().view().poses.ready().expect("ready").saddles[4];
    assert!(
        after.orientation.angle_between(before.orientation) > 0.05,
        "{before:?} → {after:?}"
    );
    assert!(
        (after.position - before.position).length() < 1e-9,
        "a turn keeps the place"
    );
    assert!(h.state().session().revision() > revision);
    h.get_by_label("Undo").click();
    h.run();
    h.run();
    let undone = h.state().view().poses.ready().expect("ready").saddles[4];
    assert!(
        // Compared as quaternions: an angle through acos turns a last-bit difference into 3e-8.
        1.0 - undone.orientation.dot(before.orientation).abs() < 1e-12,
        "one undo takes the ring drag back: {before:?} → {undone:?}"
    );
    // The hook's turn by a given angle is the same edit.
    h.state_mut().turn_saddle(4, 0, 0.3).expect("turns");
    h.run();
    let turned = h.state().view().poses.ready().expect("ready").saddles[4];
    assert!((turned.orientation.angle_between(before.orientation) - 0.3).abs() < 1e-6);
}

#[test]
fn a_pose_document_saves_and_loads_as_version_4() {
    let mut h = harness_3d();
    h.state_mut()
        .import_pose_csv("turn.csv", &quarter_turn_csv(51))
        .expect("imports");
    h.run();
    h.state_mut().turn_saddle(2, 1, -0.4).expect("turns");
    h.run();
    let doc = h.state().session().document().clone();
    let text = doc.to_json().expect("writes");
    assert!(text.contains("\"version\": 4"), "version 4");
    let back = saddlepath_app::document::Document::from_json(&text).expect("reads");
    assert_eq!(back, doc, "the pose document round-trips exactly");
    assert_eq!(back.pose.as_ref().map(|p| p.saddles.len()), Some(1));
}

#[test]
fn a_hold_parks_a_pose_documents_smp_near_the_held_saddles_keyframe() {
    let mut h = harness_3d();
    h.state_mut()
        .import_pose_csv("turn.csv", &quarter_turn_csv(201))
        .expect("imports");
    h.run();
    h.state_mut().seek(3.0);
    h.run();
    h.state_mut().hold().expect("holds");
    h.run();
    let held = h
        .state()
        .view()
        .live
        .as_ref()
        .and_then(|l| l.held())
        .expect("held");
    h.state_mut().seek(8.0);
    h.run();
    let app = h.state();
    let scene = saddlepath_app::views::view3d::Scene::of(app.session(), &app.view().poses);
    let live = app.smp_pose_now(&scene).expect("a pose");
    let key = scene.saddles[held];
    let batch = {
        let r = app
            .view()
            .poses
            .ready()
            .expect("ready")
            .rollout(ModelKind::Smp);
        r.pose(800.min(r.steps()))
    };
    let near = (live.position - key.position).length();
    assert!(
        near < (batch.position - key.position).length(),
        "held: {near} from saddle {}'s keyframe, the free rollout is farther",
        held + 1
    );
    assert!((live.orientation.length() - 1.0).abs() < 1e-12);
}
