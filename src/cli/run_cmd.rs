//! `squeal run`: the paper's §5 study of one case, end to end, as a sequence
//! of the other commands' steps (model → CEA sweep → GCHBM μ sweep → the
//! three study cases by GCHBM and by time integration, their comparison → the
//! harmonic-number study → `report.html`).
//!
//! Each step writes into its own folder and, once it has finished, a record
//! `steps/NAME.json` (atomically); `--resume` skips the steps that have one,
//! and the μ sweep resumes inside itself. The time integrations run on three
//! threads of their own beside the GCHBM steps.

use std::path::{Path, PathBuf};
use std::sync::{mpsc, Arc, Mutex};
use std::time::Instant;

use clap::Args;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use squeal::model::format;
use squeal::study::{choose_cases, CaseChoice, SweepPoint};

use super::output::write_json;
use super::run_report::{write_report, ReportInput};
use super::{dispatch, CmdResult, Failure, EXIT_NOT_CONVERGED};

/// Threads that run the time integrations: one per case, so that all three
/// run side by side once their μ are known (on two cores the GCHBM steps
/// finish first and leave both cores to them; with two threads the third
/// integration started only when the first had finished).
const TIME_THREADS: usize = 3;

#[derive(Args)]
pub struct RunArgs {
    /// Brake case file (TOML, see `squeal model case`); default: the built-in paper case.
    #[arg(value_name = "CASE", conflicts_with_all = ["model", "example"])]
    case: Option<PathBuf>,
    /// Study a reduced model file instead of building the FE brake.
    #[arg(long, value_name = "MODEL", conflicts_with = "example")]
    model: Option<PathBuf>,
    /// Study a built-in lumped model instead (hoffmann, two-mode).
    #[arg(long, value_name = "NAME")]
    example: Option<String>,
    /// Output folder (report.html, every step's results).
    #[arg(long, value_name = "DIR", default_value = "results")]
    out: PathBuf,
    /// Continue an interrupted study in DIR: finished steps are skipped.
    #[arg(long)]
    resume: bool,
    /// μ grid of the complex eigenvalue analysis.
    #[arg(long, default_value = "0:1:0.01", value_name = "A:B:STEP")]
    cea_mu: String,
    /// μ grid of the GCHBM sweep (default: six points 0.02 apart from the first Hopf point).
    #[arg(long, value_name = "A:B:STEP")]
    sweep_mu: Option<String>,
    /// The three study μ (default: chosen like the paper's Table 3, see docs/study.md).
    #[arg(long, value_delimiter = ',', value_name = "MU")]
    cases: Vec<f64>,
    /// Harmonic order of the study cases and the sweep. At case 1 on the
    /// brake the paper's Nh = 3 leaves the contact peaks 5.4 % off the time
    /// integration (their non-smooth peaks need higher harmonics), Nh = 5
    /// 3.2 % (docs/study.md).
    #[arg(long, default_value_t = 5)]
    nh: usize,
    /// Harmonic orders of the harmonic-number study at case 1.
    #[arg(long, value_delimiter = ',', default_value = "2,3,5")]
    nh_study: Vec<usize>,
    /// Condensation of the GCHBM steps (none, nonlinear, gaps).
    #[arg(long, default_value = "gaps")]
    condense: String,
    /// Time steps per period of the highest unstable mode (implicit generalized-α).
    /// On the brake's case-2 torus the contact peaks were 5.7 % off GCHBM's
    /// with 72 steps, 2.7 % with 96 and 4.0 % with 128 (docs/study.md).
    #[arg(long, default_value_t = 96)]
    steps_per_period: usize,
    /// Simulated time of each integration from the equilibrium, in periods of
    /// the lowest unstable mode, always to the end: on the brake the single
    /// cycle holds its envelope to 1 % for over a second before the torus
    /// grows out of it (at μ = 0.28 the cycle from 0.35 to 1.7 s, the torus
    /// settled by 2.2 s), which the stationarity stop of `squeal integrate`
    /// took for the steady state.
    #[arg(long, default_value_t = 3000.0)]
    periods: f64,
    #[arg(long, short)]
    quiet: bool,
}

/// The record of one finished step (DIR/steps/NAME.json).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(super) struct StepRecord {
    pub(super) name: String,
    /// The command line of the step (`squeal` and these arguments).
    pub(super) args: Vec<String>,
    /// "done" or "failed" (a solver that did not converge; the study goes on).
    pub(super) status: String,
    pub(super) message: Option<String>,
    pub(super) wall_time_s: f64,
    /// "main" (GCHBM and the rest) or "time" (the time-integration thread).
    pub(super) thread: String,
    /// Taken from an earlier run by --resume.
    #[serde(default)]
    pub(super) resumed: bool,
}

