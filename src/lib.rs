//! # squeal
//!
//! Nonlinear steady-state vibration of friction-excited structures — disc brake
//! squeal — following the Generalized Constrained Harmonic Balance Method paper
//! (`paper/gchbm-brake-squeal.md`; equation numbers refer to it) and the project
//! contract in `SPEC.md`.
//!
//! The modules follow the pipeline of SPEC §1:
//! - [`model`]: the reduced model and its interchange format (SPEC §2),
//!   built-in lumped examples;
//! - [`nonlinear`]: nonlinear force laws, the contact and friction of eqs. (2)–(3);
//! - [`statics`]: the sliding equilibrium of eq. (4);
//! - [`stability`]: complex eigenvalue analysis (eqs. 6–8), mode tracking and
//!   Hopf points versus μ;
//! - [`time_integration`]: explicit and implicit integrators, runs to the
//!   stationary state;
//! - [`report`]: figures, tables and the study page;
//! - [`study`]: the choice of the study cases and the paper's reference numbers;
//! - [`atomic_file`]: result files written atomically;
//! - [`profile`]: wall time per stage of a solve (AFT, condensation, eigen, Floquet, linear solves).

// Index loops mirror the equations in the numerical kernels; iterator chains
// over several arrays at once would hide them.
#![allow(clippy::needless_range_loop)]
// `!(x > 0.0)` is the idiom that rejects NaN along with the non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod atomic_file;
pub mod comparison;
pub mod dense_eigen;
pub mod fe;
pub mod harmonic_balance;
pub mod model;
pub mod nonlinear;
pub mod profile;
pub mod report;
pub mod signal;
pub mod stability;
pub mod statics;
pub mod steady_response;
pub mod study;
pub mod test_problems;
pub mod time_integration;
