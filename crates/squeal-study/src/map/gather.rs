//! `map.json`, `map.csv` and the map's figure from the point files of the
//! request's columns, wherever and whenever they were solved.

use std::path::Path;

use super::figure::map_figure;
use super::{point_key, point_path, MapError, MapRequest};
use crate::results::{write_csv, MapFile, MapPointFile, PointStatus, ResultFileError, VERSION};

/// Reads the point files of the request's columns (those of this map: same
/// model, value and settings) and writes `map.json`, `map.csv` and
/// `map.png/.svg` into `req.out`. Points without a file are counted as
/// missing. `wall_time_s` is what the caller spent on the map.
pub fn gather_map(model_name: &str, req: &MapRequest, wall_time_s: f64) -> Result<MapFile, MapError> {
    req.check()?;
    let mut points = Vec::new();
    let mut missing = 0;
    for column in req.columns() {
        let key = point_key(model_name, &req.parameter, req.values[column], &req.settings);
        for (i, &mu) in req.mu.iter().enumerate() {
            let path = point_path(&req.out, column, i);
            match MapPointFile::read(&path) {
                Ok(pt) if pt.point.key == key && pt.column == column && pt.point.mu == mu => {
                    points.push(MapPointFile {
                        point: crate::results::SweepPointFile {
                            coefficients: None,
                            ..pt.point
                        },
                        ..pt
                    });
                }
                Ok(_) => missing += 1,
                Err(ResultFileError::Read { .. }) => missing += 1,
                Err(e) => return Err(e.into()),
            }
        }
    }
    let count = |s: PointStatus| points.iter().filter(|p| p.point.status == s).count();
    let file = MapFile {
        squeal_version: VERSION.into(),
        command: "map".into(),
        model: model_name.into(),
        parameter: req.parameter.name().into(),
        values: req.values.clone(),
        mu: req.mu.clone(),
        shard: req.shard.map(|s| s.label()),
        solved: count(PointStatus::Solved),
        failed: count(PointStatus::Failed),
        missing,
        points,
        wall_time_s,
    };
    file.write(&req.out.join("map.json"))?;
    write_table(&req.out.join("map.csv"), &file)?;
    let stem = req.out.join("map");
    map_figure(&stem, &file).map_err(|source| ResultFileError::Figure { path: stem, source })?;
    Ok(file)
}

/// `map.csv`: one row per point.
fn write_table(path: &Path, map: &MapFile) -> Result<(), ResultFileError> {
    let pmax = map.points.iter().map(|p| p.point.p).max().unwrap_or(0).max(1);
    let mut header: Vec<String> = [
        map.parameter.as_str(),
        "mu",
        "solved",
        "p",
        "unstable_modes",
        "peak_contact_m",
        "dominant_hz",
        "propensity_percent",
        "energy_j",
    ]
    .map(String::from)
    .to_vec();
    header.extend((1..=pmax).map(|j| format!("f{j}_hz")));
    let rows: Vec<Vec<f64>> = map
        .points
        .iter()
        .map(|m| {
            let p = &m.point;
            let mut r = vec![
                m.value,
                p.mu,
                f64::from(u8::from(p.solved())),
                p.p as f64,
                p.unstable_modes as f64,
                m.peak_contact_m,
                m.dominant_hz,
                m.propensity_percent,
                p.energy_j,
            ];
            r.extend((0..pmax).map(|j| p.frequencies_hz.get(j).copied().unwrap_or(f64::NAN)));
            r
        })
        .collect();
    write_csv(path, &header, &rows)
}
