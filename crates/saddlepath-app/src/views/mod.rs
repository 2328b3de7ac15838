//! The views: small egui functions, one per panel or figure, plus the per-view state that is not
//! part of the document ([`ViewState`]: zoom, layers, the drag in progress).

pub mod about;
pub mod branch;
pub mod canvas;
pub mod costs;
pub mod edge_markers;
pub mod eq9;
pub mod forcing;
pub mod kernels;
pub mod params;
pub mod taskspace;
pub mod timeline;
pub mod transform;
pub mod view3d;

use egui::Color32;
use saddlepath::ModelKind;

use crate::command::{GestureId, Target};
use crate::playback::Playback;

/// Which figure the side panel shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Tab {
    /// Fig. 2: unweighted kernels over time.
    #[default]
    Kernels,
    /// Fig. 5: weighted kernels and the forcing function.
    Forcing,
    /// Fig. 6: forcing function and weights in task space.
    TaskSpace,
    /// Fig. 4: costs of the weight choices.
    Costs,
    /// Fig. 7: eq. (9)'s sampled weights next to the learned ones, and the paper's claim.
    Eq9,
    /// DMP vs SMP in three sentences.
    About,
}

impl Tab {
    /// Every tab, in display order.
    pub const ALL: [Self; 6] = [
        Self::Kernels,
        Self::Forcing,
        Self::TaskSpace,
        Self::Costs,
        Self::Eq9,
        Self::About,
    ];

    /// The tab's label.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::Kernels => "Kernels (Fig. 2)",
            Self::Forcing => "Forcing (Fig. 5)",
            Self::TaskSpace => "Task space (Fig. 6)",
            Self::Costs => "Costs (Fig. 4)",
            Self::Eq9 => "Eq. 9 (Fig. 7)",
            Self::About => "About",
        }
    }
}

/// What the canvas's primary drag on empty space does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Tool {
    /// Drag handles and the goal; drag empty space to pan.
    #[default]
    Edit,
    /// Draw a new path freehand.
    Draw,
}

/// A handle as drawn on the screen this frame (for hit-testing and the web test hook).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandleOnScreen {
    /// Which model's weight.
    pub model: ModelKind,
    /// Kernel index (0-based).
    pub kernel: usize,
    /// Centre in egui points.
    pub pos: egui::Pos2,
}

/// Which layers the canvas draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layers {
    /// The desired path.
    pub path: bool,
    /// The DMP rollout.
    pub dmp: bool,
    /// The SMP rollout.
    pub smp: bool,
    /// The DMP weight handles.
    pub dmp_handles: bool,
    /// The SMP saddle handles.
    pub smp_handles: bool,
}

impl Default for Layers {
    fn default() -> Self {
        Self {
            path: true,
            dmp: true,
            smp: true,
            dmp_handles: true,
            smp_handles: true,
        }
    }
}

/// Per-view state that is not saved with the document.
#[derive(Debug, Clone, Default)]
pub struct ViewState {
    /// The figure tab.
    pub tab: Tab,
    /// What dragging empty canvas does.
    pub tool: Tool,
    /// What the canvas draws.
    pub layers: Layers,
    /// The canvas's pan and zoom, drag in progress and handle positions.
    pub canvas: canvas::CanvasState,
    /// Which models the weight buttons act on.
    pub target: Option<Target>,
    /// The seed of the next "Random" draw.
    pub random_seed: u64,
    /// The dimension (0 = x, 1 = y) Fig. 5 shows.
    pub forcing_dimension: usize,
    /// The import dialog's text, when open.
    pub import_text: Option<String>,
    /// The last share link made.
    pub link: Option<String>,
    /// The open gesture of a parameter slider, if any.
    pub param_gesture: Option<GestureId>,
    /// The next gesture id to hand out.
    pub next_gesture: GestureId,
    /// The current time, play/pause, speed and loop.
    pub playback: Playback,
    /// The timeline strip's selection and layout.
    pub timeline: timeline::TimelineState,
    /// The Fig. 7 view's computation, kept until the path or the parameters change.
    pub fig7: eq9::Fig7Cache,
    /// The SMP's timing (the library's), for the derived state's generation it was made for.
    pub timing: Option<(u64, Result<saddlepath::Timing, String>)>,
    /// The live run that shows a hold.
    pub live: Option<crate::live::LiveRun>,
    /// Set by the Hold/Release button; the app acts on it after the frame's widgets.
    pub hold_requested: bool,
    /// Whether the canvas area shows the 2-D canvas or the 3-D view.
    pub canvas_mode: view3d::CanvasMode,
    /// The 3-D view's camera, drag in progress and handles.
    pub view3d: view3d::View3dState,
    /// A pose document's pose models.
    pub poses: crate::pose_view::PoseCache,
    /// The layout of this frame (chosen from the window's size).
    pub layout: crate::layout::Layout,
    /// Which panels are open (saved with the view preferences).
    pub panels: crate::layout::Panels,
    /// The timeline's height last frame, in points (the one-column layout shares out the rest).
    pub timeline_height: f32,
    /// The layer row's height above the canvas last frame, in points.
    pub layers_height: f32,
    /// Whether the widgets are sized for fingers (a touch screen, or a touch seen).
    pub finger_sized: bool,
    /// The route decided during playback, when the document has a branch.
    pub routes: crate::routes::Decisions,
}

