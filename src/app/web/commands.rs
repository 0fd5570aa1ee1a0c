//! The one place that runs what the panels, the keys, a drop and the JS API ask for.

use super::view3d::toggle_fullscreen;
use super::*;

impl ThreeFlowApp {
    /// Runs `cmd`.
    pub(super) fn run(&mut self, cmd: AppCommand, ctx: &egui::Context) {
        // A tool that needs the session waits for it where the worker holds it alone.
        let Some(cmd) = self.when_session_here(cmd) else {
            return;
        };
        match cmd {
            AppCommand::Open => pick_files(self.inbox.clone(), ctx.clone(), self.open_now()),
            AppCommand::LoadUrl(url) => self.load_url(url, ctx),
            AppCommand::LoadDemo => self.load_url(DEMO.into(), ctx),
            AppCommand::Cancel => {
                if self.busy() {
                    self.cancel();
                } else {
                    self.cancel_recording();
                    self.cancel_clip();
                }
            }
            AppCommand::RecordVideo => self.record_video(ctx),
            AppCommand::ExportGif => self.export_gif(ctx),
            AppCommand::SetClip(c) => self.clip = c,
            AppCommand::Resummarize => self.resummarize(),
            AppCommand::WeightsChanged => self.resummarize_pending = true,
            AppCommand::SetCost(c) => {
                if c != self.cost {
                    self.cost = c;
                    self.resummarize_pending = true;
                }
            }
            AppCommand::ExportSummary => {
                let json = self
                    .loaded
                    .as_ref()
                    .and_then(|l| l.summary.as_ref())
                    .map(|s| s.json.clone());
                if let Some(j) = json {
                    self.report(save_bytes("summary.json", j.as_bytes(), "application/json"));
                }
            }
            AppCommand::SaveBundle => self.save_bundle(),
            AppCommand::ExportStep => self.export_step(),
            AppCommand::CopyLink => self.copy_link(ctx),
            AppCommand::CopyEmbed => self.copy_embed(ctx),
            AppCommand::SetWeights(w) => {
                if w != self.weights.values {
                    self.weights = crate::app::weights::WeightFields::new(w);
                    self.resummarize_pending = true;
                }
            }
            AppCommand::SetCamera(c) => self.camera_wanted = Some(c),
            AppCommand::SaveAddon => self.report(save_bytes(
                "threedflow_recorder.zip",
                crate::io::addon::addon_zip(),
                "application/zip",
            )),
            AppCommand::Screenshot => {
                if let Some(rect) = self.view_rect {
                    self.screenshot(ctx, rect);
                }
            }
            // Framed once the selected step's mesh is built (the frame loop).
            AppCommand::Frame => self.frame_pending = true,
            AppCommand::ResetCamera => {
                let d = self.camera;
                self.camera = OrbitCamera {
                    target: d.target,
                    distance: d.distance,
                    model_radius: d.model_radius,
                    ..OrbitCamera::default()
                };
            }
            AppCommand::Camera(m) => {
                // The visitor's own move ends a flight to an edit.
                self.camera_goal = None;
                m.apply(&mut self.camera);
            }
            AppCommand::CentreOnEdit => {
                self.centre_on_edit();
                ctx.repaint_once();
            }
            AppCommand::Pick { x, y, add } => self.pick(x, y, add),
            AppCommand::ClearFilter => {
                if let Some(l) = self.loaded.as_mut() {
                    l.filter.clear();
                    if let Some(s) = l.summary.as_mut() {
                        s.view.set_filter(None);
                    }
                }
            }
            AppCommand::SetFilterRadius(r) => self.filter_radius = r.clamp(1e-4, 1.0),
            AppCommand::ToggleFullscreen => toggle_fullscreen(self.fullscreen),
            AppCommand::View(c) => {
                if let Some(s) = self.loaded.as_mut().and_then(|l| l.summary.as_mut()) {
                    s.view.apply(&s.levels, c);
                }
            }
            AppCommand::SelectLevel { level, step } => {
                if let Some(s) = self.loaded.as_mut().and_then(|l| l.summary.as_mut()) {
                    // A level "fewer rows" leaves out (a link's) brings every row back.
                    if s.view.row_of_level(level).is_none()
                        && (1..=s.levels.num_levels()).contains(&level)
                    {
                        s.view.apply(&s.levels, Command::SetSimplify(false));
                    }
                    if let Some(row) = s.view.row_of_level(level) {
                        s.view.apply(&s.levels, Command::Select { row, step });
                    }
                }
            }
            AppCommand::Set(s) => self.display = self.display.with(s),
            AppCommand::SetSettingsOpen(open) => self.settings_open = open,
            AppCommand::SetShareOpen(open) => self.share_open = open,
            AppCommand::DismissError => {
                self.error = None;
                self.state = if self.has_summary() {
                    State::Ready
                } else {
                    State::Idle
                };
            }
        }
    }
}

