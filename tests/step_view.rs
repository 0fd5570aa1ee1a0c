//! What the viewer draws for a step: changes of topology that keep the shape still show
//! (tint and outline), and a step holding the initial mesh is shown against it.

mod common;
use common::{session_of, summarize};
use threedflow::flow::view::{shown_span, span_delta, ReplayIndex};
use threedflow::flow::PolyMesh;
use threedflow::render::step_mesh::{self, StepView, GOLD, MIN_TINT, NEUTRAL, OUTLINE};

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

fn view(before: bool) -> StepView {
    StepView {
        before,
        highlight: true,
        global_max: None,
        wireframe: false,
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
    let tinted = mesh.vertices.iter().filter(|v| v.color != NEUTRAL).count();
    // 8 quads became 16 triangles: 48 corners, each at least MIN_TINT towards gold.
    assert_eq!(tinted, 48, "every corner of the new triangles is tinted");
    let expect = NEUTRAL[0] + (GOLD[0] - NEUTRAL[0]) * MIN_TINT;
    for v in mesh.vertices.iter().filter(|v| v.color != NEUTRAL) {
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
    assert!(after.vertices.iter().all(|v| v.color != step_mesh::ADDED));
}
