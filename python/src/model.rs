//! The model handle: built from a file, a built-in example or matrices;
//! pickled as its canonical model files, so it travels to Dask workers
//! unchanged.

use std::path::PathBuf;

use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use serde::Deserialize;
use squeal::model::checks::{self, Severity};
use squeal::model::{Contact, Damping, Matrix, Model};
use squeal::source::ModelSpec;

use crate::calls::run;
use crate::errors::{bad_input, not_converged, request_error};

/// A reduced model (eq. (1) of the paper): mass, damping, stiffness, the
/// static load, μ and the contact elements.
#[pyclass(module = "squeal._squeal", name = "Model", frozen)]
pub struct PyModel {
    pub model: Model,
    /// Where it came from, when it can be built again with a field changed.
    pub spec: Option<ModelSpec>,
    /// How results name it.
    pub source: String,
}

/// One contact element as Python gives it.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ContactIn {
    pad_normal: usize,
    #[serde(default)]
    disc_normal: Option<usize>,
    pad_tangent: usize,
    #[serde(default)]
    disc_tangent: Option<usize>,
    kl: f64,
    knl: f64,
    #[serde(default = "plus_one")]
    sliding: f64,
    #[serde(default)]
    gap: f64,
}

fn plus_one() -> f64 {
    1.0
}

/// A matrix from its (rows, cols, values) triplets, checked.
fn matrix(
    name: &str,
    n: usize,
    t: (
        PyReadonlyArray1<i64>,
        PyReadonlyArray1<i64>,
        PyReadonlyArray1<f64>,
    ),
) -> PyResult<Matrix> {
    let (r, c, v) = (t.0.as_slice()?, t.1.as_slice()?, t.2.as_slice()?);
    if r.len() != c.len() || r.len() != v.len() {
        return Err(bad_input(format!(
            "{name}: rows, columns and values differ in length"
        )));
    }
    let mut entries = Vec::with_capacity(v.len());
    for ((&i, &j), &x) in r.iter().zip(c).zip(v) {
        if !x.is_finite() {
            return Err(bad_input(format!(
                "{name}: entry ({i}, {j}) is {x}, not a finite number"
            )));
        }
        if i < 0 || j < 0 {
            return Err(bad_input(format!(
                "{name}: entry ({i}, {j}) has a negative index"
            )));
        }
        entries.push((i as usize, j as usize, x));
    }
    Matrix::from_entries(n, entries)
        .ok_or_else(|| bad_input(format!("{name}: an entry lies outside the {n} × {n} matrix")))
}

/// The first failed model check as a `ValueError`.
fn checked(model: Model) -> PyResult<Model> {
    match checks::run(&model)
        .into_iter()
        .find(|c| c.severity == Severity::Fail)
    {
        None => Ok(model),
        Some(c) => Err(bad_input(format!("{} ({}): {}", c.name, c.field, c.detail))),
    }
}

/// A model's files as (name, bytes): what a pickle carries.
type Files = Vec<(String, Vec<u8>)>;

type Triplets<'py> = (
    PyReadonlyArray1<'py, i64>,
    PyReadonlyArray1<'py, i64>,
    PyReadonlyArray1<'py, f64>,
);

