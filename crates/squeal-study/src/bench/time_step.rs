//! B3: the brake's implicit time integration at the bench's μ, 96 steps per
//! period of the highest unstable mode, 3.5 s to the end, on the condensed
//! Newton; then, from its final state (on the steady state), a short stretch
//! on the condensed and on the full Newton it replaces, with one and two
//! threads: the per-step ratio and the end states' difference, in one run.

use std::time::Instant;

use serde::{Deserialize, Serialize};
use squeal_core::{Model, SecondOrderSystem};
use squeal_stability::cea::unstable_modes;
use squeal_stability::statics::{solve_static, StaticOptions};
use squeal_time::generalized_alpha::NewtonSystem;
use squeal_time::{Method, RunOptions, State};

use super::{BenchError, StateDifference};
use crate::integrate::{integrate, IntegrateRequest};

/// Steps per period of the highest unstable mode.
pub const STEPS_PER_PERIOD: f64 = 96.0;
/// Simulated time \[s\].
pub const T_END: f64 = 3.5;
/// The wall time the whole integration should stay under \[s\].
pub const TARGET_S: f64 = 20.0;
/// The comparison stretch \[s\].
pub const STRETCH_S: f64 = 0.05;

/// One run of the comparison stretch.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StepPath {
    pub newton: NewtonSystem,
    pub threads: usize,
    pub steps: usize,
    pub newton_iterations: usize,
    pub wall_time_s: f64,
    pub per_step_s: f64,
}

/// B3.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TimeBench {
    pub mu: f64,
    /// The highest unstable mode's frequency, which sets the step \[Hz\].
    pub f_hz: f64,
    pub dt: f64,
    pub t_end: f64,
    pub steps: usize,
    /// The whole integration on the condensed Newton (its own wall time) \[s\].
    pub wall_time_s: f64,
    pub per_step_s: f64,
    pub target_s: f64,
    pub stationary: bool,
    pub frequencies_hz: Vec<f64>,
    /// The stretch from the final state, each path and thread count.
    pub stretch: Vec<StepPath>,
    /// Full over condensed, per step, one thread.
    pub full_over_condensed: f64,
    /// The stretch's end states, condensed against full (one thread).
    pub difference: StateDifference,
    /// The whole integration's wall time on the full Newton, estimated from
    /// its per-step time on the stretch \[s\].
    pub full_estimate_s: f64,
}

fn part(e: impl std::fmt::Display) -> BenchError {
    BenchError::Part {
        name: "B3",
        message: e.to_string(),
    }
}

/// Runs B3 on `model` at `mu`.
pub fn run(model: &Model, name: &str, mu: f64) -> Result<TimeBench, BenchError> {
    let st = solve_static(model, mu, &StaticOptions::default()).map_err(part)?;
    let sys = SecondOrderSystem::from_model(model, mu).ok_or_else(|| part("singular mass matrix"))?;
    let modes = unstable_modes(&sys, &st.u).map_err(part)?;
    let f_hz = modes
        .iter()
        .map(|m| m.s.im / (2.0 * std::f64::consts::PI))
        .fold(0.0, f64::max);
    if f_hz <= 0.0 {
        return Err(part(format!("no unstable mode at μ = {mu}")));
    }
    let dt = 1.0 / (STEPS_PER_PERIOD * f_hz);
    let req = IntegrateRequest {
        mu: Some(mu),
        method: Method::Implicit,
        dt: Some(dt),
        t_end: Some(T_END),
        fixed_end: true,
        ..IntegrateRequest::default()
    };
    let it = integrate(model, name, &req, &mut |_, _| {}, &mut |_| {}).map_err(part)?;
    let f = &it.file;
    let start = &it.run.last;
    let mut stretch = Vec::new();
    let mut ends = Vec::new();
    for newton in [NewtonSystem::Condensed, NewtonSystem::Full] {
        for threads in [1, 2] {
            let (path, end) = stretch_run(&sys, model, start, dt, newton, threads)?;
            if threads == 1 {
                ends.push(end);
            }
            stretch.push(path);
        }
    }
    let per = |nw: NewtonSystem| {
        stretch
            .iter()
            .find(|p| p.newton == nw && p.threads == 1)
            .map_or(f64::NAN, |p| p.per_step_s)
    };
    let full_over_condensed = per(NewtonSystem::Full) / per(NewtonSystem::Condensed);
    Ok(TimeBench {
        mu,
        f_hz,
        dt,
        t_end: f.t_end,
        steps: f.steps,
        wall_time_s: f.wall_time_s,
        per_step_s: f.wall_time_s / f.steps.max(1) as f64,
        target_s: TARGET_S,
        stationary: f.stationary,
        frequencies_hz: f.response.frequencies_hz.clone(),
        full_estimate_s: per(NewtonSystem::Full) * f.steps as f64,
        stretch,
        full_over_condensed,
        difference: StateDifference {
            u: relative_difference(&ends[0].u, &ends[1].u),
            v: relative_difference(&ends[0].v, &ends[1].v),
        },
    })
}

