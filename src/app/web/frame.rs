//! The frame loop: requests from the JS API, the worker's messages, dropped files, the
//! panels in their arrangement, the step's mesh and the status.

use super::*;

impl eframe::App for ThreeFlowApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        let size = ctx.content_rect().size();
        let page = PageLayout::for_size(size.x, size.y, self.embed);
        if page.target != self.page.target {
            apply_style(&ctx, page.target);
        }
        self.page = page;
        self.controls.clear();
        let notes: Vec<String> = self
            .notices
            .lock()
            .map(|mut n| std::mem::take(&mut *n))
            .unwrap_or_default();
        for n in notes {
            self.screenshot_pending = false;
            self.handle(Msg::Notice(n));
        }
        if self.screenshot_pending {
            ctx.request_repaint_after(std::time::Duration::from_millis(30));
        }
        let (loads, selects, cancel, settings, frame) = {
            let mut b = self.bridge.borrow_mut();
            (
                std::mem::take(&mut b.load_requests),
                std::mem::take(&mut b.select_requests),
                std::mem::take(&mut b.cancel_requested),
                std::mem::take(&mut b.settings),
                std::mem::take(&mut b.frame_requested),
            )
        };
        // Framed once the selected step's mesh is built (below).
        self.frame_pending |= frame;
        for st in settings {
            match st {
                Setting::Before(v) => self.before = v,
                Setting::Wireframe(v) => self.wireframe = v,
                Setting::Highlight(v) => self.highlight = v,
                Setting::Strokes(v) => self.strokes = v,
                Setting::Legend(v) => self.legend_open = v,
                Setting::LevelRescale(v) => self.global_rescale = v,
            }
        }
        for u in loads {
            self.load_url(u, &ctx);
        }
        // After the loads, so that load() then cancel() in one go cancels that load, and
        // before the worker's messages, so that a cancel asked for while a result was on
        // its way wins over it.
        if cancel && self.busy() {
            self.cancel();
        }
        if let Some((json, seconds)) = self.arrived.take() {
            self.finish_summary(json, seconds);
        }
        let msgs: Vec<Msg> = self.inbox.borrow_mut().drain(..).collect();
        for m in msgs {
            self.handle(m);
        }
        if self.arrived.is_some() {
            ctx.request_repaint();
        }
        for (level, step) in selects {
            if let Some(s) = self.loaded.as_mut().and_then(|l| l.summary.as_mut()) {
                if let Some(row) = s.view.row_of_level(level) {
                    s.view.apply(&s.levels, Command::Select { row, step });
                }
            }
        }
        if self.resummarize_pending && !self.busy() && self.has_summary() {
            self.resummarize_pending = false;
            self.resummarize();
        }
        self.fullscreen = window()
            .document()
            .and_then(|d| d.fullscreen_element())
            .is_some();
        self.drop_hover = ui.input(|i| !i.raw.hovered_files.is_empty());
        // Dropped files.
        let dropped: Vec<egui::DroppedFileHandle> = ui.input(|i| i.raw.dropped_files.clone());
        if !dropped.is_empty() {
            let (inbox, c) = (self.inbox.clone(), ctx.clone());
            wasm_bindgen_futures::spawn_local(async move {
                let mut out = Vec::new();
                for f in dropped {
                    let name = f.path().display().to_string();
                    match f.bytes_async().await {
                        Ok(b) => out.push((name, b)),
                        Err(e) => {
                            inbox
                                .borrow_mut()
                                .push_back(Msg::Error(format!("{name}: could not be read ({e})")));
                            return;
                        }
                    }
                }
                let name = if out.len() == 1 {
                    out[0].0.clone()
                } else {
                    count(out.len(), "file")
                };
                inbox.borrow_mut().push_back(Msg::Open(name, out));
                c.request_repaint();
            });
        }
        if self.fullscreen {
            self.timeline_rows.clear();
            self.timeline_rect = None;
        } else {
            if !self.embed {
                egui::Panel::top("top").show(ui, |ui| self.top_bar(ui));
                if self.page.side_panel {
                    egui::Panel::right("settings")
                        .resizable(true)
                        .default_size(layout::SIDE_PANEL_W)
                        .show(ui, |ui| {
                            egui::ScrollArea::vertical().show(ui, |ui| self.settings_ui(ui));
                        });
                }
            } else if self.error.is_some() || self.busy() {
                egui::Panel::top("top").show(ui, |ui| self.top_bar(ui));
            }
            // One panel per arrangement, so that a change (a phone turned) takes the
            // new default height.
            let id = if self.embed {
                "timeline-embed"
            } else if self.page.side_panel {
                "timeline"
            } else {
                "timeline-narrow"
            };
            egui::Panel::bottom(id)
                .resizable(true)
                .min_size(self.page.timeline_min_h)
                .default_size(self.page.timeline_h)
                .max_size(size.y * 0.6)
                .show(ui, |ui| self.timeline_ui(ui));
        }
        egui::CentralPanel::no_frame().show(ui, |ui| self.view_ui(ui));
        if !self.page.side_panel && !self.embed && !self.fullscreen && self.settings_open {
            let mut open = true;
            let top = self.view_rect.map_or(48.0, |r| r.top() + 8.0);
            let max_h = self.view_rect.map_or(400.0, |r| r.height() - 16.0);
            let shown = egui::Window::new("Settings")
                .open(&mut open)
                .anchor(egui::Align2::RIGHT_TOP, Vec2::new(-8.0, top))
                .collapsible(false)
                .resizable(false)
                .default_width((size.x - 32.0).min(320.0))
                .max_height(max_h)
                .show(&ctx, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| self.settings_ui(ui));
                });
            if let Some(r) = shown {
                self.controls.push(("settingsWindow", r.response.rect));
            }
            self.settings_open &= open;
        }
        if self.drop_hover {
            let p = ctx.layer_painter(egui::LayerId::new(
                egui::Order::Foreground,
                egui::Id::unique("drop-target"),
            ));
            let r = ctx.content_rect().shrink(6.0);
            p.rect_filled(r, 8.0, Color32::from_black_alpha(150));
            p.rect_stroke(r, 8.0, Stroke::new(4.0, ACCENT), StrokeKind::Inside);
            p.text(
                r.center(),
                egui::Align2::CENTER_CENTER,
                "Drop to open: a zip of snapshots, or several snapshot files",
                egui::FontId::proportional(20.0),
                rgb(theme::TEXT),
            );
        }
        let had = self.mesh_key;
        self.ensure_mesh();
        if self.frame_pending && self.has_summary() && self.mesh_key == had {
            self.frame_pending = false;
            self.frame_drawn();
            ctx.request_repaint();
        }
        if self.mesh_key != had {
            ctx.request_repaint();
        } else if let Some(t0) = self.select_started.take() {
            // The frame after the upload was requested has been drawn.
            self.select_to_frame_ms = Some(now_ms() - t0);
            self.drawn_version = self.mesh_version;
        }
        self.publish_status();
        if self.busy() {
            ctx.request_repaint_after(std::time::Duration::from_millis(200));
        }
        if self.notice.is_some() {
            ctx.request_repaint_after(std::time::Duration::from_millis(1000));
        }
    }
}
