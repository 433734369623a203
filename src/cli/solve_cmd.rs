//! `squeal solve`: one GCHBM steady state.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use serde::Serialize;
use squeal::harmonic_balance::constraint::Linearization;
use squeal::harmonic_balance::continuation::{step, Previous};
use squeal::harmonic_balance::floquet::Floquet;
use squeal::harmonic_balance::steady_state::{
    default_n_tau, solve_from_record, BuildUpMode, Condensation, ModeChoice, PassedCycle, Resolution,
    Settings, WarmStart,
};
use squeal::harmonic_balance::{AmplitudeStep, Coefficients, Iteration};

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
    #[command(flatten)]
    solver: SolverArgs,
    /// Initial amplitude factors η of eq. (38), one per mode, comma separated
    /// (default: the describing-function estimate).
    #[arg(long, value_delimiter = ',')]
    eta: Vec<f64>,
    /// Start from a solution at a nearby μ (a solve.json or a sweep point
    /// file): the continuation step of `squeal sweep`, solved afresh when the
    /// warm result is not acceptable (docs/method.md).
    #[arg(long, value_name = "FILE", conflicts_with = "eta")]
    warm: Option<PathBuf>,
    /// Start from a time integration's fit of its stationary record (the
    /// fit.json that `squeal integrate --out` writes): p is the record's
    /// number of fundamentals, the weakest one's growth rate is driven to 0
    /// at its fitted amplitude, then GCHBM (docs/method.md, "From a time
    /// integration"). μ defaults to the integration's.
    #[arg(
        long,
        value_name = "FIT",
        conflicts_with_all = ["eta", "warm", "modes", "select", "keep_unstable", "no_amplitude_control"]
    )]
    from_fit: Option<PathBuf>,
    /// Write the results as JSON to FILE (default with --out: DIR/solve.json).
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Output folder.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    #[arg(long, short)]
    quiet: bool,
}

/// The GCHBM options shared by `solve` and `sweep`.
#[derive(Args)]
pub struct SolverArgs {
    /// Harmonic order Nh (eq. 14).
    #[arg(long, default_value_t = 3)]
    nh: usize,
    /// Number p of fundamental frequencies (unstable modes), or `auto` (chosen by
    /// the Floquet stability of each mode's own cycle, see docs/method.md).
    #[arg(long, default_value = "auto")]
    modes: String,
    /// Choose the unstable modes nearest to these frequencies [Hz] instead of the
    /// most unstable ones (comma separated; sets p).
    #[arg(long, value_delimiter = ',', value_name = "HZ")]
    select: Vec<f64>,
    /// Condensation level.
    #[arg(long, value_enum, default_value = "nonlinear")]
    condense: Condense,
    /// Samples per torus axis of the AFT (default: the power of two ≥ 8·Nh, at
    /// least 16; doubled while the solution is not resolved, see --no-refine).
    #[arg(long)]
    n_tau: Option<usize>,
    /// Keep Nτ as given: no check of the solution on a grid twice as fine.
    #[arg(long)]
    no_refine: bool,
    /// Return a Floquet-unstable periodic solution as found, instead of
    /// continuing to the next cycle (p = 1).
    #[arg(long)]
    keep_unstable: bool,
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
    /// No Hill's method on a torus (p ≥ 2; a cycle always has it). On the
    /// brake its verdict is not conclusive and it costs most of a torus solve
    /// (16 of 17 s at Nh = 5); `squeal run` passes this and checks each case
    /// by integrating from its solution instead.
    #[arg(long)]
    no_torus_hill: bool,
}

impl SolverArgs {
    /// The library settings (η from eq. 38's estimate unless `eta` is given).
    pub fn settings(&self, eta: &[f64]) -> Result<Settings, Failure> {
        let modes = if !self.select.is_empty() {
            ModeChoice::Select(self.select.clone())
        } else if self.modes == "auto" {
            ModeChoice::Auto
        } else {
            ModeChoice::Count(self.modes.parse::<usize>().map_err(|_| {
                Failure::bad_input(anyhow::anyhow!(
                    "--modes {}: give a number of modes or `auto`",
                    self.modes
                ))
            })?)
        };
        Ok(Settings {
            nh: self.nh,
            modes,
            condense: match self.condense {
                Condense::None => Condensation::None,
                Condense::Nonlinear => Condensation::Nonlinear,
                Condense::Gaps => Condensation::Gaps,
            },
            n_tau: self.n_tau,
            eta: (!eta.is_empty()).then(|| eta.to_vec()),
            linearization: match self.linearization {
                LinArg::Describing => Linearization::Describing,
                LinArg::Iwan => Linearization::Iwan,
                LinArg::Tangent => Linearization::Tangent,
            },
            eps1: self.eps1,
            eps2: self.eps2,
            max_iterations: self.max_iterations,
            amplitude_control: !self.no_amplitude_control,
            resolution_check: !self.no_refine,
            pass_unstable: !self.keep_unstable,
            torus_hill: !self.no_torus_hill,
        })
    }

