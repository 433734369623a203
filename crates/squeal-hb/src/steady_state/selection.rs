//! The mode selection: which of the unstable modes are in the steady state.
//!
//! For p = 1, eq. (38) with the describing-function η, then the
//! amplitude-controlled Newton and GCHBM. For p ≥ 2 first the *build-up*
//! (ours): each mode's own limit cycle (p = 1), combined into a p-frequency
//! start (harmonic m of mode j becomes k = m·eⱼ, the static shifts add),
//! which the amplitude control then corrects for the modes' interaction; with
//! `ModeChoice::Auto`, a single-mode cycle that is Floquet-stable outright is
//! the answer (the other modes are suppressed by it). A mode whose own cycle
//! does not converge falls back to eq. (38) with every mode. Where every
//! cycle is judged by the monodromy along it and none is stable, the least
//! unstable one with a growing Floquet perturbation is handed on to the
//! torus start instead of the combination.
//!
//! An unstable cycle is not what a brake settles on: the growing-cycle family
//! is continued beyond it ([`continue_to_steady_state`]) to the next cycle, up
//! to [`MAX_ALTERNATIVES`] times; a cycle that is still unstable with a growing
//! Floquet perturbation leads to the torus started from that perturbation
//! (`torus_from_cycle`).

use faer::c64;
use squeal_core::model::Model;

use super::error::SolveError;
use super::finish::{floquet_of, Finish};
use super::inputs::{gchbm_options, make_problem, Prepared};
use super::settings::{ModeChoice, Settings};
use super::starts::combine_cycles;
use super::state::{BuildUpMode, PassedCycle, SteadyState};
use super::torus_start;
use crate::amplitude_control::{
    amplitude_controlled, settle_one_amplitude, AmplitudeOptions, AmplitudeResult,
};
use crate::floquet::{Floquet, FloquetMethod};
use crate::gchbm::{solve, Solution, Start};
use crate::growth_branch::{continue_to_steady_state, BranchOptions, BranchPoint};
use crate::initialization::{initial_guess, StartMode};
use crate::problem::{coef_index, HarmonicBalance};

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

/// How many unstable cycles are passed on the way to a stable one.
pub const MAX_ALTERNATIVES: usize = 3;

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

/// What the mode selection hands to the finish: the problem and solution of
/// the chosen p, how they were reached, and the chosen modes.
pub(super) struct Selected<'a> {
    pub(super) prob: Box<dyn HarmonicBalance + 'a>,
    pub(super) amplitude: Option<AmplitudeResult>,
    pub(super) start: Start,
    pub(super) sol: Solution,
    pub(super) passed: Vec<PassedCycle>,
    pub(super) build_up: Vec<BuildUpMode>,
    /// Why this p (empty unless the mode choice is `Auto`).
    pub(super) selection: String,
    /// The modes of the solution's fundamentals.
    pub(super) modes: Vec<StartMode>,
}

/// The solution of the chosen modes on `prob` (the problem of every chosen
/// mode, Nτ `n_tau`), from the amplitudes `etas` of eq. (38).
pub(super) fn select<'a>(
    model: &Model,
    pr: &'a Prepared,
    s: &Settings,
    mut prob: Box<dyn HarmonicBalance + 'a>,
    etas: &[f64],
    n_tau: usize,
    progress: &mut dyn FnMut(&str),
) -> Result<Selected<'a>, SolveError> {
    let p_max = pr.modes.len();
    let mut build_up = Vec::new();
    let mut chosen = None;
    let mut unused = Vec::new();
    if p_max == 1 {
        let sg = settle_single(
            &mut *prob,
            pr,
            &pr.modes[0],
            etas[0],
            s.eta.is_some(),
            s,
            0,
            progress,
        );
        chosen = Some((None, sg.ac, sg.start, sg.sol, sg.passed, String::new()));
    } else if s.amplitude_control && s.eta.is_none() {
        let (modes, singles) = build_up_cycles(model, pr, s, etas, n_tau, progress)?;
        build_up = modes;
        match from_build_up(&mut *prob, pr, s, singles, progress) {
            Ok(c) => chosen = Some(c),
            Err(singles) => unused = singles,
        }
    }
    let (prob, ac, start, sol, passed, selection) = match chosen {
        Some((one, ac, start, sol, passed, note)) => (one.unwrap_or(prob), ac, start, sol, passed, note),
        None => match least_unstable(s, unused) {
            Some((one, sg, note)) => {
                progress(&format!("  {note}"));
                (one, sg.ac, sg.start, sg.sol, sg.passed, note)
            }
            None => {
                let (ac, start, sol) = solve_from_38(&mut *prob, pr, &pr.modes, etas, s.eta.is_some(), s);
                (prob, ac, start, sol, Vec::new(), String::new())
            }
        },
    };
    if let Some(r) = &ac {
        progress(&format!(
            "  amplitude control: {} after {} steps",
            r.diagnosis,
            r.history.len()
        ));
    }
    let modes = modes_of(pr, prob.p(), &sol);
    Ok(Selected {
        prob,
        amplitude: ac,
        start,
        sol,
        passed,
        build_up,
        selection,
        modes,
    })
}

