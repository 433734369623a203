//! `study.json`: every number of the study's page.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::agreement::{Agreement, FromSolution};
use super::cases::CaseChoice;
use super::steps::StepRecord;
use crate::results::{read_json, write_json, ResultFileError};

/// `study.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StudyFile {
    pub squeal_version: String,
    pub command: String,
    pub model: String,
    pub cases: CaseChoice,
    /// The three cases against the integrations from the equilibrium.
    pub agreement: Vec<Agreement>,
    /// The integrations from the cases' own GCHBM solutions.
    pub from_gchbm: Vec<FromSolution>,
    pub nh_study: Vec<Agreement>,
    pub steps: Vec<StepRecord>,
    pub wall_time_s: f64,
}

impl StudyFile {
    /// Reads a `study.json`.
    pub fn read(path: &Path) -> Result<Self, ResultFileError> {
        read_json(path, "study", "give the study.json of a study folder")
    }

    /// Writes it to `path`.
    pub fn write(&self, path: &Path) -> Result<(), ResultFileError> {
        write_json(path, self)
    }
}
