//! An OBJ snapshot read where it differs from the one before it. A session's snapshots
//! are mostly the same text: a sculpting stroke rewrites the lines of the vertices it
//! moved, and every face line stays. A thread that parses every n-th snapshot keeps the
//! text it read last and where its lines put each position and face ([`ObjLines`]);
//! the next text is compared with it, and only the lines between the first and the last
//! that differ are parsed. The rest is taken from the mesh before.
//!
//! The result is the fast path's on the whole text ([`super::obj::read_obj_fast`]), to
//! the bit:
//! - the lines before the first difference are the same text after the same lines, so
//!   they read the same;
//! - the lines after the last difference are the same text, and are taken only where as
//!   many positions come before them as before (a face's negative index counts back
//!   from there), so they read the same;
//! - anything else (the positions before them changed in number, a line the fast path
//!   leaves to the full reader) reads the whole text instead.
//!
//! `tests` hold it to the fast path on seeded random texts and edits.

use super::obj::{parse_range, Parsing};
use crate::flow::PolyMesh;

/// The text an OBJ snapshot was read from, and the offset of the line each of its
/// positions and each of its faces came from.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObjLines {
    bytes: Vec<u8>,
    v_at: Vec<u32>,
    f_at: Vec<u32>,
}

impl ObjLines {
    /// The text's length.
    pub fn len(&self) -> usize {
        self.bytes.len()
    }

    /// The text is empty.
    pub fn is_empty(&self) -> bool {
        self.bytes.is_empty()
    }
}

/// [`super::obj::read_obj_fast`], with where its lines are; the text is given back where the
/// fast path cannot read it (or it is too long for the lines' offsets).
pub fn read_obj_lines(bytes: Vec<u8>) -> Result<(PolyMesh, ObjLines), Vec<u8>> {
    if bytes.len() > u32::MAX as usize {
        return Err(bytes);
    }
    let mut p = Parsing::default();
    if parse_range::<true>(&bytes, 0, bytes.len(), &mut p).is_none() {
        return Err(bytes);
    }
    let (v_at, f_at) = (std::mem::take(&mut p.v_at), std::mem::take(&mut p.f_at));
    match p.finish() {
        Some(mesh) => Ok((mesh, ObjLines { bytes, v_at, f_at })),
        None => Err(bytes),
    }
}

/// The text `bytes`, where `before` is the text `mesh` was read from (with
/// [`read_obj_lines`] or this): only the lines between the first and the last that
/// differ are parsed. The text is given back where that cannot be done; read it whole.
pub fn read_obj_after(
    bytes: Vec<u8>,
    before: &ObjLines,
    mesh: &PolyMesh,
) -> Result<(PolyMesh, ObjLines), Vec<u8>> {
    let a = &before.bytes[..];
    let consistent =
        before.v_at.len() == mesh.positions.len() && before.f_at.len() == mesh.face_sizes.len();
    if !consistent || bytes.len() > u32::MAX as usize {
        return Err(bytes);
    }
    let b = &bytes[..];
    let head = common_prefix(a, b);
    let tail = common_suffix(a, b).min(a.len().min(b.len()) - head);
    // The first line that differs starts after the last newline the texts share from the
    // start; the first line after the last difference starts after the first newline of
    // the end they share (so the newline before it is the same in both).
    let from = memchr::memrchr(b'\n', &b[..head]).map_or(0, |k| k + 1);
    let end = b.len() - tail;
    let to = memchr::memchr(b'\n', &b[end..]).map_or(b.len(), |k| end + k + 1);
    let to_before = to + a.len() - b.len();
    let (vp, fp) = (
        lines_before(&before.v_at, from),
        lines_before(&before.f_at, from),
    );
    let (vs, fs) = (
        lines_before(&before.v_at, to_before),
        lines_before(&before.f_at, to_before),
    );
    let corners = |f: usize| -> usize { mesh.face_sizes[..f].iter().map(|&n| n as usize).sum() };
    let (cp, cs) = (corners(fp), corners(fs));
    // The lines before the first difference, as read before.
    let mut p = Parsing::default();
    p.mesh.positions.extend_from_slice(&mesh.positions[..vp]);
    p.mesh.face_sizes.extend_from_slice(&mesh.face_sizes[..fp]);
    p.mesh.indices.extend_from_slice(&mesh.indices[..cp]);
    p.max_index = mesh.indices[..cp].iter().copied().max().unwrap_or(0);
    p.v_at.extend_from_slice(&before.v_at[..vp]);
    p.f_at.extend_from_slice(&before.f_at[..fp]);
    // Those between, read now.
    if parse_range::<true>(b, from, to, &mut p).is_none() || p.mesh.positions.len() != vs {
        return Err(bytes);
    }
    // Those after the last difference, as read before (as many positions before them),
    // their offsets moved by the change in length.
    let shift = |o: &u32| (*o as usize + b.len() - a.len()) as u32;
    p.mesh.positions.extend_from_slice(&mesh.positions[vs..]);
    p.mesh.face_sizes.extend_from_slice(&mesh.face_sizes[fs..]);
    p.mesh.indices.extend_from_slice(&mesh.indices[cs..]);
    let after_max = mesh.indices[cs..].iter().copied().max().unwrap_or(0);
    p.max_index = p.max_index.max(after_max);
    p.v_at.extend(before.v_at[vs..].iter().map(shift));
    p.f_at.extend(before.f_at[fs..].iter().map(shift));
    let (v_at, f_at) = (std::mem::take(&mut p.v_at), std::mem::take(&mut p.f_at));
    match p.finish() {
        Some(mesh) => Ok((mesh, ObjLines { bytes, v_at, f_at })),
        None => Err(bytes),
    }
}

