//! The GCHBM-versus-time-integration comparison of paper §5.2: per-dof relative
//! errors on peak and RMS displacement and velocity, fundamental frequencies,
//! line amplitudes, and the CPU-time ratio.

use serde::{Deserialize, Serialize};

use squeal_core::harmonics::Coefficients;
use squeal_core::harmonics::{sample_grid, synthesize_many};
use squeal_time::response::{summarize, ResponseSummary};

/// Sampled response of a harmonic-balance solution: (u\[dof\]\[sample\],
/// v\[dof\]\[sample\], fs), over `periods` periods of the slowest fundamental.
pub fn hb_signals(c: &Coefficients, freqs_hz: &[f64], periods: f64) -> (Vec<Vec<f64>>, Vec<Vec<f64>>, f64) {
    let omega: Vec<f64> = freqs_hz.iter().map(|f| 2.0 * std::f64::consts::PI * f).collect();
    let hmax =
        c.k.iter()
            .map(|k| k.iter().map(|x| x.unsigned_abs() as usize).sum::<usize>())
            .max()
            .unwrap_or(1)
            .max(1);
    let (t, fs) = sample_grid(&omega, periods, 10 * hmax + 8);
    let (cos, sin): (Vec<_>, Vec<_>) = (0..c.dofs()).map(|d| c.dof(d)).unzip();
    let (u, v) = synthesize_many(&c.k, &cos, &sin, &omega, &t);
    (u, v, fs)
}

/// Relative error |a − b| / |b| (b the reference), 0 when both vanish.
fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / b.abs()
    }
}

/// Relative errors of one dof (harmonic balance against time integration).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct DofErrors {
    pub dof: usize,
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub peak: f64,
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub rms: f64,
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub peak_velocity: f64,
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub rms_velocity: f64,
}

/// A fundamental frequency of each method.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FrequencyPair {
    pub gchbm_hz: f64,
    pub time_hz: f64,
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub rel_error: f64,
}

/// A spectral line of the time response and its harmonic-balance counterpart
/// on the time response's reference dof.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LinePair {
    pub time_hz: f64,
    pub gchbm_hz: Option<f64>,
    pub time_amplitude: f64,
    pub gchbm_amplitude: Option<f64>,
    pub rel_error: Option<f64>,
}

/// The comparison.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Comparison {
    pub frequencies: Vec<FrequencyPair>,
    pub dofs: Vec<DofErrors>,
    /// The largest error of each kind over `dofs`.
    pub max: DofErrors,
    pub lines: Vec<LinePair>,
    /// Time-integration CPU time over GCHBM CPU time.
    pub cpu_ratio: Option<f64>,
}

/// Compares a harmonic-balance response summary (`hb`, with its fundamentals)
/// against a time-integration one over the dofs `dofs`.
pub fn compare(
    hb: &ResponseSummary,
    hb_freqs: &[f64],
    time: &ResponseSummary,
    dofs: &[usize],
    cpu: Option<(f64, f64)>,
) -> Comparison {
    let frequencies = hb_freqs
        .iter()
        .map(|&f| {
            // Nearest line of the time response (its fundamentals, else any line).
            let cands = time
                .frequencies_hz
                .iter()
                .copied()
                .chain(time.lines.iter().map(|l| l.frequency_hz));
            let t = cands
                .min_by(|a, b| (a - f).abs().total_cmp(&(b - f).abs()))
                .unwrap_or(f64::NAN);
            FrequencyPair {
                gchbm_hz: f,
                time_hz: t,
                rel_error: rel(f, t),
            }
        })
        .collect();
    let errs: Vec<DofErrors> = dofs
        .iter()
        .map(|&d| DofErrors {
            dof: d,
            peak: rel(hb.peak[d], time.peak[d]),
            rms: rel(hb.rms[d], time.rms[d]),
            peak_velocity: rel(hb.peak_velocity[d], time.peak_velocity[d]),
            rms_velocity: rel(hb.rms_velocity[d], time.rms_velocity[d]),
        })
        .collect();
    let mx = |f: fn(&DofErrors) -> f64| errs.iter().map(f).fold(0.0, f64::max);
    let max = DofErrors {
        dof: usize::MAX,
        peak: mx(|e| e.peak),
        rms: mx(|e| e.rms),
        peak_velocity: mx(|e| e.peak_velocity),
        rms_velocity: mx(|e| e.rms_velocity),
    };
    let r = time.reference_dof;
    let lines = time
        .lines
        .iter()
        .take(8)
        .map(|l| {
            let m = hb
                .lines
                .iter()
                .filter(|h| (h.frequency_hz - l.frequency_hz).abs() <= 0.01 * l.frequency_hz)
                .min_by(|a, b| {
                    (a.frequency_hz - l.frequency_hz)
                        .abs()
                        .total_cmp(&(b.frequency_hz - l.frequency_hz).abs())
                });
            LinePair {
                time_hz: l.frequency_hz,
                gchbm_hz: m.map(|h| h.frequency_hz),
                time_amplitude: l.amplitude[r],
                gchbm_amplitude: m.map(|h| h.amplitude[r]),
                rel_error: m.map(|h| rel(h.amplitude[r], l.amplitude[r])),
            }
        })
        .collect();
    Comparison {
        frequencies,
        dofs: errs,
        max,
        lines,
        cpu_ratio: cpu.map(|(hb_t, time_t)| time_t / hb_t),
    }
}

/// The summary of a harmonic-balance solution's response.
pub fn hb_summary(c: &Coefficients, freqs_hz: &[f64]) -> ResponseSummary {
    let (u, v, fs) = hb_signals(c, freqs_hz, 200.0);
    summarize(&u, &v, fs, 12)
}
