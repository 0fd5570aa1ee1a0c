//! Bytes ↔ sessions: archives and folders ([`archive`]), one reader per mesh format,
//! sidecars, and the summary file. Knows nothing of the UI.

pub mod addon;
pub mod archive;
pub mod bundle;
pub mod error;
pub mod gif;
#[cfg(not(target_arch = "wasm32"))]
pub mod git_history;
pub mod glb;
pub mod gltf;
pub mod natural;
pub mod obj;
pub mod obj_lines;
pub mod ply;
pub mod reader;
pub mod session_bin;
pub mod sidecar;
pub mod stl;
pub mod summary_json;
pub mod webm;

pub use archive::{classify, EntryKind, Limits, MeshFormat, Source};
pub use error::ImportError;
pub use reader::{
    parse_snapshot, parse_snapshot_after, InTurn, LastObj, Parsed, ParsedSnapshot, SessionReader,
    KEPT_TEXT,
};

use crate::flow::{Control, PolyMesh, Session};

/// What reading a source found besides the snapshots.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct ImportSummary {
    /// Entries that are not meshes or sidecars (skipped).
    pub skipped: Vec<String>,
    /// Sidecars without a snapshot of the same name.
    pub orphan_sidecars: Vec<String>,
    /// Bytes read (inflated).
    pub bytes_read: u64,
}

/// Parses one mesh entry by its format.
pub fn read_mesh(
    source: &mut Source,
    entry: &str,
    format: MeshFormat,
    bytes: &[u8],
) -> Result<PolyMesh, ImportError> {
    match format {
        MeshFormat::Obj => obj::read_obj(entry, bytes),
        MeshFormat::Stl => stl::read_stl(entry, bytes),
        MeshFormat::Ply => ply::read_ply(entry, bytes),
        MeshFormat::Gltf | MeshFormat::Glb => {
            gltf::read_gltf(entry, bytes, &mut |p| source.read(p))
        }
    }
}

/// Reads every snapshot of `source` in natural order and diffs them into a session,
/// holding at most one parsed snapshot (plus the previous one's face list) at a time,
/// and on each parsing thread the last OBJ it read (up to [`KEPT_TEXT`]).
pub fn read_session(
    source: &mut Source,
    control: &mut Control<'_>,
) -> Result<(Session, ImportSummary), ImportError> {
    let mut reader = SessionReader::new(source)?;
    #[cfg(not(target_arch = "wasm32"))]
    {
        // Inflate and parse on other threads while this one diffs: two at once, each on
        // its own handle of the archive (entry k on thread k mod 2), where the source can
        // be opened twice (a zip file, a folder); else one. This thread takes them back
        // in order.
        let mut second = source.second_handle();
        let meshes = reader.snapshots().to_vec();
        std::thread::scope(|scope| -> Result<(), ImportError> {
            let mut handles: Vec<&mut Source> = vec![&mut *source];
            if let Some(s) = second.as_mut() {
                handles.push(s);
            }
            let n = handles.len();
            let meshes = &meshes;
            let mut rxs = Vec::new();
            for (t, src) in handles.into_iter().enumerate() {
                let (tx, rx) = std::sync::mpsc::sync_channel::<Parsed>(2);
                rxs.push(rx);
                scope.spawn(move || {
                    let mut turn = InTurn::default();
                    for (entry, format) in meshes.iter().skip(t).step_by(n) {
                        let r = turn.parse(src, entry, *format);
                        let stop = r.is_err();
                        if tx.send(r).is_err() || stop {
                            return;
                        }
                    }
                });
            }
            while !reader.done() {
                // A thread that stopped on an error sent it last: it arrives in order.
                let Ok(parsed) = rxs[reader.next() % n].recv() else {
                    break;
                };
                reader.push(parsed, control)?;
            }
            Ok(())
        })?;
    }
    #[cfg(target_arch = "wasm32")]
    {
        let mut turn = InTurn::default();
        while !reader.done() {
            let (entry, format) = reader.snapshots()[reader.next()].clone();
            let parsed = turn.parse(source, &entry, format);
            reader.push(parsed, control)?;
        }
    }
    reader.finish(control)
}
