//! Harmonic balance (paper §4). So far: the harmonic set of eq. (14) and the
//! multi-frequency coefficient format of eqs. (10)–(13).

pub mod coefficients;
pub mod harmonic_set;

pub use coefficients::Coefficients;
pub use harmonic_set::{harmonic_count, harmonic_set};
