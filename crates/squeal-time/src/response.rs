//! The steady-state response summary shared by the time integration and the
//! harmonic balance: spectral lines with their amplitude at every dof, the
//! detected fundamental frequencies, and mean, RMS and peak values of
//! displacement and velocity per dof, all from uniformly sampled signals.
//!
//! Conventions: `rms` and `peak` measure the vibration about the mean (the
//! static part is reported separately as `mean`): rms = √(mean (u − ū)²),
//! peak = max |u − ū|.

use faer::linalg::solvers::SolveLstsq;
use faer::Mat;
use serde::{Deserialize, Serialize};

use crate::signal::{spectral_lines, Line};

/// One spectral line, with its amplitude at every dof.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct LineSummary {
    pub frequency_hz: f64,
    /// Amplitude A of A·cos(2πft + φ) per dof.
    pub amplitude: Vec<f64>,
}

/// The summary of a stationary response.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ResponseSummary {
    /// Fundamental frequencies, strongest first: lines that are not integer
    /// combinations of stronger ones.
    pub frequencies_hz: Vec<f64>,
    /// Lines of the strongest dofs, strongest first by their amplitude
    /// relative to the strongest line of the dof where each was found.
    pub lines: Vec<LineSummary>,
    /// The dof of largest displacement RMS (the comparison's reference).
    pub reference_dof: usize,
    pub mean: Vec<f64>,
    pub rms: Vec<f64>,
    pub peak: Vec<f64>,
    pub rms_velocity: Vec<f64>,
    pub peak_velocity: Vec<f64>,
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len().max(1) as f64
}

fn rms_peak(x: &[f64]) -> (f64, f64, f64) {
    let m = mean(x);
    let (mut s, mut p) = (0.0f64, 0.0f64);
    for &v in x {
        s += (v - m) * (v - m);
        p = p.max((v - m).abs());
    }
    (m, (s / x.len().max(1) as f64).sqrt(), p)
}

/// Fundamentals among `lines` (strongest first): a line within `tol` Hz of an
/// integer combination Σ kⱼ fⱼ (|kⱼ| ≤ 6) of the fundamentals found so far is a
/// harmonic or combination tone; otherwise, if at least 2 % of the strongest
/// line, it is a new fundamental (at most 3).
pub fn fundamentals(lines: &[Line], tol: f64) -> Vec<f64> {
    let mut fund: Vec<f64> = Vec::new();
    for l in lines {
        if l.frequency_hz <= tol {
            continue;
        }
        let explained = match fund.len() {
            0 => false,
            p => {
                let mut k = vec![-6i32; p];
                let mut found = false;
                'search: loop {
                    let f: f64 = k.iter().zip(&fund).map(|(&a, &b)| a as f64 * b).sum();
                    if k.iter().any(|&x| x != 0) && (f.abs() - l.frequency_hz).abs() <= tol {
                        found = true;
                        break;
                    }
                    for d in 0..p {
                        k[d] += 1;
                        if k[d] <= 6 {
                            continue 'search;
                        }
                        k[d] = -6;
                    }
                    break;
                }
                found
            }
        };
        if !explained && fund.len() < 3 && l.amplitude >= 0.02 * lines[0].amplitude {
            fund.push(l.frequency_hz);
        }
    }
    fund
}

/// Least-squares amplitudes of the given frequencies in every signal: one fit
/// of [1, cos, sin…] per dof (all dofs share the factorization).
fn amplitudes(signals: &[Vec<f64>], fs: f64, freqs: &[f64]) -> Vec<Vec<f64>> {
    let n = signals.first().map_or(0, Vec::len);
    let m = 1 + 2 * freqs.len();
    let basis = Mat::from_fn(n, m, |i, j| {
        let t = i as f64 / fs;
        if j == 0 {
            1.0
        } else {
            let w = 2.0 * std::f64::consts::PI * freqs[(j - 1) / 2] * t;
            if j % 2 == 1 {
                w.cos()
            } else {
                w.sin()
            }
        }
    });
    let rhs = Mat::from_fn(n, signals.len(), |i, d| signals[d][i]);
    let coef = basis.qr().solve_lstsq(&rhs);
    (0..freqs.len())
        .map(|l| {
            (0..signals.len())
                .map(|d| coef[(1 + 2 * l, d)].hypot(coef[(2 + 2 * l, d)]))
                .collect()
        })
        .collect()
}

