//! The left panel: path, weight actions and every parameter, as sliders with typed values.
//!
//! Edits go to a copy of the parameters; a changed copy becomes one [`Command::SetParams`]. The
//! session validates it, so an invalid typed value (NaN, K out of range) shows a message and
//! changes nothing. A slider drag is one undo step.

use egui::{Slider, SliderClamping, Ui};
use saddlepath::{KernelSpacing, KernelWidths, LearningGrid, Preset, Topology};

use super::{Tool, ViewState};
use crate::command::{Command, GoalPlacement, Target};
use crate::document::{
    Learner, MAX_KERNELS, MAX_STROKE_POINTS, MIN_KERNELS, MIN_STROKE_POINTS, PathSource,
};
use crate::fit::WeightAction;
use crate::session::Session;
use crate::stroke;

/// The whole left panel.
pub fn params_ui(ui: &mut Ui, session: &mut Session, view: &mut ViewState) {
    path_ui(ui, session, view);
    ui.separator();
    weights_ui(ui, session, view);
    ui.separator();
    parameters_ui(ui, session, view);
}

fn path_ui(ui: &mut Ui, session: &mut Session, view: &mut ViewState) {
    ui.heading("Path");
    let current = session.document().source;
    ui.horizontal_wrapped(|ui| {
        for preset in Preset::ALL {
            let selected = current == PathSource::Preset(preset);
            if ui
                .selectable_label(selected, preset_label(preset))
                .on_hover_text("Load this path from the paper; both models learn it")
                .clicked()
            {
                session.apply(Command::LoadPreset(preset), None).ok();
            }
        }
    });
    ui.horizontal(|ui| {
        ui.selectable_value(&mut view.tool, Tool::Edit, "Edit")
            .on_hover_text("Drag handles and the goal; drag empty space to pan");
        ui.selectable_value(&mut view.tool, Tool::Draw, "Draw")
            .on_hover_text("Draw a new path freehand on the canvas (mouse, pen or touch)");
    });
    let mut params = session.document().params.clone();
    let changed = ui
        .add(
            Slider::new(
                &mut params.stroke_points,
                MIN_STROKE_POINTS..=MAX_STROKE_POINTS,
            )
            .clamping(SliderClamping::Never)
            .update_while_editing(false)
            .text("points per stroke"),
        )
        .on_hover_text("A drawn stroke is resampled to this many evenly spaced points")
        .changed();
    if changed {
        apply_params(ui, session, view, params);
    }
    ui.horizontal(|ui| {
        ui.label("Goal:");
        let closed = {
            let t = &session.document().trajectory;
            let pts: Vec<[f64; 2]> = t.points().map(|p| [p[0], p[1]]).collect();
            stroke::is_closed(&pts)
        };
        if ui
            .button("at end")
            .on_hover_text("Put g at the path's last point")
            .clicked()
        {
            session
                .apply(Command::PlaceGoal(GoalPlacement::End), None)
                .ok();
        }
        ui.add_enabled_ui(closed, |ui| {
            if ui
                .button("at start")
                .on_hover_text("Closed paths: put g at the first point")
                .on_disabled_hover_text("Only for closed paths")
                .clicked()
            {
                session
                    .apply(Command::PlaceGoal(GoalPlacement::Start), None)
                    .ok();
            }
            if ui
                .button("at origin")
                .on_hover_text("Closed paths: put g at (0, 0), as the paper's circle")
                .on_disabled_hover_text("Only for closed paths")
                .clicked()
            {
                session
                    .apply(Command::PlaceGoal(GoalPlacement::Origin), None)
                    .ok();
            }
        });
    });
}

fn preset_label(preset: Preset) -> &'static str {
    match preset {
        Preset::Convex => "Convex",
        Preset::Concave => "Concave",
        Preset::Circle => "Circle",
        Preset::Heart => "Heart",
        Preset::ElongatedHeart => "Elongated heart",
    }
}

