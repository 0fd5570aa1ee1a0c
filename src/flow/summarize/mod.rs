//! Greedy contraction (ALGORITHM.md §6–§7), fast.
//!
//! Per step the cost of every live edge is `w0·St + w1·Dt + w2·Sx + w3·Dx` with the
//! current `avg`; everything but `avg` is cached per edge and refreshed only when an
//! endpoint changes. `Dx` is evaluated lazily: an edge first enters the step's heap with
//! a lower bound (0 across spatial edges, where it is exact; otherwise the distance of the
//! two nodes' bounding boxes), and its exact value is computed only when it reaches the
//! top. Costs are monotone in `Dx` (weights are ≥ 0), so the first exact, contractible edge
//! popped is the true minimum, ties broken as ALGORITHM.md §7 says.
//!
//! An exact `Dx` keeps its witness, the pair of live instances at that distance. When an
//! endpoint absorbs another node, the merged node's live faces are a subset of the two
//! nodes' live faces, so the smaller of the two old values (an edge's `Dx` or bound, or the
//! box distance where the absorbed node had no edge) is a lower bound of the new `Dx`; and
//! when that smaller value's witness is still live on both sides it *is* the new `Dx`, and
//! no distance is computed. `flow::reference` is the slow twin that recomputes everything
//! from scratch; tests compare them merge for merge.
//!
//! Here: the contraction itself. `dx`: the exact `Dx` search and its per-delta trees.
//! `cached`: the hint a merged edge starts from, and the audit of every cached `Dx`.

mod cached;
mod dx;

use super::area::{size_balance, AreaSum};
use super::control::{Control, Phase};
pub use super::cost::{
    centre_sum, change_centres, merged_radius, min_gap, time_terms, CostKind, Merge, Spread,
    Weights,
};
use super::depgraph::{DepGraph, EdgeKind};
use super::error::FlowError;
use super::geometry::Aabb;
use super::session::Session;
use dx::{in_dx, DxHint, DxIndex, Side};
use rustc_hash::FxHashMap;
use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;

#[derive(Clone, Copy, Default)]
struct Dep {
    count: u64,
    area: AreaSum,
}

#[derive(Default)]
struct Node {
    alive: bool,
    members: Vec<u32>,
    plus: u64,
    minus: u64,
    plus_area: AreaSum,
    minus_area: AreaSum,
    /// Nodes that delete instances this node added.
    dep_out: FxHashMap<u32, Dep>,
    /// Nodes whose added instances this node deletes.
    dep_in: FxHashMap<u32, Dep>,
    /// Neighbour → edge slot.
    adj: FxHashMap<u32, u32>,
    bounds: Aabb,
    /// The members' centres of change ([`CostKind::Localized`]).
    centre: Spread,
}

#[derive(Clone, Copy)]
struct EdgeSlot {
    alive: bool,
    a: u32,
    b: u32,
    spatial: bool,
    first: u32,
    second: u32,
    gap: u32,
    sx: f64,
    dx: f64,
    dx_exact: bool,
    /// The live instance pair at distance `dx` (an exact, computed `Dx` only).
    wit: Option<(u32, u32)>,
}

#[derive(PartialEq)]
struct Key {
    cost: f64,
    tie: (u32, u32),
    slot: u32,
}
impl Eq for Key {}
impl PartialOrd for Key {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Key {
    fn cmp(&self, o: &Self) -> Ordering {
        self.cost
            .total_cmp(&o.cost)
            .then(self.tie.cmp(&o.tie))
            .then(self.slot.cmp(&o.slot))
    }
}

/// Greedy contraction state.
pub struct Summarizer<'s> {
    session: &'s Session,
    weights: Weights,
    kind: CostKind,
    /// Each delta's [`Spread`] ([`CostKind::Localized`]; empty otherwise).
    centres: Vec<Spread>,
    /// The whole session's [`Spread::radius`], `Dr`'s unit.
    unit: f64,
    nodes: Vec<Node>,
    edges: Vec<EdgeSlot>,
    owner: Vec<u32>,
    live: usize,
    dx: DxIndex,
    stamp: Vec<u32>,
    gen: u32,
    /// Number of exact `Dx` evaluations (for benchmarks).
    pub dx_evaluations: u64,
    /// Number of `Dx` values known exactly from a witness still live (for benchmarks).
    pub dx_reused: u64,
    /// Check every cached `Dx` against a fresh search after each merge ([`Self::audited`]).
    audit: bool,
    /// Number of cached `Dx` values checked so far by the audit.
    pub dx_audited: u64,
}

