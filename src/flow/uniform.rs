//! Uniform intervals (paper Fig. 8): the recording cut into `k` runs of equal length, what
//! a summary is compared with. The initial mesh (delta 0) is held out of the cut, as it is
//! of every cost, and joins the first run, so that run is shown against it.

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

/// A merge tree over `n` deltas whose level `k` is the uniform cut into `k` runs (delta 0
/// in the first), in recorded order: each run merged front to back, then the runs into
/// the first. Only its level `k` means anything.
pub fn uniform_levels(n: usize, k: usize) -> Levels {
    let edges = uniform_edges(n, k);
    let merge = |first: usize, second: usize| Merge {
        first: first as u32,
        second: second as u32,
        cost: 0.0,
        terms: [0.0; 4],
    };
    let mut merges = Vec::with_capacity(n.saturating_sub(1));
    // Run j covers [edges[j], edges[j + 1]), the first from 0.
    let starts: Vec<usize> = std::iter::once(0)
        .chain(edges[1..edges.len() - 1].iter().map(|&e| e as usize))
        .collect();
    let ends: Vec<usize> = edges[1..].iter().map(|&e| e as usize).collect();
    for (&a, &b) in starts.iter().zip(&ends) {
        for x in a + 1..b {
            merges.push(merge(a, x));
        }
    }
    for &a in &starts[1..] {
        merges.push(merge(0, a));
    }
    Levels::new(n, &merges)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cut_has_k_runs_of_equal_length_and_the_tree_gives_them_at_level_k() {
        assert_eq!(uniform_edges(11, 5), vec![1, 3, 5, 7, 9, 11]);
        assert_eq!(uniform_edges(10, 4), vec![1, 3, 6, 8, 10]);
        assert_eq!(uniform_edges(1, 3), vec![0, 1]);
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
                    .level(k)
                    .iter()
                    .map(|&t| levels.deltas(t).to_vec())
                    .collect();
                let want: Vec<Vec<u32>> = (0..k)
                    .map(|j| (if j == 0 { 0 } else { e[j] }..e[j + 1]).collect())
                    .collect();
                assert_eq!(runs, want, "n {n} k {k}");
            }
        }
    }
}
