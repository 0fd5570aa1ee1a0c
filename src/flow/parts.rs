//! A [`Session`] assembled from its columns, and taken apart into them ([`SessionParts`],
//! for moving it between the worker and the page), with every index checked.

use super::error::FlowError;
use super::geometry::polygon_area;
use super::lists::Lists;
use super::session::{Session, NONE};
use super::snapshot::{Annotation, SnapshotReport};
use glam::DVec3;

/// What a session is made of before normalization: the builder's output, or
/// [`SessionParts`] after its indices were checked.
pub(super) struct Columns {
    /// Distinct positions as parsed.
    pub verts: Vec<[f32; 3]>,
    /// Each face's vertex ids in canonical rotation.
    pub faces: Lists,
    /// Face, adding delta and deleting delta (or `NONE`) of each instance.
    pub inst_face: Vec<u32>,
    pub inst_add: Vec<u32>,
    pub inst_del: Vec<u32>,
    /// The instances each delta adds, and deletes.
    pub adds: Lists,
    pub dels: Lists,
    /// One report per snapshot.
    pub reports: Vec<SnapshotReport>,
}

impl Session {
    /// Normalizes the positions (ALGORITHM.md §2) and computes each face's area.
    pub(super) fn assemble(c: Columns) -> Session {
        let Columns {
            verts,
            faces,
            inst_face,
            inst_add,
            inst_del,
            adds,
            dels,
            reports,
        } = c;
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
        let mut pts = Vec::new();
        let face_area = faces
            .iter()
            .map(|face| {
                pts.clear();
                pts.extend(face.iter().map(|&v| positions[v as usize]));
                polygon_area(&pts)
            })
            .collect();
        Session {
            raw_positions: verts,
            positions,
            normalize_min: min,
            normalize_extent: extent,
            faces,
            face_area,
            inst_face,
            inst_add,
            inst_del,
            adds,
            dels,
            snapshots: reports,
        }
    }

    /// The raw columns (see [`SessionParts`]), copied.
    pub fn to_parts(&self) -> SessionParts {
        let c = self.columns();
        SessionParts {
            raw_positions: c.raw_positions.to_vec(),
            face_start: c.face_start.to_vec(),
            face_verts: c.face_verts.to_vec(),
            inst_face: c.inst_face.to_vec(),
            inst_add: c.inst_add.to_vec(),
            inst_del: c.inst_del.to_vec(),
            names: c.snapshots.iter().map(|s| s.name.clone()).collect(),
            counts: c.snapshots.iter().map(SnapshotReport::counts).collect(),
            annotations: c.snapshots.iter().map(|s| s.annotation.clone()).collect(),
        }
    }

    /// The raw columns, borrowed: what [`Session::to_parts`] copies, for writing them out
    /// without a copy of the whole session (`io::session_bin`).
    pub fn columns(&self) -> PartsRef<'_> {
        PartsRef {
            raw_positions: &self.raw_positions,
            face_start: self.faces.starts(),
            face_verts: self.faces.items(),
            inst_face: &self.inst_face,
            inst_add: &self.inst_add,
            inst_del: &self.inst_del,
            snapshots: &self.snapshots,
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
        let faces = Lists::from_raw(p.face_start, p.face_verts)
            .filter(|f| f.iter().all(|face| face.len() >= 3))
            .ok_or_else(|| bad("face table is inconsistent"))?;
        let nf = faces.len();
        if faces
            .items()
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
        Ok(Session::assemble(Columns {
            verts: p.raw_positions,
            faces,
            inst_face: p.inst_face,
            inst_add: p.inst_add,
            inst_del: p.inst_del,
            adds: Lists::from_lists(add_lists),
            dels: Lists::from_lists(del_lists),
            reports,
        }))
    }
}

/// The raw columns of a [`Session`], borrowed ([`Session::columns`]); the snapshots'
/// names, counts ([`SnapshotReport::counts`]) and annotations are in `snapshots`.
#[derive(Clone, Copy, Debug)]
pub struct PartsRef<'a> {
    /// Distinct positions as parsed.
    pub raw_positions: &'a [[f32; 3]],
    /// Face offsets into `face_verts` (len = faces + 1).
    pub face_start: &'a [u32],
    /// Canonical vertex cycles.
    pub face_verts: &'a [u32],
    /// Face of each instance.
    pub inst_face: &'a [u32],
    /// Adding delta of each instance.
    pub inst_add: &'a [u32],
    /// Deleting delta of each instance, or `NONE`.
    pub inst_del: &'a [u32],
    /// The snapshots: names, counts and annotations.
    pub snapshots: &'a [SnapshotReport],
}

impl SnapshotReport {
    /// Faces and dropped faces, as [`SessionParts::counts`] holds them.
    pub fn counts(&self) -> [u32; 2] {
        [self.faces as u32, self.dropped_degenerate as u32]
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
