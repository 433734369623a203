//! Where a model comes from: a model file, a built-in lumped example with
//! parameter overrides, or the FE brake of a case.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use squeal_core::model::checks::{self, Severity};
use squeal_core::model::examples::{self, HoffmannParams};
use squeal_core::model::{format, Model, ModelError};
use squeal_fe::brake::{build, BrakeBuild, BuildError};
use squeal_fe::brake_case::BrakeCase;

/// The built-in examples: the lumped ones and the FE brake.
pub const EXAMPLES: [&str; 3] = ["hoffmann", "two-mode", "brake"];

/// A model file, or a built-in example with `KEY=VALUE` overrides (the
/// Hoffmann model's parameters, or any field of the brake case).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelSpec {
    File(PathBuf),
    Example { name: String, set: Vec<String> },
}

/// Why a model could not be had.
#[derive(Debug, thiserror::Error)]
pub enum SourceError {
    #[error(transparent)]
    Model(#[from] ModelError),
    /// An override that is not `KEY=VALUE` with a finite number.
    #[error("{kv}: {problem}")]
    Override { kv: String, problem: String },
    #[error("unknown example `{name}`: the built-in examples are {}", EXAMPLES.join(", "))]
    UnknownExample { name: String },
    #[error("the example `{name}` has no parameters to set")]
    NoParameters { name: String },
    /// The overridden example fails a model check.
    #[error("example `{name}` with {set:?}: {check} — {detail}")]
    ExampleCheck {
        name: String,
        set: Vec<String>,
        check: String,
        detail: String,
    },
    #[error(transparent)]
    Case(#[from] CaseFileError),
    #[error("building the brake model failed: {0}")]
    Build(#[from] BuildError),
}

impl ModelSpec {
    /// A short description for output ("file path" or "built-in example `NAME`").
    pub fn describe(&self) -> String {
        match self {
            ModelSpec::File(p) => p.display().to_string(),
            ModelSpec::Example { name, .. } => format!("built-in example `{name}`"),
        }
    }

    /// The model (`progress` hears of the FE brake's build stages).
    pub fn load(&self, progress: &mut dyn FnMut(&str)) -> Result<Model, SourceError> {
        match self {
            ModelSpec::File(p) => Ok(format::read_model(p)?),
            ModelSpec::Example { name, set } => example(name, set, progress),
        }
    }
}

/// A built-in example with `KEY=VALUE` overrides.
pub fn example(name: &str, set: &[String], progress: &mut dyn FnMut(&str)) -> Result<Model, SourceError> {
    match name {
        "brake" => {
            let case = load_case(None, set)?;
            Ok(build(&case, progress)?.model)
        }
        "hoffmann" => hoffmann(set),
        other => {
            if !set.is_empty() {
                return Err(SourceError::NoParameters { name: other.into() });
            }
            examples::by_name(other).ok_or_else(|| SourceError::UnknownExample { name: other.into() })
        }
    }
}

/// The Hoffmann model with overrides, checked.
fn hoffmann(set: &[String]) -> Result<Model, SourceError> {
    let bad = |kv: &str, problem: String| SourceError::Override {
        kv: kv.to_string(),
        problem,
    };
    let mut p = HoffmannParams::default();
    for kv in set {
        let (k, v) = kv
            .split_once('=')
            .ok_or_else(|| bad(kv, "expected KEY=VALUE, e.g. k1=1.2e5".into()))?;
        let v: f64 = v
            .trim()
            .parse()
            .map_err(|_| bad(kv, format!("`{v}` is not a number")))?;
        if !v.is_finite() {
            return Err(bad(kv, "the value must be finite".into()));
        }
        p.set(k.trim(), v).map_err(|e| bad(kv, e.to_string()))?;
    }
    let model = p.model();
    match checks::run(&model)
        .into_iter()
        .find(|c| c.severity == Severity::Fail)
    {
        None => Ok(model),
        Some(c) => Err(SourceError::ExampleCheck {
            name: "hoffmann".into(),
            set: set.to_vec(),
            check: c.name.to_string(),
            detail: c.detail,
        }),
    }
}

/// A brake case file (or the built-in case) that cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum CaseFileError {
    #[error("cannot read the case file {}: {source}", path.display())]
    Read { path: PathBuf, source: std::io::Error },
    /// A field at fault; `file` names the case file or the built-in case.
    #[error("{file}: field `{field}`: {message}")]
    Field {
        file: String,
        field: String,
        message: String,
    },
}

/// Reads a case file (or the built-in one) with `KEY=VALUE` overrides.
pub fn load_case(path: Option<&Path>, set: &[String]) -> Result<BrakeCase, CaseFileError> {
    let (text, file) = match path {
        Some(p) => (
            std::fs::read_to_string(p).map_err(|source| CaseFileError::Read {
                path: p.to_path_buf(),
                source,
            })?,
            p.display().to_string(),
        ),
        None => (String::new(), "the built-in brake case".to_string()),
    };
    BrakeCase::parse(&text, set).map_err(|e| CaseFileError::Field {
        file,
        field: e.field,
        message: e.message,
    })
}

/// Builds the brake of a case.
pub fn build_brake(case: &BrakeCase, progress: &mut dyn FnMut(&str)) -> Result<BrakeBuild, BuildError> {
    build(case, progress)
}
