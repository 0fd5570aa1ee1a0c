//! Rendering. [`camera`] and [`step_mesh`] are plain Rust (tested natively); the wgpu
//! pipeline (`web` feature) draws a [`step_mesh::StepMesh`] inside an egui paint callback.

pub mod camera;
#[cfg(all(feature = "web", target_arch = "wasm32"))]
pub mod mesh_renderer;
pub mod step_mesh;
