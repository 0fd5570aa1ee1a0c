//! Readers and archives: every format, and every kind of bad input gives a clear error
//! naming the entry (and line, for text formats), never a panic.

mod common;
use base64::Engine;
use std::io::Write;
use threedflow::flow::{Control, Summary, Weights};
use threedflow::io::{read_session, ImportError, Limits, Source};

fn zip_of(entries: &[(&str, &[u8])]) -> Vec<u8> {
    let mut buf = std::io::Cursor::new(Vec::new());
    {
        let mut z = zip::ZipWriter::new(&mut buf);
        let opts = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated);
        for (name, bytes) in entries {
            z.start_file(*name, opts).expect("zip");
            z.write_all(bytes).expect("zip");
        }
        z.finish().expect("zip");
    }
    buf.into_inner()
}

fn read_zip(bytes: Vec<u8>) -> Result<threedflow::flow::Session, ImportError> {
    let mut src = Source::zip_bytes("test.zip", bytes)?;
    read_session(&mut src, &mut Control::quiet()).map(|(s, _)| s)
}

const QUAD: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
const QUAD_UP: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0.5\nv 0 1 0\nf 1 2 3 4\n";

#[test]
fn obj_polygons_negative_indices_and_groups() {
    let obj = "o a\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf -4 -3 -2 -1\ng b\nv 2 0 0\nv 3 0 0\nv 3 1 0\nf 5 6 7\n";
    let s = read_zip(zip_of(&[("s/0.obj", obj.as_bytes())])).expect("session");
    assert_eq!(s.snapshots[0].faces, 2);
    let sizes: Vec<usize> = s
        .added(0)
        .iter()
        .map(|&i| s.face_vertices(s.face_of(i)).len())
        .collect();
    assert_eq!(sizes, [4, 3]);
}

