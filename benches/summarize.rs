//! Benchmarks (`cargo bench`): summarizing in memory at the paper's Table 1 scales, and
//! ingest (read + diff) against inflating alone, and what the page does with a summary
//! (`first-step/…`). Prints one line per case; results are
//! recorded in BENCHMARKS.md. Filter by name: `cargo bench -- monster ingest`.
//!
//! Peak memory is the process's VmHWM, reset before each case via /proc/self/clear_refs.

use std::io::{Read, Write};
use threedflow::flow::{Control, DepGraph, PolyMesh, SessionBuilder, Weights};
use threedflow::synth::{write_obj_with, Generator, SynthConfig};
use web_time::Instant;

fn reset_peak() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

fn peak_mib() -> f64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

struct Scale {
    name: &'static str,
    deltas: usize,
    added: usize,
}

const SCALES: [Scale; 4] = [
    Scale {
        name: "monster",
        deltas: 797,
        added: 1_390_000,
    },
    Scale {
        name: "ogre",
        deltas: 1459,
        added: 1_660_000,
    },
    Scale {
        name: "alien",
        deltas: 2118,
        added: 6_090_000,
    },
    Scale {
        name: "elf",
        deltas: 4125,
        added: 4_790_000,
    },
];

/// The synthetic sculpting session of a scale (a 256² quad grid, seeded strokes).
fn scale_session(sc: &Scale) -> threedflow::flow::Session {
    let grid = 256;
    // The generator's strokes touch ~12% fewer faces than asked; aim a little higher.
    let per_edit = (sc.added - grid * grid) / (sc.deltas - 1) * 112 / 100;
    let mut b = SessionBuilder::new();
    for (name, mesh, ann) in Generator::new(SynthConfig::sculpt(42, grid, sc.deltas - 1, per_edit))
    {
        b.push(&name, &mesh, ann).expect("valid");
    }
    b.finish().expect("session")
}

fn summarize_scale(sc: &Scale) {
    let t0 = Instant::now();
    let session = scale_session(sc);
    let build = t0.elapsed().as_secs_f64();
    let added: usize = (0..session.num_deltas())
        .map(|d| session.added(d).len())
        .sum();
    reset_peak();
    let t1 = Instant::now();
    let graph = DepGraph::build(&session, &mut Control::quiet()).expect("graph");
    let tg = t1.elapsed().as_secs_f64();
    let mut s = threedflow::flow::summarize::Summarizer::new(&session, &graph, Weights::default())
        .expect("ok");
    let merges = s.run(&mut Control::quiet()).expect("merges");
    let total = t1.elapsed().as_secs_f64();
    println!(
        "summarize/{:<8} deltas {:>5}  added faces {:>9}  edges {:>6}  | depgraph {:>6.2} s  total {:>6.2} s  ({:.3} s per 100 deltas)  peak {:>7.0} MiB  (session {:.0} MiB, built in {:.1} s)  merges {}  exact Dx {} (+{} from witnesses), Dx trees {:.0} MiB",
        sc.name,
        session.num_deltas(),
        added,
        graph.edges.len(),
        tg,
        total,
        total / session.num_deltas() as f64 * 100.0,
        peak_mib(),
        session.heap_bytes() as f64 / (1 << 20) as f64,
        build,
        merges.len(),
        s.dx_evaluations,
        s.dx_reused,
        s.index_bytes() as f64 / (1 << 20) as f64,
    );
}

