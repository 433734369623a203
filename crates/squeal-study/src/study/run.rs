//! The paper's §5 study of one case, end to end, as a sequence of steps:
//! the model → the CEA over μ → the GCHBM μ sweep → the three study cases by
//! GCHBM and by time integration, and their comparison → the
//! harmonic-number study → `report.html`.
//!
//! Each step writes into its own folder and, once finished, its record
//! ([`super::steps`]); a resumed study skips the steps that have one, and
//! the μ sweep resumes inside itself. The time integrations run on threads
//! of their own beside the GCHBM steps.

use std::path::{Path, PathBuf};
use std::sync::{mpsc, Arc, Mutex};
use std::time::Instant;

use serde::{Deserialize, Serialize};
use squeal_core::grid::parse_grid;
use squeal_core::model::{format, Model};
use squeal_hb::steady_state::{Condensation, Settings, SolveErrorKind};
use squeal_stability::sweep::CeaSolver;
use squeal_time::Method;

use super::agreement::contact_dofs;
use super::cases::{choose_cases, CaseChoice, SweepPoint};
use super::files::StudyFile;
use super::layout::{case_dir, from_solution_dir, nh_dir, time_dir, FROM_SOLUTION_PERIODS};
use super::report::{write_report, ReportInput};
use super::steps::{Outcome, StepError, StepRecord, StepRequest, Steps};
use crate::build::{write_build, BuildWriteError, VtkRequest};
use crate::cea::{analyse, write_stability};
use crate::compare::{compare_results, write_compare, CompareError};
use crate::integrate::{fit_of, integrate, write_integration, IntegrateError, IntegrateRequest};
use crate::results::{write_json, IntegrateFile, ResultFileError, SolveFile, StabilityFile, SweepFile};
use crate::solve::{solve, write_solve, SolveRequest, SolveRunError, SolveStart};
use crate::source::{build_brake, example, load_case, SourceError};
use crate::sweep::{point_path, run_sweep, SweepRequest};

/// Threads that run the time integrations: one per case, so that all three
/// run side by side once their μ are known (on two cores the GCHBM steps
/// finish first and leave both cores to them; with two threads the third
/// integration started only when the first had finished).
pub const TIME_THREADS: usize = 3;

/// The model a study is of.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StudySource {
    /// The FE brake of a case file, or the built-in case.
    Brake { case: Option<PathBuf> },
    /// A reduced model file.
    ModelFile(PathBuf),
    /// A built-in lumped example (hoffmann, two-mode).
    Example(String),
}

/// The settings of a study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StudySettings {
    pub source: StudySource,
    /// Output folder: report.html and every step's results.
    pub out: PathBuf,
    /// Continue an interrupted study in `out`: finished steps are skipped.
    pub resume: bool,
    /// μ grid of the complex eigenvalue analysis.
    pub cea_grid: Vec<f64>,
    /// μ grid of the GCHBM sweep (default: six points 0.02 apart from the
    /// first Hopf point, rounded up to 0.01).
    pub sweep_grid: Option<Vec<f64>>,
    /// The three study μ (default: chosen like the paper's Table 3, [`choose_cases`]).
    pub cases: Option<[f64; 3]>,
    /// Harmonic order of the study cases and the sweep.
    pub nh: usize,
    /// Harmonic orders of the harmonic-number study at case 1.
    pub nh_study: Vec<usize>,
    /// Condensation of the GCHBM steps.
    pub condense: Condensation,
    /// Time steps per period of the highest unstable mode (implicit generalized-α).
    pub steps_per_period: usize,
    /// Simulated time of each integration from the equilibrium, in periods
    /// of the lowest unstable mode, always to the end.
    pub periods: f64,
}

impl StudySettings {
    /// The settings of the built-in brake's study with its defaults, into `out`.
    pub fn new(source: StudySource, out: impl Into<PathBuf>) -> Self {
        StudySettings {
            source,
            out: out.into(),
            resume: false,
            cea_grid: parse_grid("0:1:0.01").expect("a valid grid"),
            sweep_grid: None,
            cases: None,
            nh: 5,
            nh_study: vec![2, 3, 5],
            condense: Condensation::Gaps,
            steps_per_period: 96,
            periods: 3000.0,
        }
    }
}

