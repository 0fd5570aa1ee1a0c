//! The page ↔ worker messages: the protocol's JSON both ways, and the binary session the
//! worker hands the page (`session_bin`), which must encode back to the same session.
#![no_main]
use libfuzzer_sys::fuzz_target;
use threedflow::io::session_bin;
use threedflow::worker::protocol::{decode, ToPage, ToWorker};

fuzz_target!(|data: &[u8]| {
    let Some((&sel, rest)) = data.split_first() else {
        return;
    };
    match sel % 3 {
        0 => {
            if let Ok(s) = session_bin::decode(rest) {
                let again = session_bin::decode(&session_bin::encode(&s)).expect("re-decodes");
                assert_eq!(again.to_parts(), s.to_parts());
            }
        }
        1 => {
            if let Ok(text) = std::str::from_utf8(rest) {
                if let Ok(m) = decode::<ToWorker>(text, (sel / 3) as usize % 4, "the page") {
                    let _ = (m.weights(), m.cost());
                }
            }
        }
        _ => {
            if let Ok(text) = std::str::from_utf8(rest) {
                let _ = decode::<ToPage>(text, (sel / 3) as usize % 3, "the worker");
            }
        }
    }
});
