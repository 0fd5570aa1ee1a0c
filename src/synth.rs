//! Seeded synthetic sessions, for tests and benchmarks: sculpt strokes on a subdivided
//! grid (displacement along a path on the surface), dynamic topology (local subdivision
//! under the stroke), low-poly modelling (extrude, inset, a disconnected part), undo
//! (restores an earlier snapshot exactly) and no-op snapshots. Built in memory at any
//! scale, or written as a zip of OBJ + JSON sidecars.

use crate::flow::{Annotation, PolyMesh, Stroke};
use rustc_hash::FxHashMap;
use std::io::Write;

/// A small deterministic generator (PCG-style LCG), so sessions do not depend on a crate.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// Seeded generator.
    pub fn new(seed: u64) -> Rng {
        Rng(seed
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .wrapping_add(0x2545_F491_4F6C_DD1D))
    }
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        let x = self.0;
        (x ^ (x >> 33)).wrapping_mul(0xff51_afd7_ed55_8ccd) ^ (x >> 29)
    }
    /// Uniform in [0, 1).
    pub fn f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
    /// Uniform in `0..n`.
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }
}

/// The kinds of edit a session is made of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Edit {
    /// Displace vertices near a path (draw brush).
    Sculpt,
    /// Subdivide faces under the stroke, then displace.
    Dyntopo,
    /// Extrude one face along its normal.
    Extrude,
    /// Inset one face.
    Inset,
    /// Add a disconnected cube.
    AddPart,
    /// Restore an earlier snapshot exactly.
    Undo,
    /// Save the same mesh again.
    NoOp,
}

/// What to generate.
#[derive(Clone, Debug)]
pub struct SynthConfig {
    /// Seed.
    pub seed: u64,
    /// Grid resolution of the base mesh (quads per side).
    pub grid: usize,
    /// Number of edits (snapshots after the first).
    pub edits: usize,
    /// Brush radius, in units of the grid's side (which is 1).
    pub radius: f32,
    /// Relative frequency of each edit kind.
    pub mix: Vec<(Edit, u32)>,
    /// Strokes in bursts on separate parts of the model: `(parts, burst)`, each run of
    /// `burst` edits on one of `parts` places around the middle (None: anywhere).
    pub parts: Option<(usize, usize)>,
}

impl SynthConfig {
    /// A small mixed session (every edit kind), for tests.
    pub fn mixed(seed: u64, grid: usize, edits: usize) -> SynthConfig {
        SynthConfig {
            seed,
            grid,
            edits,
            radius: 0.18,
            mix: vec![
                (Edit::Sculpt, 6),
                (Edit::Dyntopo, 1),
                (Edit::Extrude, 2),
                (Edit::Inset, 2),
                (Edit::AddPart, 1),
                (Edit::Undo, 1),
                (Edit::NoOp, 1),
            ],
            parts: None,
        }
    }

    /// Sculpting only, sized so that a stroke touches about `faces_per_edit` faces.
    pub fn sculpt(seed: u64, grid: usize, edits: usize, faces_per_edit: usize) -> SynthConfig {
        // A stroke of length ~3r sweeps ~ (π r² + 6 r²) of the unit square.
        let frac = faces_per_edit as f32 / (grid * grid) as f32;
        SynthConfig {
            seed,
            grid,
            edits,
            radius: (frac / (std::f32::consts::PI + 6.0)).sqrt(),
            mix: vec![(Edit::Sculpt, 20), (Edit::Undo, 1), (Edit::NoOp, 1)],
            parts: None,
        }
    }

    /// Sculpting in bursts: runs of `burst` strokes, each run on one of `parts` separate
    /// places of the model (chosen at random per run), as artists work part by part.
    pub fn parts(seed: u64, grid: usize, edits: usize, parts: usize, burst: usize) -> SynthConfig {
        SynthConfig {
            radius: 0.05,
            mix: vec![(Edit::Sculpt, 1)],
            parts: Some((parts.max(1), burst.max(1))),
            ..SynthConfig::sculpt(seed, grid, edits, 1)
        }
    }
}

