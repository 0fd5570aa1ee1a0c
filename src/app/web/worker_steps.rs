//! A big session stays in the worker: the page keeps its encoding as it came (in
//! JavaScript's memory, not decoded) and what it shows of it besides its steps
//! (`SessionFacts`), and asks the worker for each step it draws (`worker::steps`), one
//! request at a time; the view keeps the step drawn before until the selected step's is
//! back. While a step is on screen, the worker draws the next one ahead (→ and Play).
//! A tool that needs the session itself (the spatial filter's pick, Compare, Follow and
//! Centre on edit, Export step, the clips) brings it to the page once: it is decoded
//! between frames as an arrival is, its replay index built, and from then on the page
//! draws the session's steps itself; the command that asked runs then. The hover ring
//! meanwhile is found on the triangles on screen. `?steps=page` and `?steps=worker`
//! choose for any session.

use super::*;
use crate::app::step_cache::{DrawnStep, Key};
use crate::worker::steps::{DrawAsk, DrawnInfo, FirstDrawn, FirstStep, SessionFacts};

/// From this many face instances the session stays in the worker (the demo has 18,430;
/// the page's copy of a session is about 100 bytes an instance, BENCHMARKS.md).
const MIN_INSTANCES: usize = 200_000;

/// Where the sessions' steps are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Place {
    /// A big session's by the worker, a small one's by the page.
    BySize,
    Page,
    Worker,
}

/// What a drawn step is of: a summary's step as a row shows it, and whether the
/// artist's view came with it.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Wanted {
    summary: u64,
    key: Key,
    artist: bool,
}

impl Wanted {
    /// What `ask` asks for.
    fn of(ask: &DrawAsk) -> Wanted {
        Wanted {
            summary: ask.summary,
            key: Key::of(ask.node, ask.level, &ask.display, None),
            artist: ask.display.artist_view,
        }
    }
}

/// The artist's eye and forward direction for a step.
type ArtistView = Option<(glam::Vec3, glam::Vec3)>;

/// The artist's view the worker sent with a step.
fn artist_of(info: &DrawnInfo) -> ArtistView {
    (info.artist).map(|(e, f)| (glam::Vec3::from(e), glam::Vec3::from(f)))
}

/// A step back from the worker.
struct Arrived {
    wanted: Wanted,
    step: DrawnStep,
    artist: ArtistView,
    /// The worker's seconds on it.
    seconds: f64,
    /// When it was asked for; `None` where it was asked for ahead.
    at: Option<f64>,
    /// It came with its summary, unasked.
    with_summary: bool,
}

/// Steps kept drawn and not shown: the selected one's and the next one's.
const KEPT: usize = 2;

/// What the page says while it brings the session over (shown until it is here).
pub(super) const FETCH_NOTICE: &str = "getting the session ready on the page…";

/// Where the worker's steps stand.
pub(super) struct WorkerSteps {
    place: Place,
    /// The request on its way, when it was sent, and whether it is for the step after
    /// the one on screen.
    asked: Option<(Wanted, f64, bool)>,
    /// Steps back from the worker, not yet shown (the one asked for, and the one drawn
    /// ahead before it), the newest last.
    arrived: Vec<Arrived>,
    /// The step on screen.
    shown: Option<Wanted>,
    /// Steps the worker drew (`status().stepsFromWorker`).
    pub(super) from_worker: u64,
    /// Of them, shown having been drawn ahead (`status().stepsAhead`).
    pub(super) ahead: u64,
    /// Of them, shown having come with their summary (`status().stepsWithSummary`).
    pub(super) with_summary: u64,
    /// The selected step waits for the worker (what is drawn is the step before).
    pub(super) waiting: bool,
    /// The step that came with a summary not yet shown.
    first: Option<Arrived>,
    /// Commands waiting for the session to be on the page.
    after: Vec<AppCommand>,
    /// The fetch of the session under way (0: none), shared with it.
    fetching: Rc<std::cell::Cell<u64>>,
    fetches: u64,
    /// For the frames a fetch asks for, and the commands it runs.
    ctx: Option<egui::Context>,
}

