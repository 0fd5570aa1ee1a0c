//! The spatial filter's queries (paper §4, Fig. 6), in normalized session space: which
//! drawn face a ray from the eye hits first, and every face of the whole session within a
//! distance of a point. [`FaceIndex`] answers both through a BVH over every distinct
//! face; [`pick_brute`] and [`within_brute`] are the plain scans the tests hold it to.

use super::bvh::Bvh;
use super::geometry::ray_triangle;
use super::session::Session;
use glam::DVec3;

/// Where a ray hit a face.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// The face.
    pub face: u32,
    /// The ray parameter (`o + t·d`).
    pub t: f64,
    /// The point hit.
    pub point: DVec3,
}

/// A BVH over every distinct face of a session.
#[derive(Clone, Debug)]
pub struct FaceIndex {
    bvh: Bvh,
}

/// Where the ray first crosses face `f` (over its fan triangles).
fn face_ray(session: &Session, f: u32, o: DVec3, d: DVec3) -> Option<f64> {
    session
        .face_triangles(f)
        .filter_map(|t| ray_triangle(o, d, &t))
        .min_by(f64::total_cmp)
}

impl FaceIndex {
    /// Builds the index (O(F log F) for F distinct faces).
    pub fn new(session: &Session) -> FaceIndex {
        let n = session.num_faces();
        let boxes: Vec<_> = (0..n as u32).map(|f| session.face_box(f)).collect();
        FaceIndex {
            bvh: Bvh::build(&boxes, (0..n as u32).collect()),
        }
    }

    /// The nearest face hit by the ray `o + t·d` among those `drawn` says are on screen.
    pub fn pick(&self, session: &Session, drawn: &[bool], o: DVec3, d: DVec3) -> Option<Hit> {
        self.bvh
            .ray_nearest(o, d, &mut |f, _| {
                if drawn.get(f as usize) == Some(&true) {
                    face_ray(session, f, o, d)
                } else {
                    None
                }
            })
            .map(|(face, t)| Hit {
                face,
                t,
                point: o + d * t,
            })
    }

    /// Every face of the session within `r` of `p`, ascending.
    pub fn within(&self, session: &Session, p: DVec3, r: f64) -> Vec<u32> {
        let r2 = r * r;
        let mut out = Vec::new();
        self.bvh.near_point(p, r2, &mut |f| {
            if session.face_box(f).dist2_point(p) <= r2 && session.point_face_dist2(f, p) <= r2 {
                out.push(f);
            }
        });
        out.sort_unstable();
        out
    }

    /// Bytes held.
    pub fn heap_bytes(&self) -> usize {
        self.bvh.heap_bytes()
    }
}

/// [`FaceIndex::pick`] by testing every drawn face.
pub fn pick_brute(session: &Session, drawn: &[bool], o: DVec3, d: DVec3) -> Option<Hit> {
    let mut best: Option<(u32, f64)> = None;
    for f in 0..session.num_faces() as u32 {
        if drawn.get(f as usize) != Some(&true) {
            continue;
        }
        if let Some(t) = face_ray(session, f, o, d) {
            if best.is_none_or(|(_, bt)| t < bt) {
                best = Some((f, t));
            }
        }
    }
    best.map(|(face, t)| Hit {
        face,
        t,
        point: o + d * t,
    })
}

/// [`FaceIndex::within`] by measuring every face.
pub fn within_brute(session: &Session, p: DVec3, r: f64) -> Vec<u32> {
    (0..session.num_faces() as u32)
        .filter(|&f| session.point_face_dist2(f, p) <= r * r)
        .collect()
}

/// The original deltas that add or delete a face of `selected` (indexed by face).
pub fn deltas_touching(session: &Session, selected: &[bool]) -> Vec<bool> {
    (0..session.num_deltas())
        .map(|d| {
            session
                .added(d)
                .iter()
                .chain(session.deleted(d))
                .any(|&i| selected[session.face_of(i) as usize])
        })
        .collect()
}
