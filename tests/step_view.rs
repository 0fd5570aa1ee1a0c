//! What the viewer draws for a step: changes of topology that keep the shape still show
//! (tint and outline), and a step holding the initial mesh is shown against it.

mod common;
use common::{session_of, summarize};
use threedflow::flow::view::{shown_span, span_delta, ReplayIndex};
use threedflow::flow::PolyMesh;
use threedflow::render::step_mesh::{
    self, Highlight, Show, StepView, DELETED, GOLD, MIN_TINT, NEUTRAL, OUTLINE,
};

/// An n×n grid of quads over the unit square, flat (z = 0), optionally triangulated.
fn grid(n: u32, triangulate: bool) -> PolyMesh {
    let mut m = PolyMesh::default();
    for i in 0..=n {
        for j in 0..=n {
            m.positions
                .push([i as f32 / n as f32, j as f32 / n as f32, 0.0]);
        }
    }
    let id = |i: u32, j: u32| i * (n + 1) + j;
    for i in 0..n {
        for j in 0..n {
            let q = [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)];
            if triangulate && i < n / 2 {
                m.push_face(&[q[0], q[1], q[2]]);
                m.push_face(&[q[0], q[2], q[3]]);
            } else {
                m.push_face(&q);
            }
        }
    }
    m
}

fn rgb(c: [f32; 4]) -> [f32; 3] {
    [c[0], c[1], c[2]]
}

fn view(before: bool) -> StepView<'static> {
    StepView {
        show: if before { Show::Before } else { Show::After },
        highlight: Highlight::Gold,
        global_max: None,
        wireframe: false,
        selected: None,
        warp: false,
    }
}

#[test]
fn a_change_of_topology_at_distance_zero_is_tinted_and_outlined() {
    // Snapshot 1 is the initial grid; snapshot 2 triangulates half of it (shape unchanged).
    let s = session_of(&[grid(4, false), grid(4, true)]);
    let sum = summarize(&s);
    let index = ReplayIndex::new(&s, &sum.levels);
    let finest = sum.levels.level(2);
    let node = *finest
        .iter()
        .find(|&&t| sum.levels.deltas(t) == [1])
        .expect("the triangulation's step");
    let mesh = step_mesh::build_node(&s, &sum.levels, &index, node, view(false));
    let tinted = mesh
        .vertices
        .iter()
        .filter(|v| rgb(v.color) != rgb(NEUTRAL))
        .count();
    // 8 quads became 16 triangles: 48 corners, each at least MIN_TINT towards gold.
    assert_eq!(tinted, 48, "every corner of the new triangles is tinted");
    let expect = NEUTRAL[0] + (GOLD[0] - NEUTRAL[0]) * MIN_TINT;
    for v in mesh
        .vertices
        .iter()
        .filter(|v| rgb(v.color) != rgb(NEUTRAL))
    {
        assert!((v.color[0] - expect).abs() < 1e-5, "{:?}", v.color);
    }
    // The outline of the new faces: the boundary of a 2×4 block of the grid, 12 edges.
    let outline = mesh
        .edges
        .chunks(2)
        .filter(|e| e[0].color == OUTLINE)
        .count();
    assert_eq!(outline, 12, "outline edges");
    // The wireframe adds every edge of the mesh once.
    let wire = step_mesh::build_node(
        &s,
        &sum.levels,
        &index,
        node,
        StepView {
            wireframe: true,
            ..view(false)
        },
    );
    let count = |m: &step_mesh::StepMesh, c: [f32; 4]| {
        m.edges.chunks(2).filter(|e| e[0].color == c).count()
    };
    // 4×4 grid: 40 edges and 8 new diagonals; the old quads' outline in red (12); every
    // edge of the new triangles in gold (a 2×4 block: 22 grid edges and 8 diagonals).
    assert_eq!(count(&wire, step_mesh::WIRE), 48);
    assert_eq!(count(&wire, step_mesh::DELETED), 12);
    assert_eq!(count(&wire, OUTLINE), 30);
    assert_eq!(count(&mesh, step_mesh::DELETED), 12);
    assert_eq!(wire.edges.len() % 2, 0);
}

#[test]
fn the_step_holding_the_initial_mesh_is_shown_against_it() {
    // Initial grid, then two raises of one vertex each.
    let mut a = grid(4, false);
    let s0 = a.clone();
    a.positions[6][2] = 0.3;
    let s1 = a.clone();
    a.positions[18][2] = 0.2;
    let s = session_of(&[s0, s1, a]);
    let sum = summarize(&s);
    let index = ReplayIndex::new(&s, &sum.levels);
    let root = sum.levels.level(1)[0];
    let span = shown_span(&sum.levels, root);
    assert!(span.from_initial);
    let before = step_mesh::build_node(&s, &sum.levels, &index, root, view(true));
    assert_eq!(
        before.faces, 16,
        "before level 1: the initial mesh, not an empty scene"
    );
    let after = step_mesh::build_node(&s, &sum.levels, &index, root, view(false));
    assert_eq!(after.faces, 16);
    let d = span_delta(&s, &sum.levels, &index, span.lo, span.hi);
    // Only the faces around the two raised vertices changed: 4 + 4 of 16.
    assert_eq!(d.added.len(), 8);
    assert!(
        after.max_magnitude > 0.1,
        "the raises show as moved, not as added"
    );
    assert!(after
        .vertices
        .iter()
        .all(|v| rgb(v.color) != rgb(step_mesh::ADDED)));
}

