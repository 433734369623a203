//! `squeal stability`: static equilibrium and CEA swept over μ.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use squeal::report::coalescence::{coalescence_figure, Branch as FigBranch, HopfMark};
use squeal::stability::{sweep, Crossing, SweepOptions, SweepResult};
use squeal::statics::{solve_static, ContactState, StaticOptions};

use super::output::{write_csv, write_result};
use super::source::ModelSource;
use super::{CmdResult, Failure};

#[derive(Args)]
pub struct StabilityArgs {
    #[command(flatten)]
    source: ModelSource,
    /// The μ grid START:STOP:STEP (inclusive), e.g. 0:1:0.01.
    #[arg(
        long,
        value_name = "START:STOP:STEP",
        default_value = "0:1:0.01",
        allow_hyphen_values = true
    )]
    mu: String,
    /// Write the results as JSON to FILE (default with --out: DIR/stability.json).
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Write JSON, CSV tables and the coalescence figure (PNG + SVG) into DIR.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Highest frequency [Hz] of the modes drawn in the figure (default: 25 %
    /// above the highest unstable mode, or the 10 lowest modes).
    #[arg(long, value_name = "HZ")]
    fmax: Option<f64>,
    /// Print less.
    #[arg(long, short)]
    quiet: bool,
}

/// Parses START:STOP:STEP into an inclusive grid.
pub fn parse_grid(text: &str) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = text.split(':').collect();
    let nums: Result<Vec<f64>, _> = parts.iter().map(|p| p.trim().parse::<f64>()).collect();
    let bad =
        |why: &str| format!("--mu {text}: {why}; expected START:STOP:STEP such as 0:1:0.01, or one value");
    let nums = nums.map_err(|_| bad("not numbers"))?;
    if nums.iter().any(|x| !x.is_finite()) {
        return Err(bad("values must be finite"));
    }
    let (start, stop, step) = match nums[..] {
        [v] => (v, v, 1.0),
        [a, b, s] => (a, b, s),
        _ => return Err(bad("wrong number of fields")),
    };
    if start < 0.0 {
        return Err(bad("μ must be ≥ 0"));
    }
    if stop < start {
        return Err(bad("STOP is below START"));
    }
    if step <= 0.0 {
        return Err(bad("STEP must be positive"));
    }
    let count = ((stop - start) / step + 1e-9).floor() as u64 + 1;
    if count > 100_000 {
        return Err(bad(&format!("{count} points is too many (at most 100000)")));
    }
    // Rounded to 12 decimals: 0.15, not 0.15000000000000002, in names and files.
    let mut grid: Vec<f64> = (0..count)
        .map(|i| ((start + i as f64 * step) * 1e12).round() / 1e12)
        .collect();
    if let Some(last) = grid.last_mut() {
        if (stop - *last).abs() < 1e-9 * step.max(1.0) {
            *last = stop;
        }
    }
    Ok(grid)
}

#[derive(Serialize)]
struct NominalStatic {
    mu: f64,
    residual: f64,
    iterations: usize,
    load_steps: usize,
    contacts: Vec<ContactState>,
}

#[derive(Serialize)]
struct Output<'a> {
    squeal_version: &'static str,
    command: &'static str,
    model: ModelSummary,
    #[serde(flatten)]
    result: &'a SweepResult,
    unstable_modes: Vec<usize>,
    nominal_static: NominalStatic,
    wall_time_s: f64,
}

#[derive(Serialize)]
struct ModelSummary {
    name: String,
    source: String,
    dofs: usize,
    contacts: usize,
}

