//! Continuation in μ (§5.3 of the paper): each point starts from the
//! previous one (sequential continuation, the paper's predictor) and is
//! solved afresh — statics, CEA, start, mode selection — when the warm
//! solve is not acceptable ([`Restart`]):
//!
//! - it did not converge or is not resolved;
//! - the number of unstable modes changed (a Hopf point was crossed: the
//!   mode selection decides p again);
//! - a periodic solution (p = 1) is Floquet-unstable (a torus may have been
//!   born: p + 1);
//! - one fundamental's first harmonic has vanished from the response (below
//!   [`VANISHED`](crate::steady_state::VANISHED) of the strongest: p − 1, as
//!   f₂ near μ = 0.36 in the paper).
//!
//! [`step`] is one point; [`sweep`] runs a grid in memory. Files and resuming
//! are the caller's (the `squeal-study` crate's sweep writes one file per
//! point and resumes from them).

use std::fmt;

use squeal_core::model::Model;

use crate::steady_state::{solve_steady_state, solve_warm, Settings, SolveError, SteadyState, WarmStart};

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

/// Why a warm result was not kept and the point was solved afresh.
#[derive(Debug)]
pub enum Restart {
    /// A fundamental vanished from the response.
    Vanished,
    /// The warm solve did not converge or is not resolved.
    NotConverged,
    /// A Hopf point was crossed.
    UnstableModesChanged { from: usize, to: usize },
    /// The cycle's largest Floquet exponent grows.
    CycleUnstable { max_real: f64 },
    /// The warm solve could not be set up.
    WarmFailed(SolveError),
}

impl fmt::Display for Restart {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Restart::Vanished => write!(f, "a fundamental vanished from the response"),
            Restart::NotConverged => write!(f, "the warm start did not converge"),
            Restart::UnstableModesChanged { from, to } => {
                write!(f, "the number of unstable modes changed ({from} → {to})")
            }
            Restart::CycleUnstable { max_real } => {
                write!(f, "the cycle became Floquet-unstable ({max_real:.3e} 1/s)")
            }
            Restart::WarmFailed(e) => write!(f, "{e}"),
        }
    }
}

/// Why the warm result `ss` from `prev` is not kept (`None`: it is).
pub fn rejection(ss: &SteadyState, prev: &Previous) -> Option<Restart> {
    if ss.vanished_diagnosis().is_some() {
        return Some(Restart::Vanished);
    }
    if !ss.is_valid() {
        return Some(Restart::NotConverged);
    }
    if ss.unstable_modes != prev.unstable_modes {
        return Some(Restart::UnstableModesChanged {
            from: prev.unstable_modes,
            to: ss.unstable_modes,
        });
    }
    if let Some(f) = ss.stability.as_ref().filter(|f| ss.p == 1 && !f.stable) {
        return Some(Restart::CycleUnstable { max_real: f.max_real });
    }
    None
}

/// One continuation step.
#[derive(Debug)]
pub struct Step {
    /// The steady state, or why none was attempted.
    pub result: Result<SteadyState, SolveError>,
    /// Whether the warm start from the previous point was kept.
    pub warm: bool,
    /// Why the previous point was not kept (none when there was none, or it was kept).
    pub restart: Option<Restart>,
}

impl Step {
    /// The predictor for the next point: this step's steady state when it is
    /// valid, else none (the next point is solved afresh).
    pub fn predictor(&self) -> Option<Previous> {
        self.result
            .as_ref()
            .ok()
            .filter(|ss| ss.is_valid())
            .map(Previous::of)
    }
}

/// One step of the continuation: the steady state at `mu`, warm from `prev`
/// when given and acceptable, else solved afresh.
pub fn step(
    model: &Model,
    mu: f64,
    s: &Settings,
    prev: Option<&Previous>,
    progress: &mut dyn FnMut(&str),
) -> Step {
    let mut restart = None;
    if let Some(pv) = prev {
        let why = match solve_warm(model, mu, s, &pv.warm, progress) {
            Ok(ss) => match rejection(&ss, pv) {
                None => {
                    return Step {
                        result: Ok(ss),
                        warm: true,
                        restart: None,
                    }
                }
                Some(r) => r,
            },
            Err(e) => Restart::WarmFailed(e),
        };
        progress(&format!("  starting afresh at μ = {mu}: {why}"));
        restart = Some(why);
    }
    Step {
        result: solve_steady_state(model, mu, s, progress),
        warm: false,
        restart,
    }
}

/// The steady states along `grid` by continuation, each point from the
/// previous valid one: one [`Step`] per μ, handed to `on_point` (index, μ,
/// step) as it is finished and returned in grid order. `progress` receives
/// the solver's lines.
pub fn sweep(
    model: &Model,
    grid: &[f64],
    s: &Settings,
    progress: &mut dyn FnMut(&str),
    on_point: &mut dyn FnMut(usize, f64, &Step),
) -> Vec<Step> {
    let mut prev: Option<Previous> = None;
    let mut steps = Vec::with_capacity(grid.len());
    for (i, &mu) in grid.iter().enumerate() {
        let st = step(model, mu, s, prev.as_ref(), progress);
        prev = st.predictor();
        on_point(i, mu, &st);
        steps.push(st);
    }
    steps
}
