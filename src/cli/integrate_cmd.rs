//! `squeal integrate`: time integration of the full model to its stationary
//! state, with spectra, lines, amplitudes and limit cycles.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use squeal::harmonic_balance::steady_state::default_n_tau;
use squeal::report::plot::{self, Color, Figure, Panel, Series};
use squeal::report::spectra::psd_series;
use squeal::steady_response::{summarize, ResponseSummary};
use squeal::system::SecondOrderSystem;
use squeal::time_integration::record_fit::fit_record;
use squeal::time_integration::{integrate, on_steady_state, perturbed_start, Method, Run, RunOptions, State};

use super::output::{write_csv, write_result};
use super::source::ModelSource;
use super::{CmdResult, Failure};

#[derive(Clone, Copy, ValueEnum, Debug)]
pub enum MethodArg {
    /// Dormand–Prince 5(4), adaptive, dense output.
    Rk,
    /// Generalized-α, fixed step, Newton with the exact tangent.
    Implicit,
}

#[derive(Args)]
pub struct IntegrateArgs {
    #[command(flatten)]
    source: ModelSource,
    /// Friction coefficient (default: the model's).
    #[arg(long)]
    mu: Option<f64>,
    /// Cap on simulated time [s] (default: 1000 periods of the lowest unstable mode).
    #[arg(long, value_name = "T")]
    t_end: Option<f64>,
    #[arg(long, value_enum, default_value = "rk")]
    method: MethodArg,
    /// Relative tolerance (rk).
    #[arg(long, default_value_t = 1e-7)]
    rtol: f64,
    /// Absolute tolerance on displacements [m] (rk; velocities use atol·ω).
    /// Default: 1e-3·rtol·perturbation.
    #[arg(long)]
    atol: Option<f64>,
    /// Step of the implicit scheme [s] (default: 1/200 of the shortest unstable period).
    #[arg(long)]
    dt: Option<f64>,
    /// Spectral radius at infinity of the implicit scheme, in [0, 1].
    #[arg(long, default_value_t = 1.0)]
    rho_inf: f64,
    /// Integrate exactly to --t-end, without the stationarity stop ("stationary"
    /// then says whether the last windows pass the test).
    #[arg(long)]
    fixed_end: bool,
    /// Amplitude [m] of the initial perturbation along the unstable modes
    /// (default: 1e-3 of the largest static penetration).
    #[arg(long, conflicts_with = "from")]
    perturbation: Option<f64>,
    /// Start on a GCHBM steady state of this model (a solve.json or a sweep
    /// point file) instead of the perturbed equilibrium: its state at t = 0.
    /// Whether the integration stays on it tests the solution's stability
    /// (for a torus the only test: a torus has no monodromy matrix).
    #[arg(long, value_name = "SOLUTION")]
    from: Option<PathBuf>,
    /// Sampling rate of the recorded signals [Hz] (default: 40× the highest unstable frequency).
    #[arg(long)]
    fs: Option<f64>,
    /// Envelope window [s] (default: 50 periods of the lowest unstable mode).
    #[arg(long)]
    window: Option<f64>,
    /// Stationary when the last 4 window RMS values lie within this relative spread.
    #[arg(long, default_value_t = 0.005)]
    stationary_tol: f64,
    /// Order Nh of the harmonic set onto which the stationary record is
    /// fitted (`fit.json` in --out: a start for `squeal solve --from-fit`,
    /// with the record's fundamentals; at most 16).
    #[arg(long, default_value_t = 3, value_name = "NH")]
    fit_nh: usize,
    /// Dofs written to the CSV and figures, comma separated (default: the first contact's).
    #[arg(long, value_delimiter = ',')]
    dofs: Vec<usize>,
    /// Write the results as JSON to FILE (default with --out: DIR/integrate.json).
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Write JSON, the stationary signals (CSV), PSD and limit-cycle figures into DIR.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Serialize)]
struct Output<'a> {
    squeal_version: &'static str,
    command: &'static str,
    model: String,
    mu: f64,
    method: Method,
    stationary: bool,
    t_steady: f64,
    t_end: f64,
    steps: usize,
    rejected_steps: usize,
    rhs_evaluations: usize,
    wall_time_s: f64,
    fs: f64,
    /// Where the integration started: the perturbed static equilibrium, or
    /// a steady state (`--from`).
    started_from: String,
    #[serde(flatten)]
    response: &'a ResponseSummary,
    envelope: &'a [f64],
    signals: Signals,
    initial_state: &'a State,
    final_state: &'a State,
}

