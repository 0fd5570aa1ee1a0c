//! The fuzzers' findings, kept: every file under `tests/fuzz/<target>/` goes through what
//! the cargo-fuzz target of that name does (`fuzz/fuzz_targets/`), natively, with the same
//! caps. None may panic; the bundle and session_bin round trips must hold. A new finding
//! is reduced (`cargo +nightly fuzz tmin`) and added under its target's folder.
#![cfg(not(target_arch = "wasm32"))]

use std::path::Path;

// What the fuzz targets share (this file runs the obj target's check against the text
// before from it).
#[path = "../fuzz/fuzz_targets/common.rs"]
mod fuzz_common;
use threedflow::flow::{Control, PolyMesh, SessionBuilder, Summary, Weights};
use threedflow::io::{bundle, read_session, session_bin, Limits, Source};

fn summarize(session: &threedflow::flow::Session) {
    if session.num_instances() <= 4000 && session.num_deltas() <= 64 {
        let _ = Summary::compute(session, Weights::default(), &mut Control::quiet());
    }
}

fn read_and_summarize(src: &mut Source) {
    if let Ok((session, _)) = read_session(src, &mut Control::quiet()) {
        summarize(&session);
    }
}

fn diff(mesh: &PolyMesh) {
    let mut b = SessionBuilder::new();
    if b.push("a", &PolyMesh::default(), None).is_ok() && b.push("b", mesh, None).is_ok() {
        if let Ok(s) = b.finish() {
            summarize(&s);
        }
    }
}

fn run(target: &str, data: &[u8]) {
    match target {
        "zip" => {
            if let Ok(src) = Source::zip_bytes("fuzz.zip", data.to_vec()) {
                let mut src = src.with_limits(Limits {
                    entry_bytes: 8 << 20,
                    total_bytes: 32 << 20,
                });
                read_and_summarize(&mut src);
            }
        }
        "obj" => {
            if let Ok(m) = threedflow::io::obj::read_obj("fuzz.obj", data) {
                diff(&m);
            }
            fuzz_common::obj_after(data);
        }
        "ply" => {
            if let Ok(m) = threedflow::io::ply::read_ply("fuzz.ply", data) {
                diff(&m);
            }
        }
        "stl" => {
            if let Ok(m) = threedflow::io::stl::read_stl("fuzz.stl", data) {
                diff(&m);
            }
        }
        "gltf" => {
            let mut sibling = |_: &str| Ok(data.to_vec());
            if let Ok(m) = threedflow::io::gltf::read_gltf("fuzz.glb", data, &mut sibling) {
                diff(&m);
            }
        }
        "sidecar" => {
            if let Ok(a) = threedflow::io::sidecar::read_sidecar("fuzz.json", data) {
                let text = threedflow::io::sidecar::write_sidecar(&a);
                let _ = threedflow::io::sidecar::read_sidecar("again.json", text.as_bytes());
            }
        }
        "summary" => {
            if let Ok(f) = std::str::from_utf8(data)
                .map_err(|e| e.to_string())
                .and_then(threedflow::io::summary_json::SummaryFile::parse)
            {
                let _ = f.levels(f.snapshots.len().min(1 << 16));
            }
        }
        "bundle" => {
            if let Ok(b) = bundle::decode("fuzz.3dflow", data, 64 << 20) {
                let again = bundle::encode(
                    "fuzz",
                    &b.session,
                    &b.summary_json,
                    &b.header.view,
                    bundle::Precision::Exact,
                )
                .expect("a bundle that opened writes again");
                bundle::decode("again.3dflow", &again, 1 << 30).expect("and opens again");
            }
        }
        "wire" => {
            if let Some((_, rest)) = data.split_first() {
                if let Ok(s) = session_bin::decode(rest) {
                    let again = session_bin::decode(&session_bin::encode(&s)).expect("re-decodes");
                    assert_eq!(again.to_parts(), s.to_parts());
                }
            }
        }
        "files" => {
            // Loose files: see fuzz/fuzz_targets/files.rs (one file per input here).
            for ext in ["obj", "ply", "stl", "glb", "gltf"] {
                let mut src = Source::files("dropped", vec![(format!("1.{ext}"), data.to_vec())]);
                read_and_summarize(&mut src);
            }
        }
        other => panic!("tests/fuzz/{other}: no such fuzz target"),
    }
}

#[test]
fn every_kept_fuzz_input_is_handled() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz");
    let mut n = 0;
    for dir in std::fs::read_dir(&root).expect("tests/fuzz") {
        let dir = dir.expect("entry").path();
        if !dir.is_dir() {
            continue;
        }
        let target = dir
            .file_name()
            .and_then(|t| t.to_str())
            .expect("name")
            .to_string();
        for f in std::fs::read_dir(&dir).expect("target folder") {
            let f = f.expect("entry").path();
            let data = std::fs::read(&f).expect("input");
            run(&target, &data);
            n += 1;
        }
    }
    assert!(n > 0, "no inputs under tests/fuzz");
}
