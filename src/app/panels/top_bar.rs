//! The top bar: the session's name, Open, the folded settings' button, progress and
//! Cancel, notices, the error banner and the one-line introduction.

use super::style::{rgb, ACCENT};
use super::Sent;
use crate::app::command::AppCommand;
use crate::app::theme;
use crate::app::video::{Clip, GIF_WIDTHS, HOLDS_MS};
use crate::words::count;

/// A job in progress.
#[derive(Clone, Copy, Debug)]
pub struct Job<'a> {
    /// What it is doing ("reading session.zip", "summarizing"…).
    pub phase: &'a str,
    /// 0..1.
    pub progress: f64,
    /// Seconds since the phase began.
    pub elapsed: f64,
}

impl Job<'_> {
    /// "summarizing 40% · 3 s left" (the time left once there is enough progress to
    /// tell).
    pub fn text(&self) -> String {
        let eta = if self.progress > 0.02 {
            self.elapsed * (1.0 - self.progress) / self.progress
        } else {
            f64::NAN
        };
        let pct = self.progress * 100.0;
        if eta.is_finite() {
            format!("{} {pct:.0}% · {:.0} s left", self.phase, eta.ceil())
        } else {
            format!("{} {pct:.0}%", self.phase)
        }
    }
}

/// What the top bar shows.
#[derive(Clone, Copy, Debug, Default)]
pub struct TopBar<'a> {
    /// The session on screen: its name and number of snapshots.
    pub session: Option<(&'a str, usize)>,
    /// The job in progress.
    pub job: Option<Job<'a>>,
    /// Faces on screen, once ready.
    pub faces: Option<usize>,
    /// A notice to show ("saved 3dflow.png").
    pub notice: Option<&'a str>,
    /// The error banner's text.
    pub error: Option<&'a str>,
    /// A summary is on screen (else the banner offers the demo).
    pub has_summary: bool,
    /// The settings are folded (narrow page): their button, and whether they are open.
    pub settings_button: Option<bool>,
    /// Show the one-line introduction.
    pub intro: bool,
    /// Offer the Share button (a summary is on screen), and whether its row is open;
    /// its saves wait while `job` runs.
    pub share: Option<bool>,
    /// How clips (video, GIF) are made.
    pub clip: Clip,
}

