//! The STL reader on any bytes; a mesh it accepts is diffed and summarized.
#![no_main]
use libfuzzer_sys::fuzz_target;
#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    if let Ok(mesh) = threedflow::io::stl::read_stl("fuzz.stl", data) {
        common::diff(&mesh);
    }
});
