//! The contraction's `Dx` witnesses at the one case the twin tests cannot reach.

use super::*;
use crate::flow::{PolyMesh, SessionBuilder};

fn mesh(tris: &[[[f32; 3]; 3]]) -> PolyMesh {
    PolyMesh {
        positions: tris.iter().flatten().copied().collect(),
        face_sizes: vec![3; tris.len()],
        indices: (0..3 * tris.len() as u32).collect(),
    }
}

/// A witness that dies in the merge at a tie: `x` (added by node 2, 1 above `y`, added
/// by node 1) is the nearest to `y`; node 3 deletes `x` again, and its box is `x`'s, at
/// the same distance 1. Once 2 and 3 merge, only `w` is left of them, farther from `y`:
/// the merged edge's `Dx` must not stay 1.
#[test]
fn a_witness_cancelled_by_the_merge_is_not_kept() {
    let far = [[20.0, 20.0, 0.0], [21.0, 20.0, 0.0], [20.0, 21.0, 0.0]];
    let y = [[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0]];
    let x = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let w = [[5.0, 0.0, 0.0], [6.0, 0.0, 0.0], [5.0, 1.0, 0.0]];
    let snaps = [
        mesh(&[far]),
        mesh(&[far, y]),
        mesh(&[far, y, x, w]),
        mesh(&[far, y, w]),
    ];
    let mut b = SessionBuilder::new();
    for (i, m) in snaps.iter().enumerate() {
        b.push(&format!("{i}.obj"), m, None).expect("valid");
    }
    let session = b.finish().expect("session");
    let graph = DepGraph::build(&session, &mut Control::quiet()).expect("graph");
    let mut s = Summarizer::new(&session, &graph, Weights::default()).expect("weights");
    let zx = s.nodes[1].adj[&2];
    let (dx, wit) = s.exact_dx(1, 2);
    assert!(wit.is_some());
    let e = &mut s.edges[zx as usize];
    (e.dx, e.dx_exact, e.wit) = (dx, true, wit);
    let boxed = s.nodes[3].bounds.dist2(&s.nodes[1].bounds).sqrt();
    assert_eq!(boxed, dx, "the tie this test is about");
    assert!(!s.nodes[3].adj.contains_key(&1));
    let merge = s.nodes[2].adj[&3];
    s.contract(merge);
    let e = s.edges[zx as usize];
    assert!(e.alive && (e.a, e.b) == (1, 2));
    let fresh = s.exact_dx(1, 2).0;
    assert!(fresh > dx, "w is farther from y than x was");
    if e.dx_exact {
        assert_eq!(e.dx, fresh);
    } else {
        assert!(e.dx <= fresh);
    }
}