/// The modes of a solution with p fundamentals: every chosen mode, or for a
/// single cycle of a p ≥ 2 choice the mode it came from (nearest in frequency).
fn modes_of(pr: &Prepared, p: usize, sol: &Solution) -> Vec<StartMode> {
    let p_max = pr.modes.len();
    if p == 1 && p_max > 1 {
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
    }
}

/// One mode's cycle alone and its problem.
type SingleCycle<'a> = (Box<dyn HarmonicBalance + 'a>, Single);

/// What the build-up chose: (its single-cycle problem, if the answer is a
/// single cycle; the amplitude control; the start; the solution; the cycles
/// passed; the selection note).
type Chosen<'a> = (
    Option<Box<dyn HarmonicBalance + 'a>>,
    Option<AmplitudeResult>,
    Start,
    Solution,
    Vec<PassedCycle>,
    String,
);

/// The build-up's first half: each mode's own cycle (p = 1), unstable only
/// towards the other modes, with its record.
fn build_up_cycles<'a>(
    model: &Model,
    pr: &'a Prepared,
    s: &Settings,
    etas: &[f64],
    n_tau: usize,
    progress: &mut dyn FnMut(&str),
) -> Result<(Vec<BuildUpMode>, Vec<SingleCycle<'a>>), SolveError> {
    let p_max = pr.modes.len();
    let mut build_up = Vec::new();
    let mut singles = Vec::new();
    for (j, m) in pr.modes.iter().enumerate() {
        let mut one = make_problem(&pr.sys, model, &pr.u_static, s.condense, 1, s.nh, n_tau)?;
        let sg = settle_single(&mut *one, pr, m, etas[j], false, s, p_max - 1, progress);
        build_up.push(BuildUpMode {
            cea_frequency_hz: m.s.im / TWO_PI,
            converged: sg.sol.converged,
            frequency_hz: sg.sol.omega[0] / TWO_PI,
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
            sg.sol.omega[0] / TWO_PI,
            match sg.stability.as_ref().map(|f| f.stable) {
                Some(true) => ", Floquet-stable",
                Some(false) => ", Floquet-unstable",
                None => "",
            }
        ));
        singles.push((one, sg));
    }
    Ok((build_up, singles))
}

