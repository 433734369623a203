//! A time integration as a result: from the perturbed static equilibrium or
//! from a steady state, to the stationary state or to a fixed end; its
//! record summarized (`integrate.json`), fitted onto the harmonic set of its
//! fundamentals (`fit.json`, a start for the harmonic balance), and written
//! as signals and figures.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use squeal_core::model::Model;
use squeal_core::SecondOrderSystem;
use squeal_hb::steady_state::default_n_tau;
use squeal_time::generalized_alpha::NewtonSystem;
use squeal_time::record_fit::fit_record;
use squeal_time::response::{summarize, ResponseSummary};
use squeal_time::{
    integrate as run_integration, on_steady_state, perturbed_start, IntegrationError, Method, Run,
    RunOptions, Start, StartError,
};

use crate::report::plot::{self, Color, Figure, Panel, Series};
use crate::report::spectra::psd_series;
use crate::results::{write_csv, FitFile, IntegrateFile, ResultFileError, Signals, SolutionFile, VERSION};

/// The largest harmonic order of a record's fit.
pub const MAX_FIT_NH: usize = 16;

/// A time integration; `None` takes the default named on each field.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IntegrateRequest {
    /// Friction coefficient (default: the start solution's, else the model's).
    pub mu: Option<f64>,
    /// Cap on simulated time \[s\] (default: 1000 periods of the lowest unstable mode).
    pub t_end: Option<f64>,
    pub method: Method,
    /// Relative tolerance (Runge–Kutta).
    pub rtol: f64,
    /// Absolute tolerance on displacements \[m\] (Runge–Kutta; velocities use
    /// atol·ω; default 1e-3·rtol·perturbation).
    pub atol: Option<f64>,
    /// Step of the implicit scheme \[s\] (default: 1/200 of the shortest unstable period).
    pub dt: Option<f64>,
    /// Spectral radius at infinity of the implicit scheme, in [0, 1].
    pub rho_inf: f64,
    /// How the implicit scheme solves its Newton equations.
    #[serde(default)]
    pub newton: NewtonSystem,
    /// Integrate exactly to `t_end`, without the stationarity stop.
    pub fixed_end: bool,
    /// Amplitude \[m\] of the initial perturbation along the unstable modes
    /// (default: 1e-3 of the largest static penetration).
    pub perturbation: Option<f64>,
    /// Start on this steady state (a solve.json, sweep point or fit.json)
    /// instead of the perturbed equilibrium.
    pub from: Option<PathBuf>,
    /// Sampling rate of the record \[Hz\] (default: 40× the highest unstable frequency).
    pub fs: Option<f64>,
    /// Envelope window \[s\] (default: 50 periods of the lowest unstable mode).
    pub window: Option<f64>,
    /// Stationary when the last 4 window RMS values lie within this relative spread.
    pub stationary_tol: f64,
    /// Order of the harmonic set the record is fitted onto (1 … [`MAX_FIT_NH`]).
    pub fit_nh: usize,
    /// Dofs of the signals, CSV and figures (default: the first contact's).
    pub dofs: Vec<usize>,
}

impl Default for IntegrateRequest {
    fn default() -> Self {
        IntegrateRequest {
            mu: None,
            t_end: None,
            method: Method::RungeKutta,
            rtol: 1e-7,
            atol: None,
            dt: None,
            rho_inf: 1.0,
            newton: NewtonSystem::Condensed,
            fixed_end: false,
            perturbation: None,
            from: None,
            fs: None,
            window: None,
            stationary_tol: 0.005,
            fit_nh: 3,
            dofs: Vec::new(),
        }
    }
}

