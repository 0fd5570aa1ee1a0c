//! ALGORITHM.md §11, the worked example, exactly.

mod common;
use common::*;
use threedflow::flow::EdgeKind;

#[test]
fn worked_example_edges_merges_levels() {
    let s = session_of(&spec_example());
    let sum = summarize(&s);
    let mut spatial: Vec<(u32, u32)> = Vec::new();
    let mut temporal: Vec<(u32, u32)> = Vec::new();
    for e in &sum.graph.edges {
        match e.kind {
            EdgeKind::Spatial => spatial.push((e.from, e.to)),
            EdgeKind::Temporal => temporal.push((e.from, e.to)),
        }
    }
    assert_eq!(spatial, [(0, 1), (0, 3), (1, 2), (2, 4), (3, 5), (5, 6)]);
    assert_eq!(temporal, [(2, 3), (3, 4), (4, 5)]);
    let got: Vec<(u32, u32, String)> = sum
        .merges
        .iter()
        .map(|m| (m.first, m.second, format!("{:.3}", m.cost)))
        .collect();
    let want = [
        (5, 6, "4.835"),
        (1, 2, "4.561"),
        (1, 4, "6.089"),
        (3, 5, "5.089"),
        (1, 3, "14.107"),
        (0, 1, "8.000"),
    ];
    let want: Vec<(u32, u32, String)> = want
        .iter()
        .map(|&(a, b, c)| (a, b, c.to_string()))
        .collect();
    assert_eq!(got, want);
    let l3 = level_groups(&sum, 3);
    assert_eq!(l3, vec![vec![0], vec![1, 2, 4], vec![3, 5, 6]]);
    assert_eq!(sum.levels.order(), &[0, 1, 2, 4, 3, 5, 6]);
}