/// The stationary record of chosen dofs (for `squeal compare` figures).
#[derive(Serialize, serde::Deserialize)]
pub struct Signals {
    pub dofs: Vec<usize>,
    pub t0: f64,
    pub fs: f64,
    pub u: Vec<Vec<f64>>,
    pub v: Vec<Vec<f64>>,
}

/// `fit.json`: the stationary record fitted onto the harmonic set of its
/// fundamentals, in the fields of a solution file that `squeal solve
/// --from-fit` reads (docs/results.md).
#[derive(Serialize)]
struct FitFile<'a> {
    squeal_version: &'static str,
    command: &'static str,
    source: &'static str,
    model: String,
    mu: f64,
    p: usize,
    nh: usize,
    n_tau: usize,
    unstable_modes: usize,
    frequencies_hz: &'a [f64],
    /// ‖u − fit‖ / ‖u − mean u‖ over the nonlinear dofs.
    fit_residual: f64,
    /// Whether the record was stationary.
    stationary: bool,
    coefficients: &'a squeal::harmonic_balance::Coefficients,
}

fn positive(name: &str, v: Option<f64>) -> Result<(), Failure> {
    match v {
        Some(x) if !(x.is_finite() && x > 0.0) => Err(Failure::bad_input(anyhow::anyhow!(
            "--{name} {x}: give a positive number"
        ))),
        _ => Ok(()),
    }
}

