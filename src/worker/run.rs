//! The worker's side: reads, diffs and summarizes, posting progress at most every 50 ms.
//! A dropped, picked or downloaded file arrives as a `Blob` and is read a slice at a time
//! (`blob::BlobReader`): the zip is never whole in the worker's memory. Past a memory
//! budget the worker stops and says what to do instead.

use super::blob::{archive_source, zip_source, ArchiveInput, BlobReader};
use super::budget::{check_entries, over_budget, MEMORY_BUDGET};
use super::helpers::{self, Steps as _};
use super::marks;
use super::protocol::{SessionInfo, ToPage, ToWorker};
use super::quality;
use super::steps::{Drawer, DrawnInfo, FirstStep, SessionFacts, BUFFERS};
use super::wire::{self, memory_bytes};
use crate::flow::{Control, CostKind, Session, Summary, Weights};
use crate::io::gif::GifWriter;
use crate::io::{bundle, read_session, session_bin, summary_json, ImportSummary};
use crate::io::{SessionReader, Source};
use std::cell::Cell;
use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, Ordering};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use web_sys::{Blob, DedicatedWorkerGlobalScope, MessageEvent};

thread_local! {
    /// The session read last, and the file it came from.
    static SESSION: RefCell<Option<(String, Session)>> = const { RefCell::new(None) };
    /// The GIF being written ("Export GIF"), frame by frame as the page captures them.
    static GIF: RefCell<Option<GifWriter>> = const { RefCell::new(None) };
    /// The summary posted last, numbered, whose steps the page may ask for.
    static DRAWER: RefCell<Option<Drawer>> = const { RefCell::new(None) };
    /// The number of the last summary posted.
    static SUMMARIES: Cell<u64> = const { Cell::new(0) };
}

/// Posts a summary, numbered, and keeps it for the steps the page asks for; with the
/// step the page said it would show first (of `session`), drawn.
fn post_summary(json: String, seconds: f64, first: Option<(&Session, &FirstStep)>) {
    let (msg, buffers) = summary_message(json, seconds, first);
    post_owned(&msg, &buffers);
}

/// [`post_summary`]'s message and buffers, the summary kept.
fn summary_message(
    json: String,
    seconds: f64,
    first: Option<(&Session, &FirstStep)>,
) -> (ToPage, Vec<Vec<u8>>) {
    let number = SUMMARIES.with(|n| n.get()) + 1;
    keep_summary(number, json.clone());
    let t0 = js_sys::Date::now();
    let drawn = first.and_then(|(session, first)| {
        DRAWER.with(|d| d.borrow_mut().as_mut()?.draw_first(session, first))
    });
    let (first, buffers) = match drawn {
        Some(Ok((mut first, buffers))) => {
            first.info.seconds = (js_sys::Date::now() - t0) / 1000.0;
            (Some(Box::new(first)), buffers.to_vec())
        }
        // The page asks for it, and hears why then.
        Some(Err(_)) | None => (None, Vec::new()),
    };
    let msg = ToPage::Summary {
        json,
        number,
        seconds,
        memory: memory_bytes(),
        first,
    };
    (msg, buffers)
}

/// Summary `number` is the page's to draw the steps of (the next posted is numbered
/// after it).
fn keep_summary(number: u64, json: String) {
    SUMMARIES.with(|n| n.set(number));
    DRAWER.with(|d| *d.borrow_mut() = Some(Drawer::new(number, json)));
}

/// Draws the step asked for (`worker::steps`) and posts it, or why it could not.
fn draw_and_post(ask: &super::steps::DrawAsk) {
    let t0 = js_sys::Date::now();
    let drawn = SESSION.with(|s| {
        DRAWER.with(|d| match (&*s.borrow(), d.borrow_mut().as_mut()) {
            (Some((_, session)), Some(drawer)) => drawer.draw(session, ask),
            _ => Err("the worker holds no summary".into()),
        })
    });
    let seconds = (js_sys::Date::now() - t0) / 1000.0;
    match drawn {
        Ok((mut info, buffers)) => {
            info.seconds = seconds;
            post_owned(&ToPage::Drawn { info }, &buffers);
        }
        Err(e) => {
            let info = DrawnInfo {
                summary: ask.summary,
                node: ask.node,
                error: Some(e),
                seconds,
                ..Default::default()
            };
            post(&ToPage::Drawn { info }, &[&[][..]; BUFFERS]);
        }
    }
}

fn scope() -> DedicatedWorkerGlobalScope {
    js_sys::global().unchecked_into()
}

