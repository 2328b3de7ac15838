//! egui_kittest drives the whole UI natively: pick a preset, drag a handle, undo, draw a stroke.

#![cfg(not(target_arch = "wasm32"))]

use egui::{Pos2, Vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use saddlepath::{ModelKind, Preset};
use saddlepath_app::SaddlepathApp;
use saddlepath_app::document::PathSource;
use saddlepath_app::session::{Session, Status};

fn harness() -> Harness<'static, SaddlepathApp> {
    let app = SaddlepathApp::with_session(Session::with_default_document().expect("default"));
    let mut h = Harness::builder()
        .with_size(Vec2::new(1280.0, 800.0))
        .build_ui_state(|ui, app: &mut SaddlepathApp| app.show(ui), app);
    h.run();
    h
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

#[test]
fn starts_on_the_learned_circle_with_handles() {
    let h = harness();
    let app = h.state();
    assert_eq!(
        app.session().document().source,
        PathSource::Preset(Preset::Circle),
        "circle"
    );
    let smp = app
        .view()
        .canvas
        .handles
        .iter()
        .filter(|x| x.model == ModelKind::Smp)
        .count();
    assert_eq!(smp, 10, "all ten SMP saddles are on the canvas");
}

#[test]
fn picking_a_preset_loads_and_learns_it() {
    let mut h = harness();
    h.get_by_label("Heart").click();
    h.run();
    let doc = h.state().session().document();
    assert_eq!(doc.source, PathSource::Preset(Preset::Heart), "heart");
    assert_eq!(doc.trajectory, Preset::Heart.trajectory(), "its path");
    assert!(
        doc.smp_weights.as_flat().iter().any(|w| *w != 0.0),
        "learned"
    );
}

#[test]
fn dragging_a_handle_changes_the_smp_and_undo_restores_it() {
    let mut h = harness();
    let before = h.state().session().document().clone();
    let revision = h.state().session().revision();
    let cost = h.state().session().derived().smp.cost.total;
    let from = smp_handle(&h, 4);
    drag(&mut h, from, Vec2::new(30.0, -40.0), 10);

    let app = h.state();
    let doc = app.session().document();
    assert_ne!(
        doc.smp_weights.get(0, 4),
        before.smp_weights.get(0, 4),
        "w_x changed"
    );
    assert_ne!(
        doc.smp_weights.get(1, 4),
        before.smp_weights.get(1, 4),
        "w_y changed"
    );
    assert_eq!(doc.dmp_weights, before.dmp_weights, "the DMP is untouched");
    assert!(
        app.session().revision() > revision + 3,
        "every move recomputed"
    );
    assert_ne!(
        app.session().derived().smp.cost.total,
        cost,
        "the cost followed"
    );
    let moved = smp_handle(&h, 4);
    assert!(
        (moved - (from + Vec2::new(30.0, -40.0))).length() < 1.5,
        "the handle follows the pointer: {moved:?}"
    );
    assert!(
        app.session().last_update_ms() < 50.0,
        "a drag update is fast"
    );

    h.get_by_label("Undo").click();
    h.run();
    assert_eq!(
        h.state().session().document(),
        &before,
        "one undo takes the whole drag back"
    );
    h.get_by_label("Redo").click();
    h.run();
    assert_ne!(h.state().session().document(), &before, "redo");
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run();
    assert_eq!(h.state().session().document(), &before, "Ctrl+Z undoes too");
}

#[test]
fn a_drawn_stroke_becomes_the_path() {
    let mut h = harness();
    h.get_by_label("Draw").click();
    h.run();
    let rect = h.state().view().canvas.rect.expect("canvas");
    // From a point well off the path (a stroke from the path would be a branch).
    let app = h.state();
    let t = saddlepath_app::views::transform::ScreenFromModel::new(
        app.view().canvas.view.expect("fitted"),
        rect.shrink(8.0),
    );
    let path: Vec<Pos2> = app
        .session()
        .document()
        .trajectory
        .points()
        .map(|p| t.screen([p[0], p[1]]))
        .collect();
    let inner = rect.shrink(80.0);
    let start = (0..400)
        .map(|i| {
            let (u, v) = ((i % 20) as f32 / 19.0, (i / 20) as f32 / 19.0);
            inner.min + Vec2::new(u * inner.width(), v * inner.height())
        })
        .find(|c| path.iter().all(|p| p.distance(*c) > 60.0))
        .expect("a point off the path");
    drag(&mut h, start, Vec2::new(60.0, -40.0), 30);
    let doc = h.state().session().document();
    assert_eq!(
        doc.source,
        PathSource::Drawn,
        "drawn: {:?} {:?}",
        h.state().session().status(),
        doc.routes
    );
    assert!(doc.routes.is_none(), "a new path, not a branch");
    assert_eq!(doc.trajectory.len(), doc.params.stroke_points, "resampled");
    let last = doc.trajectory.point(doc.trajectory.len() - 1);
    assert_eq!(doc.goal(), [last[0], last[1]], "goal at the stroke's end");
}

#[test]
fn a_click_is_not_a_stroke() {
    let mut h = harness();
    h.get_by_label("Draw").click();
    h.run();
    let before = h.state().session().document().clone();
    let p = h.state().view().canvas.rect.expect("canvas").center();
    h.hover_at(p);
    h.run();
    h.drag_at(p);
    h.run();
    h.drop_at(p);
    h.run();
    assert_eq!(h.state().session().document(), &before, "nothing changed");
    assert!(
        matches!(h.state().session().status(), Status::Error(_)),
        "and the status line says why"
    );
}

#[test]
fn the_legend_keeps_clear_of_the_handles_and_holds_still_during_a_drag() {
    let mut h = harness();
    let legend = h.state().view().canvas.legend.expect("the legend is drawn");
    let clear = |h: &Harness<'_, SaddlepathApp>, legend: egui::Rect| {
        h.state()
            .view()
            .canvas
            .handles
            .iter()
            .all(|x| !legend.contains(x.pos))
    };
    assert!(clear(&h, legend), "no handle under the legend at the start");
    // Saddle 6 onto the legend, held there: the legend does not move under the pointer.
    let from = smp_handle(&h, 5);
    h.hover_at(from);
    h.run();
    h.drag_at(from);
    h.run();
    for i in 1..=10 {
        h.hover_at(from + (legend.center() - from) * (i as f32 / 10.0));
        h.run();
    }
    assert_eq!(
        h.state().view().canvas.legend,
        Some(legend),
        "held still during the drag"
    );
    h.drop_at(legend.center());
    h.run();
    h.run();
    let after = h.state().view().canvas.legend.expect("the legend is drawn");
    assert_ne!(after, legend, "it moved once the drag ended");
    assert!(clear(&h, after), "and no handle is under it");
}

