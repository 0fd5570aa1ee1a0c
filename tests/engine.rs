//! Engine invariants on seeded synthetic sessions: ALGORITHM.md §3 replay, ALGORITHM.md §8 level validity,
//! the fast contraction against its brute-force twin, determinism.

mod common;
use common::*;
use proptest::prelude::*;
use std::collections::BTreeMap;
use threedflow::flow::reference::{initial_edges, summarize_reference};
use threedflow::flow::{PolyMesh, Session, Weights};
use threedflow::synth::{Generator, SynthConfig};

fn synth(seed: u64, grid: usize, edits: usize) -> (Vec<PolyMesh>, Session) {
    let snaps: Vec<PolyMesh> = Generator::new(SynthConfig::mixed(seed, grid, edits))
        .map(|(_, m, _)| m)
        .collect();
    let s = session_of(&snaps);
    (snaps, s)
}

/// Independent face key: the bit triples of the cycle at its smallest rotation.
fn keys_of(m: &PolyMesh) -> Vec<Vec<[u32; 3]>> {
    let mut out = Vec::new();
    let mut at = 0;
    for &n in &m.face_sizes {
        let cyc: Vec<[u32; 3]> = m.indices[at..at + n as usize]
            .iter()
            .map(|&i| m.positions[i as usize].map(f32::to_bits))
            .collect();
        at += n as usize;
        let mut distinct = cyc.clone();
        distinct.sort_unstable();
        distinct.dedup();
        if distinct.len() < 3 {
            continue;
        }
        let best = (0..cyc.len())
            .map(|r| {
                let mut c = cyc.clone();
                c.rotate_left(r);
                c
            })
            .min()
            .expect("non-empty");
        out.push(best);
    }
    out.sort();
    out
}

fn session_keys(s: &Session, faces: &[u32]) -> Vec<Vec<[u32; 3]>> {
    let mut out: Vec<Vec<[u32; 3]>> = faces
        .iter()
        .map(|&f| {
            s.face_vertices(f)
                .iter()
                .map(|&v| s.raw_position(v).map(f32::to_bits))
                .collect()
        })
        .collect();
    out.sort();
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// ALGORITHM.md §3: replaying deltas 0..=i gives S_i, for every i.
    #[test]
    fn replay_reproduces_every_snapshot(seed in 0u64..1_000_000, grid in 2usize..7, edits in 1usize..14) {
        let (snaps, s) = synth(seed, grid, edits);
        for (i, m) in snaps.iter().enumerate() {
            prop_assert_eq!(session_keys(&s, &s.replay_faces(i)), keys_of(m), "snapshot {}", i);
        }
        // Every instance is added once and deleted at most once, by a later delta.
        for x in 0..s.num_instances() as u32 {
            let d = s.deleter(x);
            prop_assert!(d == u32::MAX || d > s.adder(x));
        }
    }

    /// ALGORITHM.md §8: every level replays from empty to S_n, deleting only live instances.
    #[test]
    fn every_level_replays_validly(seed in 0u64..1_000_000, grid in 2usize..6, edits in 1usize..16) {
        let (_, s) = synth(seed, grid, edits);
        let sum = summarize(&s);
        let last = s.replay_faces(s.num_deltas() - 1);
        for k in 1..=sum.levels.num_levels() {
            let level = sum.levels.level(k);
            prop_assert_eq!(level.len(), k);
            let end = replay_level(&s, &sum, &level).map_err(|e| TestCaseError::fail(format!("level {k}: {e}")))?;
            prop_assert_eq!(&end, &last, "level {}", k);
        }
    }
}

