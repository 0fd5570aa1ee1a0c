//! The paper's examples and the cost terms on small hand-computed cases.

mod common;
use common::*;
use threedflow::flow::area::{size_balance, AreaSum};
use threedflow::flow::levels::Levels;
use threedflow::flow::summarize::{min_gap, time_terms};
use threedflow::flow::view::{step_delta, ReplayIndex};
use threedflow::flow::{EdgeKind, PolyMesh};

/// A polygon soup by positions, for hand-made sessions.
fn soup(faces: &[Vec<[f32; 3]>]) -> PolyMesh {
    let mut m = PolyMesh::default();
    for f in faces {
        let base = m.positions.len() as u32;
        m.positions.extend_from_slice(f);
        m.push_face(&(base..base + f.len() as u32).collect::<Vec<_>>());
    }
    m
}

fn quad(x0: f32, x1: f32, y0: f32, y1: f32, z: [f32; 4]) -> Vec<[f32; 3]> {
    vec![
        [x0, y0, z[0]],
        [x1, y0, z[1]],
        [x1, y1, z[2]],
        [x0, y1, z[3]],
    ]
}

/// Fig. 2: a chain of extrusions on one component.
#[test]
fn fig2_chain_of_extrusions() {
    // Faces as (name, polygon); an extrusion replaces one face by a cap and four sides.
    type Faces = Vec<(String, Vec<[f32; 3]>)>;
    let cube = |s: f32| -> Faces {
        let c = |x: f32, y: f32, z: f32| [x * s, y * s, z * s];
        vec![
            (
                "bottom".into(),
                vec![c(0., 0., 0.), c(0., 1., 0.), c(1., 1., 0.), c(1., 0., 0.)],
            ),
            (
                "top".into(),
                vec![c(0., 0., 1.), c(1., 0., 1.), c(1., 1., 1.), c(0., 1., 1.)],
            ),
            (
                "front".into(),
                vec![c(0., 0., 0.), c(1., 0., 0.), c(1., 0., 1.), c(0., 0., 1.)],
            ),
            (
                "back".into(),
                vec![c(0., 1., 0.), c(0., 1., 1.), c(1., 1., 1.), c(1., 1., 0.)],
            ),
            (
                "left".into(),
                vec![c(0., 0., 0.), c(0., 0., 1.), c(0., 1., 1.), c(0., 1., 0.)],
            ),
            (
                "right".into(),
                vec![c(1., 0., 0.), c(1., 1., 0.), c(1., 1., 1.), c(1., 0., 1.)],
            ),
        ]
    };
    let extrude = |faces: &mut Faces, name: &str, tag: &str| {
        let k = faces.iter().position(|(n, _)| n == name).expect("face");
        let (_, f) = faces.remove(k);
        // Newell normal.
        let mut n = [0f32; 3];
        for i in 0..f.len() {
            let (a, b) = (f[i], f[(i + 1) % f.len()]);
            n[0] += (a[1] - b[1]) * (a[2] + b[2]);
            n[1] += (a[2] - b[2]) * (a[0] + b[0]);
            n[2] += (a[0] - b[0]) * (a[1] + b[1]);
        }
        let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let cap: Vec<[f32; 3]> = f
            .iter()
            .map(|p| [p[0] + n[0] / l, p[1] + n[1] / l, p[2] + n[2] / l])
            .collect();
        for i in 0..4 {
            let j = (i + 1) % 4;
            faces.push((format!("{tag}.side{i}"), vec![f[i], f[j], cap[j], cap[i]]));
        }
        faces.push((format!("{tag}.cap"), cap));
    };
    let mut faces = cube(1.0);
    let mut snaps = vec![faces.clone()];
    extrude(&mut faces, "top", "e1");
    snaps.push(faces.clone());
    extrude(&mut faces, "e1.cap", "e2");
    snaps.push(faces.clone());
    extrude(&mut faces, "e1.side0", "e3");
    snaps.push(faces.clone());
    extrude(&mut faces, "e2.side2", "e4");
    snaps.push(faces.clone());
    let meshes: Vec<PolyMesh> = snaps
        .iter()
        .map(|fs| soup(&fs.iter().map(|(_, f)| f.clone()).collect::<Vec<_>>()))
        .collect();
    let s = session_of(&meshes);
    for d in 1..5 {
        assert_eq!((s.added(d).len(), s.deleted(d).len()), (5, 1), "delta {d}");
    }
    let sum = summarize(&s);
    let edges: Vec<(u32, u32, EdgeKind)> = sum
        .graph
        .edges
        .iter()
        .map(|e| (e.from, e.to, e.kind))
        .collect();
    assert_eq!(
        edges,
        [
            (0, 1, EdgeKind::Spatial),
            (1, 2, EdgeKind::Spatial),
            (1, 3, EdgeKind::Spatial),
            (2, 3, EdgeKind::Temporal),
            (2, 4, EdgeKind::Spatial),
            (3, 4, EdgeKind::Temporal),
        ]
    );
    // The root is "add the final mesh"; every level is valid.
    let index = ReplayIndex::new(&s, &sum.levels);
    let root = sum.levels.level(1)[0];
    let d = step_delta(&s, &sum.levels, &index, root);
    assert!(d.deleted.is_empty());
    assert_eq!(d.added.len(), s.snapshots[4].faces);
    let last = s.replay_faces(4);
    for k in 1..=5 {
        assert_eq!(
            replay_level(&s, &sum, &sum.levels.level(k)).expect("valid"),
            last
        );
    }
}