#[test]
fn natural_order_hidden_and_macosx_ignored_non_mesh_reported() {
    let bytes = zip_of(&[
        ("s/10.obj", QUAD.as_bytes()),
        ("s/2.obj", QUAD_UP.as_bytes()),
        ("__MACOSX/s/._2.obj", b"junk"),
        ("s/.hidden.obj", b"junk"),
        ("s/readme.txt", b"hello"),
        ("s/2.json", br#"{"tool":"sculpt.draw","strokes":[{"brush":"draw","radius":0.1,"points":[[0,0,0],[1,1,1]]}]}"#),
    ]);
    let mut src = Source::zip_bytes("t.zip", bytes).expect("zip");
    let (s, import) = read_session(&mut src, &mut Control::quiet()).expect("session");
    let names: Vec<&str> = s.snapshots.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(names, ["s/2.obj", "s/10.obj"]);
    assert_eq!(import.skipped, ["s/readme.txt"]);
    let ann = s.snapshots[0].annotation.as_ref().expect("sidecar");
    assert_eq!(ann.tool.as_deref(), Some("sculpt.draw"));
    assert_eq!(ann.strokes[0].points.len(), 2);
}

#[test]
fn broken_sidecar_is_a_warning_with_its_line() {
    let bytes = zip_of(&[("0.obj", QUAD.as_bytes()), ("0.json", b"{\n\"tool\": ,\n}")]);
    let s = read_zip(bytes).expect("session still reads");
    let w = &s.snapshots[0].warnings;
    assert!(w[0].contains("0.json, line 2"), "{w:?}");
}

#[test]
fn zero_snapshots_is_an_error() {
    let e = read_zip(zip_of(&[("notes.txt", b"x")])).expect_err("no meshes");
    assert!(
        e.to_string()
            .starts_with("test.zip: no mesh snapshots found (only 1 other file): add .obj"),
        "{e}"
    );
    let e = read_zip(zip_of(&[("0.obj", b""), ("1.obj", b"v 0 0 0\n")])).expect_err("no faces");
    assert!(
        e.to_string()
            .starts_with("test.zip: no faces in any of its 2 snapshots"),
        "{e}"
    );
    let e = read_zip(zip_of(&[])).expect_err("empty");
    assert!(
        e.to_string()
            .starts_with("test.zip: no mesh snapshots found (it is empty)"),
        "{e}"
    );
}

#[test]
fn one_snapshot_is_a_one_step_summary() {
    let s = read_zip(zip_of(&[("0.obj", QUAD.as_bytes())])).expect("session");
    let sum = Summary::compute(&s, Weights::default(), &mut Control::quiet()).expect("summary");
    assert!(sum.merges.is_empty());
    assert_eq!(sum.levels.order(), &[0]);
    assert_eq!(sum.levels.level(1).len(), 1);
    let json = threedflow::io::summary_json::to_json(&s, &sum);
    assert!(json.contains("\"order\": [\n    0\n  ]"), "{json}");
}

#[test]
fn corrupt_and_truncated_zips() {
    let e = read_zip(b"PK\x03\x04 this is not really a zip".to_vec()).expect_err("corrupt");
    assert!(
        e.to_string()
            .starts_with("test.zip: not a zip file, or an incomplete one"),
        "{e}"
    );
    let good = zip_of(&[("0.obj", QUAD.as_bytes()), ("1.obj", QUAD_UP.as_bytes())]);
    for cut in [good.len() / 3, good.len() / 2, good.len() - 10] {
        let e = read_zip(good[..cut].to_vec()).expect_err("truncated");
        assert!(e.to_string().contains("zip"), "{e}");
    }
    // A damaged entry body (bit flip inside the compressed data): CRC or inflate error.
    let mut bad = good.clone();
    bad[40] ^= 0xff;
    match read_zip(bad) {
        Err(e) => assert!(
            e.to_string().contains("0.obj") || e.to_string().contains("zip"),
            "{e}"
        ),
        Ok(s) => panic!("damaged entry read as {} snapshots", s.num_deltas()),
    }
}

#[test]
fn zip_bomb_is_stopped_with_a_clear_message() {
    let zeros = vec![b' '; 8 << 20];
    let bytes = zip_of(&[("0.obj", &zeros)]);
    assert!(bytes.len() < 100_000);
    let mut src = Source::zip_bytes("bomb.zip", bytes)
        .expect("zip")
        .with_limits(Limits {
            entry_bytes: 1 << 20,
            total_bytes: 4 << 20,
        });
    let e = read_session(&mut src, &mut Control::quiet())
        .map(|_| ())
        .expect_err("bomb");
    let m = e.to_string();
    assert!(
        m.starts_with("bomb.zip › 0.obj: inflates to more than 1 MiB, the limit for one entry")
            && m.contains("zip bomb")
            && m.contains("--max-entry-mib"),
        "{m}"
    );
}

#[test]
fn non_finite_coordinates_name_entry_and_line() {
    for bad in ["nan", "inf", "-inf"] {
        let obj = format!("v 0 0 0\nv 1 0 0\nv 1 {bad} 0\nf 1 2 3\n");
        let e = read_zip(zip_of(&[("a/0.obj", obj.as_bytes())])).expect_err("nan");
        assert_eq!(
            e.to_string(),
            "test.zip › a/0.obj, line 3: vertex has a NaN or infinite coordinate; fix or re-export the mesh"
        );
    }
}

#[test]
fn out_of_range_indices_name_entry_and_line() {
    let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\nf 1 2 9\n";
    let e = read_zip(zip_of(&[("0.obj", obj.as_bytes())])).expect_err("range");
    let m = e.to_string();
    assert!(
        m.starts_with("test.zip › 0.obj, line 5: face index 9 is out of range"),
        "{m}"
    );
    let ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n3 0 1 7\n";
    let e = read_zip(zip_of(&[("0.ply", ply.as_bytes())])).expect_err("range");
    assert!(
        e.to_string()
            .contains("test.zip › 0.ply: face 0 refers to vertex 7"),
        "{e}"
    );
}

#[test]
fn unparsable_text_names_entry_and_line() {
    let obj = "# ok\nv 0 0 0\nv 1 zero 0\nv 1 1 0\nf 1 2 3\n";
    let e = read_zip(zip_of(&[("s/0003.obj", obj.as_bytes())])).expect_err("parse");
    assert!(
        e.to_string()
            .starts_with("test.zip › s/0003.obj, line 3: vertex line 'v 1 zero 0'"),
        "{e}"
    );
    let stl = "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 oops 0\nvertex 1 1 0\nendloop\nendfacet\nendsolid x\n";
    let e = read_zip(zip_of(&[("0.stl", stl.as_bytes())])).expect_err("parse");
    assert!(e.to_string().starts_with("test.zip › 0.stl, line 5"), "{e}");
}

fn stl_binary(tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
    let mut v = vec![0u8; 80];
    v.extend((tris.len() as u32).to_le_bytes());
    for t in tris {
        v.extend([0f32; 3].iter().flat_map(|x| x.to_le_bytes()));
        for p in t {
            v.extend(p.iter().flat_map(|x| x.to_le_bytes()));
        }
        v.extend([0u8; 2]);
    }
    v
}

fn ply_binary() -> Vec<u8> {
    let mut v = b"ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n".to_vec();
    for p in [[0f32, 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]] {
        v.extend(p.iter().flat_map(|x| x.to_le_bytes()));
    }
    v.push(4);
    for i in 0u32..4 {
        v.extend(i.to_le_bytes());
    }
    v
}

fn gltf_triangle(translate_x: f32) -> String {
    let mut bin = Vec::new();
    for p in [[0f32, 0., 0.], [1., 0., 0.], [0., 1., 0.]] {
        bin.extend(p.iter().flat_map(|x| x.to_le_bytes()));
    }
    let b64 = base64::engine::general_purpose::STANDARD.encode(&bin);
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],
        "nodes":[{{"translation":[{translate_x},0,0],"children":[1]}},{{"mesh":0,"scale":[2,2,2]}}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}}],
        "bufferViews":[{{"buffer":0,"byteLength":36}}],
        "buffers":[{{"byteLength":36,"uri":"data:application/octet-stream;base64,{b64}"}}]}}"#
    )
}

fn glb_of(json: &str) -> Vec<u8> {
    // Move the data URI buffer into a BIN chunk.
    let v: serde_json::Value = serde_json::from_str(json).expect("json");
    let uri = v["buffers"][0]["uri"].as_str().expect("uri").to_string();
    let bin = base64::engine::general_purpose::STANDARD
        .decode(uri.split_once(";base64,").expect("b64").1)
        .expect("b64");
    let mut v = v;
    v["buffers"][0] = serde_json::json!({"byteLength": 36});
    let js = serde_json::to_vec(&v).expect("json");
    let mut out = Vec::new();
    threedflow::synth::write_glb_container(&js, &bin, &mut out);
    out
}

