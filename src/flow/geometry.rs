//! Exact geometry in normalized f64 space (ALGORITHM.md §4): polygon vector areas and exact
//! minimum distances between triangles.
//!
//! Triangle–triangle distance: 0 when an edge of either triangle crosses the other,
//! otherwise the minimum of the 6 vertex–triangle and 9 edge–edge distances (the minimum
//! of two disjoint triangles is always attained by one of those pairs).

use glam::DVec3;

/// The smaller of two numbers, neither NaN. Two compares: `f64::min` (and glam's, which
/// uses it) is a call to libm's `fmin` on wasm32, whose NaN rule no wasm instruction has,
/// and these run in the innermost loops of every distance search.
#[inline(always)]
pub fn min(a: f64, b: f64) -> f64 {
    if b < a {
        b
    } else {
        a
    }
}

/// The larger of two numbers, neither NaN (see [`min`]).
#[inline(always)]
pub fn max(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}

#[cfg(not(target_arch = "wasm32"))]
#[inline(always)]
fn vmin(a: DVec3, b: DVec3) -> DVec3 {
    DVec3::new(min(a.x, b.x), min(a.y, b.y), min(a.z, b.z))
}

#[cfg(not(target_arch = "wasm32"))]
#[inline(always)]
fn vmax(a: DVec3, b: DVec3) -> DVec3 {
    DVec3::new(max(a.x, b.x), max(a.y, b.y), max(a.z, b.z))
}

// On wasm32 the three compares of a box's corner are two SIMD instructions. V8 makes a
// scalar f64 `select` a branch on x64, and a box's compares go either way at random;
// `f64x2.pmin`/`pmax` are exactly [`min`]/[`max`] (`b < a ? b : a`, `a < b ? b : a`)
// lane by lane, without one.
#[cfg(target_arch = "wasm32")]
#[inline(always)]
fn lanewise(
    a: DVec3,
    b: DVec3,
    op: impl Fn(core::arch::wasm32::v128, core::arch::wasm32::v128) -> core::arch::wasm32::v128,
) -> DVec3 {
    use core::arch::wasm32::{f64x2, f64x2_extract_lane};
    let xy = op(f64x2(a.x, a.y), f64x2(b.x, b.y));
    let z = op(f64x2(a.z, a.z), f64x2(b.z, b.z));
    DVec3::new(
        f64x2_extract_lane::<0>(xy),
        f64x2_extract_lane::<1>(xy),
        f64x2_extract_lane::<0>(z),
    )
}

#[cfg(target_arch = "wasm32")]
#[inline(always)]
fn vmin(a: DVec3, b: DVec3) -> DVec3 {
    lanewise(a, b, |x, y| core::arch::wasm32::f64x2_pmin(x, y))
}

#[cfg(target_arch = "wasm32")]
#[inline(always)]
fn vmax(a: DVec3, b: DVec3) -> DVec3 {
    lanewise(a, b, |x, y| core::arch::wasm32::f64x2_pmax(x, y))
}

/// An axis-aligned box in f64.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Smallest corner.
    pub min: DVec3,
    /// Largest corner.
    pub max: DVec3,
}

impl Default for Aabb {
    fn default() -> Self {
        Aabb::EMPTY
    }
}

impl Aabb {
    /// The empty box (inverted), the identity of [`Aabb::union`].
    pub const EMPTY: Aabb = Aabb {
        min: DVec3::splat(f64::INFINITY),
        max: DVec3::splat(f64::NEG_INFINITY),
    };

    /// The box of a set of points.
    pub fn from_points(points: impl IntoIterator<Item = DVec3>) -> Aabb {
        let mut b = Aabb::EMPTY;
        for p in points {
            b.grow(p);
        }
        b
    }

