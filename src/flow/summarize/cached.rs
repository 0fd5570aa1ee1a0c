//! What the contraction keeps of `Dx` across merges: the hint each merged edge starts
//! from (the smaller old value, exact while its witness is live), and the audit that
//! checks every cached value against a fresh search.

use super::dx::DxHint;
use super::{CostKind, Summarizer};
use crate::flow::error::FlowError;
use rustc_hash::FxHashMap;

impl Summarizer<'_> {
    /// The same contraction, checking after every merge that each edge's cached `Dx` is what
    /// a fresh search finds (to the bit where it is held exact, at most that where it is a
    /// bound); a mismatch stops the run with an error. Slow: for tests.
    pub fn audited(mut self) -> Self {
        self.audit = true;
        self
    }

    /// The audit of [`Self::audited`].
    pub(super) fn audit_dx(&mut self) -> Result<(), FlowError> {
        if self.kind == CostKind::Localized {
            return Ok(());
        }
        let evaluations = self.dx_evaluations;
        for slot in 0..self.edges.len() {
            let e = self.edges[slot];
            let (x, z) = (&self.nodes[e.a as usize], &self.nodes[e.b as usize]);
            if !e.alive || e.spatial || x.plus + x.minus == 0 || z.plus + z.minus == 0 {
                continue;
            }
            let fresh = self.exact_dx(e.a, e.b).0;
            self.dx_audited += 1;
            let ok = if e.dx_exact {
                fresh.to_bits() == e.dx.to_bits()
            } else {
                e.dx <= fresh
            };
            if !ok {
                return Err(FlowError::Malformed {
                    snapshot: "(summary)".into(),
                    what: format!(
                        "the cached Dx of {}–{} is {} ({}), a fresh search finds {}",
                        e.a,
                        e.b,
                        e.dx,
                        if e.dx_exact { "exact" } else { "bound" },
                        fresh
                    ),
                });
            }
        }
        self.dx_evaluations = evaluations;
        Ok(())
    }

    /// Before `keep` absorbs `gone`: for each neighbour `z` of either, the smaller of what
    /// each knew of its `Dx` to `z` (the edge's value, or the box distance where it had no
    /// edge), with the witness of the smaller if that one is exact. [`Self::refresh`] takes
    /// it as the merged edge's bound, or as its `Dx` while the witness stays live.
    pub(super) fn dx_hints(&self, keep: u32, gone: u32) -> FxHashMap<u32, DxHint> {
        let mut out: FxHashMap<u32, DxHint> = FxHashMap::default();
        if self.kind == CostKind::Localized {
            return out;
        }
        let known = |n: u32, z: u32| -> DxHint {
            match self.nodes[n as usize].adj.get(&z) {
                Some(&s) => {
                    let e = &self.edges[s as usize];
                    DxHint {
                        dx: e.dx,
                        wit: if e.dx_exact { e.wit } else { None },
                    }
                }
                None => DxHint {
                    dx: self.nodes[n as usize]
                        .bounds
                        .dist2(&self.nodes[z as usize].bounds)
                        .sqrt(),
                    wit: None,
                },
            }
        };
        for n in [keep, gone] {
            for &z in self.nodes[n as usize].adj.keys() {
                if z == keep || z == gone || out.contains_key(&z) {
                    continue;
                }
                let (k, g) = (known(keep, z), known(gone, z));
                let smaller = if k.dx < g.dx || (k.dx == g.dx && k.wit.is_some()) {
                    k
                } else {
                    g
                };
                out.insert(z, smaller);
            }
        }
        out
    }
}