impl WorkerSteps {
    /// `?steps=` as given.
    pub(super) fn new(param: Option<&str>) -> WorkerSteps {
        WorkerSteps {
            place: match param {
                Some("page") => Place::Page,
                Some("worker") => Place::Worker,
                _ => Place::BySize,
            },
            asked: None,
            arrived: Vec::new(),
            shown: None,
            from_worker: 0,
            ahead: 0,
            with_summary: 0,
            waiting: false,
            first: None,
            after: Vec::new(),
            fetching: Default::default(),
            fetches: 0,
            ctx: None,
        }
    }

    /// The session is being brought to the page.
    pub(super) fn fetching(&self) -> bool {
        self.fetching.get() != 0
    }

    /// The number of the summary whose step is on screen.
    pub(super) fn shown_summary(&self) -> Option<u64> {
        self.shown.map(|w| w.summary)
    }

    /// Steps drawn and not shown.
    pub(super) fn kept(&self) -> usize {
        self.arrived.len()
    }

    /// The context the page runs in.
    pub(super) fn set_context(&mut self, ctx: &egui::Context) {
        self.ctx = Some(ctx.clone());
    }

    /// Whether the page decodes and holds a session of these facts.
    pub(super) fn page_holds(&self, facts: &SessionFacts) -> bool {
        match self.place {
            Place::Page => true,
            Place::Worker => false,
            Place::BySize => facts.instances < MIN_INSTANCES,
        }
    }

    /// What the page will show first of a session it opens, for the worker to draw
    /// with the summary (the display it will show it with, and whether the timeline
    /// offers only the default levels); `None` where the page draws every session's
    /// steps itself.
    pub(super) fn first_step(&self, display: Display, simplify: bool) -> Option<FirstStep> {
        let from_instances = match self.place {
            Place::Page => return None,
            Place::Worker => 0,
            Place::BySize => MIN_INSTANCES,
        };
        Some(FirstStep {
            display,
            simplify,
            from_instances,
        })
    }

    /// The step that came with a summary: shown once the summary is, if it is the step
    /// selected then (as the page would have asked for it); else the page asks.
    pub(super) fn came_with_summary(&mut self, first: FirstDrawn, buffers: &[js_sys::Uint8Array]) {
        let FirstDrawn { ask, info } = first;
        match crate::worker::steps::from_buffers(&info, buffers) {
            Ok(step) => {
                self.from_worker += 1;
                self.first = Some(Arrived {
                    wanted: Wanted::of(&ask),
                    step,
                    artist: artist_of(&info),
                    seconds: info.seconds,
                    at: Some(now_ms()),
                    with_summary: true,
                });
            }
            Err(e) => warn(&format!(
                "the first step that came with the summary is unusable ({e}); it is asked for"
            )),
        }
    }

    /// The request on its way will not be answered (its worker was stopped).
    pub(super) fn forget_asked(&mut self) {
        self.asked = None;
    }

    /// Another session: nothing asked, fetched or waiting is for it.
    pub(super) fn new_session(&mut self) {
        self.asked = None;
        self.arrived.clear();
        self.shown = None;
        self.waiting = false;
        self.after.clear();
        self.fetching.set(0);
    }
}

impl ThreeFlowApp {
    /// The page holds the session on screen, and the replay index of its summary: it
    /// draws the steps itself.
    pub(super) fn page_draws(&self) -> bool {
        self.loaded.as_ref().is_some_and(|l| {
            l.session.is_some() && l.summary.as_ref().is_some_and(|s| s.index.is_some())
        })
    }