/// What the page does once a summary arrives, at a Table 1 scale: the session decoded
/// from the worker's buffer, the replay index, the first step drawn (its highlight: every
/// added corner's exact distance to the deleted surface), then the highlight of every
/// step of the level shown first, the slowest and their sum (what choosing each step
/// costs the page's thread).
fn first_step_scale(sc: &Scale) {
    use threedflow::app::{state::ViewState, step_cache::StepCache};
    use threedflow::flow::view::{step_delta, ReplayIndex};
    use threedflow::io::session_bin;
    use threedflow::render::step_mesh::step_marks;
    let built = scale_session(sc);
    let summary =
        threedflow::flow::Summary::compute(&built, Weights::default(), &mut Control::quiet())
            .expect("summary");
    let bytes = session_bin::encode(&built);
    drop(built);
    let t = Instant::now();
    let session = session_bin::decode(&bytes).expect("decodes");
    let decode = t.elapsed().as_secs_f64();
    let levels = &summary.levels;
    let t = Instant::now();
    let index = ReplayIndex::new(&session, levels);
    let indexed = t.elapsed().as_secs_f64();
    // What the worker sends with the session (each edit's tool and added area).
    let t = Instant::now();
    std::hint::black_box(threedflow::worker::steps::SessionFacts::of(&session));
    let facts = t.elapsed().as_secs_f64();
    let mut view = ViewState::new(levels, true);
    let t = Instant::now();
    StepCache::new()
        .update(
            &session,
            levels,
            &index,
            &mut view,
            &Default::default(),
            None,
        )
        .expect("a step");
    let first = t.elapsed().as_secs_f64();
    // The first step's parts: its change, its highlight, its mesh (what is left to the
    // page's thread where the worker makes the highlight).
    let node = view.selected(levels);
    let span = threedflow::flow::view::shown_span(levels, node);
    let t = Instant::now();
    let delta = threedflow::flow::view::span_delta(&session, levels, &index, span.lo, span.hi);
    let change = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let marks = step_marks(&session, &delta);
    let marked = t.elapsed().as_secs_f64();
    let shown = threedflow::app::command::Display::default();
    let t = Instant::now();
    let mesh = threedflow::render::step_mesh::build(
        &session,
        &index,
        span,
        &delta,
        &marks,
        threedflow::render::step_mesh::StepView {
            show: shown.show,
            highlight: shown.highlight,
            global_max: None,
            wireframe: false,
            selected: None,
            warp: false,
        },
    );
    let built = t.elapsed().as_secs_f64();
    // The timeline's quality figure of the level shown first (once per level).
    let k = view
        .rows
        .get(view.row)
        .copied()
        .unwrap_or(1)
        .saturating_sub(1)
        .max(1);
    let t = Instant::now();
    std::hint::black_box(threedflow::flow::quality::quality(&session, levels, k));
    let rated = t.elapsed().as_secs_f64();
    let row = view.row;
    let nodes = view.row_nodes(levels, row).to_vec();
    let (mut slowest, mut sum) = (0.0f64, 0.0);
    for &node in &nodes {
        let t = Instant::now();
        let d = step_delta(&session, levels, &index, node);
        std::hint::black_box(step_marks(&session, &d));
        let s = t.elapsed().as_secs_f64();
        slowest = slowest.max(s);
        sum += s;
    }
    println!(
        "first-step/{:<7} session {:>4} MiB  | decode {:>5.2} s  replay index {:>5.2} s  facts {:>5.2} s  first step {:>5.2} s (change {:.2} s, highlight {:.2} s, mesh of {} faces {:.2} s), the level's quality {:.2} s  | highlights of the {} steps of level {}: slowest {:.2} s, all {:.2} s",
        sc.name,
        bytes.len() >> 20,
        decode,
        indexed,
        facts,
        first,
        change,
        marked,
        mesh.faces,
        built,
        rated,
        nodes.len(),
        view.rows.get(row).copied().unwrap_or(1),
        slowest,
        sum,
    );
}

/// Triangulated copies for the binary formats (both store triangles).
fn triangles(mesh: &PolyMesh) -> Vec<u32> {
    let mut out = Vec::with_capacity(mesh.indices.len() * 3 / 2);
    let mut at = 0;
    for &n in &mesh.face_sizes {
        let f = &mesh.indices[at..at + n as usize];
        for k in 1..f.len() - 1 {
            out.extend([f[0], f[k], f[k + 1]]);
        }
        at += n as usize;
    }
    out
}

