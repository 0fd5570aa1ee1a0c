//! Snapshots → faces, instances and mesh deltas (ALGORITHM.md §1–§3), built one snapshot at a
//! time so that no more than two snapshots are ever held.
//!
//! Storage is compact: one shared vertex table (positions deduplicated by their f32 bits),
//! one face table (each distinct face key once, as u32 vertex ids in canonical rotation),
//! and per-instance u32 columns. A face key equals another iff their vertex id sequences
//! are equal, because vertex ids are in bijection with position bit patterns.

use super::error::FlowError;
use super::geometry::{polygon_area, Aabb, Tri};
use glam::DVec3;
use hashbrown::HashTable;
use rustc_hash::{FxBuildHasher, FxHashMap};
use std::hash::BuildHasher;

/// "No such id" in u32 columns.
pub const NONE: u32 = u32::MAX;

/// One snapshot as a reader hands it over: polygons over local positions.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PolyMesh {
    /// Vertex positions as parsed.
    pub positions: Vec<[f32; 3]>,
    /// Number of corners of each face, in file order.
    pub face_sizes: Vec<u32>,
    /// Corner indices into `positions`, face after face.
    pub indices: Vec<u32>,
}

impl PolyMesh {
    /// Appends a face given by local indices.
    pub fn push_face(&mut self, idx: &[u32]) {
        self.face_sizes.push(idx.len() as u32);
        self.indices.extend_from_slice(idx);
    }
}

/// One brush stroke from a sidecar (ALGORITHM.md §1), in the snapshot's own space.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stroke {
    /// Brush name as recorded (draw, smooth, crease, grab, …; unknown names are kept).
    pub brush: String,
    /// Brush radius in the snapshot's units, when recorded.
    pub radius: Option<f64>,
    /// Stroke path points.
    pub points: Vec<[f64; 3]>,
}

/// The edit that produced a snapshot, from its JSON sidecar.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Annotation {
    /// The tool or operator name.
    pub tool: Option<String>,
    /// Brush strokes.
    pub strokes: Vec<Stroke>,
}

/// What importing one snapshot found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SnapshotReport {
    /// The entry or file name.
    pub name: String,
    /// Faces kept.
    pub faces: usize,
    /// Faces dropped for having fewer than 3 distinct positions.
    pub dropped_degenerate: usize,
    /// Anything else worth telling the user.
    pub warnings: Vec<String>,
    /// The sidecar, when there was one.
    pub annotation: Option<Annotation>,
}