/// How many of the lines starting at `at` (in order) start before `offset`.
fn lines_before(at: &[u32], offset: usize) -> usize {
    at.partition_point(|&o| (o as usize) < offset)
}

/// The length of the longest common start of `a` and `b`, compared 8 bytes at a time
/// (a slice comparison is a byte loop on wasm32).
fn common_prefix(a: &[u8], b: &[u8]) -> usize {
    let n = a.len().min(b.len());
    let mut i = 0;
    while i + 8 <= n {
        let x = u64::from_ne_bytes(a[i..i + 8].try_into().unwrap_or_default());
        let y = u64::from_ne_bytes(b[i..i + 8].try_into().unwrap_or_default());
        if x != y {
            break;
        }
        i += 8;
    }
    while i < n && a[i] == b[i] {
        i += 1;
    }
    i
}

/// The length of the longest common end of `a` and `b`.
fn common_suffix(a: &[u8], b: &[u8]) -> usize {
    let n = a.len().min(b.len());
    let (a, b) = (&a[a.len() - n..], &b[b.len() - n..]);
    let mut k = 0;
    while k + 8 <= n {
        let (i, j) = (n - k - 8, n - k);
        let x = u64::from_ne_bytes(a[i..j].try_into().unwrap_or_default());
        let y = u64::from_ne_bytes(b[i..j].try_into().unwrap_or_default());
        if x != y {
            break;
        }
        k += 8;
    }
    while k < n && a[n - 1 - k] == b[n - 1 - k] {
        k += 1;
    }
    k
}

#[cfg(test)]
mod tests {
    use super::super::obj;
    use super::*;

