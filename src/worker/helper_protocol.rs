//! The reading worker ↔ its helper workers: each helper inflates and parses the snapshots
//! it is asked for, from the same file, and hands each back as flat buffers; the reading
//! worker diffs them in order. Typed like the page's protocol (serde, tagged by `kind`,
//! the bulk beside as transferred buffers) and checked on arrival (native tests).

use super::protocol::{read_items, Buffers, InBuffer};
use crate::flow::PolyMesh;
use crate::io::ParsedSnapshot;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

/// Reading worker → helper.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum ToHelper {
    /// Read from this zip (the one blob).
    Open {
        /// The file's name, for messages.
        name: String,
    },
    /// Inflate and parse snapshot `index` of the session, the entry `entry`. Its
    /// buffers: the bytes of the file at each offset in `parts` (its entry and sidecar,
    /// read by the reading worker, `prefetch`); what lies outside them the helper reads.
    Parse {
        /// Its place in the session's natural order.
        index: usize,
        /// The entry's name in the zip.
        entry: String,
        /// Where each buffer starts in the file.
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        parts: Vec<u64>,
    },
}

/// Helper → reading worker.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum FromHelper {
    /// Started: it hears messages from now on.
    Ready,
    /// Snapshot `index` parsed. Its buffers: positions (f32 x, y, z), corners (u32), face
    /// sizes (u32), then the sidecar's bytes when `sidecar` names one. With `changes`, the
    /// mesh travels as its changes from the one this helper sent before: the buffers then
    /// start with the runs of vertices that changed (u32 first, count) and their
    /// positions, in place of all the positions.
    Parsed {
        /// Its place in the session's natural order.
        index: usize,
        /// The entry's name.
        entry: String,
        /// The sidecar's name, when the snapshot has one.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        sidecar: Option<String>,
        /// Bytes the entry inflated to.
        bytes: u64,
        /// Sent as changes from the mesh this helper sent before.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        changes: Option<Changes>,
    },
    /// Snapshot `index` could not be read or parsed: the message says why.
    Failed {
        /// Its place in the session's natural order.
        index: usize,
        /// The error, naming the file and entry.
        message: String,
    },
}

impl Buffers for ToHelper {
    fn buffers(&self) -> usize {
        match self {
            ToHelper::Open { .. } => 1,
            ToHelper::Parse { parts, .. } => parts.len(),
        }
    }
}

impl Buffers for FromHelper {
    fn buffers(&self) -> usize {
        match self {
            FromHelper::Parsed {
                sidecar, changes, ..
            } => 3 + changes.is_some() as usize + sidecar.is_some() as usize,
            FromHelper::Ready | FromHelper::Failed { .. } => 0,
        }
    }
}

/// How a mesh sent as changes differs from the one before it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Changes {
    /// Its number of vertices.
    pub vertices: usize,
    /// Its faces are the mesh before's (their two buffers are then empty).
    pub same_faces: bool,
}

/// Meshes of up to this many bytes are kept, on both sides, as the base the same helper's
/// next snapshot is sent against: snapshots of a session mostly move a few vertices, so
/// the next one travels as a small fraction of its size. A bigger one is not kept (the
/// reading worker would hold one per helper), and the next one travels whole.
pub const KEPT_BYTES: usize = 64 << 20;

/// Whether `mesh` is kept as the base of its helper's next snapshot ([`KEPT_BYTES`]):
/// both sides decide alike on the same mesh.
pub fn kept(mesh: &PolyMesh) -> bool {
    let bytes = 12 * mesh.positions.len() + 4 * (mesh.indices.len() + mesh.face_sizes.len());
    bytes <= KEPT_BYTES
}

/// Whether two runs of words are alike. Folded without an early exit within a chunk, so
/// that it vectorizes: the standard comparison of slices is `memcmp`, a loop over bytes
/// on wasm32 (a snapshot's faces compared that way took a millisecond).
fn same_words(a: &[u32], b: &[u32]) -> bool {
    const CHUNK: usize = 1024;
    a.len() == b.len()
        && (a.chunks(CHUNK).zip(b.chunks(CHUNK)))
            .all(|(x, y)| x.iter().zip(y).fold(0, |d, (p, q)| d | (p ^ q)) == 0)
}

fn words(p: &[[f32; 3]]) -> &[u32] {
    bytemuck::cast_slice(p)
}

