//! # squeal-hb
//!
//! The Generalized Constrained Harmonic Balance Method (§4 of the paper), on
//! the harmonic set of eq. (14) (`squeal_core::harmonics`): the hyper-time AFT of
//! eq. (23) ([`aft`]), the residual of eq. (17) with the dynamic stiffness of
//! eq. (19) and its analytic Jacobian ([`residual`]), the real-part constraint
//! J₂ of eqs. (26)–(30) ([`constraint`]), the condensation onto the contact
//! gaps ([`gap_condensation`], with the receptance in modal form,
//! [`modal_receptance`]), the start of eq. (38)
//! ([`initialization`]), the Levenberg–Marquardt solve ([`gchbm`]), the
//! Floquet exponents by Hill's method ([`floquet`]), and the whole chain from a
//! model to one steady state ([`steady_state`]) and from one μ to the next
//! ([`continuation`]).

// Index loops mirror the equations in the numerical kernels; iterator chains
// over several arrays at once would hide them.
#![allow(clippy::needless_range_loop)]
// `!(x > 0.0)` is the idiom that rejects NaN along with the non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod aft;
pub mod amplitude_control;
pub mod condense;
pub mod constraint;
pub mod continuation;
pub mod floquet;
pub mod gap_condensation;
pub mod gchbm;
pub mod growth_branch;
pub mod initialization;
pub mod modal_receptance;
pub mod problem;
pub mod residual;
pub mod steady_state;
pub mod test_problems;

pub use amplitude_control::{amplitude_controlled, AmplitudeOptions, AmplitudeResult, AmplitudeStep};
pub use condense::Partition;
pub use gap_condensation::GapProblem;
pub use gchbm::{polish, solve, GchbmOptions, Iteration, Solution, Start};
pub use initialization::{estimate_eta, initial_guess, StartMode};
pub use problem::{Evaluation, HarmonicBalance};
pub use residual::HbProblem;
pub use squeal_core::harmonics::{harmonic_count, harmonic_set, Coefficients};
