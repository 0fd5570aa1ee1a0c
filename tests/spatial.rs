//! The spatial filter's queries against plain scans, on seeded synthetic sessions: the face
//! a ray picks among those drawn, and every face within a radius of a point.

mod common;

use common::session_of;
use glam::DVec3;
use threedflow::flow::spatial::{deltas_touching, pick_brute, within_brute, FaceIndex};
use threedflow::flow::view::ReplayIndex;
use threedflow::flow::PolyMesh;
use threedflow::synth::{Generator, Rng, SynthConfig};

fn unit(r: &mut Rng) -> DVec3 {
    DVec3::new(r.f32() as f64, r.f32() as f64, r.f32() as f64)
}

#[test]
fn picking_and_the_radius_selection_equal_brute_force() {
    let mut hits = 0;
    for seed in 1..=5u64 {
        let snaps: Vec<PolyMesh> = Generator::new(SynthConfig::mixed(seed, 8, 30))
            .map(|(_, m, _)| m)
            .collect();
        let s = session_of(&snaps);
        let index = FaceIndex::new(&s);
        let sum = common::summarize(&s);
        let replay = ReplayIndex::new(&s, &sum.levels);
        let mut r = Rng::new(seed * 77);
        for k in 0..200 {
            // The faces of some moment of the session, as the view would draw them.
            let mut drawn = vec![false; s.num_faces()];
            let n = s.num_deltas() as u32;
            for i in replay.live_after(r.below(n as usize + 1) as u32) {
                drawn[s.face_of(i) as usize] = true;
            }
            // A ray from outside the model through a point of it (or beside it).
            let from = DVec3::new(0.5, 0.5, 0.5) + (unit(&mut r) - 0.5).normalize_or_zero() * 3.0;
            let to = unit(&mut r) * 1.2 - 0.1;
            let d = to - from;
            let fast = index.pick(&s, &drawn, from, d);
            let slow = pick_brute(&s, &drawn, from, d);
            assert_eq!(
                fast.map(|h| h.face),
                slow.map(|h| h.face),
                "seed {seed} ray {k}"
            );
            if let (Some(a), Some(b)) = (fast, slow) {
                assert_eq!(a.t, b.t);
                hits += 1;
                // The radius selection around the point hit, and around a point anywhere.
                for (p, radius) in [
                    (a.point, 0.02 + 0.2 * r.f32() as f64),
                    (unit(&mut r), 0.1 * r.f32() as f64),
                ] {
                    let near = index.within(&s, p, radius);
                    assert_eq!(
                        near,
                        within_brute(&s, p, radius),
                        "seed {seed} point {p:?} r {radius}"
                    );
                }
                assert!(
                    index.within(&s, a.point, 1e-9).contains(&a.face),
                    "the face hit is within any radius of its point"
                );
            }
        }
        // The deltas touching a selection: exactly those adding or deleting one of its faces.
        let mut sel = vec![false; s.num_faces()];
        for f in index.within(&s, DVec3::splat(0.5), 0.15) {
            sel[f as usize] = true;
        }
        let touched = deltas_touching(&s, &sel);
        for (d, &t) in touched.iter().enumerate() {
            let any = (0..s.num_instances() as u32)
                .filter(|&i| s.adder(i) as usize == d || s.deleter(i) as usize == d)
                .any(|i| sel[s.face_of(i) as usize]);
            assert_eq!(t, any, "seed {seed} delta {d}");
        }
    }
    assert!(hits > 300, "rays that hit something: {hits}");
}
