//! `squeal integrate`: time integration of the full model to its stationary
//! state, with spectra, lines, amplitudes and limit cycles.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use squeal::integrate::{fit_of, integrate, write_integration, IntegrateError, IntegrateRequest, Integrated};
use squeal::time_integration::generalized_alpha::NewtonSystem;
use squeal::time_integration::Method;

use super::errors::{file_failure, flag};
use super::source::ModelSource;
use super::{CmdResult, Failure};

#[derive(Clone, Copy, ValueEnum, Debug)]
pub enum MethodArg {
    /// Dormand–Prince 5(4), adaptive, dense output.
    Rk,
    /// Generalized-α, fixed step, Newton with the exact tangent.
    Implicit,
}

#[derive(Clone, Copy, ValueEnum, Debug)]
pub enum NewtonArg {
    /// Newton on the nonlinear elements' dofs, the linear part factorized once.
    Condensed,
    /// Newton on every dof, the whole Newton matrix refactorized.
    Full,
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
    /// How the implicit scheme solves its Newton equations: on the nonlinear
    /// elements' dofs with the linear part factorized once (condensed), or on
    /// every dof with the whole Newton matrix (full, the reference).
    #[arg(long, value_enum, default_value = "condensed")]
    newton: NewtonArg,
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

impl IntegrateArgs {
    fn request(&self) -> IntegrateRequest {
        IntegrateRequest {
            mu: self.mu,
            t_end: self.t_end,
            method: match self.method {
                MethodArg::Rk => Method::RungeKutta,
                MethodArg::Implicit => Method::Implicit,
            },
            rtol: self.rtol,
            atol: self.atol,
            dt: self.dt,
            rho_inf: self.rho_inf,
            newton: match self.newton {
                NewtonArg::Condensed => NewtonSystem::Condensed,
                NewtonArg::Full => NewtonSystem::Full,
            },
            fixed_end: self.fixed_end,
            perturbation: self.perturbation,
            from: self.from.clone(),
            fs: self.fs,
            window: self.window,
            stationary_tol: self.stationary_tol,
            fit_nh: self.fit_nh,
            dofs: self.dofs.clone(),
        }
    }
}

/// An integration's failure, worded with the flags.
fn failure(e: IntegrateError) -> Failure {
    let msg = match &e {
        IntegrateError::NotPositive { field, value } => {
            format!("{} {value}: give a positive number", flag(field))
        }
        IntegrateError::FitOrder { nh } => format!(
            "--fit-nh {nh}: give 1 … {} (the harmonic set of Nh = {nh} has too many rows to fit)",
            squeal::integrate::MAX_FIT_NH
        ),
        IntegrateError::RhoInf(r) => format!("--rho-inf {r}: must be in [0, 1]"),
        IntegrateError::Friction(mu) => format!("--mu {mu}: the friction coefficient must be ≥ 0"),
        IntegrateError::Dof { .. } => format!("--dofs: {e}"),
        IntegrateError::OtherMu { mu, path, solved } => format!(
            "--mu {mu}: {} was solved at μ = {solved}\n  fix: omit --mu or give --mu {solved}",
            path.display()
        ),
        IntegrateError::File(f) if f.is_bad_input() => return Failure::bad_input(anyhow::anyhow!("{f}")),
        IntegrateError::Integration(squeal::time_integration::IntegrationError::StepUnderflow { .. }) => {
            return Failure::not_converged(anyhow::anyhow!("{e} (--method implicit)"))
        }
        IntegrateError::Start(_) | IntegrateError::Integration(_) => return Failure::not_converged(e),
        _ => e.to_string(),
    };
    if e.is_bad_input() {
        Failure::bad_input(anyhow::anyhow!(msg))
    } else {
        Failure::io(anyhow::anyhow!(msg))
    }
}

pub fn run(a: IntegrateArgs) -> CmdResult {
    let req = a.request();
    let model = a.source.load()?;
    let quiet = a.quiet;
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(1000)
    };
    bar.set_style(
        ProgressStyle::with_template("  {bar:40} t = {msg} s  [{elapsed_precise}, {eta} left]")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let it = integrate(
        &model,
        &a.source.describe(),
        &req,
        &mut |t, t_end| {
            bar.set_position((1000.0 * t / t_end) as u64);
            bar.set_message(format!("{t:.4}"));
        },
        &mut |line| {
            if !quiet {
                println!("{line}");
            }
        },
    )
    .map_err(failure)?;
    bar.finish_and_clear();
    if !quiet {
        print_summary(&it);
    }
    let fit = a.out.as_ref().and_then(|_| fit_of(&model, &it, req.fit_nh));
    write_integration(&it, fit.as_ref(), a.json.as_deref(), a.out.as_deref()).map_err(file_failure)?;
    if let (Some(dir), false) = (&a.out, quiet) {
        match &fit {
            Some(f) => println!(
                "  fitted on p = {}, Nh = {}: {:.2} % of the vibration unexplained (fit.json)",
                f.p,
                f.nh,
                100.0 * f.fit_residual
            ),
            None => println!(
                "  no fit.json: the record has no fundamental or is too short for Nh = {}",
                req.fit_nh
            ),
        }
        println!("wrote {}", dir.display());
    }
    if !it.finished(&req) {
        return Err(Failure::not_converged(anyhow::anyhow!(
            "the response did not become stationary by t = {:.4} s (results written with \"stationary\": false); raise --t-end",
            it.file.t_end
        )));
    }
    Ok(())
}

fn print_summary(it: &Integrated) {
    let f = &it.file;
    println!(
        "  {} at t = {:.4} s after {} steps ({} rejected) in {:.3} s; record from t = {:.4} s",
        if f.stationary {
            "stationary"
        } else {
            "NOT stationary"
        },
        f.t_end,
        f.steps,
        f.rejected_steps,
        f.wall_time_s,
        f.t_steady
    );
    let s = &f.response;
    println!(
        "  fundamentals [Hz]: {}",
        s.frequencies_hz
            .iter()
            .map(|f| format!("{f:.4}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let r = s.reference_dof;
    println!(
        "  dof {r}: rms {:.4e} m, peak {:.4e} m (about the mean {:.4e} m)",
        s.rms[r], s.peak[r], s.mean[r]
    );
}
