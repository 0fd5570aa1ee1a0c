//! A bounding-volume hierarchy over items with f64 boxes, for exact nearest-distance
//! queries (face–face for D_x, point–face for highlights). Median split on the longest
//! axis; leaves hold up to [`LEAF_SIZE`] items. Queries are branch-and-bound with a
//! caller-supplied exact item distance, so the result equals brute force (tested).
//!
//! A node keeps its box in f32, rounded outwards (32 bytes a node, not 56): it holds the
//! f64 box, so every bound it gives is still a bound and results do not change.

use super::geometry::Aabb;
use glam::DVec3;

/// Most items in one leaf.
pub const LEAF_SIZE: usize = 4;

#[derive(Clone, Debug)]
struct Node {
    lo: [f32; 3],
    hi: [f32; 3],
    /// Leaf: first item in `items`. Internal: index of the right child (left is next).
    start: u32,
    /// Leaf: item count (> 0). Internal: 0.
    count: u32,
}

/// `x` rounded down to an f32.
fn down(x: f64) -> f32 {
    let f = x as f32;
    if f as f64 > x {
        f.next_down()
    } else {
        f
    }
}

/// `x` rounded up to an f32.
fn up(x: f64) -> f32 {
    let f = x as f32;
    if (f as f64) < x {
        f.next_up()
    } else {
        f
    }
}

impl Node {
    fn new(bb: Aabb, start: u32, count: u32) -> Node {
        Node {
            lo: bb.min.to_array().map(down),
            hi: bb.max.to_array().map(up),
            start,
            count,
        }
    }

    /// The node's box (holding the f64 box it was made from).
    #[inline(always)]
    fn bb(&self) -> Aabb {
        Aabb {
            min: DVec3::new(self.lo[0] as f64, self.lo[1] as f64, self.lo[2] as f64),
            max: DVec3::new(self.hi[0] as f64, self.hi[1] as f64, self.hi[2] as f64),
        }
    }
}

/// A static BVH over items `0..n` (the caller keeps the items; the tree keeps ids).
#[derive(Clone, Debug, Default)]
pub struct Bvh {
    nodes: Vec<Node>,
    items: Vec<u32>,
}

impl Bvh {
    /// Builds the tree over `boxes[i]` for the item ids `ids` (O(n log n)): the items are
    /// sorted once along a Morton curve through their centres, and each node splits its
    /// run of that order in half; a node's box is the union of its children's.
    pub fn build(boxes: &[Aabb], ids: Vec<u32>) -> Bvh {
        let mut cb = Aabb::EMPTY;
        for &i in &ids {
            cb.grow(boxes[i as usize].center());
        }
        let scale = (cb.max - cb.min).max(DVec3::splat(1e-300));
        let mut keyed: Vec<(u64, u32)> = ids
            .iter()
            .map(|&i| {
                let c = (boxes[i as usize].center() - cb.min) / scale;
                (morton(c), i)
            })
            .collect();
        keyed.sort_unstable();
        let mut bvh = Bvh {
            nodes: Vec::with_capacity(2 * ids.len() / LEAF_SIZE + 1),
            items: keyed.into_iter().map(|(_, i)| i).collect(),
        };
        if !bvh.items.is_empty() {
            let n = bvh.items.len();
            bvh.build_rec(boxes, 0, n);
        }
        bvh
    }

    fn build_rec(&mut self, boxes: &[Aabb], lo: usize, hi: usize) -> usize {
        let me = self.nodes.len();
        if hi - lo <= LEAF_SIZE {
            let mut bb = Aabb::EMPTY;
            for &i in &self.items[lo..hi] {
                bb = bb.union(&boxes[i as usize]);
            }
            self.nodes.push(Node::new(bb, lo as u32, (hi - lo) as u32));
            return me;
        }
        self.nodes.push(Node::new(Aabb::EMPTY, 0, 0));
        let mid = (lo + hi) / 2;
        let left = self.build_rec(boxes, lo, mid);
        let right = self.build_rec(boxes, mid, hi);
        let bb = self.nodes[left].bb().union(&self.nodes[right].bb());
        self.nodes[me] = Node::new(bb, right as u32, 0);
        me
    }

    /// True when the tree holds no item.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// The box of everything in the tree.
    pub fn bounds(&self) -> Aabb {
        self.nodes.first().map_or(Aabb::EMPTY, |n| n.bb())
    }

    /// Bytes held by the tree.
    pub fn heap_bytes(&self) -> usize {
        self.nodes.capacity() * std::mem::size_of::<Node>() + self.items.capacity() * 4
    }

