//! Import errors: each names the file or entry, the line where it can, and what to do.

use crate::flow::FlowError;

/// Everything that can go wrong turning bytes into a session.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    /// The archive could not be opened or read.
    #[error("{file}: not a readable zip archive ({detail}); check that the download or copy is complete")]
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
    #[error("{entry}: inflates to more than {limit_mib} MiB, the limit for {scope} (a zip bomb, or a session larger than allowed); raise the limit (--max-inflated-mib) if the file is trusted")]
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
    /// The engine rejected the input.
    #[error(transparent)]
    Flow(#[from] FlowError),
}

impl ImportError {
    /// A parse error.
    pub fn parse(entry: &str, line: Option<usize>, detail: impl Into<String>) -> ImportError {
        ImportError::Parse {
            entry: entry.to_string(),
            line,
            detail: detail.into(),
        }
    }
}
