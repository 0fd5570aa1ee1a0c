//! The reading worker ↔ its helper workers: each helper inflates and parses the snapshots
//! it is asked for, from the same file, and hands each back as flat buffers; the reading
//! worker diffs them in order. Typed like the page's protocol (serde, tagged by `kind`,
//! the bulk beside as transferred buffers) and checked on arrival (native tests).

use super::protocol::Buffers;
use crate::flow::PolyMesh;
use crate::io::ParsedSnapshot;
use serde::{Deserialize, Serialize};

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
    /// sizes (u32), then the sidecar's bytes when `sidecar` names one.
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
            FromHelper::Parsed { sidecar, .. } => 3 + sidecar.is_some() as usize,
            FromHelper::Ready | FromHelper::Failed { .. } => 0,
        }
    }
}

/// A parsed snapshot as a message and its buffers.
pub fn parsed_message(index: usize, p: &ParsedSnapshot) -> (FromHelper, Vec<&[u8]>) {
    let mut buffers: Vec<&[u8]> = vec![
        bytemuck::cast_slice(&p.mesh.positions),
        bytemuck::cast_slice(&p.mesh.indices),
        bytemuck::cast_slice(&p.mesh.face_sizes),
    ];
    if let Some((_, b)) = &p.sidecar {
        buffers.push(b);
    }
    let msg = FromHelper::Parsed {
        index,
        entry: p.entry.clone(),
        sidecar: p.sidecar.as_ref().map(|(n, _)| n.clone()),
        bytes: p.bytes,
    };
    (msg, buffers)
}

/// The parsed snapshot a `Parsed` message and its buffers carry, every length checked;
/// `None` for any other message.
pub fn parsed_snapshot(
    msg: FromHelper,
    mut buffers: Vec<Vec<u8>>,
) -> Option<Result<(usize, ParsedSnapshot), String>> {
    let FromHelper::Parsed {
        index,
        entry,
        sidecar,
        bytes,
    } = msg
    else {
        return None;
    };
    let side = match sidecar {
        Some(n) => buffers.pop().map(|b| (n, b)),
        None => None,
    };
    let bad = |what: &str| Err(format!("{entry}: a helper sent {what}; reload the page"));
    let [positions, indices, sizes] = match <[Vec<u8>; 3]>::try_from(buffers) {
        Ok(b) => b,
        Err(_) => return Some(bad("the wrong number of buffers")),
    };
    if positions.len() % 12 != 0 || indices.len() % 4 != 0 || sizes.len() % 4 != 0 {
        return Some(bad("buffers of a size no mesh has"));
    }
    let mesh = PolyMesh {
        positions: bytemuck::pod_collect_to_vec(&positions),
        indices: bytemuck::pod_collect_to_vec(&indices),
        face_sizes: bytemuck::pod_collect_to_vec(&sizes),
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
            let (msg, buffers) = parsed_message(7, &p);
            let owned: Vec<Vec<u8>> = buffers.iter().map(|b| b.to_vec()).collect();
            let back: FromHelper =
                decode(&encode(&msg), owned.len(), "a helper").expect("well-formed");
            let got = parsed_snapshot(back, owned)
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
        let (msg, buffers) = parsed_message(0, &p);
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
            let e = parsed_snapshot(msg.clone(), bufs)
                .expect("a Parsed")
                .expect_err("refused");
            assert!(e.contains("s/0002.obj") && e.contains(what), "{e}");
        }
        assert!(parsed_snapshot(FromHelper::Ready, Vec::new()).is_none());
        assert!(decode::<FromHelper>(&encode(&msg), 2, "a helper").is_err());
    }
}
