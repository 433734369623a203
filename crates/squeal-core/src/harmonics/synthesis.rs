//! Time series from multi-frequency Fourier coefficients (the
//! harmonic-balance result).
//!
//! A quasi-periodic solution with fundamentals `ω = (ω_1, …, ω_d)` (rad/s) is
//! written as
//!
//! `x(t) = Σ_r cos_r · cos((k_r·ω) t) + sin_r · sin((k_r·ω) t)`,
//!
//! where each row `k_r ∈ ℤ^d` is a harmonic index vector (combination tones
//! have mixed signs). A row with `k_r = 0` is the static part: it contributes
//! `cos_r` and its sine coefficient is ignored.

use std::f64::consts::PI;

fn row_frequencies(k: &[Vec<i32>], cos: &[f64], sin: &[f64], omega: &[f64]) -> Vec<f64> {
    assert_eq!(k.len(), cos.len(), "one cosine coefficient per harmonic row");
    assert_eq!(k.len(), sin.len(), "one sine coefficient per harmonic row");
    rates(k, omega)
}

/// k_r·ω of each harmonic row.
fn rates(k: &[Vec<i32>], omega: &[f64]) -> Vec<f64> {
    k.iter()
        .map(|row| {
            assert_eq!(
                row.len(),
                omega.len(),
                "harmonic row {row:?} does not match {} fundamentals",
                omega.len()
            );
            row.iter().zip(omega).map(|(&ki, &wi)| f64::from(ki) * wi).sum()
        })
        .collect()
}

/// `x(t)` at each time of `t`.
///
/// # Panics
/// If `cos` or `sin` do not have one entry per row of `k`, or a row of `k`
/// does not have one entry per fundamental of `omega`.
pub fn synthesize(k: &[Vec<i32>], cos: &[f64], sin: &[f64], omega: &[f64], t: &[f64]) -> Vec<f64> {
    let w = row_frequencies(k, cos, sin, omega);
    t.iter()
        .map(|&ti| {
            w.iter()
                .zip(cos.iter().zip(sin))
                .map(|(&wr, (&c, &s))| {
                    if wr == 0.0 {
                        c
                    } else {
                        let (sn, cs) = (wr * ti).sin_cos();
                        c * cs + s * sn
                    }
                })
                .sum()
        })
        .collect()
}

/// The time derivative `ẋ(t) = Σ_r (k_r·ω) (sin_r cos((k_r·ω) t) − cos_r sin((k_r·ω) t))`.
///
/// # Panics
/// As [`synthesize`].
pub fn synthesize_velocity(k: &[Vec<i32>], cos: &[f64], sin: &[f64], omega: &[f64], t: &[f64]) -> Vec<f64> {
    let w = row_frequencies(k, cos, sin, omega);
    t.iter()
        .map(|&ti| {
            w.iter()
                .zip(cos.iter().zip(sin))
                .map(|(&wr, (&c, &s))| {
                    if wr == 0.0 {
                        0.0
                    } else {
                        let (sn, cs) = (wr * ti).sin_cos();
                        wr * (s * cs - c * sn)
                    }
                })
                .sum()
        })
        .collect()
}

