//! The worker's side: reads, diffs and summarizes, posting progress at most every 50 ms.

use super::protocol::{SessionInfo, ToPage, ToWorker};
use super::wire;
use crate::flow::{Control, CostKind, Session, Summary, Weights};
use crate::io::gif::GifWriter;
use crate::io::{bundle, read_session, session_bin, summary_json, Source};
use std::cell::RefCell;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use web_sys::{DedicatedWorkerGlobalScope, MessageEvent};

thread_local! {
    static SESSION: RefCell<Option<Session>> = const { RefCell::new(None) };
    /// The GIF being written ("Export GIF"), frame by frame as the page captures them.
    static GIF: RefCell<Option<GifWriter>> = const { RefCell::new(None) };
}

fn scope() -> DedicatedWorkerGlobalScope {
    js_sys::global().unchecked_into()
}

fn post(msg: &ToPage, buffers: &[&[u8]]) {
    let (v, transfer) = wire::envelope(msg, buffers);
    if let Err(e) = scope().post_message_with_transfer(&v, &transfer) {
        web_sys::console::error_2(&JsValue::from_str("worker: postMessage failed"), &e);
    }
}

fn post_error(message: String) {
    post(&ToPage::Error { message }, &[]);
}

/// A control that posts progress at most every 50 ms.
fn control<'a>(last: &'a RefCell<f64>) -> Control<'a> {
    Control::new(
        move |p| {
            let now = js_sys::Date::now();
            let mut l = last.borrow_mut();
            if now - *l >= 50.0 || p.done == p.total {
                *l = now;
                let msg = ToPage::Progress {
                    phase: p.phase.into(),
                    done: p.done,
                    total: p.total,
                };
                post(&msg, &[]);
            }
        },
        None,
    )
}

fn summarize_and_post(session: &Session, weights: Weights, cost: CostKind) {
    let last = RefCell::new(0.0);
    let t0 = js_sys::Date::now();
    let mut ctl = control(&last);
    let result = Summary::compute_with(session, weights, cost, &mut ctl);
    drop(ctl);
    match result {
        Ok(sum) => {
            let json = summary_json::to_json(session, &sum);
            let seconds = (js_sys::Date::now() - t0) / 1000.0;
            post(&ToPage::Summary { json, seconds }, &[]);
        }
        Err(e) => post_error(e.to_string()),
    }
}

/// Reads `source`, posts the session and then its summary, and keeps the session.
fn read_and_summarize(source: Result<Source, String>, weights: Weights, cost: CostKind) {
    let mut source = match source {
        Ok(s) => s,
        Err(e) => return post_error(e),
    };
    let last = RefCell::new(0.0);
    let t0 = js_sys::Date::now();
    let mut ctl = control(&last);
    let read = read_session(&mut source, &mut ctl);
    drop(ctl);
    let (session, import) = match read {
        Ok(r) => r,
        Err(e) => return post_error(e.to_string()),
    };
    drop(source);
    let info = SessionInfo {
        snapshots: session.num_deltas(),
        skipped: import.skipped,
        seconds: (js_sys::Date::now() - t0) / 1000.0,
        bundle_view: None,
    };
    post(&ToPage::Session { info }, &[&session_bin::encode(&session)]);
    summarize_and_post(&session, weights, cost);
    SESSION.with(|s| *s.borrow_mut() = Some(session));
}

/// The most a bundle's data may inflate to in the worker: with the session built from
/// it, what a 32-bit wasm memory (4 GiB) holds.
const MAX_BUNDLE_INFLATED: u64 = 2 << 30;

/// Opens a `.3dflow` bundle: its session and its summary as saved, nothing summarized.
fn open_bundle(name: &str, bytes: &[u8]) {
    let t0 = js_sys::Date::now();
    let b = match bundle::decode(name, bytes, MAX_BUNDLE_INFLATED) {
        Ok(b) => b,
        Err(e) => return post_error(e.to_string()),
    };
    let info = SessionInfo {
        snapshots: b.session.num_deltas(),
        skipped: Vec::new(),
        seconds: (js_sys::Date::now() - t0) / 1000.0,
        bundle_view: Some(b.header.view.clone()),
    };
    post(
        &ToPage::Session { info },
        &[&session_bin::encode(&b.session)],
    );
    post(
        &ToPage::Summary {
            json: b.summary_json,
            seconds: 0.0,
        },
        &[],
    );
    SESSION.with(|s| *s.borrow_mut() = Some(b.session));
}

