//! PLY, ASCII and binary: `vertex` x/y/z and `face` `vertex_indices` (or `vertex_index`)
//! lists.
//!
//! Binary little-endian files with only `vertex` and `face` elements (what exporters
//! write) take a direct fast path; everything else, and every error, goes to ply-rs-bw,
//! the reference reader. Tests check that both give the same mesh.

use super::error::ImportError;
use crate::flow::PolyMesh;
use ply_rs_bw::parser::Parser;
use ply_rs_bw::ply::{DefaultElement, Property};

fn scalar(p: &Property) -> Option<f32> {
    Some(match *p {
        Property::Float(v) => v,
        Property::Double(v) => v as f32,
        Property::Char(v) => v as f32,
        Property::UChar(v) => v as f32,
        Property::Short(v) => v as f32,
        Property::UShort(v) => v as f32,
        Property::Int(v) => v as f32,
        Property::UInt(v) => v as f32,
        _ => return None,
    })
}

fn list(p: &Property) -> Option<Vec<i64>> {
    Some(match p {
        Property::ListChar(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListUChar(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListShort(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListUShort(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListInt(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListUInt(v) => v.iter().map(|&x| x as i64).collect(),
        _ => return None,
    })
}

/// Parses one PLY snapshot.
pub fn read_ply(entry: &str, bytes: &[u8]) -> Result<PolyMesh, ImportError> {
    match read_ply_fast(bytes) {
        Some(m) => Ok(m),
        None => read_ply_reference(entry, bytes),
    }
}

/// A binary scalar type of the header, resolved once per property (not per value).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(t: &str) -> Option<Scalar> {
        Some(match t {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    /// The value at the start of `b` (little-endian), or None when `b` is too short.
    #[inline]
    fn read(self, b: &[u8]) -> Option<f64> {
        fn le<const N: usize>(b: &[u8]) -> Option<[u8; N]> {
            b.get(..N)?.try_into().ok()
        }
        Some(match self {
            Scalar::I8 => *b.first()? as i8 as f64,
            Scalar::U8 => *b.first()? as f64,
            Scalar::I16 => i16::from_le_bytes(le(b)?) as f64,
            Scalar::U16 => u16::from_le_bytes(le(b)?) as f64,
            Scalar::I32 => i32::from_le_bytes(le(b)?) as f64,
            Scalar::U32 => u32::from_le_bytes(le(b)?) as f64,
            Scalar::F32 => f32::from_le_bytes(le(b)?) as f64,
            Scalar::F64 => f64::from_le_bytes(le(b)?),
        })
    }
}

fn scalar_size(t: &str) -> Option<usize> {
    Scalar::parse(t).map(Scalar::size)
}

/// A property: name, type (the count type for lists), and the item type for lists.
type Property3 = (String, String, Option<String>);
/// A header element: name, count, properties.
type Element = (String, usize, Vec<Property3>);

/// The fast path for binary little-endian vertex/face files; `None` defers to ply-rs-bw.
pub fn read_ply_fast(bytes: &[u8]) -> Option<PolyMesh> {
    let end = bytes.windows(11).position(|w| w == b"end_header\n")? + 11;
    let header = std::str::from_utf8(&bytes[..end]).ok()?;
    let mut lines = header.lines();
    if lines.next()?.trim() != "ply" {
        return None;
    }
    let mut elements: Vec<Element> = Vec::new();
    let mut binary_le = false;
    for line in lines {
        let t: Vec<&str> = line.split_whitespace().collect();
        match t.as_slice() {
            ["format", "binary_little_endian", "1.0"] => binary_le = true,
            ["format", ..] => return None,
            ["element", name, n] => elements.push((name.to_string(), n.parse().ok()?, Vec::new())),
            ["property", "list", ct, it, name] => elements.last_mut()?.2.push((
                name.to_string(),
                ct.to_string(),
                Some(it.to_string()),
            )),
            ["property", ty, name] => {
                elements
                    .last_mut()?
                    .2
                    .push((name.to_string(), ty.to_string(), None))
            }
            ["comment", ..] | ["obj_info", ..] | ["end_header"] | [] => {}
            _ => return None,
        }
    }
    if !binary_le || elements.iter().any(|e| e.0 != "vertex" && e.0 != "face") {
        return None;
    }
    let mut mesh = PolyMesh::default();
    let mut at = end;
    for (name, count, props) in &elements {
        if name == "vertex" {
            if props.iter().any(|p| p.2.is_some()) {
                return None;
            }
            let mut offs = [None; 3];
            let mut stride = 0;
            for (pname, ty, _) in props {
                let k = ["x", "y", "z"].iter().position(|n| n == pname);
                if let Some(k) = k {
                    offs[k] = Some((stride, ty.as_str()));
                }
                stride += scalar_size(ty)?;
            }
            let [Some(ox), Some(oy), Some(oz)] = offs else {
                return None;
            };
            let (ox, oy, oz) = (
                (ox.0, Scalar::parse(ox.1)?),
                (oy.0, Scalar::parse(oy.1)?),
                (oz.0, Scalar::parse(oz.1)?),
            );
            let data = bytes.get(at..at.checked_add(stride.checked_mul(*count)?)?)?;
            mesh.positions.reserve(*count);
            if [ox, oy, oz] == [(0, Scalar::F32), (4, Scalar::F32), (8, Scalar::F32)] {
                // The common layout (as Blender and most tools write): three f32 first.
                for v in data.chunks_exact(stride) {
                    let f = |o: usize| f32::from_le_bytes([v[o], v[o + 1], v[o + 2], v[o + 3]]);
                    let p = [f(0), f(4), f(8)];
                    if !p.iter().all(|c| c.is_finite()) {
                        return None;
                    }
                    mesh.positions.push(p);
                }
            } else {
                for v in data.chunks_exact(stride) {
                    let get = |(o, t): (usize, Scalar)| t.read(&v[o..]).map(|x| x as f32);
                    let p = [get(ox)?, get(oy)?, get(oz)?];
                    if !p.iter().all(|c| c.is_finite()) {
                        return None;
                    }
                    mesh.positions.push(p);
                }
            }
            at += data.len();
        } else {
            let [(pname, ct, Some(it))] = props.as_slice() else {
                return None;
            };
            if pname != "vertex_indices" && pname != "vertex_index" {
                return None;
            }
            let (ct, it) = (Scalar::parse(ct)?, Scalar::parse(it)?);
            let (cs, is) = (ct.size(), it.size());
            let nv = mesh.positions.len();
            mesh.face_sizes.reserve(*count);
            mesh.indices.reserve(count.saturating_mul(3));
            for _ in 0..*count {
                let n = ct.read(bytes.get(at..)?)?;
                if n < 0.0 {
                    return None;
                }
                let n = n as usize;
                at += cs;
                let list = bytes.get(at..at.checked_add(n.checked_mul(is)?)?)?;
                at += list.len();
                if matches!(it, Scalar::U32 | Scalar::I32) {
                    // 32-bit indices: negative i32 read as u32 are out of range too.
                    for c in list.chunks_exact(4) {
                        let i = u32::from_le_bytes([c[0], c[1], c[2], c[3]]);
                        if i as usize >= nv {
                            return None;
                        }
                        mesh.indices.push(i);
                    }
                } else {
                    for c in list.chunks_exact(is) {
                        let i = it.read(c)?;
                        if i < 0.0 || i >= nv as f64 {
                            return None;
                        }
                        mesh.indices.push(i as u32);
                    }
                }
                mesh.face_sizes.push(n as u32);
            }
        }
    }
    Some(mesh)
}

/// The reference path through ply-rs-bw.
pub fn read_ply_reference(entry: &str, bytes: &[u8]) -> Result<PolyMesh, ImportError> {
    let parser = Parser::<DefaultElement>::new();
    let mut cur = std::io::Cursor::new(bytes);
    let ply = parser.read_ply(&mut cur).map_err(|e| {
        ImportError::parse(
            entry,
            None,
            format!("not a valid PLY file ({e}); re-export it"),
        )
    })?;
    let mut mesh = PolyMesh::default();
    let verts = ply
        .payload
        .get("vertex")
        .ok_or_else(|| ImportError::parse(entry, None, "PLY file has no 'vertex' element"))?;
    for (k, v) in verts.iter().enumerate() {
        let get = |n: &str| v.get(n).and_then(scalar);
        match (get("x"), get("y"), get("z")) {
            (Some(x), Some(y), Some(z)) => mesh.positions.push([x, y, z]),
            _ => {
                return Err(ImportError::parse(
                    entry,
                    None,
                    format!("vertex {k} lacks numeric x, y, z properties"),
                ))
            }
        }
    }
    let n = mesh.positions.len() as i64;
    if let Some(faces) = ply.payload.get("face") {
        for (k, f) in faces.iter().enumerate() {
            let idx = f
                .get("vertex_indices")
                .or_else(|| f.get("vertex_index"))
                .and_then(list)
                .ok_or_else(|| {
                    ImportError::parse(entry, None, format!("face {k} has no vertex_indices list"))
                })?;
            if let Some(&bad) = idx.iter().find(|&&i| i < 0 || i >= n) {
                return Err(ImportError::parse(
                    entry,
                    None,
                    format!("face {k} refers to vertex {bad}, but the file has {n} vertices"),
                ));
            }
            let idx: Vec<u32> = idx.iter().map(|&i| i as u32).collect();
            mesh.push_face(&idx);
        }
    }
    Ok(mesh)
}
