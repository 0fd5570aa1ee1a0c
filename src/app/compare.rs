//! "Compare with uniform intervals" (paper Fig. 8): beside the summary at a level of `k`
//! steps, the same number of steps made by cutting the recorded order into `k` equal runs
//! ([`crate::flow::uniform`]). Step `i` of the summary's level is shown beside run `i`,
//! drawn as the summary's steps are (its own step cache over a merge tree of the runs).

use super::command::Display;
use super::state::{Command, ViewState};
use super::step_cache::{DrawnStep, Selection, StepCache};
use crate::flow::uniform::{uniform_edges, uniform_levels};
use crate::flow::view::ReplayIndex;
use crate::flow::{Levels, Session};

/// The uniform cut of one level, and its selected run as drawn.
pub struct Compare {
    k: usize,
    edges: Vec<u32>,
    levels: Levels,
    index: ReplayIndex,
    view: ViewState,
    steps: StepCache,
}

impl Compare {
    /// The cut of `session` into `k` runs (as many as there are edits at most).
    pub fn new(session: &Session, k: usize) -> Compare {
        let n = session.num_deltas();
        let edges = uniform_edges(n, k);
        let runs = edges.len() - 1;
        let levels = uniform_levels(n, runs);
        let index = ReplayIndex::new(session, &levels);
        let mut view = ViewState::new(&levels, false);
        if let Some(row) = view.row_of_level(runs) {
            view.apply(&levels, Command::Select { row, step: 0 });
        }
        Compare {
            k,
            edges,
            levels,
            index,
            view,
            steps: StepCache::new(),
        }
    }

    /// The level it was made for.
    pub fn k(&self) -> usize {
        self.k
    }

    /// Number of runs (`k`, or the number of edits when there are fewer).
    pub fn runs(&self) -> usize {
        self.edges.len() - 1
    }

    /// Where each run starts in recorded order, then the end: run `i` holds the edits
    /// `edges[i]..edges[i + 1]` (the first also the initial mesh).
    pub fn edges(&self) -> &[u32] {
        &self.edges
    }

    /// The run shown beside step `step` of the summary's level.
    pub fn run_of(&self, step: usize) -> usize {
        step.min(self.runs() - 1)
    }

    /// Selects the run beside `step`.
    pub fn select(&mut self, step: usize) {
        let run = self.run_of(step);
        if let Some(row) = self.view.row_of_level(self.runs()) {
            self.view
                .apply(&self.levels, Command::Select { row, step: run });
        }
    }

    /// The selected run, when it is not the one last returned.
    pub fn update(
        &mut self,
        session: &Session,
        display: &Display,
        sel: Option<Selection>,
    ) -> Option<DrawnStep> {
        self.steps.update(
            session,
            &self.levels,
            &self.index,
            &mut self.view,
            display,
            sel,
        )
    }

    /// The next [`update`](Self::update) returns the run even if it is unchanged.
    pub fn redraw(&mut self) {
        self.steps.redraw();
    }

    /// The cut's merge tree (its level [`runs`](Self::runs) is the cut).
    pub fn levels(&self) -> &Levels {
        &self.levels
    }
}
