//! The eframe glue: loads the document (link, storage or default), lays out the panels, saves
//! after every committed change, and answers the web test hook. No model logic lives here.

use egui::{Key, KeyboardShortcut, Modifiers, Ui};
use saddlepath::ModelKind;
use serde_json::json;

use crate::clock::now_ms;
use crate::document::Document;
use crate::error::AppError;
use crate::export;
use crate::layout::{self, ColumnTab, Layout, ViewPrefs};
use crate::live::LiveRun;
use crate::platform::{self, Inbox};
use crate::playback::{self, PlaybackPrefs};
use crate::session::{Session, Status};
use crate::views::view3d::CanvasMode;

mod actions;
mod files;
mod state;
mod view3d_hook;
use crate::views::{self, Tab, ViewState};
pub use view3d_hook::is_pose_file;

/// The storage key of the document (localStorage on the web, eframe's file natively).
pub const STORAGE_KEY: &str = "saddlepath.document";

/// The app: a [`Session`] and the [`ViewState`], plus the plumbing of files and screenshots.
pub struct SaddlepathApp {
    session: Session,
    view: ViewState,
    inbox: Inbox,
    ctx: Option<egui::Context>,
    screenshot: Option<ScreenshotSlot>,
    frames: FrameTimes,
    saved_prefs: PlaybackPrefs,
    saved_view: ViewPrefs,
}

/// How many frames' CPU times the median of `frame_ms` covers.
pub const FRAME_WINDOW: usize = 60;

/// The CPU time of the last [`FRAME_WINDOW`] frames' update (egui's frame info), in seconds.
#[derive(Debug, Clone, Default)]
pub struct FrameTimes(std::collections::VecDeque<f32>);

impl FrameTimes {
    /// Records one frame's CPU time, dropping the oldest beyond the window.
    pub fn push(&mut self, seconds: f32) {
        if seconds.is_finite() && seconds >= 0.0 {
            self.0.push_back(seconds);
            while self.0.len() > FRAME_WINDOW {
                self.0.pop_front();
            }
        }
    }

    /// The median in milliseconds, `None` before the first frame.
    #[must_use]
    pub fn median_ms(&self) -> Option<f64> {
        let mut v: Vec<f32> = self.0.iter().copied().collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f32::total_cmp);
        let n = v.len();
        let m = if n % 2 == 1 {
            f64::from(v[n / 2])
        } else {
            0.5 * (f64::from(v[n / 2 - 1]) + f64::from(v[n / 2]))
        };
        Some(m * 1000.0)
    }
}

/// Where the screenshot callback leaves the image for the next frame.
type ScreenshotSlot = std::sync::Arc<std::sync::Mutex<Option<std::sync::Arc<egui::ColorImage>>>>;

impl SaddlepathApp {
    /// The app eframe starts: the document from a `#doc=` link if there is one, else the saved
    /// one, else the circle. A bad link or saved document is reported, never fatal.
    #[must_use]
    pub fn new(cc: &eframe::CreationContext<'_>) -> Self {
        let mut notes = Vec::new();
        let mut doc: Option<Document> = None;
        if let Some(fragment) = platform::url_fragment() {
            match export::document_from_fragment(&fragment) {
                Ok(Some(d)) => {
                    notes.push(Status::Info("Opened the document from the link".into()));
                    doc = Some(d);
                }
                Ok(None) => {}
                Err(e) => notes.push(Status::Error(format!(
                    "The link's document was refused: {e}"
                ))),
            }
            platform::clear_url_fragment();
        }
        if doc.is_none()
            && let Some(text) = cc.storage.and_then(|s| s.get_string(STORAGE_KEY))
        {
            match Document::from_json(&text) {
                Ok(d) => doc = Some(d),
                Err(e) => notes.push(Status::Error(format!(
                    "The saved document was refused ({e}); starting from the circle"
                ))),
            }
        }
        let session = doc
            .and_then(|d| match Session::new(d) {
                Ok(s) => Some(s),
                Err(e) => {
                    notes.push(Status::Error(format!(
                        "The document could not be opened: {e}"
                    )));
                    None
                }
            })
            .map_or_else(Self::default_session, Ok);
        let mut app = match session {
            Ok(mut s) => {
                s.set_frame_budget(Some(FRAME_BUDGET_MS));
                Self::with_session(s)
            }
            Err(e) => {
                // Only reachable if the library refuses its own defaults.
                log::error!("cannot create the default document: {e}");
                Self::with_session(Self::fallback_session())
            }
        };
        if let Some(note) = notes.pop() {
            app.session.set_status(note);
        }
        if let Some(text) = cc.storage.and_then(|s| s.get_string(playback::PREFS_KEY)) {
            let prefs = PlaybackPrefs::from_json(&text);
            app.view.playback.prefs = prefs;
            app.saved_prefs = prefs;
        }
        if let Some(text) = cc
            .storage
            .and_then(|s| s.get_string(layout::VIEW_PREFS_KEY))
        {
            let prefs = ViewPrefs::from_json(&text);
            app.restore_view(prefs);
            app.saved_view = prefs;
        }
        if platform::has_touch_screen() {
            // Sized for fingers from the first frame, so a first touch moves nothing under it.
            app.view.finger_sized = true;
            app.view.canvas.touch = true;
            finger_sized(&cc.egui_ctx);
        }
        app.ctx = Some(cc.egui_ctx.clone());
        app
    }

