//! `fit.json`: a time integration's stationary record fitted onto the
//! harmonic set of its fundamentals, a start for the harmonic balance.

use std::path::Path;

use serde::{Deserialize, Serialize};
use squeal_core::harmonics::Coefficients;

use super::{read_json, write_json, ResultFileError};

/// `fit.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FitFile {
    pub squeal_version: String,
    pub command: String,
    /// What the coefficients are.
    pub source: String,
    pub model: String,
    pub mu: f64,
    pub p: usize,
    pub nh: usize,
    pub n_tau: usize,
    pub unstable_modes: usize,
    pub frequencies_hz: Vec<f64>,
    /// ‖u − fit‖ / ‖u − mean u‖ over the nonlinear dofs.
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub fit_residual: f64,
    /// Whether the record was stationary.
    pub stationary: bool,
    pub coefficients: Coefficients,
}

impl FitFile {
    /// Reads a `fit.json`.
    pub fn read(path: &Path) -> Result<Self, ResultFileError> {
        read_json(
            path,
            "fit",
            "give the fit.json written by a time integration with an output folder",
        )
    }

    /// Writes it to `path`.
    pub fn write(&self, path: &Path) -> Result<(), ResultFileError> {
        write_json(path, self)
    }
}
