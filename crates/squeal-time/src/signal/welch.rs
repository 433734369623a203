//! One-sided power spectral density by Welch's method.
//!
//! The record is cut into segments of `segment_len` samples that overlap by
//! the fraction `overlap`; each segment has its own mean removed, is
//! multiplied by the window `w` and transformed with a real FFT. With
//! `S₂ = Σ w²` the two-sided periodogram of a segment is `|X_k|² / (fs S₂)`;
//! the one-sided density doubles every bin except DC and (for even lengths)
//! Nyquist, and the segments are averaged. This scaling makes
//! `Σ_k density_k · Δf = (1/K) Σ_segments Σ_n (w_n x̃_n)² / S₂`, i.e. the
//! integral of the PSD equals the (window-weighted) variance of the record —
//! Parseval's theorem. A pure sinusoid of amplitude A therefore contributes
//! A²/2 to the integral, spread over the window's main lobe; its peak density
//! is about `A²/2 / enbw_hz`.

use realfft::RealFftPlanner;
use serde::{Deserialize, Serialize};

use super::{check_finite, SignalError};

/// Data window applied to each segment (periodic, "DFT-even" forms).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Window {
    /// No taper: best resolution, worst leakage.
    Rectangular,
    /// Hann (raised cosine): ENBW 1.5 bins, side lobes −31 dB decaying
    /// 18 dB/octave. The default.
    #[default]
    Hann,
    /// Five-term flat-top (the SciPy / HFT-style coefficients): ENBW ≈ 3.77
    /// bins, scalloping below 0.01 dB, so peak density × ENBW gives a
    /// sinusoid's power directly.
    FlatTop,
}

impl Window {
    /// The `len` window samples `w_n`, n = 0..len (periodic form: the window
    /// of length `len + 1` without its last sample).
    pub fn samples(&self, len: usize) -> Vec<f64> {
        let step = if len == 0 {
            0.0
        } else {
            2.0 * std::f64::consts::PI / len as f64
        };
        (0..len)
            .map(|n| {
                let x = step * n as f64;
                match self {
                    Window::Rectangular => 1.0,
                    Window::Hann => 0.5 - 0.5 * x.cos(),
                    Window::FlatTop => {
                        const A: [f64; 5] = [
                            0.215_578_95,
                            0.416_631_58,
                            0.277_263_158,
                            0.083_578_947,
                            0.006_947_368,
                        ];
                        A[0] - A[1] * x.cos() + A[2] * (2.0 * x).cos() - A[3] * (3.0 * x).cos()
                            + A[4] * (4.0 * x).cos()
                    }
                }
            })
            .collect()
    }
}

/// Options of [`welch`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WelchOptions {
    /// Samples per segment (any length ≥ 2; it need not be a power of two,
    /// but lengths with only small prime factors transform fastest). The
    /// frequency resolution is `fs / segment_len`.
    pub segment_len: usize,
    /// Overlap of successive segments as a fraction in [0, 1); 0.5 by default.
    pub overlap: f64,
    /// Window applied to every segment; Hann by default.
    pub window: Window,
}

impl Default for WelchOptions {
    fn default() -> Self {
        WelchOptions {
            segment_len: 1024,
            overlap: 0.5,
            window: Window::Hann,
        }
    }
}

impl WelchOptions {
    /// Options with a segment long enough for a resolution `fs / segment_len`
    /// of at most `target_df` Hz, Hann window and 50 % overlap.
    ///
    /// The length `ceil(fs / target_df)` is rounded up to the next number with
    /// no prime factor above 5 (fast FFT) when that still fits in
    /// `n_samples`; it is capped at `n_samples` (then the resolution is the
    /// best the record allows, coarser than asked, and there is a single
    /// segment). A non-positive or non-finite `target_df` asks for the finest
    /// resolution, i.e. one segment of `n_samples`.
    pub fn for_resolution(fs: f64, n_samples: usize, target_df: f64) -> Self {
        let wanted = fs / target_df;
        let len = if wanted.is_finite() && wanted > 0.0 && wanted < n_samples as f64 {
            let len = (wanted.ceil() as usize).max(2);
            let smooth = next_smooth(len);
            if smooth <= n_samples {
                smooth
            } else {
                len
            }
        } else {
            n_samples
        };
        WelchOptions {
            segment_len: len,
            ..WelchOptions::default()
        }
    }
}

