//! Where snapshots come from: a zip archive, a folder, or loose files (e.g. dropped in the
//! page). Entries are listed in natural order (ALGORITHM.md §1) and read one at a time, with a cap
//! on inflated bytes so that a zip bomb is stopped with a clear message.

use super::error::{plain_zip_detail, ImportError, ONE_ENTRY, WHOLE_ARCHIVE};
use super::natural::natural_cmp;
use std::io::{Read, Seek};
use std::path::{Path, PathBuf};

/// What kind of entry a name is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EntryKind {
    /// A supported mesh format.
    Mesh(MeshFormat),
    /// A JSON sidecar.
    Sidecar,
    /// Anything else (skipped, reported).
    Other,
    /// Ignored silently: folders, `__MACOSX/`, names starting with `.`.
    Ignored,
}

/// Supported mesh formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    /// Wavefront OBJ.
    Obj,
    /// glTF 2.0 JSON.
    Gltf,
    /// Binary glTF.
    Glb,
    /// Stanford PLY.
    Ply,
    /// STL.
    Stl,
}

/// Classifies an entry path.
pub fn classify(path: &str) -> EntryKind {
    if path.ends_with('/')
        || path
            .split('/')
            .any(|c| c == "__MACOSX" || c.starts_with('.'))
    {
        return EntryKind::Ignored;
    }
    let ext = path.rsplit_once('.').map(|(_, e)| e.to_ascii_lowercase());
    match ext.as_deref() {
        Some("obj") => EntryKind::Mesh(MeshFormat::Obj),
        Some("gltf") => EntryKind::Mesh(MeshFormat::Gltf),
        Some("glb") => EntryKind::Mesh(MeshFormat::Glb),
        Some("ply") => EntryKind::Mesh(MeshFormat::Ply),
        Some("stl") => EntryKind::Mesh(MeshFormat::Stl),
        Some("json") => EntryKind::Sidecar,
        _ => EntryKind::Other,
    }
}

/// The sidecar path for a snapshot path: same folder and stem, `.json`.
pub fn sidecar_path(path: &str) -> String {
    match path.rsplit_once('.') {
        Some((stem, _)) => format!("{stem}.json"),
        None => format!("{path}.json"),
    }
}

/// Caps on inflated bytes.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// Most bytes one entry may inflate to.
    pub entry_bytes: u64,
    /// Most bytes all entries together may inflate to.
    pub total_bytes: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            entry_bytes: 1 << 30,
            // Snapshots are read one at a time and dropped, so the total bounds the time
            // a hostile archive takes, not memory: the paper's alien session inflates to
            // 8.4 GB.
            total_bytes: 32 << 30,
        }
    }
}

/// A seekable byte stream (a file, bytes in memory, or in the page's worker a `Blob`
/// read a slice at a time). Natively it is `Send`: entries are inflated on a second
/// thread.
#[cfg(not(target_arch = "wasm32"))]
pub trait ReadSeek: Read + Seek + Send {}
#[cfg(not(target_arch = "wasm32"))]
impl<T: Read + Seek + Send> ReadSeek for T {}
/// A seekable byte stream (a file, bytes in memory, or in the page's worker a `Blob`
/// read a slice at a time).
#[cfg(target_arch = "wasm32")]
pub trait ReadSeek: Read + Seek {}
#[cfg(target_arch = "wasm32")]
impl<T: Read + Seek> ReadSeek for T {}

enum Backing {
    Zip(Box<zip::ZipArchive<Box<dyn ReadSeek>>>),
    Dir(PathBuf),
    Files(Vec<(String, Vec<u8>)>),
}

/// A set of named entries to read snapshots from.
pub struct Source {
    name: String,
    backing: Backing,
    entries: Vec<String>,
    limits: Limits,
    /// Bytes inflated so far, shared with the source's second handles.
    inflated: std::sync::Arc<std::sync::atomic::AtomicU64>,
    /// Where it can be opened again (a zip file or a folder on disk), for a second handle.
    origin: Option<PathBuf>,
}

fn normalize_name(n: &str) -> String {
    let n = n.replace('\\', "/");
    n.trim_start_matches("./").to_string()
}

/// The index of `entry` in a zip (stored as it is listed, or under `./`).
fn zip_index(z: &zip::ZipArchive<Box<dyn ReadSeek>>, entry: &str) -> Option<usize> {
    z.index_for_name(entry)
        .or_else(|| z.index_for_name(&format!("./{entry}")))
}

