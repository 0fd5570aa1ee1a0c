//! A compact binary form of a [`Session`], for handing a read session from the web worker
//! to the page in one transferable buffer: little-endian u32/f32 columns behind a magic
//! and a version. Decoding checks every length and index (`Session::from_parts`), in one go or a slice at a
//! time ([`Decoding`]).

use crate::flow::parts::{fill_with, Assembly};
use crate::flow::session::SessionParts;
use crate::flow::{FlowError, Session};

const MAGIC: &[u8; 4] = b"3DFS";
const VERSION: u32 = 2;

/// Where the encoding is written: a buffer handed on (`emit`) each time it holds a
/// piece's worth, and a fresh one begun.
struct Pieces<F: FnMut(Vec<u8>)> {
    out: Vec<u8>,
    piece: usize,
    left: usize,
    emit: F,
}

impl<F: FnMut(Vec<u8>)> Pieces<F> {
    fn put(&mut self, bytes: &[u8]) {
        self.out.extend_from_slice(bytes);
        self.flush_if_full();
    }

    fn flush_if_full(&mut self) {
        if self.out.len() >= self.piece {
            self.left -= self.out.len();
            let next = match self.left {
                0 => Vec::new(),
                left => Vec::with_capacity(self.piece.min(left) + VALUES * 4),
            };
            (self.emit)(std::mem::replace(&mut self.out, next));
        }
    }

    /// A column: its length, then its values, a run of them between looks at the piece.
    fn u32s(&mut self, n: usize, v: impl Iterator<Item = u32>) {
        self.put(&(n as u32).to_le_bytes());
        let mut v = v.peekable();
        while v.peek().is_some() {
            for x in v.by_ref().take(VALUES) {
                self.out.extend(x.to_le_bytes());
            }
            self.flush_if_full();
        }
    }
}

/// Values written between two looks at whether a piece is full.
const VALUES: usize = 1 << 16;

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
    let mut whole = Vec::new();
    encode_in_pieces(session, usize::MAX, |p| whole = p);
    whole
}

/// [`encode`], handed on a piece of about `piece` bytes at a time (the last shorter), so
/// that no more than a piece of it is held beside the session: at the paper's scale the
/// whole is 300 MB, which the worker's memory would keep once grown to hold it.
pub fn encode_in_pieces(session: &Session, piece: usize, emit: impl FnMut(Vec<u8>)) {
    let c = session.columns();
    let annotations = annotation_bytes(session);
    let size = size_with(session, &annotations);
    let piece = piece.clamp(1, size);
    let mut out = Pieces {
        out: Vec::with_capacity(piece.saturating_add(VALUES * 4).min(size)),
        piece,
        left: size,
        emit,
    };
    out.put(MAGIC);
    out.put(&VERSION.to_le_bytes());
    out.u32s(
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
        out.u32s(col.len(), col.iter().copied());
    }
    out.u32s(
        2 * c.snapshots.len(),
        c.snapshots.iter().flat_map(|s| s.counts()),
    );
    out.put(&(c.snapshots.len() as u32).to_le_bytes());
    for s in c.snapshots {
        out.put(&(s.name.len() as u32).to_le_bytes());
        out.put(s.name.as_bytes());
    }
    for j in &annotations {
        out.put(&(j.len() as u32).to_le_bytes());
        out.put(j);
    }
    if !out.out.is_empty() {
        (out.emit)(out.out);
    }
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
    /// A column's place: where its `n` values start, skipped over.
    fn column(&mut self) -> Option<(usize, usize)> {
        let n = self.u32()? as usize;
        let at = self.at;
        self.bytes(n.checked_mul(4)?)?;
        Some((at, n))
    }
    fn bytes(&mut self, n: usize) -> Option<&[u8]> {
        let s = self.b.get(self.at..self.at.checked_add(n)?)?;
        self.at += n;
        Some(s)
    }
}

fn bad() -> FlowError {
    FlowError::Malformed {
        snapshot: "(session data)".into(),
        what: "the session buffer is truncated or from another version; reload the page".into(),
    }
}

/// Appends the next values of `src` (`N` bytes each, `read` turning them into one) to
/// `dst`, whose length is where it resumes, at most `work` of them; true once it holds
/// every value. A run of whole chunks, which the compiler turns into plain loads.
fn copy_values<T, const N: usize>(
    dst: &mut Vec<T>,
    src: &[u8],
    work: &mut usize,
    read: impl Fn(&[u8; N]) -> T,
) -> bool {
    let (chunks, _) = src.as_chunks::<N>();
    fill_with(dst, chunks.len(), work, |r| chunks[r].iter().map(read))
}

/// Decodes a session encoded by [`encode`].
pub fn decode(bytes: &[u8]) -> Result<Session, FlowError> {
    let mut d = Decoding::new(bytes)?;
    loop {
        if let Some(s) = d.step(usize::MAX)? {
            return Ok(s);
        }
    }
}

