//! Under the canvas: the transport (play/pause, the time slider, speed, loop, hold), the current
//! values, and the timeline strip, the SMP's saddle sequence in time.
//!
//! Saddle `i`'s segment runs from the time it becomes the largest activation to the time the next
//! one does (the dwell, `docs/reference.md` §6.1). Scrubbing moves the view's time only: it is
//! never an edit.

use egui::{Align2, Color32, FontId, Pos2, Rect, Sense, Stroke, Ui, Vec2, pos2};

use super::{DMP_COLOUR, SMP_COLOUR, ViewState, kernel_colour};
use crate::command::{Command, GestureId};
use crate::error::{AppError, AppResult};
use crate::playback::{MAX_SPEED, MIN_SPEED, SPEEDS};
use crate::session::{Session, Status};
use saddlepath::TimingChoice;

/// The strip's height in points.
pub const STRIP_HEIGHT: f32 = 30.0;

/// The strip's height in points when the app is sized for fingers.
pub const TOUCH_STRIP_HEIGHT: f32 = 40.0;

/// Pointer distance (points) within which a segment boundary is grabbed.
pub const BOUNDARY_GRAB: f32 = 5.0;

/// Finger distance (points) within which a segment boundary is grabbed.
pub const TOUCH_BOUNDARY_GRAB: f32 = 14.0;

/// One segment of the strip: `saddle` has the largest activation from `start_s` to `end_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Run {
    /// The saddle (0-based).
    pub saddle: usize,
    /// When it becomes the largest activation, in seconds.
    pub start_s: f64,
    /// When the next one does (or the rollout ends), in seconds.
    pub end_s: f64,
}

/// The strip's state that lives between frames.
#[derive(Debug, Clone, Default)]
pub struct TimelineState {
    /// The saddle whose timing the editor shows.
    pub selected: Option<usize>,
    /// The strip's rectangle this frame.
    pub rect: Option<Rect>,
    /// The segment boundaries drawn this frame: `(saddle ending there, screen x)`.
    pub boundaries: Vec<(usize, f32)>,
    /// A boundary being dragged.
    pub drag: Option<BoundaryDrag>,
}

/// A drag of the boundary at the end of `saddle`'s segment: its dwell follows the pointer, and
/// the release is one command (one undo step).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundaryDrag {
    /// The saddle whose segment ends at the boundary.
    pub saddle: usize,
    /// Its dwell when the drag began (s).
    pub from_dwell_s: f64,
    /// The boundary's screen x when the drag began.
    pub from_x: f32,
    /// The pointer's screen x now.
    pub x: f32,
}

/// The shortest dwell a drag or a typed value asks for (s).
pub const MIN_DWELL_S: f64 = 0.05;

/// Each saddle's dwell to start an edit from: the document's own request if it has one, else the
/// measured dwell (the predicted one for a saddle that is never active).
#[must_use]
pub fn base_dwells(session: &Session, view: &ViewState) -> Option<Vec<f64>> {
    let k = session.document().params.model.kernels;
    match &session.document().params.model.smp.timing {
        TimingChoice::PerSaddle(v) if v.len() == k => Some(v.clone()),
        TimingChoice::Uniform(t) => Some(vec![*t; k]),
        _ => view.smp_timing().filter(|t| t.saddles.len() == k).map(|t| {
            t.saddles
                .iter()
                .map(|s| {
                    if s.measured_s > 0.0 {
                        s.measured_s
                    } else {
                        s.predicted_s.max(MIN_DWELL_S)
                    }
                })
                .collect()
        }),
    }
}