/// Builds a [`Session`] snapshot by snapshot.
#[derive(Default)]
pub struct SessionBuilder {
    hasher: FxBuildHasher,
    vert_map: FxHashMap<[u32; 3], u32>,
    verts: Vec<[f32; 3]>,
    face_table: HashTable<u32>,
    face_start: Vec<u32>,
    face_verts: Vec<u32>,
    prev_faces: Vec<u32>,
    count: Vec<u32>,
    fifo_head: Vec<u32>,
    fifo_tail: Vec<u32>,
    inst_next: Vec<u32>,
    inst_face: Vec<u32>,
    inst_add: Vec<u32>,
    inst_del: Vec<u32>,
    add_start: Vec<u32>,
    add: Vec<u32>,
    del_start: Vec<u32>,
    del: Vec<u32>,
    reports: Vec<SnapshotReport>,
    local: Vec<u32>,
    cur_faces: Vec<u32>,
    scratch: Vec<u32>,
    // Positional caches: exporters keep vertex and face order between snapshots, so most
    // vertices and faces equal the previous snapshot's at the same index. A hit skips the
    // hash lookups; a miss falls back to them, so results never depend on the caches.
    prev_local: Vec<u32>,
    prev_bits: Vec<[u32; 3]>,
    prev_cycles: Vec<u32>,
    prev_cycle_start: Vec<u32>,
    cur_cycles: Vec<u32>,
    cur_cycle_start: Vec<u32>,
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

impl SessionBuilder {
    /// A builder with no snapshot yet.
    pub fn new() -> Self {
        let mut b = Self::default();
        b.face_start.push(0);
        b.add_start.push(0);
        b.del_start.push(0);
        b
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
                if self.prev_bits.get(v) == Some(&bits(p)) {
                    self.local[v] = self.prev_local[v];
                }
            }
        }
        self.cur_faces.clear();
        self.cur_slot.clear();
        if self.cur_cycle_start.is_empty() {
            self.cur_cycle_start.push(0);
        }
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
                if prev == idx && idx.iter().all(unchanged) {
                    // The same face over the same positions: the previous snapshot's face
                    // (or, like it, dropped as degenerate).
                    let slot = self.prev_slot[fi];
                    if slot == NONE {
                        report.dropped_degenerate += 1;
                        self.cur_slot.push(NONE);
                    } else {
                        let (from, to) = (
                            self.prev_cycle_start[slot as usize] as usize,
                            self.prev_cycle_start[slot as usize + 1] as usize,
                        );
                        self.cur_slot.push(self.cur_faces.len() as u32);
                        self.cur_cycles
                            .extend_from_slice(&self.prev_cycles[from..to]);
                        self.cur_cycle_start.push(self.cur_cycles.len() as u32);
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
                    .all(|&j| bits(mesh.positions[j as usize]) != pi)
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
            self.cur_cycles.extend_from_slice(&self.scratch);
            self.cur_cycle_start.push(self.cur_cycles.len() as u32);
            let same = !self.no_caches
                && k + 1 < self.prev_cycle_start.len()
                && self.prev_cycles
                    [self.prev_cycle_start[k] as usize..self.prev_cycle_start[k + 1] as usize]
                    == self.scratch[..];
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
        std::mem::swap(&mut self.prev_cycle_start, &mut self.cur_cycle_start);
        self.cur_cycles.clear();
        self.cur_cycle_start.clear();
        self.cur_cycle_start.push(0);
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
                if a != b {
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
        let (fs, fv) = (&self.face_start, &self.face_verts);
        let slice_of = |f: u32| &fv[fs[f as usize] as usize..fs[f as usize + 1] as usize];
        if let Some(&f) = self
            .face_table
            .find(hash, |&f| slice_of(f) == seq.as_slice())
        {
            return f;
        }
        let f = (self.face_start.len() - 1) as u32;
        self.face_verts.extend_from_slice(seq);
        self.face_start.push(self.face_verts.len() as u32);
        let (hasher, fs, fv) = (&self.hasher, &self.face_start, &self.face_verts);
        self.face_table.insert_unique(hash, f, |&g| {
            hasher.hash_one(&fv[fs[g as usize] as usize..fs[g as usize + 1] as usize])
        });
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
        let delta = (self.add_start.len() - 1) as u32;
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
                self.add.push(inst);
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
                self.del.push(inst);
            }
        }
        self.add_start.push(self.add.len() as u32);
        self.del_start.push(self.del.len() as u32);
        std::mem::swap(&mut self.prev_faces, &mut self.cur_faces);
    }

    /// Normalizes (ALGORITHM.md §2) and returns the session. Errors when no snapshot was pushed.
    pub fn finish(self) -> Result<Session, FlowError> {
        if self.reports.is_empty() {
            return Err(FlowError::NoSnapshots);
        }
        Ok(Session::assemble(
            self.verts,
            self.face_start,
            self.face_verts,
            self.inst_face,
            self.inst_add,
            self.inst_del,
            self.add_start,
            self.add,
            self.del_start,
            self.del,
            self.reports,
        ))
    }
}

