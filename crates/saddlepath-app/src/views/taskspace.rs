//! Fig. 6: the forcing function and the weights in task space, `(f_x, f_y)` and `(w_x, w_y)`.

use egui::{Color32, Ui};
use egui_plot::{Line, Plot, PlotPoint, PlotPoints, Points, Text};
use saddlepath::ModelKind;

use super::{model_name, plot_stride};
use crate::session::Session;

/// The forcing function (black) and the weights (grey, numbered) of both models, side by side.
pub fn taskspace_ui(ui: &mut Ui, session: &Session) {
    ui.label("Fig. 6: the forcing function (black) and the weights (grey) in task space. SMP weights follow f and the path; DMP weights are much larger and distorted.");
    let height = ((ui.available_height() - 40.0) / 2.0).max(140.0);
    for kind in [ModelKind::Smp, ModelKind::Dmp] {
        plot(ui, session, kind, height);
    }
}

fn plot(ui: &mut Ui, session: &Session, kind: ModelKind, height: f32) {
    let view = session.derived().model(kind);
    let r = view.linear.rollout();
    let w = view.linear.weights();
    let (fx, fy) = (r.forcing(0), r.forcing(1));
    let stride = plot_stride(fx.len(), 500);
    let largest = w.as_flat().iter().fold(0.0f64, |m, v| m.max(v.abs()));
    ui.strong(format!(
        "{}: f and w (largest |w| = {largest:.1})",
        model_name(kind)
    ));
    Plot::new(("taskspace", kind.name()))
        .height(height)
        .data_aspect(1.0)
        .x_axis_label("x")
        .y_axis_label("y")
        .allow_scroll(false)
        .show(ui, |plot| {
            let f: PlotPoints<'_> = (0..fx.len())
                .step_by(stride)
                .map(|s| [fx[s], fy[s]])
                .collect();
            plot.line(Line::new("forcing f", f).color(Color32::BLACK).width(1.5));
            let pts: PlotPoints<'_> = (0..w.kernels())
                .map(|i| [w.get(0, i), w.get(1, i)])
                .collect();
            plot.points(
                Points::new("weights w", pts)
                    .radius(4.0)
                    .color(Color32::from_gray(130)),
            );
            for i in 0..w.kernels() {
                plot.text(
                    Text::new(
                        format!("n{i}"),
                        PlotPoint::new(w.get(0, i), w.get(1, i)),
                        format!("  {}", i + 1),
                    )
                    .color(Color32::from_gray(90))
                    .anchor(egui::Align2::LEFT_BOTTOM),
                );
            }
        });
}
