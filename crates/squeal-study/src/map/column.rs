//! One column of a map: the μ sweep by continuation at one value of the
//! second parameter, each point written as it is solved.

use squeal_core::model::Model;
use squeal_hb::continuation::{step, Previous};

use super::measures::{dominant_frequency, point_peak, propensity};
use super::{point_key, point_path, ColumnSource, MapError, MapParameter, MapRequest};
use crate::results::{MapPointFile, SweepPointFile};
use crate::source::{example, ModelSpec};
use crate::sweep::{point, predictor, status_word};

/// The model of the column at `value` of `parameter`.
fn column_model(
    source: ColumnSource,
    parameter: &MapParameter,
    value: f64,
    progress: &mut dyn FnMut(&str),
) -> Result<Model, MapError> {
    let failed = |source| MapError::Model {
        parameter: parameter.name().into(),
        value,
        source: Box::new(source),
    };
    match (parameter, source) {
        (MapParameter::LoadScale, ColumnSource::Model(m)) => Ok(scaled(m, value)),
        (MapParameter::LoadScale, ColumnSource::Spec(spec)) => {
            Ok(scaled(&spec.load(progress).map_err(failed)?, value))
        }
        (MapParameter::Field(f), ColumnSource::Spec(ModelSpec::Example { name, set })) => {
            let mut set = set.clone();
            set.push(format!("{f}={value:?}"));
            example(name, &set, progress).map_err(failed)
        }
        (MapParameter::Field(f), source) => Err(MapError::NoFields {
            name: f.clone(),
            what: match source {
                ColumnSource::Spec(spec) => spec.describe(),
                ColumnSource::Model(m) => format!("the model `{}` (given as matrices)", m.name),
            },
        }),
    }
}

/// `model` with every static load multiplied by `scale`.
fn scaled(model: &Model, scale: f64) -> Model {
    let mut m = model.clone();
    for (_, v) in &mut m.load {
        *v *= scale;
    }
    m
}

/// The point file at `path` if it is of this map (same key, column and μ).
fn reusable(path: &std::path::Path, key: &str, column: usize, mu: f64) -> Option<MapPointFile> {
    MapPointFile::read(path)
        .ok()
        .filter(|p| p.point.key == key && p.column == column && p.point.mu == mu)
}

/// The column's model and the CEA's propensity along μ, made when the first
/// point that is not reused needs them.
struct Column {
    model: Model,
    propensity: Vec<f64>,
}

/// Solves column `column` of `req` on `source` (described as `model_name`)
/// by continuation along μ and writes its point files; with `req.resume`,
/// points already written by the same map are reused (and the column's
/// model is not even built when all are). Returns the points without their
/// coefficients.
pub fn solve_column(
    source: ColumnSource,
    model_name: &str,
    req: &MapRequest,
    column: usize,
    progress: &mut dyn FnMut(&str),
) -> Result<Vec<MapPointFile>, MapError> {
    req.check()?;
    let value = *req.values.get(column).ok_or_else(|| {
        MapError::Request(format!(
            "column {column} is not one of the {} values",
            req.values.len()
        ))
    })?;
    let name = req.parameter.name();
    let key = point_key(model_name, &req.parameter, value, &req.settings);
    let mut built: Option<Column> = None;
    let mut prev: Option<Previous> = None;
    let mut points = Vec::with_capacity(req.mu.len());
    for (i, &mu) in req.mu.iter().enumerate() {
        let path = point_path(&req.out, column, i);
        if let Some(pt) = req.resume.then(|| reusable(&path, &key, column, mu)).flatten() {
            progress(&format!("{name} = {value}, μ = {mu}: finished before, reused"));
            prev = predictor(&pt.point);
            points.push(without_coefficients(pt));
            continue;
        }
        if built.is_none() {
            let model = column_model(source, &req.parameter, value, progress)?;
            let propensity = propensity(&model, &req.mu);
            crate::results::create_dir(&req.out.join("points"))?;
            built = Some(Column { model, propensity });
        }
        let col = built.as_ref().expect("built above");
        progress(&format!(
            "{name} = {value}, μ = {mu} ({}/{})",
            i + 1,
            req.mu.len()
        ));
        let st = step(&col.model, mu, &req.settings, prev.as_ref(), progress);
        let pt = point(&col.model, &key, i, mu, &st);
        prev = st.predictor();
        let mp = MapPointFile {
            column,
            value,
            peak_contact_m: point_peak(&col.model, &pt),
            dominant_hz: dominant_frequency(&pt),
            propensity_percent: col.propensity[i],
            point: pt,
        };
        progress(&format!(
            "  {}: p = {}, peak contact {:.3e} m, dominant {:.1} Hz",
            status_word(mp.point.status),
            mp.point.p,
            mp.peak_contact_m,
            mp.dominant_hz
        ));
        mp.write(&path)?;
        points.push(without_coefficients(mp));
    }
    Ok(points)
}

/// The point as `map.json` holds it.
fn without_coefficients(pt: MapPointFile) -> MapPointFile {
    MapPointFile {
        point: SweepPointFile {
            coefficients: None,
            ..pt.point
        },
        ..pt
    }
}
