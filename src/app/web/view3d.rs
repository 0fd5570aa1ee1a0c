//! The 3D view in the page: the panel (`app::panels::view3d`) around the wgpu paint
//! callback, the screenshot and fullscreen.

use super::*;
use crate::app::panels::view3d::{view_input, view_overlay, View3d};

impl ThreeFlowApp {
    /// The 3D view: its panel's input (camera moves run at once, so this frame's picture
    /// shows them), the picture, then the panel's overlay.
    pub(super) fn view_ui(&mut self, ui: &mut egui::Ui, sent: &mut Sent) {
        let url = self.embed.then(full_page_url);
        let caption = self.has_summary().then(|| self.caption.clone());
        let v = View3d {
            has_summary: self.has_summary(),
            empty: self.loaded.is_none() && matches!(self.state, State::Idle | State::Error),
            display: self.display,
            fullscreen: self.fullscreen,
            embed: url.as_deref(),
            engaged: ENGAGED.load(Ordering::Relaxed),
            caption: caption.as_deref(),
            capturing: self.clip_export.is_some(),
        };
        let mut moves = Sent::default();
        let drawn = view_input(ui, &v, &mut moves);
        if drawn.pressed {
            ENGAGED.store(true, Ordering::Relaxed);
        }
        for cmd in moves.commands {
            self.run(cmd, ui.ctx());
        }
        // With the mirror on, the main view takes the left half and the back of the
        // model (the camera turned half round, linked to the main one) the right half.
        // Comparing, the uniform cut takes the right half (the mirror waits meanwhile).
        let full = drawn.rect;
        let compare = self.display.compare && self.has_summary();
        let split = compare || self.display.mirror;
        let (rect, right) = if split {
            let (l, r) = full.split_left_right_at_fraction(0.5);
            (l, Some(r))
        } else {
            (full, None)
        };
        let (mirror, compared) = if compare {
            (None, right)
        } else {
            (right, None)
        };
        self.view_rect = Some(rect);
        self.mirror_rect = mirror;
        self.compare_rect = compared;
        self.view_aspect = rect.width() / rect.height().max(1.0);
        let back = OrbitCamera {
            yaw: self.camera.yaw + std::f32::consts::PI,
            ..self.camera
        };
        let warp = self.warp.progress(self.clip_now());
        if warp < 1.0 {
            ui.ctx().request_repaint();
        }
        for (view, camera, r) in [
            (0, self.camera, Some(rect)),
            (1, back, mirror),
            (2, self.camera, compared),
        ] {
            let Some(r) = r else { continue };
            let slot = if view == 2 { 1 } else { 0 };
            let px = r.size() * ui.ctx().pixels_per_point();
            let uniforms = self.uniforms_for(&camera, [px.x, px.y], warp);
            ui.painter().add(egui_wgpu::Callback::new_paint_callback(
                r,
                MeshCallback {
                    uniforms,
                    view,
                    slot,
                    warping: slot == 0 && warp < 1.0,
                    pending: if slot == 0 {
                        self.pending.clone()
                    } else {
                        self.pending_compare.clone()
                    },
                },
            ));
        }
        let k = self.current_level();
        let q = self.quality;
        let disp = |d: f64| format!("\nedits {d:.3} from their step's mean, on average");
        let labels = [
            (mirror, "Mirror: the back of the model".to_string()),
            (
                compared,
                if k > 1 {
                    format!(
                        "Uniform intervals: the initial mesh, and the edits cut into {} equal runs{}",
                        k - 1,
                        q.map_or(String::new(), |q| disp(q.uniform.dispersion))
                    )
                } else {
                    "Uniform intervals: the whole session in one step".to_string()
                },
            ),
        ];
        for (r, text) in labels {
            let Some(m) = r else { continue };
            ui.painter().vline(
                m.left(),
                m.y_range(),
                Stroke::new(2.0, Color32::from_gray(15)),
            );
            ui.painter().text(
                m.left_top() + Vec2::new(10.0, 40.0),
                egui::Align2::LEFT_TOP,
                text,
                egui::FontId::proportional(14.0),
                rgb(theme::TEXT),
            );
        }
        if compared.is_some() {
            ui.painter().text(
                rect.left_top() + Vec2::new(10.0, 40.0),
                egui::Align2::LEFT_TOP,
                format!(
                    "3DFlow summary: {k} steps{}",
                    q.map_or(String::new(), |q| disp(q.summary.dispersion))
                ),
                egui::FontId::proportional(14.0),
                rgb(theme::TEXT),
            );
        }
        if self.clip_export.is_none() {
            self.hover_ring(ui, rect);
        }
        view_overlay(ui, full, &v, sent);
    }

    /// The hover preview of the spatial filter: the circle a click would select, on the
    /// surface under the pointer (a mouse over the main view, no button down).
    fn hover_ring(&mut self, ui: &egui::Ui, rect: Rect) {
        self.hover = None;
        let pos = ui.input(|i| {
            (!i.pointer.any_down() && !i.any_touches())
                .then(|| i.pointer.hover_pos())
                .flatten()
        });
        let Some(pos) = pos.filter(|p| rect.contains(*p) && self.has_summary()) else {
            return;
        };
        let Some((at, normal)) = self.surface_at(pos.x, pos.y) else {
            return;
        };
        self.hover = Some(at);
        let clip = self.camera.clip_from_world(self.view_aspect);
        let ring: Vec<egui::Pos2> =
            crate::app::filter::ring(at, normal, self.filter_radius as f32, 64)
                .into_iter()
                .filter_map(|p| {
                    let c = clip * p.extend(1.0);
                    (c.w > 1e-6).then(|| {
                        egui::pos2(
                            rect.left() + (c.x / c.w + 1.0) * 0.5 * rect.width(),
                            rect.top() + (1.0 - c.y / c.w) * 0.5 * rect.height(),
                        )
                    })
                })
                .collect();
        if ring.len() < 3 {
            return;
        }
        let p = ui.painter().with_clip_rect(rect);
        p.add(egui::Shape::closed_line(
            ring.clone(),
            Stroke::new(4.0, Color32::from_black_alpha(140)),
        ));
        // White over a dark band: seen on the grey surface and on the gold highlight.
        p.add(egui::Shape::closed_line(
            ring,
            Stroke::new(2.0, Color32::from_gray(245)),
        ));
    }

    fn uniforms_for(&self, camera: &OrbitCamera, size_px: [f32; 2], warp: f32) -> MeshUniforms {
        MeshUniforms {
            clip_from_world: camera.clip_from_world(self.view_aspect).to_cols_array_2d(),
            view_from_world: camera.view_from_world().to_cols_array_2d(),
            params: [
                if self.display.matcap { 1.0 } else { 0.0 },
                if self.display.highlight == Highlight::Matcap {
                    1.0
                } else {
                    0.0
                },
                size_px[0],
                size_px[1],
            ],
            warp: [warp, 0.0, 0.0, 0.0],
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