    /// Applies saved view preferences: the open panels, and the canvas's pan and zoom when they
    /// were chosen on this document's path and `K` (another document is fitted afresh).
    pub fn restore_view(&mut self, prefs: ViewPrefs) {
        self.view.panels = prefs.panels;
        let doc = self.session.document();
        let (path, k) = (doc.trajectory.as_flat(), doc.params.kernels());
        if let Some(saved) = prefs.canvas
            && saved.fingerprint == layout::path_fingerprint(path, k)
        {
            let [x0, y0, x1, y1] = saved.rect;
            self.view.canvas.view = Some(views::transform::ModelRect {
                min: [x0, y0],
                max: [x1, y1],
            });
            self.view.canvas.fitted_to = Some((path.to_vec(), k));
        }
    }

    /// The view preferences as they stand: the open panels and the canvas's view.
    #[must_use]
    pub fn view_prefs(&self) -> ViewPrefs {
        let doc = self.session.document();
        let canvas = self.view.canvas.view.map(|m| layout::SavedView {
            rect: [m.min[0], m.min[1], m.max[0], m.max[1]],
            fingerprint: layout::path_fingerprint(doc.trajectory.as_flat(), doc.params.kernels()),
        });
        ViewPrefs {
            panels: self.view.panels,
            canvas,
        }
    }

    fn default_session() -> Result<Session, AppError> {
        Session::with_default_document()
    }

    fn fallback_session() -> Session {
        // The library's defaults are tested; an unlearned circle is the last resort, and if even
        // that fails the panic hook shows the message on the page.
        let doc = Document::unlearned(
            crate::document::PathSource::Preset(saddlepath::Preset::Circle),
            saddlepath::Preset::Circle.trajectory(),
            crate::document::Params::default(),
        );
        match doc.and_then(Session::new) {
            Ok(s) => s,
            Err(e) => panic!("Saddlepath cannot build its default document: {e}"),
        }
    }

    /// An app on a given session (tests; the native and web entries use [`SaddlepathApp::new`]).
    #[must_use]
    pub fn with_session(session: Session) -> Self {
        Self {
            session,
            view: ViewState::default(),
            inbox: Inbox::default(),
            ctx: None,
            screenshot: None,
            frames: FrameTimes::default(),
            saved_prefs: PlaybackPrefs::default(),
            saved_view: ViewPrefs::default(),
        }
    }

    /// The session.
    #[must_use]
    pub fn session(&self) -> &Session {
        &self.session
    }

    /// The session, for changing.
    pub fn session_mut(&mut self) -> &mut Session {
        &mut self.session
    }

    /// The view state (handle positions, tab, layers).
    #[must_use]
    pub fn view(&self) -> &ViewState {
        &self.view
    }

    /// The view state, for changing.
    pub fn view_mut(&mut self) -> &mut ViewState {
        &mut self.view
    }

    /// The session and the view state together (for views that change both, such as a
    /// decision at the playback time).
    pub fn session_and_view(&mut self) -> (&mut Session, &mut ViewState) {
        (&mut self.session, &mut self.view)
    }

