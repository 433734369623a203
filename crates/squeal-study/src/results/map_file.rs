//! `points/CCC-MMM.json` and `map.json`: the steady states over a grid of
//! μ × a second parameter.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{read_json, write_json, ResultFileError, SweepPointFile};

/// One point of a map (`points/CCC-MMM.json`): the sweep point of its
/// column's continuation and what the map shows of it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct MapPointFile {
    /// Column (index into the second parameter's values).
    pub column: usize,
    /// The second parameter's value.
    pub value: f64,
    /// The largest vibration amplitude of the contacts' normal gap,
    /// max over contacts and over the (hyper-)period of |δ − δ̄| \[m\]
    /// (0 where there is no steady state).
    pub peak_contact_m: f64,
    /// The fundamental with the largest first-harmonic amplitude \[Hz\]
    /// (NaN where there is no steady state).
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub dominant_hz: f64,
    /// The CEA's squeal propensity at this μ: the largest α = 200·a/ω \[%\]
    /// over the tracked modes (eq. 41), positive when a mode is unstable.
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub propensity_percent: f64,
    /// The steady state along μ (its coefficients in the point file only).
    pub point: SweepPointFile,
}

impl MapPointFile {
    /// Reads a map point file.
    pub fn read(path: &Path) -> Result<Self, ResultFileError> {
        read_json(path, "map point", "give a points/CCC-MMM.json written by a map")
    }

    /// Writes it to `path`.
    pub fn write(&self, path: &Path) -> Result<(), ResultFileError> {
        write_json(path, self)
    }
}

/// `map.json`: every point of the map (without coefficients), column by
/// column, and the totals.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct MapFile {
    pub squeal_version: String,
    pub command: String,
    pub model: String,
    /// The second parameter: `load_scale` or a field of the model's source.
    pub parameter: String,
    /// Its values, one per column.
    pub values: Vec<f64>,
    /// The μ grid of every column.
    pub mu: Vec<f64>,
    /// "I/N" when only a shard of the columns was gathered.
    pub shard: Option<String>,
    /// The points found, column-major (column, then μ).
    pub points: Vec<MapPointFile>,
    pub solved: usize,
    pub failed: usize,
    /// Grid points of the gathered columns without a point file.
    pub missing: usize,
    pub wall_time_s: f64,
}

impl MapFile {
    /// Reads a `map.json`.
    pub fn read(path: &Path) -> Result<Self, ResultFileError> {
        read_json(path, "map", "give the map.json written by a map")
    }

    /// Writes it to `path`.
    pub fn write(&self, path: &Path) -> Result<(), ResultFileError> {
        write_json(path, self)
    }
}
