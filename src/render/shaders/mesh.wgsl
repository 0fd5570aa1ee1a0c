// The mesh pipeline: lit (headlight Lambert + ambient) or matcap-style shading of flat
// faces with per-corner colours. Keep `Uniforms` in sync with `MeshUniforms` in
// src/render/mesh_renderer.rs and `VertexIn` with `Vertex` in src/render/step_mesh.rs.

struct Uniforms {
    clip_from_world: mat4x4<f32>,
    view_from_world: mat4x4<f32>,
    // x: shading mode (0 lit, 1 matcap); y: 1 blends the "change" matcap in by the
    // vertex colour's alpha (the Matcap highlight); zw: the view's size in pixels (for
    // stroke widths).
    params: vec4<f32>,
    // x: how far the step's warp has played (0: its start, 1: the mesh after it).
    warp: vec4<f32>,
};

@group(0) @binding(0) var<uniform> u: Uniforms;

struct VertexIn {
    @location(0) pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal_view: vec3<f32>,
    @location(1) color: vec4<f32>,
};

fn transform(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = u.clip_from_world * vec4<f32>(v.pos, 1.0);
    out.normal_view = (u.view_from_world * vec4<f32>(v.normal, 0.0)).xyz;
    out.color = v.color;
    return out;
}

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    return transform(v);
}

// The mesh as a step plays: each vertex on its way from where it starts (an added
// face's corner at the nearest point of the surface the step deleted) to its place.
struct WarpIn {
    @location(0) pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
    @location(3) start: vec3<f32>,
};

@vertex
fn vs_warp(v: WarpIn) -> VertexOut {
    let t = clamp(u.warp.x, 0.0, 1.0);
    // Ease in and out.
    let e = t * t * (3.0 - 2.0 * t);
    var w: VertexIn;
    w.pos = mix(v.start, v.pos, e);
    w.normal = v.normal;
    w.color = v.color;
    return transform(w);
}

// Outline and wireframe: the mesh's own edges, pulled a little towards the eye so that
// the depth test keeps them on top of the faces they bound and hides those behind.
@vertex
fn vs_edge(v: VertexIn) -> VertexOut {
    var out = transform(v);
    out.clip.z = out.clip.z - 0.00001 * out.clip.w;
    return out;
}

fn shaded(in: VertexOut, front: bool) -> vec3<f32> {
    var n = normalize(in.normal_view);
    if (!front) {
        n = -n;
    }
    var shade: f32;
    if (u.params.x < 0.5) {
        // Headlight from slightly above the eye.
        let l = normalize(vec3<f32>(0.3, 0.5, 1.0));
        shade = 0.25 + 0.75 * max(dot(n, l), 0.0);
    } else {
        // Matcap-like: brightness from the view-space normal, with a soft rim.
        let rim = pow(1.0 - max(n.z, 0.0), 3.0);
        shade = 0.35 + 0.55 * (0.5 + 0.5 * n.y) * max(n.z, 0.0) + 0.35 * rim;
    }
    var rgb = in.color.rgb * shade;
    if (u.params.y > 0.5) {
        // Two matcaps: the surface as clay (above), and where it changed a glossy gold
        // one (a warm base, a tight highlight towards the upper light, a bright rim),
        // blended by how much it changed.
        let h = normalize(vec3<f32>(-0.35, 0.55, 1.0));
        let spec = pow(max(dot(n, h), 0.0), 24.0);
        let rim = pow(1.0 - max(n.z, 0.0), 2.0);
        let gold = vec3<f32>(0.95, 0.62, 0.12) * (0.35 + 0.65 * max(n.z, 0.0))
            + vec3<f32>(1.0, 0.95, 0.8) * spec + vec3<f32>(0.9, 0.5, 0.1) * 0.5 * rim;
        rgb = mix(rgb, gold, clamp(in.color.a, 0.0, 1.0));
    }
    return rgb;
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    return vec4<f32>(shaded(in, front), 1.0);
}

// The faces a step deletes, fading out as it plays.
@fragment
fn fs_fade(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let t = clamp(u.warp.x, 0.0, 1.0);
    return vec4<f32>(shaded(in, front), 1.0 - t);
}

// Brush strokes as screen-space quads of a real width (WebGL2 and WebGPU draw 1-px lines
// only), in two passes as the paper draws them: a thick translucent band without depth
// test (seen through the mesh), then a thin opaque line with depth test. One instance a
// segment (its two ends and colour), six vertices a quad.
struct SegmentIn {
    @location(0) a: vec3<f32>,
    @location(1) b: vec3<f32>,
    @location(2) color: vec4<f32>,
};

fn stroke_quad(s: SegmentIn, corner: u32, width_px: f32, pull: f32) -> VertexOut {
    let ca = u.clip_from_world * vec4<f32>(s.a, 1.0);
    let cb = u.clip_from_world * vec4<f32>(s.b, 1.0);
    let wa = max(ca.w, 1e-5);
    let wb = max(cb.w, 1e-5);
    let size = max(u.params.zw, vec2<f32>(1.0, 1.0));
    // The segment's direction on screen, in pixels.
    let pa = ca.xy / wa * size * 0.5;
    let pb = cb.xy / wb * size * 0.5;
    var d = pb - pa;
    if (length(d) < 1e-6) {
        d = vec2<f32>(1.0, 0.0);
    }
    d = normalize(d);
    let n = vec2<f32>(-d.y, d.x);
    // Corners 0..5: (a−, a+, b−) and (b−, a+, b+).
    var at_b = false;
    var side = -1.0;
    switch corner {
        case 0u: { at_b = false; side = -1.0; }
        case 1u: { at_b = false; side = 1.0; }
        case 2u: { at_b = true; side = -1.0; }
        case 3u: { at_b = true; side = -1.0; }
        case 4u: { at_b = false; side = 1.0; }
        default: { at_b = true; side = 1.0; }
    }
    var c = ca;
    if (at_b) {
        c = cb;
    }
    let offset = n * side * width_px * 0.5 / (size * 0.5);
    var out: VertexOut;
    out.clip = vec4<f32>(c.xy + offset * c.w, c.z - pull * c.w, c.w);
    out.normal_view = vec3<f32>(0.0, 0.0, 1.0);
    out.color = s.color;
    return out;
}

@vertex
fn vs_stroke_glow(s: SegmentIn, @builtin(vertex_index) corner: u32) -> VertexOut {
    return stroke_quad(s, corner, 7.0, 0.0);
}

@vertex
fn vs_stroke(s: SegmentIn, @builtin(vertex_index) corner: u32) -> VertexOut {
    return stroke_quad(s, corner, 2.5, 0.0002);
}

@fragment
fn fs_stroke_glow(in: VertexOut) -> @location(0) vec4<f32> {
    return vec4<f32>(in.color.rgb, 0.3);
}

// Strokes' thin lines and edges (depth-tested): flat colour.
@fragment
fn fs_line(in: VertexOut) -> @location(0) vec4<f32> {
    return in.color;
}
