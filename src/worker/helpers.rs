//! A zip read on several workers (wasm32): the reading worker starts helper workers (the
//! same script, started under [`HELPER_NAME`]), each inflating and parsing every n-th
//! snapshot, at most [`AHEAD`] at a time, from the parts of the file the reading worker
//! read for it in windows (`prefetch`); the reading worker diffs what comes back in
//! natural order, between messages. A helper that cannot start makes the
//! reading worker read alone, as before; one that fails later stops the read with its
//! reason. A cancel terminates the reading worker, and its helpers with it.

use super::blob::read_js;
use super::helper_protocol::{kept, parsed_snapshot, FromHelper, ToHelper};
use super::prefetch::{self, Parts};
use super::wire;
use crate::flow::{Control, PolyMesh, Session};
use crate::io::{ImportSummary, ParsedSnapshot};
use crate::io::{Limits, SessionReader};
use std::borrow::Cow;
use std::cell::{Cell, RefCell};
use std::collections::BTreeMap;
use std::rc::Rc;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use web_sys::{Blob, DedicatedWorkerGlobalScope, ErrorEvent, FileReaderSync, MessageEvent, Worker};

/// The name a helper worker is started under: how it knows it is one.
pub const HELPER_NAME: &str = "threedflow-helper";

/// How many snapshots each helper is asked for and has not answered yet: enough to keep
/// it busy while this worker diffs a run of snapshots that came in, or blocks reading a
/// window of the file (with 2, the 165 MB session's read took about 0.15 s longer:
/// BENCHMARKS.md).
const AHEAD: usize = 4;

/// How many snapshots each helper may be asked for ahead of the one being diffed: as
/// many as it may have asked, so that no more snapshots wait parsed than before.
const LEAD: usize = AHEAD;

/// How many windows of the file the reading worker keeps for its helpers (`prefetch`):
/// the slower helper is a window or two behind the faster one.
const KEPT_WINDOWS: usize = 4;

fn scope() -> DedicatedWorkerGlobalScope {
    js_sys::global().unchecked_into()
}

/// True in a worker started as a helper.
pub fn is_helper() -> bool {
    scope().name() == HELPER_NAME
}

// The reading worker's side (the helper's own is `helper`).

thread_local! {
    /// The read in progress in the reading worker.
    static READ: RefCell<Option<Parallel>> = const { RefCell::new(None) };
    /// Helpers started ahead, for the next read.
    static SPARES: RefCell<Vec<Spare>> = const { RefCell::new(Vec::new()) };
}

/// How a parallel read ended.
pub enum Ended {
    /// Every snapshot diffed: the session (or why not), how many helpers read, and how
    /// many of them were started before the read ([`start_spares`]).
    Read(Box<ReadResult>, usize, usize),
    /// A helper could not start before any work was done: read alone instead.
    Alone,
}

/// A session read (and what reading found besides), or why it could not be.
pub type ReadResult = Result<(Session, ImportSummary), String>;

/// What the reading worker does with the end of a read.
pub type OnEnd = Box<dyn FnOnce(Ended)>;

/// Makes the control for one step of the read, and turns an engine error into the
/// message the page shows (the memory budget's, when that is what stopped it).
pub trait Steps {
    /// A control reporting progress (and stopping past the budget).
    fn control(&self) -> Control<'_>;
    /// The message for an error of the read.
    fn message(&self, e: String) -> String;
}

struct Helper {
    worker: Worker,
    ready: bool,
    /// The next snapshot to ask this helper for (it parses `k`, `k + n`, …).
    next: usize,
    /// How many it has been asked for and not yet answered.
    asked: usize,
    /// The snapshot it sent last, where kept: its next one comes as the changes from it.
    /// Its index, and its mesh once diffed (till then, the mesh is the snapshot's in
    /// `pending`).
    sent: Option<(usize, Option<PolyMesh>)>,
    _on_message: Closure<dyn FnMut(MessageEvent)>,
    _on_error: Closure<dyn FnMut(ErrorEvent)>,
}

struct Parallel {
    reader: SessionReader,
    file: String,
    blob: Blob,
    /// Where each snapshot lies in the file, and the windows of it read last (each one's
    /// offset and bytes), from which the helpers are handed their snapshots' parts.
    parts: Vec<Parts>,
    windows: Vec<(u64, js_sys::ArrayBuffer)>,
    /// The first snapshot that no window read in turn has held.
    tiled: usize,
    file_reader: Option<FileReaderSync>,
    helpers: Vec<Helper>,
    /// Snapshots back from the helpers, not yet diffed (what comes next in order waits
    /// for the one before it).
    pending: BTreeMap<usize, Result<ParsedSnapshot, String>>,
    steps: Box<dyn Steps>,
    on_end: Option<OnEnd>,
    /// Helpers taken from the spares.
    warm: usize,
}

