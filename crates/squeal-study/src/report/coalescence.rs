//! Mode-coalescence diagram (the paper's Fig. 2): (a) frequencies and (b) real
//! parts of the tracked eigenvalues versus the friction coefficient μ.
//!
//! Each branch is drawn solid where its real part is ≤ 0 (stable) and dashed,
//! thicker, where it is > 0 (unstable, i.e. the mode squeals). The switch
//! between the two is placed at the linearly interpolated zero crossing of the
//! real part, so the curve stays continuous. Branches that never become
//! unstable are drawn in grey tones; every branch that does gets its own
//! palette colour, the same in both panels. Hopf points (onset of flutter) are
//! marked and listed in the legend of panel (a), and sit on the y = 0 line of
//! panel (b).

use std::path::{Path, PathBuf};

use anyhow::Result;

use super::plot::{self, Color, Figure, LineStyle, Panel, Series};

/// One tracked mode: frequency and real part of its eigenvalue at every μ.
#[derive(Clone, Debug)]
pub struct Branch {
    /// Mode number shown in the legend.
    pub mode: usize,
    /// Damped natural frequency `Im(λ) / 2π` in Hz, aligned with `mu`.
    pub frequency_hz: Vec<f64>,
    /// Real part `Re(λ)` in 1/s, aligned with `mu`; > 0 means unstable.
    pub real_part: Vec<f64>,
}

/// A Hopf bifurcation point: where a real part crosses zero.
#[derive(Clone, Copy, Debug)]
pub struct HopfMark {
    /// Friction coefficient at the crossing.
    pub mu: f64,
    /// Frequency of the mode at the crossing in Hz.
    pub frequency_hz: f64,
}

/// Grey levels cycled through by the stable branches.
const GREYS: [u8; 3] = [110, 150, 80];

/// Line widths (pixels) of the stable and unstable parts of a branch.
const STABLE_WIDTH: u32 = 2;
const UNSTABLE_WIDTH: u32 = 4;

/// Figure size: width and height of each of the two panels.
const WIDTH: u32 = 1100;
const PANEL_HEIGHT: u32 = 560;

/// A point of a branch: (μ, frequency, real part).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Pt {
    mu: f64,
    f: f64,
    re: f64,
}

/// Splits a branch into maximal pieces of constant stability. Non-finite data
/// break a piece; where the stability changes between two samples the real
/// part's zero crossing is interpolated and ends one piece and starts the next.
/// Returns `(unstable, points)` per piece.
fn pieces(mu: &[f64], b: &Branch) -> Vec<(bool, Vec<Pt>)> {
    let mut out: Vec<(bool, Vec<Pt>)> = Vec::new();
    let mut cur: Option<(bool, Vec<Pt>)> = None;
    for ((&mu, &f), &re) in mu.iter().zip(&b.frequency_hz).zip(&b.real_part) {
        if !(mu.is_finite() && f.is_finite() && re.is_finite()) {
            out.extend(cur.take());
            continue;
        }
        let p = Pt { mu, f, re };
        let unstable = re > 0.0;
        cur = Some(match cur.take() {
            None => (unstable, vec![p]),
            Some((u, mut pts)) if u == unstable => {
                pts.push(p);
                (u, pts)
            }
            Some((u, mut pts)) => {
                // `pts` is never empty and the signs differ, so `p.re != q.re`.
                let q = pts[pts.len() - 1];
                let t = (-q.re / (p.re - q.re)).clamp(0.0, 1.0);
                let c = Pt {
                    mu: q.mu + t * (p.mu - q.mu),
                    f: q.f + t * (p.f - q.f),
                    re: 0.0,
                };
                pts.push(c);
                out.push((u, pts));
                (unstable, vec![c, p])
            }
        });
    }
    out.extend(cur);
    out
}

/// Concatenates the pieces of one stability kind into x/y vectors, separated by
/// NaN so that the plot layer draws them as separate segments.
fn join(pieces: &[(bool, Vec<Pt>)], unstable: bool, y: fn(&Pt) -> f64) -> (Vec<f64>, Vec<f64>) {
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for (_, pts) in pieces.iter().filter(|(u, _)| *u == unstable) {
        if !xs.is_empty() {
            xs.push(f64::NAN);
            ys.push(f64::NAN);
        }
        xs.extend(pts.iter().map(|p| p.mu));
        ys.extend(pts.iter().map(y));
    }
    (xs, ys)
}

/// Legend text of a Hopf point, e.g. `Hopf μ=0.260, 1514 Hz`.
pub fn hopf_label(h: &HopfMark) -> String {
    format!("Hopf μ={:.3}, {:.0} Hz", h.mu, h.frequency_hz)
}