fn handle(data: JsValue) {
    let (msg, mut buffers) = match wire::open::<ToWorker>(&data, "the page") {
        Ok(m) => m,
        Err(e) => return post_error(e),
    };
    let weights = match msg.weights() {
        Some(Ok(w)) => w,
        Some(Err(e)) => return post_error(e),
        None => Weights::default(),
    };
    let cost = match msg.cost() {
        Ok(c) => c,
        Err(e) => return post_error(e),
    };
    match msg {
        ToWorker::Open { name, .. } => {
            let zip = buffers.pop().unwrap_or_default();
            if bundle::is_bundle(&zip) {
                return open_bundle(&name, &zip);
            }
            read_and_summarize(
                Source::zip_bytes(&name, zip).map_err(|e| e.to_string()),
                weights,
                cost,
            );
        }
        ToWorker::Files { name, names, .. } => {
            let files = names.into_iter().zip(buffers).collect();
            read_and_summarize(Ok(Source::files(&name, files)), weights, cost);
        }
        // A fresh worker (after a cancel) takes over the page's session.
        ToWorker::Adopt => match session_bin::decode(&buffers.pop().unwrap_or_default()) {
            Ok(session) => SESSION.with(|s| *s.borrow_mut() = Some(session)),
            Err(e) => post_error(e.to_string()),
        },
        ToWorker::Bundle {
            name,
            summary,
            view,
        } => SESSION.with(|s| match &*s.borrow() {
            Some(session) => {
                match bundle::encode(
                    &name,
                    session,
                    &summary,
                    &view,
                    bundle::Precision::Quantized16,
                ) {
                    Ok(bytes) => {
                        let stem = name.rsplit_once('.').map_or(name.as_str(), |(s, _)| s);
                        let file = format!("{stem}.{}", bundle::EXTENSION);
                        post(&ToPage::Bundle { name: file }, &[&bytes]);
                    }
                    Err(e) => post_error(format!("the .3dflow bundle could not be written: {e}")),
                }
            }
            None => post_error("no session is loaded; open one first".into()),
        }),
        ToWorker::GifStart { width, height } => match GifWriter::new(width, height) {
            Ok(g) => GIF.with(|s| *s.borrow_mut() = Some(g)),
            Err(e) => post_error(e),
        },
        ToWorker::GifFrame {
            width,
            height,
            delay_cs,
        } => {
            let rgba = buffers.pop().unwrap_or_default();
            let done = GIF.with(|s| {
                let mut s = s.borrow_mut();
                let g = s.as_mut().ok_or("no GIF was started")?;
                g.push(&rgba, width, height, delay_cs)?;
                Ok::<_, String>(g.frames())
            });
            match done {
                Ok(frames) => post(&ToPage::GifProgress { frames }, &[]),
                Err(e) => {
                    GIF.with(|s| *s.borrow_mut() = None);
                    post_error(format!("the GIF could not be made: {e}"));
                }
            }
        }
        ToWorker::GifEnd { name } => match GIF.with(|s| s.borrow_mut().take()) {
            Some(g) => {
                let (frames, (width, height)) = (g.frames(), g.size());
                match g.finish() {
                    Ok(bytes) => post(
                        &ToPage::Gif {
                            name,
                            frames,
                            width,
                            height,
                        },
                        &[&bytes],
                    ),
                    Err(e) => post_error(e),
                }
            }
            None => post_error("no GIF was started".into()),
        },
        ToWorker::GifCancel => GIF.with(|s| *s.borrow_mut() = None),
        ToWorker::Summarize { .. } => SESSION.with(|s| match &*s.borrow() {
            Some(session) => summarize_and_post(session, weights, cost),
            None => post_error("no session is loaded; open one first".into()),
        }),
    }
}

/// Installs the message handler and says "ready".
pub fn start() {
    console_error_panic_hook::set_once();
    let on_message =
        Closure::<dyn FnMut(MessageEvent)>::new(move |ev: MessageEvent| handle(ev.data()));
    scope().set_onmessage(Some(on_message.as_ref().unchecked_ref()));
    on_message.forget();
    post(&ToPage::Ready, &[]);
}
