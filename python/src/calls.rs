//! One function per library call: the request parsed from JSON, the call
//! made without the GIL, the result returned as its file's JSON.

use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use pyo3::prelude::*;
use serde::Serialize;
use squeal::harmonic_balance::steady_state::Settings;
use squeal::integrate::{integrate as integrate_model, IntegrateRequest};
use squeal::map::{gather_map, run_map, solve_column, ColumnSource, MapError, MapRequest};
use squeal::results::{IntegrateFile, SolveFile};
use squeal::solve::{solve as solve_model, SolveRequest, SolveStart};
use squeal::stability::sweep::CeaSolver;
use squeal::statics::{solve_static, StaticOptions};
use squeal::sweep::{run_sweep, SweepRequest};

use crate::errors::{bad_input, file_error, not_converged, request_error, solve_error};
use crate::model::PyModel;

/// Python raised in a progress callback (or Ctrl-C was pressed): carried
/// out of the library call by unwinding, since the library's progress
/// callbacks cannot return an error, and raised again once the call is out.
struct Raised(PyErr);

/// Runs `f` without the GIL. `f` gets a progress sink that, at each of the
/// library's progress lines, takes the GIL back, honours Ctrl-C and passes
/// the line to `progress`; an exception there ends the call and is raised.
pub fn run<R: Send>(
    py: Python<'_>,
    progress: Option<Py<PyAny>>,
    f: impl FnOnce(&mut dyn FnMut(&str)) -> R + Send,
) -> PyResult<R> {
    let outcome = py.detach(|| {
        catch_unwind(AssertUnwindSafe(|| {
            let mut hear = |line: &str| {
                Python::attach(|py| {
                    let heard = py.check_signals().and_then(|()| {
                        progress
                            .as_ref()
                            .map_or(Ok(()), |cb| cb.call1(py, (line,)).map(drop))
                    });
                    if let Err(e) = heard {
                        resume_unwind(Box::new(Raised(e)));
                    }
                })
            };
            f(&mut hear)
        }))
    });
    match outcome {
        Ok(r) => Ok(r),
        Err(payload) => match payload.downcast::<Raised>() {
            Ok(raised) => Err(raised.0),
            Err(other) => resume_unwind(other),
        },
    }
}

/// JSON text of a result.
fn json<T: Serialize>(value: &T) -> PyResult<String> {
    serde_json::to_string(value).map_err(|e| bad_input(format!("result not representable as JSON: {e}")))
}

/// The library's default solver settings as JSON.
#[pyfunction]
pub fn default_settings() -> PyResult<String> {
    json(&Settings::default())
}

/// The library's default integration request as JSON.
#[pyfunction]
pub fn default_integrate() -> PyResult<String> {
    json(&IntegrateRequest::default())
}

fn parse<T: serde::de::DeserializeOwned>(what: &str, text: &str) -> PyResult<T> {
    serde_json::from_str(text).map_err(|e| request_error(what, e))
}

/// The static equilibrium at `mu`.
pub fn statics(py: Python<'_>, m: &PyModel, mu: f64) -> PyResult<String> {
    if !mu.is_finite() || mu < 0.0 {
        return Err(bad_input(format!(
            "mu = {mu}: the friction coefficient must be ≥ 0"
        )));
    }
    let st = run(py, None, |_| {
        solve_static(&m.model, mu, &StaticOptions::default())
    })?
    .map_err(not_converged)?;
    json(&serde_json::json!({
        "mu": mu,
        "u": st.u,
        "residual": st.residual,
        "iterations": st.iterations,
        "load_steps": st.load_steps,
        "contacts": st.contacts,
    }))
}

/// The CEA over `mu` (`stability.json`).
pub fn stability(
    py: Python<'_>,
    m: &PyModel,
    mu: Vec<f64>,
    fmax_hz: Option<f64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    if mu.is_empty() || mu.iter().any(|x| !x.is_finite() || *x < 0.0) || mu.windows(2).any(|w| w[1] <= w[0]) {
        return Err(bad_input(
            "mu: give a non-empty, strictly increasing grid of finite values ≥ 0",
        ));
    }
    if let Some(f) = fmax_hz.filter(|f| !(f.is_finite() && *f > 0.0)) {
        return Err(bad_input(format!("fmax_hz = {f}: give a positive frequency")));
    }
    let solver = CeaSolver::auto(m.model.dofs(), fmax_hz);
    let analysed = run(py, progress, |hear| {
        squeal::cea::analyse(&m.model, &m.source, &mu, &solver, &mut |done, total| {
            hear(&format!("CEA: {done}/{total} points"))
        })
    })?
    .map_err(not_converged)?;
    json(&analysed.file)
}