/// Lines of the strongest dofs merged into one list, strongest first by their
/// amplitude relative to the strongest line of the dof they were found on. A
/// response with two fundamentals on different parts of the structure (two
/// pads, each vibrating at its own frequency) shows each one where it is
/// strong: on one reference dof the other fundamental can be far below the
/// 2 % that makes a line a fundamental. Dofs with at least 5 % of the largest
/// RMS take part, at most [`LINE_DOFS`] of them.
fn merged_lines(u: &[Vec<f64>], stats: &[(f64, f64, f64)], fs: f64, max_lines: usize, df: f64) -> Vec<Line> {
    let rms_max = stats.iter().map(|s| s.1).fold(0.0, f64::max);
    let mut dofs: Vec<usize> = (0..u.len()).filter(|&d| stats[d].1 >= 0.05 * rms_max).collect();
    dofs.sort_by(|&a, &b| stats[b].1.total_cmp(&stats[a].1));
    dofs.truncate(LINE_DOFS);
    let mut merged: Vec<Line> = Vec::new();
    for d in dofs {
        let found = spectral_lines(&u[d], fs, max_lines, 1e-4);
        let top = found.first().map_or(0.0, |l| l.amplitude);
        if top <= 0.0 {
            continue;
        }
        for l in found {
            let rel = l.amplitude / top;
            match merged
                .iter_mut()
                .find(|m| (m.frequency_hz - l.frequency_hz).abs() <= 2.0 * df)
            {
                Some(m) => m.amplitude = m.amplitude.max(rel),
                None => merged.push(Line { amplitude: rel, ..l }),
            }
        }
    }
    merged.sort_by(|a, b| b.amplitude.total_cmp(&a.amplitude));
    merged.truncate(max_lines);
    merged
}

/// At most this many dofs are searched for lines.
const LINE_DOFS: usize = 8;