/// `x(t)` and `ẋ(t)` of several signals on one harmonic set and one time
/// grid (every dof of one solution): `cos[j]`, `sin[j]` are signal j's
/// coefficients, one per row of `k`. The cosines and sines of every row's
/// frequency are formed once for all signals, and the sums are two matrix
/// products (signals × 2 rows) · (2 rows × times): one `sin_cos` per row
/// and time instead of one per signal, row and time.
///
/// # Panics
/// As [`synthesize`], for each signal.
pub fn synthesize_many(
    k: &[Vec<i32>],
    cos: &[Vec<f64>],
    sin: &[Vec<f64>],
    omega: &[f64],
    t: &[f64],
) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    assert_eq!(cos.len(), sin.len(), "one sine list per cosine list");
    let nr = k.len();
    let w = rates(k, omega);
    for (c, s) in cos.iter().zip(sin) {
        assert_eq!(c.len(), nr, "one cosine coefficient per harmonic row");
        assert_eq!(s.len(), nr, "one sine coefficient per harmonic row");
    }
    // Rows 0..nr: cos(w_r t), rows nr..2nr: sin(w_r t); a static row is 1, 0.
    let table = faer::Mat::<f64>::from_fn(2 * nr, t.len(), |i, j| {
        let r = i % nr;
        match (w[r] == 0.0, i < nr) {
            (true, true) => 1.0,
            (true, false) => 0.0,
            (false, true) => (w[r] * t[j]).cos(),
            (false, false) => (w[r] * t[j]).sin(),
        }
    });
    let m = cos.len();
    let a_u = faer::Mat::<f64>::from_fn(m, 2 * nr, |j, i| if i < nr { cos[j][i] } else { sin[j][i - nr] });
    let a_v = faer::Mat::<f64>::from_fn(m, 2 * nr, |j, i| {
        if i < nr {
            w[i] * sin[j][i]
        } else {
            -w[i - nr] * cos[j][i - nr]
        }
    });
    let rows =
        |x: faer::Mat<f64>| -> Vec<Vec<f64>> { (0..m).map(|j| x.row(j).iter().copied().collect()).collect() };
    (rows(&a_u * &table), rows(&a_v * &table))
}

