//! A small figure layer over `plotters`.
//!
//! A [`Figure`] is a vertical stack of [`Panel`]s; each panel is a 2-D line plot
//! holding any number of [`Series`] (solid lines, dashed lines or markers).
//! [`save`] renders the figure twice, as a PNG raster and as an SVG vector
//! image, each written atomically (temporary sibling file + rename) so that a
//! failed or interrupted run never leaves a half-written figure behind.
//!
//! Robustness rules, so that callers can hand over raw solver output:
//! * non-finite values (NaN, ±∞) in a series break the line: the curve resumes
//!   at the next finite point as a new segment; nothing panics;
//! * on a logarithmic y axis non-positive values are treated like NaN;
//! * axis ranges are taken from the finite data with 5 % margins, a degenerate
//!   range (all values equal, or no data at all) is widened to a sensible one;
//! * `x` and `y` of different lengths are truncated to the shorter one.
//!
//! Text is rendered with the DejaVu Sans font embedded in the binary, so the
//! output does not depend on the fonts installed on the machine.

use std::ffi::OsString;
use std::fmt::Display;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Once;

use anyhow::{anyhow, Context, Result};
use plotters::chart::{ChartBuilder, ChartContext, SeriesLabelPosition};
use plotters::coord::combinators::{IntoLogRange, LogCoord};
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::drawing::{DrawingArea, IntoDrawingArea};
use plotters::element::{Circle, DashedPathElement, PathElement};
use plotters::prelude::{BitMapBackend, Cartesian2d, DrawingBackend, SVGBackend};
use plotters::series::{DashedLineSeries, LineSeries};
use plotters::style::{register_font, Color as _, FontStyle, IntoFont, RGBColor, ShapeStyle, BLACK, WHITE};

/// The embedded font (DejaVu Sans), registered with plotters on first use.
const FONT_BYTES: &[u8] = include_bytes!("../../../../assets/fonts/DejaVuSans.ttf");

/// Font family name under which [`FONT_BYTES`] is registered.
const FONT: &str = "sans-serif";

/// Registers the embedded font exactly once per process.
fn ensure_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font is compiled in and known to be valid; a failure here would be
        // a build defect, and plotters then reports a font error when drawing.
        let _ = register_font(FONT, FontStyle::Normal, FONT_BYTES);
    });
}

/// Okabe–Ito colour-blind-safe palette, reordered so that the strongest
/// colours come first and the pale yellow (poor on white) comes last.
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),   // blue
    RGBColor(213, 94, 0),    // vermillion
    RGBColor(0, 158, 115),   // bluish green
    RGBColor(204, 121, 167), // reddish purple
    RGBColor(230, 159, 0),   // orange
    RGBColor(86, 180, 233),  // sky blue
    RGBColor(0, 0, 0),       // black
    RGBColor(240, 228, 66),  // yellow
];

/// Number of distinct colours in the palette; [`Color::Palette`] indices wrap.
pub const PALETTE_LEN: usize = PALETTE.len();

/// Colour of a series.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Color {
    /// Index into the Okabe–Ito palette (wraps around after [`PALETTE_LEN`]).
    Palette(usize),
    /// A grey tone, 0 = black … 255 = white.
    Grey(u8),
}

impl From<usize> for Color {
    fn from(i: usize) -> Self {
        Color::Palette(i)
    }
}

impl Color {
    /// The RGB value used for drawing.
    fn rgb(self) -> RGBColor {
        match self {
            Color::Palette(i) => PALETTE[i % PALETTE.len()],
            Color::Grey(g) => RGBColor(g, g, g),
        }
    }
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LineStyle {
    /// Continuous line.
    Solid,
    /// Dashed line; dash and gap lengths scale with the line width.
    Dashed,
    /// Filled circles at the data points, no connecting line; radius = width + 1.
    Markers,
}

/// One curve of a panel.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend entry; series without a label get none.
    pub label: Option<String>,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates; a non-finite value breaks the line.
    pub y: Vec<f64>,
    /// Colour.
    pub color: Color,
    /// Line, dash or marker style.
    pub style: LineStyle,
    /// Line width in pixels (marker radius − 1 for [`LineStyle::Markers`]).
    pub width: u32,
}

