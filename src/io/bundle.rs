//! The `.3dflow` bundle: one file holding what the viewer needs and nothing more, so that
//! opening it skips reading, diffing and summarizing.
//!
//! Layout (all integers little-endian):
//!
//! | bytes | what |
//! |---|---|
//! | 8 | [`MAGIC`] |
//! | 4 | format version ([`VERSION`]) |
//! | 4 | header length `h` |
//! | `h` | the header, JSON ([`Header`]): counts, quantization, settings, view, payload sizes |
//! | rest | the payload, zlib-deflated: the session's columns, then summary.json |
//!
//! The payload holds, in order: the distinct positions (per axis, 16-bit quantized over
//! the session's box, or the f32 bits when `quantization` is null, as differences from the
//! previous vertex in byte planes), each face's corner count, the faces' vertex ids (each
//! against the largest id before it, in byte planes: a new vertex is 0), the instances'
//! face, adding delta and deleting delta, each snapshot's face counts, names and sidecar
//! annotation (JSON), and summary.json's text. The other integer columns are LEB128
//! varints, most of them as zigzag differences from the previous value (ids grow slowly).
//! Deflate then packs the whole.
//!
//! Decoding checks the magic, the version (a newer file is named as such), every count
//! against the header, the inflated size against its cap (a bomb stops there), every
//! index (`Session::from_parts`), and that the summary fits the session: a truncated,
//! corrupt or inconsistent file is an error that says what to do, never a panic.

use super::error::ImportError;
use super::sidecar;
use super::summary_json::SummaryFile;
use crate::flow::session::{SessionParts, NONE};
use crate::flow::Session;
use serde::{Deserialize, Serialize};
use std::io::{Read, Write};

/// The file's first bytes.
pub const MAGIC: &[u8; 8] = b"3DFLOW\x00\x1a";
/// The version this build writes and reads.
pub const VERSION: u32 = 1;
/// The file extension.
pub const EXTENSION: &str = "3dflow";

/// How positions are stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    /// 16 bits per axis over the session's box: an error of at most 1/131,070 of the
    /// box's side on each axis, far below a pixel at any zoom the viewer allows.
    Quantized16,
    /// The f32 values as read, bit for bit.
    Exact,
}

/// The quantization of positions, as the header records it: position = `min + q · step`
/// per axis, `q` in 0..=65535.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Quantization {
    /// Bits per axis (16).
    pub bits: u32,
    /// The box's lowest corner.
    pub min: [f64; 3],
    /// The step per axis.
    pub step: [f64; 3],
}

/// The header: what the payload holds, and how it was made.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Header {
    /// What made the file, e.g. "threedflow 0.1.0".
    pub made_with: String,
    /// The session's name (the zip or folder it was read from).
    pub name: String,
    /// Snapshots.
    pub snapshots: u64,
    /// Distinct positions.
    pub positions: u64,
    /// Faces.
    pub faces: u64,
    /// Corners of all faces together.
    pub corners: u64,
    /// Face instances.
    pub instances: u64,
    /// Position quantization; `None`: exact f32.
    pub quantization: Option<Quantization>,
    /// The cost weights the summary was made with.
    pub weights: [f64; 4],
    /// The cost's spatial term ("paper" or "localized").
    pub cost: String,
    /// The view the file opens at: a deep link's fragment (`level=5&step=2&…`), or empty.
    #[serde(default)]
    pub view: String,
    /// The payload's size, deflated.
    pub payload_bytes: u64,
    /// The payload's size, inflated.
    pub inflated_bytes: u64,
}

/// An opened bundle.
#[derive(Debug)]
pub struct Bundle {
    /// The header as read.
    pub header: Header,
    /// The session (positions dequantized).
    pub session: Session,
    /// summary.json's text, as it was written.
    pub summary_json: String,
}

/// Whether `bytes` start like a bundle (whatever its version).
pub fn is_bundle(bytes: &[u8]) -> bool {
    bytes.starts_with(MAGIC)
}

fn varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

fn zigzag(d: i64) -> u64 {
    ((d << 1) ^ (d >> 63)) as u64
}

fn unzigzag(v: u64) -> i64 {
    ((v >> 1) as i64) ^ -((v & 1) as i64)
}

