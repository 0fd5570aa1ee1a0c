//! OBJ through tobj: polygons kept as polygons, negative indices resolved, every
//! object/group merged into one mesh. tobj reports no line numbers, so on an error the
//! text is scanned once more to find the offending line.

use super::error::ImportError;
use crate::flow::PolyMesh;

/// Parses one OBJ snapshot.
pub fn read_obj(entry: &str, bytes: &[u8]) -> Result<PolyMesh, ImportError> {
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
    ImportError::parse(entry, None, format!("not a valid OBJ file ({err})"))
}

fn short(s: &str) -> String {
    if s.chars().count() > 40 {
        format!("{}…", s.chars().take(40).collect::<String>())
    } else {
        s.to_string()
    }
}