impl Series {
    /// A solid, 2 px, unlabelled series in the first palette colour.
    pub fn new(x: Vec<f64>, y: Vec<f64>) -> Self {
        Series {
            label: None,
            x,
            y,
            color: Color::Palette(0),
            style: LineStyle::Solid,
            width: 2,
        }
    }

    /// Sets the legend label.
    pub fn label(mut self, label: impl Into<String>) -> Self {
        self.label = Some(label.into());
        self
    }

    /// Sets the colour (a palette index converts into [`Color::Palette`]).
    pub fn color(mut self, color: impl Into<Color>) -> Self {
        self.color = color.into();
        self
    }

    /// Sets the style.
    pub fn style(mut self, style: LineStyle) -> Self {
        self.style = style;
        self
    }

    /// Sets the line width in pixels.
    pub fn width(mut self, width: u32) -> Self {
        self.width = width;
        self
    }
}

/// One plot of a figure.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    /// Caption above the plot (may be empty).
    pub title: String,
    /// Text below the x axis.
    pub x_label: String,
    /// Text beside the y axis.
    pub y_label: String,
    /// Curves, drawn in order (later ones on top).
    pub series: Vec<Series>,
    /// Logarithmic y axis; non-positive values are then skipped like NaN.
    pub log_y: bool,
    /// Horizontal reference line (e.g. `Some(0.0)`), drawn beneath the data.
    pub hline: Option<f64>,
}

impl Panel {
    /// An empty linear panel with the given caption and axis labels.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Panel::default()
        }
    }
}

/// A vertical stack of panels of equal height.
#[derive(Clone, Debug)]
pub struct Figure {
    /// Panels, top to bottom.
    pub panels: Vec<Panel>,
    /// Total width in pixels.
    pub width: u32,
    /// Total height in pixels (shared evenly among the panels).
    pub height: u32,
}

impl Figure {
    /// A figure of `width` × (`panel_height` × number of panels) pixels.
    pub fn stacked(panels: Vec<Panel>, width: u32, panel_height: u32) -> Self {
        let height = panel_height.saturating_mul(panels.len().max(1) as u32);
        Figure {
            panels,
            width,
            height,
        }
    }
}

/// `stem` with `.ext` appended (not substituted: `run.v2` → `run.v2.png`).
fn with_suffix(stem: &Path, ext: &str) -> PathBuf {
    let mut s: OsString = stem.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

/// The PNG is drawn at this multiple of the figure size and box-filtered down,
/// which anti-aliases lines and markers (the plotters bitmap backend draws
/// aliased lines).
const SUPERSAMPLE: u32 = 2;

/// The SVG is drawn on a grid this many times finer than the figure size.
const SVG_SCALE: u32 = 4;

/// Largest accepted figure side in pixels (bounds the supersampled buffer).
const MAX_SIDE: u32 = 8192;

/// Writes `<stem>.png` and `<stem>.svg` atomically and returns their paths
/// (PNG first). `.png`/`.svg` are appended to `stem`, not substituted.
///
/// Both images are rendered in memory before either file is written, so a
/// drawing error leaves no output (and no temporary file) behind.
pub fn save(fig: &Figure, stem: &Path) -> Result<[PathBuf; 2]> {
    anyhow::ensure!(
        (16..=MAX_SIDE).contains(&fig.width) && (16..=MAX_SIDE).contains(&fig.height),
        "figure size {}x{} is outside 16..={MAX_SIDE} pixels",
        fig.width,
        fig.height
    );
    ensure_font();
    let png = with_suffix(stem, "png");
    let svg = with_suffix(stem, "svg");
    let size = (fig.width, fig.height);

    // SVG: render into a string on a finer grid (plotters rounds coordinates to
    // whole backend pixels), then declare the logical size so that viewers
    // scale the finer viewBox down.
    let k = SVG_SCALE;
    let fine = (fig.width * k, fig.height * k);
    let mut svg_text = String::new();
    {
        let root = SVGBackend::with_string(&mut svg_text, fine).into_drawing_area();
        draw_figure(fig, &root, k)?;
        root.present().map_err(plot_err)?;
    }
    let svg_text = svg_text.replacen(
        &format!("width=\"{}\" height=\"{}\"", fine.0, fine.1),
        &format!("width=\"{}\" height=\"{}\"", size.0, size.1),
        1,
    );

    // PNG: render supersampled into an RGB buffer, then average it down.
    let k = SUPERSAMPLE;
    let big_size = (fig.width * k, fig.height * k);
    let mut big = vec![255u8; big_size.0 as usize * big_size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut big, big_size).into_drawing_area();
        draw_figure(fig, &root, k)?;
        root.present().map_err(plot_err)?;
    }
    let small = downsample(&big, big_size.0 as usize, big_size.1 as usize, k as usize);
    drop(big);

    // The bitmap encoder picks the format from the file extension, so the
    // temporary file gets a `.png` suffix after the atomic-file temp name.
    let tmp_png = with_suffix(
        &squeal_core::atomic_file::temp_for(&png).with_context(|| format!("preparing {}", png.display()))?,
        "png",
    );
    let encoded = (|| -> Result<()> {
        let mut backend = BitMapBackend::new(&tmp_png, size);
        backend.blit_bitmap((0, 0), size, &small).map_err(plot_err)?;
        backend.present().map_err(plot_err)?;
        Ok(())
    })();
    if let Err(e) = encoded {
        let _ = std::fs::remove_file(&tmp_png);
        return Err(e.context(format!("writing {}", png.display())));
    }
    squeal_core::atomic_file::commit_temp(&tmp_png, &png)
        .with_context(|| format!("writing {}", png.display()))?;
    squeal_core::atomic_file::write_bytes_atomic(&svg, svg_text.as_bytes())
        .with_context(|| format!("writing {}", svg.display()))?;
    Ok([png, svg])
}

