//! The wgpu mesh pipelines (mesh, depth-tested edges, strokes): built once at start-up;
//! [`MeshRenderer::prepare`] uploads the uniforms (and new vertex buffers when the step
//! changed), [`MeshRenderer::paint`] draws into a render pass that has a depth buffer.
//! Plain wgpu: the page hands it to egui in its 3D view (`app::web::paint`).

use super::step_mesh::Vertex;
use bytemuck::{Pod, Zeroable};
use eframe::egui_wgpu::wgpu;
use std::sync::Arc;

/// Keep in sync with `Uniforms` in shaders/mesh.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct MeshUniforms {
    /// Projection × view.
    pub clip_from_world: [[f32; 4]; 4],
    /// View.
    pub view_from_world: [[f32; 4]; 4],
    /// x: shading mode (0 lit, 1 matcap); y: the two-matcap highlight; zw: the view's
    /// size in pixels.
    pub params: [f32; 4],
    /// x: how far the step's warp has played (0 its start, 1 its end: the mesh after).
    pub warp: [f32; 4],
}

/// Views drawn with their own camera: the main one, the mirrored one, and the uniform
/// intervals beside the summary.
pub const VIEWS: usize = 3;

/// Geometry slots: the selected step, and the uniform interval compared with it.
pub const SLOTS: usize = 2;

/// One step's buffers on the GPU.
#[derive(Default)]
struct Geometry {
    vertices: Option<wgpu::Buffer>,
    count: u32,
    /// Where each vertex starts in a warp (None: the step is not built for one).
    from: Option<wgpu::Buffer>,
    /// The deleted faces, fading as the warp plays.
    fading: Option<wgpu::Buffer>,
    fading_count: u32,
    lines: Option<wgpu::Buffer>,
    line_count: u32,
    edges: Option<wgpu::Buffer>,
    edge_count: u32,
    uploaded: u64,
}

/// GPU resources, created once.
pub struct MeshRenderer {
    pipeline: wgpu::RenderPipeline,
    warp_pipeline: wgpu::RenderPipeline,
    fade_pipeline: wgpu::RenderPipeline,
    glow_pipeline: wgpu::RenderPipeline,
    line_pipeline: wgpu::RenderPipeline,
    edge_pipeline: wgpu::RenderPipeline,
    /// One uniform buffer and bind group a view.
    views: Vec<(wgpu::Buffer, wgpu::BindGroup)>,
    slots: Vec<Geometry>,
}

/// Geometry waiting for upload.
pub struct Upload {
    /// Version (increases with every new geometry).
    pub version: u64,
    /// Mesh triangles.
    pub triangles: Arc<Vec<Vertex>>,
    /// Where each triangle corner starts in a warp (empty: no warp).
    pub from: Arc<Vec<[f32; 3]>>,
    /// Triangles that fade out as the warp plays.
    pub fading: Arc<Vec<Vertex>>,
    /// Stroke segments.
    pub lines: Arc<Vec<Vertex>>,
    /// Outline and wireframe segments (depth-tested).
    pub edges: Arc<Vec<Vertex>>,
}

fn vertex_buffer<T: Pod>(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    verts: &[T],
) -> Option<wgpu::Buffer> {
    if verts.is_empty() {
        return None;
    }
    let buf = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: std::mem::size_of_val(verts) as u64,
        usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    queue.write_buffer(&buf, 0, bytemuck::cast_slice(verts));
    Some(buf)
}

/// The draws: the mesh (depth-tested triangles), its outline and wireframe (lines,
/// depth-tested, pulled slightly towards the eye), and the strokes as screen-space quads
/// in two passes: a thick translucent band over everything, then a thin opaque line
/// that the mesh hides where it is in front.
#[derive(Clone, Copy, PartialEq)]
enum PassKind {
    Mesh,
    /// The mesh with each vertex moving from its start (a second buffer).
    Warp,
    /// The deleted faces, translucent, not writing depth.
    Fade,
    Edges,
    StrokeGlow,
    Strokes,
}