/// The stretch from `start` on one path with `threads` threads for the
/// dense factorizations (the condensed step's products are sequential).
fn stretch_run(
    sys: &SecondOrderSystem,
    model: &Model,
    start: &State,
    dt: f64,
    newton: NewtonSystem,
    threads: usize,
) -> Result<(StepPath, State), BenchError> {
    let opt = RunOptions {
        method: Method::Implicit,
        t_end: STRETCH_S,
        fixed_end: true,
        rtol: 1e-7,
        atol: 1e-12,
        omega_ref: 1.0,
        dt,
        rho_inf: 1.0,
        newton,
        fs: 1.0 / dt,
        window: STRETCH_S / 4.0,
        stationary_windows: 4,
        stationary_tol: 0.005,
        monitor: model.nonlinear_dof_list(),
    };
    let before = faer::get_global_parallelism();
    faer::set_global_parallelism(if threads > 1 {
        faer::Par::rayon(threads)
    } else {
        faer::Par::Seq
    });
    let t0 = Instant::now();
    let run = squeal_time::integrate(sys, &start.u, &start.u, &start.v, &opt, &mut |_| {});
    let wall = t0.elapsed().as_secs_f64();
    faer::set_global_parallelism(before);
    let run = run.map_err(part)?;
    Ok((
        StepPath {
            newton,
            threads,
            steps: run.steps,
            newton_iterations: run.evaluations,
            wall_time_s: wall,
            per_step_s: wall / run.steps.max(1) as f64,
        },
        run.last,
    ))
}

/// The largest difference relative to the largest entry of `a`.
fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / scale
}

/// Its rows of the benchmark table.
pub fn table(b: &TimeBench) -> String {
    let mut t = format!(
        "| B3 time integration, brake, μ = {}, {} steps of {:.3e} s ({} per period of {:.1} Hz), {:.2} s | {:.1} s, {:.1} µs per step (target ≤ {} s) | full Newton estimate {:.0} s: {:.0} × |\n",
        b.mu,
        b.steps,
        b.dt,
        STEPS_PER_PERIOD,
        b.f_hz,
        b.t_end,
        b.wall_time_s,
        1e6 * b.per_step_s,
        b.target_s,
        b.full_estimate_s,
        b.full_estimate_s / b.wall_time_s
    );
    for p in &b.stretch {
        t += &format!(
            "| B3 stretch {} s, {} Newton, {} thread(s) | {:.1} µs per step, {:.2} Newton iterations per step | |\n",
            STRETCH_S,
            match p.newton {
                NewtonSystem::Condensed => "condensed",
                NewtonSystem::Full => "full",
            },
            p.threads,
            1e6 * p.per_step_s,
            p.newton_iterations as f64 / p.steps.max(1) as f64
        );
    }
    t += &format!(
        "| B3 stretch, condensed against full | end states differ by {:.1e} (u), {:.1e} (v) relative | full / condensed = {:.1} per step |\n",
        b.difference.u, b.difference.v, b.full_over_condensed
    );
    t
}
