//! Errors of model input: every message names the file, the field and the fix.

use std::path::PathBuf;

/// A problem with a model file or one of the matrix files it names.
#[derive(Debug, thiserror::Error)]
#[error("{}{}: {message}{}", file.display(), field.as_ref().map(|f| format!(" [{f}]")).unwrap_or_default(), hint.as_ref().map(|h| format!("\n  fix: {h}")).unwrap_or_default())]
pub struct ModelError {
    /// The file at fault.
    pub file: PathBuf,
    /// The field (TOML key path, or `line N` for matrix files) at fault.
    pub field: Option<String>,
    /// What is wrong.
    pub message: String,
    /// How to fix it.
    pub hint: Option<String>,
}

impl ModelError {
    pub fn new(file: impl Into<PathBuf>, field: Option<&str>, message: impl Into<String>) -> Self {
        ModelError {
            file: file.into(),
            field: field.map(str::to_string),
            message: message.into(),
            hint: None,
        }
    }

    pub fn with_hint(mut self, hint: impl Into<String>) -> Self {
        self.hint = Some(hint.into());
        self
    }
}
