//! "Record video" with the browser's `VideoEncoder` (WebCodecs): each frame of the clip
//! is captured like a GIF's, encoded with the clip's own time on it, and put in a WebM
//! file (`io::webm`) once the encoder has flushed. A loaded machine makes the same video,
//! only later; a browser without WebCodecs VP8 or VP9 records with `MediaRecorder`
//! instead (`record`).

use super::*;
use crate::app::video::ClipFrame;
use crate::io::webm::{self, EncodedFrame};
use std::cell::Cell;

/// The codecs tried, best first: VP8 encodes several times faster than VP9 in software.
const CODECS: [&str; 2] = ["vp8", "vp09.00.10.08"];

/// Bits a second: a model on a plain background stays sharp.
const BITRATE: u32 = 5_000_000;

/// A key frame at least this often in a moving clip (a cluster each, to seek to).
pub(super) const KEY_EVERY: usize = 30;

thread_local! {
    /// The codec this browser encodes, once asked (`probe`).
    static CODEC: Cell<Option<&'static str>> = const { Cell::new(None) };
}

/// Asks the browser, once, which of [`CODECS`] it encodes; "Record video" uses it from
/// then on (until it answers, or without WebCodecs, `MediaRecorder`).
pub(super) fn probe() {
    let has = Reflect::has(&window(), &JsValue::from_str("VideoEncoder")).unwrap_or(false);
    if !has {
        return;
    }
    wasm_bindgen_futures::spawn_local(async {
        for codec in CODECS {
            let config = web_sys::VideoEncoderConfig::new(codec, 720, 1280);
            config.set_bitrate(BITRATE);
            let answer = wasm_bindgen_futures::JsFuture::from(
                web_sys::VideoEncoder::is_config_supported(&config),
            )
            .await;
            let supported = answer
                .ok()
                .map(|a| a.unchecked_into::<web_sys::VideoEncoderSupport>())
                .and_then(|a| a.get_supported())
                .unwrap_or(false);
            if supported {
                CODEC.with(|c| c.set(Some(codec)));
                return;
            }
        }
    });
}

/// The codec "Record video" encodes with, if this browser has one.
pub(super) fn codec() -> Option<&'static str> {
    CODEC.with(|c| c.get())
}

/// What the encoder gave back.
#[derive(Default)]
struct Encoded {
    frames: Vec<EncodedFrame>,
    error: Option<String>,
}

/// A video being encoded.
pub(super) struct VideoSink {
    encoder: web_sys::VideoEncoder,
    codec: &'static str,
    /// The video's size (even; each frame is cut or padded to it).
    pub(super) size: (u32, u32),
    out: Rc<RefCell<Encoded>>,
    /// Set once the file is made (or could not be).
    done: Rc<Cell<bool>>,
    /// Set by Cancel: the flush's end saves nothing and says nothing.
    cancelled: Rc<Cell<bool>>,
    _on_output: Closure<dyn FnMut(web_sys::EncodedVideoChunk)>,
    _on_error: Closure<dyn FnMut(JsValue)>,
}

impl VideoSink {
    /// An encoder for frames of `w` × `h` pixels (made even).
    pub(super) fn start(codec: &'static str, (w, h): (u32, u32)) -> Result<VideoSink, String> {
        let size = webm::even_size(w, h);
        let out = Rc::new(RefCell::new(Encoded::default()));
        let o2 = out.clone();
        let on_output = Closure::<dyn FnMut(web_sys::EncodedVideoChunk)>::new(
            move |chunk: web_sys::EncodedVideoChunk| {
                let mut data = vec![0u8; chunk.byte_length() as usize];
                let mut out = o2.borrow_mut();
                match chunk.copy_to_with_u8_slice(&mut data) {
                    Ok(()) => out.frames.push(EncodedFrame {
                        at_ms: (chunk.timestamp() / 1000.0).round().max(0.0) as u64,
                        key: chunk.type_() == web_sys::EncodedVideoChunkType::Key,
                        data,
                    }),
                    Err(e) => {
                        out.error.get_or_insert(format!(
                            "the encoder's frame could not be read ({e:?})"
                        ));
                    }
                }
            },
        );
        let o3 = out.clone();
        let on_error = Closure::<dyn FnMut(JsValue)>::new(move |e: JsValue| {
            let text = e
                .dyn_ref::<js_sys::Error>()
                .map_or_else(|| format!("{e:?}"), |e| String::from(e.message()));
            o3.borrow_mut()
                .error
                .get_or_insert(format!("the video encoder stopped: {text}"));
        });
        let init = web_sys::VideoEncoderInit::new(
            on_error.as_ref().unchecked_ref(),
            on_output.as_ref().unchecked_ref(),
        );
        let fail = |e: JsValue| format!("the video encoder did not start ({e:?})");
        let encoder = web_sys::VideoEncoder::new(&init).map_err(fail)?;
        let config = web_sys::VideoEncoderConfig::new(codec, size.1, size.0);
        config.set_bitrate(BITRATE);
        config.set_framerate(30.0);
        config.set_latency_mode(web_sys::LatencyMode::Quality);
        encoder.configure(&config).map_err(fail)?;
        Ok(VideoSink {
            encoder,
            codec,
            size,
            out,
            done: Rc::new(Cell::new(false)),
            cancelled: Rc::new(Cell::new(false)),
            _on_output: on_output,
            _on_error: on_error,
        })
    }