#[test]
fn mixed_formats_in_one_zip() {
    let stl_ascii = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\nendloop\nendfacet\nendsolid t\n";
    let stl_bin = stl_binary(&[[[0., 0., 0.], [1., 0., 0.], [1., 1., 1.]]]);
    let ply_ascii = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n2 0 0\n2 2 0\n3 0 1 2\n";
    let gltf = gltf_triangle(5.0);
    let glb = glb_of(&gltf_triangle(7.0));
    let bytes = zip_of(&[
        ("m/1.obj", QUAD.as_bytes()),
        ("m/2.stl", stl_ascii.as_bytes()),
        ("m/3.stl", &stl_bin),
        ("m/4.ply", ply_ascii.as_bytes()),
        ("m/5.ply", &ply_binary()),
        ("m/6.gltf", gltf.as_bytes()),
        ("m/7.glb", &glb),
    ]);
    let s = read_zip(bytes).expect("session");
    let faces: Vec<usize> = s.snapshots.iter().map(|r| r.faces).collect();
    assert_eq!(faces, [1, 1, 1, 1, 1, 1, 1]);
    // glTF node transforms: translate(5) * scale(2) puts (1,0,0) at (7,0,0).
    let f = s.face_of(s.added(5)[0]);
    let xs: Vec<f32> = s
        .face_vertices(f)
        .iter()
        .map(|&v| s.raw_position(v)[0])
        .collect();
    assert!(xs.contains(&7.0) && xs.contains(&5.0), "{xs:?}");
    let f = s.face_of(s.added(6)[0]);
    let xs: Vec<f32> = s
        .face_vertices(f)
        .iter()
        .map(|&v| s.raw_position(v)[0])
        .collect();
    assert!(xs.contains(&9.0), "{xs:?}");
    let sum = Summary::compute(&s, Weights::default(), &mut Control::quiet()).expect("summary");
    assert_eq!(sum.merges.len(), 6);
}

#[test]
fn degenerate_faces_are_dropped_and_counted() {
    let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 0 0\nf 1 2 3\nf 1 2 1\nf 1 4 2\n";
    let s = read_zip(zip_of(&[("0.obj", obj.as_bytes())])).expect("session");
    assert_eq!(s.snapshots[0].faces, 1);
    assert_eq!(s.snapshots[0].dropped_degenerate, 2);
}

#[test]
fn folder_source_reads_like_a_zip() {
    let dir = std::env::temp_dir().join(format!("threedflow-test-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("sub")).expect("mkdir");
    std::fs::write(dir.join("sub/10.obj"), QUAD).expect("write");
    std::fs::write(dir.join("sub/9.obj"), QUAD_UP).expect("write");
    std::fs::write(dir.join(".DS_Store"), "x").expect("write");
    let mut src = Source::open(&dir).expect("dir");
    let (s, _) = read_session(&mut src, &mut Control::quiet()).expect("session");
    let names: Vec<&str> = s.snapshots.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(names, ["sub/9.obj", "sub/10.obj"]);
    let _ = std::fs::remove_dir_all(&dir);
}

mod no_panic {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Arbitrary bytes under every extension: an error or a session, never a panic.
        #[test]
        fn garbage_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..600), ext in 0usize..6) {
            let name = ["0.obj", "0.stl", "0.ply", "0.gltf", "0.glb", "0.json"][ext];
            let _ = read_zip(zip_of(&[(name, &bytes)]));
            let _ = read_zip(bytes.clone());
        }

        /// Mutated valid OBJ text (the most common input): never a panic.
        #[test]
        fn mutated_obj_never_panics(pos in 0usize..60, byte in any::<u8>()) {
            let mut obj = QUAD_UP.as_bytes().to_vec();
            let p = pos % obj.len();
            obj[p] = byte;
            let _ = read_zip(zip_of(&[("0.obj", QUAD.as_bytes()), ("1.obj", &obj)]));
        }
    }
}

mod obj_fast_path {
    use proptest::prelude::*;
    use threedflow::flow::PolyMesh;
    use threedflow::io::obj::{read_obj_fast, read_obj_tobj};

    /// Faces as sequences of position bit triples: what the session builder sees.
    fn face_bits(m: &PolyMesh) -> Vec<Vec<[u32; 3]>> {
        let mut at = 0;
        m.face_sizes
            .iter()
            .map(|&n| {
                let f = m.indices[at..at + n as usize]
                    .iter()
                    .map(|&i| m.positions[i as usize].map(f32::to_bits))
                    .collect();
                at += n as usize;
                f
            })
            .collect()
    }

