//! One steady state at a given μ, from the model to the coefficients of every
//! dof: the chain that `squeal solve`, the μ continuation and the tests share.
//!
//! 1. statics and the CEA's unstable modes at μ (SPEC §4 inputs);
//! 2. the problem at the chosen condensation level (eqs. 17, 32–36, or the
//!    gap condensation of SPEC §4);
//! 3. the start: for p = 1, eq. (38) with the describing-function η, then the
//!    amplitude-controlled Newton; for p ≥ 2 first the *build-up* (ours): each
//!    mode's own limit cycle (p = 1), combined into a p-frequency start
//!    (harmonic m of mode j becomes k = m·eⱼ, the static shifts add), which the
//!    amplitude control then corrects for the modes' interaction. A mode
//!    whose own cycle does not converge falls back to eq. (38);
//! 4. the GCHBM least-squares solve and the plain harmonic-balance polish;
//! 5. the resolution check (ours): the converged point is evaluated on an AFT
//!    grid twice as fine; where the contacts open, the sampled law is not
//!    smooth and its AFT error decays only like Nτ⁻² (measured on generated
//!    Hoffmann pads: 1.6e-4, 2.4e-5, 1.1e-5 at Nτ = 128, 256, 512). If the fine
//!    grid's relative residual exceeds [`RESOLUTION_TOL`], Nτ is doubled and
//!    the solve repeated from the point, up to [`MAX_SAMPLES`] samples;
//! 6. every dof recovered (eq. 36 or the gap recovery) as [`Coefficients`];
//! 7. the Floquet exponents by Hill's method on every dof
//!    ([`crate::stability::floquet`]) when the eigenproblem is at most
//!    [`MAX_HILL_SIZE`], else on the largest modal basis within that size
//!    ([`hill_modal`]); for a torus they are computed only with
//!    `Settings::torus_hill`, and then reported, not acted on (Hill's
//!    accuracy on the brake's tori is tens of 1/s). An unstable cycle is not
//!    what a brake settles on:
//!    the growing-cycle family is then continued beyond it
//!    ([`continue_to_steady_state`]) to the next cycle, up to
//!    [`MAX_ALTERNATIVES`] times, and the first stable one is returned (the
//!    unstable ones are listed in [`SteadyState::passed`]).

use std::time::Instant;

use serde::Serialize;

use super::amplitude_control::{
    amplitude_controlled, settle_one_amplitude, slow_flow_jacobian, AmplitudeOptions, AmplitudeResult,
};
use super::constraint::Linearization;
use super::gchbm::{polish, solve, GchbmOptions, Solution, Start};
use super::growth_branch::{continue_to_steady_state, BranchOptions, BranchPoint};
use super::initialization::{estimate_eta, initial_guess, unstable_modes, StartMode};
use super::problem::{coef_index, HarmonicBalance};
use super::torus_start;
use super::{Coefficients, GapProblem, HbProblem, Partition};
use crate::model::Model;
use crate::stability::floquet::{hill, hill_modal, hill_size, Floquet};
use crate::statics::{solve_static, StaticOptions};
use crate::time_integration::SecondOrderSystem;
use faer::c64;

/// Largest fine-grid relative residual accepted by the resolution check.
pub const RESOLUTION_TOL: f64 = 1e-4;
/// Largest AFT grid (Nτᵖ samples) the resolution check refines to.
pub const MAX_SAMPLES: usize = 1 << 16;
/// Largest Hill eigenproblem (complex, dense) solved for the stability.
pub const MAX_HILL_SIZE: usize = 1200;
/// How many unstable cycles are passed on the way to a stable one.
pub const MAX_ALTERNATIVES: usize = 3;

/// Which unknowns the harmonic balance keeps.
#[derive(Clone, Copy, Debug, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Condensation {
    /// All dofs.
    None,
    /// The nonlinear dofs (eqs. 32–36).
    Nonlinear,
    /// The contact gaps (SPEC §4).
    Gaps,
}

/// Which unstable modes give the fundamentals.
#[derive(Clone, Debug, PartialEq)]
pub enum ModeChoice {
    /// All unstable modes at μ, at most 3.
    Auto,
    /// The p most unstable.
    Count(usize),
    /// The unstable modes nearest to these frequencies [Hz].
    Select(Vec<f64>),
}

/// Settings of one steady-state solve.
#[derive(Clone, Debug)]
pub struct Settings {
    pub nh: usize,
    pub modes: ModeChoice,
    pub condense: Condensation,
    /// Samples per torus axis (default: the power of two ≥ 8·Nh, at least 16).
    pub n_tau: Option<usize>,
    /// η of eq. (38) per mode (default: the describing-function estimate).
    pub eta: Option<Vec<f64>>,
    pub linearization: Linearization,
    /// J₁ and J₂ tolerances (default 1e-9 with describing, else 1e-2).
    pub eps1: Option<f64>,
    pub eps2: Option<f64>,
    pub max_iterations: usize,
    pub amplitude_control: bool,
    /// Refine Nτ until the solution is resolved (step 5 above).
    pub resolution_check: bool,
    /// Pass Floquet-unstable cycles on to the next one (step 7 above).
    pub pass_unstable: bool,
    /// Hill's method on a torus too (step 7 above; a cycle always has it).
    /// On the brake it is not conclusive (its trivial exponents are tens of
    /// 1/s off zero) and it is most of a torus's cost: 16 of 17 s of a warm
    /// Nh = 5 torus solve.
    pub torus_hill: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            nh: 3,
            modes: ModeChoice::Auto,
            condense: Condensation::Nonlinear,
            n_tau: None,
            eta: None,
            linearization: Linearization::Describing,
            eps1: None,
            eps2: None,
            max_iterations: 200,
            amplitude_control: true,
            resolution_check: true,
            pass_unstable: true,
            torus_hill: true,
        }
    }
}

/// Why no solve was attempted.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    /// The settings do not fit the model (names the option).
    #[error("{0}")]
    BadInput(String),
    /// Statics or the CEA failed.
    #[error("{0}")]
    Numerics(String),
    /// The sliding equilibrium is stable at μ: there is no squeal to compute.
    #[error("{0}")]
    Stable(String),
}

/// Per mode of a p ≥ 2 build-up: its own cycle (p = 1).
#[derive(Clone, Debug, Serialize)]
pub struct BuildUpMode {
    pub cea_frequency_hz: f64,
    pub converged: bool,
    pub frequency_hz: f64,
    pub iterations: usize,
    /// Floquet-stable outright (when computed).
    pub stable: Option<bool>,
}

