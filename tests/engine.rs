//! Engine invariants on seeded synthetic sessions: SPEC §3 replay, SPEC §8 level validity,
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

    /// SPEC §3: replaying deltas 0..=i gives S_i, for every i.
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

    /// SPEC §8: every level replays from empty to S_n, deleting only live instances.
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

/// An undo creates new instances of the restored faces (SPEC §3), and a no-op snapshot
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
    let (_, s) = synth(11, 5, 15);
    let bytes = threedflow::io::session_bin::encode(&s);
    let t = threedflow::io::session_bin::decode(&bytes).expect("decode");
    assert_eq!(s.to_parts(), t.to_parts());
    assert_eq!(summarize(&s).merges, summarize(&t).merges);
    for cut in [0, 3, 8, bytes.len() / 2, bytes.len() - 1] {
        assert!(threedflow::io::session_bin::decode(&bytes[..cut]).is_err());
    }
}
