//! Where a command's model comes from: a model file or a built-in example.

use std::path::PathBuf;

use clap::Args;
use squeal::model::examples::{self, HoffmannParams};
use squeal::model::{format, Model};

use super::Failure;

/// A model file or a built-in example with parameter overrides.
#[derive(Args, Debug, Clone)]
pub struct ModelSource {
    /// Model file (TOML, SPEC §2 format).
    #[arg(
        value_name = "MODEL",
        required_unless_present = "example",
        conflicts_with = "example"
    )]
    pub model: Option<PathBuf>,
    /// Use a built-in example instead of a file: hoffmann, two-mode, or brake (the FE
    /// brake of the built-in case, built and reduced in memory).
    #[arg(long, value_name = "NAME")]
    pub example: Option<String>,
    /// Override a parameter of the built-in example, e.g. --set k1=1.2e5 (repeatable;
    /// hoffmann: m, k1, k2, k3, alpha1, alpha2 [deg], c, knl, load, mu; brake: any case
    /// field, e.g. disc.thickness=0.012, see `squeal model case`).
    #[arg(long = "set", value_name = "KEY=VALUE", requires = "example")]
    pub set: Vec<String>,
}

impl ModelSource {
    /// A short description for output ("file path" or "example NAME").
    pub fn describe(&self) -> String {
        match (&self.model, &self.example) {
            (Some(p), _) => p.display().to_string(),
            (None, Some(e)) => format!("built-in example `{e}`"),
            _ => String::new(),
        }
    }

    pub fn load(&self) -> Result<Model, Failure> {
        if let Some(p) = &self.model {
            return format::read_model(p).map_err(Failure::bad_input);
        }
        let name = self.example.as_deref().unwrap_or_default();
        example(name, &self.set)
    }
}

/// Builds a built-in example with `KEY=VALUE` overrides.
pub fn example(name: &str, set: &[String]) -> Result<Model, Failure> {
    let bad = |msg: String| Failure::bad_input(anyhow::anyhow!(msg));
    match name {
        "brake" => {
            let case = super::build_cmd::load_case(None, set)?;
            Ok(super::build_cmd::build_case(&case, false)?.model)
        }
        "hoffmann" => {
            let mut p = HoffmannParams::default();
            for kv in set {
                let (k, v) = kv
                    .split_once('=')
                    .ok_or_else(|| bad(format!("--set {kv}: expected KEY=VALUE, e.g. --set k1=1.2e5")))?;
                let v: f64 = v
                    .trim()
                    .parse()
                    .map_err(|_| bad(format!("--set {kv}: `{v}` is not a number")))?;
                if !v.is_finite() {
                    return Err(bad(format!("--set {kv}: the value must be finite")));
                }
                p.set(k.trim(), v).map_err(|e| bad(format!("--set {kv}: {e}")))?;
            }
            let model = p.model();
            squeal::model::checks::run(&model)
                .into_iter()
                .find(|c| c.severity == squeal::model::checks::Severity::Fail)
                .map_or(Ok(model), |c| {
                    Err(bad(format!(
                        "example `hoffmann` with {set:?}: {} — {}",
                        c.name, c.detail
                    )))
                })
        }
        other => {
            if !set.is_empty() {
                return Err(bad(format!(
                    "--set: the example `{other}` has no parameters to set"
                )));
            }
            examples::by_name(other).ok_or_else(|| {
                bad(format!(
                    "unknown example `{other}`: the built-in examples are {}, brake",
                    examples::NAMES.join(", ")
                ))
            })
        }
    }
}