impl<'s> Summarizer<'s> {
    /// Prepares the contraction of `graph`'s nodes with the paper's cost.
    pub fn new(
        session: &'s Session,
        graph: &DepGraph,
        weights: Weights,
    ) -> Result<Self, FlowError> {
        Self::with_cost(session, graph, weights, CostKind::Paper)
    }

    /// Prepares the contraction of `graph`'s nodes with the cost `kind`.
    pub fn with_cost(
        session: &'s Session,
        graph: &DepGraph,
        weights: Weights,
        kind: CostKind,
    ) -> Result<Self, FlowError> {
        weights.validate()?;
        let centres = match kind {
            CostKind::Paper => Vec::new(),
            CostKind::Localized => change_centres(session),
        };
        let n = graph.len();
        let mut nodes: Vec<Node> = (0..n)
            .map(|d| {
                let st = &graph.stats[d];
                Node {
                    alive: true,
                    members: vec![d as u32],
                    plus: st.added,
                    minus: st.deleted,
                    plus_area: st.added_area,
                    minus_area: st.deleted_area,
                    bounds: st.bounds,
                    centre: centres.get(d).copied().unwrap_or_default(),
                    ..Default::default()
                }
            })
            .collect();
        for d in &graph.dependences {
            let dep = Dep {
                count: d.count,
                area: d.area,
            };
            nodes[d.from as usize].dep_out.insert(d.to, dep);
            nodes[d.to as usize].dep_in.insert(d.from, dep);
        }
        let mut me = Summarizer {
            session,
            weights,
            kind,
            unit: centre_sum(&centres, &(0..centres.len() as u32).collect::<Vec<_>>()).radius(),
            centres,
            nodes,
            edges: Vec::with_capacity(graph.edges.len()),
            owner: (0..n as u32).collect(),
            live: n,
            dx: DxIndex::new(graph.stats.iter().map(|s| s.bounds).collect()),
            stamp: vec![0; n],
            gen: 0,
            dx_evaluations: 0,
            dx_reused: 0,
            audit: false,
            dx_audited: 0,
        };
        for e in &graph.edges {
            let slot = me.edges.len() as u32;
            me.edges.push(EdgeSlot {
                alive: true,
                a: e.from,
                b: e.to,
                spatial: e.kind == EdgeKind::Spatial,
                first: e.from,
                second: e.to,
                gap: 1,
                sx: 0.0,
                dx: 0.0,
                dx_exact: false,
                wit: None,
            });
            me.nodes[e.from as usize].adj.insert(e.to, slot);
            me.nodes[e.to as usize].adj.insert(e.from, slot);
            me.refresh(slot, None);
        }
        Ok(me)
    }

    /// Bytes held by the lazily built `Dx` trees.
    pub fn index_bytes(&self) -> usize {
        self.dx.bytes
    }

    fn in_dx(&self, inst: u32, n: u32) -> bool {
        in_dx(self.session, &self.owner, inst, n)
    }

    /// Recomputes the cached, avg-independent parts of an edge; `hint` is what its `Dx` was
    /// known to be before an endpoint changed.
    fn refresh(&mut self, slot: u32, hint: Option<DxHint>) {
        let e = self.edges[slot as usize];
        let (x, z) = (&self.nodes[e.a as usize], &self.nodes[e.b as usize]);
        let xz = x.dep_out.get(&e.b).copied();
        let zx = x.dep_in.get(&e.b).copied();
        let (first, second) = match (xz, zx) {
            (Some(_), _) => (e.a, e.b),
            (None, Some(_)) => (e.b, e.a),
            (None, None) => (e.a.min(e.b), e.a.max(e.b)),
        };
        let spatial = xz.is_some() || zx.is_some();
        let c = xz.unwrap_or_default();
        let c2 = zx.unwrap_or_default();
        let cancelled = c.area + c2.area;
        let plus = x.plus_area + z.plus_area - cancelled;
        let minus = x.minus_area + z.minus_area - cancelled;
        let sx = size_balance(plus, minus);
        let gap = min_gap(&x.members, &z.members);
        let empty = x.plus + x.minus == 0 || z.plus + z.minus == 0;
        let (dx, dx_exact, wit) = if self.kind == CostKind::Localized {
            (merged_radius(x.centre, z.centre, self.unit), true, None)
        } else if spatial || empty {
            (0.0, true, None)
        } else {
            let boxed = x.bounds.dist2(&z.bounds).sqrt();
            match hint {
                Some(DxHint {
                    dx,
                    wit: Some((i, j)),
                }) if (self.in_dx(i, e.a) && self.in_dx(j, e.b))
                    || (self.in_dx(i, e.b) && self.in_dx(j, e.a)) =>
                {
                    self.dx_reused += 1;
                    (dx, true, Some((i, j)))
                }
                Some(h) => (h.dx.max(boxed), false, None),
                None => (boxed, false, None),
            }
        };
        self.edges[slot as usize] = EdgeSlot {
            alive: true,
            a: e.a,
            b: e.b,
            spatial,
            first,
            second,
            gap,
            sx,
            dx,
            dx_exact,
            wit,
        };
    }

