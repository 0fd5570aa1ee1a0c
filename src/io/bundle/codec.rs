//! The bundle's column codings: LEB128 varints and zigzag differences, byte planes,
//! vertex ids against the running maximum, 16-bit quantization, and the reader that
//! checks every read against what is left. Each has a round-trip test below.

use super::Quantization;

pub(super) fn varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

pub(super) fn zigzag(d: i64) -> u64 {
    ((d << 1) ^ (d >> 63)) as u64
}

pub(super) fn unzigzag(v: u64) -> i64 {
    ((v >> 1) as i64) ^ -((v & 1) as i64)
}

/// Differences from the previous value (the first from 0), zigzagged.
pub(super) fn put_deltas(out: &mut Vec<u8>, values: impl Iterator<Item = u32>) {
    let mut prev = 0i64;
    for v in values {
        varint(out, zigzag(v as i64 - prev));
        prev = v as i64;
    }
}

/// Each value's difference from the previous one (the first from 0), wrapping within
/// `mask` (`0xffff` for 16-bit values).
pub(super) fn wrapping_deltas(values: &[u32], mask: u32) -> Vec<u32> {
    let mut prev = 0u32;
    values
        .iter()
        .map(|&v| {
            let d = v.wrapping_sub(prev) & mask;
            prev = v;
            d
        })
        .collect()
}

/// The values of [`wrapping_deltas`] back.
pub(super) fn undo_wrapping_deltas(deltas: &mut [u32], mask: u32) {
    let mut prev = 0u32;
    for d in deltas {
        prev = prev.wrapping_add(*d) & mask;
        *d = prev;
    }
}

/// Vertex ids coded against the largest id seen so far: `zigzag(max + 1 − v)`, 0 for a
/// vertex seen for the first time (most corners of a new face), small for a recent one.
/// Ids are below 2³¹ (a vertex table that fits a wasm memory is far smaller).
pub(super) fn from_running_max(ids: &[u32]) -> Vec<u32> {
    let mut next = 0i64;
    ids.iter()
        .map(|&v| {
            let code = zigzag(next - v as i64) as u32;
            next = next.max(v as i64 + 1);
            code
        })
        .collect()
}

/// The ids of [`from_running_max`] back, or `None` past `u32`.
pub(super) fn to_running_max(codes: &[u32]) -> Option<Vec<u32>> {
    let mut next = 0i64;
    codes
        .iter()
        .map(|&c| {
            let v = next - unzigzag(c as u64);
            let v = u32::try_from(v).ok()?;
            next = next.max(v as i64 + 1);
            Some(v)
        })
        .collect()
}

/// `values` as `width` byte planes, the most significant first: plane by plane, deflate
/// finds the runs of zeros in the high bytes of small numbers.
pub(super) fn put_planes(out: &mut Vec<u8>, values: &[u32], width: u32) {
    put_planes_of(out, std::slice::from_ref(&values.to_vec()), width);
}

/// Columns of equal length as byte planes: each column's most significant plane, then
/// each column's next one, and so on.
pub(super) fn put_planes_of(out: &mut Vec<u8>, columns: &[Vec<u32>], width: u32) {
    for plane in (0..width).rev() {
        for values in columns {
            out.extend(values.iter().map(|v| (v >> (8 * plane)) as u8));
        }
    }
}

/// A 16-bit difference (wrapping) as a small number whichever its sign.
pub(super) fn zigzag16(d: u32) -> u32 {
    let d = d as u16 as i16 as i32;
    (((d << 1) ^ (d >> 15)) as u32) & 0xffff
}

/// [`zigzag16`] undone.
pub(super) fn unzigzag16(z: u32) -> u32 {
    ((z >> 1) ^ (z & 1).wrapping_neg()) & 0xffff
}

pub(super) fn put_bytes(out: &mut Vec<u8>, b: &[u8]) {
    varint(out, b.len() as u64);
    out.extend_from_slice(b);
}

/// The quantization of `positions` at 16 bits per axis.
pub(super) fn quantization(positions: &[[f32; 3]]) -> Quantization {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in positions {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k] as f64);
            hi[k] = hi[k].max(p[k] as f64);
        }
    }
    let mut q = Quantization {
        bits: 16,
        min: [0.0; 3],
        step: [0.0; 3],
    };
    for k in 0..3 {
        if lo[k].is_finite() && hi[k].is_finite() {
            q.min[k] = lo[k];
            q.step[k] = (hi[k] - lo[k]) / 65535.0;
        }
    }
    q
}

pub(super) fn quantize(x: f32, min: f64, step: f64) -> u16 {
    if step > 0.0 {
        (((x as f64 - min) / step).round()).clamp(0.0, 65535.0) as u16
    } else {
        0
    }
}

pub(super) fn dequantize(q: u16, min: f64, step: f64) -> f32 {
    (min + q as f64 * step) as f32
}

/// Reads the payload's columns, each read checked against what is left.
pub(super) struct Cursor<'a> {
    pub(super) b: &'a [u8],
    pub(super) at: usize,
}

