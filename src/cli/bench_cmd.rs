//! `squeal bench`: the benchmarks of docs/performance.md, measured in one run
//! on this machine and printed as ratios; results in DIR/bench.json.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use squeal::bench::{run_bench, table, BenchError, BenchSettings, Part, ScalingSettings};
use squeal::grid::parse_grid;

use super::errors::{file_failure, grid_failure, source_failure};
use super::{CmdResult, Failure};

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum PartArg {
    /// One GCHBM solve of the brake from scratch.
    B1,
    /// The GCHBM μ sweep of the brake.
    B2,
    /// The brake's time integration, condensed against full Newton.
    B3,
    /// squeal's Runge–Kutta against scipy on the two-mode model.
    B4,
    /// Scaling on generated pad chains (about 11 minutes).
    B5,
    /// The sparse CEA of the brake grown to 10 000 dofs over 21 μ, one CEA of
    /// the unreduced coarse brake (10 941 dofs), and dense against sparse on
    /// the reduced brake; not in the default set (about 2 minutes).
    B6,
}

impl PartArg {
    fn part(self) -> Part {
        match self {
            PartArg::B1 => Part::B1,
            PartArg::B2 => Part::B2,
            PartArg::B3 => Part::B3,
            PartArg::B4 => Part::B4,
            PartArg::B5 => Part::B5,
            PartArg::B6 => Part::B6,
        }
    }
}

#[derive(Args)]
pub struct BenchArgs {
    /// Output folder (bench.json and every part's results).
    #[arg(long, value_name = "DIR", default_value = "bench")]
    out: PathBuf,
    /// The benchmarks to run, comma separated (default: b1 to b5).
    #[arg(long, value_enum, value_delimiter = ',', default_value = "b1,b2,b3,b4,b5")]
    parts: Vec<PartArg>,
    /// Friction coefficient of B1 and B3 (the first study case).
    #[arg(long, default_value_t = 0.28)]
    mu: f64,
    /// The μ grid of B2.
    #[arg(long, default_value = "0.23:0.33:0.02")]
    sweep_mu: String,
    /// Simulated time of B4 [s] on the two-mode model.
    #[arg(long, default_value_t = 2.0)]
    b4_t_end: f64,
    /// Contact counts of B5's generated pad chains.
    #[arg(long, value_delimiter = ',', default_value = "9,36,144")]
    b5_contacts: Vec<usize>,
    /// B5 leaves out problems with more unknowns than this (the dense
    /// least-squares step grows as the cube).
    #[arg(long, default_value_t = 4000)]
    b5_max_unknowns: usize,
    /// Wall-time limit of one B5 solve [s].
    #[arg(long, default_value_t = 300.0)]
    b5_timeout: f64,
}

pub fn run(a: BenchArgs) -> CmdResult {
    let exe = std::env::current_exe().map_err(Failure::io)?;
    let settings = BenchSettings {
        out: a.out.clone(),
        mu: a.mu,
        sweep_grid: parse_grid(&a.sweep_mu).map_err(|e| grid_failure("--sweep-mu", e))?,
        b4_t_end: a.b4_t_end,
        parts: a.parts.iter().map(|p| p.part()).collect(),
        scaling: (!a.b5_contacts.is_empty()).then(|| ScalingSettings {
            contacts: a.b5_contacts.clone(),
            max_unknowns: a.b5_max_unknowns,
            timeout_s: a.b5_timeout,
        }),
        exe,
        // The scipy script ships with the source tree.
        scipy_script: Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/scipy_integrate.py"),
    };
    let f = run_bench(&settings, &mut |m| println!("{m}")).map_err(|e| match e {
        BenchError::Source(s) => source_failure(s),
        BenchError::File(f) => file_failure(f),
        e => Failure::not_converged(e),
    })?;
    println!("\n{}", table(&f));
    println!("wrote {}", a.out.join("bench.json").display());
    Ok(())
}