/// The fast contraction agrees merge for merge (bit for bit) with the brute-force twin.
#[test]
fn fast_matches_reference_on_120_seeded_sessions() {
    let weights = [
        Weights::default(),
        Weights([1.0, 1.0, 1.0, 1.0]),
        Weights([0.0, 0.0, 0.0, 1.0]),
        Weights([5.0, 0.0, 2.0, 30.0]),
    ];
    for seed in 0..120u64 {
        let grid = 2 + (seed as usize % 4);
        let edits = 3 + (seed as usize * 7) % 12;
        let (_, s) = synth(seed, grid, edits);
        let w = weights[seed as usize % weights.len()];
        let fast =
            threedflow::flow::Summary::compute(&s, w, &mut threedflow::flow::Control::quiet())
                .expect("summary");
        assert_eq!(fast.graph.edges, initial_edges(&s), "seed {seed}: edges");
        let slow = summarize_reference(&s, w);
        assert_eq!(fast.merges.len(), slow.len());
        for (k, (a, b)) in fast.merges.iter().zip(&slow).enumerate() {
            assert_eq!(
                (a.first, a.second),
                (b.first, b.second),
                "seed {seed} merge {k}"
            );
            assert_eq!(
                a.cost.to_bits(),
                b.cost.to_bits(),
                "seed {seed} merge {k}: cost {} vs {}",
                a.cost,
                b.cost
            );
            for t in 0..4 {
                assert_eq!(
                    a.terms[t].to_bits(),
                    b.terms[t].to_bits(),
                    "seed {seed} merge {k} term {t}"
                );
            }
        }
    }
}

/// Sculpt sessions with strokes apart (many edges whose `Dx` is a real distance): after a
/// merge the contraction takes `Dx` from a witness pair still live, or keeps the smaller
/// old value as a bound. Checked after every merge against a fresh search of every edge
/// (the audit), and the first sessions against the brute-force twin bit for bit.
#[test]
fn dx_from_live_witnesses_is_what_a_fresh_search_finds() {
    use threedflow::flow::summarize::Summarizer;
    use threedflow::flow::{Control, DepGraph};
    let (mut reused, mut audited) = (0, 0);
    for seed in 0..40u64 {
        let (grid, edits) = if seed < 4 {
            (10 + seed as usize, 12 + seed as usize)
        } else {
            (16 + (seed as usize % 5), 30 + (seed as usize * 7) % 25)
        };
        let config = if seed < 16 {
            SynthConfig::sculpt(seed, grid, edits, 6)
        } else {
            SynthConfig::mixed(seed, 2 + seed as usize % 5, 8 + seed as usize % 17)
        };
        let snaps: Vec<PolyMesh> = Generator::new(config).map(|(_, m, _)| m).collect();
        let s = session_of(&snaps);
        let w = [Weights::default(), Weights([1.0, 1.0, 1.0, 4.0])][seed as usize % 2];
        let graph = DepGraph::build(&s, &mut Control::quiet()).expect("graph");
        let mut fast = Summarizer::new(&s, &graph, w).expect("weights").audited();
        let merges = fast
            .run(&mut Control::quiet())
            .expect("every cached Dx as a fresh search finds it");
        reused += fast.dx_reused;
        audited += fast.dx_audited;
        let plain = Summarizer::new(&s, &graph, w)
            .expect("weights")
            .run(&mut Control::quiet())
            .expect("merges");
        assert_eq!(merges, plain, "seed {seed}: the audit changed the merges");
        if seed < 4 {
            let slow = summarize_reference(&s, w);
            assert_eq!(merges.len(), slow.len(), "seed {seed}");
            for (k, (a, b)) in merges.iter().zip(&slow).enumerate() {
                assert_eq!(
                    (a.first, a.second, a.cost.to_bits()),
                    (b.first, b.second, b.cost.to_bits()),
                    "seed {seed} merge {k}"
                );
                let bits = |m: &threedflow::flow::Merge| m.terms.map(f64::to_bits);
                assert_eq!(bits(a), bits(b), "seed {seed} merge {k}");
            }
        }
    }
    eprintln!("Dx from witnesses: {reused}, cached values audited: {audited}");
    assert!(
        reused >= 20 && audited >= 1000,
        "too few Dx from witnesses ({reused}) or audited ({audited}): the test no longer covers them"
    );
}