/// The SMP rollout's position at the playback time, read from the rollout itself.
fn smp_at_playback(h: &Harness<'_, SaddlepathApp>) -> [f64; 2] {
    let app = h.state();
    let system = &app.session().document().params.model.system;
    let s = app.view().playback.sample(system.dt_secs, system.steps);
    let r = app.session().derived().smp.linear.rollout();
    [r.position(0)[s], r.position(1)[s]]
}

#[test]
fn scrubbing_moves_every_view_and_is_not_an_edit() {
    let mut h = harness();
    let revision = h.state().session().revision();
    let duration = h
        .state()
        .session()
        .document()
        .params
        .model
        .system
        .duration_secs();
    h.key_press(egui::Key::End);
    h.run();
    assert_eq!(h.state().view().playback.time_s, duration, "End");
    h.key_press(egui::Key::Home);
    h.run();
    assert_eq!(h.state().view().playback.time_s, 0.0, "Home");
    for _ in 0..3 {
        h.key_press(egui::Key::ArrowRight);
        h.run();
    }
    assert!(
        (h.state().view().playback.time_s - 0.3).abs() < 1e-9,
        "→ steps 0.1 s: {}",
        h.state().view().playback.time_s
    );
    // Drag along the strip: the time follows the pointer.
    let strip = h.state().view().timeline.rect.expect("the strip is drawn");
    let from = strip.left_center() + Vec2::new(strip.width() * 0.1, 0.0);
    drag(&mut h, from, Vec2::new(strip.width() * 0.5, 0.0), 8);
    let t = h.state().view().playback.time_s;
    assert!(
        (t - 0.6 * duration).abs() < 0.02 * duration,
        "scrubbed to 60 %: {t}"
    );
    let now = saddlepath_app::views::now(h.state().session(), h.state().view());
    assert_eq!(
        now.smp,
        smp_at_playback(&h),
        "the SMP marker is the rollout at t"
    );
    let expected = h.state().session().derived().smp.dominant[now.sample - 1];
    assert_eq!(
        now.active, expected,
        "the active saddle is the largest activation at t"
    );
    assert!(
        now.active >= 4,
        "at 6 s the circle is past saddle 5: {}",
        now.active
    );
    assert_eq!(h.state().session().revision(), revision, "no edit");
    assert!(!h.state().session().history().can_undo(), "nothing to undo");
}

