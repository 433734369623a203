//! Why a steady-state solve could not be set up. Each variant carries the
//! values at fault; the messages name no command-line flag (the `squeal`
//! command words its own).

use squeal_stability::cea::CeaError;
use squeal_stability::statics::StaticError;

use crate::gap_condensation::GapError;

/// The largest harmonic order.
pub const MAX_NH: usize = 64;
/// The largest number of fundamental frequencies.
pub const MAX_FUNDAMENTALS: usize = 3;
/// The largest hyper-time grid of a solve (Nτᵖ samples).
pub const MAX_GRID_SAMPLES: usize = 1 << 22;

/// Why no solve was attempted.
#[derive(Debug, thiserror::Error)]
pub enum SolveError {
    /// Nh outside 1 … [`MAX_NH`].
    #[error("harmonic order Nh = {nh}: must be 1 … {max}")]
    HarmonicOrder { nh: usize, max: usize },
    /// μ negative or not finite.
    #[error("friction coefficient μ = {mu}: must be a finite number ≥ 0")]
    FrictionCoefficient { mu: f64 },
    /// A mode count of zero or above the unstable modes at μ.
    #[error("{asked} fundamental(s) asked: there are {unstable} unstable mode(s) at μ = {mu}")]
    ModeCount { asked: usize, unstable: usize, mu: f64 },
    /// More fundamentals than [`MAX_FUNDAMENTALS`].
    #[error("{asked} fundamental frequencies asked: at most {max}")]
    TooManyFundamentals { asked: usize, max: usize },
    /// More selected frequencies than unstable modes.
    #[error("{asked} frequencies selected, but only {unstable} unstable mode(s) at μ = {mu}")]
    SelectionExceedsUnstable { asked: usize, unstable: usize, mu: f64 },
    /// Nτ below 2·Nh + 1.
    #[error("Nτ = {n_tau} samples per axis: must be at least 2·Nh + 1 = {min}")]
    SamplesTooFew { n_tau: usize, min: usize },
    /// Nτᵖ above [`MAX_GRID_SAMPLES`].
    #[error("Nτ = {n_tau} samples per axis: {n_tau}^{p} samples is too many (at most {max})")]
    SamplesTooMany { n_tau: usize, p: usize, max: usize },
    /// η given with the wrong count or a non-positive value.
    #[error("η: {given} value(s) given, {expected} positive value(s) needed (one per fundamental)")]
    Eta { given: usize, expected: usize },
    /// M cannot be factorized.
    #[error("the mass matrix is singular")]
    SingularMass,
    /// The model cannot be condensed onto its contact gaps.
    #[error("gap condensation: {0}")]
    GapCondensation(#[from] GapError),
    /// The static equilibrium at μ failed.
    #[error("at μ = {mu}: {source}")]
    Statics { mu: f64, source: StaticError },
    /// The complex eigenvalue analysis at μ failed.
    #[error("complex eigenvalue analysis at μ = {mu}: {source}")]
    Cea { mu: f64, source: CeaError },
    /// The sliding equilibrium is stable at μ: there is no squeal to compute.
    #[error(
        "no unstable mode at μ = {mu}: the sliding equilibrium is stable, there is no squeal to compute"
    )]
    StableEquilibrium { mu: f64 },
}

/// What kind of failure a [`SolveError`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolveErrorKind {
    /// The settings do not fit the model.
    BadInput,
    /// The statics or the eigen-analysis failed.
    Numerics,
    /// There is nothing to solve: the equilibrium is stable.
    Stable,
}

impl SolveError {
    /// The kind of failure.
    pub fn kind(&self) -> SolveErrorKind {
        match self {
            SolveError::Statics { .. } | SolveError::Cea { .. } => SolveErrorKind::Numerics,
            SolveError::StableEquilibrium { .. } => SolveErrorKind::Stable,
            _ => SolveErrorKind::BadInput,
        }
    }
}
