//! The triangles to draw for one summarized step (ALGORITHM.md §9): the mesh after the step (or
//! before it), its added faces highlighted — green where the step deleted nothing, a gold
//! intensity for the magnitude of change — and the faces about to be deleted tinted in
//! the "before" view. Pure CPU work, shared by every renderer.

use crate::flow::levels::Levels;
use crate::flow::view::{
    highlight, shown_span, span_delta, Mark, ReplayIndex, ShownSpan, StepDelta,
};
use crate::flow::Session;
use bytemuck::{Pod, Zeroable};

/// One vertex. Keep in sync with `VertexIn` in `shaders/mesh.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    /// Position in normalized session space.
    pub pos: [f32; 3],
    /// Face normal (unit).
    pub normal: [f32; 3],
    /// Linear RGB; for mesh triangles the alpha is not opacity but the weight of the
    /// "change" matcap in [`Highlight::Matcap`] (0 elsewhere is ignored by the shader).
    pub color: [f32; 4],
}

/// How a step's change is coloured (paper Fig. 5).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
pub enum Highlight {
    /// No colouring.
    Off,
    /// Neutral to gold by the size of the change (the page's default).
    #[default]
    Gold,
    /// Grey → yellow → white.
    Gyw,
    /// A multi-colour ramp: blue → cyan → green → yellow → red.
    Multi,
    /// Blue where the surface moved outward, orange where it moved inward.
    Signed,
    /// Two matcaps (clay, and a glossy gold) blended by the size of the change.
    Matcap,
}

impl Highlight {
    /// Every mode, in the order the settings list them.
    pub const ALL: [Highlight; 6] = [
        Highlight::Gold,
        Highlight::Gyw,
        Highlight::Multi,
        Highlight::Signed,
        Highlight::Matcap,
        Highlight::Off,
    ];

    /// The name `threedflow.set` and `status()` use.
    pub fn name(self) -> &'static str {
        match self {
            Highlight::Off => "off",
            Highlight::Gold => "gold",
            Highlight::Gyw => "gyw",
            Highlight::Multi => "multi",
            Highlight::Signed => "signed",
            Highlight::Matcap => "matcap",
        }
    }

    /// The mode named `name`.
    pub fn from_name(name: &str) -> Option<Highlight> {
        Highlight::ALL.into_iter().find(|h| h.name() == name)
    }

    /// What the settings call it.
    pub fn label(self) -> &'static str {
        match self {
            Highlight::Off => "off",
            Highlight::Gold => "gold",
            Highlight::Gyw => "grey, yellow, white",
            Highlight::Multi => "rainbow",
            Highlight::Signed => "out blue, in orange",
            Highlight::Matcap => "two matcaps",
        }
    }

    /// True unless off.
    pub fn is_on(self) -> bool {
        self != Highlight::Off
    }

    /// The colour of a moved corner at strength `t` (0..=1), moved outward (`d > 0`) or
    /// inward; with its matcap weight in alpha.
    pub fn moved(self, t: f32, outward: bool) -> [f32; 4] {
        let c = match self {
            Highlight::Off => NEUTRAL,
            Highlight::Gold => lerp(NEUTRAL, GOLD, t),
            Highlight::Gyw => ramp(&[NEUTRAL, YELLOW, WHITE], t),
            Highlight::Multi => ramp(&MULTI, t),
            Highlight::Signed => lerp(NEUTRAL, if outward { OUTWARD } else { INWARD }, t),
            Highlight::Matcap => NEUTRAL,
        };
        let w = if self == Highlight::Matcap { t } else { 0.0 };
        [c[0], c[1], c[2], w]
    }
}

/// Which mesh of a step the view shows: the paper's previous-mesh, delta-only and
/// current-mesh views.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
pub enum Show {
    /// The mesh before the step, what it deletes in red.
    Before,
    /// Only what the step changed: the faces it adds (the faces it deletes when it adds
    /// none), the outline of what it deleted.
    Change,
    /// The mesh after the step, what it adds highlighted.
    #[default]
    After,
}

impl Show {
    /// Every view, in the order the 3D view's buttons list them.
    pub const ALL: [Show; 3] = [Show::Before, Show::Change, Show::After];