#[test]
fn play_runs_by_the_clock_and_space_pauses() {
    let mut h = harness();
    h.get_by_label("Play").click();
    h.step();
    assert!(h.state().view().playback.playing, "playing");
    // Playing keeps frames coming: step frame by frame.
    for _ in 0..5 {
        std::thread::sleep(std::time::Duration::from_millis(40));
        h.step();
    }
    let t = h.state().view().playback.time_s;
    assert!(t > 0.05 && t < 2.0, "time ran at about real time: {t}");
    h.key_press(egui::Key::Space);
    h.step();
    assert!(!h.state().view().playback.playing, "Space pauses");
    let paused = h.state().view().playback.time_s;
    std::thread::sleep(std::time::Duration::from_millis(40));
    h.run();
    assert_eq!(
        h.state().view().playback.time_s,
        paused,
        "paused time stands still"
    );
}

#[test]
fn at_k_100_the_path_stays_in_sight_and_idle_saddles_are_named() {
    let mut h = harness();
    let mut params = h.state().session().document().params.clone();
    params.model.kernels = 100;
    h.state_mut()
        .session_mut()
        .apply(saddlepath_app::command::Command::SetParams(params), None)
        .expect("K = 100");
    h.run();
    let app = h.state();
    let rect = app.view().canvas.rect.expect("canvas");
    let view = app.view().canvas.view.expect("fitted");
    let t = saddlepath_app::views::transform::ScreenFromModel::new(view, rect.shrink(8.0));
    let (mut lo, mut hi) = (Pos2::new(f32::MAX, f32::MAX), Pos2::new(f32::MIN, f32::MIN));
    for p in app.session().document().trajectory.points() {
        let s = t.screen([p[0], p[1]]);
        lo = lo.min(s);
        hi = hi.max(s);
    }
    let extent = (hi - lo).max_elem();
    assert!(
        extent > 0.4 * rect.height().min(rect.width()),
        "the path spans {extent} of a {rect:?} canvas"
    );
    assert_eq!(
        app.session().document().params.model.smp.timing,
        saddlepath::TimingChoice::FitDuration,
        "at K = 100 the saddles are fitted to the duration by default"
    );
    let active = saddlepath_app::views::ever_active(app.session(), app.view());
    assert!(active.iter().all(|a| *a), "so every saddle is visited");
    assert!(
        h.query_by_label_contains("saddles are never active")
            .is_none(),
        "and none is named idle"
    );
    let rank = |h: &Harness<'_, SaddlepathApp>, kind| {
        h.state()
            .session()
            .derived()
            .learned_rank(kind)
            .expect("learned")
    };
    let (dmp, smp) = (rank(&h, ModelKind::Dmp), rank(&h, ModelKind::Smp));
    assert!(
        dmp < 100,
        "the paper's DMP widths overlap at K = 100: {dmp}"
    );
    assert!(
        h.query_by_label(&format!("learned rank of K = 100: DMP {dmp}, SMP {smp}"))
            .is_some(),
        "the learning's ranks are shown"
    );
    h.get_by_label("Paper's parameters").click();
    h.run();
    assert_eq!(
        h.state().session().document().params.model.smp.timing,
        saddlepath::TimingChoice::Parameters,
        "{:?}",
        h.state().session().status()
    );
    let idle = saddlepath_app::views::ever_active(h.state().session(), h.state().view())
        .iter()
        .filter(|a| !**a)
        .count();
    assert!(
        idle > 80,
        "{idle} saddles are never active with the paper's parameters"
    );
    assert!(
        h.query_by_label_contains("saddles are never active")
            .is_some(),
        "and they are named"
    );
    let smp = rank(&h, ModelKind::Smp);
    // The never-active saddles' columns are alike (merged as one where equal): about one
    // rank for each visited saddle, not one for each kernel.
    assert!(
        smp <= 2 * (100 - idle),
        "idle saddles add next to no rank to the SMP's learning: {smp} with {idle} idle"
    );
    assert!(
        h.query_by_label_contains(&format!("SMP {smp}")).is_some(),
        "and the label says so"
    );
}

#[test]
fn the_fig7_view_says_whether_the_claim_reproduces() {
    let mut h = harness();
    h.get_by_label("Eq. 9 (Fig. 7)").click();
    h.run();
    assert!(
        h.query_by_label_contains("The claim reproduces").is_some(),
        "circle: 12.5 % reproduces"
    );
    h.get_by_label("Heart").click();
    h.run();
    assert!(
        h.query_by_label_contains("does not reproduce").is_some(),
        "heart: 1.6 % does not"
    );
}

