//! What a step is, in words, for the timeline's tooltip and the caption beside the 3D
//! view: the recorded snapshots it holds, and the tools their sidecars name (a Blender
//! operator, a brush, or for sessions from version history the commit's subject).

use crate::flow::{Levels, Session};

/// A label per original delta: its sidecar's tool, else the brushes of its strokes, else
/// nothing.
pub fn delta_labels(session: &Session) -> Vec<String> {
    session
        .snapshots
        .iter()
        .map(|r| {
            let Some(a) = &r.annotation else {
                return String::new();
            };
            if let Some(t) = a.tool.as_deref().filter(|t| !t.trim().is_empty()) {
                return t.trim().to_string();
            }
            let mut brushes: Vec<&str> = Vec::new();
            for s in &a.strokes {
                if !s.brush.is_empty() && !brushes.contains(&s.brush.as_str()) {
                    brushes.push(&s.brush);
                }
            }
            brushes.join(", ")
        })
        .collect()
}

/// The area of the faces each original delta in `range` adds, in the session's own units
/// (squared): for the timeline's tooltip (the page sums them a few deltas at a time).
pub fn delta_areas(
    session: &Session,
    range: std::ops::Range<usize>,
) -> impl Iterator<Item = f64> + '_ {
    let extent = session.normalization().1;
    range.map(move |d| {
        let a: f64 = (session.added(d).iter())
            .map(|&i| session.face_area(session.face_of(i)))
            .sum();
        a * extent * extent
    })
}

/// The surface the edits of `deltas` add, in words ("adds 0.42 units² of surface").
pub fn added_area(deltas: &[u32], areas: &[f64]) -> String {
    let a: f64 = deltas.iter().filter_map(|&d| areas.get(d as usize)).sum();
    format!("its edits add {} units² of surface", significant(a))
}

/// Three significant digits, without an exponent for everyday sizes.
fn significant(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return "0".into();
    }
    let digits = (2 - x.abs().log10().floor() as i32).clamp(0, 8) as usize;
    format!("{x:.digits$}")
}

/// Ascending numbers as ranges: `[1, 2, 3, 7]` → "1–3, 7".
fn ranges(mut v: Vec<u32>) -> String {
    v.sort_unstable();
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < v.len() {
        let mut j = i;
        while j + 1 < v.len() && v[j + 1] == v[j] + 1 {
            j += 1;
        }
        out.push(if i == j {
            v[i].to_string()
        } else {
            format!("{}–{}", v[i], v[j])
        });
        i = j + 1;
    }
    out.join(", ")
}

/// The step `node` in words: "snapshots 5–9 · sculpt: draw ×3, smooth ×2". Snapshots
/// are numbered from 1 in recorded order; the tools are counted in the order they first
/// come, four at most.
pub fn step_caption(levels: &Levels, node: u32, labels: &[String]) -> String {
    let deltas = levels.deltas(node);
    let numbers: Vec<u32> = deltas.iter().map(|&d| d + 1).collect();
    let what = if numbers.len() == 1 {
        format!("snapshot {}", numbers[0])
    } else {
        format!("snapshots {}", ranges(numbers))
    };
    let mut sorted = deltas.to_vec();
    sorted.sort_unstable();
    let mut counts: Vec<(&str, usize)> = Vec::new();
    for d in sorted {
        let Some(l) = labels.get(d as usize).filter(|l| !l.is_empty()) else {
            continue;
        };
        match counts.iter_mut().find(|(n, _)| n == l) {
            Some(c) => c.1 += 1,
            None => counts.push((l, 1)),
        }
    }
    if counts.is_empty() {
        return what;
    }
    let mut tools: Vec<String> = counts
        .iter()
        .take(4)
        .map(|&(n, c)| {
            if c > 1 {
                format!("{n} ×{c}")
            } else {
                n.to_string()
            }
        })
        .collect();
    if counts.len() > 4 {
        tools.push(format!("{} more", counts.len() - 4));
    }
    format!("{what} · {}", tools.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn added_area_is_said_with_three_significant_digits() {
        let areas = [10.0, 0.1234, 2.0, 0.0];
        assert_eq!(
            added_area(&[1, 2], &areas),
            "its edits add 2.12 units² of surface"
        );
        assert_eq!(
            added_area(&[0], &areas),
            "its edits add 10.0 units² of surface"
        );
        assert_eq!(
            added_area(&[3], &areas),
            "its edits add 0 units² of surface"
        );
        assert_eq!(
            added_area(&[1], &areas),
            "its edits add 0.123 units² of surface"
        );
    }
    use crate::flow::Merge;

    #[test]
    fn a_step_names_its_snapshots_and_tools() {
        assert_eq!(ranges(vec![7, 1, 2, 3]), "1–3, 7");
        assert_eq!(ranges(vec![4]), "4");
        // Five deltas; merges 3+4, then 1+(3,4) (a reordered step), then 0+2, then the two.
        let merges = [(3, 4), (1, 3), (0, 2), (0, 1)].map(|(first, second)| Merge {
            first,
            second,
            cost: 0.0,
            terms: [0.0; 4],
        });
        let levels = Levels::new(5, &merges);
        let labels: Vec<String> = ["", "draw", "git commit: handle", "draw", "smooth"]
            .map(String::from)
            .to_vec();
        let caption = |k: usize| -> Vec<String> {
            levels
                .level(k)
                .iter()
                .map(|&t| step_caption(&levels, t, &labels))
                .collect()
        };
        assert_eq!(caption(5).len(), 5);
        assert!(caption(5).contains(&"snapshot 2 · draw".to_string()));
        assert!(caption(5).contains(&"snapshot 1".to_string()));
        let two = caption(2);
        assert!(
            two.contains(&"snapshots 2, 4–5 · draw ×2, smooth".to_string()),
            "{two:?}"
        );
        assert!(
            two.contains(&"snapshots 1, 3 · git commit: handle".to_string()),
            "{two:?}"
        );
        assert_eq!(
            caption(1),
            vec!["snapshots 1–5 · draw ×2, git commit: handle, smooth".to_string()]
        );
    }
}
