//! The settings of one steady-state solve: harmonic order, mode choice,
//! condensation level, AFT grid, start and checks.

use serde::{Deserialize, Serialize};

use crate::constraint::Linearization;

/// Which unknowns the harmonic balance keeps.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Condensation {
    /// All dofs.
    None,
    /// The nonlinear dofs (eqs. 32–36).
    #[default]
    Nonlinear,
    /// The contact gaps: one unknown per contact element and coefficient,
    /// every dof recovered from them (docs/method.md, "Gap condensation").
    Gaps,
}

/// Which unstable modes give the fundamentals.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModeChoice {
    /// All unstable modes at μ, at most 3.
    Auto,
    /// The p most unstable.
    Count(usize),
    /// The unstable modes nearest to these frequencies \[Hz\].
    Select(Vec<f64>),
}

/// Settings of one steady-state solve.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    pub nh: usize,
    pub modes: ModeChoice,
    pub condense: Condensation,
    /// Samples per torus axis (default: the power of two ≥ 8·Nh, at least 16).
    pub n_tau: Option<usize>,
    /// η of eq. (38) per mode (default: the describing-function estimate).
    pub eta: Option<Vec<f64>>,
    pub linearization: Linearization,
    /// J₁ and J₂ tolerances (default 1e-9 with describing, else 1e-2).
    pub eps1: Option<f64>,
    pub eps2: Option<f64>,
    pub max_iterations: usize,
    pub amplitude_control: bool,
    /// Refine Nτ until the solution is resolved (docs/method.md, "Resolution check").
    pub resolution_check: bool,
    /// Pass Floquet-unstable cycles on to the next one (docs/method.md, "Mode selection").
    pub pass_unstable: bool,
    /// A torus's stability verdict too (a cycle always has one): Hill's
    /// method where its dense eigenproblem is small, the Lyapunov exponents
    /// along the torus above that (the brake: about 4 s at Nh = 5).
    #[serde(alias = "torus_hill")]
    pub torus_verdict: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            nh: 3,
            modes: ModeChoice::Auto,
            condense: Condensation::Nonlinear,
            n_tau: None,
            eta: None,
            linearization: Linearization::Describing,
            eps1: None,
            eps2: None,
            max_iterations: 200,
            amplitude_control: true,
            resolution_check: true,
            pass_unstable: true,
            torus_verdict: true,
        }
    }
}
