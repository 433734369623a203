//! One steady state and how it was reached ([`SteadyState`]), the records of
//! its stages, and a solved state as the start of the next ([`WarmStart`]).

use serde::{Deserialize, Serialize};

use crate::amplitude_control::AmplitudeResult;
use crate::floquet::Floquet;
use crate::gchbm::Solution;
use crate::initialization::StartMode;
use squeal_core::harmonics::Coefficients;

/// A fundamental whose largest first-harmonic amplitude is below this
/// fraction of the strongest one has vanished.
pub const VANISHED: f64 = 1e-3;

/// Per mode of a p ≥ 2 build-up: its own cycle (p = 1).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BuildUpMode {
    pub cea_frequency_hz: f64,
    pub converged: bool,
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub frequency_hz: f64,
    pub iterations: usize,
    /// Floquet-stable outright (when computed).
    pub stable: Option<bool>,
}

/// The resolution check's record.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Resolution {
    /// Nτ of the final solution and of the grid it was checked on (none when
    /// a finer grid would exceed [`super::finish::MAX_SAMPLES`]).
    pub n_tau: usize,
    pub check_n_tau: Option<usize>,
    /// Relative residual of the final solution on the check grid.
    pub check_j1: Option<f64>,
    /// How many times Nτ was doubled.
    pub refinements: usize,
    pub resolved: bool,
}

/// One steady state and how it was reached.
#[derive(Clone, Debug)]
pub struct SteadyState {
    pub mu: f64,
    pub p: usize,
    pub nh: usize,
    pub n_tau: usize,
    /// Unknowns of the solve (coefficients and frequencies).
    pub unknowns: usize,
    pub harmonic_count: usize,
    /// Unstable modes of the CEA at μ.
    pub unstable_modes: usize,
    pub modes: Vec<StartMode>,
    pub etas: Vec<f64>,
    pub build_up: Vec<BuildUpMode>,
    /// With `--modes auto`, why this p (empty otherwise).
    pub selection: String,
    pub amplitude: Option<AmplitudeResult>,
    /// Per fundamental, the unknown whose eⱼ sine coefficient is held at 0.
    pub phase_dofs: Vec<usize>,
    pub solution: Solution,
    /// ‖x_polished − x‖/‖x‖ of the plain harmonic-balance Newton.
    pub polish_distance: Option<f64>,
    pub resolution: Option<Resolution>,
    /// Every dof of the model.
    pub coefficients: Coefficients,
    /// Floquet exponents (p = 1, when computed).
    pub stability: Option<Floquet>,
    /// Unstable cycles found and passed on the way to this one.
    pub passed: Vec<PassedCycle>,
    /// p ≥ 2: eigenvalues [Re, Im] 1/s of the amplitudes' linearized slow
    /// flow ([`crate::amplitude_control::slow_flow_jacobian`]); empty when not
    /// computed.
    pub slow_flow: Vec<[f64; 2]>,
    pub wall_time_s: f64,
    /// Where the wall time went, by stage (this thread's).
    pub stage_times: squeal_core::profile::StageTimes,
}

/// What a solve came to, beyond converged or not.
#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    /// A p ≥ 2 solution whose fundamental (index) has no amplitude: it is the
    /// (p − 1)-frequency solution.
    Vanished {
        fundamental: usize,
        frequency_hz: f64,
        p: usize,
    },
    /// Converged on its grid, but not on the grid twice as fine.
    NotResolved,
    /// A converged cycle with a growing Floquet exponent [1/s].
    UnstableCycle { max_real: f64 },
    /// The solver's own account (converged, or why it stopped).
    Solver(String),
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Verdict::Vanished {
                fundamental,
                frequency_hz,
                p,
            } => write!(
                f,
                "mode vanished: fundamental {} ({frequency_hz:.4} Hz) has no amplitude in the response; this is the {}-frequency solution",
                fundamental + 1,
                p - 1
            ),
            Verdict::NotResolved => write!(f, "converged, but not resolved by the AFT grid (raise Nτ)"),
            Verdict::UnstableCycle { max_real } => write!(
                f,
                "converged to an unstable cycle (Floquet exponent {max_real:.3e} 1/s): the brake does not settle on it"
            ),
            Verdict::Solver(d) => write!(f, "{d}"),
        }
    }
}