/// The localized cost (docs/COST.md): the fast contraction agrees merge for merge, bit
/// for bit, with the twin that sums every node's centre afresh.
#[test]
fn the_localized_cost_matches_its_reference_on_60_seeded_sessions() {
    use threedflow::flow::reference::summarize_reference_with;
    use threedflow::flow::CostKind;
    let weights = [
        Weights::default(),
        Weights([1.0, 1.0, 1.0, 1.0]),
        Weights([0.0, 0.0, 0.0, 1.0]),
    ];
    let mut differ = 0;
    for seed in 0..60u64 {
        let grid = 2 + (seed as usize % 4);
        let edits = 3 + (seed as usize * 7) % 12;
        let (_, s) = synth(seed, grid, edits);
        let w = weights[seed as usize % weights.len()];
        let control = &mut threedflow::flow::Control::quiet();
        let fast = threedflow::flow::Summary::compute_with(&s, w, CostKind::Localized, control)
            .expect("summary");
        assert_eq!(fast.cost, CostKind::Localized);
        let slow = summarize_reference_with(&s, w, CostKind::Localized);
        assert_eq!(fast.merges.len(), slow.len());
        for (k, (a, b)) in fast.merges.iter().zip(&slow).enumerate() {
            assert_eq!(
                (a.first, a.second),
                (b.first, b.second),
                "seed {seed} merge {k}"
            );
            assert_eq!(a.cost.to_bits(), b.cost.to_bits(), "seed {seed} merge {k}");
            for t in 0..4 {
                assert_eq!(
                    a.terms[t].to_bits(),
                    b.terms[t].to_bits(),
                    "seed {seed} merge {k} term {t}"
                );
            }
        }
        let paper = summarize_reference(&s, w);
        differ += usize::from(
            paper
                .iter()
                .zip(&slow)
                .any(|(a, b)| (a.first, a.second) != (b.first, b.second)),
        );
    }
    assert!(
        differ > 5,
        "the variant is a different cost: {differ} of 60 sessions merge otherwise"
    );
}

/// Same input, byte-identical summary.json.
#[test]
fn summary_json_is_deterministic() {
    let (_, s1) = synth(7, 5, 12);
    let (_, s2) = synth(7, 5, 12);
    let a = threedflow::io::summary_json::to_json(&s1, &summarize(&s1));
    let b = threedflow::io::summary_json::to_json(&s2, &summarize(&s2));
    assert_eq!(a, b);
    let v: serde_json::Value = serde_json::from_str(&a).expect("valid json");
    assert_eq!(v["format"], "3dflow-summary");
    assert_eq!(v["order"].as_array().map(|o| o.len()), Some(13));
    assert_eq!(v["merges"].as_array().map(|o| o.len()), Some(12));
}

/// An undo creates new instances of the restored faces (ALGORITHM.md §3), and a no-op snapshot
/// is an empty delta.
#[test]
fn undo_and_noop_deltas() {
    let grid = |z: f32| {
        let mut m = PolyMesh {
            positions: vec![[0., 0., 0.], [1., 0., 0.], [1., 1., z], [0., 1., 0.]],
            ..Default::default()
        };
        m.push_face(&[0, 1, 2, 3]);
        m
    };
    let s = session_of(&[grid(0.0), grid(0.5), grid(0.0), grid(0.0)]);
    assert_eq!(s.added(1).len(), 1);
    assert_eq!(s.deleted(2), s.added(1));
    assert_eq!(s.added(2).len(), 1);
    assert_ne!(s.added(2), s.added(0), "undo creates a new instance");
    assert_eq!(
        s.face_of(s.added(2)[0]),
        s.face_of(s.added(0)[0]),
        "of the same face"
    );
    assert!(s.added(3).is_empty() && s.deleted(3).is_empty());
    let mut counts = BTreeMap::new();
    for i in 0..s.num_instances() as u32 {
        *counts.entry(s.face_of(i)).or_insert(0) += 1;
    }
    assert_eq!(counts.values().copied().max(), Some(2));
}

