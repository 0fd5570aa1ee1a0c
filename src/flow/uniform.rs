//! Uniform intervals (paper Fig. 8): the edits of a recording cut into `k` runs of equal
//! length, what a summary is compared with. The initial mesh (delta 0) is held out of the
//! cut, as the summary holds it out of every merge but the last: a summary's level of
//! `k + 1` steps is the initial mesh and `k` steps of edits, compared with `k` runs.

use super::levels::Levels;
use super::summarize::Merge;

/// Where the `k` runs of the edits `1..n` (delta 0 held out) start: `round(1 + j·(n−1)/k)`
/// for `j = 0..=k`, the last being `n`. `k` is clamped to `1..=n−1` (every run holds at
/// least one edit); a session of one snapshot has the single run `[0, 1)`.
pub fn uniform_edges(n: usize, k: usize) -> Vec<u32> {
    if n < 2 {
        return vec![0, n as u32];
    }
    let k = k.clamp(1, n - 1);
    (0..=k)
        .map(|j| (1.0 + j as f64 * (n - 1) as f64 / k as f64).round() as u32)
        .collect()
}

/// A merge tree over `n` deltas whose level `k + 1` is the initial mesh (delta 0) and the
/// uniform cut of the edits into `k` runs, in recorded order, and whose level 1 is the
/// whole session: each run merged front to back, the runs into the first, then delta 0
/// with them (as the summary holds the initial mesh out until two nodes remain). Only
/// those two levels mean anything.
pub fn uniform_levels(n: usize, k: usize) -> Levels {
    let edges = uniform_edges(n, k);
    let merge = |first: usize, second: usize| Merge {
        first: first as u32,
        second: second as u32,
        cost: 0.0,
        terms: [0.0; 4],
    };
    let mut merges = Vec::with_capacity(n.saturating_sub(1));
    if n >= 2 {
        let runs: Vec<(usize, usize)> = edges
            .windows(2)
            .map(|w| (w[0] as usize, w[1] as usize))
            .collect();
        for &(a, b) in &runs {
            for x in a + 1..b {
                merges.push(merge(a, x));
            }
        }
        for &(a, _) in &runs[1..] {
            merges.push(merge(1, a));
        }
        merges.push(merge(0, 1));
    }
    Levels::new(n, &merges)
}

/// The edits of each uniform run (delta 0 held out), as [`uniform_edges`] cuts them.
pub fn uniform_runs(n: usize, k: usize) -> Vec<Vec<u32>> {
    if n < 2 {
        return Vec::new();
    }
    uniform_edges(n, k)
        .windows(2)
        .map(|w| (w[0]..w[1]).collect())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cut_has_k_runs_of_equal_length_and_the_tree_gives_them_at_level_k() {
        assert_eq!(uniform_edges(11, 5), vec![1, 3, 5, 7, 9, 11]);
        assert_eq!(uniform_edges(10, 4), vec![1, 3, 6, 8, 10]);
        assert_eq!(uniform_edges(1, 3), vec![0, 1]);
        assert_eq!(uniform_levels(1, 1).level(1).len(), 1);
        assert_eq!(
            uniform_edges(5, 9),
            vec![1, 2, 3, 4, 5],
            "at most one run an edit"
        );
        for n in 2..40 {
            for k in 1..n {
                let e = uniform_edges(n, k);
                assert_eq!(e.len(), k + 1);
                assert_eq!((e[0], e[k]), (1, n as u32));
                let lens: Vec<u32> = e.windows(2).map(|w| w[1] - w[0]).collect();
                let (lo, hi) = (
                    lens.iter().min().copied().unwrap_or(0),
                    lens.iter().max().copied().unwrap_or(0),
                );
                assert!(lo >= 1 && hi - lo <= 1, "n {n} k {k}: {lens:?}");
                let levels = uniform_levels(n, k);
                let order: Vec<u32> = (0..n as u32).collect();
                assert_eq!(levels.order(), &order[..], "recorded order");
                let runs: Vec<Vec<u32>> = levels
                    .level(k + 1)
                    .iter()
                    .map(|&t| levels.deltas(t).to_vec())
                    .collect();
                let mut want = vec![vec![0]];
                want.extend(uniform_runs(n, k));
                assert_eq!(want.len(), k + 1);
                assert!(want[1..]
                    .iter()
                    .zip(e.windows(2))
                    .all(|(r, w)| r == &(w[0]..w[1]).collect::<Vec<u32>>()));
                assert_eq!(
                    levels.deltas(levels.level(1)[0]),
                    &order[..],
                    "level 1: all"
                );
                assert_eq!(runs, want, "n {n} k {k}");
            }
        }
    }
}
