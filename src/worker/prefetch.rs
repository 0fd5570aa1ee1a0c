//! The file read for the helpers: each read of a dropped or picked file costs the browser
//! about a millisecond of CPU besides its bytes (BENCHMARKS.md), and a helper reading its
//! own snapshot and sidecar made two reads of a few hundred kilobytes a snapshot. So the
//! reading worker reads a window of the snapshots that come next in one go and hands
//! each helper its snapshot's parts with the request; a helper reads from the file
//! itself only what falls outside them. Where the windows go is planned here (native
//! tests); the reading itself is in `helpers` (wasm32).

use std::ops::Range;

/// Where one snapshot lies in the file, `(offset, length)`: its entry's extent, then its
/// sidecar's (`Source::snapshot_extents`). Empty outside a zip.
pub type Parts = Vec<(u64, u64)>;

/// The most one window holds, unless one snapshot's parts alone span more.
pub const WINDOW: u64 = 4 << 20;

/// A snapshot whose parts span more than this is read by its helper (the window would be
/// its size, in the reading worker's memory as well as the helper's).
pub const LARGEST: u64 = 64 << 20;

/// The end of a part, clamped to the file's `size` (an extent allows for a local extra
/// field it cannot see, and may reach past the last entry).
fn end_of((at, len): (u64, u64), size: u64) -> u64 {
    at.saturating_add(len).min(size)
}

/// The window to read from for snapshot `from` (natural order) in a file of `size`
/// bytes: `[start, end)` holding every part of `from`, then of each snapshot after it
/// while all its parts fit within [`WINDOW`] of the start (in an archive written in
/// order, the next few snapshots; in one written in another order, often `from` alone).
/// None where `from` has no parts or they span more than [`LARGEST`].
pub fn window(parts: &[Parts], from: usize, size: u64) -> Option<(u64, u64)> {
    let first = parts.get(from).filter(|p| !p.is_empty())?;
    let start = first.iter().map(|p| p.0).min()?;
    let mut end = first.iter().map(|&p| end_of(p, size)).max()?;
    if end.saturating_sub(start) > LARGEST {
        return None;
    }
    let limit = start.saturating_add(WINDOW).min(size);
    for next in &parts[from + 1..] {
        let fits = !next.is_empty()
            && next
                .iter()
                .all(|&p| p.0 >= start && end_of(p, size) <= limit);
        if !fits {
            break;
        }
        end = next.iter().map(|&p| end_of(p, size)).fold(end, u64::max);
    }
    Some((start, end))
}

