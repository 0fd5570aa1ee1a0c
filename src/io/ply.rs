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

fn scalar_size(t: &str) -> Option<usize> {
    Some(match t {
        "char" | "int8" | "uchar" | "uint8" => 1,
        "short" | "int16" | "ushort" | "uint16" => 2,
        "int" | "int32" | "uint" | "uint32" | "float" | "float32" => 4,
        "double" | "float64" => 8,
        _ => return None,
    })
}

fn read_scalar(t: &str, b: &[u8]) -> Option<f64> {
    Some(match t {
        "char" | "int8" => *b.first()? as i8 as f64,
        "uchar" | "uint8" => *b.first()? as f64,
        "short" | "int16" => i16::from_le_bytes(b.get(..2)?.try_into().ok()?) as f64,
        "ushort" | "uint16" => u16::from_le_bytes(b.get(..2)?.try_into().ok()?) as f64,
        "int" | "int32" => i32::from_le_bytes(b.get(..4)?.try_into().ok()?) as f64,
        "uint" | "uint32" => u32::from_le_bytes(b.get(..4)?.try_into().ok()?) as f64,
        "float" | "float32" => f32::from_le_bytes(b.get(..4)?.try_into().ok()?) as f64,
        "double" | "float64" => f64::from_le_bytes(b.get(..8)?.try_into().ok()?),
        _ => return None,
    })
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
            let data = bytes.get(at..at.checked_add(stride.checked_mul(*count)?)?)?;
            mesh.positions.reserve(*count);
            for v in data.chunks_exact(stride) {
                let get = |(o, t): (usize, &str)| read_scalar(t, &v[o..]).map(|x| x as f32);
                let p = [get(ox)?, get(oy)?, get(oz)?];
                if !p.iter().all(|c| c.is_finite()) {
                    return None;
                }
                mesh.positions.push(p);
            }
            at += data.len();
        } else {
            let [(pname, ct, Some(it))] = props.as_slice() else {
                return None;
            };
            if pname != "vertex_indices" && pname != "vertex_index" {
                return None;
            }
            let (cs, is) = (scalar_size(ct)?, scalar_size(it)?);
            let mut idx = Vec::with_capacity(8);
            for _ in 0..*count {
                let n = read_scalar(ct, bytes.get(at..)?)? as usize;
                at += cs;
                idx.clear();
                for _ in 0..n {
                    let i = read_scalar(it, bytes.get(at..)?)?;
                    at += is;
                    if i < 0.0 || i >= mesh.positions.len() as f64 {
                        return None;
                    }
                    idx.push(i as u32);
                }
                mesh.push_face(&idx);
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
