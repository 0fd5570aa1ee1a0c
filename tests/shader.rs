//! The mesh shader, checked natively as the two renderers take it: parsed and validated
//! by naga as wgpu does for WebGPU, and translated to GLSL ES 3.00 (wgpu's WebGL2 path)
//! entry point by entry point. A shader error shows here, not as a blank page.

use naga::back::glsl;
use naga::valid::{Capabilities, ValidationFlags, Validator};

const SOURCE: &str = include_str!("../src/render/shaders/mesh.wgsl");

fn module() -> (naga::Module, naga::valid::ModuleInfo) {
    let module = naga::front::wgsl::parse_str(SOURCE)
        .unwrap_or_else(|e| panic!("mesh.wgsl: {}", e.emit_to_string(SOURCE)));
    let info = Validator::new(ValidationFlags::all(), Capabilities::empty())
        .validate(&module)
        .unwrap_or_else(|e| panic!("mesh.wgsl does not validate: {}", e.emit_to_string(SOURCE)));
    (module, info)
}

#[test]
fn the_mesh_shader_validates_for_webgpu() {
    let (module, _) = module();
    let names: Vec<&str> = module
        .entry_points
        .iter()
        .map(|e| e.name.as_str())
        .collect();
    // Every entry point the pipelines name (src/render/mesh_renderer.rs).
    for name in [
        "vs_main",
        "vs_warp",
        "vs_edge",
        "fs_main",
        "fs_fade",
        "fs_line",
        "vs_stroke_glow",
        "vs_stroke",
        "fs_stroke_glow",
    ] {
        assert!(
            names.contains(&name),
            "entry point {name} missing: {names:?}"
        );
    }
}

#[test]
fn the_mesh_shader_translates_for_webgl2() {
    let (module, info) = module();
    for ep in &module.entry_points {
        let options = glsl::Options {
            version: glsl::Version::Embedded {
                version: 300,
                is_webgl: true,
            },
            ..glsl::Options::default()
        };
        let pipeline = glsl::PipelineOptions {
            shader_stage: ep.stage,
            entry_point: ep.name.clone(),
            multiview: None,
        };
        let mut out = String::new();
        let mut w = glsl::Writer::new(
            &mut out,
            &module,
            &info,
            &options,
            &pipeline,
            naga::proc::BoundsCheckPolicies::default(),
        )
        .unwrap_or_else(|e| panic!("{}: {e}", ep.name));
        w.write().unwrap_or_else(|e| panic!("{}: {e}", ep.name));
        assert!(out.starts_with("#version 300 es"), "{}: {out}", ep.name);
    }
}
