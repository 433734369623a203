//! `squeal bench`: the benchmarks of docs/performance.md, measured in one run
//! on this machine and printed as ratios (issue #7):
//!
//! - B1: one GCHBM solve of the brake at the first study μ, from the CEA start,
//!   with the solver's own per-stage split (`stage_times`);
//! - B2: the GCHBM μ sweep of the study, total and per point;
//! - B3: the time integration of the same model at the same μ to its stationary
//!   state, and B3 / B1;
//! - B4: our Dormand–Prince integrator against scipy's `solve_ivp` (DOP853) on
//!   the same model, tolerances and interval (`tests/python/scipy_integrate.py`);
//! - B5: scaling on generated pad chains (9–144 contacts, p = 1–3, Nh = 3–7),
//!   each solve in its own process for its peak memory, with the fitted
//!   cost-growth exponents;
//! - the compute limit: the machine's dense-LU rate, measured here, and the
//!   time one factorization of B1's Jacobian would take at that rate.
//!
//! Each part runs as the corresponding `squeal` command (the numbers are those
//! the commands write); results go to DIR/bench.json.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use serde::Serialize;
use serde_json::Value;

use super::output::write_json;
use super::run_cmd::{p, read_json, s};
use super::{dispatch, CmdResult, Failure};

#[derive(Args)]
pub struct BenchArgs {
    /// Output folder (bench.json and every command's results).
    #[arg(long, value_name = "DIR", default_value = "bench")]
    out: PathBuf,
    /// Friction coefficient of B1 and B3 (the first study case).
    #[arg(long, default_value_t = 0.25)]
    mu: f64,
    /// The μ grid of B2.
    #[arg(long, default_value = "0.23:0.33:0.02")]
    sweep_mu: String,
    /// Simulated time of B4 [s] on the two-mode model.
    #[arg(long, default_value_t = 2.0)]
    b4_t_end: f64,
    /// Skip B3 (the brake time integration takes minutes).
    #[arg(long)]
    no_time_integration: bool,
    /// Contact counts of B5's generated pad chains.
    #[arg(long, value_delimiter = ',', default_value = "9,36,144")]
    b5_contacts: Vec<usize>,
    /// Skip B5 (the scaling runs take about 15 minutes).
    #[arg(long)]
    no_b5: bool,
    /// B5 leaves out problems with more unknowns than this (the dense
    /// least-squares step grows as the cube).
    #[arg(long, default_value_t = 4000)]
    b5_max_unknowns: usize,
    /// Wall-time limit of one B5 solve [s].
    #[arg(long, default_value_t = 300.0)]
    b5_timeout: f64,
}

/// B5's (p, Nh) pairs, each solved at every contact count.
const B5_CASES: [(usize, usize); 5] = [(1, 3), (1, 5), (1, 7), (2, 3), (3, 3)];

/// One B5 solve.
#[derive(Serialize, Clone)]
struct ScalePoint {
    contacts: usize,
    p: usize,
    nh: usize,
    unknowns: usize,
    /// "solved", "not converged", "timeout", "left out (… unknowns)" or the failure.
    outcome: String,
    wall_time_s: Option<f64>,
    peak_memory_mib: Option<f64>,
    iterations: Option<u64>,
    stage_times: Value,
}

