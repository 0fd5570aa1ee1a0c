//! The page's panels driven as a visitor would, without a browser: egui_kittest clicks
//! and types into the same egui code the page runs, and the tests read what the panels
//! sent (`AppCommand`s) and, applied to the view state, what they change.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use common::chain;
use egui::{Pos2, Vec2};
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use threedflow::app::command::{
    AppCommand, CameraMove, Display, Highlight, Rescale, Setting, Show,
};
use threedflow::app::panels::settings::{settings, FilterSettings, Settings};
use threedflow::app::panels::timeline::{timeline, Drawn, Memory, Rows, Timeline, UniformRow};
use threedflow::app::panels::top_bar::{top_bar, Job, TopBar};
use threedflow::app::panels::view3d::{view_input, view_overlay, View3d};
use threedflow::app::panels::Sent;
use threedflow::app::state::{Command, ViewState};
use threedflow::app::weights::WeightFields;
use threedflow::flow::Levels;

struct Page {
    labels: Vec<String>,
    levels: Levels,
    view: ViewState,
    memory: Memory,
    sent: Sent,
    drawn: Drawn,
    /// The uniform cut's edges, when comparing.
    uniform: Option<Vec<u32>>,
    /// The area each delta adds.
    areas: Vec<f64>,
}

impl Page {
    fn new(n: u32, simplify: bool) -> Page {
        let levels = chain(n);
        let view = ViewState::new(&levels, simplify);
        Page {
            labels: (0..n)
                .map(|d| {
                    if d % 2 == 0 {
                        "draw".into()
                    } else {
                        "smooth".into()
                    }
                })
                .collect(),
            levels,
            view,
            memory: Memory::default(),
            sent: Sent::default(),
            drawn: Drawn::default(),
            uniform: None,
            areas: (0..n).map(|d| d as f64 * 0.5).collect(),
        }
    }

    /// Runs what the timeline sent, as the page does.
    fn apply_sent(&mut self) -> Vec<AppCommand> {
        let cmds = std::mem::take(&mut self.sent.commands);
        for c in &cmds {
            if let AppCommand::View(c) = c {
                self.view.apply(&self.levels, *c);
            }
        }
        cmds
    }
}

fn timeline_harness(page: Page) -> Harness<'static, Page> {
    Harness::builder()
        // The page draws "◀ ▶ ▲ ▼ ☰" with the browser's fonts (eframe's canvas glyph
        // rasterizer); egui's bundled fonts lack them, so here they are boxes.
        .allow_missing_glyphs()
        .with_size(Vec2::new(900.0, 420.0))
        .build_ui_state(
            |ui, p: &mut Page| {
                p.sent.controls.clear();
                let step = p.view.step;
                let rows = Rows {
                    levels: &p.levels,
                    view: &mut p.view,
                    target: 24.0,
                    side_panel: true,
                    embed: false,
                    from_initial: false,
                    labels: &p.labels,
                    areas: &p.areas,
                    quality: None,
                    uniform: p.uniform.as_deref().map(|edges| UniformRow {
                        edges,
                        run: step.checked_sub(1).map(|r| r.min(edges.len() - 2)),
                    }),
                };
                p.drawn = timeline(ui, Timeline::Summary(rows), &mut p.memory, &mut p.sent);
            },
            page,
        )
}

/// A press and release at `pos`, as a mouse click.
fn click_at<S>(h: &mut Harness<'_, S>, pos: Pos2) {
    h.hover_at(pos);
    h.run();
    h.drag_at(pos);
    h.drop_at(pos);
    h.run();
}

#[test]
fn clicking_a_timeline_step_selects_it() {
    let mut h = timeline_harness(Page::new(12, false));
    h.run();
    let n = 12.0;
    // Every step of every row in sight: click the middle of its run of snapshots.
    let rows = h.state().drawn.rows.clone();
    assert!(rows.len() >= 4, "rows in sight: {}", rows.len());
    for (row, &(k, rect)) in rows.iter().enumerate().take(6) {
        assert_eq!(k, row + 1, "row {row} shows level {k}");
        for step in 0..k {
            let node = h.state().levels.node(h.state().levels.level(k)[step]);
            let mid = (node.lo + node.hi) as f32 / 2.0 / n;
            click_at(
                &mut h,
                Pos2::new(rect.left() + mid * rect.width(), rect.center().y),
            );
            let sent = h.state_mut().apply_sent();
            assert_eq!(sent, vec![AppCommand::View(Command::Select { row, step })]);
            let v = &h.state().view;
            assert_eq!((v.rows[v.row], v.step), (k, step));
        }
    }
}

