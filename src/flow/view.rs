//! Queries for viewers (ALGORITHM.md §8–§9): what a level's step adds and deletes, the live mesh
//! after a step, and per-vertex highlight magnitudes.

use super::bvh::Bvh;
use super::geometry::{closest_on_triangle, Aabb};
use super::levels::Levels;
use super::session::{Session, NONE};
use glam::DVec3;

/// Replay positions of every instance in the finest order, for O(1) membership tests.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReplayIndex {
    /// Position of the adding delta in the finest order.
    pub pos_add: Vec<u32>,
    /// Position of the deleting delta, or `NONE`.
    pub pos_del: Vec<u32>,
}

impl ReplayIndex {
    /// Builds the index (O(instances)); [`IndexBuilder`] does it a slice at a time.
    pub fn new(session: &Session, levels: &Levels) -> ReplayIndex {
        let mut b = IndexBuilder::new(session, levels);
        loop {
            if let Some(index) = b.step(session, usize::MAX) {
                return index;
            }
        }
    }

    /// Instances live after replaying the first `prefix` deltas of the finest order.
    pub fn live_after(&self, prefix: u32) -> Vec<u32> {
        (0..self.pos_add.len() as u32)
            .filter(|&i| self.pos_add[i as usize] < prefix && self.pos_del[i as usize] >= prefix)
            .collect()
    }
}

/// A [`ReplayIndex`] built a slice at a time (the page builds it between frames: at the
/// paper's scale it is ten million instances).
#[derive(Clone, Debug)]
pub struct IndexBuilder {
    /// Each delta's position in the finest order.
    pos_of: Vec<u32>,
    index: ReplayIndex,
}

impl IndexBuilder {
    /// Starts the index of `session` in the finest order of `levels`.
    pub fn new(session: &Session, levels: &Levels) -> IndexBuilder {
        let mut pos_of = vec![0u32; levels.order().len()];
        for (p, &d) in levels.order().iter().enumerate() {
            pos_of[d as usize] = p as u32;
        }
        let n = session.num_instances();
        IndexBuilder {
            pos_of,
            index: ReplayIndex {
                pos_add: Vec::with_capacity(n),
                pos_del: Vec::with_capacity(n),
            },
        }
    }

    /// About `work` more instances placed (of the same `session`); the index once every
    /// one is.
    pub fn step(&mut self, session: &Session, work: usize) -> Option<ReplayIndex> {
        let n = session.num_instances();
        let from = self.index.pos_add.len();
        let to = n.min(from.saturating_add(work.max(1)));
        let pos_of = &self.pos_of;
        let at = |d: u32| pos_of.get(d as usize).copied().unwrap_or(NONE);
        for i in from as u32..to as u32 {
            self.index.pos_add.push(at(session.adder(i)));
            let d = session.deleter(i);
            self.index
                .pos_del
                .push(if d == NONE { NONE } else { at(d) });
        }
        (to == n).then(|| std::mem::take(&mut self.index))
    }
}

/// A summarized step's merged delta: instances it adds and deletes (cancelled pairs gone).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepDelta {
    /// Added instances.
    pub added: Vec<u32>,
    /// Deleted instances.
    pub deleted: Vec<u32>,
}

/// The merged delta of a tree node (a run of the finest order).
pub fn step_delta(session: &Session, levels: &Levels, index: &ReplayIndex, node: u32) -> StepDelta {
    let t = levels.node(node);
    span_delta(session, levels, index, t.lo, t.hi)
}

/// The merged delta of the run `[lo, hi)` of the finest order: what replaying it adds
/// to and deletes from the mesh live after the first `lo` deltas.
pub fn span_delta(
    session: &Session,
    levels: &Levels,
    index: &ReplayIndex,
    lo: u32,
    hi: u32,
) -> StepDelta {
    let mut out = StepDelta::default();
    for &d in &levels.order()[lo as usize..hi as usize] {
        for &i in session.added(d as usize) {
            let pd = index.pos_del[i as usize];
            if pd == NONE || pd >= hi {
                out.added.push(i);
            }
        }
        for &i in session.deleted(d as usize) {
            if index.pos_add[i as usize] < lo {
                out.deleted.push(i);
            }
        }
    }
    out
}