/// How many helpers: one core for each, one left for the page, at least two (the
/// reading worker's own time goes to diffing) and at most four.
fn helper_count() -> usize {
    let cores = scope().navigator().hardware_concurrency() as usize;
    cores.saturating_sub(1).clamp(2, 4)
}

/// A helper started before a read, while the reading worker had nothing to read, and
/// not yet taken by one.
struct Spare {
    worker: Worker,
    /// It said it is ready.
    ready: Rc<Cell<bool>>,
    /// It failed to start.
    failed: Rc<Cell<bool>>,
    _on_message: Closure<dyn FnMut(MessageEvent)>,
    _on_error: Closure<dyn FnMut(ErrorEvent)>,
}

fn new_helper() -> Result<Worker, String> {
    let opts = web_sys::WorkerOptions::new();
    opts.set_name(HELPER_NAME);
    Worker::new_with_options(&scope().location().href(), &opts).map_err(|e| format!("{e:?}"))
}

/// Starts the helpers the next read will use, while nothing is read: a helper's start
/// (fetching and compiling this script's wasm, 0.3–0.4 s on a busy machine) is then not
/// part of the read. Call it once the worker is idle. How many are waiting.
pub fn start_spares() -> usize {
    if READ.with(|r| r.borrow().is_some()) {
        return 0;
    }
    SPARES.with(|s| {
        let mut s = s.borrow_mut();
        drop_failed(&mut s);
        while s.len() < helper_count() {
            let Ok(worker) = new_helper() else { break };
            let (ready, failed) = (Rc::new(Cell::new(false)), Rc::new(Cell::new(false)));
            let r = ready.clone();
            let on_message = Closure::<dyn FnMut(MessageEvent)>::new(move |ev: MessageEvent| {
                let msg = wire::open::<FromHelper>(&ev.data(), "a helper worker");
                if matches!(msg, Ok((FromHelper::Ready, _, _))) {
                    r.set(true);
                }
            });
            let f = failed.clone();
            let on_error = Closure::<dyn FnMut(ErrorEvent)>::new(move |ev: ErrorEvent| {
                ev.prevent_default();
                f.set(true);
            });
            worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
            worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
            s.push(Spare {
                worker,
                ready,
                failed,
                _on_message: on_message,
                _on_error: on_error,
            });
        }
        s.len()
    })
}

/// Terminates and forgets the spares that failed to start.
fn drop_failed(spares: &mut Vec<Spare>) {
    spares.retain(|sp| {
        if sp.failed.get() {
            sp.worker.terminate();
        }
        !sp.failed.get()
    });
}

/// A spare helper that has not failed, if any.
fn take_spare() -> Option<Spare> {
    SPARES.with(|s| {
        let mut s = s.borrow_mut();
        drop_failed(&mut s);
        s.pop()
    })
}

/// Starts reading `blob` (already opened as `reader`'s source) on helpers (spares first,
/// then new ones), once the caller has [`abandon`]ed any read before. `Err` when a helper
/// could not be made (none is left running): the caller reads alone.
pub fn start(
    file: &str,
    blob: Blob,
    parts: Vec<Parts>,
    mut reader: SessionReader,
    steps: Box<dyn Steps>,
    on_end: OnEnd,
) -> Result<(), String> {
    // Each helper counts only what it inflates: the whole archive's limit is kept here.
    reader.limit_total(Limits::default().total_bytes);
    let n = helper_count().min(reader.snapshots().len());
    let mut helpers = Vec::with_capacity(n);
    let (mut warm, mut ready_now) = (0, Vec::new());
    for i in 0..n {
        let spare = take_spare();
        let worker = match &spare {
            Some(sp) => sp.worker.clone(),
            None => match new_helper() {
                Ok(w) => w,
                Err(e) => {
                    helpers.iter().for_each(|h: &Helper| h.worker.terminate());
                    return Err(e);
                }
            },
        };
        let on_message = Closure::<dyn FnMut(MessageEvent)>::new(move |ev: MessageEvent| {
            step(|p| p.on_message(i, ev.data()))
        });
        let on_error = Closure::<dyn FnMut(ErrorEvent)>::new(move |ev: ErrorEvent| {
            ev.prevent_default();
            step(|p| p.on_error(i, ev.message()))
        });
        // The spare's own handlers are replaced before it is dropped with them.
        worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
        worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
        if let Some(sp) = spare {
            warm += 1;
            if sp.ready.get() {
                ready_now.push(i);
            }
        }
        helpers.push(Helper {
            worker,
            ready: false,
            next: i,
            asked: 0,
            sent: None,
            _on_message: on_message,
            _on_error: on_error,
        });
    }
    let p = Parallel {
        reader,
        file: file.to_string(),
        blob,
        parts,
        windows: Vec::new(),
        tiled: 0,
        file_reader: FileReaderSync::new().ok(),
        helpers,
        pending: BTreeMap::new(),
        steps,
        on_end: Some(on_end),
        warm,
    };
    READ.with(|r| *r.borrow_mut() = Some(p));
    // Spares that said they were ready before the read are given the file now.
    step(|p| {
        for &i in &ready_now {
            if let Some(end) = p.on_ready(i) {
                return Some(end);
            }
        }
        p.ask();
        None
    });
    Ok(())
}