/// Builds the two-panel coalescence figure without writing it.
pub fn coalescence_plot(mu: &[f64], branches: &[Branch], hopf: &[HopfMark]) -> Figure {
    let mut freq = Panel::new(
        "(a) Frequencies of the tracked modes",
        "friction coefficient μ [-]",
        "frequency [Hz]",
    );
    let mut real = Panel::new(
        "(b) Real parts of the eigenvalues (> 0: unstable)",
        "friction coefficient μ [-]",
        "real part [1/s]",
    );
    real.hline = Some(0.0);

    let split: Vec<_> = branches.iter().map(|b| pieces(mu, b)).collect();
    let is_unstable = |p: &[(bool, Vec<Pt>)]| p.iter().any(|(u, _)| *u);
    // Series of panel (a) and (b); index 0 = frequency, 1 = real part. Only
    // panel (a) carries legend labels: colours are the same in both panels.
    let value: [fn(&Pt) -> f64; 2] = [|p| p.f, |p| p.re];
    let mut series: [Vec<Series>; 2] = Default::default();

    // Stable branches first (underneath), each in a grey tone; one shared
    // legend entry.
    for (k, p) in split.iter().filter(|p| !is_unstable(p)).enumerate() {
        let color = Color::Grey(GREYS[k % GREYS.len()]);
        for (panel, y) in series.iter_mut().zip(value) {
            let (x, y) = join(p, false, y);
            panel.push(Series::new(x, y).color(color).width(STABLE_WIDTH));
        }
        if k == 0 {
            series[0][0].label = Some("stable modes".to_string());
        }
    }

    // Unstable branches on top, each in its own palette colour: thin solid
    // where stable, thick dashed where unstable.
    let unstable = branches.iter().zip(&split).filter(|(_, p)| is_unstable(p));
    for (k, (b, p)) in unstable.enumerate() {
        let color = Color::Palette(k);
        for (i, (panel, y)) in series.iter_mut().zip(value).enumerate() {
            let (x, ys) = join(p, false, y);
            panel.push(Series::new(x, ys).color(color).width(STABLE_WIDTH));
            let (x, yu) = join(p, true, y);
            let mut s = Series::new(x, yu)
                .color(color)
                .style(LineStyle::Dashed)
                .width(UNSTABLE_WIDTH);
            if i == 0 {
                s = s.label(format!("mode {} (dashed: unstable)", b.mode));
            }
            panel.push(s);
        }
    }

    // Hopf points on top of everything: at their frequency in (a), on the
    // zero line in (b). Non-finite marks are skipped.
    let finite = |h: &&HopfMark| h.mu.is_finite() && h.frequency_hz.is_finite();
    for h in hopf.iter().filter(finite) {
        let marker = |y| {
            Series::new(vec![h.mu], vec![y])
                .color(Color::Grey(0))
                .style(LineStyle::Markers)
                .width(5)
        };
        series[0].push(marker(h.frequency_hz).label(hopf_label(h)));
        series[1].push(marker(0.0));
    }

    let [fs, rs] = series;
    freq.series = fs;
    real.series = rs;
    Figure::stacked(vec![freq, real], WIDTH, PANEL_HEIGHT)
}

