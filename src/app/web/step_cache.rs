//! The selected step's mesh: its change, highlight marks (cached per tree node), the
//! triangles, edges and strokes uploaded to the renderer, and framing them.

use super::*;

impl ThreeFlowApp {
    /// Frames what is drawn: the model fills the view (the step's changes are on it).
    pub(super) fn frame_drawn(&mut self) {
        self.framed += 1;
        let pts: Vec<glam::Vec3> = self.drawn.iter().map(|v| glam::Vec3::from(v.pos)).collect();
        self.camera.frame_points(&pts, self.view_aspect, 0.9);
    }
}

impl ThreeFlowApp {
    pub(super) fn ensure_mesh(&mut self) {
        let Some(loaded) = &mut self.loaded else {
            return;
        };
        let Some(s) = &mut loaded.summary else { return };
        let node = s.view.selected(&s.levels);
        let key = MeshKey {
            node,
            strokes: self.display.strokes,
            before: self.display.before,
            highlight: self.display.highlight,
            global: self.display.level_rescale,
            wireframe: self.display.wireframe,
            generation: self.generation,
        };
        if self.mesh_key == Some(key) {
            return;
        }
        let t0 = now_ms();
        let session = &loaded.session;
        // The step's change over its shown span (a step holding the initial mesh is
        // shown against it), with its highlight marks, cached per node.
        let marks_of = |levels: &Levels, index: &ReplayIndex, t: u32| {
            let sp = shown_span(levels, t);
            let d = span_delta(session, levels, index, sp.lo, sp.hi);
            let m = step_mesh::step_marks(session, &d);
            Rc::new((d, m))
        };
        let entry = s
            .marks
            .entry(node)
            .or_insert_with(|| marks_of(&s.levels, &s.index, node))
            .clone();
        let global_max = if self.display.level_rescale && self.display.highlight {
            let row = s.view.row;
            let nodes = s.view.row_nodes(&s.levels, row).to_vec();
            let (levels, index, marks) = (&s.levels, &s.index, &mut s.marks);
            Some(*s.global_max.entry(row).or_insert_with(|| {
                nodes
                    .iter()
                    .map(|&t| {
                        let e = marks.entry(t).or_insert_with(|| marks_of(levels, index, t));
                        step_mesh::max_magnitude(&e.1)
                    })
                    .fold(0.0, f64::max)
            }))
        } else {
            None
        };
        let span = shown_span(&s.levels, node);
        self.from_initial = span.from_initial;
        let mesh = step_mesh::build(
            session,
            &s.index,
            span,
            &entry.0,
            &entry.1,
            StepView {
                before: self.display.before,
                highlight: self.display.highlight,
                global_max,
                wireframe: self.display.wireframe,
            },
        );
        self.mesh_faces = mesh.faces;
        self.mesh_version += 1;
        self.edge_segments = mesh.edges.len() / 2;
        self.step_counts = (entry.0.added.len(), entry.0.deleted.len());
        let lines = if self.display.strokes {
            step_mesh::stroke_lines(session, &s.levels, node)
        } else {
            Vec::new()
        };
        self.stroke_segments = lines.len() / 2;
        self.drawn = Arc::new(mesh.vertices);
        if let Ok(mut p) = self.pending.lock() {
            *p = Some(crate::render::mesh_renderer::Upload {
                version: self.mesh_version,
                triangles: self.drawn.clone(),
                lines: Arc::new(lines),
                edges: Arc::new(mesh.edges),
            });
        }
        self.mesh_key = Some(key);
        self.mesh_build_ms = Some(now_ms() - t0);
        if self.select_started.is_none() {
            self.select_started = Some(t0);
        }
        if std::mem::take(&mut self.frame_pending) {
            self.frame_drawn();
        }
    }
}
