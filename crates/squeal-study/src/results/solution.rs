//! A solution read as the start of a harmonic balance or a time
//! integration: a `solve.json`, a sweep point or a time record's `fit.json`.

use std::path::Path;

use serde::Deserialize;
use squeal_core::harmonics::Coefficients;
use squeal_hb::continuation::Previous;
use squeal_hb::steady_state::{default_n_tau, WarmStart};

use super::{read_text, FitFile, ResultFileError, SolveFile, SweepPointFile};

/// What to give instead of a file that is not a solution.
const FIX: &str = "give a solve.json, a sweep point (points/NNN.json) or a fit.json";

/// A file that holds every dof's coefficients of a steady state.
#[derive(Clone, Debug)]
pub enum SolutionFile {
    Solve(Box<SolveFile>),
    SweepPoint(SweepPointFile),
    Fit(FitFile),
}

/// What a start is made of, whichever file it came from.
struct Parts {
    coefficients: Option<Coefficients>,
    frequencies_hz: Vec<f64>,
    n_tau: usize,
    unstable_modes: usize,
    mu: f64,
    nh: Option<usize>,
    stationary: Option<bool>,
}

/// A checked start: the predictor and what the file says about itself.
#[derive(Clone, Debug)]
pub struct StartFile {
    pub previous: Previous,
    /// The μ it was solved or integrated at.
    pub mu: f64,
    /// Its harmonic order, when the file says.
    pub nh: Option<usize>,
    /// Whether its record was stationary (a fit).
    pub stationary: Option<bool>,
}

impl SolutionFile {
    /// Reads `path` as whichever of the three it is.
    pub fn read(path: &Path) -> Result<Self, ResultFileError> {
        let text = read_text(path)?;
        let parse = |source| ResultFileError::Parse {
            path: path.to_path_buf(),
            what: "solution",
            fix: FIX,
            source,
        };
        let value: serde_json::Value = serde_json::from_str(&text).map_err(parse)?;
        match SolveFile::deserialize(&value) {
            Ok(f) => Ok(SolutionFile::Solve(Box::new(f))),
            Err(first) => SweepPointFile::deserialize(&value)
                .map(SolutionFile::SweepPoint)
                .or_else(|_| FitFile::deserialize(&value).map(SolutionFile::Fit))
                .map_err(|_| parse(first)),
        }
    }

    fn solved(&self) -> bool {
        match self {
            SolutionFile::Solve(f) => f.converged,
            SolutionFile::SweepPoint(p) => p.solved(),
            SolutionFile::Fit(_) => true,
        }
    }

    fn parts(self) -> Parts {
        match self {
            SolutionFile::Solve(f) => Parts {
                coefficients: Some(f.coefficients),
                frequencies_hz: f.frequencies_hz,
                n_tau: f.n_tau,
                unstable_modes: f.unstable_modes,
                mu: f.mu,
                nh: Some(f.nh),
                stationary: None,
            },
            SolutionFile::SweepPoint(p) => Parts {
                coefficients: p.coefficients,
                frequencies_hz: p.frequencies_hz,
                n_tau: p.n_tau,
                unstable_modes: p.unstable_modes,
                mu: p.mu,
                nh: None,
                stationary: None,
            },
            SolutionFile::Fit(f) => Parts {
                coefficients: Some(f.coefficients),
                frequencies_hz: f.frequencies_hz,
                n_tau: f.n_tau,
                unstable_modes: f.unstable_modes,
                mu: f.mu,
                nh: Some(f.nh),
                stationary: Some(f.stationary),
            },
        }
    }

    /// The start of a solve at harmonic order `nh` (Nτ at least the
    /// settings' `n_tau`, the file's and the default for `nh`) of a model of
    /// `dofs` dofs, read from `path`: refused when it is not a solved point,
    /// its coefficients do not fit its fundamentals, or they are of another
    /// model's dofs.
    pub fn start(
        self,
        path: &Path,
        nh: usize,
        n_tau: Option<usize>,
        dofs: usize,
    ) -> Result<StartFile, ResultFileError> {
        if !self.solved() {
            return Err(ResultFileError::invalid(
                path,
                "converged",
                "is false: a warm start needs a solved point",
            ));
        }
        let Parts {
            coefficients,
            frequencies_hz,
            n_tau: file_n_tau,
            unstable_modes,
            mu,
            nh: file_nh,
            stationary,
        } = self.parts();
        let coefficients =
            coefficients.ok_or_else(|| ResultFileError::invalid(path, "coefficients", "missing"))?;
        check_solution(path, &coefficients, &frequencies_hz)?;
        if coefficients.dofs() != dofs {
            return Err(ResultFileError::invalid_fix(
                path,
                "coefficients",
                format!("has {} dofs, the model {dofs}", coefficients.dofs()),
                "give a solution or fit of this model",
            ));
        }
        Ok(StartFile {
            previous: Previous {
                warm: WarmStart {
                    coefficients,
                    frequencies_hz,
                    n_tau: file_n_tau.max(n_tau.unwrap_or(0)).max(default_n_tau(nh)),
                },
                unstable_modes,
            },
            mu,
            nh: file_nh,
            stationary,
        })
    }
}

/// The coefficients of a solution fit its fundamentals, which are positive.
pub fn check_solution(path: &Path, c: &Coefficients, frequencies_hz: &[f64]) -> Result<(), ResultFileError> {
    c.validate(frequencies_hz.len())
        .map_err(|e| ResultFileError::invalid(path, "coefficients", e.to_string()))?;
    if frequencies_hz.is_empty() || frequencies_hz.iter().any(|f| !(f.is_finite() && *f > 0.0)) {
        return Err(ResultFileError::invalid(
            path,
            "frequencies_hz",
            "must be positive",
        ));
    }
    Ok(())
}
