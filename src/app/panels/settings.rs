//! The settings panel: the cost weights in plain words, display options, exports.

use super::style::rgb;
use super::Sent;
use crate::app::command::{AppCommand, Display, Highlight, Rescale, MAX_WARP_MS, MIN_WARP_MS};
use crate::app::state::Command;
use crate::app::theme;
use crate::app::weights::{self, WeightFields};

/// What the settings show.
#[derive(Clone, Copy, Debug)]
pub struct Settings<'a> {
    /// A summary is on screen.
    pub has_summary: bool,
    /// A job is running (no re-summarize until it ends).
    pub busy: bool,
    /// "Fewer rows": only the default levels are offered.
    pub simplify: bool,
    /// The display options.
    pub display: Display,
    /// Snapshots whose sidecar holds the artist's view.
    pub artist_views: usize,
    /// The cost's spatial term the summaries are made with.
    pub cost: crate::flow::CostKind,
    /// The renderer in use ("webgpu", "webgl").
    pub renderer: &'a str,
    /// The spatial filter.
    pub filter: FilterSettings,
}

/// The spatial filter as the settings show it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilterSettings {
    /// The radius of the next region, normalized (the model's size is 1).
    pub radius: f64,
    /// The session's size in its own units (to show the radius in them).
    pub extent: f64,
    /// Regions picked.
    pub regions: usize,
}

/// Draws the settings. The weight fields are the panel's own (text being typed); a
/// committed weight sends [`AppCommand::WeightsChanged`].
pub fn settings(ui: &mut egui::Ui, s: Settings<'_>, fields: &mut WeightFields, out: &mut Sent) {
    ui.heading("Settings");
    ui.label(weights::HEADING)
        .on_hover_text(weights::HEADING_TOOLTIP);
    for k in 0..4 {
        let info = weights::WEIGHTS[k];
        ui.horizontal(|ui| {
            let field = ui
                .add_enabled(
                    s.has_summary,
                    egui::TextEdit::singleline(&mut fields.text[k]).desired_width(44.0),
                )
                .on_hover_text(info.tooltip);
            if k == 1 {
                out.control("weightField1", field.rect);
            }
            ui.add(egui::Label::new(info.label).wrap())
                .on_hover_text(info.tooltip);
            // Committed on Enter or when the field loses focus; never while typing
            // or dragging across it.
            if field.lost_focus() && fields.commit(k).is_some() {
                out.send(AppCommand::WeightsChanged);
            }
        });
        if let Some(e) = &fields.errors[k] {
            ui.colored_label(rgb(theme::ERROR_TEXT), e);
        }
    }
    ui.horizontal_wrapped(|ui| {
        use crate::flow::CostKind;
        ui.label("Close in space:")
            .on_hover_text("How the last weight measures how close two groups of edits are");
        for (c, label, tip) in [
            (
                CostKind::Paper,
                "nearest faces",
                "The paper's: the least distance between what the two change (touching groups \
                 are at 0, so coarse steps mix places)",
            ),
            (
                CostKind::Localized,
                "spread of the step",
                "How far apart the merged step's edits would be, against the whole session's: \
                 coarse steps stay on one part of the model (docs/COST.md)",
            ),
        ] {
            let mut cost = s.cost;
            let r = ui.radio_value(&mut cost, c, label).on_hover_text(tip);
            out.control(
                match c {
                    CostKind::Paper => "costPaper",
                    CostKind::Localized => "costLocalized",
                },
                r.rect,
            );
            if cost != s.cost {
                out.send(AppCommand::SetCost(cost));
            }
        }
    });
    ui.horizontal_wrapped(|ui| {
        if ui
            .add_enabled(s.has_summary && !s.busy, egui::Button::new("Re-summarize"))
            .on_hover_text("Summarize the session again with these weights")
            .clicked()
        {
            out.send(AppCommand::Resummarize);
        }
        if ui
            .add_enabled(s.has_summary, egui::Button::new("Default weights"))
            .on_hover_text("The paper's weights: 2, 1, 4, 14")
            .clicked()
            && fields.reset().is_some()
        {
            out.send(AppCommand::WeightsChanged);
        }
    });
    ui.separator();
    let mut simplify = s.simplify;
    if ui
        .add_enabled(
            s.has_summary,
            egui::Checkbox::new(&mut simplify, "Fewer rows"),
        )
        .on_hover_text(
            "Offer every level of 1–20 steps, the odd ones to 49, and every edit, half, \
             a quarter… of them; off: every level",
        )
        .changed()
    {
        out.send(AppCommand::View(Command::SetSimplify(simplify)));
    }
    let mut d = s.display;
    ui.horizontal_wrapped(|ui| {
        ui.label("Colours")
            .on_hover_text("How what the selected step changed is coloured");
        for h in Highlight::ALL {
            let r = ui
                .radio_value(&mut d.highlight, h, h.label())
                .on_hover_text(highlight_tip(h));
            out.control(highlight_control(h), r.rect);
        }
    });
    let compare = ui
        .checkbox(&mut d.compare, "Compare with uniform intervals")
        .on_hover_text(
            "Beside the summary, the same number of steps made by cutting the recording \
             into equal runs (the paper's Fig. 8): the summary's steps are more local",
        );
    out.control("compareBox", compare.rect);
    ui.checkbox(&mut d.mirror, "Mirror view")
        .on_hover_text("A second view beside the first: the back of the model, turning with it");
    let warp = ui
        .checkbox(&mut d.interpolate, "Play steps as a warp")
        .on_hover_text(
            "A step you select or play morphs from before to after: new faces rise from \
             the nearest point of the surface they replace, removed ones fade",
        );
    out.control("interpolateBox", warp.rect);
    let warp_ms = ui
        .add_enabled(
            d.interpolate,
            egui::Slider::new(&mut d.warp_ms, MIN_WARP_MS..=MAX_WARP_MS)
                .logarithmic(true)
                .suffix(" ms")
                .text("a warp"),
        )
        .on_hover_text("How long a step's warp takes (while playing, at most a step's time)");
    out.control("warpMs", warp_ms.rect);
    let artist = ui
        .add_enabled(
            s.artist_views > 0,
            egui::Checkbox::new(&mut d.artist_view, "The artist's view"),
        )
        .on_hover_text(if s.artist_views > 0 {
            "The camera looks at each step as the artist did (the view the recorder saved \
             with its last edit)"
        } else {
            "This session's sidecars hold no view: record with the Blender add-on to have one"
        });
    out.control("artistViewBox", artist.rect);
    ui.checkbox(&mut d.follow, "Follow the edit")
        .on_hover_text("Centre the camera on each step's edit as you step or play");
    ui.checkbox(&mut d.wireframe, "Wireframe")
        .on_hover_text("Draw every edge, the step's new faces' edges in gold");
    ui.checkbox(&mut d.strokes, "Brush strokes")
        .on_hover_text("Strokes recorded in the sidecars of the steps shown");
    let kept = ui
        .add_enabled(
            d.strokes,
            egui::Slider::new(&mut d.strokes_kept, 0..=100)
                .suffix(" %")
                .text("of the strokes"),
        )
        .on_hover_text(
            "Show only the strokes of the edits that change the mesh most (the paper's \
             annotation filter, by its Eq. 4): at the coarsest levels a few strokes say \
             more than hundreds",
        );
    out.control("strokesKept", kept.rect);
    ui.horizontal_wrapped(|ui| {
        ui.label("Colour strength")
            .on_hover_text("How far a face moved, relative to the largest move of…");
        for r in Rescale::ALL {
            ui.radio_value(&mut d.rescale, r, r.label())
                .on_hover_text(match r {
                    Rescale::Step => "…the selected step",
                    Rescale::Level => "…every step of the selected level",
                    Rescale::Session => "…any single edit of the session",
                });
        }
    });
    ui.horizontal(|ui| {
        ui.label("Shading");
        ui.radio_value(&mut d.matcap, false, "lit");
        ui.radio_value(&mut d.matcap, true, "matcap");
    });
    for c in s.display.changes_to(&d) {
        out.send(AppCommand::Set(c));
    }
    ui.separator();
    filter_ui(ui, &s, out);
    ui.separator();
    let export = ui
        .add_enabled(s.has_summary, egui::Button::new("Export summary.json"))
        .on_hover_text("The summary as data: merges, levels, the order of every level");
    out.button("exportButton", &export, AppCommand::ExportSummary);
    let addon = ui.button("Blender recorder add-on").on_hover_text(
        "Record your own sessions: install this zip in Blender \
         (Edit › Preferences › Add-ons › Install), then Start in the 3DFlow sidebar tab",
    );
    out.button("addonButton", &addon, AppCommand::SaveAddon);
    ui.separator();
    ui.small(format!("renderer: {}", s.renderer));
    ui.small("Files never leave this computer.");
}

