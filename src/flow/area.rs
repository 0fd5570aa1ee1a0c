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
        AreaSum(f64_to_i128(a * SCALE))
    }

    /// Back to f64 (correctly rounded from the exact sum).
    pub fn to_f64(self) -> f64 {
        i128_to_f64(self.0) / SCALE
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

/// `x as i128` (truncated toward zero, NaN to 0, saturated), in 64-bit halves: on wasm32
/// `as i128` and variable `i128` shifts are calls into compiler-rt, and this runs once per
/// face instance when the dependence graph is built.
fn f64_to_i128(x: f64) -> i128 {
    let bits = x.to_bits();
    let exp = ((bits >> 52) & 0x7ff) as i32;
    let frac = bits & ((1u64 << 52) - 1);
    let neg = bits >> 63 == 1;
    if exp == 0x7ff && frac != 0 {
        return 0;
    }
    // |x| = m · 2^e with m < 2^53.
    let m = frac | (1u64 << 52);
    let e = exp - 1075;
    if exp == 0 || e <= -53 {
        return 0; // |x| < 1
    }
    if e >= 75 {
        return if neg { i128::MIN } else { i128::MAX }; // |x| ≥ 2^127
    }
    let (hi, lo) = if e < 0 {
        (0, m >> -e)
    } else if e == 0 {
        (0, m)
    } else if e < 64 {
        (m >> (64 - e), m << e)
    } else {
        (m << (e - 64), 0)
    };
    let mag = ((hi as u128) << 64 | lo as u128) as i128;
    if neg {
        -mag
    } else {
        mag
    }
}

/// `v as f64` (round to nearest, ties to even) without compiler-rt: the top 64 bits of
/// `|v|` with a sticky bit for the rest round to the same f64 as `|v|` itself, since they
/// keep every bit that rounding to 53 bits reads.
fn i128_to_f64(v: i128) -> f64 {
    let mag = v.unsigned_abs();
    let (hi, lo) = ((mag >> 64) as u64, mag as u64);
    let f = if hi == 0 {
        lo as f64
    } else {
        let z = hi.leading_zeros();
        // The 64 bits below and including the top one, then whether any bit is left.
        let top = if z == 0 { hi } else { hi << z | lo >> (64 - z) };
        let rest = if z == 0 { lo } else { lo << z };
        let top = top | (rest != 0) as u64;
        // top · 2^(64 − z), exactly: a power of two as an f64.
        (top as f64) * f64::from_bits(((1023 + 64 - z) as u64) << 52)
    };
    if v < 0 {
        -f
    } else {
        f
    }
}

#[cfg(test)]
mod tests {
    use super::{f64_to_i128, i128_to_f64};

    fn xorshift(x: &mut u64) -> u64 {
        *x ^= *x << 13;
        *x ^= *x >> 7;
        *x ^= *x << 17;
        *x
    }

    /// The conversions against Rust's own `as`, on random bit patterns (every exponent)
    /// and on the edges: zero, one, the powers of two around each half, saturation.
    #[test]
    fn conversions_agree_with_as_casts() {
        let mut x = 0x2545_f491_4f6c_dd1d_u64;
        let mut floats = vec![
            0.0,
            -0.0,
            1.0,
            0.5,
            1.5,
            -1.0,
            f64::NAN,
            f64::INFINITY,
            -f64::INFINITY,
        ];
        let mut ints: Vec<i128> = vec![0, 1, -1, i128::MAX, i128::MIN, i128::MIN + 1];
        for k in 0..128u32 {
            floats.push((2f64).powi(k as i32));
            floats.push(-(2f64).powi(k as i32) * 1.75);
            let p = 1i128.checked_shl(k).unwrap_or(0);
            let (below, above) = (p.wrapping_sub(1), p.wrapping_add(1));
            ints.extend([
                p,
                below,
                above,
                p.wrapping_neg(),
                below | 1 << 10,
                p | (1 << 11) | 1,
            ]);
        }
        for _ in 0..200_000 {
            let r = xorshift(&mut x);
            floats.push(f64::from_bits(r));
            // Areas as the engine scales them: up to 2^36 · 2^90.
            floats.push((r >> 11) as f64 / (1u64 << 53) as f64 * (2f64).powi((r % 127) as i32));
            let hi = xorshift(&mut x) >> (r % 64);
            ints.push(((hi as u128) << 64 | xorshift(&mut x) as u128) as i128);
        }
        for f in floats {
            assert_eq!(f64_to_i128(f), f as i128, "{f:e} ({:#x})", f.to_bits());
        }
        for v in ints {
            assert_eq!(i128_to_f64(v).to_bits(), (v as f64).to_bits(), "{v}");
        }
    }
}
