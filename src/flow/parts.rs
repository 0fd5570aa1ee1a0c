//! A [`Session`] assembled from its columns, and taken apart into them ([`SessionParts`],
//! for moving it between the worker and the page), with every index checked.

use super::error::FlowError;
use super::geometry::polygon_area;
use super::session::{Session, NONE};
use super::snapshot::{Annotation, SnapshotReport};
use glam::DVec3;

impl Session {
    #[allow(clippy::too_many_arguments)]
    pub(super) fn assemble(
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