/// Why an integration could not be run.
#[derive(Debug, thiserror::Error)]
pub enum IntegrateError {
    /// A setting that must be positive (its field name in [`IntegrateRequest`]).
    #[error("{field} = {value}: give a positive number")]
    NotPositive { field: &'static str, value: f64 },
    #[error(
        "fit order {nh}: give 1 … {MAX_FIT_NH} (the harmonic set of Nh = {nh} has too many rows to fit)"
    )]
    FitOrder { nh: usize },
    #[error("ρ∞ = {0}: must be in [0, 1]")]
    RhoInf(f64),
    #[error("μ = {0}: the friction coefficient must be ≥ 0")]
    Friction(f64),
    #[error("dof {dof} is out of range (the model has dofs 0..{})", dofs - 1)]
    Dof { dof: usize, dofs: usize },
    /// The start solution is of another μ.
    #[error("μ = {mu}: {} was solved at μ = {solved}", path.display())]
    OtherMu { mu: f64, path: PathBuf, solved: f64 },
    #[error("{}: not a state of this model", path.display())]
    NotAState { path: PathBuf },
    #[error(transparent)]
    File(#[from] ResultFileError),
    #[error("the mass matrix is singular")]
    SingularMass,
    /// The statics or the CEA of the start failed.
    #[error(transparent)]
    Start(#[from] StartError),
    /// The integrator failed.
    #[error(transparent)]
    Integration(#[from] IntegrationError),
}

impl IntegrateError {
    /// Whether the input is at fault (else the numerics).
    pub fn is_bad_input(&self) -> bool {
        match self {
            IntegrateError::Start(_) | IntegrateError::Integration(_) => false,
            IntegrateError::File(e) => e.is_bad_input(),
            _ => true,
        }
    }
}

/// An integration and what it produced.
pub struct Integrated {
    /// What `integrate.json` holds.
    pub file: IntegrateFile,
    /// The whole run (every dof's record).
    pub run: Run,
    /// The dofs of the signals.
    pub dofs: Vec<usize>,
    /// The modes perturbed at the start: the unstable ones, or the lowest
    /// when none is.
    pub start_modes: usize,
    /// Whether they are unstable (else the response decays).
    pub unstable: bool,
}

impl Integrated {
    /// Stationary, or integrated to a fixed end as asked.
    pub fn finished(&self, req: &IntegrateRequest) -> bool {
        self.file.stationary || req.fixed_end
    }
}

fn check(req: &IntegrateRequest) -> Result<(), IntegrateError> {
    for (field, v) in [
        ("t_end", req.t_end),
        ("rtol", Some(req.rtol)),
        ("atol", req.atol),
        ("dt", req.dt),
        ("perturbation", req.perturbation),
        ("fs", req.fs),
        ("window", req.window),
    ] {
        if let Some(x) = v.filter(|x| !(x.is_finite() && *x > 0.0)) {
            return Err(IntegrateError::NotPositive { field, value: x });
        }
    }
    if !(1..=MAX_FIT_NH).contains(&req.fit_nh) {
        return Err(IntegrateError::FitOrder { nh: req.fit_nh });
    }
    if !(0.0..=1.0).contains(&req.rho_inf) {
        return Err(IntegrateError::RhoInf(req.rho_inf));
    }
    Ok(())
}

/// Integrates `model` (described as `model_name`) as `req` asks; `on_time`
/// hears the simulated time as it advances and the end it runs to,
/// `progress` a line on the start.
pub fn integrate(
    model: &Model,
    model_name: &str,
    req: &IntegrateRequest,
    on_time: &mut dyn FnMut(f64, f64),
    progress: &mut dyn FnMut(&str),
) -> Result<Integrated, IntegrateError> {
    check(req)?;
    let (mu, start, from) = initial_state(model, req)?;
    let started_from = match &from {
        None => "the perturbed static equilibrium".to_string(),
        Some(path) => format!("the steady state in {}", path.display()),
    };
    if !start.unstable {
        progress(&format!(
            "note: no unstable mode at μ = {mu}: the response decays to the static equilibrium"
        ));
    }
    let opt = options(model, req, &start.frequencies_hz, start.amplitude);
    let sys = SecondOrderSystem::from_model(model, mu).ok_or(IntegrateError::SingularMass)?;
    progress(&format!(
        "integrating {model_name} at μ = {mu} ({:?}): unstable modes at {} Hz, from {}, up to t = {:.4} s",
        opt.method,
        start
            .frequencies_hz
            .iter()
            .map(|f| format!("{f:.2}"))
            .collect::<Vec<_>>()
            .join(", "),
        if from.is_some() {
            started_from.clone()
        } else {
            format!("{started_from} (perturbation {:.3e} m)", start.amplitude)
        },
        opt.t_end
    ));
    let t_end = opt.t_end;
    let run = run_integration(&sys, &start.u_static, &start.u0, &start.v0, &opt, &mut |t| {
        on_time(t, t_end)
    })?;
    let dofs = if req.dofs.is_empty() {
        model
            .contacts
            .first()
            .map(|c| c.dofs())
            .unwrap_or_else(|| vec![0])
    } else {
        req.dofs.clone()
    };
    let file = record(model_name, mu, opt.method, &run, &dofs, started_from);
    Ok(Integrated {
        file,
        run,
        dofs,
        start_modes: start.frequencies_hz.len(),
        unstable: start.unstable,
    })
}

/// μ and the state the integration starts from: the perturbed equilibrium,
/// or the steady state of `req.from` (whose μ is the default, and the only
/// one accepted: at another μ it is not a steady state), with its path.
fn initial_state(
    model: &Model,
    req: &IntegrateRequest,
) -> Result<(f64, Start, Option<PathBuf>), IntegrateError> {
    let from = match &req.from {
        None => None,
        Some(path) => {
            let sol = SolutionFile::read(path)?.start(path, 3, None, model.dofs())?;
            if let Some(m) = req
                .mu
                .filter(|m| (m - sol.mu).abs() > 1e-12 * sol.mu.abs().max(1.0))
            {
                return Err(IntegrateError::OtherMu {
                    mu: m,
                    path: path.clone(),
                    solved: sol.mu,
                });
            }
            Some((path, sol.previous.warm, sol.mu))
        }
    };
    let mu = req.mu.or(from.as_ref().map(|f| f.2)).unwrap_or(model.mu);
    if !(mu.is_finite() && mu >= 0.0) {
        return Err(IntegrateError::Friction(mu));
    }
    if let Some(&dof) = req.dofs.iter().find(|&&d| d >= model.dofs()) {
        return Err(IntegrateError::Dof {
            dof,
            dofs: model.dofs(),
        });
    }
    let start = perturbed_start(model, mu, req.perturbation)?;
    let Some((path, sol, _)) = from else {
        return Ok((mu, start, None));
    };
    let omega: Vec<f64> = sol
        .frequencies_hz
        .iter()
        .map(|f| 2.0 * std::f64::consts::PI * f)
        .collect();
    let start = on_steady_state(start, &sol.coefficients, &omega)
        .ok_or_else(|| IntegrateError::NotAState { path: path.clone() })?;
    Ok((mu, start, Some(path.clone())))
}

/// `integrate.json` of the run, its record summarized, the signals of `dofs`.
fn record(
    model_name: &str,
    mu: f64,
    method: Method,
    run: &Run,
    dofs: &[usize],
    started_from: String,
) -> IntegrateFile {
    IntegrateFile {
        squeal_version: VERSION.into(),
        command: "integrate".into(),
        model: model_name.into(),
        mu,
        method,
        stationary: run.stationary,
        t_steady: run.t_steady,
        t_end: run.last.t,
        steps: run.steps,
        rejected_steps: run.rejected,
        rhs_evaluations: run.evaluations,
        wall_time_s: run.wall_time_s,
        fs: run.fs,
        started_from,
        response: summarize(&run.u, &run.v, run.fs, 12),
        envelope: run.envelope.clone(),
        signals: Signals {
            dofs: dofs.to_vec(),
            t0: run.t_steady,
            fs: run.fs,
            u: dofs.iter().map(|&d| run.u[d].clone()).collect(),
            v: dofs.iter().map(|&d| run.v[d].clone()).collect(),
        },
        initial_state: run.initial.clone(),
        final_state: run.last.clone(),
    }
}

/// The run's options from the request and the start's modes (`freqs` [Hz],
/// perturbation `amp` [m]).
fn options(model: &Model, req: &IntegrateRequest, freqs: &[f64], amp: f64) -> RunOptions {
    let f_lo = freqs.iter().copied().fold(f64::INFINITY, f64::min);
    let f_hi = freqs.iter().copied().fold(0.0, f64::max);
    RunOptions {
        method: req.method,
        t_end: req.t_end.unwrap_or(1000.0 / f_lo),
        fixed_end: req.fixed_end,
        rtol: req.rtol,
        atol: req.atol.unwrap_or(1e-3 * req.rtol * amp),
        omega_ref: 2.0 * std::f64::consts::PI * f_hi,
        dt: req.dt.unwrap_or(1.0 / (200.0 * f_hi)),
        rho_inf: req.rho_inf,
        newton: req.newton,
        fs: req.fs.unwrap_or(40.0 * f_hi),
        window: req.window.unwrap_or(50.0 / f_lo),
        stationary_windows: 4,
        stationary_tol: req.stationary_tol,
        monitor: model.nonlinear_dof_list(),
    }
}

/// The record of `it` fitted by least squares onto the harmonic set of
/// order `nh` of its fundamentals (`fit.json`), when it has one: the
/// residual is measured over the nonlinear dofs.
pub fn fit_of(model: &Model, it: &Integrated, nh: usize) -> Option<FitFile> {
    let (run, f) = (&it.run, &it.file);
    let nl = model.nonlinear_dof_list();
    let fit = fit_record(&run.u, run.fs, &f.response.frequencies_hz, nh, &nl)
        .filter(|f| f.residual.is_finite() && f.coefficients.validate(f.frequencies_hz.len()).is_ok())?;
    Some(FitFile {
        squeal_version: VERSION.into(),
        command: "integrate".into(),
        source: "least-squares fit of the stationary record onto the harmonic set of its fundamentals".into(),
        model: f.model.clone(),
        mu: f.mu,
        p: fit.frequencies_hz.len(),
        nh,
        n_tau: default_n_tau(nh),
        unstable_modes: it.start_modes,
        frequencies_hz: fit.frequencies_hz,
        fit_residual: fit.residual,
        stationary: f.stationary,
        coefficients: fit.coefficients,
    })
}

/// Writes `integrate.json` to `json`, and with an output folder `out` also
/// `fit.json` (`fit`; an older one is removed when the record has none), the
/// stationary signals (`signals.csv`), the PSD and the limit cycles.
pub fn write_integration(
    it: &Integrated,
    fit: Option<&FitFile>,
    json: Option<&Path>,
    out: Option<&Path>,
) -> Result<(), ResultFileError> {
    if let Some(path) = crate::results::result_path(json, out, "integrate.json") {
        it.file.write(&path)?;
    }
    let Some(dir) = out else { return Ok(()) };
    let fit_path = dir.join("fit.json");
    match fit {
        Some(f) => f.write(&fit_path)?,
        // No fit of this record: an older one must not stand for it.
        None if fit_path.exists() => {
            std::fs::remove_file(&fit_path).map_err(|source| ResultFileError::Write {
                path: fit_path.clone(),
                source,
            })?
        }
        None => {}
    }
    write_signals(&dir.join("signals.csv"), &it.run, &it.dofs)?;
    figures(dir, &it.run, &it.dofs, &it.file.response).map_err(|source| ResultFileError::Figure {
        path: dir.to_path_buf(),
        source,
    })
}

fn write_signals(path: &Path, run: &Run, dofs: &[usize]) -> Result<(), ResultFileError> {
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
    write_csv(path, &header, &rows)
}

fn figures(dir: &Path, run: &Run, dofs: &[usize], s: &ResponseSummary) -> anyhow::Result<()> {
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
