//! The browser entry: [`WebHandle`], the test hook, and the panic hook.
//!
//! `index.html` does `const h = new WebHandle(); await h.start(canvas);` and installs
//! `window.saddlepath = { state: () => JSON.parse(h.state()), load_preset: (n) => h.load_preset(n),
//! play, pause, seek(t), set_dwell(i, seconds), hold, release, stroke(points), decide(route),
//! decide_by_state(on), remove_branch }`, each calling the method of the
//! same name.
//!
//! # The test hook: `state()`
//! A JSON object, kept small on purpose (it is a public test interface, not the app's internals):
//! - `revision`: counts every change of the document (each drag move included);
//! - `kernels`: `K`; `duration_s`: the duration in seconds; `timing`: the SMP timing choice
//!   (`"fitted to the duration"`, `"uniform α, β, ν"`, ...);
//! - `goal`: `[x, y]`; `trajectory`: the desired points, `[[x, y], …]`;
//! - `dmp`, `smp`: each `{ weights: [[w_x1 … w_xK], [w_y1 … w_yK]], cost: { total, goal,
//!   velocity, acceleration, trajectory }, rollout_end: [x, y] }`;
//! - `handles`: `[{ model: "dmp" | "smp", kernel: i (0-based), x, y }]` for the handles drawn inside
//!   the canvas, `x, y` in CSS pixels relative to the page (press the mouse there to grab one);
//! - `goal_screen`: `{ x, y }`, where the goal is drawn (CSS pixels, as `handles`), or `null`
//!   before the first frame; `branch_end_screen`: where the branch's end is drawn (press there
//!   to drag route 2's goal), `null` without a branch or when it is off the canvas;
//! - `last_update_ms`: how long the last recompute took; `longest_piece_ms`: its longest single
//!   stage or learning piece (what a frame must hold at least when the work is spread over frames)
//!   and `longest_piece_stage`, which stage that was (`"DMP learning"`);
//! - `time`: the playback time in seconds; `playing`: whether it runs;
//! - `saddles`: each SMP saddle's place `p_i = g + w_i / (α_y β_y)`, `[[x, y], …]`;
//! - `position`: `{ smp: [x, y], dmp: [x, y] }`, each model's end effector at `time`;
//! - `dwell`: `{ predicted: [..K], measured: [..K] }`, each saddle's dwell in seconds (the
//!   library's timing; measured 0 for a saddle that is never active);
//! - `boundaries`: `[{ saddle, x, y }]`, the timeline's segment boundaries (the end of `saddle`'s
//!   segment) in CSS pixels relative to the page (press there and drag to change that dwell);
//! - `held`: the held saddle (0-based) or `null`;
//! - `active_saddle`: the SMP saddle with the largest activation at `time` (0-based);
//! - `frame_ms`: the median CPU time of the last 60 frames' update (egui's frame info), in
//!   milliseconds, or `null` before the first frame;
//! - `learned_rank`: `{ dmp, smp }`, the numerical rank of each model's last learning problem
//!   (`null` when the models changed without a learning since), as the panel shows it;
//! - `view3d`: the 3-D view: `mode` (`"2d"` or `"3d"`, what the canvas area shows), `planar`
//!   (a planar document: every orientation the identity), `camera` (`yaw`, `pitch` in radians,
//!   `distance`, `target` `[x, y, z]`, `projection`, `preset` or `null`), `selected` (the saddle
//!   whose rings show), `segments` (shapes drawn last frame: lines, polyline pieces, discs),
//!   `saddles` (`[{ saddle, x, y }]`, CSS pixels as `handles`), `rings` (`[{ saddle, axis, x, y }]`: a point on each ring to press),
//!   `saddle_poses` (`[{ position: [x, y, z], orientation: [w, x, y, z] }]`, each saddle's
//!   keyframe), `active_saddle_pose` (the active saddle's) and `smp_pose` (the SMP's pose at
//!   `time`: stepped live while a pose document is held).
//! - `layout`: the arrangement in use, `"wide"`, `"medium"`, `"narrow"` or `"column"`;
//!   `panels`: `{ parameters, figures, column_tab }`, the drawers open and the column's tab
//!   (`"none"`, `"parameters"`, `"figures"`);
//! - `canvas_rect`: `{ x, y, w, h }`, the canvas in CSS pixels relative to the page (`null`
//!   before the first frame); `canvas_view`: the visible task-space rectangle
//!   `[min_x, min_y, max_x, max_y]` (pan and zoom, view state); `touch`: whether the pointer
//!   is a finger; `fingers`: how many fingers are on the screen.
//! - `routes`: `null` without a branch; else the network, `saddles` (its count) and `edges`
//!   (`[[from, to], …]`, 0-based), `routes` (each route's saddles), the `route` shown (the
//!   saddles the run passed) and the route `taken` (1 or 2), `by_state`, the branch's path point
//!   `at` and its `saddle` (0-based), its moments in seconds (`branch_s`: the branch saddle
//!   leads; `part_s`: the routes part; `deadline_s`: the last moment a decision changes the
//!   route), each route's end `ends` and the SMP's `position` at `time` on the route shown.
//!
//! # The test hook: actions
//! `play()`, `pause()`, `seek(t)` act as the Play/Pause button and the time slider (view state:
//! no undo step, nothing saved). `hold()` and `release()` act as H (the SMP is stepped live and
//! parks at the active saddle's point; not an edit). `set_dwell(i, seconds)` acts as typing saddle
//! `i`'s dwell (one undoable command). `set_kernels(k)`, `set_param(name, value)` (`alpha_y`, `beta_y`, `tau`, `alpha_x`,
//! `smp_alpha`, `smp_beta`, `smp_nu`, `noise`, `duration` in seconds) and `set_topology("chain" | "cycle")` act as the
//! K slider and the topology buttons (one undoable command each); `show_tab(label)` shows the figure
//! tab whose label starts with `label`. `set_view("2d" | "3d")` and `set_camera(preset)` act as
//! the canvas area's switch and the 3-D view's preset buttons; `select_saddle(i)` as clicking a
//! saddle there; `turn_saddle(i, axis, radians)` as dragging its ring (one undoable command);
//! `import_pose_csv(text)` as dropping a pose CSV (refused with its line named, or one command);
//! `load_pose_preset(name)` as a pose preset's button.
//! `stroke([x0, y0, x1, y1, …])` finishes a stroke through task-space points as the Draw tool
//! does (one starting on the path, past its start, is a branch); `decide(route)` decides route 1
//! or 2 at the playback time, as keys 1 and 2 (view state; refused once too late);
//! `decide_by_state(on)` is the "let state decide" checkbox; `remove_branch()` removes the
//! branch (one undoable command).