    /// True when the box holds no point.
    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x
    }

    /// Extends the box to hold `p`.
    pub fn grow(&mut self, p: DVec3) {
        self.min = vmin(self.min, p);
        self.max = vmax(self.max, p);
    }

    /// The smallest box holding both.
    pub fn union(&self, o: &Aabb) -> Aabb {
        Aabb {
            min: vmin(self.min, o.min),
            max: vmax(self.max, o.max),
        }
    }

    /// Squared distance between two boxes (0 when they overlap; +inf when either is empty).
    pub fn dist2(&self, o: &Aabb) -> f64 {
        if self.is_empty() || o.is_empty() {
            return f64::INFINITY;
        }
        let gap = vmax(vmax(o.min - self.max, self.min - o.max), DVec3::ZERO);
        gap.length_squared()
    }

    /// Squared distance from a point to the box.
    pub fn dist2_point(&self, p: DVec3) -> f64 {
        if self.is_empty() {
            return f64::INFINITY;
        }
        let gap = vmax(vmax(self.min - p, p - self.max), DVec3::ZERO);
        gap.length_squared()
    }

    /// Centre of the box.
    pub fn center(&self) -> DVec3 {
        (self.min + self.max) * 0.5
    }

    /// Where the ray `o + t·d` (`inv_d` = 1/d per axis) enters the box, as the smallest
    /// `t ≥ 0` inside it, or `None` when it misses or enters beyond `t_max`.
    pub fn ray_enter(&self, o: DVec3, inv_d: DVec3, t_max: f64) -> Option<f64> {
        if self.is_empty() {
            return None;
        }
        let (mut t0, mut t1) = (0.0f64, t_max);
        for k in 0..3 {
            let (a, b) = (
                (self.min[k] - o[k]) * inv_d[k],
                (self.max[k] - o[k]) * inv_d[k],
            );
            // An axis the ray is parallel to gives NaN (0 · inf) when the origin lies on
            // a face's plane: treat it as inside on that axis.
            let (lo, hi) = if a.is_nan() || b.is_nan() {
                (f64::NEG_INFINITY, f64::INFINITY)
            } else {
                (a.min(b), a.max(b))
            };
            t0 = t0.max(lo);
            t1 = t1.min(hi);
            if t0 > t1 {
                return None;
            }
        }
        Some(t0)
    }
}

/// Where the ray `o + t·d` crosses triangle `t` (either side), as `t ≥ 0`, or `None`
/// (Möller–Trumbore in f64; a ray in the triangle's plane misses).
pub fn ray_triangle(o: DVec3, d: DVec3, tri: &Tri) -> Option<f64> {
    let (e1, e2) = (tri[1] - tri[0], tri[2] - tri[0]);
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-300 {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - tri[0];
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = d.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t >= 0.0).then_some(t)
}

/// Vector area of a polygon: `0.5 * |Σ v_k × v_{k+1}|` (ALGORITHM.md §4).
pub fn polygon_area(points: &[DVec3]) -> f64 {
    let mut s = DVec3::ZERO;
    for k in 0..points.len() {
        let a = points[k];
        let b = points[(k + 1) % points.len()];
        s += a.cross(b);
    }
    0.5 * s.length()
}

/// A triangle as three points.
pub type Tri = [DVec3; 3];