/// The run of the finest order a viewer shows as a step's change, `[lo, hi)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShownSpan {
    /// Replay position the "before" mesh is live after.
    pub lo: u32,
    /// Replay position the "after" mesh is live after.
    pub hi: u32,
    /// The step holds the initial mesh (delta 0) and more: it is shown as a change of
    /// the initial mesh, not as everything added to an empty scene.
    pub from_initial: bool,
}

/// What a viewer shows as the change of tree node `node`: its own run, except that a
/// step whose run starts with delta 0 (the initial mesh, held out of every cost) and
/// holds more is shown against the initial mesh. Without this, the whole session in one
/// step (level 1) would be "everything added to nothing", one flat colour.
pub fn shown_span(levels: &Levels, node: u32) -> ShownSpan {
    let t = levels.node(node);
    let from_initial = t.hi > t.lo + 1 && levels.order()[t.lo as usize] == 0;
    ShownSpan {
        lo: if from_initial { t.lo + 1 } else { t.lo },
        hi: t.hi,
        from_initial,
    }
}

/// Highlight of one added face corner (ALGORITHM.md §9).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mark {
    /// The step deleted nothing: the face is simply added (green).
    Added,
    /// Signed distance to the deleted surface (positive outside), in normalized units.
    Moved(f64),
}

/// The surface a step deleted, for exact nearest queries: its faces, their boxes and a
/// BVH over them.
struct DeletedSurface {
    faces: Vec<u32>,
    boxes: Vec<Aabb>,
    tree: Bvh,
}

impl DeletedSurface {
    fn new(session: &Session, delta: &StepDelta) -> DeletedSurface {
        let faces: Vec<u32> = delta.deleted.iter().map(|&i| session.face_of(i)).collect();
        let boxes: Vec<Aabb> = faces.iter().map(|&f| session.face_box(f)).collect();
        let tree = Bvh::build(&boxes, (0..faces.len() as u32).collect());
        DeletedSurface { faces, boxes, tree }
    }

    fn dist2(&self, session: &Session, p: DVec3, k: usize) -> f64 {
        session.point_face_dist2(self.faces[k], p)
    }

    /// The squared distance from `p` to the surface, and the face nearest (its index in
    /// `faces`; among faces at the same distance, the first the tree's walk meets).
    ///
    /// `near` is a face likely to be close (the one nearest to the point queried before,
    /// a neighbour): the walk starts with a bound just above its distance, so that it
    /// skips what cannot be nearer, and still finds the same face as a walk without a
    /// bound. The walk's order depends on the boxes alone; a subtree holding a face at
    /// the least distance `d*` is never skipped before a face at `d*` is found, since
    /// the bound stays above `d*` until then (it starts above the start face's distance,
    /// which is ≥ `d*`). So the first face at `d*` in that order is found either way.
    fn nearest(&self, session: &Session, p: DVec3, near: Option<usize>) -> (f64, Option<usize>) {
        let start = near.map_or(f64::INFINITY, |k| self.dist2(session, p, k).next_up());
        // A face whose box is farther than the best so far cannot be taken: its exact
        // distance is skipped. Farther by a margin: the box's distance is a lower bound
        // of the face's, but both are rounded, and where the face is flat along an axis
        // the box's can come out a few ulps above the face's own. The margin (relative
        // 1e-9, absolute 1e-20, coordinates being in [0, 1]) is far above those errors.
        let (d2, hit) = self.tree.nearest_point(p, start, &mut |k, best2| {
            if self.boxes[k as usize].dist2_point(p) > best2 * (1.0 + 1e-9) + 1e-20 {
                return f64::INFINITY;
            }
            self.dist2(session, p, k as usize)
        });
        (d2, hit.map(|k| k as usize))
    }
}

