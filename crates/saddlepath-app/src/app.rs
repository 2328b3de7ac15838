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

    /// Holds the SMP's channel at the saddle active now (H, the Hold button, the hook's
    /// `hold()`): from here the SMP is stepped live and parks at that saddle's point.
    ///
    /// # Errors
    /// When the live run cannot be built (the status line says why).
    pub fn hold(&mut self) -> Result<(), AppError> {
        let system = self.session.document().params.model.system;
        let sample = self.view.playback.sample(system.dt_secs, system.steps);
        if self.view.live.is_none() {
            let started = LiveRun::start(&self.session, sample).and_then(|live| {
                match self.view.poses.ready() {
                    Some(p) if self.session.document().pose.is_some() => {
                        live.with_pose(p.smp_runner(&self.session)?)
                    }
                    _ => Ok(live),
                }
            });
            match started {
                Ok(live) => self.view.live = Some(live),
                Err(e) => {
                    self.session
                        .set_status(Status::Error(format!("Cannot hold: {e}")));
                    return Err(e);
                }
            }
        }
        if let Some(live) = &mut self.view.live {
            let saddle = live.active();
            live.hold(saddle);
            self.session.set_status(Status::Info(format!(
                "Holding the SMP at saddle {} (H releases); the DMP goes on",
                saddle + 1
            )));
        }
        self.repaint();
        Ok(())
    }

    /// Releases a hold (H again, the Release button, the hook's `release()`): the channel goes on
    /// from the held saddle.
    pub fn release(&mut self) {
        if let Some(live) = &mut self.view.live
            && live.held().is_some()
        {
            live.release();
            self.session
                .set_status(Status::Info("Released: the channel goes on".into()));
        }
        self.repaint();
    }

    fn toggle_hold(&mut self) {
        if self.view.live.as_ref().and_then(LiveRun::held).is_some() {
            self.release();
        } else {
            // A refusal is on the status line.
            self.hold().ok();
        }
    }

    /// Sets saddle `saddle`'s dwell to `seconds` (the hook's `set_dwell`, as typing it in the
    /// timeline's editor): one undoable command.
    ///
    /// # Errors
    /// For a saddle out of range, a dwell that is not positive, or a design the library refuses.
    pub fn set_dwell(&mut self, saddle: usize, seconds: f64) -> Result<(), AppError> {
        self.view.refresh_timing(&self.session);
        let result =
            views::timeline::set_dwell(&mut self.session, &self.view, saddle, seconds, None)
                .and_then(|()| self.session.finish());
        self.changed();
        result
    }

    /// Play (the hook's `play()`, as Space or the Play button).
    pub fn play(&mut self) {
        let duration = self.duration_s();
        self.view.playback.play(duration);
        self.repaint();
    }

    /// Pause (the hook's `pause()`).
    pub fn pause(&mut self) {
        self.view.playback.pause();
        self.repaint();
    }

    /// Move to `time_s` seconds, clamped to the movement (the hook's `seek(t)`, as the slider).
    pub fn seek(&mut self, time_s: f64) {
        let duration = self.duration_s();
        self.view.playback.seek(time_s, duration);
        self.repaint();
    }

    /// Sets `K`, as the K slider does (one command, undoable; both models re-learn).
    ///
    /// # Errors
    /// For `K` out of range (the status line says why; nothing changes).
    pub fn set_kernels(&mut self, kernels: usize) -> Result<(), AppError> {
        self.change_params(|p| p.model.kernels = kernels)
    }

    /// Sets one model parameter by name, as typing it into its slider does (one command,
    /// undoable; both models re-learn when re-learning is on): `alpha_y`, `beta_y`, `tau`,
    /// `alpha_x`, `smp_alpha`, `smp_beta`, `smp_nu`, `noise`, or `duration` (seconds; `dt`
    /// stays, so the number of steps changes).
    ///
    /// # Errors
    /// For another name, or a value the document refuses (nothing changes).
    pub fn set_param(&mut self, name: &str, value: f64) -> Result<(), AppError> {
        if name == "duration" {
            return self.change_params(|p| {
                let system = &mut p.model.system;
                system.steps = crate::document::steps_for(value, system.dt_secs);
            });
        }
        let field: fn(&mut crate::document::Params) -> &mut f64 = match name {
            "alpha_y" => |p| &mut p.model.system.alpha_y,
            "beta_y" => |p| &mut p.model.system.beta_y,
            "tau" => |p| &mut p.model.system.tau,
            "alpha_x" => |p| &mut p.model.dmp.alpha_x,
            "smp_alpha" => |p| &mut p.model.smp.alpha,
            "smp_beta" => |p| &mut p.model.smp.beta,
            "smp_nu" => |p| &mut p.model.smp.nu,
            "noise" => |p| &mut p.model.smp.epsilon,
            other => {
                return Err(AppError::Invalid(format!(
                    "unknown parameter `{other}`: expected alpha_y, beta_y, tau, alpha_x, \
                     smp_alpha, smp_beta, smp_nu, noise or duration"
                )));
            }
        };
        self.change_params(|p| *field(p) = value)
    }

    /// One parameter command: the current parameters changed by `change`.
    fn change_params(
        &mut self,
        change: impl FnOnce(&mut crate::document::Params),
    ) -> Result<(), AppError> {
        let mut params = self.session.document().params.clone();
        change(&mut params);
        // The hook's caller reads the state next: finish the work now, frame budget or not.
        let result = self
            .session
            .apply(crate::command::Command::SetParams(params), None)
            .and_then(|()| self.session.finish());
        self.changed();
        result
    }

    /// After an edit from outside a frame (the hook): the timing the hook reports is brought up
    /// to date at once, and a frame is asked for.
    fn changed(&mut self) {
        self.view.refresh_timing(&self.session);
        self.view.poses.refresh(&self.session);
        self.repaint();
    }

    /// Sets the SMP topology, `chain` or `cycle`, as its buttons do (one command, undoable).
    ///
    /// # Errors
    /// For another name, or when the document refuses it.
    pub fn set_topology(&mut self, name: &str) -> Result<(), AppError> {
        let topology = match name {
            "chain" => saddlepath::Topology::Chain,
            "cycle" => saddlepath::Topology::Cycle,
            other => {
                return Err(AppError::Invalid(format!(
                    "unknown topology `{other}`: expected chain or cycle"
                )));
            }
        };
        self.change_params(|p| p.model.smp.topology = topology)
    }

    /// Shows the figure tab whose label starts with `label` (as clicking the tab).
    ///
    /// # Errors
    /// When no tab's label starts with it.
    pub fn show_tab(&mut self, label: &str) -> Result<(), AppError> {
        let tab = Tab::ALL
            .into_iter()
            .find(|t| t.label().to_lowercase().starts_with(&label.to_lowercase()))
            .ok_or_else(|| AppError::Invalid(format!("no tab is labelled `{label}`")))?;
        self.view.tab = tab;
        self.repaint();
        Ok(())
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

    fn report_io(&mut self, result: Result<String, AppError>) {
        let status = match result {
            Ok(message) => Status::Info(message),
            Err(e) => Status::Error(e.to_string()),
        };
        self.session.set_status(status);
    }

    fn export_json(&mut self) {
        let result = self.session.document().to_json().and_then(|json| {
            platform::download(
                "saddlepath-document.json",
                "application/json",
                json.as_bytes(),
            )
        });
        self.report_io(result);
    }

    fn copy_link(&mut self, ui: &Ui) {
        match export::share_fragment(self.session.document()) {
            Ok(fragment) => {
                let url = platform::share_url(&fragment);
                platform::copy_text(ui.ctx(), &url);
                self.session.set_status(Status::Info(format!(
                    "Copied a link of {} characters",
                    url.len()
                )));
                self.view.link = Some(url);
            }
            Err(e) => self.session.set_status(Status::Error(e.to_string())),
        }
    }

    fn start_import(&mut self, ui: &Ui) {
        if platform::can_pick_files() {
            if let Err(e) = platform::pick_file(&self.inbox, ui.ctx()) {
                self.session.set_status(Status::Error(e.to_string()));
            }
        } else {
            self.view.import_text = Some(String::new());
        }
    }

    fn import_window(&mut self, ui: &Ui) {
        let Some(mut text) = self.view.import_text.take() else {
            return;
        };
        let mut open = true;
        let mut import = false;
        egui::Window::new("Import a document")
            .open(&mut open)
            .default_width(420.0)
            .show(ui.ctx(), |ui| {
                ui.label("Paste a document's JSON (or drop a .json file on the window):");
                egui::ScrollArea::vertical()
                    .max_height(260.0)
                    .show(ui, |ui| {
                        ui.add(
                            egui::TextEdit::multiline(&mut text)
                                .code_editor()
                                .desired_rows(10),
                        );
                    });
                import = ui.button("Import").clicked();
            });
        if import {
            let imported = if is_pose_file("the pasted text", &text) {
                self.import_pose_csv("the pasted poses", &text).is_ok()
            } else {
                self.session.import_json(&text).is_ok()
            };
            if imported {
                return;
            }
        }
        if open {
            self.view.import_text = Some(text);
        }
    }

    fn receive_files(&mut self, ui: &Ui) {
        let dropped = ui.input(|i| i.raw.dropped_files.clone());
        for file in dropped {
            platform::read_dropped(&file, &self.inbox, ui.ctx());
        }
        let incoming: Vec<_> = self.inbox.borrow_mut().drain(..).collect();
        for file in incoming {
            match file.text {
                Ok(text) if is_pose_file(&file.name, &text) => {
                    // A refusal is on the status line.
                    self.import_pose_csv(&file.name, &text).ok();
                }
                Ok(text) => {
                    if self.session.import_json(&text).is_ok() {
                        self.session
                            .set_status(Status::Info(format!("Imported {}", file.name)));
                    }
                }
                Err(e) => self.session.set_status(Status::Error(format!(
                    "Import of {} refused: {e}",
                    file.name
                ))),
            }
        }
    }

    fn receive_screenshot(&mut self, ui: &Ui) {
        let Some(slot) = &self.screenshot else {
            return;
        };
        let image = slot.lock().ok().and_then(|mut s| s.take());
        if let Some(image) = image {
            self.screenshot = None;
            let result = match self.view.canvas.rect {
                Some(rect) => export::canvas_png(&image, rect, ui.ctx().pixels_per_point())
                    .and_then(|png| platform::download("saddlepath-canvas.png", "image/png", &png)),
                None => Err(AppError::Io("the canvas is not on screen".into())),
            };
            self.report_io(result);
        }
    }

    /// Saves the document to `storage` and checks it arrived; a failure goes to the status line.
    pub fn save_to(&mut self, storage: &mut dyn eframe::Storage) {
        match self.session.document().to_json() {
            Ok(json) => {
                storage.set_string(STORAGE_KEY, json.clone());
                storage.flush();
                if let Err(e) = platform::verify_saved(STORAGE_KEY, &json) {
                    self.session
                        .set_status(Status::Error(format!("Save failed: {e}")));
                }
            }
            Err(e) => self
                .session
                .set_status(Status::Error(format!("Save failed: {e}"))),
        }
    }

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