#[test]
fn the_selected_steps_coverage_runs_through_every_row() {
    let mut h = timeline_harness(Page::new(12, false));
    h.run();
    let n = 12.0;
    for (row, step) in [(2, 1), (5, 4), (0, 0)] {
        let (k, rect) = h.state().drawn.rows[row];
        let node = h.state().levels.node(h.state().levels.level(k)[step]);
        let mid = (node.lo + node.hi) as f32 / 2.0 / n;
        click_at(
            &mut h,
            Pos2::new(rect.left() + mid * rect.width(), rect.center().y),
        );
        h.state_mut().apply_sent();
        h.run();
        let d = &h.state().drawn;
        let band = d.coverage.expect("a coverage band");
        let (top, bottom) = (d.rows[0].1.top(), d.rows[d.rows.len() - 1].1.bottom());
        assert!(
            band.top() <= top + 0.5 && band.bottom() >= bottom - 0.5,
            "{band:?} spans the rows"
        );
        let x = |p: u32| rect.left() + p as f32 / n * rect.width();
        assert!(
            (band.left() - x(node.lo)).abs() < 0.5,
            "{band:?} starts at the step"
        );
        assert!(
            (band.right() - x(node.hi)).abs() < 0.5,
            "{band:?} ends at the step"
        );
    }
}

#[test]
fn a_click_on_a_uniform_run_selects_the_step_beside_it() {
    let mut page = Page::new(12, false);
    // Level 4 selected: the initial mesh and the 11 edits cut into 3 runs.
    let row = page.view.row_of_level(4).expect("level 4");
    page.view
        .apply(&page.levels, Command::Select { row, step: 0 });
    let edges = threedflow::flow::uniform::uniform_edges(12, 3);
    page.uniform = Some(edges.clone());
    let mut h = timeline_harness(page);
    h.run();
    let rect = h.state().drawn.uniform.expect("the uniform row is drawn");
    for j in [2, 0, 1] {
        let mid = (edges[j] + edges[j + 1]) as f32 / 2.0 / 12.0;
        click_at(
            &mut h,
            Pos2::new(rect.left() + mid * rect.width(), rect.center().y),
        );
        let sent = h.state_mut().apply_sent();
        assert_eq!(
            sent,
            vec![AppCommand::View(Command::Select { row, step: j + 1 })]
        );
    }
}

#[test]
fn step_and_level_buttons_and_keys_send_their_commands() {
    let mut h = timeline_harness(Page::new(30, true));
    h.run();
    for (label, cmd) in [
        ("▶", Command::StepBy(1)),
        ("◀", Command::StepBy(-1)),
        ("▶|", Command::End),
        ("|◀", Command::Home),
        ("▼", Command::LevelBy(1)),
        ("▲", Command::LevelBy(-1)),
        ("Play", Command::TogglePlay),
    ] {
        h.get_by_label(label).click();
        h.run();
        let sent = h.state_mut().apply_sent();
        assert!(
            sent.contains(&AppCommand::View(cmd)),
            "{label} sent {sent:?}"
        );
        if label == "Play" {
            assert!(h.state().view.playing);
        }
    }
    h.step();
    h.get_by_label("Pause").click();
    h.step();
    h.step();
    h.state_mut().apply_sent();
    assert!(!h.state().view.playing);
    // Keys.
    let before = (h.state().view.row, h.state().view.step);
    h.key_press(egui::Key::ArrowDown);
    h.run();
    assert_eq!(
        h.state_mut().apply_sent(),
        vec![AppCommand::View(Command::LevelBy(1))]
    );
    assert_eq!(h.state().view.row, before.0 + 1);
    // The named controls the layout reports.
    let names: Vec<&str> = h.state().sent.controls.iter().map(|c| c.0).collect();
    for n in ["playButton", "prevStep", "nextStep", "coarser", "finer"] {
        assert!(names.contains(&n), "{n} in {names:?}");
    }
}

