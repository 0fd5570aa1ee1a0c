//! A level's quality measure (docs/QUALITY.md) made in the worker, for the page: at the
//! paper's scale it takes a third of a second natively (BENCHMARKS.md), too long for the
//! page's thread. The page sends the level's steps of edits (each a list of original
//! deltas, as [`summary_steps`](crate::flow::quality::summary_steps) makes them) with
//! the session's shape; the worker answers with the measure, which travels as JSON
//! (its numbers exactly: `serde_json`'s `float_roundtrip`). A request for another
//! session, or steps that are not a level's, is refused, and the page measures itself.

use super::marks::shape;
use crate::flow::quality::{quality_k, quality_of, Measure, Quality};
use crate::flow::Session;
use serde::{Deserialize, Serialize};

/// One side of the measure, as it travels.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MeasureMsg {
    /// [`Measure::dispersion`].
    pub dispersion: f64,
    /// [`Measure::spread`].
    pub spread: f64,
    /// [`Measure::area`].
    pub area: f64,
    /// [`Measure::steps`].
    pub steps: usize,
}

/// The measure of a level, as it travels.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct QualityMsg {
    /// [`Quality::k`].
    pub k: usize,
    /// [`Quality::summary`].
    pub summary: MeasureMsg,
    /// [`Quality::uniform`].
    pub uniform: MeasureMsg,
}

impl From<Quality> for QualityMsg {
    fn from(q: Quality) -> QualityMsg {
        let m = |m: Measure| MeasureMsg {
            dispersion: m.dispersion,
            spread: m.spread,
            area: m.area,
            steps: m.steps,
        };
        QualityMsg {
            k: q.k,
            summary: m(q.summary),
            uniform: m(q.uniform),
        }
    }
}

impl From<QualityMsg> for Quality {
    fn from(q: QualityMsg) -> Quality {
        let m = |m: MeasureMsg| Measure {
            dispersion: m.dispersion,
            spread: m.spread,
            area: m.area,
            steps: m.steps,
        };
        Quality {
            k: q.k,
            summary: m(q.summary),
            uniform: m(q.uniform),
        }
    }
}

/// The worker's answer to a request for the measure of `k` steps of edits `steps` in the
/// session of `request_shape`.
pub fn answer(
    session: &Session,
    request_shape: [u64; 3],
    k: usize,
    steps: &[Vec<u32>],
) -> Result<Quality, String> {
    if shape(session) != request_shape {
        return Err("the worker holds another session".into());
    }
    if quality_k(session, k) != k {
        return Err(format!(
            "{k} steps of edits do not fit a session of {} edits",
            session.num_deltas().saturating_sub(1)
        ));
    }
    let n = session.num_deltas();
    let mut seen = vec![false; n];
    for &d in steps.iter().flatten() {
        match seen.get_mut(d as usize) {
            None => return Err(format!("delta {d} is past the session's {n}")),
            Some(_) if d == 0 => return Err("a step of edits holds the initial mesh".into()),
            Some(true) => return Err(format!("delta {d} is in two steps")),
            Some(s) => *s = true,
        }
    }
    Ok(quality_of(session, k, steps))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flow::quality::{quality, summary_steps};
    use crate::flow::view::tests::session;
    use crate::flow::{Control, Summary, Weights};
    use crate::synth::SynthConfig;

    /// The worker's measure, through the JSON it travels as, is the page's own, to the
    /// bit, at every level of seeded sessions.
    #[test]
    fn the_workers_measure_is_the_pages_own() {
        for seed in [3, 8, 21] {
            let s = session(SynthConfig::mixed(seed, 6, 14));
            let sum =
                Summary::compute(&s, Weights::default(), &mut Control::quiet()).expect("summary");
            let levels = &sum.levels;
            for level in 2..=levels.num_levels() {
                let k = quality_k(&s, level - 1);
                let steps = summary_steps(levels, k);
                let got = answer(&s, shape(&s), k, &steps).expect("answered");
                let json = serde_json::to_string(&QualityMsg::from(got)).expect("json");
                let back: QualityMsg = serde_json::from_str(&json).expect("reads");
                assert_eq!(
                    Quality::from(back),
                    quality(&s, levels, k),
                    "seed {seed}, level {level}"
                );
            }
        }
    }

    /// A request for another session, or steps that are not a level's, is refused.
    #[test]
    fn a_wrong_request_is_refused() {
        let s = session(SynthConfig::mixed(5, 6, 10));
        let n = s.num_deltas() as u32;
        let ok = shape(&s);
        let other = [ok[0] + 1, ok[1], ok[2]];
        assert!(answer(&s, other, 2, &[vec![1], vec![2]]).is_err());
        assert!(
            answer(&s, ok, 2, &[vec![1], vec![n]]).is_err(),
            "a delta past the session"
        );
        assert!(
            answer(&s, ok, 2, &[vec![0, 1], vec![2]]).is_err(),
            "the initial mesh"
        );
        assert!(
            answer(&s, ok, 2, &[vec![1, 2], vec![2]]).is_err(),
            "a delta twice"
        );
        assert!(
            answer(&s, ok, n as usize + 5, &[vec![1]]).is_err(),
            "k past the edits"
        );
        assert!(answer(&s, ok, 2, &[vec![1], vec![2, 3]]).is_ok());
    }
}