impl Source {
    /// A zip archive read from `reader`; `name` is used in messages.
    pub fn zip(name: &str, reader: Box<dyn ReadSeek>) -> Result<Source, ImportError> {
        let archive = zip::ZipArchive::new(reader).map_err(|e| ImportError::Archive {
            file: name.to_string(),
            detail: plain_zip_detail(&e.to_string()),
        })?;
        let mut entries: Vec<String> = Vec::new();
        for n in archive.file_names() {
            let n = n.map_err(|e| ImportError::Archive {
                file: name.to_string(),
                detail: plain_zip_detail(&e.to_string()),
            })?;
            let n = normalize_name(&n);
            if !n.ends_with('/') {
                entries.push(n);
            }
        }
        entries.sort_by(|a, b| natural_cmp(a, b));
        entries.dedup();
        Ok(Source {
            name: name.to_string(),
            backing: Backing::Zip(Box::new(archive)),
            entries,
            limits: Limits::default(),
            inflated: Default::default(),
            origin: None,
        })
    }

    /// A zip archive in memory.
    pub fn zip_bytes(name: &str, bytes: Vec<u8>) -> Result<Source, ImportError> {
        Source::zip(name, Box::new(std::io::Cursor::new(bytes)))
    }

    /// Loose files, e.g. several snapshots dropped at once.
    pub fn files(name: &str, files: Vec<(String, Vec<u8>)>) -> Source {
        let mut files: Vec<(String, Vec<u8>)> = files
            .into_iter()
            .map(|(n, b)| (normalize_name(&n), b))
            .collect();
        files.sort_by(|a, b| natural_cmp(&a.0, &b.0));
        let entries = files.iter().map(|(n, _)| n.clone()).collect();
        Source {
            name: name.to_string(),
            backing: Backing::Files(files),
            entries,
            limits: Limits::default(),
            inflated: Default::default(),
            origin: None,
        }
    }

    /// A folder, walked recursively; entry names are relative with `/` separators.
    pub fn dir(path: &Path) -> Result<Source, ImportError> {
        let mut entries = Vec::new();
        let mut stack = vec![PathBuf::new()];
        while let Some(rel) = stack.pop() {
            let abs = path.join(&rel);
            let rd = std::fs::read_dir(&abs).map_err(|e| ImportError::Io {
                path: abs.display().to_string(),
                detail: e.to_string(),
            })?;
            for ent in rd {
                let ent = ent.map_err(|e| ImportError::Io {
                    path: abs.display().to_string(),
                    detail: e.to_string(),
                })?;
                let name = ent.file_name().to_string_lossy().to_string();
                if name.starts_with('.') {
                    continue;
                }
                let r = rel.join(&name);
                let is_dir = ent.file_type().map(|t| t.is_dir()).unwrap_or(false);
                if is_dir {
                    stack.push(r);
                } else {
                    entries.push(r.to_string_lossy().replace('\\', "/"));
                }
            }
        }
        entries.sort_by(|a, b| natural_cmp(a, b));
        Ok(Source {
            name: path.display().to_string(),
            backing: Backing::Dir(path.to_path_buf()),
            entries,
            limits: Limits::default(),
            inflated: Default::default(),
            origin: Some(path.to_path_buf()),
        })
    }

    /// Opens a path: a folder, or a zip file.
    pub fn open(path: &Path) -> Result<Source, ImportError> {
        if path.is_dir() {
            return Source::dir(path);
        }
        let f = std::fs::File::open(path).map_err(|e| ImportError::Io {
            path: path.display().to_string(),
            detail: format!("{e}; give a .zip file or a folder of snapshots"),
        })?;
        let mut s = Source::zip(
            &path.display().to_string(),
            Box::new(std::io::BufReader::new(f)),
        )?;
        s.origin = Some(path.to_path_buf());
        Ok(s)
    }

    /// A second handle on the same zip file or folder (its own reader, the same limits,
    /// the bytes inflated counted together), so that two threads can inflate at once;
    /// none for bytes in memory or loose files.
    pub fn second_handle(&self) -> Option<Source> {
        let path = self.origin.as_ref()?;
        let mut s = Source::open(path).ok()?;
        // The same entries, or none: a file changed meanwhile is not read twice over.
        if s.entries != self.entries {
            return None;
        }
        s.limits = self.limits;
        s.inflated = self.inflated.clone();
        s.name = self.name.clone();
        Some(s)
    }

    /// Sets the inflation caps.
    pub fn with_limits(mut self, limits: Limits) -> Source {
        self.limits = limits;
        self
    }

    /// The source's name (file or folder).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// An entry's name as messages give it: qualified by the archive or folder it is in
    /// (`session.zip › 1.obj`, `folder/1.obj`); loose files keep their own names.
    pub fn describe(&self, entry: &str) -> String {
        match &self.backing {
            Backing::Zip(_) => format!("{} › {entry}", self.name),
            Backing::Dir(root) => root.join(entry).display().to_string(),
            Backing::Files(_) => entry.to_string(),
        }
    }

    /// Every entry, in natural order.
    pub fn entries(&self) -> &[String] {
        &self.entries
    }

    /// True when an entry of that name exists.
    pub fn contains(&self, entry: &str) -> bool {
        self.entries
            .binary_search_by(|e| natural_cmp(e, entry))
            .is_ok()
    }

