//! `squeal solve`: one GCHBM steady state.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use squeal::harmonic_balance::constraint::Linearization;
use squeal::harmonic_balance::steady_state::{Condensation, ModeChoice, Settings, SteadyState, Verdict};
use squeal::solve::{solve, write_solve, SolveRequest, SolveRunError, SolveStart, StartNote};

use super::errors::{file_failure, solve_failure};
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
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Condense {
    /// All dofs.
    None,
    /// The nonlinear dofs (eqs. 32–36); linear dofs recovered by eq. (36).
    Nonlinear,
    /// The contact gaps: n_c unknowns per coefficient; every dof recovered.
    Gaps,
}

impl Condense {
    pub fn condensation(self) -> Condensation {
        match self {
            Condense::None => Condensation::None,
            Condense::Nonlinear => Condensation::Nonlinear,
            Condense::Gaps => Condensation::Gaps,
        }
    }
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
    /// No stability verdict for a torus (p ≥ 2; a cycle always has one):
    /// Hill's method on small models, the Lyapunov exponents along the torus
    /// above Hill's size (about 4 s on the brake at Nh = 5).
    #[arg(long, alias = "no-torus-hill")]
    no_torus_verdict: bool,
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
            condense: self.condense.condensation(),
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
            torus_verdict: !self.no_torus_verdict,
        })
    }

    /// Whether the fundamentals are chosen with `--select`.
    pub fn selects(&self) -> bool {
        !self.select.is_empty()
    }
}

/// A solve's diagnosis with the flag that helps.
pub fn diagnosis_with_hint(ss: &SteadyState) -> String {
    match ss.verdict() {
        v @ Verdict::Vanished { p, .. } => format!("{v} (try --modes {})", p - 1),
        Verdict::NotResolved => "converged, but not resolved by the AFT grid (raise --n-tau)".to_string(),
        v => v.to_string(),
    }
}

pub fn run(a: SolveArgs) -> CmdResult {
    let model = a.source.load()?;
    let settings = a.solver.settings(&a.eta)?;
    let start = match (&a.warm, &a.from_fit) {
        (Some(w), _) => SolveStart::Warm(w.clone()),
        (None, Some(f)) => SolveStart::FromFit(f.clone()),
        (None, None) => SolveStart::Fresh,
    };
    let req = SolveRequest {
        mu: a.mu,
        settings,
        start,
    };
    let quiet = a.quiet;
    let mut progress = |line: &str| {
        if !quiet {
            println!("{line}");
        }
    };
    let solved = solve(&model, &a.source.describe(), &req, &mut progress).map_err(|e| match e {
        SolveRunError::Setup(e) => solve_failure(e, a.solver.selects()),
        SolveRunError::Start(e) => file_failure(e),
    })?;
    if !quiet {
        for n in &solved.notes {
            match n {
                StartNote::OtherNh { path, fit_nh, nh } => println!(
                    "note: {} was fitted at Nh = {fit_nh}; solving at --nh {nh} (its rows are looked up by k, missing ones start at 0)",
                    path.display()
                ),
                n => println!("note: {n}"),
            }
        }
        print_summary(&solved.state, &solved.file);
    }
    let figures = write_solve(&solved, &model, a.json.as_deref(), a.out.as_deref()).map_err(file_failure)?;
    if !quiet && !figures.is_empty() {
        let list: Vec<String> = figures.iter().map(|p| p.display().to_string()).collect();
        println!("  figures: {}", list.join(", "));
    }
    if !solved.file.converged {
        return Err(Failure::not_converged(anyhow::anyhow!(
            "GCHBM did not converge: {} (history in the JSON)",
            diagnosis_with_hint(&solved.state)
        )));
    }
    Ok(())
}

fn print_summary(ss: &SteadyState, file: &squeal::results::SolveFile) {
    let sol = &ss.solution;
    if !ss.selection.is_empty() {
        println!("  mode selection: {}", ss.selection);
    }
    println!(
        "  {} after {} iterations: J1 = {:.2e}, J2 = {:.2e}, f = {} Hz, {:.3} s",
        if file.converged {
            "converged"
        } else {
            "NOT converged"
        },
        sol.iterations,
        sol.j1,
        sol.j2,
        file.frequencies_hz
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
        print_floquet(ss.p, f);
    }
    print_slow_flow(&ss.slow_flow);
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

fn print_floquet(p: usize, f: &squeal::harmonic_balance::floquet::Floquet) {
    let modes = f.basis_modes.map(|m| format!(", {m} modes")).unwrap_or_default();
    let method = f.method.label();
    if p == 1 {
        println!(
            "  Floquet ({method}{modes}): {} — largest non-trivial exponent {:.3e} 1/s (trivial exponent {:.2e} 1/s from 0)",
            if f.stable { "stable" } else { "UNSTABLE" },
            f.max_real,
            f.trivial_error
        );
    } else {
        // Reported, not acted on: see docs/method.md.
        let verdict = match f.reported_stability(p) {
            Some(true) => " — stable".to_string(),
            Some(false) => match f.growing_frequency_hz {
                Some(hz) => format!(" — UNSTABLE, growing at {hz:.2} Hz"),
                None => " — UNSTABLE".to_string(),
            },
            None => format!(
                " — undecided: within the verdict's bar ({:.2e} 1/s)",
                f.growth_bar() / f.period
            ),
        };
        println!(
            "  torus stability ({method}{modes}): largest non-trivial exponent {:.3e} 1/s, the {p} trivial ones within {:.2e} 1/s of 0{verdict}",
            f.max_real, f.trivial_error,
        );
    }
}

fn print_slow_flow(slow: &[[f64; 2]]) {
    if slow.is_empty() {
        return;
    }
    let two_pi = 2.0 * std::f64::consts::PI;
    let list: Vec<String> = slow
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
        if slow.iter().all(|e| e[0] < 0.0) {
            "amplitude perturbations decay"
        } else {
            "an amplitude perturbation GROWS"
        }
    );
}
