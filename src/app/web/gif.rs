//! "Export GIF": the level on screen put on screen frame by frame on the clip's own clock
//! (`app::video` plans the frames: the step, the warp's moment, the turntable's turn), each
//! frame captured from the 3D view once it is drawn and handed to the worker, which scales
//! and encodes it (`io::gif`), so that the page stays live and a slow machine gives the
//! same GIF, only later. Cancel drops it.

use super::*;
use crate::app::video::{GifFrame, VideoPlan};
use crate::io::gif::scaled_size;

/// At most this many captured frames wait in the worker for encoding.
const IN_FLIGHT: usize = 3;

/// Where a GIF export stands.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Stage {
    /// Frame `next` is to be put on screen.
    Show,
    /// Put on screen at frame count `shown_at`; captured once drawn.
    Settle { shown_at: u64 },
    /// The capture was asked for; its pixels come in a message.
    Capturing,
    /// Every frame was sent; the worker is finishing the file.
    Finishing,
}

/// A GIF being made.
pub(super) struct GifExport {
    frames: Vec<GifFrame>,
    next: usize,
    sent: usize,
    encoded: usize,
    stage: Stage,
    row: usize,
    /// The camera's turn when it started (put back at the end).
    yaw: f32,
    name: String,
    /// The width chosen (0: as captured).
    width: u32,
    /// Where the capture's pixels arrive.
    shot: Arc<Mutex<Option<egui::ColorImage>>>,
}

impl GifExport {
    /// How far it is, 0..1: frames encoded of all.
    pub(super) fn progress(&self) -> f64 {
        self.encoded as f64 / self.frames.len().max(1) as f64
    }
}

impl ThreeFlowApp {
    /// The name a clip of the level on screen is saved as: `demo-level4.webm`.
    pub(super) fn clip_name(&self, steps: usize, ext: &str) -> String {
        let file = self.loaded.as_ref().map_or("3dflow", |l| l.file.as_str());
        let stem = file.rsplit_once('.').map_or(file, |(a, _)| a);
        let stem = stem.rsplit('/').next().unwrap_or(stem);
        format!("{stem}-level{steps}.{ext}")
    }

    /// Starts a GIF of the level on screen, from its first step.
    pub(super) fn export_gif(&mut self, ctx: &egui::Context) {
        if self.gif.is_some() || self.recording.is_some() || self.busy() {
            return;
        }
        let Some(s) = self.loaded.as_mut().and_then(|l| l.summary.as_mut()) else {
            return;
        };
        let row = s.view.row;
        let steps = s.view.rows.get(row).copied().unwrap_or(1);
        if s.view.playing {
            s.view.apply(&s.levels, Command::TogglePlay);
        }
        let plan = VideoPlan::with_hold(steps, self.clip.hold_ms as f64);
        let frames = plan.gif_frames(self.display.warps() || self.clip.turntable);
        let name = self.clip_name(steps, "gif");
        self.notice = Some((format!("making {name}…"), now_ms()));
        self.gif = Some(GifExport {
            frames,
            next: 0,
            sent: 0,
            encoded: 0,
            stage: Stage::Show,
            row,
            yaw: self.camera.yaw,
            name,
            width: self.clip.gif_width,
            shot: Default::default(),
        });
        ctx.request_repaint();
    }

    /// The clip's clock while a GIF is made (a warp plays by it), else the page's.
    pub(super) fn clip_now(&self) -> f64 {
        self.gif
            .as_ref()
            .and_then(|g| g.frames.get(g.next.min(g.frames.len().saturating_sub(1))))
            .map_or_else(now_ms, |f| f.at_ms)
    }