    /// SplitMix64: a reproducible stream of test values.
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        }
        fn below(&mut self, n: usize) -> usize {
            (self.next() % n.max(1) as u64) as usize
        }
    }

    fn number(r: &mut Rng) -> String {
        match r.below(5) {
            0 => format!("{:.6}", r.below(2000) as f64 / 1000.0 - 1.0),
            1 => format!("{}", r.below(3) as i64 - 1),
            2 => format!("-{:.3}", r.below(100) as f64 / 7.0),
            3 => "0.5".into(),
            _ => format!("{:e}", r.below(1000) as f64 / 3.0),
        }
    }

    fn vertex(r: &mut Rng) -> String {
        let sep = if r.below(10) == 0 { "\t" } else { " " };
        format!("v{sep}{} {} {}", number(r), number(r), number(r))
    }

    /// A face of vertices among the `n` before it (a negative index now and then), or
    /// past them (a forward reference, or one past every vertex: the whole text is
    /// then refused).
    fn face(r: &mut Rng, n: usize) -> String {
        let k = 3 + r.below(3);
        let corners: Vec<String> = (0..k)
            .map(|_| {
                let i = if r.below(60) == 0 {
                    n + 1
                } else {
                    1 + r.below(n)
                };
                match r.below(8) {
                    0 => format!("-{}", 1 + r.below(n.max(1))),
                    1 => format!("{i}/{i}"),
                    2 => format!("{i}//{i}"),
                    _ => format!("{i}"),
                }
            })
            .collect();
        format!("f {}", corners.join(" "))
    }

    fn other(r: &mut Rng) -> String {
        match r.below(7) {
            0 => "# a comment".into(),
            1 => "vn 0 0 1".into(),
            2 => "vt 0.5 0.5".into(),
            3 => "o part".into(),
            4 => "s off".into(),
            5 => "".into(),
            _ => "   ".into(),
        }
    }

    /// A text as an exporter writes one: a header, the vertices, the faces, a few other
    /// lines among them.
    fn text(r: &mut Rng) -> Vec<String> {
        let mut lines = vec!["# exported".to_string(), "o mesh".into()];
        let n = 3 + r.below(40);
        for _ in 0..n {
            lines.push(vertex(r));
            if r.below(12) == 0 {
                lines.push(other(r));
            }
        }
        for _ in 0..r.below(40) {
            lines.push(face(r, n));
            if r.below(12) == 0 {
                lines.push(other(r));
            }
        }
        lines
    }

    /// The next snapshot's text: vertices moved (a stroke), or lines added, removed or
    /// changed anywhere, or a line the fast path refuses, or nothing.
    fn edit(r: &mut Rng, lines: &[String]) -> (Vec<String>, bool) {
        let mut out = lines.to_vec();
        let verts: Vec<usize> = (0..out.len())
            .filter(|&i| out[i].starts_with("v ") || out[i].starts_with("v\t"))
            .collect();
        let kind = r.below(9);
        match kind {
            // A stroke: some vertices moved, in a run or scattered.
            0..=3 => {
                for _ in 0..1 + r.below(6) {
                    let i = verts[r.below(verts.len())];
                    out[i] = vertex(r);
                }
            }
            4 => {
                let at = r.below(out.len() + 1);
                let line = match r.below(3) {
                    0 => vertex(r),
                    1 => face(r, verts.len()),
                    _ => other(r),
                };
                out.insert(at, line);
            }
            5 if out.len() > 1 => {
                out.remove(r.below(out.len()));
            }
            6 => {
                let at = r.below(out.len());
                out[at] = match r.below(4) {
                    0 => "bogus statement".into(),
                    1 => "f 1 2".into(),
                    2 => format!("{} \\", out[at]),
                    _ => "v 1 nan 2".into(),
                };
            }
            7 => out.push(face(r, verts.len())),
            _ => {}
        }
        (out, kind <= 3 || kind == 8)
    }

    fn join(lines: &[String], crlf: bool, last_newline: bool) -> Vec<u8> {
        let sep = if crlf { "\r\n" } else { "\n" };
        let mut t = lines.join(sep);
        if last_newline {
            t.push_str(sep);
        }
        t.into_bytes()
    }

    #[test]
    fn a_text_read_after_the_one_before_is_read_as_a_whole_text() {
        let mut r = Rng(7);
        let (mut took, mut strokes, mut refused) = (0, 0, 0);
        for case in 0..3000 {
            let lines = text(&mut r);
            let (crlf, last) = (r.below(4) == 0, r.below(4) != 0);
            let Ok((mesh, before)) = read_obj_lines(join(&lines, crlf, last)) else {
                continue;
            };
            assert_eq!(
                obj::read_obj_fast(&before.bytes).as_ref(),
                Some(&mesh),
                "case {case}: the lines' reading is the fast path's"
            );
            // A few snapshots in a row, each read after the one before.
            let (mut mesh, mut before, mut lines) = (mesh, before, lines);
            for step in 0..4 {
                let (next, stroke) = edit(&mut r, &lines);
                let bytes = join(&next, crlf, last);
                let want = read_obj_lines(bytes.clone());
                let got = read_obj_after(bytes.clone(), &before, &mesh);
                match (&got, &want) {
                    (Ok(g), Ok(w)) => {
                        assert_eq!(g, w, "case {case}, step {step}: read another mesh");
                        took += 1;
                    }
                    (Ok(_), Err(_)) => {
                        panic!("case {case}, step {step}: took a text the fast path refuses")
                    }
                    (Err(back), _) => {
                        assert_eq!(back, &bytes, "case {case}: the text given back");
                        refused += 1;
                        // A stroke keeps every line where it was: never read whole.
                        assert!(
                            !(stroke && want.is_ok()),
                            "case {case}, step {step}: a stroke read whole"
                        );
                    }
                }
                strokes += stroke as usize;
                match want {
                    Ok((m, l)) => (mesh, before, lines) = (m, l, next),
                    Err(_) => break,
                }
            }
        }
        assert!(
            took > 2500 && strokes > 1800 && refused > 500,
            "{took} {strokes} {refused}"
        );
    }

    #[test]
    fn an_inconsistent_before_gives_the_text_back() {
        let text = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_vec();
        let (mesh, before) = read_obj_lines(text.clone()).expect("reads");
        let mut other = mesh.clone();
        other.positions.pop();
        assert_eq!(
            read_obj_after(text.clone(), &before, &other),
            Err(text.clone())
        );
        assert_eq!(
            read_obj_after(text.clone(), &before, &mesh),
            Ok((mesh, before))
        );
        assert_eq!(common_prefix(b"abcdefghij", b"abcdefghiX"), 9);
        assert_eq!(common_suffix(b"Xbcdefghij", b"abcdefghij"), 9);
        assert_eq!(common_suffix(b"j", b"abcdefghij"), 1);
    }
}