fn post(msg: &ToPage, buffers: &[&[u8]]) {
    let (v, transfer) = wire::envelope(msg, buffers);
    send(&v, &transfer);
}

fn post_owned(msg: &ToPage, buffers: &[Vec<u8>]) {
    let refs: Vec<&[u8]> = buffers.iter().map(|b| &b[..]).collect();
    post(msg, &refs);
}

/// Posts an envelope, its buffers transferred.
fn send(v: &JsValue, transfer: &js_sys::Array) {
    if let Err(e) = scope().post_message_with_transfer(v, transfer) {
        web_sys::console::error_2(&JsValue::from_str("worker: postMessage failed"), &e);
    }
}

/// How much of a session's encoding is held in this worker's memory at once: the rest
/// is in JavaScript's, on its way to the page (its wasm memory never shrinks, and at the
/// paper's scale the whole is 300 MB beside the session).
const PIECE: usize = 16 << 20;

/// Posts what was read: the session's facts and, unless they come later
/// ([`post_pieces`]), its encoding.
fn post_session(mut info: SessionInfo, session: &Session, pieces_later: bool) {
    info.facts = SessionFacts::of(session);
    let pieces = if pieces_later {
        Vec::new()
    } else {
        encoded(session)
    };
    info.pieces = pieces.len();
    let (v, transfer) = wire::envelope_js(&ToPage::Session { info }, &pieces, &[]);
    send(&v, &transfer);
}

/// Posts the session's encoding on its own, after its summary.
fn post_pieces(session: &Session) {
    let pieces = encoded(session);
    let msg = ToPage::Pieces {
        pieces: pieces.len(),
    };
    let (v, transfer) = wire::envelope_js(&msg, &pieces, &[]);
    send(&v, &transfer);
}

/// The session's encoding, a piece at a time, each copied out of this worker's memory
/// into JavaScript's as soon as it is written.
fn encoded(session: &Session) -> Vec<js_sys::ArrayBuffer> {
    let mut pieces = Vec::new();
    session_bin::encode_in_pieces(session, PIECE, |p| {
        pieces.push(js_sys::Uint8Array::from(&p[..]).buffer())
    });
    pieces
}

fn post_error(message: String) {
    post(&ToPage::Error { message }, &[]);
}

/// Where a job stands against the budget: set (with the progress then) once it is over,
/// and the engine is stopped through `stop`.
#[derive(Default)]
struct Budget {
    stop: AtomicBool,
    over: Cell<Option<crate::flow::Progress>>,
    last_post: Cell<f64>,
}

/// A control that posts progress at most every 50 ms, and stops the engine once the
/// worker's memory is past the budget.
fn control(budget: &Budget) -> Control<'_> {
    Control::new(
        move |p| {
            let memory = memory_bytes();
            if memory > MEMORY_BUDGET && budget.over.get().is_none() {
                budget.over.set(Some(p));
                budget.stop.store(true, Ordering::Relaxed);
            }
            let now = js_sys::Date::now();
            if now - budget.last_post.get() >= 50.0 || p.done == p.total {
                budget.last_post.set(now);
                let msg = ToPage::Progress {
                    phase: p.phase.into(),
                    done: p.done,
                    total: p.total,
                    memory,
                };
                post(&msg, &[]);
            }
        },
        Some(&budget.stop),
    )
}

/// An engine error as the page is told it: past the budget (the one thing that stops the
/// engine here: a cancel terminates the worker), what to do instead.
fn job_error(file: &str, e: impl std::fmt::Display, budget: &Budget) -> String {
    match budget.over.get() {
        Some(at) => over_budget(file, at, memory_bytes(), MEMORY_BUDGET),
        None => e.to_string(),
    }
}

/// What a job summarizes with, and the step its page will show first (where it said).
#[derive(Clone, Copy)]
struct Job {
    weights: Weights,
    cost: CostKind,
    first: Option<FirstStep>,
}

fn summarize_and_post(session: &Session, job: Job, file: &str) {
    match summarize(session, job, file) {
        Ok((json, seconds)) => {
            post_summary(json, seconds, job.first.as_ref().map(|f| (session, f)))
        }
        Err(e) => post_error(e),
    }
}

/// summary.json of `session`, and the seconds it took; or what stopped it.
fn summarize(session: &Session, job: Job, file: &str) -> Result<(String, f64), String> {
    let budget = Budget::default();
    let t0 = js_sys::Date::now();
    let mut ctl = control(&budget);
    let result = Summary::compute_with(session, job.weights, job.cost, &mut ctl);
    drop(ctl);
    let sum = result.map_err(|e| job_error(file, e, &budget))?;
    let json = summary_json::to_json(session, &sum);
    Ok((json, (js_sys::Date::now() - t0) / 1000.0))
}

