//! The library's errors as Python exceptions: bad input is a `ValueError`
//! (an `OSError` when the disk is at fault), a solver that does not converge
//! a `ConvergenceError`, a μ without an unstable mode a
//! `StableEquilibriumError`; the message is the library's.

use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::{create_exception, PyErr};
use squeal::results::ResultFileError;

create_exception!(
    _squeal,
    SquealError,
    pyo3::exceptions::PyException,
    "Base of squeal's own errors."
);
create_exception!(
    _squeal,
    ConvergenceError,
    SquealError,
    "A solver did not converge (statics, eigen-analysis, harmonic balance or integration)."
);
create_exception!(
    _squeal,
    StableEquilibriumError,
    SquealError,
    "No mode is unstable at this μ: the sliding equilibrium is the steady state."
);

/// Bad input, with the library's message.
pub fn bad_input(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Non-convergence, with the library's message.
pub fn not_converged(e: impl std::fmt::Display) -> PyErr {
    ConvergenceError::new_err(e.to_string())
}

/// A result file that cannot be read (bad input) or written (the disk).
pub fn file_error(e: ResultFileError) -> PyErr {
    if e.is_bad_input() {
        bad_input(e)
    } else {
        PyOSError::new_err(e.to_string())
    }
}

/// A steady-state solve that could not run.
pub fn solve_error(e: squeal::solve::SolveRunError) -> PyErr {
    use squeal::harmonic_balance::steady_state::SolveErrorKind;
    use squeal::solve::SolveRunError;
    match e {
        SolveRunError::Start(f) => file_error(f),
        SolveRunError::Setup(s) => match s.kind() {
            SolveErrorKind::BadInput => bad_input(s),
            SolveErrorKind::Numerics => not_converged(s),
            SolveErrorKind::Stable => StableEquilibriumError::new_err(s.to_string()),
        },
    }
}

/// JSON of a request that does not fit the library's type.
pub fn request_error(what: &str, e: serde_json::Error) -> PyErr {
    bad_input(format!("{what}: {e}"))
}
