//! One GCHBM steady state as a result: solved from scratch, from a solution
//! at a nearby μ (the continuation step), or from a time integration's fit;
//! written as `solve.json` with its limit-cycle and Floquet figures.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use squeal_core::model::Model;
use squeal_hb::continuation::step;
use squeal_hb::steady_state::{solve_from_record, Settings, SolveError, SteadyState};

use crate::report::steady_state::{limit_cycle_figure, multiplier_figure};
use crate::results::{ResultFileError, SolutionFile, SolveFile, StartFile};

/// What a solve starts from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolveStart {
    /// The CEA's unstable modes (eq. 38) and the mode selection.
    Fresh,
    /// A solution at a nearby μ (a `solve.json` or a sweep point): the
    /// continuation step, solved afresh when the warm result is not kept.
    Warm(PathBuf),
    /// A time integration's `fit.json`: p is the record's number of
    /// fundamentals, the weakest one's growth rate driven to 0 at its
    /// fitted amplitude, then GCHBM.
    FromFit(PathBuf),
}

/// A solve: μ (default: the model's, or the fit's), the settings and the start.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolveRequest {
    pub mu: Option<f64>,
    pub settings: Settings,
    pub start: SolveStart,
}

/// What a start file says about itself that the user should know.
#[derive(Clone, Debug, PartialEq)]
pub enum StartNote {
    /// The fit is of another harmonic order than the solve's.
    OtherNh { path: PathBuf, fit_nh: usize, nh: usize },
    /// The fitted record was not stationary.
    Transient { path: PathBuf },
    /// The record was integrated at another μ than the solve's.
    OtherMu { path: PathBuf, fit_mu: f64, mu: f64 },
}

impl std::fmt::Display for StartNote {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StartNote::OtherNh { path, fit_nh, nh } => write!(
                f,
                "{} was fitted at Nh = {fit_nh}; solving at Nh = {nh} (its rows are looked up by k, missing ones start at 0)",
                path.display()
            ),
            StartNote::Transient { path } => write!(
                f,
                "the record of {} was not stationary: the fit is of a transient",
                path.display()
            ),
            StartNote::OtherMu { path, fit_mu, mu } => write!(
                f,
                "{} was integrated at μ = {fit_mu}; solving at μ = {mu} from it",
                path.display()
            ),
        }
    }
}

/// A steady state and its file.
pub struct Solved {
    /// What `solve.json` holds.
    pub file: SolveFile,
    pub state: SteadyState,
    /// What the start file says about itself that the user should know.
    pub notes: Vec<StartNote>,
}

/// Why a solve could not be run.
#[derive(Debug, thiserror::Error)]
pub enum SolveRunError {
    #[error(transparent)]
    Setup(#[from] SolveError),
    #[error(transparent)]
    Start(#[from] ResultFileError),
}

/// The steady state of `model` (described as `model_name` in the file) for
/// `req`; `progress` receives one line per stage. A solve that does not
/// converge is a result too (`file.converged` false).
pub fn solve(
    model: &Model,
    model_name: &str,
    req: &SolveRequest,
    progress: &mut dyn FnMut(&str),
) -> Result<Solved, SolveRunError> {
    let s = &req.settings;
    let read = |path: &Path| -> Result<StartFile, ResultFileError> {
        SolutionFile::read(path)?.start(path, s.nh, s.n_tau, model.dofs())
    };
    let (ss, warm, restart, notes) = match &req.start {
        SolveStart::FromFit(path) => {
            let fit = read(path)?;
            let mu = req.mu.unwrap_or(fit.mu);
            let notes = fit_notes(path, &fit, s.nh, mu);
            let ss = solve_from_record(model, mu, s, &fit.previous.warm, progress)?;
            (ss, false, None, notes)
        }
        start => {
            let prev = match start {
                SolveStart::Warm(path) => Some(read(path)?.previous),
                _ => None,
            };
            let mu = req.mu.unwrap_or(model.mu);
            let st = step(model, mu, s, prev.as_ref(), progress);
            (st.result?, st.warm, st.restart.map(|r| r.to_string()), Vec::new())
        }
    };
    let file = SolveFile::new(model_name, &ss, s, warm, restart);
    Ok(Solved {
        file,
        state: ss,
        notes,
    })
}

/// What a fit says about itself beyond the solution-file fields.
fn fit_notes(path: &Path, fit: &StartFile, nh: usize, mu: f64) -> Vec<StartNote> {
    let path = path.to_path_buf();
    let mut notes = Vec::new();
    if let Some(fit_nh) = fit.nh.filter(|&n| n != nh) {
        notes.push(StartNote::OtherNh {
            path: path.clone(),
            fit_nh,
            nh,
        });
    }
    if fit.stationary == Some(false) {
        notes.push(StartNote::Transient { path: path.clone() });
    }
    if (fit.mu - mu).abs() > 1e-12 * fit.mu.abs().max(1.0) {
        notes.push(StartNote::OtherMu {
            path,
            fit_mu: fit.mu,
            mu,
        });
    }
    notes
}

/// Writes `solve.json` to `json`, and with an output folder `out` also the
/// limit cycles of the first four contacts and, for a valid cycle, its
/// Floquet multipliers; returns the figures written.
pub fn write_solve(
    solved: &Solved,
    model: &Model,
    json: Option<&Path>,
    out: Option<&Path>,
) -> Result<Vec<PathBuf>, ResultFileError> {
    if let Some(path) = crate::results::result_path(json, out, "solve.json") {
        solved.file.write(&path)?;
    }
    let Some(dir) = out.filter(|_| solved.file.converged) else {
        return Ok(Vec::new());
    };
    let ss = &solved.state;
    let pairs: Vec<(usize, usize, String)> = model
        .contacts
        .iter()
        .enumerate()
        .take(4)
        .map(|(i, c)| (c.pad_tangent, c.pad_normal, format!("contact {i}")))
        .collect();
    let periods = if ss.p == 1 { 1.0 } else { 60.0 };
    let stem = dir.join("limit_cycles");
    let mut files = limit_cycle_figure(
        &ss.coefficients,
        &solved.file.frequencies_hz,
        &pairs,
        periods,
        &stem,
    )
    .map_err(|source| ResultFileError::Figure { path: stem, source })?
    .to_vec();
    if let Some(f) = ss.stability.as_ref().filter(|_| ss.p == 1) {
        let stem = dir.join("floquet");
        files.extend(
            multiplier_figure(f, ss.solution.omega[0], &stem)
                .map_err(|source| ResultFileError::Figure { path: stem, source })?,
        );
    }
    Ok(files)
}