/// Asks for saddle `saddle` to dwell `seconds` (the others keep theirs): one
/// [`Command::SetParams`] with per-saddle dwells, designed by the library.
///
/// # Errors
/// For a saddle out of range, a dwell that is not finite and positive, a timing not known yet,
/// or a design the library refuses; the status line says why and nothing changes.
pub fn set_dwell(
    session: &mut Session,
    view: &ViewState,
    saddle: usize,
    seconds: f64,
    gesture: Option<GestureId>,
) -> AppResult<()> {
    let k = session.document().params.model.kernels;
    let checked = if saddle >= k {
        Err(AppError::Invalid(format!(
            "there is no saddle {} (K = {k})",
            saddle + 1
        )))
    } else if !(seconds.is_finite() && seconds > 0.0) {
        Err(AppError::Invalid(format!(
            "a dwell must be a positive number of seconds, got {seconds}"
        )))
    } else {
        base_dwells(session, view)
            .ok_or_else(|| AppError::Invalid("the SMP's timing is not known yet".into()))
    };
    let mut dwells = match checked {
        Ok(d) => d,
        Err(e) => {
            session.set_status(Status::Error(format!("Dwell refused: {e}")));
            return Err(e);
        }
    };
    dwells[saddle] = seconds;
    let mut params = session.document().params.clone();
    params.model.smp.timing = TimingChoice::PerSaddle(dwells);
    session.apply(Command::SetParams(params), gesture)
}

/// Sets the document's timing choice (one command).
fn set_timing(session: &mut Session, timing: TimingChoice, paper_saddles: bool) {
    let mut params = session.document().params.clone();
    if paper_saddles {
        params.model.smp = saddlepath::SmpParams {
            topology: params.model.smp.topology,
            ..saddlepath::SmpParams::default()
        };
    }
    params.model.smp.timing = timing;
    session.apply(Command::SetParams(params), None).ok();
}

/// The runs of `dominant`, where `dominant[j]` is the largest activation after step `j + 1`:
/// sample `s` is at `s · dt`, so a run of steps `j0..=j1` spans `j0 · dt` to `(j1 + 1) · dt`.
#[must_use]
pub fn runs(dominant: &[usize], dt_secs: f64) -> Vec<Run> {
    let mut out: Vec<Run> = Vec::new();
    for (j, &saddle) in dominant.iter().enumerate() {
        let end_s = (j + 1) as f64 * dt_secs;
        match out.last_mut() {
            Some(run) if run.saddle == saddle => run.end_s = end_s,
            _ => out.push(Run {
                saddle,
                start_s: j as f64 * dt_secs,
                end_s,
            }),
        }
    }
    out
}

/// The saddle with the largest activation at rollout sample `sample` (sample 0 shows the first
/// step's).
#[must_use]
pub fn active_at(dominant: &[usize], sample: usize) -> usize {
    dominant
        .get(sample.saturating_sub(1))
        .or_else(|| dominant.last())
        .copied()
        .unwrap_or(0)
}