fn write_ply_binary(mesh: &PolyMesh, out: &mut Vec<u8>) {
    let tris = triangles(mesh);
    out.extend(format!("ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nelement face {}\nproperty list uchar uint vertex_indices\nend_header\n", mesh.positions.len(), tris.len() / 3).as_bytes());
    for p in &mesh.positions {
        for c in p {
            out.extend(c.to_le_bytes());
        }
    }
    for t in tris.chunks_exact(3) {
        out.push(3);
        for i in t {
            out.extend(i.to_le_bytes());
        }
    }
}

fn write_glb(mesh: &PolyMesh, out: &mut Vec<u8>) {
    let tris = triangles(mesh);
    let mut bin = Vec::with_capacity(mesh.positions.len() * 12 + tris.len() * 4);
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    for p in &mesh.positions {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
            bin.extend(p[k].to_le_bytes());
        }
    }
    let pos_len = bin.len();
    for i in &tris {
        bin.extend(i.to_le_bytes());
    }
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],"accessors":[{{"bufferView":0,"componentType":5126,"count":{},"type":"VEC3","min":[{},{},{}],"max":[{},{},{}]}},{{"bufferView":1,"componentType":5125,"count":{},"type":"SCALAR"}}],"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":{}}},{{"buffer":0,"byteOffset":{},"byteLength":{}}}],"buffers":[{{"byteLength":{}}}]}}"#,
        mesh.positions.len(),
        lo[0],
        lo[1],
        lo[2],
        hi[0],
        hi[1],
        hi[2],
        tris.len(),
        pos_len,
        pos_len,
        tris.len() * 4,
        bin.len()
    );
    threedflow::synth::write_glb_container(json.as_bytes(), &bin, out);
}

/// A seeded sculpting session as a zip, each snapshot encoded by `encode`.
fn session_zip(
    seed: u64,
    grid: usize,
    snaps: usize,
    ext: &str,
    encode: impl Fn(&PolyMesh, &mut Vec<u8>),
) -> Vec<u8> {
    let mut buf = std::io::Cursor::new(Vec::new());
    let mut z = zip::ZipWriter::new(&mut buf);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .compression_level(Some(1));
    let mut data = Vec::new();
    for (name, mesh, _) in Generator::new(SynthConfig::sculpt(seed, grid, snaps - 1, 3000)) {
        data.clear();
        encode(&mesh, &mut data);
        z.start_file(name.replace(".obj", &format!(".{ext}")), opts)
            .expect("zip");
        z.write_all(&data).expect("zip");
    }
    z.finish().expect("zip");
    buf.into_inner()
}

/// Reads a zip into a session (the ratio's numerator): seconds and the session. The copy
/// handed to the reader is made before the clock starts.
fn read_all(bytes: &[u8]) -> (f64, threedflow::flow::Session) {
    let copy = bytes.to_vec();
    let t0 = Instant::now();
    let mut src = threedflow::io::Source::zip_bytes("ingest.zip", copy).expect("zip");
    let (session, _) =
        threedflow::io::read_session(&mut src, &mut Control::quiet()).expect("session");
    (t0.elapsed().as_secs_f64(), session)
}

/// Inflates every entry, handing each to `each`: seconds and bytes inflated.
fn inflate_each(bytes: &[u8], mut each: impl FnMut(&[u8])) -> (f64, usize) {
    let t0 = Instant::now();
    let mut za = zip::ZipArchive::new(std::io::Cursor::new(bytes)).expect("zip");
    let mut inflated = 0usize;
    for i in 0..za.len() {
        let mut f = za.by_index(i).expect("entry");
        let mut v = Vec::new();
        f.read_to_end(&mut v).expect("read");
        each(&v);
        inflated += v.len();
    }
    (t0.elapsed().as_secs_f64(), inflated)
}