/// Reads `source`, posts the session and then its summary, and keeps the session. A zip
/// given as a blob is inflated and parsed on helper workers where they can be started
/// (`helpers`), else here.
fn read_and_summarize(mut source: Source, blob: Option<Blob>, job: Job) {
    helpers::abandon();
    if let Err(e) = check_entries(&mut source, MEMORY_BUDGET) {
        return post_error(e);
    }
    let file = source.name().to_string();
    let t0 = js_sys::Date::now();
    if let Some(blob) = blob {
        let reader = match SessionReader::new(&source) {
            Ok(r) => r,
            Err(e) => return post_error(e.to_string()),
        };
        let parts = (reader.snapshots().iter())
            .map(|(entry, _)| source.snapshot_extents(entry))
            .collect();
        let steps = Box::new(ReadSteps {
            budget: Budget::default(),
            file: file.clone(),
        });
        let (name, again) = (file.clone(), blob.clone());
        let on_end: helpers::OnEnd = Box::new(move |ended| match ended {
            helpers::Ended::Read(read, readers, warm) => {
                after_read(&name, t0, *read, (readers, warm), job)
            }
            // A helper that did not start: the blob is opened again, here.
            helpers::Ended::Alone => match zip_source(&name, again) {
                Ok(source) => read_alone(source, t0, job),
                Err(e) => post_error(e),
            },
        });
        match helpers::start(&file, blob, parts, reader, steps, on_end) {
            Ok(()) => return,
            Err(e) => web_sys::console::warn_1(&JsValue::from_str(&format!(
                "no helper workers ({e}): reading in one worker"
            ))),
        }
    }
    read_alone(source, t0, job);
}

/// Reads `source` in this worker alone.
fn read_alone(mut source: Source, t0: f64, job: Job) {
    let file = source.name().to_string();
    let steps = ReadSteps {
        budget: Budget::default(),
        file: file.clone(),
    };
    let mut ctl = steps.control();
    let read = read_session(&mut source, &mut ctl);
    drop(ctl);
    drop(source);
    let read = read.map_err(|e| steps.message(e.to_string()));
    after_read(&file, t0, read, (1, 0), job);
}

/// The read's control and messages: progress at most every 50 ms, stopped past the
/// memory budget.
struct ReadSteps {
    budget: Budget,
    file: String,
}

impl helpers::Steps for ReadSteps {
    fn control(&self) -> Control<'_> {
        control(&self.budget)
    }
    fn message(&self, e: String) -> String {
        job_error(&self.file, e, &self.budget)
    }
}

/// Posts the session read (or why it could not be) and then its summary, and keeps it.
fn after_read(
    file: &str,
    t0: f64,
    read: Result<(Session, ImportSummary), String>,
    (readers, warm_readers): (usize, usize),
    job: Job,
) {
    let (session, import) = match read {
        Ok(r) => r,
        Err(e) => return post_error(e),
    };
    let info = SessionInfo {
        snapshots: session.num_deltas(),
        skipped: import.skipped,
        seconds: (js_sys::Date::now() - t0) / 1000.0,
        readers,
        warm_readers,
        bundle_view: None,
        pieces: 0,
        facts: SessionFacts::default(),
    };
    // The page leaves the session here and shows the step the worker draws first: it
    // is summarized and that step drawn before the session is posted, so that the
    // session and the summary with its step go out together and show in one frame (no
    // frame for the session's arrival alone, which on a CPU renderer takes a core from
    // summarizing).
    let drawn_here = job.first.filter(|f| f.worker_draws(&session));
    let summary = drawn_here.map(|f| {
        summarize(&session, job, file)
            .map(|(json, seconds)| summary_message(json, seconds, Some((&session, &f))))
    });
    // The session's encoding (30 ms at 165 MB) goes after that summary and step: the
    // page keeps it for later.
    post_session(info, &session, matches!(summary, Some(Ok(_))));
    match summary {
        Some(Ok((msg, buffers))) => {
            post_owned(&msg, &buffers);
            post_pieces(&session);
        }
        Some(Err(e)) => post_error(e),
        None => summarize_and_post(&session, job, file),
    }
    SESSION.with(|s| *s.borrow_mut() = Some((file.to_string(), session)));
    start_spares_soon();
}

/// How long after a summary the helpers for the next read are started: not at once,
/// where they would take cores from the page's first step and this worker's highlights.
const SPARES_AFTER_MS: i32 = 3000;

