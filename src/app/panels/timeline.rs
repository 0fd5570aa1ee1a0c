//! The timeline: controls, the rows of the levels offered (painting, hit-testing,
//! scrolling), the strip of recorded snapshots, keys and playback.

use super::style::{rgb, ACCENT};
use super::Sent;
use crate::app::command::AppCommand;
use crate::app::describe;
use crate::app::layout;
use crate::app::state::{Command, ViewState};
use crate::app::theme;
use crate::flow::Levels;
use egui::{Color32, Pos2, Rect, Sense, Stroke, StrokeKind, Vec2};

/// What the timeline shows.
pub enum Timeline<'a> {
    /// No session on screen; `busy`: one is being opened.
    Empty {
        /// A session is being opened.
        busy: bool,
    },
    /// A session, its summary not there yet.
    Summarizing,
    /// A summary.
    Summary(Rows<'a>),
}

/// A summary's rows and how to draw them.
pub struct Rows<'a> {
    /// The levels of detail.
    pub levels: &'a Levels,
    /// Rows offered, the selection, playback (`mut` only for its cache of each row's
    /// steps: the panel sends commands, it does not change the selection).
    pub view: &'a mut ViewState,
    /// Smallest control size (px).
    pub target: f32,
    /// The page has room for the side panel (false: a phone).
    pub side_panel: bool,
    /// Embedded in another page (compact: no speed, no caption).
    pub embed: bool,
    /// The selected step is shown against the first snapshot.
    pub from_initial: bool,
    /// A label per original delta (its tool), for the steps' tooltips.
    pub labels: &'a [String],
    /// The area each original delta adds (session units²), for the steps' tooltips.
    pub areas: &'a [f64],
    /// The level's quality measure against uniform runs (docs/QUALITY.md).
    pub quality: Option<crate::flow::quality::Quality>,
    /// The uniform cut compared with the level on screen, when "Compare" is on.
    pub uniform: Option<UniformRow<'a>>,
}

/// The uniform cut's row under the strip of snapshots (recorded order, as the strip).
#[derive(Clone, Copy, Debug)]
pub struct UniformRow<'a> {
    /// Where each run starts, then the end (`flow::uniform::uniform_edges`).
    pub edges: &'a [u32],
    /// The run beside the selected step (none beside the initial mesh).
    pub run: Option<usize>,
}

/// What the timeline remembers between frames.
#[derive(Clone, Copy, Debug)]
pub struct Memory {
    /// The selected row and the rows' height when last drawn (scrolls to the selection
    /// when either changes).
    last_row: (usize, i32),
}

impl Default for Memory {
    fn default() -> Memory {
        Memory {
            last_row: (usize::MAX, 0),
        }
    }
}

/// Where the timeline was drawn.
#[derive(Clone, Debug, Default)]
pub struct Drawn {
    /// The whole timeline.
    pub rect: Option<Rect>,
    /// Each row in sight: its level and rectangle.
    pub rows: Vec<(usize, Rect)>,
    /// The selected step's coverage band through the rows in sight.
    pub coverage: Option<Rect>,
    /// The uniform cut's row, when shown.
    pub uniform: Option<Rect>,
}

