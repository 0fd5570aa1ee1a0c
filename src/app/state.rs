//! The viewer's state and the commands that change it, without any UI: the timeline rows
//! (levels offered, highest summary on top), the selection, playback. The egui layer
//! reads this state and pushes [`Command`]s; [`ViewState::apply`] is the one place that
//! changes it, and is tested without a window.

use crate::flow::Levels;
use std::collections::HashMap;

/// Something the user asked for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Command {
    /// Select step `step` of timeline row `row`.
    Select {
        /// Row (0 = top = coarsest).
        row: usize,
        /// Step within the row.
        step: usize,
    },
    /// Move the selection by this many steps within its row (clamped).
    StepBy(i64),
    /// Move to a finer (+) or coarser (−) row, keeping the same moment in the summary.
    LevelBy(i64),
    /// Offer every level (false) or the default subset (true).
    SetSimplify(bool),
    /// Start or stop playback.
    TogglePlay,
    /// Playback speed in steps per second.
    SetSpeed(f64),
    /// Time passed (seconds), for playback.
    Tick(f64),
    /// First step of the row.
    Home,
    /// Last step of the row.
    End,
}

/// Where the visitor is: a level, and a moment of the recorded session (an original
/// delta the selected step holds). It survives a re-summarize, which reorders the steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Moment {
    /// The level (number of steps).
    pub level: usize,
    /// The earliest recorded snapshot the selected step holds.
    pub delta: u32,
}

/// Timeline rows, selection and playback.
#[derive(Clone, Debug)]
pub struct ViewState {
    /// Level `k` shown on each row, ascending (row 0 = level 1).
    pub rows: Vec<usize>,
    /// Selected row.
    pub row: usize,
    /// Selected step within the row.
    pub step: usize,
    /// Offer only the default levels.
    pub simplify: bool,
    /// Playing.
    pub playing: bool,
    /// Steps per second.
    pub speed: f64,
    play_accum: f64,
    cache: HashMap<usize, Vec<u32>>,
    /// The spatial filter: the original deltas that touch its selection. Steps holding
    /// none of them are skipped by ←/→ and playback (a click still selects them).
    filter: Option<Vec<bool>>,
}

impl ViewState {
    /// A fresh state for `levels`, selecting the last step of the finest default row
    /// below 20 steps (a useful first overview).
    pub fn new(levels: &Levels, simplify: bool) -> ViewState {
        let mut v = ViewState {
            rows: Vec::new(),
            row: 0,
            step: 0,
            simplify,
            playing: false,
            speed: 4.0,
            play_accum: 0.0,
            cache: HashMap::new(),
            filter: None,
        };
        v.set_rows(levels);
        v.row = v.rows.iter().rposition(|&k| k <= 8).unwrap_or(0);
        v.step = v.row_len(levels, v.row).saturating_sub(1);
        v
    }

    fn set_rows(&mut self, levels: &Levels) {
        let n = levels.num_levels();
        self.rows = if self.simplify {
            Levels::default_levels(n)
        } else {
            (1..=n).collect()
        };
    }

    /// The tree nodes of a row, in replay order (cached).
    pub fn row_nodes(&mut self, levels: &Levels, row: usize) -> &[u32] {
        let k = self.rows.get(row).copied().unwrap_or(1);
        if self.cache.len() > 512 && !self.cache.contains_key(&k) {
            self.cache.clear();
        }
        self.cache.entry(k).or_insert_with(|| levels.level(k))
    }

    /// Number of steps on a row (= its level).
    pub fn row_len(&self, _levels: &Levels, row: usize) -> usize {
        self.rows.get(row).copied().unwrap_or(1)
    }

    /// The selected tree node.
    pub fn selected(&mut self, levels: &Levels) -> u32 {
        let (row, step) = (self.row, self.step);
        let nodes = self.row_nodes(levels, row);
        nodes[step.min(nodes.len() - 1)]
    }

    /// Sets the spatial filter (the deltas touching its selection), or clears it.
    pub fn set_filter(&mut self, touched: Option<Vec<bool>>) {
        self.filter = touched;
    }

    /// The spatial filter's deltas, if one is set.
    pub fn filter(&self) -> Option<&[bool]> {
        self.filter.as_deref()
    }

    /// True unless a spatial filter is set and the step `node` touches none of it.
    pub fn passes(&self, levels: &Levels, node: u32) -> bool {
        self.filter.as_ref().is_none_or(|t| {
            levels
                .deltas(node)
                .iter()
                .any(|&d| t.get(d as usize).copied().unwrap_or(true))
        })
    }

