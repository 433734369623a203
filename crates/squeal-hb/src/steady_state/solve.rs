//! The entry points: one steady state at μ from scratch
//! ([`solve_steady_state`]), from a solution at a nearby μ ([`solve_warm`]),
//! from a fit of a time integration's record ([`solve_from_record`]), and the
//! torus that a growing cycle leads to ([`torus_of_cycle`]).

use std::time::Instant;

use squeal_core::model::Model;

use super::error::SolveError;
use super::finish::Finish;
use super::inputs::{gchbm_options, make_problem, prepare, samples_per_axis, start_amplitudes};
use super::selection::{select, torus_from_cycle};
use super::settings::{ModeChoice, Settings};
use super::starts::{warm_problem, WarmProblem};
use super::state::{SteadyState, WarmStart};
use crate::amplitude_control::{amplitude_controlled, settle_one_amplitude, AmplitudeOptions};
use crate::gchbm::{solve, Solution, Start};
use crate::problem::HarmonicBalance;

/// Solves for the steady state of `model` at `mu` from scratch: the inputs,
/// the mode selection, the finish, and the torus of a cycle that has a
/// growing Floquet perturbation. `progress` receives one line per stage.
pub fn solve_steady_state(
    model: &Model,
    mu: f64,
    s: &Settings,
    progress: &mut dyn FnMut(&str),
) -> Result<SteadyState, SolveError> {
    let clock = Instant::now();
    let stages0 = squeal_core::profile::snapshot();
    let pr = prepare(model, mu, s)?;
    let p_max = pr.modes.len();
    let n_tau = samples_per_axis(s, p_max)?;
    let mut prob = make_problem(&pr.sys, model, &pr.u_static, s.condense, p_max, s.nh, n_tau)?;
    let etas = start_amplitudes(&mut *prob, &pr, s)?;
    progress(&format!(
        "GCHBM at μ = {mu}: {} mode(s) ({} Hz), Nh = {}, N_c = {}, Nτ = {n_tau}, {} unknowns, η = {etas:?}",
        p_max,
        pr.modes
            .iter()
            .map(|m| format!("{:.3}", m.s.im / (2.0 * std::f64::consts::PI)))
            .collect::<Vec<_>>()
            .join(", "),
        s.nh,
        prob.harmonics().len() - 1,
        prob.len() + p_max,
    ));
    let chosen = select(model, &pr, s, prob, &etas, n_tau, progress)?;
    let fin = Finish {
        model,
        pr: &pr,
        s,
        n_tau,
    };
    let mut ss = fin.run(chosen.prob, chosen.start, chosen.sol, progress)?;
    ss.amplitude = chosen.amplitude;
    let (mut modes, mut selection) = (chosen.modes, chosen.selection);
    if let Some((note, m2, torus)) = torus_from_cycle(&fin, &ss, &modes[0], progress)? {
        selection = note;
        modes.push(m2);
        ss = torus;
    }
    ss.mu = mu;
    ss.modes = modes;
    ss.etas = etas;
    ss.build_up = chosen.build_up;
    ss.selection = selection;
    ss.passed = chosen.passed;
    ss.wall_time_s = clock.elapsed().as_secs_f64();
    ss.stage_times = squeal_core::profile::snapshot().since(&stages0);
    Ok(ss)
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
) -> Result<Option<SteadyState>, SolveError> {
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

/// The steady state at `mu` started from `warm` (same p and Nh, its Nτ):
/// GCHBM from the warm point, then the same finish as
/// [`solve_steady_state`]. The J₂ modes are the warm point's own
/// fundamental shapes (`starts::warm_problem`); a non-converged result is returned
/// as such (the caller may start afresh).
pub fn solve_warm(
    model: &Model,
    mu: f64,
    s: &Settings,
    warm: &WarmStart,
    progress: &mut dyn FnMut(&str),
) -> Result<SteadyState, SolveError> {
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
    body: impl FnOnce(&Finish, WarmProblem) -> Result<SteadyState, SolveError>,
) -> Result<SteadyState, SolveError> {
    let clock = Instant::now();
    let stages0 = squeal_core::profile::snapshot();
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
    ss.stage_times = squeal_core::profile::snapshot().since(&stages0);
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

/// The steady state at `mu` from a fit of a time integration's stationary
/// record (`squeal_time::record_fit`, same p and Nh): the weakest fundamental's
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
) -> Result<SteadyState, SolveError> {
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