    /// The name `threedflow.set({show})` and `status().show` use.
    pub fn name(self) -> &'static str {
        match self {
            Show::Before => "before",
            Show::Change => "change",
            Show::After => "after",
        }
    }

    /// The view named `name`.
    pub fn from_name(name: &str) -> Option<Show> {
        Show::ALL.into_iter().find(|s| s.name() == name)
    }

    /// What its button says.
    pub fn label(self) -> &'static str {
        match self {
            Show::Before => "Before",
            Show::Change => "Change",
            Show::After => "After",
        }
    }

    /// Its button's tooltip.
    pub fn tip(self) -> &'static str {
        match self {
            Show::Before => "The mesh before the selected step, what it removes in red",
            Show::Change => "Only what the selected step changed: the faces it adds, the outline of those it removed",
            Show::After => "The mesh after the selected step",
        }
    }

    /// The faces drawn: those live before or after the step, or its change alone.
    pub fn faces(self, index: &ReplayIndex, span: ShownSpan, delta: &StepDelta) -> Vec<u32> {
        match self {
            Show::Before => index.live_after(span.lo),
            Show::After => index.live_after(span.hi),
            Show::Change if delta.added.is_empty() => delta.deleted.clone(),
            Show::Change => delta.added.clone(),
        }
    }

    /// The faces drawn are the step's deleted ones (coloured as such).
    pub fn shows_deleted(self, delta: &StepDelta) -> bool {
        self == Show::Before || (self == Show::Change && delta.added.is_empty())
    }
}

/// A colour outside the spatial filter's selection: desaturated and darker (no matcap).
pub fn greyed(c: [f32; 4]) -> [f32; 4] {
    let l = 0.3 * c[0] + 0.59 * c[1] + 0.11 * c[2];
    let g = |v: f32| (l + (v - l) * 0.15) * 0.55;
    [g(c[0]), g(c[1]), g(c[2]), 0.0]
}

/// `t` (0..=1) along the piecewise-linear ramp through `stops`.
fn ramp(stops: &[[f32; 4]], t: f32) -> [f32; 4] {
    let x = t.clamp(0.0, 1.0) * (stops.len() - 1) as f32;
    let i = (x.floor() as usize).min(stops.len() - 2);
    lerp(stops[i], stops[i + 1], x - i as f32)
}

/// Base surface colour.
pub const NEUTRAL: [f32; 4] = [0.70, 0.71, 0.74, 1.0];
/// Faces added where nothing was deleted.
pub const ADDED: [f32; 4] = [0.30, 0.78, 0.36, 1.0];
/// Full-magnitude change.
pub const GOLD: [f32; 4] = [1.00, 0.72, 0.08, 1.0];
/// Faces the step deletes (before view), and the outline of where they were (after).
pub const DELETED: [f32; 4] = [0.86, 0.30, 0.28, 1.0];
/// Outline of the step's added faces.
pub const OUTLINE: [f32; 4] = [1.00, 0.80, 0.20, 1.0];
/// The yellow and white of the grey → yellow → white ramp.
pub const YELLOW: [f32; 4] = [1.00, 0.86, 0.10, 1.0];
/// See [`YELLOW`].
pub const WHITE: [f32; 4] = [1.00, 1.00, 0.97, 1.0];
/// The multi-colour ramp.
pub const MULTI: [[f32; 4]; 5] = [
    [0.20, 0.35, 0.95, 1.0],
    [0.10, 0.80, 0.90, 1.0],
    [0.25, 0.85, 0.30, 1.0],
    [1.00, 0.85, 0.10, 1.0],
    [0.95, 0.20, 0.15, 1.0],
];
/// Surface moved outward (signed mode).
pub const OUTWARD: [f32; 4] = [0.15, 0.45, 1.00, 1.0];
/// Surface moved inward (signed mode).
pub const INWARD: [f32; 4] = [1.00, 0.50, 0.05, 1.0];
/// Wireframe edges.
pub const WIRE: [f32; 4] = [0.12, 0.13, 0.15, 0.85];
/// The least gold an added face that moved gets, so that a change of topology that
/// keeps the shape (inset, loop cut, subdivide, triangulate: distance 0) still shows.
pub const MIN_TINT: f32 = 0.3;

