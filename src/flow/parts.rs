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

/// Appends the values `next` gives for the next indices of `dst` (its length is where it
/// resumes), at most `work` of them, until it holds `total`; true once it does. What each
/// slice of an [`Assembly`] (and of `io::session_bin::Decoding`) is made of.
pub(crate) fn fill_with<T, I: Iterator<Item = T>>(
    dst: &mut Vec<T>,
    total: usize,
    work: &mut usize,
    next: impl FnOnce(std::ops::Range<usize>) -> I,
) -> bool {
    let start = dst.len();
    let end = total.min(start.saturating_add(*work));
    dst.extend(next(start..end));
    *work -= end - start;
    dst.len() == total
}

/// [`fill_with`] `f(i)` for each index.
fn fill<T>(dst: &mut Vec<T>, total: usize, work: &mut usize, f: impl FnMut(usize) -> T) -> bool {
    fill_with(dst, total, work, |r| r.map(f))
}

/// Runs `f(i)` for the next indices from `*at`, at most `work` of them, until `total`;
/// `Ok(true)` once every index passed, the first error otherwise.
fn scan<E>(
    at: &mut usize,
    total: usize,
    work: &mut usize,
    mut f: impl FnMut(usize) -> Result<(), E>,
) -> Result<bool, E> {
    let end = total.min(at.saturating_add(*work));
    for i in *at..end {
        f(i)?;
    }
    *work -= end - *at;
    *at = end;
    Ok(end == total)
}

/// Normalizing [`Columns`] into a [`Session`] (ALGORITHM.md §2: positions into the unit
/// box, each face's area), a slice at a time.
struct Normalizing {
    c: Columns,
    /// Vertices whose bounds are taken.
    bounded: usize,
    lo: [f64; 3],
    hi: [f64; 3],
    /// Where the bounds put the positions, once taken: the box's smallest corner and
    /// its largest side.
    frame: Option<(DVec3, f64)>,
    positions: Vec<DVec3>,
    face_area: Vec<f64>,
    pts: Vec<DVec3>,
}

impl Normalizing {
    fn new(c: Columns) -> Normalizing {
        Normalizing {
            positions: Vec::with_capacity(c.verts.len()),
            face_area: Vec::with_capacity(c.faces.len()),
            c,
            bounded: 0,
            lo: [f64::INFINITY; 3],
            hi: [f64::NEG_INFINITY; 3],
            frame: None,
            pts: Vec::new(),
        }
    }

    /// At most about `work` more items done; true once the session can be made.
    fn step(&mut self, work: &mut usize) -> bool {
        let verts = &self.c.verts;
        let (lo, hi) = (&mut self.lo, &mut self.hi);
        let Ok(bounded) = scan(&mut self.bounded, verts.len(), work, |i| {
            let p = verts[i];
            for k in 0..3 {
                lo[k] = super::geometry::min(lo[k], p[k] as f64);
                hi[k] = super::geometry::max(hi[k], p[k] as f64);
            }
            Ok::<(), std::convert::Infallible>(())
        });
        if !bounded {
            return false;
        }
        let (min, extent) = *self.frame.get_or_insert_with(|| {
            if verts.is_empty() {
                (DVec3::ZERO, 1.0)
            } else {
                let ext = (0..3).map(|k| hi[k] - lo[k]).fold(0.0f64, f64::max);
                (DVec3::from(*lo), if ext > 0.0 { ext } else { 1.0 })
            }
        });
        if !fill(&mut self.positions, verts.len(), work, |i| {
            let p = verts[i];
            (DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64) - min) / extent
        }) {
            return false;
        }
        let (faces, positions, pts) = (&self.c.faces, &self.positions, &mut self.pts);
        fill(&mut self.face_area, faces.len(), work, |f| {
            pts.clear();
            pts.extend(faces.get(f).iter().map(|&v| positions[v as usize]));
            polygon_area(pts)
        })
    }

    /// The session, once [`Normalizing::step`] said so.
    fn finish(self) -> Session {
        let (normalize_min, normalize_extent) = self.frame.unwrap_or((DVec3::ZERO, 1.0));
        let Columns {
            verts,
            faces,
            inst_face,
            inst_add,
            inst_del,
            adds,
            dels,
            reports,
        } = self.c;
        Session {
            raw_positions: verts,
            positions: self.positions,
            normalize_min,
            normalize_extent,
            faces,
            face_area: self.face_area,
            inst_face,
            inst_add,
            inst_del,
            adds,
            dels,
            snapshots: reports,
        }
    }
}

