//! The slow twin of [`super::summarize`] and [`super::depgraph`]: recomputes every cost,
//! dependence and path from the instance sets at every step, straight from ALGORITHM.md §5–§7.
//! For tests only (O(n² · faces²) per step).

use super::area::{size_balance, AreaSum};
use super::depgraph::{Edge, EdgeKind};
use super::session::{Session, NONE};
use super::summarize::{time_terms, CostKind, Merge, Weights};
use std::collections::{BTreeMap, BTreeSet};

/// A candidate's sort key: cost, then the tie-break pair.
type Candidate = (f64, (u32, u32));

struct RefNode {
    dt: BTreeSet<u32>,
    plus: BTreeSet<u32>,
    minus: BTreeSet<u32>,
}

fn area(session: &Session, set: impl Iterator<Item = u32>) -> AreaSum {
    set.map(|i| AreaSum::from_f64(session.face_area(session.face_of(i))))
        .fold(AreaSum::ZERO, |a, b| a + b)
}

/// Does a directed path `from → … → to` exist in `adj`, avoiding the direct arc?
fn path(adj: &BTreeMap<u32, BTreeSet<u32>>, from: u32, to: u32, skip_direct: bool) -> bool {
    let mut seen = BTreeSet::new();
    let mut stack = vec![from];
    while let Some(x) = stack.pop() {
        for &y in adj.get(&x).into_iter().flatten() {
            if skip_direct && x == from && y == to {
                continue;
            }
            if y == to {
                return true;
            }
            if seen.insert(y) {
                stack.push(y);
            }
        }
    }
    false
}

/// The initial depgraph edges, by brute force: every dependence pair, dropped when a
/// longer path exists; temporal edges where `i+1` does not depend on `i`.
pub fn initial_edges(session: &Session) -> Vec<Edge> {
    let n = session.num_deltas() as u32;
    let mut deps: BTreeMap<u32, BTreeSet<u32>> = BTreeMap::new();
    for i in 0..session.num_instances() as u32 {
        let d = session.deleter(i);
        if d != NONE {
            deps.entry(session.adder(i)).or_default().insert(d);
        }
    }
    let mut edges = Vec::new();
    for (&a, bs) in &deps {
        for &b in bs {
            if !path(&deps, a, b, true) {
                edges.push(Edge {
                    from: a,
                    to: b,
                    kind: EdgeKind::Spatial,
                });
            }
        }
    }
    for i in 1..n {
        if !deps.get(&(i - 1)).is_some_and(|s| s.contains(&i)) {
            edges.push(Edge {
                from: i - 1,
                to: i,
                kind: EdgeKind::Temporal,
            });
        }
    }
    edges.sort_unstable();
    edges
}

/// Greedy contraction recomputed from scratch at every step.
pub fn summarize_reference(session: &Session, weights: Weights) -> Vec<Merge> {
    summarize_reference_with(session, weights, CostKind::Paper)
}

