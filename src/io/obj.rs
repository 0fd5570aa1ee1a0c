//! OBJ: polygons kept as polygons, negative indices resolved, every object/group merged
//! into one mesh.
//!
//! Two paths with one result. The fast path reads the plain subset that mesh exporters
//! write (`v`, `f`, and lines it may ignore: comments, `vt`, `vn`, `o`, `g`, `s`, `usemtl`,
//! `mtllib`, `l`, `p`) in one pass over the bytes. Anything else — an unknown statement, a
//! line continuation, any error — goes to tobj, the reference reader, which also gives the
//! error message (tobj reports no line numbers, so the text is scanned once more to find
//! the offending line). Tests check that both paths give the same faces.

use super::error::ImportError;
use crate::flow::PolyMesh;

/// Parses one OBJ snapshot.
pub fn read_obj(entry: &str, bytes: &[u8]) -> Result<PolyMesh, ImportError> {
    match read_obj_fast(bytes) {
        Some(m) => Ok(m),
        None => read_obj_tobj(entry, bytes),
    }
}

/// The tokens of one line: runs of bytes between spaces, tabs and carriage returns.
struct Tokens<'a> {
    line: &'a [u8],
}

impl<'a> Iterator for Tokens<'a> {
    type Item = &'a [u8];
    fn next(&mut self) -> Option<&'a [u8]> {
        let is_sep = |c: u8| c == b' ' || c == b'\t' || c == b'\r';
        let start = self.line.iter().position(|&c| !is_sep(c))?;
        let rest = &self.line[start..];
        let len = rest.iter().position(|&c| is_sep(c)).unwrap_or(rest.len());
        self.line = &rest[len..];
        Some(&rest[..len])
    }
}

fn split_ws(line: &[u8]) -> Tokens<'_> {
    Tokens { line }
}

/// Exact powers of ten in f64 (10^22 is the largest that is exact).
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Parses a decimal as f32, bit-identical to `str::parse::<f32>`. Plain decimals with at
/// most 15 significant digits and 22 fraction digits (what exporters write: `-1.364790`,
/// or the shortest round trip `0.123456789`) take Clinger's fast path in f64: the integer
/// and the power of ten are both exact in f64, so one division gives `q`, the f64 nearest
/// the decimal `x`. Rounding `q` to f32 gives the f32 nearest `x` unless `q` is exactly
/// halfway between two f32s: an f32 midpoint strictly between `x` and `q` would be an f64
/// nearer `x` than `q` is. That case, f32 subnormals and everything else go to the
/// standard parser.
fn parse_f32(t: &[u8]) -> Option<f32> {
    let (neg, body) = match t.first()? {
        b'-' => (true, &t[1..]),
        b'+' => (false, &t[1..]),
        _ => (false, t),
    };
    let mut m: u64 = 0;
    let mut frac = 0usize;
    let mut dot = false;
    let mut seen_digit = false;
    let mut significant = 0usize;
    let mut fast = !body.is_empty();
    for &c in body {
        match c {
            b'0'..=b'9' => {
                seen_digit = true;
                m = m * 10 + (c - b'0') as u64;
                if m != 0 {
                    significant += 1;
                }
                if dot {
                    frac += 1;
                }
                if significant > 15 || frac > 22 {
                    fast = false;
                    break;
                }
            }
            b'.' if !dot => dot = true,
            _ => {
                fast = false;
                break;
            }
        }
    }
    if fast && seen_digit {
        let q = m as f64 / POW10[frac];
        let halfway = q.to_bits() & ((1 << 29) - 1) == 1 << 28;
        if !halfway && (q == 0.0 || q >= f32::MIN_POSITIVE as f64) {
            let v = q as f32;
            return Some(if neg { -v } else { v });
        }
    }
    let v: f32 = std::str::from_utf8(t).ok()?.parse().ok()?;
    v.is_finite().then_some(v)
}

