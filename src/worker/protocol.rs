//! The page ↔ worker protocol, one typed message each way, used by both ends.
//!
//! A message travels as `{msg: "<JSON of the enum>", buffers: [ArrayBuffer…]}`: the
//! enum as serde writes it (tagged by `kind`), and its bulk bytes (a zip, snapshot files,
//! an encoded session) beside it as transferred buffers, never inside the JSON. Reading a
//! message checks it whole: an unknown kind, a missing or mistyped field, invalid
//! weights or the wrong number of buffers is an error that names what is wrong.

use crate::flow::{Phase, Weights};
use serde::{Deserialize, Serialize};

/// Page → worker.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum ToWorker {
    /// Read a zip (the one buffer), then summarize it.
    Open {
        /// The file's name, for messages.
        name: String,
        /// The cost weights.
        weights: [f64; 4],
        /// The cost's spatial term ("paper" when absent, or "localized").
        #[serde(default, skip_serializing_if = "Option::is_none")]
        cost: Option<String>,
        /// The step the page will show first, drawn with the summary.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        first: Option<super::steps::FirstStep>,
    },
    /// Read loose snapshot files (one buffer each, in `names`' order), then summarize.
    Files {
        /// What the files are called together, for messages.
        name: String,
        /// Each file's name.
        names: Vec<String>,
        /// The cost weights.
        weights: [f64; 4],
        /// The cost's spatial term ("paper" when absent, or "localized").
        #[serde(default, skip_serializing_if = "Option::is_none")]
        cost: Option<String>,
        /// The step the page will show first, drawn with the summary.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        first: Option<super::steps::FirstStep>,
    },
    /// Summarize the session the worker holds again.
    Summarize {
        /// The cost weights.
        weights: [f64; 4],
        /// The cost's spatial term ("paper" when absent, or "localized").
        #[serde(default, skip_serializing_if = "Option::is_none")]
        cost: Option<String>,
    },
    /// A fresh worker (after a cancel) takes over the page's session (`session_bin`, in
    /// `pieces` buffers) and the summary on screen.
    Adopt {
        /// The buffers the session comes in.
        pieces: usize,
        /// summary.json's text, and its number (the worker numbers the summaries after it).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        summary: Option<(String, u64)>,
    },
    /// Write a `.3dflow` bundle of the session the worker holds and this summary.
    Bundle {
        /// The session's name, recorded in the bundle.
        name: String,
        /// summary.json's text (the summary on screen).
        summary: String,
        /// The view it opens at (a deep link's fragment).
        view: String,
    },
    /// Start a GIF of `width` × `height` (any GIF not finished is dropped).
    GifStart {
        /// Pixels.
        width: u32,
        /// Pixels.
        height: u32,
    },
    /// A frame of the GIF (the one buffer, RGBA, `width` × `height` as captured; scaled
    /// to the GIF's size).
    GifFrame {
        /// Pixels.
        width: u32,
        /// Pixels.
        height: u32,
        /// How long it shows, hundredths of a second.
        delay_cs: u16,
    },
    /// Finish the GIF and send it back as `name`.
    GifEnd {
        /// Its file name.
        name: String,
    },
    /// Drop the GIF being written.
    GifCancel,
    /// Make the highlight of a step's change (the two buffers: the instances it adds and
    /// deletes, `worker::marks`) in the session of `shape`, and send it back.
    Marks {
        /// The page's number for the summary the step belongs to, sent back.
        token: u64,
        /// The step (a tree node), sent back.
        node: u32,
        /// The session the page holds (`marks::shape`).
        shape: [u64; 3],
    },
    /// Measure a level's `k` steps of edits (`worker::quality`) in the session of
    /// `shape`, and send it back.
    Quality {
        /// The page's number for the summary, sent back.
        token: u64,
        /// Steps of edits, sent back.
        k: usize,
        /// Each step's original deltas (the initial mesh's step left out).
        steps: Vec<Vec<u32>>,
        /// The session the page holds (`marks::shape`).
        shape: [u64; 3],
    },
    /// Draw a step of the summary the worker posted (`worker::steps`), for a page that
    /// does not hold the session.
    Draw {
        /// Which, and how.
        ask: super::steps::DrawAsk,
    },
}

/// What the worker is doing, as the protocol spells it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WorkPhase {
    /// Reading and diffing snapshots.
    Reading,
    /// Building the dependency graph.
    Graph,
    /// Greedy contraction.
    Summarizing,
}

impl From<Phase> for WorkPhase {
    fn from(p: Phase) -> WorkPhase {
        match p {
            Phase::Reading => WorkPhase::Reading,
            Phase::Graph => WorkPhase::Graph,
            Phase::Summarizing => WorkPhase::Summarizing,
        }
    }
}

