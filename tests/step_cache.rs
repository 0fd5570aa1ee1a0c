//! The page's step cache against its twin: on seeded random sessions and a random walk of
//! what a visitor does (select, step, change level, toggle "fewer rows", change every
//! display option, pick and clear the spatial filter) on sessions long enough that "fewer
//! rows" leaves levels out, what the cache hands the 3D view equals the step drawn from
//! scratch, and it hands nothing when nothing changed. A second cache, whose marks come
//! from the worker's side (`worker::marks`, through the bytes they travel as) whenever it
//! asks for them, hands the same; so does the worker's drawer (`worker::steps`), through
//! the JSON and bytes its steps travel as, for a page that does not hold the session.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use common::{session_of, summarize};
use glam::DVec3;
use threedflow::app::command::{Display, Highlight, Rescale, Show};
use threedflow::app::filter::{hit_triangles, SpatialFilter};
use threedflow::app::state::{Command, ViewState};
use threedflow::app::step_cache::{draw_step, drawn_faces, StepCache};
use threedflow::flow::levels::Levels;
use threedflow::flow::view::{shown_span, span_delta, ReplayIndex};
use threedflow::flow::{PolyMesh, Session};
use threedflow::io::summary_json;
use threedflow::synth::{Generator, Rng, SynthConfig};
use threedflow::worker::marks;
use threedflow::worker::steps::{self, DrawAsk, Drawer, DrawnInfo};

/// A seeded mixed session of `snapshots` snapshots, summarized: the session, its levels,
/// their replay index and summary.json's text.
fn summarized(seed: u64, snapshots: usize) -> (Session, Levels, ReplayIndex, String) {
    let snaps: Vec<PolyMesh> = Generator::new(SynthConfig::mixed(seed, 5, snapshots))
        .map(|(_, m, _)| m)
        .collect();
    let session = session_of(&snaps);
    let sum = summarize(&session);
    let levels = sum.levels.clone();
    let index = ReplayIndex::new(&session, &levels);
    let json = summary_json::to_json(&session, &sum);
    (session, levels, index, json)
}