/// Fig. 3 at a larger scale: a single interrupting dorsal-fin edit is summarized with the
/// other dorsal-fin edits, not between the pectoral ones.
#[test]
fn fig3_interrupting_edit_joins_its_region() {
    // Two 6×6 grids far apart; edits raise one vertex each.
    let mut edits: Vec<(usize, usize, usize)> = vec![(0, 1, 1), (0, 2, 2), (0, 3, 3), (0, 2, 3)];
    edits.extend([
        (1, 1, 1),
        (1, 2, 1),
        (0, 4, 4),
        (1, 3, 1),
        (1, 3, 2),
        (1, 4, 2),
    ]);
    let n = 6usize;
    let mut z = vec![vec![vec![0.0f32; n + 1]; n + 1]; 2];
    let mut snaps = Vec::new();
    for step in 0..=edits.len() {
        if step > 0 {
            let (g, i, j) = edits[step - 1];
            z[g][i][j] += 0.25;
        }
        let mut faces = Vec::new();
        for (g, zg) in z.iter().enumerate() {
            let x0 = if g == 0 { 0.0 } else { 4.0 };
            for i in 0..n {
                for j in 0..n {
                    let (a, b) = (i as f32 / n as f32, (i + 1) as f32 / n as f32);
                    let (c, d) = (j as f32 / n as f32, (j + 1) as f32 / n as f32);
                    faces.push(quad(
                        x0 + a,
                        x0 + b,
                        c,
                        d,
                        [zg[i][j], zg[i + 1][j], zg[i + 1][j + 1], zg[i][j + 1]],
                    ));
                }
            }
        }
        snaps.push(soup(&faces));
    }
    let s = session_of(&snaps);
    let sum = summarize(&s);
    let groups = level_groups(&sum, 3);
    assert_eq!(
        groups,
        vec![vec![0], vec![1, 2, 3, 4, 7], vec![5, 6, 8, 9, 10]]
    );
    // The localized cost (docs/COST.md) reorders the same way.
    let localized = threedflow::flow::Summary::compute_with(
        &s,
        threedflow::flow::Weights::default(),
        threedflow::flow::CostKind::Localized,
        &mut threedflow::flow::Control::quiet(),
    )
    .expect("summary");
    assert_eq!(level_groups(&localized, 3), groups);
}

#[test]
fn time_terms_by_hand() {
    // 7 deltas, 7 live nodes: avg = 1.
    assert_eq!(time_terms(7, 7, 1, 1, 1), (2.0, 0.0));
    // 7 deltas, 2 live: avg = 3.5; sizes 3 + 4; gap 3.
    assert_eq!(time_terms(7, 2, 3, 4, 3), (7.0 / 3.5, 2.0 / 3.5));
    assert_eq!(min_gap(&[0, 5, 9], &[2, 3, 12]), 2);
    assert_eq!(min_gap(&[4], &[5]), 1);
}

#[test]
fn size_balance_by_hand() {
    let a = |x: f64| AreaSum::from_f64(x);
    assert_eq!(size_balance(a(1.0), AreaSum::ZERO), 1.0);
    assert_eq!(size_balance(a(0.5), a(0.5)), 0.0);
    assert_eq!(size_balance(AreaSum::ZERO, AreaSum::ZERO), 0.0);
    assert_eq!(size_balance(a(0.25), a(1.0)), 0.75);
    // Cancellation leaves exactly zero, not a residue.
    let mut sum = AreaSum::ZERO;
    for x in [0.1, 0.2, 0.3] {
        sum += a(x);
    }
    assert!((sum - a(0.3) - a(0.1) - a(0.2)).is_zero());
}