/// Per-corner marks for the added faces of a step, in `delta.added` order, corners in key
/// order. Exact nearest distances through a BVH over the deleted faces.
pub fn highlight(session: &Session, delta: &StepDelta) -> Vec<Vec<Mark>> {
    if delta.deleted.is_empty() {
        return delta
            .added
            .iter()
            .map(|&i| vec![Mark::Added; session.face_vertices(session.face_of(i)).len()])
            .collect();
    }
    let surface = DeletedSurface::new(session, delta);
    let faces = &surface.faces;
    let normals: Vec<DVec3> = faces.iter().map(|&f| newell_normal(session, f)).collect();
    // A vertex of a deleted face lies on the deleted surface: distance exactly 0. Every
    // other vertex is queried once, however many added faces share it.
    let mut on_surface: rustc_hash::FxHashSet<u32> = rustc_hash::FxHashSet::default();
    for &f in faces {
        on_surface.extend(session.face_vertices(f).iter().copied());
    }
    let mut memo: rustc_hash::FxHashMap<u32, f64> = rustc_hash::FxHashMap::default();
    // The face nearest to the corner queried last: added faces come in runs of
    // neighbours, so it bounds the next corner's search closely.
    let mut near = None;
    delta
        .added
        .iter()
        .map(|&i| {
            session
                .face_vertices(session.face_of(i))
                .iter()
                .map(|&v| {
                    if on_surface.contains(&v) {
                        return Mark::Moved(0.0);
                    }
                    if let Some(&d) = memo.get(&v) {
                        return Mark::Moved(d);
                    }
                    let p = session.position(v);
                    let (d2, hit) = surface.nearest(session, p, near);
                    near = hit.or(near);
                    let d = d2.sqrt();
                    let sign = match hit {
                        Some(k) => {
                            let f = faces[k];
                            let v0 = session.position(session.face_vertices(f)[0]);
                            if normals[k].dot(p - v0) < 0.0 {
                                -1.0
                            } else {
                                1.0
                            }
                        }
                        None => 1.0,
                    };
                    memo.insert(v, sign * d);
                    Mark::Moved(sign * d)
                })
                .collect()
        })
        .collect()
}

/// Where each corner of a step's added faces starts when the step is played as a warp
/// (the viewer's interpolation), in `delta.added` order, corners in key order: the
/// nearest point of the surface the step deleted; when it deleted nothing, the mean of
/// the added corners (the new part grows out of its middle).
pub fn warp_starts(session: &Session, delta: &StepDelta) -> Vec<Vec<DVec3>> {
    let corners = |i: u32| session.face_vertices(session.face_of(i));
    if delta.deleted.is_empty() {
        let all: Vec<DVec3> = delta
            .added
            .iter()
            .flat_map(|&i| corners(i).iter().map(|&v| session.position(v)))
            .collect();
        let mid = all.iter().copied().sum::<DVec3>() / all.len().max(1) as f64;
        return delta
            .added
            .iter()
            .map(|&i| vec![mid; corners(i).len()])
            .collect();
    }
    let surface = DeletedSurface::new(session, delta);
    let mut memo: rustc_hash::FxHashMap<u32, DVec3> = rustc_hash::FxHashMap::default();
    let mut near = None;
    delta
        .added
        .iter()
        .map(|&i| {
            corners(i)
                .iter()
                .map(|&v| {
                    *memo.entry(v).or_insert_with(|| {
                        let p = session.position(v);
                        let (_, hit) = surface.nearest(session, p, near);
                        near = hit.or(near);
                        hit.map_or(p, |k| nearest_on_face(session, surface.faces[k], p))
                    })
                })
                .collect()
        })
        .collect()
}

/// The point of face `f` nearest to `p`.
pub fn nearest_on_face(session: &Session, f: u32, p: DVec3) -> DVec3 {
    session
        .face_triangles(f)
        .map(|t| closest_on_triangle(p, &t))
        .min_by(|a, b| {
            (*a - p)
                .length_squared()
                .total_cmp(&(*b - p).length_squared())
        })
        .unwrap_or(p)
}

/// [`warp_starts`] by a scan of every deleted face for every corner: its slow twin.
pub fn warp_starts_brute(session: &Session, delta: &StepDelta) -> Vec<Vec<DVec3>> {
    if delta.deleted.is_empty() {
        return warp_starts(session, delta);
    }
    delta
        .added
        .iter()
        .map(|&i| {
            session
                .face_vertices(session.face_of(i))
                .iter()
                .map(|&v| {
                    let p = session.position(v);
                    delta
                        .deleted
                        .iter()
                        .map(|&j| nearest_on_face(session, session.face_of(j), p))
                        .min_by(|a, b| {
                            (*a - p)
                                .length_squared()
                                .total_cmp(&(*b - p).length_squared())
                        })
                        .unwrap_or(p)
                })
                .collect()
        })
        .collect()
}

/// The (unnormalized) Newell normal of a face.
pub fn newell_normal(session: &Session, f: u32) -> DVec3 {
    let v = session.face_vertices(f);
    let mut n = DVec3::ZERO;
    for k in 0..v.len() {
        let a = session.position(v[k]);
        let b = session.position(v[(k + 1) % v.len()]);
        n += a.cross(b);
    }
    n
}

