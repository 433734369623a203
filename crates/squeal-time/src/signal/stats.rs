//! Scalar statistics of a record and a windowed-RMS stationarity test.
//!
//! The scalar functions return NaN for an empty slice (there is no value to
//! report) and propagate NaN samples.

/// Arithmetic mean.
pub fn mean(x: &[f64]) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    x.iter().sum::<f64>() / x.len() as f64
}

/// Population variance `mean((x − mean x)²)` (two-pass).
pub fn variance(x: &[f64]) -> f64 {
    let m = mean(x);
    x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / x.len() as f64
}

/// Root mean square about zero, `sqrt(mean(x²))` (not about the mean: remove
/// a static offset first if only the fluctuation is wanted).
pub fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

/// Largest absolute value, `max |x_n|`.
pub fn peak(x: &[f64]) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    x.iter().fold(0.0_f64, |m, v| {
        if v.is_nan() || m.is_nan() {
            f64::NAN
        } else {
            m.max(v.abs())
        }
    })
}

/// Half the peak-to-peak range, `(max x − min x) / 2`: the vibration
/// amplitude about the midpoint, insensitive to a static offset.
pub fn half_range(x: &[f64]) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    if x.iter().any(|v| v.is_nan()) {
        return f64::NAN;
    }
    let (lo, hi) = x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
        (lo.min(v), hi.max(v))
    });
    0.5 * (hi - lo)
}

/// RMS (about zero) over successive non-overlapping windows of `window`
/// samples; a trailing partial window is dropped, and `window == 0` gives an
/// empty envelope. Pick a window spanning many periods of the slowest
/// fundamental (for a quasi-periodic signal, many beat periods), otherwise
/// the envelope ripples even for a stationary signal.
pub fn stationary_envelope(x: &[f64], window: usize) -> Vec<f64> {
    if window == 0 {
        return Vec::new();
    }
    x.chunks_exact(window).map(rms).collect()
}

/// Whether the last `last` envelope values vary by less than `rel_tol`
/// relative to their mean: `(max − min) < rel_tol · mean` (an all-zero tail
/// counts as stationary). False if the envelope has fewer than `last` values,
/// `last < 2`, or a value in the tail is not finite.
pub fn is_stationary(env: &[f64], last: usize, rel_tol: f64) -> bool {
    if last < 2 || env.len() < last {
        return false;
    }
    let tail = &env[env.len() - last..];
    if tail.iter().any(|v| !v.is_finite()) {
        return false;
    }
    let m = tail.iter().sum::<f64>() / last as f64;
    let (lo, hi) = tail
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    if hi - lo == 0.0 {
        return true;
    }
    hi - lo < rel_tol * m.abs()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn scalar_statistics() {
        let x = [1.0, -3.0, 2.0, 4.0];
        assert_eq!(mean(&x), 1.0);
        assert_eq!(variance(&x), (0.0 + 16.0 + 1.0 + 9.0) / 4.0);
        assert_eq!(rms(&x), (30.0_f64 / 4.0).sqrt());
        assert_eq!(peak(&x), 4.0);
        assert_eq!(half_range(&x), 3.5);
        assert_eq!(peak(&[-5.0, 1.0]), 5.0);
        for f in [mean, variance, rms, peak, half_range] {
            assert!(f(&[]).is_nan());
            assert!(f(&[1.0, f64::NAN, 2.0]).is_nan());
        }
        // A sine with offset over whole periods.
        let fs = 1000.0;
        let y: Vec<f64> = (0..10_000)
            .map(|n| 0.5 + 2.0 * (2.0 * PI * 10.0 * n as f64 / fs).cos())
            .collect();
        assert!((mean(&y) - 0.5).abs() < 1e-12);
        assert!((variance(&y) - 2.0).abs() < 1e-12);
        assert!((rms(&y) - (2.0_f64 + 0.25).sqrt()).abs() < 1e-12);
        assert!((peak(&y) - 2.5).abs() < 1e-12);
        assert!((half_range(&y) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn envelope_and_stationarity() {
        let fs = 1000.0;
        let f = 37.3; // not an integer number of periods per window
        let steady: Vec<f64> = (0..50_000)
            .map(|n| 1.5 * (2.0 * PI * f * n as f64 / fs).sin())
            .collect();
        let decaying: Vec<f64> = steady
            .iter()
            .enumerate()
            .map(|(n, v)| v * (-0.01 * n as f64 / fs).exp())
            .collect();

        let env = stationary_envelope(&steady, 1000);
        assert_eq!(env.len(), 50);
        assert_eq!(stationary_envelope(&steady[..2999], 1000).len(), 2);
        assert!(stationary_envelope(&steady, 0).is_empty());
        for v in &env {
            assert!((v - 1.5 / 2.0_f64.sqrt()).abs() < 0.01);
        }
        assert!(is_stationary(&env, 10, 0.01));

        // e^{-0.01 t}: the RMS drops by ~1 % per 1 s window, ~9 % over 10.
        let env_d = stationary_envelope(&decaying, 1000);
        assert!(!is_stationary(&env_d, 10, 0.01));
        assert!(is_stationary(&env_d, 10, 0.2));
        assert!(env_d.windows(2).all(|w| w[1] < w[0]));

        assert!(!is_stationary(&env, 51, 0.5));
        assert!(!is_stationary(&env, 1, 0.5));
        assert!(is_stationary(&[0.0; 5], 5, 0.01));
        assert!(!is_stationary(&[1.0, f64::NAN, 1.0], 3, 0.5));
    }
}