impl ViewState {
    /// Brings the SMP's timing up to date with the session (once per parameter set).
    pub fn refresh_timing(&mut self, session: &crate::session::Session) {
        let generation = session.derived().generation;
        if self.timing.as_ref().is_some_and(|(g, _)| *g == generation) {
            return;
        }
        let derived = session.derived();
        let timing = Ok(derived
            .models()
            .smp
            .timing_of(derived.smp.activations(), &derived.params().system));
        self.timing = Some((generation, timing));
    }

    /// The SMP's timing, when it could be computed.
    #[must_use]
    pub fn smp_timing(&self) -> Option<&saddlepath::Timing> {
        self.timing.as_ref().and_then(|(_, t)| t.as_ref().ok())
    }

    /// A fresh gesture id.
    pub fn new_gesture(&mut self) -> GestureId {
        self.next_gesture += 1;
        self.next_gesture
    }

    /// The target of the weight buttons (both models unless chosen).
    #[must_use]
    pub fn target(&self) -> Target {
        self.target.unwrap_or(Target::Both)
    }
}

/// The desired path's colour.
pub const PATH_COLOUR: Color32 = Color32::from_rgb(40, 40, 40);
/// The DMP's identifying colour (legends, bars).
pub const DMP_COLOUR: Color32 = Color32::from_rgb(214, 96, 32);
/// The SMP's identifying colour (legends, bars).
pub const SMP_COLOUR: Color32 = Color32::from_rgb(30, 110, 200);

/// Kernel `i`'s colour out of `k`: a hue ramp from red to violet, as in the paper's figures.
#[must_use]
pub fn kernel_colour(i: usize, k: usize) -> Color32 {
    let h = if k <= 1 {
        0.0
    } else {
        0.82 * i as f32 / (k - 1) as f32
    };
    egui::ecolor::Hsva::new(h, 0.85, 0.8, 1.0).into()
}

/// Kernel `i`'s colour, dark enough for text on the light panels.
#[must_use]
pub fn kernel_text_colour(i: usize, k: usize) -> Color32 {
    let mut hsva = egui::ecolor::Hsva::from(kernel_colour(i, k));
    hsva.v = 0.55;
    hsva.into()
}

/// A model's display name.
#[must_use]
pub fn model_name(kind: ModelKind) -> &'static str {
    match kind {
        ModelKind::Dmp => "DMP",
        ModelKind::Smp => "SMP",
    }
}

/// Every `stride`-th step so a plot draws at most about `max_points` points.
#[must_use]
pub fn plot_stride(steps: usize, max_points: usize) -> usize {
    steps.div_ceil(max_points.max(1)).max(1)
}

/// The vertical time cursor every time plot draws at the playback time.
#[must_use]
pub fn time_cursor(time_s: f64) -> egui_plot::VLine {
    egui_plot::VLine::new("now", time_s)
        .color(Color32::from_gray(20))
        .width(1.5)
}

/// About how many points a time plot of `K` kernel curves draws in all.
pub const PLOT_BUDGET: usize = 6000;