/// Play/pause, the time slider, speed, loop and the current values.
/// Below the desktop layout the row wraps, the slider on a line of its own when the row is
/// narrow.
pub fn transport_ui(
    ui: &mut Ui,
    session: &Session,
    view: &mut ViewState,
    layout: crate::layout::Layout,
) {
    let duration = session.document().params.model.system.duration_secs();
    let wide = layout == crate::layout::Layout::Wide;
    let row = |ui: &mut Ui, add: &mut dyn FnMut(&mut Ui)| {
        if wide {
            ui.horizontal(|ui| add(ui));
        } else {
            ui.horizontal_wrapped(|ui| add(ui));
        }
    };
    row(ui, &mut |ui: &mut Ui| {
        let playing = view.playback.playing;
        if ui
            .button(if playing { "Pause" } else { "Play" })
            .on_hover_text("Space")
            .clicked()
        {
            view.playback.toggle(duration);
        }
        let held = view.live.as_ref().and_then(crate::live::LiveRun::held);
        let hold_label = if held.is_some() { "Release" } else { "Hold" };
        if ui
            .button(hold_label)
            .on_hover_text(
                "H: hold the SMP's channel at the active saddle (eq. 6's input) while time runs on; the DMP has no such input and goes on",
            )
            .clicked()
        {
            view.hold_requested = true;
        }
        ui.add_space(4.0);
        let mut t = view.playback.time_s;
        let slider_width = if wide || ui.available_width() >= 520.0 {
            (ui.available_width() - 260.0).max(120.0)
        } else {
            // Its own line (a slider is not wrapped by itself: it is wider than it says), the
            // whole width less the margins.
            ui.end_row();
            (ui.max_rect().width() - 16.0).max(100.0)
        };
        ui.spacing_mut().slider_width = slider_width;
        let response = ui
            .add(
                egui::Slider::new(&mut t, 0.0..=duration.max(1e-9))
                    .show_value(false)
                    .text(""),
            )
            .on_hover_text("Drag to scrub · Left/Right arrow: step 0.1 s · Home/End");
        if response.changed() {
            view.playback.seek(t, duration);
        }
        if response.dragged() {
            view.playback.pause();
        }
        ui.monospace(format!("{:5.2} / {duration:.2} s", view.playback.time_s));
        let speed = &mut view.playback.prefs.speed;
        egui::ComboBox::from_id_salt("speed")
            .width(58.0)
            .selected_text(format!("{speed}×"))
            .show_ui(ui, |ui| {
                for s in SPEEDS {
                    ui.selectable_value(speed, s, format!("{s}×"));
                }
            })
            .response
            .on_hover_text(format!("Playback speed, {MIN_SPEED}× to {MAX_SPEED}×"));
        if session.document().params.model.smp.topology == saddlepath::Topology::Cycle {
            let mut always = true;
            ui.add_enabled(false, egui::Checkbox::new(&mut always, "loop"))
                .on_disabled_hover_text("A cycle plays continuously: it always loops");
        } else {
            ui.checkbox(&mut view.playback.prefs.looped, "loop")
                .on_hover_text("Start again at 0 at the end");
        }
    });
    readout_ui(ui, session, view);
}

fn readout_ui(ui: &mut Ui, session: &Session, view: &ViewState) {
    let now = super::now(session, view);
    let k = session.document().params.model.kernels;
    ui.horizontal_wrapped(|ui| {
        ui.monospace(format!("t = {:.2} s", now.time_s));
        ui.separator();
        ui.colored_label(
            super::kernel_text_colour(now.active, k),
            format!("saddle {} active", now.active + 1),
        );
        if let Some(held) = now.held {
            ui.colored_label(
                Color32::from_rgb(200, 30, 30),
                format!("(held at saddle {})", held + 1),
            );
        }
        ui.separator();
        ui.colored_label(
            SMP_COLOUR,
            format!("SMP ({:.3}, {:.3})", now.smp[0], now.smp[1]),
        );
        ui.colored_label(
            DMP_COLOUR,
            format!("DMP ({:.3}, {:.3})", now.dmp[0], now.dmp[1]),
        );
    });
}

