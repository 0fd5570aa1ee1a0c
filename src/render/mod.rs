//! Rendering, in wgpu and WGSL only. [`camera`] and [`step_mesh`] are plain Rust (tested
//! natively); the wgpu pipelines (`web` feature) draw a [`step_mesh::StepMesh`] into a
//! render pass the page gives them (egui's, through `app::web::paint`).

pub mod camera;
#[cfg(all(feature = "web", target_arch = "wasm32"))]
pub mod mesh_renderer;
pub mod step_mesh;
