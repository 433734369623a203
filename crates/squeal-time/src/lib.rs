//! # squeal-time
//!
//! Time integration of the full model, the reference for the harmonic
//! balance: an explicit adaptive Runge–Kutta pair with dense output
//! ([`dopri5`]) and the implicit generalized-α scheme ([`generalized_alpha`]),
//! both on the `SecondOrderSystem` of eq. (1); the run to the stationary state
//! ([`run`]) from a perturbed equilibrium or a steady state ([`start`]); the
//! signal processing of the records ([`signal`]), the response summary shared
//! with the harmonic balance ([`response`]) and the fit of a record onto a
//! harmonic set ([`record_fit`]).

#![allow(clippy::needless_range_loop)]
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod dopri5;
pub mod generalized_alpha;
pub mod record_fit;
pub mod response;
pub mod run;
pub mod signal;
pub mod start;

pub use dopri5::IntegrationError;
pub use run::{integrate, Method, Run, RunOptions, State};
pub use start::{on_steady_state, perturbed_start, Start, StartError};
