//! The truncated harmonic set of eq. (14): all k ∈ ℤᵖ \ {0} with Σ|kⱼ| ≤ Nh, one
//! of each ±k pair (the one whose first non-zero entry is positive), plus k = 0.

/// Harmonic vectors, k = 0 first, then by increasing Σ|kⱼ| and, within one
/// order, in decreasing lexicographic order ((1,0) before (0,1)).
pub fn harmonic_set(p: usize, nh: usize) -> Vec<Vec<i32>> {
    assert!(p >= 1, "at least one fundamental frequency");
    let nh = nh as i32;
    let mut out = Vec::new();
    let mut k = vec![-nh; p];
    loop {
        let order: i32 = k.iter().map(|x| x.abs()).sum();
        let first = k.iter().copied().find(|&x| x != 0);
        if order <= nh && first.is_none_or(|f| f > 0) {
            out.push(k.clone());
        }
        let mut d = p;
        loop {
            if d == 0 {
                out.sort_by(|a, b| {
                    let oa: i32 = a.iter().map(|x| x.abs()).sum();
                    let ob: i32 = b.iter().map(|x| x.abs()).sum();
                    oa.cmp(&ob).then_with(|| b.cmp(a))
                });
                return out;
            }
            d -= 1;
            k[d] += 1;
            if k[d] <= nh {
                break;
            }
            k[d] = -nh;
        }
    }
}

/// N_c: the number of non-zero harmonics of [`harmonic_set`].
pub fn harmonic_count(p: usize, nh: usize) -> usize {
    harmonic_set(p, nh).len() - 1
}

/// The row of eⱼ (the first harmonic of fundamental j) in a list of
/// harmonics, if it is there.
pub fn find_fundamental_row(harmonics: &[Vec<i32>], j: usize) -> Option<usize> {
    harmonics
        .iter()
        .position(|k| k.iter().enumerate().all(|(i, &x)| x == i32::from(i == j)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_of_spec_section_6() {
        assert_eq!(harmonic_count(2, 2), 6);
        assert_eq!(harmonic_count(2, 3), 12);
        assert_eq!(harmonic_count(2, 5), 30);
        assert_eq!(harmonic_count(3, 3), 31);
        for nh in 1..8 {
            assert_eq!(harmonic_count(1, nh), nh);
            assert_eq!(harmonic_count(2, nh), nh * (nh + 1));
        }
    }

    #[test]
    fn order_and_uniqueness() {
        let h = harmonic_set(2, 3);
        assert_eq!(h[0], vec![0, 0]);
        assert_eq!(h[1], vec![1, 0]);
        assert_eq!(h[2], vec![0, 1]);
        assert_eq!(h[3], vec![2, 0]);
        assert_eq!(h[4], vec![1, 1]);
        assert_eq!(h[5], vec![1, -1]);
        assert_eq!(h[6], vec![0, 2]);
        for (i, a) in h.iter().enumerate() {
            for b in &h[i + 1..] {
                let neg: Vec<i32> = b.iter().map(|x| -x).collect();
                assert!(a != b && *a != neg, "{a:?} and {b:?}");
            }
        }
    }
}
