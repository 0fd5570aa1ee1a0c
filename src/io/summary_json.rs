//! `summary.json` (SPEC §10): the same bytes from the CLI and from the page.

use crate::flow::{Edge, Levels, Merge, Session, Summary};
use serde::Serialize;

/// Per-delta line of the summary file.
#[derive(Serialize)]
struct DeltaOut {
    added: u64,
    deleted: u64,
    added_area: f64,
    deleted_area: f64,
}

#[derive(Serialize)]
struct SnapshotOut<'a> {
    name: &'a str,
    faces: usize,
    dropped_degenerate: usize,
    #[serde(skip_serializing_if = "<[String]>::is_empty")]
    warnings: &'a [String],
}

#[derive(Serialize)]
struct SummaryOut<'a> {
    format: &'static str,
    version: u32,
    weights: [f64; 4],
    snapshots: Vec<&'a str>,
    deltas: Vec<DeltaOut>,
    edges: &'a [Edge],
    merges: &'a [Merge],
    order: &'a [u32],
    default_levels: Vec<usize>,
    import: Vec<SnapshotOut<'a>>,
}

/// Renders the summary file (pretty-printed, deterministic).
pub fn to_json(session: &Session, summary: &Summary) -> String {
    let out = SummaryOut {
        format: "3dflow-summary",
        version: 1,
        weights: summary.weights.0,
        snapshots: session.snapshots.iter().map(|s| s.name.as_str()).collect(),
        deltas: summary
            .graph
            .stats
            .iter()
            .map(|s| DeltaOut {
                added: s.added,
                deleted: s.deleted,
                added_area: s.added_area.to_f64(),
                deleted_area: s.deleted_area.to_f64(),
            })
            .collect(),
        edges: &summary.graph.edges,
        merges: &summary.merges,
        order: summary.levels.order(),
        default_levels: Levels::default_levels(summary.levels.num_levels()),
        import: session
            .snapshots
            .iter()
            .map(|s| SnapshotOut {
                name: &s.name,
                faces: s.faces,
                dropped_degenerate: s.dropped_degenerate,
                warnings: &s.warnings,
            })
            .collect(),
    };
    let mut s =
        serde_json::to_string_pretty(&out).unwrap_or_else(|e| format!("{{\"error\":\"{e}\"}}"));
    s.push('\n');
    s
}
