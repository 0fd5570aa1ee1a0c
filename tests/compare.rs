//! "Compare with uniform intervals": each run of the uniform cut is drawn as the mesh the
//! recording had at its end, its change what the run's edits did, and the same as drawing
//! it from scratch; on seeded synthetic sessions.

mod common;

use common::session_of;
use threedflow::app::command::{Display, Highlight, Rescale, Show};
use threedflow::app::compare::Compare;
use threedflow::app::state::ViewState;
use threedflow::app::step_cache::draw_step;
use threedflow::flow::session::NONE;
use threedflow::flow::view::ReplayIndex;
use threedflow::flow::PolyMesh;
use threedflow::synth::{Generator, SynthConfig};

#[test]
fn each_run_shows_the_recording_at_its_end_and_what_its_edits_did() {
    for seed in 1..=3u64 {
        let snaps: Vec<PolyMesh> = Generator::new(SynthConfig::mixed(seed, 6, 40))
            .map(|(_, m, _)| m)
            .collect();
        let s = session_of(&snaps);
        let n = s.num_deltas();
        // Live after recorded delta `d`, added and deleted over the recorded run [a, b).
        let live = |d: u32| {
            (0..s.num_instances() as u32)
                .filter(|&i| s.adder(i) <= d && (s.deleter(i) == NONE || s.deleter(i) > d))
                .count()
        };
        let added = |a: u32, b: u32| {
            (0..s.num_instances() as u32)
                .filter(|&i| {
                    let (x, y) = (s.adder(i), s.deleter(i));
                    x >= a && x < b && (y == NONE || y >= b)
                })
                .count()
        };
        for k in [1, 2, 5, 8, n - 1, n + 3] {
            let mut c = Compare::new(&s, k);
            assert_eq!(c.runs(), k.min(n - 1));
            let display = Display {
                highlight: Highlight::Gyw,
                rescale: Rescale::Level,
                ..Display::default()
            };
            for step in 0..c.runs() + 2 {
                c.select(step);
                let run = c.run_of(step);
                let e = c.edges().to_vec();
                let drawn = c.update(&s, &display, None).unwrap_or_else(|| {
                    c.redraw();
                    c.update(&s, &display, None).expect("drawn after a redraw")
                });
                let counts = drawn.counts();
                assert_eq!(
                    counts.faces,
                    live(e[run + 1] - 1),
                    "seed {seed} k {k} run {run}"
                );
                // The first run holds the initial mesh and is shown against it.
                let from = if run == 0 { 1 } else { e[run] };
                assert_eq!(
                    counts.added,
                    added(from, e[run + 1]),
                    "seed {seed} k {k} run {run}"
                );
                // The same as drawn from scratch over the cut's tree.
                let levels = c.levels();
                let index = ReplayIndex::new(&s, levels);
                let mut view = ViewState::new(levels, false);
                let row = view.row_of_level(c.runs()).expect("the cut's row");
                view.apply(
                    levels,
                    threedflow::app::state::Command::Select { row, step: run },
                );
                assert_eq!(
                    drawn,
                    draw_step(&s, levels, &index, &mut view, &display, None)
                );
            }
            // Before shows the recording at the run's start.
            c.select(c.runs() - 1);
            let before = Display {
                show: Show::Before,
                ..display
            };
            let d = c.update(&s, &before, None).expect("a new look");
            let e = c.edges();
            assert_eq!(
                d.counts().faces,
                live(e[c.runs() - 1] - 1),
                "seed {seed} k {k}"
            );
        }
    }
}
