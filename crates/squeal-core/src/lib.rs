//! # squeal-core
//!
//! What every part of squeal shares: the reduced model of eq. (1) of
//! N. Coudeyras, S. Nacivet, J.-J. Sinou, "Periodic and quasi-periodic
//! solutions for multi-instabilities involved in brake squeal", Journal of
//! Sound and Vibration 328 (2009) 520–540 (equation numbers refer to it),
//!
//!   M ü + D u̇ + K u + F_nl(u, u̇) = F_out,
//!
//! read from and written to its interchange format ([`model`]); the nonlinear
//! force laws ([`nonlinear`]: the contact and friction of eqs. (2)–(3), van der
//! Pol damping); the system in the form the solvers need ([`system`]); the
//! multi-frequency Fourier coefficients of a steady state and their harmonic
//! set, eq. (14) ([`harmonics`]); and small services: μ grids ([`grid`]),
//! atomic result files ([`atomic_file`]), wall time per solver stage
//! ([`profile`]), dense symmetric eigenproblems ([`dense_eigen`]), dense LU
//! with its parallelism chosen by size ([`dense_lu`]), the
//! normalization of complex shapes ([`shape`]) and the shared test problems
//! ([`test_problems`]).

// Index loops mirror the equations in the numerical kernels; iterator chains
// over several arrays at once would hide them.
#![allow(clippy::needless_range_loop)]
// `!(x > 0.0)` is the idiom that rejects NaN along with the non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod atomic_file;
pub mod dense_eigen;
pub mod dense_lu;
pub mod grid;
pub mod harmonics;
pub mod model;
pub mod nonlinear;
pub mod profile;
pub mod serde_nan;
pub mod shape;
pub mod system;
pub mod test_problems;

pub use harmonics::Coefficients;
pub use model::Model;
pub use system::SecondOrderSystem;
