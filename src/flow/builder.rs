//! Builds a [`Session`] snapshot by snapshot (ALGORITHM.md §1–§3): a shared vertex table,
//! face keys in canonical rotation, instances and deltas, with positional caches (and an
//! uncached twin, [`SessionBuilder::without_caches`], for the tests).

use super::error::FlowError;
use super::lists::Lists;
use super::parts::Columns;
use super::session::{Session, NONE};
use super::snapshot::{Annotation, PolyMesh, SnapshotReport};
use hashbrown::HashTable;
use rustc_hash::{FxBuildHasher, FxHashMap};
use std::hash::BuildHasher;

/// Builds a [`Session`] snapshot by snapshot.
#[derive(Default)]
pub struct SessionBuilder {
    hasher: FxBuildHasher,
    vert_map: FxHashMap<[u32; 3], u32>,
    verts: Vec<[f32; 3]>,
    face_table: HashTable<u32>,
    faces: Lists,
    prev_faces: Vec<u32>,
    count: Vec<u32>,
    fifo_head: Vec<u32>,
    fifo_tail: Vec<u32>,
    inst_next: Vec<u32>,
    inst_face: Vec<u32>,
    inst_add: Vec<u32>,
    inst_del: Vec<u32>,
    adds: Lists,
    dels: Lists,
    reports: Vec<SnapshotReport>,
    local: Vec<u32>,
    cur_faces: Vec<u32>,
    scratch: Vec<u32>,
    /// The instances the snapshot being pushed deletes, listed in id order once all are
    /// found (as a session decoded from its columns lists them: the two are the same).
    deleted_now: Vec<u32>,
    // Positional caches: exporters keep vertex and face order between snapshots, so most
    // vertices and faces equal the previous snapshot's at the same index. A hit skips the
    // hash lookups; a miss falls back to them, so results never depend on the caches.
    prev_local: Vec<u32>,
    prev_bits: Vec<[u32; 3]>,
    prev_cycles: Lists,
    cur_cycles: Lists,
    // The previous snapshot's faces as given (sizes and local indices) and, for each, its
    // slot in `prev_faces` (NONE when it was dropped as degenerate): a face with the same
    // indices over unchanged vertices is that face again, with no per-face work.
    prev_sizes: Vec<u32>,
    prev_indices: Vec<u32>,
    prev_slot: Vec<u32>,
    cur_slot: Vec<u32>,
    matched: Vec<bool>,
    /// Test twin: every cache off, every face through the hash tables.
    no_caches: bool,
}

fn bits(p: [f32; 3]) -> [u32; 3] {
    [p[0].to_bits(), p[1].to_bits(), p[2].to_bits()]
}

/// `a == b` for short lists, item by item: on wasm32 a slice's or an array's `==` is a
/// call to a byte-by-byte `memcmp`, and these run for every vertex and face.
#[inline(always)]
fn same(a: &[u32], b: &[u32]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x == y)
}

impl SessionBuilder {
    /// A builder with no snapshot yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// A builder that never uses its positional caches (every vertex and face goes through
    /// the hash tables): the slow twin that tests hold the fast path to.
    #[doc(hidden)]
    pub fn without_caches() -> Self {
        let mut b = Self::new();
        b.no_caches = true;
        b
    }

    /// Number of snapshots pushed so far.
    pub fn len(&self) -> usize {
        self.reports.len()
    }

    /// True before the first snapshot.
    pub fn is_empty(&self) -> bool {
        self.reports.is_empty()
    }

