//! The web test hook's `state()`: what a person sees, as JSON.

use super::*;

impl SaddlepathApp {
    /// The web test hook's `state()`: a small JSON summary (see `web.rs` for the fields).
    /// Handle positions are CSS pixels relative to the page: egui points × `zoom`, plus the
    /// canvas's offset on the page.
    #[must_use]
    pub fn state_json(&self, offset: [f64; 2]) -> String {
        let zoom = self
            .ctx
            .as_ref()
            .map_or(1.0, |c| f64::from(c.zoom_factor()));
        let doc = self.session.document();
        let derived = self.session.derived();
        let now = views::now(&self.session, &self.view);
        let timing = self.view.smp_timing();
        let strip_y = self
            .view
            .timeline
            .rect
            .map_or(0.0, |r| f64::from(r.center().y));
        let boundaries: Vec<_> = self
            .view
            .timeline
            .boundaries
            .iter()
            .map(|(saddle, x)| {
                json!({
                    "saddle": saddle,
                    "x": offset[0] + f64::from(*x) * zoom,
                    "y": offset[1] + strip_y * zoom,
                })
            })
            .collect();
        let model = |kind: ModelKind| {
            let view = derived.model(kind);
            let c = view.cost;
            json!({
                "weights": doc.weights(kind).rows().map(<[f64]>::to_vec).collect::<Vec<_>>(),
                "cost": {
                    "total": c.total, "goal": c.goal, "velocity": c.velocity,
                    "acceleration": c.acceleration, "trajectory": c.trajectory,
                },
                "rollout_end": view.linear.rollout().end(),
            })
        };
        let handles: Vec<_> = self
            .view
            .canvas
            .handles
            .iter()
            .map(|h| {
                json!({
                    "model": h.model.name(),
                    "kernel": h.kernel,
                    "x": offset[0] + f64::from(h.pos.x) * zoom,
                    "y": offset[1] + f64::from(h.pos.y) * zoom,
                })
            })
            .collect();
        json!({
            "revision": self.session.revision(),
            "kernels": doc.params.kernels(),
            "duration_s": doc.params.model.system.duration_secs(),
            "timing": crate::timing::label(&doc.params.model.smp.timing),
            "goal": doc.goal(),
            "trajectory": doc.trajectory.points().map(<[f64]>::to_vec).collect::<Vec<_>>(),
            "dmp": model(ModelKind::Dmp),
            "smp": model(ModelKind::Smp),
            "handles": handles,
            "goal_screen": self.view.canvas.goal.map(|g| json!({
                "x": offset[0] + f64::from(g.x) * zoom,
                "y": offset[1] + f64::from(g.y) * zoom,
            })),
            "branch_end_screen": self.view.canvas.branch_end.map(|g| json!({
                "x": offset[0] + f64::from(g.x) * zoom,
                "y": offset[1] + f64::from(g.y) * zoom,
            })),
            "last_update_ms": self.session.last_update_ms(),
            "longest_piece_ms": self.session.last_longest_piece_ms(),
            "longest_piece_stage": self.session.last_longest_stage(),
            "saddles": (0..doc.params.model.kernels)
                .map(|i| doc.handle(ModelKind::Smp, i))
                .collect::<Vec<_>>(),
            "position": { "smp": now.smp, "dmp": now.dmp },
            "boundaries": boundaries,
            "time": now.time_s,
            "playing": self.view.playback.playing,
            "active_saddle": now.active,
            "held": now.held,
            "dwell": {
                "predicted": timing.iter().flat_map(|t| &t.saddles).map(|s| s.predicted_s).collect::<Vec<_>>(),
                "measured": timing.iter().flat_map(|t| &t.saddles).map(|s| s.measured_s).collect::<Vec<_>>(),
            },
            "frame_ms": self.frames.median_ms(),
            "learned_rank": {
                "dmp": derived.learned_rank(ModelKind::Dmp),
                "smp": derived.learned_rank(ModelKind::Smp),
            },
            "busy": self.session.is_busy(),
            "view3d": self.view3d_json(offset, zoom),
            "layout": self.view.layout.name(),
            "canvas_rect": self.view.canvas.rect.map(|r| json!({
                "x": offset[0] + f64::from(r.min.x) * zoom,
                "y": offset[1] + f64::from(r.min.y) * zoom,
                "w": f64::from(r.width()) * zoom,
                "h": f64::from(r.height()) * zoom,
            })),
            "panels": {
                "parameters": self.view.panels.parameters,
                "figures": self.view.panels.figures,
                "column_tab": match self.view.panels.column_tab {
                    ColumnTab::None => "none",
                    ColumnTab::Parameters => "parameters",
                    ColumnTab::Figures => "figures",
                },
            },
            "canvas_view": self.view.canvas.view.map(|m| [m.min[0], m.min[1], m.max[0], m.max[1]]),
            "touch": self.view.canvas.touch,
            "fingers": self.view.canvas.pinch.fingers.len(),
            "routes": views::branch::state_json(&self.session, &self.view),
        })
        .to_string()
    }
}
