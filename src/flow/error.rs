//! Errors of the engine: every message says what was wrong, where, and what to do.

/// What can go wrong while building or summarizing a session.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum FlowError {
    /// The input held no mesh snapshot.
    #[error("no mesh snapshots found: add .obj, .gltf, .glb, .ply or .stl files to the archive or folder")]
    NoSnapshots,
    /// A coordinate was NaN or infinite.
    #[error(
        "{snapshot}: vertex {vertex} has a NaN or infinite coordinate; fix or re-export the mesh"
    )]
    NonFinite {
        /// Snapshot name.
        snapshot: String,
        /// 0-based vertex index.
        vertex: usize,
    },
    /// A face referred to a vertex that does not exist.
    #[error("{snapshot}: face {face} refers to vertex {index}, but the mesh has {vertices} vertices; re-export the mesh")]
    IndexOutOfRange {
        /// Snapshot name.
        snapshot: String,
        /// 0-based face index.
        face: usize,
        /// The bad 0-based index.
        index: usize,
        /// Number of vertices.
        vertices: usize,
    },
    /// The mesh arrays did not fit together.
    #[error("{snapshot}: {what}")]
    Malformed {
        /// Snapshot name.
        snapshot: String,
        /// What was wrong.
        what: String,
    },
    /// The weights were not four finite non-negative numbers.
    #[error("weights must be four finite numbers >= 0 (got {0:?})")]
    BadWeights(Vec<f64>),
    /// The user cancelled.
    #[error("cancelled")]
    Cancelled,
}
