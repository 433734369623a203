//! `squeal run`: the paper's §5 study of one case, end to end
//! (docs/study.md), with report.html; `--resume` continues an interrupted one.

use std::path::PathBuf;

use clap::Args;
use squeal::grid::parse_grid;
use squeal::study::{run_study, summary_text, StudyError, StudySettings, StudySource};

use super::errors::{flag, grid_failure};
use super::solve_cmd::Condense;
use super::{CmdResult, Failure};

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
    /// would take for the steady state.
    #[arg(long, default_value_t = 3000.0)]
    periods: f64,
    #[arg(long, short)]
    quiet: bool,
}

impl RunArgs {
    fn settings(&self) -> Result<StudySettings, Failure> {
        let source = match (&self.model, &self.example) {
            (Some(m), _) => StudySource::ModelFile(m.clone()),
            (None, Some(e)) => StudySource::Example(e.clone()),
            (None, None) => StudySource::Brake {
                case: self.case.clone(),
            },
        };
        let cases = match self.cases[..] {
            [] => None,
            [a, b, c] => Some([a, b, c]),
            _ => {
                return Err(Failure::bad_input(anyhow::anyhow!(
                    "--cases {:?}: give three friction coefficients ≥ 0, e.g. --cases 0.25,0.3,0.4",
                    self.cases
                )))
            }
        };
        let condense = match self.condense.as_str() {
            "none" => Condense::None,
            "nonlinear" => Condense::Nonlinear,
            "gaps" => Condense::Gaps,
            other => {
                return Err(Failure::bad_input(anyhow::anyhow!(
                    "--condense {other}: give none, nonlinear or gaps"
                )))
            }
        };
        Ok(StudySettings {
            resume: self.resume,
            cea_grid: parse_grid(&self.cea_mu).map_err(|e| grid_failure("--cea-mu", e))?,
            sweep_grid: match &self.sweep_mu {
                Some(g) => Some(parse_grid(g).map_err(|e| grid_failure("--sweep-mu", e))?),
                None => None,
            },
            cases,
            nh: self.nh,
            nh_study: self.nh_study.clone(),
            condense: condense.condensation(),
            steps_per_period: self.steps_per_period,
            periods: self.periods,
            ..StudySettings::new(source, &self.out)
        })
    }
}

/// A study's failure, worded with the flags.
fn failure(e: StudyError) -> Failure {
    match &e {
        StudyError::Setting { name: "nh", .. } => Failure::bad_input(anyhow::anyhow!(
            "--nh / --nh-study: the harmonic order must be at least 1"
        )),
        StudyError::Setting {
            name: "cases", value, ..
        } => Failure::bad_input(anyhow::anyhow!(
            "--cases {value}: give three friction coefficients ≥ 0, e.g. --cases 0.25,0.3,0.4"
        )),
        StudyError::Setting {
            name,
            value,
            expected,
        } => Failure::bad_input(anyhow::anyhow!("{} {value}: {expected}", flag(name))),
        StudyError::Exists { .. } => Failure::bad_input(anyhow::anyhow!(
            "{e}\n  fix: give --resume to continue it, or another --out"
        )),
        StudyError::NoCase { .. } => {
            Failure::not_converged(anyhow::anyhow!("{e}\n  fix: give --sweep-mu or --cases"))
        }
        _ if e.is_nothing_to_study() => Failure::not_converged(e),
        _ if e.is_bad_input() => Failure::bad_input(e),
        _ => Failure::io(e),
    }
}

pub fn run(a: RunArgs) -> CmdResult {
    let settings = a.settings()?;
    let quiet = a.quiet;
    let print = |m: &str| {
        if !quiet {
            println!("{m}");
        }
    };
    let study = run_study(&settings, &print).map_err(failure)?;
    if !quiet {
        println!("{}", summary_text(&study));
        println!("wrote {}", a.out.join("report.html").display());
    }
    Ok(())
}
