//! The page's look: text sizes, colours from [`theme`], control sizes, the legend.

use crate::app::theme;
use crate::render::step_mesh;
use egui::{Color32, Sense, Vec2};

/// Text sizes and colours: every text at least 12 px and at WCAG AA contrast (see
/// [`theme`]); controls at least `target` px tall.
pub fn apply_style(ctx: &egui::Context, target: f32) {
    let c = |rgb: theme::Rgb| Color32::from_rgb(rgb[0], rgb[1], rgb[2]);
    ctx.all_styles_mut(|style| {
        use egui::{FontFamily, FontId, TextStyle};
        let px = theme::MIN_TEXT_PX;
        style.text_styles = [
            (TextStyle::Small, FontId::new(px, FontFamily::Proportional)),
            (
                TextStyle::Body,
                FontId::new(px + 1.5, FontFamily::Proportional),
            ),
            (
                TextStyle::Button,
                FontId::new(px + 1.5, FontFamily::Proportional),
            ),
            (TextStyle::Monospace, FontId::new(px, FontFamily::Monospace)),
            (
                TextStyle::Heading,
                FontId::new(px + 6.0, FontFamily::Proportional),
            ),
        ]
        .into();
        // Panels leave their background to the canvas's clear colour (theme::VIEW_BG).
        style.visuals.panel_fill = Color32::TRANSPARENT;
        style.visuals.weak_text_color = Some(c(theme::WEAK_TEXT));
        style.visuals.widgets.noninteractive.fg_stroke.color = c(theme::TEXT);
        style.visuals.widgets.inactive.fg_stroke.color = c(theme::BUTTON_TEXT);
        style.visuals.widgets.inactive.weak_bg_fill = c(theme::BUTTON_BG);
        style.visuals.widgets.inactive.bg_fill = c(theme::BUTTON_BG);
        style.visuals.widgets.hovered.weak_bg_fill = c(theme::BUTTON_HOVER_BG);
        style.visuals.widgets.hovered.bg_fill = c(theme::BUTTON_HOVER_BG);
        style.spacing.interact_size.y = target;
        let pad_y = ((target - (px + 1.5)) / 2.0).max(2.0);
        style.spacing.button_padding = Vec2::new(if target > 30.0 { 10.0 } else { 6.0 }, pad_y);
        style.spacing.item_spacing = Vec2::new(if target > 30.0 { 10.0 } else { 8.0 }, 4.0);
    });
}

/// An egui colour from a theme colour.
pub fn rgb(c: theme::Rgb) -> Color32 {
    Color32::from_rgb(c[0], c[1], c[2])
}

/// The accent (the selection, notices).
pub const ACCENT: Color32 = Color32::from_rgb(theme::ACCENT[0], theme::ACCENT[1], theme::ACCENT[2]);

/// An egui colour from a linear RGBA colour of the step mesh.
pub fn color_of(c: [f32; 4]) -> Color32 {
    let b = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    Color32::from_rgb(b(c[0]), b(c[1]), b(c[2]))
}

/// What the colours mean, for the colouring `h`.
pub fn legend_ui(ui: &mut egui::Ui, h: step_mesh::Highlight) {
    use step_mesh::Highlight;
    ui.spacing_mut().interact_size.y = 16.0;
    ui.spacing_mut().item_spacing.y = 2.0;
    let swatch = |ui: &mut egui::Ui, c: [f32; 4], text: &str| {
        ui.horizontal(|ui| {
            let (r, _) = ui.allocate_exact_size(Vec2::splat(12.0), Sense::hover());
            ui.painter().rect_filled(r, 2.0, color_of(c));
            ui.label(text);
        });
    };
    ui.strong("What the colours mean");
    match h {
        Highlight::Off => {
            ui.label("Changes are not coloured (Settings › Colours)");
        }
        Highlight::Signed => {
            swatch(ui, step_mesh::OUTWARD, "Moved outward");
            swatch(ui, step_mesh::INWARD, "Moved inward");
        }
        Highlight::Matcap => {
            swatch(
                ui,
                step_mesh::GOLD,
                "Glossy gold: the more, the farther it moved",
            );
        }
        Highlight::Gold | Highlight::Gyw | Highlight::Multi => {
            // The ramp as a bar, little to much.
            ui.horizontal(|ui| {
                let (r, _) = ui.allocate_exact_size(Vec2::new(60.0, 12.0), Sense::hover());
                for k in 0..20 {
                    let t = k as f32 / 19.0;
                    let x0 = r.left() + r.width() * k as f32 / 20.0;
                    let seg = egui::Rect::from_min_max(
                        egui::pos2(x0, r.top()),
                        egui::pos2(x0 + r.width() / 20.0 + 0.5, r.bottom()),
                    );
                    ui.painter()
                        .rect_filled(seg, 0.0, color_of(h.moved(t, true)));
                }
                ui.label("Moved: little … far");
            });
        }
    }
    swatch(ui, step_mesh::OUTLINE, "Outline of the faces the step made");
    swatch(ui, step_mesh::ADDED, "Added where nothing was removed");
    swatch(
        ui,
        step_mesh::DELETED,
        "Removed (Before; outlined in After)",
    );
    ui.label("Brush strokes (faint where the surface hides them):");
    for (brush, text) in [
        ("draw", "draw, clay, inflate, layer"),
        ("smooth", "smooth"),
        ("crease", "crease, pinch"),
        ("grab", "grab, snake hook, thumb"),
        ("other", "other brushes"),
    ] {
        swatch(ui, step_mesh::brush_color(brush), text);
    }
}
