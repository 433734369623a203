//! The map's figure: peak contact displacement, number of fundamentals and
//! dominant frequency over μ × the second parameter, one marker per point.

use std::path::Path;

use crate::report::plot::{save, Color, Figure, LineStyle, Panel, Series};
use crate::results::{MapFile, MapPointFile, PointStatus};

/// Classes a continuous quantity is split into.
const BINS: usize = 5;

/// Marker size (radius − 1, in pixels).
const MARKER: u32 = 6;

/// `map.png` and `map.svg`: three panels over (μ, value).
pub fn map_figure(stem: &Path, map: &MapFile) -> anyhow::Result<()> {
    let y_label = map.parameter.as_str();
    let mut peak = Panel::new(
        "Peak contact displacement (normal gap, about its mean) [m]",
        "μ",
        y_label,
    );
    binned(
        &mut peak,
        map,
        |p| Some(p.peak_contact_m).filter(|v| *v > 0.0),
        true,
    );
    let mut count = Panel::new("Number of fundamentals p", "μ", y_label);
    let pmax = map.points.iter().map(|p| p.point.p).max().unwrap_or(0);
    for p in 1..=pmax {
        push(
            &mut count,
            map,
            |m| m.point.solved() && m.point.p == p,
            format!("p = {p}"),
            Color::Palette(p - 1),
        );
    }
    let mut freq = Panel::new("Dominant frequency [Hz]", "μ", y_label);
    binned(
        &mut freq,
        map,
        |p| Some(p.dominant_hz).filter(|v| v.is_finite()),
        false,
    );
    for panel in [&mut peak, &mut count, &mut freq] {
        push(
            panel,
            map,
            |m| m.point.status == PointStatus::StableEquilibrium,
            "no squeal (stable)".into(),
            Color::Grey(190),
        );
        push(
            panel,
            map,
            |m| m.point.status == PointStatus::Failed,
            "not converged".into(),
            Color::Grey(0),
        );
    }
    save(&Figure::stacked(vec![peak, count, freq], 900, 330), stem)?;
    Ok(())
}

/// The points for which `keep` holds, as one labelled marker series.
fn push(panel: &mut Panel, map: &MapFile, keep: impl Fn(&MapPointFile) -> bool, label: String, color: Color) {
    let (x, y): (Vec<f64>, Vec<f64>) = map
        .points
        .iter()
        .filter(|m| keep(m))
        .map(|m| (m.point.mu, m.value))
        .unzip();
    if !x.is_empty() {
        panel.series.push(
            Series::new(x, y)
                .label(label)
                .color(color)
                .style(LineStyle::Markers)
                .width(MARKER),
        );
    }
}

/// The points with a value `of`, in [`BINS`] classes of equal width
/// (logarithmic when `log`), one series per class.
fn binned(panel: &mut Panel, map: &MapFile, of: impl Fn(&MapPointFile) -> Option<f64>, log: bool) {
    let t = |v: f64| if log { v.log10() } else { v };
    let back = |v: f64| if log { 10f64.powf(v) } else { v };
    let values: Vec<f64> = map.points.iter().filter_map(&of).map(t).collect();
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    if values.is_empty() {
        return;
    }
    let width = ((hi - lo) / BINS as f64).max(f64::MIN_POSITIVE);
    let class = |v: f64| (((t(v) - lo) / width) as usize).min(BINS - 1);
    for b in 0..BINS {
        let (a, z) = (back(lo + b as f64 * width), back(lo + (b + 1) as f64 * width));
        let label = if log {
            format!("{a:.2e} – {z:.2e}")
        } else {
            format!("{a:.1} – {z:.1}")
        };
        push(
            panel,
            map,
            |m| of(m).is_some_and(|v| class(v) == b),
            label,
            Color::Palette(b),
        );
    }
}
