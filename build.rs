//! Packs the Blender recorder add-on (recorder/blender/) into the zip Blender installs, at
//! build time, so that the CLI and the page ship it as bytes and the page needs no zip
//! writer of its own (see src/io/addon.rs).

use std::io::Write as _;

fn main() {
    let src = "recorder/blender/threedflow_recorder/__init__.py";
    println!("cargo:rerun-if-changed={src}");
    let text = std::fs::read(src)
        .expect("the add-on source (recorder/blender/threedflow_recorder/__init__.py)");
    let mut buf = std::io::Cursor::new(Vec::new());
    let mut z = zip::ZipWriter::new(&mut buf);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .last_modified_time(zip::DateTime::default());
    z.start_file("threedflow_recorder/__init__.py", opts)
        .expect("zip entry");
    z.write_all(&text).expect("zip data");
    z.finish().expect("zip end");
    let out = std::path::PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR"));
    std::fs::write(out.join("threedflow_recorder.zip"), buf.into_inner())
        .expect("write the add-on zip");
}