    pub fn condense(&self) -> Condense {
        self.condense
    }
}

/// The fields of a solution file that a warm start reads.
#[derive(serde::Deserialize)]
struct WarmFile {
    #[serde(default)]
    mu: Option<f64>,
    frequencies_hz: Vec<f64>,
    n_tau: usize,
    unstable_modes: usize,
    coefficients: Option<Coefficients>,
    #[serde(default)]
    converged: Option<bool>,
    #[serde(default)]
    status: Option<String>,
    /// A fit.json's order and whether its record was stationary.
    #[serde(default)]
    nh: Option<usize>,
    #[serde(default)]
    stationary: Option<bool>,
}

/// A solution file (solve.json, a sweep point or an integration's fit.json)
/// read as a start.
pub(super) struct SolutionFile {
    pub previous: Previous,
    /// The μ it was solved or integrated at, when the file says.
    pub mu: Option<f64>,
    /// Its harmonic order, when the file says (fit.json).
    pub nh: Option<usize>,
    /// Whether its record was stationary (fit.json).
    pub stationary: Option<bool>,
}

/// Reads `path` as a start for a model of `dofs` dofs (a start of another
/// model's dofs cannot be restricted to this one's).
pub(super) fn read_warm(path: &std::path::Path, s: &Settings, dofs: usize) -> Result<SolutionFile, Failure> {
    let bad = |m: String| Failure::bad_input(anyhow::anyhow!("{}: {m}", path.display()));
    let text = std::fs::read_to_string(path).map_err(|e| bad(format!("cannot read: {e}")))?;
    let w: WarmFile = serde_json::from_str(&text).map_err(|e| {
        bad(format!(
            "not a solution file: {e}\n  fix: give a solve.json or a sweep point (points/NNN.json)"
        ))
    })?;
    if w.converged == Some(false) || w.status.as_deref().is_some_and(|st| st != "solved") {
        return Err(bad(
            "[converged] is false: a warm start needs a solved point".into()
        ));
    }
    let coefficients = w
        .coefficients
        .ok_or_else(|| bad("[coefficients] missing".into()))?;
    super::compare_cmd::check_solution(path, &coefficients, &w.frequencies_hz)?;
    if w.frequencies_hz.is_empty() {
        return Err(bad("[frequencies_hz] must be positive".into()));
    }
    if coefficients.dofs() != dofs {
        return Err(bad(format!(
            "[coefficients] has {} dofs, the model {dofs}\n  fix: give a solution or fit of this model",
            coefficients.dofs()
        )));
    }
    Ok(SolutionFile {
        previous: Previous {
            warm: WarmStart {
                coefficients,
                frequencies_hz: w.frequencies_hz,
                n_tau: w.n_tau.max(s.n_tau.unwrap_or(0)).max(default_n_tau(s.nh)),
            },
            unstable_modes: w.unstable_modes,
        },
        mu: w.mu,
        nh: w.nh,
        stationary: w.stationary,
    })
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
    /// Unstable modes of the CEA at μ.
    unstable_modes: usize,
    /// Started from --warm and kept (else solved afresh).
    warm: bool,
    /// Why the --warm start was not kept.
    restart_reason: Option<String>,
    build_up: &'a [BuildUpMode],
    /// With --modes auto: why this p.
    selection: &'a str,
    amplitude_control: Option<AmplitudeControl<'a>>,
    polish: Polish,
    resolution: Option<&'a Resolution>,
    /// Floquet exponents (Hill's method; a torus's are reported, not acted on).
    stability: Option<&'a Floquet>,
    /// Unstable cycles passed on the way to this one.
    passed_cycles: &'a [PassedCycle],
    /// p ≥ 2: eigenvalues [Re, Im] 1/s of the amplitudes' linearized slow flow
    /// (Re < 0: amplitude perturbations of the torus decay; Im: their
    /// modulation frequency).
    slow_flow_eigenvalues: &'a [[f64; 2]],
    wall_time_s: f64,
    /// The wall time by stage (AFT, condensation, J₂ eigen-analyses, Hill, linear solves).
    stage_times: squeal::profile::StageTimes,
    /// The process's peak resident memory when the result was written [MiB].
    peak_memory_mib: Option<f64>,
    coefficients: &'a Coefficients,
}

