//! The session from the worker, decoded a slice at a time between the browser's other
//! tasks (frames, input, the worker's messages), so that no task of the page's thread
//! runs long: at the paper's scale decoding takes a second or more (BENCHMARKS.md). The
//! summary, if it comes first, waits for it.

use super::*;
use crate::io::session_bin::Decoding;
use crate::worker::protocol::SessionInfo;

/// How long one slice of decoding may hold the page's thread, ms (a long task is 50).
const SLICE_MS: f64 = 12.0;

/// Values decoded between two looks at the clock (a few hundred microseconds' work).
const WORK: usize = 1 << 14;

/// Bytes copied into the page's memory between two looks at the clock.
const COPY: usize = 4 << 20;

/// The two halves of a new session's arrival, the session decoded and its summary,
/// shared by the decoding and the worker's message handler. Each comes to a frame, and
/// only the second asks for one now: a frame with one half alone shows nothing new, and
/// where the renderer draws on the CPU a frame costs the GPU process a third of a second
/// of a core, taken from the worker (BENCHMARKS.md).
#[derive(Clone, Default)]
pub(super) struct Halves {
    /// A decoding is running.
    decoding: Rc<std::cell::Cell<bool>>,
    /// A summary came that the page has not read yet.
    summary: Rc<std::cell::Cell<bool>>,
}

impl Halves {
    /// The summary came: true when it wants a frame now (no decoding to wait for).
    pub(super) fn summary_came(&self) -> bool {
        self.summary.set(true);
        !self.decoding.get()
    }

    /// The summary that came is read (or dropped).
    pub(super) fn summary_taken(&self) {
        self.summary.set(false);
    }

    /// A decoding starts.
    fn decoding_starts(&self) {
        self.decoding.set(true);
    }

    /// The decoding ended (done, failed or stopped): true when the summary is here, so
    /// that the session decoded wants a frame now.
    fn decoding_ended(&self) -> bool {
        self.decoding.set(false);
        self.summary.get()
    }
}

impl ThreeFlowApp {
    /// The worker's read session arrived: it is decoded between frames, and becomes the
    /// incoming session once whole; a big one stays in the worker, which draws its steps
    /// (`worker_steps`), and is incoming at once.
    pub(super) fn on_session(
        &mut self,
        info: SessionInfo,
        pieces: Vec<js_sys::Uint8Array>,
        ctx: &egui::Context,
    ) {
        self.read_seconds = Some(info.seconds);
        self.readers = Some((info.readers, info.warm_readers));
        self.spares = self.spares.saturating_sub(info.warm_readers);
        self.decode_token += 1;
        let token = self.decode_token;
        self.state = State::Summarizing;
        let file = self.opening.0.clone();
        if let Err(e) = info.facts.check() {
            return self.set_error(format!("{e}; reload the page"));
        }
        if !self.worker_steps.page_holds(&info.facts) {
            self.decoded = None;
            self.incoming = Some(Loaded::new(file, info.bundle_view, info.facts, pieces));
            return;
        }
        self.decoding.set(token);
        self.decode_started = now_ms();
        let (inbox, ctx, wanted) = (self.inbox.clone(), ctx.clone(), self.decoding.clone());
        let halves = self.halves.clone();
        halves.decoding_starts();
        wasm_bindgen_futures::spawn_local(async move {
            let still = || wanted.get() == token;
            let mut slices = 0;
            // A decoding no longer wanted (a cancel, another file) stops at its next slice.
            let decoded = decode_session(pieces, info.facts.deltas, &still, &mut slices).await;
            if !still() {
                return; // the one that replaced it owns `halves` now
            }
            let now = halves.decoding_ended() || decoded.is_err();
            let loaded = decoded.map(|d| {
                d.map(|session| {
                    let mut l = Loaded::new(file, info.bundle_view, info.facts, Vec::new());
                    l.session = Some(Rc::new(session));
                    (Box::new(l), slices)
                })
            });
            if let Some(loaded) = loaded.transpose() {
                inbox.borrow_mut().push_back(Msg::Decoded(token, loaded));
                // Without its summary the decoded session waits in the inbox for the
                // frame the summary's message asks for (or the next progress frame).
                if now {
                    ctx.repaint_once();
                }
            }
        });
    }