/// Differences from the previous value (the first from 0), zigzagged.
fn put_deltas(out: &mut Vec<u8>, values: impl Iterator<Item = u32>) {
    let mut prev = 0i64;
    for v in values {
        varint(out, zigzag(v as i64 - prev));
        prev = v as i64;
    }
}

/// Each value's difference from the previous one (the first from 0), wrapping within
/// `mask` (`0xffff` for 16-bit values).
fn wrapping_deltas(values: &[u32], mask: u32) -> Vec<u32> {
    let mut prev = 0u32;
    values
        .iter()
        .map(|&v| {
            let d = v.wrapping_sub(prev) & mask;
            prev = v;
            d
        })
        .collect()
}

/// The values of [`wrapping_deltas`] back.
fn undo_wrapping_deltas(deltas: &mut [u32], mask: u32) {
    let mut prev = 0u32;
    for d in deltas {
        prev = prev.wrapping_add(*d) & mask;
        *d = prev;
    }
}

/// Vertex ids coded against the largest id seen so far: `zigzag(max + 1 − v)`, 0 for a
/// vertex seen for the first time (most corners of a new face), small for a recent one.
/// Ids are below 2³¹ (a vertex table that fits a wasm memory is far smaller).
fn from_running_max(ids: &[u32]) -> Vec<u32> {
    let mut next = 0i64;
    ids.iter()
        .map(|&v| {
            let code = zigzag(next - v as i64) as u32;
            next = next.max(v as i64 + 1);
            code
        })
        .collect()
}

/// The ids of [`from_running_max`] back, or `None` past `u32`.
fn to_running_max(codes: &[u32]) -> Option<Vec<u32>> {
    let mut next = 0i64;
    codes
        .iter()
        .map(|&c| {
            let v = next - unzigzag(c as u64);
            let v = u32::try_from(v).ok()?;
            next = next.max(v as i64 + 1);
            Some(v)
        })
        .collect()
}

/// `values` as `width` byte planes, the most significant first: plane by plane, deflate
/// finds the runs of zeros in the high bytes of small numbers.
fn put_planes(out: &mut Vec<u8>, values: &[u32], width: u32) {
    put_planes_of(out, std::slice::from_ref(&values.to_vec()), width);
}

/// Columns of equal length as byte planes: each column's most significant plane, then
/// each column's next one, and so on.
fn put_planes_of(out: &mut Vec<u8>, columns: &[Vec<u32>], width: u32) {
    for plane in (0..width).rev() {
        for values in columns {
            out.extend(values.iter().map(|v| (v >> (8 * plane)) as u8));
        }
    }
}

/// A 16-bit difference (wrapping) as a small number whichever its sign.
fn zigzag16(d: u32) -> u32 {
    let d = d as u16 as i16 as i32;
    (((d << 1) ^ (d >> 15)) as u32) & 0xffff
}

/// [`zigzag16`] undone.
fn unzigzag16(z: u32) -> u32 {
    ((z >> 1) ^ (z & 1).wrapping_neg()) & 0xffff
}

fn put_bytes(out: &mut Vec<u8>, b: &[u8]) {
    varint(out, b.len() as u64);
    out.extend_from_slice(b);
}

/// The quantization of `positions` at 16 bits per axis.
fn quantization(positions: &[[f32; 3]]) -> Quantization {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in positions {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k] as f64);
            hi[k] = hi[k].max(p[k] as f64);
        }
    }
    let mut q = Quantization {
        bits: 16,
        min: [0.0; 3],
        step: [0.0; 3],
    };
    for k in 0..3 {
        if lo[k].is_finite() && hi[k].is_finite() {
            q.min[k] = lo[k];
            q.step[k] = (hi[k] - lo[k]) / 65535.0;
        }
    }
    q
}

fn quantize(x: f32, min: f64, step: f64) -> u16 {
    if step > 0.0 {
        (((x as f64 - min) / step).round()).clamp(0.0, 65535.0) as u16
    } else {
        0
    }
}

fn dequantize(q: u16, min: f64, step: f64) -> f32 {
    (min + q as f64 * step) as f32
}