    /// Loads a preset by name and repaints (the web test hook's `load_preset`).
    ///
    /// # Errors
    /// For an unknown name.
    pub fn load_preset(&mut self, name: &str) -> Result<(), AppError> {
        // The hook's caller reads the state next: finish the work now, frame budget or not.
        let result = self
            .session
            .load_preset_named(name)
            .and_then(|()| self.session.finish());
        self.changed();
        if let Some(ctx) = &self.ctx {
            ctx.request_repaint();
        }
        result
    }

    /// The whole UI, without eframe's `Frame` (so egui_kittest can drive it).
    pub fn show(&mut self, ui: &mut Ui) {
        if self.ctx.is_none() {
            self.ctx = Some(ui.ctx().clone());
        }
        // Work left from earlier frames goes first, so this frame shows its latest result.
        self.session.poll();
        self.shortcuts(ui);
        self.tick(ui);
        self.view.refresh_timing(&self.session);
        self.view.poses.refresh(&self.session);
        self.receive_files(ui);
        self.receive_screenshot(ui);
        views::canvas::note_touch(ui, &mut self.view);
        if self.view.canvas.touch && !self.view.finger_sized {
            self.view.finger_sized = true;
            finger_sized(ui.ctx());
        }
        let layout = Layout::for_window(ui.ctx().content_rect().size());
        self.view.layout = layout;
        egui::Panel::top("toolbar").show(ui, |ui| self.toolbar_ui(ui, layout));
        egui::Panel::bottom("status").show(ui, |ui| self.status_ui(ui, layout));
        if layout.parameters_beside() {
            egui::Panel::left("parameters")
                .default_size(290.0)
                .show(ui, |ui| self.parameters_ui(ui));
        }
        if layout.figures_beside() {
            egui::Panel::right("figures")
                .default_size(420.0)
                .show(ui, |ui| self.figures_ui(ui));
        }
        let central = egui::CentralPanel::default()
            .show(ui, |ui| {
                if layout == Layout::Column {
                    self.column_panel_ui(ui);
                }
                let timeline = egui::Panel::bottom("timeline")
                    .show(ui, |ui| self.timeline_ui(ui, layout))
                    .response
                    .rect;
                self.view.timeline_height = timeline.height();
                self.canvas_area_ui(ui);
            })
            .response
            .rect;
        if !layout.parameters_beside() && layout != Layout::Column && self.view.panels.parameters {
            self.drawer_ui(ui, central, Drawer::Parameters);
        }
        if !layout.figures_beside() && layout != Layout::Column && self.view.panels.figures {
            self.drawer_ui(ui, central, Drawer::Figures);
        }
        views::params::end_param_gesture(ui, &mut self.session, &mut self.view);
        if std::mem::take(&mut self.view.hold_requested) {
            self.toggle_hold();
        }
        self.import_window(ui);
        if self.session.is_busy() {
            ui.ctx().request_repaint();
        }
    }

    /// The parameter panel's contents (beside the canvas, in a drawer or in the column's tab).
    fn parameters_ui(&mut self, ui: &mut Ui) {
        // Beside the canvas the panel's own width holds it; elsewhere a row wider than the
        // drawer or the column scrolls instead of widening the layout.
        let scroll = if self.view.layout.parameters_beside() {
            egui::ScrollArea::vertical()
        } else {
            egui::ScrollArea::both().auto_shrink([false, false])
        };
        scroll.id_salt("parameters_scroll").show(ui, |ui| {
            views::params::params_ui(ui, &mut self.session, &mut self.view);
        });
    }

    /// The timeline under the canvas: transport, the strip, the selected saddle's timing.
    fn timeline_ui(&mut self, ui: &mut Ui, layout: Layout) {
        views::timeline::transport_ui(ui, &self.session, &mut self.view, layout);
        views::timeline::strip_ui(ui, &mut self.session, &mut self.view);
        views::timeline::saddle_editor_ui(ui, &mut self.session, &mut self.view);
    }

    /// The canvas's place in every layout: the layer row, then the canvas in all the room left.
    fn canvas_area_ui(&mut self, ui: &mut Ui) {
        let top = ui.cursor().top();
        self.layers_ui(ui);
        views::branch::routes_bar(ui, &mut self.session, &mut self.view);
        self.view.layers_height = ui.cursor().top() - top;
        match self.view.canvas_mode {
            CanvasMode::Flat => views::canvas::canvas_ui(ui, &mut self.session, &mut self.view),
            CanvasMode::Space => views::view3d::view3d_ui(ui, &mut self.session, &mut self.view),
        }
    }

