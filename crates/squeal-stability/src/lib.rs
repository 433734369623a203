//! # squeal-stability
//!
//! Stability of the sliding equilibrium: the static equilibrium of eq. (4)
//! ([`statics`]), the complex eigenvalue analysis of eqs. (6)–(8) ([`cea`]),
//! mode tracking along μ ([`tracking`], with the assignment solver in
//! [`assignment`]), the μ sweep with Hopf points ([`sweep`](mod@sweep)), one eigenpair
//! refined from a guess ([`eigenpair`], for the harmonic balance's J₂), and
//! generated contact models with a chosen number of unstable modes
//! ([`generated`]). Large models take the sparse CEA of the modes in a band
//! ([`sparse_cea`], on the shift-invert Arnoldi of [`quadratic_eigen`]).

// Index loops mirror the equations in the numerical kernels.
#![allow(clippy::needless_range_loop)]
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod assignment;
pub mod bordered_lu;
pub mod cea;
pub mod eigenpair;
pub mod generated;
pub mod quadratic_eigen;
pub mod sparse_cea;
pub mod statics;
pub mod sweep;
pub mod tracking;

pub use cea::{mac, unstable_modes, ComplexMode, FirstOrder, Spectrum};
pub use sweep::{sweep, Branch, Crossing, HopfPoint, SweepOptions, SweepResult};
