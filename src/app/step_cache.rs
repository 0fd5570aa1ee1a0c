//! The selected step as the 3D view draws it (its triangles, edges, strokes and counts),
//! rebuilt only when the step or a display option that changes it changes. The costly
//! part, a step's merged change and its highlight marks, is kept per tree node, and the
//! largest change of each level once it was asked for. [`draw_step`] builds the same
//! thing from scratch: the slow twin the cache is tested against.

use super::command::{Display, Highlight, Rescale};
use super::state::ViewState;
use crate::flow::levels::Levels;
use crate::flow::view::{shown_span, span_delta, Mark, ReplayIndex, StepDelta};
use crate::flow::Session;
use crate::render::step_mesh::{self, StepMesh, StepView, Vertex};
use std::collections::HashMap;

/// What the 3D view draws for the selected step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DrawnStep {
    /// The tree node shown.
    pub node: u32,
    /// Triangles and edges.
    pub mesh: StepMesh,
    /// Brush strokes, two vertices a segment.
    pub strokes: Vec<Vertex>,
    /// Faces the step adds and deletes over its shown span.
    pub added: usize,
    /// See `added`.
    pub deleted: usize,
    /// The step is shown against the initial mesh (it holds it).
    pub from_initial: bool,
}

/// The figures of a drawn step that `status()` reports.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepCounts {
    /// Faces drawn.
    pub faces: usize,
    /// Outline and wireframe segments.
    pub edge_segments: usize,
    /// Brush stroke segments.
    pub stroke_segments: usize,
    /// Faces the step adds over its shown span.
    pub added: usize,
    /// Faces the step deletes over its shown span.
    pub deleted: usize,
    /// The step is shown against the initial mesh.
    pub from_initial: bool,
}

impl DrawnStep {
    /// Its figures.
    pub fn counts(&self) -> StepCounts {
        StepCounts {
            faces: self.mesh.faces,
            edge_segments: self.mesh.edges.len() / 2,
            stroke_segments: self.strokes.len() / 2,
            added: self.added,
            deleted: self.deleted,
            from_initial: self.from_initial,
        }
    }
}

/// What a drawn step depends on besides the summary.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Key {
    node: u32,
    /// The level, when the colours are relative to the level's largest change (the same
    /// node can be a step of several levels).
    level: Option<usize>,
    strokes: bool,
    strokes_kept: u8,
    show: super::command::Show,
    highlight: Highlight,
    rescale: Rescale,
    wireframe: bool,
    warp: bool,
    /// The spatial filter's version.
    selection: Option<u64>,
}

/// The spatial filter's faces, and a number that changes whenever they do.
#[derive(Clone, Copy, Debug)]
pub struct Selection<'a> {
    /// Indexed by face id.
    pub faces: &'a [bool],
    /// Changes with `faces`.
    pub version: u64,
}

impl Key {
    /// Its step.
    pub fn node(&self) -> u32 {
        self.node
    }

    /// The key of step `node` on the row of level `level`.
    pub fn of(node: u32, level: usize, d: &Display, sel: Option<Selection>) -> Key {
        Key {
            selection: sel.map(|s| s.version),
            node,
            level: (d.rescale == Rescale::Level && d.highlight.is_on()).then_some(level),
            strokes: d.strokes,
            strokes_kept: d.strokes_kept,
            show: d.show,
            highlight: d.highlight,
            rescale: d.rescale,
            wireframe: d.wireframe,
            warp: d.warps(),
        }
    }
}

type Change = (StepDelta, Vec<Vec<Mark>>);

/// A step's change over its shown span (a step holding the initial mesh is shown against
/// it) with its highlight marks.
fn change_of(session: &Session, levels: &Levels, index: &ReplayIndex, node: u32) -> Change {
    let sp = shown_span(levels, node);
    let d = span_delta(session, levels, index, sp.lo, sp.hi);
    let m = step_mesh::step_marks(session, &d);
    (d, m)
}

#[allow(clippy::too_many_arguments)]
fn assemble(
    session: &Session,
    levels: &Levels,
    index: &ReplayIndex,
    node: u32,
    change: &Change,
    level_max: Option<f64>,
    display: &Display,
    sel: Option<Selection>,
) -> DrawnStep {
    let span = shown_span(levels, node);
    let mesh = step_mesh::build(
        session,
        index,
        span,
        &change.0,
        &change.1,
        StepView {
            show: display.show,
            highlight: display.highlight,
            global_max: level_max,
            wireframe: display.wireframe,
            selected: sel.map(|s| s.faces),
            warp: display.warps(),
        },
    );
    let strokes = if display.strokes {
        step_mesh::stroke_lines(session, levels, node, display.strokes_kept as f64 / 100.0)
    } else {
        Vec::new()
    };
    DrawnStep {
        node,
        mesh,
        strokes,
        added: change.0.added.len(),
        deleted: change.0.deleted.len(),
        from_initial: span.from_initial,
    }
}

/// The selected step, drawn from scratch (no cache): the twin of [`StepCache::update`].
pub fn draw_step(
    session: &Session,
    levels: &Levels,
    index: &ReplayIndex,
    view: &mut ViewState,
    display: &Display,
    sel: Option<Selection>,
) -> DrawnStep {
    let node = view.selected(levels);
    let largest = |nodes: &[u32]| {
        nodes
            .iter()
            .map(|&t| step_mesh::max_magnitude(&change_of(session, levels, index, t).1))
            .fold(0.0, f64::max)
    };
    let level_max = match display.rescale {
        _ if !display.highlight.is_on() => None,
        Rescale::Step => None,
        Rescale::Level => {
            let row = view.row;
            Some(largest(view.row_nodes(levels, row)))
        }
        Rescale::Session => Some(largest(&levels.level(levels.num_levels()))),
    };
    let change = change_of(session, levels, index, node);
    assemble(
        session, levels, index, node, &change, level_max, display, sel,
    )
}

