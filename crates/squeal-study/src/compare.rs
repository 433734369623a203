//! A GCHBM solution against a time integration of the same model at the
//! same μ, from their result files: the comparison (`compare.json`) and the
//! overlay figures of limit cycle and PSD per recorded dof.

use std::path::Path;

use crate::comparison::{compare, hb_signals, Comparison};
use crate::report::plot::{self, Color, Figure, LineStyle, Panel, Series};
use crate::report::spectra::psd_series;
use crate::results::{check_solution, IntegrateFile, ResultFileError, Signals, SolveFile};
use squeal_time::response::summarize;

/// Periods of the slowest fundamental synthesized from the GCHBM solution.
const PERIODS: f64 = 200.0;

/// Why two results cannot be compared.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    #[error("{}: [converged] is false: a non-converged solution is not compared", path.display())]
    NotConverged { path: std::path::PathBuf },
    #[error(transparent)]
    File(#[from] ResultFileError),
    #[error("the two results have different dof counts: {gchbm} (GCHBM) and {time} (time)")]
    Dofs { gchbm: usize, time: usize },
    #[error("the results are at different μ: {gchbm} (GCHBM) and {time} (time)")]
    Mu { gchbm: f64, time: f64 },
}

/// A comparison and the GCHBM signals it was made from.
pub struct Compared {
    pub comparison: Comparison,
    /// The GCHBM response sampled: (u\[dof\]\[sample\], v\[dof\]\[sample\], fs).
    pub gchbm_signals: (Vec<Vec<f64>>, Vec<Vec<f64>>, f64),
}

/// Compares the solution `hb` (read from `hb_path`) with the integration
/// `time` over every dof.
pub fn compare_results(
    hb: &SolveFile,
    hb_path: &Path,
    time: &IntegrateFile,
) -> Result<Compared, CompareError> {
    if !hb.converged {
        return Err(CompareError::NotConverged {
            path: hb_path.to_path_buf(),
        });
    }
    check_solution(hb_path, &hb.coefficients, &hb.frequencies_hz)?;
    let n = time.response.rms.len();
    if hb.coefficients.dofs() != n {
        return Err(CompareError::Dofs {
            gchbm: hb.coefficients.dofs(),
            time: n,
        });
    }
    if (hb.mu - time.mu).abs() > 1e-12 * hb.mu.abs().max(1.0) {
        return Err(CompareError::Mu {
            gchbm: hb.mu,
            time: time.mu,
        });
    }
    // Synthesized once: for the summary and for the figures.
    let sig = hb_signals(&hb.coefficients, &hb.frequencies_hz, PERIODS);
    let hbs = summarize(&sig.0, &sig.1, sig.2, 12);
    let all: Vec<usize> = (0..n).collect();
    let comparison = compare(
        &hbs,
        &hb.frequencies_hz,
        &time.response,
        &all,
        Some((hb.wall_time_s, time.wall_time_s)),
    );
    Ok(Compared {
        comparison,
        gchbm_signals: sig,
    })
}

/// Writes `compare.json` to `json`, and with an output folder `out` also the
/// overlay figure of each recorded dof (`compare_dofD.png/.svg`).
pub fn write_compare(
    c: &Compared,
    hb: &SolveFile,
    time: &IntegrateFile,
    json: Option<&Path>,
    out: Option<&Path>,
) -> Result<(), ResultFileError> {
    if let Some(path) = crate::results::result_path(json, out, "compare.json") {
        crate::results::write_json(&path, &c.comparison)?;
    }
    if let Some(dir) = out {
        figures(dir, &hb.frequencies_hz, &c.gchbm_signals, &time.signals).map_err(|source| {
            ResultFileError::Figure {
                path: dir.to_path_buf(),
                source,
            }
        })?;
    }
    Ok(())
}

type Sampled = (Vec<Vec<f64>>, Vec<Vec<f64>>, f64);

fn figures(dir: &Path, freqs_hz: &[f64], hb_sig: &Sampled, s: &Signals) -> anyhow::Result<()> {
    let (u, v, fs) = (&hb_sig.0, &hb_sig.1, hb_sig.2);
    for (i, &d) in s.dofs.iter().enumerate() {
        let mean_t = s.u[i].iter().sum::<f64>() / s.u[i].len().max(1) as f64;
        let mean_h = u[d].iter().sum::<f64>() / u[d].len().max(1) as f64;
        let mut lc = Panel::new(
            format!("Limit cycle of dof {d}"),
            "displacement about the mean [m]",
            "velocity [m/s]",
        );
        lc.series.push(
            Series::new(s.u[i].iter().map(|x| x - mean_t).collect(), s.v[i].clone())
                .label("time integration")
                .color(Color::Grey(150))
                .width(1),
        );
        lc.series.push(
            Series::new(u[d].iter().map(|x| x - mean_h).collect(), v[d].clone())
                .label("GCHBM")
                .color(Color::Palette(0))
                .width(2)
                .style(LineStyle::Dashed),
        );
        let mut psd = Panel::new(
            format!("Power spectral density of dof {d}"),
            "frequency [Hz]",
            "PSD [m²/Hz]",
        );
        psd.log_y = true;
        let df = freqs_hz.iter().copied().fold(f64::INFINITY, f64::min) / 20.0;
        for (x, rate, label, color) in [
            (&s.u[i], s.fs, "time integration", Color::Grey(120)),
            (&u[d], fs, "GCHBM", Color::Palette(0)),
        ] {
            let fmax = 6.0 * freqs_hz.iter().copied().fold(0.0, f64::max);
            if let Some(series) = psd_series(x, rate, df, fmax) {
                psd.series.push(series.label(label).color(color));
            }
        }
        plot::save(
            &Figure::stacked(vec![lc, psd], 1000, 520),
            &dir.join(format!("compare_dof{d}")),
        )?;
    }
    Ok(())
}
