//! The command-line tool as a user runs it: output piped into a reader that stops early.

use std::process::{Command, Stdio};

#[test]
fn info_into_a_closed_pipe_exits_cleanly() {
    let dir = std::env::temp_dir().join(format!("threedflow-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    for i in 0..3 {
        let z = i as f32 * 0.5;
        let obj = format!("v 0 0 0\nv 1 0 0\nv 1 1 {z}\nv 0 1 0\nf 1 2 3 4\n");
        std::fs::write(dir.join(format!("{i}.obj")), obj).expect("snapshot written");
    }
    let mut child = Command::new(env!("CARGO_BIN_EXE_threedflow"))
        .arg("info")
        .arg(&dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the CLI starts");
    drop(child.stdout.take()); // like `| head -0`: nobody reads
    let out = child.wait_with_output().expect("the CLI ends");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "exit {:?}, stderr: {stderr}",
        out.status
    );
    assert!(!stderr.contains("panicked"), "stderr: {stderr}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn addon_zip_holds_the_recorder_source() {
    let out = std::env::temp_dir().join(format!("threedflow-addon-{}.zip", std::process::id()));
    let st = Command::new(env!("CARGO_BIN_EXE_threedflow"))
        .arg("addon")
        .arg("-o")
        .arg(&out)
        .status()
        .expect("the CLI starts");
    assert!(st.success());
    let bytes = std::fs::read(&out).expect("zip written");
    assert_eq!(
        bytes,
        threedflow::io::addon::addon_zip(),
        "the same bytes every time"
    );
    let mut z = zip::ZipArchive::new(std::io::Cursor::new(bytes)).expect("a zip");
    // Every module of the package, byte for byte, and nothing else.
    let dir = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/recorder/blender/threedflow_recorder"
    );
    let mut sources: Vec<String> = std::fs::read_dir(dir)
        .expect("the package")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".py"))
        .collect();
    sources.sort();
    assert!(sources.contains(&"__init__.py".to_string()));
    assert_eq!(z.len(), sources.len());
    for name in &sources {
        let mut text = String::new();
        std::io::Read::read_to_string(
            &mut z
                .by_name(&format!("threedflow_recorder/{name}"))
                .expect("the module"),
            &mut text,
        )
        .expect("utf-8");
        let source = std::fs::read_to_string(format!("{dir}/{name}")).expect("source");
        assert_eq!(text, source, "{name}");
    }
    std::fs::remove_file(&out).ok();
}

#[test]
fn quality_compares_the_summary_with_uniform_runs_per_number_of_steps() {
    let demo = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("static/demo.zip");
    let out = Command::new(env!("CARGO_BIN_EXE_threedflow"))
        .args([
            "quality",
            demo.to_str().expect("a path"),
            "--steps",
            "2,6,99",
        ])
        .output()
        .expect("run threedflow quality");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let rows: Vec<&str> = text.lines().skip(2).collect();
    assert_eq!(rows.len(), 3, "{text}");
    for (row, k) in rows[..2].iter().zip(["2", "6"]) {
        assert!(row.trim_start().starts_with(k), "{row}");
        // dispersion, spread and area: each "summary/uniform (ratio)".
        assert_eq!(row.matches('/').count(), 3, "{row}");
        assert_eq!(row.matches('(').count(), 3, "{row}");
    }
    assert!(rows[2].contains("the session has 24 edits"), "{}", rows[2]);
}
