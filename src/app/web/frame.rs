//! The frame loop: requests from the JS API, the worker's messages, dropped files, the
//! panels in their arrangement, the step's mesh and the status.

use super::*;

impl eframe::App for ThreeFlowApp {
    /// The page's background (`theme::VIEW_BG`): the 3D view and the panels paint none
    /// of their own.
    fn clear_color(&self, _visuals: &egui::Visuals) -> [f32; 4] {
        let [r, g, b] = theme::VIEW_BG;
        egui::Color32::from_rgb(r, g, b).to_normalized_gamma_f32()
    }

    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        self.frames += 1;
        let size = ctx.content_rect().size();
        let page = PageLayout::for_size(size.x, size.y, self.embed);
        if page.target != self.page.target {
            apply_style(&ctx, page.target);
        }
        self.page = page;
        let notes: Vec<String> = self
            .notices
            .lock()
            .map(|mut n| std::mem::take(&mut *n))
            .unwrap_or_default();
        for n in notes {
            self.screenshot_pending = false;
            self.handle(Msg::Notice(n), &ctx);
        }
        // A notice shows for 5 s (the session being brought to the page, until it is).
        let fetching = self.worker_steps.fetching();
        if self.notice.as_ref().is_some_and(|(text, at)| {
            now_ms() - at >= 5000.0 && !(fetching && text == worker_steps::FETCH_NOTICE)
        }) {
            self.notice = None;
        }
        if self.screenshot_pending {
            ctx.request_repaint_after(std::time::Duration::from_millis(30));
        }
        // The JS API's requests, in order, before the worker's messages: a cancel asked
        // for while a result was on its way wins over it.
        let asked = std::mem::take(&mut self.bridge.borrow_mut().commands);
        for cmd in asked {
            self.run(cmd, &ctx);
        }
        let msgs: Vec<Msg> = self.inbox.borrow_mut().drain(..).collect();
        for m in msgs {
            match m {
                Msg::Address(fragment) => self.follow_address(fragment, &ctx),
                m => self.handle(m, &ctx),
            }
        }
        // A summary that came before its session is decoded waits for it; one that can
        // start starts in the frame its message (or the session's) is handled in.
        if self.summary_can_start() {
            if let Some(arrived) = self.arrived.take() {
                self.halves.summary_taken();
                self.prepare_summary(arrived, &ctx);
            }
        }
        // A step that came (drawn by the worker, or its highlight made) or was selected
        // through the JS API is built before the panels: they lay out its caption, and
        // the view draws it framed for it, all in this one frame.
        if self.ensure_mesh() {
            self.settle_camera(&ctx, false);
        }
        // A clip being made holds the summary on screen still.
        let clip = self.recording.is_some() || self.clip_export.is_some();
        if self.resummarize_pending && !self.busy() && self.has_summary() && !clip {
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
            let (inbox, c, now) = (self.inbox.clone(), ctx.clone(), self.open_now());
            wasm_bindgen_futures::spawn_local(async move {
                let mut out = Vec::new();
                for f in dropped {
                    let name = f.path().display().to_string();
                    // The file itself where the browser gives it (the worker reads it
                    // where it lies), else its bytes.
                    if let Some(file) = f.web_file() {
                        out.push((name, file.clone().into()));
                        continue;
                    }
                    match f.bytes_async().await.and_then(|b| blob_of(&b)) {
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
                let msg = match &now {
                    Some(now) if now.post(&name, &out) => Msg::Opened(name),
                    _ => Msg::Open(name, out),
                };
                inbox.borrow_mut().push_back(msg);
                c.repaint_once();
            });
        }
        let mut sent = Sent::default();
        if self.fullscreen {
            self.timeline = Default::default();
        } else {
            if !self.embed || self.error.is_some() || self.busy() {
                egui::Panel::top("top").show(ui, |ui| {
                    panels::top_bar::top_bar(ui, self.top_bar_input(), &mut sent)
                });
            }
            if !self.embed && self.page.side_panel {
                egui::Panel::right("settings")
                    .resizable(true)
                    .default_size(layout::SIDE_PANEL_W)
                    .show(ui, |ui| {
                        egui::ScrollArea::vertical()
                            .show(ui, |ui| self.settings_panel(ui, &mut sent));
                    });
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
                .show(ui, |ui| self.timeline_panel(ui, &mut sent));
        }
        egui::CentralPanel::no_frame().show(ui, |ui| self.view_ui(ui, &mut sent));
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
                    egui::ScrollArea::vertical().show(ui, |ui| self.settings_panel(ui, &mut sent));
                });
            if let Some(r) = shown {
                sent.control("settingsWindow", r.response.rect);
            }
            if !open {
                sent.send(AppCommand::SetSettingsOpen(false));
            }
        }
        self.controls = sent.controls;
        for cmd in sent.commands {
            self.run(cmd, &ctx);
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
        self.drive_recording(&ctx);
        self.drive_clip(&ctx);
        // Both run: the compared run follows the selection.
        let rebuilt = self.ensure_mesh() | self.ensure_compare();
        self.ask_quality();
        if let Some(goal) = self.camera_goal {
            let dt = ctx.input(|i| i.stable_dt).min(0.1);
            if self.camera.fly_towards(goal, dt) {
                self.camera_goal = None;
            }
            ctx.request_repaint();
        }
        self.settle_camera(&ctx, rebuilt);
        // A step built after the panels (one they selected) is whole in the next frame:
        // this one laid out the caption of the step before, and framed the view for it.
        if rebuilt {
            ctx.request_repaint();
        } else if let Some(t0) = self.select_started.take() {
            // The frame after the upload was requested has been drawn.
            self.select_to_frame_ms = Some(now_ms() - t0);
            self.drawn_version = self.mesh_version;
        }
        self.dimmed_steps = self
            .loaded
            .as_mut()
            .and_then(|l| l.summary.as_mut())
            .map_or(0, |s| {
                let row = s.view.row;
                s.view.dimmed_steps(&s.levels, row)
            });
        self.sync_address(&ctx);
        self.publish_status();
        if self.busy() {
            let every = crate::app::status::progress_every(self.software, now_ms() - self.started);
            self.progress_every.set(every);
            ctx.request_repaint_after(every);
        }
        if self.notice.is_some() {
            ctx.request_repaint_after(std::time::Duration::from_millis(1000));
        }
    }
}

