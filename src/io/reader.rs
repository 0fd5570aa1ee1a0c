//! A session read in order, one parsed snapshot at a time, whichever thread or worker
//! parsed it: [`parse_snapshot`] inflates and parses one entry (and reads its sidecar's
//! bytes), [`SessionReader`] takes them back in natural order and diffs them.

use super::archive::{self, classify, EntryKind, MeshFormat, Source};
use super::error::ImportError;
use super::obj_lines::{self, ObjLines};
use super::{obj, read_mesh, sidecar, ImportSummary};
use crate::flow::{Control, Phase, PolyMesh, Session, SessionBuilder};

/// One snapshot entry as read: its mesh parsed, its sidecar's bytes if it has one (parsed
/// in order, by [`SessionReader::push`]), and the bytes its mesh inflated to.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ParsedSnapshot {
    /// The entry's name in the archive or folder.
    pub entry: String,
    /// Its mesh.
    pub mesh: PolyMesh,
    /// Its sidecar: the sidecar's name and bytes.
    pub sidecar: Option<(String, Vec<u8>)>,
    /// Bytes the mesh entry inflated to.
    pub bytes: u64,
}

/// One snapshot as read, or why it could not be.
pub type Parsed = Result<ParsedSnapshot, ImportError>;

/// Reads and parses one snapshot entry and reads its sidecar; an error names the archive
/// or folder the entry is in.
pub fn parse_snapshot(source: &mut Source, entry: &str, format: MeshFormat) -> Parsed {
    parse_inner(source, entry, format).map_err(|e| e.qualified(|n| source.describe(n)))
}

fn parse_inner(source: &mut Source, entry: &str, format: MeshFormat) -> Parsed {
    let bytes = source.read(entry)?;
    let n = bytes.len() as u64;
    let mesh = read_mesh(source, entry, format, &bytes)?;
    drop(bytes);
    parsed_with_sidecar(source, entry, mesh, n)
}

/// The OBJ a thread that parses a session's snapshots in turn read last: its text's lines
/// and the mesh read from it.
pub type LastObj<'a> = (&'a ObjLines, &'a PolyMesh);

/// [`parse_snapshot`] for a thread that parses a session's snapshots in turn and keeps
/// the last OBJ it read (`before`): an OBJ is parsed only where its text differs from
/// that one's (`obj_lines`), and comes with its text's lines, to keep for the next.
pub fn parse_snapshot_after(
    source: &mut Source,
    entry: &str,
    format: MeshFormat,
    before: Option<LastObj<'_>>,
) -> Result<(ParsedSnapshot, Option<ObjLines>), ImportError> {
    if format != MeshFormat::Obj {
        return parse_snapshot(source, entry, format).map(|p| (p, None));
    }
    let inner = |source: &mut Source| {
        let bytes = source.read(entry)?;
        let n = bytes.len() as u64;
        let read = match before {
            Some((lines, mesh)) => obj_lines::read_obj_after(bytes, lines, mesh),
            None => Err(bytes),
        };
        // Else the whole text, with its lines where the fast path reads it.
        let (mesh, lines) = match read.or_else(obj_lines::read_obj_lines) {
            Ok((mesh, lines)) => (mesh, Some(lines)),
            Err(bytes) => (obj::read_obj_tobj(entry, &bytes)?, None),
        };
        Ok((parsed_with_sidecar(source, entry, mesh, n)?, lines))
    };
    inner(source).map_err(|e: ImportError| e.qualified(|n| source.describe(n)))
}

/// The longest OBJ text a parsing thread keeps to read the next one against.
pub const KEPT_TEXT: usize = 64 << 20;

/// A thread parsing a session's snapshots in turn: it keeps the last OBJ it read (its
/// text's lines, up to [`KEPT_TEXT`], and its mesh), so that the next is parsed only
/// where its text differs ([`parse_snapshot_after`]).
#[derive(Default)]
pub struct InTurn {
    last: Option<(ObjLines, PolyMesh)>,
}

impl InTurn {
    /// [`parse_snapshot`] for the next snapshot of this thread's turn.
    pub fn parse(&mut self, source: &mut Source, entry: &str, format: MeshFormat) -> Parsed {
        let last = self.last.take();
        let before = last.as_ref().map(|(lines, mesh)| (lines, mesh));
        let (p, lines) = parse_snapshot_after(source, entry, format, before)?;
        self.last = (lines.filter(|l| l.len() <= KEPT_TEXT)).map(|l| (l, p.mesh.clone()));
        Ok(p)
    }
}

/// The snapshot `entry` read as `mesh` from `n` bytes, with its sidecar's bytes.
fn parsed_with_sidecar(source: &mut Source, entry: &str, mesh: PolyMesh, n: u64) -> Parsed {
    let side = archive::sidecar_path(entry);
    let sidecar = if source.contains(&side) {
        let b = source.read(&side)?;
        Some((side, b))
    } else {
        None
    };
    Ok(ParsedSnapshot {
        entry: entry.to_string(),
        mesh,
        sidecar,
        bytes: n,
    })
}

