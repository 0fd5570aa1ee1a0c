//! A step's highlight made in the worker, for the page: the page sends the step's change
//! (the instances it adds and deletes, `u32` little-endian each) with the session's
//! shape, and the worker answers with the marks of the added faces' corners (`f64`
//! little-endian each, NaN for [`Mark::Added`]) in the order
//! [`step_marks`](crate::render::step_mesh::step_marks) makes them. Both ends check what
//! they read: a request for another session, an instance out of range or a count that
//! does not fit is an error, and the page then makes the marks itself.

use crate::flow::view::{Mark, StepDelta};
use crate::flow::Session;
use crate::render::step_mesh::step_marks;

/// Instance ids as bytes.
pub fn ids_to_bytes(ids: &[u32]) -> Vec<u8> {
    ids.iter().flat_map(|i| i.to_le_bytes()).collect()
}

fn ids_from_bytes(bytes: &[u8], instances: usize, what: &str) -> Result<Vec<u32>, String> {
    if !bytes.len().is_multiple_of(4) {
        return Err(format!(
            "the {what} instances are {} bytes, not whole ids",
            bytes.len()
        ));
    }
    bytes
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .map(|i| {
            if (i as usize) < instances {
                Ok(i)
            } else {
                Err(format!(
                    "{what} instance {i} is past the session's {instances}"
                ))
            }
        })
        .collect()
}

/// The session a request was made for, to check the worker holds the same one.
pub fn shape(session: &Session) -> [u64; 3] {
    [
        session.num_deltas() as u64,
        session.num_instances() as u64,
        session.num_vertices() as u64,
    ]
}

/// The worker's answer to a request for the marks of the change `added`/`deleted` (ids
/// as bytes) of the session of `shape`: the marks as bytes.
pub fn answer(
    session: &Session,
    request_shape: [u64; 3],
    added: &[u8],
    deleted: &[u8],
) -> Result<Vec<u8>, String> {
    if shape(session) != request_shape {
        return Err("the worker holds another session".into());
    }
    let n = session.num_instances();
    let delta = StepDelta {
        added: ids_from_bytes(added, n, "added")?,
        deleted: ids_from_bytes(deleted, n, "deleted")?,
    };
    Ok(marks_to_bytes(&step_marks(session, &delta)))
}

/// The corners of the faces `delta` adds: the marks it has.
pub fn corners(session: &Session, delta: &StepDelta) -> usize {
    delta
        .added
        .iter()
        .map(|&i| session.face_vertices(session.face_of(i)).len())
        .sum()
}

/// Marks as bytes.
pub fn marks_to_bytes(marks: &[Vec<Mark>]) -> Vec<u8> {
    marks
        .iter()
        .flatten()
        .flat_map(|m| match m {
            Mark::Added => f64::NAN.to_le_bytes(),
            Mark::Moved(d) => d.to_le_bytes(),
        })
        .collect()
}

/// The marks of `delta`'s added faces read back from `bytes`: one per corner, face by
/// face.
pub fn marks_from_bytes(
    session: &Session,
    delta: &StepDelta,
    bytes: &[u8],
) -> Result<Vec<Vec<Mark>>, String> {
    let corners = corners(session, delta);
    if bytes.len() != corners * 8 {
        return Err(format!(
            "the worker sent {} bytes of marks for {corners} corners",
            bytes.len()
        ));
    }
    let mut values = bytes.chunks_exact(8).map(|c| {
        let d = f64::from_le_bytes(c.try_into().expect("8 bytes"));
        if d.is_nan() {
            Mark::Added
        } else {
            Mark::Moved(d)
        }
    });
    Ok(delta
        .added
        .iter()
        .map(|&i| {
            let k = session.face_vertices(session.face_of(i)).len();
            values.by_ref().take(k).collect()
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flow::view::{step_delta, ReplayIndex};
    use crate::flow::{Control, Summary, Weights};
    use crate::synth::SynthConfig;

    /// Sculpted grids (moved corners) and mixed sessions (added parts too).
    fn session(seed: u64) -> Session {
        crate::flow::view::tests::session(if seed.is_multiple_of(2) {
            SynthConfig::sculpt(seed, 10, 12, 30)
        } else {
            SynthConfig::mixed(seed, 6, 16)
        })
    }

    /// The marks the worker sends are the ones the page would make, step by step, on
    /// every step of every level of seeded sessions.
    #[test]
    fn marks_made_in_the_worker_are_the_pages() {
        let (mut steps, mut added, mut moved) = (0, 0, 0);
        for seed in 0..4 {
            let s = session(seed);
            let summary =
                Summary::compute(&s, Weights::default(), &mut Control::quiet()).expect("summary");
            let levels = &summary.levels;
            let index = ReplayIndex::new(&s, levels);
            for k in 1..=levels.num_levels() {
                for node in levels.level(k) {
                    let d = step_delta(&s, levels, &index, node);
                    let bytes = answer(
                        &s,
                        shape(&s),
                        &ids_to_bytes(&d.added),
                        &ids_to_bytes(&d.deleted),
                    )
                    .expect("an answer");
                    let back = marks_from_bytes(&s, &d, &bytes).expect("marks");
                    assert_eq!(
                        back,
                        step_marks(&s, &d),
                        "seed {seed} level {k} node {node}"
                    );
                    steps += 1;
                    for m in back.iter().flatten() {
                        match m {
                            Mark::Added => added += 1,
                            Mark::Moved(_) => moved += 1,
                        }
                    }
                }
            }
        }
        assert!(
            steps > 100 && added > 0 && moved > 0,
            "{steps} steps, {added} + {moved} marks"
        );
    }

    #[test]
    fn a_request_for_another_session_or_out_of_range_is_refused() {
        let s = session(1);
        let n = s.num_instances() as u32;
        let mut other = shape(&s);
        other[1] += 1;
        assert!(answer(&s, other, &[], &[])
            .expect_err("refused")
            .contains("another session"));
        let past = answer(&s, shape(&s), &ids_to_bytes(&[0, n]), &[]).expect_err("refused");
        assert!(
            past.contains(&format!("added instance {n} is past")),
            "{past}"
        );
        let ragged = answer(&s, shape(&s), &[], &[1, 2, 3]).expect_err("refused");
        assert!(ragged.contains("not whole ids"), "{ragged}");
        let d = StepDelta {
            added: vec![0],
            deleted: vec![],
        };
        let short = marks_from_bytes(&s, &d, &[0; 8]).expect_err("refused");
        assert!(short.contains("8 bytes of marks"), "{short}");
    }
}