#[test]
fn every_highlight_mode_colours_the_change_and_signed_tells_out_from_in() {
    // Initial grid; then one vertex raised (outward: the grid faces +z); then another
    // pushed in.
    let mut a = grid(4, false);
    let s0 = a.clone();
    a.positions[6][2] = 0.3;
    let s1 = a.clone();
    a.positions[18][2] = -0.2;
    let s = session_of(&[s0, s1, a]);
    let sum = summarize(&s);
    let index = ReplayIndex::new(&s, &sum.levels);
    let finest = sum.levels.level(3);
    let step_of = |d: u32| {
        *finest
            .iter()
            .find(|&&t| sum.levels.deltas(t) == [d])
            .expect("step")
    };
    let colours = |node: u32, h: Highlight| {
        let m = step_mesh::build_node(
            &s,
            &sum.levels,
            &index,
            node,
            StepView {
                highlight: h,
                ..view(false)
            },
        );
        let changed: Vec<[f32; 4]> = m
            .vertices
            .iter()
            .map(|v| v.color)
            .filter(|c| rgb(*c) != rgb(NEUTRAL) || c[3] > 0.0)
            .collect();
        changed
    };
    let (raise, push) = (step_of(1), step_of(2));
    // Off: nothing coloured, no outline.
    assert!(colours(raise, Highlight::Off).is_empty());
    // Each ramp colours the raised corners, each differently.
    let mut seen = Vec::new();
    for h in [
        Highlight::Gold,
        Highlight::Gyw,
        Highlight::Multi,
        Highlight::Signed,
    ] {
        let c = colours(raise, h);
        assert!(!c.is_empty(), "{h:?} colours the change");
        assert!(c.iter().all(|c| c[3] == 0.0), "{h:?}: no matcap weight");
        let brightest = c
            .iter()
            .copied()
            .max_by(|a, b| (a[0] + a[1] + a[2]).total_cmp(&(b[0] + b[1] + b[2])))
            .expect("some");
        assert!(
            !seen.contains(&rgb(brightest)),
            "{h:?} looks like another mode"
        );
        seen.push(rgb(brightest));
    }
    // Signed: the raise is blue (outward), the push orange (inward).
    let bluish = |c: &[f32; 4]| c[2] > c[0] + 0.05;
    let orangish = |c: &[f32; 4]| c[0] > c[2] + 0.05;
    let out = colours(raise, Highlight::Signed);
    let inn = colours(push, Highlight::Signed);
    assert!(
        out.iter().any(bluish) && !out.iter().any(orangish),
        "raised: {out:?}"
    );
    assert!(
        inn.iter().any(orangish) && !inn.iter().any(bluish),
        "pushed: {inn:?}"
    );
    // Matcap: the colour stays clay, the weight of the change matcap is in alpha.
    let m = colours(raise, Highlight::Matcap);
    assert!(
        !m.is_empty()
            && m.iter()
                .all(|c| rgb(*c) == rgb(NEUTRAL) && c[3] >= step_mesh::MIN_TINT)
    );
}

#[test]
fn the_annotation_filter_keeps_the_strokes_of_the_edits_that_change_the_mesh_most() {
    use threedflow::flow::view::{annotation_weight, kept_annotations};
    let mut b = threedflow::flow::SessionBuilder::new();
    for (name, mesh, ann) in
        threedflow::synth::Generator::new(threedflow::synth::SynthConfig::mixed(11, 6, 40))
    {
        b.push(&name, &mesh, ann).expect("valid");
    }
    let s = b.finish().expect("session");
    let all: Vec<u32> = (0..s.num_deltas() as u32).collect();
    let with: Vec<u32> = all
        .iter()
        .copied()
        .filter(|&d| {
            s.snapshots[d as usize]
                .annotation
                .as_ref()
                .is_some_and(|a| !a.strokes.is_empty())
        })
        .collect();
    assert!(with.len() >= 10, "deltas with strokes: {}", with.len());
    // Eq. 4 of each delta, from plain f64 sums of its faces' areas.
    for &d in &with {
        let area = |inst: &[u32]| inst.iter().map(|&i| s.face_area(s.face_of(i))).sum::<f64>();
        let (p, m) = (area(s.added(d as usize)), area(s.deleted(d as usize)));
        let want = if p.max(m) > 0.0 {
            (p - m).abs() / p.max(m)
        } else {
            0.0
        };
        assert!(
            (annotation_weight(&s, d as usize) - want).abs() < 1e-9,
            "delta {d}"
        );
    }
    assert_eq!(
        kept_annotations(&s, &all, 1.0),
        with,
        "100 %: every delta with strokes"
    );
    assert!(kept_annotations(&s, &all, 0.0).is_empty(), "0 %: none");
    for keep in [0.1, 0.25, 0.5, 0.8] {
        let kept = kept_annotations(&s, &all, keep);
        assert_eq!(
            kept.len(),
            (keep * with.len() as f64).round() as usize,
            "{keep}"
        );
        let lowest_kept = kept
            .iter()
            .map(|&d| annotation_weight(&s, d as usize))
            .fold(f64::INFINITY, f64::min);
        for &d in with.iter().filter(|d| !kept.contains(d)) {
            assert!(
                annotation_weight(&s, d as usize) <= lowest_kept,
                "{keep}: dropped delta {d} outweighs a kept one"
            );
        }
        // Fewer kept, a subset of more kept.
        let more = kept_annotations(&s, &all, (keep + 0.2f64).min(1.0));
        assert!(
            kept.iter().all(|d| more.contains(d)),
            "{keep}: the kept set only grows"
        );
    }
}