/// Summarizes sampled displacements `u[dof][sample]` and velocities at rate `fs`.
pub fn summarize(u: &[Vec<f64>], v: &[Vec<f64>], fs: f64, max_lines: usize) -> ResponseSummary {
    let stats: Vec<(f64, f64, f64)> = u.iter().map(|x| rms_peak(x)).collect();
    let vstats: Vec<(f64, f64, f64)> = v.iter().map(|x| rms_peak(x)).collect();
    let reference_dof = stats
        .iter()
        .enumerate()
        .fold((0, -1.0), |acc, (i, s)| if s.1 > acc.1 { (i, s.1) } else { acc })
        .0;
    let n = u.first().map_or(0, Vec::len);
    let (lines, frequencies_hz) = if n >= 64 && stats[reference_dof].1 > 0.0 {
        let df = fs / n as f64;
        let found = merged_lines(u, &stats, fs, max_lines, df);
        let fund = fundamentals(&found, 0.5 * df);
        let freqs: Vec<f64> = found.iter().map(|l| l.frequency_hz).collect();
        let amps = amplitudes(u, fs, &freqs);
        let lines = freqs
            .iter()
            .zip(amps)
            .map(|(&f, a)| LineSummary {
                frequency_hz: f,
                amplitude: a,
            })
            .collect();
        (lines, fund)
    } else {
        (Vec::new(), Vec::new())
    };
    ResponseSummary {
        frequencies_hz,
        lines,
        reference_dof,
        mean: stats.iter().map(|s| s.0).collect(),
        rms: stats.iter().map(|s| s.1).collect(),
        peak: stats.iter().map(|s| s.2).collect(),
        rms_velocity: vstats.iter().map(|s| s.1).collect(),
        peak_velocity: vstats.iter().map(|s| s.2).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fundamentals_skip_harmonics_and_combinations() {
        let l = |f: f64, a: f64| Line {
            frequency_hz: f,
            amplitude: a,
            phase: 0.0,
        };
        let lines = [
            l(60.2, 1.0),
            l(93.7, 0.8),
            l(120.4, 0.3),
            l(33.5, 0.1),
            l(153.9, 0.05),
            l(211.0, 0.01),
        ];
        // 211 Hz is no combination but below 2 % of the strongest line.
        assert_eq!(fundamentals(&lines, 0.05), vec![60.2, 93.7]);
        let lines = [
            l(60.2, 1.0),
            l(93.7, 0.8),
            l(120.4, 0.3),
            l(211.0, 0.05),
            l(271.2, 0.03),
        ];
        assert_eq!(fundamentals(&lines, 0.05), vec![60.2, 93.7, 211.0]);
    }

    /// A second fundamental present only on a dof other than the reference
    /// (a second pad vibrating at its own frequency) is found.
    #[test]
    fn fundamentals_are_found_on_every_strong_dof() {
        let fs = 2000.0;
        let (f1, f2) = (56.7, 89.68);
        let t: Vec<f64> = (0..20000).map(|i| i as f64 / fs).collect();
        let w = 2.0 * std::f64::consts::PI;
        let u0: Vec<f64> = t
            .iter()
            .map(|&t| (w * f1 * t).cos() + 1e-4 * (w * f2 * t).cos())
            .collect();
        let u1: Vec<f64> = t
            .iter()
            .map(|&t| 1e-3 * (w * f1 * t).cos() + 0.6 * (w * f2 * t).sin())
            .collect();
        let v: Vec<Vec<f64>> = vec![vec![0.0; t.len()]; 2];
        let s = summarize(&[u0, u1], &v, fs, 8);
        assert_eq!(s.reference_dof, 0);
        assert_eq!(s.frequencies_hz.len(), 2, "{:?}", s.frequencies_hz);
        assert!((s.frequencies_hz[1] - f2).abs() < 1e-6 * f2);
    }

    #[test]
    fn summary_of_a_two_tone_signal() {
        let fs = 2000.0;
        let (f1, f2) = (60.3, 93.71);
        let t: Vec<f64> = (0..20000).map(|i| i as f64 / fs).collect();
        let w = 2.0 * std::f64::consts::PI;
        let u0: Vec<f64> = t
            .iter()
            .map(|&t| 1.0 + 0.5 * (w * f1 * t).cos() + 0.2 * (w * f2 * t + 1.0).sin())
            .collect();
        let u1: Vec<f64> = t
            .iter()
            .map(|&t| -0.1 * (w * f1 * t).sin() + 0.05 * (2.0 * w * f1 * t).cos())
            .collect();
        let v: Vec<Vec<f64>> = vec![vec![0.0; t.len()]; 2];
        let s = summarize(&[u0, u1], &v, fs, 8);
        assert_eq!(s.reference_dof, 0);
        assert_eq!(s.frequencies_hz.len(), 2, "{:?}", s.frequencies_hz);
        assert!((s.frequencies_hz[0] - f1).abs() < 1e-6 * f1 && (s.frequencies_hz[1] - f2).abs() < 1e-6 * f2);
        assert!((s.mean[0] - 1.0).abs() < 1e-3);
        assert!((s.lines[0].amplitude[0] - 0.5).abs() < 1e-6 && (s.lines[0].amplitude[1] - 0.1).abs() < 1e-6);
        let line = |f: f64| {
            s.lines
                .iter()
                .find(|l| (l.frequency_hz - f).abs() < 1e-3)
                .unwrap()
        };
        assert!((line(f2).amplitude[0] - 0.2).abs() < 1e-6);
        // 2·f1 is strong only on dof 1 (half its strongest line) and listed.
        assert!((line(2.0 * f1).amplitude[1] - 0.05).abs() < 1e-6);
        let rms0 = (0.5f64.powi(2) / 2.0 + 0.2f64.powi(2) / 2.0).sqrt();
        assert!((s.rms[0] - rms0).abs() < 1e-3 * rms0);
    }
}
