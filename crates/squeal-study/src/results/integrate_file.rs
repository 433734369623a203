//! `integrate.json`: a time integration, its stationary record summarized.

use std::path::Path;

use serde::{Deserialize, Serialize};
use squeal_time::response::ResponseSummary;
use squeal_time::{Method, State};

use super::{read_json, write_json, ResultFileError};

/// The stationary record of chosen dofs (for the comparison's figures).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Signals {
    pub dofs: Vec<usize>,
    /// Time of the first sample \[s\].
    pub t0: f64,
    /// Sampling rate \[Hz\].
    pub fs: f64,
    /// u\[dof\]\[sample\], v\[dof\]\[sample\] for the dofs above.
    pub u: Vec<Vec<f64>>,
    pub v: Vec<Vec<f64>>,
}

/// `integrate.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct IntegrateFile {
    pub squeal_version: String,
    pub command: String,
    pub model: String,
    pub mu: f64,
    pub method: Method,
    /// Whether the stationarity test passed (at the stop, or over the last
    /// windows when integrated to the end).
    pub stationary: bool,
    /// Start of the recorded stationary stretch \[s\].
    pub t_steady: f64,
    pub t_end: f64,
    pub steps: usize,
    pub rejected_steps: usize,
    pub rhs_evaluations: usize,
    pub wall_time_s: f64,
    pub fs: f64,
    /// Where the integration started: the perturbed static equilibrium, or
    /// a steady state.
    pub started_from: String,
    #[serde(flatten)]
    pub response: ResponseSummary,
    /// Window RMS of the monitored envelope, one per window.
    pub envelope: Vec<f64>,
    pub signals: Signals,
    pub initial_state: State,
    pub final_state: State,
}

impl IntegrateFile {
    /// Reads an `integrate.json`.
    pub fn read(path: &Path) -> Result<Self, ResultFileError> {
        read_json(
            path,
            "integrate result",
            "give the integrate.json written by `squeal integrate`",
        )
    }

    /// Writes it to `path`.
    pub fn write(&self, path: &Path) -> Result<(), ResultFileError> {
        write_json(path, self)
    }

    /// (max − min) / mean of the window RMS over the whole integration (NaN
    /// without windows).
    pub fn envelope_spread(&self) -> f64 {
        let env = &self.envelope;
        if env.is_empty() {
            return f64::NAN;
        }
        let (lo, hi) = env.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
        let mean = env.iter().sum::<f64>() / env.len() as f64;
        (hi - lo) / mean
    }
}
