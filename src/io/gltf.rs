//! glTF 2.0 (`.gltf` with embedded or sibling buffers, `.glb`): every mesh primitive of the
//! default scene (or the first scene), node transforms applied, triangles as faces.

use super::error::ImportError;
use crate::flow::PolyMesh;
use base64::Engine;
use glam::{Mat4, Vec3};
use gltf::mesh::Mode;

/// Parses one glTF/GLB snapshot. `sibling` reads a file next to it (external buffers).
pub fn read_gltf(
    entry: &str,
    bytes: &[u8],
    sibling: &mut dyn FnMut(&str) -> Result<Vec<u8>, ImportError>,
) -> Result<PolyMesh, ImportError> {
    // A GLB whose header gives a length shorter than the header itself makes the gltf
    // crate subtract past zero (a panic where overflow is checked; found by fuzzing):
    // check the length first.
    if let Some(h) = bytes.get(..12).filter(|h| h.starts_with(b"glTF")) {
        let length = u32::from_le_bytes([h[8], h[9], h[10], h[11]]) as usize;
        if length < 12 || length > bytes.len() {
            return Err(ImportError::parse(
                entry,
                None,
                format!(
                    "the GLB header gives a length of {length} bytes, the file has {}: it is damaged or incomplete; re-export it",
                    bytes.len()
                ),
            ));
        }
    }
    let invalid = |e: gltf::Error| {
        ImportError::parse(
            entry,
            None,
            format!("not a valid glTF file ({e}); re-export it"),
        )
    };
    let mut g = gltf::Gltf::from_slice_without_validation(bytes).map_err(invalid)?;
    // The gltf crate's validation looks up each primitive's POSITION accessor without a
    // bounds check (a panic on a bad index; found by fuzzing): check those indices, then
    // validate.
    let json = g.document.as_json();
    for (m, mesh) in json.meshes.iter().enumerate() {
        for prim in &mesh.primitives {
            let pos = prim
                .attributes
                .get(&gltf::json::validation::Checked::Valid(
                    gltf::json::mesh::Semantic::Positions,
                ))
                .map(|i| i.value());
            if let Some(i) = pos.filter(|&i| i >= json.accessors.len()) {
                return Err(ImportError::parse(
                    entry,
                    None,
                    format!(
                        "mesh {m} takes its positions from accessor {i}, and the file has {}; re-export it",
                        json.accessors.len()
                    ),
                ));
            }
        }
    }
    let json = std::mem::replace(
        &mut g.document,
        gltf::Document::from_json_without_validation(Default::default()),
    )
    .into_json();
    g.document = gltf::Document::from_json(json).map_err(invalid)?;
    let mut blob = g.blob.take();
    let mut buffers: Vec<Vec<u8>> = Vec::new();
    for b in g.document.buffers() {
        let data = match b.source() {
            // A GLB has one binary chunk, used by at most one buffer.
            gltf::buffer::Source::Bin => blob.take().ok_or_else(|| {
                ImportError::parse(entry, None, "the GLB binary chunk is missing")
            })?,
            gltf::buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    let b64 = rest.split_once(";base64,").map(|(_, d)| d).ok_or_else(|| {
                        ImportError::parse(entry, None, "buffer data URI is not base64")
                    })?;
                    base64::engine::general_purpose::STANDARD
                        .decode(b64)
                        .map_err(|e| {
                            ImportError::parse(entry, None, format!("bad base64 buffer ({e})"))
                        })?
                } else {
                    let dir = entry
                        .rsplit_once('/')
                        .map(|(d, _)| format!("{d}/"))
                        .unwrap_or_default();
                    sibling(&format!("{dir}{uri}"))?
                }
            }
        };
        if data.len() < b.length() {
            return Err(ImportError::parse(
                entry,
                None,
                format!(
                    "buffer {} is shorter than declared ({} < {} bytes)",
                    b.index(),
                    data.len(),
                    b.length()
                ),
            ));
        }
        buffers.push(data);
    }
    let scene = g
        .document
        .default_scene()
        .or_else(|| g.document.scenes().next())
        .ok_or_else(|| ImportError::parse(entry, None, "the glTF file has no scene"))?;
    let mut mesh = PolyMesh::default();
    let mut stack: Vec<(gltf::Node<'_>, Mat4)> =
        scene.nodes().map(|n| (n, Mat4::IDENTITY)).collect();
    while let Some((node, parent)) = stack.pop() {
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        if let Some(m) = node.mesh() {
            for prim in m.primitives() {
                // Indices of another type than u8/u16/u32 reach an `unreachable!` in the
                // gltf crate's reader (found by fuzzing): refuse them first.
                use gltf::accessor::{DataType, Dimensions};
                if let Some(a) = prim.indices() {
                    let ok = matches!(a.data_type(), DataType::U8 | DataType::U16 | DataType::U32)
                        && a.dimensions() == Dimensions::Scalar;
                    if !ok {
                        return Err(ImportError::parse(
                            entry,
                            None,
                            format!(
                                "mesh {} has indices of type {:?} {:?} (they must be unsigned integers, one a corner); re-export it",
                                m.index(),
                                a.data_type(),
                                a.dimensions()
                            ),
                        ));
                    }
                }
                if let Some(a) = prim.get(&gltf::Semantic::Positions) {
                    if a.data_type() != DataType::F32 || a.dimensions() != Dimensions::Vec3 {
                        return Err(ImportError::parse(
                            entry,
                            None,
                            format!(
                                "mesh {} has positions of type {:?} {:?} (they must be three floats); re-export it",
                                m.index(),
                                a.data_type(),
                                a.dimensions()
                            ),
                        ));
                    }
                }
                let reader = prim.reader(|b| buffers.get(b.index()).map(|v| v.as_slice()));
                let Some(pos) = reader.read_positions() else {
                    continue;
                };
                let base = mesh.positions.len() as u32;
                let count = pos.len() as u32;
                mesh.positions.reserve(pos.len());
                if world == Mat4::IDENTITY {
                    // Positions exactly as stored (a transform would turn -0.0 into 0.0).
                    mesh.positions.extend(pos);
                } else {
                    for p in pos {
                        let q = world.transform_point3(Vec3::from(p));
                        mesh.positions.push(q.to_array());
                    }
                }
                let idx: Vec<u32> = match reader.read_indices() {
                    Some(i) => i.into_u32().collect(),
                    None => (0..count).collect(),
                };
                if let Some(&bad) = idx.iter().find(|&&i| i >= count) {
                    return Err(ImportError::parse(
                        entry,
                        None,
                        format!(
                            "mesh {} index {bad} is out of range ({count} vertices)",
                            m.index()
                        ),
                    ));
                }
                let tri = |a: u32, b: u32, c: u32, mesh: &mut PolyMesh| {
                    mesh.push_face(&[base + a, base + b, base + c])
                };
                mesh.face_sizes.reserve(idx.len() / 3);
                mesh.indices.reserve(idx.len());
                match prim.mode() {
                    Mode::Triangles => idx
                        .chunks_exact(3)
                        .for_each(|t| tri(t[0], t[1], t[2], &mut mesh)),
                    Mode::TriangleStrip => {
                        for k in 2..idx.len() {
                            if k % 2 == 0 {
                                tri(idx[k - 2], idx[k - 1], idx[k], &mut mesh)
                            } else {
                                tri(idx[k - 1], idx[k - 2], idx[k], &mut mesh)
                            }
                        }
                    }
                    Mode::TriangleFan => {
                        for k in 2..idx.len() {
                            tri(idx[0], idx[k - 1], idx[k], &mut mesh)
                        }
                    }
                    _ => {}
                }
            }
        }
        for c in node.children() {
            stack.push((c, world));
        }
    }
    Ok(mesh)
}
