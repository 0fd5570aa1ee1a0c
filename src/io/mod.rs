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
pub mod ply;
pub mod session_bin;
pub mod sidecar;
pub mod stl;
pub mod summary_json;

pub use archive::{classify, EntryKind, Limits, MeshFormat, Source};
pub use error::ImportError;

use crate::flow::{Control, Phase, PolyMesh, Session, SessionBuilder};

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

/// One parsed snapshot: entry, mesh, sidecar, sidecar warning, bytes read.
type Parsed = Result<
    (
        String,
        PolyMesh,
        Option<crate::flow::Annotation>,
        Option<String>,
        u64,
    ),
    ImportError,
>;

/// Reads and parses one snapshot entry and its sidecar; an error names the archive or
/// folder the entry is in.
fn parse_entry(source: &mut Source, entry: &str, format: MeshFormat) -> Parsed {
    parse_entry_inner(source, entry, format).map_err(|e| e.qualified(|n| source.describe(n)))
}

fn parse_entry_inner(source: &mut Source, entry: &str, format: MeshFormat) -> Parsed {
    let bytes = source.read(entry)?;
    let n = bytes.len() as u64;
    let mesh = read_mesh(source, entry, format, &bytes)?;
    drop(bytes);
    let side = archive::sidecar_path(entry);
    let mut warning = None;
    let annotation = if source.contains(&side) {
        let b = source.read(&side)?;
        match sidecar::read_sidecar(&side, &b) {
            Ok(a) => Some(a),
            Err(w) => {
                warning = Some(w);
                None
            }
        }
    } else {
        None
    };
    Ok((entry.to_string(), mesh, annotation, warning, n))
}

/// Reads every snapshot of `source` in natural order and diffs them into a session,
/// holding at most one parsed snapshot (plus the previous one's face list) at a time.
pub fn read_session(
    source: &mut Source,
    control: &mut Control<'_>,
) -> Result<(Session, ImportSummary), ImportError> {
    let entries: Vec<String> = source.entries().to_vec();
    let mut summary = ImportSummary::default();
    let meshes: Vec<(String, MeshFormat)> = entries
        .iter()
        .filter_map(|e| match classify(e) {
            EntryKind::Mesh(f) => Some((e.clone(), f)),
            _ => None,
        })
        .collect();
    for e in &entries {
        match classify(e) {
            EntryKind::Other => summary.skipped.push(e.clone()),
            EntryKind::Sidecar => {
                let has_mesh = meshes.iter().any(|(m, _)| archive::sidecar_path(m) == *e);
                if !has_mesh {
                    summary.orphan_sidecars.push(e.clone());
                }
            }
            _ => {}
        }
    }
    if meshes.is_empty() {
        return Err(ImportError::NoSnapshots {
            file: source.name().to_string(),
            skipped: summary.skipped.len() + summary.orphan_sidecars.len(),
        });
    }
    let mut builder = SessionBuilder::new();
    let total = meshes.len() as u64;
    let mut bytes_read = 0u64;
    let mut push =
        |k: usize, parsed: Parsed, control: &mut Control<'_>| -> Result<(), ImportError> {
            control.report(Phase::Reading, k as u64, total)?;
            let (entry, mesh, annotation, warning, n) = parsed?;
            bytes_read += n;
            builder.push(&entry, &mesh, annotation)?;
            if let Some(w) = warning {
                builder.warn_last(w);
            }
            Ok(())
        };
    #[cfg(not(target_arch = "wasm32"))]
    {
        // Inflate and parse on other threads while this one diffs: two at once, each on
        // its own handle of the archive (entry k on thread k mod 2), where the source can
        // be opened twice (a zip file, a folder); else one. This thread takes them back
        // in order.
        let mut second = source.second_handle();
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
                    for (entry, format) in meshes.iter().skip(t).step_by(n) {
                        let r = parse_entry(src, entry, *format);
                        let stop = r.is_err();
                        if tx.send(r).is_err() || stop {
                            return;
                        }
                    }
                });
            }
            for k in 0..meshes.len() {
                // A thread that stopped on an error sent it last: it arrives in order.
                let Ok(parsed) = rxs[k % n].recv() else {
                    break;
                };
                push(k, parsed, control)?;
            }
            Ok(())
        })?;
    }
    #[cfg(target_arch = "wasm32")]
    for (k, (entry, format)) in meshes.iter().enumerate() {
        let parsed = parse_entry(source, entry, *format);
        push(k, parsed, control)?;
    }
    control.report(Phase::Reading, total, total)?;
    summary.bytes_read = bytes_read;
    let session = builder.finish()?;
    if session.num_faces() == 0 {
        return Err(ImportError::NoFaces {
            file: source.name().to_string(),
            snapshots: session.num_deltas(),
        });
    }
    Ok((session, summary))
}