/// Squared distance from `p` to the segment `a`–`b` (a point segment when `a == b`).
pub fn point_segment_dist2(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    let ab = b - a;
    let l2 = ab.length_squared();
    let t = if l2 > 0.0 {
        ((p - a).dot(ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * t - p).length_squared()
}

/// The point of the segment `a`–`b` nearest to `p`.
pub fn closest_on_segment(p: DVec3, a: DVec3, b: DVec3) -> DVec3 {
    let ab = b - a;
    let l2 = ab.length_squared();
    if l2 > 0.0 {
        a + ab * ((p - a).dot(ab) / l2).clamp(0.0, 1.0)
    } else {
        a
    }
}

/// The point of triangle `t` nearest to `p`: its projection on the plane when that falls
/// inside, else the nearest point of its edges (where interpolation starts a corner; the
/// exact distances of the costs use [`point_triangle_dist2`]).
pub fn closest_on_triangle(p: DVec3, t: &Tri) -> DVec3 {
    let [a, b, c] = *t;
    let n = (b - a).cross(c - a);
    let n2 = n.length_squared();
    if n2 > 0.0 && n2.is_finite() {
        let q = p - n * (n.dot(p - a) / n2);
        // Inside when q is on the inner side of every edge.
        let inside = [(a, b), (b, c), (c, a)]
            .iter()
            .all(|&(u, v)| (v - u).cross(q - u).dot(n) >= 0.0);
        if inside {
            return q;
        }
    }
    [
        closest_on_segment(p, a, b),
        closest_on_segment(p, b, c),
        closest_on_segment(p, c, a),
    ]
    .into_iter()
    .min_by(|x, y| {
        (*x - p)
            .length_squared()
            .total_cmp(&(*y - p).length_squared())
    })
    .unwrap_or(a)
}

/// Squared distance from `p` to triangle `t` (degenerate triangles fall back to their edges).
pub fn point_triangle_dist2(p: DVec3, t: &Tri) -> f64 {
    let [a, b, c] = *t;
    let ab = b - a;
    let ac = c - a;
    let n = ab.cross(ac);
    if n.length_squared() == 0.0 {
        return min(
            min(point_segment_dist2(p, a, b), point_segment_dist2(p, b, c)),
            point_segment_dist2(p, c, a),
        );
    }
    // Ericson, Real-Time Collision Detection, 5.1.5 (Voronoi regions).
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return ap.length_squared();
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return bp.length_squared();
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (a + ab * v - p).length_squared();
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return cp.length_squared();
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (a + ac * w - p).length_squared();
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + (c - b) * w - p).length_squared();
    }
    let denom = va + vb + vc;
    if denom == 0.0 || !denom.is_finite() {
        return min(
            min(point_segment_dist2(p, a, b), point_segment_dist2(p, b, c)),
            point_segment_dist2(p, c, a),
        );
    }
    // Interior: distance to the plane.
    let d = n.dot(ap);
    d * d / n.length_squared()
}

