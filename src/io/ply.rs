//! PLY, ASCII and binary, through ply-rs-bw: `vertex` x/y/z and `face`
//! `vertex_indices` (or `vertex_index`) lists.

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
