//! Levels of detail (ALGORITHM.md §8): the merges, undone in reverse, form a binary tree; level
//! `k` holds `k` nodes. Every tree node covers a contiguous run of the finest order, so a
//! level is a list of runs and needs no storage of its own.

use super::summarize::Merge;

/// A node of the merge tree: a run `[lo, hi)` of the finest order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TreeNode {
    /// Start in the finest order.
    pub lo: u32,
    /// End (exclusive).
    pub hi: u32,
    /// The merge that created it (1-based), or 0 for an original delta.
    pub merge: u32,
    /// Children `(first, second)` for merged nodes.
    pub children: Option<(u32, u32)>,
}

/// The merge tree and the finest order.
#[derive(Clone, Debug)]
pub struct Levels {
    nodes: Vec<TreeNode>,
    root: u32,
    order: Vec<u32>,
}

impl Levels {
    /// Builds the tree of `merges` over `n_deltas` original deltas.
    pub fn new(n_deltas: usize, merges: &[Merge]) -> Levels {
        let mut nodes: Vec<TreeNode> = (0..n_deltas)
            .map(|_| TreeNode {
                lo: 0,
                hi: 0,
                merge: 0,
                children: None,
            })
            .collect();
        let mut cur: Vec<u32> = (0..n_deltas as u32).collect();
        for (j, m) in merges.iter().enumerate() {
            let id = nodes.len() as u32;
            nodes.push(TreeNode {
                lo: 0,
                hi: 0,
                merge: j as u32 + 1,
                children: Some((cur[m.first as usize], cur[m.second as usize])),
            });
            cur[m.first.min(m.second) as usize] = id;
        }
        let root = if n_deltas == 0 { 0 } else { cur[0] };
        // Leaf order by depth-first traversal, first child before second.
        let mut order = Vec::with_capacity(n_deltas);
        if n_deltas > 0 {
            let mut stack = vec![(root, false)];
            while let Some((t, done)) = stack.pop() {
                let node = nodes[t as usize];
                match (node.children, done) {
                    (None, _) => {
                        let at = order.len() as u32;
                        nodes[t as usize].lo = at;
                        nodes[t as usize].hi = at + 1;
                        order.push(t);
                    }
                    (Some((a, b)), false) => {
                        nodes[t as usize].lo = order.len() as u32;
                        stack.push((t, true));
                        stack.push((b, false));
                        stack.push((a, false));
                    }
                    (Some(_), true) => {
                        nodes[t as usize].hi = order.len() as u32;
                    }
                }
            }
        }
        Levels { nodes, root, order }
    }

    /// Number of levels, `n + 1`.
    pub fn num_levels(&self) -> usize {
        self.order.len()
    }

    /// The finest order (level `n + 1`).
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// Number of tree nodes (leaves and merges).
    pub fn num_nodes(&self) -> usize {
        self.nodes.len()
    }

    /// A tree node.
    pub fn node(&self, id: u32) -> TreeNode {
        self.nodes[id as usize]
    }

    /// The tree nodes of level `k` (1-based), in replay order.
    pub fn level(&self, k: usize) -> Vec<u32> {
        let n = self.order.len();
        if n == 0 || k == 0 {
            return Vec::new();
        }
        let k = k.min(n);
        // Level k shows the nodes created by merges 1..=n-k, split the later ones.
        let split_above = (n - k) as u32;
        let mut out = Vec::with_capacity(k);
        let mut stack = vec![self.root];
        while let Some(t) = stack.pop() {
            let node = self.nodes[t as usize];
            match node.children {
                Some((a, b)) if node.merge > split_above => {
                    stack.push(b);
                    stack.push(a);
                }
                _ => out.push(t),
            }
        }
        out
    }

    /// The original deltas a tree node covers, in replay order.
    pub fn deltas(&self, id: u32) -> &[u32] {
        let n = self.nodes[id as usize];
        &self.order[n.lo as usize..n.hi as usize]
    }

    /// The default levels to offer (ALGORITHM.md §8): the log-scale list n+1, half, quarter, …
    /// (always starting with every edit, level n+1), every level of 1–20 nodes, and the
    /// odd levels between 20 and 50. Ascending, without repeats, all within `1..=n+1`.
    pub fn default_levels(num_levels: usize) -> Vec<usize> {
        let mut v: Vec<usize> = (1..=20.min(num_levels)).collect();
        v.extend((21..50).step_by(2).filter(|&k| k <= num_levels));
        let mut k = num_levels;
        while k > 20 {
            v.push(k);
            k = k.div_ceil(2);
        }
        v.sort_unstable();
        v.dedup();
        v
    }
}
