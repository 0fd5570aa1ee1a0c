//! The worker's memory budget: a wasm32 memory holds at most 4 GiB, and a worker that
//! grows past it dies. The worker refuses, before reading, a snapshot too big to parse
//! within the budget, and stops once its memory passes the budget, saying how far it got
//! and what to do instead (native, so that the messages are tested).

use crate::flow::{Phase, Progress};
use crate::io::archive::{classify, EntryKind, Limits};
use crate::io::Source;
use crate::words::count;

/// The most wasm memory the worker lets itself use, bytes: three quarters of the 4 GiB
/// a wasm32 memory can hold, the rest kept for what follows (the session sent to the
/// page, the summary's tables). Past it the worker stops with [`over_budget`].
pub const MEMORY_BUDGET: u64 = 3 << 30;

/// A parsed snapshot takes about this many times its text: positions as f64 and faces
/// beside the text, and the previous snapshot's faces kept for the diff.
const PARSE_FACTOR: u64 = 4;

fn gib(b: u64) -> String {
    format!("{:.1} GiB", b as f64 / (1u64 << 30) as f64)
}

/// Refuses, before reading, a snapshot that alone would not fit `budget` (its inflated
/// size, from the zip's directory). One past the reader's own cap on an entry is left to
/// the reader, which refuses it as a zip bomb.
pub fn check_entries(source: &mut Source, budget: u64) -> Result<(), String> {
    let meshes: Vec<String> = source
        .entries()
        .iter()
        .filter(|e| matches!(classify(e), EntryKind::Mesh(_)))
        .cloned()
        .collect();
    let cap = Limits::default().entry_bytes;
    for e in meshes {
        let Some(size) = source.entry_size(&e).filter(|&s| s <= cap) else {
            continue;
        };
        if size.saturating_mul(PARSE_FACTOR) > budget {
            return Err(format!(
                "{} inflates to {} MiB: one snapshot that size needs more memory than the \
                 page may use ({}). Summarize the session with the command-line tool \
                 instead: threedflow summarize {} -o summary.json",
                source.describe(&e),
                size >> 20,
                gib(budget),
                source.name()
            ));
        }
    }
    Ok(())
}

/// "x.zip needs more memory than the page may use…": how far it got, what it used, and
/// what to do instead.
pub fn over_budget(file: &str, at: Progress, used: u64, budget: u64) -> String {
    let at = match at.phase {
        Phase::Reading => format!(
            "after {} of {}",
            count(at.done as usize, "snapshot"),
            at.total
        ),
        p => format!("while {}", p.label()),
    };
    format!(
        "{file} needs more memory than the page may use: {} in use {at} (the limit is {}). \
         Summarize it with the command-line tool instead: threedflow summarize {file} -o \
         summary.json",
        gib(used),
        gib(budget)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_snapshot_too_big_to_parse_is_refused_before_reading() {
        let files = |n: usize| {
            Source::files(
                "3 files",
                vec![
                    ("1.obj".into(), vec![b'v'; 10]),
                    ("2.obj".into(), vec![b'v'; n]),
                    ("notes.txt".into(), vec![0; 1000]),
                ],
            )
        };
        assert!(check_entries(&mut files(20), 100).is_ok(), "80 ≤ 100");
        let e = check_entries(&mut files(30), 100).expect_err("120 > 100");
        assert!(
            e.starts_with("2.obj inflates to 0 MiB") && e.contains("threedflow summarize 3 files"),
            "{e}"
        );
        // What is not a snapshot does not count.
        assert!(check_entries(&mut files(1), 200).is_ok());
    }

    #[test]
    fn past_the_budget_the_message_says_how_far_and_what_to_do() {
        let at = Progress {
            phase: Phase::Reading,
            done: 812,
            total: 2118,
        };
        let m = over_budget("alien.zip", at, 3 << 30, 3 << 30);
        assert_eq!(
            m,
            "alien.zip needs more memory than the page may use: 3.0 GiB in use after 812 \
             snapshots of 2118 (the limit is 3.0 GiB). Summarize it with the command-line \
             tool instead: threedflow summarize alien.zip -o summary.json"
        );
        let g = Progress {
            phase: Phase::Graph,
            done: 1,
            total: 9,
        };
        assert!(over_budget("a.zip", g, 1, 2).contains("while building the dependency graph"));
    }
}