/// Diffs snapshots into a session in natural order, holding none of them: the plan (which
/// entries are snapshots, which are skipped), then each parsed snapshot in turn.
pub struct SessionReader {
    file: String,
    snapshots: Vec<(String, MeshFormat)>,
    summary: ImportSummary,
    builder: SessionBuilder,
    next: usize,
    /// The most bytes the snapshots may inflate to together, when the sources they are
    /// read from cannot count them together (each helper worker has its own).
    total_limit: Option<u64>,
}

impl SessionReader {
    /// The plan for `source`: its snapshots in natural order, the entries skipped, the
    /// sidecars without a snapshot. An error when it has no snapshot.
    pub fn new(source: &Source) -> Result<SessionReader, ImportError> {
        let entries = source.entries();
        let mut summary = ImportSummary::default();
        let snapshots: Vec<(String, MeshFormat)> = entries
            .iter()
            .filter_map(|e| match classify(e) {
                EntryKind::Mesh(f) => Some((e.clone(), f)),
                _ => None,
            })
            .collect();
        let sidecars: std::collections::HashSet<String> = snapshots
            .iter()
            .map(|(m, _)| archive::sidecar_path(m))
            .collect();
        for e in entries {
            match classify(e) {
                EntryKind::Other => summary.skipped.push(e.clone()),
                EntryKind::Sidecar if !sidecars.contains(e) => {
                    summary.orphan_sidecars.push(e.clone())
                }
                _ => {}
            }
        }
        if snapshots.is_empty() {
            return Err(ImportError::NoSnapshots {
                file: source.name().to_string(),
                skipped: summary.skipped.len() + summary.orphan_sidecars.len(),
            });
        }
        Ok(SessionReader {
            file: source.name().to_string(),
            snapshots,
            summary,
            builder: SessionBuilder::new(),
            next: 0,
            total_limit: None,
        })
    }

    /// The snapshot entries in the order they are diffed.
    pub fn snapshots(&self) -> &[(String, MeshFormat)] {
        &self.snapshots
    }

    /// The index (in [`Self::snapshots`]) of the snapshot [`Self::push`] takes next.
    pub fn next(&self) -> usize {
        self.next
    }

    /// Refuses the snapshot that takes the bytes read past `limit` (the whole archive's
    /// limit, counted here when several sources each count only their own).
    pub fn limit_total(&mut self, limit: u64) {
        self.total_limit = Some(limit);
    }

    /// Bytes the snapshots diffed so far inflated to.
    pub fn bytes_read(&self) -> u64 {
        self.summary.bytes_read
    }

    /// True once every snapshot is in.
    pub fn done(&self) -> bool {
        self.next == self.snapshots.len()
    }

    /// Diffs the next snapshot in (or stops on its error), reporting progress first.
    pub fn push(&mut self, parsed: Parsed, control: &mut Control<'_>) -> Result<(), ImportError> {
        self.report(control)?;
        self.diff(&parsed?)
    }

    /// [`SessionReader::push`] for a snapshot the caller keeps (the worker rebuilds the
    /// next snapshot from it).
    pub fn push_kept(
        &mut self,
        p: &ParsedSnapshot,
        control: &mut Control<'_>,
    ) -> Result<(), ImportError> {
        self.report(control)?;
        self.diff(p)
    }

    fn report(&self, control: &mut Control<'_>) -> Result<(), ImportError> {
        let total = self.snapshots.len() as u64;
        Ok(control.report(Phase::Reading, self.next as u64, total)?)
    }

    fn diff(&mut self, p: &ParsedSnapshot) -> Result<(), ImportError> {
        let (annotation, warning) = match &p.sidecar {
            Some((side, bytes)) => match sidecar::read_sidecar(side, bytes) {
                Ok(a) => (Some(a), None),
                Err(w) => (None, Some(w)),
            },
            None => (None, None),
        };
        self.summary.bytes_read += p.bytes;
        if let Some(limit) = self.total_limit.filter(|&l| self.summary.bytes_read > l) {
            return Err(ImportError::TooLarge {
                entry: format!("{} (at {})", self.file, p.entry),
                limit_mib: limit >> 20,
                scope: super::error::WHOLE_ARCHIVE,
            });
        }
        self.builder.push(&p.entry, &p.mesh, annotation)?;
        if let Some(w) = warning {
            self.builder.warn_last(w);
        }
        self.next += 1;
        Ok(())
    }

    /// The session, once every snapshot is in (the reader is left empty); an error when
    /// it has no face.
    pub fn finish(
        &mut self,
        control: &mut Control<'_>,
    ) -> Result<(Session, ImportSummary), ImportError> {
        let total = self.snapshots.len() as u64;
        control.report(Phase::Reading, total, total)?;
        let session = std::mem::take(&mut self.builder).finish()?;
        if session.num_faces() == 0 {
            return Err(ImportError::NoFaces {
                file: self.file.clone(),
                snapshots: session.num_deltas(),
            });
        }
        Ok((session, std::mem::take(&mut self.summary)))
    }
}