    /// Once a frame while a GIF is made: puts the next frame on screen, and asks for its
    /// capture once it is drawn (a frame after it was put there, its mesh uploaded).
    pub(super) fn drive_gif(&mut self, ctx: &egui::Context) {
        let frame_no = ctx.cumulative_frame_nr();
        let drawn = self.drawn_version == self.mesh_version && !self.frame_pending;
        let Some(g) = self.gif.as_mut() else {
            return;
        };
        ctx.request_repaint();
        match g.stage {
            Stage::Show => {
                if g.next >= g.frames.len() {
                    g.stage = Stage::Finishing;
                    let msg = ToWorker::GifEnd {
                        name: g.name.clone(),
                    };
                    self.notice = Some(("writing the GIF…".into(), now_ms()));
                    return self.post_gif(&msg, &[]);
                }
                // The worker encodes behind the capture: wait when it is far behind.
                if g.sent >= g.encoded + IN_FLIGHT {
                    return;
                }
                let f = g.frames[g.next];
                let (row, yaw) = (g.row, g.yaw);
                g.stage = Stage::Settle { shown_at: frame_no };
                self.camera.yaw = yaw + f.turn;
                self.camera_goal = None;
                let Some(s) = self.loaded.as_mut().and_then(|l| l.summary.as_mut()) else {
                    return self.cancel_gif();
                };
                let current = (s.view.row == row).then_some(s.view.step);
                if current != Some(f.step) {
                    s.view
                        .apply(&s.levels, Command::Select { row, step: f.step });
                }
            }
            Stage::Settle { shown_at } => {
                if drawn && frame_no >= shown_at + 2 {
                    if let Some(view) = self.view_rect {
                        g.stage = Stage::Capturing;
                        let (slot, repaint) = (g.shot.clone(), ctx.clone());
                        let ppp = ctx.pixels_per_point();
                        ctx.send_viewport_cmd(egui::ViewportCommand::Screenshot(
                            egui::ScreenshotCallback::new(move |img| {
                                if let Ok(mut s) = slot.lock() {
                                    *s = Some(img.region(&view, Some(ppp)));
                                }
                                repaint.request_repaint();
                            }),
                        ));
                    }
                }
            }
            Stage::Capturing => {
                let shot = g.shot.lock().ok().and_then(|mut s| s.take());
                if let Some(shot) = shot {
                    self.on_gif_shot(shot);
                }
            }
            Stage::Finishing => {}
        }
    }

    /// A captured frame: to the worker, and on to the next.
    fn on_gif_shot(&mut self, shot: egui::ColorImage) {
        let Some(g) = self.gif.as_mut() else {
            return;
        };
        let [w, h] = [shot.size[0] as u32, shot.size[1] as u32];
        // The first frame sets the GIF's size.
        let start = (g.sent == 0).then(|| {
            let (width, height) = scaled_size(w, h, Some(g.width));
            ToWorker::GifStart { width, height }
        });
        let delay_cs = g.frames[g.next].delay_cs;
        g.next += 1;
        g.sent += 1;
        g.stage = Stage::Show;
        let rgba = shot.as_raw();
        if let Some(m) = start {
            self.post_gif(&m, &[]);
        }
        self.post_gif(
            &ToWorker::GifFrame {
                width: w,
                height: h,
                delay_cs,
            },
            &[rgba],
        );
    }

    /// The worker encoded `frames`.
    pub(super) fn on_gif_progress(&mut self, frames: usize) {
        if let Some(g) = self.gif.as_mut() {
            g.encoded = frames;
        }
    }

    /// The worker's GIF: saved, and the view as it was.
    pub(super) fn on_gif(
        &mut self,
        name: String,
        bytes: Option<&[u8]>,
        (w, h, n): (u32, u32, usize),
    ) {
        if self.gif.is_none() {
            return; // cancelled since
        }
        self.end_gif();
        let saved = match bytes {
            Some(b) => save_bytes(&name, b, "image/gif")
                .map(|saved| format!("{saved} ({w} × {h}, {})", count(n, "frame"))),
            None => Err("the worker sent no GIF; try again".into()),
        };
        self.report(saved);
    }

    /// Stops making a GIF and throws it away.
    pub(super) fn cancel_gif(&mut self) {
        if self.gif.is_some() {
            self.post_gif(&ToWorker::GifCancel, &[]);
            self.end_gif();
            self.notice = Some(("GIF cancelled".into(), now_ms()));
        }
    }

    /// The camera back where it was.
    pub(super) fn end_gif(&mut self) {
        if let Some(g) = self.gif.take() {
            self.camera.yaw = g.yaw;
        }
    }

    fn post_gif(&mut self, msg: &ToWorker, buffers: &[&[u8]]) {
        match &mut self.link {
            Some(link) => link.send(msg, buffers),
            None => {
                self.end_gif();
                self.set_error("the worker is not running; reload the page".into());
            }
        }
    }
}