/// Plays from `from_s` for about `ms` milliseconds of frames.
fn play_from(h: &mut Harness<'_, SaddlepathApp>, from_s: f64, ms: u64) {
    h.state_mut().seek(from_s);
    h.state_mut().play();
    h.step();
    for _ in 0..(ms / 20) {
        std::thread::sleep(std::time::Duration::from_millis(20));
        h.step();
    }
}

#[test]
fn a_cycle_plays_continuously_and_a_chain_stops_at_the_end() {
    let mut h = harness();
    h.state_mut().view_mut().playback.prefs.looped = false;
    let duration = h
        .state()
        .session()
        .document()
        .params
        .model
        .system
        .duration_secs();
    play_from(&mut h, duration - 0.1, 300);
    assert!(!h.state().view().playback.playing, "the chain stopped");
    assert_eq!(h.state().view().playback.time_s, duration, "at the end");

    // Below the fold of the parameters panel at this size: scrolled to, as a user would.
    h.get_by_label("cycle").scroll_to_me();
    h.run();
    h.get_by_label("cycle").click();
    h.run();
    assert_eq!(
        h.state().session().document().params.model.smp.topology,
        saddlepath::Topology::Cycle,
        "cycle"
    );
    assert_eq!(
        h.state().session().document().params.model.smp.timing,
        saddlepath::TimingChoice::FitDuration,
        "a cycle's saddles are fitted to the duration: one period"
    );
    assert!(
        saddlepath_app::views::ever_active(h.state().session(), h.state().view())
            .iter()
            .all(|a| *a),
        "every saddle of the cycle is visited"
    );
    play_from(&mut h, duration - 0.1, 300);
    let t = h.state().view().playback.time_s;
    assert!(h.state().view().playback.playing, "the cycle goes on");
    // Started 0.1 s before the end and only moves forward: an earlier time means it wrapped.
    assert!(t < duration - 0.1, "and wrapped round to the start: {t}");
    let now = saddlepath_app::views::now(h.state().session(), h.state().view());
    assert_eq!(
        now.smp,
        smp_at_playback(&h),
        "the marker follows the wrapped time"
    );
}

/// The SMP's measured dwell of `saddle` (the library's timing, as the view shows it).
fn measured_dwell(h: &Harness<'_, SaddlepathApp>, saddle: usize) -> f64 {
    h.state()
        .view()
        .smp_timing()
        .expect("the timing is known")
        .saddles[saddle]
        .measured_s
}

#[test]
fn dragging_a_timeline_boundary_changes_that_dwell_and_one_undo_restores_it() {
    let mut h = harness();
    let before = h.state().session().document().clone();
    let (saddle, x) = h.state().view().timeline.boundaries[3];
    assert_eq!(saddle, 3, "the fourth boundary ends saddle 4's segment");
    let old = measured_dwell(&h, saddle);
    let strip = h.state().view().timeline.rect.expect("the strip");
    let by = 0.06 * strip.width();
    let duration = before.params.model.system.duration_secs();
    drag(
        &mut h,
        Pos2::new(x, strip.center().y),
        Vec2::new(by, 0.0),
        6,
    );
    h.run();
    let asked = old + f64::from(by / strip.width()) * duration;
    let new = measured_dwell(&h, saddle);
    assert!(
        (new - asked).abs() < 0.05 * asked,
        "saddle 4 dwells {new:.3} s, asked {asked:.3} s (was {old:.3} s)"
    );
    assert!(
        matches!(
            h.state().session().document().params.model.smp.timing,
            saddlepath::TimingChoice::PerSaddle(_)
        ),
        "the timing is per-saddle dwells now"
    );
    assert_eq!(
        h.state().view().playback.time_s,
        0.0,
        "a boundary drag is not a scrub"
    );
    h.get_by_label("Undo").click();
    h.run();
    assert_eq!(
        h.state().session().document(),
        &before,
        "one undo takes the drag back"
    );
    assert!(
        (measured_dwell(&h, saddle) - old).abs() < 1e-12,
        "and the dwell with it"
    );
}