pub fn run(a: IntegrateArgs) -> CmdResult {
    for (n, v) in [
        ("t-end", a.t_end),
        ("rtol", Some(a.rtol)),
        ("atol", a.atol),
        ("dt", a.dt),
        ("perturbation", a.perturbation),
        ("fs", a.fs),
        ("window", a.window),
    ] {
        positive(n, v)?;
    }
    if !(1..=16).contains(&a.fit_nh) {
        return Err(Failure::bad_input(anyhow::anyhow!(
            "--fit-nh {}: give 1 … 16 (the harmonic set of Nh = {} has too many rows to fit)",
            a.fit_nh,
            a.fit_nh
        )));
    }
    if !(0.0..=1.0).contains(&a.rho_inf) {
        return Err(Failure::bad_input(anyhow::anyhow!(
            "--rho-inf {}: must be in [0, 1]",
            a.rho_inf
        )));
    }
    let model = a.source.load()?;
    // The solution to start on (its μ is the default, and the only one
    // accepted: on another μ it is not a steady state).
    let from = match &a.from {
        None => None,
        Some(path) => {
            let sol = super::solve_cmd::read_warm(path, &Default::default(), model.dofs())?;
            if let (Some(m), Some(s)) = (a.mu, sol.mu) {
                if (m - s).abs() > 1e-12 * s.abs().max(1.0) {
                    return Err(Failure::bad_input(anyhow::anyhow!(
                        "--mu {m}: {} was solved at μ = {s}\n  fix: omit --mu or give --mu {s}",
                        path.display()
                    )));
                }
            }
            Some((path, sol.previous.warm, sol.mu))
        }
    };
    let mu = a.mu.or(from.as_ref().and_then(|f| f.2)).unwrap_or(model.mu);
    if !(mu.is_finite() && mu >= 0.0) {
        return Err(Failure::bad_input(anyhow::anyhow!(
            "--mu {mu}: the friction coefficient must be ≥ 0"
        )));
    }
    if let Some(&d) = a.dofs.iter().find(|&&d| d >= model.dofs()) {
        return Err(Failure::bad_input(anyhow::anyhow!(
            "--dofs: dof {d} is out of range (the model has dofs 0..{})",
            model.dofs() - 1
        )));
    }
    let start = perturbed_start(&model, mu, a.perturbation)
        .map_err(|e| Failure::not_converged(anyhow::anyhow!(e)))?;
    let start = match &from {
        None => start,
        Some((path, sol, _)) => {
            let omega: Vec<f64> = sol
                .frequencies_hz
                .iter()
                .map(|f| 2.0 * std::f64::consts::PI * f)
                .collect();
            // read_warm has checked the dofs against the model.
            on_steady_state(start, &sol.coefficients, &omega).ok_or_else(|| {
                Failure::bad_input(anyhow::anyhow!("{}: not a state of this model", path.display()))
            })?
        }
    };
    let started_from = match &from {
        None => "the perturbed static equilibrium".to_string(),
        Some((path, ..)) => format!("the steady state in {}", path.display()),
    };
    if !start.unstable && !a.quiet {
        println!("note: no unstable mode at μ = {mu}: the response decays to the static equilibrium");
    }
    let (freqs, amp) = (start.frequencies_hz.clone(), start.amplitude);
    let f_lo = freqs.iter().copied().fold(f64::INFINITY, f64::min);
    let f_hi = freqs.iter().copied().fold(0.0, f64::max);
    let opt = RunOptions {
        method: match a.method {
            MethodArg::Rk => Method::RungeKutta,
            MethodArg::Implicit => Method::Implicit,
        },
        t_end: a.t_end.unwrap_or(1000.0 / f_lo),
        fixed_end: a.fixed_end,
        rtol: a.rtol,
        atol: a.atol.unwrap_or(1e-3 * a.rtol * amp),
        omega_ref: 2.0 * std::f64::consts::PI * f_hi,
        dt: a.dt.unwrap_or(1.0 / (200.0 * f_hi)),
        rho_inf: a.rho_inf,
        fs: a.fs.unwrap_or(40.0 * f_hi),
        window: a.window.unwrap_or(50.0 / f_lo),
        stationary_windows: 4,
        stationary_tol: a.stationary_tol,
        monitor: model.nonlinear_dof_list(),
    };
    let sys = SecondOrderSystem::from_model(&model, mu)
        .ok_or_else(|| Failure::bad_input(anyhow::anyhow!("the mass matrix is singular")))?;
    if !a.quiet {
        println!(
            "integrating {} at μ = {mu} ({:?}): unstable modes at {} Hz, from {}, up to t = {:.4} s",
            a.source.describe(),
            opt.method,
            freqs
                .iter()
                .map(|f| format!("{f:.2}"))
                .collect::<Vec<_>>()
                .join(", "),
            if from.is_some() {
                started_from.clone()
            } else {
                format!("{started_from} (perturbation {amp:.3e} m)")
            },
            opt.t_end
        );
    }
    let bar = if a.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(1000)
    };
    bar.set_style(
        ProgressStyle::with_template("  {bar:40} t = {msg} s  [{elapsed_precise}, {eta} left]")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let t_end = opt.t_end;
    let run = integrate(&sys, &start.u_static, &start.u0, &start.v0, &opt, &mut |t| {
        bar.set_position((1000.0 * t / t_end) as u64);
        bar.set_message(format!("{t:.4}"));
    })
    .map_err(|e| Failure::not_converged(anyhow::anyhow!(e)))?;
    bar.finish_and_clear();
    let summary = summarize(&run.u, &run.v, run.fs, 12);
    let dofs = if a.dofs.is_empty() {
        model
            .contacts
            .first()
            .map(|c| c.dofs())
            .unwrap_or_else(|| vec![0])
    } else {
        a.dofs.clone()
    };
    let signals = Signals {
        dofs: dofs.clone(),
        t0: run.t_steady,
        fs: run.fs,
        u: dofs.iter().map(|&d| run.u[d].clone()).collect(),
        v: dofs.iter().map(|&d| run.v[d].clone()).collect(),
    };
    let out = Output {
        squeal_version: env!("CARGO_PKG_VERSION"),
        command: "integrate",
        model: a.source.describe(),
        mu,
        method: opt.method,
        stationary: run.stationary,
        t_steady: run.t_steady,
        t_end: run.last.t,
        steps: run.steps,
        rejected_steps: run.rejected,
        rhs_evaluations: run.evaluations,
        wall_time_s: run.wall_time_s,
        fs: run.fs,
        started_from: started_from.clone(),
        response: &summary,
        envelope: &run.envelope,
        signals,
        initial_state: &run.initial,
        final_state: &run.last,
    };
    if !a.quiet {
        println!(
            "  {} at t = {:.4} s after {} steps ({} rejected) in {:.3} s; record from t = {:.4} s",
            if run.stationary {
                "stationary"
            } else {
                "NOT stationary"
            },
            run.last.t,
            run.steps,
            run.rejected,
            run.wall_time_s,
            run.t_steady
        );
        println!(
            "  fundamentals [Hz]: {}",
            summary
                .frequencies_hz
                .iter()
                .map(|f| format!("{f:.4}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let r = summary.reference_dof;
        println!(
            "  dof {r}: rms {:.4e} m, peak {:.4e} m (about the mean {:.4e} m)",
            summary.rms[r], summary.peak[r], summary.mean[r]
        );
    }
    write_result(a.json.as_deref(), a.out.as_deref(), "integrate.json", &out)?;
    if let Some(dir) = &a.out {
        let nl = model.nonlinear_dof_list();
        let fit = fit_record(&run.u, run.fs, &summary.frequencies_hz, a.fit_nh, &nl)
            .filter(|f| f.residual.is_finite() && f.coefficients.validate(f.frequencies_hz.len()).is_ok());
        match fit {
            None => {
                // No fit of this record: an older one must not stand for it.
                let old = dir.join("fit.json");
                if old.exists() {
                    std::fs::remove_file(&old)
                        .map_err(|e| Failure::io(anyhow::anyhow!("cannot remove {}: {e}", old.display())))?;
                }
                if !a.quiet {
                    println!(
                        "  no fit.json: the record has no fundamental or is too short for Nh = {}",
                        a.fit_nh
                    );
                }
            }
            Some(fit) => {
                if !a.quiet {
                    println!(
                        "  fitted on p = {}, Nh = {}: {:.2} % of the vibration unexplained (fit.json)",
                        fit.frequencies_hz.len(),
                        a.fit_nh,
                        100.0 * fit.residual
                    );
                }
                let file = FitFile {
                    squeal_version: env!("CARGO_PKG_VERSION"),
                    command: "integrate",
                    source:
                        "least-squares fit of the stationary record onto the harmonic set of its fundamentals",
                    model: a.source.describe(),
                    mu,
                    p: fit.frequencies_hz.len(),
                    nh: a.fit_nh,
                    n_tau: default_n_tau(a.fit_nh),
                    unstable_modes: freqs.len(),
                    frequencies_hz: &fit.frequencies_hz,
                    fit_residual: fit.residual,
                    stationary: run.stationary,
                    coefficients: &fit.coefficients,
                };
                write_result(None, Some(dir), "fit.json", &file)?;
            }
        }
        write_signals(dir, &run, &dofs)?;
        figures(dir, &run, &dofs, &summary).map_err(Failure::io)?;
        if !a.quiet {
            println!("wrote {}", dir.display());
        }
    }
    if !run.stationary && !a.fixed_end {
        return Err(Failure::not_converged(anyhow::anyhow!(
            "the response did not become stationary by t = {:.4} s (results written with \"stationary\": false); raise --t-end",
            run.last.t
        )));
    }
    Ok(())
}

fn write_signals(dir: &std::path::Path, run: &Run, dofs: &[usize]) -> Result<(), Failure> {
    let mut header = vec!["t".to_string()];
    header.extend(dofs.iter().map(|d| format!("u{d}")));
    header.extend(dofs.iter().map(|d| format!("v{d}")));
    let n = run.u.first().map_or(0, Vec::len);
    let rows: Vec<Vec<f64>> = (0..n)
        .map(|k| {
            let mut r = vec![run.t_steady + k as f64 / run.fs];
            r.extend(dofs.iter().map(|&d| run.u[d][k]));
            r.extend(dofs.iter().map(|&d| run.v[d][k]));
            r
        })
        .collect();
    write_csv(&dir.join("signals.csv"), &header, &rows)
}

fn figures(dir: &std::path::Path, run: &Run, dofs: &[usize], s: &ResponseSummary) -> anyhow::Result<()> {
    let n = run.u.first().map_or(0, Vec::len);
    let df =
        (s.frequencies_hz.iter().copied().fold(f64::INFINITY, f64::min) / 20.0).max(run.fs / n as f64 * 4.0);
    let mut psd = Panel::new(
        "Power spectral density (Welch, Hann, 50 % overlap)",
        "frequency [Hz]",
        "PSD [m²/Hz]",
    );
    psd.log_y = true;
    let mut cycles = Panel::new(
        "Limit cycles (stationary part)",
        "displacement about the mean [m]",
        "velocity [m/s]",
    );
    let fmax = s.lines.iter().map(|l| l.frequency_hz).fold(0.0, f64::max) * 1.3;
    for (c, &d) in dofs.iter().enumerate() {
        if let Some(series) = psd_series(&run.u[d], run.fs, df, fmax.max(1.0)) {
            psd.series
                .push(series.label(format!("dof {d}")).color(Color::Palette(c)));
        }
        let mean = s.mean[d];
        cycles.series.push(
            Series::new(run.u[d].iter().map(|x| x - mean).collect(), run.v[d].clone())
                .label(format!("dof {d}"))
                .color(Color::Palette(c))
                .width(1),
        );
    }
    plot::save(&Figure::stacked(vec![psd], 1100, 520), &dir.join("psd"))?;
    plot::save(
        &Figure::stacked(vec![cycles], 900, 800),
        &dir.join("limit_cycles"),
    )?;
    Ok(())
}
