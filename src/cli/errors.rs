//! The library's errors in the command's words: the flag at fault named, and
//! the exit code of its kind.

use squeal::harmonic_balance::steady_state::{SolveError, SolveErrorKind};

use super::Failure;

/// A solve's setup failure, worded with the flags of `squeal solve` and
/// `squeal sweep` (`select`: the fundamentals were chosen with `--select`).
pub fn solve_failure(e: SolveError, select: bool) -> Failure {
    let msg = match &e {
        SolveError::HarmonicOrder { nh: 0, .. } => {
            "--nh 0: the harmonic order must be at least 1".to_string()
        }
        SolveError::HarmonicOrder { nh, max } => format!("--nh {nh}: at most {max}"),
        SolveError::FrictionCoefficient { mu } => format!("--mu {mu}: the friction coefficient must be ≥ 0"),
        SolveError::ModeCount { asked, unstable, mu } => {
            format!("--modes {asked}: there are {unstable} unstable mode(s) at μ = {mu}; give 1 … {unstable}")
        }
        SolveError::TooManyFundamentals { max, .. } if select => {
            format!("--select: at most {max} fundamental frequencies")
        }
        SolveError::TooManyFundamentals { asked, max } => {
            format!("--modes {asked}: at most {max} fundamental frequencies")
        }
        SolveError::SelectionExceedsUnstable { unstable, .. } => {
            format!("--select: more frequencies than unstable modes ({unstable})")
        }
        SolveError::SamplesTooFew { n_tau, min } => {
            format!("--n-tau {n_tau}: must be at least 2·Nh + 1 = {min}")
        }
        SolveError::SamplesTooMany { n_tau, p, .. } => {
            format!("--n-tau {n_tau}: {n_tau}^{p} samples is too many")
        }
        SolveError::Eta { expected, .. } => format!("--eta: give {expected} positive values"),
        SolveError::GapCondensation(g) => format!("--condense gaps: {g}"),
        SolveError::StableEquilibrium { .. } => format!("{e} (see `squeal stability`)"),
        _ => e.to_string(),
    };
    match e.kind() {
        SolveErrorKind::Numerics => Failure::not_converged(anyhow::anyhow!(msg)),
        SolveErrorKind::BadInput | SolveErrorKind::Stable => Failure::bad_input(anyhow::anyhow!(msg)),
    }
}

/// A model that could not be had.
pub fn source_failure(e: squeal::source::SourceError) -> Failure {
    use squeal::source::SourceError;
    match e {
        SourceError::Override { kv, problem } => Failure::bad_input(anyhow::anyhow!("--set {kv}: {problem}")),
        SourceError::NoParameters { name } => Failure::bad_input(anyhow::anyhow!(
            "--set: the example `{name}` has no parameters to set"
        )),
        SourceError::Case(c) => case_failure(c),
        e => Failure::bad_input(e),
    }
}

/// A brake case that cannot be read.
pub fn case_failure(e: squeal::source::CaseFileError) -> Failure {
    use squeal::source::CaseFileError;
    match e {
        CaseFileError::Field { .. } => Failure::bad_input(anyhow::anyhow!(
            "{e} (fix the value; `squeal model case` prints every field with its default)"
        )),
        e => Failure::bad_input(e),
    }
}

/// A μ grid given with `flag` that is not one.
pub fn grid_failure(flag: &str, e: squeal::grid::GridError) -> Failure {
    Failure::bad_input(anyhow::anyhow!(
        "{flag} {}: {}; {}",
        e.text,
        e.problem,
        squeal::grid::GRID_SYNTAX
    ))
}

/// A result file that cannot be read (bad input) or written (I/O).
pub fn file_failure(e: squeal::results::ResultFileError) -> Failure {
    if e.is_bad_input() {
        Failure::bad_input(e)
    } else {
        Failure::io(e)
    }
}

/// A library setting named by its field, worded with its flag: `t_end` →
/// `--t-end`.
pub fn flag(field: &str) -> String {
    format!("--{}", field.replace('_', "-"))
}