fn parse_index(t: &[u8]) -> Option<i64> {
    let t = t.split(|&c| c == b'/').next()?;
    let (neg, digits) = match t.first()? {
        b'-' => (true, &t[1..]),
        b'+' => (false, &t[1..]),
        _ => (false, t),
    };
    if digits.is_empty() || digits.len() > 18 {
        return None;
    }
    let mut v: i64 = 0;
    for &c in digits {
        if !c.is_ascii_digit() {
            return None;
        }
        v = v * 10 + (c - b'0') as i64;
    }
    Some(if neg { -v } else { v })
}

/// The fast path: `None` when the file needs the full reader (or has an error).
pub fn read_obj_fast(bytes: &[u8]) -> Option<PolyMesh> {
    let mut p = Parsing::default();
    parse_range::<false>(bytes, 0, bytes.len(), &mut p)?;
    p.finish()
}

/// What the fast path has read so far: the mesh, the largest index its faces hold, and
/// (where asked, `obj_lines`) the offset of the line each position and each face came
/// from.
#[derive(Default)]
pub(super) struct Parsing {
    pub(super) mesh: PolyMesh,
    pub(super) max_index: u32,
    pub(super) v_at: Vec<u32>,
    pub(super) f_at: Vec<u32>,
}

impl Parsing {
    /// The mesh, once every line is in: `None` where a face refers past the positions.
    pub(super) fn finish(self) -> Option<PolyMesh> {
        let faces = !self.mesh.face_sizes.is_empty();
        if faces && self.max_index as usize >= self.mesh.positions.len() {
            return None;
        }
        Some(self.mesh)
    }
}

/// Reads the lines of `bytes[from..to]` (`from` the start of a line) into `p`, with
/// where each line starts where `LINES`; `None` where the file needs the full reader.
/// Positive indices may refer forward: they are checked once all vertices are known
/// ([`Parsing::finish`]).
pub(super) fn parse_range<const LINES: bool>(
    bytes: &[u8],
    from: usize,
    to: usize,
    p: &mut Parsing,
) -> Option<()> {
    let mut corner: Vec<u32> = Vec::with_capacity(16);
    let mut at = from;
    while at < to {
        let rest = &bytes[at..to];
        let start = at;
        let raw = match memchr::memchr(b'\n', rest) {
            Some(k) => {
                at += k + 1;
                &rest[..k]
            }
            None => {
                at = to;
                rest
            }
        };
        let line = match raw.iter().position(|&c| c != b' ' && c != b'\t') {
            Some(k) => &raw[k..],
            None => continue,
        };
        if line.ends_with(b"\\") || line.ends_with(b"\\\r") {
            return None;
        }
        match line {
            [b'v', b' ' | b'\t', rest @ ..] => {
                let mut it = split_ws(rest);
                let x = parse_f32(it.next()?)?;
                let y = parse_f32(it.next()?)?;
                let z = parse_f32(it.next()?)?;
                p.mesh.positions.push([x, y, z]);
                if LINES {
                    p.v_at.push(start as u32);
                }
            }
            [b'f', b' ' | b'\t', rest @ ..] => {
                corner.clear();
                let n = p.mesh.positions.len() as i64;
                for t in split_ws(rest) {
                    let i = parse_index(t)?;
                    let r = match i {
                        0 => return None,
                        i if i > 0 => i - 1,
                        i => n + i,
                    };
                    if !(0..=u32::MAX as i64 - 1).contains(&r) {
                        return None;
                    }
                    p.max_index = p.max_index.max(r as u32);
                    corner.push(r as u32);
                }
                if corner.len() < 3 {
                    return None;
                }
                p.mesh.push_face(&corner);
                if LINES {
                    p.f_at.push(start as u32);
                }
            }
            [b'#', ..] | [b'\r'] => {}
            _ => {
                let tag = line
                    .split(|&c| c == b' ' || c == b'\t' || c == b'\r')
                    .next()
                    .unwrap_or(b"");
                match tag {
                    b"vt" | b"vn" | b"vp" | b"o" | b"g" | b"s" | b"usemtl" | b"mtllib" | b"l"
                    | b"p" => {}
                    _ => return None,
                }
            }
        }
    }
    Some(())
}

