//! "Export GIF" and "Record video": the level on screen put on screen frame by frame on
//! the clip's own clock (`app::video` plans the frames: the step, the warp's moment, the
//! turntable's turn), each frame captured from the 3D view once it is drawn and handed to
//! its encoder: a GIF's to the worker, which scales and encodes it (`io::gif`); a video's
//! to the browser's `VideoEncoder` (`webcodecs`). The page stays live, and a slow machine
//! gives the same file, only later. Cancel drops it.

use super::webcodecs::{VideoSink, KEY_EVERY};
use super::*;
use crate::app::video::{ClipFrame, VideoPlan};
use crate::io::gif::scaled_size;

/// At most this many captured frames wait for encoding.
const IN_FLIGHT: usize = 3;

/// Where a clip's frames go.
pub(super) enum Sink {
    /// To the worker's GIF encoder, scaled to this width (0: as captured).
    Gif { width: u32 },
    /// To a video encoder on this codec, made with the first frame's size.
    Video {
        codec: &'static str,
        sink: Option<VideoSink>,
    },
}

/// Where a clip stands.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Stage {
    /// Frame `next` is to be put on screen.
    Show,
    /// Put on screen at frame count `shown_at`; captured once drawn.
    Settle { shown_at: u64 },
    /// The capture was asked for; its pixels come in a message.
    Capturing,
    /// Every frame was sent; the encoder is finishing the file.
    Finishing,
}

/// A clip being made.
pub(super) struct ClipExport {
    frames: Vec<ClipFrame>,
    next: usize,
    sent: usize,
    encoded: usize,
    stage: Stage,
    row: usize,
    /// The camera's turn when it started (put back at the end).
    yaw: f32,
    name: String,
    /// The clip's length, ms.
    length_ms: f64,
    sink: Sink,
    /// Where the capture's pixels arrive.
    shot: Arc<Mutex<Option<egui::ColorImage>>>,
}

impl ClipExport {
    /// How far it is, 0..1: a GIF's frames encoded (the worker says), a video's given to
    /// the encoder (it may hold some back until the end) of all.
    pub(super) fn progress(&self) -> f64 {
        let done = if self.is_video() {
            self.sent
        } else {
            self.encoded
        };
        done as f64 / self.frames.len().max(1) as f64
    }

    /// Whether the encoder is [`IN_FLIGHT`] frames behind the capture: the next frame
    /// waits. The worker says how many GIF frames it encoded; the video encoder, how
    /// many frames wait for it (it may hold frames back to encode them better, so its
    /// output is no measure).
    fn behind(&self) -> bool {
        match &self.sink {
            Sink::Gif { .. } => self.sent >= self.encoded + IN_FLIGHT,
            Sink::Video { sink, .. } => sink.as_ref().is_some_and(|v| v.queued() >= IN_FLIGHT),
        }
    }

    /// A video, not a GIF.
    pub(super) fn is_video(&self) -> bool {
        matches!(self.sink, Sink::Video { .. })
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
        let width = self.clip.gif_width;
        self.start_clip(ctx, Sink::Gif { width });
    }

    /// Starts a video of the level on screen, from its first step, with the browser's
    /// video encoder; with `MediaRecorder` where there is none.
    pub(super) fn record_video(&mut self, ctx: &egui::Context) {
        match super::webcodecs::codec() {
            Some(codec) => self.start_clip(ctx, Sink::Video { codec, sink: None }),
            None => self.record_video_live(ctx),
        }
    }

