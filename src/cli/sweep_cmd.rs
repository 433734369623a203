//! `squeal sweep`: the GCHBM steady state along a μ grid by continuation
//! (paper §5.3). Each point is written (atomically) as soon as it is
//! finished; `--resume` reuses the finished points of an interrupted run.

use std::path::{Path, PathBuf};

use clap::Args;
use serde::{Deserialize, Serialize};
use squeal::harmonic_balance::continuation::{step, Previous};
use squeal::harmonic_balance::steady_state::{SolveErrorKind, WarmStart};
use squeal::harmonic_balance::Coefficients;
use squeal::report::plot::{save, Figure, LineStyle, Panel, Series};

use super::output::{write_csv, write_json};
use super::solve_cmd::SolverArgs;
use super::source::ModelSource;
use super::stability_cmd::parse_grid;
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

/// One point of the sweep as written to DIR/points/NNN.json.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Point {
    squeal_version: String,
    /// Model and settings; a resumed run only reuses points with the same key.
    key: String,
    index: usize,
    mu: f64,
    /// "solved", "stable equilibrium" (no unstable mode: no squeal) or "failed".
    status: String,
    /// Started from the previous point (else solved afresh).
    warm: bool,
    /// Why the previous point was not used as the start.
    restart_reason: Option<String>,
    p: usize,
    n_tau: usize,
    unstable_modes: usize,
    frequencies_hz: Vec<f64>,
    iterations: usize,
    j1: f64,
    j2: f64,
    /// Time-averaged kinetic energy ⟨½ u̇ᵀMu̇⟩ [J].
    energy_j: f64,
    /// Per fundamental, the largest first-harmonic amplitude over the dofs [m].
    fundamental_amplitudes: Vec<f64>,
    /// Floquet stability: of a cycle when computed, of a torus only where
    /// Hill is accurate to the growth bar (`Floquet::reported_stability`).
    floquet_stable: Option<bool>,
    floquet_max_real: Option<f64>,
    selection: String,
    diagnosis: String,
    wall_time_s: f64,
    /// Every dof's coefficients (in the point file; dropped once written, so
    /// the summary lists the points without them).
    #[serde(skip_serializing_if = "Option::is_none")]
    coefficients: Option<Coefficients>,
}

#[derive(Serialize)]
struct Summary<'a> {
    squeal_version: &'static str,
    command: &'static str,
    model: String,
    key: &'a str,
    /// "I/N" for a shard (its points only), none for the whole grid.
    shard: Option<&'a str>,
    grid_points: usize,
    points: &'a [Point],
    solved: usize,
    failed: usize,
    warm_starts: usize,
    wall_time_s: f64,
}

/// The grid indices of shard "I/N" of `len` points: the I-th of N contiguous
/// parts whose sizes differ by at most one.
pub fn shard_range(shard: &str, len: usize) -> Result<std::ops::Range<usize>, String> {
    let bad = || format!("--shard {shard}: give I/N with 1 ≤ I ≤ N ≤ the grid's {len} points, e.g. 2/4");
    let (i, n) = shard.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if i == 0 || n == 0 || i > n || n > len {
        return Err(bad());
    }
    Ok((i - 1) * len / n..i * len / n)
}

fn read_point(path: &Path) -> Option<Point> {
    serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()
}

