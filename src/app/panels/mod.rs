//! The page's panels, in plain egui: each reads what it shows from a small input struct
//! and sends [`AppCommand`]s into a [`Sent`]; none of them changes the app itself. They
//! build and are tested natively (`tests/panels.rs`, with egui_kittest); the page
//! (`app::web`) lays them out and runs what they send.

pub mod settings;
pub mod style;
pub mod timeline;
pub mod top_bar;
pub mod view3d;

use super::command::AppCommand;
use egui::Rect;

/// What the panels sent in a frame, and where their named controls were drawn (for
/// `threedflow.layout()`).
#[derive(Debug, Default)]
pub struct Sent {
    /// Commands, in the order they were sent.
    pub commands: Vec<AppCommand>,
    /// Named controls (e.g. "nextStep", "exportButton") and their rectangles.
    pub controls: Vec<(&'static str, Rect)>,
}

impl Sent {
    /// Sends `cmd`.
    pub fn send(&mut self, cmd: AppCommand) {
        self.commands.push(cmd);
    }

    /// Names the button `resp` and sends `cmd` when it was clicked.
    pub fn button(&mut self, name: &'static str, resp: &egui::Response, cmd: AppCommand) {
        self.control(name, resp.rect);
        if resp.clicked() {
            self.send(cmd);
        }
    }

    /// Names the control drawn at `rect`.
    pub fn control(&mut self, name: &'static str, rect: Rect) {
        self.controls.push((name, rect));
    }
}
