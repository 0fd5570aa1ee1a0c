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
        for k in [1, 2, 3, 6, 9, n, n + 3] {
            let mut c = Compare::new(&s, k);
            let steps = if k <= 1 { 1 } else { k.min(n) };
            assert_eq!(c.steps(), steps, "k {k}");
            let display = Display {
                highlight: Highlight::Gyw,
                rescale: Rescale::Level,
                ..Display::default()
            };
            let e = c.edges().to_vec();
            assert_eq!(e.len(), if steps == 1 { 0 } else { steps });
            for step in 0..steps + 2 {
                c.select(step);
                let drawn = c.update(&s, &display, None).unwrap_or_else(|| {
                    c.redraw();
                    c.update(&s, &display, None).expect("drawn after a redraw")
                });
                let counts = drawn.counts();
                let at = c.step_of(step);
                // The recorded run this step of the cut covers, [from, to).
                let (from, to) = match c.run_of(step) {
                    None if steps == 1 => (1, n as u32),
                    None => (0, 1),
                    Some(j) => (e[j], e[j + 1]),
                };
                assert_eq!(counts.faces, live(to - 1), "seed {seed} k {k} step {at}");
                if from > 0 {
                    assert_eq!(counts.added, added(from, to), "seed {seed} k {k} step {at}");
                }
                // The same as drawn from scratch over the cut's tree.
                let levels = c.levels();
                let index = ReplayIndex::new(&s, levels);
                let mut view = ViewState::new(levels, false);
                let row = view.row_of_level(steps).expect("the cut's row");
                view.apply(
                    levels,
                    threedflow::app::state::Command::Select { row, step: at },
                );
                assert_eq!(
                    drawn,
                    draw_step(&s, levels, &index, &mut view, &display, None)
                );
            }
            // Before shows the recording at the start of the last step.
            c.select(steps - 1);
            let before = Display {
                show: Show::Before,
                ..display
            };
            let d = c.update(&s, &before, None).expect("a new look");
            let start = match c.run_of(steps - 1) {
                Some(j) => e[j] - 1,
                None => 0,
            };
            assert_eq!(d.counts().faces, live(start), "seed {seed} k {k}");
        }
    }
}