pub fn run(a: SweepArgs) -> CmdResult {
    let model = a.source.load()?;
    let grid = parse_grid(&a.mu).map_err(|e| Failure::bad_input(anyhow::anyhow!(e)))?;
    let settings = a.solver.settings(&[])?;
    let range = match &a.shard {
        Some(s) => shard_range(s, grid.len()).map_err(|e| Failure::bad_input(anyhow::anyhow!(e)))?,
        None => 0..grid.len(),
    };
    let key = format!("{} | {:?}", a.source.describe(), settings);
    let dir = a.out.join("points");
    std::fs::create_dir_all(&dir)
        .map_err(|e| Failure::io(anyhow::anyhow!("cannot create {}: {e}", dir.display())))?;
    let quiet = a.quiet;
    let mut progress = |line: &str| {
        if !quiet {
            println!("{line}");
        }
    };
    let clock = std::time::Instant::now();
    let mut points: Vec<Point> = Vec::with_capacity(grid.len());
    let mut prev: Option<Previous> = None;
    for (i, &mu) in grid.iter().enumerate() {
        if !range.contains(&i) {
            continue; // another shard's (so a shard's first point starts afresh)
        }
        let path = dir.join(format!("{i:03}.json"));
        if a.resume {
            if let Some(pt) = read_point(&path).filter(|p| p.key == key && p.mu == mu) {
                progress(&format!("μ = {mu}: finished before, reused"));
                prev = match (&pt.coefficients, pt.status.as_str()) {
                    (Some(c), "solved") => Some(Previous {
                        warm: WarmStart {
                            coefficients: c.clone(),
                            frequencies_hz: pt.frequencies_hz.clone(),
                            n_tau: pt.n_tau,
                        },
                        unstable_modes: pt.unstable_modes,
                    }),
                    _ => None,
                };
                points.push(Point {
                    coefficients: None,
                    ..pt
                });
                continue;
            }
        }
        progress(&format!("μ = {mu} ({}/{})", i + 1, grid.len()));
        let st = step(&model, mu, &settings, prev.as_ref(), &mut progress);
        let (res, warm, why) = (st.result, st.warm, st.restart.map(|r| r.to_string()));
        let pt = match res {
            Ok(ss) => {
                let valid = ss.is_valid();
                let w = &ss.solution.omega;
                let pt = Point {
                    squeal_version: env!("CARGO_PKG_VERSION").into(),
                    key: key.clone(),
                    index: i,
                    mu,
                    status: if valid { "solved" } else { "failed" }.into(),
                    warm,
                    restart_reason: why,
                    p: ss.p,
                    n_tau: ss.n_tau,
                    unstable_modes: ss.unstable_modes,
                    frequencies_hz: ss.frequencies_hz(),
                    iterations: ss.solution.iterations,
                    j1: ss.solution.j1,
                    j2: ss.solution.j2,
                    energy_j: ss.coefficients.mean_kinetic_energy(w, &model.mass),
                    fundamental_amplitudes: ss.coefficients.fundamental_amplitudes(),
                    floquet_stable: ss.stability.as_ref().and_then(|f| f.reported_stability(ss.p)),
                    floquet_max_real: ss.stability.as_ref().map(|f| f.max_real),
                    selection: ss.selection.clone(),
                    diagnosis: ss
                        .vanished_diagnosis()
                        .unwrap_or_else(|| ss.solution.diagnosis.clone()),
                    wall_time_s: ss.wall_time_s,
                    coefficients: Some(ss.coefficients.clone()),
                };
                prev = valid.then(|| Previous::of(&ss));
                pt
            }
            Err(e) => {
                let status = match e.kind() {
                    SolveErrorKind::Stable => "stable equilibrium",
                    _ => "failed",
                };
                prev = None;
                Point {
                    squeal_version: env!("CARGO_PKG_VERSION").into(),
                    key: key.clone(),
                    index: i,
                    mu,
                    status: status.into(),
                    warm: false,
                    restart_reason: why,
                    p: 0,
                    n_tau: 0,
                    unstable_modes: 0,
                    frequencies_hz: Vec::new(),
                    iterations: 0,
                    j1: f64::NAN,
                    j2: f64::NAN,
                    energy_j: 0.0,
                    fundamental_amplitudes: Vec::new(),
                    floquet_stable: None,
                    floquet_max_real: None,
                    selection: String::new(),
                    diagnosis: e.to_string(),
                    wall_time_s: 0.0,
                    coefficients: None,
                }
            }
        };
        if !quiet {
            println!(
                "  {}: p = {}, f = {:?} Hz{}",
                pt.status,
                pt.p,
                pt.frequencies_hz
                    .iter()
                    .map(|f| (f * 1e4).round() / 1e4)
                    .collect::<Vec<_>>(),
                if pt.warm { " (from the previous point)" } else { "" }
            );
        }
        write_json(&path, &pt)?;
        points.push(Point {
            coefficients: None,
            ..pt
        });
    }
    let solved = points.iter().filter(|p| p.status == "solved").count();
    let failed = points.iter().filter(|p| p.status == "failed").count();
    let summary = Summary {
        squeal_version: env!("CARGO_PKG_VERSION"),
        command: "sweep",
        model: a.source.describe(),
        key: &key,
        shard: a.shard.as_deref(),
        grid_points: grid.len(),
        points: &points,
        solved,
        failed,
        warm_starts: points.iter().filter(|p| p.warm).count(),
        wall_time_s: clock.elapsed().as_secs_f64(),
    };
    write_json(&a.out.join("sweep.json"), &summary)?;
    let pmax = points.iter().map(|p| p.p).max().unwrap_or(0).max(1);
    let mut header = vec!["mu".to_string(), "p".to_string()];
    header.extend((1..=pmax).map(|j| format!("f{j}_hz")));
    header.extend(["energy_j".into(), "solved".into(), "warm".into()]);
    let rows: Vec<Vec<f64>> = points
        .iter()
        .map(|p| {
            let mut r = vec![p.mu, p.p as f64];
            r.extend((0..pmax).map(|j| p.frequencies_hz.get(j).copied().unwrap_or(f64::NAN)));
            r.extend([
                p.energy_j,
                f64::from(u8::from(p.status == "solved")),
                f64::from(u8::from(p.warm)),
            ]);
            r
        })
        .collect();
    write_csv(&a.out.join("sweep.csv"), &header, &rows)?;
    figure(&a.out.join("sweep"), &points, pmax).map_err(Failure::io)?;
    if !quiet {
        println!(
            "{solved} of {} points solved ({} from the previous point), {failed} failed; {:.1} s; results in {}",
            points.len(),
            summary.warm_starts,
            summary.wall_time_s,
            a.out.display()
        );
    }
    if failed > 0 {
        return Err(Failure::not_converged(anyhow::anyhow!(
            "{failed} of {} points did not converge (see {})",
            points.len(),
            a.out.join("sweep.json").display()
        )));
    }
    Ok(())
}