#[test]
fn playback_sends_ticks_and_advances() {
    let mut page = Page::new(10, false);
    page.view
        .apply(&page.levels, Command::Select { row: 9, step: 0 });
    page.view.apply(&page.levels, Command::TogglePlay);
    let mut h = timeline_harness(page);
    // Each frame while playing sends a tick; the page's state advances with them.
    for _ in 0..40 {
        h.step();
        h.state_mut().apply_sent();
    }
    assert!(
        h.state().view.step > 0,
        "playback moved: step {}",
        h.state().view.step
    );
}

struct SettingsPage {
    display: Display,
    fields: WeightFields,
    simplify: bool,
    regions: usize,
    sent: Sent,
}

fn settings_harness() -> Harness<'static, SettingsPage> {
    Harness::builder()
        // The page draws "◀ ▶ ▲ ▼ ☰" with the browser's fonts (eframe's canvas glyph
        // rasterizer); egui's bundled fonts lack them, so here they are boxes.
        .allow_missing_glyphs()
        .with_size(Vec2::new(320.0, 800.0))
        .build_ui_state(
            |ui, p: &mut SettingsPage| {
                let s = Settings {
                    has_summary: true,
                    busy: false,
                    simplify: p.simplify,
                    display: p.display,
                    artist_views: 0,
                    cost: threedflow::flow::CostKind::Paper,
                    renderer: "webgl",
                    filter: FilterSettings {
                        radius: 0.1,
                        extent: 2.0,
                        regions: p.regions,
                    },
                };
                settings(ui, s, &mut p.fields, &mut p.sent);
                // The page runs what was sent before the next frame.
                for c in &p.sent.commands {
                    if let AppCommand::Set(s) = c {
                        p.display = p.display.with(*s);
                    }
                    if let AppCommand::View(Command::SetSimplify(v)) = c {
                        p.simplify = *v;
                    }
                }
            },
            SettingsPage {
                display: Display::default(),
                fields: WeightFields::default(),
                simplify: true,
                regions: 0,
                sent: Sent::default(),
            },
        )
}

#[test]
fn a_settings_change_sends_its_command() {
    let mut h = settings_harness();
    h.run();
    for (label, want) in [
        ("Wireframe", Setting::Wireframe(true)),
        ("Brush strokes", Setting::Strokes(false)),
        ("this level", Setting::Rescale(Rescale::Level)),
        ("whole session", Setting::Rescale(Rescale::Session)),
        ("matcap", Setting::Matcap(true)),
        ("out blue, in orange", Setting::Highlight(Highlight::Signed)),
        ("grey, yellow, white", Setting::Highlight(Highlight::Gyw)),
        ("rainbow", Setting::Highlight(Highlight::Multi)),
        ("two matcaps", Setting::Highlight(Highlight::Matcap)),
        ("off", Setting::Highlight(Highlight::Off)),
    ] {
        h.state_mut().sent.commands.clear();
        h.get_by_label(label).click();
        h.run();
        assert_eq!(
            h.state().sent.commands,
            vec![AppCommand::Set(want)],
            "{label}"
        );
    }
    let d = h.state().display;
    assert!(
        d.wireframe
            && d.highlight == Highlight::Off
            && !d.strokes
            && d.rescale == Rescale::Session
            && d.matcap
    );
    for (label, want) in [
        ("Export summary.json", AppCommand::ExportSummary),
        ("Blender recorder add-on", AppCommand::SaveAddon),
        ("Re-summarize", AppCommand::Resummarize),
    ] {
        h.state_mut().sent.commands.clear();
        h.get_by_label(label).click();
        h.run();
        assert_eq!(h.state().sent.commands, vec![want], "{label}");
    }
}

#[test]
fn a_typed_weight_is_committed_on_enter_only() {
    let mut h = settings_harness();
    h.run();
    let field = h
        .state()
        .sent
        .controls
        .iter()
        .find(|c| c.0 == "weightField1")
        .map(|c| c.1);
    let field = field.expect("weight field 1 drawn");
    h.state_mut().sent.commands.clear();
    click_at(&mut h, field.center());
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.event(egui::Event::Text("3".into()));
    h.run();
    assert!(
        !h.state()
            .sent
            .commands
            .contains(&AppCommand::WeightsChanged),
        "nothing is sent while typing"
    );
    h.key_press(egui::Key::Enter);
    h.run();
    assert!(h
        .state()
        .sent
        .commands
        .contains(&AppCommand::WeightsChanged));
    assert_eq!(h.state().fields.values.0[1], 3.0);
}

