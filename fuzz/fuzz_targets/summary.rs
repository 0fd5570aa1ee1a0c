//! summary.json as the page reads it back: parsed, its merges checked against a session
//! of as many snapshots as it names, and its levels built.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(f) = threedflow::io::summary_json::SummaryFile::parse(text) {
        let n = f.snapshots.len().min(1 << 16);
        if let Ok(levels) = f.levels(n) {
            for k in 1..=levels.num_levels().min(64) {
                let _ = levels.level(k);
            }
        }
        let _ = f.to_json();
    }
});