/// The resolution check's record.
#[derive(Clone, Debug, Serialize)]
pub struct Resolution {
    /// Nτ of the final solution and of the grid it was checked on (none when
    /// a finer grid would exceed [`MAX_SAMPLES`]).
    pub n_tau: usize,
    pub check_n_tau: Option<usize>,
    /// Relative residual of the final solution on the check grid.
    pub check_j1: Option<f64>,
    /// How many times Nτ was doubled.
    pub refinements: usize,
    pub resolved: bool,
}

/// One steady state and how it was reached.
pub struct SteadyState {
    pub mu: f64,
    pub p: usize,
    pub nh: usize,
    pub n_tau: usize,
    /// Unknowns of the solve (coefficients and frequencies).
    pub unknowns: usize,
    pub harmonic_count: usize,
    /// Unstable modes of the CEA at μ.
    pub unstable_modes: usize,
    pub modes: Vec<StartMode>,
    pub etas: Vec<f64>,
    pub build_up: Vec<BuildUpMode>,
    /// With `--modes auto`, why this p (empty otherwise).
    pub selection: String,
    pub amplitude: Option<AmplitudeResult>,
    /// Per fundamental, the unknown whose eⱼ sine coefficient is held at 0.
    pub phase_dofs: Vec<usize>,
    pub solution: Solution,
    /// ‖x_polished − x‖/‖x‖ of the plain harmonic-balance Newton.
    pub polish_distance: Option<f64>,
    pub resolution: Option<Resolution>,
    /// Every dof of the model.
    pub coefficients: Coefficients,
    /// Floquet exponents (p = 1, when computed).
    pub stability: Option<Floquet>,
    /// Unstable cycles found and passed on the way to this one.
    pub passed: Vec<PassedCycle>,
    /// p ≥ 2: eigenvalues [Re, Im] 1/s of the amplitudes' linearized slow
    /// flow ([`super::amplitude_control::slow_flow_jacobian`]); empty when not
    /// computed.
    pub slow_flow: Vec<[f64; 2]>,
    pub wall_time_s: f64,
    /// Where the wall time went, by stage (this thread's).
    pub stage_times: crate::profile::StageTimes,
}

/// A converged but unstable cycle that was passed.
#[derive(Clone, Debug, Serialize)]
pub struct PassedCycle {
    pub frequency_hz: f64,
    /// First-harmonic amplitude at the phase unknown.
    pub amplitude: f64,
    /// Largest real part of its non-trivial Floquet exponents [1/s].
    pub max_real: f64,
}

impl SteadyState {
    /// Converged and (if checked) resolved: the harmonic balance holds.
    pub fn is_converged_and_resolved(&self) -> bool {
        self.solution.converged && self.resolution.as_ref().is_none_or(|r| r.resolved)
    }

    /// A result: converged, resolved, and with every fundamental present in
    /// the response (a p ≥ 2 solution whose fundamental vanished is the
    /// (p − 1)-frequency one, not a p-frequency result).
    pub fn is_valid(&self) -> bool {
        self.is_converged_and_resolved() && self.vanished_fundamental().is_none()
    }

    /// The first fundamental whose largest first-harmonic amplitude is below
    /// [`super::continuation::VANISHED`] of the strongest (p ≥ 2): the solution is
    /// then the (p − 1)-frequency one with a J₂ constraint met at zero
    /// amplitude (on the brake at μ = 0.29 the torus started along the
    /// cycle's growing Floquet mode ended with that mode at 1e-10 m).
    pub fn vanished_fundamental(&self) -> Option<usize> {
        let a = self.coefficients.fundamental_amplitudes();
        let top = a.iter().copied().fold(0.0, f64::max);
        if a.len() < 2 {
            return None;
        }
        a.iter().position(|&x| x < super::continuation::VANISHED * top)
    }

    /// Why a converged and resolved p ≥ 2 solution is not a result: the
    /// fundamental that vanished (`None` when none did, or when the solve
    /// failed for another reason).
    pub fn vanished_diagnosis(&self) -> Option<String> {
        let j = self
            .vanished_fundamental()
            .filter(|_| self.is_converged_and_resolved())?;
        Some(format!(
            "mode vanished: fundamental {} ({:.4} Hz) has no amplitude in the response; this is the {}-frequency solution",
            j + 1,
            self.frequencies_hz()[j],
            self.p - 1
        ))
    }

    /// Fundamentals [Hz].
    pub fn frequencies_hz(&self) -> Vec<f64> {
        self.solution
            .omega
            .iter()
            .map(|w| w / (2.0 * std::f64::consts::PI))
            .collect()
    }
}

/// The problem at a condensation level.
pub fn make_problem<'a>(
    sys: &'a SecondOrderSystem,
    model: &Model,
    u_static: &[f64],
    condense: Condensation,
    p: usize,
    nh: usize,
    n_tau: usize,
) -> Result<Box<dyn HarmonicBalance + 'a>, SetupError> {
    Ok(match condense {
        Condensation::None => Box::new(HbProblem::condensed(
            sys,
            p,
            nh,
            n_tau,
            Partition::full(model.dofs()),
        )),
        Condensation::Nonlinear => Box::new(HbProblem::condensed(
            sys,
            p,
            nh,
            n_tau,
            Partition::new(model.dofs(), &model.nonlinear_dof_list()),
        )),
        Condensation::Gaps => Box::new(
            GapProblem::new(sys, p, nh, n_tau, u_static)
                .map_err(|e| SetupError::BadInput(format!("--condense gaps: {e}")))?,
        ),
    })
}

/// The default Nτ for Nh: twice what a polynomial law of degree 3 needs
/// (4·Nh). Where contacts open, a solution at 4·Nh was at times too far from
/// the resolved one for the refinement to reach it (two-mode model, μ = 0.3,
/// Nh = 5: Nτ = 32 failed, 64 converged).
pub fn default_n_tau(nh: usize) -> usize {
    (8 * nh).next_power_of_two().max(16)
}

/// Every dof's coefficients of the solution (z, ω) of `prob`.
pub fn full_coefficients(prob: &mut dyn HarmonicBalance, z: &[f64], omega: &[f64]) -> Coefficients {
    let n = prob.system().dofs();
    let zf = prob.recover(z, omega);
    let rows = prob.harmonics().len();
    Coefficients {
        k: prob.harmonics().to_vec(),
        cos: (0..rows)
            .map(|r| (0..n).map(|d| zf[coef_index(r, false) * n + d]).collect())
            .collect(),
        sin: (0..rows)
            .map(|r| {
                (0..n)
                    .map(|d| {
                        if r == 0 {
                            0.0
                        } else {
                            zf[coef_index(r, true) * n + d]
                        }
                    })
                    .collect()
            })
            .collect(),
    }
}