#[test]
fn the_level_toggle_changes_the_rows() {
    let mut page = Page::new(60, true);
    let fewer = page.view.rows.clone();
    // What the settings send when "Fewer rows" is unticked, run as the page runs it.
    let mut h = settings_harness();
    h.run();
    h.get_by_label("Fewer rows").click();
    h.run();
    let sent = h.state().sent.commands.clone();
    assert_eq!(sent, vec![AppCommand::View(Command::SetSimplify(false))]);
    for c in sent {
        if let AppCommand::View(c) = c {
            page.view.apply(&page.levels, c);
        }
    }
    assert!(
        fewer.len() < 60 && fewer.contains(&60),
        "default rows: {fewer:?}"
    );
    assert_eq!(page.view.rows, (1..=60).collect::<Vec<_>>());
    // The timeline then draws a row per level.
    let mut t = timeline_harness(page);
    t.run();
    let shown: Vec<usize> = t.state().drawn.rows.iter().map(|r| r.0).collect();
    assert_eq!(shown[0], 1);
    assert!(shown.windows(2).all(|w| w[1] == w[0] + 1), "{shown:?}");
}

fn top_bar_harness(t: TopBar<'static>) -> Harness<'static, Sent> {
    Harness::builder()
        // The page draws "◀ ▶ ▲ ▼ ☰" with the browser's fonts (eframe's canvas glyph
        // rasterizer); egui's bundled fonts lack them, so here they are boxes.
        .allow_missing_glyphs()
        .with_size(Vec2::new(1000.0, 120.0))
        .build_ui_state(
            move |ui, sent: &mut Sent| top_bar(ui, t, sent),
            Sent::default(),
        )
}

#[test]
fn the_top_bar_cancels_a_job_and_offers_the_demo_after_an_error() {
    let mut h = top_bar_harness(TopBar {
        session: Some(("session.zip", 1)),
        job: Some(Job {
            phase: "summarizing",
            progress: 0.5,
            elapsed: 2.0,
        }),
        ..Default::default()
    });
    h.run();
    h.get_by_label("session.zip · 1 snapshot");
    h.get_by_label("Cancel").click();
    h.run();
    assert_eq!(h.state().commands, vec![AppCommand::Cancel]);

    let mut h = top_bar_harness(TopBar {
        error: Some("a.zip: not a zip archive"),
        settings_button: Some(false),
        ..Default::default()
    });
    h.run();
    h.get_by_label("Open the demo session").click();
    h.run();
    h.get_by_label("☰ Settings").click();
    h.run();
    h.get_by_label("Dismiss").click();
    h.run();
    assert_eq!(
        h.state().commands,
        vec![
            AppCommand::LoadDemo,
            AppCommand::SetSettingsOpen(true),
            AppCommand::DismissError
        ]
    );
}

#[test]
fn the_share_menu_sends_each_of_its_items() {
    let mut sent = Vec::new();
    for (label, cmd) in [
        ("Copy link to this view", AppCommand::CopyLink),
        ("Copy embed code", AppCommand::CopyEmbed),
        ("Save .3dflow", AppCommand::SaveBundle),
        ("Export step as GLB", AppCommand::ExportStep),
        ("Record video (WebM)", AppCommand::RecordVideo),
        ("Export GIF", AppCommand::ExportGif),
    ] {
        let mut h = top_bar_harness(TopBar {
            session: Some(("session.zip", 25)),
            has_summary: true,
            share: Some(false),
            ..Default::default()
        });
        h.run();
        h.get_by_label("Share ▾").click();
        h.run();
        assert_eq!(h.state().commands, vec![AppCommand::SetShareOpen(true)]);
        let mut h = top_bar_harness(TopBar {
            session: Some(("session.zip", 25)),
            has_summary: true,
            share: Some(true),
            ..Default::default()
        });
        h.run();
        h.get_by_label(label).click();
        h.run();
        assert_eq!(
            h.state().commands,
            vec![cmd.clone(), AppCommand::SetShareOpen(false)],
            "{label}: sent, and the row folds away"
        );
        sent.push(cmd);
    }
    assert_eq!(sent.len(), 6);
    // No menu without a summary.
    let mut h = top_bar_harness(TopBar::default());
    h.run();
    assert!(h.query_by_label("Share ▾").is_none());
    // While a job runs, the saves wait.
    let mut h = top_bar_harness(TopBar {
        has_summary: true,
        share: Some(true),
        job: Some(Job {
            phase: "summarizing",
            progress: 0.5,
            elapsed: 1.0,
        }),
        ..Default::default()
    });
    h.run();
    h.get_by_label("Save .3dflow").click();
    h.run();
    assert!(h.state().commands.is_empty(), "{:?}", h.state().commands);
}

#[test]
fn the_clip_choices_send_the_clip_and_keep_the_row_open() {
    use threedflow::app::video::Clip;
    let clip = Clip::default();
    for (label, want) in [
        (
            "0.3 s",
            Clip {
                hold_ms: 300,
                ..clip
            },
        ),
        (
            "1.2 s",
            Clip {
                hold_ms: 1200,
                ..clip
            },
        ),
        (
            "Turntable",
            Clip {
                turntable: true,
                ..clip
            },
        ),
        (
            "320",
            Clip {
                gif_width: 320,
                ..clip
            },
        ),
        (
            "view",
            Clip {
                gif_width: 0,
                ..clip
            },
        ),
    ] {
        let mut h = top_bar_harness(TopBar {
            session: Some(("session.zip", 25)),
            has_summary: true,
            share: Some(true),
            clip,
            ..Default::default()
        });
        h.run();
        h.get_by_label(label).click();
        h.run();
        assert_eq!(
            h.state().commands,
            vec![AppCommand::SetClip(want)],
            "{label}"
        );
    }
    // The turntable, on, turns off.
    let on = Clip {
        turntable: true,
        ..clip
    };
    let mut h = top_bar_harness(TopBar {
        has_summary: true,
        share: Some(true),
        clip: on,
        ..Default::default()
    });
    h.run();
    h.get_by_label("Turntable").click();
    h.run();
    assert_eq!(h.state().commands, vec![AppCommand::SetClip(clip)]);
}

/// A step's caption sits in the view's corner in the very frame it first shows, whatever
/// its size: the page shows a new step and its caption in one frame.
#[test]
fn the_caption_sits_in_the_corner_in_its_first_frame() {
    let mut h = view_harness(true, true, false);
    for caption in [
        "snapshots 2–4 · draw ×3",
        "snapshot 7 · sculpt.clay_strips, then a much longer caption that wraps onto a second line",
        "snapshot 1",
    ] {
        h.state_mut().caption = caption;
        h.step();
        let (view, c) = (h.state().rect, control(&h.state().sent, "stepCaption"));
        let corner = view.right_bottom() - Vec2::new(8.0, 8.0);
        assert!(
            (c.right_bottom() - corner).length() < 0.5,
            "'{caption}': {c:?} in the corner {corner:?}"
        );
        h.state_mut().sent.controls.clear();
    }
}

#[test]
fn while_a_gif_is_captured_the_view_shows_the_picture_and_its_caption_only() {
    let mut h = view_harness(true, true, true);
    h.run();
    let names = |h: &Harness<'_, ViewPage>| -> Vec<&'static str> {
        h.state().sent.controls.iter().map(|(n, _)| *n).collect()
    };
    let shown = names(&h);
    for n in ["frameButton", "legendButton", "stepCaption", "fullPageLink"] {
        assert!(shown.contains(&n), "{n} in {shown:?}");
    }
    h.state_mut().capturing = true;
    h.run();
    let shown = names(&h);
    assert!(shown.contains(&"stepCaption"), "{shown:?}");
    for n in ["frameButton", "legendButton", "fullPageLink"] {
        assert!(
            !shown.contains(&n),
            "{n} is left out of the frames: {shown:?}"
        );
    }
    assert!(
        h.query_by_label("What the colours mean").is_none(),
        "no legend"
    );
}

#[test]
fn the_progress_line_tells_the_time_left_once_it_can() {
    let job = |progress| Job {
        phase: "reading a.zip",
        progress,
        elapsed: 3.0,
    };
    assert_eq!(job(0.01).text(), "reading a.zip 1%");
    assert_eq!(job(0.5).text(), "reading a.zip 50% · 3 s left");
    assert_eq!(job(0.75).text(), "reading a.zip 75% · 1 s left");
}

/// The 3D view's panel on its own: what it was given, and what it sent so far.
struct ViewPage {
    caption: &'static str,
    has_summary: bool,
    engaged: bool,
    display: Display,
    embed: bool,
    capturing: bool,
    sent: Sent,
    rect: egui::Rect,
}

fn view_harness(has_summary: bool, engaged: bool, embed: bool) -> Harness<'static, ViewPage> {
    let page = ViewPage {
        caption: "snapshots 2–4 · draw ×3",
        has_summary,
        engaged,
        display: Display::default(),
        embed,
        capturing: false,
        sent: Sent::default(),
        rect: egui::Rect::NOTHING,
    };
    Harness::builder()
        .allow_missing_glyphs()
        .with_size(Vec2::new(800.0, 500.0))
        .build_ui_state(
            |ui, p: &mut ViewPage| {
                p.sent.controls.clear();
                let v = View3d {
                    has_summary: p.has_summary,
                    empty: !p.has_summary,
                    display: p.display,
                    fullscreen: false,
                    embed: p.embed.then_some("https://example.org/?url=a.zip"),
                    engaged: p.engaged,
                    caption: Some(p.caption),
                    capturing: p.capturing,
                };
                let drawn = view_input(ui, &v, &mut p.sent);
                p.engaged |= drawn.pressed;
                p.rect = drawn.rect;
                view_overlay(ui, drawn.rect, &v, &mut p.sent);
            },
            page,
        )
}

