//! The top bar: the session's name, Open, the folded settings' button, progress and
//! Cancel, notices, the error banner and the one-line introduction.

use super::*;

impl ThreeFlowApp {
    pub(super) fn top_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            ui.strong("3DFlow");
            if let Some(l) = &self.loaded {
                ui.label(format!(
                    "{} · {}",
                    l.name.split('/').next().unwrap_or(""),
                    count(l.session.num_deltas(), "snapshot")
                ));
            }
            let open = ui
                .button("Open…")
                .on_hover_text("Open a zip of snapshots, or several snapshot files");
            self.controls.push(("openButton", open.rect));
            if open.clicked() {
                pick_files(self.inbox.clone(), ui.ctx().clone());
            }
            if !self.page.side_panel && !self.embed {
                let r = ui
                    .toggle_value(&mut self.settings_open, "☰ Settings")
                    .on_hover_text("Show or hide the settings");
                self.controls.push(("settingsButton", r.rect));
            }
            match self.state {
                State::Loading | State::Summarizing => {
                    let elapsed = (now_ms() - self.phase_started) / 1000.0;
                    let eta = if self.progress > 0.02 {
                        elapsed * (1.0 - self.progress) / self.progress
                    } else {
                        f64::NAN
                    };
                    let text = if eta.is_finite() {
                        format!(
                            "{} {:.0}% · {:.0} s left",
                            self.phase,
                            self.progress * 100.0,
                            eta.ceil()
                        )
                    } else {
                        format!("{} {:.0}%", self.phase, self.progress * 100.0)
                    };
                    let w = ui.available_width().clamp(120.0, 300.0);
                    ui.add(
                        egui::ProgressBar::new(self.progress as f32)
                            .desired_width(w)
                            .text(text),
                    );
                    let c = ui
                        .button("Cancel")
                        .on_hover_text("Stop; the session on screen stays");
                    self.controls.push(("cancelButton", c.rect));
                    if c.clicked() {
                        self.cancel();
                    }
                }
                State::Ready => {
                    ui.label(format!("{} on screen", count(self.mesh_faces, "face")));
                }
                _ => {}
            }
            if let Some((text, at)) = &self.notice {
                if now_ms() - at < 5000.0 {
                    ui.colored_label(ACCENT, text);
                } else {
                    self.notice = None;
                }
            }
        });
        if let Some(e) = self.error.clone() {
            egui::Frame::new()
                .fill(rgb(theme::ERROR_BG))
                .inner_margin(6.0)
                .show(ui, |ui| {
                    ui.horizontal_wrapped(|ui| {
                        ui.colored_label(rgb(theme::ERROR_TEXT), format!("⚠ {e}"));
                        if ui.button("Dismiss").clicked() {
                            self.error = None;
                            self.state = if self.has_summary() {
                                State::Ready
                            } else {
                                State::Idle
                            };
                        }
                        if !self.has_summary() {
                            let demo = ui.button("Open the demo session");
                            self.controls.push(("demoButton", demo.rect));
                            if demo.clicked() {
                                self.load_url(DEMO.into(), &ui.ctx().clone());
                            }
                        }
                    });
                });
        }
        if !self.embed && !self.busy() {
            ui.add(
                egui::Label::new(
                    egui::RichText::new(
                        "A sculpting session, summarized: pick a row of the timeline to see \
                         the session in fewer or more steps.",
                    )
                    .weak(),
                )
                .wrap(),
            );
        }
    }
}
