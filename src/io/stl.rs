//! STL, ASCII and binary, through stl_io.

use super::error::ImportError;
use crate::flow::PolyMesh;

/// Parses one STL snapshot.
pub fn read_stl(entry: &str, bytes: &[u8]) -> Result<PolyMesh, ImportError> {
    let mut cur = std::io::Cursor::new(bytes);
    let m = stl_io::read_stl(&mut cur).map_err(|e| {
        let line = ascii_error_line(bytes);
        ImportError::parse(
            entry,
            line,
            format!("not a valid STL file ({e}); re-export it"),
        )
    })?;
    let mut mesh = PolyMesh {
        positions: m.vertices.iter().map(|v| [v[0], v[1], v[2]]).collect(),
        ..Default::default()
    };
    for f in &m.faces {
        let [a, b, c] = f.vertices;
        mesh.push_face(&[a as u32, b as u32, c as u32]);
    }
    Ok(mesh)
}

/// For ASCII STL, the first line that does not fit the grammar.
fn ascii_error_line(bytes: &[u8]) -> Option<usize> {
    if !bytes.starts_with(b"solid") {
        return None;
    }
    let t = String::from_utf8_lossy(bytes);
    for (n, line) in t.lines().enumerate() {
        let mut it = line.split_whitespace();
        match it.next() {
            None | Some("solid" | "endsolid" | "outer" | "endloop" | "endfacet") => {}
            Some("facet") | Some("vertex") => {
                let rest: Vec<&str> = it.collect();
                let nums = if line.trim_start().starts_with("facet") {
                    rest.get(1..).unwrap_or(&[])
                } else {
                    &rest[..]
                };
                if nums.len() != 3 || nums.iter().any(|t| t.parse::<f32>().is_err()) {
                    return Some(n + 1);
                }
            }
            Some(_) => return Some(n + 1),
        }
    }
    None
}