#[derive(Clone)]
struct Steps {
    out: PathBuf,
    resume: bool,
    quiet: bool,
}

impl Steps {
    fn record_path(&self, name: &str) -> PathBuf {
        self.out.join("steps").join(format!("{name}.json"))
    }

    /// Runs `args` as a `squeal` command unless --resume finds its record.
    /// A non-converged solver is recorded as a failed step; any other failure
    /// stops the study.
    fn run(&self, name: &str, args: Vec<String>, thread: &str) -> Result<StepRecord, Failure> {
        let path = self.record_path(name);
        if self.resume {
            if let Some(mut r) = std::fs::read_to_string(&path)
                .ok()
                .and_then(|t| serde_json::from_str::<StepRecord>(&t).ok())
                .filter(|r| r.args == args)
            {
                r.resumed = true;
                if !self.quiet {
                    println!("  {name}: finished earlier ({}), skipped", r.status);
                }
                return Ok(r);
            }
        }
        if !self.quiet {
            println!("  {name}: squeal {}", args.join(" "));
        }
        let t0 = Instant::now();
        let result = dispatch(args.clone());
        let wall = t0.elapsed().as_secs_f64();
        let (status, message) = match result {
            Ok(()) => ("done", None),
            Err(f) if f.code == EXIT_NOT_CONVERGED => ("failed", Some(format!("{:#}", f.error))),
            Err(f) => {
                return Err(Failure {
                    code: f.code,
                    error: f
                        .error
                        .context(format!("study step `{name}` (squeal {})", args.join(" "))),
                })
            }
        };
        let r = StepRecord {
            name: name.to_string(),
            args,
            status: status.to_string(),
            message,
            wall_time_s: wall,
            thread: thread.to_string(),
            resumed: false,
        };
        write_json(&path, &r)?;
        if !self.quiet {
            match &r.message {
                None => println!("  {name}: done in {wall:.1} s"),
                Some(m) => println!("  {name}: FAILED after {wall:.1} s: {m}"),
            }
        }
        Ok(r)
    }
}

pub(super) fn s(x: impl ToString) -> String {
    x.to_string()
}

pub(super) fn p(path: &Path) -> String {
    path.display().to_string()
}

pub(super) fn read_json(path: &Path) -> Option<Value> {
    serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()
}

pub(super) fn f64s(v: &Value) -> Vec<f64> {
    v.as_array()
        .map(|a| a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect())
        .unwrap_or_default()
}

/// The CEA results the study needs.
pub(super) struct Cea {
    pub(super) mu: Vec<f64>,
    /// Per tracked mode: frequency [Hz], real part [1/s] and propensity [%] per μ.
    pub(super) modes: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)>,
    /// (μ, frequency, mode index, onset?) per Hopf point.
    pub(super) hopf: Vec<(f64, f64, usize, bool)>,
}

impl Cea {
    fn read(path: &Path) -> Result<Self, Failure> {
        let v = read_json(path)
            .ok_or_else(|| Failure::io(anyhow::anyhow!("{}: cannot read the CEA result", path.display())))?;
        let modes = v["modes"]
            .as_array()
            .map(|a| {
                a.iter()
                    .map(|m| {
                        (
                            f64s(&m["frequency_hz"]),
                            f64s(&m["real_part"]),
                            f64s(&m["propensity"]),
                        )
                    })
                    .collect()
            })
            .unwrap_or_default();
        let hopf = v["hopf"]
            .as_array()
            .map(|a| {
                a.iter()
                    .map(|h| {
                        (
                            h["mu"].as_f64().unwrap_or(f64::NAN),
                            h["frequency_hz"].as_f64().unwrap_or(f64::NAN),
                            h["mode"].as_u64().unwrap_or(0) as usize,
                            h["kind"].as_str() == Some("onset"),
                        )
                    })
                    .collect()
            })
            .unwrap_or_default();
        Ok(Cea {
            mu: f64s(&v["mu"]),
            modes,
            hopf,
        })
    }

