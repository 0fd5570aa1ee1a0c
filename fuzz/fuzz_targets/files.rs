//! Loose files, as dropped on the page: the first byte picks each file's extension (a
//! sidecar beside a mesh included), the rest is split into up to three files.
#![no_main]
use libfuzzer_sys::fuzz_target;
#[path = "common.rs"]
mod common;

const EXT: [&str; 8] = ["obj", "ply", "stl", "glb", "gltf", "json", "bin", "txt"];

fuzz_target!(|data: &[u8]| {
    let Some((&sel, rest)) = data.split_first() else {
        return;
    };
    // Split at 0xFF 0x00 0xFF markers into at most three files.
    let mut files = Vec::new();
    let mut start = 0;
    let mut k = 0;
    let mut i = 0;
    while i + 2 < rest.len() && files.len() < 2 {
        if rest[i] == 0xff && rest[i + 1] == 0 && rest[i + 2] == 0xff {
            files.push(rest[start..i].to_vec());
            start = i + 3;
            i += 3;
        } else {
            i += 1;
        }
    }
    files.push(rest[start..].to_vec());
    let named: Vec<(String, Vec<u8>)> = files
        .into_iter()
        .map(|b| {
            let ext = EXT[((sel >> (2 * k)) & 7) as usize % EXT.len()];
            k += 1;
            // "1.obj" and "1.json" pair a sidecar with its mesh.
            (format!("{}.{ext}", if ext == "json" { 1 } else { k }), b)
        })
        .collect();
    let mut src = threedflow::io::Source::files("dropped", named);
    common::read_and_summarize(&mut src);
});
