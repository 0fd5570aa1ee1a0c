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
    },
    /// Summarize the session the worker holds again.
    Summarize {
        /// The cost weights.
        weights: [f64; 4],
        /// The cost's spatial term ("paper" when absent, or "localized").
        #[serde(default, skip_serializing_if = "Option::is_none")]
        cost: Option<String>,
    },
    /// A fresh worker (after a cancel) takes over the page's session (the one buffer,
    /// `session_bin`).
    Adopt,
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
    Session {
        /// What was read.
        info: SessionInfo,
    },
    /// The summary, as summary.json.
    Summary {
        /// summary.json's text.
        json: String,
        /// Seconds spent summarizing.
        seconds: f64,
        /// The worker's wasm memory, bytes.
        #[serde(default)]
        memory: u64,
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
    /// Something went wrong; the message says what and what to do.
    Error {
        /// For the visitor.
        message: String,
    },
}

/// A message's buffers: how many each kind carries.
pub trait Buffers {
    /// The number of buffers this message travels with.
    fn buffers(&self) -> usize;
}

impl Buffers for ToWorker {
    fn buffers(&self) -> usize {
        match self {
            ToWorker::Open { .. } | ToWorker::Adopt | ToWorker::GifFrame { .. } => 1,
            ToWorker::Files { names, .. } => names.len(),
            ToWorker::Marks { .. } => 2,
            ToWorker::Summarize { .. }
            | ToWorker::Quality { .. }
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
            ToPage::Bundle { .. } | ToPage::Gif { .. } | ToPage::Marks { .. } => 1,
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
mod tests {
    use super::*;

    fn every_to_worker() -> Vec<ToWorker> {
        vec![
            ToWorker::Open {
                name: "a.zip".into(),
                weights: [2.0, 1.0, 4.0, 14.0],
                cost: None,
            },
            ToWorker::Files {
                name: "2 files".into(),
                names: vec!["1.obj".into(), "2.obj".into()],
                weights: [1.0, 0.0, 0.0, 0.0],
                cost: Some("localized".into()),
            },
            ToWorker::Summarize {
                weights: [2.0, 1.0, 4.0, 14.0],
                cost: Some("paper".into()),
            },
            ToWorker::Adopt,
            ToWorker::Bundle {
                name: "demo.zip".into(),
                summary: "{}".into(),
                view: "level=3&step=1".into(),
            },
            ToWorker::GifStart {
                width: 480,
                height: 264,
            },
            ToWorker::GifFrame {
                width: 934,
                height: 513,
                delay_cs: 60,
            },
            ToWorker::GifEnd {
                name: "demo-level4.gif".into(),
            },
            ToWorker::GifCancel,
            ToWorker::Marks {
                token: 7,
                node: 12,
                shape: [25, 9000, 4100],
            },
            ToWorker::Quality {
                token: 7,
                k: 2,
                steps: vec![vec![1, 2], vec![3]],
                shape: [4, 9000, 4100],
            },
        ]
    }

    fn every_to_page() -> Vec<ToPage> {
        vec![
            ToPage::Ready,
            ToPage::Progress {
                phase: WorkPhase::Graph,
                done: 3,
                total: 9,
                memory: 1 << 30,
            },
            ToPage::Session {
                info: SessionInfo {
                    snapshots: 25,
                    skipped: vec!["notes.txt".into()],
                    seconds: 0.25,
                    readers: 2,
                    warm_readers: 2,
                    bundle_view: None,
                    pieces: 1,
                },
            },
            ToPage::Session {
                info: SessionInfo {
                    snapshots: 25,
                    skipped: vec![],
                    seconds: 0.0,
                    readers: 0,
                    warm_readers: 0,
                    bundle_view: Some("level=5".into()),
                    pieces: 19,
                },
            },
            ToPage::Bundle {
                name: "demo.3dflow".into(),
            },
            ToPage::Spares { helpers: 2 },
            ToPage::GifProgress { frames: 3 },
            ToPage::Gif {
                name: "demo-level4.gif".into(),
                frames: 4,
                width: 480,
                height: 264,
            },
            ToPage::Summary {
                json: "{\"merges\":[]}".into(),
                seconds: 0.5,
                memory: 0,
            },
            ToPage::Marks {
                token: 7,
                node: 12,
                error: None,
                seconds: 0.25,
            },
            ToPage::Marks {
                token: 7,
                node: 12,
                error: Some("the worker holds another session".into()),
                seconds: 0.0,
            },
            ToPage::Quality {
                token: 7,
                k: 2,
                quality: Some(super::super::quality::QualityMsg {
                    k: 2,
                    summary: super::super::quality::MeasureMsg {
                        dispersion: 0.1,
                        spread: 0.25,
                        area: 1.0 / 3.0,
                        steps: 2,
                    },
                    uniform: super::super::quality::MeasureMsg {
                        dispersion: 0.2,
                        spread: 0.5,
                        area: 0.0,
                        steps: 2,
                    },
                }),
                error: None,
                seconds: 0.1,
            },
            ToPage::Quality {
                token: 7,
                k: 2,
                quality: None,
                error: Some("the worker holds another session".into()),
                seconds: 0.0,
            },
            ToPage::Error {
                message: "a.zip › 1.obj, line 7: bad index".into(),
            },
        ]
    }

    #[test]
    fn every_message_reads_back_as_sent() {
        for m in every_to_worker() {
            let back: ToWorker = decode(&encode(&m), m.buffers(), "the page").expect("reads");
            assert_eq!(back, m);
        }
        for m in every_to_page() {
            let back: ToPage = decode(&encode(&m), m.buffers(), "the worker").expect("reads");
            assert_eq!(back, m);
        }
        assert_eq!(
            encode(&ToPage::Progress {
                phase: WorkPhase::Reading,
                done: 1,
                total: 2,
                memory: 65536,
            }),
            r#"{"kind":"progress","phase":"reading","done":1,"total":2,"memory":65536}"#
        );
    }

    #[test]
    fn a_malformed_message_is_an_error_never_a_default() {
        for (json, want) in [
            (r#"{"kind":"progress","phase":"reading","done":1}"#, "total"),
            (
                r#"{"kind":"progress","phase":"dreaming","done":1,"total":2}"#,
                "dreaming",
            ),
            (
                r#"{"kind":"progress","phase":"graph","done":"1","total":2}"#,
                "invalid type",
            ),
            (r#"{"kind":"summary","json":"{}"}"#, "seconds"),
            (r#"{"kind":"hello"}"#, "hello"),
            (
                r#"{"kind":"summary","json":"{}","seconds":1,"extra":1}"#,
                "extra",
            ),
            ("not json", "malformed"),
        ] {
            let e = decode::<ToPage>(json, 0, "the worker").expect_err(json);
            assert!(e.contains(want) && e.contains("the worker"), "{json}: {e}");
        }
        let e = decode::<ToPage>(
            r#"{"kind":"session","info":{"snapshots":1,"skipped":[],"seconds":0}}"#,
            0,
            "the worker",
        )
        .expect_err("no count of pieces");
        assert!(e.contains("pieces"), "{e}");
        let e = decode::<ToPage>(
            r#"{"kind":"session","info":{"snapshots":1,"skipped":[],"seconds":0,"pieces":2}}"#,
            1,
            "the worker",
        )
        .expect_err("a piece missing");
        assert!(e.contains("1 buffers instead of 2"), "{e}");
        let e = decode::<ToWorker>(
            r#"{"kind":"files","name":"x","names":["a.obj"],"weights":[1,1,1,1]}"#,
            2,
            "the page",
        )
        .expect_err("two buffers for one name");
        assert!(e.contains("2 buffers instead of 1"), "{e}");
    }

    #[test]
    fn weights_are_checked_where_they_arrive() {
        let ok = ToWorker::Summarize {
            weights: [2.0, 1.0, 4.0, 14.0],
            cost: None,
        };
        assert_eq!(ok.weights(), Some(Ok(Weights([2.0, 1.0, 4.0, 14.0]))));
        assert_eq!(
            ok.cost(),
            Ok(crate::flow::CostKind::Paper),
            "paper when none is named"
        );
        let bad = ToWorker::Summarize {
            weights: [-1.0, 1.0, 4.0, 14.0],
            cost: Some("cheap".into()),
        };
        assert!(matches!(bad.weights(), Some(Err(e)) if e.contains("refused")));
        assert!(matches!(bad.cost(), Err(e) if e.contains("'cheap'")));
        let loc = ToWorker::Summarize {
            weights: [2.0, 1.0, 4.0, 14.0],
            cost: Some("localized".into()),
        };
        assert_eq!(loc.cost(), Ok(crate::flow::CostKind::Localized));
        assert_eq!(ToWorker::Adopt.weights(), None);
    }

    #[test]
    fn phases_map_both_ways() {
        for p in [Phase::Reading, Phase::Graph, Phase::Summarizing] {
            assert_eq!(Phase::from(WorkPhase::from(p)), p);
        }
    }
}
