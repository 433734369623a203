//! `stability.json`: the statics and the CEA swept over μ.

use std::path::Path;

use serde::{Deserialize, Serialize};
use squeal_stability::statics::ContactState;
use squeal_stability::{Crossing, SweepResult};

use super::{read_json, write_json, ResultFileError};

/// Which model was analysed.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ModelSummary {
    pub name: String,
    pub source: String,
    pub dofs: usize,
    pub contacts: usize,
}

/// The static equilibrium at the model's nominal μ.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct NominalStatic {
    pub mu: f64,
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub residual: f64,
    pub iterations: usize,
    pub load_steps: usize,
    pub contacts: Vec<ContactState>,
}

/// `stability.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StabilityFile {
    pub squeal_version: String,
    pub command: String,
    pub model: ModelSummary,
    #[serde(flatten)]
    pub result: SweepResult,
    /// Branches unstable somewhere on the grid.
    pub unstable_modes: Vec<usize>,
    pub nominal_static: NominalStatic,
    pub wall_time_s: f64,
}

impl StabilityFile {
    /// Reads a `stability.json`.
    pub fn read(path: &Path) -> Result<Self, ResultFileError> {
        read_json(path, "stability", "give the stability.json of a CEA sweep")
    }

    /// Writes it to `path`.
    pub fn write(&self, path: &Path) -> Result<(), ResultFileError> {
        write_json(path, self)
    }

    /// (μ, frequency \[Hz\], branch) of each onset, ascending in μ.
    pub fn onsets(&self) -> Vec<(f64, f64, usize)> {
        let mut o: Vec<(f64, f64, usize)> = self
            .result
            .hopf
            .iter()
            .filter(|h| h.kind == Crossing::Onset)
            .map(|h| (h.mu, h.frequency_hz, h.mode))
            .collect();
        o.sort_by(|a, b| a.0.total_cmp(&b.0));
        o
    }

    /// Frequencies \[Hz\] of the modes unstable at the grid point nearest `mu`.
    pub fn unstable_at(&self, mu: f64) -> Vec<f64> {
        let grid = &self.result.mu;
        let i = (0..grid.len())
            .min_by(|&a, &b| (grid[a] - mu).abs().total_cmp(&(grid[b] - mu).abs()))
            .unwrap_or(0);
        self.result
            .modes
            .iter()
            .filter(|m| m.real_part.get(i).is_some_and(|re| *re > 0.0))
            .filter_map(|m| m.frequency_hz.get(i).copied())
            .collect()
    }
}