fn camera_moves(sent: &mut Sent) -> Vec<CameraMove> {
    let moves = sent
        .commands
        .iter()
        .filter_map(|c| match c {
            AppCommand::Camera(m) => Some(*m),
            _ => None,
        })
        .collect();
    sent.commands
        .retain(|c| !matches!(c, AppCommand::Camera(_)));
    moves
}

fn control(sent: &Sent, name: &str) -> egui::Rect {
    sent.controls
        .iter()
        .find(|(n, _)| *n == name)
        .unwrap_or_else(|| panic!("no control {name}: {:?}", sent.controls))
        .1
}

#[test]
fn dragging_the_view_orbits_and_shift_drag_pans() {
    let mut h = view_harness(true, false, false);
    h.run();
    let c = h.state().rect.center();
    // A drag of 100 px to the right, in steps, with the primary button.
    h.drag_at(c);
    h.run();
    for i in 1..=10 {
        h.hover_at(c + Vec2::new(10.0 * i as f32, 0.0));
        h.run();
    }
    h.drop_at(c + Vec2::new(100.0, 0.0));
    h.run();
    let moves = camera_moves(&mut h.state_mut().sent);
    let yaw: f32 = moves
        .iter()
        .map(|m| match m {
            CameraMove::Orbit(x, y) => {
                assert_eq!(*y, 0.0, "a horizontal drag does not pitch");
                *x
            }
            other => panic!("a plain drag only orbits: {other:?}"),
        })
        .sum();
    // egui starts a drag once the pointer moved a few pixels: most of the 100 px orbit.
    assert!(
        (0.8..=1.0001).contains(&yaw),
        "100 px turn the camera by ~1 rad: {yaw}"
    );
    assert!(h.state().engaged, "a press on the view engages the wheel");
    // The same drag with shift held pans instead.
    let shift = egui::Modifiers::SHIFT;
    h.event(egui::Event::ModifiersChanged(shift));
    h.drag_at(c);
    h.run();
    for i in 1..=10 {
        h.hover_at(c + Vec2::new(0.0, 10.0 * i as f32));
        h.run();
    }
    h.drop_at(c + Vec2::new(0.0, 100.0));
    h.run();
    h.event(egui::Event::ModifiersChanged(egui::Modifiers::default()));
    h.run();
    let moves = camera_moves(&mut h.state_mut().sent);
    assert!(
        !moves.is_empty() && moves.iter().all(|m| matches!(m, CameraMove::Pan(0.0, _))),
        "shift-drag pans: {moves:?}"
    );
}

