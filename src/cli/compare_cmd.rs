//! `squeal compare GCHBM.json TIME.json`: harmonic balance against time integration.

use std::path::{Path, PathBuf};

use clap::Args;
use serde::Deserialize;
use squeal::comparison::{compare, hb_signals, Comparison};
use squeal::harmonic_balance::Coefficients;
use squeal::report::plot::{self, Color, Figure, LineStyle, Panel, Series};
use squeal::report::spectra::psd_series;
use squeal::steady_response::summarize;
use squeal::steady_response::ResponseSummary;

use super::integrate_cmd::Signals;
use super::output::write_result;
use super::{CmdResult, Failure};

#[derive(Args)]
pub struct CompareArgs {
    /// Result of `squeal solve` (a converged GCHBM solution).
    gchbm: PathBuf,
    /// Result of `squeal integrate`.
    time: PathBuf,
    /// Write the comparison as JSON to FILE (default with --out: DIR/compare.json).
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Write JSON and the overlay figures (limit cycles, PSD) into DIR.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    #[arg(long, short)]
    quiet: bool,
}

/// The fields of a GCHBM result that the comparison reads.
#[derive(Deserialize)]
pub struct HbResult {
    pub converged: bool,
    pub mu: f64,
    pub frequencies_hz: Vec<f64>,
    pub coefficients: Coefficients,
    #[serde(default)]
    pub wall_time_s: Option<f64>,
}

/// The fields of a time-integration result that the comparison reads.
#[derive(Deserialize)]
pub struct TimeResult {
    pub mu: f64,
    pub stationary: bool,
    #[serde(flatten)]
    pub response: ResponseSummary,
    pub wall_time_s: f64,
    pub signals: Signals,
}

fn read<T: for<'de> Deserialize<'de>>(path: &Path, what: &str) -> Result<T, Failure> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::bad_input(anyhow::anyhow!("{}: cannot read: {e}", path.display())))?;
    serde_json::from_str(&text).map_err(|e| {
        Failure::bad_input(anyhow::anyhow!(
            "{}: not a {what} result file: {e}\n  fix: give the JSON written by `squeal {what}`",
            path.display()
        ))
    })
}

/// The coefficients of a GCHBM result file fit its fundamentals, which are
/// positive (for `compare` and for `solve --warm`).
pub fn check_solution(path: &Path, c: &Coefficients, frequencies_hz: &[f64]) -> Result<(), Failure> {
    let bad = |m: String| Failure::bad_input(anyhow::anyhow!("{}: {m}", path.display()));
    c.validate(frequencies_hz.len())
        .map_err(|e| bad(format!("[coefficients] {e}")))?;
    if frequencies_hz.iter().any(|f| !(f.is_finite() && *f > 0.0)) {
        return Err(bad("[frequencies_hz] must be positive".into()));
    }
    Ok(())
}

pub fn run(a: CompareArgs) -> CmdResult {
    let hb: HbResult = read(&a.gchbm, "solve")?;
    let time: TimeResult = read(&a.time, "integrate")?;
    let bad = |m: String| Failure::bad_input(anyhow::anyhow!(m));
    if !hb.converged {
        return Err(bad(format!(
            "{}: [converged] is false: a non-converged solution is not compared",
            a.gchbm.display()
        )));
    }
    check_solution(&a.gchbm, &hb.coefficients, &hb.frequencies_hz)?;
    let n = time.response.rms.len();
    if hb.coefficients.dofs() != n {
        return Err(bad(format!(
            "the two results have different dof counts: {} (GCHBM) and {n} (time)",
            hb.coefficients.dofs()
        )));
    }
    if (hb.mu - time.mu).abs() > 1e-12 * hb.mu.abs().max(1.0) {
        return Err(bad(format!(
            "the results are at different μ: {} (GCHBM) and {} (time)",
            hb.mu, time.mu
        )));
    }
    if !time.stationary && !a.quiet {
        eprintln!(
            "warning: {}: the time integration did not reach a stationary state",
            a.time.display()
        );
    }
    // Synthesized once: for the summary and for the figures.
    let hb_sig = hb_signals(&hb.coefficients, &hb.frequencies_hz, 200.0);
    let hbs = summarize(&hb_sig.0, &hb_sig.1, hb_sig.2, 12);
    let all: Vec<usize> = (0..n).collect();
    let c = compare(
        &hbs,
        &hb.frequencies_hz,
        &time.response,
        &all,
        hb.wall_time_s.map(|t| (t, time.wall_time_s)),
    );
    if !a.quiet {
        print(&c, &time.signals.dofs);
    }
    write_result(a.json.as_deref(), a.out.as_deref(), "compare.json", &c)?;
    if let Some(dir) = &a.out {
        figures(dir, &hb, &hb_sig, &time.signals).map_err(Failure::io)?;
    }
    Ok(())
}

fn print(c: &Comparison, dofs: &[usize]) {
    println!("fundamental frequencies");
    for f in &c.frequencies {
        println!(
            "  GCHBM {:12.5} Hz   time {:12.5} Hz   rel. error {:.2e}",
            f.gchbm_hz, f.time_hz, f.rel_error
        );
    }
    println!("relative errors (GCHBM vs time)   peak u    rms u     peak v    rms v");
    for e in c.dofs.iter().filter(|e| dofs.contains(&e.dof)) {
        println!(
            "  dof {:>5}                       {:.2e}  {:.2e}  {:.2e}  {:.2e}",
            e.dof, e.peak, e.rms, e.peak_velocity, e.rms_velocity
        );
    }
    println!(
        "  max over all dofs               {:.2e}  {:.2e}  {:.2e}  {:.2e}",
        c.max.peak, c.max.rms, c.max.peak_velocity, c.max.rms_velocity
    );
    if let Some(r) = c.cpu_ratio {
        println!("CPU time: time integration / GCHBM = {r:.1}");
    }
}

type Sampled = (Vec<Vec<f64>>, Vec<Vec<f64>>, f64);

fn figures(dir: &Path, hb: &HbResult, hb_sig: &Sampled, s: &Signals) -> anyhow::Result<()> {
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
        let df = hb.frequencies_hz.iter().copied().fold(f64::INFINITY, f64::min) / 20.0;
        for (x, rate, label, color) in [
            (&s.u[i], s.fs, "time integration", Color::Grey(120)),
            (&u[d], fs, "GCHBM", Color::Palette(0)),
        ] {
            let fmax = 6.0 * hb.frequencies_hz.iter().copied().fold(0.0, f64::max);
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