/// The worker → page session buffer round-trips, and gives the same summary.
#[test]
fn session_bin_round_trips() {
    let mut b = threedflow::flow::SessionBuilder::new();
    for (name, mesh, ann) in Generator::new(SynthConfig::mixed(11, 5, 15)) {
        b.push(&name, &mesh, ann).expect("valid");
    }
    let s = b.finish().expect("session");
    assert!(s
        .snapshots
        .iter()
        .any(|r| r.annotation.as_ref().is_some_and(|a| !a.strokes.is_empty())));
    let bytes = threedflow::io::session_bin::encode(&s);
    // Made at its size at once: never grown (at 300 MB, a grown buffer is the worker's peak).
    assert_eq!(bytes.len(), threedflow::io::session_bin::encoded_size(&s));
    assert_eq!(
        bytes.capacity(),
        bytes.len(),
        "the buffer was grown while filled"
    );
    // In pieces (as the worker posts it): the same bytes, each piece but the last at
    // least the size asked for and not much more (a run of values past it), none empty.
    for piece in [
        1,
        7,
        1000,
        1 << 16,
        1 << 20,
        bytes.len() - 1,
        bytes.len(),
        usize::MAX,
    ] {
        let mut pieces = Vec::new();
        threedflow::io::session_bin::encode_in_pieces(&s, piece, |p| pieces.push(p));
        assert_eq!(pieces.concat(), bytes, "pieces of {piece}");
        let (last, rest) = pieces.split_last().expect("a piece");
        assert!(!last.is_empty());
        for p in rest {
            assert!(
                p.len() >= piece && p.len() <= piece + (1 << 18),
                "{} of {piece}",
                p.len()
            );
        }
        if piece >= bytes.len() {
            assert_eq!(pieces.len(), 1);
        }
    }
    let t = threedflow::io::session_bin::decode(&bytes).expect("decode");
    assert_eq!(s.to_parts(), t.to_parts());
    assert_eq!(summarize(&s).merges, summarize(&t).merges);
    for cut in [0, 3, 8, bytes.len() / 2, bytes.len() - 1] {
        assert!(threedflow::io::session_bin::decode(&bytes[..cut]).is_err());
    }
}

/// Everything a session holds, to the bit: its columns, its per-delta lists in order,
/// its normalized positions and its face areas.
fn assert_same_session(a: &threedflow::flow::Session, b: &threedflow::flow::Session, what: &str) {
    assert_eq!(a.to_parts(), b.to_parts(), "{what}: columns");
    assert_eq!(
        a.normalization(),
        b.normalization(),
        "{what}: normalization"
    );
    let bits = |s: &threedflow::flow::Session| -> Vec<u64> {
        (s.positions().iter())
            .flat_map(|p| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()])
            .chain((0..s.num_faces() as u32).map(|f| s.face_area(f).to_bits()))
            .collect()
    };
    assert!(bits(a) == bits(b), "{what}: positions or areas differ");
    for d in 0..a.num_deltas() {
        assert_eq!(a.added(d), b.added(d), "{what}: delta {d} adds");
        assert_eq!(a.deleted(d), b.deleted(d), "{what}: delta {d} deletes");
    }
}

