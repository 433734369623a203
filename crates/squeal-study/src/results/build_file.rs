//! `build.json`: what the FE brake build made.

use std::path::Path;

use serde::{Deserialize, Serialize};
use squeal_fe::brake::ModeCharacter;
use squeal_fe::brake_case::BrakeCase;

use super::{read_json, write_json, ResultFileError};

/// A frictionless coupled mode of the reduced brake.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CoupledMode {
    pub frequency_hz: f64,
    #[serde(flatten)]
    pub character: ModeCharacter,
}

/// `build.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BuildFile {
    pub case: BrakeCase,
    pub dofs: usize,
    pub nonlinear_dofs: usize,
    /// Pad and disc.
    pub fe_nodes: [usize; 2],
    pub fe_elements: [usize; 2],
    pub fe_free_dofs: [usize; 2],
    pub pad_fixed_interface_hz: Vec<f64>,
    pub disc_fixed_interface_hz: Vec<f64>,
    pub contact_positions: Vec<[f64; 3]>,
    pub load_positions: Vec<[f64; 3]>,
    /// The frictionless coupled modes at the static state (μ = 0) below 3 kHz.
    pub coupled_modes: Vec<CoupledMode>,
    pub timings_s: Vec<(String, f64)>,
    pub wall_time_s: f64,
}

impl BuildFile {
    /// Reads a `build.json`.
    pub fn read(path: &Path) -> Result<Self, ResultFileError> {
        read_json(path, "build", "give the build.json of a brake build")
    }

    /// Writes it to `path`.
    pub fn write(&self, path: &Path) -> Result<(), ResultFileError> {
        write_json(path, self)
    }
}
