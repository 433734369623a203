//! `squeal compare GCHBM.json TIME.json`: harmonic balance against time integration.

use std::path::PathBuf;

use clap::Args;
use squeal::compare::{compare_results, write_compare, CompareError};
use squeal::comparison::Comparison;
use squeal::results::{IntegrateFile, SolveFile};

use super::errors::file_failure;
use super::{CmdResult, Failure};

#[derive(Args)]
pub struct CompareArgs {
    /// Result of `squeal solve` (a converged GCHBM solution).
    gchbm: PathBuf,
    /// Result of `squeal integrate`.
    time: PathBuf,
    /// Write the comparison as JSON to FILE (default with --out: DIR/compare.json).
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Write JSON and the overlay figures (limit cycles, PSD) into DIR.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    #[arg(long, short)]
    quiet: bool,
}

pub fn run(a: CompareArgs) -> CmdResult {
    let hb = SolveFile::read(&a.gchbm).map_err(file_failure)?;
    let time = IntegrateFile::read(&a.time).map_err(file_failure)?;
    let c = compare_results(&hb, &a.gchbm, &time).map_err(|e| match e {
        CompareError::File(f) => file_failure(f),
        e => Failure::bad_input(e),
    })?;
    if !time.stationary && !a.quiet {
        eprintln!(
            "warning: {}: the time integration did not reach a stationary state",
            a.time.display()
        );
    }
    if !a.quiet {
        print(&c.comparison, &time.signals.dofs);
    }
    write_compare(&c, &hb, &time, a.json.as_deref(), a.out.as_deref()).map_err(file_failure)
}

fn print(c: &Comparison, dofs: &[usize]) {
    println!("fundamental frequencies");
    for f in &c.frequencies {
        println!(
            "  GCHBM {:12.5} Hz   time {:12.5} Hz   rel. error {:.2e}",
            f.gchbm_hz, f.time_hz, f.rel_error
        );
    }
    println!("relative errors (GCHBM vs time)   peak u    rms u     peak v    rms v");
    for e in c.dofs.iter().filter(|e| dofs.contains(&e.dof)) {
        println!(
            "  dof {:>5}                       {:.2e}  {:.2e}  {:.2e}  {:.2e}",
            e.dof, e.peak, e.rms, e.peak_velocity, e.rms_velocity
        );
    }
    println!(
        "  max over all dofs               {:.2e}  {:.2e}  {:.2e}  {:.2e}",
        c.max.peak, c.max.rms, c.max.peak_velocity, c.max.rms_velocity
    );
    if let Some(r) = c.cpu_ratio {
        println!("CPU time: time integration / GCHBM = {r:.1}");
    }
}
