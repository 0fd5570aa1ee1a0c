//! Exact, order-independent sums of face areas.
//!
//! Areas are added and cancelled incrementally while merging (ALGORITHM.md §6: `Δx+ = (A+ ∪ B+) − C`).
//! Summing f64 in different orders leaves residues such as `1e-17` where the true area is 0,
//! which would flip `Sx` between 0 and 1. Each face area is therefore converted once to a
//! fixed-point integer with 2^-90 resolution and summed in `i128`: exact, associative, and
//! exactly 0 for an empty set.

/// A sum of areas in fixed point (units of 2^-90).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct AreaSum(pub i128);

const SCALE: f64 = (1u128 << 90) as f64;

impl AreaSum {
    /// Zero area.
    pub const ZERO: AreaSum = AreaSum(0);

    /// One face's area (non-negative, finite; the unit cube bounds it far below 2^36).
    pub fn from_f64(a: f64) -> AreaSum {
        AreaSum((a * SCALE) as i128)
    }

    /// Back to f64 (correctly rounded from the exact sum).
    pub fn to_f64(self) -> f64 {
        self.0 as f64 / SCALE
    }

    /// True when exactly zero.
    pub fn is_zero(self) -> bool {
        self.0 == 0
    }
}

impl std::ops::Add for AreaSum {
    type Output = AreaSum;
    fn add(self, o: AreaSum) -> AreaSum {
        AreaSum(self.0 + o.0)
    }
}

impl std::ops::Sub for AreaSum {
    type Output = AreaSum;
    fn sub(self, o: AreaSum) -> AreaSum {
        AreaSum(self.0 - o.0)
    }
}

impl std::ops::AddAssign for AreaSum {
    fn add_assign(&mut self, o: AreaSum) {
        self.0 += o.0;
    }
}

/// `Sx` of ALGORITHM.md §6 from the merged added and deleted areas.
pub fn size_balance(plus: AreaSum, minus: AreaSum) -> f64 {
    let hi = plus.max(minus);
    if hi.is_zero() {
        return 0.0;
    }
    AreaSum((plus.0 - minus.0).abs()).to_f64() / hi.to_f64()
}