    fn obj_text(verts: &[[f32; 3]], faces: &[Vec<usize>], style: u8) -> String {
        let mut s = String::from("# generated\nmtllib x.mtl\n");
        let mut emitted = 0usize;
        for (k, f) in faces.iter().enumerate() {
            // Emit the vertices this face needs before it, so negative indices work.
            let need = f.iter().copied().max().unwrap_or(0) + 1;
            while emitted < need.min(verts.len()) {
                let v = verts[emitted];
                s += &format!("v {} {} {}\n", v[0], v[1], v[2]);
                if style & 1 == 1 {
                    s += "vt 0.5 0.5\nvn 0 0 1\n";
                }
                emitted += 1;
            }
            if k % 3 == 0 {
                s += &format!("o part{k}\ng grp\ns off\nusemtl m\n");
            }
            s.push('f');
            for &i in f {
                let idx = if style & 2 == 2 {
                    format!("-{}", emitted - i)
                } else {
                    (i + 1).to_string()
                };
                s += &match style & 4 {
                    0 => format!(" {idx}"),
                    _ => format!(" {idx}/1/1"),
                };
            }
            s.push_str(if style & 8 == 8 { "\r\n" } else { "\n" });
        }
        s
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        #[test]
        fn fast_path_equals_tobj(
            verts in proptest::collection::vec(proptest::array::uniform3(-100.0f32..100.0), 3..40),
            faces in proptest::collection::vec(proptest::collection::vec(0usize..40, 3..7), 1..30),
            style in 0u8..16,
        ) {
            let faces: Vec<Vec<usize>> = faces.into_iter().map(|f| f.into_iter().map(|i| i % verts.len()).collect()).collect();
            // vt/vn are emitted per vertex, so "/1/1" refers to existing ones.
            let text = obj_text(&verts, &faces, style);
            let fast = read_obj_fast(text.as_bytes());
            let slow = read_obj_tobj("p.obj", text.as_bytes()).expect("tobj reads it");
            let fast = fast.expect("fast path takes plain OBJ");
            prop_assert_eq!(face_bits(&fast), face_bits(&slow));
        }
    }

    #[test]
    fn unusual_statements_go_to_tobj() {
        assert!(read_obj_fast(b"v 0 0 0\nv 1 0 0\nv 0 1 0\ncstype bezier\nf 1 2 3\n").is_none());
        assert!(read_obj_fast(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 \\\n 3\n").is_none());
        assert!(read_obj_fast(b"v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").is_none());
        assert!(read_obj_fast(b"v 0 0 0\nv 1 0 0\nf 1 2 3\n").is_none());
        assert!(read_obj_fast(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").is_some());
    }
}

mod ply_fast_path {
    use proptest::prelude::*;
    use threedflow::io::ply::{read_ply_fast, read_ply_reference};

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(100))]
        /// Binary PLY with assorted property types: the fast path equals ply-rs-bw.
        #[test]
        fn fast_path_equals_reference(
            verts in proptest::collection::vec(proptest::array::uniform3(-50.0f32..50.0), 3..30),
            faces in proptest::collection::vec(proptest::collection::vec(0u32..30, 3..6), 1..20),
            wide in any::<bool>(),
            extra in any::<bool>(),
        ) {
            let n = verts.len() as u32;
            let faces: Vec<Vec<u32>> = faces.into_iter().map(|f| f.into_iter().map(|i| i % n).collect()).collect();
            let (pt, it) = if wide { ("double", "int") } else { ("float", "uint") };
            let mut b = format!("ply\nformat binary_little_endian 1.0\ncomment test\nelement vertex {}\nproperty {pt} x\nproperty {pt} y\nproperty {pt} z\n{}element face {}\nproperty list uchar {it} vertex_indices\nend_header\n",
                verts.len(), if extra { "property uchar red\n" } else { "" }, faces.len()).into_bytes();
            for v in &verts {
                for c in v {
                    if wide { b.extend((*c as f64).to_le_bytes()) } else { b.extend(c.to_le_bytes()) }
                }
                if extra { b.push(200); }
            }
            for f in &faces {
                b.push(f.len() as u8);
                for i in f {
                    if wide { b.extend((*i as i32).to_le_bytes()) } else { b.extend(i.to_le_bytes()) }
                }
            }
            let fast = read_ply_fast(&b).expect("fast path takes it");
            let slow = read_ply_reference("t.ply", &b).expect("reference reads it");
            prop_assert_eq!(fast, slow);
        }
    }

    #[test]
    fn other_layouts_go_to_the_reference() {
        assert!(read_ply_fast(b"ply\nformat ascii 1.0\nelement vertex 0\nend_header\n").is_none());
        assert!(read_ply_fast(
            b"ply\nformat binary_big_endian 1.0\nelement vertex 0\nend_header\n"
        )
        .is_none());
        assert!(read_ply_fast(b"ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n\x00").is_none());
    }
}

#[test]
fn gltf_positions_under_identity_nodes_keep_their_bits() {
    // -0.0 is a distinct face key (ALGORITHM.md §3 uses the raw bits); with no node transform the
    // positions are taken exactly as stored, and a real transform is still applied.
    let mut bin = Vec::new();
    for p in [[-0.0f32, 0., 0.], [1., 0., 0.], [0., 1., 0.]] {
        bin.extend(p.iter().flat_map(|x| x.to_le_bytes()));
    }
    let b64 = base64::engine::general_purpose::STANDARD.encode(&bin);
    let doc = |node: &str| {
        format!(
            r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],
            "nodes":[{{"mesh":0{node}}}],
            "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],
            "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}}],
            "bufferViews":[{{"buffer":0,"byteLength":36}}],
            "buffers":[{{"byteLength":36,"uri":"data:application/octet-stream;base64,{b64}"}}]}}"#
        )
    };
    let mut none = |_: &str| -> Result<Vec<u8>, threedflow::io::ImportError> { unreachable!() };
    let plain =
        threedflow::io::gltf::read_gltf("a.gltf", doc("").as_bytes(), &mut none).expect("identity");
    assert_eq!(plain.positions[0][0].to_bits(), (-0.0f32).to_bits());
    let moved = threedflow::io::gltf::read_gltf(
        "b.gltf",
        doc(r#","translation":[2,0,0]"#).as_bytes(),
        &mut none,
    )
    .expect("translated");
    assert_eq!(moved.positions[0], [2.0, 0.0, 0.0]);
    assert_eq!(moved.positions[1], [3.0, 0.0, 0.0]);
}