#[test]
fn the_wheel_zooms_only_once_the_page_was_clicked_into() {
    let wheel = |h: &mut Harness<'_, ViewPage>| {
        let c = h.state().rect.center();
        h.hover_at(c);
        h.run();
        h.event(egui::Event::MouseWheel {
            unit: egui::MouseWheelUnit::Point,
            delta: Vec2::new(0.0, 120.0),
            phase: egui::TouchPhase::Move,
            source: egui::MouseWheelSource::Wheel,
            modifiers: egui::Modifiers::default(),
        });
        for _ in 0..30 {
            h.step();
        }
        camera_moves(&mut h.state_mut().sent)
    };
    // Not engaged (an embed that was not clicked): the host page scrolls, the camera stays.
    let mut h = view_harness(true, false, true);
    h.run();
    assert!(
        wheel(&mut h).is_empty(),
        "the wheel before a click does not zoom"
    );
    // Engaged: scrolling up zooms in.
    let mut h = view_harness(true, true, false);
    h.run();
    let moves = wheel(&mut h);
    let factor: f32 = moves
        .iter()
        .map(|m| match m {
            CameraMove::Zoom(f) => *f,
            other => panic!("the wheel only zooms: {other:?}"),
        })
        .product();
    assert!(
        !moves.is_empty() && factor < 0.9 && factor > 0.5,
        "zoomed in by {factor}"
    );
}