/// The strip: one coloured segment per run of the active saddle, the time cursor, and the
/// boundaries. Clicking a segment selects its saddle and moves the time there.
pub fn strip_ui(ui: &mut Ui, session: &mut Session, view: &mut ViewState) {
    let system = session.document().params.model.system;
    let duration = system.duration_secs();
    let k = session.document().params.model.kernels;
    let runs = runs(&session.derived().smp.dominant, system.dt_secs);
    let width = ui.available_width().max(100.0);
    let (response, painter) =
        // Drag only (a tap is a drag that did not move): a press scrubs at once, and egui's
        // press-and-hold on a clickable widget (a touch screen's right click) cannot end it.
        ui.allocate_painter(Vec2::new(width, strip_height(view)), Sense::drag());
    let rect = response.rect;
    view.timeline.rect = Some(rect);
    let x_of = |t: f64| rect.left() + (t / duration.max(1e-9)) as f32 * rect.width();
    let t_of = |x: f32| f64::from((x - rect.left()) / rect.width().max(1.0)) * duration;
    painter.rect_filled(rect, 2.0, Color32::from_gray(235));
    let font = FontId::proportional(10.0);
    view.timeline.boundaries.clear();
    for (n, run) in runs.iter().enumerate() {
        let seg = Rect::from_min_max(
            pos2(x_of(run.start_s), rect.top()),
            pos2(x_of(run.end_s), rect.bottom()),
        );
        let selected = view.timeline.selected == Some(run.saddle);
        painter.rect_filled(
            seg.shrink2(Vec2::new(0.5, 0.0)),
            0.0,
            kernel_colour(run.saddle, k),
        );
        if selected {
            painter.rect_stroke(
                seg.shrink(1.0),
                0.0,
                Stroke::new(2.0, Color32::BLACK),
                egui::StrokeKind::Inside,
            );
        }
        let label = format!("{}", run.saddle + 1);
        if seg.width() > 7.0 * label.len() as f32 + 4.0 {
            painter.text(
                seg.center(),
                Align2::CENTER_CENTER,
                label,
                font.clone(),
                Color32::WHITE,
            );
        }
        if n + 1 < runs.len() {
            view.timeline.boundaries.push((run.saddle, seg.right()));
        }
    }
    super::branch::timeline_marks(&painter, rect, duration, session);
    // The time cursor.
    let x = x_of(view.playback.time_s);
    painter.line_segment(
        [pos2(x, rect.top() - 3.0), pos2(x, rect.bottom() + 3.0)],
        Stroke::new(2.0, Color32::BLACK),
    );
    let origin = ui.input(|i| i.pointer.press_origin());
    let grab = if view.canvas.touch {
        TOUCH_BOUNDARY_GRAB
    } else {
        BOUNDARY_GRAB
    };
    if response.drag_started()
        && let Some(origin) = origin
        && let Some((saddle, bx)) = boundary_within(&view.timeline, origin, grab)
        && let Some(base) = base_dwells(session, view)
    {
        view.timeline.drag = Some(BoundaryDrag {
            saddle,
            from_dwell_s: base[saddle],
            from_x: bx,
            x: bx,
        });
        view.timeline.selected = Some(saddle);
        view.playback.pause();
    }
    let boundary_drag = view.timeline.drag.is_some();
    if let Some(drag) = &mut view.timeline.drag {
        if let Some(p) = response.interact_pointer_pos() {
            drag.x = p.x.clamp(rect.left(), rect.right());
        }
        let dwell = (drag.from_dwell_s + t_of(drag.x) - t_of(drag.from_x)).max(MIN_DWELL_S);
        painter.line_segment(
            [
                pos2(drag.x, rect.top() - 4.0),
                pos2(drag.x, rect.bottom() + 4.0),
            ],
            Stroke::new(3.0, Color32::from_rgb(200, 30, 30)),
        );
        painter.text(
            pos2(drag.x + 4.0, rect.top() + 2.0),
            Align2::LEFT_TOP,
            format!(
                "saddle {}: {:.2} s to {dwell:.2} s",
                drag.saddle + 1,
                drag.from_dwell_s
            ),
            FontId::proportional(11.0),
            Color32::BLACK,
        );
        if response.drag_stopped() {
            let (saddle, moved) = (drag.saddle, (drag.x - drag.from_x).abs() > 0.5);
            view.timeline.drag = None;
            if moved {
                // One command for the whole drag: one undo step. A refusal is on the status line.
                set_dwell(session, view, saddle, dwell, None).ok();
            }
        }
    } else if response.hovered()
        && ui
            .input(|i| i.pointer.hover_pos())
            .is_some_and(|p| boundary_near(&view.timeline, p).is_some())
    {
        ui.ctx().set_cursor_icon(egui::CursorIcon::ResizeHorizontal);
    }
    // A tap: released within a few points of the press.
    let tapped = response.drag_stopped()
        && origin
            .zip(response.interact_pointer_pos())
            .is_some_and(|(o, p)| o.distance(p) <= super::canvas::TAP_DISTANCE);
    if !boundary_drag
        && (tapped || response.dragged())
        && let Some(p) = response.interact_pointer_pos()
    {
        // Scrub: the time follows the pointer; a tap also selects the saddle under it.
        let t = t_of(p.x);
        view.playback.pause();
        view.playback.seek(t, duration);
        if tapped {
            view.timeline.selected = runs
                .iter()
                .find(|r| r.start_s <= t && t <= r.end_s)
                .map(|r| r.saddle);
        }
    }
    let never: Vec<usize> = (0..k)
        .filter(|i| !runs.iter().any(|r| r.saddle == *i))
        .collect();
    if !never.is_empty() {
        ui.colored_label(
            ui.visuals().warn_fg_color,
            format!(
                "{} of {k} saddles are never active in {duration:.1} s: {}",
                never.len(),
                list_saddles(&never)
            ),
        );
    }
}