    /// The encoding of the session the worker keeps, posted after its summary: kept with
    /// that session (the incoming one, or the one on screen since).
    pub(super) fn on_pieces(&mut self, pieces: Vec<js_sys::Uint8Array>) {
        if let Some(l) = self.incoming.as_mut().or(self.loaded.as_mut()) {
            if l.session.is_none() {
                l.pieces = pieces;
            }
        }
    }

    /// Reads the session's encoding now if its message waits in the inbox.
    pub(super) fn keep_waiting_pieces(&mut self) {
        let mut waiting = Vec::new();
        self.inbox.borrow_mut().retain(|m| match m {
            Msg::Worker(ToPage::Pieces { .. }, pieces) => {
                waiting.push(pieces.clone());
                false
            }
            _ => true,
        });
        for pieces in waiting {
            self.on_pieces(pieces);
        }
    }

    /// No session is being decoded and no replay index built: a summary that arrived can
    /// be read now (it waits for its session, and for the summary before it).
    pub(super) fn summary_can_start(&self) -> bool {
        self.decoding.get() == 0 && self.indexing.get() == 0
    }

    /// A decoded session: the incoming one, unless the job was cancelled or another
    /// session came since.
    pub(super) fn on_decoded(&mut self, token: u64, loaded: Result<(Box<Loaded>, u64), String>) {
        if self.decoding.get() != token {
            return;
        }
        self.decoding.set(0);
        match loaded {
            Ok((l, slices)) => {
                self.decoded = Some((slices, (now_ms() - self.decode_started) / 1000.0));
                self.incoming = Some(*l);
            }
            Err(e) => self.set_error(e),
        }
    }

    /// Stops a decoding in progress, and the replay index of a summary being built (a
    /// cancel, an error, another file): each ends at its next slice, and its memory is
    /// let go of.
    pub(super) fn forget_decoding(&mut self) {
        self.decoding.set(0);
        self.halves.decoding_ended();
        self.indexing.set(0);
        self.prepared = None;
    }
}

impl Loaded {
    /// A session from the worker: its facts, and its encoding where the page does not
    /// decode it (the session itself is set once decoded).
    fn new(
        file: String,
        bundle_view: Option<String>,
        facts: crate::worker::steps::SessionFacts,
        pieces: Vec<js_sys::Uint8Array>,
    ) -> Loaded {
        Loaded {
            file,
            bundle_view,
            session: None,
            pieces,
            facts,
            summary: None,
            filter: SpatialFilter::new(),
            compare: None,
        }
    }
}

/// The session, decoded a slice of at most [`SLICE_MS`] at a time (counted in
/// `slices`), and checked to have the `deltas` snapshots its facts said; `None` once
/// `still` says it is not wanted any more (checked after each slice).
pub(super) async fn decode_session(
    pieces: Vec<js_sys::Uint8Array>,
    deltas: usize,
    still: &impl Fn() -> bool,
    slices: &mut u64,
) -> Result<Option<Session>, String> {
    // Into the page's memory first (300 MB at the paper's scale), grown a slice at a
    // time: the first write to fresh memory is what costs (a second of page faults at
    // 300 MB; zeroed at once, it was one long task).
    if pieces.is_empty() {
        return Err("the worker sent no session; reload the page".into());
    }
    let n: usize = pieces.iter().map(|p| p.length() as usize).sum();
    let mut bytes = Vec::with_capacity(n);
    let (mut piece, mut at) = (0, 0);
    let copied = in_slices(still, slices, || {
        let js = &pieces[piece];
        let to = (js.length() as usize).min(at + COPY);
        let from = bytes.len();
        bytes.resize(from + to - at, 0);
        js.subarray(at as u32, to as u32)
            .copy_to(&mut bytes[from..]);
        at = to;
        if at == js.length() as usize {
            (piece, at) = (piece + 1, 0);
        }
        Ok(piece == pieces.len())
    });
    if !copied.await? {
        return Ok(None);
    }
    drop(pieces);
    let mut d = Decoding::new(bytes).map_err(|e| e.to_string())?;
    let mut session = None;
    let decoded = in_slices(still, slices, || {
        session = d.step(WORK).map_err(|e| e.to_string())?;
        Ok(session.is_some())
    });
    if !decoded.await? {
        return Ok(None);
    }
    drop(d);
    match session {
        Some(s) if s.num_deltas() == deltas => Ok(Some(s)),
        Some(s) => Err(format!(
            "the session from the worker has {} snapshots where it said {deltas}; reload the page",
            s.num_deltas()
        )),
        None => Err("the session from the worker did not decode; reload the page".into()),
    }
}