#[test]
fn the_view_buttons_send_their_commands_and_wait_for_a_session() {
    let mut h = view_harness(true, true, false);
    h.run();
    for (name, want) in [
        ("frameButton", AppCommand::Frame),
        ("centreButton", AppCommand::CentreOnEdit),
        ("resetButton", AppCommand::ResetCamera),
        ("beforeButton", AppCommand::Set(Setting::Show(Show::Before))),
        ("changeButton", AppCommand::Set(Setting::Show(Show::Change))),
        ("screenshotButton", AppCommand::Screenshot),
        ("fullscreenButton", AppCommand::ToggleFullscreen),
        ("legendButton", AppCommand::Set(Setting::Legend(true))),
    ] {
        let at = control(&h.state().sent, name).center();
        click_at(&mut h, at);
        let sent = std::mem::take(&mut h.state_mut().sent.commands);
        assert_eq!(sent, vec![want], "{name}");
    }
    // No session: Frame, Reset, Before and Screenshot do nothing; Fullscreen still works.
    let mut h = view_harness(false, true, false);
    h.run();
    for name in [
        "frameButton",
        "centreButton",
        "resetButton",
        "beforeButton",
        "screenshotButton",
    ] {
        let at = control(&h.state().sent, name).center();
        click_at(&mut h, at);
        let sent = std::mem::take(&mut h.state_mut().sent.commands);
        assert!(sent.is_empty(), "{name} without a session sent {sent:?}");
    }
    let at = control(&h.state().sent, "fullscreenButton").center();
    click_at(&mut h, at);
    assert_eq!(h.state().sent.commands, vec![AppCommand::ToggleFullscreen]);
    // Embed mode shows its link to the full page.
    let mut h = view_harness(true, false, true);
    h.run();
    assert!(control(&h.state().sent, "fullPageLink").width() > 10.0);
    h.get_by_label("3DFlow ↗");
    h.get_by_label("snapshots 2–4 · draw ×3");
}

#[test]
fn the_filter_radius_and_clear_send_their_commands() {
    let mut h = settings_harness();
    h.run();
    // Clear waits for a region.
    let clear = control(&h.state().sent, "clearFilterButton").center();
    h.state_mut().sent.commands.clear();
    click_at(&mut h, clear);
    assert!(
        h.state().sent.commands.is_empty(),
        "no region: Clear sends nothing"
    );
    h.state_mut().regions = 2;
    h.run();
    h.state_mut().sent.commands.clear();
    click_at(&mut h, clear);
    assert_eq!(h.state().sent.commands, vec![AppCommand::ClearFilter]);
    // Dragging the radius slider to its right end sends the largest radius (normalized:
    // half the model's size), whatever the session's units.
    let r = control(&h.state().sent, "filterRadius");
    h.state_mut().sent.commands.clear();
    h.drag_at(egui::pos2(r.left() + 20.0, r.center().y));
    h.run();
    h.hover_at(egui::pos2(r.right() + 200.0, r.center().y));
    h.run();
    h.drop_at(egui::pos2(r.right() + 200.0, r.center().y));
    h.run();
    let last = h
        .state()
        .sent
        .commands
        .iter()
        .rev()
        .find_map(|c| match c {
            AppCommand::SetFilterRadius(v) => Some(*v),
            _ => None,
        })
        .expect("the slider sent a radius");
    assert!((last - 0.5).abs() < 1e-9, "largest radius: {last}");
}