    /// The selected step, when the worker's drawing of it is back and not yet shown (with
    /// the artist's view, and the worker's seconds on it); else asks for it, once; with
    /// it on screen, asks for the next step's, ahead.
    pub(super) fn step_from_worker(&mut self) -> Option<(DrawnStep, ArtistView, f64)> {
        let busy = self.busy();
        let l = self.loaded.as_mut()?;
        let s = l.summary.as_mut()?;
        let node = s.view.selected(&s.levels);
        let level = s.view.rows.get(s.view.row).copied().unwrap_or(1);
        let (row, at) = (s.view.row, s.view.step);
        let next = s.view.row_nodes(&s.levels, row).get(at + 1).copied();
        let (number, display) = (s.number, self.display);
        let ask_of = |node: u32| DrawAsk {
            summary: number,
            node,
            level,
            display,
        };
        let wanted_of = |node: u32| Wanted::of(&ask_of(node));
        let wanted = wanted_of(node);
        let ws = &mut self.worker_steps;
        // The step that came with this summary (one of a summary before it is dropped).
        if let Some(first) = ws.first.take_if(|f| f.wanted.summary <= number) {
            if first.wanted.summary == number {
                ws.arrived.push(first);
            }
        }
        // Only the selected step and the next are kept (the visitor went elsewhere).
        ws.arrived
            .retain(|a| a.wanted == wanted || next.is_some_and(|n| a.wanted == wanted_of(n)));
        let shown = ws.shown == Some(wanted);
        ws.waiting = !shown;
        if !shown {
            if let Some(i) = ws.arrived.iter().position(|a| a.wanted == wanted) {
                let a = ws.arrived.remove(i);
                ws.shown = Some(wanted);
                ws.waiting = false;
                ws.ahead += a.at.is_none() as u64;
                ws.with_summary += a.with_summary as u64;
                // From the request (or, drawn ahead, from now) to the frame that draws it.
                self.select_started
                    .get_or_insert(a.at.unwrap_or_else(now_ms));
                return Some((a.step, a.artist, a.seconds));
            }
        }
        // One request at a time; a worker summarizing again is asked once it is done.
        let waiting = ws
            .asked
            .is_some_and(|(_, at, _)| now_ms() - at < WORKER_GIVE_UP_MS);
        if waiting || busy {
            return None;
        }
        let (node, ahead) = match (shown, next) {
            (false, _) => (node, false),
            (true, Some(n)) if !ws.arrived.iter().any(|a| a.wanted == wanted_of(n)) => (n, true),
            _ => return None,
        };
        let link = self.link.as_mut()?;
        link.send(&ToWorker::Draw { ask: ask_of(node) }, &[]);
        ws.asked = Some((wanted_of(node), now_ms(), ahead));
        None
    }

    /// The worker's drawing of the step asked for: kept to be shown on the next frame;
    /// a step it could not draw brings the session to the page, which draws it then.
    pub(super) fn on_drawn(&mut self, info: DrawnInfo, buffers: &[js_sys::Uint8Array]) {
        let ws = &mut self.worker_steps;
        let Some((wanted, at, ahead)) = ws
            .asked
            .take_if(|(w, _, _)| w.summary == info.summary && w.key.node() == info.node)
        else {
            return; // for a summary no longer on screen, or a stopped worker
        };
        let step = match &info.error {
            Some(e) => Err(e.clone()),
            None => crate::worker::steps::from_buffers(&info, buffers),
        };
        match step {
            Ok(step) => {
                let artist = artist_of(&info);
                ws.from_worker += 1;
                if ws.arrived.len() == KEPT {
                    ws.arrived.remove(0);
                }
                ws.arrived.push(Arrived {
                    wanted,
                    step,
                    artist,
                    seconds: info.seconds,
                    at: (!ahead).then_some(at),
                    with_summary: false,
                });
            }
            Err(e) => {
                warn(&format!(
                    "the worker could not draw a step ({e}); the page draws them"
                ));
                self.need_session();
            }
        }
    }