/// Draws the timeline; clicks, keys and playback are sent as [`AppCommand::View`].
pub fn timeline(
    ui: &mut egui::Ui,
    what: Timeline<'_>,
    memory: &mut Memory,
    out: &mut Sent,
) -> Drawn {
    // Fill the panel, so that it keeps its size (a panel takes its content's).
    ui.set_min_height(ui.max_rect().height());
    let s = match what {
        Timeline::Empty { busy } => {
            ui.label(if busy {
                "Opening the session…"
            } else {
                "No session yet: drop a zip of snapshots on the page, or use Open…"
            });
            return Drawn::default();
        }
        Timeline::Summarizing => {
            ui.label("Summarizing…");
            return Drawn::default();
        }
        Timeline::Summary(rows) => rows,
    };
    let mut cmds: Vec<Command> = Vec::new();
    controls(ui, &s, &mut cmds, out);
    let n = s.levels.num_levels();
    let sel_node = s.view.selected(s.levels);
    let sel = s.levels.node(sel_node);
    let width = ui.available_width();
    let strip_h = 18.0;
    let label_w = 36.0;
    let mut rows_out = Vec::new();
    let rows = s.view.rows.clone();
    let selected_row = s.view.row;
    let caption = !s.embed;
    let caption_h = if caption {
        ui.text_style_height(&egui::TextStyle::Small) + 4.0
    } else {
        0.0
    };
    // Room for the strip of snapshots (and the uniform cut's row, when comparing).
    let strips = if s.uniform.is_some() { 2.0 } else { 1.0 };
    let max_h = (ui.available_height() - strips * (strip_h + caption_h) - 8.0).max(40.0);
    let total_rect = ui.available_rect_before_wrap();
    // Scroll to the selection when it moved to another row or the rows' room changed.
    let now = (s.view.row, max_h.round() as i32);
    let scroll_to_sel = now != memory.last_row;
    memory.last_row = now;
    // Rows 1 px apart.
    let spacing = 1.0;
    let rl = layout::rows_layout(rows.len(), max_h, spacing, selected_row, scroll_to_sel);
    let row_h = rl.row_h;
    // Row numbers at least 12 px tall: on thin rows, every few rows.
    let label_every = ((theme::MIN_TEXT_PX + 1.0) / (row_h + spacing))
        .ceil()
        .max(1.0) as usize;
    let mut area = egui::ScrollArea::vertical()
        .max_height(max_h)
        .auto_shrink([false, true]);
    if let Some(off) = rl.scroll_to {
        area = area.vertical_scroll_offset(off);
    }
    let item_spacing = ui.spacing().item_spacing.y;
    ui.spacing_mut().item_spacing.y = spacing;
    area.show_rows(ui, row_h, rows.len(), |ui, range| {
        for r in range {
            // With a mouse (the side-panel layout), a drag along a row scrubs through its
            // steps; on a phone a drag scrolls the rows instead.
            let sense = if s.side_panel {
                Sense::click_and_drag()
            } else {
                Sense::click()
            };
            let (full, resp) = ui.allocate_exact_size(Vec2::new(width, row_h), sense);
            let rect = Rect::from_min_max(Pos2::new(full.left() + label_w, full.top()), full.max);
            if r % label_every == 0 {
                ui.painter().text(
                    Pos2::new(full.left() + label_w - 4.0, full.center().y),
                    egui::Align2::RIGHT_CENTER,
                    rows[r].to_string(),
                    egui::FontId::monospace(theme::MIN_TEXT_PX),
                    rgb(theme::WEAK_TEXT),
                );
            }
            rows_out.push((rows[r], rect));
            let p = ui.painter_at(rect);
            let is_sel_row = r == selected_row;
            // The row's steps cover it but for a pixel above and below: only that
            // edge is filled (each fill costs where the browser draws on the CPU).
            let edge = Color32::from_gray(if is_sel_row { 60 } else { 38 });
            for y in [
                rect.top()..=rect.top() + 1.0,
                rect.bottom() - 1.0..=rect.bottom(),
            ] {
                p.rect_filled(Rect::from_x_y_ranges(rect.x_range(), y), 0.0, edge);
            }
            let nodes = s.view.row_nodes(s.levels, r).to_vec();
            let x_of = |pos: u32| rect.left() + pos as f32 / n as f32 * rect.width();
            for (k, &t) in nodes.iter().enumerate() {
                let node = s.levels.node(t);
                let nr = Rect::from_min_max(
                    Pos2::new(x_of(node.lo), rect.top() + 1.0),
                    Pos2::new(x_of(node.hi), rect.bottom() - 1.0),
                );
                let inside = node.lo >= sel.lo && node.hi <= sel.hi;
                // Steps the spatial filter leaves out are darkened.
                let dim = !s.view.passes(s.levels, t);
                let color = if is_sel_row && k == s.view.step {
                    ACCENT
                } else if inside {
                    Color32::from_rgb(150, 120, 40)
                } else {
                    Color32::from_gray(90)
                };
                let color = if dim {
                    color.gamma_multiply(0.35)
                } else {
                    color
                };
                p.rect_filled(nr, 0.0, color);
                if nr.width() >= 3.0 {
                    p.line_segment(
                        [nr.left_top(), nr.left_bottom()],
                        Stroke::new(1.0, Color32::from_gray(20)),
                    );
                }
            }
            let runs: Vec<(u32, u32)> = nodes
                .iter()
                .map(|&t| {
                    let nd = s.levels.node(t);
                    (nd.lo, nd.hi)
                })
                .collect();
            let step_under = |pos: Pos2| {
                let at = layout::position_at((pos.x - rect.left()) / rect.width(), n);
                layout::step_at(&runs, at)
            };
            if let Some(pos) = resp
                .clicked()
                .then(|| resp.interact_pointer_pos())
                .flatten()
            {
                if let Some(step) = step_under(pos) {
                    cmds.push(Command::Select { row: r, step });
                }
            }
            if resp.dragged() {
                let at = ui.input(|i| i.pointer.latest_pos());
                let step = at.map(|p| Pos2::new(p.x.clamp(rect.left(), rect.right() - 0.5), p.y));
                if let Some(step) = step.and_then(step_under) {
                    if !(r == selected_row && step == s.view.step) {
                        cmds.push(Command::Select { row: r, step });
                    }
                }
            }
            // The step under the pointer, in words.
            if let Some(step) = resp.hover_pos().and_then(step_under) {
                let caption = describe::step_caption(s.levels, nodes[step], s.labels);
                let area = describe::added_area(s.levels.deltas(nodes[step]), s.areas);
                resp.on_hover_text_at_pointer(format!(
                    "Level {} · step {} of {}\n{caption}\n{area}",
                    rows[r],
                    step + 1,
                    nodes.len()
                ));
            }
        }
    });
    ui.spacing_mut().item_spacing.y = item_spacing;
    let coverage = coverage_bar(ui, &rows_out, sel.lo, sel.hi, n);
    strip(ui, s.levels, sel_node, caption, label_w, width, strip_h);
    let uniform = s
        .uniform
        .map(|u| uniform_row(ui, u, n, s.view.row, label_w, width, strip_h, &mut cmds));
    keys(ui, &mut cmds);
    if s.view.playing {
        cmds.push(Command::Tick(ui.input(|i| i.stable_dt) as f64));
        ui.ctx().request_repaint();
    }
    for c in cmds {
        out.send(AppCommand::View(c));
    }
    Drawn {
        rect: Some(total_rect),
        rows: rows_out,
        coverage,
        uniform,
    }
}