impl Session {
    #[allow(clippy::too_many_arguments)]
    fn assemble(
        verts: Vec<[f32; 3]>,
        face_start: Vec<u32>,
        face_verts: Vec<u32>,
        inst_face: Vec<u32>,
        inst_add: Vec<u32>,
        inst_del: Vec<u32>,
        add_start: Vec<u32>,
        add: Vec<u32>,
        del_start: Vec<u32>,
        del: Vec<u32>,
        reports: Vec<SnapshotReport>,
    ) -> Session {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &verts {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k] as f64);
                hi[k] = hi[k].max(p[k] as f64);
            }
        }
        let (min, extent) = if verts.is_empty() {
            (DVec3::ZERO, 1.0)
        } else {
            let ext = (0..3).map(|k| hi[k] - lo[k]).fold(0.0f64, f64::max);
            (DVec3::from(lo), if ext > 0.0 { ext } else { 1.0 })
        };
        let positions: Vec<DVec3> = verts
            .iter()
            .map(|p| (DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64) - min) / extent)
            .collect();
        let n_faces = face_start.len() - 1;
        let mut face_area = Vec::with_capacity(n_faces);
        let mut pts = Vec::new();
        for f in 0..n_faces {
            pts.clear();
            let (a, b) = (face_start[f] as usize, face_start[f + 1] as usize);
            pts.extend(face_verts[a..b].iter().map(|&v| positions[v as usize]));
            face_area.push(polygon_area(&pts));
        }
        Session {
            raw_positions: verts,
            positions,
            normalize_min: min,
            normalize_extent: extent,
            face_start,
            face_verts,
            face_area,
            inst_face,
            inst_add,
            inst_del,
            add_start,
            add,
            del_start,
            del,
            snapshots: reports,
        }
    }

    /// The raw columns (see [`SessionParts`]).
    pub fn to_parts(&self) -> SessionParts {
        SessionParts {
            raw_positions: self.raw_positions.clone(),
            face_start: self.face_start.clone(),
            face_verts: self.face_verts.clone(),
            inst_face: self.inst_face.clone(),
            inst_add: self.inst_add.clone(),
            inst_del: self.inst_del.clone(),
            names: self.snapshots.iter().map(|s| s.name.clone()).collect(),
            counts: self
                .snapshots
                .iter()
                .map(|s| [s.faces as u32, s.dropped_degenerate as u32])
                .collect(),
            annotations: self
                .snapshots
                .iter()
                .map(|s| s.annotation.clone())
                .collect(),
        }
    }

    /// Rebuilds a session from its columns, checking every index; the per-delta lists are
    /// derived again (instances are numbered in delta order, adds in snapshot order).
    pub fn from_parts(p: SessionParts) -> Result<Session, FlowError> {
        let bad = |what: &str| FlowError::Malformed {
            snapshot: "(session data)".into(),
            what: what.to_string(),
        };
        let n = p.names.len();
        if n == 0 {
            return Err(FlowError::NoSnapshots);
        }
        let nf = p
            .face_start
            .len()
            .checked_sub(1)
            .ok_or_else(|| bad("no face table"))?;
        if p.face_start
            .windows(2)
            .any(|w| w[0] > w[1] || w[1] - w[0] < 3)
            || p.face_start.last().copied() != Some(p.face_verts.len() as u32)
            || p.face_start.first().copied() != Some(0)
        {
            return Err(bad("face table is inconsistent"));
        }
        if p.face_verts
            .iter()
            .any(|&v| v as usize >= p.raw_positions.len())
        {
            return Err(bad("face refers to a missing vertex"));
        }
        let ni = p.inst_face.len();
        if p.inst_add.len() != ni || p.inst_del.len() != ni || p.counts.len() != n {
            return Err(bad("instance columns differ in length"));
        }
        let mut add_lists: Vec<Vec<u32>> = vec![Vec::new(); n];
        let mut del_lists: Vec<Vec<u32>> = vec![Vec::new(); n];
        for i in 0..ni {
            let (f, a, d) = (p.inst_face[i], p.inst_add[i], p.inst_del[i]);
            if f as usize >= nf || a as usize >= n || (d != NONE && (d as usize >= n || d <= a)) {
                return Err(bad("instance refers to a missing face or delta"));
            }
            add_lists[a as usize].push(i as u32);
            if d != NONE {
                del_lists[d as usize].push(i as u32);
            }
        }
        let flatten = |lists: Vec<Vec<u32>>| {
            let mut start = vec![0u32];
            let mut flat = Vec::new();
            for l in lists {
                flat.extend(l);
                start.push(flat.len() as u32);
            }
            (start, flat)
        };
        let (add_start, add) = flatten(add_lists);
        let (del_start, del) = flatten(del_lists);
        let mut annotations = p.annotations;
        annotations.resize(n, None);
        let reports = p
            .names
            .into_iter()
            .zip(&p.counts)
            .zip(annotations)
            .map(|((name, c), annotation)| SnapshotReport {
                name,
                faces: c[0] as usize,
                dropped_degenerate: c[1] as usize,
                annotation,
                ..Default::default()
            })
            .collect();
        Ok(Session::assemble(
            p.raw_positions,
            p.face_start,
            p.face_verts,
            p.inst_face,
            p.inst_add,
            p.inst_del,
            add_start,
            add,
            del_start,
            del,
            reports,
        ))
    }
}

