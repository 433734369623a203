//! `solve.json`: one GCHBM steady state and how it was reached.

use std::path::Path;

use serde::{Deserialize, Serialize};
use squeal_core::harmonics::Coefficients;
use squeal_core::profile::StageTimes;
use squeal_hb::amplitude_control::AmplitudeStep;
use squeal_hb::constraint::Linearization;
use squeal_hb::floquet::Floquet;
use squeal_hb::steady_state::{BuildUpMode, Condensation, PassedCycle, Resolution, Settings, SteadyState};
use squeal_hb::Iteration;

use super::{read_json, write_json, ResultFileError, VERSION};

/// The amplitude-controlled start's record.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct AmplitudeControlRecord {
    pub converged: bool,
    pub diagnosis: String,
    pub steps: Vec<AmplitudeStep>,
}

/// The plain harmonic-balance Newton from the GCHBM solution.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Polish {
    pub converged: bool,
    /// ‖x_polished − x_GCHBM‖ / ‖x_GCHBM‖.
    pub distance: Option<f64>,
}

/// `solve.json`. Only `converged`, `mu`, `frequencies_hz` and
/// `coefficients` are required to read one: a harmonic-balance solution from
/// elsewhere can be compared with a time integration.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SolveFile {
    #[serde(default)]
    pub squeal_version: String,
    #[serde(default)]
    pub command: String,
    /// Where the model came from (a path or a built-in example).
    #[serde(default)]
    pub model: String,
    /// Converged, resolved, and every fundamental in the response.
    pub converged: bool,
    #[serde(default)]
    pub diagnosis: String,
    pub mu: f64,
    #[serde(default)]
    pub nh: usize,
    #[serde(default)]
    pub p: usize,
    #[serde(default)]
    pub n_tau: usize,
    #[serde(default)]
    pub linearization: Linearization,
    #[serde(default)]
    pub condense: Condensation,
    #[serde(default)]
    pub unknowns: usize,
    pub frequencies_hz: Vec<f64>,
    #[serde(default)]
    pub iterations: usize,
    #[serde(default, deserialize_with = "squeal_core::serde_nan::f64")]
    pub j1: f64,
    #[serde(default, deserialize_with = "squeal_core::serde_nan::f64")]
    pub j2: f64,
    #[serde(default, deserialize_with = "squeal_core::serde_nan::vec")]
    pub real_parts: Vec<f64>,
    #[serde(default)]
    pub eta: Vec<f64>,
    #[serde(default)]
    pub history: Vec<Iteration>,
    /// Unstable modes of the CEA at μ.
    #[serde(default)]
    pub unstable_modes: usize,
    /// Started from a solution at a nearby μ and kept (else solved afresh).
    #[serde(default)]
    pub warm: bool,
    /// Why the warm start was not kept.
    #[serde(default)]
    pub restart_reason: Option<String>,
    #[serde(default)]
    pub build_up: Vec<BuildUpMode>,
    /// With the automatic mode choice: why this p.
    #[serde(default)]
    pub selection: String,
    #[serde(default)]
    pub amplitude_control: Option<AmplitudeControlRecord>,
    #[serde(default)]
    pub polish: Polish,
    #[serde(default)]
    pub resolution: Option<Resolution>,
    /// Floquet exponents (Hill's method; a torus's are reported, not acted on).
    #[serde(default)]
    pub stability: Option<Floquet>,
    /// Unstable cycles passed on the way to this one.
    #[serde(default)]
    pub passed_cycles: Vec<PassedCycle>,
    /// p ≥ 2: eigenvalues [Re, Im] 1/s of the amplitudes' linearized slow
    /// flow (Re < 0: amplitude perturbations of the torus decay; Im: their
    /// modulation frequency).
    #[serde(default, deserialize_with = "squeal_core::serde_nan::vec_pair")]
    pub slow_flow_eigenvalues: Vec<[f64; 2]>,
    #[serde(default)]
    pub wall_time_s: f64,
    /// The wall time by stage (AFT, condensation, J₂ eigen-analyses, Hill, linear solves).
    #[serde(default)]
    pub stage_times: StageTimes,
    /// The process's peak resident memory when the result was written \[MiB\].
    #[serde(default)]
    pub peak_memory_mib: Option<f64>,
    pub coefficients: Coefficients,
}

impl SolveFile {
    /// The file of the steady state `ss` of the model `model`, solved with
    /// `settings` (`warm`: kept from a warm start; `restart_reason`: why a
    /// warm start was not kept).
    pub fn new(
        model: &str,
        ss: &SteadyState,
        settings: &Settings,
        warm: bool,
        restart_reason: Option<String>,
    ) -> Self {
        let sol = &ss.solution;
        SolveFile {
            squeal_version: VERSION.to_string(),
            command: "solve".to_string(),
            model: model.to_string(),
            converged: ss.is_valid(),
            diagnosis: ss.diagnosis(),
            mu: ss.mu,
            nh: ss.nh,
            p: ss.p,
            n_tau: ss.n_tau,
            linearization: settings.linearization,
            condense: settings.condense,
            unknowns: ss.unknowns,
            frequencies_hz: ss.frequencies_hz(),
            iterations: sol.iterations,
            j1: sol.j1,
            j2: sol.j2,
            real_parts: sol.real_parts.clone(),
            eta: ss.etas.clone(),
            history: sol.history.clone(),
            unstable_modes: ss.unstable_modes,
            warm,
            restart_reason,
            build_up: ss.build_up.clone(),
            selection: ss.selection.clone(),
            amplitude_control: ss.amplitude.as_ref().map(|r| AmplitudeControlRecord {
                converged: r.converged,
                diagnosis: r.diagnosis.clone(),
                steps: r.history.clone(),
            }),
            polish: Polish {
                converged: ss.polish_distance.is_some(),
                distance: ss.polish_distance,
            },
            resolution: ss.resolution.clone(),
            stability: ss.stability.clone(),
            passed_cycles: ss.passed.clone(),
            slow_flow_eigenvalues: ss.slow_flow.clone(),
            wall_time_s: ss.wall_time_s,
            stage_times: ss.stage_times,
            peak_memory_mib: squeal_core::profile::peak_memory_mib(),
            coefficients: ss.coefficients.clone(),
        }
    }

    /// Reads a `solve.json`.
    pub fn read(path: &Path) -> Result<Self, ResultFileError> {
        read_json(
            path,
            "solve result",
            "give the solve.json written by `squeal solve`",
        )
    }

    /// Writes it to `path`.
    pub fn write(&self, path: &Path) -> Result<(), ResultFileError> {
        write_json(path, self)
    }

    /// Newton steps of the amplitude-controlled start of the solution's own
    /// p, summed over its amplitude steps.
    pub fn start_iterations(&self) -> usize {
        self.amplitude_control
            .as_ref()
            .map_or(0, |a| a.steps.iter().map(|s| s.inner_iterations).sum())
    }
}