#[test]
fn hold_parks_the_smp_at_the_active_saddle_while_the_dmp_goes_on_and_release_resumes() {
    let mut h = harness();
    h.state_mut().seek(3.0);
    h.run();
    let held = saddlepath_app::views::now(h.state().session(), h.state().view()).active;
    h.key_press(egui::Key::H);
    h.run();
    assert_eq!(
        h.state().view().live.as_ref().and_then(|l| l.held()),
        Some(held),
        "H holds the active saddle"
    );
    // Time runs on (moved forward as playback would): 3 s later the SMP sits at p_k.
    h.state_mut().seek(6.0);
    h.run();
    let app = h.state();
    let now = saddlepath_app::views::now(app.session(), app.view());
    let doc = app.session().document();
    let p = doc.handle(ModelKind::Smp, held);
    let size = {
        let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
        for q in doc.trajectory.points() {
            for d in 0..2 {
                lo[d] = lo[d].min(q[d]);
                hi[d] = hi[d].max(q[d]);
            }
        }
        (hi[0] - lo[0]).max(hi[1] - lo[1])
    };
    let off = ((now.smp[0] - p[0]).powi(2) + (now.smp[1] - p[1]).powi(2)).sqrt();
    assert!(
        off < 0.02 * size,
        "the held SMP is {off:.4} from p_{held} (path size {size:.3})"
    );
    assert_eq!(now.active, held, "the held saddle stays active");
    let r = app.session().derived().dmp.linear.rollout();
    assert_eq!(
        now.dmp,
        [r.position(0)[now.sample], r.position(1)[now.sample]],
        "the DMP goes on along its rollout"
    );
    assert!(now.sample == 600, "at 6 s");
    // Release: the next saddle takes over within about one dwell (1.1 s at the paper's values).
    h.get_by_label("Release").click();
    h.run();
    assert_eq!(
        h.state().view().live.as_ref().and_then(|l| l.held()),
        None,
        "released"
    );
    h.state_mut().seek(7.5);
    h.run();
    let after = saddlepath_app::views::now(h.state().session(), h.state().view());
    assert!(
        after.active > held,
        "saddle {} follows saddle {held}",
        after.active
    );
    // A scrub back ends the live run: the rollout is shown again.
    h.state_mut().seek(1.0);
    h.run();
    assert!(h.state().view().live.is_none(), "the live run ended");
    assert!(
        !h.state().session().history().can_undo(),
        "holding is not an edit"
    );
}

#[test]
fn a_long_change_shows_progress_and_the_app_keeps_drawing() {
    let mut h = harness();
    let before = h.state().session().document().clone();
    // A budget so small that each frame runs one stage: a change longer than a frame.
    h.state_mut().session_mut().set_frame_budget(Some(1e-6));
    let mut p = before.params.clone();
    p.model.kernels = 20;
    p.model.system.steps = 1500;
    h.state_mut()
        .session_mut()
        .apply(saddlepath_app::command::Command::SetParams(p.clone()), None)
        .expect("accepted");
    h.step();
    assert!(h.state().session().is_busy(), "not done in one frame");
    assert!(
        h.query_all_by_role(egui::accesskit::Role::ProgressIndicator)
            .next()
            .is_some(),
        "a progress bar is shown"
    );
    assert_eq!(
        h.state().session().document(),
        &before,
        "the last finished state is shown meanwhile"
    );
    let mut frames = 1;
    while h.state().session().is_busy() {
        h.step();
        frames += 1;
        assert!(frames < 100, "finishes");
    }
    h.step();
    assert!(frames >= 4, "one stage per frame: {frames}");
    assert!(
        h.query_all_by_role(egui::accesskit::Role::ProgressIndicator)
            .next()
            .is_none(),
        "the progress bar is gone when done"
    );
    assert_eq!(
        h.state().session().document().params.model,
        p.model.with_defaults(),
        "applied (the timing and the grid follow K and the duration)"
    );
    assert_eq!(
        h.state().session().document().smp_weights.kernels(),
        20,
        "learned with the new K"
    );
}

#[test]
fn a_typed_k_applies_on_enter_not_at_each_key() {
    let mut h = harness();
    let revision = h.state().session().revision();
    h.get_by_role_and_label(egui::accesskit::Role::SpinButton, "K kernels")
        .click();
    h.run();
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.run();
    for digit in ["4", "0"] {
        h.get_by_role_and_label(egui::accesskit::Role::SpinButton, "K kernels")
            .type_text(digit);
        h.run();
        // While typing (4, then 40) nothing is applied: no rebuild at K = 4, no refusal.
        assert_eq!(h.state().session().document().params.model.kernels, 10);
        assert_eq!(h.state().session().revision(), revision, "typed {digit}");
    }
    h.key_press(egui::Key::Enter);
    h.run();
    let session = h.state().session();
    assert_eq!(
        session.document().params.model.kernels,
        40,
        "Enter applies it"
    );
    assert_eq!(session.revision(), revision + 1, "one change");
    assert!(
        !matches!(session.status(), Status::Error(_)),
        "{:?}",
        session.status()
    );
}