pub fn run(a: StabilityArgs) -> CmdResult {
    let grid = parse_grid(&a.mu).map_err(|e| Failure::bad_input(anyhow::anyhow!(e)))?;
    if let Some(f) = a.fmax {
        if !(f.is_finite() && f > 0.0) {
            return Err(Failure::bad_input(anyhow::anyhow!(
                "--fmax {f}: give a positive frequency in Hz"
            )));
        }
    }
    let model = a.source.load()?;
    let t0 = Instant::now();

    // The static state at the model's nominal μ, reported per contact element.
    let st = solve_static(&model, model.mu, &StaticOptions::default())
        .map_err(|e| Failure::not_converged(anyhow::anyhow!("at the nominal μ = {}: {e}", model.mu)))?;
    if !a.quiet {
        println!(
            "model {} — {} dofs, {} contact elements; static equilibrium at μ = {}: residual {:.2e}, {} Newton iterations, {} load step(s)",
            a.source.describe(),
            model.dofs(),
            model.contacts.len(),
            model.mu,
            st.residual,
            st.iterations,
            st.load_steps
        );
        if !st.contacts.is_empty() {
            println!(
                "  {:>3} {:>7} {:>14} {:>14} {:>14}",
                "#", "status", "penetration[m]", "normal[N]", "friction[N]"
            );
            for c in &st.contacts {
                println!(
                    "  {:>3} {:>7} {:>14.6e} {:>14.6e} {:>14.6e}",
                    c.index,
                    if c.closed { "closed" } else { "open" },
                    c.penetration,
                    c.normal_force,
                    c.friction_force
                );
            }
        }
    }

    let bar = if a.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(grid.len() as u64)
    };
    bar.set_style(
        ProgressStyle::with_template("  CEA sweep {bar:40} {pos}/{len} μ  [{elapsed_precise}, {eta} left]")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let opt = SweepOptions::new(grid);
    let result = sweep(&model, &opt, &mut |done, _| bar.set_position(done as u64))
        .map_err(|e| Failure::not_converged(anyhow::anyhow!(e)))?;
    bar.finish_and_clear();
    let wall = t0.elapsed().as_secs_f64();

    let unstable = result.unstable_modes();
    if !a.quiet {
        print_summary(&result, &unstable);
        println!("  {} CEA evaluations in {:.2} s", result.evaluations, wall);
    }

    let output = Output {
        squeal_version: env!("CARGO_PKG_VERSION"),
        command: "stability",
        model: ModelSummary {
            name: model.name.clone(),
            source: a.source.describe(),
            dofs: model.dofs(),
            contacts: model.contacts.len(),
        },
        result: &result,
        unstable_modes: unstable.clone(),
        nominal_static: NominalStatic {
            mu: model.mu,
            residual: st.residual,
            iterations: st.iterations,
            load_steps: st.load_steps,
            contacts: st.contacts.clone(),
        },
        wall_time_s: wall,
    };
    if let Some(p) = write_result(a.json.as_deref(), a.out.as_deref(), "stability.json", &output)? {
        if !a.quiet {
            println!("wrote {}", p.display());
        }
    }
    if let Some(dir) = &a.out {
        write_tables(dir, &result)?;
        let shown = figure_modes(&result, &unstable, a.fmax);
        let branches: Vec<FigBranch> = shown
            .iter()
            .map(|&i| FigBranch {
                mode: i,
                frequency_hz: result.modes[i].frequency_hz.clone(),
                real_part: result.modes[i].real_part.clone(),
            })
            .collect();
        let marks: Vec<HopfMark> = result
            .hopf
            .iter()
            .filter(|h| h.kind == Crossing::Onset)
            .map(|h| HopfMark {
                mu: h.mu,
                frequency_hz: h.frequency_hz,
            })
            .collect();
        let files = coalescence_figure(&dir.join("coalescence"), &result.mu, &branches, &marks)
            .map_err(Failure::io)?;
        if !a.quiet {
            println!(
                "wrote CSV tables and {} / {} into {}",
                files[0].display(),
                files[1].display(),
                dir.display()
            );
        }
    }
    Ok(())
}