    /// The one-column layout's panels, below the timeline: a tab row and the chosen panel, in
    /// the room the canvas leaves (it keeps [`COLUMN_CANVAS_SHARE`] of the column, or 300 points
    /// where the column has room for them).
    fn column_panel_ui(&mut self, ui: &mut Ui) {
        let avail = ui.available_height();
        let tab = self.view.panels.column_tab;
        let canvas = (avail * COLUMN_CANVAS_SHARE).max(300.0_f32.min(avail * 0.6));
        let tabs = |ui: &mut Ui, tab: &mut ColumnTab| {
            ui.horizontal_wrapped(|ui| {
                ui.selectable_value(tab, ColumnTab::Parameters, "Parameters");
                ui.selectable_value(tab, ColumnTab::Figures, "Figures");
                ui.selectable_value(tab, ColumnTab::None, "Hide panels");
            });
        };
        if tab == ColumnTab::None {
            egui::Panel::bottom("column_tabs")
                .resizable(false)
                .show(ui, |ui| tabs(ui, &mut self.view.panels.column_tab));
            return;
        }
        let height = (avail - canvas - self.view.timeline_height - self.view.layers_height)
            .max(COLUMN_PANEL_MIN_HEIGHT);
        egui::Panel::bottom("column_panel")
            .resizable(false)
            .exact_size(height)
            .show(ui, |ui| {
                tabs(ui, &mut self.view.panels.column_tab);
                ui.separator();
                match tab {
                    ColumnTab::Parameters => self.parameters_ui(ui),
                    ColumnTab::Figures => self.figures_ui(ui),
                    ColumnTab::None => {}
                }
            });
    }