/// A uniform time grid `t_n = n / fs`, n = 0..N, for long quasi-periodic
/// windows: it spans `periods` periods of the *slowest* fundamental
/// (`N = ceil(periods · fs · 2π / min ω)`, the end point excluded so that the
/// record suits an FFT) with `samples_per_fastest_period` samples per period of
/// the *fastest* fundamental (`fs = samples_per_fastest_period · max ω / 2π`).
/// Returns `(t, fs)`. To resolve harmonics up to order H of the fastest
/// fundamental, choose `samples_per_fastest_period` well above 2H (e.g. 10H).
///
/// # Panics
/// If `omega` is empty or has a non-finite or non-positive entry, if
/// `periods` is not finite and positive, or if `samples_per_fastest_period < 2`.
pub fn sample_grid(omega: &[f64], periods: f64, samples_per_fastest_period: usize) -> (Vec<f64>, f64) {
    assert!(!omega.is_empty(), "at least one fundamental frequency is needed");
    assert!(
        omega.iter().all(|w| w.is_finite() && *w > 0.0),
        "fundamental frequencies must be finite and positive: {omega:?}"
    );
    assert!(
        periods.is_finite() && periods > 0.0,
        "periods must be finite and positive, got {periods}"
    );
    assert!(
        samples_per_fastest_period >= 2,
        "at least 2 samples per fastest period are needed"
    );
    let w_max = omega.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let w_min = omega.iter().cloned().fold(f64::INFINITY, f64::min);
    let fs = samples_per_fastest_period as f64 * w_max / (2.0 * PI);
    let duration = periods * 2.0 * PI / w_min;
    // Guard the ceiling against round-off when the product is an integer.
    let n = ((duration * fs) * (1.0 - 4.0 * f64::EPSILON)).ceil().max(1.0) as usize;
    ((0..n).map(|i| i as f64 / fs).collect(), fs)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shared-phase synthesis of several signals equals the synthesis
    /// of each, displacement and velocity, on a torus with a static row.
    #[test]
    fn synthesize_many_matches_each_signal() {
        let k = vec![vec![0, 0], vec![1, 0], vec![0, 1], vec![1, -1], vec![2, 1]];
        let omega = [7.3, 11.9];
        let t: Vec<f64> = (0..500).map(|i| 0.0137 * i as f64).collect();
        let cos: Vec<Vec<f64>> = (0..3)
            .map(|j| (0..5).map(|r| 0.3 + (j * 5 + r) as f64 * 0.1).collect())
            .collect();
        let sin: Vec<Vec<f64>> = (0..3)
            .map(|j| (0..5).map(|r| -0.2 + (j + r) as f64 * 0.07).collect())
            .collect();
        let (u, v) = synthesize_many(&k, &cos, &sin, &omega, &t);
        for j in 0..3 {
            let (u1, v1) = (
                synthesize(&k, &cos[j], &sin[j], &omega, &t),
                synthesize_velocity(&k, &cos[j], &sin[j], &omega, &t),
            );
            for i in 0..t.len() {
                assert!((u[j][i] - u1[i]).abs() < 1e-12, "u {j} {i}");
                assert!((v[j][i] - v1[i]).abs() < 1e-11, "v {j} {i}");
            }
        }
    }

    fn example() -> (Vec<Vec<i32>>, Vec<f64>, Vec<f64>, Vec<f64>) {
        let k = vec![vec![0, 0], vec![1, 0], vec![0, 1], vec![1, 1], vec![1, -1]];
        let cos = vec![0.5, 1.0, 2.0, 0.3, -0.25];
        let sin = vec![9.0, -1.0, 0.5, 0.7, 0.1]; // 9.0: static row, ignored
        (k, cos, sin, vec![2.0, 3.0])
    }

    #[test]
    fn synthesize_matches_hand_computation() {
        let (k, c, s, w) = example();
        let x = synthesize(&k, &c, &s, &w, &[0.0, 0.4]);
        // t = 0: the cosine coefficients sum.
        assert!((x[0] - (0.5 + 1.0 + 2.0 + 0.3 - 0.25)).abs() < 1e-14);
        // t = 0.4: phases 0.8, 1.2, 2.0 and −0.4 rad.
        let by_hand = 0.5 + 0.8_f64.cos() - 0.8_f64.sin()
            + 2.0 * 1.2_f64.cos()
            + 0.5 * 1.2_f64.sin()
            + 0.3 * 2.0_f64.cos()
            + 0.7 * 2.0_f64.sin()
            - 0.25 * 0.4_f64.cos()
            - 0.1 * 0.4_f64.sin();
        assert!((x[1] - by_hand).abs() < 1e-14);
        assert!((x[1] - 1.912_542_735_466_851).abs() < 1e-12);
        assert!(synthesize(&k, &c, &s, &w, &[]).is_empty());
    }

    #[test]
    fn velocity_matches_finite_differences() {
        let (k, c, s, w) = example();
        let h = 1e-5;
        for &t in &[0.0, 0.37, 1.9, 12.3] {
            let x = synthesize(&k, &c, &s, &w, &[t - h, t + h]);
            let fd = (x[1] - x[0]) / (2.0 * h);
            let v = synthesize_velocity(&k, &c, &s, &w, &[t])[0];
            assert!((v - fd).abs() < 1e-7 * (1.0 + v.abs()), "t = {t}: {v} vs {fd}");
        }
        // The static row contributes nothing to the velocity.
        let v = synthesize_velocity(&[vec![0]], &[3.0], &[1.0], &[5.0], &[0.0, 1.0]);
        assert_eq!(v, vec![0.0, 0.0]);
    }

    #[test]
    #[should_panic(expected = "does not match")]
    fn row_length_is_checked() {
        synthesize(&[vec![1]], &[1.0], &[0.0], &[1.0, 2.0], &[0.0]);
    }

    #[test]
    fn grid_spans_slow_periods_and_samples_fast_ones() {
        let omega = [2.0 * PI * 60.3, 2.0 * PI * 93.7];
        let (t, fs) = sample_grid(&omega, 200.0, 50);
        assert!((fs - 50.0 * 93.7).abs() < 1e-9);
        let duration = 200.0 / 60.3;
        assert_eq!(t.len(), (duration * fs).ceil() as usize);
        assert_eq!(t[0], 0.0);
        assert!((t[1] - 1.0 / fs).abs() < 1e-15);
        assert!(*t.last().unwrap() < duration && *t.last().unwrap() + 1.0 / fs >= duration - 1e-12);
        // Exact integer sample count: no extra sample from round-off.
        let (t, fs) = sample_grid(&[2.0 * PI], 3.0, 10);
        assert!((fs - 10.0).abs() < 1e-12);
        assert_eq!(t.len(), 30);
    }
}