#[test]
fn the_cache_draws_what_a_rebuild_draws() {
    for seed in 1..=6u64 {
        let (session, levels, index, json) = summarized(seed, 60 + 7 * seed as usize);
        let mut drawer = Drawer::new(seed, json);
        let mut drawn_by_worker = 0;
        let mut view = ViewState::new(&levels, seed % 2 == 0);
        let mut display = Display::default();
        let mut cache = StepCache::new();
        // The page's cache where the worker makes each step's marks (through the bytes
        // they travel as) before it is drawn.
        let mut remote = StepCache::new();
        let mut asked = 0;
        let update = |cache: &mut StepCache,
                      view: &mut ViewState,
                      display: &Display,
                      filter: &SpatialFilter| {
            cache.update(&session, &levels, &index, view, display, filter.selection())
        };
        let mut rng = Rng::new(seed);
        let mut last = None;
        let mut filter = SpatialFilter::new();
        let mut picks = 0;
        for step in 0..300 {
            match rng.below(9) {
                0 | 1 => {
                    let row = rng.below(view.rows.len());
                    let nodes = view.row_nodes(&levels, row).len();
                    view.apply(
                        &levels,
                        Command::Select {
                            row,
                            step: rng.below(nodes),
                        },
                    );
                }
                2 => view.apply(&levels, Command::StepBy(rng.below(5) as i64 - 2)),
                3 => view.apply(&levels, Command::LevelBy(rng.below(3) as i64 - 1)),
                4 => view.apply(&levels, Command::SetSimplify(rng.below(2) == 0)),
                5 => match rng.below(3) {
                    0 => display.show = Show::ALL[rng.below(3)],
                    // The spatial filter: a region picked on the mesh on screen, or cleared.
                    1 => {
                        let node = view.selected(&levels);
                        let drawn = drawn_faces(&session, &levels, &index, node, display.show);
                        let o = DVec3::new(0.5, 0.5, 3.0);
                        let at = DVec3::new(rng.f32() as f64, rng.f32() as f64, 0.0);
                        if filter
                            .pick(&session, &drawn, o, at - o, 0.2, rng.below(2) == 0)
                            .is_some()
                        {
                            picks += 1;
                        }
                        view.set_filter(filter.touched());
                    }
                    _ => {
                        filter.clear();
                        view.set_filter(None);
                    }
                },
                6 => display.rescale = Rescale::ALL[rng.below(3)],
                7 if rng.below(2) == 0 => display.wireframe = !display.wireframe,
                7 => display.interpolate = !display.interpolate,
                _ => match rng.below(3) {
                    0 => display.highlight = Highlight::ALL[rng.below(6)],
                    1 => {
                        if rng.below(2) == 0 {
                            display.strokes = !display.strokes;
                        } else {
                            display.strokes_kept = [0, 30, 50, 100][rng.below(4)];
                        }
                    }
                    // Options that do not change the mesh (shading, legend).
                    _ => display.matcap = !display.matcap,
                },
            }
            let want = draw_step(
                &session,
                &levels,
                &index,
                &mut view,
                &display,
                filter.selection(),
            );
            // The worker draws it alike, where the page holds no filter (it needs the
            // session).
            let node = view.selected(&levels);
            if filter.selection().is_none() {
                let ask = DrawAsk {
                    summary: seed,
                    node,
                    level: view.rows.get(view.row).copied().unwrap_or(1),
                    display,
                };
                let (info, buffers) = drawer.draw(&session, &ask).expect("the worker draws");
                let info: DrawnInfo =
                    serde_json::from_str(&serde_json::to_string(&info).expect("writes"))
                        .expect("reads");
                let got = steps::from_buffers(&info, &buffers).expect("the step reads back");
                assert_eq!(
                    got, want,
                    "seed {seed}, action {step}: the worker drew another step"
                );
                drawn_by_worker += 1;
            }
            // The selected step's marks, and now and then the next step's (made ahead).
            let (row, at) = (view.row, view.step);
            let next = view.row_nodes(&levels, row).get(at + 1).copied();
            let ahead = next.filter(|_| rng.below(3) == 0);
            for node in std::iter::once(node).chain(ahead) {
                let Some(d) = remote.wanted(&session, &levels, &index, node, &display) else {
                    continue;
                };
                let bytes = marks::answer(
                    &session,
                    marks::shape(&session),
                    &marks::ids_to_bytes(&d.added),
                    &marks::ids_to_bytes(&d.deleted),
                )
                .expect("an answer");
                let m = marks::marks_from_bytes(&session, &d, &bytes).expect("marks");
                remote.insert(node, d, m);
                asked += 1;
                assert!(remote
                    .wanted(&session, &levels, &index, node, &display)
                    .is_none());
            }
            let from_worker = update(&mut remote, &mut view, &display, &filter);
            let here = update(&mut cache, &mut view, &display, &filter);
            assert_eq!(
                from_worker, here,
                "seed {seed}, action {step}: marks from the worker drew another step"
            );
            match here {
                Some(got) => {
                    assert_eq!(
                        got, want,
                        "seed {seed}, action {step}: the cached step differs"
                    );
                    // The edit to centre on: the corners of the faces the step adds and
                    // deletes, as its change from scratch has them.
                    let sp = shown_span(&levels, got.node);
                    let d = span_delta(&session, &levels, &index, sp.lo, sp.hi);
                    let corners: Vec<_> = d
                        .added
                        .iter()
                        .chain(&d.deleted)
                        .flat_map(|&i| session.face_vertices(session.face_of(i)))
                        .map(|&v| session.position(v).as_vec3())
                        .collect();
                    assert_eq!(cache.edit_corners(&session, got.node), Some(corners));
                    last = Some(got);
                }
                None => assert_eq!(
                    last.as_ref(),
                    Some(&want),
                    "seed {seed}, action {step}: the cache kept a step that changed"
                ),
            }
            assert!(update(&mut cache, &mut view, &display, &filter).is_none());
        }
        assert!(
            cache.cached_nodes() > 1,
            "seed {seed}: the walk visited several steps"
        );
        assert!(picks > 0, "seed {seed}: the walk picked a region");
        assert!(
            asked > 0,
            "seed {seed}: the worker was asked for no step's marks"
        );
        assert!(
            drawn_by_worker > 50,
            "seed {seed}: the worker drew {drawn_by_worker} steps"
        );
        cache.redraw();
        assert!(update(&mut cache, &mut view, &display, &filter).is_some());
    }
}