/// Stops a read in progress, if any (a new file was opened): its helpers are terminated.
pub fn abandon() {
    if let Some(p) = READ.with(|r| r.borrow_mut().take()) {
        p.stop();
    }
}

/// Runs one event of the read; once it has ended, the read is taken down and its end
/// handed over (outside the borrow: the handler posts and summarizes).
fn step(f: impl FnOnce(&mut Parallel) -> Option<Ended>) {
    let ended = READ.with(|r| r.borrow_mut().as_mut().and_then(f));
    if let Some(ended) = ended {
        if let Some(mut p) = READ.with(|r| r.borrow_mut().take()) {
            let on_end = p.on_end.take();
            p.stop();
            if let Some(on_end) = on_end {
                on_end(ended);
            }
        }
    }
}

impl Parallel {
    /// The read ended with `read`.
    fn end(&self, read: ReadResult) -> Option<Ended> {
        Some(Ended::Read(Box::new(read), self.helpers.len(), self.warm))
    }

    fn stop(&self) {
        for h in &self.helpers {
            h.worker.terminate();
        }
    }

    fn on_error(&mut self, i: usize, message: String) -> Option<Ended> {
        if !self.helpers[i].ready && self.reader.next() == 0 {
            return Some(Ended::Alone);
        }
        self.end(Err(format!(
            "{}: reading stopped, a helper worker failed ({message}); reload the page and \
             open the file again",
            self.file
        )))
    }

    /// Helper `i` is ready: it is given the file.
    fn on_ready(&mut self, i: usize) -> Option<Ended> {
        let h = &mut self.helpers[i];
        h.ready = true;
        let open = ToHelper::Open {
            name: self.file.clone(),
        };
        let (v, transfer) = wire::envelope_with_blobs(&open, &[], std::slice::from_ref(&self.blob));
        if let Err(e) = h.worker.post_message_with_transfer(&v, &transfer) {
            return self.end(Err(format!("{}: {e:?}", self.file)));
        }
        None
    }

    fn on_message(&mut self, i: usize, data: JsValue) -> Option<Ended> {
        // The buffers are copied from where they lie straight into the mesh's vectors.
        let (msg, buffers, _) = match wire::open_js::<FromHelper>(&data, "a helper worker") {
            Ok(m) => m,
            Err(e) => return self.end(Err(e)),
        };
        match msg {
            FromHelper::Ready => {
                if let Some(end) = self.on_ready(i) {
                    return Some(end);
                }
            }
            FromHelper::Failed { index, message } => {
                self.helpers[i].asked = self.helpers[i].asked.saturating_sub(1);
                if index == usize::MAX {
                    return self.end(Err(message));
                }
                self.pending.insert(index, Err(message));
            }
            msg @ FromHelper::Parsed { .. } => {
                self.helpers[i].asked = self.helpers[i].asked.saturating_sub(1);
                let h = &mut self.helpers[i];
                // The mesh before: given back once diffed (made the new one in place),
                // else lent by the snapshot that waits to be diffed.
                let before = match h.sent.take() {
                    Some((_, Some(mesh))) => Some(Cow::Owned(mesh)),
                    Some((k, None)) => match self.pending.get(&k) {
                        Some(Ok(p)) => Some(Cow::Borrowed(&p.mesh)),
                        _ => None,
                    },
                    None => None,
                };
                match parsed_snapshot(msg, buffers, before) {
                    Some(Ok((index, p))) => {
                        h.sent = kept(&p.mesh).then_some((index, None));
                        self.pending.insert(index, Ok(p));
                    }
                    Some(Err(e)) => return self.end(Err(e)),
                    None => {}
                }
            }
        }
        // The helpers asked for more before the diffing, which may take a while.
        self.ask();
        if let Some(end) = self.diff_what_is_in() {
            return Some(end);
        }
        self.ask();
        None
    }