/// Averages `k`×`k` blocks of an RGB image of `w`×`h` pixels.
fn downsample(src: &[u8], w: usize, h: usize, k: usize) -> Vec<u8> {
    let (sw, sh) = (w / k, h / k);
    let n = (k * k) as u32;
    let mut out = vec![0u8; sw * sh * 3];
    for y in 0..sh {
        for x in 0..sw {
            for c in 0..3 {
                let mut acc = 0u32;
                for dy in 0..k {
                    let row = (y * k + dy) * w;
                    for dx in 0..k {
                        acc += u32::from(src[(row + x * k + dx) * 3 + c]);
                    }
                }
                out[(y * sw + x) * 3 + c] = ((acc + n / 2) / n) as u8;
            }
        }
    }
    out
}

/// Converts a plotters error (whose type is generic over the backend) to anyhow.
fn plot_err<E: Display>(e: E) -> anyhow::Error {
    anyhow!("plotting failed: {e}")
}

/// Sizes in backend pixels, derived from the figure width so that text stays
/// legible at any resolution, and multiplied by the supersampling factor `px`.
#[derive(Clone, Copy)]
struct Metrics {
    title: f64,
    label: f64,
    tick: f64,
    legend: f64,
    margin: u32,
    /// Backend pixels per figure pixel (line widths, dashes, markers).
    px: u32,
}

impl Metrics {
    fn new(fig: &Figure, px: u32) -> Self {
        let s = (f64::from(fig.width) / 1000.0).clamp(0.6, 4.0) * f64::from(px);
        Metrics {
            title: 21.0 * s,
            label: 18.0 * s,
            tick: 15.0 * s,
            legend: 15.0 * s,
            margin: (12.0 * s).round() as u32,
            px,
        }
    }
}

/// Draws every panel into its slice of `root`; `px` = backend pixels per
/// figure pixel.
fn draw_figure<DB: DrawingBackend>(fig: &Figure, root: &DrawingArea<DB, Shift>, px: u32) -> Result<()> {
    root.fill(&WHITE).map_err(plot_err)?;
    if fig.panels.is_empty() {
        return Ok(());
    }
    let m = Metrics::new(fig, px);
    let areas = root.split_evenly((fig.panels.len(), 1));
    for (panel, area) in fig.panels.iter().zip(areas.iter()) {
        draw_panel(panel, area, m)?;
    }
    Ok(())
}

