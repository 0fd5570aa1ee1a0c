//! The 3DFlow algorithm (ALGORITHM.md §2–§9): pure Rust, no I/O, no UI, no web.
//!
//! Snapshots enter a [`SessionBuilder`] one at a time and become face instances and mesh
//! deltas ([`Session`]); [`DepGraph`] holds the spatial/temporal edges; [`summarize`] runs
//! the greedy contraction; [`Levels`] turns the merges into levels of detail; [`view`]
//! answers what a viewer asks of a step. [`reference`] is the slow twin used by tests.

pub mod area;
pub mod builder;
pub mod bvh;
pub mod control;
pub mod cost;
pub mod depgraph;
pub mod error;
pub mod geometry;
pub mod levels;
pub mod lists;
pub mod parts;
pub mod quality;
pub mod reference;
pub mod session;
pub mod snapshot;
pub mod spatial;
pub mod summarize;
pub mod uniform;
pub mod view;

pub use control::{Control, Phase, Progress};
pub use depgraph::{DepGraph, Edge, EdgeKind};
pub use error::FlowError;
pub use levels::Levels;
pub use session::{Annotation, PolyMesh, Session, SessionBuilder, SnapshotReport, Stroke};
pub use summarize::{summarize, CostKind, Merge, Weights};

/// A finished summary: the depgraph, the merges and the levels of detail.
#[derive(Clone, Debug)]
pub struct Summary {
    /// The weights used.
    pub weights: Weights,
    /// The cost's spatial term used.
    pub cost: CostKind,
    /// The initial depgraph.
    pub graph: DepGraph,
    /// Merges in contraction order.
    pub merges: Vec<Merge>,
    /// Levels of detail.
    pub levels: Levels,
}

impl Summary {
    /// Builds the depgraph, contracts it and derives the levels.
    pub fn compute(
        session: &Session,
        weights: Weights,
        control: &mut Control<'_>,
    ) -> Result<Summary, FlowError> {
        Summary::compute_with(session, weights, CostKind::Paper, control)
    }

    /// [`Summary::compute`] with the cost `cost` (docs/COST.md).
    pub fn compute_with(
        session: &Session,
        weights: Weights,
        cost: CostKind,
        control: &mut Control<'_>,
    ) -> Result<Summary, FlowError> {
        weights.validate()?;
        let graph = DepGraph::build(session, control)?;
        let merges = summarize::summarize_with(session, &graph, weights, cost, control)?;
        let levels = Levels::new(session.num_deltas(), &merges);
        Ok(Summary {
            weights,
            cost,
            graph,
            merges,
            levels,
        })
    }
}