/// Writes a bundle of `session` and its summary (`summary_json`, as
/// `summary_json::to_json` wrote it), opening at `view` (a deep link's fragment, or "").
pub fn encode(
    name: &str,
    session: &Session,
    summary_json: &str,
    view: &str,
    precision: Precision,
) -> Result<Vec<u8>, String> {
    let summary = SummaryFile::parse(summary_json)?;
    let p = session.to_parts();
    let n = p.names.len();
    let mut body = Vec::with_capacity(8 * p.raw_positions.len() + 4 * p.face_verts.len());
    let quant = match precision {
        Precision::Quantized16 => Some(quantization(&p.raw_positions)),
        Precision::Exact => None,
    };
    match &quant {
        Some(q) => {
            let axes: Vec<Vec<u32>> = (0..3)
                .map(|k| {
                    p.raw_positions
                        .iter()
                        .map(|pos| quantize(pos[k], q.min[k], q.step[k]) as u32)
                        .collect()
                })
                .collect();
            // Small moves either way are small numbers (zigzag), and the three axes' high
            // bytes sit together before their low bytes.
            let coded: Vec<Vec<u32>> = axes
                .iter()
                .map(|a| {
                    wrapping_deltas(a, 0xffff)
                        .into_iter()
                        .map(zigzag16)
                        .collect()
                })
                .collect();
            put_planes_of(&mut body, &coded, 2);
        }
        None => {
            for k in 0..3 {
                let bits: Vec<u32> = p.raw_positions.iter().map(|pos| pos[k].to_bits()).collect();
                put_planes(&mut body, &wrapping_deltas(&bits, u32::MAX), 4);
            }
        }
    }
    for w in p.face_start.windows(2) {
        varint(&mut body, (w[1] - w[0]) as u64);
    }
    put_planes(&mut body, &from_running_max(&p.face_verts), 4);
    put_deltas(&mut body, p.inst_face.iter().copied());
    put_deltas(&mut body, p.inst_add.iter().copied());
    for (&a, &d) in p.inst_add.iter().zip(&p.inst_del) {
        varint(&mut body, if d == NONE { 0 } else { (d - a) as u64 });
    }
    for c in &p.counts {
        varint(&mut body, c[0] as u64);
        varint(&mut body, c[1] as u64);
    }
    for name in &p.names {
        put_bytes(&mut body, name.as_bytes());
    }
    for a in &p.annotations {
        let j = a
            .as_ref()
            .map(|a| sidecar::write_sidecar(a).into_bytes())
            .unwrap_or_default();
        put_bytes(&mut body, &j);
    }
    put_bytes(&mut body, summary_json.as_bytes());

    let mut z = flate2::write::ZlibEncoder::new(
        Vec::with_capacity(body.len() / 3),
        flate2::Compression::new(9),
    );
    z.write_all(&body).map_err(|e| e.to_string())?;
    let payload = z.finish().map_err(|e| e.to_string())?;

    let header = Header {
        made_with: format!("threedflow {}", env!("CARGO_PKG_VERSION")),
        name: name.to_string(),
        snapshots: n as u64,
        positions: p.raw_positions.len() as u64,
        faces: (p.face_start.len().max(1) - 1) as u64,
        corners: p.face_verts.len() as u64,
        instances: p.inst_face.len() as u64,
        quantization: quant,
        weights: summary.weights,
        cost: summary.cost,
        view: view.to_string(),
        payload_bytes: payload.len() as u64,
        inflated_bytes: body.len() as u64,
    };
    let header = serde_json::to_vec(&header).map_err(|e| e.to_string())?;
    let mut out = Vec::with_capacity(16 + header.len() + payload.len());
    out.extend(MAGIC);
    out.extend(VERSION.to_le_bytes());
    out.extend((header.len() as u32).to_le_bytes());
    out.extend(&header);
    out.extend(&payload);
    Ok(out)
}

/// Reads the payload's columns, each read checked against what is left.
struct Cursor<'a> {
    b: &'a [u8],
    at: usize,
}