/// The step the worker draws with a summary is the one a new session's page selects
/// first, drawn as the page draws it, for each display and "fewer rows" either way; and
/// none for a session the page draws itself.
#[test]
fn the_first_step_drawn_with_the_summary_is_the_one_the_page_shows_first() {
    for seed in 1..=4u64 {
        let (session, levels, index, json) = summarized(seed, 30 + 11 * seed as usize);
        for (k, simplify) in [(0, true), (1, false), (2, true)] {
            let mut display = Display::default();
            if k == 1 {
                display.show = Show::ALL[2];
                display.wireframe = true;
            }
            if k == 2 {
                display.highlight = Highlight::ALL[3];
                display.rescale = Rescale::ALL[1];
            }
            let first = steps::FirstStep {
                display,
                simplify,
                from_instances: session.num_instances(),
            };
            let mut drawer = Drawer::new(seed + 10, json.clone());
            let (drawn, buffers) = drawer
                .draw_first(&session, &first)
                .expect("a session the worker draws")
                .expect("drawn");
            // The page's view of the new summary, as `finish_summary` makes it.
            let mut view = ViewState::new(&levels, simplify);
            let want = draw_step(&session, &levels, &index, &mut view, &display, None);
            assert_eq!(drawn.ask.summary, seed + 10);
            assert_eq!(drawn.ask.node, view.selected(&levels), "seed {seed}, {k}");
            assert_eq!(drawn.ask.level, view.rows[view.row], "seed {seed}, {k}");
            assert_eq!(drawn.ask.display, display);
            assert!(
                levels.num_levels() == 1 || drawn.ask.level > 1,
                "seed {seed}: the page starts at a level of several steps"
            );
            let info: DrawnInfo =
                serde_json::from_str(&serde_json::to_string(&drawn.info).expect("writes"))
                    .expect("reads");
            let got = steps::from_buffers(&info, &buffers).expect("the step reads back");
            assert_eq!(got, want, "seed {seed}, {k}: the worker drew another step");
            // A session the page holds (fewer instances than the worker's share).
            let page_draws = steps::FirstStep {
                from_instances: session.num_instances() + 1,
                ..first
            };
            assert!(drawer.draw_first(&session, &page_draws).is_none());
        }
    }
}

