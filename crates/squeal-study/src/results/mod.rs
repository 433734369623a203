//! The result files: one serde type per file, which both writes it and
//! reads it back (schemas in docs/results.md).
//!
//! | file | type |
//! |---|---|
//! | `solve.json` | [`SolveFile`] |
//! | `integrate.json`, `fit.json` | [`IntegrateFile`], [`FitFile`] |
//! | `compare.json` | [`Comparison`](crate::comparison::Comparison) |
//! | `stability.json` | [`StabilityFile`] |
//! | `sweep.json`, `points/NNN.json` | [`SweepFile`], [`SweepPointFile`] |
//! | `map.json`, `points/CCC-MMM.json` | [`MapFile`], [`MapPointFile`] |
//! | `build.json` | [`BuildFile`] |
//! | `model info --json` | [`ModelInfoFile`] |
//! | `study.json`, `cases.json`, `steps/NAME.json` | [`StudyFile`](crate::study::StudyFile), [`CaseChoice`](crate::study::CaseChoice), [`StepRecord`](crate::study::StepRecord) |
//! | `bench.json` | [`BenchFile`](crate::bench::BenchFile) |
//!
//! A start for the harmonic balance can be read from three of them
//! ([`SolutionFile`]).

mod build_file;
mod fit_file;
mod integrate_file;
mod map_file;
mod model_info;
mod solution;
mod solve_file;
mod stability_file;
mod sweep_file;

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::Serialize;
use squeal_core::atomic_file::write_atomic;

pub use build_file::{BuildFile, CoupledMode};
pub use fit_file::FitFile;
pub use integrate_file::{IntegrateFile, Signals};
pub use map_file::{MapFile, MapPointFile};
pub use model_info::{damping_text, CheckRecord, ModelInfoFile};
pub use solution::{check_solution, SolutionFile, StartFile};
pub use solve_file::{AmplitudeControlRecord, Polish, SolveFile};
pub use stability_file::{ModelSummary, NominalStatic, StabilityFile};
pub use sweep_file::{PointStatus, SweepFile, SweepPointFile};

/// The version that wrote a file.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// A result file that cannot be read or written.
#[derive(Debug, thiserror::Error)]
pub enum ResultFileError {
    #[error("{}: cannot read: {source}", path.display())]
    Read { path: PathBuf, source: std::io::Error },
    #[error("{}: not a {what} file: {source}\n  fix: {fix}", path.display())]
    Parse {
        path: PathBuf,
        what: &'static str,
        fix: &'static str,
        source: serde_json::Error,
    },
    #[error("{}: [{field}] {problem}{}", path.display(), fix.map(|f| format!("\n  fix: {f}")).unwrap_or_default())]
    Invalid {
        path: PathBuf,
        field: &'static str,
        problem: String,
        fix: Option<&'static str>,
    },
    #[error("cannot write {}: {source}", path.display())]
    Write { path: PathBuf, source: std::io::Error },
    #[error("cannot draw {}: {source:#}", path.display())]
    Figure { path: PathBuf, source: anyhow::Error },
}

impl ResultFileError {
    /// The problem of field `field` of the file at `path`.
    pub fn invalid(path: &Path, field: &'static str, problem: impl Into<String>) -> Self {
        ResultFileError::Invalid {
            path: path.to_path_buf(),
            field,
            problem: problem.into(),
            fix: None,
        }
    }

    /// The same, with a fix.
    pub fn invalid_fix(
        path: &Path,
        field: &'static str,
        problem: impl Into<String>,
        fix: &'static str,
    ) -> Self {
        ResultFileError::Invalid {
            path: path.to_path_buf(),
            field,
            problem: problem.into(),
            fix: Some(fix),
        }
    }

    /// Whether the file is at fault (as opposed to the disk).
    pub fn is_bad_input(&self) -> bool {
        !matches!(
            self,
            ResultFileError::Write { .. } | ResultFileError::Figure { .. }
        )
    }
}

/// Creates the folder `path` and its parents.
pub fn create_dir(path: &Path) -> Result<(), ResultFileError> {
    std::fs::create_dir_all(path).map_err(|source| ResultFileError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// Reads the text of `path`.
pub(crate) fn read_text(path: &Path) -> Result<String, ResultFileError> {
    std::fs::read_to_string(path).map_err(|source| ResultFileError::Read {
        path: path.to_path_buf(),
        source,
    })
}

/// Reads `path` as a `T`: `what` names the file kind, `fix` what to give instead.
pub fn read_json<T: DeserializeOwned>(
    path: &Path,
    what: &'static str,
    fix: &'static str,
) -> Result<T, ResultFileError> {
    let text = read_text(path)?;
    serde_json::from_str(&text).map_err(|source| ResultFileError::Parse {
        path: path.to_path_buf(),
        what,
        fix,
        source,
    })
}

/// Writes `value` as pretty JSON to `path`, atomically.
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), ResultFileError> {
    write_atomic(path, |w| {
        serde_json::to_writer_pretty(&mut *w, value).map_err(std::io::Error::other)?;
        w.write_all(b"\n")
    })
    .map_err(|source| ResultFileError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes a CSV table of numbers (NaN written as empty), atomically.
pub fn write_csv(path: &Path, header: &[String], rows: &[Vec<f64>]) -> Result<(), ResultFileError> {
    write_atomic(path, |w| {
        writeln!(w, "{}", header.join(","))?;
        for r in rows {
            let cells: Vec<String> = r
                .iter()
                .map(|x| {
                    if x.is_finite() {
                        format!("{x:e}")
                    } else {
                        String::new()
                    }
                })
                .collect();
            writeln!(w, "{}", cells.join(","))?;
        }
        Ok(())
    })
    .map_err(|source| ResultFileError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes a CSV table of text cells (quoted where needed), atomically.
pub fn write_text_csv(path: &Path, header: &[String], rows: &[Vec<String>]) -> Result<(), ResultFileError> {
    let q = |c: &String| {
        if c.contains(',') || c.contains('"') {
            format!("\"{}\"", c.replace('"', "\"\""))
        } else {
            c.clone()
        }
    };
    write_atomic(path, |w| {
        writeln!(w, "{}", header.iter().map(q).collect::<Vec<_>>().join(","))?;
        for r in rows {
            writeln!(w, "{}", r.iter().map(q).collect::<Vec<_>>().join(","))?;
        }
        Ok(())
    })
    .map_err(|source| ResultFileError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// The path a command writes its JSON to: `--json FILE`, else `DIR/name`
/// with an output folder.
pub fn result_path(json: Option<&Path>, out: Option<&Path>, name: &str) -> Option<PathBuf> {
    json.map(Path::to_path_buf).or_else(|| out.map(|d| d.join(name)))
}
