//! The contraction's exact `Dx` (ALGORITHM.md §6): the least face distance between the
//! live `Δx` faces of two nodes, found with per-delta trees built on first use, and the
//! witness pair at that distance, which lets a later merge keep the value without a new
//! search ([`DxHint`]).

use crate::flow::bvh::Bvh;
use crate::flow::geometry::Aabb;
use crate::flow::session::{Session, NONE};

/// Up to this many pairs of member deltas, a search walks the pairs' cached trees; past
/// it, the smaller node's live faces get a tree of their own (searching the pairs of many
/// small deltas costs more than building one tree).
const PAIR_SEARCH: usize = 16;

/// What an edge's `Dx` was known to be before one of its endpoints absorbed another node: a
/// lower bound of the new `Dx`, and the witness that makes it exact if still live.
#[derive(Clone, Copy)]
pub(super) struct DxHint {
    pub dx: f64,
    pub wit: Option<(u32, u32)>,
}

/// One node of a search: its name, member deltas and `Δx` size (added + deleted).
pub(super) struct Side<'a> {
    pub node: u32,
    pub members: &'a [u32],
    pub faces: u64,
}

/// Is instance `inst` in node `n`'s `Δx` (`owner`: each delta's node): added by a member
/// and not deleted by one, or deleted by a member and added elsewhere?
pub(super) fn in_dx(s: &Session, owner: &[u32], inst: u32, n: u32) -> bool {
    let del = s.deleter(inst);
    (owner[s.adder(inst) as usize] == n) != (del != NONE && owner[del as usize] == n)
}

/// The instance at item `j` of delta `d`'s tree: its added instances, then its deleted ones.
fn item(s: &Session, d: u32, j: u32) -> u32 {
    let added = s.added(d as usize);
    match added.get(j as usize) {
        Some(&inst) => inst,
        None => s.deleted(d as usize)[j as usize - added.len()],
    }
}

/// [`item`] if it is in node `n`'s `Δx`: [`in_dx`] with one lookup, knowing from `j` whether
/// the instance was added or deleted by a member (this runs for every face pair searched).
fn live_item(s: &Session, owner: &[u32], d: u32, j: u32, n: u32) -> Option<u32> {
    let added = s.added(d as usize);
    match added.get(j as usize) {
        Some(&inst) => {
            let del = s.deleter(inst);
            (del == NONE || owner[del as usize] != n).then_some(inst)
        }
        None => {
            let inst = s.deleted(d as usize)[j as usize - added.len()];
            (owner[s.adder(inst) as usize] != n).then_some(inst)
        }
    }
}

/// The side of a search that gives the trees searched against the other's.
enum SmallSide {
    /// Each member delta's cached tree.
    Deltas,
    /// A tree built of the node's live faces, the instance at each item, and their box.
    Built(Bvh, Vec<u32>, Aabb),
}

/// Per-delta trees over each delta's `Δx` faces, built on first use, and the deltas' boxes.
pub(super) struct DxIndex {
    trees: Vec<Option<Bvh>>,
    delta_bounds: Vec<Aabb>,
    /// Bytes held by the trees built so far.
    pub bytes: usize,
}

impl DxIndex {
    /// No tree yet, for deltas with these boxes.
    pub fn new(delta_bounds: Vec<Aabb>) -> DxIndex {
        DxIndex {
            trees: vec![None; delta_bounds.len()],
            delta_bounds,
            bytes: 0,
        }
    }

    fn build(&mut self, s: &Session, d: u32) {
        if self.trees[d as usize].is_some() {
            return;
        }
        let n = s.added(d as usize).len() + s.deleted(d as usize).len();
        let boxes: Vec<Aabb> = (0..n as u32)
            .map(|j| s.face_box(s.face_of(item(s, d, j))))
            .collect();
        let t = Bvh::build(&boxes, (0..n as u32).collect());
        self.bytes += t.heap_bytes();
        self.trees[d as usize] = Some(t);
    }

    fn tree(&self, d: u32) -> &Bvh {
        self.trees[d as usize]
            .as_ref()
            .expect("built before it is searched")
    }

    /// Exact `Dx` between two nodes with no dependence between them, and its witness.
    ///
    /// The smaller side (fewer members, then fewer faces) gives its trees: with few member
    /// pairs ([`PAIR_SEARCH`]) or one member, each member delta's cached tree (faces not
    /// live in the node skipped); otherwise one tree built of its live faces. Each of
    /// those against each of the other side's member trees, nearest boxes first, until no
    /// pair of boxes is nearer than the best found.
    pub fn search(
        &mut self,
        s: &Session,
        owner: &[u32],
        a: Side<'_>,
        b: Side<'_>,
    ) -> (f64, Option<(u32, u32)>) {
        let key = |x: &Side<'_>| (x.members.len(), x.faces);
        let (small, big) = if key(&a) <= key(&b) { (a, b) } else { (b, a) };
        let (ms, mb) = (small.members, big.members);
        let side = if ms.len() == 1 || ms.len() * mb.len() <= PAIR_SEARCH {
            SmallSide::Deltas
        } else {
            let mut insts: Vec<u32> = Vec::new();
            for &d in ms {
                let n = (s.added(d as usize).len() + s.deleted(d as usize).len()) as u32;
                insts.extend((0..n).filter_map(|j| live_item(s, owner, d, j, small.node)));
            }
            let boxes: Vec<Aabb> = insts.iter().map(|&i| s.face_box(s.face_of(i))).collect();
            let small_box = boxes.iter().fold(Aabb::EMPTY, |acc, b| acc.union(b));
            let tree = Bvh::build(&boxes, (0..insts.len() as u32).collect());
            SmallSide::Built(tree, insts, small_box)
        };
        // (box distance, the small side's delta or NONE for the built tree, big's delta)
        let mut order: Vec<(f64, u32, u32)> = Vec::new();
        for &d in mb {
            let bd = &self.delta_bounds[d as usize];
            match &side {
                SmallSide::Deltas => order.extend(
                    ms.iter()
                        .map(|&da| (self.delta_bounds[da as usize].dist2(bd), da, d)),
                ),
                SmallSide::Built(_, _, small_box) => order.push((small_box.dist2(bd), NONE, d)),
            }
        }
        order.retain(|x| x.0.is_finite());
        order.sort_unstable_by(|x, y| x.0.total_cmp(&y.0).then((x.1, x.2).cmp(&(y.1, y.2))));
        let mut best2 = f64::INFINITY;
        let mut wit = None;
        for (d2, da, d) in order {
            if d2 >= best2 {
                break;
            }
            if da != NONE {
                self.build(s, da);
            }
            self.build(s, d);
            let small_tree = match &side {
                SmallSide::Built(t, _, _) => t,
                SmallSide::Deltas => self.tree(da),
            };
            best2 = small_tree.min_dist2_pair(self.tree(d), best2, &mut |i, j, bound| {
                let x = match &side {
                    SmallSide::Deltas => live_item(s, owner, da, i, small.node),
                    SmallSide::Built(_, insts, _) => Some(insts[i as usize]),
                };
                let (Some(x), Some(y)) = (x, live_item(s, owner, d, j, big.node)) else {
                    return f64::INFINITY;
                };
                let d2 = s.face_dist2(s.face_of(x), s.face_of(y), bound);
                if d2 < bound {
                    wit = Some((x, y));
                }
                d2
            });
            if best2 == 0.0 {
                break;
            }
        }
        if best2.is_finite() {
            (best2.sqrt(), wit)
        } else {
            (0.0, None)
        }
    }
}
