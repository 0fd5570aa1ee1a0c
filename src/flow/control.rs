//! Progress reporting and cancellation, shared by the worker and the CLI.

use super::error::FlowError;
use std::sync::atomic::{AtomicBool, Ordering};

/// What the engine is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Reading and diffing snapshots.
    Reading,
    /// Building the dependency graph.
    Graph,
    /// Greedy contraction.
    Summarizing,
}

impl Phase {
    /// A word for the user.
    pub fn label(self) -> &'static str {
        match self {
            Phase::Reading => "reading snapshots",
            Phase::Graph => "building the dependency graph",
            Phase::Summarizing => "summarizing",
        }
    }
}

/// One progress report: `done` of `total` units of `phase`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// The phase.
    pub phase: Phase,
    /// Units done.
    pub done: u64,
    /// Units in all.
    pub total: u64,
}

/// A progress callback and a cancel flag. The engine checks the flag at least every few
/// milliseconds of work, and returns [`FlowError::Cancelled`] once it is set.
pub struct Control<'a> {
    on_progress: Box<dyn FnMut(Progress) + 'a>,
    cancel: Option<&'a AtomicBool>,
}

impl Default for Control<'_> {
    fn default() -> Self {
        Self::quiet()
    }
}

impl<'a> Control<'a> {
    /// No progress reports, never cancelled.
    pub fn quiet() -> Self {
        Control {
            on_progress: Box::new(|_| {}),
            cancel: None,
        }
    }

    /// Reports to `f`, cancelled when `cancel` becomes true.
    pub fn new(f: impl FnMut(Progress) + 'a, cancel: Option<&'a AtomicBool>) -> Self {
        Control {
            on_progress: Box::new(f),
            cancel,
        }
    }

    /// Errors with `Cancelled` once the flag is set.
    pub fn check(&self) -> Result<(), FlowError> {
        match self.cancel {
            Some(c) if c.load(Ordering::Relaxed) => Err(FlowError::Cancelled),
            _ => Ok(()),
        }
    }

    /// Reports progress, then checks the flag.
    pub fn report(&mut self, phase: Phase, done: u64, total: u64) -> Result<(), FlowError> {
        (self.on_progress)(Progress { phase, done, total });
        self.check()
    }
}