/// Starts the next read's helpers once this worker has been idle a while.
fn start_spares_soon() {
    let start = || {
        let helpers = helpers::start_spares();
        post(&ToPage::Spares { helpers }, &[]);
    };
    let later = Closure::once_into_js(start);
    let set = scope().set_timeout_with_callback_and_timeout_and_arguments_0(
        later.unchecked_ref(),
        SPARES_AFTER_MS,
    );
    if set.is_err() {
        start();
    }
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
        readers: 0,
        warm_readers: 0,
        bundle_view: Some(b.header.view.clone()),
        pieces: 0,
        facts: SessionFacts::default(),
    };
    post_session(info, &b.session, false);
    post_summary(b.summary_json, 0.0, None);
    SESSION.with(|s| *s.borrow_mut() = Some((name.to_string(), b.session)));
    start_spares_soon();
}

fn handle(data: JsValue) {
    let (msg, mut buffers, mut blobs) = match wire::open::<ToWorker>(&data, "the page") {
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
    let job = Job {
        weights,
        cost,
        first: msg.first(),
    };
    match msg {
        ToWorker::Open { name, .. } => match archive_source(&name, &mut buffers, &mut blobs) {
            Ok(ArchiveInput::Bundle(bytes)) => open_bundle(&name, &bytes),
            Ok(ArchiveInput::Zip(source, blob)) => read_and_summarize(source, blob, job),
            Err(e) => post_error(e),
        },
        ToWorker::Files { name, names, .. } => {
            // Loose snapshots, each read whole (each is one snapshot).
            let mut contents = buffers;
            for b in blobs {
                match BlobReader::new(b).and_then(|r| r.read_all().map_err(|e| e.to_string())) {
                    Ok(bytes) => contents.push(bytes),
                    Err(e) => return post_error(format!("{name}: {e}")),
                }
            }
            let files = names.into_iter().zip(contents).collect();
            read_and_summarize(Source::files(&name, files), None, job);
        }
        // A fresh worker (after a cancel) takes over the page's session and summary.
        ToWorker::Adopt { summary, .. } => match session_bin::decode(&buffers.concat()) {
            Ok(session) => {
                SESSION.with(|s| *s.borrow_mut() = Some(("the session".into(), session)));
                if let Some((json, number)) = summary {
                    keep_summary(number, json);
                }
                start_spares_soon();
            }
            Err(e) => post_error(e.to_string()),
        },
        ToWorker::Draw { ask } => draw_and_post(&ask),
        ToWorker::Bundle {
            name,
            summary,
            view,
        } => SESSION.with(|s| match &*s.borrow() {
            Some((_, session)) => {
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
            Some((file, session)) => summarize_and_post(session, job, file),
            None => post_error("no session is loaded; open one first".into()),
        }),
        // A step's highlight, made here so that the page's thread stays free.
        ToWorker::Marks { token, node, shape } => {
            let t0 = js_sys::Date::now();
            let (deleted, added) = (buffers.pop().unwrap_or_default(), buffers.pop());
            let made = SESSION.with(|s| match &*s.borrow() {
                Some((_, session)) => {
                    marks::answer(session, shape, &added.unwrap_or_default(), &deleted)
                }
                None => Err("the worker holds no session".into()),
            });
            let seconds = (js_sys::Date::now() - t0) / 1000.0;
            let (error, bytes) = match made {
                Ok(b) => (None, b),
                Err(e) => (Some(e), Vec::new()),
            };
            let msg = ToPage::Marks {
                token,
                node,
                error,
                seconds,
            };
            post(&msg, &[&bytes]);
        }
        ToWorker::Quality {
            token,
            k,
            steps,
            shape,
        } => {
            let t0 = js_sys::Date::now();
            let made = SESSION.with(|s| match &*s.borrow() {
                Some((_, session)) => quality::answer(session, shape, k, &steps),
                None => Err("the worker holds no session".into()),
            });
            let (quality, error) = match made {
                Ok(q) => (Some(q.into()), None),
                Err(e) => (None, Some(e)),
            };
            let msg = ToPage::Quality {
                token,
                k,
                quality,
                error,
                seconds: (js_sys::Date::now() - t0) / 1000.0,
            };
            post(&msg, &[]);
        }
    }
}

/// Installs the message handler and says "ready".
pub fn start() {
    console_error_panic_hook::set_once();
    if helpers::is_helper() {
        return super::helper::serve();
    }
    let on_message =
        Closure::<dyn FnMut(MessageEvent)>::new(move |ev: MessageEvent| handle(ev.data()));
    scope().set_onmessage(Some(on_message.as_ref().unchecked_ref()));
    on_message.forget();
    post(&ToPage::Ready, &[]);
}