/// Dx on two quads 2 apart in a 4-wide session: 0.5 in normalized space; held-out rule.
#[test]
fn dx_and_held_out_by_hand() {
    let a = |z: f32| quad(0.0, 1.0, 0.0, 1.0, [0.0, 0.0, z, 0.0]);
    let b = |z: f32| quad(3.0, 4.0, 0.0, 1.0, [0.0, z, 0.0, 0.0]);
    let snaps = [
        soup(&[a(0.0), b(0.0)]),
        soup(&[a(0.5), b(0.0)]),
        soup(&[a(0.5), b(0.5)]),
    ];
    let s = session_of(&snaps);
    let sum = summarize(&s);
    // Edges 0→1, 0→2 spatial, 1–2 temporal. With 3 nodes, edges touching 0 are held out.
    assert_eq!(sum.merges.len(), 2);
    let m = sum.merges[0];
    assert_eq!((m.first, m.second), (1, 2));
    assert_eq!(m.terms[0], 2.0);
    assert_eq!(m.terms[1], 0.0);
    assert_eq!(m.terms[3], 0.5);
    // Sx: both quads' new areas against their old ones (old area = 1/16 each).
    let ext = 4.0f64;
    let old = 2.0 / (ext * ext);
    let plus = s.face_area(s.face_of(s.added(1)[0])) + s.face_area(s.face_of(s.added(2)[0]));
    assert!((m.terms[2] - (plus - old).abs() / plus.max(old)).abs() < 1e-12);
    assert_eq!((sum.merges[1].first, sum.merges[1].second), (0, 1));
}

/// Equal costs go to the smaller (min Δt first, min Δt second) pair, in either direction.
#[test]
fn ties_go_to_the_smaller_pair() {
    let q = |x0: f32, z: f32| quad(x0, x0 + 1.0, 0.0, 1.0, [0.0, 0.0, z, 0.0]);
    let xs = [0.0f32, 3.5, 7.0];
    for order in [[0usize, 1, 2], [2, 1, 0]] {
        let mut zs = [0.0f32; 3];
        let mut snaps = vec![soup(&xs.iter().map(|&x| q(x, 0.0)).collect::<Vec<_>>())];
        for &k in &order {
            zs[k] = 0.5;
            snaps.push(soup(
                &xs.iter().zip(zs).map(|(&x, z)| q(x, z)).collect::<Vec<_>>(),
            ));
        }
        let s = session_of(&snaps);
        let sum = summarize(&s);
        // The brute-force twin breaks the tie the same way.
        let slow = threedflow::flow::reference::summarize_reference(&s, Default::default());
        assert_eq!(slow.len(), 3);
        assert_eq!((slow[0].first, slow[0].second), (1, 2), "order {order:?}");
        assert_eq!(
            (sum.merges[0].first, sum.merges[0].second),
            (1, 2),
            "order {order:?}"
        );
    }
}

#[test]
fn default_levels_follow_spec() {
    assert_eq!(Levels::default_levels(5), vec![1, 2, 3, 4, 5]);
    let l = Levels::default_levels(400);
    assert!(l.starts_with(&(1..=20).collect::<Vec<_>>()));
    assert!(l.contains(&21) && l.contains(&49) && !l.contains(&22) && !l.contains(&48));
    assert!(l.contains(&400) && l.contains(&200) && l.contains(&100) && l.contains(&50));
    assert!(!l.contains(&26));
}

#[test]
fn default_levels_always_offer_one_and_every_edit() {
    for n in 1..=200usize {
        let l = Levels::default_levels(n);
        assert_eq!(l.first(), Some(&1), "{n} levels: {l:?}");
        assert_eq!(
            l.last(),
            Some(&n),
            "{n} levels: the finest level is offered: {l:?}"
        );
        assert!(
            l.windows(2).all(|w| w[0] < w[1]),
            "{n}: ascending, no repeats: {l:?}"
        );
        assert!(
            l.iter().all(|&k| (1..=n).contains(&k)),
            "{n}: in range: {l:?}"
        );
        // Every level of 1–20 nodes, and the halvings of n (all, half, quarter, …).
        assert!((1..=20.min(n)).all(|k| l.contains(&k)), "{n}: {l:?}");
        let mut k = n;
        while k > 20 {
            assert!(l.contains(&k), "{n}: halving {k} offered: {l:?}");
            k = k.div_ceil(2);
        }
    }
    assert!(Levels::default_levels(22).contains(&22));
}
