//! Figures of one steady state: the limit cycles at the contacts (paper
//! Fig. 17: pad normal against tangential displacement) and the Floquet
//! multipliers on the unit circle.

use std::path::{Path, PathBuf};

use anyhow::Result;

use super::plot::{save, Color, Figure, LineStyle, Panel, Series};
use squeal_core::harmonics::Coefficients;
use squeal_core::harmonics::{sample_grid, synthesize};
use squeal_hb::floquet::Floquet;

/// Pad tangential (x) against normal (y) displacement of each (x, y) dof
/// pair, about the mean, over `periods` periods of the slowest fundamental (a
/// quasi-periodic response fills a band; a periodic one is a closed curve).
pub fn limit_cycle_figure(
    c: &Coefficients,
    freqs_hz: &[f64],
    pairs: &[(usize, usize, String)],
    periods: f64,
    stem: &Path,
) -> Result<[PathBuf; 2]> {
    let omega: Vec<f64> = freqs_hz.iter().map(|f| 2.0 * std::f64::consts::PI * f).collect();
    let (t, _) = sample_grid(&omega, periods, 64);
    let mut panel = Panel::new(
        "Limit cycles at the contacts (about the static position)",
        "tangential displacement [µm]",
        "normal displacement [µm]",
    );
    for (i, (x, y, label)) in pairs.iter().enumerate() {
        let signal = |d: usize| {
            let (cc, ss) = c.dof(d);
            let mut u = synthesize(&c.k, &cc, &ss, &omega, &t);
            let mean = cc[0];
            for v in u.iter_mut() {
                *v = (*v - mean) * 1e6;
            }
            u
        };
        panel.series.push(
            Series::new(signal(*x), signal(*y))
                .label(label.clone())
                .color(Color::Palette(i))
                .width(1),
        );
    }
    save(&Figure::stacked(vec![panel], 700, 600), stem)
}

/// The Floquet multipliers ρ = e^{sT} of a periodic solution with
/// fundamental `omega` [rad/s] and the unit circle.
pub fn multiplier_figure(f: &Floquet, omega: f64, stem: &Path) -> Result<[PathBuf; 2]> {
    let period = 2.0 * std::f64::consts::PI / omega;
    let mut panel = Panel::new(
        format!(
            "Floquet multipliers ({}: largest non-trivial exponent {:.3e} 1/s)",
            if f.stable { "stable" } else { "unstable" },
            f.max_real
        ),
        "Re ρ",
        "Im ρ",
    );
    let circle: (Vec<f64>, Vec<f64>) = (0..=360)
        .map(|i| {
            let a = (i as f64).to_radians();
            (a.cos(), a.sin())
        })
        .unzip();
    panel.series.push(
        Series::new(circle.0, circle.1)
            .label("unit circle")
            .color(Color::Grey(150))
            .width(1),
    );
    let rho = |e: &[f64; 2]| {
        let r = (e[0] * period).exp();
        (r * (e[1] * period).cos(), r * (e[1] * period).sin())
    };
    let (x, y): (Vec<f64>, Vec<f64>) = f
        .exponents
        .iter()
        .enumerate()
        .filter(|(i, _)| !f.trivial.contains(i))
        .map(|(_, e)| rho(e))
        .unzip();
    panel.series.push(
        Series::new(x, y)
            .label("multipliers")
            .style(LineStyle::Markers)
            .width(3),
    );
    let (tx, ty): (Vec<f64>, Vec<f64>) = f.trivial.iter().map(|&i| rho(&f.exponents[i])).unzip();
    panel.series.push(
        Series::new(tx, ty)
            .label("trivial (phase)")
            .color(Color::Palette(1))
            .style(LineStyle::Markers)
            .width(3),
    );
    save(&Figure::stacked(vec![panel], 620, 600), stem)
}
