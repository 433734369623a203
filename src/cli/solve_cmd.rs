//! `squeal solve`: one GCHBM steady state.

use std::path::PathBuf;
use std::time::Instant;

use clap::{Args, ValueEnum};
use serde::Serialize;
use squeal::harmonic_balance::constraint::Linearization;
use squeal::harmonic_balance::initialization::unstable_modes;
use squeal::harmonic_balance::{
    amplitude_controlled, estimate_eta, initial_guess, polish, solve, AmplitudeOptions, AmplitudeStep,
    Coefficients, GapProblem, GchbmOptions, HarmonicBalance, HbProblem, Iteration, Partition,
};
use squeal::statics::{solve_static, StaticOptions};
use squeal::time_integration::SecondOrderSystem;

use super::output::write_result;
use super::source::ModelSource;
use super::{CmdResult, Failure};

/// The `--linearization` choices.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum LinArg {
    Describing,
    Iwan,
    Tangent,
}

/// Which unknowns the harmonic balance keeps.
#[derive(Clone, Copy, Debug, ValueEnum, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Condense {
    /// All dofs.
    None,
    /// The nonlinear dofs (eqs. 32–36); linear dofs recovered by eq. (36).
    Nonlinear,
    /// The contact gaps (SPEC §4): n_c unknowns per coefficient; every dof recovered.
    Gaps,
}

#[derive(Args)]
pub struct SolveArgs {
    #[command(flatten)]
    source: ModelSource,
    /// Friction coefficient (default: the model's).
    #[arg(long)]
    mu: Option<f64>,
    /// Harmonic order Nh (eq. 14).
    #[arg(long, default_value_t = 3)]
    nh: usize,
    /// Number p of fundamental frequencies (unstable modes), or `auto` (all
    /// unstable modes at μ, at most 3).
    #[arg(long, default_value = "auto")]
    modes: String,
    /// Choose the unstable modes nearest to these frequencies [Hz] instead of the
    /// most unstable ones (comma separated; sets p).
    #[arg(long, value_delimiter = ',', value_name = "HZ")]
    select: Vec<f64>,
    /// Condensation level.
    #[arg(long, value_enum, default_value = "nonlinear")]
    condense: Condense,
    /// Samples per torus axis of the AFT (default: the power of two ≥ 4·Nh, at least 16).
    #[arg(long)]
    n_tau: Option<usize>,
    /// Initial amplitude factors η of eq. (38), one per mode, comma separated
    /// (default: the describing-function estimate).
    #[arg(long, value_delimiter = ',')]
    eta: Vec<f64>,
    /// Equivalent linearization in J₂: describing (consistent with the harmonic
    /// balance), iwan (the paper's mean-square stiffness) or tangent (time-averaged).
    #[arg(long, value_enum, default_value = "describing")]
    linearization: LinArg,
    /// Convergence tolerances on J₁ (relative residual) and J₂ (max |Re φ|/ω);
    /// default 1e-9 with describing, the paper's 0.01 with iwan and tangent (which
    /// cannot meet J₁ and J₂ exactly together).
    #[arg(long)]
    eps1: Option<f64>,
    #[arg(long)]
    eps2: Option<f64>,
    #[arg(long, default_value_t = 200)]
    max_iterations: usize,
    /// Start the GCHBM solve from eq. (38) itself, without the amplitude-controlled
    /// Newton that first brings the start to the steady state.
    #[arg(long)]
    no_amplitude_control: bool,
    /// Write the results as JSON to FILE (default with --out: DIR/solve.json).
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Output folder.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Serialize)]
struct AmplitudeControl<'a> {
    converged: bool,
    diagnosis: &'a str,
    steps: &'a [AmplitudeStep],
}

#[derive(Serialize)]
struct Polish {
    converged: bool,
    /// ‖x_polished − x_GCHBM‖ / ‖x_GCHBM‖.
    distance: Option<f64>,
}

#[derive(Serialize)]
struct Output<'a> {
    squeal_version: &'static str,
    command: &'static str,
    model: String,
    converged: bool,
    diagnosis: &'a str,
    mu: f64,
    nh: usize,
    p: usize,
    n_tau: usize,
    linearization: Linearization,
    condense: Condense,
    unknowns: usize,
    frequencies_hz: Vec<f64>,
    iterations: usize,
    j1: f64,
    j2: f64,
    real_parts: &'a [f64],
    eta: &'a [f64],
    history: &'a [Iteration],
    amplitude_control: Option<AmplitudeControl<'a>>,
    polish: Polish,
    wall_time_s: f64,
    coefficients: Coefficients,
}