/// What to show.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepView<'a> {
    /// The mesh before the step, after it, or its change alone.
    pub show: Show,
    /// How the changes are coloured.
    pub highlight: Highlight,
    /// Rescale magnitudes by this maximum (global), or by the step's own (None: local).
    pub global_max: Option<f64>,
    /// Draw every edge of the mesh.
    pub wireframe: bool,
    /// The spatial filter's faces (indexed by face id): the others are drawn greyed.
    pub selected: Option<&'a [bool]>,
    /// Also build what the step's warp needs ([`StepMesh::from`], [`StepMesh::fading`]).
    pub warp: bool,
}

/// The mesh of a step plus what it was built from.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepMesh {
    /// Triangles, three vertices each.
    pub vertices: Vec<Vertex>,
    /// Faces drawn.
    pub faces: usize,
    /// Largest |magnitude| among the step's added vertices (0 when none).
    pub max_magnitude: f64,
    /// Line segments (two vertices each), depth-tested: the outline of the step's added
    /// faces (and, after the step, of where its deleted faces were), and the wireframe.
    pub edges: Vec<Vertex>,
    /// With [`StepView::warp`]: where each of `vertices` starts as the step plays (an
    /// added face's corner at the nearest point of the surface the step deleted, every
    /// other vertex where it is); empty otherwise.
    pub from: Vec<[f32; 3]>,
    /// With [`StepView::warp`], after the step: the triangles of the faces it deleted,
    /// which fade out as it plays.
    pub fading: Vec<Vertex>,
}

fn lerp(a: [f32; 4], b: [f32; 4], t: f32) -> [f32; 4] {
    [0, 1, 2, 3].map(|k| a[k] + (b[k] - a[k]) * t)
}

/// The per-corner marks of a step (cached by callers: this is the costly part).
pub fn step_marks(session: &Session, delta: &StepDelta) -> Vec<Vec<Mark>> {
    highlight(session, delta)
}

/// Largest |magnitude| in a set of marks.
pub fn max_magnitude(marks: &[Vec<Mark>]) -> f64 {
    marks
        .iter()
        .flatten()
        .map(|m| match m {
            Mark::Moved(d) => d.abs(),
            Mark::Added => 0.0,
        })
        .fold(0.0, f64::max)
}

