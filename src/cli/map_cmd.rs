//! `squeal map`: the GCHBM steady state over μ × a second parameter, each
//! column a μ sweep by continuation, one point file each, resumable and
//! shardable by columns.

use std::path::PathBuf;

use clap::Args;
use squeal::grid::parse_grid;
use squeal::map::{run_map, ColumnSource, MapError, MapParameter, MapRequest};
use squeal::sweep::Shard;

use super::errors::{file_failure, grid_failure};
use super::solve_cmd::SolverArgs;
use super::source::ModelSource;
use super::{CmdResult, Failure};

#[derive(Args)]
pub struct MapArgs {
    #[command(flatten)]
    source: ModelSource,
    /// The μ grid of every column, START:STOP:STEP (inclusive), e.g. 0.2:0.4:0.01.
    #[arg(long)]
    mu: String,
    /// The second parameter: `load_scale` (every static load times the value), or a
    /// field of the built-in example (`--example brake`: any case field such as
    /// pad.thickness; hoffmann: k1, c, …).
    #[arg(long, value_name = "NAME")]
    parameter: String,
    /// Its values, one column each: START:STOP:STEP or a comma-separated list, e.g. 0.5,1,2.
    #[arg(long, value_name = "VALUES")]
    values: String,
    #[command(flatten)]
    solver: SolverArgs,
    /// Output folder: points/CCC-MMM.json (column CCC, μ index MMM, with every dof's
    /// coefficients), map.json, map.csv and map.png/.svg.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Reuse the points already in DIR/points (same model, value and settings).
    /// After sharded runs, `--resume` without `--shard` on the folder holding every
    /// shard's points gathers them into one map (nothing is solved again).
    #[arg(long)]
    resume: bool,
    /// Solve only the I-th of N contiguous parts of the columns (1 ≤ I ≤ N), for a
    /// batch scheduler's array job; shards may share DIR.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    #[arg(long, short)]
    quiet: bool,
}

/// A comma-separated list of numbers, or a grid.
fn parse_values(text: &str) -> Result<Vec<f64>, Failure> {
    if text.contains(',') {
        text.split(',')
            .map(|v| {
                v.trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| {
                        Failure::bad_input(anyhow::anyhow!(
                            "--values {text}: `{}` is not a finite number; give START:STOP:STEP or a list such as 0.5,1,2",
                            v.trim()
                        ))
                    })
            })
            .collect()
    } else {
        parse_grid(text).map_err(|e| grid_failure("--values", e))
    }
}

pub fn run(a: MapArgs) -> CmdResult {
    let mu = parse_grid(&a.mu).map_err(|e| grid_failure("--mu", e))?;
    let values = parse_values(&a.values)?;
    let settings = a.solver.settings(&[])?;
    let shard = match &a.shard {
        Some(s) => Some(
            Shard::parse(s, values.len()).map_err(|e| Failure::bad_input(anyhow::anyhow!("--shard {e}")))?,
        ),
        None => None,
    };
    let req = MapRequest {
        mu,
        parameter: MapParameter::parse(&a.parameter),
        values,
        settings,
        out: a.out.clone(),
        resume: a.resume,
        shard,
    };
    let quiet = a.quiet;
    let spec = a.source.spec();
    let map = run_map(
        ColumnSource::Spec(&spec),
        &a.source.describe(),
        &req,
        &mut |line| {
            if !quiet {
                println!("{line}");
            }
        },
    )
    .map_err(map_failure)?;
    if !quiet {
        println!(
            "{} of {} points solved, {} failed; {:.1} s; results in {}",
            map.solved,
            map.points.len(),
            map.failed,
            map.wall_time_s,
            a.out.display()
        );
    }
    if map.failed > 0 {
        return Err(Failure::not_converged(anyhow::anyhow!(
            "{} of {} points did not converge (see {})",
            map.failed,
            map.points.len(),
            a.out.join("map.json").display()
        )));
    }
    Ok(())
}

/// The map's error, worded with its flags.
fn map_failure(e: MapError) -> Failure {
    match e {
        MapError::File(e) => file_failure(e),
        MapError::Request(m) => Failure::bad_input(anyhow::anyhow!("--mu/--values: {m}")),
        e @ MapError::NoFields { .. } => Failure::bad_input(anyhow::anyhow!("--parameter {e}")),
        e => Failure::bad_input(e),
    }
}
