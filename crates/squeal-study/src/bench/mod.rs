//! The benchmarks of docs/performance.md, measured in one run on this
//! machine and reported as ratios:
//!
//! - B1: one GCHBM solve of the brake at the first study μ, from the CEA
//!   start, with the solver's own per-stage split;
//! - B2: the GCHBM μ sweep of the study, total and per point;
//! - B3: the time integration of the same model at the same μ on the
//!   condensed Newton, a stretch of it on the full Newton it replaces
//!   ([`time_step`]), and B3 / B1;
//! - B4: our Dormand–Prince integrator against scipy's `solve_ivp` (DOP853)
//!   on the two-mode model, same tolerances and interval
//!   (`tests/python/scipy_integrate.py`, which runs the `squeal` binary);
//! - B5: scaling on generated pad chains ([`scaling`]);
//! - B6: the sparse CEA of the brake grown to 10 000 dofs over 21 μ, one CEA
//!   of the unreduced brake, and the reduced brake's Hopf points by the dense
//!   and the sparse CEA ([`sparse_cea`]);
//! - the compute limit: the machine's dense-LU rate, the time one
//!   factorization of B1's Jacobian takes at that rate, and the LU on one and
//!   two threads by size ([`limit`]);
//! - a figure per part that ran ([`figures`]).

pub mod cycle_verdict;
pub mod figures;
pub mod limit;
pub mod scaling;
pub mod sparse_cea;
pub mod time_step;

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};
use squeal_core::model::format;
use squeal_core::profile::StageTimes;
use squeal_hb::steady_state::{Condensation, Settings};

use crate::build::write_build;
use crate::results::{read_json, write_json, ResultFileError, VERSION};
use crate::solve::{solve, SolveRequest, SolveStart};
use crate::source::{build_brake, example, load_case, SourceError};
use crate::sweep::{run_sweep, SweepRequest};
pub use limit::{lu_rate, lu_threads, DenseLu, LuThreads};
pub use scaling::{Scaling, ScalingSettings};
pub use sparse_cea::SparseCeaBench;
pub use time_step::TimeBench;

/// One benchmark.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Part {
    B1,
    B2,
    B3,
    B4,
    B5,
    B6,
}

/// What to measure.
#[derive(Clone, Debug)]
pub struct BenchSettings {
    /// Output folder (bench.json and every part's results).
    pub out: PathBuf,
    /// Friction coefficient of B1 and B3.
    pub mu: f64,
    /// The μ grid of B2.
    pub sweep_grid: Vec<f64>,
    /// Simulated time of B4 \[s\] on the two-mode model.
    pub b4_t_end: f64,
    /// The parts to run.
    pub parts: Vec<Part>,
    /// B5, or none.
    pub scaling: Option<ScalingSettings>,
    /// The `squeal` binary (B4 and B5 run it in processes of their own).
    pub exe: PathBuf,
    /// The scipy comparison script of B4.
    pub scipy_script: PathBuf,
}

/// B1: one GCHBM solve of the brake.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SolveBench {
    pub mu: f64,
    pub p: usize,
    pub nh: usize,
    pub unknowns: usize,
    pub frequencies_hz: Vec<f64>,
    pub converged: bool,
    pub wall_time_s: f64,
    /// The solve with its model already in memory (the process, once, before).
    pub process_wall_s: f64,
    pub gchbm_iterations: usize,
    pub amplitude_control_steps: usize,
    pub wall_per_iteration_s: f64,
    pub selection: String,
    pub stage_times: StageTimes,
}

/// B2: the GCHBM sweep.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SweepBench {
    pub grid: Vec<f64>,
    pub points: usize,
    pub solved: usize,
    pub warm_starts: usize,
    pub wall_time_s: f64,
    pub per_point_s: f64,
    pub per_warm_point_s: Option<f64>,
}

/// B4 as the scipy script writes it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ScipyBench {
    pub model: String,
    pub mu: f64,
    pub t_start: f64,
    pub t_end: f64,
    pub rtol: f64,
    pub atol: f64,
    pub repeat: usize,
    pub squeal: ScipySqueal,
    pub scipy: ScipySide,
    pub ratio_scipy_over_squeal: ScipyRatio,
    pub final_state_rel_difference: StateDifference,
}

