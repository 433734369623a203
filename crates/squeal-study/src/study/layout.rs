//! Where the steps of a study write their results, under its output folder.

use std::path::{Path, PathBuf};

/// Periods of the lowest unstable mode integrated from a case's own GCHBM
/// solution (1.17 s on the brake), always to the end: with the paper's
/// β = 6.1 the brake's torus at μ = 0.33 grew a third line within 0.7 s and
/// its envelope jumped at 0.6 s (96 steps per period); a slower departure is
/// not resolved.
pub const FROM_SOLUTION_PERIODS: f64 = 1000.0;

/// Where the time integration at `mu` is written.
pub fn time_dir(out: &Path, mu: f64) -> PathBuf {
    out.join("time").join(format!("mu{mu}"))
}

/// Where case k's results are written.
pub fn case_dir(out: &Path, k: usize) -> PathBuf {
    out.join(format!("case{}", k + 1))
}

/// Where the integration from case k's GCHBM solution is written.
pub fn from_solution_dir(out: &Path, k: usize) -> PathBuf {
    case_dir(out, k).join("time_from_gchbm")
}

/// Where the harmonic-number study's results at Nh are written.
pub fn nh_dir(out: &Path, nh: usize) -> PathBuf {
    out.join("nh").join(format!("nh{nh}"))
}
