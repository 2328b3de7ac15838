//! What the app does on a user's action, and the web hook's actions through the same
//! functions: hold and release, playback, dwells, K, the parameters, the topology, the tabs.

use super::*;

impl SaddlepathApp {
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

    pub(super) fn toggle_hold(&mut self) {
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
    pub(super) fn change_params(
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
    pub(super) fn changed(&mut self) {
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
}
