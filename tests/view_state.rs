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