/// Fundamentals vs μ (paper Fig. 19 a, b) and the energy vs μ (Fig. 19 c).
fn figure(stem: &Path, points: &[Point], pmax: usize) -> anyhow::Result<()> {
    let solved: Vec<&Point> = points.iter().filter(|p| p.status == "solved").collect();
    let mut pf = Panel::new("Fundamental frequencies of the steady state", "μ", "f [Hz]");
    let mut colour = 0;
    for p in 1..=pmax {
        for j in 0..p {
            let (x, y): (Vec<f64>, Vec<f64>) = solved
                .iter()
                .filter(|pt| pt.p == p)
                .filter_map(|pt| pt.frequencies_hz.get(j).map(|f| (pt.mu, *f)))
                .unzip();
            if !x.is_empty() {
                let label = if p == 1 {
                    "periodic (p = 1)".to_string()
                } else {
                    format!("p = {p}: f{}", j + 1)
                };
                pf.series.push(
                    Series::new(x, y)
                        .label(label)
                        .color(squeal::report::plot::Color::Palette(colour))
                        .style(LineStyle::Markers)
                        .width(3),
                );
                colour += 1;
            }
        }
    }
    let mut pe = Panel::new("Time-averaged kinetic energy", "μ", "E [J]");
    let (x, y): (Vec<f64>, Vec<f64>) = solved
        .iter()
        .filter(|p| p.energy_j > 0.0)
        .map(|p| (p.mu, p.energy_j))
        .unzip();
    pe.log_y = true;
    if !x.is_empty() {
        pe.series
            .push(Series::new(x, y).style(LineStyle::Markers).width(3));
    }
    save(&Figure::stacked(vec![pf, pe], 900, 340), stem)?;
    Ok(())
}