/// Play, the step and level buttons, the speed and the selection's label.
fn controls(ui: &mut egui::Ui, s: &Rows<'_>, cmds: &mut Vec<Command>, out: &mut Sent) {
    ui.horizontal_wrapped(|ui| {
        let min = Vec2::splat(s.target);
        let play = ui
            .add(egui::Button::new(if s.view.playing { "Pause" } else { "Play" }).min_size(min))
            .on_hover_text("Play the steps of this level (space)");
        out.control("playButton", play.rect);
        if play.clicked() {
            cmds.push(Command::TogglePlay);
        }
        for (name, text, tip, cmd) in [
            ("firstStep", "|◀", "First step (Home)", Command::Home),
            ("prevStep", "◀", "Previous step (←)", Command::StepBy(-1)),
            ("nextStep", "▶", "Next step (→)", Command::StepBy(1)),
            ("lastStep", "▶|", "Last step (End)", Command::End),
            (
                "coarser",
                "▲",
                "Fewer steps: coarser level (↑)",
                Command::LevelBy(-1),
            ),
            (
                "finer",
                "▼",
                "More steps: finer level (↓)",
                Command::LevelBy(1),
            ),
        ] {
            let r = ui
                .add(egui::Button::new(text).min_size(min))
                .on_hover_text(tip);
            out.control(name, r.rect);
            if r.clicked() {
                cmds.push(cmd);
            }
        }
        if !s.side_panel {
            // On a phone the speed goes on a line of its own.
            ui.end_row();
            ui.spacing_mut().slider_width = 140.0;
        }
        let mut speed = s.view.speed;
        if !s.embed
            && ui
                .add(
                    egui::Slider::new(&mut speed, 0.5..=30.0)
                        .logarithmic(true)
                        .text("steps/s"),
                )
                .changed()
        {
            cmds.push(Command::SetSpeed(speed));
        }
        let k = s.view.rows[s.view.row];
        let mut label = format!("Level {k} · step {} of {k}", s.view.step + 1);
        if s.from_initial {
            label.push_str(" · from the first snapshot");
        }
        ui.label(label);
        if let (Some(q), false) = (s.quality, s.embed) {
            if let [Some(d), spread, area] = q.ratios() {
                let r = |x: Option<f64>| x.map_or("–".to_string(), |x| format!("{x:.2}×"));
                ui.label(format!("· {d:.2}× as dispersed as even cuts"))
                    .on_hover_text(format!(
                        "How local this level's {k} steps of edits are against the recording cut \
                         into {k} equal runs (lower is more local; docs/QUALITY.md):\n\
                         dispersion {:.4} vs {:.4} ({d:.2}×)\nspread {:.4} vs {:.4} ({})\n\
                         changed area {:.4} vs {:.4} ({})",
                        q.summary.dispersion,
                        q.uniform.dispersion,
                        q.summary.spread,
                        q.uniform.spread,
                        r(spread),
                        q.summary.area,
                        q.uniform.area,
                        r(area),
                        k = q.k,
                    ));
            }
        }
        if s.side_panel {
            ui.small("←/→ step · ↑/↓ level · space play");
        }
    });
}

