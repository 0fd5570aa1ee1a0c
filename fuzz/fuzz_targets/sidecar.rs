//! The JSON stroke sidecar reader, and an accepted sidecar written and read back.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(a) = threedflow::io::sidecar::read_sidecar("fuzz.json", data) {
        let text = threedflow::io::sidecar::write_sidecar(&a);
        let _ = threedflow::io::sidecar::read_sidecar("again.json", text.as_bytes());
    }
});