impl ThreeFlowApp {
    /// Frames the view for a new session's first step, once it is built (`rebuilt`:
    /// built after the panels, it is framed in the next frame), then sets a deep link's
    /// camera (framing sets the zoom's bounds). Not while the step waits for its
    /// highlight, or for the worker to draw it: what is drawn is the step before.
    fn settle_camera(&mut self, ctx: &egui::Context, rebuilt: bool) {
        let waiting = self.marks.waiting || self.worker_steps.waiting;
        if self.frame_pending && self.has_summary() && !rebuilt && !waiting {
            self.frame_pending = false;
            self.frame_drawn();
            ctx.request_repaint();
        }
        if !self.frame_pending && self.has_summary() {
            if let Some(c) = self.camera_wanted.take() {
                self.camera.yaw = c.yaw;
                self.camera.pitch = c.pitch;
                self.camera.target = glam::Vec3::from_array(c.target);
                let (lo, hi) = self.camera.distance_limits();
                self.camera.distance = c.distance.clamp(lo, hi);
                self.camera_goal = None;
                ctx.request_repaint();
            }
        }
    }
}

/// What each panel is given.
impl ThreeFlowApp {
    fn top_bar_input(&self) -> panels::top_bar::TopBar<'_> {
        panels::top_bar::TopBar {
            session: self
                .loaded
                .as_ref()
                .map(|l| (l.facts.name.as_str(), l.facts.deltas)),
            job: if self.busy() {
                Some(panels::top_bar::Job {
                    phase: &self.phase,
                    progress: self.progress,
                    elapsed: (now_ms() - self.phase_started) / 1000.0,
                })
            } else {
                let video = self.recording.as_ref().map(|r| panels::top_bar::Job {
                    phase: "recording video",
                    progress: r.progress(),
                    elapsed: 0.0,
                });
                video.or_else(|| {
                    self.clip_export.as_ref().map(|g| panels::top_bar::Job {
                        phase: if g.is_video() {
                            "recording video"
                        } else {
                            "making the GIF"
                        },
                        progress: g.progress(),
                        elapsed: 0.0,
                    })
                })
            },
            faces: (self.state == State::Ready).then_some(self.shown.faces),
            notice: self.notice.as_ref().map(|(t, _)| t.as_str()),
            error: self.error.as_deref(),
            has_summary: self.has_summary(),
            settings_button: (!self.page.side_panel && !self.embed).then_some(self.settings_open),
            intro: !self.embed && !self.busy(),
            share: self.has_summary().then_some(self.share_open),
            clip: self.clip,
        }
    }

    fn settings_panel(&mut self, ui: &mut egui::Ui, sent: &mut Sent) {
        let input = panels::settings::Settings {
            has_summary: self.has_summary(),
            busy: self.busy(),
            simplify: self
                .loaded
                .as_ref()
                .and_then(|l| l.summary.as_ref())
                .is_none_or(|s| s.view.simplify),
            display: self.display,
            artist_views: self.loaded.as_ref().map_or(0, |l| l.facts.artist_views),
            cost: self.cost,
            renderer: &self.renderer_label,
            filter: panels::settings::FilterSettings {
                radius: self.filter_radius,
                extent: self.loaded.as_ref().map_or(1.0, |l| l.facts.extent),
                regions: self.loaded.as_ref().map_or(0, |l| l.filter.regions().len()),
            },
        };
        panels::settings::settings(ui, input, &mut self.weights, sent);
    }

    fn timeline_panel(&mut self, ui: &mut egui::Ui, sent: &mut Sent) {
        use panels::timeline::{timeline, Rows, Timeline, UniformRow};
        let busy = self.busy();
        let quality = self.level_quality();
        self.quality = quality;
        let what = match &mut self.loaded {
            None => Timeline::Empty { busy },
            Some(Loaded { summary: None, .. }) => Timeline::Summarizing,
            Some(Loaded {
                summary: Some(s),
                facts,
                compare,
                ..
            }) => Timeline::Summary(Rows {
                areas: &facts.areas,
                uniform: compare
                    .as_ref()
                    .filter(|c| self.display.compare && !c.edges().is_empty())
                    .map(|c| UniformRow {
                        edges: c.edges(),
                        run: c.run_of(s.view.step),
                    }),
                levels: &s.levels,
                view: &mut s.view,
                target: self.page.target,
                side_panel: self.page.side_panel,
                embed: self.embed,
                from_initial: self.shown.from_initial,
                quality,
                labels: &facts.labels,
            }),
        };
        self.timeline = timeline(ui, what, &mut self.timeline_memory, sent);
    }
}
