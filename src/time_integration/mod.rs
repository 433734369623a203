//! Time integration of the full model (SPEC §5), the reference for the
//! harmonic balance: an explicit adaptive Runge–Kutta pair with dense output
//! ([`dopri5`]) and the implicit generalized-α scheme ([`generalized_alpha`]),
//! both on the [`system::SecondOrderSystem`] of eq. (1), and the run to the
//! stationary state ([`run`]).

pub mod dopri5;
pub mod generalized_alpha;
pub mod run;
pub mod start;
pub mod system;

pub use dopri5::IntegrationError;
pub use run::{integrate, Method, Run, RunOptions, State};
pub use start::{on_steady_state, perturbed_start, Start};
pub use system::SecondOrderSystem;
