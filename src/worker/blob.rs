//! A dropped, picked or downloaded file read where it lies: a `Blob` (browser memory, or
//! the disk behind a `File`) read a slice at a time with `FileReaderSync`, so that a zip
//! of any size is never copied whole into the worker's memory (wasm32, worker only).

use crate::io::{bundle, Source};
use js_sys::Uint8Array;
use std::cell::Cell;
use std::io::{Error, Read, Seek, SeekFrom};
use std::rc::Rc;
use web_sys::{Blob, FileReaderSync};

/// How much is read from the blob at a time.
const CHUNK: u64 = 4 << 20;

/// The most read at once for an [`Expected`] part.
const EXPECTED_MAX: u64 = 64 << 20;

/// The part of the blob about to be read, `(offset, length)`: a zip entry, its header and
/// its data. A helper that inflates every other entry reads just that part; a whole
/// chunk from there would hold the entries that other helpers read, and each helper
/// would read the whole file.
pub type Expected = Rc<Cell<Option<(u64, u64)>>>;

/// Parts of the blob handed over already read, `(offset, bytes)`: a helper's snapshot
/// and sidecar as the reading worker read them (`prefetch`). A read inside one is served
/// from it.
pub type Preloaded = Rc<std::cell::RefCell<Vec<(u64, Vec<u8>)>>>;

/// Bytes `[at, end)` of `blob`, read with `reader`, as JavaScript holds them.
pub fn read_js(
    blob: &Blob,
    reader: &FileReaderSync,
    at: u64,
    end: u64,
) -> std::io::Result<js_sys::ArrayBuffer> {
    let part = blob
        .slice_with_f64_and_f64(at as f64, end as f64)
        .map_err(|e| Error::other(format!("the file could not be read ({e:?})")))?;
    reader.read_as_array_buffer(&part).map_err(|e| {
        Error::other(format!(
            "the file could not be read at byte {at} ({e:?}); was it moved or changed?"
        ))
    })
}

/// `Read + Seek` over a blob, one chunk cached.
pub struct BlobReader {
    blob: Blob,
    reader: FileReaderSync,
    size: u64,
    pos: u64,
    /// The chunk read last, and where it starts.
    chunk: Vec<u8>,
    chunk_at: u64,
    expected: Expected,
    preloaded: Preloaded,
}

impl BlobReader {
    /// A reader at the start of `blob`.
    pub fn new(blob: Blob) -> Result<BlobReader, String> {
        let reader = FileReaderSync::new()
            .map_err(|e| format!("this browser cannot read files in a worker ({e:?})"))?;
        Ok(BlobReader {
            size: blob.size() as u64,
            blob,
            reader,
            pos: 0,
            chunk: Vec::new(),
            chunk_at: 0,
            expected: Expected::default(),
            preloaded: Preloaded::default(),
        })
    }

    /// Where the part about to be read is told (see [`Expected`]).
    pub fn expected(&self) -> Expected {
        self.expected.clone()
    }

    /// Where parts already read are handed over (see [`Preloaded`]).
    pub fn preloaded(&self) -> Preloaded {
        self.preloaded.clone()
    }

    /// The blob's size, bytes.
    pub fn size(&self) -> u64 {
        self.size
    }

    /// Bytes `[at, at + len)` of the blob (fewer at its end).
    fn slice(&self, at: u64, len: u64) -> std::io::Result<Vec<u8>> {
        let end = (at + len).min(self.size);
        let buf = read_js(&self.blob, &self.reader, at, end)?;
        Ok(Uint8Array::new(&buf).to_vec())
    }

    /// Reads the whole blob (a bundle, a loose snapshot).
    pub fn read_all(mut self) -> std::io::Result<Vec<u8>> {
        let mut out = Vec::with_capacity(self.size as usize);
        self.read_to_end(&mut out)?;
        Ok(out)
    }
}

