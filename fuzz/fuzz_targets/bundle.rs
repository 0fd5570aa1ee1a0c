//! The .3dflow bundle reader with a 64 MiB inflation cap; a bundle that opens is
//! written again and must open again.
#![no_main]
use libfuzzer_sys::fuzz_target;
use threedflow::io::bundle;

fuzz_target!(|data: &[u8]| {
    if let Ok(b) = bundle::decode("fuzz.3dflow", data, 64 << 20) {
        let again = bundle::encode(
            "fuzz",
            &b.session,
            &b.summary_json,
            &b.header.view,
            bundle::Precision::Exact,
        )
        .expect("a bundle that opened writes again");
        bundle::decode("again.3dflow", &again, 1 << 30).expect("and opens again");
    }
});
