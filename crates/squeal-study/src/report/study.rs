//! Figures of the study report that no single command draws: the propensity
//! ratio α₁/α₂ versus μ (paper Fig. 18), the convergence history of a GCHBM
//! solve (Figs. 11 and 20) and the harmonic-number study (Figs. 9–12 in numbers).

use super::plot::{Color, Figure, LineStyle, Panel, Series};

/// A dashed vertical marker from `lo` to `hi` at `x`.
fn vline(x: f64, lo: f64, hi: f64, label: &str, color: Color) -> Series {
    Series::new(vec![x, x], vec![lo, hi])
        .label(label)
        .color(color)
        .style(LineStyle::Dashed)
        .width(2)
}

/// Fig. 18: α₁/α₂ versus μ, where both indices (eq. 41) are positive, with the
/// μ where the steady state drops from two modes to one (ours and the paper's).
pub fn propensity_ratio_figure(
    mu: &[f64],
    ratio: &[f64],
    modes: (f64, f64),
    transition: Option<f64>,
    paper_transition: f64,
) -> Figure {
    let mut p = Panel::new(
        format!(
            "Propensity ratio α₁/α₂ (eq. 41) of the {:.0} Hz and {:.0} Hz modes",
            modes.0, modes.1
        ),
        "μ",
        "α₁/α₂",
    );
    let finite: Vec<f64> = ratio.iter().copied().filter(|r| r.is_finite()).collect();
    let lo = finite.iter().copied().fold(f64::INFINITY, f64::min).min(0.0);
    let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max).max(1.0);
    p.series
        .push(Series::new(mu.to_vec(), ratio.to_vec()).label("α₁/α₂").width(3));
    if let Some(t) = transition {
        p.series.push(vline(
            t,
            lo,
            hi,
            "two modes → one (GCHBM sweep)",
            Color::Palette(1),
        ));
    }
    p.series.push(vline(
        paper_transition,
        lo,
        hi,
        "the paper's transition (μ = 0.36)",
        Color::Grey(150),
    ));
    Figure::stacked(vec![p], 900, 420)
}

/// One GCHBM iteration as the figure needs it.
pub struct HistoryPoint {
    pub j1: f64,
    pub j2: f64,
    pub real_parts: Vec<f64>,
    pub frequencies_hz: Vec<f64>,
}

/// Figs. 11 and 20: residual norms, real parts and frequencies per iteration.
pub fn convergence_figure(title: &str, h: &[HistoryPoint]) -> Figure {
    let it: Vec<f64> = (0..h.len()).map(|i| i as f64).collect();
    let mut pr = Panel::new(format!("{title}: residual norms"), "iteration", "norm");
    pr.log_y = true;
    pr.series.push(
        Series::new(it.clone(), h.iter().map(|x| x.j1).collect())
            .label("J₁ (harmonic balance, relative)")
            .width(2),
    );
    pr.series.push(
        Series::new(it.clone(), h.iter().map(|x| x.j2).collect())
            .label("J₂ (max |Re φ|/ω)")
            .color(Color::Palette(1))
            .style(LineStyle::Dashed)
            .width(2),
    );
    let p = h.iter().map(|x| x.real_parts.len()).max().unwrap_or(0);
    let mut pa = Panel::new("Real parts of the tracked eigenvalues", "iteration", "Re φ [1/s]");
    pa.hline = Some(0.0);
    let mut pf = Panel::new("Fundamental frequencies", "iteration", "f [Hz]");
    for j in 0..p {
        let col = |f: &dyn Fn(&HistoryPoint) -> Option<f64>| -> Vec<f64> {
            h.iter().map(|x| f(x).unwrap_or(f64::NAN)).collect()
        };
        pa.series.push(
            Series::new(it.clone(), col(&|x| x.real_parts.get(j).copied()))
                .label(format!("mode {}", j + 1))
                .color(Color::Palette(j))
                .width(2),
        );
        pf.series.push(
            Series::new(it.clone(), col(&|x| x.frequencies_hz.get(j).copied()))
                .label(format!("f{}", j + 1))
                .color(Color::Palette(j))
                .width(2),
        );
    }
    Figure::stacked(vec![pr, pa, pf], 900, 300)
}

/// The harmonic-number study: per Nh, the worst relative error of the
/// fundamentals and of the peak displacement at the contact dofs against the
/// time integration, and the GCHBM wall time.
pub fn nh_study_figure(nh: &[f64], freq_err: &[f64], peak_err: &[f64], wall_s: &[f64]) -> Figure {
    let mut pe = Panel::new(
        "GCHBM against the time integration, by harmonic number",
        "Nh",
        "relative error",
    );
    pe.log_y = true;
    pe.series.push(
        Series::new(nh.to_vec(), freq_err.to_vec())
            .label("fundamentals")
            .style(LineStyle::Markers)
            .width(4),
    );
    pe.series.push(
        Series::new(nh.to_vec(), peak_err.to_vec())
            .label("peak displacement, contact dofs")
            .color(Color::Palette(1))
            .style(LineStyle::Markers)
            .width(4),
    );
    let mut pt = Panel::new("GCHBM wall time", "Nh", "s");
    pt.series.push(
        Series::new(nh.to_vec(), wall_s.to_vec())
            .style(LineStyle::Markers)
            .width(4),
    );
    Figure::stacked(vec![pe, pt], 900, 320)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_have_the_expected_series() {
        let f = propensity_ratio_figure(&[0.3, 0.4], &[1.0, 2.0], (900.0, 1300.0), Some(0.35), 0.36);
        assert_eq!(f.panels[0].series.len(), 3);
        let f = propensity_ratio_figure(&[0.3], &[f64::NAN], (900.0, 1300.0), None, 0.36);
        assert_eq!(f.panels[0].series.len(), 2);
        let h = vec![
            HistoryPoint {
                j1: 1.0,
                j2: 0.1,
                real_parts: vec![1.0, 2.0],
                frequencies_hz: vec![900.0, 1300.0],
            },
            HistoryPoint {
                j1: 1e-9,
                j2: 1e-10,
                real_parts: vec![0.0],
                frequencies_hz: vec![901.0],
            },
        ];
        let f = convergence_figure("case 1", &h);
        assert_eq!(f.panels.len(), 3);
        assert_eq!(f.panels[1].series.len(), 2);
        assert!(f.panels[1].series[1].y[1].is_nan());
    }
}