/// The ingest measurements of one zip.
struct IngestRuns {
    /// Best inflate-only time (the ratio's denominator), seconds.
    inflate: f64,
    /// Best read+diff time, seconds.
    read: f64,
    /// Median of the paired read/inflate ratios.
    median: f64,
    /// Bytes inflated.
    inflated: usize,
    session: threedflow::flow::Session,
}

/// Inflate-only and read+diff, interleaved `reps` times so that the shared machine's noise
/// falls on both alike.
fn ingest_runs(bytes: &[u8], reps: usize) -> IngestRuns {
    let (mut inflates, mut reads, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
    let mut last = None;
    let mut inflated = 0;
    for _ in 0..reps {
        let (ti, n) = inflate_each(bytes, |_| {});
        let (tr, session) = read_all(bytes);
        inflated = n;
        inflates.push(ti);
        reads.push(tr);
        ratios.push(tr / ti);
        last = Some(session);
    }
    ratios.sort_by(f64::total_cmp);
    let best = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    IngestRuns {
        inflate: best(&inflates),
        read: best(&reads),
        median: ratios[ratios.len() / 2],
        inflated,
        session: last.expect("at least one run"),
    }
}

/// Runs and prints one ingest case (`extra` is appended to the line).
fn ingest_case(name: &str, bytes: &[u8], reps: usize, extra: &str) -> IngestRuns {
    let r = ingest_runs(bytes, reps);
    println!(
        "ingest/{name:<4} {} snapshots x {} faces, {:.0} MiB zipped, {:.0} MiB inflated | best of {reps}: inflate {:.2} s  read+diff {:.2} s  ratio {:.2} (median paired ratio {:.2}){extra}",
        r.session.num_deltas(),
        r.session.snapshots[0].faces,
        bytes.len() as f64 / (1 << 20) as f64,
        r.inflated as f64 / (1 << 20) as f64,
        r.inflate,
        r.read,
        r.read / r.inflate,
        r.median,
    );
    r
}

fn ingest_binary(ext: &str, snaps: usize, grid: usize) {
    let bytes = session_zip(9, grid, snaps, ext, |mesh, data| {
        if ext == "ply" {
            write_ply_binary(mesh, data)
        } else {
            write_glb(mesh, data)
        }
    });
    ingest_case(ext, &bytes, 5, "");
}

fn ingest() {
    // ~200 OBJ snapshots of ~100k faces: a 316² grid, sculpted; six decimals, as
    // Blender's OBJ exporter writes them.
    let bytes = session_zip(7, 316, 200, "obj", |mesh, data| {
        write_obj_with(mesh, data, Some(6)).expect("write")
    });
    // Inflate + parse only (no diff).
    let mut faces = 0usize;
    let (t_parse, _) = inflate_each(&bytes, |v| {
        faces += threedflow::io::obj::read_obj("x.obj", v)
            .expect("obj")
            .face_sizes
            .len();
    });
    let r = ingest_case(
        "obj",
        &bytes,
        3,
        &format!("; inflate+parse once {t_parse:.2} s"),
    );
    assert_eq!(
        faces,
        r.session.snapshots.iter().map(|s| s.faces).sum::<usize>()
    );
}

fn build() {
    let snaps: Vec<PolyMesh> = Generator::new(SynthConfig::sculpt(9, 224, 199, 3000))
        .map(|(_, m, _)| m)
        .collect();
    let faces: usize = snaps.iter().map(|m| m.face_sizes.len()).sum();
    let time = |mut b: threedflow::flow::SessionBuilder| {
        let t0 = Instant::now();
        for (i, m) in snaps.iter().enumerate() {
            b.push(&format!("{i}"), m, None).expect("push");
        }
        let s = b.finish().expect("session");
        (t0.elapsed().as_secs_f64(), s.num_instances())
    };
    let best = |f: &dyn Fn() -> (f64, usize)| {
        (0..3)
            .map(|_| f())
            .fold((f64::INFINITY, 0), |a, b| (a.0.min(b.0), b.1))
    };
    let (fast, n1) = best(&|| time(threedflow::flow::SessionBuilder::new()));
    let (slow, n2) = best(&|| time(threedflow::flow::SessionBuilder::without_caches()));
    assert_eq!(n1, n2);
    println!(
        "build/sculpt {} snapshots, {} faces in all | best of 3: cached {:.2} s ({:.0} ns/face)  uncached twin {:.2} s ({:.0} ns/face)",
        snaps.len(),
        faces,
        fast,
        fast * 1e9 / faces as f64,
        slow,
        slow * 1e9 / faces as f64
    );
}

/// The spatial filter at 100 k faces × 100 snapshots: building the face index (the first
/// pick), then a pick as the page does it (the faces on screen, the ray, the radius
/// search, the deltas touched), best of 5 over rays through the model.
fn pick() {
    use threedflow::app::filter::SpatialFilter;
    use threedflow::app::step_cache::drawn_faces;
    let snaps: Vec<PolyMesh> = Generator::new(SynthConfig::sculpt(5, 317, 99, 3000))
        .map(|(_, m, _)| m)
        .collect();
    let mut b = SessionBuilder::new();
    for (i, m) in snaps.iter().enumerate() {
        b.push(&format!("{i}"), m, None).expect("valid");
    }
    let session = b.finish().expect("session");
    let sum =
        threedflow::flow::Summary::compute(&session, Weights::default(), &mut Control::quiet())
            .expect("summary");
    let index = threedflow::flow::view::ReplayIndex::new(&session, &sum.levels);
    let node = sum.levels.level(8)[4];
    let t = Instant::now();
    let mut filter = SpatialFilter::new();
    let o = glam::DVec3::new(0.5, 0.5, 3.0);
    let miss = filter.hit(&session, &[], o, glam::DVec3::new(0.0, 0.0, -1.0));
    assert!(miss.is_none());
    let build = t.elapsed().as_secs_f64();
    let mut best = f64::INFINITY;
    let mut faces = 0;
    for k in 0..5 {
        let t = Instant::now();
        let drawn = drawn_faces(
            &session,
            &sum.levels,
            &index,
            node,
            threedflow::app::command::Show::After,
        );
        let at = glam::DVec3::new(0.3 + 0.1 * k as f64, 0.45, 0.0);
        let hit = filter.pick(&session, &drawn, o, at - o, 1.0 / 12.0, false);
        assert!(hit.is_some(), "the ray hits the grid");
        let _ = filter.touched();
        best = best.min(t.elapsed().as_secs_f64());
        faces = filter.faces();
    }
    println!(
        "pick/100k {} snapshots, {} faces on screen, {} distinct faces | index built in {:.1} ms; a pick (faces on screen, ray, radius, deltas touched) best of 5: {:.1} ms, {} faces selected",
        snaps.len(),
        session.snapshots.last().map_or(0, |r| r.faces),
        session.num_faces(),
        build * 1e3,
        best * 1e3,
        faces
    );
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let want = |n: &str| args.is_empty() || args.iter().any(|a| n.contains(a.as_str()));
    for sc in &SCALES {
        if want(&format!("summarize/{}", sc.name)) {
            summarize_scale(sc);
        }
    }
    for sc in &SCALES {
        if want(&format!("first-step/{}", sc.name)) {
            first_step_scale(sc);
        }
    }
    if want("pick/100k") {
        pick();
    }
    if want("build/sculpt") {
        build();
    }
    if want("ingest/obj") {
        ingest();
    }
    if want("ingest/glb") {
        ingest_binary("glb", 200, 224);
    }
    if want("ingest/ply") {
        ingest_binary("ply", 200, 224);
    }
}
