//! The canvas's painting: the grid, the path and rollouts, the time markers, the handles (and
//! those off the view), the goal and the legend, each from the model through the frame's
//! [`ScreenFromModel`].

use super::*;

pub(super) fn paint_grid(painter: &egui::Painter, t: &ScreenFromModel) {
    let visible = t.visible();
    let span = (visible.max[0] - visible.min[0]).max(visible.max[1] - visible.min[1]);
    let step = nice_step(span / 8.0);
    let grid = Stroke::new(1.0, Color32::from_gray(232));
    let axis = Stroke::new(1.0, Color32::from_gray(190));
    let font = FontId::proportional(10.0);
    let label = Color32::from_gray(140);
    let r = t.screen;
    let mut x = (visible.min[0] / step).floor() * step;
    while x <= visible.max[0] {
        let sx = t.screen([x, 0.0]).x;
        let stroke = if x.abs() < step * 1e-6 { axis } else { grid };
        painter.line_segment([pos2(sx, r.top()), pos2(sx, r.bottom())], stroke);
        painter.text(
            pos2(sx + 2.0, r.bottom() - 2.0),
            Align2::LEFT_BOTTOM,
            trim(x),
            font.clone(),
            label,
        );
        x += step;
    }
    let mut y = (visible.min[1] / step).floor() * step;
    while y <= visible.max[1] {
        let sy = t.screen([0.0, y]).y;
        let stroke = if y.abs() < step * 1e-6 { axis } else { grid };
        painter.line_segment([pos2(r.left(), sy), pos2(r.right(), sy)], stroke);
        painter.text(
            pos2(r.left() + 2.0, sy - 1.0),
            Align2::LEFT_BOTTOM,
            trim(y),
            font.clone(),
            label,
        );
        y += step;
    }
}

pub(super) fn nice_step(raw: f64) -> f64 {
    if raw.is_nan() || raw <= 0.0 || !raw.is_finite() {
        return 1.0;
    }
    let magnitude = 10f64.powf(raw.log10().floor());
    let f = raw / magnitude;
    magnitude
        * if f < 1.5 {
            1.0
        } else if f < 3.5 {
            2.0
        } else if f < 7.5 {
            5.0
        } else {
            10.0
        }
}