/// The selected step of one summary, cached (make a new one for a new summary).
#[derive(Default)]
pub struct StepCache {
    changes: HashMap<u32, Change>,
    /// Largest change of each level (by its number of steps), for "this level" colours.
    level_max: HashMap<usize, f64>,
    /// Largest change of any single edit, for "whole session" colours.
    session_max: Option<f64>,
    last: Option<Key>,
}

impl StepCache {
    /// An empty cache.
    pub fn new() -> StepCache {
        StepCache::default()
    }

    /// The selected step when it is not the one last returned (`None`: nothing to redraw).
    pub fn update(
        &mut self,
        session: &Session,
        levels: &Levels,
        index: &ReplayIndex,
        view: &mut ViewState,
        display: &Display,
        sel: Option<Selection>,
    ) -> Option<DrawnStep> {
        let node = view.selected(levels);
        let level = view.rows.get(view.row).copied().unwrap_or(1);
        let key = Key::of(node, level, display, sel);
        if self.last == Some(key) {
            return None;
        }
        self.last = Some(key);
        Some(self.draw(session, levels, index, node, level, display, sel))
    }

    /// Step `node` as drawn on the row of level `level` (the number of its steps), from
    /// the kept changes, whether or not it was the one last returned (the worker draws
    /// what the page asks for).
    #[allow(clippy::too_many_arguments)]
    pub fn draw(
        &mut self,
        session: &Session,
        levels: &Levels,
        index: &ReplayIndex,
        node: u32,
        level: usize,
        display: &Display,
        sel: Option<Selection>,
    ) -> DrawnStep {
        let changes = &mut self.changes;
        let mut largest = |nodes: &[u32]| {
            nodes
                .iter()
                .map(|&t| {
                    let c = changes
                        .entry(t)
                        .or_insert_with(|| change_of(session, levels, index, t));
                    step_mesh::max_magnitude(&c.1)
                })
                .fold(0.0, f64::max)
        };
        let level_max = match display.rescale {
            _ if !display.highlight.is_on() => None,
            Rescale::Step => None,
            Rescale::Level => Some(
                *self
                    .level_max
                    .entry(level)
                    .or_insert_with(|| largest(&levels.level(level))),
            ),
            Rescale::Session => Some(
                *self
                    .session_max
                    .get_or_insert_with(|| largest(&levels.level(levels.num_levels()))),
            ),
        };
        let change = self
            .changes
            .entry(node)
            .or_insert_with(|| change_of(session, levels, index, node));
        assemble(
            session, levels, index, node, change, level_max, display, sel,
        )
    }

    /// The change of step `node` when its marks are to be made elsewhere (the page's
    /// worker) before [`update`](Self::update) draws it. None when the cache holds it, and
    /// where the colours are scaled to the level or the session: those need other steps'
    /// marks too, and `update` makes them all itself.
    pub fn wanted(
        &self,
        session: &Session,
        levels: &Levels,
        index: &ReplayIndex,
        node: u32,
        display: &Display,
    ) -> Option<StepDelta> {
        if display.highlight.is_on() && display.rescale != Rescale::Step {
            return None;
        }
        if self.changes.contains_key(&node) {
            return None;
        }
        let sp = shown_span(levels, node);
        Some(span_delta(session, levels, index, sp.lo, sp.hi))
    }

    /// Keeps the change of `node` with marks made elsewhere (see [`wanted`](Self::wanted)).
    pub fn insert(&mut self, node: u32, delta: StepDelta, marks: Vec<Vec<Mark>>) {
        self.changes.insert(node, (delta, marks));
    }

    /// The next [`update`](Self::update) returns the step even if it is unchanged.
    pub fn redraw(&mut self) {
        self.last = None;
    }

    /// The corners of the faces the step `node` adds and deletes (its edit, to centre
    /// on), once it was drawn; read from the kept change, so only when asked for.
    pub fn edit_corners(&self, session: &Session, node: u32) -> Option<Vec<glam::Vec3>> {
        let (delta, _) = self.changes.get(&node)?;
        Some(
            delta
                .added
                .iter()
                .chain(&delta.deleted)
                .flat_map(|&i| session.face_vertices(session.face_of(i)))
                .map(|&v| session.position(v).as_vec3())
                .collect(),
        )
    }

    /// Tree nodes whose change is kept.
    pub fn cached_nodes(&self) -> usize {
        self.changes.len()
    }
}

/// The faces on screen for `node` (as `show` shows it), indexed by face id: what a pick
/// may hit.
pub fn drawn_faces(
    session: &Session,
    levels: &Levels,
    index: &ReplayIndex,
    node: u32,
    show: super::command::Show,
) -> Vec<bool> {
    let span = shown_span(levels, node);
    let delta = if show == super::command::Show::Change {
        span_delta(session, levels, index, span.lo, span.hi)
    } else {
        StepDelta::default()
    };
    let mut out = vec![false; session.num_faces()];
    for i in show.faces(index, span, &delta) {
        out[session.face_of(i) as usize] = true;
    }
    out
}