    pub(super) fn onsets(&self) -> Vec<(f64, f64, usize)> {
        let mut o: Vec<(f64, f64, usize)> = self
            .hopf
            .iter()
            .filter(|h| h.3)
            .map(|h| (h.0, h.1, h.2))
            .collect();
        o.sort_by(|a, b| a.0.total_cmp(&b.0));
        o
    }

    /// Frequencies [Hz] of the modes unstable at the grid point nearest `mu`.
    fn unstable_at(&self, mu: f64) -> Vec<f64> {
        let i = (0..self.mu.len())
            .min_by(|&a, &b| (self.mu[a] - mu).abs().total_cmp(&(self.mu[b] - mu).abs()))
            .unwrap_or(0);
        self.modes
            .iter()
            .filter(|m| m.1.get(i).is_some_and(|re| *re > 0.0))
            .filter_map(|m| m.0.get(i).copied())
            .collect()
    }
}

/// Periods of the lowest unstable mode integrated from a case's own GCHBM
/// solution (1.17 s on the brake), always to the end: with the paper's
/// β = 6.1 the brake's torus at μ = 0.33 grew a third line within 0.7 s and
/// its envelope jumped at 0.6 s (96 steps per period); a slower departure is
/// not resolved.
pub(super) const FROM_SOLUTION_PERIODS: f64 = 1000.0;

/// Where the integration from case k's GCHBM solution is written.
pub(super) fn from_solution_dir(out: &Path, k: usize) -> PathBuf {
    out.join(format!("case{}", k + 1)).join("time_from_gchbm")
}

/// The arguments of a time integration at μ: from the perturbed equilibrium
/// over `--periods`, or from a GCHBM solution over
/// [`FROM_SOLUTION_PERIODS`], both to the end (no stationarity stop).
fn integrate_args(
    model: &str,
    mu: f64,
    cea: &Cea,
    a: &RunArgs,
    dir: &Path,
    from: Option<&Path>,
) -> Vec<String> {
    let f = cea.unstable_at(mu);
    let fmax = f.iter().copied().fold(0.0, f64::max);
    let fmin = f.iter().copied().fold(f64::INFINITY, f64::min);
    let mut args = vec![
        s("integrate"),
        s(model),
        s("--mu"),
        s(mu),
        s("--method"),
        s("implicit"),
    ];
    if fmax > 0.0 {
        args.extend([
            s("--dt"),
            format!("{:.6e}", 1.0 / (fmax * a.steps_per_period as f64)),
            s("--t-end"),
            format!(
                "{:.6e}",
                if from.is_some() {
                    FROM_SOLUTION_PERIODS
                } else {
                    a.periods
                } / fmin
            ),
        ]);
    }
    if let Some(sol) = from {
        args.extend([s("--from"), p(sol)]);
    }
    args.push(s("--fixed-end"));
    args.extend([s("--out"), p(dir), s("-q")]);
    args
}

fn solve_args(model: &str, mu: f64, nh: usize, a: &RunArgs, dir: &Path, warm: Option<&Path>) -> Vec<String> {
    let mut v = vec![
        s("solve"),
        s(model),
        s("--mu"),
        s(mu),
        s("--nh"),
        s(nh),
        s("--condense"),
        a.condense.clone(),
        s("--out"),
        p(dir),
        s("-q"),
        s("--no-torus-hill"),
    ];
    if let Some(w) = warm {
        v.extend([s("--warm"), p(w)]);
    }
    v
}

/// The point file of the solved sweep point at `mu`.
fn sweep_point(sweep: &Value, dir: &Path, mu: f64) -> Option<PathBuf> {
    sweep["points"].as_array()?.iter().find_map(|pt| {
        let same = (pt["mu"].as_f64()? - mu).abs() < 1e-12;
        (same && pt["status"].as_str() == Some("solved")).then(|| {
            dir.join("points")
                .join(format!("{:03}.json", pt["index"].as_u64().unwrap_or(0)))
        })
    })
}

/// Where the time integration at `mu` is written.
pub(super) fn time_dir(out: &Path, mu: f64) -> PathBuf {
    out.join("time").join(format!("mu{mu}"))
}

/// The default sweep grid: six points 0.02 apart from the first onset
/// (rounded up to 0.01). The paper swept to μ = 0.6; on our brake (with the
/// paper's β = 6.1, seventh session) the torus did not converge beyond
/// μ ≈ 0.39 (docs/study.md), and each such failure costs minutes, so the
/// default stops well before.
fn default_sweep(cea: &Cea) -> Option<String> {
    let first = cea.onsets().first()?.0;
    let start = (first / 0.01).floor() * 0.01 + 0.01;
    Some(format!("{start:.2}:{:.2}:0.02", start + 0.1))
}