/// Builds the triangles of a step shown over `span` (see [`shown_span`]), whose merged
/// delta is `delta` with highlight `marks`.
pub fn build(
    session: &Session,
    index: &ReplayIndex,
    span: ShownSpan,
    delta: &StepDelta,
    marks: &[Vec<Mark>],
    view: StepView<'_>,
) -> StepMesh {
    let live = view.show.faces(index, span, delta);
    let before = view.show.shows_deleted(delta);
    let local_max = max_magnitude(marks);
    let scale = view.global_max.unwrap_or(local_max);
    // Per-instance highlight lookup.
    let mut special: rustc_hash::FxHashMap<u32, usize> = rustc_hash::FxHashMap::default();
    if view.highlight.is_on() {
        special.reserve(if before {
            delta.deleted.len()
        } else {
            delta.added.len()
        });
        if before {
            for (k, &i) in delta.deleted.iter().enumerate() {
                special.insert(i, k);
            }
        } else {
            for (k, &i) in delta.added.iter().enumerate() {
                special.insert(i, k);
            }
        }
    }
    let warp = view.warp && !before;
    let starts = if warp {
        crate::flow::view::warp_starts(session, delta)
    } else {
        Vec::new()
    };
    let added_at: rustc_hash::FxHashMap<u32, usize> = if warp {
        delta
            .added
            .iter()
            .enumerate()
            .map(|(k, &i)| (i, k))
            .collect()
    } else {
        Default::default()
    };
    let mut out = StepMesh {
        vertices: Vec::with_capacity(live.len() * 6),
        faces: live.len(),
        max_magnitude: local_max,
        edges: Vec::new(),
        from: Vec::new(),
        fading: Vec::new(),
    };
    for &inst in &live {
        let f = session.face_of(inst);
        let verts = session.face_vertices(f);
        let p = |k: usize| session.position(verts[k]).as_vec3();
        let n = crate::flow::view::newell_normal(session, f)
            .as_vec3()
            .normalize_or_zero();
        // The direction of a face's largest move (outward when it has none).
        let face_outward = |idx: usize| {
            marks.get(idx).is_none_or(|m| {
                m.iter()
                    .filter_map(|k| match k {
                        Mark::Moved(d) => Some(*d),
                        Mark::Added => None,
                    })
                    .max_by(|a, b| a.abs().total_cmp(&b.abs()))
                    .is_none_or(|d| d >= 0.0)
            })
        };
        // Colours other than a moved corner's carry no matcap weight.
        let plain = |c: [f32; 4]| [c[0], c[1], c[2], 0.0];
        // Looked up once a face (the corners are many), and no `f64::min` / `f32::max`
        // below: on wasm32 each is a call (libm's NaN rule), per corner.
        let marked = special.get(&inst).copied();
        let corner_color = |k: usize| -> [f32; 4] {
            match marked {
                None => plain(NEUTRAL),
                Some(_) if before => plain(DELETED),
                Some(idx) => match marks.get(idx).and_then(|m| m.get(k)) {
                    Some(Mark::Added) | None => plain(ADDED),
                    Some(Mark::Moved(d)) => {
                        let t = if scale > 0.0 {
                            crate::flow::geometry::min(d.abs() / scale, 1.0) as f32
                        } else {
                            0.0
                        };
                        let tint = t.sqrt();
                        let tint = if tint > MIN_TINT { tint } else { MIN_TINT };
                        // A corner left on the old surface takes its face's direction.
                        let outward = if *d != 0.0 {
                            *d > 0.0
                        } else {
                            face_outward(idx)
                        };
                        view.highlight.moved(tint, outward)
                    }
                },
            }
        };
        let outside = view.selected.is_some_and(|sel| !sel[f as usize]);
        let start = added_at.get(&inst).map(|&k| &starts[k]);
        for k in 1..verts.len() - 1 {
            for c in [0, k, k + 1] {
                let color = corner_color(c);
                out.vertices.push(Vertex {
                    pos: p(c).to_array(),
                    normal: n.to_array(),
                    color: if outside { greyed(color) } else { color },
                });
                if warp {
                    out.from.push(match start {
                        Some(st) => st[c].as_vec3().to_array(),
                        None => p(c).to_array(),
                    });
                }
            }
        }
    }
    if warp && view.show == Show::After {
        for &inst in &delta.deleted {
            let f = session.face_of(inst);
            let verts = session.face_vertices(f);
            let n = crate::flow::view::newell_normal(session, f)
                .as_vec3()
                .normalize_or_zero();
            let outside = view.selected.is_some_and(|sel| !sel[f as usize]);
            let color = if outside { greyed(NEUTRAL) } else { NEUTRAL };
            for k in 1..verts.len() - 1 {
                for c in [0, k, k + 1] {
                    out.fading.push(Vertex {
                        pos: session.position(verts[c]).as_vec3().to_array(),
                        normal: n.to_array(),
                        color,
                    });
                }
            }
        }
    }
    if view.wireframe {
        push_edges(session, &live, &mut out.edges, WIRE, false);
    }
    if view.highlight.is_on() {
        if view.show == Show::Before {
            push_edges(session, &delta.deleted, &mut out.edges, DELETED, true);
        } else {
            push_edges(session, &delta.deleted, &mut out.edges, DELETED, true);
            let all = view.wireframe;
            push_edges(session, &delta.added, &mut out.edges, OUTLINE, !all);
        }
    }
    out
}

/// Appends the edges of the faces of `instances` as line segments, each edge once, in
/// the order of their vertex ids; with `boundary_only`, only the edges of one face of the
/// set (the region's outline). The edges are sorted rather than counted in a hash table:
/// at the paper's scale a step's outline has hundreds of thousands of them.
fn push_edges(
    session: &Session,
    instances: &[u32],
    out: &mut Vec<Vertex>,
    color: [f32; 4],
    boundary_only: bool,
) {
    let mut keys: Vec<u64> = Vec::with_capacity(4 * instances.len());
    for &inst in instances {
        let v = session.face_vertices(session.face_of(inst));
        for k in 0..v.len() {
            let (a, b) = (v[k], v[(k + 1) % v.len()]);
            keys.push(((a.min(b) as u64) << 32) | a.max(b) as u64);
        }
    }
    keys.sort_unstable();
    for run in keys.chunk_by(|a, b| a == b) {
        if boundary_only && run.len() != 1 {
            continue;
        }
        for v in [(run[0] >> 32) as u32, run[0] as u32] {
            out.push(Vertex {
                pos: session.position(v).as_vec3().to_array(),
                normal: [0.0, 0.0, 1.0],
                color,
            });
        }
    }
}

