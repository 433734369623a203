//! Continuation in μ (paper §5.3, SPEC §4): each point starts from the
//! previous one (sequential continuation, the paper's predictor) and is
//! solved afresh — statics, CEA, start, mode selection — when the warm
//! solve is not acceptable:
//!
//! - it did not converge or is not resolved;
//! - the number of unstable modes changed (a Hopf point was crossed: the
//!   mode selection decides p again);
//! - a periodic solution (p = 1) is Floquet-unstable (a torus may have been
//!   born: p + 1);
//! - one fundamental's first harmonic has vanished from the response (below
//!   [`VANISHED`] of the strongest: p − 1, as f₂ near μ = 0.36 in the paper).
//!
//! The kernel is one step; the caller owns the loop, the files and resuming.

use super::steady_state::{solve_steady_state, solve_warm, Settings, SetupError, SteadyState, WarmStart};
use crate::model::Model;

/// A fundamental whose largest first-harmonic amplitude is below this
/// fraction of the strongest one has vanished.
pub const VANISHED: f64 = 1e-3;

/// What a continuation step needs from the previous point.
#[derive(Clone, Debug)]
pub struct Previous {
    pub warm: WarmStart,
    /// Unstable modes of the CEA at the previous μ.
    pub unstable_modes: usize,
}

impl Previous {
    /// The predictor of a solved, valid point.
    pub fn of(ss: &SteadyState) -> Self {
        Previous {
            warm: WarmStart::of(ss),
            unstable_modes: ss.unstable_modes,
        }
    }
}

/// Why a warm result was not kept (`None`: it is).
pub fn rejection(ss: &SteadyState, prev: &Previous) -> Option<String> {
    if ss.vanished_diagnosis().is_some() {
        return Some("a fundamental vanished from the response".into());
    }
    if !ss.is_valid() {
        return Some("the warm start did not converge".into());
    }
    if ss.unstable_modes != prev.unstable_modes {
        return Some(format!(
            "the number of unstable modes changed ({} → {})",
            prev.unstable_modes, ss.unstable_modes
        ));
    }
    if let Some(f) = ss.stability.as_ref().filter(|f| ss.p == 1 && !f.stable) {
        return Some(format!(
            "the cycle became Floquet-unstable ({:.3e} 1/s)",
            f.max_real
        ));
    }
    None
}

/// One step of the continuation: the steady state at `mu`, warm from `prev`
/// when given and acceptable, else solved afresh. Returns the state and
/// whether the warm start was kept (with the reason when it was not).
pub fn step(
    model: &Model,
    mu: f64,
    s: &Settings,
    prev: Option<&Previous>,
    progress: &mut dyn FnMut(&str),
) -> (Result<SteadyState, SetupError>, bool, Option<String>) {
    let mut why = None;
    if let Some(pv) = prev {
        match solve_warm(model, mu, s, &pv.warm, progress) {
            Ok(ss) => match rejection(&ss, pv) {
                None => return (Ok(ss), true, None),
                Some(r) => why = Some(r),
            },
            Err(e) => why = Some(e.to_string()),
        }
        if let Some(r) = &why {
            progress(&format!("  starting afresh at μ = {mu}: {r}"));
        }
    }
    (solve_steady_state(model, mu, s, progress), false, why)
}