impl Cursor<'_> {
    fn varint(&mut self) -> Option<u64> {
        let mut v = 0u64;
        for shift in (0..64).step_by(7) {
            let byte = *self.b.get(self.at)?;
            self.at += 1;
            v |= ((byte & 0x7f) as u64) << shift;
            if byte & 0x80 == 0 {
                return Some(v);
            }
        }
        None
    }
    fn u32(&mut self) -> Option<u32> {
        u32::try_from(self.varint()?).ok()
    }
    fn deltas(&mut self, n: usize) -> Option<Vec<u32>> {
        // Each value takes at least a byte: a count past what is left is caught here,
        // before anything is allocated for it.
        if n > self.b.len() - self.at {
            return None;
        }
        let mut out = Vec::with_capacity(n);
        let mut prev = 0i64;
        for _ in 0..n {
            prev += unzigzag(self.varint()?);
            out.push(u32::try_from(prev).ok()?);
        }
        Some(out)
    }
    fn bytes(&mut self) -> Option<&[u8]> {
        let n = usize::try_from(self.varint()?).ok()?;
        let s = self.b.get(self.at..self.at.checked_add(n)?)?;
        self.at += n;
        Some(s)
    }
    fn raw(&mut self, n: usize) -> Option<&[u8]> {
        let s = self.b.get(self.at..self.at.checked_add(n)?)?;
        self.at += n;
        Some(s)
    }
    /// `n` values written by [`put_planes`] with `width` bytes each.
    fn planes(&mut self, n: usize, width: u32) -> Option<Vec<u32>> {
        self.planes_of(n, 1, width)?.pop()
    }
    /// `cols` columns of `n` values written by [`put_planes_of`].
    fn planes_of(&mut self, n: usize, cols: usize, width: u32) -> Option<Vec<Vec<u32>>> {
        let raw = self.raw(n.checked_mul(cols)?.checked_mul(width as usize)?)?;
        let mut out = vec![vec![0u32; n]; cols];
        for (k, plane) in raw.chunks_exact(n.max(1)).enumerate() {
            let shift = 8 * (width as usize - 1 - k / cols);
            for (v, &b) in out[k % cols].iter_mut().zip(plane) {
                *v |= (b as u32) << shift;
            }
        }
        Some(out)
    }
}