/// [`summarize_reference`] with the cost `kind` (`Dr` from the members' centres, summed
/// afresh at every evaluation).
pub fn summarize_reference_with(session: &Session, weights: Weights, kind: CostKind) -> Vec<Merge> {
    let centres = super::summarize::change_centres(session);
    let unit = super::summarize::centre_sum(
        &centres,
        &(0..session.num_deltas() as u32).collect::<Vec<_>>(),
    )
    .radius();
    let centre_of = |dt: &BTreeSet<u32>| {
        let members: Vec<u32> = dt.iter().copied().collect();
        super::summarize::centre_sum(&centres, &members)
    };
    let n = session.num_deltas();
    let mut nodes: BTreeMap<u32, RefNode> = (0..n as u32)
        .map(|d| {
            (
                d,
                RefNode {
                    dt: [d].into(),
                    plus: session.added(d as usize).iter().copied().collect(),
                    minus: session.deleted(d as usize).iter().copied().collect(),
                },
            )
        })
        .collect();
    let mut edges: BTreeSet<(u32, u32)> = initial_edges(session)
        .iter()
        .map(|e| (e.from.min(e.to), e.from.max(e.to)))
        .collect();
    let depends = |a: &RefNode, b: &RefNode| a.plus.intersection(&b.minus).next().is_some();
    let mut merges = Vec::new();
    while nodes.len() > 1 {
        let live = nodes.len();
        // Spatial digraph of the current edges.
        let mut adj: BTreeMap<u32, BTreeSet<u32>> = BTreeMap::new();
        for &(a, b) in &edges {
            if depends(&nodes[&a], &nodes[&b]) {
                adj.entry(a).or_default().insert(b);
            } else if depends(&nodes[&b], &nodes[&a]) {
                adj.entry(b).or_default().insert(a);
            }
        }
        let mut best: Option<(Candidate, Merge)> = None;
        for &(a, b) in &edges {
            if live > 2 && (a == 0 || b == 0) {
                continue;
            }
            let (na, nb) = (&nodes[&a], &nodes[&b]);
            let ab = depends(na, nb);
            let ba = depends(nb, na);
            let contractible = if ab {
                !path(&adj, a, b, true)
            } else if ba {
                !path(&adj, b, a, true)
            } else {
                !path(&adj, a, b, false) && !path(&adj, b, a, false)
            };
            if !contractible {
                continue;
            }
            let (first, second) = if ab {
                (a, b)
            } else if ba {
                (b, a)
            } else {
                (a.min(b), a.max(b))
            };
            let mut gap = u32::MAX;
            for &x in &na.dt {
                for &y in &nb.dt {
                    gap = gap.min(x.abs_diff(y));
                }
            }
            let (st, dt) = time_terms(n, live, na.dt.len(), nb.dt.len(), gap);
            let c: BTreeSet<u32> = na
                .plus
                .intersection(&nb.minus)
                .chain(nb.plus.intersection(&na.minus))
                .copied()
                .collect();
            let plus = area(
                session,
                na.plus.union(&nb.plus).filter(|i| !c.contains(i)).copied(),
            );
            let minus = area(
                session,
                na.minus
                    .union(&nb.minus)
                    .filter(|i| !c.contains(i))
                    .copied(),
            );
            let sx = size_balance(plus, minus);
            let xa: Vec<u32> = na.plus.union(&na.minus).copied().collect();
            let xb: Vec<u32> = nb.plus.union(&nb.minus).copied().collect();
            let dx = if kind == CostKind::Localized {
                super::summarize::merged_radius(centre_of(&na.dt), centre_of(&nb.dt), unit)
            } else if xa.is_empty() || xb.is_empty() {
                0.0
            } else {
                let mut m = f64::INFINITY;
                for &i in &xa {
                    for &j in &xb {
                        m = m.min(session.face_dist2(
                            session.face_of(i),
                            session.face_of(j),
                            f64::INFINITY,
                        ));
                    }
                }
                m.sqrt()
            };
            let terms = [st, dt, sx, dx];
            let cost = weights.cost(terms);
            let key = (cost, (first, second));
            let better = match &best {
                None => true,
                Some((k, _)) => key.0.total_cmp(&k.0).then(key.1.cmp(&k.1)).is_lt(),
            };
            if better {
                best = Some((
                    key,
                    Merge {
                        first,
                        second,
                        cost,
                        terms,
                    },
                ));
            }
        }
        let Some((_, m)) = best else {
            panic!("reference: no contractible edge");
        };
        merges.push(m);
        let (keep, gone) = (m.first.min(m.second), m.first.max(m.second));
        let g = nodes.remove(&gone).expect("live node");
        let k = nodes.get_mut(&keep).expect("live node");
        let c: BTreeSet<u32> = k
            .plus
            .intersection(&g.minus)
            .chain(g.plus.intersection(&k.minus))
            .copied()
            .collect();
        k.dt.extend(g.dt);
        k.plus = k
            .plus
            .union(&g.plus)
            .filter(|i| !c.contains(i))
            .copied()
            .collect();
        k.minus = k
            .minus
            .union(&g.minus)
            .filter(|i| !c.contains(i))
            .copied()
            .collect();
        edges = edges
            .iter()
            .map(|&(a, b)| {
                let a = if a == gone { keep } else { a };
                let b = if b == gone { keep } else { b };
                (a.min(b), a.max(b))
            })
            .filter(|&(a, b)| a != b)
            .collect();
    }
    merges
}
