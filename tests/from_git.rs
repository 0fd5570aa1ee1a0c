//! `threedflow from-git`: versions in commit order, renames followed, identical versions
//! skipped, and the zip summarizes. Skipped quietly where git is missing.

use std::path::Path;
use std::process::Command;

fn git(dir: &Path, args: &[&str]) {
    let st = Command::new("git")
        .arg("-C")
        .arg(dir)
        .args([
            "-c",
            "user.name=t",
            "-c",
            "user.email=t@example.invalid",
            "-c",
            "commit.gpgsign=false",
        ])
        .args(args)
        .status()
        .expect("git runs");
    assert!(st.success(), "git {args:?}");
}

fn quad(z: f32) -> String {
    format!("v 0 0 0\nv 1 0 0\nv 1 1 {z}\nv 0 1 0\nf 1 2 3 4\n")
}

#[test]
fn history_becomes_a_session() {
    if Command::new("git").arg("--version").output().is_err() {
        eprintln!("git not installed: skipped");
        return;
    }
    let dir = std::env::temp_dir().join(format!("threedflow-git-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("mkdir");
    git(&dir, &["init", "-q"]);
    std::fs::write(dir.join("part.obj"), quad(0.0)).expect("write");
    git(&dir, &["add", "."]);
    git(&dir, &["commit", "-q", "-m", "first version"]);
    std::fs::write(dir.join("part.obj"), quad(0.5)).expect("write");
    git(&dir, &["commit", "-q", "-am", "raise a corner"]);
    std::fs::create_dir_all(dir.join("models")).expect("mkdir");
    git(&dir, &["mv", "part.obj", "models/part.obj"]);
    git(&dir, &["commit", "-q", "-m", "move into models/"]);
    std::fs::write(dir.join("models/part.obj"), quad(0.8)).expect("write");
    git(&dir, &["commit", "-q", "-am", "raise it more"]);

    let mut buf = std::io::Cursor::new(Vec::new());
    let report =
        threedflow::io::git_history::from_git(&dir, "models/part.obj", &mut buf).expect("from-git");
    let subjects: Vec<&str> = report.written.iter().map(|v| v.subject.as_str()).collect();
    assert_eq!(
        subjects,
        ["first version", "raise a corner", "raise it more"]
    );
    assert_eq!(report.skipped_identical.len(), 1);
    assert_eq!(report.skipped_identical[0].subject, "move into models/");
    assert_eq!(report.written[0].path, "part.obj");

    let mut src = threedflow::io::Source::zip_bytes("h.zip", buf.into_inner()).expect("zip");
    let (s, _) = threedflow::io::read_session(&mut src, &mut threedflow::flow::Control::quiet())
        .expect("session");
    assert_eq!(s.num_deltas(), 3);
    let ann = s.snapshots[1].annotation.as_ref().expect("sidecar");
    assert_eq!(ann.tool.as_deref(), Some("git commit: raise a corner"));
    let sum = threedflow::flow::Summary::compute(
        &s,
        Default::default(),
        &mut threedflow::flow::Control::quiet(),
    )
    .expect("summary");
    assert_eq!(sum.merges.len(), 2);

    let e =
        threedflow::io::git_history::from_git(&dir, "nope.obj", std::io::Cursor::new(Vec::new()))
            .expect_err("no history");
    assert!(e.contains("'nope.obj' has no committed versions"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