use wasm_bindgen::prelude::*;

use crate::app::SaddlepathApp;

/// The app running on a canvas.
#[wasm_bindgen]
pub struct WebHandle {
    runner: eframe::WebRunner,
    canvas: std::cell::RefCell<Option<web_sys::HtmlCanvasElement>>,
}

#[wasm_bindgen]
impl WebHandle {
    /// Installs the panic hook and the logger; call [`WebHandle::start`] next.
    #[wasm_bindgen(constructor)]
    #[allow(clippy::new_without_default)]
    pub fn new() -> Self {
        install_panic_hook();
        eframe::WebLogger::init(log::LevelFilter::Info).ok();
        Self {
            runner: eframe::WebRunner::new(),
            canvas: std::cell::RefCell::new(None),
        }
    }

    /// Starts the app on `canvas`.
    ///
    /// # Errors
    /// When WebGL2 or the canvas is unavailable.
    pub async fn start(&self, canvas: web_sys::HtmlCanvasElement) -> Result<(), JsValue> {
        self.canvas.replace(Some(canvas.clone()));
        self.runner
            .start(
                canvas,
                eframe::WebOptions::default(),
                Box::new(|cc| Ok(Box::new(SaddlepathApp::new(cc)))),
            )
            .await
    }

    /// The test hook's state as a JSON string (see the module docs).
    pub fn state(&self) -> String {
        let offset = self.canvas.borrow().as_ref().map_or([0.0, 0.0], |c| {
            let r = c.get_bounding_client_rect();
            let (sx, sy) = web_sys::window().map_or((0.0, 0.0), |w| {
                (w.scroll_x().unwrap_or(0.0), w.scroll_y().unwrap_or(0.0))
            });
            [r.left() + sx, r.top() + sy]
        });
        match self.runner.app_mut::<SaddlepathApp>() {
            Some(app) => app.state_json(offset),
            None => "null".into(),
        }
    }

    /// Loads a preset: `convex`, `concave`, `circle`, `heart` or `elongated-heart`.
    ///
    /// # Errors
    /// For an unknown name or before the app started.
    pub fn load_preset(&self, name: &str) -> Result<(), JsValue> {
        let mut app = self
            .runner
            .app_mut::<SaddlepathApp>()
            .ok_or_else(|| JsValue::from_str("the app has not started"))?;
        app.load_preset(name)
            .map_err(|e| JsValue::from_str(&e.to_string()))
    }