/// The page decodes a session a slice at a time (`session_bin::Decoding`) between
/// frames: whatever the slice, it makes the session the builder made, to the bit, and a
/// damaged buffer fails the same way as in one go.
#[test]
fn a_session_decoded_in_slices_is_the_one_decoded_at_once() {
    use threedflow::flow::parts::Assembly;
    use threedflow::io::session_bin::{decode, encode, Decoding};
    let decode_in = |bytes: &[u8], work: usize| {
        let mut d = Decoding::new(bytes)?;
        let mut steps = 0usize;
        loop {
            steps += 1;
            if let Some(s) = d.step(work)? {
                return Ok::<_, threedflow::flow::FlowError>((s, steps));
            }
        }
    };
    for (k, cfg) in [
        SynthConfig::mixed(11, 5, 15),
        SynthConfig::sculpt(3, 12, 9, 20),
        SynthConfig::mixed(29, 7, 25),
    ]
    .into_iter()
    .enumerate()
    {
        let mut b = threedflow::flow::SessionBuilder::new();
        for (name, mesh, ann) in Generator::new(cfg) {
            b.push(&name, &mesh, ann).expect("valid");
        }
        let s = b.finish().expect("session");
        let bytes = encode(&s);
        let whole = decode(&bytes).expect("decodes");
        // The worker's session and the page's are the same to the bit: a level's measure
        // (sums in list order) is the same on either side.
        assert_same_session(&s, &whole, &format!("session {k} at once"));
        let mut last_steps = usize::MAX;
        for work in [1, 2, 7, 64, 997, 1 << 20] {
            let (t, steps) = decode_in(&bytes, work).expect("decodes in slices");
            assert_same_session(&s, &t, &format!("session {k} in slices of {work}"));
            assert!(steps <= last_steps, "bigger slices take no more steps");
            if work == 1 {
                assert!(steps > s.num_faces(), "a slice of 1 does little each step");
            }
            last_steps = steps;
        }
        for cut in [0, 3, 8, bytes.len() / 2, bytes.len() - 1] {
            assert!(decode_in(&bytes[..cut], 5).is_err(), "cut at {cut}");
        }
        // Each damaged column fails with the message of the one-go check, at any slice.
        let parts = s.to_parts();
        let n = parts.names.len() as u32;
        let damaged: Vec<(&str, threedflow::flow::session::SessionParts)> = vec![
            ("a face vertex", {
                let mut p = parts.clone();
                *p.face_verts.last_mut().expect("a face") = p.raw_positions.len() as u32;
                p
            }),
            ("a face's offsets", {
                let mut p = parts.clone();
                p.face_start[1] = p.face_start[2] + 1;
                p
            }),
            ("an adding delta", {
                let mut p = parts.clone();
                *p.inst_add.last_mut().expect("an instance") = n;
                p
            }),
            ("an instance's face", {
                let mut p = parts.clone();
                p.inst_face[0] = u32::MAX;
                p
            }),
            ("a column's length", {
                let mut p = parts.clone();
                p.inst_del.pop();
                p
            }),
        ];
        for (what, p) in damaged {
            let want = threedflow::flow::Session::from_parts(p.clone())
                .err()
                .unwrap_or_else(|| panic!("{what}: damaged parts were accepted"))
                .to_string();
            for work in [1, 13, 1 << 20] {
                let got = Assembly::new(p.clone()).and_then(|mut a| loop {
                    if let Some(s) = a.step(work)? {
                        break Ok(s);
                    }
                });
                assert_eq!(
                    got.err().map(|e| e.to_string()),
                    Some(want.clone()),
                    "{what}, slices of {work}"
                );
            }
        }
    }
}

/// The replay index built a slice at a time (the page builds it between frames) is the
/// one built at once, whatever the slice.
#[test]
fn a_replay_index_built_in_slices_is_the_one_built_at_once() {
    use threedflow::flow::view::{IndexBuilder, ReplayIndex};
    for seed in [4, 13] {
        let (_, s) = synth(seed, 6, 20);
        let sum = summarize(&s);
        let whole = ReplayIndex::new(&s, &sum.levels);
        assert_eq!(whole.pos_add.len(), s.num_instances());
        for work in [1, 3, 50, 1 << 20] {
            let mut b = IndexBuilder::new(&s, &sum.levels);
            let mut steps = 1;
            let index = loop {
                if let Some(i) = b.step(&s, work) {
                    break i;
                }
                steps += 1;
            };
            assert_eq!(index, whole, "seed {seed}, slices of {work}");
            assert_eq!(
                steps,
                s.num_instances().div_ceil(work).max(1),
                "slices of {work}"
            );
        }
    }
}

