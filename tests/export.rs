//! "Export step": the selected step's after-mesh as GLB, read back through the project's
//! own glTF reader (positions in the session's units, every triangle) and the gltf crate
//! (the highlight as vertex colours).
#![cfg(not(target_arch = "wasm32"))]

use threedflow::app::command::{Display, Show};
use threedflow::app::export::step_glb;
use threedflow::app::state::{Command, ViewState};
use threedflow::app::step_cache::draw_step;
use threedflow::flow::view::ReplayIndex;
use threedflow::flow::{Control, Summary, Weights};
use threedflow::io::{read_session, Source};

#[test]
fn an_exported_step_reads_back_as_drawn() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("static/demo.zip");
    let mut src = Source::open(&path).expect("open demo");
    let (session, _) = read_session(&mut src, &mut Control::quiet()).expect("read");
    let sum = Summary::compute(&session, Weights::default(), &mut Control::quiet()).expect("sum");
    let levels = sum.levels;
    let index = ReplayIndex::new(&session, &levels);
    let mut view = ViewState::new(&levels, false);
    let (min, extent) = session.normalization();
    let mut coloured_steps = 0;
    for row in [2usize, 5, 10] {
        for step in [1usize, 2] {
            view.apply(&levels, Command::Select { row, step });
            let display = Display {
                show: Show::After,
                ..Display::default()
            };
            let drawn = draw_step(&session, &levels, &index, &mut view, &display, None);
            let tris = &drawn.mesh.vertices;
            assert!(!tris.is_empty());
            let glb = step_glb(&session, tris, "step");
            // The project's reader: every triangle, positions in the session's units.
            let mesh = threedflow::io::gltf::read_gltf("step.glb", &glb, &mut |p| {
                panic!("no sibling files: {p}")
            })
            .expect("reads back");
            assert_eq!(
                mesh.face_sizes.len(),
                tris.len() / 3,
                "row {row} step {step}"
            );
            assert!(mesh.face_sizes.iter().all(|&n| n == 3));
            let tol = 1e-5 * extent;
            for (f, tri) in tris.chunks_exact(3).enumerate() {
                let face = &mesh.indices[3 * f..3 * f + 3];
                for (c, v) in face.iter().zip(tri) {
                    let got = mesh.positions[*c as usize];
                    for k in 0..3 {
                        let want = v.pos[k] as f64 * extent + min[k];
                        assert!((got[k] as f64 - want).abs() <= tol, "{got:?} vs {want}");
                    }
                }
            }
            // The gltf crate: the colours as drawn, opaque.
            let g = gltf::Gltf::from_slice(&glb).expect("gltf");
            let blob = g.blob.clone().expect("BIN chunk");
            let prim = g
                .document
                .meshes()
                .next()
                .expect("mesh")
                .primitives()
                .next()
                .expect("prim");
            let r = prim.reader(|_| Some(&blob[..]));
            let colors: Vec<[f32; 4]> =
                r.read_colors(0).expect("COLOR_0").into_rgba_f32().collect();
            let idx: Vec<u32> = r.read_indices().expect("indices").into_u32().collect();
            for (k, v) in tris.iter().enumerate() {
                let c = colors[idx[k] as usize];
                assert_eq!([c[0], c[1], c[2]], [v.color[0], v.color[1], v.color[2]]);
                assert_eq!(c[3], 1.0);
            }
            let grey = colors[idx[0] as usize];
            if colors.iter().any(|c| c != &grey) {
                coloured_steps += 1;
            }
        }
    }
    assert!(
        coloured_steps >= 4,
        "the highlight shows in the colours ({coloured_steps} of 6)"
    );
}
