//! The app's files: export, the share link, import (the window, dropped files), the
//! screenshot, and the document's storage.

use super::*;

impl SaddlepathApp {
    pub(super) fn report_io(&mut self, result: Result<String, AppError>) {
        let status = match result {
            Ok(message) => Status::Info(message),
            Err(e) => Status::Error(e.to_string()),
        };
        self.session.set_status(status);
    }

    pub(super) fn export_json(&mut self) {
        let result = self.session.document().to_json().and_then(|json| {
            platform::download(
                "saddlepath-document.json",
                "application/json",
                json.as_bytes(),
            )
        });
        self.report_io(result);
    }

    pub(super) fn copy_link(&mut self, ui: &Ui) {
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

    pub(super) fn start_import(&mut self, ui: &Ui) {
        if platform::can_pick_files() {
            if let Err(e) = platform::pick_file(&self.inbox, ui.ctx()) {
                self.session.set_status(Status::Error(e.to_string()));
            }
        } else {
            self.view.import_text = Some(String::new());
        }
    }

    pub(super) fn import_window(&mut self, ui: &Ui) {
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

    pub(super) fn receive_files(&mut self, ui: &Ui) {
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

    pub(super) fn receive_screenshot(&mut self, ui: &Ui) {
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
}