/// Stroke colour by brush (the paper's): pulling blue, smoothing cyan, creasing orange,
/// grabbing/nudging pink, anything else neutral.
pub fn brush_color(brush: &str) -> [f32; 4] {
    let b = brush.to_ascii_lowercase();
    if b.contains("smooth") {
        [0.20, 0.90, 0.95, 0.9]
    } else if b.contains("crease") || b.contains("pinch") {
        [1.00, 0.55, 0.10, 0.9]
    } else if b.contains("grab")
        || b.contains("nudge")
        || b.contains("snake")
        || b.contains("thumb")
    {
        [1.00, 0.40, 0.75, 0.9]
    } else if b.contains("draw")
        || b.contains("pull")
        || b.contains("clay")
        || b.contains("layer")
        || b.contains("inflate")
        || b.contains("blob")
    {
        [0.30, 0.50, 1.00, 0.9]
    } else {
        [0.80, 0.80, 0.80, 0.9]
    }
}

/// Line segments (pairs of vertices) of the brush strokes of the original deltas a node
/// holds, in normalized space; with `keep` below 1, only that fraction of the deltas with
/// strokes keep theirs, those that change the mesh most ([`kept_annotations`]).
///
/// [`kept_annotations`]: crate::flow::view::kept_annotations
pub fn stroke_lines(session: &Session, levels: &Levels, node: u32, keep: f64) -> Vec<Vertex> {
    let mut out = Vec::new();
    let kept = if keep >= 1.0 {
        levels.deltas(node).to_vec()
    } else {
        crate::flow::view::kept_annotations(session, levels.deltas(node), keep)
    };
    for &d in &kept {
        let Some(ann) = session.annotation(d as usize) else {
            continue;
        };
        for stroke in &ann.strokes {
            let color = brush_color(&stroke.brush);
            let pts: Vec<[f32; 3]> = stroke
                .points
                .iter()
                .map(|p| {
                    session
                        .normalize(glam::DVec3::from(*p))
                        .as_vec3()
                        .to_array()
                })
                .collect();
            for w in pts.windows(2) {
                for p in w {
                    out.push(Vertex {
                        pos: *p,
                        normal: [0.0, 0.0, 1.0],
                        color,
                    });
                }
            }
        }
    }
    out
}

/// Convenience: the shown span, delta, marks and mesh for a node in one call.
pub fn build_node(
    session: &Session,
    levels: &Levels,
    index: &ReplayIndex,
    node: u32,
    view: StepView<'_>,
) -> StepMesh {
    let span = shown_span(levels, node);
    let delta = span_delta(session, levels, index, span.lo, span.hi);
    let marks = if view.highlight.is_on() {
        step_marks(session, &delta)
    } else {
        Vec::new()
    };
    build(session, index, span, &delta, &marks, view)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flow::view::tests::session;
    use crate::synth::SynthConfig;
    use std::collections::BTreeMap;

    /// The edges drawn for a set of faces, against counting each face's edges in an
    /// ordered map: every edge once, and with `boundary_only` those of one face alone.
    #[test]
    fn edges_match_counting_them() {
        for seed in [2, 9, 17] {
            let s = session(SynthConfig::mixed(seed, 6, 12));
            for d in 0..s.num_deltas() {
                for set in [s.added(d), s.deleted(d)] {
                    let mut count: BTreeMap<(u32, u32), usize> = BTreeMap::new();
                    for &i in set {
                        let v = s.face_vertices(s.face_of(i));
                        for k in 0..v.len() {
                            let (a, b) = (v[k], v[(k + 1) % v.len()]);
                            *count.entry((a.min(b), a.max(b))).or_default() += 1;
                        }
                    }
                    for boundary in [false, true] {
                        let mut out = Vec::new();
                        push_edges(&s, set, &mut out, OUTLINE, boundary);
                        let want: Vec<[f32; 3]> = (count.iter())
                            .filter(|(_, &n)| !boundary || n == 1)
                            .flat_map(|(&(a, b), _)| [a, b])
                            .map(|v| s.position(v).as_vec3().to_array())
                            .collect();
                        let got: Vec<[f32; 3]> = out.iter().map(|v| v.pos).collect();
                        assert_eq!(got, want, "seed {seed}, delta {d}, boundary {boundary}");
                    }
                }
            }
        }
    }
}