impl Cursor<'_> {
    pub(super) fn varint(&mut self) -> Option<u64> {
        let mut v = 0u64;
        for shift in (0..64).step_by(7) {
            let byte = *self.b.get(self.at)?;
            self.at += 1;
            v |= ((byte & 0x7f) as u64) << shift;
            if byte & 0x80 == 0 {
                return Some(v);
            }
        }
        None
    }
    pub(super) fn u32(&mut self) -> Option<u32> {
        u32::try_from(self.varint()?).ok()
    }
    pub(super) fn deltas(&mut self, n: usize) -> Option<Vec<u32>> {
        // Each value takes at least a byte: a count past what is left is caught here,
        // before anything is allocated for it.
        if n > self.b.len() - self.at {
            return None;
        }
        let mut out = Vec::with_capacity(n);
        let mut prev = 0i64;
        for _ in 0..n {
            prev += unzigzag(self.varint()?);
            out.push(u32::try_from(prev).ok()?);
        }
        Some(out)
    }
    pub(super) fn bytes(&mut self) -> Option<&[u8]> {
        let n = usize::try_from(self.varint()?).ok()?;
        let s = self.b.get(self.at..self.at.checked_add(n)?)?;
        self.at += n;
        Some(s)
    }
    pub(super) fn raw(&mut self, n: usize) -> Option<&[u8]> {
        let s = self.b.get(self.at..self.at.checked_add(n)?)?;
        self.at += n;
        Some(s)
    }
    /// `n` values written by [`put_planes`] with `width` bytes each.
    pub(super) fn planes(&mut self, n: usize, width: u32) -> Option<Vec<u32>> {
        self.planes_of(n, 1, width)?.pop()
    }
    /// `cols` columns of `n` values written by [`put_planes_of`].
    pub(super) fn planes_of(&mut self, n: usize, cols: usize, width: u32) -> Option<Vec<Vec<u32>>> {
        let raw = self.raw(n.checked_mul(cols)?.checked_mul(width as usize)?)?;
        let mut out = vec![vec![0u32; n]; cols];
        for (k, plane) in raw.chunks_exact(n.max(1)).enumerate() {
            let shift = 8 * (width as usize - 1 - k / cols);
            for (v, &b) in out[k % cols].iter_mut().zip(plane) {
                *v |= (b as u32) << shift;
            }
        }
        Some(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn varints_and_zigzag_round_trip() {
        for v in [0u64, 1, 127, 128, 300, u32::MAX as u64, u64::MAX] {
            let mut b = Vec::new();
            varint(&mut b, v);
            let mut c = Cursor { b: &b, at: 0 };
            assert_eq!(c.varint(), Some(v));
            assert_eq!(c.at, b.len());
        }
        for d in [0i64, 1, -1, 63, -64, i32::MAX as i64, -(u32::MAX as i64)] {
            assert_eq!(unzigzag(zigzag(d)), d);
        }
        // A varint that never ends is refused, not read past 64 bits.
        let b = [0xffu8; 11];
        assert_eq!(Cursor { b: &b, at: 0 }.varint(), None);
    }

    #[test]
    fn planes_deltas_and_running_max_round_trip() {
        let mut state = 0x1234_5678_9abc_def1u64;
        for n in [0usize, 1, 2, 7, 300] {
            let vals: Vec<u32> = (0..n)
                .map(|_| {
                    state ^= state << 13;
                    state ^= state >> 7;
                    state ^= state << 17;
                    match state % 3 {
                        0 => (state >> 8) as u32,
                        1 => (state >> 50) as u32,
                        _ => 0,
                    }
                })
                .collect();
            // Three columns, plane-major.
            let cols: Vec<Vec<u32>> = (0..3)
                .map(|k| vals.iter().map(|x| x.rotate_left(k) & 0xffff).collect())
                .collect();
            let mut b = Vec::new();
            put_planes_of(&mut b, &cols, 2);
            assert_eq!(Cursor { b: &b, at: 0 }.planes_of(n, 3, 2), Some(cols));
            for (mask, width) in [(0xffffu32, 2u32), (u32::MAX, 4)] {
                let v: Vec<u32> = vals.iter().map(|x| x & mask).collect();
                let mut b = Vec::new();
                put_planes(&mut b, &wrapping_deltas(&v, mask), width);
                let mut c = Cursor { b: &b, at: 0 };
                let mut back = c.planes(n, width).expect("planes");
                undo_wrapping_deltas(&mut back, mask);
                assert_eq!(back, v);
                assert_eq!(c.at, b.len());
            }
            // Vertex ids below 2³¹ (a session's vertex table is far smaller).
            let ids: Vec<u32> = vals.iter().map(|x| x & 0x7fff_ffff).collect();
            assert_eq!(to_running_max(&from_running_max(&ids)), Some(ids.clone()));
        }
        // New vertices in order code as 0.
        assert_eq!(from_running_max(&[0, 1, 2, 1, 3]), vec![0, 0, 0, 4, 0]);
        for d in [0u32, 1, 0xffff, 0x8000, 0x7fff, 12345] {
            assert_eq!(unzigzag16(zigzag16(d)), d);
        }
        assert_eq!(
            (zigzag16(0xffff), zigzag16(1)),
            (1, 2),
            "-1 and 1 are small"
        );
        // A code that would need a negative id is refused.
        assert_eq!(to_running_max(&[zigzag(1) as u32]), None);
    }

    #[test]
    fn quantization_is_within_half_a_step() {
        let pts = [
            [-1.0f32, 0.0, 5.0],
            [3.0, 0.0, 5.5],
            [0.123_456_7, 0.0, 5.25],
        ];
        let q = quantization(&pts);
        for p in &pts {
            for (k, &x) in p.iter().enumerate() {
                let back = dequantize(quantize(x, q.min[k], q.step[k]), q.min[k], q.step[k]);
                assert!((back as f64 - x as f64).abs() <= q.step[k] / 2.0 + 1e-6);
            }
        }
        // A flat axis (all y = 0) comes back exactly.
        assert_eq!(q.step[1], 0.0);
    }
}