pub fn run(a: SolveArgs) -> CmdResult {
    let model = a.source.load()?;
    let settings = a.solver.settings(&a.eta)?;
    let fit = match &a.from_fit {
        Some(path) => Some(read_warm(path, &settings, model.dofs())?),
        None => None,
    };
    let mu = a.mu.or(fit.as_ref().and_then(|f| f.mu)).unwrap_or(model.mu);
    let quiet = a.quiet;
    let mut progress = |line: &str| {
        if !quiet {
            println!("{line}");
        }
    };
    let prev = match &a.warm {
        Some(path) => Some(read_warm(path, &settings, model.dofs())?.previous),
        None => None,
    };
    // What a fit says about itself beyond the solution-file fields.
    if let (Some(path), Some(f), false) = (&a.from_fit, &fit, quiet) {
        if let Some(nh) = f.nh.filter(|&nh| nh != settings.nh) {
            println!(
                "note: {} was fitted at Nh = {nh}; solving at --nh {} (its rows are looked up by k, missing ones start at 0)",
                path.display(),
                settings.nh
            );
        }
        if f.stationary == Some(false) {
            println!(
                "note: the record of {} was not stationary: the fit is of a transient",
                path.display()
            );
        }
        if let Some(fit_mu) = f.mu.filter(|m| (m - mu).abs() > 1e-12 * m.abs().max(1.0)) {
            println!(
                "note: {} was integrated at μ = {fit_mu}; solving at μ = {mu} from it",
                path.display()
            );
        }
    }
    let (ss, warm, restart_reason) = match &fit {
        Some(f) => (
            solve_from_record(&model, mu, &settings, &f.previous.warm, &mut progress),
            false,
            None,
        ),
        None => {
            let st = step(&model, mu, &settings, prev.as_ref(), &mut progress);
            (st.result, st.warm, st.restart.map(|r| r.to_string()))
        }
    };
    let ss = ss.map_err(|e| super::errors::solve_failure(e, !a.solver.select.is_empty()))?;
    let sol = &ss.solution;
    let valid = ss.is_valid();
    let diagnosis = if let Some(why) = ss.vanished_diagnosis() {
        format!("{why} (try --modes {})", ss.p - 1)
    } else if sol.converged && !ss.is_converged_and_resolved() {
        "converged, but not resolved by the AFT grid (raise --n-tau)".to_string()
    } else if let Some(f) = ss.stability.as_ref().filter(|f| ss.p == 1 && !f.stable) {
        format!(
            "converged to an unstable cycle (Floquet exponent {:.3e} 1/s): the brake does not settle on it",
            f.max_real
        )
    } else {
        sol.diagnosis.clone()
    };
    let out = Output {
        squeal_version: env!("CARGO_PKG_VERSION"),
        command: "solve",
        model: a.source.describe(),
        converged: valid,
        diagnosis: &diagnosis,
        mu,
        nh: ss.nh,
        p: ss.p,
        n_tau: ss.n_tau,
        linearization: settings.linearization,
        condense: a.solver.condense(),
        unknowns: ss.unknowns,
        frequencies_hz: ss.frequencies_hz(),
        iterations: sol.iterations,
        j1: sol.j1,
        j2: sol.j2,
        real_parts: &sol.real_parts,
        eta: &ss.etas,
        history: &sol.history,
        unstable_modes: ss.unstable_modes,
        warm,
        restart_reason,
        build_up: &ss.build_up,
        selection: &ss.selection,
        amplitude_control: ss.amplitude.as_ref().map(|r| AmplitudeControl {
            converged: r.converged,
            diagnosis: &r.diagnosis,
            steps: &r.history,
        }),
        polish: Polish {
            converged: ss.polish_distance.is_some(),
            distance: ss.polish_distance,
        },
        resolution: ss.resolution.as_ref(),
        stability: ss.stability.as_ref(),
        passed_cycles: &ss.passed,
        slow_flow_eigenvalues: &ss.slow_flow,
        wall_time_s: ss.wall_time_s,
        stage_times: ss.stage_times,
        peak_memory_mib: squeal::profile::peak_memory_mib(),
        coefficients: &ss.coefficients,
    };
    if !a.quiet && !ss.selection.is_empty() {
        println!("  mode selection: {}", ss.selection);
    }
    if !a.quiet {
        println!(
            "  {} after {} iterations: J1 = {:.2e}, J2 = {:.2e}, f = {} Hz, {:.3} s",
            if valid { "converged" } else { "NOT converged" },
            sol.iterations,
            sol.j1,
            sol.j2,
            out.frequencies_hz
                .iter()
                .map(|f| format!("{f:.5}"))
                .collect::<Vec<_>>()
                .join(", "),
            ss.wall_time_s
        );
        if let Some(d) = ss.polish_distance {
            println!("  plain harmonic balance from there: relative distance {d:.2e}");
        }
        if let Some(f) = &ss.stability {
            let modes = f.basis_modes.map(|m| format!(", {m} modes")).unwrap_or_default();
            if ss.p == 1 {
                println!(
                    "  Floquet (Hill{modes}): {} — largest non-trivial exponent {:.3e} 1/s (trivial exponent {:.2e} 1/s from 0)",
                    if f.stable { "stable" } else { "UNSTABLE" },
                    f.max_real,
                    f.trivial_error
                );
            } else {
                // Reported, not acted on: see docs/method.md.
                println!(
                    "  torus Floquet (Hill{modes}): largest non-trivial exponent {:.3e} 1/s, the {} trivial ones within {:.2e} 1/s of 0{}",
                    f.max_real,
                    ss.p,
                    f.trivial_error,
                    if !f.accurate_to_the_bar() {
                        " — not conclusive: Hill is not accurate to the growth bar here"
                    } else if f.stable {
                        " — stable"
                    } else {
                        " — UNSTABLE"
                    }
                );
            }
        }
        if !ss.slow_flow.is_empty() {
            let two_pi = 2.0 * std::f64::consts::PI;
            let list: Vec<String> = ss
                .slow_flow
                .iter()
                .filter(|e| e[1] >= 0.0)
                .map(|e| {
                    if e[1] > 0.0 {
                        format!(
                            "{:.3} ± {:.2}i 1/s ({:.2} Hz modulation)",
                            e[0],
                            e[1],
                            e[1] / two_pi
                        )
                    } else {
                        format!("{:.3} 1/s", e[0])
                    }
                })
                .collect();
            println!(
                "  amplitude slow flow: {} — {}",
                list.join(", "),
                if ss.slow_flow.iter().all(|e| e[0] < 0.0) {
                    "amplitude perturbations decay"
                } else {
                    "an amplitude perturbation GROWS"
                }
            );
        }
        if let Some(r) = &ss.resolution {
            match (r.check_n_tau, r.check_j1) {
                (Some(c), Some(j)) => println!(
                    "  resolution: Nτ = {} (residual {j:.1e} on Nτ = {c}, {} refinement(s))",
                    r.n_tau, r.refinements
                ),
                _ => println!(
                    "  resolution: Nτ = {} ({} refinement(s); no finer grid within the sample budget)",
                    r.n_tau, r.refinements
                ),
            }
        }
    }
    write_result(a.json.as_deref(), a.out.as_deref(), "solve.json", &out)?;
    if let (Some(dir), true) = (a.out.as_deref(), valid) {
        let pairs: Vec<(usize, usize, String)> = model
            .contacts
            .iter()
            .enumerate()
            .take(4)
            .map(|(i, c)| (c.pad_tangent, c.pad_normal, format!("contact {i}")))
            .collect();
        let periods = if ss.p == 1 { 1.0 } else { 60.0 };
        let mut files = squeal::report::steady_state::limit_cycle_figure(
            &ss.coefficients,
            &out.frequencies_hz,
            &pairs,
            periods,
            &dir.join("limit_cycles"),
        )
        .map_err(Failure::io)?
        .to_vec();
        if let Some(f) = ss.stability.as_ref().filter(|_| ss.p == 1) {
            files.extend(
                squeal::report::steady_state::multiplier_figure(
                    f,
                    ss.solution.omega[0],
                    &dir.join("floquet"),
                )
                .map_err(Failure::io)?,
            );
        }
        if !a.quiet {
            println!(
                "  figures: {}",
                files
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
    }
    if !valid {
        return Err(Failure::not_converged(anyhow::anyhow!(
            "GCHBM did not converge: {diagnosis} (history in the JSON)"
        )));
    }
    Ok(())
}