/// Our side of B4: the `squeal integrate` runs the script timed.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ScipySqueal {
    pub binary: String,
    pub method: String,
    pub steps: Option<usize>,
    pub rhs_evaluations: Option<usize>,
    /// The fastest integration (its own `wall_time_s`) and whole process \[s\].
    pub wall_time_s: f64,
    pub process_wall_s: f64,
    pub wall_time_s_all: Vec<f64>,
    pub process_wall_s_all: Vec<f64>,
}

/// scipy's side of B4.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ScipySide {
    pub method: String,
    pub sol_t_size: usize,
    pub nfev: usize,
    /// The fastest run \[s\].
    pub wall_time_s: f64,
    pub wall_time_s_all: Vec<f64>,
}

/// scipy's wall time over ours.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ScipyRatio {
    /// Integration against integration.
    pub integration: Option<f64>,
    /// Against our whole process.
    pub process: f64,
}

/// The final states' relative difference.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StateDifference {
    pub u: f64,
    pub v: f64,
}

/// `bench.json`.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct BenchFile {
    pub squeal_version: String,
    pub b1_gchbm: Option<SolveBench>,
    #[serde(default)]
    pub b1_cycle_verdict: Option<cycle_verdict::CycleVerdictBench>,
    pub b2_sweep: Option<SweepBench>,
    pub b3_time_integration: Option<TimeBench>,
    pub b3_over_b1: Option<f64>,
    pub b4_scipy: Option<ScipyBench>,
    pub b5_scaling: Option<Scaling>,
    #[serde(default)]
    pub b6_sparse_cea: Option<SparseCeaBench>,
    pub dense_lu: Option<DenseLu>,
    /// The dense LU by size on one thread and on two.
    #[serde(default)]
    pub lu_threads: Vec<LuThreads>,
    pub notes: Vec<String>,
}