/// A p-frequency start from p single-frequency cycles `cycles[j]` = (z, ω,
/// phase dof) of the p = 1 problem with the same block layout: harmonic m of
/// cycle j goes to the row k = m·eⱼ, the static rows' shifts from `z_static`
/// add up, every mixed harmonic starts at 0.
pub fn combine_cycles(
    prob: &dyn HarmonicBalance,
    z_static: &[f64],
    cycles: &[(Vec<f64>, f64, usize)],
    shapes: Vec<Vec<faer::c64>>,
) -> Start {
    let n = prob.block();
    let mut z = vec![0.0; prob.len()];
    z[..n].copy_from_slice(&z_static[..n]);
    for (zj, _, _) in cycles {
        for i in 0..n {
            z[i] += zj[i] - z_static[i];
        }
    }
    // A cycle whose fundamental is negative at its phase dof is shifted by
    // half a period (harmonic m times (−1)^m), so that every amplitude of the
    // start is positive.
    let flip: Vec<bool> = cycles
        .iter()
        .map(|(zj, _, d)| zj[coef_index(1, false) * n + d] < 0.0)
        .collect();
    for (r, k) in prob.harmonics().iter().enumerate().skip(1) {
        let nonzero: Vec<usize> = (0..k.len()).filter(|&j| k[j] != 0).collect();
        if let [j] = nonzero[..] {
            let m = k[j] as usize;
            let zj = &cycles[j].0;
            let sign = if flip[j] && m % 2 == 1 { -1.0 } else { 1.0 };
            for sine in [false, true] {
                let (dst, src) = (coef_index(r, sine) * n, coef_index(m, sine) * n);
                for i in 0..n {
                    z[dst + i] = sign * zj[src + i];
                }
            }
        }
    }
    Start {
        z,
        omega: cycles.iter().map(|c| c.1).collect(),
        shapes,
        phase_dofs: cycles.iter().map(|c| c.2).collect(),
    }
}

struct Prepared {
    sys: SecondOrderSystem,
    u_static: Vec<f64>,
    modes: Vec<StartMode>,
    /// Number of unstable modes at μ.
    unstable: usize,
    length: f64,
}

fn prepare(model: &Model, mu: f64, s: &Settings) -> Result<Prepared, SetupError> {
    let bad = SetupError::BadInput;
    if s.nh == 0 {
        return Err(bad("--nh 0: the harmonic order must be at least 1".into()));
    }
    if s.nh > 64 {
        return Err(bad(format!("--nh {}: at most 64", s.nh)));
    }
    if !(mu.is_finite() && mu >= 0.0) {
        return Err(bad(format!("--mu {mu}: the friction coefficient must be ≥ 0")));
    }
    let st = solve_static(model, mu, &StaticOptions::default())
        .map_err(|e| SetupError::Numerics(format!("at μ = {mu}: {e}")))?;
    let sys =
        SecondOrderSystem::from_model(model, mu).ok_or_else(|| bad("the mass matrix is singular".into()))?;
    let unstable = unstable_modes(&sys, &st.u).map_err(SetupError::Numerics)?;
    if unstable.is_empty() {
        return Err(SetupError::Stable(format!("no unstable mode at μ = {mu}: the sliding equilibrium is stable, there is no squeal to compute (see `squeal stability`)")));
    }
    let mut modes = match &s.modes {
        ModeChoice::Auto => unstable[..unstable.len().min(3)].to_vec(),
        ModeChoice::Count(p) => {
            if *p == 0 || *p > unstable.len() {
                return Err(bad(format!(
                    "--modes {p}: there are {} unstable mode(s) at μ = {mu}; give 1 … {}",
                    unstable.len(),
                    unstable.len()
                )));
            }
            if *p > 3 {
                return Err(bad(format!("--modes {p}: at most 3 fundamental frequencies")));
            }
            unstable[..*p].to_vec()
        }
        ModeChoice::Select(freqs) => {
            if freqs.len() > 3 {
                return Err(bad("--select: at most 3 fundamental frequencies".into()));
            }
            let mut chosen: Vec<StartMode> = Vec::new();
            for &f in freqs {
                let w = 2.0 * std::f64::consts::PI * f;
                let m = unstable
                    .iter()
                    .filter(|m| !chosen.iter().any(|c| c.s == m.s))
                    .min_by(|x, y| (x.s.im - w).abs().total_cmp(&(y.s.im - w).abs()))
                    .ok_or_else(|| {
                        bad(format!(
                            "--select: more frequencies than unstable modes ({})",
                            unstable.len()
                        ))
                    })?;
                chosen.push(m.clone());
            }
            chosen
        }
    };
    modes.sort_by(|x, y| x.s.im.total_cmp(&y.s.im));
    let length = st
        .contacts
        .iter()
        .map(|c| c.penetration.abs())
        .fold(0.0, f64::max);
    Ok(Prepared {
        sys,
        u_static: st.u,
        unstable: unstable.len(),
        modes,
        length: if length > 0.0 { length } else { 1e-3 },
    })
}

fn gchbm_options(s: &Settings) -> GchbmOptions {
    let loose = if s.linearization == Linearization::Describing {
        1e-9
    } else {
        1e-2
    };
    GchbmOptions {
        eps1: s.eps1.unwrap_or(loose),
        eps2: s.eps2.unwrap_or(loose),
        max_iterations: s.max_iterations,
        linearization: s.linearization,
    }
}

/// eq. (38) → amplitude control → GCHBM on `prob` for `modes`; the amplitude
/// control's record and the start used are returned with the solution.
fn solve_from_38(
    prob: &mut dyn HarmonicBalance,
    pr: &Prepared,
    modes: &[StartMode],
    etas: &[f64],
    given_eta: bool,
    s: &Settings,
) -> (Option<AmplitudeResult>, Start, Solution) {
    let start38 = initial_guess(&*prob, &pr.u_static, modes, etas);
    let ac = s.amplitude_control.then(|| {
        let opts = AmplitudeOptions {
            initial_fraction: if given_eta { 1.0 } else { 0.1 },
            ..Default::default()
        };
        amplitude_controlled(prob, &start38, &opts)
    });
    let start = match &ac {
        Some(r) if r.converged => r.start.clone(),
        _ => start38,
    };
    let sol = solve(prob, &start, &gchbm_options(s));
    (ac, start, sol)
}