/// Smallest integer ≥ n whose prime factors are all 2, 3 or 5.
fn next_smooth(n: usize) -> usize {
    let mut m = n.max(1);
    loop {
        let mut r = m;
        for p in [2, 3, 5] {
            while r % p == 0 {
                r /= p;
            }
        }
        if r == 1 {
            return m;
        }
        m += 1;
    }
}

/// One-sided power spectral density.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Psd {
    /// Bin frequencies `k · fs / segment_len`, k = 0..=segment_len/2.
    pub frequency_hz: Vec<f64>,
    /// One-sided density in units²/Hz.
    pub density: Vec<f64>,
    /// Bin spacing `fs / segment_len`.
    pub resolution_hz: f64,
    /// Number of averaged segments.
    pub segments: usize,
    /// Equivalent noise bandwidth of the window, `fs Σw² / (Σw)²`.
    pub enbw_hz: f64,
}

impl Psd {
    /// Integral of the density, `Σ density · Δf`: the variance of the record.
    pub fn total_power(&self) -> f64 {
        self.density.iter().sum::<f64>() * self.resolution_hz
    }

    /// Integral of the density over the bins with `lo ≤ f ≤ hi`.
    pub fn band_power(&self, lo: f64, hi: f64) -> f64 {
        self.frequency_hz
            .iter()
            .zip(&self.density)
            .filter(|(f, _)| **f >= lo && **f <= hi)
            .map(|(_, d)| d)
            .sum::<f64>()
            * self.resolution_hz
    }

    /// Frequency of the largest density value (DC excluded unless it is the
    /// only bin).
    pub fn peak_frequency(&self) -> f64 {
        let start = usize::from(self.density.len() > 1);
        let mut best = start;
        for k in start..self.density.len() {
            if self.density[k] > self.density[best] {
                best = k;
            }
        }
        self.frequency_hz.get(best).copied().unwrap_or(f64::NAN)
    }
}

