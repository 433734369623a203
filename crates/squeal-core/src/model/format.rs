//! The model format (docs/model-format.md): a TOML file plus Matrix Market files beside
//! it. [`read_model`] checks every field and names the file and the field of the
//! first problem; [`write_model`] writes the exact same model back (matrices in
//! the shortest round-trip decimal form, so a model read back is bit-identical).

use std::collections::HashSet;
use std::fs;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::checks::{self, Severity};
use super::import::{self, Constrained, MatrixSource, SourceSummary};
use super::matrix_market;
use super::references::{matrix_source, DofResolver};
use super::{Contact, Damping, Matrix, Model, ModelError};
use crate::atomic_file;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    model: RawModel,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    load: Option<RawLoad>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    friction: Option<RawFriction>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    contact: Vec<RawContact>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    nonlinear: Option<RawNonlinear>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawModel {
    #[serde(default)]
    name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    dofs: Option<i64>,
    mass: toml::Value,
    stiffness: toml::Value,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    damping: Option<toml::Value>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rayleigh: Option<RawRayleigh>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    labels: Option<String>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRayleigh {
    alpha: f64,
    beta: f64,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLoad {
    dofs: Vec<toml::Value>,
    values: Vec<f64>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFriction {
    mu: f64,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawContact {
    pad_normal: toml::Value,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    disc_normal: Option<toml::Value>,
    pad_tangent: toml::Value,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    disc_tangent: Option<toml::Value>,
    kl: f64,
    knl: f64,
    sliding: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    gap: Option<f64>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawNonlinear {
    dofs: Vec<toml::Value>,
}

fn finite(file: &Path, field: &str, value: f64) -> Result<f64, ModelError> {
    if !value.is_finite() {
        return Err(ModelError::new(
            file,
            Some(field),
            format!("value {value} is not a finite number"),
        ));
    }
    Ok(value)
}

/// Reads a model file (TOML) and the matrices it names, checking every field.
pub fn read_model(path: &Path) -> Result<Model, ModelError> {
    let text = fs::read_to_string(path).map_err(|e| {
        ModelError::new(path, None, format!("cannot read model file: {e}"))
            .with_hint("give the path of a model .toml file")
    })?;
    parse_model(&text, path)
}

/// What reading a model found besides the model: the files and the dofs
/// removed as constrained.
#[derive(Clone, Debug, Default)]
pub struct ReadReport {
    pub sources: Vec<SourceSummary>,
    pub constrained: Vec<Constrained>,
}

/// Parses model TOML `text`; matrix files are looked up beside `path`.
pub fn parse_model(text: &str, path: &Path) -> Result<Model, ModelError> {
    parse_model_report(text, path).map(|(m, _)| m)
}

/// Reads a model file, with what the import of its matrix files found.
pub fn read_model_report(path: &Path) -> Result<(Model, ReadReport), ModelError> {
    let text = fs::read_to_string(path).map_err(|e| {
        ModelError::new(path, None, format!("cannot read model file: {e}"))
            .with_hint("give the path of a model .toml file")
    })?;
    parse_model_report(&text, path)
}

fn parse_raw(text: &str, path: &Path) -> Result<RawFile, ModelError> {
    toml::from_str(text).map_err(|e| {
        let msg = e.message().to_string();
        let where_ = e.span().map(|s| {
            let line = text[..s.start.min(text.len())].matches('\n').count() + 1;
            format!("line {line}")
        });
        ModelError::new(path, where_.as_deref(), msg)
            .with_hint("see the model format in docs/model-format.md")
    })
}

/// The matrix sources of `[model]`, after the damping keys are checked.
fn sources(f: &Path, rm: &RawModel) -> Result<Vec<MatrixSource>, ModelError> {
    let dir = f.parent().unwrap_or(Path::new("."));
    match (&rm.damping, &rm.rayleigh) {
        (Some(_), Some(_)) => {
            return Err(ModelError::new(f, Some("model.damping"), "both `damping` and `rayleigh` are given")
                .with_hint("give either a damping matrix file or Rayleigh coefficients, not both"))
        }
        (None, None) => {
            return Err(ModelError::new(f, Some("model.damping"), "no damping given")
                .with_hint("add `damping = \"D.mtx\"` or `rayleigh = { alpha = 0.0, beta = 0.0 }` (for an undamped model)"))
        }
        _ => {}
    }
    let mut s = vec![
        matrix_source(f, dir, "model.mass", &rm.mass)?,
        matrix_source(f, dir, "model.stiffness", &rm.stiffness)?,
    ];
    if let Some(d) = &rm.damping {
        s.push(matrix_source(f, dir, "model.damping", d)?);
    }
    Ok(s)
}

/// Parses model TOML `text` and reads its matrices, with the import's report.
pub fn parse_model_report(text: &str, path: &Path) -> Result<(Model, ReadReport), ModelError> {
    let raw = parse_raw(text, path)?;
    let f = path;
    let rm = &raw.model;
    if let Some(d) = rm.dofs {
        if d <= 0 {
            return Err(
                ModelError::new(f, Some("model.dofs"), format!("dofs = {d} must be positive"))
                    .with_hint("give the number of rows of the matrices, or omit `dofs`"),
            );
        }
    }
    let sources = sources(f, rm)?;
    let labels_file = rm
        .labels
        .as_ref()
        .map(|l| f.parent().unwrap_or(Path::new(".")).join(l));
    let imported = import::import(&sources, labels_file.as_deref(), rm.dofs.map(|d| d as usize), f)?;
    let n = imported.mass.nrows();
    if let Some(d) = rm.dofs.filter(|&d| d as u64 != n as u64) {
        let removed = match imported.constrained.len() {
            0 => String::new(),
            c => format!(" ({c} constrained dofs removed)"),
        };
        return Err(ModelError::new(
            f,
            Some("model.dofs"),
            format!("dofs = {d} but the matrices have {n} dofs{removed}"),
        )
        .with_hint(format!("set dofs = {n}, or omit it (the matrix files give it)")));
    }
    let dofs = DofResolver::new(
        f,
        n,
        imported.labels.as_deref(),
        &imported.constrained,
        imported.file_rows.as_deref(),
    );

    let mut load = Vec::new();
    if let Some(l) = &raw.load {
        if l.dofs.len() != l.values.len() {
            return Err(ModelError::new(
                f,
                Some("load.values"),
                format!("{} values for {} dofs", l.values.len(), l.dofs.len()),
            )
            .with_hint("give one value per entry of load.dofs"));
        }
        let mut seen = HashSet::new();
        for (k, (d, &v)) in l.dofs.iter().zip(&l.values).enumerate() {
            let d = dofs.resolve(&format!("load.dofs[{k}]"), d)?;
            if !seen.insert(d) {
                return Err(ModelError::new(
                    f,
                    Some(&format!("load.dofs[{k}]")),
                    format!("dof {d} is loaded twice"),
                )
                .with_hint("give each loaded dof once, with the total force"));
            }
            load.push((d, finite(f, &format!("load.values[{k}]"), v)?));
        }
    }

    let mu = match &raw.friction {
        Some(fr) => {
            let mu = finite(f, "friction.mu", fr.mu)?;
            if mu < 0.0 {
                return Err(ModelError::new(f, Some("friction.mu"), format!("μ = {mu} is negative"))
                    .with_hint("the friction coefficient must be ≥ 0; reverse `sliding` to reverse the friction force"));
            }
            mu
        }
        None => 0.0,
    };

    let mut contacts = Vec::with_capacity(raw.contact.len());
    for (i, c) in raw.contact.iter().enumerate() {
        let fld = |name: &str| format!("contact[{i}].{name}");
        let contact = Contact {
            pad_normal: dofs.resolve(&fld("pad_normal"), &c.pad_normal)?,
            disc_normal: c
                .disc_normal
                .as_ref()
                .map(|d| dofs.resolve(&fld("disc_normal"), d))
                .transpose()?,
            pad_tangent: dofs.resolve(&fld("pad_tangent"), &c.pad_tangent)?,
            disc_tangent: c
                .disc_tangent
                .as_ref()
                .map(|d| dofs.resolve(&fld("disc_tangent"), d))
                .transpose()?,
            kl: finite(f, &fld("kl"), c.kl)?,
            knl: finite(f, &fld("knl"), c.knl)?,
            sliding: finite(f, &fld("sliding"), c.sliding)?,
            gap: finite(f, &fld("gap"), c.gap.unwrap_or(0.0))?,
        };
        if contact.kl <= 0.0 {
            return Err(ModelError::new(
                f,
                Some(&fld("kl")),
                format!("kl = {} must be positive", contact.kl),
            )
            .with_hint("the linear contact stiffness is a penalty: give a positive value in N/m"));
        }
        if contact.knl < 0.0 {
            return Err(
                ModelError::new(f, Some(&fld("knl")), format!("knl = {} must be ≥ 0", contact.knl))
                    .with_hint(
                        "a softening cubic term makes the contact law non-monotone; give knl ≥ 0 in N/m³",
                    ),
            );
        }
        if contact.sliding != 1.0 && contact.sliding != -1.0 {
            return Err(ModelError::new(
                f,
                Some(&fld("sliding")),
                format!("sliding = {} must be +1 or -1", contact.sliding),
            ));
        }
        let d = contact.dofs();
        let unique: HashSet<_> = d.iter().collect();
        if unique.len() != d.len() {
            return Err(ModelError::new(
                f,
                Some(&format!("contact[{i}]")),
                format!("the element uses a dof twice: {d:?}"),
            )
            .with_hint("pad_normal, disc_normal, pad_tangent and disc_tangent must be four different dofs"));
        }
        contacts.push(contact);
    }

    let nonlinear_dofs = match &raw.nonlinear {
        Some(nl) => {
            let mut v = Vec::with_capacity(nl.dofs.len());
            let mut seen = HashSet::new();
            for (k, d) in nl.dofs.iter().enumerate() {
                let d = dofs.resolve(&format!("nonlinear.dofs[{k}]"), d)?;
                if !seen.insert(d) {
                    return Err(ModelError::new(
                        f,
                        Some(&format!("nonlinear.dofs[{k}]")),
                        format!("dof {d} is listed twice"),
                    ));
                }
                v.push(d);
            }
            for (i, c) in contacts.iter().enumerate() {
                if let Some(&missing) = c.dofs().iter().find(|d| !seen.contains(d)) {
                    return Err(ModelError::new(f, Some("nonlinear.dofs"), format!("dof {missing} of contact[{i}] is missing"))
                        .with_hint("the nonlinear dofs must include every dof of every contact element (or omit [nonlinear])"));
                }
            }
            Some(v)
        }
        None => None,
    };

    let damping = match (imported.damping, &rm.rayleigh) {
        (None, Some(r)) => {
            let alpha = finite(f, "model.rayleigh.alpha", r.alpha)?;
            let beta = finite(f, "model.rayleigh.beta", r.beta)?;
            if alpha < 0.0 || beta < 0.0 {
                return Err(ModelError::new(
                    f,
                    Some("model.rayleigh"),
                    format!("alpha = {alpha}, beta = {beta}: both must be ≥ 0"),
                ));
            }
            Damping::Rayleigh { alpha, beta }
        }
        (Some(d), _) => Damping::Matrix(d),
        (None, None) => unreachable!("sources() requires a damping form"),
    };
    let model = Model {
        name: rm.name.clone(),
        mass: imported.mass,
        stiffness: imported.stiffness,
        damping,
        load,
        mu,
        contacts,
        nonlinear_dofs,
        labels: imported.labels,
    };
    // Matrix properties the solvers rely on (M symmetric positive definite).
    for c in checks::run(&model) {
        if c.severity == Severity::Fail {
            let (file, field) = match sources.iter().find(|s| s.field == c.field) {
                Some(s) => (s.file.clone(), s.field),
                None => (f.to_path_buf(), c.field),
            };
            return Err(ModelError::new(file, Some(field), c.detail.clone()).with_hint(c.hint.unwrap_or("")));
        }
    }
    let report = ReadReport {
        sources: imported.sources,
        constrained: imported.constrained,
    };
    Ok((model, report))
}

/// The files of a written model.
#[derive(Clone, Debug)]
pub struct WrittenModel {
    pub toml: PathBuf,
    pub matrices: Vec<PathBuf>,
}

/// Writes `model` into `dir` as `<stem>.toml` with `<stem>_M.mtx`, `<stem>_K.mtx`
/// (and `<stem>_D.mtx` for a damping matrix). Exactly symmetric matrices are
/// written in symmetric coordinate form. Every file is written atomically.
pub fn write_model(model: &Model, dir: &Path, stem: &str) -> std::io::Result<WrittenModel> {
    fs::create_dir_all(dir)?;
    let mut matrices = Vec::new();
    let mut write_mat = |suffix: &str, m: &Matrix| -> std::io::Result<String> {
        let name = format!("{stem}_{suffix}.mtx");
        let path = dir.join(&name);
        let entries: Vec<(usize, usize, f64)> = m.entries().collect();
        let sym = entries
            .iter()
            .all(|&(i, j, v)| m[(j, i)].to_bits() == v.to_bits());
        atomic_file::write_atomic(&path, |w| {
            matrix_market::write_sparse_matrix_market(w, m.nrows(), &entries, sym)
        })?;
        matrices.push(path);
        Ok(name)
    };
    let mass = write_mat("M", &model.mass)?;
    let stiffness = write_mat("K", &model.stiffness)?;
    let (damping, rayleigh) = match &model.damping {
        Damping::Matrix(d) => (Some(write_mat("D", d)?), None),
        Damping::Rayleigh { alpha, beta } => (
            None,
            Some(RawRayleigh {
                alpha: *alpha,
                beta: *beta,
            }),
        ),
    };
    let labels = match &model.labels {
        Some(l) => {
            let name = format!("{stem}_labels.csv");
            let path = dir.join(&name);
            atomic_file::write_bytes_atomic(&path, squeal_import::labels::write_csv(l).as_bytes())?;
            matrices.push(path);
            Some(name)
        }
        None => None,
    };
    let row = |d: usize| toml::Value::Integer(d as i64);
    let raw = RawFile {
        model: RawModel {
            name: model.name.clone(),
            dofs: Some(model.dofs() as i64),
            mass: toml::Value::String(mass),
            stiffness: toml::Value::String(stiffness),
            damping: damping.map(toml::Value::String),
            rayleigh,
            labels,
        },
        load: (!model.load.is_empty()).then(|| RawLoad {
            dofs: model.load.iter().map(|l| row(l.0)).collect(),
            values: model.load.iter().map(|l| l.1).collect(),
        }),
        friction: Some(RawFriction { mu: model.mu }),
        contact: model
            .contacts
            .iter()
            .map(|c| RawContact {
                pad_normal: row(c.pad_normal),
                disc_normal: c.disc_normal.map(row),
                pad_tangent: row(c.pad_tangent),
                disc_tangent: c.disc_tangent.map(row),
                kl: c.kl,
                knl: c.knl,
                sliding: c.sliding,
                gap: (c.gap != 0.0).then_some(c.gap),
            })
            .collect(),
        nonlinear: model.nonlinear_dofs.as_ref().map(|d| RawNonlinear {
            dofs: d.iter().map(|&x| row(x)).collect(),
        }),
    };
    let body = toml::to_string(&raw).map_err(std::io::Error::other)?;
    let text = format!(
        "# squeal reduced model (docs/model-format.md): {} dofs, {} contact elements.\n# Matrices beside this file in Matrix Market format; dofs are 0-based.\n\n{body}",
        model.dofs(),
        model.contacts.len()
    );
    let toml_path = dir.join(format!("{stem}.toml"));
    atomic_file::write_bytes_atomic(&toml_path, text.as_bytes())?;
    Ok(WrittenModel {
        toml: toml_path,
        matrices,
    })
}