impl ThreeFlowApp {
    /// The ray from the eye through page point (x, y) of the main view, if it is on it.
    fn ray_at(&self, x: f32, y: f32) -> Option<(glam::DVec3, glam::DVec3)> {
        let rect = self.view_rect?;
        let ndc_x = (x - rect.left()) / rect.width() * 2.0 - 1.0;
        let ndc_y = 1.0 - (y - rect.top()) / rect.height() * 2.0;
        if !(-1.0..=1.0).contains(&ndc_x) || !(-1.0..=1.0).contains(&ndc_y) {
            return None;
        }
        let (o, d) = self.camera.ray(self.view_aspect, ndc_x, ndc_y);
        Some((o.as_dvec3(), d.as_dvec3()))
    }

    /// Makes `drawn_faces` the faces on screen, indexed by face id (kept while the step
    /// and the view stay); false without a summary.
    fn faces_on_screen(&mut self) -> bool {
        let Some(l) = self.loaded.as_mut() else {
            return false;
        };
        let Some(s) = l.summary.as_mut() else {
            return false;
        };
        // The hover ring and the filter need the session on the page (a pick brings it).
        let (Some(session), Some(index)) = (&l.session, &s.index) else {
            return false;
        };
        let node = s.view.selected(&s.levels);
        let key = (self.job, node, self.display.show);
        if !matches!(&self.drawn_faces, Some((k, _)) if *k == key) {
            let faces = crate::app::step_cache::drawn_faces(
                session,
                &s.levels,
                index,
                node,
                self.display.show,
            );
            self.drawn_faces = Some((key, faces));
        }
        true
    }

    /// The spatial filter at page point (x, y): the ray from the eye through it, against
    /// the faces on screen.
    fn pick(&mut self, x: f32, y: f32, add: bool) {
        let Some((o, d)) = self.ray_at(x, y) else {
            return;
        };
        let t0 = now_ms();
        if !self.faces_on_screen() {
            return;
        }
        let (Some(l), Some((_, drawn))) = (self.loaded.as_mut(), &self.drawn_faces) else {
            return;
        };
        let (Some(s), Some(session)) = (l.summary.as_mut(), &l.session) else {
            return;
        };
        l.filter.pick(session, drawn, o, d, self.filter_radius, add);
        s.view.set_filter(l.filter.touched());
        self.pick_ms = Some(now_ms() - t0);
    }

    /// The point of the mesh under page point (x, y), and its face's normal: where the
    /// hover ring goes.
    pub(super) fn surface_at(&mut self, x: f32, y: f32) -> Option<(glam::Vec3, glam::Vec3)> {
        let (o, d) = self.ray_at(x, y)?;
        if !self.page_draws() {
            // The worker drew the step: the triangles on screen, each tried.
            let (p, n) = crate::app::filter::hit_triangles(&self.drawn, o, d)?;
            return Some((p.as_vec3(), n));
        }
        if !self.faces_on_screen() {
            return None;
        }
        let (l, (_, drawn)) = (self.loaded.as_mut()?, self.drawn_faces.as_ref()?);
        let session = l.session.as_ref()?;
        let hit = l.filter.hit(session, drawn, o, d)?;
        let n = crate::flow::view::newell_normal(session, hit.face);
        Some((hit.point.as_vec3(), n.as_vec3()))
    }
}
