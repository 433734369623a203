//! The GCHBM steady state along a μ grid by continuation (§5.3 of the
//! paper), one file per point: each point is written (atomically) as soon as
//! it is finished, a resumed sweep reuses the finished points of an
//! interrupted one, and shards of the grid can be solved apart (a batch
//! scheduler's array jobs) and merged by resuming on the shared folder.

use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use squeal_core::model::Model;
use squeal_hb::continuation::{step, Previous, Step};
use squeal_hb::steady_state::{Settings, SolveErrorKind, WarmStart};

use crate::report::plot::{save, Color, Figure, LineStyle, Panel, Series};
use crate::results::{write_csv, PointStatus, ResultFileError, SweepFile, SweepPointFile, VERSION};

/// The I-th of N contiguous parts of a grid (1 ≤ I ≤ N).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

/// A shard text that is not one of the grid.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{text}: give I/N with 1 ≤ I ≤ N ≤ the grid's {points} points, e.g. 2/4")]
pub struct ShardError {
    pub text: String,
    pub points: usize,
}

impl Shard {
    /// Parses "I/N" for a grid of `points` points.
    pub fn parse(text: &str, points: usize) -> Result<Shard, ShardError> {
        let bad = || ShardError {
            text: text.to_string(),
            points,
        };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if index == 0 || count == 0 || index > count || count > points {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// The grid indices of this shard of `len` points: parts whose sizes
    /// differ by at most one.
    pub fn range(&self, len: usize) -> Range<usize> {
        (self.index - 1) * len / self.count..self.index * len / self.count
    }

    /// "I/N".
    pub fn label(&self) -> String {
        format!("{}/{}", self.index, self.count)
    }
}

/// A sweep: the grid, the solver settings, where the points go, whether
/// finished points are reused, and which shard is solved.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepRequest {
    pub grid: Vec<f64>,
    pub settings: Settings,
    /// Output folder: points/NNN.json, sweep.json, sweep.csv, sweep.png/.svg.
    pub out: PathBuf,
    pub resume: bool,
    pub shard: Option<Shard>,
}

/// The key that a resumed sweep matches point files by: the model and the
/// settings.
pub fn sweep_key(model_name: &str, settings: &Settings) -> String {
    format!("{model_name} | {settings:?}")
}

/// Runs the sweep of `req` on `model` (described as `model_name`): the point
/// files, `sweep.json`, `sweep.csv` and the figure of the fundamentals and
/// the energy versus μ (Fig. 19). `progress` receives the solver's lines and
/// one line per point. Failed points are results too (`SweepFile::failed`).
pub fn run_sweep(
    model: &Model,
    model_name: &str,
    req: &SweepRequest,
    progress: &mut dyn FnMut(&str),
) -> Result<SweepFile, ResultFileError> {
    let grid = &req.grid;
    let range = req.shard.map_or(0..grid.len(), |s| s.range(grid.len()));
    let key = sweep_key(model_name, &req.settings);
    let dir = req.out.join("points");
    crate::results::create_dir(&dir)?;
    let clock = std::time::Instant::now();
    let mut points: Vec<SweepPointFile> = Vec::with_capacity(grid.len());
    let mut prev: Option<Previous> = None;
    for (i, &mu) in grid.iter().enumerate() {
        if !range.contains(&i) {
            continue; // another shard's (so a shard's first point starts afresh)
        }
        let path = point_path(&req.out, i);
        if let Some(pt) = req.resume.then(|| reusable(&path, &key, mu)).flatten() {
            progress(&format!("μ = {mu}: finished before, reused"));
            prev = predictor(&pt);
            points.push(SweepPointFile {
                coefficients: None,
                ..pt
            });
            continue;
        }
        progress(&format!("μ = {mu} ({}/{})", i + 1, grid.len()));
        let st = step(model, mu, &req.settings, prev.as_ref(), progress);
        let pt = point(model, &key, i, mu, &st);
        prev = st.predictor();
        progress(&format!(
            "  {}: p = {}, f = {:?} Hz{}",
            status_word(pt.status),
            pt.p,
            pt.frequencies_hz
                .iter()
                .map(|f| (f * 1e4).round() / 1e4)
                .collect::<Vec<_>>(),
            if pt.warm { " (from the previous point)" } else { "" }
        ));
        pt.write(&path)?;
        points.push(SweepPointFile {
            coefficients: None,
            ..pt
        });
    }
    let summary = summary(
        model_name,
        &key,
        req,
        grid.len(),
        points,
        clock.elapsed().as_secs_f64(),
    );
    summary.write(&req.out.join("sweep.json"))?;
    write_table(&req.out.join("sweep.csv"), &summary.points)?;
    let stem = req.out.join("sweep");
    figure(&stem, &summary.points).map_err(|source| ResultFileError::Figure { path: stem, source })?;
    Ok(summary)
}

/// Where point `index` of a sweep in `out` is written.
pub fn point_path(out: &Path, index: usize) -> PathBuf {
    out.join("points").join(format!("{index:03}.json"))
}

/// The point file at `path` if it is of this sweep (same key and μ).
fn reusable(path: &Path, key: &str, mu: f64) -> Option<SweepPointFile> {
    SweepPointFile::read(path)
        .ok()
        .filter(|p| p.key == key && p.mu == mu)
}

/// The predictor that a reused point hands to the next.
pub(crate) fn predictor(pt: &SweepPointFile) -> Option<Previous> {
    match (&pt.coefficients, pt.status) {
        (Some(c), PointStatus::Solved) => Some(Previous {
            warm: WarmStart {
                coefficients: c.clone(),
                frequencies_hz: pt.frequencies_hz.clone(),
                n_tau: pt.n_tau,
            },
            unstable_modes: pt.unstable_modes,
        }),
        _ => None,
    }
}

pub(crate) fn status_word(s: PointStatus) -> &'static str {
    match s {
        PointStatus::Solved => "solved",
        PointStatus::StableEquilibrium => "stable equilibrium",
        PointStatus::Failed => "failed",
    }
}