#[pymethods]
impl PyModel {
    /// Reads a model file (TOML and its matrix files).
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        let model = Model::read(&path).map_err(bad_input)?;
        Ok(PyModel {
            model,
            spec: Some(ModelSpec::File(path.clone())),
            source: path.display().to_string(),
        })
    }

    /// A built-in example with `KEY=VALUE` overrides (the brake is built and
    /// reduced here: seconds).
    #[staticmethod]
    #[pyo3(signature = (name, set, progress=None))]
    fn example(
        py: Python<'_>,
        name: String,
        set: Vec<String>,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<Self> {
        let spec = ModelSpec::Example { name, set };
        let model = run(py, progress, |hear| spec.load(hear))?.map_err(|e| match e {
            squeal::source::SourceError::Build(b) => not_converged(b),
            e => bad_input(e),
        })?;
        Ok(PyModel {
            source: spec.describe(),
            model,
            spec: Some(spec),
        })
    }

    /// A model from matrices given as (rows, cols, values) triplets.
    #[staticmethod]
    #[pyo3(signature = (name, n, mass, stiffness, damping, rayleigh, load, mu, contacts_json))]
    #[allow(clippy::too_many_arguments)]
    fn from_triplets(
        name: String,
        n: usize,
        mass: Triplets<'_>,
        stiffness: Triplets<'_>,
        damping: Option<Triplets<'_>>,
        rayleigh: Option<(f64, f64)>,
        load: Vec<(usize, f64)>,
        mu: f64,
        contacts_json: &str,
    ) -> PyResult<Self> {
        let damping = match (damping, rayleigh) {
            (Some(d), None) => Damping::Matrix(matrix("D", n, d)?),
            (None, Some((alpha, beta))) => Damping::Rayleigh { alpha, beta },
            (None, None) => Damping::Rayleigh {
                alpha: 0.0,
                beta: 0.0,
            },
            (Some(_), Some(_)) => return Err(bad_input("give D or rayleigh, not both")),
        };
        let contacts: Vec<ContactIn> =
            serde_json::from_str(contacts_json).map_err(|e| request_error("contacts", e))?;
        let contacts: Vec<Contact> = contacts
            .into_iter()
            .map(|c| Contact {
                pad_normal: c.pad_normal,
                disc_normal: c.disc_normal,
                pad_tangent: c.pad_tangent,
                disc_tangent: c.disc_tangent,
                kl: c.kl,
                knl: c.knl,
                sliding: c.sliding,
                gap: c.gap,
            })
            .collect();
        if let Some((i, d)) = contacts
            .iter()
            .enumerate()
            .find_map(|(i, c)| c.dofs().into_iter().find(|&d| d >= n).map(|d| (i, d)))
        {
            return Err(bad_input(format!(
                "contacts[{i}]: dof {d} is outside the model's {n} dofs"
            )));
        }
        if let Some(&(d, v)) = load.iter().find(|(d, v)| *d >= n || !v.is_finite()) {
            return Err(bad_input(format!(
                "load: dof {d} = {v} (dofs are 0..{n}, values finite)"
            )));
        }
        if !mu.is_finite() || mu < 0.0 {
            return Err(bad_input(format!(
                "mu = {mu}: the friction coefficient must be ≥ 0"
            )));
        }
        let model = checked(Model {
            name: name.clone(),
            mass: matrix("M", n, mass)?,
            stiffness: matrix("K", n, stiffness)?,
            damping,
            load,
            mu,
            contacts,
            nonlinear_dofs: None,
            labels: None,
        })?;
        Ok(PyModel {
            model,
            spec: None,
            source: format!("the model `{name}` (given as matrices)"),
        })
    }

    /// The model's files (canonical TOML and Matrix Market) as
    /// (file name, bytes), and how to build it again: what pickling sends.
    fn __reduce__(slf: &Bound<'_, Self>) -> PyResult<(Py<PyAny>, (Files, String, String))> {
        let py = slf.py();
        let me = slf.get();
        let dir = tempfile::tempdir().map_err(|e| pyo3::exceptions::PyOSError::new_err(e.to_string()))?;
        me.model
            .write(dir.path(), "model")
            .map_err(|e| pyo3::exceptions::PyOSError::new_err(e.to_string()))?;
        let mut files = Vec::new();
        for entry in std::fs::read_dir(dir.path())? {
            let path = entry?.path();
            let name = path
                .file_name()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            files.push((name, std::fs::read(&path)?));
        }
        files.sort();
        let spec = serde_json::to_string(&me.spec).map_err(bad_input)?;
        let rebuild = py.get_type::<PyModel>().getattr("_from_files")?.unbind();
        Ok((rebuild, (files, spec, me.source.clone())))
    }

    /// The inverse of `__reduce__`.
    #[staticmethod]
    fn _from_files(files: Files, spec: &str, source: String) -> PyResult<Self> {
        let dir = tempfile::tempdir().map_err(|e| pyo3::exceptions::PyOSError::new_err(e.to_string()))?;
        for (name, bytes) in &files {
            std::fs::write(dir.path().join(name), bytes)?;
        }
        let model = Model::read(dir.path().join("model.toml")).map_err(bad_input)?;
        let spec: Option<ModelSpec> = serde_json::from_str(spec).map_err(|e| request_error("spec", e))?;
        Ok(PyModel { model, spec, source })
    }

    /// Writes the model as `DIR/STEM.toml` and its Matrix Market files.
    fn write(&self, dir: PathBuf, stem: &str) -> PyResult<PathBuf> {
        let written = self
            .model
            .write(&dir, stem)
            .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("{}: {e}", dir.display())))?;
        Ok(written.toml)
    }

    #[getter]
    fn name(&self) -> String {
        self.model.name.clone()
    }

    #[getter]
    fn source(&self) -> String {
        self.source.clone()
    }

    #[getter]
    fn dofs(&self) -> usize {
        self.model.dofs()
    }

    #[getter]
    fn mu(&self) -> f64 {
        self.model.mu
    }

    /// The contact elements as JSON.
    fn contacts_json(&self) -> String {
        let list: Vec<serde_json::Value> = self
            .model
            .contacts
            .iter()
            .map(|c| {
                serde_json::json!({
                    "pad_normal": c.pad_normal, "disc_normal": c.disc_normal,
                    "pad_tangent": c.pad_tangent, "disc_tangent": c.disc_tangent,
                    "kl": c.kl, "knl": c.knl, "sliding": c.sliding, "gap": c.gap,
                })
            })
            .collect();
        serde_json::Value::Array(list).to_string()
    }

    /// The static load as a dense vector.
    fn load_vector<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.model.load_vector())
    }

    /// The entries of `which` ("M", "K" or "D") as (rows, cols, values).
    #[allow(clippy::type_complexity)]
    fn triplets<'py>(
        &self,
        py: Python<'py>,
        which: &str,
    ) -> PyResult<(
        Bound<'py, PyArray1<i64>>,
        Bound<'py, PyArray1<i64>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        let d;
        let m = match which {
            "M" => &self.model.mass,
            "K" => &self.model.stiffness,
            "D" => {
                d = self.model.damping_sparse();
                &d
            }
            other => return Err(bad_input(format!("matrix `{other}`: give M, K or D"))),
        };
        let (mut r, mut c, mut v) = (Vec::new(), Vec::new(), Vec::new());
        for (i, j, x) in m.entries() {
            r.push(i as i64);
            c.push(j as i64);
            v.push(x);
        }
        Ok((
            PyArray1::from_vec(py, r),
            PyArray1::from_vec(py, c),
            PyArray1::from_vec(py, v),
        ))
    }

    /// The model checks as JSON (name, field, severity, detail).
    fn checks_json(&self) -> String {
        serde_json::to_string(&checks::run(&self.model)).unwrap_or_default()
    }

    /// The static equilibrium at `mu` as JSON: u, residual, iterations,
    /// load steps and the contacts' states.
    fn statics(&self, py: Python<'_>, mu: f64) -> PyResult<String> {
        crate::calls::statics(py, self, mu)
    }

    /// `stability.json` of the CEA over `mu` (above 2000 dofs, of the
    /// modes up to `fmax_hz`, by the sparse eigensolver).
    #[pyo3(signature = (mu, fmax_hz=None, progress=None))]
    fn stability(
        &self,
        py: Python<'_>,
        mu: Vec<f64>,
        fmax_hz: Option<f64>,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<String> {
        crate::calls::stability(py, self, mu, fmax_hz, progress)
    }

    /// `solve.json` of a steady state at `mu`; `start` is the JSON of a
    /// solution at a nearby μ (a continuation step).
    #[pyo3(signature = (mu, settings, start=None, progress=None))]
    fn solve(
        &self,
        py: Python<'_>,
        mu: f64,
        settings: &str,
        start: Option<String>,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<String> {
        crate::calls::solve(py, self, mu, settings, start, progress)
    }

    /// `sweep.json` of a sweep along `mu` written into `out`.
    #[pyo3(signature = (mu, settings, out, resume=false, progress=None))]
    fn sweep(
        &self,
        py: Python<'_>,
        mu: Vec<f64>,
        settings: &str,
        out: PathBuf,
        resume: bool,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<String> {
        crate::calls::sweep(py, self, mu, settings, out, resume, progress)
    }

    /// `integrate.json` of a time integration.
    #[pyo3(signature = (request, progress=None))]
    fn integrate(&self, py: Python<'_>, request: &str, progress: Option<Py<PyAny>>) -> PyResult<String> {
        crate::calls::integrate(py, self, request, progress)
    }
}
