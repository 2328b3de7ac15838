//! The layout at desktop, tablet and phone sizes (egui_kittest), and the open panels and the
//! canvas's view remembered with the view preferences.

#![cfg(not(target_arch = "wasm32"))]

use egui::Vec2;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use saddlepath_app::SaddlepathApp;
use saddlepath_app::layout::{ColumnTab, Layout, Panels, SavedView, ViewPrefs, path_fingerprint};
use saddlepath_app::session::Session;

fn harness(size: Vec2) -> Harness<'static, SaddlepathApp> {
    let app = SaddlepathApp::with_session(Session::with_default_document().expect("default"));
    let mut h = Harness::builder()
        .with_size(size)
        .build_ui_state(|ui, app: &mut SaddlepathApp| app.show(ui), app);
    h.run();
    h
}

#[test]
fn the_desktop_keeps_both_panels_beside_the_canvas() {
    let h = harness(Vec2::new(1280.0, 800.0));
    let view = h.state().view();
    assert_eq!(view.layout, Layout::Wide);
    let canvas = view.canvas.rect.expect("the canvas");
    // The parameters (290 points) on its left, the figures (420) on its right.
    assert!(
        canvas.left() > 280.0 && canvas.right() < 1280.0 - 400.0,
        "{canvas:?}"
    );
    assert!(
        h.query_by_label("Kernels (Fig. 2)").is_some(),
        "the figures"
    );
    assert!(
        h.query_by_label("Export JSON").is_some(),
        "the file buttons"
    );
    assert!(
        h.query_by_label("Transformation system (eq. 1)").is_some(),
        "the parameters"
    );
}

#[test]
fn a_phone_gets_one_column_with_the_canvas_first() {
    let mut h = harness(Vec2::new(390.0, 844.0));
    let view = h.state().view();
    assert_eq!(view.layout, Layout::Column);
    let canvas = view.canvas.rect.expect("the canvas");
    let strip = view.timeline.rect.expect("the strip");
    assert!(canvas.width() >= 0.6 * 390.0, "{canvas:?}");
    assert!(canvas.height() >= 250.0, "{canvas:?}");
    assert!(
        canvas.left() >= 0.0 && canvas.right() <= 390.0,
        "{canvas:?}"
    );
    assert!(
        strip.top() > canvas.bottom() && strip.right() <= 390.0,
        "{strip:?}"
    );
    assert!(
        h.query_by_label("Export JSON").is_none(),
        "folded into File"
    );
    assert!(h.query_by_label("File").is_some());
    assert!(
        h.query_by_label("Kernels (Fig. 2)").is_none(),
        "the figures wait in a tab"
    );
    h.get_by_label("Figures").click();
    h.run();
    assert_eq!(h.state().view().panels.column_tab, ColumnTab::Figures);
    assert!(
        h.query_by_label("Kernels (Fig. 2)").is_some(),
        "the figures tab"
    );
    h.get_by_label("Hide panels").click();
    h.run();
    let bigger = h.state().view().canvas.rect.expect("the canvas");
    assert!(bigger.height() > canvas.height() + 100.0, "{bigger:?}");
}

#[test]
fn a_small_laptop_opens_the_figures_in_a_drawer() {
    let mut h = harness(Vec2::new(1024.0, 768.0));
    assert_eq!(h.state().view().layout, Layout::Medium);
    assert!(
        h.query_by_label("Kernels (Fig. 2)").is_none(),
        "closed at first"
    );
    let canvas = h.state().view().canvas.rect.expect("the canvas");
    assert!(canvas.width() >= 0.6 * 1024.0, "{canvas:?}");
    h.get_by_label("Figures").click();
    h.run();
    assert!(h.state().view().panels.figures, "open");
    assert!(
        h.query_by_label("Kernels (Fig. 2)").is_some(),
        "the drawer shows them"
    );
    assert_eq!(
        h.state().view().canvas.rect,
        Some(canvas),
        "over the canvas, which keeps its place"
    );
}

#[test]
fn open_panels_and_the_view_come_back_only_onto_their_document() {
    let mut app = SaddlepathApp::with_session(Session::with_default_document().expect("default"));
    let doc = app.session().document();
    let fingerprint = path_fingerprint(doc.trajectory.as_flat(), doc.params.kernels());
    let prefs = ViewPrefs {
        panels: Panels {
            parameters: true,
            figures: true,
            column_tab: ColumnTab::None,
        },
        canvas: Some(SavedView {
            rect: [-2.0, -1.0, 2.0, 1.0],
            fingerprint,
        }),
    };
    app.restore_view(ViewPrefs::from_json(&prefs.to_json()));
    assert_eq!(app.view().panels, prefs.panels);
    let view = app.view().canvas.view.expect("restored");
    assert_eq!((view.min, view.max), ([-2.0, -1.0], [2.0, 1.0]));
    assert_eq!(app.view_prefs(), prefs, "and saved as it came");
    let mut other = SaddlepathApp::with_session(Session::with_default_document().expect("default"));
    let stale = ViewPrefs {
        canvas: Some(SavedView {
            rect: [-2.0, -1.0, 2.0, 1.0],
            fingerprint: fingerprint ^ 1,
        }),
        ..prefs
    };
    other.restore_view(stale);
    assert_eq!(
        other.view().canvas.view,
        None,
        "another path is fitted afresh"
    );
}