/// Least-squares slope of ln y against ln x (the cost-growth exponent), with
/// at least two distinct x.
fn growth_exponent(points: &[(f64, f64)]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0)
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    let n = pts.len() as f64;
    if pts.len() < 2 {
        return None;
    }
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// B5: `squeal solve` on generated pad chains, each in its own process so
/// that its peak memory is its own, with a wall-time limit.
fn scaling(a: &BenchArgs, exe: &Path) -> Result<Value, Failure> {
    let dir = a.out.join("b5");
    let mut points = Vec::new();
    for &nc in &a.b5_contacts {
        for &(modes, nh) in &B5_CASES {
            let harmonics = squeal::harmonics::harmonic_set(modes, nh).len() - 1;
            let unknowns = nc * (2 * harmonics + 1) + modes;
            let mut pt = ScalePoint {
                contacts: nc,
                p: modes,
                nh,
                unknowns,
                outcome: String::new(),
                wall_time_s: None,
                peak_memory_mib: None,
                iterations: None,
                stage_times: Value::Null,
            };
            if unknowns > a.b5_max_unknowns {
                pt.outcome = format!("left out ({unknowns} unknowns > --b5-max-unknowns)");
                points.push(pt);
                continue;
            }
            let Some(model) = squeal::stability::generated::pad_chain(nc, modes, 7 + nc as u64) else {
                pt.outcome = "no generated model with exactly p unstable modes".into();
                points.push(pt);
                continue;
            };
            let written = squeal::model::format::write_model(&model, &dir, &format!("chain{nc}_p{modes}"))
                .map_err(|e| {
                    Failure::io(anyhow::anyhow!(
                        "cannot write the B5 model into {}: {e}",
                        dir.display()
                    ))
                })?;
            let json = dir.join(format!("chain{nc}_p{modes}_nh{nh}.json"));
            let _ = std::fs::remove_file(&json);
            println!("B5: {nc} contacts, p = {modes}, Nh = {nh}: {unknowns} unknowns");
            let mut child = std::process::Command::new(exe)
                .args([
                    "solve",
                    &p(&written.toml),
                    "--modes",
                    &modes.to_string(),
                    "--nh",
                    &nh.to_string(),
                ])
                .args(["--condense", "gaps", "--json", &p(&json), "-q"])
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::null())
                .spawn()
                .map_err(|e| Failure::io(anyhow::anyhow!("cannot start {}: {e}", exe.display())))?;
            let t0 = Instant::now();
            let status = loop {
                if let Some(st) = child.try_wait().map_err(Failure::io)? {
                    break Some(st);
                }
                if t0.elapsed().as_secs_f64() > a.b5_timeout {
                    let _ = child.kill();
                    let _ = child.wait();
                    break None;
                }
                std::thread::sleep(std::time::Duration::from_millis(100));
            };
            let v = read_json(&json).unwrap_or(Value::Null);
            pt.outcome = match status {
                None => format!("timeout ({} s)", a.b5_timeout),
                Some(st) if st.success() => "solved".into(),
                Some(st) if st.code() == Some(super::EXIT_NOT_CONVERGED as i32) => "not converged".into(),
                Some(st) => format!("failed ({st})"),
            };
            pt.wall_time_s = v["wall_time_s"].as_f64();
            pt.peak_memory_mib = v["peak_memory_mib"].as_f64();
            pt.iterations = v["iterations"].as_u64();
            pt.stage_times = v["stage_times"].clone();
            points.push(pt);
        }
    }
    // Cost-growth exponents: per (p, Nh) in the contact count, per contact
    // count in Nh (p = 1), and over all solved points in the unknowns.
    let solved: Vec<&ScalePoint> = points.iter().filter(|q| q.outcome == "solved").collect();
    let mut in_contacts = Vec::new();
    for &(modes, nh) in &B5_CASES {
        let pts: Vec<(f64, f64)> = solved
            .iter()
            .filter(|s| s.p == modes && s.nh == nh)
            .filter_map(|s| Some((s.contacts as f64, s.wall_time_s?)))
            .collect();
        let mem: Vec<(f64, f64)> = solved
            .iter()
            .filter(|s| s.p == modes && s.nh == nh)
            .filter_map(|s| Some((s.contacts as f64, s.peak_memory_mib?)))
            .collect();
        in_contacts.push(serde_json::json!({
            "p": modes, "nh": nh, "time_exponent": growth_exponent(&pts), "memory_exponent": growth_exponent(&mem),
        }));
    }
    let mut in_nh = Vec::new();
    for &nc in &a.b5_contacts {
        let pts: Vec<(f64, f64)> = solved
            .iter()
            .filter(|s| s.contacts == nc && s.p == 1)
            .filter_map(|s| Some((s.nh as f64, s.wall_time_s?)))
            .collect();
        in_nh.push(serde_json::json!({"contacts": nc, "p": 1, "time_exponent": growth_exponent(&pts)}));
    }
    let all: Vec<(f64, f64)> = solved
        .iter()
        .filter_map(|s| Some((s.unknowns as f64, s.wall_time_s?)))
        .collect();
    Ok(serde_json::json!({
        "points": points,
        "exponent_in_contacts": in_contacts,
        "exponent_in_nh": in_nh,
        "exponent_in_unknowns": growth_exponent(&all),
    }))
}

