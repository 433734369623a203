//! The steps of a study: each a typed request, run unless a resumed study
//! finds the record of the same request finished (`steps/NAME.json`,
//! written atomically once the step has finished).

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::integrate::IntegrateRequest;
use crate::results::{read_json, write_json, ResultFileError};
use crate::solve::{SolveRequest, SolveStart};
use crate::sweep::SweepRequest;

/// One step of a study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "step", rename_all = "snake_case")]
pub enum StepRequest {
    /// The FE brake of a case (the built-in one without a file) into `out`.
    BuildBrake { case: Option<PathBuf>, out: PathBuf },
    /// A built-in lumped example written as model files into `out`.
    WriteExample { name: String, out: PathBuf },
    /// The statics and the CEA over a grid.
    Stability { grid: Vec<f64>, out: PathBuf },
    /// The GCHBM sweep over μ.
    Sweep { request: SweepRequest },
    /// One GCHBM steady state.
    Solve { request: SolveRequest, out: PathBuf },
    /// One time integration.
    Integrate { request: IntegrateRequest, out: PathBuf },
    /// A steady state against a time integration.
    Compare {
        gchbm: PathBuf,
        time: PathBuf,
        out: PathBuf,
    },
}

impl StepRequest {
    /// What the step does, in a line.
    pub fn describe(&self) -> String {
        let grid = |g: &[f64]| match g {
            [] => "no points".to_string(),
            [one] => format!("μ = {one}"),
            [first, .., last] => format!("μ = {first} … {last} ({} points)", g.len()),
        };
        match self {
            StepRequest::BuildBrake { case, out } => format!(
                "build the FE brake of {} into {}",
                case.as_ref()
                    .map_or("the built-in case".to_string(), |c| c.display().to_string()),
                out.display()
            ),
            StepRequest::WriteExample { name, out } => {
                format!("write the example `{name}` into {}", out.display())
            }
            StepRequest::Stability { grid: g, out } => {
                format!("CEA over {} into {}", grid(g), out.display())
            }
            StepRequest::Sweep { request } => format!(
                "GCHBM sweep over {}, Nh = {} into {}",
                grid(&request.grid),
                request.settings.nh,
                request.out.display()
            ),
            StepRequest::Solve { request, out } => format!(
                "GCHBM at μ = {}, Nh = {}{} into {}",
                request.mu.map_or("the model's".to_string(), |m| m.to_string()),
                request.settings.nh,
                match &request.start {
                    SolveStart::Fresh => String::new(),
                    SolveStart::Warm(p) => format!(", warm from {}", p.display()),
                    SolveStart::FromFit(p) => format!(", from the fit {}", p.display()),
                },
                out.display()
            ),
            StepRequest::Integrate { request, out } => format!(
                "time integration at μ = {}{}{} into {}",
                request.mu.map_or("the model's".to_string(), |m| m.to_string()),
                request
                    .t_end
                    .map_or(String::new(), |t| format!(" to t = {t:.4} s")),
                request
                    .from
                    .as_ref()
                    .map_or(String::new(), |p| format!(" from {}", p.display())),
                out.display()
            ),
            StepRequest::Compare { gchbm, time, out } => format!(
                "compare {} with {} into {}",
                gchbm.display(),
                time.display(),
                out.display()
            ),
        }
    }
}

/// How a step ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StepStatus {
    Done,
    /// A solver that did not converge (the study goes on).
    Failed,
}

/// The record of one finished step (`steps/NAME.json`).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StepRecord {
    pub name: String,
    pub request: StepRequest,
    pub status: StepStatus,
    /// Why a failed step failed.
    pub message: Option<String>,
    pub wall_time_s: f64,
    /// "main" (GCHBM and the rest) or "time" (a time-integration thread).
    pub thread: String,
    /// Taken from an earlier run of the study.
    #[serde(default)]
    pub resumed: bool,
}

impl StepRecord {
    /// Reads a step record.
    pub fn read(path: &Path) -> Result<Self, ResultFileError> {
        read_json(
            path,
            "step record",
            "remove the steps folder to run the study afresh",
        )
    }
}

/// What a step came to: done, or failed with a message.
pub type Outcome = Result<(), String>;

/// The step runner of a study folder.
#[derive(Clone, Debug)]
pub struct Steps {
    pub out: PathBuf,
    pub resume: bool,
}

impl Steps {
    fn record_path(&self, name: &str) -> PathBuf {
        self.out.join("steps").join(format!("{name}.json"))
    }

    /// Runs `action` for `request` unless a resumed study finds its record
    /// (the same request, finished); `progress` hears of it. An action's
    /// `Err` stops the study; its `Ok(Err(message))` is a failed step.
    pub fn run<E>(
        &self,
        name: &str,
        request: StepRequest,
        thread: &str,
        progress: &mut dyn FnMut(&str),
        action: impl FnOnce(&StepRequest) -> Result<Outcome, E>,
    ) -> Result<StepRecord, StepError<E>> {
        let path = self.record_path(name);
        if self.resume {
            if let Some(mut r) = StepRecord::read(&path).ok().filter(|r| r.request == request) {
                r.resumed = true;
                progress(&format!(
                    "  {name}: finished earlier ({}), skipped",
                    if r.status == StepStatus::Done {
                        "done"
                    } else {
                        "failed"
                    }
                ));
                return Ok(r);
            }
        }
        progress(&format!("  {name}: {}", request.describe()));
        let t0 = Instant::now();
        let outcome = action(&request).map_err(|source| StepError::Step {
            name: name.to_string(),
            what: request.describe(),
            source,
        })?;
        let wall = t0.elapsed().as_secs_f64();
        let r = StepRecord {
            name: name.to_string(),
            request,
            status: if outcome.is_ok() {
                StepStatus::Done
            } else {
                StepStatus::Failed
            },
            message: outcome.err(),
            wall_time_s: wall,
            thread: thread.to_string(),
            resumed: false,
        };
        write_json(&path, &r).map_err(StepError::Record)?;
        match &r.message {
            None => progress(&format!("  {name}: done in {wall:.1} s")),
            Some(m) => progress(&format!("  {name}: FAILED after {wall:.1} s: {m}")),
        }
        Ok(r)
    }
}

/// A step that stopped the study.
#[derive(Debug, thiserror::Error)]
pub enum StepError<E> {
    #[error("study step `{name}` ({what}): {source}")]
    Step { name: String, what: String, source: E },
    #[error(transparent)]
    Record(ResultFileError),
}
