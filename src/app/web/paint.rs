//! The bridge from egui to the mesh renderer: the renderer lives in egui_wgpu's
//! callback resources, and each frame the 3D view adds a [`MeshCallback`] that hands it
//! the uniforms and any geometry waiting for upload.

use super::*;
use crate::render::mesh_renderer::{MeshRenderer, Upload};

/// New geometry waiting for upload (built on the page's thread, taken by `prepare`).
pub(super) type PendingMesh = Arc<Mutex<Option<Upload>>>;

/// Builds the renderer for egui's target and depth formats, once.
pub(super) fn init(rs: &egui_wgpu::RenderState) {
    let depth = egui_wgpu::depth_format_from_bits(24, 0);
    let renderer = MeshRenderer::new(&rs.device, rs.target_format, depth);
    rs.renderer.write().callback_resources.insert(renderer);
}

/// The per-frame callback: uniforms, and a handle to geometry waiting for upload.
pub(super) struct MeshCallback {
    /// This frame's uniforms.
    pub(super) uniforms: MeshUniforms,
    /// Which view: 0 the main one, 1 the mirrored one, 2 the compared one.
    pub(super) view: usize,
    /// Which geometry: 0 the selected step, 1 the uniform interval compared with it.
    pub(super) slot: usize,
    /// The step's warp is playing (`uniforms.warp` says how far).
    pub(super) warping: bool,
    /// Geometry to upload when its version is new.
    pub(super) pending: PendingMesh,
}

impl egui_wgpu::CallbackTrait for MeshCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &egui_wgpu::ScreenDescriptor,
        _encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        if let Some(r) = resources.get_mut::<MeshRenderer>() {
            let next = self.pending.lock().ok().and_then(|mut p| p.take());
            r.prepare(device, queue, self.view, self.slot, &self.uniforms, next);
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        if let Some(r) = resources.get::<MeshRenderer>() {
            r.paint(pass, self.view, self.slot, self.warping);
        }
    }
}

impl ThreeFlowApp {
    /// Frames what is drawn: the model fills the view (the step's changes are on it).
    pub(super) fn frame_drawn(&mut self) {
        self.framed += 1;
        let pts: Vec<glam::Vec3> = self.drawn.iter().map(|v| glam::Vec3::from(v.pos)).collect();
        self.camera.frame_points(&pts, self.view_aspect, 0.9);
    }

    /// Flies the camera to the selected step's edit.
    pub(super) fn centre_on_edit(&mut self) {
        let Some(l) = &mut self.loaded else { return };
        let Some(s) = &mut l.summary else { return };
        let node = s.view.selected(&s.levels);
        let Some(session) = &l.session else { return };
        if let Some(points) = s.steps.edit_corners(session, node) {
            self.camera_goal = self.camera.centre_on(&points, self.view_aspect);
        }
    }

    /// Hands the renderer the uniform run beside the selected step when it changed
    /// (while "Compare" is on); true when it did.
    pub(super) fn ensure_compare(&mut self) -> bool {
        if !self.display.compare {
            self.compare_shown = None;
            return false;
        }
        // The compared run needs the session on the page (a Compare set by a link, or
        // kept from the session before, brings it too).
        if !self.need_session() {
            return false;
        }
        let Some(l) = &mut self.loaded else {
            return false;
        };
        let Some(s) = &mut l.summary else {
            return false;
        };
        let k = s.view.rows.get(s.view.row).copied().unwrap_or(1);
        let Some(session) = &l.session else {
            return false;
        };
        let c = match &mut l.compare {
            Some(c) if c.k() == k => c,
            slot => slot.insert(crate::app::compare::Compare::new(session, k)),
        };
        c.select(s.view.step);
        // The compared side does not warp.
        let display = Display {
            interpolate: false,
            ..self.display
        };
        let Some(step) = c.update(session, &display, l.filter.selection()) else {
            return false;
        };
        self.compare_shown = Some((step.counts(), c.step_of(s.view.step)));
        self.mesh_version += 1;
        if let Ok(mut p) = self.pending_compare.lock() {
            *p = Some(Upload {
                version: self.mesh_version,
                triangles: Arc::new(step.mesh.vertices),
                from: Arc::new(Vec::new()),
                fading: Arc::new(Vec::new()),
                lines: Arc::new(step.strokes),
                edges: Arc::new(step.mesh.edges),
            });
        }
        if self.select_started.is_none() {
            self.select_started = Some(now_ms());
        }
        true
    }