    /// Adds the next snapshot `S_i`: interns its faces and records delta `i`.
    pub fn push(
        &mut self,
        name: &str,
        mesh: &PolyMesh,
        annotation: Option<Annotation>,
    ) -> Result<&SnapshotReport, FlowError> {
        let total: usize = mesh.face_sizes.iter().map(|&s| s as usize).sum();
        if total != mesh.indices.len() {
            return Err(FlowError::Malformed {
                snapshot: name.to_string(),
                what: format!(
                    "face sizes add up to {total} corners but {} indices were given",
                    mesh.indices.len()
                ),
            });
        }
        for (v, p) in mesh.positions.iter().enumerate() {
            if !p.iter().all(|c| c.is_finite()) {
                return Err(FlowError::NonFinite {
                    snapshot: name.to_string(),
                    vertex: v,
                });
            }
        }
        self.local.clear();
        self.local.resize(mesh.positions.len(), NONE);
        // Vertices at the same index with the same bits as in the previous snapshot keep
        // their global id (the vertex cache, filled once here instead of per corner). A
        // vertex is unchanged exactly when its id here equals its id there: other bits are
        // another global vertex.
        if !self.no_caches {
            for (v, &p) in mesh.positions.iter().enumerate() {
                if self.prev_bits.get(v).is_some_and(|q| same(q, &bits(p))) {
                    self.local[v] = self.prev_local[v];
                }
            }
        }
        self.cur_faces.clear();
        self.cur_slot.clear();
        let mut report = SnapshotReport {
            name: name.to_string(),
            annotation,
            ..Default::default()
        };
        let mut at = 0usize;
        let mut prev_at = 0usize;
        for (fi, &size) in mesh.face_sizes.iter().enumerate() {
            let idx = &mesh.indices[at..at + size as usize];
            at += size as usize;
            if let Some(&prev_size) = self.prev_sizes.get(fi) {
                let prev = &self.prev_indices[prev_at..prev_at + prev_size as usize];
                prev_at += prev_size as usize;
                let (local, prev_local) = (&self.local, &self.prev_local);
                let unchanged = |&i: &u32| {
                    let g = local.get(i as usize).copied().unwrap_or(NONE);
                    g != NONE && prev_local.get(i as usize) == Some(&g)
                };
                if same(prev, idx) && idx.iter().all(unchanged) {
                    // The same face over the same positions: the previous snapshot's face
                    // (or, like it, dropped as degenerate).
                    let slot = self.prev_slot[fi];
                    if slot == NONE {
                        report.dropped_degenerate += 1;
                        self.cur_slot.push(NONE);
                    } else {
                        self.cur_slot.push(self.cur_faces.len() as u32);
                        self.cur_cycles.push(self.prev_cycles.get(slot as usize));
                        self.cur_faces.push(self.prev_faces[slot as usize]);
                    }
                    continue;
                }
            }
            if let Some(&bad) = idx.iter().find(|&&i| i as usize >= mesh.positions.len()) {
                return Err(FlowError::IndexOutOfRange {
                    snapshot: name.to_string(),
                    face: fi,
                    index: bad as usize,
                    vertices: mesh.positions.len(),
                });
            }
            // Fewer than 3 distinct positions: dropped (ALGORITHM.md §1).
            let mut distinct = 0;
            for (k, &i) in idx.iter().enumerate() {
                let pi = bits(mesh.positions[i as usize]);
                if idx[..k]
                    .iter()
                    .all(|&j| !same(&bits(mesh.positions[j as usize]), &pi))
                {
                    distinct += 1;
                    if distinct >= 3 {
                        break;
                    }
                }
            }
            if distinct < 3 {
                report.dropped_degenerate += 1;
                self.cur_slot.push(NONE);
                continue;
            }
            self.scratch.clear();
            for &i in idx {
                let g = self.global_vertex(mesh, i);
                self.scratch.push(g);
            }
            let k = self.cur_faces.len();
            self.cur_slot.push(k as u32);
            self.cur_cycles.push(&self.scratch);
            let same = !self.no_caches
                && k < self.prev_cycles.len()
                && same(self.prev_cycles.get(k), &self.scratch);
            let f = if same {
                self.prev_faces[k]
            } else {
                self.intern_face()
            };
            self.cur_faces.push(f);
        }
        report.faces = self.cur_faces.len();
        // This snapshot becomes the positional cache of the next.
        std::mem::swap(&mut self.prev_cycles, &mut self.cur_cycles);
        self.cur_cycles.clear();
        std::mem::swap(&mut self.prev_local, &mut self.local);
        self.prev_bits.clear();
        self.prev_bits
            .extend(mesh.positions.iter().map(|&p| bits(p)));
        std::mem::swap(&mut self.prev_slot, &mut self.cur_slot);
        self.prev_sizes.clear();
        self.prev_indices.clear();
        if !self.no_caches {
            self.prev_sizes.extend_from_slice(&mesh.face_sizes);
            self.prev_indices.extend_from_slice(&mesh.indices);
        }
        self.record_delta();
        self.reports.push(report);
        Ok(self.reports.last().expect("just pushed"))
    }

    /// Adds a warning to the last snapshot's report.
    pub fn warn_last(&mut self, warning: String) {
        if let Some(r) = self.reports.last_mut() {
            r.warnings.push(warning);
        }
    }

