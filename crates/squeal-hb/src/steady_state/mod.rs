//! One steady state at a given μ, from the model to the coefficients of every
//! dof: the chain that the `squeal solve` command, the μ continuation and the
//! tests share. Its stages, one module each:
//!
//! 1. [`inputs`]: the settings checked, the statics and the CEA's unstable
//!    modes at μ, the modes chosen as fundamentals, the AFT grid, and the
//!    problem at the chosen condensation level (eqs. 17, 32–36, or the gap
//!    condensation);
//! 2. [`starts`] and [`torus_start`]: the starts other than eq. (38) — the
//!    build-up's combined cycles, a solution at a nearby μ or a time
//!    record's fit turned into the problem's unknowns, a torus from a growing
//!    Floquet perturbation;
//! 3. [`selection`]: which modes are in the steady state — eq. (38), the
//!    amplitude-controlled Newton and GCHBM for each mode alone and together,
//!    Floquet-unstable cycles passed on to the next one;
//! 4. [`finish`]: the resolution check, the polish, every dof's
//!    coefficients, the Floquet exponents by Hill's method and a torus's slow
//!    flow.
//!
//! [`solve`] holds the entry points that run the stages in order; the
//! settings, the result and the errors are in [`settings`], [`state`] and
//! [`error`].

pub mod error;
pub mod finish;
pub mod inputs;
pub mod selection;
pub mod settings;
pub mod solve;
pub mod starts;
pub mod state;
pub mod torus_start;

pub use error::{SolveError, SolveErrorKind, MAX_FUNDAMENTALS, MAX_NH};
pub use finish::{floquet_of_solution, MAX_HILL_SIZE, MAX_SAMPLES, RESOLUTION_TOL};
pub use inputs::{default_n_tau, make_problem};
pub use selection::MAX_ALTERNATIVES;
pub use settings::{Condensation, ModeChoice, Settings};
pub use solve::{solve_from_record, solve_steady_state, solve_warm, torus_of_cycle};
pub use starts::{combine_cycles, full_coefficients, start_from_coefficients};
pub use state::{BuildUpMode, PassedCycle, Resolution, SteadyState, Verdict, WarmStart, VANISHED};
