//! The real sessions in ../shared/data/, when that folder exists (skipped quietly when
//! not): each reads, summarizes, and every level replays validly to the last snapshot.

mod common;
use common::*;
use std::path::PathBuf;
use threedflow::flow::{Control, Summary, Weights};
use threedflow::io::{read_session, Source};

fn data_dir() -> Option<PathBuf> {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    d.is_dir().then_some(d)
}

#[test]
fn real_sessions_summarize_and_replay() {
    let Some(dir) = data_dir() else {
        eprintln!("../shared/data not present: skipped");
        return;
    };
    let expect = [
        ("blender_sculpt_multires_cube.zip", 25usize),
        ("blender_polymodel_mug.zip", 22),
        ("prusa_x-end-idler_MK3S-branch.zip", 13),
    ];
    for (name, snapshots) in expect {
        let path = dir.join(name);
        if !path.exists() {
            continue;
        }
        let mut src = Source::open(&path).expect("open");
        // Real exporter output takes the fast OBJ path, with the reference reader's faces.
        for e in src.entries().to_vec() {
            if e.ends_with(".obj") {
                let bytes = src.read(&e).expect("entry");
                let fast = threedflow::io::obj::read_obj_fast(&bytes)
                    .unwrap_or_else(|| panic!("{e}: not on the fast path"));
                let slow = threedflow::io::obj::read_obj_tobj(&e, &bytes).expect("tobj");
                let bits = |m: &threedflow::flow::PolyMesh| -> Vec<[u32; 3]> {
                    m.indices
                        .iter()
                        .map(|&i| m.positions[i as usize].map(f32::to_bits))
                        .collect()
                };
                assert_eq!(bits(&fast), bits(&slow), "{e}");
                assert_eq!(fast.face_sizes, slow.face_sizes, "{e}");
            }
        }
        let mut src = Source::open(&path).expect("open");
        let (s, _) = read_session(&mut src, &mut Control::quiet()).expect("read");
        assert_eq!(s.num_deltas(), snapshots, "{name}");
        let sum = Summary::compute(&s, Weights::default(), &mut Control::quiet()).expect("summary");
        let last = s.replay_faces(s.num_deltas() - 1);
        for k in 1..=sum.levels.num_levels() {
            let end = replay_level(&s, &sum, &sum.levels.level(k))
                .unwrap_or_else(|e| panic!("{name} level {k}: {e}"));
            assert_eq!(end, last, "{name} level {k}");
        }
    }
}