#[test]
fn a_truncated_ply_is_one_line_naming_the_archive_and_entry() {
    let mut ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n".to_vec();
    ply.extend_from_slice(&[0u8; 20]);
    let e = read_zip(zip_of(&[("0.ply", &ply)])).expect_err("truncated");
    let m = e.to_string();
    assert!(
        m.starts_with("test.zip › 0.ply: not a valid PLY file"),
        "{m}"
    );
    assert!(!m.contains('\n') && !m.contains('\t'), "one line: {m:?}");
    assert!(!m.contains("Error:"), "no stray prefix: {m}");
}

#[test]
fn the_whole_archive_cap_names_its_own_flag() {
    let padded = format!("{QUAD}#{}\n", " ".repeat(3 << 20));
    let bytes = zip_of(&[("0.obj", padded.as_bytes()), ("1.obj", padded.as_bytes())]);
    let mut src = Source::zip_bytes("big.zip", bytes)
        .expect("zip")
        .with_limits(Limits {
            entry_bytes: 4 << 20,
            total_bytes: 5 << 20,
        });
    let m = read_session(&mut src, &mut Control::quiet())
        .map(|_| ())
        .expect_err("cap")
        .to_string();
    assert!(
        m.contains("the limit for the whole archive") && m.contains("--max-inflated-mib"),
        "{m}"
    );
    // The limit named is the archive's, not what was left of it for this entry.
    assert!(
        m.contains("1.obj: with this entry the archive inflates to more than 5 MiB in all"),
        "{m}"
    );
    assert!(!m.contains("--max-entry-mib"), "{m}");
}

/// The summary file reads back to the same merges and levels; a malformed or mismatched
/// one is an error, never a panic or a silent 0.
#[test]
fn summary_file_round_trips_and_refuses_bad_merges() {
    use threedflow::io::summary_json::{to_json, SummaryFile};
    let s = read_zip(zip_of(&[
        ("0.obj", QUAD.as_bytes()),
        ("1.obj", QUAD_UP.as_bytes()),
        ("2.obj", QUAD.as_bytes()),
    ]))
    .expect("session");
    let sum = Summary::compute(&s, Weights::default(), &mut Control::quiet()).expect("summary");
    let json = to_json(&s, &sum);
    let f = SummaryFile::parse(&json).expect("reads back");
    assert_eq!(f.to_json(), json, "same bytes");
    assert_eq!(f.merges(), sum.merges);
    let levels = f.levels(s.num_deltas()).expect("levels");
    assert_eq!(levels.order(), sum.levels.order());
    // Mismatched or malformed.
    assert!(f
        .levels(5)
        .expect_err("count")
        .contains("2 merges for 5 snapshots"));
    let mut bad = f.clone();
    bad.merges[0].second = 9;
    assert!(bad.levels(3).expect_err("range").contains("merge 1"));
    let mut bad = f.clone();
    bad.merges[1] = bad.merges[0];
    if bad.merges[0].first.max(bad.merges[0].second) != 0 {
        assert!(bad.levels(3).is_err(), "a node merged twice");
    }
    let e = SummaryFile::parse(&json.replace("\"cost\":", "\"cost\": \"x\", \"c\":"))
        .expect_err("type");
    assert!(e.contains("not a summary file"), "{e}");
    let e = SummaryFile::parse(&json.replace("\"version\": 1", "\"version\": 2")).expect_err("v");
    assert!(e.contains("version 2"), "{e}");
}

#[test]
fn a_glb_whose_header_length_is_short_or_long_is_refused_before_parsing() {
    // Found by fuzzing (tests/fuzz/gltf/): a length below 12 made the gltf crate subtract
    // past zero.
    for (length, total) in [(0u32, 40usize), (11, 40), (41, 40), (u32::MAX, 40)] {
        let mut b = vec![0u8; total];
        b[..4].copy_from_slice(b"glTF");
        b[4..8].copy_from_slice(&2u32.to_le_bytes());
        b[8..12].copy_from_slice(&length.to_le_bytes());
        let e = threedflow::io::gltf::read_gltf("x.glb", &b, &mut |_| unreachable!())
            .expect_err("refused");
        assert!(
            e.to_string().starts_with(&format!(
                "x.glb: the GLB header gives a length of {length} bytes, the file has {total}"
            )),
            "{e}"
        );
    }
}

#[test]
fn a_gltf_whose_positions_name_a_missing_accessor_is_refused() {
    // Found by fuzzing (tests/fuzz/gltf/): the gltf crate's validation indexed the
    // accessors with the POSITION attribute unchecked and panicked.
    let json = br#"{"asset":{"version":"2.0"},"accessors":[],
        "meshes":[{"primitives":[{"attributes":{"POSITION":5}}]}],
        "nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0}"#;
    let e = threedflow::io::gltf::read_gltf("x.gltf", json, &mut |_| unreachable!())
        .expect_err("refused");
    assert!(
        e.to_string()
            .starts_with("x.gltf: mesh 0 takes its positions from accessor 5, and the file has 0"),
        "{e}"
    );
}