    /// The steps of a row that the spatial filter leaves out.
    pub fn dimmed_steps(&mut self, levels: &Levels, row: usize) -> usize {
        if self.filter.is_none() {
            return 0;
        }
        let nodes = self.row_nodes(levels, row).to_vec();
        nodes.iter().filter(|&&t| !self.passes(levels, t)).count()
    }

    /// The next step from `from` in direction `dir` (±1) that the filter lets through.
    fn next_passing(&mut self, levels: &Levels, from: usize, dir: i64) -> Option<usize> {
        let nodes = self.row_nodes(levels, self.row).to_vec();
        let mut k = from as i64 + dir;
        while k >= 0 && (k as usize) < nodes.len() {
            if self.passes(levels, nodes[k as usize]) {
                return Some(k as usize);
            }
            k += dir;
        }
        None
    }

    /// The row showing level `k`, if offered.
    pub fn row_of_level(&self, k: usize) -> Option<usize> {
        self.rows.iter().position(|&r| r == k)
    }

    /// Applies a command.
    pub fn apply(&mut self, levels: &Levels, cmd: Command) {
        match cmd {
            Command::Select { row, step } => {
                self.row = row.min(self.rows.len() - 1);
                self.step = step.min(self.row_len(levels, self.row) - 1);
            }
            Command::StepBy(d) if self.filter.is_some() => {
                // |d| passing steps in d's direction, as far as there are any.
                for _ in 0..d.unsigned_abs() {
                    match self.next_passing(levels, self.step, d.signum()) {
                        Some(k) => self.step = k,
                        None => break,
                    }
                }
            }
            Command::StepBy(d) => {
                let len = self.row_len(levels, self.row) as i64;
                self.step = (self.step as i64 + d).clamp(0, len - 1) as usize;
            }
            Command::Home => self.step = 0,
            Command::End => self.step = self.row_len(levels, self.row) - 1,
            Command::LevelBy(d) => {
                let at = levels.node(self.selected(levels)).lo;
                let row = (self.row as i64 + d).clamp(0, self.rows.len() as i64 - 1) as usize;
                self.move_to_row(levels, row, at);
            }
            Command::SetSimplify(s) => {
                if s != self.simplify {
                    let k = self.rows[self.row];
                    let at = levels.node(self.selected(levels)).lo;
                    self.simplify = s;
                    self.set_rows(levels);
                    // The same level if still offered, else the nearest finer one.
                    let row = self
                        .rows
                        .iter()
                        .position(|&r| r >= k)
                        .unwrap_or(self.rows.len() - 1);
                    self.move_to_row(levels, row, at);
                }
            }
            Command::TogglePlay => {
                self.playing = !self.playing;
                self.play_accum = 0.0;
                if self.playing && self.next_passing(levels, self.step, 1).is_none() {
                    // From the start again (the first step the filter lets through).
                    let t0 = self.row_nodes(levels, self.row)[0];
                    self.step = if self.passes(levels, t0) {
                        0
                    } else {
                        self.next_passing(levels, 0, 1).unwrap_or(0)
                    };
                }
            }
            Command::SetSpeed(s) => self.speed = s.clamp(0.1, 120.0),
            Command::Tick(dt) => {
                if !self.playing {
                    return;
                }
                self.play_accum += dt * self.speed;
                while self.play_accum >= 1.0 {
                    self.play_accum -= 1.0;
                    match self.next_passing(levels, self.step, 1) {
                        Some(k) => self.step = k,
                        None => {
                            self.playing = false;
                            break;
                        }
                    }
                }
            }
        }
    }

    /// The selected level and moment.
    pub fn moment(&mut self, levels: &Levels) -> Moment {
        let node = self.selected(levels);
        Moment {
            level: self.rows[self.row],
            delta: levels.deltas(node).iter().copied().min().unwrap_or(0),
        }
    }

    /// Selects the step holding `m.delta` at level `m.level` (or the nearest finer level
    /// offered), e.g. after a re-summarize.
    pub fn go_to(&mut self, levels: &Levels, m: Moment) {
        self.row = self
            .rows
            .iter()
            .position(|&k| k >= m.level)
            .unwrap_or(self.rows.len() - 1);
        let nodes = self.row_nodes(levels, self.row).to_vec();
        self.step = nodes
            .iter()
            .position(|&t| levels.deltas(t).contains(&m.delta))
            .unwrap_or(0);
    }

    /// Selects, on `row`, the step that covers finest-order position `at`.
    fn move_to_row(&mut self, levels: &Levels, row: usize, at: u32) {
        self.row = row;
        let nodes = self.row_nodes(levels, row).to_vec();
        self.step = nodes
            .iter()
            .position(|&t| {
                let n = levels.node(t);
                n.lo <= at && at < n.hi
            })
            .unwrap_or(0);
    }
}