fn weights_ui(ui: &mut Ui, session: &mut Session, view: &mut ViewState) {
    ui.heading("Weights");
    ui.horizontal(|ui| {
        ui.label("For:");
        let mut target = view.target();
        ui.selectable_value(&mut target, Target::Smp, "SMP");
        ui.selectable_value(&mut target, Target::Dmp, "DMP");
        ui.selectable_value(&mut target, Target::Both, "both");
        view.target = Some(target);
    });
    let target = view.target();
    ui.horizontal_wrapped(|ui| {
        let mut act = |ui: &mut Ui, action: WeightAction, tip: &str| {
            if ui.button(action.label()).on_hover_text(tip).clicked() {
                session
                    .apply(Command::Weights { target, action }, None)
                    .ok();
            }
        };
        act(
            ui,
            WeightAction::Learn,
            "Fit the weights to the path (batch learning, Sec. II-C)",
        );
        act(
            ui,
            WeightAction::SampleEq9,
            "Eq. (9): the path sampled at K points, scaled by speed and curvature",
        );
        act(
            ui,
            WeightAction::Scale,
            "The path sampled at K points, times (α_y + β_y)",
        );
        act(
            ui,
            WeightAction::Random {
                seed: view.random_seed,
            },
            "The script's random start, U(−5, 5), from the seed",
        );
        act(
            ui,
            WeightAction::Zero,
            "All zero: both models roll out the unforced system",
        );
    });
    ui.horizontal(|ui| {
        let label = ui.label("random seed");
        ui.add(egui::DragValue::new(&mut view.random_seed).update_while_editing(false))
            .labelled_by(label.id);
    });
    let mut params = session.document().params.clone();
    let before = params.clone();
    egui::ComboBox::from_label("learner")
        .selected_text(params.learner.label())
        .show_ui(ui, |ui| {
            for l in [Learner::Reference, Learner::RolloutFit, Learner::Ridge] {
                ui.selectable_value(&mut params.learner, l, l.label());
            }
        });
    ui.horizontal(|ui| {
        ui.label("learn on")
            .on_hover_text("The samples both models' batch learners fit (the same for both)");
        for grid in [LearningGrid::Script, LearningGrid::Steps] {
            let (label, what) = crate::timing::grid_label(grid);
            ui.selectable_value(&mut params.model.grid, grid, label)
                .on_hover_text(what);
        }
    });
    ui.checkbox(
        &mut params.relearn,
        "re-learn when the path or a parameter changes",
    );
    learned_rank_ui(ui, session);
    if params != before {
        apply_params(ui, session, view, params);
    }
}

/// The last learning's rank of each model's learning problem, beside `K`: where it is below
/// `K`, kernels were wasted (their columns add nothing the others do not).
fn learned_rank_ui(ui: &mut Ui, session: &Session) {
    let derived = session.derived();
    let (dmp, smp) = (
        derived.learned_rank(saddlepath::ModelKind::Dmp),
        derived.learned_rank(saddlepath::ModelKind::Smp),
    );
    if dmp.is_none() && smp.is_none() {
        return;
    }
    let shown = |rank: Option<usize>| rank.map_or_else(|| "—".to_owned(), |r| r.to_string());
    let k = session.document().params.model.kernels;
    ui.label(format!(
        "learned rank of K = {k}: DMP {}, SMP {}",
        shown(dmp),
        shown(smp)
    ))
    .on_hover_text(
        "How many independent columns each learning problem's design matrix has on the path's \
         samples (the batch learning's least squares, Sec. II-C2). Below K, some kernels add nothing the \
         others do not, and the learner took the minimum-norm weights: the paper's DMP widths \
         overlap more as K grows (docs/reference.md §7.1; local widths keep every kernel), and \
         SMP saddles that never become active within the duration all look alike (timing \
         fitted to the duration spreads them over it).",
    );
}

