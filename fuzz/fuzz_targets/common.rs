//! What the targets share: a read session summarized (small sessions only, to keep the
//! fuzzer fast), so that what a reader lets through cannot crash the engine.
#![allow(dead_code)]

use threedflow::flow::{Control, Summary, Weights};
use threedflow::io::{read_session, Source};

/// Reads `src` as the page and the CLI do; a session that reads is summarized.
pub fn read_and_summarize(src: &mut Source) {
    if let Ok((session, _)) = read_session(src, &mut Control::quiet()) {
        summarize(&session);
    }
}

/// Summarizes a session of at most a few thousand faces.
pub fn summarize(session: &threedflow::flow::Session) {
    if session.num_instances() <= 4000 && session.num_deltas() <= 64 {
        let _ = Summary::compute(session, Weights::default(), &mut Control::quiet());
    }
}

/// A mesh a reader accepted, diffed into a one- or two-snapshot session and summarized.
pub fn diff(mesh: &threedflow::flow::PolyMesh) {
    let mut b = threedflow::flow::SessionBuilder::new();
    if b.push("a", &threedflow::flow::PolyMesh::default(), None)
        .is_err()
    {
        return;
    }
    if b.push("b", mesh, None).is_ok() {
        if let Ok(s) = b.finish() {
            summarize(&s);
        }
    }
}

/// The bytes up to a first NUL (else all of them) as an OBJ text read before, and the
/// rest read against it (`obj_lines`): what the fast path reads from it whole, or given
/// back unread.
pub fn obj_after(data: &[u8]) {
    use threedflow::io::obj_lines::{read_obj_after, read_obj_lines};
    let (before, after) = match data.iter().position(|&b| b == 0) {
        Some(k) => (&data[..k], &data[k + 1..]),
        None => (data, data),
    };
    if let Ok((mesh, lines)) = read_obj_lines(before.to_vec()) {
        let whole = read_obj_lines(after.to_vec());
        match read_obj_after(after.to_vec(), &lines, &mesh) {
            Ok(read) => assert_eq!(Ok(read), whole, "read against the text before"),
            Err(back) => assert_eq!(back, after, "the text given back"),
        }
    }
}