    /// A drawer over the canvas's side of `central` (the parameters on the left, the figures on
    /// the right), opened and closed from the toolbar.
    fn drawer_ui(&mut self, ui: &Ui, central: egui::Rect, drawer: Drawer) {
        let width = DRAWER_WIDTH.min(central.width() * 0.9);
        let top = self.view.canvas.rect.map_or(central.top(), |r| r.top());
        let height = (central.bottom() - top - self.view.timeline_height).max(200.0);
        let (id, x) = match drawer {
            Drawer::Parameters => ("parameters_drawer", central.left()),
            Drawer::Figures => ("figures_drawer", central.right() - width),
        };
        egui::Area::new(egui::Id::unique(id))
            .order(egui::Order::Foreground)
            .fixed_pos(egui::pos2(x, top))
            .show(ui.ctx(), |ui| {
                egui::Frame::popup(ui.style()).show(ui, |ui| {
                    let inner = egui::vec2(width - 16.0, height - 16.0);
                    ui.set_min_size(inner);
                    ui.set_max_size(inner);
                    ui.horizontal(|ui| {
                        ui.strong(drawer.title());
                        ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                            if ui.button("Close").clicked() {
                                match drawer {
                                    Drawer::Parameters => self.view.panels.parameters = false,
                                    Drawer::Figures => self.view.panels.figures = false,
                                }
                            }
                        });
                    });
                    ui.separator();
                    match drawer {
                        Drawer::Parameters => self.parameters_ui(ui),
                        Drawer::Figures => self.figures_ui(ui),
                    }
                });
            });
    }

    /// The movement's duration in seconds.
    fn duration_s(&self) -> f64 {
        self.session.document().params.model.system.duration_secs()
    }

    /// Advances playback by the frame clock and keeps frames coming while playing.
    fn tick(&mut self, ui: &Ui) {
        let duration = self.duration_s();
        let cyclic =
            self.session.document().params.model.smp.topology == saddlepath::Topology::Cycle;
        self.view.playback.tick(now_ms(), duration, cyclic);
        // A document change may have shortened the movement.
        self.view.playback.seek(self.view.playback.time_s, duration);
        self.sync_live();
        if self.view.playback.playing {
            ui.ctx().request_repaint();
        }
    }

    /// Keeps the live run (a hold) at the playback time; a step back in time (scrub, loop) or an
    /// edit ends it.
    fn sync_live(&mut self) {
        let system = &self.session.document().params.model.system;
        let sample = self.view.playback.sample(system.dt_secs, system.steps);
        let Some(live) = &mut self.view.live else {
            return;
        };
        if live.revision() != self.session.revision() || sample < live.steps() {
            self.view.live = None;
        } else if let Err(e) = live.advance_to(sample) {
            self.view.live = None;
            self.session
                .set_status(Status::Error(format!("The live run stopped: {e}")));
        }
    }

    /// Records one frame's update CPU time (egui's frame info), for `frame_ms`.
    pub fn record_frame(&mut self, cpu_s: f32) {
        self.frames.push(cpu_s);
    }

    fn repaint(&self) {
        if let Some(ctx) = &self.ctx {
            ctx.request_repaint();
        }
    }

    fn shortcuts(&mut self, ui: &mut Ui) {
        let ctx = ui.ctx().clone();
        if !ctx.text_edit_focused() {
            let duration = self.duration_s();
            let p = &mut self.view.playback;
            if ui.input_mut(|i| i.consume_key(Modifiers::NONE, Key::Space)) {
                p.toggle(duration);
            }
            if ui.input_mut(|i| i.consume_key(Modifiers::NONE, Key::H)) {
                self.view.hold_requested = true;
            }
            let p = &mut self.view.playback;
            if ui.input_mut(|i| i.consume_key(Modifiers::NONE, Key::Home)) {
                p.seek(0.0, duration);
            }
            if ui.input_mut(|i| i.consume_key(Modifiers::NONE, Key::End)) {
                p.seek(duration, duration);
            }
            // A focused slider takes the arrows itself.
            if !ctx.egui_wants_keyboard_input() {
                if ui.input_mut(|i| i.consume_key(Modifiers::NONE, Key::ArrowLeft)) {
                    p.seek(p.time_s - playback::KEY_STEP_S, duration);
                }
                if ui.input_mut(|i| i.consume_key(Modifiers::NONE, Key::ArrowRight)) {
                    p.seek(p.time_s + playback::KEY_STEP_S, duration);
                }
            }
        }
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        views::branch::shortcuts(ui, &mut self.session, &mut self.view);
        let redo = KeyboardShortcut::new(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
        let undo = KeyboardShortcut::new(Modifiers::COMMAND, Key::Z);
        if ui.input_mut(|i| i.consume_shortcut(&redo)) {
            self.session.redo();
        } else if ui.input_mut(|i| i.consume_shortcut(&undo)) {
            self.session.undo();
        }
    }

    fn toolbar_ui(&mut self, ui: &mut Ui, layout: Layout) {
        ui.horizontal_wrapped(|ui| {
            ui.strong("Saddlepath");
            if layout != Layout::Column {
                ui.weak("DMP vs SMP");
            }
            ui.separator();
            if !layout.parameters_beside() && layout != Layout::Column {
                ui.toggle_value(&mut self.view.panels.parameters, "Parameters")
                    .on_hover_text("Open the parameters over the canvas");
            }
            if !layout.figures_beside() && layout != Layout::Column {
                ui.toggle_value(&mut self.view.panels.figures, "Figures")
                    .on_hover_text("Open the figures over the canvas");
            }
            let history = self.session.history();
            let (can_undo, can_redo) = (history.can_undo(), history.can_redo());
            if ui
                .add_enabled(can_undo, egui::Button::new("Undo"))
                .on_hover_text("Ctrl+Z")
                .clicked()
            {
                self.session.undo();
            }
            if ui
                .add_enabled(can_redo, egui::Button::new("Redo"))
                .on_hover_text("Ctrl+Shift+Z")
                .clicked()
            {
                self.session.redo();
            }
            ui.separator();
            if layout == Layout::Wide {
                self.file_buttons_ui(ui);
            } else {
                ui.menu_button("File", |ui| self.file_buttons_ui(ui));
            }
        });
    }

    /// Export, import, the CSV and PNG downloads and the share link.
    fn file_buttons_ui(&mut self, ui: &mut Ui) {
        {
            if ui
                .button("Export JSON")
                .on_hover_text("The document: path, goal, parameters, weights")
                .clicked()
            {
                self.export_json();
            }
            if ui
                .button("Import…")
                .on_hover_text(
                    "Open a document (.json, at most 2 MB) or a pose file (.csv: x,y,z,qw,qx,qy,qz, \
                     optionally with a t column); you can also drop one on the window",
                )
                .clicked()
            {
                self.start_import(ui);
            }
            if ui.button("Rollouts CSV").clicked() {
                let csv = export::rollouts_csv(&self.session);
                let r = platform::download("saddlepath-rollouts.csv", "text/csv", csv.as_bytes());
                self.report_io(r);
            }
            if ui.button("Canvas PNG").clicked() {
                let slot = ScreenshotSlot::default();
                let (target, ctx) = (slot.clone(), ui.ctx().clone());
                self.screenshot = Some(slot);
                ui.ctx()
                    .send_viewport_cmd(egui::ViewportCommand::Screenshot(
                        egui::ScreenshotCallback::new(move |image| {
                            if let Ok(mut slot) = target.lock() {
                                *slot = Some(image);
                            }
                            ctx.request_repaint();
                        }),
                    ));
            }
            if ui
                .button("Copy link")
                .on_hover_text("A link that opens this exact document")
                .clicked()
            {
                self.copy_link(ui);
            }
        }
    }

    fn layers_ui(&mut self, ui: &mut Ui) {
        ui.horizontal_wrapped(|ui| {
            let mode = &mut self.view.canvas_mode;
            ui.selectable_value(mode, CanvasMode::Flat, "2-D");
            ui.selectable_value(mode, CanvasMode::Space, "3-D")
                .on_hover_text("The path, rollouts and saddles in 3-D, with an orbit camera");
            ui.separator();
            let l = &mut self.view.layers;
            ui.label("Show:");
            ui.checkbox(&mut l.path, "path");
            ui.checkbox(&mut l.smp, "SMP");
            ui.checkbox(&mut l.dmp, "DMP");
            ui.checkbox(&mut l.smp_handles, "saddles");
            ui.checkbox(&mut l.dmp_handles, "DMP weights");
            if ui
                .button("Fit")
                .on_hover_text("Fit the view to the path and the SMP saddles")
                .clicked()
            {
                self.view.canvas.refit = true;
            }
            if ui
                .button("Fit all")
                .on_hover_text("Fit the view to the DMP weights too")
                .clicked()
            {
                self.view.canvas.fit_all = true;
            }
        });
    }

    fn figures_ui(&mut self, ui: &mut Ui) {
        ui.horizontal_wrapped(|ui| {
            for tab in Tab::ALL {
                ui.selectable_value(&mut self.view.tab, tab, tab.label());
            }
        });
        ui.separator();
        match self.view.tab {
            Tab::Kernels => {
                views::kernels::kernels_ui(ui, &self.session, self.view.playback.time_s);
            }
            Tab::Forcing => views::forcing::forcing_ui(ui, &self.session, &mut self.view),
            Tab::TaskSpace => views::taskspace::taskspace_ui(ui, &self.session),
            Tab::Costs => views::costs::costs_ui(ui, &mut self.session),
            Tab::Eq9 => views::eq9::eq9_ui(ui, &self.session, &mut self.view),
            Tab::About => views::about::about_ui(ui, &mut self.view),
        }
    }

    fn status_ui(&mut self, ui: &mut Ui, layout: Layout) {
        let message = |ui: &mut Ui, status: &Status| match status {
            Status::Info(text) => {
                ui.label(text);
            }
            Status::Error(text) => {
                ui.colored_label(ui.visuals().error_fg_color, format!("Error: {text}"));
            }
        };
        if layout == Layout::Wide {
            ui.horizontal(|ui| {
                message(ui, self.session.status());
                ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                    self.status_figures_ui(ui);
                });
            });
        } else {
            // Narrower windows: the message wraps on its own lines, the figures below it, so
            // neither runs over the other.
            ui.add(
                egui::Label::new(match self.session.status() {
                    Status::Info(text) => egui::RichText::new(text),
                    Status::Error(text) => egui::RichText::new(format!("Error: {text}"))
                        .color(ui.visuals().error_fg_color),
                })
                .wrap(),
            );
            ui.horizontal_wrapped(|ui| self.status_figures_ui(ui));
        }
    }

    /// The status bar's figures: progress, the last update's time, the revision and the costs.
    fn status_figures_ui(&self, ui: &mut Ui) {
        if let Some(p) = self.session.progress() {
            progress_ui(ui, &p);
        }
        let d = self.session.derived();
        let ms = self.session.last_update_ms();
        // Browsers round the clock to 0.1 ms.
        let update = if ms < 0.1 {
            "< 0.1 ms".to_owned()
        } else {
            format!("{ms:.2} ms")
        };
        ui.monospace(format!(
            "update {update} · rev {} · cost DMP {:.1} SMP {:.1}",
            self.session.revision(),
            d.dmp.cost.total,
            d.smp.cost.total
        ));
    }
}