/// A session being decoded a slice at a time: what [`decode`] does in one go, split so
/// that the page's thread can decode a session of hundreds of megabytes between frames
/// (each [`Decoding::step`] does about as much work as it is given: values copied,
/// indices checked, areas computed).
pub struct Decoding<B> {
    /// The encoded bytes, until every column is copied out of them.
    bytes: Option<B>,
    /// Where each column starts and how many values it has: positions (3 per vertex),
    /// face offsets, face vertices, instance faces, adds, deletes, and the counts.
    columns: [(usize, usize); 7],
    /// Where each snapshot's annotation lies.
    notes: Vec<(usize, usize)>,
    parts: SessionParts,
    assembly: Option<Assembly>,
}

impl<B: AsRef<[u8]>> Decoding<B> {
    /// Reads the header, the columns' lengths and the names; the columns are copied by
    /// [`Decoding::step`].
    pub fn new(bytes: B) -> Result<Decoding<B>, FlowError> {
        let mut r = Reader {
            b: bytes.as_ref(),
            at: 0,
        };
        if r.bytes(4) != Some(MAGIC.as_slice()) || r.u32() != Some(VERSION) {
            return Err(bad());
        }
        let mut columns = [(0, 0); 7];
        for c in &mut columns {
            *c = r.column().ok_or_else(bad)?;
        }
        if columns[0].1 % 3 != 0 {
            return Err(bad());
        }
        let nn = r.u32().ok_or_else(bad)? as usize;
        let mut names = Vec::with_capacity(nn.min(1 << 20));
        for _ in 0..nn {
            let len = r.u32().ok_or_else(bad)? as usize;
            let s = r.bytes(len).ok_or_else(bad)?;
            names.push(String::from_utf8_lossy(s).into_owned());
        }
        if columns[6].1 != 2 * nn {
            return Err(bad());
        }
        let mut notes = Vec::with_capacity(nn);
        for _ in 0..nn {
            let len = r.u32().ok_or_else(bad)? as usize;
            let at = r.at;
            r.bytes(len).ok_or_else(bad)?;
            notes.push((at, len));
        }
        // Each column made at its size at once: grown as it fills, a column of hundreds of
        // megabytes would be copied each time it doubles.
        let parts = SessionParts {
            raw_positions: Vec::with_capacity(columns[0].1 / 3),
            face_start: Vec::with_capacity(columns[1].1),
            face_verts: Vec::with_capacity(columns[2].1),
            inst_face: Vec::with_capacity(columns[3].1),
            inst_add: Vec::with_capacity(columns[4].1),
            inst_del: Vec::with_capacity(columns[5].1),
            counts: Vec::with_capacity(nn),
            names,
            ..Default::default()
        };
        Ok(Decoding {
            bytes: Some(bytes),
            columns,
            notes,
            parts,
            assembly: None,
        })
    }

    /// About `work` more values decoded; the session once it is whole, or the first
    /// thing found wrong.
    pub fn step(&mut self, work: usize) -> Result<Option<Session>, FlowError> {
        let mut work = work.max(1);
        if let Some(bytes) = self.bytes.take() {
            if !self.copy(bytes.as_ref(), &mut work)? {
                self.bytes = Some(bytes);
                return Ok(None);
            }
            // The bytes are let go of here, before the session is assembled.
            self.assembly = Some(Assembly::new(std::mem::take(&mut self.parts))?);
        }
        match &mut self.assembly {
            Some(a) => a.step(work),
            None => Err(bad()),
        }
    }

    /// Copies the next values out of the bytes; true once every column is out.
    fn copy(&mut self, b: &[u8], work: &mut usize) -> Result<bool, FlowError> {
        let c = self.columns;
        let p = &mut self.parts;
        let (at, n) = c[0];
        if !copy_values(
            &mut p.raw_positions,
            &b[at..at + 4 * n],
            work,
            |x: &[u8; 12]| {
                let f = |k: usize| f32::from_le_bytes([x[k], x[k + 1], x[k + 2], x[k + 3]]);
                [f(0), f(4), f(8)]
            },
        ) {
            return Ok(false);
        }
        for (col, &(at, n)) in [
            &mut p.face_start,
            &mut p.face_verts,
            &mut p.inst_face,
            &mut p.inst_add,
            &mut p.inst_del,
        ]
        .into_iter()
        .zip(&c[1..6])
        {
            if !copy_values(col, &b[at..at + 4 * n], work, |x: &[u8; 4]| {
                u32::from_le_bytes(*x)
            }) {
                return Ok(false);
            }
        }
        // Two counts a snapshot: its faces and its dropped faces.
        let (at, n) = c[6];
        if !copy_values(&mut p.counts, &b[at..at + 4 * n], work, |x: &[u8; 8]| {
            let u = |k: usize| u32::from_le_bytes([x[k], x[k + 1], x[k + 2], x[k + 3]]);
            [u(0), u(4)]
        }) {
            return Ok(false);
        }
        while p.annotations.len() < self.notes.len() {
            if *work == 0 {
                return Ok(false);
            }
            let (at, len) = self.notes[p.annotations.len()];
            let a = super::sidecar::annotation_from_bytes(&b[at..at + len]).map_err(|e| {
                FlowError::Malformed {
                    snapshot: p
                        .names
                        .get(p.annotations.len())
                        .cloned()
                        .unwrap_or_default(),
                    what: format!("its annotation does not decode ({e}); reload the page"),
                }
            })?;
            p.annotations.push(a);
            *work = work.saturating_sub(1 + len / 16);
        }
        Ok(true)
    }
}
