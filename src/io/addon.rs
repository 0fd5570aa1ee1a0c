//! The Blender recorder add-on (`recorder/blender/`), packed as the one zip that Blender
//! installs from *Preferences › Add-ons › Install*. The zip is made at build time
//! (`build.rs`) and shipped by the CLI (`threedflow addon`) and the page (a download
//! button), so that no other tool is needed to get it.

/// The add-on's source, as in the repository.
pub const ADDON_INIT_PY: &str =
    include_str!("../../recorder/blender/threedflow_recorder/__init__.py");

/// Path of the add-on's module inside the zip (a folder, as Blender expects).
pub const ADDON_ENTRY: &str = "threedflow_recorder/__init__.py";

/// The install zip: one entry, deflated, with a fixed timestamp (the same bytes every build).
pub fn addon_zip() -> &'static [u8] {
    include_bytes!(concat!(env!("OUT_DIR"), "/threedflow_recorder.zip"))
}