    fn start_clip(&mut self, ctx: &egui::Context, sink: Sink) {
        if self.clip_export.is_some() || self.recording.is_some() || self.busy() {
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
        let moving = self.display.warps() || self.clip.turntable;
        let (frames, name, doing) = match sink {
            Sink::Gif { .. } => (
                plan.gif_frames(moving),
                self.clip_name(steps, "gif"),
                "making",
            ),
            Sink::Video { .. } => (
                plan.video_frames(moving),
                self.clip_name(steps, "webm"),
                "recording",
            ),
        };
        self.notice = Some((format!("{doing} {name}…"), now_ms()));
        self.clip_export = Some(ClipExport {
            frames,
            next: 0,
            sent: 0,
            encoded: 0,
            stage: Stage::Show,
            row,
            yaw: self.camera.yaw,
            name,
            length_ms: plan.length_ms(),
            sink,
            shot: Default::default(),
        });
        ctx.request_repaint();
    }

    /// The clip's clock while a clip is made (a warp plays by it), else the page's.
    pub(super) fn clip_now(&self) -> f64 {
        self.clip_export
            .as_ref()
            .and_then(|g| g.frames.get(g.next.min(g.frames.len().saturating_sub(1))))
            .map_or_else(now_ms, |f| f.at_ms)
    }

    /// Once a frame while a clip is made: puts the next frame on screen, and asks for its
    /// capture once it is drawn (a frame after it was put there, its mesh uploaded).
    pub(super) fn drive_clip(&mut self, ctx: &egui::Context) {
        let frame_no = ctx.cumulative_frame_nr();
        let drawn = self.drawn_version == self.mesh_version && !self.frame_pending;
        let Some(g) = self.clip_export.as_mut() else {
            return;
        };
        ctx.request_repaint();
        if let Sink::Video { sink: Some(v), .. } = &g.sink {
            let failed = v.error();
            if failed.is_some() {
                v.cancel();
            }
            let finished = g.stage == Stage::Finishing && v.done();
            if let Some(e) = failed {
                self.end_clip();
                return self.set_notice_error(e);
            }
            if finished {
                return self.end_clip();
            }
        }
        match g.stage {
            Stage::Show => {
                if g.next >= g.frames.len() {
                    g.stage = Stage::Finishing;
                    let name = g.name.clone();
                    let started = match &g.sink {
                        Sink::Gif { .. } => false,
                        Sink::Video { sink: Some(v), .. } => {
                            v.finish(name.clone(), g.length_ms, self.inbox.clone(), ctx.clone());
                            true
                        }
                        Sink::Video { sink: None, .. } => return self.end_clip(),
                    };
                    if started {
                        self.notice = Some(("writing the video…".into(), now_ms()));
                    } else {
                        self.notice = Some(("writing the GIF…".into(), now_ms()));
                        self.post_gif(&ToWorker::GifEnd { name }, &[]);
                    }
                    return;
                }
                // The encoder works behind the capture: wait when it is far behind.
                if g.behind() {
                    return;
                }
                let f = g.frames[g.next];
                let (row, yaw) = (g.row, g.yaw);
                g.stage = Stage::Settle { shown_at: frame_no };
                self.camera.yaw = yaw + f.turn;
                self.camera_goal = None;
                let Some(s) = self.loaded.as_mut().and_then(|l| l.summary.as_mut()) else {
                    return self.cancel_clip();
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
                    self.on_shot(shot);
                }
            }
            Stage::Finishing => {}
        }
    }

    /// A captured frame: to its encoder, and on to the next.
    fn on_shot(&mut self, shot: egui::ColorImage) {
        let Some(g) = self.clip_export.as_mut() else {
            return;
        };
        let [w, h] = [shot.size[0] as u32, shot.size[1] as u32];
        let frame = g.frames[g.next];
        let first = g.sent == 0;
        g.next += 1;
        g.sent += 1;
        g.stage = Stage::Show;
        let rgba = shot.as_raw();
        let failed = match &mut g.sink {
            Sink::Gif { width } => {
                // The first frame sets the GIF's size.
                let start = first.then(|| {
                    let (width, height) = scaled_size(w, h, Some(*width));
                    ToWorker::GifStart { width, height }
                });
                let msg = ToWorker::GifFrame {
                    width: w,
                    height: h,
                    delay_cs: frame.delay_cs,
                };
                if let Some(m) = start {
                    self.post_gif(&m, &[]);
                }
                return self.post_gif(&msg, &[rgba]);
            }
            Sink::Video { codec, sink } => {
                // The first frame sets the video's size; a still clip is all key frames.
                let key = first || frame.show_ms > 100.0 || (g.sent - 1) % KEY_EVERY == 0;
                let pushed = match sink {
                    Some(v) => v.push(rgba, (w, h), &frame, key),
                    None => VideoSink::start(codec, (w, h)).and_then(|mut v| {
                        let r = v.push(rgba, (w, h), &frame, key);
                        *sink = Some(v);
                        r
                    }),
                };
                pushed.err()
            }
        };
        if let Some(e) = failed {
            self.cancel_clip();
            self.set_notice_error(e);
        }
    }

    /// The worker encoded `frames`.
    pub(super) fn on_gif_progress(&mut self, frames: usize) {
        if let Some(g) = self.clip_export.as_mut() {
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
        if self.clip_export.is_none() {
            return; // cancelled since
        }
        self.end_clip();
        let saved = match bytes {
            Some(b) => save_bytes(&name, b, "image/gif")
                .map(|saved| format!("{saved} ({w} × {h}, {})", count(n, "frame"))),
            None => Err("the worker sent no GIF; try again".into()),
        };
        self.report(saved);
    }

    /// Stops making a clip and throws it away.
    pub(super) fn cancel_clip(&mut self) {
        let text = match self.clip_export.as_ref().map(|g| &g.sink) {
            None => return,
            Some(Sink::Gif { .. }) => {
                self.post_gif(&ToWorker::GifCancel, &[]);
                "GIF cancelled"
            }
            Some(Sink::Video { sink, .. }) => {
                if let Some(v) = sink {
                    v.cancel();
                }
                "video cancelled"
            }
        };
        self.end_clip();
        self.notice = Some((text.into(), now_ms()));
    }

    /// The camera back where it was.
    pub(super) fn end_clip(&mut self) {
        if let Some(g) = self.clip_export.take() {
            self.camera.yaw = g.yaw;
        }
    }

    fn post_gif(&mut self, msg: &ToWorker, buffers: &[&[u8]]) {
        match &mut self.link {
            Some(link) => link.send(msg, buffers),
            None => {
                self.end_clip();
                self.set_error("the worker is not running; reload the page".into());
            }
        }
    }
}
