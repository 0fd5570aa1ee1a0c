//! The 3D view as a panel: camera input (drag to orbit, right/middle or shift drag to pan,
//! pinch, and the wheel once the page was clicked into), a click to pick a region for the
//! spatial filter (shift-click adds one), the overlay buttons, the legend,
//! and the hints of an empty page and of embed mode. [`view_input`] takes the view's
//! rectangle and sends camera moves; the caller runs them and paints the picture (the
//! page's wgpu callback) into that rectangle, then [`view_overlay`] draws over it.

use super::style::{legend_ui, rgb};
use super::Sent;
use crate::app::command::{AppCommand, CameraMove, Display, Setting, Show};
use crate::app::theme;
use egui::{Rect, Sense, Vec2};

/// What the 3D view shows around the picture.
#[derive(Clone, Debug)]
pub struct View3d<'a> {
    /// A summary is on screen (the buttons that need one are enabled).
    pub has_summary: bool,
    /// No session at all: say what to drop.
    pub empty: bool,
    /// Display options (before/after, the legend).
    pub display: Display,
    /// The page is fullscreen.
    pub fullscreen: bool,
    /// Embed mode: the address of the full page, for its link.
    pub embed: Option<&'a str>,
    /// The wheel zooms (the visitor clicked into the page, so it does not steal the
    /// host page's scrolling).
    pub engaged: bool,
    /// The selected step in words (its snapshots and tools), shown in a corner.
    pub caption: Option<&'a str>,
    /// A GIF is captured from the view: the picture and the caption only (no buttons,
    /// legend or hints in its frames).
    pub capturing: bool,
}

/// What the 3D view did this frame, besides the commands it sent.
#[derive(Clone, Copy, Debug)]
pub struct ViewDrawn {
    /// Where the picture goes.
    pub rect: Rect,
    /// The visitor pressed or started a drag on the view (this engages the wheel).
    pub pressed: bool,
}

/// Takes the rest of `ui` for the view (its background is the page's clear colour,
/// `theme::VIEW_BG`) and sends the camera moves
/// the pointer, touch and wheel made.
pub fn view_input(ui: &mut egui::Ui, v: &View3d, sent: &mut Sent) -> ViewDrawn {
    let (rect, resp) = ui.allocate_exact_size(ui.available_size(), Sense::click_and_drag());
    let pressed = resp.clicked() || resp.drag_started();
    // A click (or tap) on the mesh picks a region for the spatial filter; in an embed the
    // first click only engages the view.
    if resp.clicked() && v.has_summary && (v.engaged || v.embed.is_none()) {
        if let Some(p) = resp.interact_pointer_pos() {
            let add = ui.input(|i| i.modifiers.shift);
            sent.send(AppCommand::Pick {
                x: p.x,
                y: p.y,
                add,
            });
        }
    }
    let (multi, scroll, shift) =
        ui.input(|i| (i.multi_touch(), i.smooth_scroll_delta, i.modifiers.shift));
    let h = rect.height().max(1.0);
    if let Some(t) = multi {
        sent.send(AppCommand::Camera(CameraMove::Zoom(
            1.0 / t.zoom_delta.max(1e-3),
        )));
        let d = t.translation_delta;
        if d != Vec2::ZERO {
            sent.send(AppCommand::Camera(CameraMove::Pan(d.x / h, d.y / h)));
        }
    } else if resp.dragged_by(egui::PointerButton::Primary) && !shift {
        let d = resp.drag_delta();
        if d != Vec2::ZERO {
            sent.send(AppCommand::Camera(CameraMove::Orbit(
                d.x * 0.01,
                d.y * 0.01,
            )));
        }
    } else if resp.dragged_by(egui::PointerButton::Secondary)
        || resp.dragged_by(egui::PointerButton::Middle)
        || (resp.dragged() && shift)
    {
        let d = resp.drag_delta();
        if d != Vec2::ZERO {
            sent.send(AppCommand::Camera(CameraMove::Pan(d.x / h, d.y / h)));
        }
    }
    if resp.hovered() && (v.engaged || pressed) && scroll.y != 0.0 {
        sent.send(AppCommand::Camera(CameraMove::Zoom(
            (-scroll.y * 0.002).exp(),
        )));
    }
    ViewDrawn { rect, pressed }
}