    /// Runs `cmd` now where it does not need the session, or where the page holds it;
    /// else keeps it until the session is on the page (and brings it): `None` then.
    pub(super) fn when_session_here(&mut self, cmd: AppCommand) -> Option<AppCommand> {
        let needs = match &cmd {
            AppCommand::ExportStep
            | AppCommand::RecordVideo
            | AppCommand::ExportGif
            | AppCommand::CentreOnEdit
            | AppCommand::Pick { .. } => true,
            AppCommand::Set(Setting::Follow(on) | Setting::Compare(on)) => *on,
            _ => false,
        };
        if !needs || self.loaded.is_none() || self.need_session() {
            return Some(cmd);
        }
        self.worker_steps.after.push(cmd);
        None
    }

    /// True where the page holds the session on screen and its summary's replay index;
    /// else brings them to the page (once: the session decoded between frames, then
    /// the index built) and says false.
    pub(super) fn need_session(&mut self) -> bool {
        if self.page_draws() {
            return true;
        }
        let Some(l) = self.loaded.as_ref() else {
            return false;
        };
        let Some(s) = l.summary.as_ref() else {
            return false;
        };
        if self.worker_steps.fetching.get() != 0 {
            return false;
        }
        let ws = &mut self.worker_steps;
        ws.fetches += 1;
        let token = ws.fetches;
        ws.fetching.set(token);
        self.notice = Some((FETCH_NOTICE.into(), now_ms()));
        let (session, pieces, deltas) = (l.session.clone(), l.pieces.clone(), l.facts.deltas);
        let (levels, number) = (s.levels.clone(), s.number);
        let (inbox, wanted) = (self.inbox.clone(), self.worker_steps.fetching.clone());
        let ctx = self.worker_steps.ctx.clone();
        wasm_bindgen_futures::spawn_local(async move {
            let still = || wanted.get() == token;
            let mut slices = 0;
            let session = match session {
                Some(s) => Ok(Some(s)),
                None => super::arrival::decode_session(pieces, deltas, &still, &mut slices)
                    .await
                    .map(|s| s.map(Rc::new)),
            };
            let fetched = match session {
                Ok(Some(session)) => {
                    match super::arrival::index_between_frames(
                        &session,
                        &levels,
                        &still,
                        &mut slices,
                    )
                    .await
                    {
                        Some(index) => Ok((session, number, Box::new(index))),
                        None => return,
                    }
                }
                Ok(None) => return,
                Err(e) => Err(e),
            };
            if still() {
                inbox.borrow_mut().push_back(Msg::Fetched(token, fetched));
                if let Some(ctx) = ctx {
                    ctx.repaint_once();
                }
            }
        });
        false
    }

    /// The session on the page, with its summary's replay index: the page draws its
    /// steps from now on, and the commands that waited for it run.
    pub(super) fn on_fetched(
        &mut self,
        token: u64,
        fetched: Result<(Rc<Session>, u64, Box<ReplayIndex>), String>,
    ) {
        if self.worker_steps.fetching.get() != token {
            return;
        }
        self.worker_steps.fetching.set(0);
        let (session, number, index) = match fetched {
            Ok(f) => f,
            Err(e) => return self.set_error(e),
        };
        let Some(l) = self.loaded.as_mut() else {
            return;
        };
        if l.session.is_none() {
            l.session = Some(session);
        }
        l.pieces = Vec::new();
        let Some(s) = l.summary.as_mut() else { return };
        if s.number != number {
            // Another summary came meanwhile: its own index, the same way.
            self.need_session();
            return;
        }
        s.index = Some(*index);
        // The page draws from now on: nothing waits for the worker.
        self.worker_steps.waiting = false;
        if self.notice.as_ref().is_some_and(|(t, _)| t == FETCH_NOTICE) {
            self.notice = None;
        }
        if let Some(ctx) = self.worker_steps.ctx.clone() {
            for cmd in std::mem::take(&mut self.worker_steps.after) {
                self.run(cmd, &ctx);
            }
        }
    }
}