    /// Diffs every snapshot that is next in order and back; the end once all are in or
    /// one failed.
    fn diff_what_is_in(&mut self) -> Option<Ended> {
        while let Some(parsed) = self.pending.remove(&self.reader.next()) {
            let p = match parsed {
                Ok(p) => p,
                Err(message) => return self.end(Err(message)),
            };
            let k = self.reader.next();
            let mut ctl = self.steps.control();
            let pushed = self.reader.push_kept(&p, &mut ctl);
            drop(ctl);
            if let Err(e) = pushed {
                return self.end(Err(self.steps.message(e.to_string())));
            }
            // The helper that sent it sends its next snapshot as the changes from it.
            let sender = (self.helpers.iter_mut())
                .find(|h| h.sent.as_ref().is_some_and(|(j, m)| *j == k && m.is_none()));
            if let Some(h) = sender {
                h.sent = Some((k, Some(p.mesh)));
            }
        }
        if !self.reader.done() {
            return None;
        }
        let mut ctl = self.steps.control();
        let read = self.reader.finish(&mut ctl).map_err(|e| e.to_string());
        drop(ctl);
        self.end(read.map_err(|e| self.steps.message(e)))
    }

    /// Keeps every ready helper [`AHEAD`] snapshots ahead, within [`LEAD`] of the one
    /// being diffed, each request with its snapshot's parts of the file.
    fn ask(&mut self) {
        let n = self.helpers.len();
        // No more than [`LEAD`] a helper ahead of the one being diffed: a faster helper
        // would run ever further ahead, its snapshots piling up parsed, and its windows
        // of the file dropped before the slower one came to them.
        let total = self
            .reader
            .snapshots()
            .len()
            .min(self.reader.next() + LEAD * n);
        for i in 0..n {
            while self.helpers[i].ready && self.helpers[i].asked < AHEAD {
                let k = self.helpers[i].next;
                if k >= total {
                    break;
                }
                let (parts, buffers) = self.parts_of(k);
                let msg = ToHelper::Parse {
                    index: k,
                    entry: self.reader.snapshots()[k].0.clone(),
                    parts,
                };
                let (v, transfer) = wire::envelope_js(&msg, &buffers, &[]);
                let h = &mut self.helpers[i];
                if h.worker.post_message_with_transfer(&v, &transfer).is_err() {
                    break;
                }
                h.next += n;
                h.asked += 1;
            }
        }
    }

    /// Snapshot `k`'s parts of the file, sliced from a window read before, or from a new
    /// window read from `k` on. Nothing where the file cannot be read here: the helper
    /// reads it, and says why not. The windows read last are kept ([`KEPT_WINDOWS`]):
    /// each helper keeps to its own pace, the slower a window or so behind the faster,
    /// and finds its snapshots in the window the faster one's asked for.
    fn parts_of(&mut self, k: usize) -> (Vec<u64>, Vec<js_sys::ArrayBuffer>) {
        let size = self.blob.size() as u64;
        let parts = &self.parts[k];
        let inside = |(at, buf): &(u64, js_sys::ArrayBuffer)| {
            prefetch::slices(parts, *at, buf.byte_length() as u64, size)
        };
        let hit = self.windows.iter().position(|w| inside(w).is_some());
        let w = match hit {
            Some(i) => self.windows.remove(i),
            None => {
                // Windows follow one another: the next starts at the first snapshot the
                // one before did not hold, where it holds this one too.
                let planned = [self.tiled.min(k), k]
                    .into_iter()
                    .filter_map(|from| Some((from, prefetch::window(&self.parts, from, size)?)))
                    .find(|&(_, (at, end))| prefetch::slices(parts, at, end - at, size).is_some());
                if let Some((from, (at, end))) = planned {
                    let held = (self.parts[from..].iter())
                        .take_while(|p| prefetch::slices(p, at, end - at, size).is_some())
                        .count();
                    self.tiled = self.tiled.max(from + held);
                }
                let planned = planned.map(|(_, w)| w);
                let read = planned.and_then(|(at, end)| {
                    let reader = self.file_reader.as_ref()?;
                    read_js(&self.blob, reader, at, end).ok().map(|b| (at, b))
                });
                let Some(w) = read else {
                    return (Vec::new(), Vec::new());
                };
                if self.windows.len() >= KEPT_WINDOWS {
                    self.windows.remove(0);
                }
                w
            }
        };
        let got = inside(&w).unwrap_or_default();
        let out = (got.into_iter())
            .map(|(at, r)| (at, w.1.slice_with_end(r.start as u32, r.end as u32)))
            .unzip();
        self.windows.push(w); // the most recently used last
        out
    }
}