/// Draws over the picture: the buttons, the legend, the embed link and hints.
pub fn view_overlay(ui: &mut egui::Ui, rect: Rect, v: &View3d, sent: &mut Sent) {
    if !v.capturing {
        buttons(ui, rect, v, sent);
    }
    if v.display.legend && !v.capturing {
        egui::Area::new(egui::Id::unique("legend"))
            .fixed_pos(rect.left_bottom() + Vec2::new(8.0, -8.0))
            .pivot(egui::Align2::LEFT_BOTTOM)
            .interactable(false)
            .show(ui.ctx(), |ui| {
                egui::Frame::popup(ui.style()).show(ui, |ui| legend_ui(ui, v.display.highlight));
            });
    }
    if let Some(url) = v.embed.filter(|_| !v.capturing) {
        let link = egui::Area::new(egui::Id::unique("embed-title"))
            .fixed_pos(rect.right_top() + Vec2::new(-8.0, 8.0))
            .pivot(egui::Align2::RIGHT_TOP)
            .show(ui.ctx(), |ui| {
                egui::Frame::popup(ui.style()).show(ui, |ui| {
                    ui.add(
                        egui::Hyperlink::from_label_and_url("3DFlow ↗", url).open_in_new_tab(true),
                    )
                    .on_hover_text("Open this summary on its own page, with the settings");
                });
            });
        sent.control("fullPageLink", link.response.rect);
        if !v.engaged && v.has_summary {
            ui.painter().text(
                rect.center_bottom() - Vec2::new(0.0, 14.0),
                egui::Align2::CENTER_BOTTOM,
                "Click to interact: drag to orbit, wheel to zoom",
                egui::FontId::proportional(14.0),
                rgb(theme::TEXT),
            );
        }
    }
    if let Some(c) = v.caption {
        // Placed by its own size, laid out here: an area placed by a corner (a pivot)
        // goes by the size it had the frame before, and a new step's caption shows in the
        // frame its step does.
        let frame = egui::Frame::popup(ui.style());
        let wrap = (rect.width() * 0.45).max(160.0);
        let font = egui::TextStyle::Body.resolve(ui.style());
        let galley = (ui.painter()).layout(c.to_owned(), font, ui.visuals().text_color(), wrap);
        let size = galley.size() + frame.total_margin().sum();
        let area = egui::Area::new(egui::Id::unique("step-caption"))
            .fixed_pos(rect.right_bottom() + Vec2::new(-8.0, -8.0) - size)
            // Kept on screen by its own place: egui would keep it there by the size it
            // had the frame before.
            .constrain(false)
            .interactable(false)
            .show(ui.ctx(), |ui| {
                frame.show(ui, |ui| {
                    ui.set_max_width(wrap);
                    ui.label(c);
                });
            });
        sent.control("stepCaption", area.response.rect);
    }
    if v.empty {
        ui.painter().text(
            rect.center(),
            egui::Align2::CENTER_CENTER,
            "Drop a zip of snapshots (or several snapshot files) here",
            egui::FontId::proportional(18.0),
            rgb(theme::TEXT),
        );
    }
}

/// The buttons over the view, wrapping on narrow views.
fn buttons(ui: &mut egui::Ui, rect: Rect, v: &View3d, sent: &mut Sent) {
    let has = v.has_summary;
    let mut row = ui.new_child(
        egui::UiBuilder::new()
            .max_rect(rect.shrink(8.0))
            .layout(egui::Layout::left_to_right(egui::Align::Min).with_main_wrap(true)),
    );
    // A button that needs a session: named for `layout()`, sending `cmd` on a click.
    let session_button = |row: &mut egui::Ui, sent: &mut Sent, label, tip, name, cmd| {
        let b = row
            .add_enabled(has, egui::Button::new(label))
            .on_hover_text(tip);
        sent.button(name, &b, cmd);
    };
    session_button(
        &mut row,
        sent,
        "Frame",
        "Fit the model to the view",
        "frameButton",
        AppCommand::Frame,
    );
    session_button(
        &mut row,
        sent,
        "Centre on edit",
        "Fly to what the selected step changed (C)",
        "centreButton",
        AppCommand::CentreOnEdit,
    );
    if has
        && ui.ctx().memory(|m| m.focused().is_none())
        && ui.input(|i| i.key_pressed(egui::Key::C) && !i.modifiers.any())
    {
        sent.send(AppCommand::CentreOnEdit);
    }
    session_button(
        &mut row,
        sent,
        "Reset",
        "Back to the first direction of view, keeping the zoom",
        "resetButton",
        AppCommand::ResetCamera,
    );
    row.add_enabled_ui(has, |ui| {
        let mut show = v.display.show;
        for s in Show::ALL {
            let b = ui
                .selectable_value(&mut show, s, s.label())
                .on_hover_text(s.tip());
            let name = match s {
                Show::Before => "beforeButton",
                Show::Change => "changeButton",
                Show::After => "afterButton",
            };
            sent.control(name, b.rect);
        }
        if show != v.display.show {
            sent.send(AppCommand::Set(Setting::Show(show)));
        }
    });
    let fs = row
        .button(if v.fullscreen {
            "Exit fullscreen"
        } else {
            "Fullscreen"
        })
        .on_hover_text("Show only the 3D view, on the whole screen (Esc leaves)");
    sent.button("fullscreenButton", &fs, AppCommand::ToggleFullscreen);
    session_button(
        &mut row,
        sent,
        "Screenshot",
        "Save the 3D view as a PNG",
        "screenshotButton",
        AppCommand::Screenshot,
    );
    let mut legend_open = v.display.legend;
    let legend = row
        .toggle_value(&mut legend_open, "Legend")
        .on_hover_text("What the colours mean");
    sent.control("legendButton", legend.rect);
    if legend.changed() {
        sent.send(AppCommand::Set(Setting::Legend(legend_open)));
    }
}