/// Floquet exponents of a converged p = 1 solution of `prob` (Hill, every
/// dof), when the eigenproblem is small enough.
fn floquet_of(
    prob: &mut dyn HarmonicBalance,
    sys: &SecondOrderSystem,
    nh: usize,
    sol: &Solution,
) -> Option<Floquet> {
    if prob.p() != 1 || !sol.converged {
        return None;
    }
    let c = full_coefficients(prob, &sol.z, &sol.omega);
    floquet_of_solution(sys, nh, &c, &sol.omega)
}

/// Floquet exponents of the cycle or torus with every dof's coefficients `c`
/// and fundamentals `omega`: Hill on every dof, or on the largest modal
/// basis within [`MAX_HILL_SIZE`].
pub fn floquet_of_solution(
    sys: &SecondOrderSystem,
    nh: usize,
    c: &Coefficients,
    omega: &[f64],
) -> Option<Floquet> {
    let p = omega.len();
    if hill_size(sys.dofs(), p, nh) <= MAX_HILL_SIZE {
        hill(sys, c, omega, nh).ok()
    } else {
        // A basis of fewer modes than 2p cannot hold the p fundamentals'
        // perturbations and their trivial exponents: no verdict.
        let m = MAX_HILL_SIZE / hill_size(1, p, nh);
        (m >= 2 * p)
            .then(|| hill_modal(sys, c, omega, nh, m).ok())
            .flatten()
    }
}

/// One mode's own cycle (p = 1) and how it was reached.
struct Single {
    ac: Option<AmplitudeResult>,
    start: Start,
    sol: Solution,
    stability: Option<Floquet>,
    passed: Vec<PassedCycle>,
}

/// The cycle of one mode, with unstable cycles passed along its
/// growing-cycle family: a cycle counts as unstable when more of its
/// non-trivial Floquet exponents grow than the `others` other fundamentals
/// of a torus being built account for (one unstable pair each).
#[allow(clippy::too_many_arguments)]
fn settle_single(
    prob: &mut dyn HarmonicBalance,
    pr: &Prepared,
    mode: &StartMode,
    eta: f64,
    given_eta: bool,
    s: &Settings,
    others: usize,
    progress: &mut dyn FnMut(&str),
) -> Single {
    let (ac, start, mut sol) = solve_from_38(prob, pr, std::slice::from_ref(mode), &[eta], given_eta, s);
    let mut stability = floquet_of(prob, &pr.sys, s.nh, &sol);
    let mut passed = Vec::new();
    let n = prob.block();
    let ci = coef_index(prob.fundamental_row(0), false) * n + start.phase_dofs[0];
    let two_pi = 2.0 * std::f64::consts::PI;
    while s.amplitude_control && s.pass_unstable && passed.len() < MAX_ALTERNATIVES {
        let Some(f) = stability.as_ref() else { break };
        if f.unstable_count(sol.omega[0]) <= 2 * others {
            break;
        }
        let own = f.max_real;
        passed.push(PassedCycle {
            frequency_hz: sol.omega[0] / two_pi,
            amplitude: sol.z[ci].abs(),
            max_real: own,
        });
        progress(&format!(
            "  the cycle at {:.4} Hz is unstable (Floquet exponent {own:.3e} 1/s): continuing to the next one",
            sol.omega[0] / two_pi
        ));
        let from = BranchPoint {
            z: sol.z.clone(),
            omega: sol.omega[0],
            sigma: 0.0,
        };
        let mut hist = Vec::new();
        let Some(pt) = continue_to_steady_state(
            prob,
            start.phase_dofs[0],
            &from,
            &BranchOptions::default(),
            &mut hist,
        ) else {
            break;
        };
        let st = Start {
            z: pt.z,
            omega: vec![pt.omega],
            ..start.clone()
        };
        let next = solve(prob, &st, &gchbm_options(s));
        if !next.converged {
            break;
        }
        sol = next;
        stability = floquet_of(prob, &pr.sys, s.nh, &sol);
    }
    Single {
        ac,
        start,
        sol,
        stability,
        passed,
    }
}