pub(super) fn trim(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

pub(super) fn paint_scene(
    painter: &egui::Painter,
    session: &Session,
    view: &ViewState,
    t: &ScreenFromModel,
) {
    let doc = session.document();
    if view.layers.path {
        let pts: Vec<Pos2> = doc
            .trajectory
            .points()
            .map(|p| t.screen([p[0], p[1]]))
            .collect();
        painter.add(Shape::line(
            pts.clone(),
            Stroke::new(4.0, Color32::from_gray(200)),
        ));
        painter.add(Shape::line(pts.clone(), Stroke::new(1.5, PATH_COLOUR)));
        for p in pts {
            painter.circle_filled(p, 1.8, PATH_COLOUR);
        }
    }
    for (kind, shown) in [
        (ModelKind::Dmp, view.layers.dmp),
        // With a branch, the SMP is drawn as its routes (`super::branch`).
        (
            ModelKind::Smp,
            view.layers.smp && session.derived().routes.is_none(),
        ),
    ] {
        if shown {
            paint_rollout(painter, session, kind, t);
        }
    }
}

/// A rollout as runs of segments, each run in the colour of the kernel dominating it. The SMP is
/// solid and thick, the DMP dashed and thin.
pub(super) fn paint_rollout(
    painter: &egui::Painter,
    session: &Session,
    kind: ModelKind,
    t: &ScreenFromModel,
) {
    let view = session.derived().model(kind);
    let r = view.linear.rollout();
    let k = session.document().params.kernels();
    let n = r.steps();
    let (x, y) = (r.position(0), r.position(1));
    let mut run: Vec<Pos2> = Vec::new();
    let mut run_kernel = view.dominant.first().copied().unwrap_or(0);
    let flush = |run: &mut Vec<Pos2>, kernel: usize| {
        if run.len() < 2 {
            return;
        }
        let colour = kernel_colour(kernel, k);
        match kind {
            ModelKind::Smp => {
                painter.add(Shape::line(std::mem::take(run), Stroke::new(3.0, colour)));
            }
            ModelKind::Dmp => {
                painter.extend(Shape::dashed_line(run, Stroke::new(2.0, colour), 6.0, 4.0));
                run.clear();
            }
        }
    };
    for step in 0..=n {
        let kernel = view
            .dominant
            .get(step.saturating_sub(1))
            .copied()
            .unwrap_or(run_kernel);
        let p = t.screen([x[step], y[step]]);
        if kernel != run_kernel {
            run.push(p);
            let last = p;
            flush(&mut run, run_kernel);
            run.clear();
            run.push(last);
            run_kernel = kernel;
        } else {
            run.push(p);
        }
    }
    flush(&mut run, run_kernel);
    let end = t.screen([x[n], y[n]]);
    painter.circle_stroke(end, 4.0, Stroke::new(1.5, crate::views::model_colour(kind)));
}

/// At the playback time: a marker on each shown rollout (the end effector) and a ring around the
/// active saddle.
pub(super) fn paint_now(
    painter: &egui::Painter,
    session: &Session,
    view: &ViewState,
    t: &ScreenFromModel,
    handles: &[HandleOnScreen],
) {
    let now = crate::views::now(session, view);
    if let Some(live) = &view.live
        && view.layers.smp
    {
        // The live run since it was shown: where the held SMP went instead of its rollout.
        let pts: Vec<Pos2> = live.trail().iter().map(|p| t.screen(*p)).collect();
        painter.add(Shape::line(
            pts,
            Stroke::new(2.0, crate::views::SMP_COLOUR.gamma_multiply(0.8)),
        ));
    }
    if let Some(held) = now.held
        && let Some(h) = handles
            .iter()
            .find(|h| h.model == ModelKind::Smp && h.kernel == held)
    {
        painter.circle_stroke(
            h.pos,
            20.0,
            Stroke::new(2.5, Color32::from_rgb(200, 30, 30)),
        );
        painter.text(
            h.pos + Vec2::new(0.0, -22.0),
            Align2::CENTER_BOTTOM,
            "held",
            FontId::proportional(11.0),
            Color32::from_rgb(200, 30, 30),
        );
    }
    if view.layers.smp_handles
        && let Some(h) = handles
            .iter()
            .find(|h| h.model == ModelKind::Smp && h.kernel == now.active)
    {
        let colour = kernel_colour(now.active, session.document().params.model.kernels);
        painter.circle_stroke(h.pos, 14.0, Stroke::new(3.0, colour));
        painter.circle_stroke(h.pos, 16.5, Stroke::new(1.0, Color32::from_gray(30)));
    }
    for (kind, shown) in [
        (ModelKind::Dmp, view.layers.dmp),
        (ModelKind::Smp, view.layers.smp),
    ] {
        if shown {
            let p = t.screen(now.position(kind));
            let colour = crate::views::model_colour(kind);
            painter.circle(p, 6.5, colour, Stroke::new(2.0, Color32::WHITE));
            painter.circle_stroke(p, 8.0, Stroke::new(1.0, Color32::from_gray(30)));
        }
    }
}

pub(super) fn paint_handles(
    painter: &egui::Painter,
    session: &Session,
    view: &ViewState,
    handles: &[HandleOnScreen],
    hovered: Option<HandleOnScreen>,
) {
    let k = session.document().params.kernels();
    let font = FontId::proportional(if k > 30 { 8.0 } else { 10.0 });
    let radius = if k > 30 { 6.5 } else { 8.5 };
    let active = crate::views::ever_active(session, view);
    for h in handles {
        let colour = kernel_colour(h.kernel, k);
        let is_hovered = hovered.is_some_and(|o| o.model == h.model && o.kernel == h.kernel);
        let outline = Stroke::new(if is_hovered { 2.5 } else { 1.0 }, Color32::from_gray(30));
        let label = format!("{}", h.kernel + 1);
        match h.model {
            ModelKind::Smp if !active.get(h.kernel).copied().unwrap_or(true) => {
                // Never the largest activation: hollow, so it reads as "no time here".
                painter.circle(h.pos, radius, Color32::WHITE, Stroke::new(1.5, colour));
                painter.text(
                    h.pos,
                    Align2::CENTER_CENTER,
                    label,
                    font.clone(),
                    Color32::from_gray(120),
                );
            }
            ModelKind::Smp => {
                painter.circle(h.pos, radius, colour, outline);
                painter.text(
                    h.pos,
                    Align2::CENTER_CENTER,
                    label,
                    font.clone(),
                    Color32::WHITE,
                );
            }
            ModelKind::Dmp => {
                let r = Rect::from_center_size(h.pos, Vec2::splat(radius * 1.8));
                painter.rect(
                    r,
                    1.0,
                    Color32::WHITE,
                    Stroke::new(outline.width + 1.0, colour),
                    StrokeKind::Middle,
                );
                painter.text(
                    h.pos,
                    Align2::CENTER_CENTER,
                    label,
                    font.clone(),
                    Color32::from_gray(30),
                );
            }
        }
    }
}

/// Handles outside the view: markers on the border pointing at them ([`edge_markers`]: a
/// number in its kernel's colour for one, `×n` in the model's colour for `n` together, grey
/// for both models), and a note.
/// DMP weights usually lie far from the path (the paper's Fig. 6 point).
pub(super) fn paint_offscreen(
    painter: &egui::Painter,
    session: &Session,
    rect: Rect,
    handles: &[HandleOnScreen],
) {
    let k = session.document().params.kernels();
    let mut outside = [0usize; 2];
    for h in handles.iter().filter(|h| !rect.contains(h.pos)) {
        outside[usize::from(h.model == ModelKind::Smp)] += 1;
    }
    let markers = edge_markers(rect, rect.shrink(14.0), handles);
    for m in &markers {
        let (p, n) = (m.at, m.outwards);
        let tip = p + n * 9.0;
        let side = n.rot90() * 5.0;
        painter.add(Shape::convex_polygon(
            vec![tip, p + side, p - side],
            m.colour(k),
            Stroke::new(1.0, Color32::from_gray(40)),
        ));
        painter.text(
            p - n * 8.0,
            Align2::CENTER_CENTER,
            m.label(),
            FontId::proportional(9.0),
            Color32::from_gray(40),
        );
    }
    let notes = [
        (
            outside[1],
            "SMP saddles are far off the path, marked at the edge",
            crate::views::SMP_COLOUR,
            50.0,
        ),
        (
            outside[0],
            "DMP weights are off the view (Fig. 6)",
            crate::views::DMP_COLOUR,
            34.0,
        ),
    ];
    // What `×n` means, where a marker stands for several.
    let grouped = if markers.iter().any(|m| m.count > 1) {
        " (×n: n handles)"
    } else {
        ""
    };
    for (count, what, colour, above) in notes {
        if count > 0 {
            // On a light, see-through backing: at K = 1000 markers and the path run under the
            // notes, and handles there must still show.
            let galley = painter.layout_no_wrap(
                format!("{count} of {k} {what}{grouped}: Fit all"),
                FontId::proportional(11.0),
                colour,
            );
            let at = Align2::LEFT_BOTTOM.anchor_size(
                pos2(rect.left() + 24.0, rect.bottom() - above),
                galley.size(),
            );
            painter.rect_filled(
                at.expand(2.0),
                2.0,
                Color32::from_rgba_unmultiplied(255, 255, 255, 150),
            );
            painter.galley(at.min, galley, colour);
        }
    }
}

/// Draws the goal; returns where.
pub(super) fn paint_goal(painter: &egui::Painter, session: &Session, t: &ScreenFromModel) -> Pos2 {
    let g = t.screen(session.document().goal());
    let stroke = Stroke::new(2.0, Color32::from_rgb(20, 140, 60));
    painter.circle_stroke(g, 9.0, stroke);
    painter.line_segment([g - Vec2::new(13.0, 0.0), g + Vec2::new(13.0, 0.0)], stroke);
    painter.line_segment([g - Vec2::new(0.0, 13.0), g + Vec2::new(0.0, 13.0)], stroke);
    painter.text(
        g + Vec2::new(10.0, -10.0),
        Align2::LEFT_BOTTOM,
        "g",
        FontId::proportional(12.0),
        stroke.color,
    );
    g
}

/// The legend's size, its background included.
pub(super) const LEGEND_SIZE: Vec2 = Vec2::new(205.0, 92.0);

/// How much more a handle under the legend counts than a point of the path.
pub(super) const HANDLE_WEIGHT: f32 = 8.0;

/// Where the legend goes in the canvas `rect`: the corner whose box covers the least weight of
/// `occupied` (screen points, each with its weight), bottom right first on a tie. The bottom
/// left is left to the off-view warning.
pub(super) fn legend_box(rect: Rect, occupied: &[(Pos2, f32)]) -> Rect {
    let (left, right) = (rect.left() + 16.0, rect.right() - LEGEND_SIZE.x - 12.0);
    let (top, bottom) = (rect.top() + 26.0, rect.bottom() - LEGEND_SIZE.y - 26.0);
    let corners = [pos2(right, bottom), pos2(right, top), pos2(left, top)];
    let covered = |corner: &Pos2| {
        let candidate = Rect::from_min_size(*corner, LEGEND_SIZE).expand(6.0);
        occupied
            .iter()
            .filter(|(p, _)| candidate.contains(*p))
            .map(|(_, w)| w)
            .sum::<f32>()
    };
    let best = corners
        .iter()
        .fold((corners[0], f32::INFINITY), |(best, least), corner| {
            let c = covered(corner);
            if c < least {
                (*corner, c)
            } else {
                (best, least)
            }
        });
    Rect::from_min_size(best.0, LEGEND_SIZE)
}

pub(super) fn paint_legend(painter: &egui::Painter, bg: Rect, view: &ViewState) {
    let font = FontId::proportional(11.0);
    let text = Color32::from_gray(60);
    let origin = bg.min + Vec2::new(8.0, 4.0);
    painter.rect_filled(bg, 4.0, Color32::from_white_alpha(220));
    let mut row = 0.0;
    let mut line = |draw: &dyn Fn(Pos2), label: &str| {
        let p = origin + Vec2::new(0.0, row);
        draw(p + Vec2::new(0.0, 7.0));
        painter.text(
            p + Vec2::new(34.0, 0.0),
            Align2::LEFT_TOP,
            label,
            font.clone(),
            text,
        );
        row += 17.0;
    };
    line(
        &|p| {
            painter.line_segment([p, p + Vec2::new(26.0, 0.0)], Stroke::new(1.5, PATH_COLOUR));
        },
        "desired path",
    );
    line(
        &|p| {
            painter.line_segment(
                [p, p + Vec2::new(26.0, 0.0)],
                Stroke::new(3.0, kernel_colour(2, 10)),
            );
        },
        "SMP rollout (colour: kernel)",
    );
    line(
        &|p| {
            painter.extend(Shape::dashed_line(
                &[p, p + Vec2::new(26.0, 0.0)],
                Stroke::new(2.0, kernel_colour(6, 10)),
                6.0,
                4.0,
            ));
        },
        "DMP rollout (dashed)",
    );
    line(
        &|p| {
            painter.circle(
                p + Vec2::new(6.0, 0.0),
                6.0,
                kernel_colour(3, 10),
                Stroke::new(1.0, Color32::from_gray(30)),
            );
            painter.rect(
                Rect::from_center_size(p + Vec2::new(20.0, 0.0), Vec2::splat(10.0)),
                1.0,
                Color32::WHITE,
                Stroke::new(2.0, kernel_colour(7, 10)),
                StrokeKind::Middle,
            );
        },
        "SMP saddle · DMP weight",
    );
    let hint = match (view.tool, view.canvas.touch) {
        (Tool::Edit, false) => "drag handles · drag empty to pan · scroll to zoom",
        (Tool::Edit, true) => "drag handles · tap one for its values · pinch to zoom",
        (Tool::Draw, false) => "draw a path with the pointer",
        (Tool::Draw, true) => "draw a path with a finger · two fingers pan",
    };
    painter.text(
        origin + Vec2::new(0.0, row),
        Align2::LEFT_TOP,
        hint,
        FontId::proportional(9.5),
        Color32::from_gray(110),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    fn canvas() -> Rect {
        Rect::from_min_size(pos2(0.0, 0.0), Vec2::new(600.0, 700.0))
    }

    #[test]
    fn the_legend_stays_bottom_right_when_nothing_is_there() {
        let legend = legend_box(canvas(), &[(pos2(300.0, 350.0), HANDLE_WEIGHT)]);
        assert!(legend.max.x > 500.0 && legend.max.y > 600.0, "{legend:?}");
    }

    #[test]
    fn the_legend_moves_off_a_handle_in_its_corner() {
        let bottom_right = legend_box(canvas(), &[]);
        let handle = (bottom_right.center(), HANDLE_WEIGHT);
        let legend = legend_box(canvas(), &[handle]);
        assert!(!legend.expand(6.0).contains(handle.0), "{legend:?}");
        assert!(
            canvas().contains_rect(legend),
            "inside the canvas: {legend:?}"
        );
    }

    #[test]
    fn a_handle_outweighs_a_few_path_points() {
        let [bottom_right, top_right] = [
            legend_box(canvas(), &[]),
            legend_box(canvas(), &[(legend_box(canvas(), &[]).center(), 100.0)]),
        ];
        // Three path points under the bottom right, a handle under the top right: the legend
        // covers the points rather than the handle.
        let occupied = [
            (bottom_right.center(), 1.0),
            (bottom_right.center(), 1.0),
            (bottom_right.center(), 1.0),
            (top_right.center(), HANDLE_WEIGHT),
        ];
        let mut taken: Vec<(Pos2, f32)> = occupied.to_vec();
        // And the top left is full of path.
        let top_left = Rect::from_min_size(pos2(16.0, 26.0), LEGEND_SIZE).center();
        taken.extend((0..20).map(|_| (top_left, 1.0)));
        assert_eq!(legend_box(canvas(), &taken), bottom_right);
    }
}