/// Why a study stopped.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A setting out of range (its field name in [`StudySettings`]).
    #[error("{name} = {value}: {expected}")]
    Setting {
        name: &'static str,
        value: String,
        expected: &'static str,
    },
    #[error("{} already holds a study", out.display())]
    Exists { out: PathBuf },
    #[error(transparent)]
    File(#[from] ResultFileError),
    #[error(transparent)]
    Step(Box<StepError<StepFault>>),
    #[error(
        "no mode turns unstable on the μ grid {grid}: nothing squeals, there is no steady state to study"
    )]
    NoOnset { grid: String },
    #[error("the μ sweep {grid} solved no point past the Hopf point at μ = {hopf:.4}: no study case")]
    NoCase { grid: String, hopf: f64 },
}

impl From<StepError<StepFault>> for StudyError {
    fn from(e: StepError<StepFault>) -> Self {
        StudyError::Step(Box::new(e))
    }
}

impl StudyError {
    /// Whether the study found nothing to study (no squeal, no case), as
    /// opposed to bad input or a failure to write.
    pub fn is_nothing_to_study(&self) -> bool {
        matches!(self, StudyError::NoOnset { .. } | StudyError::NoCase { .. })
    }

    /// Whether the input is at fault.
    pub fn is_bad_input(&self) -> bool {
        match self {
            StudyError::Setting { .. } | StudyError::Exists { .. } => true,
            StudyError::File(e) => e.is_bad_input(),
            StudyError::Step(e) => match e.as_ref() {
                StepError::Step { source, .. } => source.is_bad_input(),
                StepError::Record(_) => false,
            },
            StudyError::NoOnset { .. } | StudyError::NoCase { .. } => false,
        }
    }
}