/// Solves for the steady state of `model` at `mu`. `progress` receives one
/// line per stage.
pub fn solve_steady_state(
    model: &Model,
    mu: f64,
    s: &Settings,
    progress: &mut dyn FnMut(&str),
) -> Result<SteadyState, SetupError> {
    let clock = Instant::now();
    let stages0 = crate::profile::snapshot();
    let pr = prepare(model, mu, s)?;
    let p_max = pr.modes.len();
    let n_tau = s.n_tau.unwrap_or_else(|| default_n_tau(s.nh));
    if n_tau < 2 * s.nh + 1 {
        return Err(SetupError::BadInput(format!(
            "--n-tau {n_tau}: must be at least 2·Nh + 1 = {}",
            2 * s.nh + 1
        )));
    }
    if n_tau.pow(p_max as u32) > 1 << 22 {
        return Err(SetupError::BadInput(format!(
            "--n-tau {n_tau}: {n_tau}^{p_max} samples is too many"
        )));
    }
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut prob = make_problem(&pr.sys, model, &pr.u_static, s.condense, p_max, s.nh, n_tau)?;
    let etas: Vec<f64> = match &s.eta {
        None => (0..p_max)
            .map(|j| {
                estimate_eta(&mut *prob, &pr.u_static, &pr.modes, j, pr.length).unwrap_or(0.5 * pr.length)
            })
            .collect(),
        Some(e) if e.len() == p_max && e.iter().all(|x| x.is_finite() && *x > 0.0) => e.clone(),
        Some(_) => {
            return Err(SetupError::BadInput(format!(
                "--eta: give {p_max} positive values"
            )))
        }
    };
    progress(&format!(
        "GCHBM at μ = {mu}: {} mode(s) ({} Hz), Nh = {}, N_c = {}, Nτ = {n_tau}, {} unknowns, η = {etas:?}",
        p_max,
        pr.modes
            .iter()
            .map(|m| format!("{:.3}", m.s.im / two_pi))
            .collect::<Vec<_>>()
            .join(", "),
        s.nh,
        prob.harmonics().len() - 1,
        prob.len() + p_max,
    ));
    let mut build_up = Vec::new();
    let mut selection = String::new();
    // (problem, ac, start, solution, passed cycles) of the answer; no
    // problem: the p_max one above.
    let mut outcome = None;
    if p_max == 1 {
        let sg = settle_single(
            &mut *prob,
            &pr,
            &pr.modes[0],
            etas[0],
            s.eta.is_some(),
            s,
            0,
            progress,
        );
        outcome = Some((None, sg.ac, sg.start, sg.sol, sg.passed));
    } else if s.amplitude_control && s.eta.is_none() {
        // Build-up: each mode's own cycle (unstable only towards the others).
        let mut singles = Vec::new();
        for (j, m) in pr.modes.iter().enumerate() {
            let mut one = make_problem(&pr.sys, model, &pr.u_static, s.condense, 1, s.nh, n_tau)?;
            let sg = settle_single(&mut *one, &pr, m, etas[j], false, s, p_max - 1, progress);
            build_up.push(BuildUpMode {
                cea_frequency_hz: m.s.im / two_pi,
                converged: sg.sol.converged,
                frequency_hz: sg.sol.omega[0] / two_pi,
                iterations: sg.sol.iterations,
                stable: sg.stability.as_ref().map(|f| f.stable),
            });
            progress(&format!(
                "  build-up: mode {} alone {} at {:.4} Hz{}",
                j + 1,
                if sg.sol.converged {
                    "converged"
                } else {
                    "did not converge"
                },
                sg.sol.omega[0] / two_pi,
                match sg.stability.as_ref().map(|f| f.stable) {
                    Some(true) => ", Floquet-stable",
                    Some(false) => ", Floquet-unstable",
                    None => "",
                }
            ));
            singles.push((one, sg));
        }
        // --modes auto: a single-mode cycle that is stable outright is the
        // steady state (the other modes are suppressed by it).
        let stable_single = (s.modes == ModeChoice::Auto)
            .then(|| {
                singles
                    .iter()
                    .position(|(_, sg)| sg.stability.as_ref().is_some_and(|f| f.stable))
            })
            .flatten();
        if let Some(j) = stable_single {
            selection = format!(
                "p = 1: the cycle of mode {} ({:.4} Hz) is Floquet-stable, the other unstable modes are suppressed",
                j + 1,
                singles[j].1.sol.omega[0] / two_pi
            );
            let (one, sg) = singles.swap_remove(j);
            outcome = Some((Some(one), sg.ac, sg.start, sg.sol, sg.passed));
        } else if singles.iter().all(|(_, sg)| sg.sol.converged) {
            let cycles: Vec<(Vec<f64>, f64, usize)> = singles
                .iter()
                .map(|(_, sg)| (sg.sol.z.clone(), sg.sol.omega[0], sg.start.phase_dofs[0]))
                .collect();
            // The static state alone: eq. (38) with no mode.
            let z_static = initial_guess(&*prob, &pr.u_static, &[], &[]).z;
            let shapes = pr.modes.iter().map(|m| m.shape.clone()).collect();
            let combined = combine_cycles(&*prob, &z_static, &cycles, shapes);
            let ac = amplitude_controlled(
                &mut *prob,
                &combined,
                &AmplitudeOptions {
                    initial_fraction: 1.0,
                    ..Default::default()
                },
            );
            let start = if ac.converged { ac.start.clone() } else { combined };
            let sol = solve(&mut *prob, &start, &gchbm_options(s));
            if sol.converged {
                if s.modes == ModeChoice::Auto {
                    selection = format!("p = {p_max}: no single-mode cycle is Floquet-stable");
                }
                outcome = Some((None, Some(ac), start, sol, Vec::new()));
            } else {
                // (Tried and dropped: the least unstable cycle whole with the
                // others at 10 % of their own. On the brake at μ = 0.3 the
                // amplitude control found that small component decaying,
                // σ = −3.6 1/s, and stalled.)
                progress(&format!(
                    "  build-up start did not converge (amplitude control: {}; GCHBM: {}, J1 = {:.2e}, J2 = {:.2e}); starting from eq. (38)",
                    ac.summary(),
                    sol.diagnosis,
                    sol.j1,
                    sol.j2
                ));
            }
        }
    }
    let (prob, ac, start, sol, passed) = match outcome {
        Some((one, ac, start, sol, passed)) => (one.unwrap_or(prob), ac, start, sol, passed),
        None => {
            let (ac, start, sol) = solve_from_38(&mut *prob, &pr, &pr.modes, &etas, s.eta.is_some(), s);
            (prob, ac, start, sol, Vec::new())
        }
    };
    let p = prob.p();
    if let Some(r) = &ac {
        progress(&format!(
            "  amplitude control: {} after {} steps",
            r.diagnosis,
            r.history.len()
        ));
    }
    let mut modes = if p == 1 && p_max > 1 {
        // The mode the chosen single cycle came from.
        let w = sol.omega[0];
        let j = (0..p_max)
            .min_by(|&a, &b| {
                (pr.modes[a].s.im - w)
                    .abs()
                    .total_cmp(&(pr.modes[b].s.im - w).abs())
            })
            .unwrap_or(0);
        vec![pr.modes[j].clone()]
    } else {
        pr.modes.clone()
    };
    let fin = Finish {
        model,
        pr: &pr,
        s,
        n_tau,
    };
    let mut ss = fin.run(prob, start, sol, progress)?;
    ss.amplitude = ac;
    if let Some((note, m2, torus)) = torus_from_cycle(&fin, &ss, &modes[0], progress)? {
        selection = note;
        modes.push(m2);
        ss = torus;
    }
    ss.mu = mu;
    ss.modes = modes;
    ss.etas = etas;
    ss.build_up = build_up;
    ss.selection = selection;
    ss.passed = passed;
    ss.wall_time_s = clock.elapsed().as_secs_f64();
    ss.stage_times = crate::profile::snapshot().since(&stages0);
    Ok(ss)
}

/// What every solve ends with: the resolution check, the Floquet exponents,
/// the polish and every dof's coefficients.
#[derive(Clone, Copy)]
struct Finish<'a> {
    model: &'a Model,
    pr: &'a Prepared,
    s: &'a Settings,
    n_tau: usize,
}