/// A converged but unstable cycle that was passed.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PassedCycle {
    pub frequency_hz: f64,
    /// First-harmonic amplitude at the phase unknown.
    pub amplitude: f64,
    /// Largest real part of its non-trivial Floquet exponents [1/s].
    pub max_real: f64,
}

impl SteadyState {
    /// Converged and (if checked) resolved: the harmonic balance holds.
    pub fn is_converged_and_resolved(&self) -> bool {
        self.solution.converged && self.resolution.as_ref().is_none_or(|r| r.resolved)
    }

    /// A result: converged, resolved, and with every fundamental present in
    /// the response (a p ≥ 2 solution whose fundamental vanished is the
    /// (p − 1)-frequency one, not a p-frequency result).
    pub fn is_valid(&self) -> bool {
        self.is_converged_and_resolved() && self.vanished_fundamental().is_none()
    }

    /// The first fundamental whose largest first-harmonic amplitude is below
    /// [`VANISHED`] of the strongest (p ≥ 2): the solution is
    /// then the (p − 1)-frequency one with a J₂ constraint met at zero
    /// amplitude (on the brake at μ = 0.29 the torus started along the
    /// cycle's growing Floquet mode ended with that mode at 1e-10 m).
    pub fn vanished_fundamental(&self) -> Option<usize> {
        let a = self.coefficients.fundamental_amplitudes();
        let top = a.iter().copied().fold(0.0, f64::max);
        if a.len() < 2 {
            return None;
        }
        a.iter().position(|&x| x < VANISHED * top)
    }

    /// Why a converged and resolved p ≥ 2 solution is not a result: the
    /// fundamental that vanished (`None` when none did, or when the solve
    /// failed for another reason).
    pub fn vanished_diagnosis(&self) -> Option<String> {
        matches!(self.verdict(), Verdict::Vanished { .. }).then(|| self.diagnosis())
    }

    /// What the solve came to.
    pub fn verdict(&self) -> Verdict {
        if let Some(j) = self
            .vanished_fundamental()
            .filter(|_| self.is_converged_and_resolved())
        {
            return Verdict::Vanished {
                fundamental: j,
                frequency_hz: self.frequencies_hz()[j],
                p: self.p,
            };
        }
        if self.solution.converged && !self.is_converged_and_resolved() {
            return Verdict::NotResolved;
        }
        if let Some(f) = self.stability.as_ref().filter(|f| self.p == 1 && !f.stable) {
            return Verdict::UnstableCycle { max_real: f.max_real };
        }
        Verdict::Solver(self.solution.diagnosis.clone())
    }

    /// The verdict in words (the `diagnosis` of a result file).
    pub fn diagnosis(&self) -> String {
        self.verdict().to_string()
    }

    /// Fundamentals \[Hz\].
    pub fn frequencies_hz(&self) -> Vec<f64> {
        self.solution
            .omega
            .iter()
            .map(|w| w / (2.0 * std::f64::consts::PI))
            .collect()
    }
}

/// A previous steady state to start from (a continuation's predictor): every
/// dof's coefficients, the fundamentals, and the Nτ it was resolved on.
#[derive(Clone, Debug)]
pub struct WarmStart {
    pub coefficients: Coefficients,
    pub frequencies_hz: Vec<f64>,
    pub n_tau: usize,
}

impl WarmStart {
    /// The warm start of a solved state.
    pub fn of(ss: &SteadyState) -> Self {
        WarmStart {
            coefficients: ss.coefficients.clone(),
            frequencies_hz: ss.frequencies_hz(),
            n_tau: ss.n_tau,
        }
    }
}
