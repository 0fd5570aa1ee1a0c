//! The viewer's state without a window: stepping, levels, playback, the moment kept across
//! a re-summarize, and the "fewer rows" toggle.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use common::chain;
use threedflow::app::state::{Command, Moment, ViewState};
use threedflow::flow::{Levels, Merge};

#[test]
fn stepping_clamps_and_levels_keep_the_moment() {
    let l = chain(100);
    let mut v = ViewState::new(&l, true);
    assert_eq!(v.rows[0], 1);
    v.apply(&l, Command::Select { row: 4, step: 2 });
    assert_eq!((v.rows[v.row], v.step), (5, 2));
    v.apply(&l, Command::StepBy(100));
    assert_eq!(v.step, 4);
    v.apply(&l, Command::StepBy(-100));
    assert_eq!(v.step, 0);
    v.apply(&l, Command::Select { row: 4, step: 3 });
    let lo = l.node(v.selected(&l)).lo;
    v.apply(&l, Command::LevelBy(1));
    assert_eq!(v.rows[v.row], 6);
    let n = l.node(v.selected(&l));
    assert!(n.lo <= lo && lo < n.hi);
    v.apply(&l, Command::LevelBy(-10));
    assert_eq!((v.row, v.step), (0, 0));
}

#[test]
fn playback_advances_and_stops_at_the_end() {
    let l = chain(10);
    let mut v = ViewState::new(&l, true);
    v.apply(&l, Command::Select { row: 3, step: 0 });
    v.apply(&l, Command::SetSpeed(2.0));
    v.apply(&l, Command::TogglePlay);
    v.apply(&l, Command::Tick(1.0));
    assert_eq!(v.step, 2);
    v.apply(&l, Command::Tick(10.0));
    assert_eq!(v.step, 3);
    assert!(!v.playing);
}

#[test]
fn a_new_summary_keeps_the_level_and_the_moment() {
    let l = chain(30);
    let mut v = ViewState::new(&l, true);
    v.apply(&l, Command::Select { row: 5, step: 4 });
    let m = v.moment(&l);
    assert_eq!(m, Moment { level: 6, delta: 4 });
    // Another summary of the same session: merges in the other direction.
    let merges: Vec<Merge> = (1..30)
        .map(|i| Merge {
            first: 0,
            second: i,
            cost: 0.0,
            terms: [0.0; 4],
        })
        .collect();
    let other = Levels::new(30, &merges);
    let mut w = ViewState::new(&other, true);
    w.go_to(&other, m);
    assert_eq!(w.rows[w.row], 6);
    assert!(other.deltas(w.selected(&other)).contains(&4));
    // A level no longer offered goes to the next finer one.
    let mut v = ViewState::new(&l, false);
    v.apply(&l, Command::Select { row: 25, step: 3 });
    let m = v.moment(&l);
    let mut w = ViewState::new(&l, true);
    w.go_to(&l, m);
    assert_eq!(w.rows[w.row], 27);
    assert!(l.deltas(w.selected(&l)).contains(&m.delta));
}

#[test]
fn simplify_toggle_keeps_the_level_when_offered() {
    let l = chain(200);
    let mut v = ViewState::new(&l, true);
    let row = v.row_of_level(23).expect("odd level offered");
    v.apply(&l, Command::Select { row, step: 7 });
    v.apply(&l, Command::SetSimplify(false));
    assert_eq!(v.rows.len(), 200);
    assert_eq!((v.rows[v.row], v.step), (23, 7));
    v.apply(&l, Command::Select { row: 23, step: 0 }); // level 24, not offered simplified
    v.apply(&l, Command::SetSimplify(true));
    assert_eq!(v.rows[v.row], 25);
}

#[test]
fn the_spatial_filter_is_skipped_over_by_arrows_and_playback() {
    // Level 10 of a 10-snapshot chain: one delta per step. Deltas 2, 5 and 6 touch the
    // selection.
    let l = chain(10);
    let mut v = ViewState::new(&l, false);
    let row = v.row_of_level(10).expect("level 10");
    let mut touched = vec![false; 10];
    for d in [2, 5, 6] {
        touched[d] = true;
    }
    v.set_filter(Some(touched.clone()));
    assert_eq!(v.dimmed_steps(&l, row), 7);
    let passing: Vec<usize> = {
        let nodes = v.row_nodes(&l, row).to_vec();
        (0..10).filter(|&k| v.passes(&l, nodes[k])).collect()
    };
    // The brute-force answer: the steps whose deltas include a touched one.
    let nodes = v.row_nodes(&l, row).to_vec();
    let want: Vec<usize> = (0..10)
        .filter(|&k| l.deltas(nodes[k]).iter().any(|&d| touched[d as usize]))
        .collect();
    assert_eq!(passing, want);
    v.apply(&l, Command::Select { row, step: 0 });
    let mut seen = Vec::new();
    for _ in 0..5 {
        v.apply(&l, Command::StepBy(1));
        seen.push(v.step);
    }
    assert_eq!(
        seen,
        vec![want[0], want[1], want[2], want[2], want[2]],
        "→ stops on the last step it may show"
    );
    v.apply(&l, Command::StepBy(-2));
    assert_eq!(v.step, want[0]);
    // Playback from the end starts at the first passing step and shows only passing ones.
    v.apply(&l, Command::Select { row, step: 9 });
    v.apply(&l, Command::TogglePlay);
    let mut played = vec![v.step];
    for _ in 0..10 {
        v.apply(&l, Command::Tick(1.0 / v.speed));
        if !played.contains(&v.step) {
            played.push(v.step);
        }
    }
    assert_eq!(played, want);
    assert!(!v.playing, "playback stops after the last passing step");
    // A coarse level: a step passes when any of its deltas is touched.
    let r3 = v.row_of_level(3).expect("level 3");
    let n3 = v.row_nodes(&l, r3).to_vec();
    for &t in &n3 {
        assert_eq!(
            v.passes(&l, t),
            l.deltas(t).iter().any(|&d| touched[d as usize])
        );
    }
    v.set_filter(None);
    assert_eq!(v.dimmed_steps(&l, row), 0);
}