/// The build-up's second half: with `ModeChoice::Auto` a single cycle that
/// is Floquet-stable outright, else the cycles combined and solved together
/// on `prob`; the cycles back when one did not converge or the combination
/// fails, or when they are handed on ([`hands_on`]; the caller then hands
/// the least unstable one on, or starts from eq. 38).
fn from_build_up<'a>(
    prob: &mut dyn HarmonicBalance,
    pr: &Prepared,
    s: &Settings,
    mut singles: Vec<SingleCycle<'a>>,
    progress: &mut dyn FnMut(&str),
) -> Result<Chosen<'a>, Vec<SingleCycle<'a>>> {
    let p_max = pr.modes.len();
    let stable_single = (s.modes == ModeChoice::Auto)
        .then(|| {
            singles
                .iter()
                .position(|(_, sg)| sg.stability.as_ref().is_some_and(|f| f.stable))
        })
        .flatten();
    if let Some(j) = stable_single {
        let note = format!(
            "p = 1: the cycle of mode {} ({:.4} Hz) is Floquet-stable, the other unstable modes are suppressed",
            j + 1,
            singles[j].1.sol.omega[0] / TWO_PI
        );
        let (one, sg) = singles.swap_remove(j);
        return Ok((Some(one), sg.ac, sg.start, sg.sol, sg.passed, note));
    }
    if !singles.iter().all(|(_, sg)| sg.sol.converged) || hands_on(s, &singles) {
        return Err(singles);
    }
    let cycles: Vec<(Vec<f64>, f64, usize)> = singles
        .iter()
        .map(|(_, sg)| (sg.sol.z.clone(), sg.sol.omega[0], sg.start.phase_dofs[0]))
        .collect();
    // The static state alone: eq. (38) with no mode.
    let z_static = initial_guess(&*prob, &pr.u_static, &[], &[]).z;
    let shapes = pr.modes.iter().map(|m| m.shape.clone()).collect();
    let combined = combine_cycles(&*prob, &z_static, &cycles, shapes);
    let ac = amplitude_controlled(
        prob,
        &combined,
        &AmplitudeOptions {
            initial_fraction: 1.0,
            ..Default::default()
        },
    );
    let start = if ac.converged { ac.start.clone() } else { combined };
    let sol = solve(prob, &start, &gchbm_options(s));
    if sol.converged {
        let note = if s.modes == ModeChoice::Auto {
            format!("p = {p_max}: no single-mode cycle is Floquet-stable")
        } else {
            String::new()
        };
        return Ok((None, Some(ac), start, sol, Vec::new(), note));
    }
    // (Tried and dropped: the least unstable cycle whole with the others at
    // 10 % of their own. On the brake at μ = 0.3 the amplitude control found
    // that small component decaying, σ = −3.6 1/s, and stalled.)
    progress(&format!(
        "  build-up start did not converge (amplitude control: {}; GCHBM: {}, J1 = {:.2e}, J2 = {:.2e})",
        ac.summary(),
        sol.diagnosis,
        sol.j1,
        sol.j2
    ));
    Err(singles)
}

/// Whether the build-up hands its least unstable cycle on to the torus of its
/// growing perturbation instead of combining the cycles (or, where a mode's
/// own cycle did not converge, instead of eq. (38)): with `ModeChoice::Auto`,
/// where every converged cycle's verdict is the monodromy along the cycle
/// and one has a growing perturbation. That verdict's perturbation is
/// the one the time integration from the cycle grows (its rate to 4 % and
/// its frequency on the brake, examples/cycle_growth_against_integration.rs),
/// so the torus is started as the integration would reach it; on the brake
/// the combined start did not converge (the amplitude control stalls: one
/// mode suppresses the other) and cost 2–8 s to find so. Where Hill judges
/// the cycles, the combination comes first, as it always has.
fn hands_on(s: &Settings, singles: &[SingleCycle]) -> bool {
    let accurate = |sg: &Single| {
        sg.stability
            .as_ref()
            .is_some_and(|f| f.method == FloquetMethod::ExponentialMonodromy)
    };
    let converged = || singles.iter().filter(|(_, sg)| sg.sol.converged);
    s.modes == ModeChoice::Auto
        && converged().all(|(_, sg)| accurate(sg))
        && converged().any(|(_, sg)| growth_of(sg).is_some())
}

/// Where [`hands_on`]: the least unstable of the single cycles that have a
/// growing Floquet perturbation, with its note; the solve then tries the
/// torus from that perturbation.
fn least_unstable<'a>(
    s: &Settings,
    singles: Vec<SingleCycle<'a>>,
) -> Option<(Box<dyn HarmonicBalance + 'a>, Single, String)> {
    if !hands_on(s, &singles) {
        return None;
    }
    let (one, sg) = singles
        .into_iter()
        .filter_map(|c| growth_of(&c.1).map(|g| (g, c)))
        .min_by(|a, b| a.0.total_cmp(&b.0))?
        .1;
    let note = format!(
        "p = 1: no single-mode cycle is Floquet-stable; the least unstable, {:.4} Hz (Floquet exponent {:.3} 1/s), is handed to the torus of its growing perturbation",
        sg.sol.omega[0] / TWO_PI,
        growth_of(&sg).unwrap_or(f64::NAN)
    );
    Some((one, sg, note))
}

