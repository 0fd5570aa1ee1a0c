//! The OBJ reader on any bytes; a mesh it accepts is diffed and summarized. The bytes up
//! to a first NUL, if any, are also a text read before, the rest read against it
//! (`common::obj_after`).
#![no_main]
use libfuzzer_sys::fuzz_target;
#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    if let Ok(mesh) = threedflow::io::obj::read_obj("fuzz.obj", data) {
        common::diff(&mesh);
    }
    common::obj_after(data);
});