/// Draws the top bar.
pub fn top_bar(ui: &mut egui::Ui, t: TopBar<'_>, out: &mut Sent) {
    ui.horizontal_wrapped(|ui| {
        ui.strong("3DFlow");
        if let Some((name, snapshots)) = t.session {
            ui.label(format!(
                "{} · {}",
                name.split('/').next().unwrap_or(""),
                count(snapshots, "snapshot")
            ));
        }
        let open = ui
            .button("Open…")
            .on_hover_text("Open a zip of snapshots, or several snapshot files");
        out.button("openButton", &open, AppCommand::Open);
        if let Some(mut open) = t.settings_button {
            let r = ui
                .toggle_value(&mut open, "☰ Settings")
                .on_hover_text("Show or hide the settings");
            out.control("settingsButton", r.rect);
            if r.changed() {
                out.send(AppCommand::SetSettingsOpen(open));
            }
        }
        if let Some(mut open) = t.share {
            let r = ui
                .toggle_value(&mut open, "Share ▾")
                .on_hover_text("Links, embed code, a .3dflow file, the step as a mesh");
            out.control("shareButton", r.rect);
            if r.changed() {
                out.send(AppCommand::SetShareOpen(open));
            }
        }
        if let Some(job) = t.job {
            let w = ui.available_width().clamp(120.0, 300.0);
            ui.add(
                egui::ProgressBar::new(job.progress as f32)
                    .desired_width(w)
                    .text(job.text()),
            );
            let c = ui
                .button("Cancel")
                .on_hover_text("Stop; the session on screen stays");
            out.button("cancelButton", &c, AppCommand::Cancel);
        } else {
            match t.faces {
                Some(faces) => {
                    ui.label(format!("{} on screen", count(faces, "face")));
                }
                None => ui.skip_ahead_auto_ids(1),
            }
            // The Cancel button's id, seen while no job runs (where the progress bar's
            // place, the label, was taken): egui restyles a button it did not draw the
            // frame before, and asks for two more frames to do it, at every job's start;
            // where the renderer draws on the CPU each costs a third of a second of a
            // core (tests/panels.rs holds it).
            let id = ui.next_auto_id();
            let at = egui::Rect::from_min_size(ui.cursor().min, egui::Vec2::ZERO);
            ui.interact(at, id, egui::Sense::hover());
        }
        if let Some(text) = t.notice {
            ui.colored_label(ACCENT, text);
        }
    });
    if t.share == Some(true) {
        share_row(ui, t.job.is_none(), out);
        clip_row(ui, t.clip, out);
    }
    if let Some(e) = t.error {
        egui::Frame::new()
            .fill(rgb(theme::ERROR_BG))
            .inner_margin(6.0)
            .show(ui, |ui| {
                ui.horizontal_wrapped(|ui| {
                    ui.colored_label(rgb(theme::ERROR_TEXT), format!("⚠ {e}"));
                    if ui.button("Dismiss").clicked() {
                        out.send(AppCommand::DismissError);
                    }
                    if !t.has_summary {
                        let demo = ui.button("Open the demo session");
                        out.button("demoButton", &demo, AppCommand::LoadDemo);
                    }
                });
            });
    }
    if t.intro {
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

/// The Share row's items: (control name, label, tooltip, command, is a save).
fn share_items() -> [(&'static str, &'static str, &'static str, AppCommand, bool); 6] {
    [
        (
            "copyLink",
            "Copy link to this view",
            "The page's address with the level, the step, the camera and the display: \
             it opens this view (back and forward move between the steps you visited)",
            AppCommand::CopyLink,
            false,
        ),
        (
            "copyEmbed",
            "Copy embed code",
            "An <iframe> for a portfolio or a tutorial, opening at this view",
            AppCommand::CopyEmbed,
            false,
        ),
        (
            "saveBundle",
            "Save .3dflow",
            "One small file with the session and its summary: it opens at once \
             (drop it here, or host it and open it with ?url=)",
            AppCommand::SaveBundle,
            true,
        ),
        (
            "recordVideo",
            "Record video (WebM)",
            "The level on screen played step by step (each step held the time below, as a \
             warp when that is on, turning when the turntable is on), recorded from the page \
             as a WebM video; Cancel stops it",
            AppCommand::RecordVideo,
            true,
        ),
        (
            "exportGif",
            "Export GIF",
            "The same clip of the 3D view as an animated GIF that loops, at the width \
             below; made frame by frame, so it plays smoothly even when the page is slow; \
             Cancel stops it",
            AppCommand::ExportGif,
            true,
        ),
        (
            "exportStep",
            "Export step as GLB",
            "The selected step's mesh, its highlight as vertex colours, for \
             rendering in other software",
            AppCommand::ExportStep,
            true,
        ),
    ]
}

/// The Share row under the bar: links, the embed code, the `.3dflow` bundle and the step
/// as GLB (`saves`: the bundle and the mesh can be written now, no job runs). An item
/// folds the row away.
fn share_row(ui: &mut egui::Ui, saves: bool, out: &mut Sent) {
    ui.horizontal_wrapped(|ui| {
        for (name, label, tip, cmd, is_save) in share_items() {
            let r = ui
                .add_enabled(saves || !is_save, egui::Button::new(label))
                .on_hover_text(tip);
            out.button(name, &r, cmd);
            if r.clicked() {
                out.send(AppCommand::SetShareOpen(false));
            }
        }
    });
}

/// The control names of the hold times, in [`HOLDS_MS`]' order.
const HOLD_NAMES: [&str; 3] = ["hold300", "hold600", "hold1200"];

/// The control names of the GIF widths, in [`GIF_WIDTHS`]' order.
const WIDTH_NAMES: [&str; 4] = ["gifWidth320", "gifWidth480", "gifWidth640", "gifWidthView"];

/// The clips' choices under the Share row: how long a step is held, the turntable, the
/// GIF's width. Choosing keeps the row open.
fn clip_row(ui: &mut egui::Ui, clip: Clip, out: &mut Sent) {
    ui.horizontal_wrapped(|ui| {
        ui.label("Video and GIF: each step");
        for (ms, name) in HOLDS_MS.into_iter().zip(HOLD_NAMES) {
            let r = ui
                .selectable_label(clip.hold_ms == ms, format!("{} s", ms as f64 / 1000.0))
                .on_hover_text("How long each step is held (the last twice as long)");
            out.button(
                name,
                &r,
                AppCommand::SetClip(Clip {
                    hold_ms: ms,
                    ..clip
                }),
            );
        }
        let mut turn = clip.turntable;
        let r = ui
            .checkbox(&mut turn, "Turntable")
            .on_hover_text("The camera turns once around the model over the clip");
        out.control("turntable", r.rect);
        if r.changed() {
            out.send(AppCommand::SetClip(Clip {
                turntable: turn,
                ..clip
            }));
        }
        ui.label("· GIF width");
        for (w, name) in GIF_WIDTHS.into_iter().zip(WIDTH_NAMES) {
            let text = if w == 0 {
                "view".to_string()
            } else {
                w.to_string()
            };
            let r = ui
                .selectable_label(clip.gif_width == w, text)
                .on_hover_text(if w == 0 {
                    "As wide as the 3D view on screen".to_string()
                } else {
                    format!("{w} pixels wide, the view's aspect kept (never wider than the view)")
                });
            out.button(
                name,
                &r,
                AppCommand::SetClip(Clip {
                    gif_width: w,
                    ..clip
                }),
            );
        }
    });
}