fn parameters_ui(ui: &mut Ui, session: &mut Session, view: &mut ViewState) {
    let mut p = session.document().params.clone();
    let before = p.clone();
    ui.heading("Transformation system (eq. 1)");
    ui.add(
        Slider::new(&mut p.model.kernels, MIN_KERNELS..=MAX_KERNELS)
            .clamping(SliderClamping::Never)
            .update_while_editing(false)
            .text("K kernels"),
    )
    .on_hover_text(format!(
        "The number of kernels of both models ({MIN_KERNELS} to {MAX_KERNELS})"
    ));
    let s = &mut p.model.system;
    ui.add(number(&mut s.alpha_y, 0.1..=40.0, "α_y damping"));
    ui.add(number(&mut s.beta_y, 0.05..=10.0, "β_y stiffness"));
    ui.add(number(&mut s.tau, 0.1..=5.0, "τ time scale"));
    let mut duration = s.duration_secs();
    let mut dt = s.dt_secs;
    let duration_changed = ui
        .add(number(&mut duration, 1.0..=60.0, "duration").suffix(" s"))
        .changed();
    let dt_changed = ui
        .add(
            number(&mut dt, 0.001..=0.05, "dt")
                .logarithmic(true)
                .suffix(" s"),
        )
        .on_hover_text("Integration step; the duration stays, so the number of steps changes")
        .changed();
    if dt_changed || duration_changed {
        s.dt_secs = dt;
        s.steps = crate::document::steps_for(duration, dt);
    }
    ui.label(format!("{} steps", s.steps));

    ui.heading("DMP (eqs. 2–4)");
    ui.add(number(
        &mut p.model.dmp.alpha_x,
        0.05..=5.0,
        "α_x phase decay",
    ));
    egui::ComboBox::from_label("kernel spacing")
        .selected_text(spacing_label(p.model.dmp.spacing))
        .show_ui(ui, |ui| {
            for s in [KernelSpacing::Logarithmic, KernelSpacing::EqualTime] {
                ui.selectable_value(&mut p.model.dmp.spacing, s, spacing_label(s));
            }
        });
    egui::ComboBox::from_label("kernel widths")
        .selected_text(widths_label(p.model.dmp.widths))
        .show_ui(ui, |ui| {
            for w in [KernelWidths::Paper, KernelWidths::Local] {
                ui.selectable_value(&mut p.model.dmp.widths, w, widths_label(w));
            }
        })
        .response
        .on_hover_text(
            "The paper's widths are the same at every K, so at large K the Gaussians overlap \
             and learning slows; local widths follow the spacing (a banded problem, linear in \
             K), but from about K = 200 on 10 s they are narrower than the drift between the \
             paper's learning phase and the rollout's, and the paper's learner misplaces them \
             (docs/reference.md §7.2; the rollout fit does not).",
        );

    ui.heading("SMP (eqs. 5–7)");
    ui.add(number(&mut p.model.smp.alpha, 0.5..=50.0, "α growth rate"));
    ui.add(number(&mut p.model.smp.beta, 0.1..=5.0, "β magnitude"));
    ui.add(number(&mut p.model.smp.nu, 0.5..=5.0, "ν saddle value"));
    ui.add(
        number(&mut p.model.smp.epsilon, 0.0..=1e-2, "ε noise")
            .logarithmic(true)
            .smallest_positive(1e-12),
    );
    ui.horizontal(|ui| {
        let label = ui.label("noise seed");
        ui.add(egui::DragValue::new(&mut p.model.seed).update_while_editing(false))
            .labelled_by(label.id);
    });
    ui.horizontal(|ui| {
        ui.selectable_value(&mut p.model.smp.topology, Topology::Chain, "chain (paper)");
        ui.selectable_value(&mut p.model.smp.topology, Topology::Cycle, "cycle");
    });
    ui.weak(format!(
        "Timing: {}. Per-saddle dwells and α, β, ν: drag a boundary or click a segment on the \
         timeline.",
        crate::timing::label(&p.model.smp.timing)
    ));
    if p != before {
        apply_params(ui, session, view, p);
    }
}

/// A parameter's slider; a typed value applies on Enter or when the field loses focus, not at
/// each key (typing 1000 would otherwise rebuild at 1, 10 and 100 first, and refuse 10000 if
/// the field held a 0 already).
fn number<'a>(value: &'a mut f64, range: std::ops::RangeInclusive<f64>, label: &str) -> Slider<'a> {
    Slider::new(value, range)
        .clamping(SliderClamping::Never)
        .update_while_editing(false)
        .text(label.to_owned())
}

/// Applies edited parameters; while the pointer is down (a slider drag) every change is one
/// undo step.
fn apply_params(
    ui: &Ui,
    session: &mut Session,
    view: &mut ViewState,
    params: crate::document::Params,
) {
    let dragging = ui.input(|i| i.pointer.any_down());
    let gesture = if dragging {
        Some(*view.param_gesture.get_or_insert_with(|| {
            view.next_gesture += 1;
            view.next_gesture
        }))
    } else {
        None
    };
    session.apply(Command::SetParams(params), gesture).ok();
}

/// Closes a slider's gesture once the pointer is released.
pub fn end_param_gesture(ui: &Ui, session: &mut Session, view: &mut ViewState) {
    if view.param_gesture.is_some() && !ui.input(|i| i.pointer.any_down()) {
        view.param_gesture = None;
        session.end_gesture();
    }
}

/// The UI's name for a kernel spacing.
fn spacing_label(spacing: KernelSpacing) -> &'static str {
    match spacing {
        KernelSpacing::Logarithmic => "logarithmic (paper)",
        KernelSpacing::EqualTime => "equal time",
    }
}

/// The UI's name for a width rule.
fn widths_label(widths: KernelWidths) -> &'static str {
    match widths {
        KernelWidths::Paper => "paper's (fixed)",
        KernelWidths::Local => "local (from spacing)",
    }
}