impl Read for BlobReader {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.pos >= self.size || buf.is_empty() {
            return Ok(0);
        }
        let in_chunk =
            self.pos >= self.chunk_at && self.pos < self.chunk_at + self.chunk.len() as u64;
        if !in_chunk {
            // A part handed over becomes the chunk (the chunk before takes its place).
            let pos = self.pos;
            let mut parts = self.preloaded.borrow_mut();
            if let Some(p) =
                (parts.iter_mut()).find(|(at, b)| pos >= *at && pos - at < b.len() as u64)
            {
                std::mem::swap(&mut self.chunk_at, &mut p.0);
                std::mem::swap(&mut self.chunk, &mut p.1);
                drop(parts);
                return self.read(buf);
            }
            drop(parts);
            // A read larger than a chunk goes straight to the caller.
            if buf.len() as u64 >= CHUNK {
                let bytes = self.slice(self.pos, buf.len() as u64)?;
                buf[..bytes.len()].copy_from_slice(&bytes);
                self.pos += bytes.len() as u64;
                return Ok(bytes.len());
            }
            let len = match self.expected.get() {
                Some((at, len)) if self.pos >= at && self.pos - at < len => {
                    (at + len - self.pos).min(EXPECTED_MAX)
                }
                _ => CHUNK,
            };
            self.chunk = self.slice(self.pos, len)?;
            self.chunk_at = self.pos;
            if self.chunk.is_empty() {
                return Ok(0);
            }
        }
        let off = (self.pos - self.chunk_at) as usize;
        let n = buf.len().min(self.chunk.len() - off);
        buf[..n].copy_from_slice(&self.chunk[off..off + n]);
        self.pos += n as u64;
        Ok(n)
    }
}

impl Seek for BlobReader {
    fn seek(&mut self, to: SeekFrom) -> std::io::Result<u64> {
        let at = match to {
            SeekFrom::Start(p) => Some(p),
            SeekFrom::End(d) => self.size.checked_add_signed(d),
            SeekFrom::Current(d) => self.pos.checked_add_signed(d),
        };
        match at {
            Some(p) => {
                self.pos = p;
                Ok(p)
            }
            None => Err(Error::new(
                std::io::ErrorKind::InvalidInput,
                "a seek before the start of the file",
            )),
        }
    }
}

/// A zip read from `blob` where it lies, named `name` in messages.
pub fn zip_source(name: &str, blob: Blob) -> Result<crate::io::Source, String> {
    zip_source_expecting(name, blob).map(|(source, _, _)| source)
}

/// A zip read from a blob, with where to tell its reader which entry comes next and to
/// hand it parts already read.
pub type Hinted = (crate::io::Source, Expected, Preloaded);

/// [`zip_source`], with its reader's hints.
pub fn zip_source_expecting(name: &str, blob: Blob) -> Result<Hinted, String> {
    let r = BlobReader::new(blob)?;
    let (expected, preloaded) = (r.expected(), r.preloaded());
    let source = crate::io::Source::zip(name, Box::new(r)).map_err(|e| e.to_string())?;
    Ok((source, expected, preloaded))
}

/// The one file of a message: its blob (read where it lies) or its buffer.
pub(super) fn archive_source(
    name: &str,
    buffers: &mut Vec<Vec<u8>>,
    blobs: &mut Vec<web_sys::Blob>,
) -> Result<ArchiveInput, String> {
    if let Some(blob) = blobs.pop() {
        let mut r = BlobReader::new(blob.clone())?;
        let mut head = [0u8; 8];
        let n = r.read(&mut head).map_err(|e| format!("{name}: {e}"))?;
        r.seek(SeekFrom::Start(0))
            .map_err(|e| format!("{name}: {e}"))?;
        if bundle::is_bundle(&head[..n]) {
            // A bundle is small: read whole.
            return r
                .read_all()
                .map(ArchiveInput::Bundle)
                .map_err(|e| format!("{name}: {e}"));
        }
        return Source::zip(name, Box::new(r))
            .map(|s| ArchiveInput::Zip(s, Some(blob.clone())))
            .map_err(|e| e.to_string());
    }
    let bytes = buffers.pop().unwrap_or_default();
    if bundle::is_bundle(&bytes) {
        return Ok(ArchiveInput::Bundle(bytes));
    }
    Source::zip_bytes(name, bytes)
        .map(|s| ArchiveInput::Zip(s, None))
        .map_err(|e| e.to_string())
}

/// What one opened file turned out to be.
pub(super) enum ArchiveInput {
    /// A zip, and the blob it is read from (when it is one).
    Zip(Source, Option<Blob>),
    Bundle(Vec<u8>),
}