/// Writes the coalescence diagram to `<stem>.png` and `<stem>.svg`; returns
/// both paths. `branches[k].frequency_hz[i]` and `.real_part[i]` belong to
/// `mu[i]`; NaN entries (mode lost by the tracker) leave gaps.
pub fn coalescence_figure(
    stem: &Path,
    mu: &[f64],
    branches: &[Branch],
    hopf: &[HopfMark],
) -> Result<[PathBuf; 2]> {
    plot::save(&coalescence_plot(mu, branches, hopf), stem)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two modes that coalesce at μ = 0.26 (one goes unstable), plus two
    /// stable bystanders.
    fn synthetic() -> (Vec<f64>, Vec<Branch>, Vec<HopfMark>) {
        let mu: Vec<f64> = (0..=60).map(|i| f64::from(i) * 0.01).collect();
        let mc = 0.26;
        let (mut f1, mut f2, mut r1, mut r2) = (vec![], vec![], vec![], vec![]);
        for &m in &mu {
            let gap = 106.0 * ((mc - m).max(0.0) / mc).sqrt();
            let grow = 900.0 * (m - mc).max(0.0).sqrt();
            f1.push(1514.0 - gap);
            f2.push(1514.0 + gap);
            r1.push(-15.0 + grow);
            r2.push(-15.0 - grow);
        }
        let flat = |f0: f64, re: f64| Branch {
            mode: 0,
            frequency_hz: mu.iter().map(|m| f0 + 40.0 * m).collect(),
            real_part: vec![re; mu.len()],
        };
        let branches = vec![
            Branch {
                mode: 1,
                ..flat(900.0, -30.0)
            },
            Branch {
                mode: 2,
                frequency_hz: f1,
                real_part: r1,
            },
            Branch {
                mode: 3,
                frequency_hz: f2,
                real_part: r2,
            },
            Branch {
                mode: 4,
                ..flat(2100.0, -50.0)
            },
        ];
        let hopf = vec![HopfMark {
            mu: 0.2603,
            frequency_hz: 1514.0,
        }];
        (mu, branches, hopf)
    }

    #[test]
    fn writes_both_files_without_leftovers() {
        let (mu, branches, hopf) = synthetic();
        let dir = tempfile::tempdir().unwrap();
        let paths = coalescence_figure(&dir.path().join("fig2"), &mu, &branches, &hopf).unwrap();
        let png = std::fs::read(&paths[0]).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let svg = std::fs::read_to_string(&paths[1]).unwrap();
        assert!(svg.contains("<svg"));
        assert!(svg.contains("Hopf μ=0.260, 1514 Hz"));
        let n = std::fs::read_dir(dir.path()).unwrap().count();
        assert_eq!(n, 2, "temporary files left behind");
    }

    #[test]
    fn nan_and_ragged_data_do_not_panic() {
        let (mu, mut branches, hopf) = synthetic();
        branches[1].frequency_hz[10] = f64::NAN;
        branches[1].real_part[40] = f64::NAN;
        branches[2].real_part.truncate(5); // shorter than mu
        branches.push(Branch {
            mode: 9,
            frequency_hz: vec![f64::NAN; mu.len()],
            real_part: vec![],
        });
        let hopf = [
            hopf[0],
            HopfMark {
                mu: f64::NAN,
                frequency_hz: f64::INFINITY,
            },
        ];
        let dir = tempfile::tempdir().unwrap();
        let fig = coalescence_plot(&mu, &branches, &hopf);
        let markers = fig.panels[0]
            .series
            .iter()
            .filter(|s| s.style == LineStyle::Markers);
        assert_eq!(markers.count(), 1, "non-finite Hopf mark must be skipped");
        coalescence_figure(&dir.path().join("nan"), &mu, &branches, &hopf).unwrap();
        coalescence_figure(&dir.path().join("empty"), &[], &[], &[]).unwrap();
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 4);
    }

    #[test]
    fn pieces_switch_at_interpolated_zero_crossing() {
        let mu = [0.0, 1.0, 2.0, 3.0];
        let b = Branch {
            mode: 1,
            frequency_hz: vec![10.0, 20.0, 30.0, 40.0],
            real_part: vec![-1.0, 1.0, 3.0, -1.0],
        };
        let p = pieces(&mu, &b);
        let kinds: Vec<bool> = p.iter().map(|(u, _)| *u).collect();
        assert_eq!(kinds, vec![false, true, false]);
        // First crossing halfway between μ = 0 and 1, second at μ = 2.75.
        let c1 = p[0].1.last().unwrap();
        assert!((c1.mu - 0.5).abs() < 1e-12 && (c1.f - 15.0).abs() < 1e-12 && c1.re == 0.0);
        assert_eq!(p[1].1.first(), Some(c1));
        let c2 = p[1].1.last().unwrap();
        assert!((c2.mu - 2.75).abs() < 1e-12);
        assert_eq!(p[2].1.len(), 2);
    }

    #[test]
    fn colours_and_styles_follow_stability() {
        let (mu, branches, hopf) = synthetic();
        let fig = coalescence_plot(&mu, &branches, &hopf);
        assert_eq!(fig.panels.len(), 2);
        for panel in &fig.panels {
            for s in &panel.series {
                match s.style {
                    // Unstable parts: dashed, thick, palette colour.
                    LineStyle::Dashed => {
                        assert!(matches!(s.color, Color::Palette(_)));
                        assert_eq!(s.width, UNSTABLE_WIDTH);
                    }
                    LineStyle::Solid => assert_eq!(s.width, STABLE_WIDTH),
                    LineStyle::Markers => {}
                }
            }
        }
        // Exactly one branch (mode 2) is unstable; mode 3 is its stable partner.
        let dashed: Vec<_> = fig.panels[0]
            .series
            .iter()
            .filter(|s| s.style == LineStyle::Dashed)
            .collect();
        assert_eq!(dashed.len(), 1);
        assert_eq!(dashed[0].label.as_deref(), Some("mode 2 (dashed: unstable)"));
        assert!(fig.panels[1].hline == Some(0.0));
        let legend: Vec<_> = fig.panels[0]
            .series
            .iter()
            .filter_map(|s| s.label.clone())
            .collect();
        assert!(legend.contains(&"Hopf μ=0.260, 1514 Hz".to_string()));
    }
}
