//! A step as a mesh for other software: the selected step's after-mesh, in the session's
//! own units, its highlight as vertex colours (`io::glb`).

use crate::flow::Session;
use crate::io::glb::{write_glb, GlbMesh};
use crate::render::step_mesh::Vertex;
use std::collections::HashMap;

/// The GLB of `triangles` (a step mesh's, three vertices a triangle, in normalized
/// space): positions back in the session's units, corners with the same position, normal
/// and colour shared, colours opaque.
pub fn step_glb(session: &Session, triangles: &[Vertex], name: &str) -> Vec<u8> {
    let (min, extent) = session.normalization();
    let mut mesh = GlbMesh::default();
    let mut seen: HashMap<[u32; 10], u32> = HashMap::new();
    for v in triangles {
        let color = [v.color[0], v.color[1], v.color[2], 1.0];
        let key = [
            v.pos[0].to_bits(),
            v.pos[1].to_bits(),
            v.pos[2].to_bits(),
            v.normal[0].to_bits(),
            v.normal[1].to_bits(),
            v.normal[2].to_bits(),
            color[0].to_bits(),
            color[1].to_bits(),
            color[2].to_bits(),
            0,
        ];
        let id = *seen.entry(key).or_insert_with(|| {
            let p = [0, 1, 2].map(|k| (v.pos[k] as f64 * extent + min[k]) as f32);
            mesh.positions.push(p);
            mesh.normals.push(v.normal);
            mesh.colors.push(color);
            (mesh.positions.len() - 1) as u32
        });
        mesh.indices.push(id);
    }
    write_glb(&mesh, name)
}