/// The replay index of `levels`, built a slice at a time; `None` once `still` says it
/// is not wanted any more.
pub(super) async fn index_between_frames(
    session: &Session,
    levels: &Levels,
    still: &impl Fn() -> bool,
    slices: &mut u64,
) -> Option<ReplayIndex> {
    let mut builder = crate::flow::view::IndexBuilder::new(session, levels);
    let mut index = None;
    let built = in_slices(still, slices, || {
        index = builder.step(session, INSTANCES);
        Ok(index.is_some())
    });
    match built.await {
        Ok(true) => index,
        _ => None,
    }
}

/// Runs `step` (true once the work is done) over and over for slices of at most
/// [`SLICE_MS`], yielding to the browser after each and counting them in `slices`:
/// true once done, false as soon as `still` says the work is not wanted any more.
async fn in_slices(
    still: &impl Fn() -> bool,
    slices: &mut u64,
    mut step: impl FnMut() -> Result<bool, String>,
) -> Result<bool, String> {
    loop {
        *slices += 1;
        let t0 = now_ms();
        let mut done = false;
        while !done && now_ms() - t0 < SLICE_MS {
            done = step()?;
        }
        yield_to_browser().await;
        if !still() {
            return Ok(false);
        }
        if done {
            return Ok(true);
        }
    }
}

/// A summary from the worker, read (its levels, weights and cost), waiting for its replay
/// index, which is built between frames.
pub(super) struct Prepared {
    pub(super) json: String,
    pub(super) seconds: f64,
    pub(super) number: u64,
    pub(super) levels: Levels,
    pub(super) weights: crate::flow::Weights,
    pub(super) cost: crate::flow::CostKind,
}

/// Instances placed in the replay index between two looks at the clock.
const INSTANCES: usize = 1 << 16;

impl ThreeFlowApp {
    /// The summary that arrived, read; where the page holds the session, its replay
    /// index is built a slice at a time, and the summary shown once it is whole
    /// ([`Msg::Indexed`]); else it is shown now (the worker draws its steps).
    pub(super) fn prepare_summary(
        &mut self,
        (json, seconds, number): (String, f64, u64),
        ctx: &egui::Context,
    ) {
        let Some(l) = self.incoming.as_ref().or(self.loaded.as_ref()) else {
            return;
        };
        let session = l.session.clone();
        let (levels, weights, cost) = match super::jobs::parse_summary(&json, l.facts.deltas) {
            Ok(l) => l,
            Err(e) => return self.set_error(e),
        };
        let prepared = Prepared {
            json,
            seconds,
            number,
            levels,
            weights,
            cost,
        };
        let Some(session) = session else {
            return self.finish_summary(prepared, None, ctx);
        };
        self.decode_token += 1;
        let token = self.decode_token;
        self.indexing.set(token);
        let levels = prepared.levels.clone();
        self.prepared = Some(prepared);
        let (inbox, ctx, wanted) = (self.inbox.clone(), ctx.clone(), self.indexing.clone());
        wasm_bindgen_futures::spawn_local(async move {
            let still = || wanted.get() == token;
            let mut slices = 0;
            if let Some(index) = index_between_frames(&session, &levels, &still, &mut slices).await
            {
                inbox
                    .borrow_mut()
                    .push_back(Msg::Indexed(token, Box::new(index)));
                ctx.repaint_once();
            }
        });
    }

    /// A summary's replay index is built: the summary is shown, unless the job was
    /// cancelled or another came since.
    pub(super) fn on_indexed(&mut self, token: u64, index: ReplayIndex, ctx: &egui::Context) {
        if self.indexing.get() != token {
            return;
        }
        self.indexing.set(0);
        if let Some(p) = self.prepared.take() {
            self.finish_summary(p, Some(index), ctx);
        }
    }
}
