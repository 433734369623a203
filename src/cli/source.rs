//! Where a command's model comes from: a model file or a built-in example.

use std::path::PathBuf;

use clap::Args;
use squeal::model::Model;
use squeal::source::ModelSpec;

use super::errors::source_failure;
use super::Failure;

/// A model file or a built-in example with parameter overrides.
#[derive(Args, Debug, Clone)]
pub struct ModelSource {
    /// Model file (TOML with its matrix files, docs/model-format.md).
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
    /// The library's model specification.
    pub fn spec(&self) -> ModelSpec {
        match (&self.model, &self.example) {
            (Some(p), _) => ModelSpec::File(p.clone()),
            (None, e) => ModelSpec::Example {
                name: e.clone().unwrap_or_default(),
                set: self.set.clone(),
            },
        }
    }

    /// A short description for output ("file path" or "built-in example `NAME`").
    pub fn describe(&self) -> String {
        self.spec().describe()
    }

    /// The model.
    pub fn load(&self) -> Result<Model, Failure> {
        self.spec().load(&mut |_| {}).map_err(source_failure)
    }
}