/// The point file of continuation step `st` at grid index `index`.
pub(crate) fn point(model: &Model, key: &str, index: usize, mu: f64, st: &Step) -> SweepPointFile {
    let restart_reason = st.restart.as_ref().map(|r| r.to_string());
    match &st.result {
        Ok(ss) => {
            let w = &ss.solution.omega;
            SweepPointFile {
                squeal_version: VERSION.into(),
                key: key.into(),
                index,
                mu,
                status: if ss.is_valid() {
                    PointStatus::Solved
                } else {
                    PointStatus::Failed
                },
                warm: st.warm,
                restart_reason,
                p: ss.p,
                n_tau: ss.n_tau,
                unstable_modes: ss.unstable_modes,
                frequencies_hz: ss.frequencies_hz(),
                iterations: ss.solution.iterations,
                j1: ss.solution.j1,
                j2: ss.solution.j2,
                energy_j: ss.coefficients.mean_kinetic_energy(w, &model.mass.to_dense()),
                fundamental_amplitudes: ss.coefficients.fundamental_amplitudes(),
                floquet_stable: ss.stability.as_ref().and_then(|f| f.reported_stability(ss.p)),
                floquet_max_real: ss.stability.as_ref().map(|f| f.max_real),
                floquet_bar: ss.stability.as_ref().map(|f| f.growth_bar() / f.period),
                floquet_growing_hz: ss.stability.as_ref().and_then(|f| f.growing_frequency_hz),
                selection: ss.selection.clone(),
                // A failed point says why it failed (a fundamental that
                // vanished, a grid that does not resolve it), not the
                // solver's own "converged".
                diagnosis: if ss.is_valid() {
                    ss.solution.diagnosis.clone()
                } else {
                    ss.diagnosis()
                },
                wall_time_s: ss.wall_time_s,
                coefficients: Some(ss.coefficients.clone()),
            }
        }
        Err(e) => SweepPointFile {
            squeal_version: VERSION.into(),
            key: key.into(),
            index,
            mu,
            status: match e.kind() {
                SolveErrorKind::Stable => PointStatus::StableEquilibrium,
                _ => PointStatus::Failed,
            },
            warm: false,
            restart_reason,
            p: 0,
            n_tau: 0,
            unstable_modes: 0,
            frequencies_hz: Vec::new(),
            iterations: 0,
            j1: f64::NAN,
            j2: f64::NAN,
            energy_j: 0.0,
            fundamental_amplitudes: Vec::new(),
            floquet_stable: None,
            floquet_max_real: None,
            floquet_bar: None,
            floquet_growing_hz: None,
            selection: String::new(),
            diagnosis: e.to_string(),
            wall_time_s: 0.0,
            coefficients: None,
        },
    }
}