    /// Hands the renderer the selected step when it changed (the step cache decides,
    /// or the worker draws it where the page does not hold the session); true when it
    /// did.
    pub(super) fn ensure_mesh(&mut self) -> bool {
        // A clip plays a step a hold, on its own clock: its warp ends within the hold,
        // as in playback.
        let clip = (self.recording.is_some() || self.clip_export.is_some())
            .then(|| 1000.0 / self.clip.hold_ms.max(1) as f64);
        if !self.page_draws() {
            let Some((step, artist, seconds)) = self.step_from_worker() else {
                return false;
            };
            self.show_step(step, artist, clip);
            self.mesh_build_ms = Some(seconds * 1000.0);
            return true;
        }
        // A big step's highlight is made by the worker; the step is drawn once it is
        // back (a clip being made draws each step at once).
        self.marks.waiting = clip.is_none() && self.ask_marks();
        if self.marks.waiting {
            return false;
        }
        let Some(loaded) = &mut self.loaded else {
            return false;
        };
        let (Some(s), Some(session)) = (&mut loaded.summary, &loaded.session) else {
            return false;
        };
        let Some(index) = &s.index else {
            return false;
        };
        let t0 = now_ms();
        let Some(step) = s.steps.update(
            session,
            &s.levels,
            index,
            &mut s.view,
            &self.display,
            loaded.filter.selection(),
        ) else {
            return false;
        };
        let artist = self
            .display
            .artist_view
            .then(|| crate::render::camera::artist_view(session, s.levels.deltas(step.node)))
            .flatten();
        if self.select_started.is_none() {
            self.select_started = Some(t0);
        }
        self.show_step(step, artist, clip);
        self.mesh_build_ms = Some(now_ms() - t0);
        true
    }

    /// Shows a drawn step: its warp, the artist's view where asked (`artist`: the
    /// step's), the caption, the flight to its edit, the upload.
    fn show_step(
        &mut self,
        step: crate::app::step_cache::DrawnStep,
        artist: Option<(glam::Vec3, glam::Vec3)>,
        clip: Option<f64>,
    ) {
        let clock = self.clip_now();
        self.shown = step.counts();
        let Some(loaded) = &mut self.loaded else {
            return;
        };
        let Some(s) = &mut loaded.summary else {
            return;
        };
        // A new step (not a new look of the same one) plays as a warp.
        if self.display.warps() && self.drawn_node.is_some_and(|n| n != step.node) {
            let (playing, speed) = clip.map_or((s.view.playing, s.view.speed), |v| (true, v));
            let ms = crate::app::warp::duration_ms(&self.display, playing, speed);
            self.warp.start(clock, ms);
        } else if !self.display.warps() {
            self.warp.stop();
        }
        self.drawn_node = Some(step.node);
        // The artist's view of a newly shown step (taken after any framing below).
        let artist = if !self.display.artist_view {
            self.artist_node = None;
            None
        } else if self.artist_node != Some(step.node) {
            self.artist_node = Some(step.node);
            artist
        } else {
            None
        };
        self.caption =
            crate::app::describe::step_caption(&s.levels, step.node, &loaded.facts.labels);
        if self.display.follow && !self.frame_pending {
            // The frame loop flies there (it asks for the frames while the goal is set);
            // the edit's corners need the session on the page (a Follow kept from the
            // session before brings it).
            if self.need_session() {
                self.centre_on_edit();
            }
        }
        self.mesh_version += 1;
        self.drawn = Arc::new(step.mesh.vertices);
        if let Ok(mut p) = self.pending.lock() {
            *p = Some(Upload {
                version: self.mesh_version,
                triangles: self.drawn.clone(),
                from: Arc::new(step.mesh.from),
                fading: Arc::new(step.mesh.fading),
                lines: Arc::new(step.strokes),
                edges: Arc::new(step.mesh.edges),
            });
        }
        if std::mem::take(&mut self.frame_pending) {
            self.frame_drawn();
        }
        if let Some((eye, forward)) = artist {
            self.camera = self.camera.look_along(eye, forward, self.camera.target);
            self.camera_goal = None;
        }
    }
}