    fn terms(&self, e: &EdgeSlot) -> [f64; 4] {
        let n1 = self.nodes.len();
        let (st, dt) = time_terms(
            n1,
            self.live,
            self.nodes[e.a as usize].members.len(),
            self.nodes[e.b as usize].members.len(),
            e.gap,
        );
        [st, dt, e.sx, e.dx]
    }

    /// Exact `Dx` between two nodes with no dependence between them, and its witness.
    fn exact_dx(&mut self, a: u32, b: u32) -> (f64, Option<(u32, u32)>) {
        self.dx_evaluations += 1;
        let side = |n: u32| {
            let node = &self.nodes[n as usize];
            Side {
                node: n,
                members: &node.members,
                faces: node.plus + node.minus,
            }
        };
        self.dx.search(self.session, &self.owner, side(a), side(b))
    }

    /// True when no spatial path joins the edge's nodes other than the edge itself.
    fn contractible(&mut self, slot: u32) -> bool {
        let e = self.edges[slot as usize];
        if e.spatial {
            !self.spatial_path(e.first, e.second, slot)
        } else {
            !self.spatial_path(e.a, e.b, slot) && !self.spatial_path(e.b, e.a, slot)
        }
    }

    /// Is there a directed spatial path `from → … → to` avoiding edge `skip`?
    fn spatial_path(&mut self, from: u32, to: u32, skip: u32) -> bool {
        self.gen = self.gen.wrapping_add(1);
        if self.gen == 0 {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.gen = 1;
        }
        let mut stack = vec![from];
        self.stamp[from as usize] = self.gen;
        while let Some(x) = stack.pop() {
            for (&y, &slot) in &self.nodes[x as usize].adj {
                if slot == skip {
                    continue;
                }
                let e = &self.edges[slot as usize];
                if !e.spatial || e.first != x {
                    continue;
                }
                if y == to {
                    return true;
                }
                if self.stamp[y as usize] != self.gen {
                    self.stamp[y as usize] = self.gen;
                    stack.push(y);
                }
            }
        }
        false
    }

    /// Runs the contraction to one node and returns the merges in order.
    pub fn run(&mut self, control: &mut Control<'_>) -> Result<Vec<Merge>, FlowError> {
        let total = self.nodes.len().saturating_sub(1) as u64;
        let mut merges = Vec::with_capacity(total as usize);
        let mut heap: BinaryHeap<Reverse<Key>> = BinaryHeap::new();
        while self.live > 1 {
            if merges.len() % 16 == 0 {
                control.report(Phase::Summarizing, merges.len() as u64, total)?;
            } else {
                control.check()?;
            }
            let mut items: Vec<Reverse<Key>> = std::mem::take(&mut heap).into_vec();
            items.clear();
            for (slot, e) in self.edges.iter().enumerate() {
                if !e.alive {
                    continue;
                }
                let cost = self.weights.cost(self.terms(e));
                items.push(Reverse(Key {
                    cost,
                    tie: (e.first, e.second),
                    slot: slot as u32,
                }));
            }
            heap = BinaryHeap::from(items);
            let mut chosen = None;
            while let Some(Reverse(k)) = heap.pop() {
                let e = self.edges[k.slot as usize];
                if self.live > 2 && (e.a == 0 || e.b == 0) {
                    continue;
                }
                if !e.dx_exact {
                    let (dx, wit) = self.exact_dx(e.a, e.b);
                    let es = &mut self.edges[k.slot as usize];
                    es.dx = dx;
                    es.dx_exact = true;
                    es.wit = wit;
                    let cost = self.weights.cost(self.terms(&self.edges[k.slot as usize]));
                    heap.push(Reverse(Key { cost, ..k }));
                    if self.dx_evaluations.is_multiple_of(64) {
                        control.check()?;
                    }
                    continue;
                }
                if !self.contractible(k.slot) {
                    continue;
                }
                chosen = Some((k.slot, k.cost));
                break;
            }
            let Some((slot, cost)) = chosen else {
                return Err(FlowError::Malformed {
                    snapshot: "(summary)".into(),
                    what: "no contractible edge is left; please report this session".into(),
                });
            };
            let e = self.edges[slot as usize];
            merges.push(Merge {
                first: e.first,
                second: e.second,
                cost,
                terms: self.terms(&e),
            });
            self.contract(slot);
            if self.audit {
                self.audit_dx()?;
            }
        }
        control.report(Phase::Summarizing, total, total)?;
        Ok(merges)
    }

