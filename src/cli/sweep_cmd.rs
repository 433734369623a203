//! `squeal sweep`: the GCHBM steady state along a μ grid by continuation
//! (§5.3 of the paper), one point file each, resumable and shardable.

use std::path::PathBuf;

use clap::Args;
use squeal::grid::parse_grid;
use squeal::sweep::{run_sweep, Shard, SweepRequest};

use super::errors::{file_failure, grid_failure};
use super::solve_cmd::SolverArgs;
use super::source::ModelSource;
use super::{CmdResult, Failure};

#[derive(Args)]
pub struct SweepArgs {
    #[command(flatten)]
    source: ModelSource,
    /// The μ grid START:STOP:STEP (inclusive), e.g. 0.15:0.3:0.01.
    #[arg(long)]
    mu: String,
    #[command(flatten)]
    solver: SolverArgs,
    /// Output folder: points/NNN.json (one per μ, with every dof's
    /// coefficients), sweep.json, sweep.csv and sweep.png/.svg.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Reuse the points already in DIR/points (same model, grid and settings).
    /// After sharded runs, `--resume` without `--shard` on the folder holding
    /// every shard's points merges them into one sweep (nothing is solved again).
    #[arg(long)]
    resume: bool,
    /// Solve only the I-th of N contiguous parts of the grid (1 ≤ I ≤ N), for
    /// a batch scheduler: each shard's first point is solved afresh; point
    /// files keep their index in the whole grid, so shards may share DIR.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    #[arg(long, short)]
    quiet: bool,
}

pub fn run(a: SweepArgs) -> CmdResult {
    let model = a.source.load()?;
    let grid = parse_grid(&a.mu).map_err(|e| grid_failure("--mu", e))?;
    let settings = a.solver.settings(&[])?;
    let shard = match &a.shard {
        Some(s) => Some(
            Shard::parse(s, grid.len()).map_err(|e| Failure::bad_input(anyhow::anyhow!("--shard {e}")))?,
        ),
        None => None,
    };
    let req = SweepRequest {
        grid,
        settings,
        out: a.out.clone(),
        resume: a.resume,
        shard,
    };
    let quiet = a.quiet;
    let summary = run_sweep(&model, &a.source.describe(), &req, &mut |line| {
        if !quiet {
            println!("{line}");
        }
    })
    .map_err(file_failure)?;
    if !quiet {
        println!(
            "{} of {} points solved ({} from the previous point), {} failed; {:.1} s; results in {}",
            summary.solved,
            summary.points.len(),
            summary.warm_starts,
            summary.failed,
            summary.wall_time_s,
            a.out.display()
        );
    }
    if summary.failed > 0 {
        return Err(Failure::not_converged(anyhow::anyhow!(
            "{} of {} points did not converge (see {})",
            summary.failed,
            summary.points.len(),
            a.out.join("sweep.json").display()
        )));
    }
    Ok(())
}