#[derive(Serialize, Default)]
struct Bench {
    squeal_version: &'static str,
    b1_gchbm: Value,
    b2_sweep: Value,
    b3_time_integration: Value,
    b3_over_b1: Option<f64>,
    b4_scipy: Value,
    b5_scaling: Value,
    dense_lu: Value,
    notes: Vec<String>,
}

/// Seconds and flop rate of one dense LU with partial pivoting of size `n`
/// (best of `repeat`), counted as 2n³/3 flops.
fn lu_rate(n: usize, repeat: usize) -> (f64, f64) {
    let mut rng = squeal::test_problems::SplitMix(0x5eed);
    let a = faer::Mat::<f64>::from_fn(n, n, |i, j| {
        rng.next_unit() - 0.5 + if i == j { n as f64 } else { 0.0 }
    });
    let mut best = f64::INFINITY;
    for _ in 0..repeat {
        let t0 = Instant::now();
        let lu = a.partial_piv_lu();
        std::hint::black_box(&lu);
        best = best.min(t0.elapsed().as_secs_f64());
    }
    (best, 2.0 * (n as f64).powi(3) / 3.0 / best)
}

fn step(name: &str, args: Vec<String>) -> Result<f64, Failure> {
    println!("{name}: squeal {}", args.join(" "));
    let t0 = Instant::now();
    dispatch(args).map_err(|f| Failure {
        code: f.code,
        error: f.error.context(format!("benchmark {name}")),
    })?;
    Ok(t0.elapsed().as_secs_f64())
}