/// On a touch screen (or once a finger is seen): egui's interaction sizes grown for fingers
/// (taller rows and buttons, a wider reach around widgets), kept from then on so the layout does
/// not jump between inputs.
fn finger_sized(ctx: &egui::Context) {
    ctx.all_styles_mut(|style| {
        style.spacing.interact_size.y = style.spacing.interact_size.y.max(TOUCH_ROW_HEIGHT);
        style.spacing.button_padding.y = style.spacing.button_padding.y.max(5.0);
        style.interaction.interact_radius = style.interaction.interact_radius.max(10.0);
    });
}

/// The height of a row of widgets once a finger has been seen, in points.
pub const TOUCH_ROW_HEIGHT: f32 = 28.0;

/// The share of the one-column layout's height the canvas keeps when a panel is open below.
pub const COLUMN_CANVAS_SHARE: f32 = 0.45;

/// The least height the one-column layout's open panel keeps (a tab row and two rows of it).
pub const COLUMN_PANEL_MIN_HEIGHT: f32 = 100.0;

/// The widest a drawer over the canvas gets, in points.
pub const DRAWER_WIDTH: f32 = 420.0;

/// A panel shown in a drawer over the canvas.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Drawer {
    Parameters,
    Figures,
}

impl Drawer {
    fn title(self) -> &'static str {
        match self {
            Self::Parameters => "Parameters",
            Self::Figures => "Figures",
        }
    }
}

