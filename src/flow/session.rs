//! A session: its snapshots as faces, instances and mesh deltas (ALGORITHM.md §1–§3), and
//! the queries the engine asks of it. Built one snapshot at a time by
//! [`SessionBuilder`] (`builder.rs`), so that no more than two snapshots are ever held;
//! assembled from and taken apart into columns in `parts.rs`; the reader's types are in
//! `snapshot.rs`.
//!
//! Storage is compact: one shared vertex table (positions deduplicated by their f32 bits),
//! one face table (each distinct face key once, as u32 vertex ids in canonical rotation),
//! and per-instance u32 columns. A face key equals another iff their vertex id sequences
//! are equal, because vertex ids are in bijection with position bit patterns.

use super::geometry::{Aabb, Tri};
use super::lists::Lists;
use glam::DVec3;

/// "No such id" in u32 columns.
pub const NONE: u32 = u32::MAX;

pub use super::builder::SessionBuilder;
pub use super::parts::SessionParts;
pub use super::snapshot::{Annotation, PolyMesh, SnapshotReport, Stroke};

/// A session: its snapshots as faces, instances and deltas. Immutable once built.
#[derive(Clone, Debug)]
pub struct Session {
    pub(super) raw_positions: Vec<[f32; 3]>,
    pub(super) positions: Vec<DVec3>,
    pub(super) normalize_min: DVec3,
    pub(super) normalize_extent: f64,
    /// Each face's vertex ids in canonical rotation.
    pub(super) faces: Lists,
    pub(super) face_area: Vec<f64>,
    pub(super) inst_face: Vec<u32>,
    pub(super) inst_add: Vec<u32>,
    pub(super) inst_del: Vec<u32>,
    /// The instances each delta adds, in the snapshot's face order.
    pub(super) adds: Lists,
    /// The instances each delta deletes.
    pub(super) dels: Lists,
    /// One import report per snapshot, in order.
    pub snapshots: Vec<SnapshotReport>,
}

impl Session {
    /// The sidecar annotation of delta `d`'s snapshot, if it has one.
    pub fn annotation(&self, d: usize) -> Option<&Annotation> {
        self.snapshots.get(d).and_then(|s| s.annotation.as_ref())
    }

    /// Number of deltas, `n + 1`.
    pub fn num_deltas(&self) -> usize {
        self.adds.len()
    }

    /// Number of face instances ever created.
    pub fn num_instances(&self) -> usize {
        self.inst_face.len()
    }

    /// Number of distinct face keys.
    pub fn num_faces(&self) -> usize {
        self.faces.len()
    }

    /// Number of distinct vertex positions.
    pub fn num_vertices(&self) -> usize {
        self.positions.len()
    }

    /// Instances added by delta `d`, in the snapshot's face order.
    pub fn added(&self, d: usize) -> &[u32] {
        self.adds.get(d)
    }

    /// Instances deleted by delta `d`.
    pub fn deleted(&self, d: usize) -> &[u32] {
        self.dels.get(d)
    }

    /// The face key of an instance.
    pub fn face_of(&self, inst: u32) -> u32 {
        self.inst_face[inst as usize]
    }

    /// The delta that added an instance.
    pub fn adder(&self, inst: u32) -> u32 {
        self.inst_add[inst as usize]
    }

    /// The delta that deleted an instance, or [`NONE`].
    pub fn deleter(&self, inst: u32) -> u32 {
        self.inst_del[inst as usize]
    }

    /// Vertex ids of a face, in canonical rotation.
    pub fn face_vertices(&self, f: u32) -> &[u32] {
        self.faces.get(f as usize)
    }

    /// Normalized position of a vertex.
    pub fn position(&self, v: u32) -> DVec3 {
        self.positions[v as usize]
    }

    /// All normalized positions.
    pub fn positions(&self) -> &[DVec3] {
        &self.positions
    }

    /// The position of a vertex as parsed.
    pub fn raw_position(&self, v: u32) -> [f32; 3] {
        self.raw_positions[v as usize]
    }