/// Squared distance between segments `p1`–`q1` and `p2`–`q2` (Ericson 5.1.9).
pub fn segment_segment_dist2(p1: DVec3, q1: DVec3, p2: DVec3, q2: DVec3) -> f64 {
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.length_squared();
    let e = d2.length_squared();
    let f = d2.dot(r);
    let (s, t);
    if a == 0.0 && e == 0.0 {
        return r.length_squared();
    }
    if a == 0.0 {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(r);
        if e == 0.0 {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            let mut s0 = if denom > 0.0 {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    let c1 = p1 + d1 * s;
    let c2 = p2 + d2 * t;
    let d = (c1 - c2).length_squared();
    // The clamped closed form can miss the true minimum by rounding on near-parallel
    // segments; the endpoint distances bound it from above and are always valid.
    min(
        min(
            min(d, point_segment_dist2(p1, p2, q2)),
            point_segment_dist2(q1, p2, q2),
        ),
        min(
            point_segment_dist2(p2, p1, q1),
            point_segment_dist2(q2, p1, q1),
        ),
    )
}

/// True when segment `p`–`q` crosses triangle `t` transversally (coplanar contact is
/// left to the distance terms, which are 0 there).
pub fn segment_crosses_triangle(p: DVec3, q: DVec3, t: &Tri) -> bool {
    let [a, b, c] = *t;
    let n = (b - a).cross(c - a);
    if n.length_squared() == 0.0 {
        return false;
    }
    let dp = n.dot(p - a);
    let dq = n.dot(q - a);
    if (dp > 0.0 && dq > 0.0) || (dp < 0.0 && dq < 0.0) || (dp == 0.0 && dq == 0.0) {
        return false;
    }
    let pq = q - p;
    let pa = a - p;
    let pb = b - p;
    let pc = c - p;
    let u = pq.dot(pc.cross(pb));
    let v = pq.dot(pa.cross(pc));
    let w = pq.dot(pb.cross(pa));
    (u >= 0.0 && v >= 0.0 && w >= 0.0) || (u <= 0.0 && v <= 0.0 && w <= 0.0)
}

/// Squared exact minimum distance between two triangles (0 when they touch or intersect).
pub fn triangle_triangle_dist2(s: &Tri, t: &Tri) -> f64 {
    for k in 0..3 {
        let (p, q) = (s[k], s[(k + 1) % 3]);
        if segment_crosses_triangle(p, q, t) {
            return 0.0;
        }
        let (p, q) = (t[k], t[(k + 1) % 3]);
        if segment_crosses_triangle(p, q, s) {
            return 0.0;
        }
    }
    let mut best = f64::INFINITY;
    for k in 0..3 {
        best = min(best, point_triangle_dist2(s[k], t));
        best = min(best, point_triangle_dist2(t[k], s));
    }
    for i in 0..3 {
        for j in 0..3 {
            best = min(
                best,
                segment_segment_dist2(s[i], s[(i + 1) % 3], t[j], t[(j + 1) % 3]),
            );
        }
    }
    best
}

/// Fan triangulation of a polygon from its first vertex (ALGORITHM.md §4), as index triples into
/// the polygon.
pub fn fan(len: usize) -> impl Iterator<Item = [usize; 3]> {
    (1..len.saturating_sub(1)).map(|k| [0, k, k + 1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_closest_point_of_a_triangle_is_at_its_distance_and_on_it() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut f = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut r = || DVec3::new(f(), f(), f()) * 2.0 - 1.0;
        for _ in 0..2000 {
            let t = [r(), r(), r()];
            let p = r() * 1.5;
            let q = closest_on_triangle(p, &t);
            let d2 = point_triangle_dist2(p, &t);
            assert!(((q - p).length_squared() - d2).abs() < 1e-9, "{q} at {d2}");
            assert!(
                point_triangle_dist2(q, &t) < 1e-12,
                "{q} lies on the triangle"
            );
        }
    }

    fn tri(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> Tri {
        [DVec3::from(a), DVec3::from(b), DVec3::from(c)]
    }

    #[test]
    fn unit_square_area() {
        let sq = [
            DVec3::new(0., 0., 0.),
            DVec3::new(1., 0., 0.),
            DVec3::new(1., 1., 0.),
            DVec3::new(0., 1., 0.),
        ];
        assert_eq!(polygon_area(&sq), 1.0);
        let rot = [sq[2], sq[3], sq[0], sq[1]];
        assert_eq!(polygon_area(&rot), 1.0);
    }

    #[test]
    fn parallel_triangles_distance() {
        let a = tri([0., 0., 0.], [1., 0., 0.], [0., 1., 0.]);
        let b = tri([0., 0., 2.], [1., 0., 2.], [0., 1., 2.]);
        assert_eq!(triangle_triangle_dist2(&a, &b), 4.0);
    }

    #[test]
    fn crossing_triangles_touch() {
        let a = tri([0., 0., 0.], [2., 0., 0.], [0., 2., 0.]);
        let b = tri([0.5, 0.5, -1.], [0.5, 0.5, 1.], [3., 3., 0.5]);
        assert_eq!(triangle_triangle_dist2(&a, &b), 0.0);
    }

    #[test]
    fn edge_edge_case() {
        let a = tri([0., 0., 0.], [1., 0., 0.], [0., -1., 0.]);
        let b = tri([0.5, 1., -1.], [0.5, 1., 1.], [0.5, 3., 0.]);
        assert!((triangle_triangle_dist2(&a, &b) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn degenerate_triangle_point() {
        let t = tri([0., 0., 0.], [1., 0., 0.], [2., 0., 0.]);
        assert_eq!(point_triangle_dist2(DVec3::new(1., 1., 0.), &t), 1.0);
    }
}