/// The selected step's run of the finest order as a band through every row in sight
/// (paper Fig. 4): where the step's moment lies at each level.
fn coverage_bar(ui: &egui::Ui, rows: &[(usize, Rect)], lo: u32, hi: u32, n: usize) -> Option<Rect> {
    let all = rows.iter().map(|r| r.1).reduce(|a, b| a.union(b))?;
    let all = all.intersect(ui.clip_rect());
    let x = |pos: u32| all.left() + pos as f32 / n.max(1) as f32 * all.width();
    let band = Rect::from_x_y_ranges(x(lo)..=x(hi).max(x(lo) + 2.0), all.y_range());
    let p = ui.painter().with_clip_rect(all);
    p.rect_filled(band, 0.0, ACCENT.gamma_multiply(0.16));
    for edge in [band.left(), band.right()] {
        p.vline(
            edge,
            all.y_range(),
            Stroke::new(1.5, ACCENT.gamma_multiply(0.8)),
        );
    }
    Some(band)
}

/// The snapshots in recorded order that the selected step covers.
fn strip(
    ui: &mut egui::Ui,
    levels: &Levels,
    sel_node: u32,
    caption: bool,
    label_w: f32,
    width: f32,
    strip_h: f32,
) {
    let n = levels.num_levels();
    let strip_tip = "Snapshots in recorded order held by the selected step (gold)";
    if caption {
        ui.horizontal(|ui| {
            ui.add_space(label_w);
            ui.small(strip_tip);
        });
    }
    let (strip_full, strip_resp) =
        ui.allocate_exact_size(Vec2::new(width, strip_h), Sense::hover());
    strip_resp.on_hover_text(strip_tip);
    let strip = Rect::from_min_max(
        Pos2::new(strip_full.left() + label_w, strip_full.top()),
        strip_full.max,
    );
    let p = ui.painter_at(strip);
    p.rect_filled(strip, 0.0, Color32::from_gray(25));
    let covered: std::collections::HashSet<u32> = levels.deltas(sel_node).iter().copied().collect();
    for d in 0..n as u32 {
        let x0 = strip.left() + d as f32 / n as f32 * strip.width();
        let x1 = strip.left() + (d + 1) as f32 / n as f32 * strip.width();
        let r = Rect::from_min_max(
            Pos2::new(x0, strip.top() + 3.0),
            Pos2::new(x1.max(x0 + 1.0), strip.bottom() - 3.0),
        );
        let c = if covered.contains(&d) {
            ACCENT
        } else {
            Color32::from_gray(70)
        };
        p.rect_filled(r, 0.0, c);
    }
    p.rect_stroke(
        strip,
        0.0,
        Stroke::new(1.0, Color32::from_gray(80)),
        StrokeKind::Inside,
    );
}