#[test]
fn the_worker_refuses_a_step_it_cannot_draw_and_damaged_steps_are_refused() {
    let snaps: Vec<PolyMesh> = Generator::new(SynthConfig::mixed(3, 5, 40))
        .map(|(_, m, _)| m)
        .collect();
    let session = session_of(&snaps);
    let sum = summarize(&session);
    let levels = sum.levels.clone();
    let mut drawer = Drawer::new(2, summary_json::to_json(&session, &sum));
    let ask = |summary, node, level| DrawAsk {
        summary,
        node,
        level,
        display: Display::default(),
    };
    let top = levels.num_levels();
    let e = drawer
        .draw(&session, &ask(1, 0, top))
        .expect_err("another summary");
    assert!(e.contains("summary 1") && e.contains("summary 2"), "{e}");
    let nodes = levels.num_nodes() as u32;
    let e = drawer
        .draw(&session, &ask(2, nodes, top))
        .expect_err("no such node");
    assert!(e.contains(&format!("step {nodes}")), "{e}");
    let e = drawer
        .draw(&session, &ask(2, 0, top + 1))
        .expect_err("no such level");
    assert!(e.contains(&format!("{top} levels")), "{e}");
    let root = levels.level(1)[0];
    let (info, buffers) = drawer.draw(&session, &ask(2, root, 1)).expect("draws");
    assert!(info.faces > 0);
    assert!(steps::from_buffers(&info, &buffers).is_ok());
    // A buffer cut short, a count that does not fit, a buffer missing.
    let mut cut = buffers.clone();
    cut[0].pop();
    let e = steps::from_buffers(&info, &cut).expect_err("cut");
    assert!(e.contains("triangles") && e.contains("not whole"), "{e}");
    let mut short = buffers.clone();
    short[0]
        .truncate(short[0].len() - std::mem::size_of::<threedflow::render::step_mesh::Vertex>());
    let e = steps::from_buffers(&info, &short).expect_err("a corner missing");
    assert!(e.contains("cut short"), "{e}");
    let more = DrawnInfo {
        faces: 4 * info.faces,
        ..info.clone()
    };
    let e = steps::from_buffers(&more, &buffers).expect_err("count");
    assert!(e.contains("corners for"), "{e}");
    let e = steps::from_buffers(&info, &buffers[..4]).expect_err("missing");
    assert!(e.contains("4 buffers"), "{e}");
    let mut warp = buffers.clone();
    warp[2] = vec![0; 12];
    let e = steps::from_buffers(&info, &warp).expect_err("warp");
    assert!(e.contains("warp starts"), "{e}");
}

#[test]
fn the_hover_point_on_the_triangles_drawn_is_the_filters_on_the_faces_drawn() {
    let mut hits = 0;
    for seed in 1..=4u64 {
        let snaps: Vec<PolyMesh> = Generator::new(SynthConfig::mixed(seed, 5, 40))
            .map(|(_, m, _)| m)
            .collect();
        let session = session_of(&snaps);
        let levels = summarize(&session).levels;
        let index = ReplayIndex::new(&session, &levels);
        let mut view = ViewState::new(&levels, true);
        let mut filter = SpatialFilter::new();
        let mut rng = Rng::new(seed);
        for _ in 0..60 {
            let row = rng.below(view.rows.len());
            let steps = view.row_nodes(&levels, row).len();
            view.apply(
                &levels,
                Command::Select {
                    row,
                    step: rng.below(steps),
                },
            );
            let display = Display {
                show: Show::ALL[rng.below(3)],
                ..Display::default()
            };
            let node = view.selected(&levels);
            let drawn = drawn_faces(&session, &levels, &index, node, display.show);
            let step = draw_step(&session, &levels, &index, &mut view, &display, None);
            for _ in 0..20 {
                let o = DVec3::new(0.5, 0.5, 3.0) + 0.3 * DVec3::new(rng.f32() as f64, 0.0, 0.0);
                let at = DVec3::new(rng.f32() as f64, rng.f32() as f64, rng.f32() as f64 * 0.5);
                let want = filter.hit(&session, &drawn, o, at - o).map(|h| h.point);
                let got = hit_triangles(&step.mesh.vertices, o, at - o).map(|(p, _)| p);
                match (want, got) {
                    (Some(w), Some(g)) => {
                        assert!(
                            (w - g).length() < 1e-4,
                            "seed {seed}: the hover point {g} against the filter's {w}"
                        );
                        hits += 1;
                    }
                    (None, None) => {}
                    _ => panic!("seed {seed}: one hit and not the other: {want:?} {got:?}"),
                }
            }
        }
    }
    assert!(hits > 500, "the rays hit the mesh {hits} times");
}