    /// Maps a raw position into normalized space.
    pub fn normalize(&self, p: DVec3) -> DVec3 {
        (p - self.normalize_min) / self.normalize_extent
    }

    /// The similarity of ALGORITHM.md §2 as (min corner, max extent).
    pub fn normalization(&self) -> (DVec3, f64) {
        (self.normalize_min, self.normalize_extent)
    }

    /// Vector area of a face in normalized space.
    pub fn face_area(&self, f: u32) -> f64 {
        self.face_area[f as usize]
    }

    /// The fan triangles of a face in normalized space.
    pub fn face_triangles(&self, f: u32) -> impl Iterator<Item = Tri> + '_ {
        let v = self.face_vertices(f);
        (1..v.len() - 1).map(move |k| {
            [
                self.positions[v[0] as usize],
                self.positions[v[k] as usize],
                self.positions[v[k + 1] as usize],
            ]
        })
    }

    /// The box of a face in normalized space.
    pub fn face_box(&self, f: u32) -> Aabb {
        Aabb::from_points(
            self.face_vertices(f)
                .iter()
                .map(|&v| self.positions[v as usize]),
        )
    }

    /// Squared distance from `p` to face `f` (min over its fan triangles).
    pub fn point_face_dist2(&self, f: u32, p: DVec3) -> f64 {
        let v = self.face_vertices(f);
        let at = |k: usize| self.positions[v[k] as usize];
        let mut best = f64::INFINITY;
        for i in 1..v.len().saturating_sub(1) {
            best = super::geometry::min(
                best,
                super::geometry::point_triangle_dist2(p, &[at(0), at(i), at(i + 1)]),
            );
        }
        best
    }

    /// Exact squared distance between two faces (min over their fan triangles).
    /// The same for `(f, g)` as for `(g, f)`, to the bit: the faces are taken in id order.
    pub fn face_dist2(&self, f: u32, g: u32, bound2: f64) -> f64 {
        let (f, g) = (f.min(g), f.max(g));
        let (vf, vg) = (self.face_vertices(f), self.face_vertices(g));
        let at = |v: u32| self.positions[v as usize];
        let mut best = f64::INFINITY;
        // Each triangle is built where it is used: a triangle taken from an iterator was
        // moved between stack slots with `memory.copy`, a call in V8, once per pair.
        for i in 1..vf.len().saturating_sub(1) {
            let s = [at(vf[0]), at(vf[i]), at(vf[i + 1])];
            let bs = Aabb::from_points(s);
            for j in 1..vg.len().saturating_sub(1) {
                let t = [at(vg[0]), at(vg[j]), at(vg[j + 1])];
                if bs.dist2(&Aabb::from_points(t)) >= super::geometry::min(bound2, best) {
                    continue;
                }
                let d = super::geometry::triangle_triangle_dist2(&s, &t);
                if d < best {
                    best = d;
                    if best == 0.0 {
                        return 0.0;
                    }
                }
            }
        }
        best
    }

    /// Multiset of face ids live after applying deltas `0..=i` (slow; for tests and
    /// checks). Sorted.
    pub fn replay_faces(&self, i: usize) -> Vec<u32> {
        let mut out: Vec<u32> = (0..self.num_instances() as u32)
            .filter(|&x| {
                (self.adder(x) as usize) <= i
                    && (self.deleter(x) == NONE || self.deleter(x) as usize > i)
            })
            .map(|x| self.face_of(x))
            .collect();
        out.sort_unstable();
        out
    }

    /// Approximate bytes held by the session's tables.
    pub fn heap_bytes(&self) -> usize {
        self.raw_positions.capacity() * 12
            + self.positions.capacity() * 24
            + self.faces.heap_bytes()
            + self.adds.heap_bytes()
            + self.dels.heap_bytes()
            + (self.inst_face.capacity() + self.inst_add.capacity() + self.inst_del.capacity()) * 4
            + self.face_area.capacity() * 8
    }
}
