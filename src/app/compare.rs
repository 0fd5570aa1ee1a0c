//! "Compare with uniform intervals" (paper Fig. 8): beside the summary's level of `K`
//! steps, the same number of steps made by cutting the recording evenly: the initial mesh
//! (which the summary holds out until its last merge) and the edits cut into `K − 1`
//! equal runs ([`crate::flow::uniform`]); level 1 is the whole session on both sides.
//! Step `i` of the summary's level is shown beside step `i` of the cut, drawn as the
//! summary's steps are (its own step cache over a merge tree of the cut).

use super::command::Display;
use super::state::{Command, ViewState};
use super::step_cache::{DrawnStep, Selection, StepCache};
use crate::flow::uniform::{uniform_edges, uniform_levels};
use crate::flow::view::ReplayIndex;
use crate::flow::{Levels, Session};

/// The uniform cut of one level, and its selected step as drawn.
pub struct Compare {
    k: usize,
    /// Steps of the cut: 1, or the initial mesh and the runs.
    steps: usize,
    edges: Vec<u32>,
    levels: Levels,
    index: ReplayIndex,
    view: ViewState,
    cache: StepCache,
}

impl Compare {
    /// The cut of `session` beside its summary's level of `k` steps.
    pub fn new(session: &Session, k: usize) -> Compare {
        let n = session.num_deltas();
        let runs = k.saturating_sub(1).clamp(1, n.saturating_sub(1).max(1));
        let edges = uniform_edges(n, runs);
        let levels = uniform_levels(n, runs);
        let steps = if k <= 1 || n < 2 { 1 } else { edges.len() };
        let index = ReplayIndex::new(session, &levels);
        let mut view = ViewState::new(&levels, false);
        if let Some(row) = view.row_of_level(steps) {
            view.apply(&levels, Command::Select { row, step: 0 });
        }
        Compare {
            k,
            steps,
            edges,
            levels,
            index,
            view,
            cache: StepCache::new(),
        }
    }

    /// The summary's level it was made for.
    pub fn k(&self) -> usize {
        self.k
    }

    /// Steps of the cut: `k`, or fewer when the session has fewer edits.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Where each run of edits starts in recorded order, then the end: run `j` holds the
    /// edits `edges[j]..edges[j + 1]` (none at level 1, where the one step is everything).
    pub fn edges(&self) -> &[u32] {
        if self.steps == 1 {
            &[]
        } else {
            &self.edges
        }
    }

    /// The step of the cut shown beside step `step` of the summary's level.
    pub fn step_of(&self, step: usize) -> usize {
        step.min(self.steps - 1)
    }

    /// The run of edits beside step `step` (none beside the initial mesh, or at level 1).
    pub fn run_of(&self, step: usize) -> Option<usize> {
        (self.steps > 1)
            .then(|| self.step_of(step).checked_sub(1))
            .flatten()
    }

    /// Selects the step beside `step`.
    pub fn select(&mut self, step: usize) {
        let s = self.step_of(step);
        if let Some(row) = self.view.row_of_level(self.steps) {
            self.view
                .apply(&self.levels, Command::Select { row, step: s });
        }
    }

    /// The selected step, when it is not the one last returned.
    pub fn update(
        &mut self,
        session: &Session,
        display: &Display,
        sel: Option<Selection>,
    ) -> Option<DrawnStep> {
        self.cache.update(
            session,
            &self.levels,
            &self.index,
            &mut self.view,
            display,
            sel,
        )
    }

    /// The next [`update`](Self::update) returns the step even if it is unchanged.
    pub fn redraw(&mut self) {
        self.cache.redraw();
    }

    /// The cut's merge tree (its level [`steps`](Self::steps) is the cut).
    pub fn levels(&self) -> &Levels {
        &self.levels
    }
}
