//! `summary.json` (ALGORITHM.md §10): the same bytes from the CLI and from the page. The
//! file has its own types here, so that renaming a field of the engine cannot change the
//! format; [`SummaryFile::parse`] reads one back (the page does, from the worker), and a
//! malformed field is an error that says which, never a silent 0.

use crate::flow::{EdgeKind, Levels, Merge, Session, Summary};
use serde::{Deserialize, Serialize};

/// The format's name, in its `format` field.
pub const FORMAT: &str = "3dflow-summary";
/// The format's version, in its `version` field.
pub const VERSION: u32 = 1;

/// Per-delta line of the summary file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DeltaRecord {
    /// Instances added.
    pub added: u64,
    /// Instances deleted.
    pub deleted: u64,
    /// Area added (normalized units).
    pub added_area: f64,
    /// Area deleted.
    pub deleted_area: f64,
}

/// An edge of the initial graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct EdgeRecord {
    /// Earlier delta.
    pub from: u32,
    /// Later delta.
    pub to: u32,
    /// "spatial" or "temporal".
    pub kind: EdgeKindRecord,
}

/// Edge kind as written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EdgeKindRecord {
    /// A dependence.
    Spatial,
    /// Consecutive deltas without dependence.
    Temporal,
}

/// One merge, in contraction order.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MergeRecord {
    /// The node the other depends on (or the earlier one).
    pub first: u32,
    /// The other node.
    pub second: u32,
    /// The cost.
    pub cost: f64,
    /// `[St, Dt, Sx, Dx]`, unweighted.
    pub terms: [f64; 4],
}

/// What importing one snapshot found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SnapshotRecord {
    /// Entry name.
    pub name: String,
    /// Faces kept.
    pub faces: usize,
    /// Faces dropped for fewer than 3 distinct positions.
    pub dropped_degenerate: usize,
    /// Warnings.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

/// The whole file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SummaryFile {
    /// Always [`FORMAT`].
    pub format: String,
    /// [`VERSION`].
    pub version: u32,
    /// The cost weights used.
    pub weights: [f64; 4],
    /// The cost's spatial term: "paper" (Dx, the default) or "localized" (Dc); files
    /// written before it was recorded are "paper".
    #[serde(default = "paper_cost")]
    pub cost: String,
    /// Snapshot names in recorded order.
    pub snapshots: Vec<String>,
    /// Per-delta counts and areas.
    pub deltas: Vec<DeltaRecord>,
    /// The initial graph after the transitive reduction.
    pub edges: Vec<EdgeRecord>,
    /// Merges in contraction order.
    pub merges: Vec<MergeRecord>,
    /// The finest level.
    pub order: Vec<u32>,
    /// The levels a viewer offers by default.
    pub default_levels: Vec<usize>,
    /// The import report.
    pub import: Vec<SnapshotRecord>,
}

fn paper_cost() -> String {
    crate::flow::CostKind::Paper.name().into()
}

impl SummaryFile {
    /// The file for a session and its summary.
    pub fn new(session: &Session, summary: &Summary) -> SummaryFile {
        SummaryFile {
            format: FORMAT.into(),
            version: VERSION,
            weights: summary.weights.0,
            cost: summary.cost.name().into(),
            snapshots: session.snapshots.iter().map(|s| s.name.clone()).collect(),
            deltas: summary
                .graph
                .stats
                .iter()
                .map(|s| DeltaRecord {
                    added: s.added,
                    deleted: s.deleted,
                    added_area: s.added_area.to_f64(),
                    deleted_area: s.deleted_area.to_f64(),
                })
                .collect(),
            edges: summary
                .graph
                .edges
                .iter()
                .map(|e| EdgeRecord {
                    from: e.from,
                    to: e.to,
                    kind: match e.kind {
                        EdgeKind::Spatial => EdgeKindRecord::Spatial,
                        EdgeKind::Temporal => EdgeKindRecord::Temporal,
                    },
                })
                .collect(),
            merges: summary
                .merges
                .iter()
                .map(|m| MergeRecord {
                    first: m.first,
                    second: m.second,
                    cost: m.cost,
                    terms: m.terms,
                })
                .collect(),
            order: summary.levels.order().to_vec(),
            default_levels: Levels::default_levels(summary.levels.num_levels()),
            import: session
                .snapshots
                .iter()
                .map(|s| SnapshotRecord {
                    name: s.name.clone(),
                    faces: s.faces,
                    dropped_degenerate: s.dropped_degenerate,
                    warnings: s.warnings.clone(),
                })
                .collect(),
        }
    }

    /// Pretty-printed and deterministic, with a final newline.
    pub fn to_json(&self) -> String {
        // Plain numbers, strings and lists: serializing cannot fail.
        let mut s = serde_json::to_string_pretty(self).unwrap_or_default();
        s.push('\n');
        s
    }

    /// Reads a summary file; an error names what is wrong.
    pub fn parse(json: &str) -> Result<SummaryFile, String> {
        let f: SummaryFile =
            serde_json::from_str(json).map_err(|e| format!("not a summary file: {e}"))?;
        if f.format != FORMAT {
            return Err(format!("not a summary file: its format is '{}'", f.format));
        }
        if f.version != VERSION {
            return Err(format!(
                "summary file version {} is not supported (this page reads version {VERSION})",
                f.version
            ));
        }
        Ok(f)
    }

    /// The merges as the engine has them.
    pub fn merges(&self) -> Vec<Merge> {
        self.merges
            .iter()
            .map(|m| Merge {
                first: m.first,
                second: m.second,
                cost: m.cost,
                terms: m.terms,
            })
            .collect()
    }

    /// The levels of a session of `n` deltas, after checking that the merges fit it:
    /// `n − 1` merges, each joining two distinct deltas below `n` that are still apart.
    pub fn levels(&self, n: usize) -> Result<Levels, String> {
        if self.merges.len() + 1 != n.max(1) {
            return Err(format!(
                "the summary has {} merges for {n} snapshots",
                self.merges.len()
            ));
        }
        // Each merge names two current nodes, a node being named by its smallest delta.
        let mut alive = vec![true; n];
        for (k, m) in self.merges.iter().enumerate() {
            let (a, b) = (m.first as usize, m.second as usize);
            if a >= n || b >= n || a == b || !alive[a] || !alive[b] {
                return Err(format!(
                    "merge {} joins nodes {} and {}, which the session does not have apart",
                    k + 1,
                    m.first,
                    m.second
                ));
            }
            alive[a.max(b)] = false;
        }
        Ok(Levels::new(n, &self.merges()))
    }
}

/// Renders the summary file (pretty-printed, deterministic).
pub fn to_json(session: &Session, summary: &Summary) -> String {
    SummaryFile::new(session, summary).to_json()
}
