//! The steady state over a grid of two parameters: μ × a second parameter
//! (the load scale, or a field of the model's source such as a brake case
//! field or a Hoffmann parameter). Each column, one value of the second
//! parameter, is a μ sweep by continuation (§5.3 of the paper); every point
//! is written to its own file as soon as it is solved, so a map resumes
//! after a kill, and columns solved apart — shards of a batch scheduler's
//! array job, or Dask workers — are gathered into the same `map.json` as a
//! serial run ([`gather_map`]).

mod column;
mod figure;
mod gather;
mod measures;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use squeal_core::model::Model;
use squeal_hb::steady_state::Settings;

pub use column::solve_column;
pub use gather::gather_map;
pub use measures::{dominant_frequency, peak_contact_displacement, point_peak, propensity};

use crate::results::{MapFile, ResultFileError};
use crate::source::{ModelSpec, SourceError};
use crate::sweep::Shard;

/// The parameter that varies across the columns.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MapParameter {
    /// Every static load scaled by the value.
    LoadScale,
    /// A field of the model's source set to the value (`KEY=VALUE` of a
    /// built-in example: a brake case field, a Hoffmann parameter).
    Field(String),
}

impl MapParameter {
    /// `load_scale`, or else the name of a field.
    pub fn parse(name: &str) -> MapParameter {
        match name.trim() {
            "load_scale" => MapParameter::LoadScale,
            other => MapParameter::Field(other.to_string()),
        }
    }

    /// Its name, as [`MapParameter::parse`] reads it.
    pub fn name(&self) -> &str {
        match self {
            MapParameter::LoadScale => "load_scale",
            MapParameter::Field(f) => f,
        }
    }
}

/// A map: the μ grid of every column, the second parameter and its values,
/// the solver settings, where the points go, whether finished points are
/// reused, and which shard of the columns is solved.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapRequest {
    pub mu: Vec<f64>,
    pub parameter: MapParameter,
    pub values: Vec<f64>,
    pub settings: Settings,
    /// Output folder: points/CCC-MMM.json, map.json, map.csv, map.png/.svg.
    pub out: PathBuf,
    pub resume: bool,
    /// Solve only the I-th of N contiguous parts of the columns.
    pub shard: Option<Shard>,
}

/// Where the columns' models come from.
#[derive(Clone, Copy, Debug)]
pub enum ColumnSource<'a> {
    /// A model in memory: only its load can be scaled.
    Model(&'a Model),
    /// A model file or a built-in example, loaded (and for a field, built)
    /// per column.
    Spec(&'a ModelSpec),
}

/// Why a map could not be run.
#[derive(Debug, thiserror::Error)]
pub enum MapError {
    /// The request itself is wrong (empty grids, non-finite values).
    #[error("{0}")]
    Request(String),
    /// A field was asked of a model that has none.
    #[error("`{name}` cannot be varied on {what}: vary `load_scale`, or give a built-in example (brake, hoffmann) that has the field")]
    NoFields { name: String, what: String },
    /// A column's model cannot be had.
    #[error("the model at {parameter} = {value}: {source}")]
    Model {
        parameter: String,
        value: f64,
        source: Box<SourceError>,
    },
    #[error(transparent)]
    File(#[from] ResultFileError),
}

impl MapError {
    /// Whether the input is at fault (as opposed to the disk).
    pub fn is_bad_input(&self) -> bool {
        match self {
            MapError::File(e) => e.is_bad_input(),
            _ => true,
        }
    }
}

impl MapRequest {
    /// Checks the grids: both non-empty, finite, μ strictly increasing, load
    /// scales positive.
    pub fn check(&self) -> Result<(), MapError> {
        let bad = |m: String| Err(MapError::Request(m));
        if self.mu.is_empty() || self.values.is_empty() {
            return bad("the map needs at least one μ and one value of the second parameter".into());
        }
        if let Some(v) = self.mu.iter().chain(&self.values).find(|v| !v.is_finite()) {
            return bad(format!("{v} is not a finite number"));
        }
        if self.mu.windows(2).any(|w| w[1] <= w[0]) {
            return bad("the μ grid must be strictly increasing".into());
        }
        if self.parameter == MapParameter::LoadScale && self.values.iter().any(|&v| v <= 0.0) {
            return bad("load scales must be positive".into());
        }
        Ok(())
    }

    /// The columns this request solves: its shard's, or all.
    pub fn columns(&self) -> std::ops::Range<usize> {
        self.shard
            .map_or(0..self.values.len(), |s| s.range(self.values.len()))
    }
}

/// The key a resumed map matches point files by: the model, the column's
/// parameter value and the settings.
pub fn point_key(model_name: &str, parameter: &MapParameter, value: f64, settings: &Settings) -> String {
    format!("{model_name} | {}={value:?} | {settings:?}", parameter.name())
}

/// Where point `index` (along μ) of column `column` of a map in `out` is written.
pub fn point_path(out: &Path, column: usize, index: usize) -> PathBuf {
    out.join("points").join(format!("{column:03}-{index:03}.json"))
}

/// Runs the map of `req` on `source` (described as `model_name`): each
/// column of the request's shard by [`solve_column`], then [`gather_map`].
/// `progress` receives the solver's lines and one line per point. Failed
/// points are results too (`MapFile::failed`).
pub fn run_map(
    source: ColumnSource,
    model_name: &str,
    req: &MapRequest,
    progress: &mut dyn FnMut(&str),
) -> Result<MapFile, MapError> {
    req.check()?;
    let clock = std::time::Instant::now();
    // A load scale varies a model that is loaded once.
    let loaded;
    let source = match (source, &req.parameter) {
        (ColumnSource::Spec(spec), MapParameter::LoadScale) => {
            loaded = spec.load(progress).map_err(|source| MapError::Model {
                parameter: req.parameter.name().into(),
                value: req.values[0],
                source: Box::new(source),
            })?;
            ColumnSource::Model(&loaded)
        }
        (s, _) => s,
    };
    for column in req.columns() {
        solve_column(source, model_name, req, column, progress)?;
    }
    gather_map(model_name, req, clock.elapsed().as_secs_f64())
}