    fn global_vertex(&mut self, mesh: &PolyMesh, i: u32) -> u32 {
        let slot = self.local[i as usize];
        if slot != NONE {
            return slot;
        }
        let p = mesh.positions[i as usize];
        let next = self.verts.len() as u32;
        let g = *self.vert_map.entry(bits(p)).or_insert(next);
        if g == next {
            self.verts.push(p);
        }
        self.local[i as usize] = g;
        g
    }

    /// Rotates `scratch` to its canonical rotation and returns its face id.
    fn intern_face(&mut self) -> u32 {
        let m = self.scratch.len();
        let verts = &self.verts;
        let key = |v: u32| bits(verts[v as usize]);
        let mut best = 0usize;
        for r in 1..m {
            // Compare rotation r with rotation best as whole sequences.
            for k in 0..m {
                let a = key(self.scratch[(r + k) % m]);
                let b = key(self.scratch[(best + k) % m]);
                if !same(&a, &b) {
                    if a < b {
                        best = r;
                    }
                    break;
                }
            }
        }
        self.scratch.rotate_left(best);
        let seq = &self.scratch;
        let hash = self.hasher.hash_one(seq.as_slice());
        let faces = &self.faces;
        if let Some(&f) = self
            .face_table
            .find(hash, |&f| same(faces.get(f as usize), seq))
        {
            return f;
        }
        let f = self.faces.len() as u32;
        self.faces.push(seq);
        let (hasher, faces) = (&self.hasher, &self.faces);
        self.face_table
            .insert_unique(hash, f, |&g| hasher.hash_one(faces.get(g as usize)));
        self.count.push(0);
        self.fifo_head.push(NONE);
        self.fifo_tail.push(NONE);
        f
    }

    /// Multiset difference of `prev_faces` and `cur_faces` on keys (ALGORITHM.md §3).
    ///
    /// Equal keys at the same position in both snapshots are paired first (removing equal
    /// elements from both multisets leaves their difference unchanged); the rest go through
    /// per-key counts.
    fn record_delta(&mut self) {
        let delta = self.adds.len() as u32;
        let common = self.prev_faces.len().min(self.cur_faces.len());
        self.matched.clear();
        self.matched
            .resize(self.prev_faces.len().max(self.cur_faces.len()), false);
        for k in 0..common {
            self.matched[k] = self.prev_faces[k] == self.cur_faces[k];
        }
        let matched = &self.matched;
        for (k, &f) in self.prev_faces.iter().enumerate() {
            if !matched[k] {
                self.count[f as usize] += 1;
            }
        }
        for (k, &f) in self.cur_faces.iter().enumerate() {
            if matched[k] {
                continue;
            }
            let c = &mut self.count[f as usize];
            if *c > 0 {
                *c -= 1;
            } else {
                // Added: a new instance, youngest of its key.
                let inst = self.inst_face.len() as u32;
                self.inst_face.push(f);
                self.inst_add.push(delta);
                self.inst_del.push(NONE);
                self.inst_next.push(NONE);
                let tail = self.fifo_tail[f as usize];
                if tail == NONE {
                    self.fifo_head[f as usize] = inst;
                } else {
                    self.inst_next[tail as usize] = inst;
                }
                self.fifo_tail[f as usize] = inst;
                self.adds.push_item(inst);
            }
        }
        for (k, &f) in self.prev_faces.iter().enumerate() {
            if matched[k] {
                continue;
            }
            let c = &mut self.count[f as usize];
            if *c > 0 {
                *c -= 1;
                // Deleted: the oldest live instance of the key.
                let inst = self.fifo_head[f as usize];
                let next = self.inst_next[inst as usize];
                self.fifo_head[f as usize] = next;
                if next == NONE {
                    self.fifo_tail[f as usize] = NONE;
                }
                self.inst_del[inst as usize] = delta;
                self.deleted_now.push(inst);
            }
        }
        self.deleted_now.sort_unstable();
        for &inst in &self.deleted_now {
            self.dels.push_item(inst);
        }
        self.deleted_now.clear();
        self.adds.end_list();
        self.dels.end_list();
        std::mem::swap(&mut self.prev_faces, &mut self.cur_faces);
    }

    /// Normalizes (ALGORITHM.md §2) and returns the session. Errors when no snapshot was pushed.
    pub fn finish(self) -> Result<Session, FlowError> {
        if self.reports.is_empty() {
            return Err(FlowError::NoSnapshots);
        }
        Ok(Session::assemble(Columns {
            verts: self.verts,
            faces: self.faces,
            inst_face: self.inst_face,
            inst_add: self.inst_add,
            inst_del: self.inst_del,
            adds: self.adds,
            dels: self.dels,
            reports: self.reports,
        }))
    }
}