/// The raw columns of a [`Session`], for moving it between threads or processes
/// (`io::session_bin`). `Session::from_parts` checks every index.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SessionParts {
    /// Distinct positions as parsed.
    pub raw_positions: Vec<[f32; 3]>,
    /// Face offsets into `face_verts` (len = faces + 1).
    pub face_start: Vec<u32>,
    /// Canonical vertex cycles.
    pub face_verts: Vec<u32>,
    /// Face of each instance.
    pub inst_face: Vec<u32>,
    /// Adding delta of each instance.
    pub inst_add: Vec<u32>,
    /// Deleting delta of each instance, or `NONE`.
    pub inst_del: Vec<u32>,
    /// Snapshot names.
    pub names: Vec<String>,
    /// Faces and dropped faces per snapshot.
    pub counts: Vec<[u32; 2]>,
    /// Sidecar annotations per snapshot.
    pub annotations: Vec<Option<Annotation>>,
}

/// A session: its snapshots as faces, instances and deltas. Immutable once built.
#[derive(Clone, Debug)]
pub struct Session {
    raw_positions: Vec<[f32; 3]>,
    positions: Vec<DVec3>,
    normalize_min: DVec3,
    normalize_extent: f64,
    face_start: Vec<u32>,
    face_verts: Vec<u32>,
    face_area: Vec<f64>,
    inst_face: Vec<u32>,
    inst_add: Vec<u32>,
    inst_del: Vec<u32>,
    add_start: Vec<u32>,
    add: Vec<u32>,
    del_start: Vec<u32>,
    del: Vec<u32>,
    /// One import report per snapshot, in order.
    pub snapshots: Vec<SnapshotReport>,
}

impl Session {
    /// Number of deltas, `n + 1`.
    pub fn num_deltas(&self) -> usize {
        self.add_start.len() - 1
    }

    /// Number of face instances ever created.
    pub fn num_instances(&self) -> usize {
        self.inst_face.len()
    }

    /// Number of distinct face keys.
    pub fn num_faces(&self) -> usize {
        self.face_start.len() - 1
    }

    /// Number of distinct vertex positions.
    pub fn num_vertices(&self) -> usize {
        self.positions.len()
    }

    /// Instances added by delta `d`, in the snapshot's face order.
    pub fn added(&self, d: usize) -> &[u32] {
        &self.add[self.add_start[d] as usize..self.add_start[d + 1] as usize]
    }

    /// Instances deleted by delta `d`.
    pub fn deleted(&self, d: usize) -> &[u32] {
        &self.del[self.del_start[d] as usize..self.del_start[d + 1] as usize]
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
        &self.face_verts
            [self.face_start[f as usize] as usize..self.face_start[f as usize + 1] as usize]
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

    /// Exact squared distance between two faces (min over their fan triangles).
    pub fn face_dist2(&self, f: u32, g: u32, bound2: f64) -> f64 {
        let mut best = f64::INFINITY;
        for s in self.face_triangles(f) {
            let bs = Aabb::from_points(s);
            for t in self.face_triangles(g) {
                if bs.dist2(&Aabb::from_points(t)) >= bound2.min(best) {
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
            + (self.face_start.capacity()
                + self.face_verts.capacity()
                + self.inst_face.capacity()
                + self.inst_add.capacity()
                + self.inst_del.capacity()
                + self.add.capacity()
                + self.del.capacity())
                * 4
            + self.face_area.capacity() * 8
    }
}
