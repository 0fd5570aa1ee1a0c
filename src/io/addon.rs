//! The Blender recorder add-on (`recorder/blender/`), packed as the one zip that Blender
//! installs from *Preferences › Add-ons › Install*. Built into the CLI (`threedflow addon`)
//! and the page (a download button), so that no other tool is needed to get it.

use std::io::Write as _;

/// The add-on's source, as in the repository.
pub const ADDON_INIT_PY: &str =
    include_str!("../../recorder/blender/threedflow_recorder/__init__.py");

/// Path of the add-on's module inside the zip (a folder, as Blender expects).
pub const ADDON_ENTRY: &str = "threedflow_recorder/__init__.py";

/// The install zip: one entry, deflated, with a fixed timestamp (the same bytes every time).
pub fn addon_zip() -> Vec<u8> {
    let mut buf = std::io::Cursor::new(Vec::new());
    let mut z = zip::ZipWriter::new(&mut buf);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .last_modified_time(zip::DateTime::default());
    // Writing to memory cannot fail but for a bug in the zip crate; say so if it does.
    z.start_file(ADDON_ENTRY, opts)
        .and_then(|()| z.write_all(ADDON_INIT_PY.as_bytes()).map_err(Into::into))
        .and_then(|()| z.finish().map(|_| ()))
        .expect("writing a zip to memory");
    buf.into_inner()
}