/// The reference path through tobj.
pub fn read_obj_tobj(entry: &str, bytes: &[u8]) -> Result<PolyMesh, ImportError> {
    let opts = tobj::LoadOptions {
        single_index: false,
        triangulate: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let mut reader = std::io::BufReader::new(bytes);
    let (models, _) =
        tobj::load_obj_buf(&mut reader, &opts, |_| Err(tobj::LoadError::GenericFailure))
            .map_err(|e| locate(entry, bytes, e))?;
    let mut mesh = PolyMesh::default();
    for m in &models {
        let base = mesh.positions.len() as u32;
        let p = &m.mesh.positions;
        for c in p.chunks_exact(3) {
            let v = [c[0], c[1], c[2]];
            if !v.iter().all(|x| x.is_finite()) {
                return Err(locate_non_finite(entry, bytes));
            }
            mesh.positions.push(v);
        }
        let idx = &m.mesh.indices;
        if m.mesh.face_arities.is_empty() {
            for t in idx.chunks_exact(3) {
                mesh.push_face(&[t[0] + base, t[1] + base, t[2] + base]);
            }
        } else {
            let mut at = 0usize;
            for &a in &m.mesh.face_arities {
                let a = a as usize;
                mesh.face_sizes.push(a as u32);
                mesh.indices
                    .extend(idx[at..at + a].iter().map(|&i| i + base));
                at += a;
            }
        }
    }
    Ok(mesh)
}

fn text(bytes: &[u8]) -> std::borrow::Cow<'_, str> {
    String::from_utf8_lossy(bytes)
}

fn parse_floats(rest: &str) -> Option<Vec<f32>> {
    rest.split_whitespace()
        .map(|t| t.parse::<f32>().ok())
        .collect()
}

fn locate_non_finite(entry: &str, bytes: &[u8]) -> ImportError {
    for (n, line) in text(bytes).lines().enumerate() {
        if let Some(rest) = line.trim_start().strip_prefix("v ") {
            if let Some(v) = parse_floats(rest) {
                if v.iter().any(|x| !x.is_finite()) {
                    return ImportError::parse(
                        entry,
                        Some(n + 1),
                        "vertex has a NaN or infinite coordinate; fix or re-export the mesh",
                    );
                }
            }
        }
    }
    ImportError::parse(entry, None, "a vertex has a NaN or infinite coordinate")
}

/// Finds the line that made tobj fail.
fn locate(entry: &str, bytes: &[u8], err: tobj::LoadError) -> ImportError {
    let t = text(bytes);
    let mut verts: i64 = 0;
    let all_verts = t
        .lines()
        .filter(|l| l.trim_start().starts_with("v "))
        .count() as i64;
    for (n, raw) in t.lines().enumerate() {
        let line = raw.trim();
        let mut it = line.split_whitespace();
        let Some(tag) = it.next() else { continue };
        let rest: Vec<&str> = it.collect();
        let here = Some(n + 1);
        match tag {
            "v" => {
                verts += 1;
                if rest.len() < 3 || rest.iter().take(3).any(|t| t.parse::<f32>().is_err()) {
                    return ImportError::parse(
                        entry,
                        here,
                        format!("vertex line '{}' needs three numbers", short(line)),
                    );
                }
            }
            "f" => {
                if rest.len() < 3 {
                    return ImportError::parse(
                        entry,
                        here,
                        format!("face '{}' needs at least three vertices", short(line)),
                    );
                }
                for tok in &rest {
                    let first = tok.split('/').next().unwrap_or("");
                    match first.parse::<i64>() {
                        Ok(0) | Err(_) => {
                            return ImportError::parse(
                                entry,
                                here,
                                format!("face index '{tok}' is not a valid OBJ index"),
                            )
                        }
                        Ok(i) => {
                            let resolved = if i < 0 { verts + i + 1 } else { i };
                            if resolved < 1 || resolved > all_verts {
                                return ImportError::parse(
                                    entry,
                                    here,
                                    format!(
                                        "face index {i} is out of range ({all_verts} vertices in the file); re-export the mesh"
                                    ),
                                );
                            }
                        }
                    }
                }
            }
            "vn" | "vt" | "vp" | "o" | "g" | "s" | "l" | "p" | "usemtl" | "mtllib" => {}
            t if t.starts_with('#') => {}
            _ if matches!(err, tobj::LoadError::UnrecognizedCharacter) => {
                return ImportError::parse(
                    entry,
                    here,
                    format!("unrecognized line '{}'", short(line)),
                )
            }
            _ => {}
        }
    }
    ImportError::parse(
        entry,
        None,
        format!("not a valid OBJ file ({err}); re-export it"),
    )
}