    /// Encodes `rgba` (`w` × `h`, cut or padded to the video's size) as `frame`.
    pub(super) fn push(
        &mut self,
        rgba: &[u8],
        (w, h): (u32, u32),
        frame: &ClipFrame,
        key: bool,
    ) -> Result<(), String> {
        if let Some(e) = self.error() {
            return Err(e);
        }
        let mut pixels = webm::fit_rgba(rgba, (w, h), self.size);
        let init = web_sys::VideoFrameBufferInit::new_with_f64(
            self.size.1,
            self.size.0,
            web_sys::VideoPixelFormat::Rgba,
            (frame.at_ms * 1000.0).round(),
        );
        init.set_duration_f64((frame.show_ms * 1000.0).round());
        let fail = |e: JsValue| format!("the frame could not be encoded ({e:?})");
        let vf =
            web_sys::VideoFrame::new_with_u8_slice_and_video_frame_buffer_init(&mut pixels, &init)
                .map_err(fail)?;
        let opts = web_sys::VideoEncoderEncodeOptions::new();
        opts.set_key_frame(key);
        let sent = self.encoder.encode_with_options(&vf, &opts).map_err(fail);
        vf.close();
        sent
    }

    /// Frames given to the encoder that it has not started on.
    pub(super) fn queued(&self) -> usize {
        self.encoder.encode_queue_size() as usize
    }

    /// What went wrong, if anything did.
    pub(super) fn error(&self) -> Option<String> {
        self.out.borrow().error.clone()
    }

    /// Whether the file was made (or could not be): [`VideoSink::finish`] has ended.
    pub(super) fn done(&self) -> bool {
        self.done.get()
    }

    /// Flushes the encoder, then saves the video as `name`, lasting `duration_ms`; tells
    /// the visitor through `inbox`.
    pub(super) fn finish(&self, name: String, duration_ms: f64, inbox: Inbox, ctx: egui::Context) {
        let (encoder, out, done, cancelled, codec) = (
            self.encoder.clone(),
            self.out.clone(),
            self.done.clone(),
            self.cancelled.clone(),
            self.codec,
        );
        let size = self.size;
        wasm_bindgen_futures::spawn_local(async move {
            let flushed = wasm_bindgen_futures::JsFuture::from(encoder.flush()).await;
            let _ = encoder.close();
            if cancelled.get() {
                return;
            }
            let made = {
                let out = out.borrow();
                match (flushed, &out.error) {
                    (_, Some(e)) => Err(e.clone()),
                    (Err(e), None) => Err(format!("the video encoder did not finish ({e:?})")),
                    (Ok(_), None) => {
                        let id = webm::codec_id(codec).unwrap_or("V_VP8");
                        webm::mux(id, size, &out.frames, duration_ms.round() as u64)
                            .map(|bytes| (bytes, out.frames.len()))
                    }
                }
            };
            let msg = match made.and_then(|(bytes, n)| {
                let kind = webm::codec_id(codec).map_or(codec, |id| id.trim_start_matches("V_"));
                save_bytes(&name, &bytes, "video/webm").map(|saved| {
                    format!(
                        "saved {saved} ({kind}, {:.1} s, {})",
                        duration_ms / 1000.0,
                        count(n, "frame")
                    )
                })
            }) {
                Ok(text) => text,
                Err(e) => {
                    web_sys::console::error_1(&JsValue::from_str(&e));
                    e
                }
            };
            done.set(true);
            inbox.borrow_mut().push_back(Msg::Notice(msg));
            ctx.request_repaint();
        });
    }

    /// Stops encoding; nothing is saved.
    pub(super) fn cancel(&self) {
        self.cancelled.set(true);
        self.done.set(true);
        let _ = self.encoder.close();
    }
}