/// Maximal runs of consecutive drawable points `(x, y)`: both finite and, on a
/// log axis, `y > 0`. Each run becomes one unbroken line segment.
fn runs(x: &[f64], y: &[f64], log_y: bool) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    for (&xi, &yi) in x.iter().zip(y) {
        if xi.is_finite() && yi.is_finite() && (!log_y || yi > 0.0) {
            cur.push((xi, yi));
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// Axis range covering `values` with a 5 % margin on each side (in log10 space
/// when `log` is set). Degenerate cases are widened: a single value `v` becomes
/// `v ± max(10 % |v|, 1)` (linear) or `v ÷× √10` (log); no value at all gives
/// `0..1` (linear) or `1..10` (log).
fn axis_range(values: impl Iterator<Item = f64>, log: bool) -> Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values {
        let v = if log { v.log10() } else { v };
        if v.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if lo > hi {
        return if log { 1.0..10.0 } else { 0.0..1.0 };
    }
    let span = hi - lo;
    let (lo, hi) = if span > 1e-12 * lo.abs().max(hi.abs()) && span > 0.0 {
        (lo - 0.05 * span, hi + 0.05 * span)
    } else if log {
        (lo - 0.5, hi + 0.5)
    } else {
        let w = (0.1 * lo.abs()).max(1.0);
        (lo - w, hi + w)
    };
    if log {
        10f64.powf(lo)..10f64.powf(hi)
    } else {
        lo..hi
    }
}

/// Tick label: short, without floating-point noise, with a typographic minus
/// sign; scientific notation for very large or very small magnitudes.
fn tick_label(v: f64) -> String {
    plain_tick_label(v).replace('-', "−")
}

/// [`tick_label`] with an ASCII hyphen-minus.
fn plain_tick_label(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        return "0".to_string();
    }
    if !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.2e}");
        // "1.00e-4" -> "1e-4", "2.50e3" -> "2.5e3"
        return match s.split_once('e') {
            Some((m, e)) => {
                let m = m.trim_end_matches('0').trim_end_matches('.');
                format!("{m}e{e}")
            }
            None => s,
        };
    }
    // Six significant digits, trailing zeros removed.
    let decimals = (5 - a.log10().floor() as i32).clamp(0, 9) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Picks the plot corner where a legend box of relative size `(bw, bh)` covers
/// the fewest data points; returns it with that count. `pts` are in normalised
/// plot coordinates (0..1, y up).
fn legend_corner(pts: &[(f64, f64)], bw: f64, bh: f64) -> (SeriesLabelPosition, usize) {
    // Preference order on ties: upper right, upper left, lower right, lower left.
    let corners = [
        (SeriesLabelPosition::UpperRight, 1.0 - bw, 1.0 - bh),
        (SeriesLabelPosition::UpperLeft, 0.0, 1.0 - bh),
        (SeriesLabelPosition::LowerRight, 1.0 - bw, 0.0),
        (SeriesLabelPosition::LowerLeft, 0.0, 0.0),
    ];
    let mut best = (SeriesLabelPosition::UpperRight, usize::MAX);
    for (pos, x0, y0) in corners {
        let n = pts
            .iter()
            .filter(|&&(x, y)| x >= x0 && x <= x0 + bw && y >= y0 && y <= y0 + bh)
            .count();
        if n < best.1 {
            best = (pos, n);
        }
    }
    best
}

/// Normalised (0..1) positions of the data, with 8 samples along every line
/// segment so that long straight lines count. `y_axis` maps a data y value to
/// the axis' linear scale (identity or log10).
fn normalised_points(
    runs: &[&Vec<(f64, f64)>],
    x: &Range<f64>,
    y: &Range<f64>,
    y_axis: fn(f64) -> f64,
) -> Vec<(f64, f64)> {
    let (y0, y1) = (y_axis(y.start), y_axis(y.end));
    let norm = |&(px, py): &(f64, f64)| ((px - x.start) / (x.end - x.start), (y_axis(py) - y0) / (y1 - y0));
    let mut out = Vec::new();
    for run in runs {
        let n: Vec<(f64, f64)> = run.iter().map(norm).collect();
        for w in n.windows(2) {
            for k in 0..8 {
                let t = f64::from(k) / 8.0;
                out.push((w[0].0 + t * (w[1].0 - w[0].0), w[0].1 + t * (w[1].1 - w[0].1)));
            }
        }
        out.extend(n.last());
    }
    out
}

