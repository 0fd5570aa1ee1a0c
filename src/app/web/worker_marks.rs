//! A step's highlight made by the worker: the page asks it for the marks of the selected
//! step's change (the worker holds the session too) and draws the step when they arrive,
//! so that the nearest-face searches of a big step never hold the page's thread; while a
//! step is on screen it asks for the next step's, ahead (→ and playback). A small
//! step, a busy worker, colours scaled to the level or the session, or `?marks=page`
//! make them here, as before; so does a worker that could not (it says why, once, in the
//! console).

use super::*;
use crate::flow::view::StepDelta;
use crate::worker::marks;

/// Below this many corners of added faces a step's marks are made on the page: a few
/// milliseconds, less than the frame a reply waits for.
const MIN_CORNERS: usize = 4096;

/// The request on its way.
pub(super) struct Asked {
    token: u64,
    node: u32,
    delta: StepDelta,
    /// For the step after the one on screen (nothing waits for it).
    ahead: bool,
    /// When it was sent (`now_ms`).
    at: f64,
}

/// Where the worker's marks stand.
#[derive(Default)]
pub(super) struct WorkerMarks {
    /// The summary on screen, numbered (another summary's steps are other nodes).
    pub(super) token: u64,
    /// The request on its way (the view keeps the step drawn before until the selected
    /// step's is back).
    pub(super) asked: Option<Asked>,
    /// Steps of the summary on screen too small for the worker.
    pub(super) small: std::collections::HashSet<u32>,
    /// The selected step waits for its marks (what is drawn is the step before).
    pub(super) waiting: bool,
    /// The page makes every step's marks itself (`?marks=page`, or the worker failed).
    pub(super) on_page: bool,
    /// Steps whose marks the worker made (`status().marksFromWorker`).
    pub(super) from_worker: u64,
    /// Of them, made ahead for the step after the one on screen (`status().marksAhead`).
    pub(super) ahead: u64,
    /// The worker's time on the last of them, seconds.
    pub(super) seconds: Option<f64>,
}

impl WorkerMarks {
    /// A new summary is on screen: a reply still on its way is for another.
    pub(super) fn new_summary(&mut self) {
        self.token += 1;
        self.forget_asked();
        self.small.clear();
    }

    /// The request on its way will not be answered (its worker was stopped), or not for
    /// the summary on screen: nothing waits for it.
    pub(super) fn forget_asked(&mut self) {
        self.asked = None;
        self.waiting = false;
    }
}

impl ThreeFlowApp {
    /// Asks the worker for the selected step's marks where it should make them, else,
    /// once the selected step is at hand, for the next step's (made ahead, for the →
    /// key and playback); true while the selected step waits (it is drawn once they are
    /// back).
    pub(super) fn ask_marks(&mut self) -> bool {
        if self.marks.on_page || self.busy() {
            return false;
        }
        let (Some(l), Some(link)) = (&mut self.loaded, &mut self.link) else {
            return false;
        };
        let (Some(s), Some(session)) = (&mut l.summary, &l.session) else {
            return false;
        };
        let Some(index) = &s.index else {
            return false;
        };
        // A reply that never comes (the worker crashed): the page makes them from now on.
        if self
            .marks
            .asked
            .as_ref()
            .is_some_and(|a| now_ms() - a.at > WORKER_GIVE_UP_MS)
        {
            warn("the worker did not answer for a step's highlight; the page makes them");
            self.marks.forget_asked();
            self.marks.on_page = true;
            return false;
        }
        let selected = s.view.selected(&s.levels);
        let (row, step) = (s.view.row, s.view.step);
        let next = s.view.row_nodes(&s.levels, row).get(step + 1).copied();
        // The change of `node` when the worker should make its marks (a step found too
        // small is remembered: this runs every frame).
        let small = &mut self.marks.small;
        let mut for_worker = |node: u32| {
            if small.contains(&node) {
                return None;
            }
            let d = s
                .steps
                .wanted(session, &s.levels, index, node, &self.display)?;
            let big = !d.deleted.is_empty() && marks::corners(session, &d) >= MIN_CORNERS;
            if !big {
                small.insert(node);
            }
            big.then_some(d)
        };
        if let Some(a) = &self.marks.asked {
            // One request at a time: the selected step waits for its own, or for the
            // worker to be free to make it.
            return a.node == selected || for_worker(selected).is_some();
        }
        let (node, delta, ahead) = match for_worker(selected) {
            Some(d) => (selected, d, false),
            None => match next.and_then(|n| for_worker(n).map(|d| (n, d))) {
                Some((n, d)) => (n, d, true),
                None => return false,
            },
        };
        let token = self.marks.token;
        let msg = ToWorker::Marks {
            token,
            node,
            shape: marks::shape(session),
        };
        let (added, deleted) = (
            marks::ids_to_bytes(&delta.added),
            marks::ids_to_bytes(&delta.deleted),
        );
        link.send(&msg, &[&added, &deleted]);
        self.marks.asked = Some(Asked {
            token,
            node,
            delta,
            ahead,
            at: now_ms(),
        });
        !ahead
    }

    /// The worker's reply: the step's change is kept with its marks and drawn on the
    /// next frame; without marks, the page makes them from now on.
    pub(super) fn on_marks(
        &mut self,
        (token, node): (u64, u32),
        error: Option<String>,
        seconds: f64,
        bytes: Option<&[u8]>,
    ) {
        let Some(asked) = self
            .marks
            .asked
            .take_if(|a| a.token == token && a.node == node)
        else {
            return; // for a summary no longer on screen
        };
        let Some(l) = &mut self.loaded else { return };
        let (Some(s), Some(session)) = (&mut l.summary, &l.session) else {
            return;
        };
        let made = match error {
            Some(e) => Err(e),
            None => marks::marks_from_bytes(session, &asked.delta, bytes.unwrap_or(&[])),
        };
        match made {
            Ok(m) => {
                s.steps.insert(node, asked.delta, m);
                self.marks.from_worker += 1;
                self.marks.ahead += asked.ahead as u64;
                self.marks.seconds = Some(seconds);
            }
            Err(e) => {
                warn(&format!(
                    "the worker could not make a step's highlight ({e}); the page makes them"
                ));
                self.marks.on_page = true;
            }
        }
    }
}
