//! What a reader hands over for one snapshot (ALGORITHM.md §1): its polygons, the
//! sidecar's annotation, and what importing it found.

/// One snapshot as a reader hands it over: polygons over local positions.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PolyMesh {
    /// Vertex positions as parsed.
    pub positions: Vec<[f32; 3]>,
    /// Number of corners of each face, in file order.
    pub face_sizes: Vec<u32>,
    /// Corner indices into `positions`, face after face.
    pub indices: Vec<u32>,
}

impl PolyMesh {
    /// Appends a face given by local indices.
    pub fn push_face(&mut self, idx: &[u32]) {
        self.face_sizes.push(idx.len() as u32);
        self.indices.extend_from_slice(idx);
    }
}

/// One brush stroke from a sidecar (ALGORITHM.md §1), in the snapshot's own space.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stroke {
    /// Brush name as recorded (draw, smooth, crease, grab, …; unknown names are kept).
    pub brush: String,
    /// Brush radius in the snapshot's units, when recorded.
    pub radius: Option<f64>,
    /// Stroke path points.
    pub points: Vec<[f64; 3]>,
}

/// The edit that produced a snapshot, from its JSON sidecar.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Annotation {
    /// The tool or operator name.
    pub tool: Option<String>,
    /// Brush strokes.
    pub strokes: Vec<Stroke>,
    /// The artist's view when the snapshot was saved: a world → view matrix, row by row
    /// (Blender's `region_3d.view_matrix`, in the snapshot's own coordinates).
    pub view: Option<[[f64; 4]; 4]>,
}

/// What importing one snapshot found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SnapshotReport {
    /// The entry or file name.
    pub name: String,
    /// Faces kept.
    pub faces: usize,
    /// Faces dropped for having fewer than 3 distinct positions.
    pub dropped_degenerate: usize,
    /// Anything else worth telling the user.
    pub warnings: Vec<String>,
    /// The sidecar, when there was one.
    pub annotation: Option<Annotation>,
}