pub fn run(a: SolveArgs) -> CmdResult {
    let bad = |m: String| Failure::bad_input(anyhow::anyhow!(m));
    if a.nh == 0 {
        return Err(bad("--nh 0: the harmonic order must be at least 1".into()));
    }
    if a.nh > 64 {
        return Err(bad(format!("--nh {}: at most 64", a.nh)));
    }
    let model = a.source.load()?;
    let mu = a.mu.unwrap_or(model.mu);
    if !(mu.is_finite() && mu >= 0.0) {
        return Err(bad(format!("--mu {mu}: the friction coefficient must be ≥ 0")));
    }
    let clock = Instant::now();
    let st = solve_static(&model, mu, &StaticOptions::default())
        .map_err(|e| Failure::not_converged(anyhow::anyhow!("at μ = {mu}: {e}")))?;
    let sys =
        SecondOrderSystem::from_model(&model, mu).ok_or_else(|| bad("the mass matrix is singular".into()))?;
    let unstable = unstable_modes(&sys, &st.u).map_err(|e| Failure::not_converged(anyhow::anyhow!(e)))?;
    let p = if !a.select.is_empty() {
        a.select.len()
    } else {
        match a.modes.as_str() {
            "auto" => unstable.len().min(3),
            s => s
                .parse::<usize>()
                .map_err(|_| bad(format!("--modes {s}: give a number of modes or `auto`")))?,
        }
    };
    if unstable.is_empty() {
        return Err(bad(format!("no unstable mode at μ = {mu}: the sliding equilibrium is stable, there is no squeal to compute (see `squeal stability`)")));
    }
    if p == 0 || p > unstable.len() {
        return Err(bad(format!(
            "--modes {p}: there are {} unstable mode(s) at μ = {mu}; give 1 … {}",
            unstable.len(),
            unstable.len()
        )));
    }
    if p > 3 {
        return Err(bad(format!("--modes {p}: at most 3 fundamental frequencies")));
    }
    let mut modes = if a.select.is_empty() {
        unstable[..p].to_vec()
    } else {
        let mut chosen = Vec::new();
        for &f in &a.select {
            let w = 2.0 * std::f64::consts::PI * f;
            let m = unstable
                .iter()
                .filter(|m| {
                    !chosen
                        .iter()
                        .any(|c: &squeal::harmonic_balance::StartMode| c.s == m.s)
                })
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
    };
    modes.sort_by(|x, y| x.s.im.total_cmp(&y.s.im));
    let n_tau = a.n_tau.unwrap_or_else(|| (4 * a.nh).next_power_of_two().max(16));
    if n_tau < 2 * a.nh + 1 {
        return Err(bad(format!(
            "--n-tau {n_tau}: must be at least 2·Nh + 1 = {}",
            2 * a.nh + 1
        )));
    }
    if n_tau.pow(p as u32) > 1 << 22 {
        return Err(bad(format!("--n-tau {n_tau}: {n_tau}^{p} samples is too many")));
    }
    let mut prob: Box<dyn HarmonicBalance> = match a.condense {
        Condense::None => Box::new(HbProblem::condensed(
            &sys,
            p,
            a.nh,
            n_tau,
            Partition::full(model.dofs()),
        )),
        Condense::Nonlinear => Box::new(HbProblem::condensed(
            &sys,
            p,
            a.nh,
            n_tau,
            Partition::new(model.dofs(), &model.nonlinear_dof_list()),
        )),
        Condense::Gaps => Box::new(
            GapProblem::new(&sys, p, a.nh, n_tau, &st.u).map_err(|e| bad(format!("--condense gaps: {e}")))?,
        ),
    };
    let length = st
        .contacts
        .iter()
        .map(|c| c.penetration.abs())
        .fold(0.0, f64::max);
    let length = if length > 0.0 { length } else { 1e-3 };
    let etas: Vec<f64> = if a.eta.is_empty() {
        (0..p)
            .map(|j| estimate_eta(&mut *prob, &st.u, &modes, j, length).unwrap_or(0.5 * length))
            .collect()
    } else if a.eta.len() == p && a.eta.iter().all(|e| e.is_finite() && *e > 0.0) {
        a.eta.clone()
    } else {
        return Err(bad(format!("--eta: give {p} positive values")));
    };
    let start38 = initial_guess(&*prob, &st.u, &modes, &etas);
    // Globalization: amplitude-controlled Newton from eq. (38); the GCHBM
    // least-squares solve then starts on (or next to) the steady state.
    let ac = if a.no_amplitude_control {
        None
    } else {
        // From a small cycle with the automatic η (the first limit cycle on
        // the way up); at the given amplitude with --eta.
        let opts = AmplitudeOptions {
            initial_fraction: if a.eta.is_empty() { 0.1 } else { 1.0 },
            ..Default::default()
        };
        Some(amplitude_controlled(&mut *prob, &start38, &opts))
    };
    let start = match &ac {
        Some(r) if r.converged => r.start.clone(),
        _ => start38.clone(),
    };
    if !a.quiet {
        if let Some(r) = &ac {
            println!(
                "  amplitude control: {} after {} steps",
                r.diagnosis,
                r.history.len()
            );
        }
    }
    if !a.quiet {
        println!(
            "GCHBM at μ = {mu}: p = {p} ({} Hz), Nh = {}, N_c = {}, Nτ = {n_tau}, {} unknowns, η = {:?}",
            modes
                .iter()
                .map(|m| format!("{:.3}", m.s.im / (2.0 * std::f64::consts::PI)))
                .collect::<Vec<_>>()
                .join(", "),
            a.nh,
            prob.harmonics().len() - 1,
            prob.len() + p,
            etas
        );
    }
    let linearization = match a.linearization {
        LinArg::Describing => Linearization::Describing,
        LinArg::Iwan => Linearization::Iwan,
        LinArg::Tangent => Linearization::Tangent,
    };
    let loose = if linearization == Linearization::Describing {
        1e-9
    } else {
        1e-2
    };
    let opt = GchbmOptions {
        eps1: a.eps1.unwrap_or(loose),
        eps2: a.eps2.unwrap_or(loose),
        max_iterations: a.max_iterations,
        linearization,
    };
    let sol = solve(&mut *prob, &start, &opt);
    let pol = if sol.converged {
        polish(&mut *prob, &sol, &start.phase_dofs)
    } else {
        None
    };
    let wall = clock.elapsed().as_secs_f64();
    let n = model.dofs();
    // Every dof of the model, the linear ones recovered by eq. (36).
    let zf = prob.recover(&sol.z, &sol.omega);
    let rows = prob.harmonics().len();
    let coefficients = Coefficients {
        k: prob.harmonics().to_vec(),
        cos: (0..rows)
            .map(|r| {
                (0..n)
                    .map(|d| zf[HbProblem::coef_index(r, false) * n + d])
                    .collect()
            })
            .collect(),
        sin: (0..rows)
            .map(|r| {
                (0..n)
                    .map(|d| if r == 0 { 0.0 } else { zf[2 * r * n + d] })
                    .collect()
            })
            .collect(),
    };

    let two_pi = 2.0 * std::f64::consts::PI;
    let out = Output {
        squeal_version: env!("CARGO_PKG_VERSION"),
        command: "solve",
        model: a.source.describe(),
        converged: sol.converged,
        diagnosis: &sol.diagnosis,
        mu,
        nh: a.nh,
        p,
        n_tau,
        linearization,
        condense: a.condense,
        unknowns: prob.len() + p,
        frequencies_hz: sol.omega.iter().map(|w| w / two_pi).collect(),
        iterations: sol.iterations,
        j1: sol.j1,
        j2: sol.j2,
        real_parts: &sol.real_parts,
        eta: &etas,
        history: &sol.history,
        amplitude_control: ac.as_ref().map(|r| AmplitudeControl {
            converged: r.converged,
            diagnosis: &r.diagnosis,
            steps: &r.history,
        }),
        polish: Polish {
            converged: pol.is_some(),
            distance: pol.as_ref().map(|p| p.2),
        },
        wall_time_s: wall,
        coefficients,
    };
    if !a.quiet {
        println!(
            "  {} after {} iterations: J1 = {:.2e}, J2 = {:.2e}, f = {} Hz, {:.3} s",
            if sol.converged {
                "converged"
            } else {
                "NOT converged"
            },
            sol.iterations,
            sol.j1,
            sol.j2,
            out.frequencies_hz
                .iter()
                .map(|f| format!("{f:.5}"))
                .collect::<Vec<_>>()
                .join(", "),
            wall
        );
        if let Some((_, _, d)) = &pol {
            println!("  plain harmonic balance from there: relative distance {d:.2e}");
        }
    }
    write_result(a.json.as_deref(), a.out.as_deref(), "solve.json", &out)?;
    if !sol.converged {
        return Err(Failure::not_converged(anyhow::anyhow!(
            "GCHBM did not converge: {} (history in the JSON)",
            sol.diagnosis
        )));
    }
    Ok(())
}
