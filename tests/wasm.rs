//! The same engine results on native and wasm32: these tests run on both targets
//! (`cargo test --target wasm32-unknown-unknown --test wasm` runs them under Node.js with
//! wasm-bindgen-test-runner) and compare against the same golden digests.

mod common;
use common::*;
use threedflow::flow::{Control, Summary, Weights};
use threedflow::synth::{Generator, SynthConfig};

macro_rules! both_targets {
    ($(#[$m:meta])* fn $name:ident() $body:block) => {
        $(#[$m])*
        #[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
        #[cfg_attr(not(target_arch = "wasm32"), test)]
        fn $name() $body
    };
}

/// FNV-1a, 64-bit: one step, `x` mixed into the digest `h`.
fn fnv_mix(h: u64, x: u64) -> u64 {
    (h ^ x).wrapping_mul(0x100_0000_01b3)
}

/// FNV-1a's starting value.
const FNV_START: u64 = 0xcbf2_9ce4_8422_2325;

/// FNV-1a, 64-bit: a digest of the summary file.
fn fnv(s: &str) -> u64 {
    s.bytes().fold(FNV_START, |h, b| fnv_mix(h, b as u64))
}

fn digest(seed: u64, grid: usize, edits: usize) -> u64 {
    let snaps: Vec<_> = Generator::new(SynthConfig::mixed(seed, grid, edits))
        .map(|(_, m, _)| m)
        .collect();
    let s = session_of(&snaps);
    let sum = Summary::compute(&s, Weights::default(), &mut Control::quiet()).expect("summary");
    fnv(&threedflow::io::summary_json::to_json(&s, &sum))
}

/// Golden digests of summary.json for seeded sessions, identical on every target. They
/// changed once, when the file began to record its cost (`"cost": "paper"`): without that
/// line the files hash to the earlier digests 0x2ab8_1d7a_c069_0e27, 0xae5f_31b8_58c1_de4d
/// and 0x8fa2_3133_3d4a_f4ce, so the summaries themselves did not change.
const GOLDEN: [(u64, usize, usize, u64); 3] = [
    (1, 6, 20, 0xf9e0_d81e_b23c_6ca4),
    (2, 8, 30, 0x5f4b_d43f_eebe_6810),
    (3, 10, 40, 0x6e9d_2180_5d65_df6f),
];

both_targets! {
    fn spec_example_on_this_target() {
        let s = session_of(&spec_example());
        let sum = summarize(&s);
        assert_eq!(sum.levels.order(), &[0, 1, 2, 4, 3, 5, 6]);
        let costs: Vec<String> = sum.merges.iter().map(|m| format!("{:.3}", m.cost)).collect();
        assert_eq!(costs, ["4.835", "4.561", "6.089", "5.089", "14.107", "8.000"]);
    }
}

both_targets! {
    fn summaries_match_golden_digests() {
        for (seed, grid, edits, want) in GOLDEN {
            let got = digest(seed, grid, edits);
            assert_eq!(got, want, "seed {seed}: digest {got:#x}");
        }
    }
}

both_targets! {
    /// Not a check: prints the engine's time on one seeded session, so that wasm32 and
    /// native can be compared on identical input (BENCHMARKS.md). Run with
    /// `THREEDFLOW_TIMING=1` natively; on wasm32 it always prints (Node.js).
    fn engine_timing_same_input() {
        let native_opt_in = cfg!(target_arch = "wasm32") || option_env!("THREEDFLOW_TIMING").is_some();
        if !native_opt_in {
            return;
        }
        let mut b = threedflow::flow::SessionBuilder::new();
        for (name, mesh, ann) in Generator::new(SynthConfig::sculpt(42, 128, 800, 900)) {
            b.push(&name, &mesh, ann).expect("valid");
        }
        let s = b.finish().expect("session");
        let mut best = f64::INFINITY;
        // The best run's time until the contraction's first report: the dependency graph.
        let mut graph = 0.0;
        for _ in 0..3 {
            let t0 = web_time::Instant::now();
            let mut graph_done = None;
            let mut ctl = Control::new(|p| {
                if p.phase == threedflow::flow::Phase::Summarizing && graph_done.is_none() {
                    graph_done = Some(t0.elapsed().as_secs_f64());
                }
            }, None);
            let sum = Summary::compute(&s, Weights::default(), &mut ctl).expect("summary");
            drop(ctl);
            let t = t0.elapsed().as_secs_f64();
            if t < best {
                best = t;
                graph = graph_done.unwrap_or(0.0);
            }
            assert_eq!(sum.merges.len(), 800);
        }
        let line = format!("engine timing ({}): {} deltas, summarize best of 3: {:.3} s (of which the dependency graph {:.3} s)",
            if cfg!(target_arch = "wasm32") { "wasm32" } else { "native" }, s.num_deltas(), best, graph);
        #[cfg(target_arch = "wasm32")]
        wasm_bindgen_test::console_log!("{}", line);
        #[cfg(not(target_arch = "wasm32"))]
        eprintln!("{line}");
    }
}

both_targets! {
    /// Not a check: prints the time of each phase of reading one in-memory session zip
    /// (inflating, parsing, diffing), one thread, so that wasm32 and native can be
    /// compared phase by phase (BENCHMARKS.md). Opt-in natively as above.
    fn read_timing_same_input() {
        let native_opt_in = cfg!(target_arch = "wasm32") || option_env!("THREEDFLOW_TIMING").is_some();
        if !native_opt_in {
            return;
        }
        use threedflow::io::{classify, EntryKind, Source};
        let mut zip = std::io::Cursor::new(Vec::new());
        let gen = Generator::new(SynthConfig::sculpt(3, 200, 40, 200 * 200 / 20 + 1));
        threedflow::synth::write_zip(gen, &mut zip).expect("zip");
        let bytes = zip.into_inner();
        let now = web_time::Instant::now;
        let mut src = Source::zip_bytes("timing.zip", bytes).expect("zip");
        let meshes: Vec<String> = src.entries().iter().filter(|e| matches!(classify(e), EntryKind::Mesh(_))).cloned().collect();
        let (mut inflate, mut parse, mut diff) = (0.0, 0.0, 0.0);
        let mut b = threedflow::flow::SessionBuilder::new();
        let mut inflated = 0usize;
        for e in &meshes {
            let t0 = now();
            let data = src.read(e).expect("entry");
            let t1 = now();
            let mesh = threedflow::io::obj::read_obj(e, &data).expect("obj");
            let t2 = now();
            b.push(e, &mesh, None).expect("diff");
            let t3 = now();
            inflated += data.len();
            inflate += (t1 - t0).as_secs_f64();
            parse += (t2 - t1).as_secs_f64();
            diff += (t3 - t2).as_secs_f64();
        }
        let s = b.finish().expect("session");
        let line = format!(
            "read timing ({}): {} snapshots, {} MB inflated, {} faces: inflate {:.3} s, parse {:.3} s, diff {:.3} s",
            if cfg!(target_arch = "wasm32") { "wasm32" } else { "native" },
            meshes.len(), inflated >> 20, s.num_faces(), inflate, parse, diff);
        #[cfg(target_arch = "wasm32")]
        wasm_bindgen_test::console_log!("{}", line);
        #[cfg(not(target_arch = "wasm32"))]
        eprintln!("{line}");
    }
}

/// Splits a reproducible stream of test values (SplitMix64).
fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A coordinate for the box tests: mostly in [0, 1], often an equal value, a signed zero
/// or an infinity (a compare's every outcome, ties included).
fn coordinate(state: &mut u64) -> f64 {
    let r = splitmix(state);
    match r % 16 {
        0 => 0.0,
        1 => -0.0,
        2 => f64::INFINITY,
        3 => f64::NEG_INFINITY,
        4 => 0.5,
        5 => -1e-300,
        _ => (r >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 0.5,
    }
}

both_targets! {
    /// A box's corners, unions and distances are the scalar rule's to the bit on every
    /// target (on wasm32 they are computed with SIMD `pmin`/`pmax`): `geometry::min` and
    /// `max` (`b < a ? b : a`, `a < b ? b : a`), component by component, on 20,000 seeded
    /// cases with ties, signed zeros and infinities.
    fn boxes_follow_the_scalar_rule() {
        use glam::DVec3;
        use threedflow::flow::geometry::{max as hi, min as lo, Aabb};
        let bits = |v: DVec3| v.to_array().map(f64::to_bits);
        let mut state = 7u64;
        for case in 0..20_000 {
            let mut point = || DVec3::new(coordinate(&mut state), coordinate(&mut state), coordinate(&mut state));
            let pts: Vec<DVec3> = (0..1 + case % 4).map(|_| point()).collect();
            let (q, r) = (point(), point());
            let b = Aabb::from_points(pts.iter().copied());
            let (mut min, mut max) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
            for p in &pts {
                min = DVec3::new(lo(min.x, p.x), lo(min.y, p.y), lo(min.z, p.z));
                max = DVec3::new(hi(max.x, p.x), hi(max.y, p.y), hi(max.z, p.z));
            }
            assert_eq!((bits(b.min), bits(b.max)), (bits(min), bits(max)), "case {case}: box of {pts:?}");
            let o = Aabb::from_points([q, r]);
            let u = b.union(&o);
            let want_min = DVec3::new(lo(b.min.x, o.min.x), lo(b.min.y, o.min.y), lo(b.min.z, o.min.z));
            let want_max = DVec3::new(hi(b.max.x, o.max.x), hi(b.max.y, o.max.y), hi(b.max.z, o.max.z));
            assert_eq!((bits(u.min), bits(u.max)), (bits(want_min), bits(want_max)), "case {case}: union");
            let gap = |a: DVec3, c: DVec3| {
                let g = DVec3::new(hi(a.x, c.x), hi(a.y, c.y), hi(a.z, c.z));
                DVec3::new(hi(g.x, 0.0), hi(g.y, 0.0), hi(g.z, 0.0)).length_squared()
            };
            let want = if b.is_empty() || o.is_empty() { f64::INFINITY } else { gap(o.min - b.max, b.min - o.max) };
            assert_eq!(b.dist2(&o).to_bits(), want.to_bits(), "case {case}: box distance");
            let want = if b.is_empty() { f64::INFINITY } else { gap(b.min - q, q - b.max) };
            assert_eq!(b.dist2_point(q).to_bits(), want.to_bits(), "case {case}: point distance");
        }
    }
}

/// A sculpting session (the kind whose distance searches dominate), its summary, and
/// every step's highlight and warp at three levels, hashed: the same on every target.
fn sculpt_digest() -> (u64, u64, usize) {
    use threedflow::flow::view::{
        highlight, shown_span, span_delta, warp_starts, Mark, ReplayIndex,
    };
    let snaps: Vec<_> = Generator::new(SynthConfig::sculpt(11, 40, 60, 120))
        .map(|(_, m, _)| m)
        .collect();
    let s = session_of(&snaps);
    let sum = Summary::compute(&s, Weights::default(), &mut Control::quiet()).expect("summary");
    let summary = fnv(&threedflow::io::summary_json::to_json(&s, &sum));
    let index = ReplayIndex::new(&s, &sum.levels);
    let (mut h, mut moved) = (FNV_START, 0usize);
    let mut mix = |x: u64| h = fnv_mix(h, x);
    for k in [2, 7, sum.levels.num_levels()] {
        for t in sum.levels.level(k) {
            let sp = shown_span(&sum.levels, t);
            let d = span_delta(&s, &sum.levels, &index, sp.lo, sp.hi);
            for face in highlight(&s, &d) {
                for m in face {
                    mix(match m {
                        Mark::Added => 1,
                        Mark::Moved(x) => {
                            moved += 1;
                            x.to_bits()
                        }
                    });
                }
            }
            for face in warp_starts(&s, &d) {
                for p in face {
                    p.to_array().into_iter().for_each(|c| mix(c.to_bits()));
                }
            }
        }
    }
    (summary, h, moved)
}

both_targets! {
    /// The sculpting session's summary, highlights and warps hash the same on every
    /// target (the golden values are the native build's).
    fn sculpt_summary_and_highlights_match_golden_digests() {
        let (summary, marks, moved) = sculpt_digest();
        assert!(moved > 10_000, "only {moved} corners measured");
        assert_eq!((summary, marks), (0x1121_46a1_ded5_0171, 0xcdf3_a5e7_2fc2_42c8), "digests {summary:#x}, {marks:#x}");
    }
}