/// Why the benchmarks stopped.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error(transparent)]
    Source(#[from] SourceError),
    #[error(transparent)]
    File(#[from] ResultFileError),
    #[error("benchmark {name}: {message}")]
    Part { name: &'static str, message: String },
}

/// Runs the benchmarks of `b`, each part announced to `progress`; writes
/// `bench.json` and returns it.
pub fn run_bench(b: &BenchSettings, progress: &mut dyn FnMut(&str)) -> Result<BenchFile, BenchError> {
    crate::results::create_dir(&b.out)?;
    let mut f = BenchFile {
        squeal_version: VERSION.into(),
        ..BenchFile::default()
    };
    let on = |part: Part| b.parts.contains(&part);
    if on(Part::B1) || on(Part::B2) || on(Part::B3) {
        progress("model: the built-in brake");
        let (model, name) = brake_model(&b.out.join("model"))?;
        brake_parts(b, &model, &name, &mut f, progress)?;
    }
    if on(Part::B4) {
        progress("B4: squeal rk against scipy DOP853 on the two-mode model");
        match b4_scipy(b) {
            Ok(s) => f.b4_scipy = Some(s),
            Err(note) => f.notes.push(note),
        }
    }
    if let (true, Some(sc)) = (on(Part::B5), &b.scaling) {
        f.b5_scaling = Some(scaling::run(sc, &b.exe, &b.out.join("b5"), progress)?);
    }
    let (seconds, rate) = lu_rate(limit::LU_SIZE, 5);
    if on(Part::B6) {
        let case = load_case(None, &[]).map_err(SourceError::from)?;
        let brake = build_brake(&case, &mut |_| {}).map_err(SourceError::from)?;
        let coarse: Vec<String> = sparse_cea::COARSE_MESH.iter().map(|s| s.to_string()).collect();
        let coarse_case = load_case(None, &coarse).map_err(SourceError::from)?;
        let coarse = build_brake(&coarse_case, &mut |_| {}).map_err(SourceError::from)?;
        f.b6_sparse_cea = Some(sparse_cea::run_b6(&brake, &coarse, rate, progress)?);
    }
    f.lu_threads = lu_threads(2);
    if let Some(b1) = &f.b1_gchbm {
        f.dense_lu = Some(DenseLu::new(seconds, rate, b1.unknowns, b1.wall_per_iteration_s));
    }
    write_json(&b.out.join("bench.json"), &f)?;
    figures::write_figures(&f, &b.out).map_err(|e| BenchError::Part {
        name: "figures",
        message: format!("{e:#}"),
    })?;
    Ok(f)
}

/// The built-in brake, built and written to `dir`, and its model file's name.
fn brake_model(dir: &Path) -> Result<(squeal_core::Model, String), BenchError> {
    let t0 = Instant::now();
    let case = load_case(None, &[]).map_err(SourceError::from)?;
    let brake = build_brake(&case, &mut |_| {}).map_err(SourceError::from)?;
    write_build(&brake, &case, dir, None, t0).map_err(|e| BenchError::Part {
        name: "model",
        message: e.to_string(),
    })?;
    Ok((brake.model, dir.join("brake.toml").display().to_string()))
}

/// B1, B2 and B3 on the brake, those of them `b` asks for.
fn brake_parts(
    b: &BenchSettings,
    model: &squeal_core::Model,
    name: &str,
    f: &mut BenchFile,
    progress: &mut dyn FnMut(&str),
) -> Result<(), BenchError> {
    let settings = Settings {
        condense: Condensation::Gaps,
        ..Settings::default()
    };
    if b.parts.contains(&Part::B1) {
        progress(&format!("B1: GCHBM of the brake at μ = {}", b.mu));
        f.b1_gchbm = Some(b1_solve(model, name, b.mu, &settings)?);
        progress("B1: the cycle's Floquet verdict, monodromy along the cycle against modal Hill");
        f.b1_cycle_verdict = Some(cycle_verdict::run(model, b.mu, &settings)?);
    }
    if b.parts.contains(&Part::B2) {
        progress(&format!("B2: GCHBM sweep over {} points", b.sweep_grid.len()));
        f.b2_sweep = Some(b2_sweep(model, name, b, &settings)?);
    }
    if b.parts.contains(&Part::B3) {
        progress(&format!(
            "B3: time integration of the brake at μ = {}, {} s, condensed and full Newton",
            b.mu,
            time_step::T_END
        ));
        let b3 = time_step::run(model, name, b.mu)?;
        f.b3_over_b1 = f.b1_gchbm.as_ref().map(|b1| b3.wall_time_s / b1.wall_time_s);
        f.b3_time_integration = Some(b3);
    }
    Ok(())
}

fn b1_solve(
    model: &squeal_core::Model,
    name: &str,
    mu: f64,
    settings: &Settings,
) -> Result<SolveBench, BenchError> {
    let t0 = Instant::now();
    let req = SolveRequest {
        mu: Some(mu),
        settings: settings.clone(),
        start: SolveStart::Fresh,
    };
    let s = solve(model, name, &req, &mut |_| {}).map_err(|e| BenchError::Part {
        name: "B1",
        message: e.to_string(),
    })?;
    let process = t0.elapsed().as_secs_f64();
    let v = &s.file;
    let amp_steps = v.amplitude_control.as_ref().map_or(0, |a| a.steps.len());
    Ok(SolveBench {
        mu,
        p: v.p,
        nh: v.nh,
        unknowns: v.unknowns,
        frequencies_hz: v.frequencies_hz.clone(),
        converged: v.converged,
        wall_time_s: v.wall_time_s,
        process_wall_s: process,
        gchbm_iterations: v.iterations,
        amplitude_control_steps: amp_steps,
        wall_per_iteration_s: v.wall_time_s / (v.iterations + amp_steps).max(1) as f64,
        selection: v.selection.clone(),
        stage_times: v.stage_times,
    })
}

fn b2_sweep(
    model: &squeal_core::Model,
    name: &str,
    b: &BenchSettings,
    settings: &Settings,
) -> Result<SweepBench, BenchError> {
    let out = b.out.join("b2");
    let _ = std::fs::remove_dir_all(&out);
    let req = SweepRequest {
        grid: b.sweep_grid.clone(),
        settings: settings.clone(),
        out,
        resume: false,
        shard: None,
    };
    let sw = run_sweep(model, name, &req, &mut |_| {})?;
    let times: Vec<f64> = sw.points.iter().map(|p| p.wall_time_s).collect();
    let warm: Vec<f64> = sw
        .points
        .iter()
        .filter(|p| p.warm)
        .map(|p| p.wall_time_s)
        .collect();
    Ok(SweepBench {
        grid: b.sweep_grid.clone(),
        points: sw.points.len(),
        solved: sw.solved,
        warm_starts: sw.warm_starts,
        wall_time_s: sw.wall_time_s,
        per_point_s: times.iter().sum::<f64>() / times.len().max(1) as f64,
        per_warm_point_s: (!warm.is_empty()).then(|| warm.iter().sum::<f64>() / warm.len() as f64),
    })
}

/// B4, or why it was skipped.
fn b4_scipy(b: &BenchSettings) -> Result<ScipyBench, String> {
    let dir = b.out.join("two-mode");
    let model = example("two-mode", &[], &mut |_| {}).map_err(|e| e.to_string())?;
    let w = format::write_model(&model, &dir, "two-mode").map_err(|e| e.to_string())?;
    let json = b.out.join("b4.json");
    let p = |x: &Path| x.display().to_string();
    let out = std::process::Command::new("python3")
        .arg(&b.scipy_script)
        .args(["bench", &p(&w.toml), "--squeal", &p(&b.exe), "--mu", "0.3"])
        .args([
            "--t-end",
            &b.b4_t_end.to_string(),
            "--repeat",
            "3",
            "--json",
            &p(&json),
        ])
        .output()
        .map_err(|e| format!("B4 skipped: cannot run python3: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "B4 skipped: the scipy script failed: {}",
            String::from_utf8_lossy(&out.stderr).lines().last().unwrap_or("")
        ));
    }
    read_json(&json, "scipy benchmark", "").map_err(|e| format!("B4 skipped: {e}"))
}

/// The benchmarks as a table of what was measured and the ratios.
pub fn table(f: &BenchFile) -> String {
    let mut t = String::from("| benchmark | measured | ratio |\n|---|---|---|\n");
    if let Some(b1) = &f.b1_gchbm {
        t += &format!(
            "| B1 GCHBM, brake, μ = {}, {} unknowns | {:.1} s, {} iterations + {} amplitude steps, {:.2} s each | |\n",
            b1.mu, b1.unknowns, b1.wall_time_s, b1.gchbm_iterations, b1.amplitude_control_steps, b1.wall_per_iteration_s
        );
        let st = &b1.stage_times;
        let staged = st.floquet_s + st.condensation_s + st.eigen_s + st.aft_s + st.linear_solve_s;
        t += &format!(
            "| B1 split | Floquet {:.2} s, condensation {:.2} s, J₂ eigenpairs {:.2} s, AFT {:.2} s, linear solves {:.2} s, rest {:.2} s | |\n",
            st.floquet_s, st.condensation_s, st.eigen_s, st.aft_s, st.linear_solve_s, b1.wall_time_s - staged
        );
    }
    if let Some(v) = &f.b1_cycle_verdict {
        t += &cycle_verdict::table(v, f.dense_lu.as_ref().map(|d| d.gflops * 1e9));
    }
    if let Some(b2) = &f.b2_sweep {
        t += &format!(
            "| B2 sweep, {} points | {:.1} s per point, {} | |\n",
            b2.points,
            b2.per_point_s,
            b2.per_warm_point_s
                .map_or("no warm point".to_string(), |w| format!(
                    "{w:.1} s per warm point"
                ))
        );
    }
    if let Some(b3) = &f.b3_time_integration {
        t += &time_step::table(b3);
    }
    if let Some(r) = f.b3_over_b1 {
        t += &format!("| B3 / B1 | time integration over GCHBM | {r:.1} |\n");
    }
    if let Some(r) = f
        .b4_scipy
        .as_ref()
        .and_then(|b| b.ratio_scipy_over_squeal.integration)
    {
        t += &format!("| B4 squeal rk vs scipy DOP853, two-mode model | | scipy / squeal = {r:.1} |\n");
    }
    if let Some(sc) = &f.b5_scaling {
        t += &scaling::table(sc);
    }
    if let Some(b6) = &f.b6_sparse_cea {
        t += &sparse_cea::table(b6);
    }
    if let Some(lu) = &f.dense_lu {
        t += &lu.table_row();
    }
    if !f.lu_threads.is_empty() {
        t += &limit::lu_threads_row(&f.lu_threads);
    }
    for n in &f.notes {
        t += &format!("note: {n}\n");
    }
    t
}
