//! Benchmarks (`cargo bench`): summarizing in memory at the paper's Table 1 scales, and
//! ingest (read + diff) against inflating alone. Prints one line per case; results are
//! recorded in BENCHMARKS.md. Filter by name: `cargo bench -- monster ingest`.
//!
//! Peak memory is the process's VmHWM, reset before each case via /proc/self/clear_refs.

use std::io::{Read, Write};
use threedflow::flow::{Control, DepGraph, PolyMesh, SessionBuilder, Weights};
use threedflow::synth::{write_obj, Generator, SynthConfig};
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

fn summarize_scale(sc: &Scale) {
    let grid = 256;
    let per_edit = (sc.added - grid * grid) / (sc.deltas - 1);
    let t0 = Instant::now();
    let mut b = SessionBuilder::new();
    for (name, mesh, ann) in Generator::new(SynthConfig::sculpt(42, grid, sc.deltas - 1, per_edit))
    {
        b.push(&name, &mesh, ann).expect("valid");
    }
    let session = b.finish().expect("session");
    let build = t0.elapsed().as_secs_f64();
    let added: usize = (0..session.num_deltas())
        .map(|d| session.added(d).len())
        .sum();
    reset_peak();
    let t1 = Instant::now();
    let graph = DepGraph::build(&session, &mut Control::quiet()).expect("graph");
    let tg = t1.elapsed().as_secs_f64();
    let s = threedflow::flow::summarize::Summarizer::new(&session, &graph, Weights::default())
        .expect("ok");
    let merges = s.run(&mut Control::quiet()).expect("merges");
    let total = t1.elapsed().as_secs_f64();
    println!(
        "summarize/{:<8} deltas {:>5}  added faces {:>9}  edges {:>6}  | depgraph {:>6.2} s  total {:>6.2} s  ({:.3} s per 100 deltas)  peak {:>7.0} MiB  (session {:.0} MiB, built in {:.1} s)  merges {}",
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
    );
}

fn ingest() {
    // ~200 OBJ snapshots of ~100k faces: a 316² grid, sculpted.
    let grid = 316;
    let snaps = 200;
    let mut buf = std::io::Cursor::new(Vec::new());
    {
        let mut z = zip::ZipWriter::new(&mut buf);
        let opts = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .compression_level(Some(1));
        let mut text = Vec::new();
        for (name, mesh, _) in Generator::new(SynthConfig::sculpt(7, grid, snaps - 1, 3000)) {
            text.clear();
            write_obj(&mesh, &mut text).expect("write");
            z.start_file(name.as_str(), opts).expect("zip");
            z.write_all(&text).expect("zip");
        }
        z.finish().expect("zip");
    }
    let bytes = buf.into_inner();
    // Inflate only.
    let t0 = Instant::now();
    let mut za = zip::ZipArchive::new(std::io::Cursor::new(&bytes)).expect("zip");
    let mut inflated = 0usize;
    for i in 0..za.len() {
        let mut f = za.by_index(i).expect("entry");
        let mut v = Vec::new();
        f.read_to_end(&mut v).expect("read");
        inflated += v.len();
    }
    let t_inflate = t0.elapsed().as_secs_f64();
    // Inflate + parse only (no diff).
    let t2 = Instant::now();
    let mut za = zip::ZipArchive::new(std::io::Cursor::new(&bytes)).expect("zip");
    let mut faces = 0usize;
    for i in 0..za.len() {
        let mut f = za.by_index(i).expect("entry");
        let mut v = Vec::new();
        f.read_to_end(&mut v).expect("read");
        faces += threedflow::io::obj::read_obj("x.obj", &v)
            .expect("obj")
            .face_sizes
            .len();
    }
    let t_parse = t2.elapsed().as_secs_f64();
    // Read + diff.
    let t1 = Instant::now();
    let mut src = threedflow::io::Source::zip_bytes("ingest.zip", bytes.clone()).expect("zip");
    let (session, _) =
        threedflow::io::read_session(&mut src, &mut Control::quiet()).expect("session");
    let t_read = t1.elapsed().as_secs_f64();
    println!(
        "ingest/obj  {} snapshots x {} faces, {:.0} MiB zipped, {:.0} MiB inflated | inflate {:.2} s  inflate+parse {:.2} s  read+diff {:.2} s  ratio {:.2}",
        session.num_deltas(),
        session.snapshots[0].faces,
        bytes.len() as f64 / (1 << 20) as f64,
        inflated as f64 / (1 << 20) as f64,
        t_inflate,
        t_parse,
        t_read,
        t_read / t_inflate
    );
    assert_eq!(
        faces,
        session.snapshots.iter().map(|s| s.faces).sum::<usize>()
    );
    let _ = PolyMesh::default();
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
    if want("ingest/obj") {
        ingest();
    }
}
