//! The quality measure (docs/QUALITY.md) on a hand-made session whose answer is known:
//! four raises of one vertex of a flat 8 × 8 grid, two on the left and two on the right,
//! recorded left, right, left, right.

mod common;

use common::session_of;
use glam::DVec3;
use threedflow::flow::quality::{delta_centre, measure, quality, summary_steps};
use threedflow::flow::{Levels, Merge, PolyMesh};

fn grid(raised: &[(u32, u32)], h: f32) -> PolyMesh {
    let n = 8;
    let mut m = PolyMesh::default();
    for i in 0..=n {
        for j in 0..=n {
            let z = if raised.contains(&(i, j)) { h } else { 0.0 };
            m.positions
                .push([i as f32 / n as f32, j as f32 / n as f32, z]);
        }
    }
    let id = |i: u32, j: u32| i * (n + 1) + j;
    for i in 0..n {
        for j in 0..n {
            m.push_face(&[id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    m
}

fn merge(first: u32, second: u32) -> Merge {
    Merge {
        first,
        second,
        cost: 0.0,
        terms: [0.0; 4],
    }
}

#[test]
fn a_summary_that_groups_by_place_is_tighter_than_uniform_runs_by_the_known_amount() {
    let h = 0.25;
    // Left (2,2), right (6,6), left (2,4), right (6,4): each raise replaces the 4 faces
    // around its vertex, none of them shared with another raise's.
    let order = [(2, 2), (6, 6), (2, 4), (6, 4)];
    let mut snaps = vec![grid(&[], h)];
    for k in 1..=4 {
        snaps.push(grid(&order[..k], h));
    }
    let s = session_of(&snaps);
    assert_eq!(s.num_deltas(), 5);
    let step: f64 = 1.0 / 8.0;
    // Each raise's centre lies over its vertex, all at the same height.
    let z = delta_centre(&s, 1).expect("a centre").z;
    for (d, &(i, j)) in order.iter().enumerate() {
        let c = delta_centre(&s, d + 1).expect("a centre");
        let want = DVec3::new(i as f64 * step, j as f64 * step, z);
        assert!((c - want).length() < 1e-12, "edit {}: {c} vs {want}", d + 1);
    }
    // A summary grouping left with left and right with right: {1, 3}, {2, 4}.
    let levels = Levels::new(5, &[merge(1, 3), merge(2, 4), merge(1, 2), merge(0, 1)]);
    assert_eq!(summary_steps(&levels, 2), vec![vec![1, 3], vec![2, 4]]);
    let q = quality(&s, &levels, 2);
    // Grouped by place: each edit one grid step from its step's mean.
    assert!((q.summary.dispersion - step).abs() < 1e-12, "{q:?}");
    // Uniform runs {1, 2} and {3, 4}: half the diagonal (4, 4) and half of (4, 0) steps.
    let uniform = (2.0 * 2.0 * 2f64.sqrt() + 2.0 * 2.0) / 4.0 * step;
    assert!((q.uniform.dispersion - uniform).abs() < 1e-12, "{q:?}");
    let [disp, spread, area] = q.ratios();
    assert!((disp.expect("a ratio") - 1.0 / (1.0 + 2f64.sqrt())).abs() < 1e-12);
    // Spread: the boxes around the changed cells, from z = 0 to the raise.
    let hz = h as f64;
    let diag = |w: f64, d: f64| ((w * step).powi(2) + (d * step).powi(2) + hz * hz).sqrt();
    assert!(
        (q.summary.spread - (diag(2.0, 4.0) + diag(2.0, 4.0)) / 2.0).abs() < 1e-9,
        "{q:?}"
    );
    assert!(
        (q.uniform.spread - (diag(6.0, 6.0) + diag(6.0, 2.0)) / 2.0).abs() < 1e-9,
        "{q:?}"
    );
    assert!(spread.expect("a ratio") < 1.0);
    // Every step adds 8 raised faces, the same area either way.
    assert!((area.expect("a ratio") - 1.0).abs() < 1e-12);
    assert_eq!((q.summary.steps, q.uniform.steps), (2, 2));
    // One step per edit: nothing is dispersed.
    let finest = measure(&s, &[vec![1], vec![2], vec![3], vec![4]]);
    assert_eq!(finest.dispersion, 0.0);
}

#[test]
fn what_a_step_adds_and_deletes_again_cancels_out_of_its_spread_and_area() {
    // A raise at (2,2), undone, then a raise at (6,6): the first two cancel in one step.
    let h = 0.25;
    let snaps = vec![
        grid(&[], h),
        grid(&[(2, 2)], h),
        grid(&[], h),
        grid(&[(6, 6)], h),
    ];
    let s = session_of(&snaps);
    let both = measure(&s, &[vec![1, 2], vec![3]]);
    let alone = measure(&s, &[vec![3]]);
    let step: f64 = 1.0 / 8.0;
    // In step {1, 2} the raised faces cancel (added by 1, deleted by 2); what stays is the
    // flat faces deleted by 1 and added back by 2: a flat box of 2 × 2 cells, 4 cells' area.
    let flat = (8.0 * step * step).sqrt();
    assert!(
        (both.spread - (flat + alone.spread) / 2.0).abs() < 1e-9,
        "{both:?} {alone:?}"
    );
    assert!(
        (both.area - (4.0 * step * step + alone.area) / 2.0).abs() < 1e-12,
        "{both:?} {alone:?}"
    );
}