#[test]
fn a_gltf_whose_indices_are_floats_is_refused() {
    // Found by fuzzing (tests/fuzz/gltf/): the gltf crate's index reader reached
    // `unreachable!` for a float accessor.
    let bin = [0u8; 48];
    let b64 = base64::Engine::encode(&base64::engine::general_purpose::STANDARD, bin);
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},
        "buffers":[{{"byteLength":48,"uri":"data:application/octet-stream;base64,{b64}"}}],
        "bufferViews":[{{"buffer":0,"byteLength":36}},{{"buffer":0,"byteOffset":36,"byteLength":12}}],
        "accessors":[
          {{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[0,0,0]}},
          {{"bufferView":1,"componentType":5126,"count":3,"type":"SCALAR"}}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],
        "nodes":[{{"mesh":0}}],"scenes":[{{"nodes":[0]}}],"scene":0}}"#
    );
    let e = threedflow::io::gltf::read_gltf("x.gltf", json.as_bytes(), &mut |_| unreachable!())
        .expect_err("refused");
    assert!(
        e.to_string()
            .starts_with("x.gltf: mesh 0 has indices of type F32 Scalar"),
        "{e}"
    );
}

/// A zip file on disk is inflated on two threads at once (a second handle on the file):
/// the session is the one read from the same bytes in memory on one, for seeded sessions
/// of every edit kind, with sidecars; and an error is the first in the entries' order.
#[test]
fn a_zip_file_read_two_entries_at_a_time_gives_the_session_read_one_at_a_time() {
    use threedflow::synth::{write_zip, Generator, SynthConfig};
    let dir = std::env::temp_dir().join(format!("threedflow-two-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    for seed in 1..6u64 {
        let mut bytes = std::io::Cursor::new(Vec::new());
        write_zip(
            Generator::new(SynthConfig::mixed(seed, 6, 9 + seed as usize)),
            &mut bytes,
        )
        .expect("zip");
        let bytes = bytes.into_inner();
        let path = dir.join(format!("s{seed}.zip"));
        std::fs::write(&path, &bytes).expect("write");
        let mut on_disk = Source::open(&path).expect("opens");
        assert!(on_disk.second_handle().is_some(), "a file opens twice");
        let (a, ia) = read_session(&mut on_disk, &mut Control::quiet()).expect("reads");
        let mut in_memory = Source::zip_bytes("s.zip", bytes).expect("zip");
        assert!(
            in_memory.second_handle().is_none(),
            "bytes in memory have one handle"
        );
        let (b, ib) = read_session(&mut in_memory, &mut Control::quiet()).expect("reads");
        assert_eq!(a.to_parts(), b.to_parts(), "seed {seed}");
        assert_eq!(ia.bytes_read, ib.bytes_read);
        let reports = |s: &threedflow::flow::Session| -> Vec<String> {
            s.snapshots.iter().map(|r| format!("{r:?}")).collect()
        };
        assert_eq!(
            reports(&a),
            reports(&b),
            "the same snapshots, sidecars and warnings"
        );
    }
    // Entries 3 and 6 are broken (one on each thread): the error names entry 3.
    let mut entries: Vec<(String, Vec<u8>)> = (0..8)
        .map(|k| (format!("{k}.obj"), QUAD.as_bytes().to_vec()))
        .collect();
    entries[3].1 = b"v 0 0 0\nf 1 2 9\n".to_vec();
    entries[6].1 = b"v 0 0 0\nf 1 2 9\n".to_vec();
    let refs: Vec<(&str, &[u8])> = entries
        .iter()
        .map(|(n, b)| (n.as_str(), b.as_slice()))
        .collect();
    let path = dir.join("broken.zip");
    std::fs::write(&path, zip_of(&refs)).expect("write");
    let e = read_session(
        &mut Source::open(&path).expect("opens"),
        &mut Control::quiet(),
    )
    .expect_err("broken")
    .to_string();
    assert!(e.contains("3.obj") && !e.contains("6.obj"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `synth --ply` writes the recorder's binary PLY: each seeded session reads back as the
/// same session (positions to the bit, faces, sidecars) as its OBJ twin.
#[test]
fn a_synthetic_session_in_binary_ply_reads_as_its_obj_twin() {
    use threedflow::synth::{write_zip_as, Generator, SnapshotFormat, SynthConfig};
    for seed in 1..4u64 {
        let zip = |format| {
            let mut bytes = std::io::Cursor::new(Vec::new());
            write_zip_as(
                Generator::new(SynthConfig::mixed(seed, 5, 8)),
                &mut bytes,
                format,
            )
            .expect("zip");
            read_zip(bytes.into_inner()).expect("reads")
        };
        let (obj, ply) = (zip(SnapshotFormat::Obj), zip(SnapshotFormat::Ply));
        let (mut a, b) = (obj.to_parts(), ply.to_parts());
        assert!(a.names.iter().all(|n| n.ends_with(".obj")));
        assert!(b.names.iter().all(|n| n.ends_with(".ply")));
        a.names = b.names.clone();
        assert_eq!(a, b, "seed {seed}: the same session but for the names");
        assert_eq!(
            obj.snapshots
                .iter()
                .map(|r| r.annotation.is_some())
                .collect::<Vec<_>>(),
            ply.snapshots
                .iter()
                .map(|r| r.annotation.is_some())
                .collect::<Vec<_>>(),
        );
    }
}

/// What the page's helper workers do, natively: snapshots parsed out of order from
/// separate handles on the archive, handed to a `SessionReader` in order, give the
/// session `read_session` gives, sidecars and their warnings included.
#[test]
fn snapshots_parsed_out_of_order_and_pushed_in_order_give_the_same_session() {
    use threedflow::io::{parse_snapshot, session_bin, SessionReader};
    let mut entries: Vec<(String, Vec<u8>)> = Vec::new();
    let gen = threedflow::synth::Generator::new(threedflow::synth::SynthConfig::mixed(11, 8, 14));
    let mut broken = false;
    for (name, mesh, ann) in gen {
        let mut obj = Vec::new();
        threedflow::synth::write_obj(&mesh, &mut obj).expect("obj");
        let stem = name.trim_end_matches(".obj").to_string();
        entries.push((name, obj));
        let side = format!("{stem}.json");
        match ann {
            // One sidecar is broken: its warning must come through too.
            _ if !broken => {
                broken = true;
                entries.push((side, b"{ not json".to_vec()));
            }
            Some(a) => entries.push((
                side,
                threedflow::io::sidecar::write_sidecar(&a).into_bytes(),
            )),
            None => {}
        }
    }
    let refs: Vec<(&str, &[u8])> = entries
        .iter()
        .map(|(n, b)| (n.as_str(), b.as_slice()))
        .collect();
    let zip = zip_of(&refs);
    let mut whole = Source::zip_bytes("s.zip", zip.clone()).expect("zip");
    let (want, want_import) = read_session(&mut whole, &mut Control::quiet()).expect("session");

    let src = Source::zip_bytes("s.zip", zip.clone()).expect("zip");
    let mut reader = SessionReader::new(&src).expect("plan");
    let snaps = reader.snapshots().to_vec();
    // Two "helpers", each with its own handle, parse every other snapshot, latest first.
    let mut parsed: Vec<Option<_>> = (0..snaps.len()).map(|_| None).collect();
    for h in 0..2 {
        let mut mine = Source::zip_bytes("s.zip", zip.clone()).expect("zip");
        for k in (h..snaps.len()).step_by(2).rev() {
            parsed[k] = Some(parse_snapshot(&mut mine, &snaps[k].0, snaps[k].1));
        }
    }
    for p in parsed {
        reader
            .push(p.expect("parsed"), &mut Control::quiet())
            .expect("diffed");
    }
    assert!(reader.done());
    let (got, import) = reader.finish(&mut Control::quiet()).expect("session");
    assert_eq!(session_bin::encode(&got), session_bin::encode(&want));
    assert_eq!(import.bytes_read, want_import.bytes_read);
    assert_eq!(got.snapshots, want.snapshots);
    assert!(
        want.snapshots.iter().any(|r| !r.warnings.is_empty()),
        "the broken sidecar warns"
    );
    assert!(
        want.snapshots.iter().any(|r| r.annotation.is_some()),
        "sidecars are read"
    );
}

/// Counted in the reader, the whole archive's limit refuses the snapshot that passes it,
/// naming the archive, the entry and the limit.
#[test]
fn the_readers_total_limit_refuses_the_snapshot_past_it() {
    use threedflow::io::{parse_snapshot, SessionReader};
    let zip = zip_of(&[
        ("s/1.obj", QUAD.as_bytes()),
        ("s/2.obj", QUAD_UP.as_bytes()),
    ]);
    let mut src = Source::zip_bytes("s.zip", zip).expect("zip");
    let mut reader = SessionReader::new(&src).expect("plan");
    reader.limit_total(QUAD.len() as u64 + 10);
    let snaps = reader.snapshots().to_vec();
    let first = parse_snapshot(&mut src, &snaps[0].0, snaps[0].1);
    reader
        .push(first, &mut Control::quiet())
        .expect("within the limit");
    let second = parse_snapshot(&mut src, &snaps[1].0, snaps[1].1);
    let e = reader
        .push(second, &mut Control::quiet())
        .expect_err("past the limit")
        .to_string();
    assert!(
        e.contains("s.zip") && e.contains("s/2.obj") && e.contains("whole archive"),
        "{e}"
    );
}

/// Where each read started and how many bytes it returned.
type ReadLog = std::sync::Arc<std::sync::Mutex<Vec<(u64, usize)>>>;

/// A zip's bytes that logs its reads.
struct Watched {
    inner: std::io::Cursor<Vec<u8>>,
    reads: ReadLog,
}

impl std::io::Read for Watched {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let at = self.inner.position();
        let n = self.inner.read(buf)?;
        self.reads.lock().expect("log").push((at, n));
        Ok(n)
    }
}

impl std::io::Seek for Watched {
    fn seek(&mut self, to: std::io::SeekFrom) -> std::io::Result<u64> {
        self.inner.seek(to)
    }
}

/// A zip of `names`, each holding `body`, read through [`Watched`]: the source, where
/// its central directory starts, and its read log (emptied once open).
fn watched_zip(names: &[&str], body: &[u8]) -> (Source, u64, ReadLog) {
    let entries: Vec<(&str, &[u8])> = names.iter().map(|&n| (n, body)).collect();
    let bytes = zip_of(&entries);
    let dir_start = zip::ZipArchive::new(std::io::Cursor::new(bytes.clone()))
        .expect("zip")
        .central_directory_start();
    let reads = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let watched = Watched {
        inner: std::io::Cursor::new(bytes),
        reads: reads.clone(),
    };
    let src = Source::zip("test.zip", Box::new(watched)).expect("zip");
    reads.lock().expect("log").clear();
    (src, dir_start, reads)
}

/// An entry's size is the central directory's: once the zip is open, asking for every
/// entry's reads nothing before the directory. (The page's worker reads a dropped zip
/// where it lies, a chunk of the file at a time: a seek to each entry's own header read
/// the whole file once before the first snapshot was parsed.)
#[test]
fn entry_sizes_come_from_the_central_directory() {
    let big = "v 0 0 0\n".repeat(4000);
    let names = ["s/0.obj", "s/1.obj", "s/2.obj"];
    let (mut src, dir_start, reads) = watched_zip(&names, big.as_bytes());
    for n in names {
        assert_eq!(src.entry_size(n), Some(big.len() as u64), "{n}");
    }
    let log = reads.lock().expect("log").clone();
    assert!(
        log.iter().all(|&(at, _)| at >= dir_start),
        "reads {log:?}, the directory starts at {dir_start}"
    );
    // Reading an entry still works, and is the size said.
    assert_eq!(src.read("s/1.obj").expect("entry").len(), big.len());
}

/// Reading an entry reads only within its extent (what a helper worker fetches from the
/// file before it inflates the entry), for each entry of a zip, in any order.
#[test]
fn reading_an_entry_stays_within_its_extent() {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let body: String = (0..6000)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            format!("v {} 0 0\n", state % 1000)
        })
        .collect();
    let names = ["s/0.obj", "s/1.obj", "s/2.obj"];
    let (mut src, _, reads) = watched_zip(&names, body.as_bytes());
    let mut extents = Vec::new();
    for n in ["s/2.obj", "s/0.obj", "s/1.obj"] {
        let (at, len) = src.entry_extent(n).expect("a zip entry has an extent");
        reads.lock().expect("log").clear();
        assert_eq!(src.read(n).expect("entry"), body.as_bytes(), "{n}");
        let log = reads.lock().expect("log").clone();
        assert!(!log.is_empty());
        for (r, k) in log {
            assert!(
                r >= at && r + k as u64 <= at + len,
                "{n}: read {k} bytes at {r}, outside {at}+{len}"
            );
        }
        extents.push((at, len));
    }
    // Each extent holds its own entry's data, which is far larger than the slack allowed.
    let compressed = extents.iter().map(|&(_, len)| len).min().expect("3");
    assert!(compressed > 2048, "{extents:?}");
    assert_eq!(
        Source::files("loose", vec![("a.obj".into(), vec![])]).entry_extent("a.obj"),
        None
    );
}

/// Parsing a snapshot reads only within its parts (`snapshot_extents`: its entry and, when
/// it has one, its sidecar; what the page's reading worker reads for a helper), each
/// snapshot of a zip in any order, with and without a sidecar.
#[test]
fn parsing_a_snapshot_stays_within_its_parts() {
    use threedflow::io::{parse_snapshot, SessionReader};
    let mesh = |k: usize| {
        let mut s: String = (0..3000)
            .map(|i| format!("v {} {} {k}\n", i % 97, i / 97))
            .collect();
        s += "f 1 2 3\nf 2 3 4\n";
        s
    };
    let sidecar = br#"{"strokes": [{"tool": "draw", "points": [[0, 0, 0], [1, 1, 1]]}]}"#;
    let (m0, m1, m2) = (mesh(0), mesh(1), mesh(2));
    let bytes = zip_of(&[
        ("s/0.obj", m0.as_bytes()),
        ("s/0.json", sidecar),
        ("s/1.obj", m1.as_bytes()),
        ("s/2.obj", m2.as_bytes()),
        ("s/2.json", sidecar),
    ]);
    let reads = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let watched = Watched {
        inner: std::io::Cursor::new(bytes),
        reads: reads.clone(),
    };
    let mut src = Source::zip("test.zip", Box::new(watched)).expect("zip");
    let snaps = SessionReader::new(&src).expect("plan").snapshots().to_vec();
    for k in [2, 0, 1] {
        let (entry, format) = &snaps[k];
        let parts = src.snapshot_extents(entry);
        assert_eq!(
            parts.len(),
            if k == 1 { 1 } else { 2 },
            "{entry}: {parts:?}"
        );
        reads.lock().expect("log").clear();
        let parsed = parse_snapshot(&mut src, entry, *format).expect("parsed");
        assert_eq!(parsed.sidecar.is_some(), k != 1);
        let log = reads.lock().expect("log").clone();
        assert!(!log.is_empty());
        for (r, n) in log {
            assert!(
                parts
                    .iter()
                    .any(|&(at, len)| r >= at && r + n as u64 <= at + len),
                "{entry}: read {n} bytes at {r}, outside {parts:?}"
            );
        }
    }
    assert!(Source::files("loose", vec![("a.obj".into(), vec![])])
        .snapshot_extents("a.obj")
        .is_empty());
}