pub fn run(a: RunArgs) -> CmdResult {
    let t_start = Instant::now();
    for (name, v) in [
        ("steps-per-period", a.steps_per_period as f64),
        ("periods", a.periods),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(Failure::bad_input(anyhow::anyhow!(
                "--{name} {v}: give a positive number"
            )));
        }
    }
    if a.nh == 0 || a.nh_study.contains(&0) {
        return Err(Failure::bad_input(anyhow::anyhow!(
            "--nh / --nh-study: the harmonic order must be at least 1"
        )));
    }
    if !a.cases.is_empty() && (a.cases.len() != 3 || a.cases.iter().any(|m| !(m.is_finite() && *m >= 0.0))) {
        return Err(Failure::bad_input(anyhow::anyhow!(
            "--cases {:?}: give three friction coefficients ≥ 0, e.g. --cases 0.25,0.3,0.4",
            a.cases
        )));
    }
    if !["none", "nonlinear", "gaps"].contains(&a.condense.as_str()) {
        return Err(Failure::bad_input(anyhow::anyhow!(
            "--condense {}: give none, nonlinear or gaps",
            a.condense
        )));
    }
    let steps_dir = a.out.join("steps");
    if steps_dir.exists() && !a.resume {
        return Err(Failure::bad_input(anyhow::anyhow!(
            "{} already holds a study\n  fix: give --resume to continue it, or another --out",
            a.out.display()
        )));
    }
    std::fs::create_dir_all(&steps_dir)
        .map_err(|e| Failure::io(anyhow::anyhow!("cannot create {}: {e}", steps_dir.display())))?;
    let st = Steps {
        out: a.out.clone(),
        resume: a.resume,
        quiet: a.quiet,
    };
    let out = &a.out;
    let mut records: Vec<StepRecord> = Vec::new();
    let say = |m: &str| {
        if !a.quiet {
            println!("{m}");
        }
    };

    // 1. The model.
    say("[1/7] model");
    let model_dir = out.join("model");
    let (model_path, args) = match (&a.model, &a.example, &a.case) {
        (Some(m), _, _) => (m.clone(), None),
        (None, Some(e), _) => (
            model_dir.join(format!("{e}.toml")),
            Some(vec![
                s("model"),
                s("example"),
                e.clone(),
                s("--out"),
                p(&model_dir),
            ]),
        ),
        (None, None, c) => {
            let mut v = vec![s("model"), s("build")];
            if let Some(c) = c {
                v.push(p(c));
            }
            v.extend([s("--out"), p(&model_dir), s("--quiet")]);
            (model_dir.join("brake.toml"), Some(v))
        }
    };
    if let Some(args) = args {
        records.push(st.run("model", args, "main")?);
    }
    let model = format::read_model(&model_path).map_err(Failure::bad_input)?;
    let mp = p(&model_path);
    let contact_dofs: Vec<usize> = {
        let mut d: Vec<usize> = model
            .contacts
            .iter()
            .flat_map(|c| [Some(c.pad_normal), c.disc_normal])
            .flatten()
            .collect();
        d.sort_unstable();
        d.dedup();
        d
    };

    // 2. The CEA sweep (Fig. 2).
    say("[2/7] complex eigenvalue analysis");
    let cea_dir = out.join("cea");
    records.push(st.run(
        "cea",
        vec![
            s("stability"),
            mp.clone(),
            s("--mu"),
            a.cea_mu.clone(),
            s("--out"),
            p(&cea_dir),
            s("-q"),
        ],
        "main",
    )?);
    let cea = Cea::read(&cea_dir.join("stability.json"))?;
    let onsets = cea.onsets();
    if onsets.is_empty() {
        return Err(Failure::not_converged(anyhow::anyhow!(
            "no mode turns unstable on the μ grid {}: nothing squeals, there is no steady state to study",
            a.cea_mu
        )));
    }

    // From here the time integrations (three threads) and the GCHBM steps
    // share the cores: every dense kernel runs sequentially (a 158-dof LU or
    // product split over two threads made one brake integration 32 % slower:
    // 0.3 s of brake time in 6.19 s instead of 4.68 s).
    faer::set_global_parallelism(faer::Par::Seq);
    // The time-integration threads: jobs (step name, arguments) in, records out.
    let (job_tx, job_rx) = mpsc::channel::<(String, Vec<String>)>();
    let job_rx = Arc::new(Mutex::new(job_rx));
    let (done_tx, done_rx) = mpsc::channel::<Result<StepRecord, Failure>>();
    let workers: Vec<_> = (0..TIME_THREADS)
        .map(|_| {
            let (rx, tx) = (Arc::clone(&job_rx), done_tx.clone());
            let st_time = st.clone();
            std::thread::spawn(move || loop {
                let job = rx.lock().map(|r| r.recv());
                let Ok(Ok((name, args))) = job else { break };
                let r = st_time.run(&name, args, "time");
                let stop = r.is_err();
                let _ = tx.send(r);
                if stop {
                    break;
                }
            })
        })
        .collect();
    drop(done_tx);
    let case_dir = |k: usize| out.join(format!("case{}", k + 1));
    // Time integrations by μ: the given cases at once, else once the sweep
    // has chosen them (case 1 needs the sweep's number of modes at each point,
    // so no integration is started on a guess).
    let grid = a
        .sweep_mu
        .clone()
        .or_else(|| default_sweep(&cea))
        .unwrap_or_default();
    let mut sent: Vec<f64> = Vec::new();
    let send = |mu: f64, sent: &mut Vec<f64>| {
        if !sent.contains(&mu) {
            let _ = job_tx.send((
                format!("time_mu{mu}"),
                integrate_args(&mp, mu, &cea, &a, &time_dir(out, mu), None),
            ));
            sent.push(mu);
        }
    };
    if a.cases.len() == 3 {
        for &mu in &a.cases {
            send(mu, &mut sent);
        }
    }

    // 3. The GCHBM μ sweep (Figs. 17–19).
    say("[3/7] GCHBM sweep over μ");
    let sweep_dir = out.join("sweep");
    records.push(st.run(
        "sweep",
        vec![
            s("sweep"),
            mp.clone(),
            s("--mu"),
            grid.clone(),
            s("--nh"),
            s(a.nh),
            s("--condense"),
            a.condense.clone(),
            s("--out"),
            p(&sweep_dir),
            s("--resume"),
            s("-q"),
            s("--no-torus-hill"),
        ],
        "main",
    )?);
    let sweep = read_json(&sweep_dir.join("sweep.json")).unwrap_or(Value::Null);
    let points: Vec<SweepPoint> = sweep["points"]
        .as_array()
        .map(|v| {
            v.iter()
                .map(|pt| SweepPoint {
                    mu: pt["mu"].as_f64().unwrap_or(f64::NAN),
                    p: pt["p"].as_u64().unwrap_or(0) as usize,
                    solved: pt["status"].as_str() == Some("solved"),
                })
                .collect()
        })
        .unwrap_or_default();

    // 4. The three cases.
    say("[4/7] study cases");
    let auto = choose_cases(&onsets.iter().map(|o| o.0).collect::<Vec<_>>(), &points);
    let choice = if a.cases.len() == 3 {
        CaseChoice {
            mu: [a.cases[0], a.cases[1], a.cases[2]],
            reasons: std::array::from_fn(|_| "given with --cases".to_string()),
            transitions: auto.map(|c| c.transitions).unwrap_or_default(),
        }
    } else {
        auto.ok_or_else(|| {
            Failure::not_converged(anyhow::anyhow!(
                "the μ sweep {grid} solved no point past the Hopf point at μ = {:.4}: no study case\n  fix: give --sweep-mu or --cases",
                onsets.last().map(|o| o.0).unwrap_or(f64::NAN)
            ))
        })?
    };
    write_json(&out.join("cases.json"), &choice)?;
    if !a.quiet {
        for (k, (mu, why)) in choice.mu.iter().zip(&choice.reasons).enumerate() {
            println!("  case {}: μ = {mu}  ({why})", k + 1);
        }
    }
    for &mu in &choice.mu {
        send(mu, &mut sent);
    }

    // 5. GCHBM at each case (the time integrations run meanwhile).
    // Case 1 from scratch (the paper's "very first computation"); cases 2
    // and 3 continue from the sweep's point at their μ (its §5.3 practice).
    say("[5/7] GCHBM at the study cases (time integrations on their own threads)");
    for (k, &mu) in choice.mu.iter().enumerate() {
        let warm = if k == 0 {
            None
        } else {
            sweep_point(&sweep, &sweep_dir, mu)
        };
        records.push(st.run(
            &format!("case{}_gchbm", k + 1),
            solve_args(&mp, mu, a.nh, &a, &case_dir(k).join("gchbm"), warm.as_deref()),
            "main",
        )?);
    }
    // The harmonic-number study's extra solves.
    let nh_dir = |nh: usize| out.join("nh").join(format!("nh{nh}"));
    let mut nh_list = a.nh_study.clone();
    nh_list.sort_unstable();
    nh_list.dedup();
    // Each Nh from the case-1 solution (its harmonics looked up by k).
    say("[6/7] harmonic-number study at case 1");
    let case1 = case_dir(0).join("gchbm").join("solve.json");
    let case1_ok = read_json(&case1).is_some_and(|v| v["converged"].as_bool() == Some(true));
    for &nh in nh_list.iter().filter(|&&n| n != a.nh) {
        records.push(st.run(
            &format!("nh{nh}_gchbm"),
            solve_args(
                &mp,
                choice.mu[0],
                nh,
                &a,
                &nh_dir(nh).join("gchbm"),
                case1_ok.then_some(case1.as_path()),
            ),
            "main",
        )?);
    }
    // Integrations from the cases' own solutions: does the brake stay on
    // them? For a torus this is the stability check (it has no monodromy
    // matrix, and Hill is not accurate enough on the brake).
    let converged = |path: &Path| read_json(path).is_some_and(|v| v["converged"].as_bool() == Some(true));
    let mut from_jobs = 0;
    for (k, &mu) in choice.mu.iter().enumerate() {
        let sol = case_dir(k).join("gchbm").join("solve.json");
        if converged(&sol) {
            let args = integrate_args(&mp, mu, &cea, &a, &from_solution_dir(out, k), Some(&sol));
            if job_tx
                .send((format!("case{}_time_from_gchbm", k + 1), args))
                .is_ok()
            {
                from_jobs += 1;
            }
        }
    }
    drop(job_tx);
    if !a.quiet && sent.len() + from_jobs > 0 {
        println!("  waiting for the time integrations …");
    }
    for _ in 0..sent.len() + from_jobs {
        match done_rx.recv() {
            Ok(r) => records.push(r?),
            Err(_) => break,
        }
    }
    for w in workers {
        let _ = w.join();
    }

    // Comparisons.
    let gchbm_of = |k: usize| case_dir(k).join("gchbm").join("solve.json");
    let time_of = |k: usize| time_dir(out, choice.mu[k]).join("integrate.json");
    for k in 0..3 {
        let from = from_solution_dir(out, k).join("integrate.json");
        if converged(&gchbm_of(k)) && from.exists() {
            records.push(st.run(
                &format!("case{}_compare_from_gchbm", k + 1),
                vec![
                    s("compare"),
                    p(&gchbm_of(k)),
                    p(&from),
                    s("--out"),
                    p(&case_dir(k).join("compare_from_gchbm")),
                    s("-q"),
                ],
                "main",
            )?);
        }
        if converged(&gchbm_of(k)) && time_of(k).exists() {
            records.push(st.run(
                &format!("case{}_compare", k + 1),
                vec![
                    s("compare"),
                    p(&gchbm_of(k)),
                    p(&time_of(k)),
                    s("--out"),
                    p(&case_dir(k).join("compare")),
                    s("-q"),
                ],
                "main",
            )?);
        }
    }
    for &nh in &nh_list {
        let g = if nh == a.nh {
            gchbm_of(0)
        } else {
            nh_dir(nh).join("gchbm").join("solve.json")
        };
        if nh != a.nh && converged(&g) && time_of(0).exists() {
            records.push(st.run(
                &format!("nh{nh}_compare"),
                vec![
                    s("compare"),
                    p(&g),
                    p(&time_of(0)),
                    s("--out"),
                    p(&nh_dir(nh).join("compare")),
                    s("-q"),
                ],
                "main",
            )?);
        }
    }

    // 7. The report.
    say("[7/7] report");
    let ctx = ReportInput {
        out,
        model_name: &model.name,
        dofs: model.dofs(),
        contacts: model.contacts.len(),
        contact_dofs: &contact_dofs,
        cea: &cea,
        choice: &choice,
        sweep: &sweep,
        nh: a.nh,
        nh_list: &nh_list,
        records: &records,
        wall_s: t_start.elapsed().as_secs_f64(),
    };
    let summary = write_report(&ctx)?;
    if !a.quiet {
        println!("{summary}");
        println!("wrote {}", out.join("report.html").display());
    }
    Ok(())
}
