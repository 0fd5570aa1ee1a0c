//! Sessions from version history: every committed version of one mesh file (following
//! renames), oldest first, as a session zip with the commit id, date and subject in each
//! sidecar. Identical consecutive versions are skipped and reported. Native only: it runs
//! the `git` command.

use std::io::Write;
use std::path::Path;
use std::process::Command;

/// One version taken into the session.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Version {
    /// Commit id.
    pub commit: String,
    /// Author date, ISO 8601.
    pub date: String,
    /// Commit subject.
    pub subject: String,
    /// The file's path in that commit.
    pub path: String,
}

/// What `from_git` wrote and skipped.
#[derive(Clone, Debug, Default)]
pub struct GitReport {
    /// Versions written as snapshots, oldest first.
    pub written: Vec<Version>,
    /// Versions skipped because they equal the previous one (e.g. a pure rename).
    pub skipped_identical: Vec<Version>,
}

fn git(repo: &Path, args: &[&str]) -> Result<Vec<u8>, String> {
    let out = Command::new("git")
        .arg("-C")
        .arg(repo)
        .args(args)
        .output()
        .map_err(|e| format!("could not run git ({e}); install git"))?;
    if !out.status.success() {
        return Err(format!(
            "{}: git {} failed: {}",
            repo.display(),
            args.first().copied().unwrap_or(""),
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    Ok(out.stdout)
}

/// The versions of `path` in `repo`, oldest first (renames followed).
pub fn versions(repo: &Path, path: &str) -> Result<Vec<Version>, String> {
    let log = git(
        repo,
        &[
            "log",
            "--follow",
            "--format=%x1e%H%x1f%aI%x1f%s",
            "--name-only",
            "--",
            path,
        ],
    )?;
    let text = String::from_utf8_lossy(&log);
    let mut out = Vec::new();
    for rec in text.split('\u{1e}').filter(|r| !r.trim().is_empty()) {
        let mut lines = rec.lines();
        let head = lines.next().unwrap_or("");
        let mut f = head.split('\u{1f}');
        let (Some(commit), Some(date), Some(subject)) = (f.next(), f.next(), f.next()) else {
            continue;
        };
        let Some(name) = lines.map(str::trim).find(|l| !l.is_empty()) else {
            continue; // a merge commit without its own change of the file
        };
        out.push(Version {
            commit: commit.to_string(),
            date: date.to_string(),
            subject: subject.to_string(),
            path: name.to_string(),
        });
    }
    out.reverse();
    if out.is_empty() {
        return Err(format!(
            "{}: '{path}' has no committed versions; give a path relative to the repository root",
            repo.display()
        ));
    }
    Ok(out)
}

/// Writes the session zip for `path` in `repo` to `out`.
pub fn from_git(
    repo: &Path,
    path: &str,
    out: impl Write + std::io::Seek,
) -> Result<GitReport, String> {
    let versions = versions(repo, path)?;
    let mut report = GitReport::default();
    let mut z = zip::ZipWriter::new(out);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .last_modified_time(zip::DateTime::default());
    let mut prev: Option<Vec<u8>> = None;
    for v in versions {
        let spec = format!("{}:{}", v.commit, v.path);
        let bytes = match git(repo, &["show", &spec]) {
            Ok(b) => b,
            Err(e) => return Err(format!("{spec}: could not read this version ({e})")),
        };
        if prev.as_deref() == Some(bytes.as_slice()) {
            report.skipped_identical.push(v);
            continue;
        }
        let k = report.written.len();
        let ext = v
            .path
            .rsplit_once('.')
            .map(|(_, e)| e.to_ascii_lowercase())
            .unwrap_or_else(|| "obj".into());
        let err = |e: zip::result::ZipError| format!("writing the session zip: {e}");
        z.start_file(format!("{k:04}.{ext}"), opts).map_err(err)?;
        z.write_all(&bytes)
            .map_err(|e| format!("writing the session zip: {e}"))?;
        let side = serde_json::json!({
            "tool": format!("git commit: {}", v.subject),
            "commit": v.commit, "date": v.date, "subject": v.subject, "path": v.path,
        });
        z.start_file(format!("{k:04}.json"), opts).map_err(err)?;
        z.write_all(side.to_string().as_bytes())
            .map_err(|e| format!("writing the session zip: {e}"))?;
        prev = Some(bytes);
        report.written.push(v);
    }
    z.finish()
        .map_err(|e| format!("writing the session zip: {e}"))?;
    Ok(report)
}
