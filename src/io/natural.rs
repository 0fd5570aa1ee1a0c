//! Natural sort of entry paths (ALGORITHM.md §1): digit runs compare numerically, the rest
//! byte-wise. Equal under that rule (e.g. `01` vs `1`) falls back to plain bytes, so the
//! order is total and deterministic.

use std::cmp::Ordering;

/// Compares two paths in natural order.
pub fn natural_cmp(a: &str, b: &str) -> Ordering {
    let (x, y) = (a.as_bytes(), b.as_bytes());
    let (mut i, mut j) = (0, 0);
    while i < x.len() && j < y.len() {
        if x[i].is_ascii_digit() && y[j].is_ascii_digit() {
            let si = i;
            while i < x.len() && x[i].is_ascii_digit() {
                i += 1;
            }
            let sj = j;
            while j < y.len() && y[j].is_ascii_digit() {
                j += 1;
            }
            let na = trim_zeros(&x[si..i]);
            let nb = trim_zeros(&y[sj..j]);
            let o = na.len().cmp(&nb.len()).then_with(|| na.cmp(nb));
            if o != Ordering::Equal {
                return o;
            }
        } else {
            if x[i] != y[j] {
                return x[i].cmp(&y[j]);
            }
            i += 1;
            j += 1;
        }
    }
    (x.len() - i).cmp(&(y.len() - j)).then_with(|| x.cmp(y))
}

fn trim_zeros(d: &[u8]) -> &[u8] {
    let k = d.iter().position(|&c| c != b'0').unwrap_or(d.len());
    &d[k..]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn digits_compare_numerically() {
        let mut v = vec!["a/10.obj", "a/2.obj", "a/1.obj", "b/1.obj", "a/02.obj"];
        v.sort_by(|a, b| natural_cmp(a, b));
        assert_eq!(v, ["a/1.obj", "a/02.obj", "a/2.obj", "a/10.obj", "b/1.obj"]);
        assert_eq!(natural_cmp("x9y", "x10y"), Ordering::Less);
        assert_eq!(natural_cmp("snap", "snap1"), Ordering::Less);
    }
}