/// Opens a bundle read from `file` (its name, for messages); `max_inflated` caps the
/// payload's inflated size.
pub fn decode(file: &str, bytes: &[u8], max_inflated: u64) -> Result<Bundle, ImportError> {
    let bad = |detail: String| ImportError::Bundle {
        file: file.to_string(),
        detail,
    };
    let damaged = |what: &str| {
        bad(format!(
            "the file is damaged or incomplete ({what}); save or download it again"
        ))
    };
    if !is_bundle(bytes) {
        return Err(bad(
            "not a .3dflow file (its first bytes are wrong); open a .3dflow saved by 3DFlow, or a .zip of snapshots".into(),
        ));
    }
    let word = |at: usize| -> Option<u32> {
        let s = bytes.get(at..at + 4)?;
        Some(u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
    };
    let version = word(8).ok_or_else(|| damaged("it ends inside its header"))?;
    if version != VERSION {
        return Err(bad(if version > VERSION {
            format!("made by a newer 3DFlow (bundle version {version}; this one reads version {VERSION}); update 3DFlow (reload the page), or open the session's zip")
        } else {
            format!("bundle version {version} is not one this 3DFlow reads (version {VERSION}); save the bundle again from its session")
        }));
    }
    let hlen = word(12).ok_or_else(|| damaged("it ends inside its header"))? as usize;
    let hbytes = bytes
        .get(16..16usize.saturating_add(hlen))
        .ok_or_else(|| damaged("it ends inside its header"))?;
    let header: Header = serde_json::from_slice(hbytes)
        .map_err(|e| damaged(&format!("its header does not read: {e}")))?;
    let payload = &bytes[16 + hlen..];
    if payload.len() as u64 != header.payload_bytes {
        return Err(damaged(&format!(
            "the header promises {} bytes of data, the file holds {}",
            header.payload_bytes,
            payload.len()
        )));
    }
    if header.inflated_bytes > max_inflated {
        return Err(bad(format!(
            "its data inflates to {} MiB, more than the limit of {} MiB; open it with the command-line tool and raise the limit (--max-inflated-mib)",
            header.inflated_bytes >> 20,
            max_inflated >> 20
        )));
    }
    let mut body = Vec::with_capacity(header.inflated_bytes.min(64 << 20) as usize);
    flate2::read::ZlibDecoder::new(payload)
        .take(header.inflated_bytes + 1)
        .read_to_end(&mut body)
        .map_err(|e| damaged(&format!("its data does not inflate: {e}")))?;
    if body.len() as u64 != header.inflated_bytes {
        return Err(damaged(&format!(
            "its data inflates to {} bytes, the header says {}",
            body.len(),
            header.inflated_bytes
        )));
    }
    let parts = columns(&header, &body).ok_or_else(|| {
        damaged("its columns end early or disagree with the counts in its header")
    })?;
    let (parts, summary_json) = parts;
    let parts = parts.map_err(|e| bad(format!("a sidecar in it does not read ({e})")))?;
    let names = parts.names.clone();
    let session = Session::from_parts(parts).map_err(|e| damaged(&e.to_string()))?;
    let summary = SummaryFile::parse(&summary_json).map_err(|e| damaged(&e))?;
    if summary.snapshots != names {
        return Err(damaged(
            "its summary names other snapshots than its session",
        ));
    }
    summary
        .levels(session.num_deltas())
        .map_err(|e| damaged(&e))?;
    Ok(Bundle {
        header,
        session,
        summary_json,
    })
}

type Columns = (Result<SessionParts, String>, String);

/// The payload's columns, or `None` when one is short, too long, or out of range.
fn columns(h: &Header, body: &[u8]) -> Option<Columns> {
    let mut c = Cursor { b: body, at: 0 };
    let count = |v: u64| usize::try_from(v).ok();
    let (nv, nf, nc, ni, n) = (
        count(h.positions)?,
        count(h.faces)?,
        count(h.corners)?,
        count(h.instances)?,
        count(h.snapshots)?,
    );
    let raw_positions: Vec<[f32; 3]> = match &h.quantization {
        Some(q) => {
            if q.bits != 16
                || !q.min.iter().chain(&q.step).all(|x| x.is_finite())
                || q.step.iter().any(|&s| s < 0.0)
            {
                return None;
            }
            let mut axes = c.planes_of(nv, 3, 2)?;
            for a in &mut axes {
                for v in a.iter_mut() {
                    *v = unzigzag16(*v);
                }
                undo_wrapping_deltas(a, 0xffff);
            }
            (0..nv)
                .map(|i| [0, 1, 2].map(|k| dequantize(axes[k][i] as u16, q.min[k], q.step[k])))
                .collect()
        }
        None => {
            let mut axes = Vec::with_capacity(3);
            for _ in 0..3 {
                let mut a = c.planes(nv, 4)?;
                undo_wrapping_deltas(&mut a, u32::MAX);
                axes.push(a);
            }
            let v: Vec<[f32; 3]> = (0..nv)
                .map(|i| [0, 1, 2].map(|k| f32::from_bits(axes[k][i])))
                .collect();
            if v.iter().flatten().any(|x| !x.is_finite()) {
                return None;
            }
            v
        }
    };
    if nf > body.len() - c.at {
        return None;
    }
    let mut face_start = Vec::with_capacity(nf + 1);
    face_start.push(0u32);
    for _ in 0..nf {
        let next = face_start.last()?.checked_add(c.u32()?)?;
        face_start.push(next);
    }
    if *face_start.last()? as usize != nc {
        return None;
    }
    let face_verts = to_running_max(&c.planes(nc, 4)?)?;
    let inst_face = c.deltas(ni)?;
    let inst_add = c.deltas(ni)?;
    if ni > body.len() - c.at {
        return None;
    }
    let mut inst_del = Vec::with_capacity(ni);
    for &a in &inst_add {
        let d = c.u32()?;
        inst_del.push(if d == 0 { NONE } else { a.checked_add(d)? });
    }
    if n > body.len() - c.at {
        return None;
    }
    let mut counts = Vec::with_capacity(n);
    for _ in 0..n {
        counts.push([c.u32()?, c.u32()?]);
    }
    let mut names = Vec::with_capacity(n);
    for _ in 0..n {
        names.push(String::from_utf8(c.bytes()?.to_vec()).ok()?);
    }
    let mut annotations = Vec::with_capacity(n);
    let mut sidecar_error = None;
    for name in &names {
        let j = c.bytes()?;
        annotations.push(if j.is_empty() {
            None
        } else {
            match serde_json::from_slice::<sidecar::SidecarRecord>(j) {
                Ok(r) => Some(r.into()),
                Err(e) => {
                    sidecar_error.get_or_insert(format!("{name}: {e}"));
                    None
                }
            }
        });
    }
    let summary = String::from_utf8(c.bytes()?.to_vec()).ok()?;
    if c.at != body.len() {
        return None;
    }
    let parts = SessionParts {
        raw_positions,
        face_start,
        face_verts,
        inst_face,
        inst_add,
        inst_del,
        names,
        counts,
        annotations,
    };
    Some((
        match sidecar_error {
            Some(e) => Err(e),
            None => Ok(parts),
        },
        summary,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn varints_and_zigzag_round_trip() {
        for v in [0u64, 1, 127, 128, 300, u32::MAX as u64, u64::MAX] {
            let mut b = Vec::new();
            varint(&mut b, v);
            let mut c = Cursor { b: &b, at: 0 };
            assert_eq!(c.varint(), Some(v));
            assert_eq!(c.at, b.len());
        }
        for d in [0i64, 1, -1, 63, -64, i32::MAX as i64, -(u32::MAX as i64)] {
            assert_eq!(unzigzag(zigzag(d)), d);
        }
        // A varint that never ends is refused, not read past 64 bits.
        let b = [0xffu8; 11];
        assert_eq!(Cursor { b: &b, at: 0 }.varint(), None);
    }

    #[test]
    fn planes_deltas_and_running_max_round_trip() {
        let mut state = 0x1234_5678_9abc_def1u64;
        for n in [0usize, 1, 2, 7, 300] {
            let vals: Vec<u32> = (0..n)
                .map(|_| {
                    state ^= state << 13;
                    state ^= state >> 7;
                    state ^= state << 17;
                    match state % 3 {
                        0 => (state >> 8) as u32,
                        1 => (state >> 50) as u32,
                        _ => 0,
                    }
                })
                .collect();
            // Three columns, plane-major.
            let cols: Vec<Vec<u32>> = (0..3)
                .map(|k| vals.iter().map(|x| x.rotate_left(k) & 0xffff).collect())
                .collect();
            let mut b = Vec::new();
            put_planes_of(&mut b, &cols, 2);
            assert_eq!(Cursor { b: &b, at: 0 }.planes_of(n, 3, 2), Some(cols));
            for (mask, width) in [(0xffffu32, 2u32), (u32::MAX, 4)] {
                let v: Vec<u32> = vals.iter().map(|x| x & mask).collect();
                let mut b = Vec::new();
                put_planes(&mut b, &wrapping_deltas(&v, mask), width);
                let mut c = Cursor { b: &b, at: 0 };
                let mut back = c.planes(n, width).expect("planes");
                undo_wrapping_deltas(&mut back, mask);
                assert_eq!(back, v);
                assert_eq!(c.at, b.len());
            }
            // Vertex ids below 2³¹ (a session's vertex table is far smaller).
            let ids: Vec<u32> = vals.iter().map(|x| x & 0x7fff_ffff).collect();
            assert_eq!(to_running_max(&from_running_max(&ids)), Some(ids.clone()));
        }
        // New vertices in order code as 0.
        assert_eq!(from_running_max(&[0, 1, 2, 1, 3]), vec![0, 0, 0, 4, 0]);
        for d in [0u32, 1, 0xffff, 0x8000, 0x7fff, 12345] {
            assert_eq!(unzigzag16(zigzag16(d)), d);
        }
        assert_eq!(
            (zigzag16(0xffff), zigzag16(1)),
            (1, 2),
            "-1 and 1 are small"
        );
        // A code that would need a negative id is refused.
        assert_eq!(to_running_max(&[zigzag(1) as u32]), None);
    }

    #[test]
    fn quantization_is_within_half_a_step() {
        let pts = [
            [-1.0f32, 0.0, 5.0],
            [3.0, 0.0, 5.5],
            [0.123_456_7, 0.0, 5.25],
        ];
        let q = quantization(&pts);
        for p in &pts {
            for (k, &x) in p.iter().enumerate() {
                let back = dequantize(quantize(x, q.min[k], q.step[k]), q.min[k], q.step[k]);
                assert!((back as f64 - x as f64).abs() <= q.step[k] / 2.0 + 1e-6);
            }
        }
        // A flat axis (all y = 0) comes back exactly.
        assert_eq!(q.step[1], 0.0);
    }
}
