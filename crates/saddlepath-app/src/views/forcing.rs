//! Fig. 5: the kernels scaled by their weights, and their sum, the forcing function `f`.

use egui::{Color32, Ui};
use egui_plot::{Line, Plot, PlotPoints};
use saddlepath::ModelKind;

use super::{PLOT_BUDGET, ViewState, kernel_colour, kernel_points, model_name, plot_stride};
use crate::session::Session;

/// Weighted kernels `w_{d,i} φ_i(t)` (colours) and `f_d(t)` (black) for both models.
pub fn forcing_ui(ui: &mut Ui, session: &Session, view: &mut ViewState) {
    ui.label("Fig. 5: each kernel times its weight (colours) sums to the forcing function f (black). SMP kernel peaks trace f; DMP kernels need far larger weights.");
    let poses = session.document().pose.is_some() && view.poses.ready().is_some();
    let names: &[&str] = if poses {
        &POSE_DIMENSIONS
    } else {
        &POSE_DIMENSIONS[..2]
    };
    ui.horizontal(|ui| {
        ui.label("dimension:");
        for (d, name) in names.iter().enumerate() {
            ui.selectable_value(&mut view.forcing_dimension, d, *name);
        }
    });
    if poses {
        ui.weak("A pose document: x, y, z are the position's forcing, ωx, ωy, ωz the orientation's (its rotation vector's components).");
    }
    let d = view.forcing_dimension.min(names.len() - 1);
    let height = ((ui.available_height() - 40.0) / 2.0).max(120.0);
    for kind in [ModelKind::Dmp, ModelKind::Smp] {
        match view.poses.ready().filter(|_| poses) {
            Some(pose) => pose_plot(ui, session, view, pose, kind, d, height),
            None => weighted_plot(ui, session, view, kind, d, height),
        }
    }
}

/// The forcing's components of a pose document: position x, y, z, then the orientation's
/// rotation-vector components (`docs/reference.md` §9).
pub const POSE_DIMENSIONS: [&str; 6] = ["x", "y", "z", "ωx", "ωy", "ωz"];

/// [`weighted_plot`] for a pose document's pose models: their `6 × K` weights and forcing.
fn pose_plot(
    ui: &mut Ui,
    session: &Session,
    state: &ViewState,
    pose: &crate::pose_view::PoseView,
    kind: ModelKind,
    d: usize,
    height: f32,
) {
    let act = session.derived().model(kind).activations();
    let weights = match kind {
        ModelKind::Dmp => &pose.learned[0],
        ModelKind::Smp => &pose.smp_weights,
    };
    let rollout = pose.rollout(kind);
    let forcing: Vec<f64> = if d < 3 {
        rollout.positions().forcing(d).to_vec()
    } else {
        rollout
            .orientation_forcing()
            .iter()
            .map(|f| f.to_array()[d - 3])
            .collect()
    };
    let dt = session.document().params.model.system.dt_secs;
    let k = act.kernels().min(weights.kernels());
    let stride = plot_stride(forcing.len(), 400);
    ui.strong(format!(
        "{} weighted kernels and f_{} (poses)",
        model_name(kind),
        POSE_DIMENSIONS[d]
    ));
    Plot::new(("pose forcing", kind.name()))
        .height(height)
        .x_axis_label("t (s)")
        .allow_scroll(false)
        .show(ui, |plot| {
            for i in 0..k {
                let w = weights.get(d, i);
                let points: PlotPoints<'_> =
                    kernel_points(act.kernel(i), dt, w, k, PLOT_BUDGET).into();
                plot.line(
                    Line::new(format!("w{} φ{}", i + 1, i + 1), points).color(kernel_colour(i, k)),
                );
            }
            let points: PlotPoints<'_> = (0..forcing.len())
                .step_by(stride)
                .map(|s| [(s + 1) as f64 * dt, forcing[s]])
                .collect();
            plot.line(Line::new("f", points).color(Color32::BLACK).width(2.0));
            plot.vline(super::time_cursor(state.playback.time_s));
        });
}

fn weighted_plot(
    ui: &mut Ui,
    session: &Session,
    state: &ViewState,
    kind: ModelKind,
    d: usize,
    height: f32,
) {
    let view = session.derived().model(kind);
    let act = view.activations();
    let weights = view.linear.weights();
    let forcing = view.linear.rollout().forcing(d);
    let dt = session.document().params.model.system.dt_secs;
    let k = act.kernels();
    let stride = plot_stride(act.steps(), 400);
    ui.strong(format!(
        "{} weighted kernels and f_{}",
        model_name(kind),
        ["x", "y"][d]
    ));
    Plot::new(("forcing", kind.name()))
        .height(height)
        .x_axis_label("t (s)")
        .allow_scroll(false)
        .show(ui, |plot| {
            for i in 0..k {
                let w = weights.get(d, i);
                let points: PlotPoints<'_> =
                    kernel_points(act.kernel(i), dt, w, k, PLOT_BUDGET).into();
                plot.line(
                    Line::new(format!("w{} φ{}", i + 1, i + 1), points).color(kernel_colour(i, k)),
                );
            }
            let points: PlotPoints<'_> = (0..forcing.len())
                .step_by(stride)
                .map(|s| [(s + 1) as f64 * dt, forcing[s]])
                .collect();
            plot.line(Line::new("f", points).color(Color32::BLACK).width(2.0));
            plot.vline(super::time_cursor(state.playback.time_s));
        });
}
