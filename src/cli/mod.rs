//! Command-line interface: each command turns its flags into a library
//! request, calls the library and prints; the library's errors are worded
//! here, with the flags named ([`errors`]).
//!
//! Exit codes: 0 success, 1 an I/O or internal failure, 2 bad input (usage,
//! model files, options), 3 a solver that did not converge.

mod bench_cmd;
mod build_cmd;
mod compare_cmd;
mod errors;
mod integrate_cmd;
mod map_cmd;
mod model_cmd;
mod run_cmd;
mod solve_cmd;
mod source;
mod stability_cmd;
mod sweep_cmd;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Exit code for bad input.
pub const EXIT_BAD_INPUT: u8 = 2;
/// Exit code for non-convergence.
pub const EXIT_NOT_CONVERGED: u8 = 3;

/// A failure with its exit code.
#[derive(Debug)]
pub struct Failure {
    pub code: u8,
    pub error: anyhow::Error,
}

impl Failure {
    pub fn bad_input(e: impl Into<anyhow::Error>) -> Self {
        Failure {
            code: EXIT_BAD_INPUT,
            error: e.into(),
        }
    }
    pub fn io(e: impl Into<anyhow::Error>) -> Self {
        Failure {
            code: 1,
            error: e.into(),
        }
    }
    pub fn not_converged(e: impl Into<anyhow::Error>) -> Self {
        Failure {
            code: EXIT_NOT_CONVERGED,
            error: e.into(),
        }
    }
}

pub type CmdResult = Result<(), Failure>;

#[derive(Parser)]
#[command(
    name = "squeal",
    version,
    about = "Nonlinear vibration of squealing disc brakes: statics, complex eigenvalue analysis and GCHBM",
    long_about = "squeal computes, for a friction-coupled structure (a disc brake, or any reduced model in \
                  the squeal format): the sliding equilibrium; its complex eigenvalues versus the friction \
                  coefficient μ with tracked modes and Hopf points; the nonlinear steady-state squeal \
                  vibration by the Generalized Constrained Harmonic Balance Method; a time-integration \
                  reference; and their comparison.\n\n\
                  Exit codes: 0 success, 1 I/O or internal failure, 2 bad input, 3 not converged."
)]
struct Cli {
    /// Threads for the dense linear algebra (faer) and the parallel sweeps
    /// (rayon). Default: the sweeps one per core, the dense kernels on one
    /// thread (below about a thousand rows they are faster so on two cores,
    /// see `squeal bench`). Results agree to solver tolerance whatever the
    /// count.
    #[arg(long, global = true, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
    #[command(subcommand)]
    command: Command,
}

/// Sets the thread count of faer and of rayon's global pool.
fn set_threads(n: usize) -> CmdResult {
    faer::set_global_parallelism(if n == 1 {
        faer::Par::Seq
    } else {
        faer::Par::rayon(n)
    });
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build_global()
        .map_err(|e| Failure::io(anyhow::anyhow!("cannot start {n} threads: {e}")))
}

#[derive(Subcommand)]
enum Command {
    /// Inspect, export and generate reduced models (docs/model-format.md).
    #[command(subcommand)]
    Model(model_cmd::ModelCommand),
    /// Static equilibrium and complex eigenvalue analysis swept over μ: tracked modes,
    /// Hopf points, propensity indices, the coalescence figure (paper Fig. 2).
    Stability(stability_cmd::StabilityArgs),
    /// Time integration of the full model from the perturbed static state to the
    /// stationary vibration: spectra, lines, RMS and peak per dof, limit cycles.
    Integrate(integrate_cmd::IntegrateArgs),
    /// One GCHBM steady state at μ: periodic (p = 1) or quasi-periodic (p ≥ 2)
    /// with the p frequencies as unknowns (paper §4).
    Solve(solve_cmd::SolveArgs),
    /// GCHBM steady states along a μ grid by continuation (paper §5.3): each point
    /// from the previous one, with the mode selection redone where the number of
    /// unstable modes changes; points written as they finish, `--resume` reuses them.
    Sweep(sweep_cmd::SweepArgs),
    /// GCHBM steady states over μ × a second parameter (the load scale or a field of the
    /// built-in example): each column a sweep along μ by continuation; peak contact
    /// displacement, number of fundamentals, dominant frequency and propensity per point,
    /// in map.json, map.csv and map.png; resumable, shardable by columns.
    Map(map_cmd::MapArgs),
    /// Compare a GCHBM solution with a time integration: per-dof errors on peak and
    /// RMS displacement and velocity, frequencies, line amplitudes, CPU-time ratio.
    Compare(compare_cmd::CompareArgs),
    /// The paper's §5 study of a case, end to end: the model, the CEA sweep, the
    /// GCHBM μ sweep, three cases by GCHBM and time integration with their
    /// comparison, the harmonic-number study, and report.html. `--resume`
    /// continues an interrupted study.
    Run(run_cmd::RunArgs),
    /// The benchmarks of docs/performance.md in one run: GCHBM solve and sweep of
    /// the brake, its time integration, our integrator against scipy, scaling on
    /// generated contact models, the dense-LU rate; printed as ratios, written to
    /// DIR/bench.json.
    Bench(bench_cmd::BenchArgs),
}

fn execute(c: Command) -> CmdResult {
    match c {
        Command::Model(c) => model_cmd::run(c),
        Command::Stability(a) => stability_cmd::run(a),
        Command::Integrate(a) => integrate_cmd::run(a),
        Command::Solve(a) => solve_cmd::run(a),
        Command::Sweep(a) => sweep_cmd::run(a),
        Command::Map(a) => map_cmd::run(a),
        Command::Compare(a) => compare_cmd::run(a),
        Command::Run(a) => run_cmd::run(a),
        Command::Bench(a) => bench_cmd::run(a),
    }
}

pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { EXIT_BAD_INPUT } else { 0 });
        }
    };
    let threads = cli.threads.map_or_else(
        || {
            faer::set_global_parallelism(faer::Par::Seq);
            Ok(())
        },
        |n| set_threads(n as usize),
    );
    match threads.and_then(|()| execute(cli.command)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            // Every error of the library words its causes into its own message.
            eprintln!("error: {}", f.error);
            ExitCode::from(f.code)
        }
    }
}
