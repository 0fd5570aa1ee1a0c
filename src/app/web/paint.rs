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
            r.prepare(device, queue, &self.uniforms, next);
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
            r.paint(pass);
        }
    }
}