/// `sweep.json` of the points of this run.
fn summary(
    model_name: &str,
    key: &str,
    req: &SweepRequest,
    grid_points: usize,
    points: Vec<SweepPointFile>,
    wall_time_s: f64,
) -> SweepFile {
    let count = |s: PointStatus| points.iter().filter(|p| p.status == s).count();
    SweepFile {
        squeal_version: VERSION.into(),
        command: "sweep".into(),
        model: model_name.into(),
        key: key.into(),
        shard: req.shard.map(|s| s.label()),
        grid_points,
        solved: count(PointStatus::Solved),
        failed: count(PointStatus::Failed),
        warm_starts: points.iter().filter(|p| p.warm).count(),
        points,
        wall_time_s,
    }
}

/// `sweep.csv`: μ, p, the fundamentals, the energy, solved and warm per point.
fn write_table(path: &Path, points: &[SweepPointFile]) -> Result<(), ResultFileError> {
    let pmax = points.iter().map(|p| p.p).max().unwrap_or(0).max(1);
    let mut header = vec!["mu".to_string(), "p".to_string()];
    header.extend((1..=pmax).map(|j| format!("f{j}_hz")));
    header.extend(["energy_j".into(), "solved".into(), "warm".into()]);
    let rows: Vec<Vec<f64>> = points
        .iter()
        .map(|p| {
            let mut r = vec![p.mu, p.p as f64];
            r.extend((0..pmax).map(|j| p.frequencies_hz.get(j).copied().unwrap_or(f64::NAN)));
            r.extend([
                p.energy_j,
                f64::from(u8::from(p.solved())),
                f64::from(u8::from(p.warm)),
            ]);
            r
        })
        .collect();
    write_csv(path, &header, &rows)
}

/// Fundamentals vs μ (the paper's Fig. 19 a, b) and the energy vs μ (Fig. 19 c).
fn figure(stem: &Path, points: &[SweepPointFile]) -> anyhow::Result<()> {
    let pmax = points.iter().map(|p| p.p).max().unwrap_or(0).max(1);
    let solved: Vec<&SweepPointFile> = points.iter().filter(|p| p.solved()).collect();
    let mut pf = Panel::new("Fundamental frequencies of the steady state", "μ", "f [Hz]");
    let mut colour = 0;
    for p in 1..=pmax {
        for j in 0..p {
            let (x, y): (Vec<f64>, Vec<f64>) = solved
                .iter()
                .filter(|pt| pt.p == p)
                .filter_map(|pt| pt.frequencies_hz.get(j).map(|f| (pt.mu, *f)))
                .unzip();
            if !x.is_empty() {
                let label = if p == 1 {
                    "periodic (p = 1)".to_string()
                } else {
                    format!("p = {p}: f{}", j + 1)
                };
                pf.series.push(
                    Series::new(x, y)
                        .label(label)
                        .color(Color::Palette(colour))
                        .style(LineStyle::Markers)
                        .width(3),
                );
                colour += 1;
            }
        }
    }
    let mut pe = Panel::new("Time-averaged kinetic energy", "μ", "E [J]");
    let (x, y): (Vec<f64>, Vec<f64>) = solved
        .iter()
        .filter(|p| p.energy_j > 0.0)
        .map(|p| (p.mu, p.energy_j))
        .unzip();
    pe.log_y = true;
    if !x.is_empty() {
        pe.series
            .push(Series::new(x, y).style(LineStyle::Markers).width(3));
    }
    save(&Figure::stacked(vec![pf, pe], 900, 340), stem)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cover_the_grid_in_contiguous_parts() {
        let parts: Vec<Range<usize>> = (1..=3).map(|i| Shard { index: i, count: 3 }.range(10)).collect();
        assert_eq!(parts, vec![0..3, 3..6, 6..10]);
        assert_eq!(Shard::parse("2/4", 6).unwrap(), Shard { index: 2, count: 4 });
        for bad in ["0/2", "3/2", "1/7", "a/2", "2"] {
            let e = Shard::parse(bad, 6).unwrap_err();
            assert!(e.to_string().starts_with(bad), "{e}");
        }
    }
}