/// The timing row under the strip: the timing choice with its two one-click choices, and the
/// selected saddle's predicted and measured dwell with its dwell and `α, β, ν` to type.
pub fn saddle_editor_ui(ui: &mut Ui, session: &mut Session, view: &mut ViewState) {
    let k = session.document().params.model.kernels;
    let timing = session.document().params.model.smp.timing.clone();
    let wide = view.layout == crate::layout::Layout::Wide;
    let row = |ui: &mut Ui, add: &mut dyn FnMut(&mut Ui)| {
        if wide {
            ui.horizontal(|ui| add(ui));
        } else {
            ui.horizontal_wrapped(|ui| add(ui));
        }
    };
    row(ui, &mut |ui: &mut Ui| {
        ui.label(format!("SMP timing: {}", crate::timing::label(&timing)));
        if ui
            .selectable_label(
                timing == TimingChoice::FitDuration,
                format!("Fit {k} saddles to the duration"),
            )
            .on_hover_text("Design α_i so that every saddle dwells duration / K (the default unless K = 10 and 10 s)")
            .clicked()
        {
            set_timing(session, TimingChoice::FitDuration, false);
        }
        let paper = timing == TimingChoice::Parameters
            && session.document().params.model.smp.alpha == saddlepath::SmpParams::default().alpha;
        if ui
            .selectable_label(paper, "Paper's parameters")
            .on_hover_text(
                "α = 10, β = 1, ν = 1.2 for every saddle: about 1.1 s a saddle, whatever K",
            )
            .clicked()
        {
            set_timing(session, TimingChoice::Parameters, true);
        }
    });
    let Some(i) = view.timeline.selected.filter(|i| *i < k) else {
        ui.weak("Click a segment to see its saddle's timing; drag a boundary to change a dwell.");
        return;
    };
    let Some(st) = view.smp_timing().and_then(|t| t.saddles.get(i)).cloned() else {
        return;
    };
    let mut edit: Option<TimingChoice> = None;
    let mut dwell: Option<f64> = None;
    ui.horizontal_wrapped(|ui| {
        ui.colored_label(super::kernel_text_colour(i, k), format!("Saddle {}", i + 1));
        match st.enter_s {
            Some(t) => ui.label(format!("enters at {t:.2} s")),
            None => ui.colored_label(ui.visuals().warn_fg_color, "never active"),
        };
        ui.label(format!(
            "dwell: predicted {:.2} s, measured {:.2} s",
            st.predicted_s, st.measured_s
        ));
        ui.separator();
        let mut value = st.measured_s.max(MIN_DWELL_S);
        let r = ui.add(
            egui::DragValue::new(&mut value)
                .range(MIN_DWELL_S..=60.0)
                .speed(0.01)
                .suffix(" s")
                .prefix("dwell "),
        );
        if (r.drag_stopped() || r.lost_focus()) && (value - st.measured_s).abs() > 1e-9 {
            dwell = Some(value);
        }
        let mut values = [st.alpha, st.beta, st.nu];
        let mut changed = false;
        for (v, name) in values.iter_mut().zip(["α ", "β ", "ν "]) {
            let r = ui.add(
                egui::DragValue::new(v)
                    .range(1e-3..=1e3)
                    .speed(0.01)
                    .prefix(name),
            );
            changed |= r.drag_stopped() || r.lost_focus();
        }
        if changed && values != [st.alpha, st.beta, st.nu] {
            let all = view.smp_timing().map(|t| &t.saddles);
            if let Some(all) = all {
                let mut alpha: Vec<f64> = all.iter().map(|s| s.alpha).collect();
                let mut beta: Vec<f64> = all.iter().map(|s| s.beta).collect();
                let mut nu: Vec<f64> = all.iter().map(|s| s.nu).collect();
                [alpha[i], beta[i], nu[i]] = values;
                edit = Some(TimingChoice::Saddles { alpha, beta, nu });
            }
        }
    });
    if let Some(seconds) = dwell {
        set_dwell(session, view, i, seconds, None).ok();
    }
    if let Some(choice) = edit {
        set_timing(session, choice, false);
    }
}