/// The points of one kernel's curve `scale · φ_i(t)` for a time plot: only where the kernel is
/// above a thousandth of its peak (SMP and DMP kernels are narrow at large `K`), at most about
/// `max(24, budget / K)` points, so a plot of `K` curves stays near `budget` points in all.
#[must_use]
pub fn kernel_points(
    series: &[f64],
    dt_secs: f64,
    scale: f64,
    kernels: usize,
    budget: usize,
) -> Vec<[f64; 2]> {
    let peak = series.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let floor = peak * 1e-3;
    let lo = series.iter().position(|v| v.abs() > floor).unwrap_or(0);
    let hi = series
        .iter()
        .rposition(|v| v.abs() > floor)
        .map_or(series.len(), |i| (i + 2).min(series.len()));
    let lo = lo.saturating_sub(1);
    let stride = plot_stride(hi - lo, (budget / kernels.max(1)).max(24));
    (lo..hi)
        .step_by(stride)
        .map(|s| [(s + 1) as f64 * dt_secs, scale * series[s]])
        .collect()
}

/// A model's identifying colour.
#[must_use]
pub fn model_colour(kind: ModelKind) -> Color32 {
    match kind {
        ModelKind::Dmp => DMP_COLOUR,
        ModelKind::Smp => SMP_COLOUR,
    }
}

/// What is true at the playback time: the sample, the active saddle and each model's position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Now {
    /// Movement time in seconds.
    pub time_s: f64,
    /// The rollout sample shown (`round(t / dt)`).
    pub sample: usize,
    /// The SMP saddle with the largest activation.
    pub active: usize,
    /// The SMP end effector.
    pub smp: [f64; 2],
    /// The DMP end effector.
    pub dmp: [f64; 2],
    /// The saddle held (the live run's), if any.
    pub held: Option<usize>,
}

impl Now {
    /// One model's end effector.
    #[must_use]
    pub fn position(&self, kind: ModelKind) -> [f64; 2] {
        match kind {
            ModelKind::Dmp => self.dmp,
            ModelKind::Smp => self.smp,
        }
    }
}

/// The state at the playback time, read from the rollouts.
#[must_use]
pub fn now(session: &crate::session::Session, view: &ViewState) -> Now {
    let system = &session.document().params.model.system;
    let sample = view.playback.sample(system.dt_secs, system.steps);
    let derived = session.derived();
    let at = |kind: ModelKind| {
        let r = derived.model(kind).linear.rollout();
        let s = sample.min(r.steps());
        [r.position(0)[s], r.position(1)[s]]
    };
    let (smp, active) = match (&view.live, branch::shown_run(session, view)) {
        (Some(live), _) => (live.position(), live.active()),
        // With a branch the SMP is the network, on the route decided.
        (None, Some(run)) => (
            run.position(sample),
            timeline::active_at(&run.dominant, sample),
        ),
        (None, None) => (
            at(ModelKind::Smp),
            timeline::active_at(&derived.smp.dominant, sample),
        ),
    };
    Now {
        time_s: view.playback.time_s,
        sample,
        active,
        smp,
        dmp: at(ModelKind::Dmp),
        held: view.live.as_ref().and_then(crate::live::LiveRun::held),
    }
}

/// For each SMP saddle, whether it is ever the largest activation in the movement (the
/// library's measured timing; all true until it is known).
#[must_use]
pub fn ever_active(session: &crate::session::Session, view: &ViewState) -> Vec<bool> {
    let k = session.document().params.model.kernels;
    match view.smp_timing() {
        Some(t) if t.saddles.len() == k => t.saddles.iter().map(|s| s.enter_s.is_some()).collect(),
        _ => vec![true; k],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernel_points_keep_the_bump_and_stay_within_budget() {
        // A bump at steps 400..=500 of 1000, zero elsewhere.
        let series: Vec<f64> = (0..1000)
            .map(|s| if (400..=500).contains(&s) { 1.0 } else { 0.0 })
            .collect();
        let pts = kernel_points(&series, 0.01, 2.0, 100, 6000);
        assert!(pts.len() <= 60, "{} points", pts.len());
        assert!(
            pts.first().is_some_and(|p| p[1] == 0.0),
            "starts just before the bump"
        );
        assert!(pts.iter().any(|p| p[1] == 2.0), "scaled");
        let t0 = pts.first().map_or(0.0, |p| p[0]);
        assert!((t0 - 4.0).abs() < 0.02, "from the bump's start: {t0}");
        assert!(
            kernel_points(&[0.0; 10], 0.01, 1.0, 1, 100).len() <= 10,
            "all zero"
        );
    }
}
