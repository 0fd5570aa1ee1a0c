//! The glTF/GLB reader on any bytes (as .glb, and as .gltf whose external buffer is the
//! same bytes); a mesh it accepts is diffed and summarized.
#![no_main]
use libfuzzer_sys::fuzz_target;
#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    let mut sibling = |_: &str| Ok(data.to_vec());
    if let Ok(mesh) = threedflow::io::gltf::read_gltf("fuzz.glb", data, &mut sibling) {
        common::diff(&mesh);
    }
});
