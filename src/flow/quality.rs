//! How well a summary groups the work (docs/QUALITY.md): for its level of `k` steps of
//! edits and for `k` uniform runs of the recording, three means in the normalized unit
//! cube, lower being more local: *dispersion* (how far each edit's centre lies from the
//! mean centre of its step's edits), *spread* (the diagonal of the box around what a step
//! changes) and *changed area* (the area a step adds).

use super::levels::Levels;
use super::session::{Session, NONE};
use super::uniform::uniform_runs;
use glam::DVec3;

/// The three means of one grouping.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Measure {
    /// Mean distance of an edit's centre from its step's mean centre.
    pub dispersion: f64,
    /// Mean diagonal of a step's changed faces' bounding box.
    pub spread: f64,
    /// Mean area a step adds.
    pub area: f64,
    /// Steps measured.
    pub steps: usize,
}

/// A summary's level against uniform runs, for `k` steps of edits.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Quality {
    /// Steps of edits compared (the summary's level `k + 1`, the initial mesh left out).
    pub k: usize,
    /// The summary.
    pub summary: Measure,
    /// The uniform runs.
    pub uniform: Measure,
}

impl Quality {
    /// Summary ÷ uniform for dispersion, spread and changed area (below 1: the summary
    /// is more local); `None` where the uniform figure is 0.
    pub fn ratios(&self) -> [Option<f64>; 3] {
        let r = |a: f64, b: f64| (b > 0.0).then(|| a / b);
        [
            r(self.summary.dispersion, self.uniform.dispersion),
            r(self.summary.spread, self.uniform.spread),
            r(self.summary.area, self.uniform.area),
        ]
    }
}

/// The centre of a face: the mean of its corners.
fn face_centre(session: &Session, f: u32) -> DVec3 {
    let v = session.face_vertices(f);
    v.iter().map(|&i| session.position(i)).sum::<DVec3>() / v.len().max(1) as f64
}

/// An edit's centre: the area-weighted mean of the centres of the faces it adds or
/// deletes (their plain mean when their area is 0); `None` for an edit that changes no
/// face.
pub fn delta_centre(session: &Session, d: usize) -> Option<DVec3> {
    delta_change(session, d).map(|(c, _)| c)
}

/// An edit's centre ([`delta_centre`]) and the area of the faces it adds or deletes.
pub fn delta_change(session: &Session, d: usize) -> Option<(DVec3, f64)> {
    let faces: Vec<u32> = session
        .added(d)
        .iter()
        .chain(session.deleted(d))
        .map(|&i| session.face_of(i))
        .collect();
    if faces.is_empty() {
        return None;
    }
    let (mut sum, mut area, mut plain) = (DVec3::ZERO, 0.0, DVec3::ZERO);
    for &f in &faces {
        let (c, a) = (face_centre(session, f), session.face_area(f));
        sum += c * a;
        area += a;
        plain += c;
    }
    let centre = if area > 0.0 {
        sum / area
    } else {
        plain / faces.len() as f64
    };
    Some((centre, area))
}

/// Every edit's centre, in delta order.
fn centres(session: &Session) -> Vec<Option<DVec3>> {
    (0..session.num_deltas())
        .map(|d| delta_centre(session, d))
        .collect()
}

/// The three means over `steps` (each a set of original deltas).
pub fn measure(session: &Session, steps: &[Vec<u32>]) -> Measure {
    measure_with(session, &centres(session), steps)
}

/// [`measure`] with every edit's centre already known.
fn measure_with(session: &Session, centres: &[Option<DVec3>], steps: &[Vec<u32>]) -> Measure {
    let mut in_step = vec![u32::MAX; session.num_deltas()];
    let (mut disp_sum, mut disp_n) = (0.0, 0usize);
    let (mut spread, mut area) = (0.0, 0.0);
    for (k, step) in steps.iter().enumerate() {
        for &d in step {
            in_step[d as usize] = k as u32;
        }
        // Dispersion: each edit's centre from the plain mean of its step's centres.
        let cs: Vec<DVec3> = step.iter().filter_map(|&d| centres[d as usize]).collect();
        if !cs.is_empty() {
            let mean = cs.iter().copied().sum::<DVec3>() / cs.len() as f64;
            disp_sum += cs.iter().map(|c| c.distance(mean)).sum::<f64>();
            disp_n += cs.len();
        }
        // The step's merged change: what one of its edits adds and another deletes cancels.
        let inside = |d: u32| d != NONE && in_step[d as usize] == k as u32;
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        let mut added_area = 0.0;
        let mut grow = |f: u32| {
            for &v in session.face_vertices(f) {
                let p = session.position(v);
                lo = lo.min(p);
                hi = hi.max(p);
            }
        };
        for &d in step {
            for &i in session.added(d as usize) {
                if !inside(session.deleter(i)) {
                    let f = session.face_of(i);
                    grow(f);
                    added_area += session.face_area(f);
                }
            }
            for &i in session.deleted(d as usize) {
                if !inside(session.adder(i)) {
                    grow(session.face_of(i));
                }
            }
        }
        if lo.x <= hi.x {
            spread += (hi - lo).length();
        }
        area += added_area;
    }
    let n = steps.len().max(1) as f64;
    Measure {
        dispersion: if disp_n > 0 {
            disp_sum / disp_n as f64
        } else {
            0.0
        },
        spread: spread / n,
        area: area / n,
        steps: steps.len(),
    }
}

/// The summary's steps of edits at its level `k + 1` (the initial mesh's step left out).
pub fn summary_steps(levels: &Levels, k: usize) -> Vec<Vec<u32>> {
    levels
        .level(k + 1)
        .iter()
        .map(|&t| levels.deltas(t).to_vec())
        .filter(|ds| !ds.contains(&0))
        .collect()
}

/// The summary's `k` steps of edits against `k` uniform runs (`k` at most the number
/// of edits).
pub fn quality(session: &Session, levels: &Levels, k: usize) -> Quality {
    let k = quality_k(session, k);
    quality_of(session, k, &summary_steps(levels, k))
}

/// The `k` [`quality`] measures: clamped to the number of edits.
pub fn quality_k(session: &Session, k: usize) -> usize {
    let edits = session.num_deltas().saturating_sub(1);
    k.clamp(1, edits.max(1))
}

/// [`quality`] given the summary's steps of edits at that level ([`summary_steps`]),
/// where the levels are not at hand (the page's worker: the page sends the steps). Every
/// delta named must be one of the session's, and in one step at most.
pub fn quality_of(session: &Session, k: usize, summary: &[Vec<u32>]) -> Quality {
    let centres = centres(session);
    Quality {
        k,
        summary: measure_with(session, &centres, summary),
        uniform: measure_with(session, &centres, &uniform_runs(session.num_deltas(), k)),
    }
}