/// The viewer's fast queries against brute force: live faces after every step of every
/// level, and each step's merged delta (cancellation inside the step).
#[test]
fn view_queries_match_brute_force() {
    use std::collections::BTreeSet;
    use threedflow::flow::view::{step_delta, ReplayIndex};
    for seed in 0..20u64 {
        let (_, s) = synth(100 + seed, 4, 10);
        let sum = summarize(&s);
        let index = ReplayIndex::new(&s, &sum.levels);
        for k in 1..=sum.levels.num_levels() {
            let mut live: BTreeSet<u32> = BTreeSet::new();
            for &t in &sum.levels.level(k) {
                let mut plus = BTreeSet::new();
                let mut minus = BTreeSet::new();
                for &d in sum.levels.deltas(t) {
                    for &i in s.added(d as usize) {
                        plus.insert(i);
                    }
                    for &i in s.deleted(d as usize) {
                        if !plus.remove(&i) {
                            minus.insert(i);
                        }
                    }
                }
                for i in &minus {
                    live.remove(i);
                }
                live.extend(plus.iter().copied());
                let fast = step_delta(&s, &sum.levels, &index, t);
                assert_eq!(
                    fast.added.iter().copied().collect::<BTreeSet<_>>(),
                    plus,
                    "seed {seed} level {k}"
                );
                assert_eq!(
                    fast.deleted.iter().copied().collect::<BTreeSet<_>>(),
                    minus,
                    "seed {seed} level {k}"
                );
                let after = index.live_after(sum.levels.node(t).hi);
                assert_eq!(
                    after.into_iter().collect::<BTreeSet<_>>(),
                    live,
                    "seed {seed} level {k}"
                );
            }
        }
    }
}

/// Any run of the finest order: its merged delta is the difference of the live sets
/// before and after it (brute force); the shown span of a step holding the initial mesh
/// starts after it.
#[test]
fn span_delta_is_the_difference_of_live_sets() {
    use std::collections::BTreeSet;
    use threedflow::flow::view::{shown_span, span_delta, ReplayIndex};
    for seed in 0..12u64 {
        let (_, s) = synth(300 + seed, 4, 12);
        let sum = summarize(&s);
        let index = ReplayIndex::new(&s, &sum.levels);
        let n = sum.levels.num_levels() as u32;
        for lo in 0..n {
            for hi in lo..=n {
                let before: BTreeSet<u32> = index.live_after(lo).into_iter().collect();
                let after: BTreeSet<u32> = index.live_after(hi).into_iter().collect();
                let d = span_delta(&s, &sum.levels, &index, lo, hi);
                let added: BTreeSet<u32> = d.added.iter().copied().collect();
                let deleted: BTreeSet<u32> = d.deleted.iter().copied().collect();
                assert_eq!(added.len(), d.added.len(), "no repeats");
                assert_eq!(added, &after - &before, "seed {seed} [{lo}, {hi})");
                assert_eq!(deleted, &before - &after, "seed {seed} [{lo}, {hi})");
            }
        }
        for k in 1..=n as usize {
            for &t in &sum.levels.level(k) {
                let node = sum.levels.node(t);
                let sp = shown_span(&sum.levels, t);
                let holds_initial = sum.levels.deltas(t).first() == Some(&0);
                assert_eq!(sp.from_initial, holds_initial && node.hi - node.lo > 1);
                assert_eq!(sp.hi, node.hi);
                assert_eq!(sp.lo, node.lo + u32::from(sp.from_initial));
            }
        }
        // Level 1 is shown as the final mesh against the initial one.
        let root = sum.levels.level(1)[0];
        if n > 1 {
            assert!(shown_span(&sum.levels, root).from_initial, "seed {seed}");
        }
    }
}