/// One steady state (`solve.json`), from scratch or from `start`.
pub fn solve(
    py: Python<'_>,
    m: &PyModel,
    mu: f64,
    settings: &str,
    start: Option<String>,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    let settings: Settings = parse("settings", settings)?;
    // A start goes through a file, as on the command line.
    let dir = tempfile::tempdir()?;
    let start = match start {
        Some(text) => {
            let path = dir.path().join("start.json");
            std::fs::write(&path, text)?;
            SolveStart::Warm(path)
        }
        None => SolveStart::Fresh,
    };
    let req = SolveRequest {
        mu: Some(mu),
        settings,
        start,
    };
    let solved =
        run(py, progress, |hear| solve_model(&m.model, &m.source, &req, hear))?.map_err(solve_error)?;
    json(&solved.file)
}

/// The sweep along `mu` into `out` (`sweep.json`).
#[allow(clippy::too_many_arguments)]
pub fn sweep(
    py: Python<'_>,
    m: &PyModel,
    mu: Vec<f64>,
    settings: &str,
    out: PathBuf,
    resume: bool,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    let req = SweepRequest {
        grid: mu,
        settings: parse("settings", settings)?,
        out,
        resume,
        shard: None,
    };
    let file = run(py, progress, |hear| run_sweep(&m.model, &m.source, &req, hear))?.map_err(file_error)?;
    json(&file)
}

/// A time integration (`integrate.json`, the signal dofs' record in it).
pub fn integrate(
    py: Python<'_>,
    m: &PyModel,
    request: &str,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    let req: IntegrateRequest = parse("integrate", request)?;
    let it = run(py, progress, |hear| {
        let mut last = -1.0;
        let mut on_time = |t: f64, end: f64| {
            // One line per percent of the run.
            if t - last >= 0.01 * end {
                last = t;
                hear(&format!("t = {t:.4} s of {end:.4} s"));
            }
        };
        integrate_model(&m.model, &m.source, &req, &mut on_time, &mut |_| {})
    })?
    .map_err(|e| {
        if e.is_bad_input() {
            bad_input(e)
        } else {
            not_converged(e)
        }
    })?;
    json(&it.file)
}

/// `compare.json` of a steady state and an integration.
#[pyfunction]
pub fn compare(solve: &str, integration: &str) -> PyResult<String> {
    let hb: SolveFile = parse("steady state", solve)?;
    let time: IntegrateFile = parse("record", integration)?;
    let compared = squeal::compare::compare_results(&hb, std::path::Path::new("<steady state>"), &time)
        .map_err(bad_input)?;
    json(&compared.comparison)
}

/// A map's error as Python's.
fn map_error(e: MapError) -> PyErr {
    match e {
        MapError::File(f) => file_error(f),
        MapError::Model { source, .. } if matches!(*source, squeal::source::SourceError::Build(_)) => {
            not_converged(source)
        }
        e => bad_input(e),
    }
}

/// The columns' source: the model's own source when it has one (so a field
/// can be varied), else the model.
fn column_source(m: &PyModel) -> ColumnSource<'_> {
    match &m.spec {
        Some(spec @ squeal::source::ModelSpec::Example { .. }) => ColumnSource::Spec(spec),
        _ => ColumnSource::Model(&m.model),
    }
}

/// The whole map of `request` (`map.json`).
#[pyfunction]
#[pyo3(signature = (model, request, progress=None))]
pub fn map_run(
    py: Python<'_>,
    model: &PyModel,
    request: &str,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    let req: MapRequest = parse("map", request)?;
    let file = run(py, progress, |hear| {
        run_map(column_source(model), &model.source, &req, hear)
    })?
    .map_err(map_error)?;
    json(&file)
}

/// One column of the map of `request`: its point files written; returns
/// the points (JSON list, without coefficients).
#[pyfunction]
#[pyo3(signature = (model, request, column, progress=None))]
pub fn map_column(
    py: Python<'_>,
    model: &PyModel,
    request: &str,
    column: usize,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    let req: MapRequest = parse("map", request)?;
    let points = run(py, progress, |hear| {
        solve_column(column_source(model), &model.source, &req, column, hear)
    })?
    .map_err(map_error)?;
    json(&points)
}

/// `map.json` and the figures from the point files of `request`'s columns.
#[pyfunction]
pub fn map_gather(model_source: &str, request: &str, wall_time_s: f64) -> PyResult<String> {
    let req: MapRequest = parse("map", request)?;
    json(&gather_map(model_source, &req, wall_time_s).map_err(map_error)?)
}