fn short(s: &str) -> String {
    if s.chars().count() > 40 {
        format!("{}…", s.chars().take(40).collect::<String>())
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::parse_f32;

    #[test]
    fn fast_float_parse_is_bit_exact() {
        let mut x: u64 = 0x1234_5678;
        for _ in 0..200_000 {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let digits = (x >> 33) % 100_000_000;
            let frac = ((x >> 20) % 9) as usize;
            let mut s = digits.to_string();
            if frac > 0 && frac < s.len() {
                s.insert(s.len() - frac, '.');
            } else if frac > 0 {
                s = format!("0.{}{}", "0".repeat(frac - s.len()), s);
            }
            if x & 1 == 1 {
                s.insert(0, '-');
            }
            let want: f32 = s.parse().expect("valid");
            assert_eq!(
                parse_f32(s.as_bytes()).map(f32::to_bits),
                Some(want.to_bits()),
                "{s}"
            );
        }
        for s in [
            "1e5",
            "-0.0",
            "0",
            "3.",
            ".5",
            "16777217",
            "0.1234567891",
            "1.5E-3",
        ] {
            let want: f32 = s.parse().expect("valid");
            assert_eq!(
                parse_f32(s.as_bytes()).map(f32::to_bits),
                Some(want.to_bits()),
                "{s}"
            );
        }
        assert_eq!(parse_f32(b"inf"), None);
        assert_eq!(parse_f32(b"x"), None);
    }

    /// Strings that must agree with `str::parse` to the bit: each f32's shortest round
    /// trip and its 9-digit form (what `{}` and `%.9g` write), 10–17 digit decimals that
    /// need rounding, and exact f32 midpoints (the one case the f64 path must leave).
    #[test]
    fn long_decimals_parse_bit_exact() {
        let check = |s: &str| {
            let want: f32 = s.parse().expect("valid");
            assert_eq!(
                parse_f32(s.as_bytes()).map(f32::to_bits),
                Some(want.to_bits()),
                "{s}"
            );
        };
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        for _ in 0..200_000 {
            let bits = next() as u32;
            let f = f32::from_bits(bits & 0xbfff_ffff); // |f| < 2: no infinities or NaNs
            if !f.is_finite() {
                continue;
            }
            check(&format!("{f}"));
            check(&format!("{f:.9}"));
            let digits = next() % 100_000_000_000_000_000;
            let frac = (next() % 18) as usize;
            let s = format!("{digits:018}");
            check(&format!("{}.{}", &s[..18 - frac], &s[18 - frac..]));
            // An exact midpoint between two f32s, written out in full: for integers
            // from 2^24 to 2^49 it has at most 15 digits, so the f64 path sees it.
            let big = f32::from_bits(0x4b80_0000 + (next() as u32 % 0x0c80_0000));
            let mid = (big as f64 + f32::from_bits(big.to_bits() + 1) as f64) / 2.0;
            check(&format!("{mid}"));
            check(&format!(
                "{g}",
                g = (f as f64 + f32::from_bits(f.to_bits() + 1) as f64) / 2.0
            ));
        }
        for s in [
            "16777217",
            "0.000000000000000000001",
            "1.00000005960464477539",
        ] {
            check(s);
        }
    }
}