/// The weight of an original delta's annotation (paper §4, "Filtering annotations"): its
/// Eq. 4 term, `Sx` of the delta alone (|added area − deleted area| / the larger of the
/// two, ALGORITHM.md §6), computed with the exact area sums.
pub fn annotation_weight(session: &Session, d: usize) -> f64 {
    use super::area::{size_balance, AreaSum};
    let sum = |inst: &[u32]| {
        inst.iter().fold(AreaSum::ZERO, |a, &i| {
            a + AreaSum::from_f64(session.face_area(session.face_of(i)))
        })
    };
    size_balance(sum(session.added(d)), sum(session.deleted(d)))
}

/// Which of `deltas` keep their strokes when only the fraction `keep` (0..=1) of them is
/// shown: the deltas with strokes ordered by [`annotation_weight`], largest first (ties:
/// the earlier delta), and the first `round(keep × count)` of them kept. Ascending.
pub fn kept_annotations(session: &Session, deltas: &[u32], keep: f64) -> Vec<u32> {
    let mut with: Vec<(f64, u32)> = deltas
        .iter()
        .copied()
        .filter(|&d| {
            session
                .annotation(d as usize)
                .is_some_and(|a| !a.strokes.is_empty())
        })
        .map(|d| (annotation_weight(session, d as usize), d))
        .collect();
    with.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let n = (keep.clamp(0.0, 1.0) * with.len() as f64).round() as usize;
    let mut out: Vec<u32> = with.into_iter().take(n).map(|(_, d)| d).collect();
    out.sort_unstable();
    out
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::flow::SessionBuilder;
    use crate::synth::{Generator, Rng, SynthConfig};

    /// The session a generator makes (also for other modules' tests).
    pub(crate) fn session(cfg: SynthConfig) -> Session {
        let mut b = SessionBuilder::new();
        for (name, mesh, _) in Generator::new(cfg) {
            b.push(&name, &mesh, None).expect("a snapshot");
        }
        b.finish().expect("a session")
    }

    /// The walk finds the least distance of all (brute force), and the bounded walk the
    /// same distance and the same face as the walk without a bound, whatever face it
    /// starts from: sculpted grids (many corners equidistant from
    /// two or more faces) and mixed sessions, corners of added faces and deleted ones.
    #[test]
    fn a_start_face_changes_nothing_found() {
        let mut checked = 0;
        let mut ties = 0;
        for seed in 0..12u64 {
            let cfg = if seed < 4 {
                SynthConfig::sculpt(seed, 12, 12, 30)
            } else {
                SynthConfig::mixed(seed - 3, 8, 24)
            };
            let s = session(cfg);
            let mut rng = Rng::new(seed);
            let n = s.num_deltas();
            for _ in 0..10 {
                let lo = 1 + rng.below(n - 1);
                // Short runs and long ones (half the session and more).
                let long = rng.below(2) == 0;
                let hi = (lo + 1 + rng.below(if long { n } else { 4 })).min(n);
                let delta = StepDelta {
                    added: (lo..hi).flat_map(|d| s.added(d).to_vec()).collect(),
                    deleted: (lo..hi).flat_map(|d| s.deleted(d).to_vec()).collect(),
                };
                if delta.deleted.is_empty() {
                    continue;
                }
                let surface = DeletedSurface::new(&s, &delta);
                let m = surface.faces.len();
                let corners = delta.added.iter().chain(&delta.deleted);
                let mut last = None;
                for &i in corners {
                    for &v in s.face_vertices(s.face_of(i)) {
                        let p = s.position(v);
                        let free = surface.nearest(&s, p, None);
                        let k = free.1.expect("a nearest face");
                        let all: Vec<f64> = (0..m).map(|j| surface.dist2(&s, p, j)).collect();
                        let least = all.iter().copied().fold(f64::INFINITY, f64::min);
                        assert_eq!((free.0, all[k]), (least, least), "seed {seed}");
                        ties += usize::from(all.iter().filter(|&&d| d == least).count() > 1);
                        for near in [last, Some(rng.below(m)), Some(k), Some(m - 1)] {
                            assert_eq!(surface.nearest(&s, p, near), free, "seed {seed}");
                            checked += 1;
                        }
                        last = Some(k);
                    }
                }
            }
        }
        assert!(
            checked > 200_000 && ties > 20_000,
            "{checked} walks, {ties} ties"
        );
    }
}