impl<'a> Finish<'a> {
    fn run(
        &self,
        mut prob: Box<dyn HarmonicBalance + 'a>,
        start: Start,
        mut sol: Solution,
        progress: &mut dyn FnMut(&str),
    ) -> Result<SteadyState, SetupError> {
        let (model, pr, s, n_tau) = (self.model, self.pr, self.s, self.n_tau);
        let p = prob.p();
        // Resolution check.
        let mut n_tau_now = n_tau;
        let mut resolution = None;
        if sol.converged && s.resolution_check {
            let mut refinements = 0;
            loop {
                let fine = 2 * n_tau_now;
                if fine.pow(p as u32) > MAX_SAMPLES {
                    // No finer grid within the budget: this one is not checked.
                    resolution = Some(Resolution {
                        n_tau: n_tau_now,
                        check_n_tau: None,
                        check_j1: None,
                        refinements,
                        resolved: true,
                    });
                    break;
                }
                let mut fp = make_problem(&pr.sys, model, &pr.u_static, s.condense, p, s.nh, fine)?;
                let ev = fp.evaluate(&sol.z, &sol.omega, false);
                let j1 = ev.r.iter().map(|x| x * x).sum::<f64>().sqrt() / ev.scale;
                let resolved = j1 <= RESOLUTION_TOL;
                resolution = Some(Resolution {
                    n_tau: n_tau_now,
                    check_n_tau: Some(fine),
                    check_j1: Some(j1),
                    refinements,
                    resolved,
                });
                if resolved {
                    break;
                }
                progress(&format!(
                    "  Nτ = {n_tau_now} does not resolve the solution (residual {j1:.1e} on Nτ = {fine}): refining"
                ));
                let st = Start {
                    z: sol.z.clone(),
                    omega: sol.omega.clone(),
                    ..start.clone()
                };
                let mut fine_sol = solve(&mut *fp, &st, &gchbm_options(s));
                if !fine_sol.converged && s.amplitude_control {
                    // Newton in (z, ω, σ) at the coarse amplitudes first.
                    let opts = AmplitudeOptions {
                        initial_fraction: 1.0,
                        ..Default::default()
                    };
                    let ac = amplitude_controlled(&mut *fp, &st, &opts);
                    if ac.converged {
                        fine_sol = solve(&mut *fp, &ac.start, &gchbm_options(s));
                    }
                }
                if !fine_sol.converged {
                    break;
                }
                sol = fine_sol;
                prob = fp;
                n_tau_now = fine;
                refinements += 1;
            }
        }
        let polish_distance = if sol.converged {
            polish(&mut *prob, &sol, &start.phase_dofs).map(|x| x.2)
        } else {
            None
        };
        let coefficients = full_coefficients(&mut *prob, &sol.z, &sol.omega);
        // Cycles and tori alike; a torus's verdict is reported, not acted on
        // (on the brake Hill's accuracy, `trivial_error`, is tens of 1/s).
        let stability = if sol.converged && (p == 1 || s.torus_hill) {
            floquet_of_solution(&pr.sys, s.nh, &coefficients, &sol.omega)
        } else {
            None
        };
        let slow_flow = if p >= 2 && sol.converged {
            let at = Start {
                z: sol.z.clone(),
                omega: sol.omega.clone(),
                ..start.clone()
            };
            slow_flow_jacobian(&mut *prob, &at, &AmplitudeOptions::default())
                .and_then(|j| j.eigenvalues().ok())
                .map(|ev| ev.iter().map(|e| [e.re, e.im]).collect())
                .unwrap_or_default()
        } else {
            Vec::new()
        };
        Ok(SteadyState {
            mu: 0.0,
            p,
            nh: s.nh,
            n_tau: n_tau_now,
            unknowns: prob.len() + p,
            harmonic_count: prob.harmonics().len() - 1,
            unstable_modes: pr.unstable,
            modes: pr.modes.clone(),
            etas: Vec::new(),
            build_up: Vec::new(),
            selection: String::new(),
            amplitude: None,
            phase_dofs: start.phase_dofs.clone(),
            solution: sol,
            polish_distance,
            resolution,
            coefficients,
            stability,
            passed: Vec::new(),
            slow_flow,
            wall_time_s: 0.0,
            stage_times: Default::default(),
        })
    }
}

/// Torus starts tried from a growing Floquet perturbation: the second
/// fundamental's first-harmonic amplitude as a fraction of the cycle's.
const TORUS_RATIOS: [f64; 2] = [0.05, 0.2];

/// The torus (p = 2) that a Floquet-growing cycle `ss` (p = 1) leads to, from
/// its most unstable perturbation ([`super::torus_start`]): (selection note,
/// the new fundamental's mode, the torus), or `None` when the cycle has no
/// growing perturbation or no torus with both fundamentals present is found.
fn torus_from_cycle(
    fin: &Finish,
    ss: &SteadyState,
    mode1: &StartMode,
    progress: &mut dyn FnMut(&str),
) -> Result<Option<(String, StartMode, SteadyState)>, SetupError> {
    let s = fin.s;
    if !(s.modes == ModeChoice::Auto && s.amplitude_control && ss.p == 1 && ss.is_valid()) {
        return Ok(None);
    }
    let Some(f) = ss.stability.as_ref() else {
        return Ok(None);
    };
    let Some(fm) = f.growing.first() else {
        return Ok(None);
    };
    let two_pi = 2.0 * std::f64::consts::PI;
    let w1 = ss.solution.omega[0];
    let torus_problem = || {
        make_problem(
            &fin.pr.sys,
            fin.model,
            &fin.pr.u_static,
            s.condense,
            2,
            s.nh,
            ss.n_tau,
        )
    };
    // The problem goes to the finish with the converged torus; a later start
    // ratio builds a new one only when the previous was handed over.
    let mut spare = None;
    for ratio in TORUS_RATIOS {
        let mut prob = match spare.take() {
            Some(p) => p,
            None => torus_problem()?,
        };
        let Some(ts) =
            torus_start::from_floquet_mode(&*prob, &ss.coefficients, w1, fm, ratio, mode1.shape.clone())
        else {
            return Ok(None);
        };
        progress(&format!(
            "  the cycle's Floquet perturbation at {:.4} Hz grows ({:.3} 1/s): trying a torus from it at {:.0} % of the cycle's amplitude",
            ts.omega2 / two_pi,
            fm.exponent.re,
            100.0 * ratio
        ));
        let ac = settle_one_amplitude(&mut *prob, &ts.start, 1, &AmplitudeOptions::default());
        progress(&format!("  torus amplitude control: {}", ac.summary()));
        if !ac.converged {
            spare = Some(prob);
            continue;
        }
        let sol = solve(&mut *prob, &ac.start, &gchbm_options(fin.s));
        if !sol.converged {
            progress(&format!("  torus GCHBM: {}", sol.diagnosis));
            spare = Some(prob);
            continue;
        }
        let on_grid = Finish {
            n_tau: ss.n_tau,
            ..*fin
        };
        let mut tor = on_grid.run(prob, ac.start.clone(), sol, progress)?;
        if !tor.is_valid() {
            progress(&format!(
                "  torus not accepted: {}",
                tor.vanished_diagnosis()
                    .unwrap_or_else(|| "not converged or not resolved".into())
            ));
            continue;
        }
        let note = format!(
            "p = 2: the cycle at {:.4} Hz has a growing Floquet perturbation ({:.3} 1/s at {:.4} Hz); the torus started from it converged",
            w1 / two_pi,
            fm.exponent.re,
            ts.omega2 / two_pi
        );
        tor.amplitude = Some(ac);
        let m2 = StartMode {
            s: c64::new(fm.exponent.re, ts.omega2),
            shape: ts.start.shapes[1].clone(),
        };
        return Ok(Some((note, m2, tor)));
    }
    Ok(None)
}