#[test]
fn the_change_view_draws_only_what_the_step_changed() {
    // Initial grid; a raise of one vertex (4 faces replaced); then 4 faces removed.
    let mut a = grid(4, false);
    let s0 = a.clone();
    a.positions[6][2] = 0.3;
    let s1 = a.clone();
    let mut s2 = a.clone();
    s2.indices.truncate(12 * 4);
    s2.face_sizes.truncate(12);
    let s = session_of(&[s0, s1, s2]);
    let sum = summarize(&s);
    let index = ReplayIndex::new(&s, &sum.levels);
    let finest = sum.levels.level(3);
    let step = |d: u32| {
        *finest
            .iter()
            .find(|&&t| sum.levels.deltas(t) == [d])
            .expect("each edit is a step of the finest level")
    };
    let change = StepView {
        show: Show::Change,
        ..view(false)
    };
    // The raise: its 4 added faces, every corner tinted, the outline of the 4 it removed.
    let raise = step_mesh::build_node(&s, &sum.levels, &index, step(1), change);
    assert_eq!(raise.faces, 4);
    assert_eq!(raise.vertices.len(), 4 * 6);
    assert!(raise.vertices.iter().all(|v| rgb(v.color) != rgb(NEUTRAL)));
    assert!(raise.edges.iter().any(|v| v.color == DELETED));
    assert!(raise.edges.iter().any(|v| v.color == OUTLINE));
    // The removal adds nothing: its 4 removed faces are drawn, in red.
    let removal = step_mesh::build_node(&s, &sum.levels, &index, step(2), change);
    assert_eq!(removal.faces, 4);
    assert!(removal
        .vertices
        .iter()
        .all(|v| rgb(v.color) == rgb(DELETED)));
    // The other views draw the whole mesh.
    let after = step_mesh::build_node(&s, &sum.levels, &index, step(2), view(false));
    assert_eq!(after.faces, 12);
    let before = step_mesh::build_node(&s, &sum.levels, &index, step(2), view(true));
    assert_eq!(before.faces, 16);
}

#[test]
fn warp_starts_are_the_nearest_points_of_the_deleted_surface() {
    use threedflow::flow::view::{warp_starts, warp_starts_brute};
    use threedflow::synth::{Generator, SynthConfig};
    let mut checked = 0;
    for seed in 1..=4u64 {
        let snaps: Vec<PolyMesh> = Generator::new(SynthConfig::mixed(seed, 8, 24))
            .map(|(_, m, _)| m)
            .collect();
        let s = session_of(&snaps);
        let sum = summarize(&s);
        let index = ReplayIndex::new(&s, &sum.levels);
        for k in [2, 5, sum.levels.num_levels()] {
            for t in sum.levels.level(k) {
                let sp = shown_span(&sum.levels, t);
                let d = span_delta(&s, &sum.levels, &index, sp.lo, sp.hi);
                let (fast, slow) = (warp_starts(&s, &d), warp_starts_brute(&s, &d));
                assert_eq!(fast.len(), d.added.len());
                for (j, &i) in d.added.iter().enumerate() {
                    let corners = s.face_vertices(s.face_of(i));
                    assert_eq!(fast[j].len(), corners.len());
                    for (c, &v) in corners.iter().enumerate() {
                        let p = s.position(v);
                        let (a, b) = (fast[j][c], slow[j][c]);
                        assert!(
                            ((a - p).length() - (b - p).length()).abs() < 1e-12,
                            "seed {seed} level {k}: {a} vs {b} from {p}"
                        );
                        if !d.deleted.is_empty() {
                            let on = d.deleted.iter().any(|&x| {
                                s.face_triangles(s.face_of(x)).any(|tri| {
                                    threedflow::flow::geometry::point_triangle_dist2(a, &tri)
                                        < 1e-20
                                })
                            });
                            assert!(on, "seed {seed}: {a} lies on the deleted surface");
                        }
                        checked += 1;
                    }
                }
            }
        }
    }
    assert!(checked > 1000, "corners checked: {checked}");
}
