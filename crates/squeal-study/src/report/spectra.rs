//! Spectra for figures: a Welch PSD as a plottable series.

use super::plot::Series;
use squeal_time::signal::{welch, WelchOptions};

/// The Welch PSD of `x` (rate `fs`, resolution about `target_df` Hz) up to
/// `fmax` Hz, positive values only (log axes), or `None` if the record is too
/// short.
pub fn psd_series(x: &[f64], fs: f64, target_df: f64, fmax: f64) -> Option<Series> {
    let p = welch(x, fs, &WelchOptions::for_resolution(fs, x.len(), target_df)).ok()?;
    let keep: Vec<usize> = (0..p.frequency_hz.len())
        .filter(|&k| p.frequency_hz[k] <= fmax && p.density[k] > 0.0)
        .collect();
    Some(Series::new(
        keep.iter().map(|&k| p.frequency_hz[k]).collect(),
        keep.iter().map(|&k| p.density[k]).collect(),
    ))
}
