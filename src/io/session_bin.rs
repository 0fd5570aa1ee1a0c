//! A compact binary form of a [`Session`], for handing a read session from the web worker
//! to the page in one transferable buffer: little-endian u32/f32 columns behind a magic
//! and a version. Decoding checks every length and index (`Session::from_parts`).

use crate::flow::session::SessionParts;
use crate::flow::{FlowError, Session};

const MAGIC: &[u8; 4] = b"3DFS";
const VERSION: u32 = 2;

fn put_u32s(out: &mut Vec<u8>, n: usize, v: impl Iterator<Item = u32>) {
    out.extend((n as u32).to_le_bytes());
    for x in v {
        out.extend(x.to_le_bytes());
    }
}

/// The annotations' bytes: the JSON of each snapshot's sidecar (empty when none).
fn annotation_bytes(session: &Session) -> Vec<Vec<u8>> {
    (session.columns().snapshots.iter())
        .map(|s| super::sidecar::annotation_bytes(s.annotation.as_ref()))
        .collect()
}

/// The length of [`encode`]'s bytes, given the annotations' bytes.
fn size_with(session: &Session, annotations: &[Vec<u8>]) -> usize {
    let c = session.columns();
    let columns = 12 * c.raw_positions.len()
        + 4 * (c.face_start.len() + c.face_verts.len())
        + 4 * (c.inst_face.len() + c.inst_add.len() + c.inst_del.len())
        + 8 * c.snapshots.len();
    let names: usize = c.snapshots.iter().map(|s| 4 + s.name.len()).sum();
    let notes: usize = annotations.iter().map(|a| 4 + a.len()).sum();
    // The magic, the version, 7 column lengths and the name count.
    8 + 7 * 4 + 4 + columns + names + notes
}

/// The length of [`encode`]'s bytes, known before encoding: the buffer is made that size
/// at once (at the paper's scale it is 300 MB, and a buffer that grows as it is filled
/// holds twice that, and the old one beside it, while it moves).
pub fn encoded_size(session: &Session) -> usize {
    size_with(session, &annotation_bytes(session))
}

/// Encodes a session, its columns written straight from the session (no copy of it).
pub fn encode(session: &Session) -> Vec<u8> {
    let c = session.columns();
    let annotations = annotation_bytes(session);
    let mut out = Vec::with_capacity(size_with(session, &annotations));
    out.extend(MAGIC);
    out.extend(VERSION.to_le_bytes());
    put_u32s(
        &mut out,
        3 * c.raw_positions.len(),
        c.raw_positions.iter().flatten().map(|x| x.to_bits()),
    );
    for col in [
        c.face_start,
        c.face_verts,
        c.inst_face,
        c.inst_add,
        c.inst_del,
    ] {
        put_u32s(&mut out, col.len(), col.iter().copied());
    }
    put_u32s(
        &mut out,
        2 * c.snapshots.len(),
        c.snapshots.iter().flat_map(|s| s.counts()),
    );
    out.extend((c.snapshots.len() as u32).to_le_bytes());
    for s in c.snapshots {
        out.extend((s.name.len() as u32).to_le_bytes());
        out.extend(s.name.as_bytes());
    }
    for j in &annotations {
        out.extend((j.len() as u32).to_le_bytes());
        out.extend(j);
    }
    out
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn u32(&mut self) -> Option<u32> {
        let s = self.b.get(self.at..self.at + 4)?;
        self.at += 4;
        Some(u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
    }
    fn u32s(&mut self) -> Option<Vec<u32>> {
        let n = self.u32()? as usize;
        let bytes = self
            .b
            .get(self.at..self.at.checked_add(n.checked_mul(4)?)?)?;
        self.at += n * 4;
        Some(
            bytes
                .chunks_exact(4)
                .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .collect(),
        )
    }
    fn bytes(&mut self, n: usize) -> Option<&[u8]> {
        let s = self.b.get(self.at..self.at.checked_add(n)?)?;
        self.at += n;
        Some(s)
    }
}

/// Decodes a session encoded by [`encode`].
pub fn decode(bytes: &[u8]) -> Result<Session, FlowError> {
    let bad = || FlowError::Malformed {
        snapshot: "(session data)".into(),
        what: "the session buffer is truncated or from another version; reload the page".into(),
    };
    let mut r = Reader { b: bytes, at: 0 };
    if r.bytes(4) != Some(MAGIC.as_slice()) || r.u32() != Some(VERSION) {
        return Err(bad());
    }
    let pos = r.u32s().ok_or_else(bad)?;
    if pos.len() % 3 != 0 {
        return Err(bad());
    }
    let raw_positions = pos
        .chunks_exact(3)
        .map(|c| {
            [
                f32::from_bits(c[0]),
                f32::from_bits(c[1]),
                f32::from_bits(c[2]),
            ]
        })
        .collect();
    let face_start = r.u32s().ok_or_else(bad)?;
    let face_verts = r.u32s().ok_or_else(bad)?;
    let inst_face = r.u32s().ok_or_else(bad)?;
    let inst_add = r.u32s().ok_or_else(bad)?;
    let inst_del = r.u32s().ok_or_else(bad)?;
    let counts = r.u32s().ok_or_else(bad)?;
    let nn = r.u32().ok_or_else(bad)? as usize;
    let mut names = Vec::with_capacity(nn.min(1 << 20));
    for _ in 0..nn {
        let len = r.u32().ok_or_else(bad)? as usize;
        let s = r.bytes(len).ok_or_else(bad)?;
        names.push(String::from_utf8_lossy(s).into_owned());
    }
    if counts.len() != 2 * nn {
        return Err(bad());
    }
    let mut annotations = Vec::with_capacity(nn);
    for _ in 0..nn {
        let len = r.u32().ok_or_else(bad)? as usize;
        let s = r.bytes(len).ok_or_else(bad)?;
        let a = super::sidecar::annotation_from_bytes(s).map_err(|e| FlowError::Malformed {
            snapshot: names.get(annotations.len()).cloned().unwrap_or_default(),
            what: format!("its annotation does not decode ({e}); reload the page"),
        })?;
        annotations.push(a);
    }
    Session::from_parts(SessionParts {
        raw_positions,
        face_start,
        face_verts,
        inst_face,
        inst_add,
        inst_del,
        names,
        counts: counts.chunks_exact(2).map(|c| [c[0], c[1]]).collect(),
        annotations,
    })
}