/// Highlight magnitudes (ALGORITHM.md §9) on a hand-computed case, against brute force.
#[test]
fn highlight_magnitudes_by_hand() {
    use threedflow::flow::view::{highlight, step_delta, Mark, ReplayIndex};
    let quad = |z: f32| {
        let mut m = PolyMesh {
            positions: vec![[0., 0., 0.], [1., 0., 0.], [1., 1., z], [0., 1., 0.]],
            ..Default::default()
        };
        m.push_face(&[0, 1, 2, 3]);
        m
    };
    let s = session_of(&[quad(0.0), quad(0.25), quad(-0.25)]);
    let sum = summarize(&s);
    let index = ReplayIndex::new(&s, &sum.levels);
    let leaf = |d: u32| {
        (0..)
            .find(|&t| sum.levels.node(t).children.is_none() && sum.levels.deltas(t) == [d])
            .expect("leaf")
    };
    // Delta 0 deletes nothing: every corner is "added".
    let d0 = step_delta(&s, &sum.levels, &index, leaf(0));
    assert!(highlight(&s, &d0)
        .iter()
        .flatten()
        .all(|m| *m == Mark::Added));
    // Delta 1 raises one corner by 0.25 (normalized extent is 1): +0.25 there, 0 elsewhere.
    let d1 = step_delta(&s, &sum.levels, &index, leaf(1));
    let marks: Vec<f64> = highlight(&s, &d1)[0]
        .iter()
        .map(|m| match m {
            Mark::Moved(d) => *d,
            Mark::Added => f64::NAN,
        })
        .collect();
    let f = s.face_of(d1.added[0]);
    for (k, &v) in s.face_vertices(f).iter().enumerate() {
        let want = if s.raw_position(v)[2] != 0.0 {
            0.25 / 1.0
        } else {
            0.0
        };
        assert!(
            (marks[k] - want).abs() < 1e-6,
            "corner {k}: {} vs {want}",
            marks[k]
        );
    }
    // Delta 2 moves it below the raised surface: negative sign.
    let d2 = step_delta(&s, &sum.levels, &index, leaf(2));
    let m2 = highlight(&s, &d2);
    assert!(
        m2[0]
            .iter()
            .any(|m| matches!(m, Mark::Moved(d) if *d < -0.1)),
        "{m2:?}"
    );
}

/// The cancel flag stops reading and summarizing with `Cancelled`.
#[test]
fn cancel_flag_stops_the_engine() {
    use std::sync::atomic::AtomicBool;
    use threedflow::flow::{Control, FlowError, Summary};
    let (_, s) = synth(5, 6, 30);
    let flag = AtomicBool::new(true);
    let mut ctl = Control::new(|_| {}, Some(&flag));
    let e = Summary::compute(&s, Weights::default(), &mut ctl).expect_err("cancelled");
    assert_eq!(e, FlowError::Cancelled);
}

/// Highlight magnitudes against brute force (every vertex against every deleted triangle).
#[test]
fn highlight_matches_brute_force() {
    use threedflow::flow::geometry::point_triangle_dist2;
    use threedflow::flow::view::{highlight, step_delta, Mark, ReplayIndex};
    for seed in 0..12u64 {
        let (_, s) = synth(300 + seed, 5, 8);
        let sum = summarize(&s);
        let index = ReplayIndex::new(&s, &sum.levels);
        for k in [2usize, 3, 5] {
            for &t in &sum.levels.level(k.min(sum.levels.num_levels())) {
                let d = step_delta(&s, &sum.levels, &index, t);
                let fast = highlight(&s, &d);
                for (a, &inst) in d.added.iter().enumerate() {
                    for (c, &v) in s.face_vertices(s.face_of(inst)).iter().enumerate() {
                        let p = s.position(v);
                        let slow = d
                            .deleted
                            .iter()
                            .flat_map(|&x| s.face_triangles(s.face_of(x)).collect::<Vec<_>>())
                            .map(|tri| point_triangle_dist2(p, &tri))
                            .fold(f64::INFINITY, f64::min);
                        match fast[a][c] {
                            Mark::Added => assert!(d.deleted.is_empty()),
                            Mark::Moved(m) => assert!(
                                (m.abs() - slow.sqrt()).abs() < 1e-12,
                                "seed {seed}: {m} vs {}",
                                slow.sqrt()
                            ),
                        }
                    }
                }
            }
        }
    }
}

