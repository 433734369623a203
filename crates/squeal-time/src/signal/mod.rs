//! Signal processing that turns time series into the paper's steady-state
//! quantities.
//!
//! The time series come either from a time integrator (long runs of the
//! friction-excited model, possibly still carrying a transient) or are
//! synthesized from the multi-frequency Fourier coefficients of a
//! harmonic-balance solution (`squeal_core::harmonics::synthesis`). Brake squeal is a self-excited
//! vibration with one or several *incommensurate* fundamental frequencies, so
//! nothing here assumes a periodic record: windows never need to contain an
//! integer number of periods.
//!
//! - [`welch`](mod@welch): one-sided power spectral density by Welch's averaged,
//!   windowed periodogram, scaled so that its integral is the variance.
//! - [`lines`]: extraction of discrete spectral lines (frequency, amplitude and
//!   phase of each sinusoid), precise far beyond the FFT bin width.
//! - [`stats`]: mean, RMS, peak values and a windowed-RMS stationarity test to
//!   decide when a time integration has reached its limit cycle / torus.
//!
//! Conventions: samples are equally spaced, sample `n` is at time `t = n / fs`
//! (the first sample at t = 0), frequencies are in Hz unless a name says
//! otherwise (`omega` is in rad/s), and a line's amplitude and phase refer to
//! `A·cos(2π f t + φ)`. The kernels take plain slices and return values; they
//! do no I/O.

pub mod lines;
pub mod stats;
pub mod welch;

pub use lines::{refine_line, spectral_lines, Line};
pub use stats::{half_range, is_stationary, mean, peak, rms, stationary_envelope, variance};
pub use welch::{welch, Psd, WelchOptions, Window};

/// Why a signal-processing routine rejected its input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SignalError {
    /// The record has fewer samples than the operation needs.
    #[error("signal too short: {got} samples, at least {needed} needed")]
    TooShort { needed: usize, got: usize },
    /// A sample is NaN or infinite.
    #[error("non-finite sample at index {index}")]
    NonFinite { index: usize },
    /// An option or parameter is out of its valid range.
    #[error("bad options: {0}")]
    BadOptions(String),
}

/// Index of the first non-finite sample, as an error.
pub(crate) fn check_finite(x: &[f64]) -> Result<(), SignalError> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(SignalError::NonFinite { index }),
        None => Ok(()),
    }
}