/// The vertices of `now` that differ from `before` (bit for bit) or lie past its end, as
/// runs (first, count) and their positions in turn.
pub fn changed_runs(before: &[[f32; 3]], now: &[[f32; 3]]) -> (Vec<u32>, Vec<[f32; 3]>) {
    const BLOCK: usize = 64;
    let bits = |p: [f32; 3]| p.map(f32::to_bits);
    let same = |i: usize| i < before.len() && bits(before[i]) == bits(now[i]);
    let (mut runs, mut values) = (Vec::new(), Vec::new());
    let mut i = 0;
    while i < now.len() {
        // Whole blocks alike are skipped at once.
        let end = (i + BLOCK).min(now.len());
        if end <= before.len() && same_words(words(&before[i..end]), words(&now[i..end])) {
            i = end;
            continue;
        }
        // Within the block, vertex by vertex.
        while i < end {
            if same(i) {
                i += 1;
                continue;
            }
            let first = i;
            while i < now.len() && !same(i) {
                i += 1;
            }
            runs.extend([first as u32, (i - first) as u32]);
            values.extend_from_slice(&now[first..i]);
        }
    }
    (runs, values)
}

/// Makes `positions` (as `before` of `changed_runs(before, now)`) the positions it was
/// made from: cut or grown to `vertices`, with the runs' in place. Runs out of order,
/// past the end, or leaving a vertex past `before`'s end unset are refused.
pub fn apply_runs(
    out: &mut Vec<[f32; 3]>,
    vertices: usize,
    runs: &[u32],
    values: &[[f32; 3]],
) -> Result<(), &'static str> {
    if !runs.len().is_multiple_of(2) {
        return Err("runs of changed vertices without their counts");
    }
    let before = out.len();
    out.truncate(vertices);
    out.resize(vertices, [0.0; 3]);
    let (mut at, mut end, mut past) = (0usize, 0usize, 0usize);
    for r in runs.chunks_exact(2) {
        let (first, n) = (r[0] as usize, r[1] as usize);
        if n == 0 || first < end || first + n > vertices || at + n > values.len() {
            return Err("runs of changed vertices out of order or past the mesh");
        }
        out[first..first + n].copy_from_slice(&values[at..at + n]);
        past += (first + n).saturating_sub(first.max(before));
        (at, end) = (at + n, first + n);
    }
    if at != values.len() || past != vertices.saturating_sub(before) {
        return Err("changed vertices that do not match their runs");
    }
    Ok(())
}

/// A parsed snapshot as a message and its buffers: as its changes from `before` (the mesh
/// this helper sent last, where [`kept`]), else whole.
pub fn parsed_message<'a>(
    index: usize,
    p: &'a ParsedSnapshot,
    before: Option<&PolyMesh>,
) -> (FromHelper, Vec<Cow<'a, [u8]>>) {
    let m = &p.mesh;
    let whole = |v: &'a [u32]| Cow::Borrowed(bytemuck::cast_slice(v));
    let (changes, mut buffers) = match before {
        Some(b) => {
            let (runs, values) = changed_runs(&b.positions, &m.positions);
            let same_faces =
                same_words(&b.face_sizes, &m.face_sizes) && same_words(&b.indices, &m.indices);
            let faces = |v: &'a [u32]| {
                if same_faces {
                    Cow::Borrowed(&[][..])
                } else {
                    whole(v)
                }
            };
            let changes = Changes {
                vertices: m.positions.len(),
                same_faces,
            };
            let runs = Cow::Owned(bytemuck::cast_slice(&runs).to_vec());
            let values = Cow::Owned(bytemuck::cast_slice(&values).to_vec());
            (
                Some(changes),
                vec![runs, values, faces(&m.indices), faces(&m.face_sizes)],
            )
        }
        None => {
            let positions = Cow::Borrowed(bytemuck::cast_slice(&m.positions));
            (
                None,
                vec![positions, whole(&m.indices), whole(&m.face_sizes)],
            )
        }
    };
    if let Some((_, b)) = &p.sidecar {
        buffers.push(Cow::Borrowed(b));
    }
    let msg = FromHelper::Parsed {
        index,
        entry: p.entry.clone(),
        sidecar: p.sidecar.as_ref().map(|(n, _)| n.clone()),
        bytes: p.bytes,
        changes,
    };
    (msg, buffers)
}