/// Perturbs a snapshot list so that both the cached and the uncached paths of the session
/// builder get work: some snapshots get a few degenerate faces (kept in place later, so the
/// positional cache meets them again), some get faces or vertices shuffled.
fn perturbed(snaps: Vec<PolyMesh>, seed: u64) -> Vec<PolyMesh> {
    let mut rng = threedflow::synth::Rng::new(seed);
    let mut out = Vec::new();
    let mut degenerate: Vec<[u32; 3]> = Vec::new();
    for m in snaps {
        let mut m = m;
        // Degenerate faces (two corners on one vertex) appended at the end, carried on.
        if rng.below(3) == 0 && !m.positions.is_empty() {
            let v = rng.below(m.positions.len()) as u32;
            let w = rng.below(m.positions.len()) as u32;
            degenerate.push([v, v, w]);
        }
        for d in &degenerate {
            if d.iter().all(|&i| (i as usize) < m.positions.len()) {
                m.push_face(d);
            }
        }
        match rng.below(4) {
            0 => {
                // Reverse the face order (the same faces, none at its old index).
                let mut faces: Vec<Vec<u32>> = Vec::new();
                let mut at = 0;
                for &n in &m.face_sizes {
                    faces.push(m.indices[at..at + n as usize].to_vec());
                    at += n as usize;
                }
                faces.reverse();
                let mut r = PolyMesh {
                    positions: m.positions.clone(),
                    ..Default::default()
                };
                for f in &faces {
                    r.push_face(f);
                }
                m = r;
            }
            1 if m.positions.len() > 1 => {
                // Swap two vertices (same geometry, different indices).
                let (a, b) = (rng.below(m.positions.len()), rng.below(m.positions.len()));
                m.positions.swap(a, b);
                for i in m.indices.iter_mut() {
                    if *i as usize == a {
                        *i = b as u32;
                    } else if *i as usize == b {
                        *i = a as u32;
                    }
                }
            }
            _ => {}
        }
        out.push(m);
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// The session builder's positional caches (vertex and face cache, the same-face fast
    /// path) change nothing: the session equals the one built with every cache off.
    #[test]
    fn cached_builder_equals_uncached_twin(seed in 0u64..1_000_000, grid in 2usize..7, edits in 1usize..14) {
        let snaps: Vec<PolyMesh> = Generator::new(SynthConfig::mixed(seed, grid, edits))
            .map(|(_, m, _)| m)
            .collect();
        let snaps = perturbed(snaps, seed ^ 0x5eed);
        let mut fast = threedflow::flow::SessionBuilder::new();
        let mut slow = threedflow::flow::SessionBuilder::without_caches();
        for (i, m) in snaps.iter().enumerate() {
            let a = fast.push(&format!("{i}"), m, None).map(|r| (r.faces, r.dropped_degenerate)).map_err(|e| e.to_string());
            let b = slow.push(&format!("{i}"), m, None).map(|r| (r.faces, r.dropped_degenerate)).map_err(|e| e.to_string());
            prop_assert_eq!(a, b, "report of snapshot {}", i);
        }
        let (f, s) = (fast.finish().expect("fast"), slow.finish().expect("slow"));
        prop_assert_eq!(f.num_deltas(), s.num_deltas());
        prop_assert_eq!(f.num_faces(), s.num_faces());
        prop_assert_eq!(f.num_vertices(), s.num_vertices());
        prop_assert_eq!(f.num_instances(), s.num_instances());
        for d in 0..f.num_deltas() {
            prop_assert_eq!(f.added(d), s.added(d), "added, delta {}", d);
            prop_assert_eq!(f.deleted(d), s.deleted(d), "deleted, delta {}", d);
        }
        for face in 0..f.num_faces() as u32 {
            prop_assert_eq!(f.face_vertices(face), s.face_vertices(face));
        }
        for v in 0..f.num_vertices() as u32 {
            prop_assert_eq!(f.raw_position(v).map(f32::to_bits), s.raw_position(v).map(f32::to_bits));
        }
    }
}
