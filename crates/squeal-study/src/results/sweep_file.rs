//! `points/NNN.json` and `sweep.json`: the steady states of a μ sweep.

use std::path::Path;

use serde::{Deserialize, Serialize};
use squeal_core::harmonics::Coefficients;

use super::{read_json, write_json, ResultFileError};

/// What became of a sweep point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PointStatus {
    #[serde(rename = "solved")]
    Solved,
    /// No unstable mode at μ: no squeal.
    #[serde(rename = "stable equilibrium")]
    StableEquilibrium,
    #[serde(rename = "failed")]
    Failed,
}

/// One point of a sweep (`points/NNN.json`).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SweepPointFile {
    pub squeal_version: String,
    /// Model and settings; a resumed sweep only reuses points with the same key.
    pub key: String,
    /// Index in the whole grid.
    pub index: usize,
    pub mu: f64,
    pub status: PointStatus,
    /// Started from the previous point (else solved afresh).
    pub warm: bool,
    /// Why the previous point was not used as the start.
    pub restart_reason: Option<String>,
    pub p: usize,
    pub n_tau: usize,
    pub unstable_modes: usize,
    pub frequencies_hz: Vec<f64>,
    pub iterations: usize,
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub j1: f64,
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub j2: f64,
    /// Time-averaged kinetic energy ⟨½ u̇ᵀMu̇⟩ \[J\].
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub energy_j: f64,
    /// Per fundamental, the largest first-harmonic amplitude over the dofs \[m\].
    pub fundamental_amplitudes: Vec<f64>,
    /// The stability verdict: of a cycle when computed, of a torus only
    /// where it is decided (Lyapunov exponents farther from 0 than their
    /// accuracy, or Hill accurate to its bar).
    pub floquet_stable: Option<bool>,
    /// The largest non-trivial exponent's real part [1/s].
    pub floquet_max_real: Option<f64>,
    /// The verdict's bar [1/s]: the growth per period it counts as
    /// unstable over the period (for the Lyapunov exponents along a torus,
    /// their accuracy).
    #[serde(default)]
    pub floquet_bar: Option<f64>,
    /// A torus's most growing transverse perturbation's strongest line \[Hz\]
    /// (the Lyapunov verdict's).
    #[serde(default)]
    pub floquet_growing_hz: Option<f64>,
    pub selection: String,
    pub diagnosis: String,
    pub wall_time_s: f64,
    /// Every dof's coefficients (in the point file; left out of the summary).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coefficients: Option<Coefficients>,
}

impl SweepPointFile {
    /// Reads a point file.
    pub fn read(path: &Path) -> Result<Self, ResultFileError> {
        read_json(path, "sweep point", "give a points/NNN.json written by a sweep")
    }

    /// Writes it to `path`.
    pub fn write(&self, path: &Path) -> Result<(), ResultFileError> {
        write_json(path, self)
    }

    /// Whether the point has a steady state.
    pub fn solved(&self) -> bool {
        self.status == PointStatus::Solved
    }
}

/// `sweep.json`: every point (without coefficients) and the totals.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SweepFile {
    pub squeal_version: String,
    pub command: String,
    pub model: String,
    pub key: String,
    /// "I/N" for a shard (its points only), none for the whole grid.
    pub shard: Option<String>,
    pub grid_points: usize,
    pub points: Vec<SweepPointFile>,
    pub solved: usize,
    pub failed: usize,
    pub warm_starts: usize,
    pub wall_time_s: f64,
}

impl SweepFile {
    /// Reads a `sweep.json`.
    pub fn read(path: &Path) -> Result<Self, ResultFileError> {
        read_json(path, "sweep", "give the sweep.json written by a sweep")
    }

    /// Writes it to `path`.
    pub fn write(&self, path: &Path) -> Result<(), ResultFileError> {
        write_json(path, self)
    }

    /// The solved point at `mu` (to 1e-12), if any.
    pub fn solved_at(&self, mu: f64) -> Option<&SweepPointFile> {
        self.points
            .iter()
            .find(|pt| (pt.mu - mu).abs() < 1e-12 && pt.solved())
    }
}