    /// Smallest squared distance between an item of `self` and an item of `other`, below
    /// `best2`. `dist2(a, b, bound)` returns the exact squared distance of two items (or
    /// +inf for an item that must be skipped). Stops at 0.
    pub fn min_dist2_pair(
        &self,
        other: &Bvh,
        mut best2: f64,
        dist2: &mut impl FnMut(u32, u32, f64) -> f64,
    ) -> f64 {
        if self.is_empty() || other.is_empty() {
            return best2;
        }
        let mut stack: Vec<(u32, u32)> = vec![(0, 0)];
        while let Some((a, b)) = stack.pop() {
            let na = &self.nodes[a as usize];
            let nb = &other.nodes[b as usize];
            if na.bb().dist2(&nb.bb()) >= best2 {
                continue;
            }
            match (na.count > 0, nb.count > 0) {
                (true, true) => {
                    for &ia in &self.items[na.start as usize..(na.start + na.count) as usize] {
                        for &ib in &other.items[nb.start as usize..(nb.start + nb.count) as usize] {
                            let d = dist2(ia, ib, best2);
                            if d < best2 {
                                best2 = d;
                                if best2 == 0.0 {
                                    return 0.0;
                                }
                            }
                        }
                    }
                }
                (false, true) => push_sorted(
                    &mut stack,
                    [(a + 1, b), (na.start, b)],
                    [
                        self.nodes[a as usize + 1].bb().dist2(&nb.bb()),
                        self.nodes[na.start as usize].bb().dist2(&nb.bb()),
                    ],
                ),
                (true, false) => push_sorted(
                    &mut stack,
                    [(a, b + 1), (a, nb.start)],
                    [
                        na.bb().dist2(&other.nodes[b as usize + 1].bb()),
                        na.bb().dist2(&other.nodes[nb.start as usize].bb()),
                    ],
                ),
                (false, false) => {
                    let va = na.bb().max - na.bb().min;
                    let vb = nb.bb().max - nb.bb().min;
                    if va.length_squared() >= vb.length_squared() {
                        push_sorted(
                            &mut stack,
                            [(a + 1, b), (na.start, b)],
                            [
                                self.nodes[a as usize + 1].bb().dist2(&nb.bb()),
                                self.nodes[na.start as usize].bb().dist2(&nb.bb()),
                            ],
                        );
                    } else {
                        push_sorted(
                            &mut stack,
                            [(a, b + 1), (a, nb.start)],
                            [
                                na.bb().dist2(&other.nodes[b as usize + 1].bb()),
                                na.bb().dist2(&other.nodes[nb.start as usize].bb()),
                            ],
                        );
                    }
                }
            }
        }
        best2
    }

    /// Smallest squared distance from `p` to an item, below `best2`, and that item.
    pub fn nearest_point(
        &self,
        p: DVec3,
        mut best2: f64,
        dist2: &mut impl FnMut(u32, f64) -> f64,
    ) -> (f64, Option<u32>) {
        let mut hit = None;
        if self.is_empty() {
            return (best2, None);
        }
        // Each node with its box's distance, computed once when its parent is opened.
        let mut stack: Vec<(u32, f64)> = Vec::with_capacity(64);
        stack.push((0, self.nodes[0].bb().dist2_point(p)));
        while let Some((a, da)) = stack.pop() {
            if da >= best2 {
                continue;
            }
            let na = &self.nodes[a as usize];
            if na.count > 0 {
                for &i in &self.items[na.start as usize..(na.start + na.count) as usize] {
                    let d = dist2(i, best2);
                    if d < best2 {
                        best2 = d;
                        hit = Some(i);
                    }
                }
            } else {
                let l = a + 1;
                let r = na.start;
                let dl = self.nodes[l as usize].bb().dist2_point(p);
                let dr = self.nodes[r as usize].bb().dist2_point(p);
                if dl <= dr {
                    stack.push((r, dr));
                    stack.push((l, dl));
                } else {
                    stack.push((l, dl));
                    stack.push((r, dr));
                }
            }
        }
        (best2, hit)
    }
}

