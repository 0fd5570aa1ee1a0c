//! The 3D view: camera input, the wgpu paint callback, the overlay buttons, legend,
//! embed hints, screenshot and fullscreen.

use super::*;

impl ThreeFlowApp {
    pub(super) fn view_ui(&mut self, ui: &mut egui::Ui, sent: &mut Sent) {
        let (rect, resp) = ui.allocate_exact_size(ui.available_size(), Sense::click_and_drag());
        self.view_rect = Some(rect);
        self.view_aspect = rect.width() / rect.height().max(1.0);
        if resp.clicked() || resp.drag_started() {
            ENGAGED.store(true, Ordering::Relaxed);
        }
        let (multi, scroll, shift) =
            ui.input(|i| (i.multi_touch(), i.smooth_scroll_delta, i.modifiers.shift));
        if let Some(t) = multi {
            self.camera.zoom(1.0 / t.zoom_delta.max(1e-3));
            self.camera.pan(
                t.translation_delta.x / rect.height(),
                t.translation_delta.y / rect.height(),
            );
        } else if resp.dragged_by(egui::PointerButton::Primary) && !shift {
            let d = resp.drag_delta();
            self.camera.orbit(d.x * 0.01, d.y * 0.01);
        } else if resp.dragged_by(egui::PointerButton::Secondary)
            || resp.dragged_by(egui::PointerButton::Middle)
            || (resp.dragged() && shift)
        {
            let d = resp.drag_delta();
            self.camera.pan(d.x / rect.height(), d.y / rect.height());
        }
        if resp.hovered() && ENGAGED.load(Ordering::Relaxed) && scroll.y != 0.0 {
            self.camera.zoom((-scroll.y * 0.002).exp());
        }
        let uniforms = MeshUniforms {
            clip_from_world: self
                .camera
                .clip_from_world(self.view_aspect)
                .to_cols_array_2d(),
            view_from_world: self.camera.view_from_world().to_cols_array_2d(),
            params: [if self.display.matcap { 1.0 } else { 0.0 }, 0.0, 0.0, 0.0],
        };
        ui.painter().rect_filled(rect, 0.0, rgb(theme::VIEW_BG));
        ui.painter().add(egui_wgpu::Callback::new_paint_callback(
            rect,
            MeshCallback {
                uniforms,
                pending: self.pending.clone(),
            },
        ));
        let has = self.has_summary();
        // Overlay buttons, wrapping on narrow views.
        let mut child = ui.new_child(
            egui::UiBuilder::new()
                .max_rect(rect.shrink(8.0))
                .layout(egui::Layout::left_to_right(egui::Align::Min).with_main_wrap(true)),
        );
        let frame = child
            .add_enabled(has, egui::Button::new("Frame"))
            .on_hover_text("Fit the model to the view");
        sent.button("frameButton", &frame, AppCommand::Frame);
        if child
            .add_enabled(has, egui::Button::new("Reset"))
            .on_hover_text("Back to the first direction of view, keeping the zoom")
            .clicked()
        {
            sent.send(AppCommand::ResetCamera);
        }
        child.add_enabled_ui(has, |ui| {
            let mut before = self.display.before;
            ui.selectable_value(&mut before, false, "After")
                .on_hover_text("The mesh after the selected step");
            ui.selectable_value(&mut before, true, "Before")
                .on_hover_text("The mesh before the selected step, what it removes in red");
            if before != self.display.before {
                sent.send(AppCommand::Set(Setting::Before(before)));
            }
        });
        let fs = child
            .button(if self.fullscreen {
                "Exit fullscreen"
            } else {
                "Fullscreen"
            })
            .on_hover_text("Show only the 3D view, on the whole screen (Esc leaves)");
        sent.button("fullscreenButton", &fs, AppCommand::ToggleFullscreen);
        let shot = child
            .add_enabled(has, egui::Button::new("Screenshot"))
            .on_hover_text("Save the 3D view as a PNG");
        sent.button("screenshotButton", &shot, AppCommand::Screenshot);
        let mut legend_open = self.display.legend;
        let legend = child
            .toggle_value(&mut legend_open, "Legend")
            .on_hover_text("What the colours mean");
        sent.control("legendButton", legend.rect);
        if legend.changed() {
            sent.send(AppCommand::Set(Setting::Legend(legend_open)));
        }
        if self.display.legend {
            egui::Area::new(egui::Id::unique("legend"))
                .fixed_pos(rect.left_bottom() + Vec2::new(8.0, -8.0))
                .pivot(egui::Align2::LEFT_BOTTOM)
                .interactable(false)
                .show(ui.ctx(), |ui| {
                    egui::Frame::popup(ui.style()).show(ui, legend_ui);
                });
        }
        if self.embed {
            let link = egui::Area::new(egui::Id::unique("embed-title"))
                .fixed_pos(rect.right_top() + Vec2::new(-8.0, 8.0))
                .pivot(egui::Align2::RIGHT_TOP)
                .show(ui.ctx(), |ui| {
                    egui::Frame::popup(ui.style()).show(ui, |ui| {
                        ui.add(
                            egui::Hyperlink::from_label_and_url("3DFlow ↗", full_page_url())
                                .open_in_new_tab(true),
                        )
                        .on_hover_text("Open this summary on its own page, with the settings");
                    });
                });
            sent.control("fullPageLink", link.response.rect);
            if !ENGAGED.load(Ordering::Relaxed) && has {
                ui.painter().text(
                    rect.center_bottom() - Vec2::new(0.0, 14.0),
                    egui::Align2::CENTER_BOTTOM,
                    "Click to interact: drag to orbit, wheel to zoom",
                    egui::FontId::proportional(14.0),
                    rgb(theme::TEXT),
                );
            }
        }
        if self.loaded.is_none() && matches!(self.state, State::Idle | State::Error) {
            ui.painter().text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "Drop a zip of snapshots (or several snapshot files) here",
                egui::FontId::proportional(18.0),
                rgb(theme::TEXT),
            );
        }
    }

    /// Saves the 3D view as a PNG in the frame this requests, and says so.
    pub(super) fn screenshot(&mut self, ctx: &egui::Context, view: Rect) {
        self.screenshot_pending = true;
        let notices = self.notices.clone();
        let ppp = ctx.pixels_per_point();
        let repaint = ctx.clone();
        ctx.send_viewport_cmd(egui::ViewportCommand::Screenshot(
            egui::ScreenshotCallback::new(move |img| {
                let shot = img.region(&view, Some(ppp));
                let msg = encode_png(&shot)
                    .and_then(|png| save_bytes("3dflow.png", &png, "image/png"))
                    .map(|name| format!("saved {name} ({} × {})", shot.size[0], shot.size[1]))
                    .unwrap_or_else(|e| e);
                if let Ok(mut n) = notices.lock() {
                    n.push(msg);
                }
                repaint.request_repaint();
            }),
        ));
        // The screenshot is taken when the next frame is drawn, and read back once the GPU
        // is polled again (a later frame, on WebGL2): frames are asked for until it is
        // saved (see `screenshot_pending`).
        ctx.request_repaint();
    }
}

/// No press-and-hold: egui turns a touch held still for `max_click_duration` into a long
/// press (a context menu, which the page has none of) and drops its drag, so a finger that
/// rests on the view before it moves would not orbit, and a slow press would not be a click.
pub(super) fn no_long_press(ctx: &egui::Context) {
    ctx.options_mut(|o| o.input_options.max_click_duration = f64::INFINITY);
}

/// Fullscreen on the canvas (the 3D view alone is then shown), or back.
pub(super) fn toggle_fullscreen(on: bool) {
    let Some(doc) = window().document() else {
        return;
    };
    if on {
        doc.exit_fullscreen();
    } else if let Some(c) = doc.get_element_by_id("threedflow_canvas") {
        if let Err(e) = c.request_fullscreen() {
            warn(&format!("fullscreen refused: {e:?}"));
        }
    }
}