impl Session {
    /// Normalizes the positions (ALGORITHM.md §2) and computes each face's area.
    pub(super) fn assemble(c: Columns) -> Session {
        let mut n = Normalizing::new(c);
        let mut work = usize::MAX;
        let done = n.step(&mut work);
        debug_assert!(done, "unbounded work normalizes in one step");
        n.finish()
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
    /// [`Assembly`] does the same a slice at a time.
    pub fn from_parts(p: SessionParts) -> Result<Session, FlowError> {
        let mut a = Assembly::new(p)?;
        loop {
            if let Some(s) = a.step(usize::MAX)? {
                return Ok(s);
            }
        }
    }
}

/// A session rebuilt from its columns a slice at a time, every index checked: what
/// [`Session::from_parts`] does in one go, split so that the page's thread can do it
/// between frames (each [`Assembly::step`] does about as much work as it is given).
pub struct Assembly {
    stage: Stage,
}

enum Stage {
    Checking(Box<Checking>),
    Normalizing(Box<Normalizing>),
    Done,
}

/// The columns' indices checked, and the per-delta lists counted, then filled.
struct Checking {
    p: SessionParts,
    /// Faces whose offsets were checked, face-vertex items checked, instances checked
    /// (and counted), instances placed in their deltas' lists.
    faces_checked: usize,
    items_checked: usize,
    instances_checked: usize,
    instances_placed: usize,
    /// Instances each delta adds and deletes, counted; then where each list starts
    /// (`n + 1` offsets) and where its next item goes.
    add_start: Vec<u32>,
    del_start: Vec<u32>,
    add_next: Vec<u32>,
    del_next: Vec<u32>,
    add_items: Vec<u32>,
    del_items: Vec<u32>,
}

fn malformed(what: &str) -> FlowError {
    FlowError::Malformed {
        snapshot: "(session data)".into(),
        what: what.to_string(),
    }
}

impl Assembly {
    /// Starts from the columns; the checks that need no pass over them are made here.
    pub fn new(p: SessionParts) -> Result<Assembly, FlowError> {
        let n = p.names.len();
        if n == 0 {
            return Err(FlowError::NoSnapshots);
        }
        if p.face_start.first() != Some(&0)
            || p.face_start.last().map(|&e| e as usize) != Some(p.face_verts.len())
        {
            return Err(malformed("face table is inconsistent"));
        }
        let ni = p.inst_face.len();
        if p.inst_add.len() != ni || p.inst_del.len() != ni || p.counts.len() != n {
            return Err(malformed("instance columns differ in length"));
        }
        Ok(Assembly {
            stage: Stage::Checking(Box::new(Checking {
                p,
                faces_checked: 0,
                items_checked: 0,
                instances_checked: 0,
                instances_placed: 0,
                add_start: vec![0; n + 1],
                del_start: vec![0; n + 1],
                add_next: Vec::new(),
                del_next: Vec::new(),
                add_items: Vec::new(),
                del_items: Vec::new(),
            })),
        })
    }