/// Welch estimate of the one-sided PSD of `x` sampled at `fs` Hz.
///
/// Segments start every `round((1 − overlap) · segment_len)` samples (at
/// least 1); trailing samples that do not fill a segment are ignored. Each
/// segment's mean is removed before windowing, so a static offset does not
/// leak into the low bins.
///
/// # Errors
/// [`SignalError::BadOptions`] for `fs` not finite and positive,
/// `segment_len < 2` or `overlap` outside [0, 1);
/// [`SignalError::TooShort`] if `x` is shorter than one segment;
/// [`SignalError::NonFinite`] if a sample is NaN or infinite.
pub fn welch(x: &[f64], fs: f64, opt: &WelchOptions) -> Result<Psd, SignalError> {
    if !(fs.is_finite() && fs > 0.0) {
        return Err(SignalError::BadOptions(format!(
            "sampling rate must be positive, got {fs}"
        )));
    }
    let len = opt.segment_len;
    if len < 2 {
        return Err(SignalError::BadOptions(format!(
            "segment_len must be at least 2, got {len}"
        )));
    }
    if !(opt.overlap.is_finite() && (0.0..1.0).contains(&opt.overlap)) {
        return Err(SignalError::BadOptions(format!(
            "overlap must be in [0, 1), got {}",
            opt.overlap
        )));
    }
    if x.len() < len {
        return Err(SignalError::TooShort {
            needed: len,
            got: x.len(),
        });
    }
    check_finite(x)?;

    let step = (((1.0 - opt.overlap) * len as f64).round() as usize).max(1);
    let segments = (x.len() - len) / step + 1;
    let w = opt.window.samples(len);
    let s1: f64 = w.iter().sum();
    let s2: f64 = w.iter().map(|v| v * v).sum();

    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(len);
    let mut input = fft.make_input_vec();
    let mut spectrum = fft.make_output_vec();
    let mut scratch = fft.make_scratch_vec();
    let mut acc = vec![0.0; spectrum.len()];

    for s in 0..segments {
        let seg = &x[s * step..s * step + len];
        let m = seg.iter().sum::<f64>() / len as f64;
        for ((dst, &v), &wn) in input.iter_mut().zip(seg).zip(&w) {
            *dst = (v - m) * wn;
        }
        fft.process_with_scratch(&mut input, &mut spectrum, &mut scratch)
            .expect("buffer lengths come from the plan");
        for (a, c) in acc.iter_mut().zip(&spectrum) {
            *a += c.norm_sqr();
        }
    }

    let scale = 1.0 / (fs * s2 * segments as f64);
    let last = acc.len() - 1;
    let density = acc
        .iter()
        .enumerate()
        .map(|(k, &p)| {
            let single = k == 0 || (k == last && len % 2 == 0);
            p * scale * if single { 1.0 } else { 2.0 }
        })
        .collect();
    let resolution_hz = fs / len as f64;
    Ok(Psd {
        frequency_hz: (0..acc.len()).map(|k| k as f64 * resolution_hz).collect(),
        density,
        resolution_hz,
        segments,
        enbw_hz: fs * s2 / (s1 * s1),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Uniform samples in [−0.5, 0.5) from a 64-bit LCG (Knuth's MMIX
    /// constants, top 53 bits).
    fn lcg_noise(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s = s
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect()
    }

    fn variance(x: &[f64]) -> f64 {
        let m = x.iter().sum::<f64>() / x.len() as f64;
        x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / x.len() as f64
    }

    #[test]
    fn parseval_exact_for_rectangular_disjoint_segments() {
        let x: Vec<f64> = lcg_noise(3010, 7)
            .iter()
            .enumerate()
            .map(|(i, v)| v + 1e-3 * i as f64)
            .collect();
        let opt = WelchOptions {
            segment_len: 300,
            overlap: 0.0,
            window: Window::Rectangular,
        };
        let psd = welch(&x, 250.0, &opt).unwrap();
        assert_eq!(psd.segments, 10);
        let mean_seg_var = x[..3000].chunks(300).map(variance).sum::<f64>() / 10.0;
        assert!((psd.total_power() - mean_seg_var).abs() < 1e-12 * mean_seg_var);
        // Odd segment length: no Nyquist bin, every bin but DC doubled.
        let opt = WelchOptions {
            segment_len: 301,
            overlap: 0.0,
            window: Window::Rectangular,
        };
        let psd = welch(&x[..3010], 250.0, &opt).unwrap();
        let mean_seg_var = x[..3010].chunks(301).map(variance).sum::<f64>() / 10.0;
        assert!((psd.total_power() - mean_seg_var).abs() < 1e-12 * mean_seg_var);
    }

    #[test]
    fn parseval_noise_hann() {
        let fs = 1000.0;
        let x = lcg_noise(1 << 18, 12345);
        let var = variance(&x);
        assert!((var - 1.0 / 12.0).abs() < 0.01 / 12.0, "LCG variance {var}");
        let psd = welch(
            &x,
            fs,
            &WelchOptions {
                segment_len: 1000,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(psd.frequency_hz.len(), 501);
        assert!((psd.resolution_hz - 1.0).abs() < 1e-15);
        assert!(
            (psd.total_power() - var).abs() < 0.01 * var,
            "{} vs {var}",
            psd.total_power()
        );
        // White: the density is flat at var / (fs/2).
        let level = var / (fs / 2.0);
        let band = psd.density[50..=450].iter().sum::<f64>() / 401.0;
        assert!((band - level).abs() < 0.02 * level, "{band} vs {level}");
        assert!((psd.enbw_hz - 1.5 * psd.resolution_hz).abs() < 1e-12);
    }

    #[test]
    fn parseval_sine_and_peak_location() {
        let fs = 2000.0;
        let (a, f0) = (2.0, 123.4);
        let x: Vec<f64> = (0..100_000)
            .map(|n| a * (2.0 * PI * f0 * n as f64 / fs + 0.4).sin())
            .collect();
        for window in [Window::Hann, Window::Rectangular, Window::FlatTop] {
            let opt = WelchOptions {
                segment_len: 4000,
                overlap: 0.5,
                window,
            };
            let psd = welch(&x, fs, &opt).unwrap();
            let power = a * a / 2.0;
            assert!(
                (psd.total_power() - power).abs() < 0.01 * power,
                "{window:?}: {}",
                psd.total_power()
            );
            assert!(
                (psd.peak_frequency() - f0).abs() <= psd.resolution_hz,
                "{window:?}"
            );
            assert!(
                (psd.band_power(f0 - 5.0, f0 + 5.0) - power).abs() < 0.01 * power,
                "{window:?}"
            );
        }
        // Flat-top: peak density × ENBW is the sinusoid's power, whatever the
        // position of the line between bins.
        let opt = WelchOptions {
            segment_len: 4000,
            overlap: 0.5,
            window: Window::FlatTop,
        };
        let psd = welch(&x, fs, &opt).unwrap();
        let peak = psd.density.iter().cloned().fold(0.0, f64::max);
        assert!((psd.enbw_hz / psd.resolution_hz - 3.77).abs() < 0.01);
        assert!((peak * psd.enbw_hz - a * a / 2.0).abs() < 0.01 * a * a / 2.0);
    }

    #[test]
    fn offset_is_removed_per_segment() {
        let x = lcg_noise(20_000, 3);
        let y: Vec<f64> = x.iter().map(|v| v + 5.0).collect();
        let opt = WelchOptions {
            segment_len: 512,
            overlap: 0.5,
            window: Window::Hann,
        };
        let (px, py) = (welch(&x, 100.0, &opt).unwrap(), welch(&y, 100.0, &opt).unwrap());
        assert_eq!(px.segments, (20_000 - 512) / 256 + 1);
        for (a, b) in px.density.iter().zip(&py.density) {
            assert!((a - b).abs() < 1e-9 * (1.0 + a.abs()));
        }
        // A constant has no power at all, DC included.
        let flat = welch(&[5.0; 2048], 100.0, &opt).unwrap();
        assert!(flat.total_power() < 1e-25, "{}", flat.total_power());
    }

    #[test]
    fn errors() {
        let x = vec![0.0; 100];
        let opt = WelchOptions {
            segment_len: 128,
            ..Default::default()
        };
        assert_eq!(
            welch(&x, 1.0, &opt),
            Err(SignalError::TooShort {
                needed: 128,
                got: 100
            })
        );
        let opt = WelchOptions {
            segment_len: 64,
            overlap: 1.0,
            ..Default::default()
        };
        assert!(matches!(welch(&x, 1.0, &opt), Err(SignalError::BadOptions(_))));
        let opt = WelchOptions {
            segment_len: 1,
            ..Default::default()
        };
        assert!(matches!(welch(&x, 1.0, &opt), Err(SignalError::BadOptions(_))));
        let opt = WelchOptions {
            segment_len: 64,
            ..Default::default()
        };
        assert!(matches!(welch(&x, 0.0, &opt), Err(SignalError::BadOptions(_))));
        let mut y = x.clone();
        y[42] = f64::NAN;
        assert_eq!(welch(&y, 1.0, &opt), Err(SignalError::NonFinite { index: 42 }));
    }

    #[test]
    fn resolution_choice() {
        let opt = WelchOptions::for_resolution(1000.0, 100_000, 0.3);
        assert!(opt.segment_len >= 3334 && opt.segment_len <= 100_000);
        assert_eq!(opt.segment_len, 3375); // 3³·5³
        assert!(1000.0 / opt.segment_len as f64 <= 0.3);
        assert_eq!(opt.window, Window::Hann);
        assert_eq!(opt.overlap, 0.5);
        // Not reachable: one segment of the whole record.
        assert_eq!(WelchOptions::for_resolution(1000.0, 2000, 0.1).segment_len, 2000);
        assert_eq!(WelchOptions::for_resolution(1000.0, 2000, 0.0).segment_len, 2000);
        // Smooth rounding would overflow the record: keep the exact length.
        assert_eq!(
            WelchOptions::for_resolution(1000.0, 1010, 1000.0 / 1009.5).segment_len,
            1010
        );
        assert_eq!(next_smooth(97), 100);
        assert_eq!(next_smooth(1), 1);
    }
}