/// Where the legend goes: the emptiest corner; if every corner holds data, the
/// y range is extended upwards to make room for it in an upper corner. Returns
/// the position and the (possibly extended) y range. `(bw, bh)` is the legend
/// size relative to the plotting area.
fn plan_legend(
    runs: &[&Vec<(f64, f64)>],
    x: &Range<f64>,
    y: Range<f64>,
    log_y: bool,
    (bw, bh): (f64, f64),
) -> (SeriesLabelPosition, Range<f64>) {
    let y_axis: fn(f64) -> f64 = if log_y { f64::log10 } else { |v| v };
    let (pos, n) = legend_corner(&normalised_points(runs, x, &y, y_axis), bw, bh);
    // A legend taller than 70 % of the panel would squash the data to a
    // strip: it stays where it is, over them.
    if n == 0 || bw >= 0.9 || bh >= 0.7 {
        return (pos, y);
    }
    // Stretch the top so that the data occupy only the lower 1 - bh - 3 %.
    let (lo, hi) = (y_axis(y.start), y_axis(y.end));
    let hi = lo + (hi - lo) / (1.0 - bh - 0.03);
    let y = if log_y {
        y.start..10f64.powf(hi)
    } else {
        y.start..hi
    };
    let (pos, _) = legend_corner(&normalised_points(runs, x, &y, y_axis), bw, bh);
    (pos, y)
}

/// Characters of the widest tick label of a y axis with about `n` ticks.
fn widest_tick<R: Ranged<ValueType = f64>>(axis: &R, n: usize) -> usize {
    axis.key_points(n)
        .iter()
        .map(|v| tick_label(*v).chars().count())
        .max()
        .unwrap_or(1)
}

/// Dash and gap lengths (figure pixels) for a dashed line of the given width.
fn dash_pattern(width: u32) -> (u32, u32) {
    (8 + 3 * width, 4 + 2 * width)
}

/// Number of x and y tick labels requested from plotters.
const X_TICKS: usize = 9;
const Y_TICKS: usize = 7;

/// Length (figure pixels) of the line sample in front of a legend entry.
const LEGEND_SAMPLE: u32 = 40;

/// Lays out one panel (axes, mesh, reference line, legend) and draws its series.
fn draw_panel<DB: DrawingBackend>(panel: &Panel, area: &DrawingArea<DB, Shift>, m: Metrics) -> Result<()> {
    let all_runs: Vec<Vec<Vec<(f64, f64)>>> = panel
        .series
        .iter()
        .map(|s| runs(&s.x, &s.y, panel.log_y))
        .collect();
    let flat: Vec<&Vec<(f64, f64)>> = all_runs.iter().flatten().collect();
    let pts = || flat.iter().flat_map(|r| r.iter());
    let x_range = axis_range(pts().map(|p| p.0), false);
    let hline = panel
        .hline
        .filter(|h| h.is_finite() && (!panel.log_y || *h > 0.0));
    let mut y_range = axis_range(pts().map(|p| p.1).chain(hline), panel.log_y);

    // Layout estimates (pixels): label areas, caption, plotting area.
    let (aw, ah) = area.dim_in_pixel();
    let x_area = (m.tick + m.label * 2.2) as u32;
    let caption_h = if panel.title.is_empty() {
        0.0
    } else {
        m.title + 10.0 * f64::from(m.px)
    };
    let plot_w = f64::from(aw.saturating_sub(m.margin * 3)).max(1.0);
    let plot_h = (f64::from(ah.saturating_sub(x_area + m.margin * 2)) - caption_h).max(1.0);

    // Legend: size estimate, then corner choice (may extend the y range).
    let labels: Vec<&str> = panel.series.iter().filter_map(|s| s.label.as_deref()).collect();
    let mut legend_pos = None;
    if !labels.is_empty() {
        let chars = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0);
        let box_w = chars as f64 * m.legend * 0.56
            + f64::from((LEGEND_SAMPLE + 10) * m.px + 2 * m.margin)
            + 5.0 * f64::from(m.px);
        let box_h = labels.len() as f64 * m.legend * 1.3 + f64::from(2 * m.margin);
        // The y label area is not known yet; assume a typical one.
        let rel = (box_w / (plot_w * 0.88), box_h / plot_h);
        let (pos, y) = plan_legend(&flat, &x_range, y_range, panel.log_y, rel);
        legend_pos = Some(pos);
        y_range = y;
    }

    // The y label area fits the widest tick label plus the rotated axis title.
    let chars = if panel.log_y {
        let axis: LogCoord<f64> = y_range.clone().log_scale().into();
        widest_tick(&axis, Y_TICKS)
    } else {
        widest_tick(&RangedCoordf64::from(y_range.clone()), Y_TICKS)
    };
    let y_area = (chars as f64 * m.tick * 0.62 + m.label * 2.0) as u32 + 6 * m.px;

    let mut builder = ChartBuilder::on(area);
    builder
        .margin(m.margin)
        .margin_right(m.margin * 2)
        .x_label_area_size(x_area)
        .y_label_area_size(y_area);
    if !panel.title.is_empty() {
        builder.caption(&panel.title, (FONT, m.title).into_font());
    }
    if panel.log_y {
        let chart = builder
            .build_cartesian_2d(x_range, y_range.log_scale())
            .map_err(plot_err)?;
        fill_chart(chart, panel, &all_runs, hline, m, legend_pos)
    } else {
        let chart = builder.build_cartesian_2d(x_range, y_range).map_err(plot_err)?;
        fill_chart(chart, panel, &all_runs, hline, m, legend_pos)
    }
}

