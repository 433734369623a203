//! Multi-frequency Fourier series of a steady state: the harmonic set of
//! eq. (14) ([`harmonic_set`](mod@harmonic_set)), the coefficients of every dof on it
//! ([`coefficients`], the result format of a GCHBM solve), and time series
//! synthesized from them ([`synthesis`]).

pub mod coefficients;
pub mod harmonic_set;
pub mod synthesis;

pub use coefficients::{Coefficients, ShapeError};
pub use harmonic_set::{find_fundamental_row, harmonic_count, harmonic_set};
pub use synthesis::{sample_grid, synthesize, synthesize_many, synthesize_velocity};