impl From<WorkPhase> for Phase {
    fn from(p: WorkPhase) -> Phase {
        match p {
            WorkPhase::Reading => Phase::Reading,
            WorkPhase::Graph => Phase::Graph,
            WorkPhase::Summarizing => Phase::Summarizing,
        }
    }
}

/// What the worker says of a session it read.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SessionInfo {
    /// Snapshots read.
    pub snapshots: usize,
    /// Files in the archive that were not snapshots.
    pub skipped: Vec<String>,
    /// Seconds spent reading and diffing.
    pub seconds: f64,
    /// Workers that inflated and parsed the snapshots: the worker itself (1), or its
    /// helpers (0 for a bundle).
    #[serde(default)]
    pub readers: usize,
    /// Of `readers`, the helpers started before the read, while the worker was idle.
    #[serde(default)]
    pub warm_readers: usize,
    /// Opened from a `.3dflow` bundle: the view it was saved at (a deep link's fragment,
    /// maybe empty); its summary follows as it was saved.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bundle_view: Option<String>,
    /// The buffers the session comes in (`session_bin`, a piece each, in order).
    pub pieces: usize,
    /// What the page shows of it besides its steps.
    pub facts: super::steps::SessionFacts,
}

/// Worker → page.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum ToPage {
    /// The worker listens (messages posted before this would be lost).
    Ready,
    /// `done` of `total` units of `phase`.
    Progress {
        /// The phase.
        phase: WorkPhase,
        /// Units done.
        done: u64,
        /// Units in all.
        total: u64,
        /// The worker's wasm memory, bytes.
        #[serde(default)]
        memory: u64,
    },
    /// The session was read (`session_bin`, in `info.pieces` buffers); its summary follows.
    /// Where the worker keeps the session and draws its first step, the pieces come after
    /// the summary instead ([`ToPage::Pieces`]), and `info.pieces` is 0.
    Session {
        /// What was read.
        info: SessionInfo,
    },
    /// The encoding of the session the worker keeps (`session_bin`, in `pieces` buffers),
    /// posted after its summary and first step, off the way to them: the page keeps it
    /// for a tool that needs the session, and for a fresh worker after a cancel.
    Pieces {
        /// How many buffers.
        pieces: usize,
    },
    /// The summary, as summary.json.
    Summary {
        /// summary.json's text.
        json: String,
        /// The worker's count of the summaries it posted (a step is asked for by it).
        number: u64,
        /// Seconds spent summarizing.
        seconds: f64,
        /// The worker's wasm memory, bytes.
        #[serde(default)]
        memory: u64,
        /// The step the page said it would show first, drawn (its geometry in the
        /// message's buffers, as a drawn step's).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        first: Option<Box<super::steps::FirstDrawn>>,
    },
    /// The `.3dflow` bundle asked for (the one buffer).
    Bundle {
        /// Its file name.
        name: String,
    },
    /// Helpers started for the next read, while the worker is idle.
    Spares {
        /// How many are waiting.
        helpers: usize,
    },
    /// Frames of the GIF encoded so far.
    GifProgress {
        /// Frames written.
        frames: usize,
    },
    /// The GIF asked for (the one buffer).
    Gif {
        /// Its file name.
        name: String,
        /// Its frames.
        frames: usize,
        /// Its size, pixels.
        width: u32,
        /// Its size, pixels.
        height: u32,
    },
    /// The marks asked for by `ToWorker::Marks` (the one buffer, `worker::marks`), or
    /// why there are none (the buffer empty).
    Marks {
        /// As asked.
        token: u64,
        /// As asked.
        node: u32,
        /// Why the worker could not make them (the page makes them itself).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        error: Option<String>,
        /// Seconds the worker spent on them.
        seconds: f64,
    },
    /// The measure asked for by `ToWorker::Quality`, or why there is none.
    Quality {
        /// As asked.
        token: u64,
        /// As asked.
        k: usize,
        /// The measure.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        quality: Option<super::quality::QualityMsg>,
        /// Why the worker could not make it (the page measures itself).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        error: Option<String>,
        /// Seconds the worker spent on it.
        seconds: f64,
    },
    /// The step asked for by `ToWorker::Draw` (`worker::steps::BUFFERS` buffers, empty
    /// where it could not be drawn).
    Drawn {
        /// Its figures, or why there are none.
        info: super::steps::DrawnInfo,
    },
    /// Something went wrong; the message says what and what to do.
    Error {
        /// For the visitor.
        message: String,
    },
}