/// Draws mesh, reference line, series and legend into a built chart; generic
/// over the y coordinate (linear or logarithmic).
fn fill_chart<'a, DB, Y>(
    mut chart: ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>,
    panel: &Panel,
    all_runs: &[Vec<Vec<(f64, f64)>>],
    hline: Option<f64>,
    m: Metrics,
    legend_pos: Option<SeriesLabelPosition>,
) -> Result<()>
where
    DB: DrawingBackend + 'a,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let px = m.px;
    let x_range = chart.x_range();

    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .axis_desc_style((FONT, m.label).into_font())
        .label_style((FONT, m.tick).into_font())
        .x_label_formatter(&|v| tick_label(*v))
        .y_label_formatter(&|v| tick_label(*v))
        .x_labels(X_TICKS)
        .y_labels(Y_TICKS)
        // Major grid only: minor lines make dense plots look busy.
        .bold_line_style(RGBColor(222, 222, 222).stroke_width(px))
        .max_light_lines(0)
        .axis_style(BLACK.stroke_width(px))
        .set_all_tick_mark_size(5 * px)
        .draw()
        .map_err(plot_err)?;

    if let Some(h) = hline {
        chart
            .draw_series(LineSeries::new(
                [(x_range.start, h), (x_range.end, h)],
                BLACK.mix(0.75).stroke_width(px),
            ))
            .map_err(plot_err)?;
    }

    let sample = (LEGEND_SAMPLE * px) as i32;
    for (s, runs) in panel.series.iter().zip(all_runs) {
        let color = s.color.rgb();
        let width = s.width.max(1);
        let line = ShapeStyle::from(color).stroke_width(width * px);
        let (dash, gap) = dash_pattern(width);
        let (dash, gap) = (dash * px, gap * px);
        let radius = (width + 1) * px;

        // A labelled series gets its legend entry from an empty dummy series,
        // so that it appears exactly once however many segments it has.
        if let Some(label) = &s.label {
            let anno = chart
                .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
                .map_err(plot_err)?;
            anno.label(label.as_str());
            match s.style {
                LineStyle::Solid => {
                    anno.legend(move |(x, y)| PathElement::new([(x, y), (x + sample, y)], line));
                }
                LineStyle::Dashed => {
                    // A shorter pattern in the legend so that gaps always show.
                    let (d, g) = (dash.min(sample as u32 * 4 / 10), gap.min(6 * px));
                    anno.legend(move |(x, y)| DashedPathElement::new([(x, y), (x + sample, y)], d, g, line));
                }
                LineStyle::Markers => {
                    anno.legend(move |(x, y)| Circle::new((x + sample / 2, y), radius, color.filled()));
                }
            }
        }

        for run in runs {
            match s.style {
                LineStyle::Solid => {
                    chart
                        .draw_series(LineSeries::new(run.iter().copied(), line))
                        .map_err(plot_err)?;
                }
                LineStyle::Dashed => {
                    chart
                        .draw_series(DashedLineSeries::new(run.iter().copied(), dash, gap, line))
                        .map_err(plot_err)?;
                }
                LineStyle::Markers => {
                    chart
                        .draw_series(run.iter().map(|&p| Circle::new(p, radius, color.filled())))
                        .map_err(plot_err)?;
                }
            }
        }
    }

    if let Some(pos) = legend_pos {
        chart
            .configure_series_labels()
            .position(pos)
            .legend_area_size((LEGEND_SAMPLE + 10) * px)
            .margin(m.margin)
            .label_font((FONT, m.legend).into_font())
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(170, 170, 170).stroke_width(px))
            .draw()
            .map_err(plot_err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A figure exercising every style, a log axis and a reference line.
    fn sample_figure() -> Figure {
        let x: Vec<f64> = (0..200).map(|i| f64::from(i) * 0.05).collect();
        let sin: Vec<f64> = x.iter().map(|t| t.sin()).collect();
        let cos: Vec<f64> = x.iter().map(|t| 0.5 * t.cos()).collect();
        let psd: Vec<f64> = x.iter().map(|t| 10f64.powf(-t / 2.0) + 1e-6).collect();
        let mut top = Panel::new("Signals", "time [s]", "amplitude [-]");
        top.hline = Some(0.0);
        top.series.push(Series::new(x.clone(), sin).label("sin"));
        top.series.push(
            Series::new(x.clone(), cos)
                .label("cos / 2")
                .color(1)
                .style(LineStyle::Dashed)
                .width(3),
        );
        top.series.push(
            Series::new(vec![1.0, 2.0, 3.0], vec![0.2, -0.4, 0.6])
                .label("samples")
                .color(Color::Grey(80))
                .style(LineStyle::Markers)
                .width(3),
        );
        let mut bottom = Panel::new("Spectrum", "frequency [Hz]", "PSD [m²/Hz]");
        bottom.log_y = true;
        bottom.series.push(Series::new(x, psd).color(2));
        Figure::stacked(vec![top, bottom], 800, 350)
    }

    /// Asserts the two outputs exist, look like PNG/SVG and no temp file remains.
    fn check_outputs(dir: &Path, paths: &[PathBuf; 2]) {
        let png = std::fs::read(&paths[0]).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let svg = std::fs::read_to_string(&paths[1]).unwrap();
        assert!(svg.contains("<svg"));
        let names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names.len(), 2, "unexpected files: {names:?}");
        assert!(names.iter().all(|n| !n.contains("tmp")), "{names:?}");
    }

    #[test]
    fn writes_png_and_svg_atomically() {
        let dir = tempfile::tempdir().unwrap();
        let stem = dir.path().join("fig.v1");
        let paths = save(&sample_figure(), &stem).unwrap();
        assert_eq!(paths[0], dir.path().join("fig.v1.png"));
        assert_eq!(paths[1], dir.path().join("fig.v1.svg"));
        check_outputs(dir.path(), &paths);
        // Both images have the logical figure size (800 x 700).
        let png = std::fs::read(&paths[0]).unwrap();
        assert_eq!(&png[16..24], &[0, 0, 3, 32, 0, 0, 2, 188]);
        let svg = std::fs::read_to_string(&paths[1]).unwrap();
        assert!(svg.starts_with("<svg width=\"800\" height=\"700\""));
        // Overwriting works and still leaves exactly two files.
        let paths = save(&sample_figure(), &stem).unwrap();
        check_outputs(dir.path(), &paths);
    }

    #[test]
    fn creates_missing_directories() {
        let dir = tempfile::tempdir().unwrap();
        let sub = dir.path().join("a").join("b");
        let paths = save(&sample_figure(), &sub.join("fig")).unwrap();
        check_outputs(&sub, &paths);
    }

    #[test]
    fn nan_and_degenerate_data_do_not_panic() {
        let nan = f64::NAN;
        let mut p = Panel::new("bad data", "x", "y");
        p.hline = Some(nan);
        p.series
            .push(Series::new(vec![0.0, 1.0, nan, 3.0, 4.0], vec![1.0, nan, 2.0, 3.0, 4.0]).label("holes"));
        p.series.push(
            Series::new(vec![nan; 4], vec![nan; 4])
                .label("all NaN")
                .style(LineStyle::Dashed),
        );
        p.series.push(
            Series::new(vec![], vec![])
                .label("empty")
                .style(LineStyle::Markers),
        );
        p.series
            .push(Series::new(vec![1.0, 2.0, 3.0], vec![f64::INFINITY, 5.0]));
        let mut flat = Panel::new("constant", "x", "y");
        flat.series.push(Series::new(vec![2.0, 2.0], vec![7.0, 7.0]));
        let mut empty_log = Panel::new("", "", "");
        empty_log.log_y = true;
        empty_log
            .series
            .push(Series::new(vec![0.0, 1.0, 2.0], vec![-1.0, 0.0, nan]));
        let mut log = Panel::new("log", "x", "y");
        log.log_y = true;
        log.hline = Some(-1.0);
        log.series
            .push(Series::new(vec![0.0, 1.0, 2.0, 3.0], vec![1e-3, -1.0, 1e2, 1e2]).style(LineStyle::Dashed));
        let fig = Figure::stacked(vec![p, flat, empty_log, log], 600, 250);
        let dir = tempfile::tempdir().unwrap();
        let paths = save(&fig, &dir.path().join("nan")).unwrap();
        check_outputs(dir.path(), &paths);

        // A figure without panels is a blank image, not an error.
        let blank = Figure {
            panels: vec![],
            width: 100,
            height: 100,
        };
        let dir = tempfile::tempdir().unwrap();
        let paths = save(&blank, &dir.path().join("blank")).unwrap();
        check_outputs(dir.path(), &paths);
    }

    #[test]
    fn runs_split_at_non_finite_values() {
        let nan = f64::NAN;
        let x = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let y = [1.0, nan, 2.0, 3.0, -1.0, f64::INFINITY];
        assert_eq!(
            runs(&x, &y, false),
            vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0), (4.0, -1.0)]]
        );
        assert_eq!(
            runs(&x, &y, true),
            vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]
        );
    }

    #[test]
    fn axis_ranges_have_margins_and_are_never_degenerate() {
        let r = axis_range([0.0, 10.0].into_iter(), false);
        assert!((r.start + 0.5).abs() < 1e-12 && (r.end - 10.5).abs() < 1e-12);
        let r = axis_range([5.0, 5.0, f64::NAN].into_iter(), false);
        assert!(r.start < 5.0 && r.end > 5.0);
        let r = axis_range(std::iter::empty(), false);
        assert!(r.start < r.end);
        let r = axis_range([1e-2, 1e2].into_iter(), true);
        assert!(r.start < 1e-2 && r.start > 0.0 && r.end > 1e2);
        let r = axis_range([3.0].into_iter(), true);
        assert!(r.start > 0.0 && r.start < 3.0 && r.end > 3.0);
    }

    #[test]
    fn tick_labels_are_clean() {
        assert_eq!(tick_label(0.30000000000000004), "0.3");
        assert_eq!(tick_label(1500.0), "1500");
        assert_eq!(tick_label(-0.25), "−0.25");
        assert_eq!(tick_label(0.0), "0");
        assert_eq!(tick_label(1e-4), "1e−4");
        assert_eq!(tick_label(2.5e6), "2.5e6");
    }

    #[test]
    fn legend_avoids_data() {
        // Data fills the upper half: the legend must go to a lower corner.
        let pts: Vec<(f64, f64)> = (0..100).map(|i| (f64::from(i) / 100.0, 0.8)).collect();
        let (pos, n) = legend_corner(&pts, 0.3, 0.3);
        assert_eq!(n, 0);
        assert!(matches!(
            pos,
            SeriesLabelPosition::LowerRight | SeriesLabelPosition::LowerLeft
        ));
    }

    #[test]
    fn crowded_panel_gets_headroom_for_the_legend() {
        // Horizontal lines at the bottom and top of the range: every corner is
        // occupied, so the y range grows upwards and the legend goes on top.
        let low = vec![(0.0, 0.0), (1.0, 0.0)];
        let high = vec![(0.0, 1.0), (1.0, 1.0)];
        let x = 0.0..1.0;
        let (pos, y) = plan_legend(&[&low, &high], &x, 0.0..1.0, false, (0.3, 0.2));
        assert!(y.end > 1.2 && y.start == 0.0, "{y:?}");
        assert!(matches!(pos, SeriesLabelPosition::UpperRight));
        // A legend half the panel's height (a map's six classes over two
        // rows of markers) gets its headroom too: the data keep the lower
        // 47 %.
        let (_, y) = plan_legend(&[&low, &high], &x, 0.0..1.0, false, (0.3, 0.5));
        assert!((y.end - 1.0 / 0.47).abs() < 1e-12, "{y:?}");
        // Same on a log axis: the top is extended in log space.
        let low = vec![(0.0, 1.0), (1.0, 1.0)];
        let high = vec![(0.0, 100.0), (1.0, 100.0)];
        let (_, y) = plan_legend(&[&low, &high], &x, 1.0..100.0, true, (0.3, 0.2));
        assert!(y.end > 100.0 * 10f64.powf(0.4), "{y:?}");
    }
}