/// How long the app computes per frame before it leaves the rest of a change to the next
/// frames (with the rest of the frame, well under the 50 ms a frame may take).
pub const FRAME_BUDGET_MS: f64 = 20.0;

/// The work in progress in the status bar: a bar, what runs, and how many changes wait.
fn progress_ui(ui: &mut Ui, p: &crate::session::Progress) {
    let waiting = if p.queued > 0 {
        format!(" (+{} waiting)", p.queued)
    } else {
        String::new()
    };
    ui.add(
        egui::ProgressBar::new(p.fraction)
            .desired_width(160.0)
            .text(format!("{}{waiting}", p.stage)),
    )
    .on_hover_text("Computing the change; the figures show the last finished state");
    ui.spinner();
}

impl eframe::App for SaddlepathApp {
    fn ui(&mut self, ui: &mut Ui, frame: &mut eframe::Frame) {
        if let Some(cpu_s) = frame.info().cpu_usage {
            self.record_frame(cpu_s);
        }
        self.show(ui);
        if self.session.take_needs_save()
            && let Some(storage) = frame.storage_mut()
        {
            self.save_to(storage);
        }
        if self.view.playback.prefs != self.saved_prefs
            && let Some(storage) = frame.storage_mut()
        {
            self.saved_prefs = self.view.playback.prefs;
            storage.set_string(playback::PREFS_KEY, self.saved_prefs.to_json());
            storage.flush();
        }
        // Not in the middle of a gesture: a pan or a pinch is saved once, when it ends.
        let idle = !ui.input(|i| i.pointer.any_down() || i.any_touches());
        if idle {
            let prefs = self.view_prefs();
            if prefs != self.saved_view
                && let Some(storage) = frame.storage_mut()
            {
                self.saved_view = prefs;
                storage.set_string(layout::VIEW_PREFS_KEY, prefs.to_json());
                storage.flush();
            }
        }
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        self.save_to(storage);
        storage.set_string(layout::VIEW_PREFS_KEY, self.view_prefs().to_json());
    }

    #[cfg(target_arch = "wasm32")]
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(&mut *self)
    }
}
