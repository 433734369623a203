//! Stability of the sliding equilibrium: the complex eigenvalue analysis of
//! eqs. (6)–(8) ([`cea`]), mode tracking along μ ([`tracking`], with the
//! assignment solver in [`assignment`]), the μ sweep with Hopf points
//! ([`sweep`]), and the Floquet stability of periodic steady states
//! ([`floquet`]), and one eigenpair refined from a guess ([`eigenpair`], for J₂).

pub mod assignment;
pub mod cea;
pub mod eigenpair;
pub mod floquet;
pub mod sweep;
pub mod tracking;

pub use cea::{mac, ComplexMode, FirstOrder, Spectrum};
pub use sweep::{sweep, Branch, Crossing, HopfPoint, SweepOptions, SweepResult};
