//! The cost of a merge (ALGORITHM.md §6): the weights, the time terms, the record of a
//! merge, and the localized cost's spatial term `Dr` (docs/COST.md). The contraction that
//! uses them is `flow::summarize`; its slow twin is `flow::reference`.

use super::error::FlowError;
use super::session::Session;

/// The four cost weights `(w0, w1, w2, w3)` for `(St, Dt, Sx, Dx)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weights(pub [f64; 4]);

impl Default for Weights {
    fn default() -> Self {
        Weights([2.0, 1.0, 4.0, 14.0])
    }
}

impl Weights {
    /// Checks that every weight is finite and ≥ 0.
    pub fn validate(&self) -> Result<(), FlowError> {
        if self.0.iter().all(|w| w.is_finite() && *w >= 0.0) {
            Ok(())
        } else {
            Err(FlowError::BadWeights(self.0.to_vec()))
        }
    }

    /// The cost of ALGORITHM.md §6 from its four terms, evaluated in the order written there.
    pub fn cost(&self, terms: [f64; 4]) -> f64 {
        self.0[0] * terms[0] + self.0[1] * terms[1] + self.0[2] * terms[2] + self.0[3] * terms[3]
    }
}

/// Which spatial term the cost uses (docs/COST.md).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum CostKind {
    /// The paper's: `Dx`, the least distance between the two nodes' changed faces.
    #[default]
    Paper,
    /// `Dr`, how far apart the edits of the merged step would be: the area-weighted
    /// root-mean-square distance of its edits' centres of change from their mean
    /// (`flow::quality::delta_centre`). Grown groups that touch are still far apart by
    /// it, and a step that already mixes places does not draw in more.
    Localized,
}

impl CostKind {
    /// Every kind, the default first.
    pub const ALL: [CostKind; 2] = [CostKind::Paper, CostKind::Localized];

    /// The name the CLI (`--cost`), the page and summary.json use.
    pub fn name(self) -> &'static str {
        match self {
            CostKind::Paper => "paper",
            CostKind::Localized => "localized",
        }
    }

    /// The kind named `name`.
    pub fn from_name(name: &str) -> Option<CostKind> {
        CostKind::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// What [`CostKind::Localized`] keeps of a node: over the centres of change `c` of its
/// edits, each weighted by the area `a` it changes, `Σ a`, `Σ a·c` and `Σ a·|c|²`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Spread {
    /// `Σ a`.
    pub area: f64,
    /// `Σ a·c`.
    pub moment: glam::DVec3,
    /// `Σ a·|c|²`.
    pub square: f64,
}

impl Spread {
    /// The sums of two nodes together.
    pub fn join(self, o: Spread) -> Spread {
        Spread {
            area: self.area + o.area,
            moment: self.moment + o.moment,
            square: self.square + o.square,
        }
    }

    /// The area-weighted root-mean-square distance of the edits' centres from their
    /// mean: how far apart on the model the node's edits are (0 without area).
    pub fn radius(self) -> f64 {
        if self.area <= 0.0 {
            return 0.0;
        }
        let m = self.moment / self.area;
        (self.square / self.area - m.length_squared())
            .max(0.0)
            .sqrt()
    }
}

/// Each delta's [`Spread`] alone (its centre, `flow::quality::delta_centre`, and the area
/// of the faces it adds and deletes), for [`CostKind::Localized`].
pub fn change_centres(session: &Session) -> Vec<Spread> {
    (0..session.num_deltas())
        .map(|d| match super::quality::delta_change(session, d) {
            Some((c, area)) if area > 0.0 => Spread {
                area,
                moment: c * area,
                square: c.length_squared() * area,
            },
            _ => Spread::default(),
        })
        .collect()
}

/// The sums over `members`, added in their order.
pub fn centre_sum(centres: &[Spread], members: &[u32]) -> Spread {
    members
        .iter()
        .fold(Spread::default(), |acc, &d| acc.join(centres[d as usize]))
}

/// `Dr` of a candidate merge: the [`Spread::radius`] of the two nodes together, in units
/// of the whole session's (`unit`, 1 when that is 0).
pub fn merged_radius(a: Spread, b: Spread, unit: f64) -> f64 {
    let r = a.join(b).radius();
    if unit > 0.0 {
        r / unit
    } else {
        r
    }
}

/// One contraction (ALGORITHM.md §7.5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Merge {
    /// The node the other depends on, or the one with the smaller `min Δt`.
    pub first: u32,
    /// The other node.
    pub second: u32,
    /// The cost.
    pub cost: f64,
    /// `[St, Dt, Sx, Dx]`, unweighted.
    pub terms: [f64; 4],
}

/// `St` and `Dt` for node sizes and the gap `min |a − b|`, with the current `avg`.
pub fn time_terms(
    n_deltas: usize,
    live: usize,
    size_a: usize,
    size_b: usize,
    gap: u32,
) -> (f64, f64) {
    let avg = n_deltas as f64 / live as f64;
    let st = (size_a + size_b) as f64 / avg;
    let dt = (gap as f64 - 1.0) / avg;
    (st, dt)
}

/// `min |a − b|` over two sorted, disjoint index lists.
pub fn min_gap(a: &[u32], b: &[u32]) -> u32 {
    let (small, large) = if a.len() <= b.len() { (a, b) } else { (b, a) };
    let mut best = u32::MAX;
    for &x in small {
        let k = large.partition_point(|&y| y < x);
        if k < large.len() {
            best = best.min(large[k] - x);
        }
        if k > 0 {
            best = best.min(x - large[k - 1]);
        }
        if best == 1 {
            break;
        }
    }
    best
}