/// Each part of a snapshot and where it lies in a window read at `at`, `len` bytes long,
/// in a file of `size` bytes: the part's offset and its range in the window. None unless
/// every part lies in the window (or there are none).
pub fn slices(parts: &Parts, at: u64, len: u64, size: u64) -> Option<Vec<(u64, Range<usize>)>> {
    if parts.is_empty() {
        return None;
    }
    parts
        .iter()
        .map(|&p| {
            let end = end_of(p, size);
            let inside = p.0 >= at && end <= at + len && p.0 <= end;
            inside.then(|| (p.0, (p.0 - at) as usize..(end - at) as usize))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Snapshots `n` in a file written in order: each a mesh of `mesh` bytes, then its
    /// sidecar of 2,000 (extents with their 1 KiB allowance, as `Source` gives them).
    fn in_order(n: usize, mesh: u64) -> (Vec<Parts>, u64) {
        let (mut at, mut out) = (0, Vec::new());
        for _ in 0..n {
            out.push(vec![(at, mesh + 1024), (at + mesh, 2000 + 1024)]);
            at += mesh + 2000;
        }
        (out, at)
    }

    /// The slow twin: the longest run of snapshots from `from` whose parts each lie in
    /// `[start, start + WINDOW)`, tried one length at a time.
    fn window_twin(parts: &[Parts], from: usize, size: u64) -> Option<(u64, u64)> {
        let all: Vec<(u64, u64)> = parts[from]
            .iter()
            .map(|&p| (p.0, end_of(p, size)))
            .collect();
        let start = all.iter().map(|p| p.0).min()?;
        let own = all.iter().map(|p| p.1).max()?;
        if own - start > LARGEST {
            return None;
        }
        let mut best = own;
        for upto in from + 1..parts.len() {
            let ok = parts[from + 1..=upto].iter().all(|s| {
                !s.is_empty()
                    && s.iter()
                        .all(|&p| p.0 >= start && end_of(p, size) <= (start + WINDOW).min(size))
            });
            if !ok {
                break;
            }
            let e = parts[from..=upto]
                .iter()
                .flatten()
                .map(|&p| end_of(p, size))
                .max()?;
            best = best.max(e);
        }
        Some((start, best))
    }

    /// In an archive written in order, a window holds the next snapshots up to its size,
    /// and every snapshot in it slices out whole, its bytes where the file has them.
    #[test]
    fn a_window_holds_the_snapshots_that_come_next() {
        let (parts, size) = in_order(40, 300_000);
        let (start, end) = window(&parts, 0, size).expect("a window");
        assert_eq!(start, 0);
        assert!(end <= WINDOW, "{end}");
        let held = (0..40)
            .take_while(|&k| slices(&parts[k], start, end - start, size).is_some())
            .count();
        // 4 MiB holds 13 snapshots of 302,000 bytes (the 14th's allowance reaches past).
        assert_eq!(held, 13);
        for p in parts.iter().take(held) {
            let s = slices(p, start, end - start, size).expect("inside");
            for ((at, r), &(pa, pl)) in s.iter().zip(p) {
                assert_eq!(*at, pa);
                assert_eq!(r.start as u64, pa - start);
                assert_eq!(r.len() as u64, pl.min(size - pa));
            }
        }
        assert!(slices(&parts[held], start, end - start, size).is_none());
        // The last snapshot's allowance reaches past the file's end: clamped to it.
        let (s, e) = window(&parts, 39, size).expect("a window");
        assert_eq!(e, size);
        assert!(slices(&parts[39], s, e - s, size).is_some());
    }

    /// Written in another order, a window holds the one snapshot asked for (no bytes of
    /// others read for nothing); one larger than a window is read whole; one too large,
    /// or outside a zip, is left to its helper.
    #[test]
    fn out_of_order_large_and_missing_snapshots() {
        let (mut parts, size) = in_order(10, 300_000);
        parts.reverse();
        let (s, e) = window(&parts, 0, size).expect("a window");
        assert_eq!((s, e), (parts[0][0].0, size));
        assert!(slices(&parts[1], s, e - s, size).is_none());
        let big = vec![vec![(100, 10 << 20)], vec![(100 + (10 << 20), 500)]];
        assert_eq!(window(&big, 0, 1 << 30), Some((100, 100 + (10 << 20))));
        let huge = vec![vec![(0, LARGEST + 1)]];
        assert_eq!(window(&huge, 0, 1 << 40), None);
        assert_eq!(window(&[Vec::new()], 0, 100), None);
        assert_eq!(slices(&Vec::new(), 0, 100, 100), None);
    }

    /// On seeded random layouts (parts in order, shuffled, overlapping, some missing) the
    /// window is its slow twin's, and holds every part of the snapshot it was planned for.
    #[test]
    fn windows_match_their_twin_on_random_layouts() {
        let mut state = 0x5eed_u64;
        let mut next = move |m: u64| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 33) % m.max(1)
        };
        for case in 0..2000 {
            let n = 1 + next(30) as usize;
            let size = 1 + next(40 << 20);
            let parts: Vec<Parts> = (0..n)
                .map(|_| match next(8) {
                    0 => Vec::new(),
                    _ => (0..1 + next(2))
                        .map(|_| (next(size), 1 + next(3 << 20)))
                        .collect(),
                })
                .collect();
            let from = next(n as u64) as usize;
            let w = window(&parts, from, size);
            assert_eq!(w, window_twin(&parts, from, size), "case {case}");
            if let Some((s, e)) = w {
                assert!(
                    slices(&parts[from], s, e - s, size).is_some(),
                    "case {case}"
                );
            }
        }
    }
}