/// The uniform cut under the strip: its runs in recorded order, the one beside the
/// selected step in gold; a click on a run selects the step beside it.
#[allow(clippy::too_many_arguments)]
fn uniform_row(
    ui: &mut egui::Ui,
    u: UniformRow<'_>,
    n: usize,
    row: usize,
    label_w: f32,
    width: f32,
    h: f32,
    cmds: &mut Vec<Command>,
) -> Rect {
    let runs = u.edges.len().saturating_sub(1);
    ui.horizontal(|ui| {
        ui.add_space(label_w);
        ui.small(format!(
            "The edits cut into {runs} equal runs, compared on the right (the run beside the \
             selected step in gold)"
        ));
    });
    let (full, resp) = ui.allocate_exact_size(Vec2::new(width, h), Sense::click());
    let rect = Rect::from_min_max(Pos2::new(full.left() + label_w, full.top()), full.max);
    let p = ui.painter_at(rect);
    p.rect_filled(rect, 0.0, Color32::from_gray(25));
    let x = |d: u32| rect.left() + d as f32 / n.max(1) as f32 * rect.width();
    // Run j covers [edges[j], edges[j + 1]) of the recorded order.
    let span = |j: usize| (u.edges[j], u.edges[j + 1]);
    for j in 0..runs {
        let (a, b) = span(j);
        let r = Rect::from_min_max(
            Pos2::new(x(a), rect.top() + 3.0),
            Pos2::new(x(b).max(x(a) + 1.0), rect.bottom() - 3.0),
        );
        let c = if Some(j) == u.run {
            ACCENT
        } else if j % 2 == 0 {
            Color32::from_gray(95)
        } else {
            Color32::from_gray(70)
        };
        p.rect_filled(r, 0.0, c);
    }
    let run_at = |pos: Pos2| {
        let at = layout::position_at((pos.x - rect.left()) / rect.width(), n);
        (0..runs).find(|&j| {
            let (a, b) = span(j);
            at >= a && at < b
        })
    };
    if let Some(j) = resp
        .clicked()
        .then(|| resp.interact_pointer_pos())
        .flatten()
        .and_then(run_at)
    {
        // Step 0 of both is the initial mesh; run j is step j + 1.
        cmds.push(Command::Select { row, step: j + 1 });
    }
    if let Some(j) = resp.hover_pos().and_then(run_at) {
        let (a, b) = span(j);
        resp.on_hover_text_at_pointer(format!(
            "Uniform interval {} of {runs}: snapshots {}–{} of the recording (compared with \
             step {} of the summary)",
            j + 1,
            a + 1,
            b,
            j + 2
        ));
    }
    rect
}

/// The timeline's keys, unless a text field has focus.
fn keys(ui: &mut egui::Ui, cmds: &mut Vec<Command>) {
    if ui.ctx().memory(|m| m.focused().is_some()) {
        return;
    }
    ui.input(|i| {
        for (key, cmd) in [
            (egui::Key::ArrowLeft, Command::StepBy(-1)),
            (egui::Key::ArrowRight, Command::StepBy(1)),
            (egui::Key::ArrowUp, Command::LevelBy(-1)),
            (egui::Key::ArrowDown, Command::LevelBy(1)),
            (egui::Key::Space, Command::TogglePlay),
            (egui::Key::Home, Command::Home),
            (egui::Key::End, Command::End),
        ] {
            if i.key_pressed(key) {
                cmds.push(cmd);
            }
        }
    });
}
