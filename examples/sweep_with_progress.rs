//! The steady state along μ by continuation, with a line per finished point.
//! Run with
//!
//!     cargo run --release --example sweep_with_progress
//!
//! on the built-in two-mode model, μ = 0.14 … 0.26.

use std::error::Error;

use squeal::continuation::sweep;
use squeal::grid::parse_grid;
use squeal::model::examples::two_mode;
use squeal::SolveSettings;

fn main() -> Result<(), Box<dyn Error>> {
    let model = two_mode();
    let grid = parse_grid("0.14:0.26:0.04")?;
    let n = grid.len();
    let mut progress = |_: &str| {};
    let mut on_point = |i: usize, mu: f64, step: &squeal::continuation::Step| {
        let what = match &step.result {
            Ok(ss) if ss.is_valid() => format!("p = {}, f = {:.2?} Hz", ss.p, ss.frequencies_hz()),
            Ok(ss) => format!("not solved: {}", ss.diagnosis()),
            Err(e) => format!("not solved: {e}"),
        };
        let start = if step.warm {
            "from the previous point"
        } else {
            "afresh"
        };
        println!("[{}/{n}] μ = {mu:.2} ({start}): {what}", i + 1);
    };
    let steps = sweep(
        &model,
        &grid,
        &SolveSettings::default(),
        &mut progress,
        &mut on_point,
    );
    let solved = steps
        .iter()
        .filter(|s| s.result.as_ref().is_ok_and(|ss| ss.is_valid()))
        .count();
    println!("{solved} of {n} points solved");
    Ok(())
}