    /// Starts playback, as the Play button or Space.
    ///
    /// # Errors
    /// Before the app started.
    pub fn play(&self) -> Result<(), JsValue> {
        self.with_app(SaddlepathApp::play)
    }

    /// Pauses playback.
    ///
    /// # Errors
    /// Before the app started.
    pub fn pause(&self) -> Result<(), JsValue> {
        self.with_app(SaddlepathApp::pause)
    }

    /// Moves the playback time to `t` seconds (clamped to the movement), as the slider.
    ///
    /// # Errors
    /// Before the app started.
    pub fn seek(&self, t: f64) -> Result<(), JsValue> {
        self.with_app(|app| app.seek(t))
    }

    /// Sets `K` (2 to 1000), as the K slider.
    ///
    /// # Errors
    /// For a refused `K`, or before the app started.
    pub fn set_kernels(&self, kernels: usize) -> Result<(), JsValue> {
        self.try_with_app(|app| app.set_kernels(kernels))
    }

    /// Sets one model parameter by name (`alpha_y`, `beta_y`, `tau`, `alpha_x`, `smp_alpha`,
    /// `smp_beta`, `smp_nu`, `noise`), as typing it into its slider.
    ///
    /// # Errors
    /// For another name, a refused value, or before the app started.
    pub fn set_param(&self, name: &str, value: f64) -> Result<(), JsValue> {
        self.try_with_app(|app| app.set_param(name, value))
    }

    /// Sets the SMP topology, `chain` or `cycle`.
    ///
    /// # Errors
    /// For another name, or before the app started.
    pub fn set_topology(&self, name: &str) -> Result<(), JsValue> {
        self.try_with_app(|app| app.set_topology(name))
    }

    /// Shows the figure tab whose label starts with `label` (for example `Eq. 9`).
    ///
    /// # Errors
    /// When no tab matches, or before the app started.
    pub fn show_tab(&self, label: &str) -> Result<(), JsValue> {
        self.try_with_app(|app| app.show_tab(label))
    }

    /// Holds the SMP at the saddle active now, as H or the Hold button.
    ///
    /// # Errors
    /// When the live run cannot be built, or before the app started.
    pub fn hold(&self) -> Result<(), JsValue> {
        self.try_with_app(SaddlepathApp::hold)
    }

    /// Releases a hold, as H again or the Release button.
    ///
    /// # Errors
    /// Before the app started.
    pub fn release(&self) -> Result<(), JsValue> {
        self.with_app(SaddlepathApp::release)
    }

    /// Asks saddle `i` (0-based) to dwell `seconds`, as typing it in the timeline's editor (one
    /// undoable command, designed by the library).
    ///
    /// # Errors
    /// For a saddle out of range, a bad dwell or a refused design, or before the app started.
    pub fn set_dwell(&self, i: usize, seconds: f64) -> Result<(), JsValue> {
        self.try_with_app(|app| app.set_dwell(i, seconds))
    }

    /// Shows the 2-D canvas (`"2d"`) or the 3-D view (`"3d"`), as the switch above the canvas.
    ///
    /// # Errors
    /// For another name, or before the app started.
    pub fn set_view(&self, mode: &str) -> Result<(), JsValue> {
        self.try_with_app(|app| app.set_view(mode))
    }

    /// Turns the 3-D camera to `XY`, `XZ`, `YZ` or `Perspective`, as its buttons.
    ///
    /// # Errors
    /// For another name, or before the app started.
    pub fn set_camera(&self, preset: &str) -> Result<(), JsValue> {
        self.try_with_app(|app| app.set_camera(preset))
    }

    /// Selects SMP saddle `i` (0-based) in the 3-D view, as clicking it (its rings show).
    ///
    /// # Errors
    /// For a saddle out of range, or before the app started.
    pub fn select_saddle(&self, i: usize) -> Result<(), JsValue> {
        self.try_with_app(|app| app.select_saddle(i))
    }

    /// Turns SMP saddle `i` by `radians` about its own axis `axis` (0 = x, 1 = y, 2 = z), as
    /// dragging that ring: one undoable command.
    ///
    /// # Errors
    /// For a bad saddle, axis or angle, a planar document, or before the app started.
    pub fn turn_saddle(&self, i: usize, axis: usize, radians: f64) -> Result<(), JsValue> {
        self.try_with_app(|app| app.turn_saddle(i, axis, radians))
    }

