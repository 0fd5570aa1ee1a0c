//! The Blender recorder add-on (`recorder/blender/threedflow_recorder/`, a package of
//! modules), packed as the one zip that Blender installs from *Preferences › Add-ons ›
//! Install*. The zip is made at build time (`build.rs`) and shipped by the CLI
//! (`threedflow addon`) and the page (a download button), so that no other tool is
//! needed to get it.

/// The install zip: every module of the package under `threedflow_recorder/`, deflated,
/// with a fixed timestamp (the same bytes every build).
pub fn addon_zip() -> &'static [u8] {
    include_bytes!(concat!(env!("OUT_DIR"), "/threedflow_recorder.zip"))
}
