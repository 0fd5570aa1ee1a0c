//! The dependency graph of ALGORITHM.md §5: the full spatial dependence relation (with the count
//! and area of the instances behind each dependence, needed for cancellation), its
//! transitive reduction, and the temporal edges.

use super::area::AreaSum;
use super::control::{Control, Phase};
use super::error::FlowError;
use super::geometry::Aabb;
use super::session::Session;
use rustc_hash::FxHashMap;

/// Edge kind (ALGORITHM.md §5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum EdgeKind {
    /// `to` deletes an instance that `from` added (directly or through merged members).
    Spatial,
    /// Consecutive deltas without dependence: a merge candidate only.
    Temporal,
}

/// An edge of the initial depgraph.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Edge {
    /// Earlier delta (the one depended upon, for spatial edges).
    pub from: u32,
    /// Later delta.
    pub to: u32,
    /// Spatial or temporal.
    pub kind: EdgeKind,
}

/// One pair of the full dependence relation: `to` deletes `count` instances that `from`
/// added, of total area `area`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dependence {
    /// Adder.
    pub from: u32,
    /// Deleter.
    pub to: u32,
    /// Shared instances.
    pub count: u64,
    /// Their total area.
    pub area: AreaSum,
}

/// Per-delta sizes used by the cost function.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeltaStats {
    /// Instances added.
    pub added: u64,
    /// Instances deleted.
    pub deleted: u64,
    /// Area added.
    pub added_area: AreaSum,
    /// Area deleted.
    pub deleted_area: AreaSum,
    /// Box of every face in `Δx`.
    pub bounds: Aabb,
}

/// The initial depgraph.
#[derive(Clone, Debug)]
pub struct DepGraph {
    /// Per-delta statistics.
    pub stats: Vec<DeltaStats>,
    /// The full relation, sorted by `(from, to)`.
    pub dependences: Vec<Dependence>,
    /// Reduced spatial edges and temporal edges, sorted by `(from, to)`.
    pub edges: Vec<Edge>,
}

impl DepGraph {
    /// Builds the graph (O(instances + n² / 64) for the reduction).
    pub fn build(session: &Session, control: &mut Control<'_>) -> Result<DepGraph, FlowError> {
        let n = session.num_deltas();
        let mut stats = Vec::with_capacity(n);
        let mut dependences = Vec::new();
        let mut per: FxHashMap<u32, (u64, AreaSum)> = FxHashMap::default();
        for d in 0..n {
            if d % 64 == 0 {
                control.report(Phase::Graph, d as u64, n as u64 * 2)?;
            }
            let mut bounds = Aabb::EMPTY;
            let mut added_area = AreaSum::ZERO;
            for &i in session.added(d) {
                let f = session.face_of(i);
                added_area += AreaSum::from_f64(session.face_area(f));
                bounds = bounds.union(&session.face_box(f));
            }
            let mut deleted_area = AreaSum::ZERO;
            per.clear();
            for &i in session.deleted(d) {
                let f = session.face_of(i);
                let a = AreaSum::from_f64(session.face_area(f));
                deleted_area += a;
                bounds = bounds.union(&session.face_box(f));
                let e = per.entry(session.adder(i)).or_insert((0, AreaSum::ZERO));
                e.0 += 1;
                e.1 += a;
            }
            let mut row: Vec<Dependence> = per
                .iter()
                .map(|(&from, &(count, area))| Dependence {
                    from,
                    to: d as u32,
                    count,
                    area,
                })
                .collect();
            row.sort_unstable_by_key(|x| x.from);
            dependences.extend(row);
            stats.push(DeltaStats {
                added: session.added(d).len() as u64,
                deleted: session.deleted(d).len() as u64,
                added_area,
                deleted_area,
                bounds,
            });
        }
        dependences.sort_unstable_by_key(|x| (x.from, x.to));
        let edges = reduce(n, &dependences, control)?;
        Ok(DepGraph {
            stats,
            dependences,
            edges,
        })
    }

    /// Number of deltas.
    pub fn len(&self) -> usize {
        self.stats.len()
    }

    /// True when there is no delta.
    pub fn is_empty(&self) -> bool {
        self.stats.is_empty()
    }
}

/// Transitive reduction of the dependence relation plus temporal edges.
///
/// Dependences always point from a smaller to a larger index, so index order is a
/// topological order. For each `j`, its direct predecessors are visited from the latest
/// down; one already among the ancestors gathered so far is reachable by a longer path
/// and its edge is dropped.
fn reduce(
    n: usize,
    deps: &[Dependence],
    control: &mut Control<'_>,
) -> Result<Vec<Edge>, FlowError> {
    let words = n.div_ceil(64);
    let mut anc: Vec<u64> = vec![0; n * words];
    let mut preds: Vec<Vec<u32>> = vec![Vec::new(); n];
    for d in deps {
        preds[d.to as usize].push(d.from);
    }
    let mut edges = Vec::new();
    let mut row = vec![0u64; words];
    for j in 0..n {
        if j % 256 == 0 {
            control.report(Phase::Graph, (n + j) as u64, n as u64 * 2)?;
        }
        let p = &mut preds[j];
        p.sort_unstable_by(|a, b| b.cmp(a));
        row.iter_mut().for_each(|w| *w = 0);
        for &i in p.iter() {
            let i = i as usize;
            if row[i / 64] & (1u64 << (i % 64)) != 0 {
                continue;
            }
            edges.push(Edge {
                from: i as u32,
                to: j as u32,
                kind: EdgeKind::Spatial,
            });
            row[i / 64] |= 1u64 << (i % 64);
            let src = &anc[i * words..(i + 1) * words];
            for (w, s) in row.iter_mut().zip(src) {
                *w |= *s;
            }
        }
        anc[j * words..(j + 1) * words].copy_from_slice(&row);
        if j > 0 {
            let direct = p.first() == Some(&((j - 1) as u32));
            if !direct {
                edges.push(Edge {
                    from: (j - 1) as u32,
                    to: j as u32,
                    kind: EdgeKind::Temporal,
                });
            }
        }
    }
    edges.sort_unstable();
    Ok(edges)
}