/// The snapshot a `Parsed` message and its buffers hold (`None` for another message),
/// checked; one sent as changes is rebuilt on `before`, the mesh the same helper sent
/// last, where [`kept`].
pub fn parsed_snapshot(
    msg: FromHelper,
    mut buffers: Vec<impl InBuffer>,
    before: Option<Cow<'_, PolyMesh>>,
) -> Option<Result<(usize, ParsedSnapshot), String>> {
    let FromHelper::Parsed {
        index,
        entry,
        sidecar,
        bytes,
        changes,
    } = msg
    else {
        return None;
    };
    let bad = |what: &str| Err(format!("{entry}: a helper sent {what}; reload the page"));
    const SIZE: &str = "buffers of a size no mesh has";
    let wanted = 3 + changes.is_some() as usize + sidecar.is_some() as usize;
    if buffers.len() != wanted {
        return Some(bad("the wrong number of buffers"));
    }
    // The sidecar's bytes come last (their count was checked above).
    let side =
        sidecar.and_then(|n| Some((n, read_items::<u8>(&buffers.pop()?, "a sidecar").ok()?)));
    let faces_at = buffers.len() - 2;
    let read = |k: usize| read_items::<u32>(&buffers[k], "corners or face sizes");
    let (Ok(mut indices), Ok(mut face_sizes)) = (read(faces_at), read(faces_at + 1)) else {
        return Some(bad(SIZE));
    };
    let positions = match (changes, before) {
        (None, _) => read_items::<[f32; 3]>(&buffers[0], "positions").map_err(|_| SIZE.into()),
        (Some(_), None) => return Some(bad("changes from a mesh it did not send")),
        (Some(c), Some(b)) => {
            if c.same_faces && !(indices.is_empty() && face_sizes.is_empty()) {
                return Some(bad("faces besides the same faces"));
            }
            // A mesh given (no longer wanted as it was) is made the new one in place;
            // one lent is copied.
            let mut positions = match b {
                Cow::Owned(m) => {
                    if c.same_faces {
                        (indices, face_sizes) = (m.indices, m.face_sizes);
                    }
                    m.positions
                }
                Cow::Borrowed(m) => {
                    if c.same_faces {
                        (indices, face_sizes) = (m.indices.clone(), m.face_sizes.clone());
                    }
                    m.positions.clone()
                }
            };
            let runs = read_items::<u32>(&buffers[0], "runs");
            let values = read_items::<[f32; 3]>(&buffers[1], "positions");
            match (runs, values) {
                (Ok(runs), Ok(values)) => apply_runs(&mut positions, c.vertices, &runs, &values)
                    .map(|()| positions)
                    .map_err(|e| e.to_string()),
                _ => Err(SIZE.to_string()),
            }
        }
    };
    let positions = match positions {
        Ok(p) => p,
        Err(e) => return Some(bad(&e)),
    };
    let mesh = PolyMesh {
        positions,
        indices,
        face_sizes,
    };
    let corners: u64 = mesh.face_sizes.iter().map(|&n| n as u64).sum();
    if corners != mesh.indices.len() as u64 {
        return Some(bad("face sizes that do not add up to its corners"));
    }
    Some(Ok((
        index,
        ParsedSnapshot {
            entry,
            mesh,
            sidecar: side,
            bytes,
        },
    )))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::worker::protocol::{decode, encode};

    fn snapshot(sidecar: bool) -> ParsedSnapshot {
        let mut mesh = PolyMesh {
            positions: vec![
                [0.0, 1.5, -2.0],
                [1.0, 0.0, 0.0],
                [0.0, 0.0, 1.0],
                [3.0, 3.0, 3.0],
            ],
            ..PolyMesh::default()
        };
        mesh.push_face(&[0, 1, 2]);
        mesh.push_face(&[0, 2, 3, 1]);
        ParsedSnapshot {
            entry: "s/0002.obj".into(),
            mesh,
            sidecar: sidecar.then(|| ("s/0002.json".into(), b"{\"strokes\": []}".to_vec())),
            bytes: 1234,
        }
    }

    /// A parsed snapshot crosses as JSON and buffers and comes back equal, with and
    /// without a sidecar.
    #[test]
    fn a_parsed_snapshot_reads_back_as_sent() {
        for side in [false, true] {
            let p = snapshot(side);
            let (msg, buffers) = parsed_message(7, &p, None);
            let owned: Vec<Vec<u8>> = buffers.iter().map(|b| b.to_vec()).collect();
            let back: FromHelper =
                decode(&encode(&msg), owned.len(), "a helper").expect("well-formed");
            let got = parsed_snapshot(back, owned, None)
                .expect("a Parsed")
                .expect("valid");
            assert_eq!(got, (7, p));
        }
        for m in [
            ToHelper::Parse {
                index: 3,
                entry: "a.obj".into(),
                parts: Vec::new(),
            },
            ToHelper::Parse {
                index: 4,
                entry: "b.obj".into(),
                parts: vec![0, 1 << 40],
            },
            ToHelper::Open {
                name: "a.zip".into(),
            },
        ] {
            let back: ToHelper =
                decode(&encode(&m), m.buffers(), "the worker").expect("well-formed");
            assert_eq!(back, m);
        }
        // A request whose parts and buffers disagree in number is refused.
        let two = ToHelper::Parse {
            index: 4,
            entry: "b.obj".into(),
            parts: vec![0, 9],
        };
        assert!(decode::<ToHelper>(&encode(&two), 1, "the worker").is_err());
    }

    /// Buffers that no mesh has are an error naming the entry, never a mesh.
    #[test]
    fn damaged_buffers_are_refused() {
        let p = snapshot(false);
        let (msg, buffers) = parsed_message(0, &p, None);
        let owned: Vec<Vec<u8>> = buffers.iter().map(|b| b.to_vec()).collect();
        let mut short = owned.clone();
        short[0].pop();
        let mut sizes = owned.clone();
        sizes[2] = bytemuck::cast_slice(&[3u32, 3]).to_vec();
        for (bufs, what) in [
            (short, "a size no mesh has"),
            (sizes, "do not add up"),
            (owned[..2].to_vec(), "wrong number"),
        ] {
            let e = parsed_snapshot(msg.clone(), bufs, None)
                .expect("a Parsed")
                .expect_err("refused");
            assert!(e.contains("s/0002.obj") && e.contains(what), "{e}");
        }
        assert!(parsed_snapshot(FromHelper::Ready, Vec::<Vec<u8>>::new(), None).is_none());
        assert!(decode::<FromHelper>(&encode(&msg), 2, "a helper").is_err());
    }

    /// The vertices a scan finds changed: past `before`'s end, or other bits.
    fn changed_by_scan(before: &[[f32; 3]], now: &[[f32; 3]]) -> Vec<usize> {
        (0..now.len())
            .filter(|&i| {
                i >= before.len() || before[i].map(f32::to_bits) != now[i].map(f32::to_bits)
            })
            .collect()
    }

    /// Seeded random positions, from few values so that many are alike (and -0.0 beside
    /// 0.0, alike as numbers but not as bits).
    fn positions(rng: &mut crate::synth::Rng, n: usize) -> Vec<[f32; 3]> {
        let pick = |rng: &mut crate::synth::Rng| [0.0, -0.0, 1.0, 0.5][rng.below(4)];
        (0..n).map(|_| [pick(rng), pick(rng), pick(rng)]).collect()
    }

    /// The runs hold exactly the vertices a scan finds changed, and rebuild the positions
    /// bit for bit, whatever the two lengths.
    #[test]
    fn changed_runs_match_a_scan_and_rebuild_the_positions() {
        let mut rng = crate::synth::Rng::new(12);
        for case in 0..2000 {
            let n = rng.below(3000);
            let before = positions(&mut rng, n);
            let mut now = match case % 4 {
                // Mostly the same (a sculpt stroke): a few moved, here and there.
                0 | 1 => before.clone(),
                _ => {
                    let n = rng.below(3000);
                    positions(&mut rng, n)
                }
            };
            for _ in 0..rng.below(6) {
                if !now.is_empty() {
                    let k = rng.below(now.len());
                    now[k] = positions(&mut rng, 1)[0];
                }
            }
            if case % 4 == 1 {
                now.truncate(rng.below(now.len() + 1));
                let n = rng.below(70);
                now.extend(positions(&mut rng, n));
            }
            let alike = before.len() == now.len() && changed_by_scan(&before, &now).is_empty();
            assert_eq!(
                same_words(words(&before), words(&now)),
                alike,
                "case {case}"
            );
            let (runs, values) = changed_runs(&before, &now);
            let listed: Vec<usize> = (runs.chunks_exact(2))
                .flat_map(|r| r[0] as usize..(r[0] + r[1]) as usize)
                .collect();
            assert_eq!(listed, changed_by_scan(&before, &now), "case {case}");
            assert_eq!(values.len(), listed.len());
            let mut back = before.clone();
            apply_runs(&mut back, now.len(), &runs, &values).expect("applies");
            assert!(same_words(words(&back), words(&now)), "case {case}");
            assert_eq!(back.len(), now.len());
        }
    }

    /// A snapshot sent against the mesh before comes back as sent, in a fraction of the
    /// bytes when it moved a few vertices; its faces travel only where they changed.
    #[test]
    fn a_snapshot_sent_as_changes_reads_back_as_sent() {
        let before = snapshot(false).mesh;
        let mut moved = snapshot(true);
        moved.mesh.positions[1] = [1.0, 0.25, 0.0];
        let mut grown = snapshot(false);
        grown.mesh.positions.push([2.0, 2.0, 2.0]);
        grown.mesh.push_face(&[3, 4, 0]);
        let mut cut = snapshot(false);
        cut.mesh = PolyMesh::default();
        cut.mesh.positions = before.positions[..3].to_vec();
        cut.mesh.push_face(&[2, 1, 0]);
        for (p, same_faces, sent_positions) in [
            (snapshot(false), true, 0),
            (moved, true, 1),
            (grown, false, 1),
            (cut, false, 0),
        ] {
            let (msg, buffers) = parsed_message(3, &p, Some(&before));
            let FromHelper::Parsed {
                changes: Some(c), ..
            } = &msg
            else {
                panic!("sent whole: {msg:?}");
            };
            assert_eq!(
                (c.vertices, c.same_faces),
                (p.mesh.positions.len(), same_faces)
            );
            assert_eq!(buffers[1].len(), 12 * sent_positions);
            let owned: Vec<Vec<u8>> = buffers.iter().map(|b| b.to_vec()).collect();
            let back: FromHelper =
                decode(&encode(&msg), owned.len(), "a helper").expect("well-formed");
            // The mesh before lent (copied) or given (made the new one in place).
            let lent = parsed_snapshot(back.clone(), owned.clone(), Some(Cow::Borrowed(&before)))
                .expect("a Parsed")
                .expect("valid");
            let given = parsed_snapshot(back, owned, Some(Cow::Owned(before.clone())))
                .expect("a Parsed")
                .expect("valid");
            assert_eq!(lent, (3, p.clone()));
            assert_eq!(given, (3, p));
        }
        // Both sides keep a mesh of up to KEPT_BYTES, and only those.
        assert!(kept(&before));
        let big = PolyMesh {
            positions: vec![[0.0; 3]; KEPT_BYTES / 12 + 1],
            ..PolyMesh::default()
        };
        assert!(!kept(&big));
    }

    /// Changes that do not rebuild a mesh, or that come with no mesh before them, are an
    /// error naming the entry.
    #[test]
    fn damaged_changes_are_refused() {
        let before = snapshot(false).mesh;
        let mut p = snapshot(false);
        p.mesh.positions.push([5.0, 5.0, 5.0]);
        p.mesh.positions[0] = [9.0, 9.0, 9.0];
        let (msg, buffers) = parsed_message(1, &p, Some(&before));
        let owned: Vec<Vec<u8>> = buffers.iter().map(|b| b.to_vec()).collect();
        let runs = |r: &[u32]| bytemuck::cast_slice(r).to_vec();
        let with_runs = |r: &[u32]| {
            let mut b = owned.clone();
            b[0] = runs(r);
            b
        };
        let mut faces = owned.clone();
        faces[2] = runs(&[0, 1, 2]);
        for (bufs, base, what) in [
            (owned.clone(), None, "did not send"),
            (with_runs(&[4, 1, 0, 1]), Some(&before), "out of order"),
            (with_runs(&[0, 1, 4, 2]), Some(&before), "past the mesh"),
            (with_runs(&[0, 1]), Some(&before), "do not match"),
            (with_runs(&[0, 1, 4]), Some(&before), "without their counts"),
            (faces, Some(&before), "besides the same faces"),
        ] {
            let lent = base.map(Cow::Borrowed);
            let given = base.map(|b| Cow::Owned(b.clone()));
            for b in [lent, given] {
                let e = parsed_snapshot(msg.clone(), bufs.clone(), b)
                    .expect("a Parsed")
                    .expect_err("refused");
                assert!(e.contains("s/0002.obj") && e.contains(what), "{what}: {e}");
            }
        }
    }
}