pub fn run(a: BenchArgs) -> CmdResult {
    std::fs::create_dir_all(&a.out)
        .map_err(|e| Failure::io(anyhow::anyhow!("cannot create {}: {e}", a.out.display())))?;
    let mut b = Bench {
        squeal_version: env!("CARGO_PKG_VERSION"),
        ..Bench::default()
    };
    let model_dir = a.out.join("model");
    step(
        "model",
        vec![
            s("model"),
            s("build"),
            s("--out"),
            p(&model_dir),
            s("--quiet"),
            s("--no-vtk"),
        ],
    )?;
    let model = p(&model_dir.join("brake.toml"));

    // B1.
    let b1 = a.out.join("b1.json");
    let process = step(
        "B1",
        vec![
            s("solve"),
            model.clone(),
            s("--mu"),
            s(a.mu),
            s("--condense"),
            s("gaps"),
            s("--json"),
            p(&b1),
            s("-q"),
        ],
    )?;
    let v = read_json(&b1).unwrap_or(Value::Null);
    let wall = v["wall_time_s"].as_f64().unwrap_or(f64::NAN);
    let iters = v["iterations"].as_u64().unwrap_or(0);
    let unknowns = v["unknowns"].as_u64().unwrap_or(0) as usize;
    let amp_steps = v["amplitude_control"]["steps"].as_array().map_or(0, |s| s.len());
    b.b1_gchbm = serde_json::json!({
        "mu": a.mu, "p": v["p"], "nh": v["nh"], "unknowns": unknowns, "frequencies_hz": v["frequencies_hz"],
        "converged": v["converged"], "wall_time_s": wall, "process_wall_s": process,
        "gchbm_iterations": iters, "amplitude_control_steps": amp_steps,
        "wall_per_iteration_s": wall / (iters + amp_steps as u64).max(1) as f64,
        "selection": v["selection"], "stage_times": v["stage_times"],
    });

    // B2.
    let b2 = a.out.join("b2");
    let _ = std::fs::remove_dir_all(&b2);
    let process = step(
        "B2",
        vec![
            s("sweep"),
            model.clone(),
            s("--mu"),
            a.sweep_mu.clone(),
            s("--condense"),
            s("gaps"),
            s("--out"),
            p(&b2),
            s("-q"),
        ],
    )?;
    let sw = read_json(&b2.join("sweep.json")).unwrap_or(Value::Null);
    let pts = sw["points"].as_array().cloned().unwrap_or_default();
    let times: Vec<f64> = pts.iter().filter_map(|p| p["wall_time_s"].as_f64()).collect();
    let warm: Vec<f64> = pts
        .iter()
        .filter(|p| p["warm"].as_bool() == Some(true))
        .filter_map(|p| p["wall_time_s"].as_f64())
        .collect();
    b.b2_sweep = serde_json::json!({
        "grid": a.sweep_mu, "points": pts.len(), "solved": sw["solved"], "warm_starts": sw["warm_starts"],
        "wall_time_s": sw["wall_time_s"], "process_wall_s": process,
        "per_point_s": times.iter().sum::<f64>() / times.len().max(1) as f64,
        "per_warm_point_s": (!warm.is_empty()).then(|| warm.iter().sum::<f64>() / warm.len() as f64),
    });

    // B3.
    if !a.no_time_integration {
        let f = v["frequencies_hz"][0].as_f64().unwrap_or(1000.0);
        let b3 = a.out.join("b3.json");
        step(
            "B3",
            vec![
                s("integrate"),
                model.clone(),
                s("--mu"),
                s(a.mu),
                s("--method"),
                s("implicit"),
                s("--dt"),
                format!("{:.6e}", 1.0 / (48.0 * 1.02 * f)),
                s("--t-end"),
                s(4.0),
                s("--json"),
                p(&b3),
                s("-q"),
            ],
        )
        .or_else(|f| {
            if f.code == super::EXIT_NOT_CONVERGED {
                Ok(0.0)
            } else {
                Err(f)
            }
        })?;
        let t = read_json(&b3).unwrap_or(Value::Null);
        let tw = t["wall_time_s"].as_f64().unwrap_or(f64::NAN);
        b.b3_time_integration = serde_json::json!({
            "method": "implicit generalized-α, 48 steps per period", "stationary": t["stationary"],
            "t_end": t["t_end"], "steps": t["steps"], "wall_time_s": tw, "frequencies_hz": t["frequencies_hz"],
        });
        b.b3_over_b1 = Some(tw / wall);
    }

    // B4: needs the source tree's script and python3 with scipy.
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/scipy_integrate.py");
    let exe = std::env::current_exe().map_err(Failure::io)?;
    let tm_dir = a.out.join("two-mode");
    step(
        "B4 model",
        vec![s("model"), s("example"), s("two-mode"), s("--out"), p(&tm_dir)],
    )?;
    let b4 = a.out.join("b4.json");
    println!("B4: python3 {} bench …", script.display());
    let out = std::process::Command::new("python3")
        .arg(&script)
        .args([
            "bench",
            &p(&tm_dir.join("two-mode.toml")),
            "--squeal",
            &p(&exe),
            "--mu",
            "0.3",
            "--t-end",
            &a.b4_t_end.to_string(),
            "--repeat",
            "3",
            "--json",
            &p(&b4),
        ])
        .output();
    match out {
        Ok(o) if o.status.success() => {
            print!("{}", String::from_utf8_lossy(&o.stdout));
            b.b4_scipy = read_json(&b4).unwrap_or(Value::Null);
        }
        Ok(o) => b.notes.push(format!(
            "B4 skipped: the scipy script failed: {}",
            String::from_utf8_lossy(&o.stderr).lines().last().unwrap_or("")
        )),
        Err(e) => b.notes.push(format!("B4 skipped: cannot run python3: {e}")),
    }

    if !a.no_b5 && !a.b5_contacts.is_empty() {
        b.b5_scaling = scaling(&a, &exe)?;
    }

    // The compute limit.
    let n_lu = 1000;
    let (t_lu, rate) = lu_rate(n_lu, 5);
    let per_factor = 2.0 * (unknowns as f64).powi(3) / 3.0 / rate;
    b.dense_lu = serde_json::json!({
        "n": n_lu, "seconds": t_lu, "gflops": rate / 1e9,
        "b1_unknowns": unknowns, "b1_one_factorization_s": per_factor,
        "b1_wall_per_iteration_over_one_factorization": b.b1_gchbm["wall_per_iteration_s"].as_f64().unwrap_or(f64::NAN) / per_factor,
    });

    write_json(&a.out.join("bench.json"), &b)?;
    println!("\n| benchmark | measured | ratio |");
    println!("|---|---|---|");
    println!(
        "| B1 GCHBM, brake, μ = {}, {} unknowns | {:.1} s, {} iterations + {} amplitude steps, {:.2} s each | |",
        a.mu, unknowns, wall, iters, amp_steps, b.b1_gchbm["wall_per_iteration_s"].as_f64().unwrap_or(f64::NAN)
    );
    println!(
        "| B2 sweep {} | {} points, {:.1} s per point, {} | |",
        a.sweep_mu,
        pts.len(),
        b.b2_sweep["per_point_s"].as_f64().unwrap_or(f64::NAN),
        b.b2_sweep["per_warm_point_s"]
            .as_f64()
            .map_or("no warm point".to_string(), |t| format!(
                "{t:.1} s per warm point"
            ))
    );
    let st = &b.b1_gchbm["stage_times"];
    let sec = |k: &str| st[k].as_f64().unwrap_or(f64::NAN);
    println!(
        "| B1 split | Hill (Floquet) {:.2} s, condensation {:.2} s, J₂ eigenpairs {:.2} s, AFT {:.2} s, linear solves {:.2} s, rest {:.2} s | |",
        sec("floquet_s"),
        sec("condensation_s"),
        sec("eigen_s"),
        sec("aft_s"),
        sec("linear_solve_s"),
        wall - ["floquet_s", "condensation_s", "eigen_s", "aft_s", "linear_solve_s"].iter().map(|k| sec(k)).sum::<f64>()
    );
    if let Some(r) = b.b3_over_b1 {
        println!(
            "| B3 time integration to stationarity | {:.1} s | B3 / B1 = {r:.1} |",
            b.b3_time_integration["wall_time_s"].as_f64().unwrap_or(f64::NAN)
        );
    }
    if let Some(r) = b.b4_scipy["ratio_scipy_over_squeal"]["integration"].as_f64() {
        println!("| B4 squeal rk vs scipy DOP853, two-mode model | | scipy / squeal = {r:.1} |");
    }
    if let Some(pts) = b.b5_scaling["points"].as_array() {
        for q in pts {
            println!(
                "| B5 {} contacts, p = {}, Nh = {}, {} unknowns | {} {} {} | |",
                q["contacts"],
                q["p"],
                q["nh"],
                q["unknowns"],
                q["outcome"].as_str().unwrap_or(""),
                q["wall_time_s"]
                    .as_f64()
                    .map_or(String::new(), |t| format!("{t:.2} s")),
                q["peak_memory_mib"]
                    .as_f64()
                    .map_or(String::new(), |m| format!("{m:.0} MiB")),
            );
        }
        println!(
            "| B5 cost growth | time ∝ unknowns^{} | |",
            b.b5_scaling["exponent_in_unknowns"]
                .as_f64()
                .map_or("?".into(), |e| format!("{e:.2}"))
        );
    }
    println!(
        "| dense LU n = {n_lu} | {:.1} GFLOP/s | B1: {:.3} s per iteration = {:.0} × one {unknowns}² factorization ({:.2e} s) |",
        rate / 1e9,
        b.b1_gchbm["wall_per_iteration_s"].as_f64().unwrap_or(f64::NAN),
        b.dense_lu["b1_wall_per_iteration_over_one_factorization"].as_f64().unwrap_or(f64::NAN),
        per_factor
    );
    for n in &b.notes {
        println!("note: {n}");
    }
    println!("wrote {}", a.out.join("bench.json").display());
    Ok(())
}