    /// Contracts an edge: the node with the larger name is absorbed by the other.
    fn contract(&mut self, slot: u32) {
        let e = self.edges[slot as usize];
        let keep = e.a.min(e.b);
        let gone = e.a.max(e.b);
        self.edges[slot as usize].alive = false;
        let hints = self.dx_hints(keep, gone);
        let mut g = std::mem::take(&mut self.nodes[gone as usize]);
        g.adj.remove(&keep);
        self.nodes[keep as usize].adj.remove(&gone);
        // Cancelled instances between the two.
        let c1 = self.nodes[keep as usize]
            .dep_out
            .remove(&gone)
            .unwrap_or_default();
        let c2 = self.nodes[keep as usize]
            .dep_in
            .remove(&gone)
            .unwrap_or_default();
        g.dep_out.remove(&keep);
        g.dep_in.remove(&keep);
        let c_count = c1.count + c2.count;
        let c_area = c1.area + c2.area;
        // Dependences of `gone` move to `keep`.
        for (z, d) in g.dep_out.drain() {
            let zn = &mut self.nodes[z as usize];
            zn.dep_in.remove(&gone);
            let e = zn.dep_in.entry(keep).or_default();
            e.count += d.count;
            e.area += d.area;
            let k = self.nodes[keep as usize].dep_out.entry(z).or_default();
            k.count += d.count;
            k.area += d.area;
        }
        for (z, d) in g.dep_in.drain() {
            let zn = &mut self.nodes[z as usize];
            zn.dep_out.remove(&gone);
            let e = zn.dep_out.entry(keep).or_default();
            e.count += d.count;
            e.area += d.area;
            let k = self.nodes[keep as usize].dep_in.entry(z).or_default();
            k.count += d.count;
            k.area += d.area;
        }
        // Edges of `gone` move to `keep`.
        for (z, s) in g.adj.drain() {
            self.nodes[z as usize].adj.remove(&gone);
            if self.nodes[keep as usize].adj.contains_key(&z) {
                self.edges[s as usize].alive = false;
            } else {
                let es = &mut self.edges[s as usize];
                es.a = keep.min(z);
                es.b = keep.max(z);
                self.nodes[keep as usize].adj.insert(z, s);
                self.nodes[z as usize].adj.insert(keep, s);
            }
        }
        for &d in &g.members {
            self.owner[d as usize] = keep;
        }
        let k = &mut self.nodes[keep as usize];
        let mut merged = Vec::with_capacity(k.members.len() + g.members.len());
        let (mut i, mut j) = (0, 0);
        while i < k.members.len() || j < g.members.len() {
            if j == g.members.len() || (i < k.members.len() && k.members[i] < g.members[j]) {
                merged.push(k.members[i]);
                i += 1;
            } else {
                merged.push(g.members[j]);
                j += 1;
            }
        }
        k.members = merged;
        k.plus = k.plus + g.plus - c_count;
        k.minus = k.minus + g.minus - c_count;
        k.plus_area = k.plus_area + g.plus_area - c_area;
        k.minus_area = k.minus_area + g.minus_area - c_area;
        k.bounds = k.bounds.union(&g.bounds);
        if self.kind == CostKind::Localized {
            // Summed afresh in member order, as the reference twin sums them.
            k.centre = centre_sum(&self.centres, &k.members);
        }
        self.live -= 1;
        let adj: Vec<(u32, u32)> = self.nodes[keep as usize]
            .adj
            .iter()
            .map(|(&z, &s)| (z, s))
            .collect();
        for (z, s) in adj {
            self.refresh(s, hints.get(&z).copied());
        }
        // Keep `stamp`/`gen` sized; nothing else to do for `gone`.
        self.nodes[gone as usize].alive = false;
    }
}

/// Summarizes a session with the given weights: builds the depgraph and contracts it.
pub fn summarize(
    session: &Session,
    graph: &DepGraph,
    weights: Weights,
    control: &mut Control<'_>,
) -> Result<Vec<Merge>, FlowError> {
    Summarizer::new(session, graph, weights)?.run(control)
}

/// [`summarize`] with the cost `kind`.
pub fn summarize_with(
    session: &Session,
    graph: &DepGraph,
    weights: Weights,
    kind: CostKind,
    control: &mut Control<'_>,
) -> Result<Vec<Merge>, FlowError> {
    Summarizer::with_cost(session, graph, weights, kind)?.run(control)
}

#[cfg(test)]
mod tests;