/// The torus that the cycle `cycle` (a p = 1 steady state of `model` at `mu`)
/// leads to when one of its Floquet perturbations grows: what `--modes auto`
/// does after a cycle, callable on its own (the cycle may come from
/// `--select`). `None` when the cycle has no growing perturbation or no torus
/// with both fundamentals present is found from it.
pub fn torus_of_cycle(
    model: &Model,
    mu: f64,
    s: &Settings,
    cycle: &SteadyState,
    progress: &mut dyn FnMut(&str),
) -> Result<Option<SteadyState>, SetupError> {
    let s = Settings {
        modes: ModeChoice::Auto,
        ..s.clone()
    };
    let pr = prepare(model, mu, &s)?;
    let fin = Finish {
        model,
        pr: &pr,
        s: &s,
        n_tau: cycle.n_tau,
    };
    let Some(mode1) = cycle.modes.first() else {
        return Ok(None);
    };
    Ok(
        torus_from_cycle(&fin, cycle, mode1, progress)?.map(|(note, m2, mut ss)| {
            ss.mu = mu;
            ss.selection = note;
            ss.modes = vec![mode1.clone(), m2];
            ss
        }),
    )
}

/// A previous steady state to start from (a continuation's predictor): every
/// dof's coefficients, the fundamentals, and the Nτ it was resolved on.
#[derive(Clone, Debug)]
pub struct WarmStart {
    pub coefficients: Coefficients,
    pub frequencies_hz: Vec<f64>,
    pub n_tau: usize,
}

impl WarmStart {
    /// The warm start of a solved state.
    pub fn of(ss: &SteadyState) -> Self {
        WarmStart {
            coefficients: ss.coefficients.clone(),
            frequencies_hz: ss.frequencies_hz(),
            n_tau: ss.n_tau,
        }
    }
}

/// `prob`'s unknowns from every dof's coefficients, shifted in phase along
/// each τⱼ so that the eⱼ row is real at its largest unknown (that unknown's
/// sine coefficient is the phase condition): τⱼ → τⱼ + θⱼ turns row k's
/// (a, b) into (a cos φ + b sin φ, b cos φ − a sin φ), φ = k·θ.
pub fn start_from_coefficients(
    prob: &dyn HarmonicBalance,
    c: &Coefficients,
    omega: &[f64],
    shapes: Vec<Vec<faer::c64>>,
) -> Start {
    let nf = c.dofs();
    let rows = prob.n_coef();
    let mut full = vec![0.0; rows * nf];
    for (r, k) in c.k.iter().enumerate() {
        // Rows in the problem's harmonic order (the same set, looked up).
        let Some(pr) = prob.harmonics().iter().position(|h| h == k) else {
            continue;
        };
        for d in 0..nf {
            full[coef_index(pr, false) * nf + d] = c.cos[r][d];
            if pr > 0 {
                full[coef_index(pr, true) * nf + d] = c.sin[r][d];
            }
        }
    }
    let mut z = prob.restrict(&full);
    let n = prob.block();
    let p = prob.p();
    let mut theta = vec![0.0; p];
    let mut phase_dofs = Vec::with_capacity(p);
    for (j, th) in theta.iter_mut().enumerate() {
        let r = prob.fundamental_row(j);
        let (ca, cb) = (coef_index(r, false) * n, coef_index(r, true) * n);
        let imax = (0..n)
            .max_by(|&a, &b| z[ca + a].hypot(z[cb + a]).total_cmp(&z[ca + b].hypot(z[cb + b])))
            .unwrap_or(0);
        *th = z[cb + imax].atan2(z[ca + imax]);
        phase_dofs.push(imax);
    }
    for (r, k) in prob.harmonics().iter().enumerate().skip(1) {
        let phi: f64 = k.iter().zip(&theta).map(|(&kj, t)| kj as f64 * t).sum();
        let (sn, cs) = phi.sin_cos();
        let (ca, cb) = (coef_index(r, false) * n, coef_index(r, true) * n);
        for i in 0..n {
            let (a, b) = (z[ca + i], z[cb + i]);
            z[ca + i] = a * cs + b * sn;
            z[cb + i] = b * cs - a * sn;
        }
    }
    for (j, &d) in phase_dofs.iter().enumerate() {
        z[coef_index(prob.fundamental_row(j), true) * n + d] = 0.0;
    }
    Start {
        z,
        omega: omega.to_vec(),
        shapes,
        phase_dofs,
    }
}

/// The steady state at `mu` started from `warm` (same p and Nh, its Nτ):
/// GCHBM from the warm point, then the same finish as
/// [`solve_steady_state`]. The J₂ modes are the warm point's own
/// fundamental shapes ([`warm_problem`]); a non-converged result is returned
/// as such (the caller may start afresh).
pub fn solve_warm(
    model: &Model,
    mu: f64,
    s: &Settings,
    warm: &WarmStart,
    progress: &mut dyn FnMut(&str),
) -> Result<SteadyState, SetupError> {
    from_start_file(model, mu, s, warm, |fin, wp| {
        let WarmProblem {
            mut prob,
            mut modes,
            start,
        } = wp;
        let sol = solve_saying(
            &mut *prob,
            &start,
            s,
            &format!("at μ = {mu} from the previous point"),
            progress,
        );
        let mut ss = fin.run(prob, start, sol, progress)?;
        if let Some((note, m2, torus)) = torus_from_cycle(fin, &ss, &modes[0], progress)? {
            ss = torus;
            ss.selection = note;
            modes.push(m2);
        }
        ss.modes = modes;
        Ok(ss)
    })
}

