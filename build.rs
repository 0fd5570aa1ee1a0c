//! Packs the Blender recorder add-on (recorder/blender/threedflow_recorder/, every `.py`
//! file of the package) into the zip Blender installs, at build time, so that the CLI and
//! the page ship it as bytes and the page needs no zip writer of its own (see
//! src/io/addon.rs).

use std::io::Write as _;

fn main() {
    let dir = "recorder/blender/threedflow_recorder";
    println!("cargo:rerun-if-changed={dir}");
    let mut files: Vec<std::path::PathBuf> = std::fs::read_dir(dir)
        .expect("the add-on package (recorder/blender/threedflow_recorder/)")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "py"))
        .collect();
    files.sort();
    let mut buf = std::io::Cursor::new(Vec::new());
    let mut z = zip::ZipWriter::new(&mut buf);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .last_modified_time(zip::DateTime::default());
    for f in &files {
        println!("cargo:rerun-if-changed={}", f.display());
        let name = f.file_name().and_then(|n| n.to_str()).expect("a file name");
        z.start_file(format!("threedflow_recorder/{name}"), opts)
            .expect("zip entry");
        z.write_all(&std::fs::read(f).expect("the add-on source"))
            .expect("zip data");
    }
    z.finish().expect("zip end");
    let out = std::path::PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR"));
    std::fs::write(out.join("threedflow_recorder.zip"), buf.into_inner())
        .expect("write the add-on zip");
}