fn print_summary(r: &SweepResult, unstable: &[usize]) {
    if r.hopf.is_empty() {
        println!(
            "  no Hopf point for μ in [{}, {}]: the sliding equilibrium is stable",
            r.mu[0],
            r.mu[r.mu.len() - 1]
        );
    } else {
        println!("  Hopf points:");
        for h in &r.hopf {
            let what = match h.kind {
                Crossing::Onset => "becomes unstable",
                Crossing::Restabilization => "becomes stable",
            };
            println!(
                "    μ = {:.7}  f = {:10.3} Hz  mode {:>3} {what}",
                h.mu, h.frequency_hz, h.mode
            );
        }
    }
    if let Some(last) = r.mu.len().checked_sub(1) {
        let at_end: Vec<usize> = unstable
            .iter()
            .copied()
            .filter(|&i| r.modes[i].real_part[last] > 0.0)
            .collect();
        if !at_end.is_empty() {
            println!("  unstable at μ = {}:", r.mu[last]);
            for i in at_end {
                let b = &r.modes[i];
                println!(
                    "    mode {:>3}  f = {:10.3} Hz  Re = {:+10.4} 1/s  ζ = {:+.5}  propensity α = {:+.4} %",
                    i, b.frequency_hz[last], b.real_part[last], b.damping_ratio[last], b.propensity[last]
                );
            }
        }
    }
}

/// Branches drawn in the figure.
fn figure_modes(r: &SweepResult, unstable: &[usize], fmax: Option<f64>) -> Vec<usize> {
    let max_f = |i: usize| {
        r.modes[i]
            .frequency_hz
            .iter()
            .copied()
            .filter(|f| f.is_finite())
            .fold(0.0, f64::max)
    };
    let limit = fmax.or_else(|| unstable.iter().map(|&i| 1.25 * max_f(i)).reduce(f64::max));
    match limit {
        Some(l) => (0..r.modes.len()).filter(|&i| max_f(i) <= l).collect(),
        None => (0..r.modes.len().min(10)).collect(),
    }
}

fn write_tables(dir: &std::path::Path, r: &SweepResult) -> Result<(), Failure> {
    let mut header = vec!["mu".to_string()];
    header.extend(r.modes.iter().map(|b| format!("mode{}", b.index)));
    for (name, get) in [
        (
            "frequencies_hz.csv",
            (|b: &squeal::stability::Branch| &b.frequency_hz) as fn(&squeal::stability::Branch) -> &Vec<f64>,
        ),
        ("real_parts.csv", |b| &b.real_part),
        ("damping_ratios.csv", |b| &b.damping_ratio),
        ("propensity.csv", |b| &b.propensity),
    ] {
        let rows: Vec<Vec<f64>> = (0..r.mu.len())
            .map(|i| {
                std::iter::once(r.mu[i])
                    .chain(r.modes.iter().map(|b| get(b)[i]))
                    .collect()
            })
            .collect();
        write_csv(&dir.join(name), &header, &rows)?;
    }
    let rows: Vec<Vec<f64>> = r
        .hopf
        .iter()
        .map(|h| {
            vec![
                h.mu,
                h.frequency_hz,
                h.mode as f64,
                if h.kind == Crossing::Onset { 1.0 } else { -1.0 },
            ]
        })
        .collect();
    write_csv(
        &dir.join("hopf.csv"),
        &[
            "mu".into(),
            "frequency_hz".into(),
            "mode".into(),
            "onset(+1)/restabilization(-1)".into(),
        ],
        &rows,
    )?;
    let rows: Vec<Vec<f64>> = r
        .statics
        .iter()
        .zip(&r.mu)
        .map(|(s, &mu)| {
            vec![
                mu,
                s.residual,
                s.iterations as f64,
                s.contacts_closed as f64,
                s.max_penetration,
                s.largest_real_eigenvalue.unwrap_or(f64::NAN),
            ]
        })
        .collect();
    write_csv(
        &dir.join("statics.csv"),
        &[
            "mu",
            "residual",
            "newton_iterations",
            "contacts_closed",
            "max_penetration_m",
            "largest_real_eigenvalue",
        ]
        .map(String::from),
        &rows,
    )
}