impl Bvh {
    /// The nearest item the ray `o + t·d` hits, and where (`t`): `hit(i, t_max)` is the
    /// exact `t` at which the ray crosses item `i` (or `None`: it misses, or the item is
    /// to be skipped).
    pub fn ray_nearest(
        &self,
        o: DVec3,
        d: DVec3,
        hit: &mut impl FnMut(u32, f64) -> Option<f64>,
    ) -> Option<(u32, f64)> {
        if self.is_empty() {
            return None;
        }
        let inv = DVec3::ONE / d;
        let mut best: Option<(u32, f64)> = None;
        let mut stack: Vec<(u32, f64)> = Vec::new();
        if let Some(t) = self.nodes[0].bb().ray_enter(o, inv, f64::INFINITY) {
            stack.push((0, t));
        }
        while let Some((a, enter)) = stack.pop() {
            let t_max = best.map_or(f64::INFINITY, |b| b.1);
            if enter > t_max {
                continue;
            }
            let na = &self.nodes[a as usize];
            if na.count > 0 {
                for &i in &self.items[na.start as usize..(na.start + na.count) as usize] {
                    if let Some(t) = hit(i, best.map_or(f64::INFINITY, |b| b.1)) {
                        // Ties go to the smaller id, as a brute-force scan in id order.
                        if best.is_none_or(|(bi, bt)| t < bt || (t == bt && i < bi)) {
                            best = Some((i, t));
                        }
                    }
                }
            } else {
                let (l, r) = (a + 1, na.start);
                let tl = self.nodes[l as usize].bb().ray_enter(o, inv, t_max);
                let tr = self.nodes[r as usize].bb().ray_enter(o, inv, t_max);
                // The nearer child is popped first.
                match (tl, tr) {
                    (Some(x), Some(y)) if x <= y => stack.extend([(r, y), (l, x)]),
                    (Some(x), Some(y)) => stack.extend([(l, x), (r, y)]),
                    (Some(x), None) => stack.push((l, x)),
                    (None, Some(y)) => stack.push((r, y)),
                    (None, None) => {}
                }
            }
        }
        best
    }

    /// Calls `visit` for every item whose box is within `r2` (squared) of `p`.
    pub fn near_point(&self, p: DVec3, r2: f64, visit: &mut impl FnMut(u32)) {
        if self.is_empty() {
            return;
        }
        let mut stack: Vec<u32> = vec![0];
        while let Some(a) = stack.pop() {
            let na = &self.nodes[a as usize];
            if na.bb().dist2_point(p) > r2 {
                continue;
            }
            if na.count > 0 {
                for &i in &self.items[na.start as usize..(na.start + na.count) as usize] {
                    visit(i);
                }
            } else {
                stack.extend([a + 1, na.start]);
            }
        }
    }
}

/// The Morton code of a point of the unit cube: 21 bits a coordinate, interleaved.
fn morton(p: DVec3) -> u64 {
    let q = |v: f64| ((v.clamp(0.0, 1.0) * ((1u64 << 21) - 1) as f64) as u64) & 0x1f_ffff;
    let spread = |mut x: u64| {
        x = (x | x << 32) & 0x1f00000000ffff;
        x = (x | x << 16) & 0x1f0000ff0000ff;
        x = (x | x << 8) & 0x100f00f00f00f00f;
        x = (x | x << 4) & 0x10c30c30c30c30c3;
        (x | x << 2) & 0x1249249249249249
    };
    spread(q(p.x)) | spread(q(p.y)) << 1 | spread(q(p.z)) << 2
}

/// Pushes two pairs so that the nearer is popped first.
fn push_sorted(stack: &mut Vec<(u32, u32)>, pairs: [(u32, u32); 2], d: [f64; 2]) {
    if d[0] <= d[1] {
        stack.push(pairs[1]);
        stack.push(pairs[0]);
    } else {
        stack.push(pairs[0]);
        stack.push(pairs[1]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Rng(u64);
    impl Rng {
        fn f(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn pair_and_point_queries_match_brute_force() {
        for seed in 0..40u64 {
            let mut r = Rng(seed + 1);
            let pts = |r: &mut Rng, n: usize, off: f64| -> Vec<DVec3> {
                (0..n)
                    .map(|_| DVec3::new(r.f() + off, r.f(), r.f()))
                    .collect()
            };
            let na = 1 + (seed as usize * 7) % 60;
            let nb = 1 + (seed as usize * 13) % 50;
            let a = pts(&mut r, na, 0.0);
            let b = pts(&mut r, nb, 0.3);
            let boxes_a: Vec<Aabb> = a.iter().map(|&p| Aabb { min: p, max: p }).collect();
            let boxes_b: Vec<Aabb> = b.iter().map(|&p| Aabb { min: p, max: p }).collect();
            let ta = Bvh::build(&boxes_a, (0..na as u32).collect());
            let tb = Bvh::build(&boxes_b, (0..nb as u32).collect());
            let fast = ta.min_dist2_pair(&tb, f64::INFINITY, &mut |i, j, _| {
                (a[i as usize] - b[j as usize]).length_squared()
            });
            let mut slow = f64::INFINITY;
            for p in &a {
                for q in &b {
                    slow = slow.min((*p - *q).length_squared());
                }
            }
            assert_eq!(fast, slow, "seed {seed}");
            let q = DVec3::new(r.f(), r.f(), r.f());
            let (d, _) = ta.nearest_point(q, f64::INFINITY, &mut |i, _| {
                (a[i as usize] - q).length_squared()
            });
            let s = a
                .iter()
                .map(|p| (*p - q).length_squared())
                .fold(f64::INFINITY, f64::min);
            assert_eq!(d, s);
        }
    }
}
