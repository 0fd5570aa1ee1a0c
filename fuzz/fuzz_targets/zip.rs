//! The archive layer: a zip of snapshots read with small inflation caps (a bomb must stop
//! at the cap), every entry through its reader, and a session that reads summarized.
#![no_main]
use libfuzzer_sys::fuzz_target;
#[path = "common.rs"]
mod common;
use threedflow::io::Limits;

fuzz_target!(|data: &[u8]| {
    let limits = Limits {
        entry_bytes: 8 << 20,
        total_bytes: 32 << 20,
    };
    if let Ok(src) = threedflow::io::Source::zip_bytes("fuzz.zip", data.to_vec()) {
        let mut src = src.with_limits(limits);
        common::read_and_summarize(&mut src);
    }
});
