//! Import errors: each names the file or entry, the line where it can, and what to do.

use crate::flow::FlowError;

/// Everything that can go wrong turning bytes into a session.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    /// The archive could not be opened or read.
    #[error("{file}: not a zip file, or an incomplete one ({detail}); check that the download or copy is complete, or give a .zip of snapshots")]
    Archive {
        /// Archive file name.
        file: String,
        /// What the zip reader said.
        detail: String,
    },
    /// One entry could not be read (truncated, corrupt, bad checksum).
    #[error("{entry}: could not be read from the archive ({detail}); the archive is damaged or incomplete")]
    Entry {
        /// Entry name.
        entry: String,
        /// What went wrong.
        detail: String,
    },
    /// Inflating went past the size limit.
    #[error("{entry}: {}, the limit for {scope} (a zip bomb, or a session larger than allowed); if the file is trusted, open it with the command-line tool and raise the limit ({})", what_inflates(scope, *limit_mib), limit_flag(scope))]
    TooLarge {
        /// Entry name.
        entry: String,
        /// The limit in MiB.
        limit_mib: u64,
        /// "one entry" or "the whole archive".
        scope: &'static str,
    },
    /// A mesh file could not be parsed.
    #[error("{entry}{}: {detail}", line.map(|l| format!(", line {l}")).unwrap_or_default())]
    Parse {
        /// Entry or file name.
        entry: String,
        /// 1-based line, for text formats.
        line: Option<usize>,
        /// What was wrong and what to do.
        detail: String,
    },
    /// Reading a file or folder failed.
    #[error("{path}: {detail}")]
    Io {
        /// The path.
        path: String,
        /// The OS error.
        detail: String,
    },
    /// A `.3dflow` bundle could not be opened (damaged, truncated, of another version).
    #[error("{file}: {detail}")]
    Bundle {
        /// The bundle's file name.
        file: String,
        /// What is wrong and what to do.
        detail: String,
    },
    /// The archive, folder or files hold no mesh snapshot.
    #[error("{file}: no mesh snapshots found{}: add .obj, .gltf, .glb, .ply or .stl files to the archive or folder", if *.skipped > 0 { format!(" (only {} other file{})", skipped, if *skipped == 1 { "" } else { "s" }) } else { " (it is empty)".to_string() })]
    NoSnapshots {
        /// The archive or folder (or the dropped file).
        file: String,
        /// Entries that are not snapshots.
        skipped: usize,
    },
    /// Every snapshot read is empty: nothing to show.
    #[error("{file}: no faces in {}; check that the files are meshes with faces (points and lines alone are not read)", if *.snapshots == 1 { "its one snapshot".to_string() } else { format!("any of its {snapshots} snapshots") })]
    NoFaces {
        /// The archive or folder (or the dropped file).
        file: String,
        /// Snapshots read.
        snapshots: usize,
    },
    /// The engine rejected the input.
    #[error(transparent)]
    Flow(#[from] FlowError),
}

/// A message on one line: whitespace runs become one space, and the "Error:" prefixes
/// some readers put inside their messages are dropped.
pub fn one_line(s: &str) -> String {
    let words: Vec<&str> = s
        .split_whitespace()
        .filter(|w| !w.eq_ignore_ascii_case("error:"))
        .collect();
    words.join(" ")
}

/// What went past the limit named by `scope`: the entry, or the archive with it.
fn what_inflates(scope: &str, limit_mib: u64) -> String {
    if scope == ONE_ENTRY {
        format!("inflates to more than {limit_mib} MiB")
    } else {
        format!("with this entry the archive inflates to more than {limit_mib} MiB in all")
    }
}

/// The command-line flag that raises the limit named by `scope`.
fn limit_flag(scope: &str) -> &'static str {
    if scope == ONE_ENTRY {
        "--max-entry-mib"
    } else {
        "--max-inflated-mib"
    }
}

/// The scope of the per-entry inflation cap, as [`ImportError::TooLarge`] names it.
pub const ONE_ENTRY: &str = "one entry";
/// The scope of the whole-archive inflation cap.
pub const WHOLE_ARCHIVE: &str = "the whole archive";

/// The zip reader's words for what is wrong, in plain words.
pub fn plain_zip_detail(detail: &str) -> String {
    let d = detail.to_ascii_lowercase();
    if d.contains("eocd") || d.contains("end of central directory") {
        "its table of contents, at the end of the file, is missing".into()
    } else if d.contains("invalid zip header") || d.contains("invalid local file header") {
        "an entry's header is damaged".into()
    } else if d.contains("unexpected eof") || d.contains("failed to fill whole buffer") {
        "the file ends too early".into()
    } else {
        detail.to_string()
    }
}

impl ImportError {
    /// The same error with the entry it names qualified by the archive or folder it is
    /// in (`where_` maps an entry name to, e.g., `session.zip › 1.obj`).
    pub fn qualified(mut self, where_: impl Fn(&str) -> String) -> ImportError {
        match &mut self {
            ImportError::Entry { entry, .. }
            | ImportError::TooLarge { entry, .. }
            | ImportError::Parse { entry, .. } => *entry = where_(entry),
            _ => {}
        }
        self
    }

    /// A parse error; the detail is put on one line (a reader's own message may span
    /// several, with tabs and its own "Error:" prefixes).
    pub fn parse(entry: &str, line: Option<usize>, detail: impl Into<String>) -> ImportError {
        ImportError::Parse {
            entry: entry.to_string(),
            line,
            detail: one_line(&detail.into()),
        }
    }
}