/// The largest non-trivial Floquet exponent of a converged single cycle
/// that has a growing perturbation.
fn growth_of(sg: &Single) -> Option<f64> {
    sg.stability
        .as_ref()
        .filter(|f| sg.sol.converged && !f.growing.is_empty())
        .map(|f| f.max_real)
}

/// One mode's own cycle (p = 1) and how it was reached.
pub(super) struct Single {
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
pub(super) fn settle_single(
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

/// Torus starts tried from a growing Floquet perturbation: the second
/// fundamental's first-harmonic amplitude as a fraction of the cycle's.
const TORUS_RATIOS: [f64; 2] = [0.05, 0.2];

/// The torus (p = 2) that a Floquet-growing cycle `ss` (p = 1) leads to, from
/// its most unstable perturbation ([`super::torus_start`]): (selection note,
/// the new fundamental's mode, the torus), or `None` when the cycle has no
/// growing perturbation or no torus with both fundamentals present is found.
pub(super) fn torus_from_cycle(
    fin: &Finish,
    ss: &SteadyState,
    mode1: &StartMode,
    progress: &mut dyn FnMut(&str),
) -> Result<Option<(String, StartMode, SteadyState)>, SolveError> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::steady_state::inputs::{prepare, samples_per_axis, start_amplitudes};
    use squeal_core::model::examples::HoffmannParams;
    use squeal_core::test_problems::coupled_pads;

    /// The inputs and the selection of `model` at `mu`.
    fn selected(model: &Model, mu: f64, s: &Settings) -> (usize, Vec<BuildUpMode>, String, bool) {
        let pr = prepare(model, mu, s).unwrap();
        let n_tau = samples_per_axis(s, pr.modes.len()).unwrap();
        let mut prob = make_problem(
            &pr.sys,
            model,
            &pr.u_static,
            s.condense,
            pr.modes.len(),
            s.nh,
            n_tau,
        )
        .unwrap();
        let etas = start_amplitudes(&mut *prob, &pr, s).unwrap();
        let sel = select(model, &pr, s, prob, &etas, n_tau, &mut |_| {}).unwrap();
        (sel.prob.p(), sel.build_up, sel.selection, sel.sol.converged)
    }

    #[test]
    fn one_unstable_mode_is_its_own_cycle_without_a_build_up() {
        let model = HoffmannParams::default().model();
        let (p, build_up, selection, converged) = selected(&model, model.mu, &Settings::default());
        assert_eq!(p, 1);
        assert!(converged);
        assert!(build_up.is_empty());
        assert!(selection.is_empty());
    }

    #[test]
    fn two_weakly_coupled_pads_build_up_to_a_torus() {
        // Each pad flutters at its own frequency; neither cycle suppresses the
        // other, so the build-up combines them into the torus.
        let a = HoffmannParams::default();
        let b = HoffmannParams {
            m: 0.5 * a.m,
            ..a.clone()
        };
        let model = coupled_pads(&a, &b, 2e3);
        let mu = 1.15 * a.critical_mu_damped().max(b.critical_mu_damped());
        let s = Settings {
            nh: 3,
            ..Settings::default()
        };
        let (p, build_up, selection, converged) = selected(&model, mu, &s);
        assert_eq!(build_up.len(), 2, "{build_up:?}");
        assert!(
            build_up.iter().all(|b| b.converged && b.stable == Some(false)),
            "{build_up:?}"
        );
        assert_eq!(p, 2, "{selection}");
        assert!(converged);
        assert!(
            selection.contains("no single-mode cycle is Floquet-stable"),
            "{selection}"
        );
        // Asked for a count, the selection gives no reason.
        let counted = Settings {
            modes: ModeChoice::Count(2),
            ..s
        };
        assert!(selected(&model, mu, &counted).2.is_empty());
    }
}