    /// About `work` more items checked, copied or computed; the session once it is made,
    /// or the first column found wrong.
    pub fn step(&mut self, work: usize) -> Result<Option<Session>, FlowError> {
        let mut work = work.max(1);
        loop {
            match &mut self.stage {
                Stage::Checking(c) => {
                    if !c.step(&mut work)? {
                        return Ok(None);
                    }
                    let Stage::Checking(c) = std::mem::replace(&mut self.stage, Stage::Done) else {
                        unreachable!("the stage was Checking just above")
                    };
                    self.stage = Stage::Normalizing(Box::new(Normalizing::new(c.finish())));
                }
                Stage::Normalizing(n) => {
                    if !n.step(&mut work) {
                        return Ok(None);
                    }
                    let Stage::Normalizing(n) = std::mem::replace(&mut self.stage, Stage::Done)
                    else {
                        unreachable!("the stage was Normalizing just above")
                    };
                    return Ok(Some(n.finish()));
                }
                Stage::Done => return Err(malformed("the session was already assembled")),
            }
        }
    }
}

impl Checking {
    /// True once every index is checked and the per-delta lists are filled.
    fn step(&mut self, work: &mut usize) -> Result<bool, FlowError> {
        let p = &self.p;
        let n = p.names.len();
        let nf = p.face_start.len() - 1;
        let starts = &p.face_start;
        if !scan(&mut self.faces_checked, nf, work, |f| {
            if starts[f] <= starts[f + 1] && starts[f + 1] - starts[f] >= 3 {
                Ok(())
            } else {
                Err(malformed("face table is inconsistent"))
            }
        })? {
            return Ok(false);
        }
        let nv = p.raw_positions.len();
        let items = &p.face_verts;
        if !scan(&mut self.items_checked, items.len(), work, |k| {
            if (items[k] as usize) < nv {
                Ok(())
            } else {
                Err(malformed("face refers to a missing vertex"))
            }
        })? {
            return Ok(false);
        }
        let ni = p.inst_face.len();
        let (add_count, del_count) = (&mut self.add_start, &mut self.del_start);
        if !scan(&mut self.instances_checked, ni, work, |i| {
            let (f, a, d) = (p.inst_face[i], p.inst_add[i], p.inst_del[i]);
            if f as usize >= nf || a as usize >= n || (d != NONE && (d as usize >= n || d <= a)) {
                return Err(malformed("instance refers to a missing face or delta"));
            }
            add_count[a as usize + 1] += 1;
            if d != NONE {
                del_count[d as usize + 1] += 1;
            }
            Ok(())
        })? {
            return Ok(false);
        }
        if self.add_next.is_empty() {
            // The counts become offsets, and each list's first free place.
            for k in 0..n {
                self.add_start[k + 1] += self.add_start[k];
                self.del_start[k + 1] += self.del_start[k];
            }
            self.add_next = self.add_start[..n].to_vec();
            self.del_next = self.del_start[..n].to_vec();
            self.add_items = vec![0; self.add_start[n] as usize];
            self.del_items = vec![0; self.del_start[n] as usize];
        }
        let (add_next, del_next) = (&mut self.add_next, &mut self.del_next);
        let (add_items, del_items) = (&mut self.add_items, &mut self.del_items);
        scan(&mut self.instances_placed, ni, work, |i| {
            let a = &mut add_next[p.inst_add[i] as usize];
            add_items[*a as usize] = i as u32;
            *a += 1;
            let d = p.inst_del[i];
            if d != NONE {
                let d = &mut del_next[d as usize];
                del_items[*d as usize] = i as u32;
                *d += 1;
            }
            Ok::<(), FlowError>(())
        })
    }

    /// The checked columns, the per-delta lists made, for normalizing.
    fn finish(self) -> Columns {
        let p = self.p;
        let mut annotations = p.annotations;
        annotations.resize(p.names.len(), None);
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
        Columns {
            faces: Lists::from_checked(p.face_start, p.face_verts),
            verts: p.raw_positions,
            inst_face: p.inst_face,
            inst_add: p.inst_add,
            inst_del: p.inst_del,
            adds: Lists::from_checked(self.add_start, self.add_items),
            dels: Lists::from_checked(self.del_start, self.del_items),
            reports,
        }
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