#[test]
fn hovering_a_step_tells_its_snapshots_and_tools() {
    let mut h = timeline_harness(Page::new(12, false));
    h.run();
    let rows = h.state().drawn.rows.clone();
    // Row 3 (level 3): its second step.
    let (k, rect) = rows[2];
    let node = h.state().levels.node(h.state().levels.level(k)[1]);
    let mid = (node.lo + node.hi) as f32 / 2.0 / 12.0;
    h.hover_at(Pos2::new(rect.left() + mid * rect.width(), rect.center().y));
    for _ in 0..60 {
        h.step();
    }
    let tip = "Level 3 · step 2 of 3\nsnapshot 2 · smooth\nits edits add 0.500 units² of surface";
    assert!(
        h.query_all_by_label_contains(tip).next().is_some(),
        "the tooltip says: {tip}"
    );
}

#[test]
fn dragging_along_a_row_scrubs_through_its_steps() {
    let mut h = timeline_harness(Page::new(12, false));
    h.run();
    let (k, rect) = h.state().drawn.rows[5];
    assert_eq!(k, 6);
    let y = rect.center().y;
    h.drag_at(Pos2::new(rect.left() + 2.0, y));
    h.run();
    let mut seen = Vec::new();
    for i in 1..=24 {
        // Beyond the right end too: the last step stays selected.
        h.hover_at(Pos2::new(
            rect.left() + 2.0 + i as f32 * rect.width() / 20.0,
            y + 30.0,
        ));
        h.run();
        for c in h.state_mut().apply_sent() {
            if let AppCommand::View(Command::Select { row, step }) = c {
                assert_eq!(row, 5, "the drag stays on its row");
                seen.push(step);
            }
        }
    }
    h.drop_at(Pos2::new(rect.right() + 50.0, y));
    h.run();
    // (The harness runs several frames before it applies what they sent.)
    seen.dedup();
    assert!(
        seen.windows(2).all(|w| w[0] < w[1]),
        "one step after another: {seen:?}"
    );
    assert_eq!(seen.last(), Some(&5), "to the row's last step: {seen:?}");
    assert!(seen.len() >= 4, "the steps on the way: {seen:?}");
}

#[test]
fn a_job_starting_asks_for_no_frame_beyond_its_own() {
    // egui repaints (twice) for a button it did not draw the frame before; where the
    // renderer draws on the CPU a frame costs the workers a third of a second of a core.
    // With the figures of a step on screen and without.
    for faces in [Some(1200), None] {
        let ctx = egui::Context::default();
        let idle = || TopBar {
            session: Some(("session.zip", 3)),
            faces,
            share: Some(false),
            has_summary: true,
            ..Default::default()
        };
        let busy = || TopBar {
            job: Some(Job {
                phase: "reading",
                progress: 0.1,
                elapsed: 0.5,
            }),
            faces: None,
            ..idle()
        };
        let frame = |job: bool| {
            let out = ctx.run_ui(egui::RawInput::default(), |ui| {
                let t = if job { busy() } else { idle() };
                top_bar(ui, t, &mut Sent::default());
            });
            out.viewport_output[&egui::ViewportId::ROOT].repaint_delay
        };
        for _ in 0..3 {
            frame(false);
        }
        let quiet = std::time::Duration::from_secs(3600);
        assert!(frame(false) > quiet, "an idle frame asked for another");
        let delay = frame(true);
        assert!(
            delay > quiet,
            "faces {faces:?}: the job's first frame asked for another in {delay:?}"
        );
    }
}
