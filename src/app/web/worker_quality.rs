//! A level's quality measure (docs/QUALITY.md) made by the worker, which holds the
//! session too: at the paper's scale it takes a third of a second natively, and the
//! page's thread would hold a frame that long each time a level is first shown. The
//! timeline shows the figure once it is back (a worker summarizing again is asked once it
//! is done). A small session and `?quality=page` measure on the page, as before; so does
//! a worker that could not (it says why, once, in the console).

use super::*;
use crate::flow::quality::{summary_steps, Quality};
use crate::worker::quality::QualityMsg;

/// Below this many face instances a level is measured on the page: a few milliseconds,
/// less than the frame a reply waits for (the demo has 18,430).
const MIN_INSTANCES: usize = 20_000;

/// Where the worker's measures stand.
#[derive(Default)]
pub(super) struct WorkerQuality {
    /// The request on its way: the summary's number, the level's `k`, when it was sent.
    pub(super) asked: Option<(u64, usize, f64)>,
    /// The page measures every level itself (`?quality=page`, or the worker failed).
    pub(super) on_page: bool,
    /// Levels the worker measured (`status().qualityFromWorker`).
    pub(super) from_worker: u64,
    /// Of them, measures that came before their summary's first step drawn by the
    /// worker (`status().qualityBeforeFirstStep`).
    pub(super) before_first_step: u64,
    /// The level (its `k`) the timeline wants measured by the worker this frame: asked
    /// for after the step on screen, and cleared, at the frame's end (`ask_quality`).
    pub(super) wanted: Option<usize>,
}

impl WorkerQuality {
    /// The request on its way will not be answered (its worker was stopped).
    pub(super) fn forget_asked(&mut self) {
        self.asked = None;
    }
}

impl ThreeFlowApp {
    /// The quality measure of the level on screen (its steps of edits against as many
    /// uniform runs), made once per level; none at level 1, and none yet while the
    /// worker makes it (the level is noted here and asked for at the frame's end,
    /// `ask_quality`).
    pub(super) fn level_quality(&mut self) -> Option<Quality> {
        let l = self.loaded.as_mut()?;
        let s = l.summary.as_mut()?;
        let k = s.view.rows.get(s.view.row).copied()?.checked_sub(1)?;
        if k == 0 || k >= l.facts.deltas {
            return None;
        }
        if let Some(q) = s.quality.get(&k) {
            return Some(*q);
        }
        let wq = &mut self.worker_quality;
        if wq
            .asked
            .is_some_and(|(_, _, at)| now_ms() - at > WORKER_GIVE_UP_MS)
        {
            warn("the worker did not answer for a level's measure; the page measures them");
            wq.asked = None;
            wq.on_page = true;
        }
        // Where the page does not hold the session, the worker measures every level.
        let by_worker = l.session.is_none() || (!wq.on_page && l.facts.instances >= MIN_INSTANCES);
        match (by_worker, &self.link) {
            (true, Some(_)) => {
                wq.wanted = Some(k);
                None
            }
            _ => {
                let session = l.session.as_ref()?;
                Some(
                    *s.quality
                        .entry(k)
                        .or_insert_with(|| crate::flow::quality::quality(session, &s.levels, k)),
                )
            }
        }
    }

    /// Asks the worker for the measure the timeline wants, once the step on screen is
    /// drawn: the worker answers in order, and the step comes first (asked before it, in
    /// a 165 MB load the measure came 0.41 s after the summary and the first step 0.29 s
    /// after that). One request at a time: another level's answer comes first; a worker
    /// summarizing again is asked once it is done.
    pub(super) fn ask_quality(&mut self) {
        let step_waits = self.marks.waiting || self.worker_steps.waiting;
        let (token, busy) = (self.marks.token, self.busy());
        let wq = &mut self.worker_quality;
        let Some(k) = wq.wanted.take() else {
            return;
        };
        if wq.asked.is_some() || busy || step_waits {
            return;
        }
        let (Some(link), Some(l)) = (&mut self.link, &self.loaded) else {
            return;
        };
        let Some(s) = &l.summary else {
            return;
        };
        let msg = ToWorker::Quality {
            token,
            k,
            steps: summary_steps(&s.levels, k),
            shape: l.facts.shape(),
        };
        link.send(&msg, &[]);
        wq.asked = Some((token, k, now_ms()));
    }

    /// The worker's measure of level `k + 1` (or why not: the page measures from then on).
    pub(super) fn on_quality(
        &mut self,
        (token, k): (u64, usize),
        quality: Option<QualityMsg>,
        error: Option<String>,
    ) {
        let first_waits = !self.page_draws()
            && self
                .loaded
                .as_ref()
                .and_then(|l| l.summary.as_ref())
                .map(|s| s.number)
                != self.worker_steps.shown_summary();
        let wq = &mut self.worker_quality;
        if wq.asked.is_none_or(|(t, kk, _)| (t, kk) != (token, k)) {
            return; // for a summary no longer on screen, or a stopped worker
        }
        wq.asked = None;
        if token != self.marks.token {
            return;
        }
        match (quality, error) {
            (Some(q), None) => {
                let Some(s) = self.loaded.as_mut().and_then(|l| l.summary.as_mut()) else {
                    return;
                };
                s.quality.insert(k, q.into());
                wq.from_worker += 1;
                wq.before_first_step += first_waits as u64;
            }
            (_, e) => {
                warn(&format!(
                    "the worker could not measure a level ({}); the page measures them",
                    e.unwrap_or_else(|| "no measure came".into())
                ));
                wq.on_page = true;
            }
        }
    }
}
