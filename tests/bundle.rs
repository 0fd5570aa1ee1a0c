//! The `.3dflow` bundle: what goes in comes out (exactly, or within the quantization),
//! it opens without summarizing, re-summarizing from it works, and every damaged,
//! truncated, newer or inconsistent file is an error that says so, never a panic.

use threedflow::flow::{Control, CostKind, Summary, Weights};
use threedflow::io::bundle::{self, Header, Precision};
use threedflow::io::{read_session, summary_json, ImportError, Source};

fn demo() -> (threedflow::flow::Session, String, u64) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("static/demo.zip");
    let zip_size = std::fs::metadata(&path).expect("demo.zip").len();
    let mut src = Source::open(&path).expect("open demo");
    let (session, _) = read_session(&mut src, &mut Control::quiet()).expect("read demo");
    let summary = Summary::compute(&session, Weights::default(), &mut Control::quiet())
        .expect("summarize demo");
    let json = summary_json::to_json(&session, &summary);
    (session, json, zip_size)
}

const CAP: u64 = 1 << 32;

fn err_of(name: &str, bytes: &[u8]) -> String {
    match bundle::decode(name, bytes, CAP) {
        Ok(_) => panic!("{name}: a bad bundle opened"),
        Err(e) => {
            assert!(matches!(e, ImportError::Bundle { .. }), "{e}");
            e.to_string()
        }
    }
}

/// The bundle with its header changed by `f` (the payload as it was).
fn with_header(bytes: &[u8], f: impl Fn(&mut Header)) -> Vec<u8> {
    let hlen = u32::from_le_bytes(bytes[12..16].try_into().expect("4 bytes")) as usize;
    let mut h: Header = serde_json::from_slice(&bytes[16..16 + hlen]).expect("header");
    f(&mut h);
    let hj = serde_json::to_vec(&h).expect("header json");
    let mut out = bytes[..12].to_vec();
    out.extend((hj.len() as u32).to_le_bytes());
    out.extend(&hj);
    out.extend(&bytes[16 + hlen..]);
    out
}

#[test]
fn an_exact_bundle_gives_back_the_session_and_summary_bit_for_bit() {
    let (session, json, _) = demo();
    let b = bundle::encode(
        "demo.zip",
        &session,
        &json,
        "level=3&step=1",
        Precision::Exact,
    )
    .expect("encode");
    assert!(bundle::is_bundle(&b));
    let back = bundle::decode("demo.3dflow", &b, CAP).expect("decode");
    assert_eq!(back.session.to_parts(), session.to_parts());
    assert_eq!(back.summary_json, json);
    assert_eq!(back.header.name, "demo.zip");
    assert_eq!(back.header.view, "level=3&step=1");
    assert_eq!(back.header.weights, Weights::default().0);
    assert!(back.header.quantization.is_none());
    // Re-summarizing the bundle's session with the same weights gives the same file.
    let again = Summary::compute(&back.session, Weights::default(), &mut Control::quiet())
        .expect("summarize");
    assert_eq!(summary_json::to_json(&back.session, &again), json);
}