/// The frame shared by the solves from a start file ([`solve_warm`],
/// [`solve_from_record`]): the clock and stage times, the prepared system,
/// the [`warm_problem`] and the [`Finish`] at the file's Nτ, handed to
/// `body`; then μ and the timings on its result. A function taking the body
/// because the problem borrows the prepared system made here.
fn from_start_file(
    model: &Model,
    mu: f64,
    s: &Settings,
    file: &WarmStart,
    body: impl FnOnce(&Finish, WarmProblem) -> Result<SteadyState, SetupError>,
) -> Result<SteadyState, SetupError> {
    let clock = Instant::now();
    let stages0 = crate::profile::snapshot();
    let pr = prepare(model, mu, s)?;
    let wp = warm_problem(&pr, model, s, file)?;
    let fin = Finish {
        model,
        pr: &pr,
        s,
        n_tau: file.n_tau,
    };
    let mut ss = body(&fin, wp)?;
    ss.mu = mu;
    ss.wall_time_s = clock.elapsed().as_secs_f64();
    ss.stage_times = crate::profile::snapshot().since(&stages0);
    Ok(ss)
}

/// GCHBM from `start`, with one progress line saying `what` and how it ended.
fn solve_saying(
    prob: &mut dyn HarmonicBalance,
    start: &Start,
    s: &Settings,
    what: &str,
    progress: &mut dyn FnMut(&str),
) -> Solution {
    let sol = solve(prob, start, &gchbm_options(s));
    progress(&format!(
        "GCHBM {what}: {} after {} iterations",
        if sol.converged {
            "converged"
        } else {
            "not converged"
        },
        sol.iterations
    ));
    sol
}

/// What [`warm_problem`] sets up.
struct WarmProblem<'a> {
    prob: Box<dyn HarmonicBalance + 'a>,
    modes: Vec<StartMode>,
    start: Start,
}

/// The problem at the warm start's p, Nh and Nτ, its J₂ modes and its start.
/// J₂ continues the warm point's own modes: at a harmonic-balance solution
/// the eⱼ row of every dof is the describing-function system's eigenvector
/// for iωⱼ (module docs of `constraint`), a fundamental need not be one of
/// the CEA's unstable modes (the brake's torus carries the 897 Hz mode,
/// stable at the equilibrium), and the fundamentals need not be in
/// frequency order.
fn warm_problem<'a>(
    pr: &'a Prepared,
    model: &Model,
    s: &Settings,
    warm: &WarmStart,
) -> Result<WarmProblem<'a>, SetupError> {
    let p = warm.frequencies_hz.len();
    let prob = make_problem(&pr.sys, model, &pr.u_static, s.condense, p, s.nh, warm.n_tau)?;
    let omega: Vec<f64> = warm
        .frequencies_hz
        .iter()
        .map(|f| 2.0 * std::f64::consts::PI * f)
        .collect();
    let shapes: Vec<Vec<faer::c64>> = (0..p).map(|j| warm.coefficients.fundamental_shape(j)).collect();
    let modes: Vec<StartMode> = shapes
        .iter()
        .zip(&omega)
        .map(|(sh, &w)| StartMode {
            s: c64::new(0.0, w),
            shape: sh.clone(),
        })
        .collect();
    let start = start_from_coefficients(&*prob, &warm.coefficients, &omega, shapes);
    Ok(WarmProblem { prob, modes, start })
}

/// The steady state at `mu` from a fit of a time integration's stationary
/// record ([`super::record_fit`], same p and Nh): the weakest fundamental's
/// growth rate driven to 0 at its fitted amplitude with the others free
/// ([`settle_one_amplitude`]; every amplitude held,
/// [`amplitude_controlled`], if that fails), GCHBM from the σ = 0 point, and
/// the same finish as [`solve_steady_state`]. This is how a fundamental that
/// the integration shows but the mode selection cannot find gets into the
/// solution: on the brake a torus's growing perturbation, which Hill's method
/// on tori cannot resolve there, appears as a new line of the integration
/// started on the torus.
pub fn solve_from_record(
    model: &Model,
    mu: f64,
    s: &Settings,
    fit: &WarmStart,
    progress: &mut dyn FnMut(&str),
) -> Result<SteadyState, SetupError> {
    from_start_file(model, mu, s, fit, |fin, wp| {
        let WarmProblem {
            mut prob,
            modes,
            start,
        } = wp;
        // The weakest fundamental (the perturbation that grew on the solution
        // the integration started from) is held at the fit's amplitude with its
        // growth rate σⱼ in place of the amplitude, the others free at σ = 0, and
        // σⱼ(Aⱼ) = 0 is searched, as for a torus from a cycle: this excludes the
        // solution with that fundamental's harmonics at zero, which GCHBM and a
        // plain Newton from a fit of the brake's μ = 0.25 record both reached.
        // Should that fail, every amplitude is held and stepped together.
        let opts = AmplitudeOptions {
            initial_fraction: 1.0,
            ..Default::default()
        };
        let amps = fit.coefficients.fundamental_amplitudes();
        let weakest = (0..amps.len())
            .min_by(|&a, &b| amps[a].total_cmp(&amps[b]))
            .unwrap_or(0);
        let one = if amps.len() >= 2 {
            let ac = settle_one_amplitude(&mut *prob, &start, weakest, &opts);
            progress(&format!(
                "amplitude control of fundamental {} from the record's fit at μ = {mu}: {}",
                weakest + 1,
                ac.summary()
            ));
            Some(ac).filter(|ac| ac.converged)
        } else {
            None
        };
        let ac = match one {
            Some(ac) => ac,
            None => {
                let all = amplitude_controlled(&mut *prob, &start, &opts);
                progress(&format!(
                    "amplitude control from the record's fit at μ = {mu}: {}",
                    all.summary()
                ));
                all
            }
        };
        let from = if ac.converged { ac.start.clone() } else { start };
        let sol = solve_saying(&mut *prob, &from, s, &format!("at μ = {mu} from there"), progress);
        let mut ss = fin.run(prob, from, sol, progress)?;
        ss.amplitude = Some(ac);
        ss.modes = modes;
        ss.selection = format!(
            "p = {}: the fundamentals of a time integration's stationary record ({} Hz), from its fit by amplitude control and GCHBM",
            fit.frequencies_hz.len(),
            fit.frequencies_hz
                .iter()
                .map(|f| format!("{f:.2}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        Ok(ss)
    })
}