    /// What an entry says it inflates to, bytes, before it is read: from a zip's central
    /// directory (a damaged or hostile archive may lie; reading still keeps to the
    /// limits), a file's size on disk, or a loose file's length.
    pub fn entry_size(&mut self, entry: &str) -> Option<u64> {
        match &mut self.backing {
            Backing::Zip(z) => {
                let idx = zip_index(z, entry)?;
                // The central directory's size: no seek to the entry's own header (a
                // read of the whole file, a chunk at a time, where the zip is a Blob).
                z.by_index_data(idx).ok().map(|f| f.size())
            }
            Backing::Dir(root) => std::fs::metadata(root.join(entry)).ok().map(|m| m.len()),
            Backing::Files(files) => files
                .iter()
                .find(|(n, _)| n == entry)
                .map(|(_, b)| b.len() as u64),
        }
    }

    /// Where a zip entry lies in the archive: its local header's offset, and how many
    /// bytes from there hold the header and the compressed data (the local header's
    /// extra field, which the central directory does not give, is allowed 1 KiB). For a
    /// reader that fetches what is about to be read rather than a fixed chunk. None
    /// outside a zip.
    pub fn entry_extent(&self, entry: &str) -> Option<(u64, u64)> {
        const LOCAL_HEADER: u64 = 30;
        const EXTRA_ALLOWED: u64 = 1024;
        match &self.backing {
            Backing::Zip(z) => {
                let idx = zip_index(z, entry)?;
                let f = z.by_index_data(idx).ok()?;
                let len = LOCAL_HEADER + f.name_raw().len() as u64 + EXTRA_ALLOWED;
                Some((f.header_start(), len.saturating_add(f.compressed_size())))
            }
            Backing::Dir(_) | Backing::Files(_) => None,
        }
    }

    /// Where a snapshot lies in the archive: its entry's extent and, when it has one, its
    /// sidecar's ([`Source::entry_extent`]), as [`crate::io::parse_snapshot`] reads them.
    /// Empty outside a zip.
    pub fn snapshot_extents(&self, entry: &str) -> Vec<(u64, u64)> {
        let side = sidecar_path(entry);
        let sidecar = self.contains(&side).then_some(side);
        std::iter::once(entry)
            .chain(sidecar.as_deref())
            .map_while(|e| self.entry_extent(e))
            .collect()
    }

    /// Reads one entry whole, within the limits.
    pub fn read(&mut self, entry: &str) -> Result<Vec<u8>, ImportError> {
        use std::sync::atomic::Ordering;
        let inflated = self.inflated.load(Ordering::Relaxed);
        let remaining = self.limits.total_bytes.saturating_sub(inflated);
        let cap = self.limits.entry_bytes.min(remaining);
        let scope = if cap == self.limits.entry_bytes {
            ONE_ENTRY
        } else {
            WHOLE_ARCHIVE
        };
        let too_large = || ImportError::TooLarge {
            entry: entry.to_string(),
            limit_mib: if scope == ONE_ENTRY {
                cap >> 20
            } else {
                self.limits.total_bytes >> 20
            },
            scope,
        };
        let bad = |e: std::io::Error| ImportError::Entry {
            entry: entry.to_string(),
            detail: plain_zip_detail(&e.to_string()),
        };
        let bytes = match &mut self.backing {
            Backing::Zip(z) => {
                let idx = zip_index(z, entry);
                let Some(idx) = idx else {
                    return Err(ImportError::Entry {
                        entry: entry.to_string(),
                        detail: "no such entry".into(),
                    });
                };
                let file = z.by_index(idx).map_err(|e| ImportError::Entry {
                    entry: entry.to_string(),
                    detail: plain_zip_detail(&e.to_string()),
                })?;
                if file.size() > cap {
                    return Err(too_large());
                }
                let mut out = Vec::with_capacity(file.size() as usize);
                file.take(cap + 1).read_to_end(&mut out).map_err(bad)?;
                out
            }
            Backing::Dir(root) => {
                let p = root.join(entry);
                let f = std::fs::File::open(&p).map_err(|e| ImportError::Io {
                    path: p.display().to_string(),
                    detail: e.to_string(),
                })?;
                let mut out = Vec::new();
                f.take(cap + 1)
                    .read_to_end(&mut out)
                    .map_err(|e| ImportError::Io {
                        path: p.display().to_string(),
                        detail: e.to_string(),
                    })?;
                out
            }
            Backing::Files(files) => match files.iter().find(|(n, _)| n == entry) {
                Some((_, b)) => b.clone(),
                None => {
                    return Err(ImportError::Entry {
                        entry: entry.to_string(),
                        detail: "no such entry".into(),
                    })
                }
            },
        };
        if bytes.len() as u64 > cap {
            return Err(too_large());
        }
        self.inflated
            .fetch_add(bytes.len() as u64, Ordering::Relaxed);
        Ok(bytes)
    }
}