#[test]
fn a_quantized_bundle_is_within_half_a_step_and_keeps_everything_else() {
    let (session, json, zip_size) = demo();
    let b =
        bundle::encode("demo.zip", &session, &json, "", Precision::Quantized16).expect("encode");
    let back = bundle::decode("demo.3dflow", &b, CAP).expect("decode");
    let (a, z) = (session.to_parts(), back.session.to_parts());
    let q = back.header.quantization.clone().expect("quantized");
    assert_eq!(a.raw_positions.len(), z.raw_positions.len());
    for (p, r) in a.raw_positions.iter().zip(&z.raw_positions) {
        for k in 0..3 {
            let err = (p[k] as f64 - r[k] as f64).abs();
            assert!(
                err <= q.step[k] / 2.0 + 1e-6 * (1.0 + p[k].abs() as f64),
                "{p:?} {r:?}"
            );
        }
    }
    assert_eq!(
        (
            a.face_start,
            a.face_verts,
            a.inst_face,
            a.inst_add,
            a.inst_del
        ),
        (
            z.face_start,
            z.face_verts,
            z.inst_face,
            z.inst_add,
            z.inst_del
        )
    );
    assert_eq!(
        (a.names, a.counts, a.annotations),
        (z.names, z.counts, z.annotations)
    );
    assert_eq!(back.summary_json, json);
    // The summary's levels fit the bundle's session (the page's own check).
    let f = summary_json::SummaryFile::parse(&back.summary_json).expect("summary");
    assert_eq!(
        f.levels(back.session.num_deltas())
            .expect("levels")
            .num_levels(),
        session.num_deltas()
    );
    // Re-summarizing with other weights and the other cost works from the bundle.
    let other = Summary::compute_with(
        &back.session,
        Weights([1.0, 1.0, 1.0, 1.0]),
        CostKind::Localized,
        &mut Control::quiet(),
    )
    .expect("re-summarize");
    assert_eq!(other.merges.len() + 1, session.num_deltas());
    // The size goal: at most 30 % of the session's zip (deterministic, so a test).
    assert!(
        (b.len() as f64) <= 0.3 * zip_size as f64,
        "bundle {} bytes, zip {zip_size}",
        b.len()
    );
}

#[test]
fn every_truncation_and_corruption_is_an_error_never_a_panic() {
    let (session, json, _) = demo();
    let b =
        bundle::encode("demo.zip", &session, &json, "", Precision::Quantized16).expect("encode");
    let mut lengths: Vec<usize> = (0..64).collect();
    lengths.extend((64..b.len()).step_by(b.len() / 200 + 1));
    lengths.push(b.len() - 1);
    for n in lengths {
        let e = err_of("cut.3dflow", &b[..n]);
        assert!(e.starts_with("cut.3dflow: "), "{e}");
    }
    // A flipped byte anywhere: an error (or, where the byte does not matter, the same
    // session), never a panic.
    let mut state = 0x2545_f491_4f6c_dd1du64;
    for _ in 0..300 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let mut c = b.clone();
        let at = (state as usize) % c.len();
        c[at] ^= 1 << ((state >> 40) % 8);
        let _ = bundle::decode("flip.3dflow", &c, CAP);
    }
}

#[test]
fn a_newer_bundle_a_zip_and_counts_that_disagree_say_what_to_do() {
    let (session, json, _) = demo();
    let b =
        bundle::encode("demo.zip", &session, &json, "", Precision::Quantized16).expect("encode");
    let mut newer = b.clone();
    newer[8..12].copy_from_slice(&2u32.to_le_bytes());
    let e = err_of("new.3dflow", &newer);
    assert!(e.contains("newer 3DFlow") && e.contains("version 2"), "{e}");

    let zip =
        std::fs::read(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("static/demo.zip"))
            .expect("zip");
    let e = err_of("demo.zip", &zip);
    assert!(e.contains("not a .3dflow file"), "{e}");

    for (what, f) in [
        ("faces", (|h: &mut Header| h.faces += 1) as fn(&mut Header)),
        ("positions", |h| h.positions -= 1),
        ("instances", |h| h.instances += 7),
        ("snapshots", |h| h.snapshots += 1),
        ("payload", |h| h.payload_bytes -= 1),
        ("inflated", |h| h.inflated_bytes += 1),
    ] {
        let e = err_of("counts.3dflow", &with_header(&b, f));
        assert!(e.contains("damaged or incomplete"), "{what}: {e}");
    }
    // A bomb: the header's inflated size past the cap stops before inflating.
    let e = match bundle::decode("big.3dflow", &b, 1000) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("the cap was not applied"),
    };
    assert!(e.contains("--max-inflated-mib"), "{e}");
    // A summary of another session.
    let other = summary_json::SummaryFile::parse(&json).map(|mut f| {
        f.snapshots[0] = "elsewhere.obj".into();
        f.to_json()
    });
    let b2 = bundle::encode(
        "demo.zip",
        &session,
        &other.expect("parse"),
        "",
        Precision::Exact,
    )
    .expect("encode");
    let e = err_of("mixed.3dflow", &b2);
    assert!(e.contains("other snapshots"), "{e}");
}