/// What stopped a step (and with it the study).
#[derive(Debug, thiserror::Error)]
pub enum StepFault {
    #[error(transparent)]
    Source(#[from] SourceError),
    #[error(transparent)]
    Solve(#[from] SolveRunError),
    #[error(transparent)]
    Integrate(#[from] IntegrateError),
    #[error(transparent)]
    Compare(#[from] CompareError),
    #[error(transparent)]
    Build(#[from] BuildWriteError),
    #[error(transparent)]
    File(#[from] ResultFileError),
}

impl StepFault {
    fn is_bad_input(&self) -> bool {
        match self {
            StepFault::File(e) => e.is_bad_input(),
            StepFault::Build(BuildWriteError::File(e)) => e.is_bad_input(),
            StepFault::Integrate(e) => e.is_bad_input(),
            _ => true,
        }
    }
}

/// A finite number x rounded to 7 significant digits, as the study's steps
/// have always passed their time steps and ends on (`{:.6e}`).
fn seven_digits(x: f64) -> f64 {
    format!("{x:.6e}").parse().unwrap_or(x)
}

/// The μ grid of the sweep when none is given: six points 0.02 apart from the
/// first onset, rounded up to 0.01.
pub fn default_sweep(first_onset: f64) -> Vec<f64> {
    let start = (first_onset / 0.01).floor() * 0.01 + 0.01;
    parse_grid(&format!("{start:.2}:{:.2}:0.02", start + 0.1)).unwrap_or_default()
}

/// A grid in words.
fn grid_text(g: &[f64]) -> String {
    match g {
        [] => "(empty)".into(),
        [one] => one.to_string(),
        [first, .., last] => format!("{first} … {last} ({} points)", g.len()),
    }
}

fn check(st: &StudySettings) -> Result<(), StudyError> {
    let bad = |name, value: String, expected| StudyError::Setting {
        name,
        value,
        expected,
    };
    if st.steps_per_period == 0 {
        return Err(bad("steps_per_period", "0".into(), "give a positive number"));
    }
    if !(st.periods.is_finite() && st.periods > 0.0) {
        return Err(bad("periods", st.periods.to_string(), "give a positive number"));
    }
    if st.nh == 0 || st.nh_study.contains(&0) {
        return Err(bad("nh", "0".into(), "the harmonic order must be at least 1"));
    }
    if let Some(c) = st
        .cases
        .filter(|c| c.iter().any(|m| !(m.is_finite() && *m >= 0.0)))
    {
        return Err(bad(
            "cases",
            format!("{c:?}"),
            "give three friction coefficients ≥ 0",
        ));
    }
    Ok(())
}

/// The study's model and what its steps share.
struct Context<'a> {
    model: Model,
    /// How the model is named in the result files (its path).
    name: String,
    settings: &'a StudySettings,
    stability: StabilityFile,
    /// The GCHBM settings of every solve and of the sweep.
    solver: Settings,
}

/// Runs the study of `st`; `progress` hears a line per stage and per step
/// (from the time-integration threads too).
pub fn run_study(st: &StudySettings, progress: &(dyn Fn(&str) + Sync)) -> Result<StudyFile, StudyError> {
    let t_start = Instant::now();
    check(st)?;
    let steps_dir = st.out.join("steps");
    if steps_dir.exists() && !st.resume {
        return Err(StudyError::Exists { out: st.out.clone() });
    }
    crate::results::create_dir(&steps_dir)?;
    let steps = Steps {
        out: st.out.clone(),
        resume: st.resume,
    };
    let mut say = |m: &str| progress(m);
    let mut records: Vec<StepRecord> = Vec::new();

    say("[1/7] model");
    let (model_path, record) = model_step(st, &steps, &mut say)?;
    records.extend(record);
    let model = format::read_model(&model_path).map_err(|e| StepError::Step {
        name: "model".into(),
        what: format!("read {}", model_path.display()),
        source: StepFault::Source(e.into()),
    })?;
    let name = model_path.display().to_string();

    say("[2/7] complex eigenvalue analysis");
    let (stability, record) = cea_step(st, &steps, &model, &name, &mut say)?;
    records.push(record);
    // From here the time integrations and the GCHBM steps share the cores:
    // every dense kernel runs sequentially (a 158-dof LU or product split
    // over two threads made one brake integration 32 % slower: 0.3 s of
    // brake time in 6.19 s instead of 4.68 s).
    faer::set_global_parallelism(faer::Par::Seq);
    let cx = Context {
        model,
        name,
        settings: st,
        stability,
        solver: Settings {
            nh: st.nh,
            condense: st.condense,
            ..Settings::default()
        },
    };
    std::thread::scope(|scope| cases_and_report(&cx, &steps, scope, records, t_start, progress))
}

/// The CEA step and what it wrote.
fn cea_step(
    st: &StudySettings,
    steps: &Steps,
    model: &Model,
    name: &str,
    say: &mut dyn FnMut(&str),
) -> Result<(StabilityFile, StepRecord), StudyError> {
    let cea_dir = st.out.join("cea");
    let request = StepRequest::Stability {
        grid: st.cea_grid.clone(),
        out: cea_dir.clone(),
    };
    let record = steps.run("cea", request, "main", say, |_| -> Result<Outcome, StepFault> {
        Ok(
            match analyse(model, name, &st.cea_grid, &CeaSolver::Dense, &mut |_, _| {}) {
                Ok(a) => {
                    write_stability(&a.file, None, Some(&cea_dir), None)?;
                    Ok(())
                }
                Err(e) => Err(e.to_string()),
            },
        )
    })?;
    let stability = StabilityFile::read(&cea_dir.join("stability.json"))?;
    if stability.onsets().is_empty() {
        return Err(StudyError::NoOnset {
            grid: grid_text(&st.cea_grid),
        });
    }
    Ok((stability, record))
}

/// The model step: the FE brake built, the example written, or the given file.
fn model_step(
    st: &StudySettings,
    steps: &Steps,
    say: &mut dyn FnMut(&str),
) -> Result<(PathBuf, Option<StepRecord>), StudyError> {
    let model_dir = st.out.join("model");
    let (path, request) = match &st.source {
        StudySource::ModelFile(m) => return Ok((m.clone(), None)),
        StudySource::Example(e) => (
            model_dir.join(format!("{e}.toml")),
            StepRequest::WriteExample {
                name: e.clone(),
                out: model_dir.clone(),
            },
        ),
        StudySource::Brake { case } => (
            model_dir.join("brake.toml"),
            StepRequest::BuildBrake {
                case: case.clone(),
                out: model_dir.clone(),
            },
        ),
    };
    let record = steps.run("model", request, "main", say, |r| -> Result<Outcome, StepFault> {
        match r {
            StepRequest::WriteExample { name, out } => {
                let m = example(name, &[], &mut |_| {})?;
                format::write_model(&m, out, name).map_err(|source| ResultFileError::Write {
                    path: out.clone(),
                    source,
                })?;
            }
            StepRequest::BuildBrake { case, out } => {
                let t0 = Instant::now();
                let c = load_case(case.as_deref(), &[]).map_err(SourceError::from)?;
                let b = build_brake(&c, &mut |_| {}).map_err(SourceError::from)?;
                let vtk = VtkRequest {
                    modes: 12,
                    mu: c.contact.mu,
                };
                write_build(&b, &c, out, Some(vtk), t0)?;
            }
            _ => {}
        }
        Ok(Ok(()))
    })?;
    Ok((path, Some(record)))
}

impl Context<'_> {
    /// The time integration at μ: from the perturbed equilibrium over
    /// `periods`, or from a GCHBM solution over [`FROM_SOLUTION_PERIODS`],
    /// both to the end (no stationarity stop).
    fn integration(&self, mu: f64, from: Option<&Path>) -> IntegrateRequest {
        let f = self.stability.unstable_at(mu);
        let fmax = f.iter().copied().fold(0.0, f64::max);
        let fmin = f.iter().copied().fold(f64::INFINITY, f64::min);
        let periods = if from.is_some() {
            FROM_SOLUTION_PERIODS
        } else {
            self.settings.periods
        };
        let (dt, t_end) = if fmax > 0.0 {
            (
                Some(seven_digits(1.0 / (fmax * self.settings.steps_per_period as f64))),
                Some(seven_digits(periods / fmin)),
            )
        } else {
            (None, None)
        };
        IntegrateRequest {
            mu: Some(mu),
            method: Method::Implicit,
            dt,
            t_end,
            from: from.map(Path::to_path_buf),
            fixed_end: true,
            ..IntegrateRequest::default()
        }
    }

    /// A GCHBM solve at μ and Nh, warm from `warm` when given.
    fn solve_request(&self, mu: f64, nh: usize, warm: Option<PathBuf>) -> SolveRequest {
        SolveRequest {
            mu: Some(mu),
            settings: Settings {
                nh,
                ..self.solver.clone()
            },
            start: warm.map_or(SolveStart::Fresh, SolveStart::Warm),
        }
    }

    /// Runs a solve, integrate or compare request (the sweep runs itself).
    fn execute(&self, r: &StepRequest) -> Result<Outcome, StepFault> {
        match r {
            StepRequest::Solve { request, out } => self.execute_solve(request, out),
            StepRequest::Integrate { request, out } => self.execute_integrate(request, out),
            StepRequest::Compare { gchbm, time, out } => {
                let hb = SolveFile::read(gchbm)?;
                let t = IntegrateFile::read(time)?;
                let c = compare_results(&hb, gchbm, &t)?;
                write_compare(&c, &hb, &t, None, Some(out))?;
                Ok(Ok(()))
            }
            StepRequest::Sweep { request } => {
                let f = run_sweep(&self.model, &self.name, request, &mut |_| {})?;
                Ok(if f.failed > 0 {
                    Err(format!(
                        "{} of {} points did not converge (see {})",
                        f.failed,
                        f.points.len(),
                        request.out.join("sweep.json").display()
                    ))
                } else {
                    Ok(())
                })
            }
            _ => Ok(Ok(())),
        }
    }

    fn execute_solve(&self, request: &SolveRequest, out: &Path) -> Result<Outcome, StepFault> {
        match solve(&self.model, &self.name, request, &mut |_| {}) {
            Ok(solved) => {
                write_solve(&solved, &self.model, None, Some(out))?;
                Ok(if solved.file.converged {
                    Ok(())
                } else {
                    Err(format!(
                        "GCHBM did not converge: {} (history in the JSON)",
                        solved.file.diagnosis
                    ))
                })
            }
            Err(SolveRunError::Setup(e)) if e.kind() == SolveErrorKind::Numerics => Ok(Err(e.to_string())),
            Err(e) => Err(e.into()),
        }
    }

    fn execute_integrate(&self, request: &IntegrateRequest, out: &Path) -> Result<Outcome, StepFault> {
        match integrate(&self.model, &self.name, request, &mut |_, _| {}, &mut |_| {}) {
            Ok(it) => {
                let fit = fit_of(&self.model, &it, request.fit_nh);
                write_integration(&it, fit.as_ref(), None, Some(out))?;
                Ok(if it.finished(request) {
                    Ok(())
                } else {
                    Err(format!(
                        "the response did not become stationary by t = {:.4} s",
                        it.file.t_end
                    ))
                })
            }
            Err(e) if !e.is_bad_input() => Ok(Err(e.to_string())),
            Err(e) => Err(e.into()),
        }
    }
}

/// A queue of time-integration steps run on [`TIME_THREADS`] threads.
struct TimeQueue {
    jobs: mpsc::Sender<(String, StepRequest)>,
    done: mpsc::Receiver<Result<StepRecord, StepError<StepFault>>>,
    sent: usize,
    /// The μ of the integrations from the equilibrium sent so far.
    mus: Vec<f64>,
}

impl TimeQueue {
    /// The threads, spawned in `scope`, running the steps of `cx`.
    fn spawn<'s, 'e>(
        scope: &'s std::thread::Scope<'s, 'e>,
        cx: &'s Context<'e>,
        steps: &'s Steps,
        progress: &'s (dyn Fn(&str) + Sync),
    ) -> Self {
        let (job_tx, job_rx) = mpsc::channel::<(String, StepRequest)>();
        let job_rx = Arc::new(Mutex::new(job_rx));
        let (done_tx, done_rx) = mpsc::channel();
        for _ in 0..TIME_THREADS {
            let (rx, tx) = (Arc::clone(&job_rx), done_tx.clone());
            scope.spawn(move || loop {
                let job = rx.lock().map(|r| r.recv());
                let Ok(Ok((name, request))) = job else { break };
                let r = steps.run(&name, request, "time", &mut |m| progress(m), |r| cx.execute(r));
                let stop = r.is_err();
                let _ = tx.send(r);
                if stop {
                    break;
                }
            });
        }
        TimeQueue {
            jobs: job_tx,
            done: done_rx,
            sent: 0,
            mus: Vec::new(),
        }
    }

    fn send(&mut self, name: String, request: StepRequest) {
        if self.jobs.send((name, request)).is_ok() {
            self.sent += 1;
        }
    }

    /// The integration from the equilibrium at μ, once per μ.
    fn send_equilibrium(&mut self, cx: &Context, mu: f64) {
        if !self.mus.contains(&mu) {
            let out = time_dir(&cx.settings.out, mu);
            let request = StepRequest::Integrate {
                request: cx.integration(mu, None),
                out,
            };
            self.send(format!("time_mu{mu}"), request);
            self.mus.push(mu);
        }
    }

    /// Waits for every integration sent.
    fn finish(self, records: &mut Vec<StepRecord>) -> Result<(), StudyError> {
        drop(self.jobs);
        for _ in 0..self.sent {
            match self.done.recv() {
                Ok(r) => records.push(r?),
                Err(_) => break,
            }
        }
        Ok(())
    }
}

/// The steps on the main thread, with their records.
struct Runner<'a> {
    cx: &'a Context<'a>,
    steps: &'a Steps,
    progress: &'a (dyn Fn(&str) + Sync),
    records: Vec<StepRecord>,
}

impl Runner<'_> {
    fn say(&self, m: &str) {
        (self.progress)(m)
    }

    /// Runs one step on the main thread.
    fn run(&mut self, name: &str, request: StepRequest) -> Result<(), StudyError> {
        let (cx, progress) = (self.cx, self.progress);
        let r = self
            .steps
            .run(name, request, "main", &mut |m| progress(m), |r| cx.execute(r))?;
        self.records.push(r);
        Ok(())
    }

    /// The GCHBM sweep over `grid` and what it wrote.
    fn sweep(&mut self, grid: &[f64]) -> Result<Option<SweepFile>, StudyError> {
        self.say("[3/7] GCHBM sweep over μ");
        let out = self.cx.settings.out.join("sweep");
        let request = SweepRequest {
            grid: grid.to_vec(),
            settings: self.cx.solver.clone(),
            out: out.clone(),
            resume: true,
            shard: None,
        };
        self.run("sweep", StepRequest::Sweep { request })?;
        Ok(SweepFile::read(&out.join("sweep.json")).ok())
    }

    /// GCHBM at each case: case 1 from scratch (the paper's "very first
    /// computation"), cases 2 and 3 from the sweep's point at their μ (its
    /// §5.3 practice).
    fn case_solves(&mut self, choice: &CaseChoice, sweep: Option<&SweepFile>) -> Result<(), StudyError> {
        let out = &self.cx.settings.out;
        for (k, &mu) in choice.mu.iter().enumerate() {
            let warm = (k > 0)
                .then(|| sweep.and_then(|s| s.solved_at(mu)))
                .flatten()
                .map(|pt| point_path(&out.join("sweep"), pt.index));
            let request = StepRequest::Solve {
                request: self.cx.solve_request(mu, self.cx.settings.nh, warm),
                out: case_dir(out, k).join("gchbm"),
            };
            self.run(&format!("case{}_gchbm", k + 1), request)?;
        }
        Ok(())
    }

    /// Case 1 at each other Nh of the study, from the case-1 solution (its
    /// harmonics looked up by k); returns the Nh list, sorted.
    fn nh_solves(&mut self, choice: &CaseChoice) -> Result<Vec<usize>, StudyError> {
        let st = self.cx.settings;
        let mut nh_list = st.nh_study.clone();
        nh_list.sort_unstable();
        nh_list.dedup();
        let case1 = case_dir(&st.out, 0).join("gchbm").join("solve.json");
        let warm = converged(&case1).then_some(case1);
        for &nh in nh_list.iter().filter(|&&n| n != st.nh) {
            let request = StepRequest::Solve {
                request: self.cx.solve_request(choice.mu[0], nh, warm.clone()),
                out: nh_dir(&st.out, nh).join("gchbm"),
            };
            self.run(&format!("nh{nh}_gchbm"), request)?;
        }
        Ok(nh_list)
    }

    /// The comparisons: each case with the integration from its own solution
    /// and with the one from the equilibrium, and each Nh of the study with
    /// the case-1 integration.
    fn comparisons(&mut self, choice: &CaseChoice, nh_list: &[usize]) -> Result<(), StudyError> {
        let out = self.cx.settings.out.clone();
        let gchbm_of = |k: usize| case_dir(&out, k).join("gchbm").join("solve.json");
        let time_of = |k: usize| time_dir(&out, choice.mu[k]).join("integrate.json");
        for k in 0..3 {
            let from = from_solution_dir(&out, k).join("integrate.json");
            let dir = case_dir(&out, k);
            self.compare(
                format!("case{}_compare_from_gchbm", k + 1),
                gchbm_of(k),
                from,
                dir.join("compare_from_gchbm"),
            )?;
            self.compare(
                format!("case{}_compare", k + 1),
                gchbm_of(k),
                time_of(k),
                dir.join("compare"),
            )?;
        }
        for &nh in nh_list.iter().filter(|&&n| n != self.cx.settings.nh) {
            let d = nh_dir(&out, nh);
            self.compare(
                format!("nh{nh}_compare"),
                d.join("gchbm/solve.json"),
                time_of(0),
                d.join("compare"),
            )?;
        }
        Ok(())
    }

    /// One comparison, when the solution converged and the integration exists.
    fn compare(
        &mut self,
        name: String,
        gchbm: PathBuf,
        time: PathBuf,
        out: PathBuf,
    ) -> Result<(), StudyError> {
        if converged(&gchbm) && time.exists() {
            self.run(&name, StepRequest::Compare { gchbm, time, out })?;
        }
        Ok(())
    }
}

/// From the sweep on, with the time-integration threads spawned in `scope`.
fn cases_and_report<'s, 'e>(
    cx: &'s Context<'e>,
    steps: &'s Steps,
    scope: &'s std::thread::Scope<'s, 'e>,
    records: Vec<StepRecord>,
    t_start: Instant,
    progress: &'s (dyn Fn(&str) + Sync),
) -> Result<StudyFile, StudyError> {
    let st = cx.settings;
    let mut queue = TimeQueue::spawn(scope, cx, steps, progress);
    let mut r = Runner {
        cx,
        steps,
        progress,
        records,
    };
    // Time integrations by μ: the given cases at once, else once the sweep
    // has chosen them (case 1 needs the sweep's number of modes at each
    // point, so no integration is started on a guess).
    for mu in st.cases.into_iter().flatten() {
        queue.send_equilibrium(cx, mu);
    }
    let grid = st
        .sweep_grid
        .clone()
        .unwrap_or_else(|| default_sweep(cx.stability.onsets()[0].0));
    let sweep = r.sweep(&grid)?;
    r.say("[4/7] study cases");
    let choice = choose(cx, sweep.as_ref(), &grid)?;
    write_json(&st.out.join("cases.json"), &choice)?;
    for (k, (mu, why)) in choice.mu.iter().zip(&choice.reasons).enumerate() {
        r.say(&format!("  case {}: μ = {mu}  ({why})", k + 1));
    }
    for mu in choice.mu {
        queue.send_equilibrium(cx, mu);
    }
    r.say("[5/7] GCHBM at the study cases (time integrations on their own threads)");
    r.case_solves(&choice, sweep.as_ref())?;
    r.say("[6/7] harmonic-number study at case 1");
    let nh_list = r.nh_solves(&choice)?;
    // Integrations from the cases' own solutions: does the brake stay on
    // them? For a torus this is the stability check.
    for (k, &mu) in choice.mu.iter().enumerate() {
        let sol = case_dir(&st.out, k).join("gchbm").join("solve.json");
        if converged(&sol) {
            let request = StepRequest::Integrate {
                request: cx.integration(mu, Some(&sol)),
                out: from_solution_dir(&st.out, k),
            };
            queue.send(format!("case{}_time_from_gchbm", k + 1), request);
        }
    }
    if queue.sent > 0 {
        r.say("  waiting for the time integrations …");
    }
    queue.finish(&mut r.records)?;
    r.comparisons(&choice, &nh_list)?;
    r.say("[7/7] report");
    let input = ReportInput {
        out: &st.out,
        model_name: &cx.model.name,
        dofs: cx.model.dofs(),
        contacts: cx.model.contacts.len(),
        contact_dofs: &contact_dofs(&cx.model),
        stability: &cx.stability,
        choice: &choice,
        sweep: sweep.as_ref(),
        nh: st.nh,
        nh_list: &nh_list,
        records: &r.records,
        wall_s: t_start.elapsed().as_secs_f64(),
    };
    Ok(write_report(&input)?)
}

/// The three cases: given, or chosen from the onsets and the sweep.
fn choose(cx: &Context, sweep: Option<&SweepFile>, grid: &[f64]) -> Result<CaseChoice, StudyError> {
    let onsets = cx.stability.onsets();
    let points: Vec<SweepPoint> = sweep
        .map(|s| {
            s.points
                .iter()
                .map(|pt| SweepPoint {
                    mu: pt.mu,
                    p: pt.p,
                    solved: pt.solved(),
                })
                .collect()
        })
        .unwrap_or_default();
    let auto = choose_cases(&onsets.iter().map(|o| o.0).collect::<Vec<_>>(), &points);
    match cx.settings.cases {
        Some(mu) => Ok(CaseChoice {
            mu,
            reasons: std::array::from_fn(|_| "given".to_string()),
            transitions: auto.map(|c| c.transitions).unwrap_or_default(),
        }),
        None => auto.ok_or_else(|| StudyError::NoCase {
            grid: grid_text(grid),
            hopf: onsets.last().map_or(f64::NAN, |o| o.0),
        }),
    }
}

/// Whether `path` holds a converged solution.
fn converged(path: &Path) -> bool {
    SolveFile::read(path).is_ok_and(|f| f.converged)
}