/// A buffer a message arrives with: bytes in this memory, or where they lie (in
/// JavaScript's, [`wire`](super::wire)), copied once into the typed vectors they hold.
pub trait InBuffer {
    /// Its length in bytes.
    fn byte_len(&self) -> usize;
    /// Copies it into `out`, of its length.
    fn copy_into(&self, out: &mut [u8]);
}

impl InBuffer for Vec<u8> {
    fn byte_len(&self) -> usize {
        self.len()
    }
    fn copy_into(&self, out: &mut [u8]) {
        out.copy_from_slice(self);
    }
}

/// The items `b` holds, copied once; `what` ("the step's triangles") names them when its
/// length is not a whole number of items.
pub fn read_items<T: bytemuck::Pod>(b: &impl InBuffer, what: &str) -> Result<Vec<T>, String> {
    let (size, n) = (std::mem::size_of::<T>(), b.byte_len());
    if !n.is_multiple_of(size) {
        return Err(format!("{what} are {n} bytes, not whole items of {size}"));
    }
    let mut v = vec![T::zeroed(); n / size];
    b.copy_into(bytemuck::cast_slice_mut(&mut v));
    Ok(v)
}

/// A message's buffers: how many each kind carries.
pub trait Buffers {
    /// The number of buffers this message travels with.
    fn buffers(&self) -> usize;
}

impl Buffers for ToWorker {
    fn buffers(&self) -> usize {
        match self {
            ToWorker::Open { .. } | ToWorker::GifFrame { .. } => 1,
            ToWorker::Adopt { pieces, .. } => *pieces,
            ToWorker::Files { names, .. } => names.len(),
            ToWorker::Marks { .. } => 2,
            ToWorker::Summarize { .. }
            | ToWorker::Quality { .. }
            | ToWorker::Draw { .. }
            | ToWorker::Bundle { .. }
            | ToWorker::GifStart { .. }
            | ToWorker::GifEnd { .. }
            | ToWorker::GifCancel => 0,
        }
    }
}

impl Buffers for ToPage {
    fn buffers(&self) -> usize {
        match self {
            ToPage::Session { info } => info.pieces,
            ToPage::Pieces { pieces } => *pieces,
            ToPage::Bundle { .. } | ToPage::Gif { .. } | ToPage::Marks { .. } => 1,
            ToPage::Drawn { .. } => super::steps::BUFFERS,
            ToPage::Summary { first, .. } => first.as_ref().map_or(0, |_| super::steps::BUFFERS),
            _ => 0,
        }
    }
}

impl ToWorker {
    /// The cost the message names, checked ("paper" when it names none).
    pub fn cost(&self) -> Result<crate::flow::CostKind, String> {
        let name = match self {
            ToWorker::Open { cost, .. }
            | ToWorker::Files { cost, .. }
            | ToWorker::Summarize { cost, .. } => cost.as_deref(),
            _ => None,
        };
        match name {
            None => Ok(crate::flow::CostKind::Paper),
            Some(n) => crate::flow::CostKind::from_name(n).ok_or_else(|| {
                format!("the cost '{n}' sent to the worker is not paper or localized")
            }),
        }
    }

    /// The step the page will show first, where the message says.
    pub fn first(&self) -> Option<super::steps::FirstStep> {
        match self {
            ToWorker::Open { first, .. } | ToWorker::Files { first, .. } => *first,
            _ => None,
        }
    }

    /// The weights the message carries, checked.
    pub fn weights(&self) -> Option<Result<Weights, String>> {
        let w = match self {
            ToWorker::Open { weights, .. }
            | ToWorker::Files { weights, .. }
            | ToWorker::Summarize { weights, .. } => Weights(*weights),
            _ => return None,
        };
        Some(
            w.validate()
                .map(|_| w)
                .map_err(|e| format!("the weights sent to the worker are refused: {e}")),
        )
    }
}

/// The JSON a message travels as.
pub fn encode<T: Serialize>(msg: &T) -> String {
    // These enums hold only strings, numbers and lists: serializing cannot fail.
    serde_json::to_string(msg).unwrap_or_default()
}

/// Reads a message and checks that it came with as many buffers as its kind carries;
/// `from` names the sender in the error ("the worker", "the page").
pub fn decode<T>(json: &str, buffers: usize, from: &str) -> Result<T, String>
where
    T: for<'de> Deserialize<'de> + Buffers,
{
    let msg: T = serde_json::from_str(json)
        .map_err(|e| format!("a message from {from} is malformed ({e}); reload the page"))?;
    if msg.buffers() != buffers {
        return Err(format!(
            "a message from {from} came with {buffers} buffers instead of {}; reload the page",
            msg.buffers()
        ));
    }
    Ok(msg)
}

#[cfg(test)]
#[path = "protocol_tests.rs"]
mod tests;