fn pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    shader: &wgpu::ShaderModule,
    target: wgpu::TextureFormat,
    depth: Option<wgpu::TextureFormat>,
    pass: PassKind,
) -> wgpu::RenderPipeline {
    let mesh = matches!(pass, PassKind::Mesh | PassKind::Warp);
    let stroke = matches!(pass, PassKind::StrokeGlow | PassKind::Strokes);
    let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x4];
    // A stroke segment is two `Vertex`es in a row: its ends' positions and the first's
    // colour, read once an instance.
    let vsize = std::mem::size_of::<Vertex>() as u64;
    let segment = [
        wgpu::VertexAttribute {
            format: wgpu::VertexFormat::Float32x3,
            offset: 0,
            shader_location: 0,
        },
        wgpu::VertexAttribute {
            format: wgpu::VertexFormat::Float32x3,
            offset: vsize,
            shader_location: 1,
        },
        wgpu::VertexAttribute {
            format: wgpu::VertexFormat::Float32x4,
            offset: 24,
            shader_location: 2,
        },
    ];
    let from = wgpu::vertex_attr_array![3 => Float32x3];
    let buffer = if stroke {
        wgpu::VertexBufferLayout {
            array_stride: 2 * vsize,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &segment,
        }
    } else {
        wgpu::VertexBufferLayout {
            array_stride: vsize,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &attributes,
        }
    };
    let starts = wgpu::VertexBufferLayout {
        array_stride: 12,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &from,
    };
    let buffers = if pass == PassKind::Warp {
        vec![Some(buffer), Some(starts)]
    } else {
        vec![Some(buffer)]
    };
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(match pass {
            PassKind::Mesh => "mesh",
            PassKind::Warp => "mesh (warping)",
            PassKind::Fade => "deleted faces (fading)",
            PassKind::Edges => "edges",
            PassKind::StrokeGlow => "strokes (through the mesh)",
            PassKind::Strokes => "strokes",
        }),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: shader,
            entry_point: Some(match pass {
                PassKind::Mesh | PassKind::Fade => "vs_main",
                PassKind::Warp => "vs_warp",
                PassKind::Edges => "vs_edge",
                PassKind::StrokeGlow => "vs_stroke_glow",
                PassKind::Strokes => "vs_stroke",
            }),
            compilation_options: Default::default(),
            buffers: &buffers,
        },
        primitive: wgpu::PrimitiveState {
            topology: if pass == PassKind::Edges {
                wgpu::PrimitiveTopology::LineList
            } else {
                wgpu::PrimitiveTopology::TriangleList
            },
            cull_mode: None,
            ..Default::default()
        },
        depth_stencil: depth.map(|format| wgpu::DepthStencilState {
            format,
            depth_write_enabled: Some(mesh),
            depth_compare: Some(match pass {
                PassKind::Mesh | PassKind::Warp | PassKind::Fade => wgpu::CompareFunction::Less,
                PassKind::Edges | PassKind::Strokes => wgpu::CompareFunction::LessEqual,
                PassKind::StrokeGlow => wgpu::CompareFunction::Always,
            }),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: shader,
            entry_point: Some(match pass {
                PassKind::Mesh | PassKind::Warp => "fs_main",
                PassKind::Fade => "fs_fade",
                PassKind::StrokeGlow => "fs_stroke_glow",
                PassKind::Edges | PassKind::Strokes => "fs_line",
            }),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: target,
                blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

impl MeshRenderer {
    /// Builds the pipelines for the target's colour and depth formats.
    pub fn new(
        device: &wgpu::Device,
        target: wgpu::TextureFormat,
        depth: Option<wgpu::TextureFormat>,
    ) -> MeshRenderer {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("mesh.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("shaders/mesh.wgsl").into()),
        });
        let bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("mesh uniforms"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("mesh"),
            bind_group_layouts: &[Some(&bgl)],
            immediate_size: 0,
        });
        let build = |pass: PassKind| pipeline(device, &layout, &shader, target, depth, pass);
        let pipeline = build(PassKind::Mesh);
        let warp_pipeline = build(PassKind::Warp);
        let fade_pipeline = build(PassKind::Fade);
        let glow_pipeline = build(PassKind::StrokeGlow);
        let line_pipeline = build(PassKind::Strokes);
        let edge_pipeline = build(PassKind::Edges);
        let views = (0..VIEWS)
            .map(|_| {
                let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("mesh uniforms"),
                    size: std::mem::size_of::<MeshUniforms>() as u64,
                    usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("mesh uniforms"),
                    layout: &bgl,
                    entries: &[wgpu::BindGroupEntry {
                        binding: 0,
                        resource: uniforms.as_entire_binding(),
                    }],
                });
                (uniforms, bind_group)
            })
            .collect();
        MeshRenderer {
            pipeline,
            warp_pipeline,
            fade_pipeline,
            glow_pipeline,
            line_pipeline,
            edge_pipeline,
            views,
            slots: (0..SLOTS).map(|_| Geometry::default()).collect(),
        }
    }

    /// Writes this frame's uniforms for view `view` (0: main, 1: mirrored, 2: compared)
    /// and uploads `upload` into geometry slot `slot` when its version is new (views
    /// share a slot's geometry).
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        view: usize,
        slot: usize,
        uniforms: &MeshUniforms,
        upload: Option<Upload>,
    ) {
        let (buf, _) = &self.views[view.min(VIEWS - 1)];
        queue.write_buffer(buf, 0, bytemuck::bytes_of(uniforms));
        let Some(up) = upload else { return };
        let g = &mut self.slots[slot.min(SLOTS - 1)];
        if up.version == g.uploaded {
            return;
        }
        *g = Geometry {
            count: up.triangles.len() as u32,
            vertices: vertex_buffer(device, queue, "step mesh", &up.triangles),
            from: (up.from.len() == up.triangles.len())
                .then(|| vertex_buffer(device, queue, "warp starts", &up.from))
                .flatten(),
            fading_count: up.fading.len() as u32,
            fading: vertex_buffer(device, queue, "fading faces", &up.fading),
            line_count: up.lines.len() as u32,
            lines: vertex_buffer(device, queue, "strokes", &up.lines),
            edge_count: up.edges.len() as u32,
            edges: vertex_buffer(device, queue, "edges", &up.edges),
            uploaded: up.version,
        };
    }

    /// Draws slot `slot`'s mesh (warping while `warping`), its fading faces, its edges
    /// (once the warp is over), then its strokes, as view `view` sees them.
    pub fn paint(
        &self,
        pass: &mut wgpu::RenderPass<'static>,
        view: usize,
        slot: usize,
        warping: bool,
    ) {
        let g = &self.slots[slot.min(SLOTS - 1)];
        pass.set_bind_group(0, &self.views[view.min(VIEWS - 1)].1, &[]);
        if let Some(vb) = &g.vertices {
            match (&g.from, warping) {
                (Some(from), true) => {
                    pass.set_pipeline(&self.warp_pipeline);
                    pass.set_vertex_buffer(1, from.slice(..));
                }
                _ => pass.set_pipeline(&self.pipeline),
            }
            pass.set_vertex_buffer(0, vb.slice(..));
            pass.draw(0..g.count, 0..1);
        }
        if let (Some(fb), true) = (&g.fading, warping) {
            pass.set_pipeline(&self.fade_pipeline);
            pass.set_vertex_buffer(0, fb.slice(..));
            pass.draw(0..g.fading_count, 0..1);
        }
        if let (Some(eb), false) = (&g.edges, warping) {
            pass.set_pipeline(&self.edge_pipeline);
            pass.set_vertex_buffer(0, eb.slice(..));
            pass.draw(0..g.edge_count, 0..1);
        }
        if let Some(lb) = &g.lines {
            // Two vertices a segment; six corners a quad, one instance a segment.
            let segments = g.line_count / 2;
            pass.set_vertex_buffer(0, lb.slice(..));
            for p in [&self.glow_pipeline, &self.line_pipeline] {
                pass.set_pipeline(p);
                pass.draw(0..6, 0..segments);
            }
        }
    }
}