/// `[0, 1, 2, 5]` as "1-3, 6" (1-based).
#[must_use]
pub fn list_saddles(saddles: &[usize]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < saddles.len() {
        let start = saddles[i];
        let mut end = start;
        while i + 1 < saddles.len() && saddles[i + 1] == end + 1 {
            i += 1;
            end = saddles[i];
        }
        parts.push(if end > start {
            format!("{}-{}", start + 1, end + 1)
        } else {
            format!("{}", start + 1)
        });
        i += 1;
    }
    parts.join(", ")
}

/// The screen x of the boundary nearest `pos` within [`BOUNDARY_GRAB`], with the saddle ending there.
#[must_use]
pub fn boundary_near(state: &TimelineState, pos: Pos2) -> Option<(usize, f32)> {
    boundary_within(state, pos, BOUNDARY_GRAB)
}

/// The strip's height: taller when sized for fingers.
#[must_use]
pub fn strip_height(view: &ViewState) -> f32 {
    if view.finger_sized {
        TOUCH_STRIP_HEIGHT
    } else {
        STRIP_HEIGHT
    }
}

/// As [`boundary_near`], within `grab` points.
#[must_use]
pub fn boundary_within(state: &TimelineState, pos: Pos2, grab: f32) -> Option<(usize, f32)> {
    let rect = state.rect?;
    if !rect.expand(3.0).contains(pos) {
        return None;
    }
    state
        .boundaries
        .iter()
        .filter(|(_, x)| (x - pos.x).abs() <= grab)
        .min_by(|a, b| (a.1 - pos.x).abs().total_cmp(&(b.1 - pos.x).abs()))
        .copied()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_follow_the_dominant_saddle() {
        let r = runs(&[0, 0, 1, 1, 1, 2], 0.5);
        assert_eq!(
            r,
            vec![
                Run {
                    saddle: 0,
                    start_s: 0.0,
                    end_s: 1.0
                },
                Run {
                    saddle: 1,
                    start_s: 1.0,
                    end_s: 2.5
                },
                Run {
                    saddle: 2,
                    start_s: 2.5,
                    end_s: 3.0
                },
            ]
        );
        let total: f64 = r.iter().map(|x| x.end_s - x.start_s).sum();
        assert!((total - 3.0).abs() < 1e-12, "the runs tile the duration");
    }

    #[test]
    fn the_active_saddle_at_a_sample() {
        let d = [0, 0, 1, 2];
        assert_eq!(active_at(&d, 0), 0);
        assert_eq!(active_at(&d, 3), 1);
        assert_eq!(active_at(&d, 4), 2);
        assert_eq!(active_at(&d, 99), 2, "past the end: the last");
        assert_eq!(active_at(&[], 3), 0, "no steps");
    }

    #[test]
    fn saddle_lists_are_compact() {
        assert_eq!(list_saddles(&[0, 1, 2, 5, 7, 8]), "1-3, 6, 8-9");
        assert_eq!(list_saddles(&[]), "");
    }
}