    /// Imports a pose CSV given as text, as dropping the file: through the library's parser;
    /// a refused file (the error names its line) changes nothing.
    ///
    /// # Errors
    /// The parser's error, or before the app started.
    pub fn import_pose_csv(&self, text: &str) -> Result<(), JsValue> {
        self.try_with_app(|app| app.import_pose_csv("poses.csv", text))
    }

    /// Loads a pose preset (`pick-and-place`, `pouring`, `screw-in`), as its button.
    ///
    /// # Errors
    /// For an unknown name, or before the app started.
    pub fn load_pose_preset(&self, name: &str) -> Result<(), JsValue> {
        self.try_with_app(|app| app.load_pose_preset(name))
    }

    /// Decides route `route` (1 or 2) at the playback time, as its key or a click on it (view
    /// state: no undo step). Refused, with the reason on the status line and nothing changed,
    /// without a branch or once the decision can no longer change the route.
    ///
    /// # Errors
    /// As above, or before the app started.
    pub fn decide(&self, route: usize) -> Result<(), JsValue> {
        self.try_with_app(|app| {
            let (session, view) = app.session_and_view();
            let route = route.checked_sub(1).unwrap_or(usize::MAX);
            crate::views::branch::decide(session, view, route)
        })
    }

    /// "Let state decide" on or off, as its checkbox.
    ///
    /// # Errors
    /// Before the app started.
    pub fn decide_by_state(&self, on: bool) -> Result<(), JsValue> {
        self.with_app(|app| app.view_mut().routes.by_state = on)
    }

    /// Finishes a stroke through the task-space points `xy` (`[x0, y0, x1, y1, …]`) as the Draw
    /// tool does: a stroke starting on the path (past its start) becomes a branch, any other a
    /// new path (one undoable command, learned before it returns).
    ///
    /// # Errors
    /// For an odd number of coordinates, a refused stroke or branch, or before the app started.
    pub fn stroke(&self, xy: Vec<f64>) -> Result<(), JsValue> {
        self.try_with_app(|app| {
            if !xy.len().is_multiple_of(2) {
                return Err(crate::error::AppError::Stroke(
                    "a stroke's coordinates come in (x, y) pairs".into(),
                ));
            }
            let samples: Vec<[f64; 2]> = xy.chunks_exact(2).map(|p| [p[0], p[1]]).collect();
            let (session, view) = app.session_and_view();
            crate::views::branch::stroke(session, view, &samples)
        })
    }

    /// Removes the branch (one undoable command).
    ///
    /// # Errors
    /// Without a branch, or before the app started.
    pub fn remove_branch(&self) -> Result<(), JsValue> {
        self.try_with_app(|app| {
            let session = app.session_mut();
            session.apply(crate::command::Command::RemoveBranch, None)?;
            session.finish()
        })
    }

    fn try_with_app(
        &self,
        f: impl FnOnce(&mut SaddlepathApp) -> Result<(), crate::error::AppError>,
    ) -> Result<(), JsValue> {
        let mut app = self
            .runner
            .app_mut::<SaddlepathApp>()
            .ok_or_else(|| JsValue::from_str("the app has not started"))?;
        f(&mut app).map_err(|e| JsValue::from_str(&e.to_string()))
    }

    fn with_app(&self, f: impl FnOnce(&mut SaddlepathApp)) -> Result<(), JsValue> {
        let mut app = self
            .runner
            .app_mut::<SaddlepathApp>()
            .ok_or_else(|| JsValue::from_str("the app has not started"))?;
        f(&mut app);
        Ok(())
    }

    /// True once the app has panicked (the page shows the message in `#panic_message`).
    pub fn has_panicked(&self) -> bool {
        self.runner.has_panicked()
    }
}

/// Shows any panic in the page's `#panic_message` element (un-hidden) instead of a frozen
/// canvas, and logs it. eframe's own hook (installed after this one) chains to it.
pub fn install_panic_hook() {
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let message = format!(
            "Saddlepath stopped with an error: {info}. Reload the page; your last saved document will be restored."
        );
        web_sys::console::error_1(&JsValue::from_str(&message));
        if let Some(element) = web_sys::window()
            .and_then(|w| w.document())
            .and_then(|d| d.get_element_by_id("panic_message"))
        {
            element.set_text_content(Some(&message));
            element.remove_attribute("hidden").ok();
        }
        previous(info);
    }));
}
