//! Writes one triangle mesh as a binary glTF (`.glb`): positions, normals and linear RGBA
//! vertex colours (`COLOR_0`), indexed, with a plain double-sided material whose base
//! colour is white, so that the vertex colours show as they are in other software.

use serde_json::json;

/// A triangle mesh to write.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GlbMesh {
    /// Positions.
    pub positions: Vec<[f32; 3]>,
    /// Unit normals, one per position.
    pub normals: Vec<[f32; 3]>,
    /// Linear RGBA, one per position.
    pub colors: Vec<[f32; 4]>,
    /// Three per triangle.
    pub indices: Vec<u32>,
}

fn pad4(v: &mut Vec<u8>, byte: u8) {
    while !v.len().is_multiple_of(4) {
        v.push(byte);
    }
}

/// The GLB file of `mesh`, named `name` in its node and mesh.
pub fn write_glb(mesh: &GlbMesh, name: &str) -> Vec<u8> {
    let n = mesh.positions.len();
    let mut bin: Vec<u8> = Vec::with_capacity(n * 40 + mesh.indices.len() * 4);
    let mut views = Vec::new();
    let mut view = |bin: &mut Vec<u8>, bytes: &[u8], target: u32| {
        pad4(bin, 0);
        let offset = bin.len();
        bin.extend_from_slice(bytes);
        views.push(
            json!({"buffer": 0, "byteOffset": offset, "byteLength": bytes.len(), "target": target}),
        );
        views.len() - 1
    };
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    for p in &mesh.positions {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if n == 0 {
        (lo, hi) = ([0.0; 3], [0.0; 3]);
    }
    const ARRAY: u32 = 34962;
    const ELEMENTS: u32 = 34963;
    let pos = view(&mut bin, bytemuck::cast_slice(&mesh.positions), ARRAY);
    let nor = view(&mut bin, bytemuck::cast_slice(&mesh.normals), ARRAY);
    let col = view(&mut bin, bytemuck::cast_slice(&mesh.colors), ARRAY);
    let idx = view(&mut bin, bytemuck::cast_slice(&mesh.indices), ELEMENTS);
    pad4(&mut bin, 0);
    const FLOAT: u32 = 5126;
    const UINT: u32 = 5125;
    let doc = json!({
        "asset": {"version": "2.0", "generator": format!("3DFlow {}", env!("CARGO_PKG_VERSION"))},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": name}],
        "meshes": [{"name": name, "primitives": [{
            "attributes": {"POSITION": 0, "NORMAL": 1, "COLOR_0": 2},
            "indices": 3, "material": 0, "mode": 4
        }]}],
        "materials": [{
            "name": "highlight",
            "doubleSided": true,
            "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.8}
        }],
        "accessors": [
            {"bufferView": pos, "componentType": FLOAT, "count": n, "type": "VEC3", "min": lo, "max": hi},
            {"bufferView": nor, "componentType": FLOAT, "count": n, "type": "VEC3"},
            {"bufferView": col, "componentType": FLOAT, "count": n, "type": "VEC4"},
            {"bufferView": idx, "componentType": UINT, "count": mesh.indices.len(), "type": "SCALAR"}
        ],
        "bufferViews": views,
        "buffers": [{"byteLength": bin.len()}]
    });
    let mut js = serde_json::to_vec(&doc).unwrap_or_default();
    pad4(&mut js, b' ');
    let total = 12 + 8 + js.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((js.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(&js);
    out.extend((bin.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(&bin);
    out
}
