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
//!
//! The column codings (varints, zigzag, byte planes, running maximum, quantization) and
//! the bounds-checked reader are in [`codec`], with their round-trip tests.

mod codec;

use super::error::ImportError;
use super::sidecar;
use super::summary_json::SummaryFile;
use crate::flow::session::{SessionParts, NONE};
use crate::flow::Session;
use codec::*;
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
    // The columns borrowed, not copied: at the paper's scale a copy is 300 MB more.
    let p = session.columns();
    let n = p.snapshots.len();
    let mut body = Vec::with_capacity(8 * p.raw_positions.len() + 4 * p.face_verts.len());
    let quant = match precision {
        Precision::Quantized16 => Some(quantization(p.raw_positions)),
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
    put_planes(&mut body, &from_running_max(p.face_verts), 4);
    put_deltas(&mut body, p.inst_face.iter().copied());
    put_deltas(&mut body, p.inst_add.iter().copied());
    for (&a, &d) in p.inst_add.iter().zip(p.inst_del) {
        varint(&mut body, if d == NONE { 0 } else { (d - a) as u64 });
    }
    for c in p.snapshots.iter().map(|s| s.counts()) {
        varint(&mut body, c[0] as u64);
        varint(&mut body, c[1] as u64);
    }
    for s in p.snapshots {
        put_bytes(&mut body, s.name.as_bytes());
    }
    for s in p.snapshots {
        put_bytes(&mut body, &sidecar::annotation_bytes(s.annotation.as_ref()));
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
        annotations.push(
            sidecar::annotation_from_bytes(c.bytes()?).unwrap_or_else(|e| {
                sidecar_error.get_or_insert(format!("{name}: {e}"));
                None
            }),
        );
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