/// What each colouring shows.
fn highlight_tip(h: Highlight) -> &'static str {
    match h {
        Highlight::Gold => "Grey to gold: the brighter, the farther the surface moved",
        Highlight::Gyw => "Grey, then yellow, then white as the surface moved farther",
        Highlight::Multi => "Blue for small moves through green and yellow to red for the largest",
        Highlight::Signed => "Blue where the surface moved outward, orange where it moved inward",
        Highlight::Matcap => "Clay where nothing moved, glossy gold blended in by how far it moved",
        Highlight::Off => "No colours: the model as it is",
    }
}

/// The name `layout()` gives each colouring's radio button.
fn highlight_control(h: Highlight) -> &'static str {
    match h {
        Highlight::Gold => "highlightGold",
        Highlight::Gyw => "highlightGyw",
        Highlight::Multi => "highlightMulti",
        Highlight::Signed => "highlightSigned",
        Highlight::Matcap => "highlightMatcap",
        Highlight::Off => "highlightOff",
    }
}

/// The spatial filter: its radius, and clearing it.
fn filter_ui(ui: &mut egui::Ui, s: &Settings<'_>, out: &mut Sent) {
    let f = s.filter;
    ui.label("Where: click the model to keep the steps that changed near that point")
        .on_hover_text(
            "Shift-click adds a region; a click beside the model clears. Steps that touch \
             no selected face are darkened and skipped by ←/→ and Play (the paper's spatial \
             filter)",
        );
    let mut raw = f.radius * f.extent;
    let lo = 0.005 * f.extent;
    let slider = ui.add_enabled(
        s.has_summary,
        egui::Slider::new(&mut raw, lo..=0.5 * f.extent)
            .logarithmic(true)
            .text("radius")
            .max_decimals(3),
    );
    let slider = slider.on_hover_text("The radius of the next region, in the session's units");
    out.control("filterRadius", slider.rect);
    if slider.changed() && f.extent > 0.0 {
        out.send(AppCommand::SetFilterRadius(raw / f.extent));
    }
    let clear = ui
        .add_enabled(f.regions > 0, egui::Button::new("Clear the filter"))
        .on_hover_text("Show every step again");
    out.button("clearFilterButton", &clear, AppCommand::ClearFilter);
}