#[derive(Clone)]
struct State {
    positions: Vec<[f32; 3]>,
    faces: Vec<Vec<u32>>,
}

impl State {
    fn grid(n: usize) -> State {
        let mut positions = Vec::with_capacity((n + 1) * (n + 1));
        for j in 0..=n {
            for i in 0..=n {
                positions.push([i as f32 / n as f32, j as f32 / n as f32, 0.0]);
            }
        }
        let mut faces = Vec::with_capacity(n * n);
        let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
        for j in 0..n {
            for i in 0..n {
                faces.push(vec![id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        State { positions, faces }
    }

    fn mesh(&self) -> PolyMesh {
        let mut m = PolyMesh {
            positions: self.positions.clone(),
            ..Default::default()
        };
        for f in &self.faces {
            m.push_face(f);
        }
        m
    }
}

/// Generates snapshots one at a time: `(name, mesh, sidecar)`.
pub struct Generator {
    cfg: SynthConfig,
    rng: Rng,
    state: State,
    history: Vec<PolyMesh>,
    step: usize,
}

impl Generator {
    /// Starts a session.
    pub fn new(cfg: SynthConfig) -> Generator {
        let rng = Rng::new(cfg.seed);
        let state = State::grid(cfg.grid.max(1));
        Generator {
            cfg,
            rng,
            state,
            history: Vec::new(),
            step: 0,
        }
    }

    fn pick(&mut self) -> Edit {
        let total: u32 = self.cfg.mix.iter().map(|m| m.1).sum();
        let mut r = (self.rng.next_u64() % total.max(1) as u64) as u32;
        for &(e, w) in &self.cfg.mix {
            if r < w {
                return e;
            }
            r -= w;
        }
        Edit::Sculpt
    }

    fn stroke_path(&mut self) -> Vec<[f32; 2]> {
        let (x, y) = match self.cfg.parts {
            None => (self.rng.f32(), self.rng.f32()),
            Some((parts, burst)) => {
                // The burst's part: one of `parts` places on a circle around the middle.
                let b = (self.step.saturating_sub(1) / burst) as u64;
                let mut h = Rng::new(self.cfg.seed ^ b.wrapping_mul(0x9e37_79b9_7f4a_7c15));
                let part = h.below(parts);
                let a = part as f32 / parts as f32 * std::f32::consts::TAU;
                let jitter = |r: &mut Rng| (r.f32() - 0.5) * 0.08;
                (
                    0.5 + 0.32 * a.cos() + jitter(&mut self.rng),
                    0.5 + 0.32 * a.sin() + jitter(&mut self.rng),
                )
            }
        };
        let ang = self.rng.f32() * std::f32::consts::TAU;
        // On a part, short strokes that stay on it.
        let len = if self.cfg.parts.is_some() { 1.5 } else { 3.0 } * self.cfg.radius;
        (0..8)
            .map(|k| {
                let t = k as f32 / 7.0;
                [x + ang.cos() * len * t, y + ang.sin() * len * t]
            })
            .collect()
    }

    fn sculpt(&mut self, path: &[[f32; 2]], strength: f32) {
        let r = self.cfg.radius;
        let used = self.used_vertices();
        let (mut lo, mut hi) = ([f32::INFINITY; 2], [f32::NEG_INFINITY; 2]);
        for q in path {
            for k in 0..2 {
                lo[k] = lo[k].min(q[k] - r);
                hi[k] = hi[k].max(q[k] + r);
            }
        }
        for (v, p) in self.state.positions.iter_mut().enumerate() {
            if !used[v] || p[0] < lo[0] || p[0] > hi[0] || p[1] < lo[1] || p[1] > hi[1] {
                continue;
            }
            let mut d2 = f32::INFINITY;
            for w in path.windows(2) {
                d2 = d2.min(seg_dist2([p[0], p[1]], w[0], w[1]));
            }
            if d2 < r * r {
                let t = 1.0 - d2.sqrt() / r;
                p[2] += strength * t * t * (3.0 - 2.0 * t);
            }
        }
    }

    fn used_vertices(&self) -> Vec<bool> {
        let mut used = vec![false; self.state.positions.len()];
        for f in &self.state.faces {
            for &v in f {
                used[v as usize] = true;
            }
        }
        used
    }

    fn dyntopo(&mut self, path: &[[f32; 2]]) {
        let r = self.cfg.radius * 0.6;
        let c = path[path.len() / 2];
        let mut mids: FxHashMap<(u32, u32), u32> = FxHashMap::default();
        let mut out = Vec::with_capacity(self.state.faces.len());
        let faces = std::mem::take(&mut self.state.faces);
        for f in faces {
            let cen = centroid(&self.state.positions, &f);
            let d2 = (cen[0] - c[0]).powi(2) + (cen[1] - c[1]).powi(2);
            if d2 >= r * r || f.len() != 4 {
                out.push(f);
                continue;
            }
            let mut mid = |a: u32, b: u32, st: &mut State| -> u32 {
                let key = (a.min(b), a.max(b));
                *mids.entry(key).or_insert_with(|| {
                    let (p, q) = (st.positions[key.0 as usize], st.positions[key.1 as usize]);
                    st.positions.push([
                        (p[0] + q[0]) * 0.5,
                        (p[1] + q[1]) * 0.5,
                        (p[2] + q[2]) * 0.5,
                    ]);
                    (st.positions.len() - 1) as u32
                })
            };
            let m: Vec<u32> = (0..4)
                .map(|k| mid(f[k], f[(k + 1) % 4], &mut self.state))
                .collect();
            let p = f
                .iter()
                .map(|&v| self.state.positions[v as usize])
                .fold([0.0f32; 3], |a, b| {
                    [a[0] + b[0] * 0.25, a[1] + b[1] * 0.25, a[2] + b[2] * 0.25]
                });
            self.state.positions.push(p);
            let ctr = (self.state.positions.len() - 1) as u32;
            out.push(vec![f[0], m[0], ctr, m[3]]);
            out.push(vec![m[0], f[1], m[1], ctr]);
            out.push(vec![ctr, m[1], f[2], m[2]]);
            out.push(vec![m[3], ctr, m[2], f[3]]);
        }
        self.state.faces = out;
    }

    fn extrude(&mut self, inset: bool) {
        let k = self.rng.below(self.state.faces.len());
        let f = self.state.faces[k].clone();
        let ps: Vec<[f32; 3]> = f
            .iter()
            .map(|&v| self.state.positions[v as usize])
            .collect();
        let cen = centroid(&self.state.positions, &f);
        let h = 0.02 + 0.05 * self.rng.f32();
        let cap: Vec<u32> = ps
            .iter()
            .map(|p| {
                let q = if inset {
                    [
                        p[0] + (cen[0] - p[0]) * 0.3,
                        p[1] + (cen[1] - p[1]) * 0.3,
                        p[2] + (cen[2] - p[2]) * 0.3,
                    ]
                } else {
                    [p[0], p[1], p[2] + h]
                };
                self.state.positions.push(q);
                (self.state.positions.len() - 1) as u32
            })
            .collect();
        self.state.faces[k] = cap.clone();
        let n = f.len();
        for i in 0..n {
            let j = (i + 1) % n;
            self.state.faces.push(vec![f[i], f[j], cap[j], cap[i]]);
        }
    }

    fn add_part(&mut self) {
        let (x, y) = (self.rng.f32(), self.rng.f32());
        let s = 0.03 + 0.03 * self.rng.f32();
        let base = self.state.positions.len() as u32;
        for k in 0..8u32 {
            let (dx, dy, dz) = ((k & 1) as f32, ((k >> 1) & 1) as f32, ((k >> 2) & 1) as f32);
            self.state
                .positions
                .push([x + dx * s, y + dy * s, 0.3 + dz * s]);
        }
        for q in [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ] {
            self.state.faces.push(q.iter().map(|&i| base + i).collect());
        }
    }

    /// The next snapshot, or `None` after `edits + 1` snapshots.
    pub fn next_snapshot(&mut self) -> Option<(String, PolyMesh, Option<Annotation>)> {
        if self.step > self.cfg.edits {
            return None;
        }
        let name = format!("session/{:05}.obj", self.step);
        let mut ann = Annotation::default();
        if self.step == 0 {
            ann.tool = Some("start".into());
        } else {
            let edit = self.pick();
            let edit = if edit == Edit::Undo && self.history.len() < 2 {
                Edit::Sculpt
            } else {
                edit
            };
            match edit {
                Edit::Sculpt | Edit::Dyntopo => {
                    let path = self.stroke_path();
                    if edit == Edit::Dyntopo {
                        self.dyntopo(&path);
                    }
                    let strength = (self.rng.f32() - 0.3) * 0.1;
                    self.sculpt(&path, strength);
                    ann.tool = Some(
                        if edit == Edit::Dyntopo {
                            "sculpt.dyntopo"
                        } else {
                            "sculpt.brush_stroke"
                        }
                        .into(),
                    );
                    ann.strokes.push(Stroke {
                        brush: "draw".into(),
                        radius: Some(self.cfg.radius as f64),
                        points: path
                            .iter()
                            .map(|p| [p[0] as f64, p[1] as f64, 0.0])
                            .collect(),
                    });
                }
                Edit::Extrude => {
                    self.extrude(false);
                    ann.tool = Some("mesh.extrude".into());
                }
                Edit::Inset => {
                    self.extrude(true);
                    ann.tool = Some("mesh.inset".into());
                }
                Edit::AddPart => {
                    self.add_part();
                    ann.tool = Some("mesh.primitive_cube_add".into());
                }
                Edit::Undo => {
                    let back = 1 + self.rng.below(self.history.len().min(3) - 1);
                    let at = self.history.len() - 1 - back;
                    let m = &self.history[at];
                    let mut faces = Vec::with_capacity(m.face_sizes.len());
                    let mut k = 0;
                    for &n in &m.face_sizes {
                        faces.push(m.indices[k..k + n as usize].to_vec());
                        k += n as usize;
                    }
                    self.state = State {
                        positions: m.positions.clone(),
                        faces,
                    };
                    ann.tool = Some("ed.undo".into());
                }
                Edit::NoOp => ann.tool = Some("object.shade_smooth".into()),
            }
        }
        let mesh = self.state.mesh();
        if self.cfg.mix.iter().any(|m| m.0 == Edit::Undo) {
            if self.history.len() >= 4 {
                self.history.remove(0);
            }
            self.history.push(mesh.clone());
        }
        self.step += 1;
        Some((name, mesh, Some(ann)))
    }
}

impl Iterator for Generator {
    type Item = (String, PolyMesh, Option<Annotation>);
    fn next(&mut self) -> Option<Self::Item> {
        self.next_snapshot()
    }
}

fn centroid(pos: &[[f32; 3]], f: &[u32]) -> [f32; 3] {
    let mut c = [0.0f32; 3];
    for &v in f {
        for k in 0..3 {
            c[k] += pos[v as usize][k] / f.len() as f32;
        }
    }
    c
}

fn seg_dist2(p: [f32; 2], a: [f32; 2], b: [f32; 2]) -> f32 {
    let (abx, aby) = (b[0] - a[0], b[1] - a[1]);
    let l2 = abx * abx + aby * aby;
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * abx + (p[1] - a[1]) * aby) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (dx, dy) = (a[0] + abx * t - p[0], a[1] + aby * t - p[1]);
    dx * dx + dy * dy
}

/// Writes a mesh as OBJ text (shortest round-trip floats, so it parses back bit-exactly).
pub fn write_obj(mesh: &PolyMesh, out: &mut impl Write) -> std::io::Result<()> {
    write_obj_with(mesh, out, None)
}

/// Writes OBJ text with `decimals` fixed digits (Blender writes 6), or round-trip floats.
pub fn write_obj_with(
    mesh: &PolyMesh,
    out: &mut impl Write,
    decimals: Option<usize>,
) -> std::io::Result<()> {
    let mut s = String::with_capacity(mesh.positions.len() * 30 + mesh.indices.len() * 8);
    use std::fmt::Write as _;
    for p in &mesh.positions {
        let _ = match decimals {
            Some(d) => writeln!(s, "v {:.d$} {:.d$} {:.d$}", p[0], p[1], p[2]),
            None => writeln!(s, "v {} {} {}", p[0], p[1], p[2]),
        };
    }
    let mut at = 0;
    for &n in &mesh.face_sizes {
        s.push('f');
        for &i in &mesh.indices[at..at + n as usize] {
            let _ = write!(s, " {}", i + 1);
        }
        s.push('\n');
        at += n as usize;
    }
    out.write_all(s.as_bytes())
}

/// Writes a mesh as binary little-endian PLY laid out as the Blender recorder writes it
/// (f32 positions, each face a `list uint uint` of its corners).
pub fn write_ply(mesh: &PolyMesh, out: &mut impl Write) -> std::io::Result<()> {
    let header = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nelement face {}\nproperty list uint uint vertex_indices\nend_header\n",
        mesh.positions.len(),
        mesh.face_sizes.len()
    );
    let mut b = Vec::with_capacity(
        header.len() + mesh.positions.len() * 12 + (mesh.face_sizes.len() + mesh.indices.len()) * 4,
    );
    b.extend_from_slice(header.as_bytes());
    for p in &mesh.positions {
        for c in p {
            b.extend_from_slice(&c.to_le_bytes());
        }
    }
    let mut at = 0;
    for &n in &mesh.face_sizes {
        b.extend_from_slice(&n.to_le_bytes());
        for &i in &mesh.indices[at..at + n as usize] {
            b.extend_from_slice(&i.to_le_bytes());
        }
        at += n as usize;
    }
    out.write_all(&b)
}

/// How [`write_zip_as`] writes each snapshot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SnapshotFormat {
    /// OBJ text, round-trip floats.
    Obj,
    /// Binary PLY, as the Blender recorder writes it.
    Ply,
}

/// Writes a whole session as a zip of OBJ snapshots and JSON sidecars.
pub fn write_zip(
    snapshots: impl Iterator<Item = (String, PolyMesh, Option<Annotation>)>,
    out: impl Write + std::io::Seek,
) -> zip::result::ZipResult<()> {
    write_zip_as(snapshots, out, SnapshotFormat::Obj)
}

/// Writes a whole session as a zip of snapshots in `format` and JSON sidecars.
pub fn write_zip_as(
    snapshots: impl Iterator<Item = (String, PolyMesh, Option<Annotation>)>,
    out: impl Write + std::io::Seek,
    format: SnapshotFormat,
) -> zip::result::ZipResult<()> {
    let mut z = zip::ZipWriter::new(out);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .last_modified_time(zip::DateTime::default());
    for (name, mesh, ann) in snapshots {
        let stem = name.trim_end_matches(".obj");
        match format {
            SnapshotFormat::Obj => {
                z.start_file(name.as_str(), opts)?;
                write_obj(&mesh, &mut z)?;
            }
            SnapshotFormat::Ply => {
                z.start_file(format!("{stem}.ply"), opts)?;
                write_ply(&mesh, &mut z)?;
            }
        }
        if let Some(a) = ann {
            let side = format!("{stem}.json");
            z.start_file(side.as_str(), opts)?;
            z.write_all(crate::io::sidecar::write_sidecar(&a).as_bytes())?;
        }
    }
    z.finish()?;
    Ok(())
}

/// Wraps a glTF JSON document and its binary buffer into a GLB container (glTF 2.0 binary:
/// header, JSON chunk padded with spaces, BIN chunk padded with zeros), appended to `out`.
pub fn write_glb_container(json: &[u8], bin: &[u8], out: &mut Vec<u8>) {
    let pad = |n: usize| n.next_multiple_of(4);
    let (js_len, bin_len) = (pad(json.len()), pad(bin.len()));
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend(((12 + 8 + js_len + 8 + bin_len) as u32).to_le_bytes());
    out.extend((js_len as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(json);
    out.resize(out.len() + js_len - json.len(), b' ');
    out.extend((bin_len as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(bin);
    out.resize(out.len() + bin_len - bin.len(), 0);
}
