//! "Record video": the canvas recorded with the browser's `MediaRecorder` (WebM) while the
//! level on screen plays step by step, each step held the Share row's time, the camera
//! turning once around the model when the turntable is on (`app::video` times it); the
//! file is offered as a download when the recorder stops, and Cancel discards it.

use super::*;
use crate::app::video::VideoPlan;
use std::cell::Cell;

/// A recording in progress.
pub(super) struct Recording {
    recorder: web_sys::MediaRecorder,
    plan: VideoPlan,
    started: f64,
    row: usize,
    /// The camera's turn when it started, and whether it turns (put back at the end).
    yaw: f32,
    turntable: bool,
    cancelled: Rc<Cell<bool>>,
    _on_data: Closure<dyn FnMut(web_sys::BlobEvent)>,
    _on_stop: Closure<dyn FnMut(JsValue)>,
}

impl Recording {
    /// How far it is, 0..1.
    pub(super) fn progress(&self) -> f64 {
        self.plan.progress(now_ms() - self.started)
    }
}

/// The first WebM type this browser records.
fn webm_type() -> Option<&'static str> {
    // VP8 first: it encodes several times faster than VP9 in software. The video's length
    // still depends on the machine: a canvas that does not change gives the recorder no
    // frames (so the last hold is not in the file), and frames still queued when it
    // stops are lost. That is why `webcodecs` is used wherever the browser has it.
    [
        "video/webm;codecs=vp8",
        "video/webm;codecs=vp9",
        "video/webm",
    ]
    .into_iter()
    .find(|t| web_sys::MediaRecorder::is_type_supported(t))
}

impl ThreeFlowApp {
    /// Starts recording the level on screen from its first step, live (a browser without
    /// WebCodecs).
    pub(super) fn record_video_live(&mut self, ctx: &egui::Context) {
        if self.recording.is_some() || self.clip_export.is_some() || self.busy() {
            return;
        }
        let Some(steps) = self
            .loaded
            .as_ref()
            .and_then(|l| l.summary.as_ref())
            .map(|s| s.view.rows.get(s.view.row).copied().unwrap_or(1))
        else {
            return;
        };
        let name = self.clip_name(steps, "webm");
        let (clip, yaw) = (self.clip, self.camera.yaw);
        let Some(s) = self.loaded.as_mut().and_then(|l| l.summary.as_mut()) else {
            return;
        };
        let row = s.view.row;
        let started = (|| -> Result<Recording, String> {
            let mime = webm_type().ok_or("this browser cannot record WebM video")?;
            let canvas: web_sys::HtmlCanvasElement = window()
                .document()
                .and_then(|d| d.get_element_by_id("threedflow_canvas"))
                .ok_or("no canvas")?
                .unchecked_into();
            let stream = canvas
                .capture_stream_with_frame_request_rate(30.0)
                .map_err(|e| format!("the canvas cannot be recorded ({e:?})"))?;
            let opts = web_sys::MediaRecorderOptions::new();
            opts.set_mime_type(mime);
            opts.set_video_bits_per_second(5_000_000);
            let recorder =
                web_sys::MediaRecorder::new_with_media_stream_and_media_recorder_options(
                    &stream, &opts,
                )
                .map_err(|e| format!("the video recorder did not start ({e:?})"))?;
            let chunks = Rc::new(RefCell::new(Array::new()));
            let c2 = chunks.clone();
            let on_data =
                Closure::<dyn FnMut(web_sys::BlobEvent)>::new(move |ev: web_sys::BlobEvent| {
                    if let Some(b) = ev.data() {
                        c2.borrow().push(&b);
                    }
                });
            recorder.set_ondataavailable(Some(on_data.as_ref().unchecked_ref()));
            let cancelled = Rc::new(Cell::new(false));
            let (cancel2, inbox, ctx_name) = (cancelled.clone(), self.inbox.clone(), name.clone());
            let ctx = ctx.clone();
            let on_stop = Closure::<dyn FnMut(JsValue)>::new(move |_| {
                if cancel2.get() {
                    return;
                }
                let opts = web_sys::BlobPropertyBag::new();
                opts.set_type("video/webm");
                let msg = match web_sys::Blob::new_with_blob_sequence_and_options(
                    &chunks.borrow(),
                    &opts,
                ) {
                    Ok(blob) => match save_blob(&ctx_name, &blob) {
                        Ok(n) => Msg::Notice(format!("saved {n}")),
                        Err(e) => Msg::Error(e),
                    },
                    Err(e) => Msg::Error(format!("the video could not be put together ({e:?})")),
                };
                inbox.borrow_mut().push_back(msg);
                ctx.request_repaint();
            });
            recorder.set_onstop(Some(on_stop.as_ref().unchecked_ref()));
            recorder
                .start_with_time_slice(1000)
                .map_err(|e| format!("the video recorder did not start ({e:?})"))?;
            Ok(Recording {
                recorder,
                plan: VideoPlan::with_hold(steps, clip.hold_ms as f64),
                started: now_ms(),
                row,
                yaw,
                turntable: clip.turntable,
                cancelled,
                _on_data: on_data,
                _on_stop: on_stop,
            })
        })();
        match started {
            Ok(r) => {
                if s.view.playing {
                    s.view.apply(&s.levels, Command::TogglePlay);
                }
                s.view.apply(&s.levels, Command::Select { row, step: 0 });
                self.recording = Some(r);
                self.notice = Some((format!("recording {name}…"), now_ms()));
            }
            Err(e) => self.set_notice_error(e),
        }
    }

    /// Once a frame while recording: the step the plan puts on screen, one step at most
    /// per frame drawn (on a slow machine the video is longer, never missing a step), and
    /// the end once the last step was drawn and held.
    pub(super) fn drive_recording(&mut self, ctx: &egui::Context) {
        let Some(r) = &self.recording else {
            return;
        };
        let elapsed = now_ms() - r.started;
        let target = r.plan.step_at(elapsed);
        let (row, steps) = (r.row, r.plan.steps);
        if r.turntable {
            self.camera.yaw = r.yaw + r.plan.turn_at(elapsed);
            self.camera_goal = None;
        }
        let drawn = self.drawn_version == self.mesh_version;
        let Some(s) = self.loaded.as_mut().and_then(|l| l.summary.as_mut()) else {
            return self.cancel_recording();
        };
        let current = if s.view.row == row { s.view.step } else { 0 };
        let behind = target.is_none_or(|k| k > current);
        if behind && current + 1 < steps && drawn {
            s.view.apply(
                &s.levels,
                Command::Select {
                    row,
                    step: current + 1,
                },
            );
        } else if target.is_none() && current + 1 >= steps && drawn {
            if let Some(r) = self.recording.take() {
                let _ = r.recorder.stop();
                self.camera.yaw = r.yaw;
                // Its callbacks must outlive the stop: the file is made in `onstop`.
                self.stopped_recording = Some(r);
                self.notice = Some(("writing the video…".into(), now_ms()));
            }
        }
        ctx.request_repaint();
    }

    /// Stops a recording and throws it away.
    pub(super) fn cancel_recording(&mut self) {
        if let Some(r) = self.recording.take() {
            r.cancelled.set(true);
            let _ = r.recorder.stop();
            self.camera.yaw = r.yaw;
            self.stopped_recording = Some(r);
            self.notice = Some(("video cancelled".into(), now_ms()));
        }
    }

    pub(super) fn set_notice_error(&mut self, e: String) {
        web_sys::console::error_1(&JsValue::from_str(&e));
        self.notice = Some((e, now_ms()));
    }
}
