//! The benchmark figures, written beside `bench.json` for the parts that ran:
//! B3's cost per step on each Newton path and thread count, the dense LU on
//! two threads over one by size, B5's wall time against the unknowns, and
//! B6's time per CEA against the dofs on the dense and the sparse path.

use std::path::{Path, PathBuf};

use squeal_time::generalized_alpha::NewtonSystem;

use super::limit::LuThreads;
use super::scaling::Scaling;
use super::sparse_cea::SparseCeaBench;
use super::time_step::TimeBench;
use super::BenchFile;
use crate::report::plot::{save, Color, Figure, LineStyle, Panel, Series};

/// Writes every figure `f` has the data for into `dir` (PNG and SVG each).
pub fn write_figures(f: &BenchFile, dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    let mut put = |fig: Figure, stem: &str| -> anyhow::Result<()> {
        out.extend(save(&fig, &dir.join(stem))?);
        Ok(())
    };
    if let Some(b3) = &f.b3_time_integration {
        put(time_step_figure(b3), "b3_time_step")?;
    }
    if !f.lu_threads.is_empty() {
        put(lu_threads_figure(&f.lu_threads), "lu_threads")?;
    }
    if let Some(b5) = &f.b5_scaling {
        put(scaling_figure(b5), "b5_scaling")?;
    }
    if let Some(b6) = &f.b6_sparse_cea {
        put(sparse_cea_figure(b6), "b6_sparse_cea")?;
    }
    Ok(out)
}

/// B3: µs per implicit step against the thread count, one series per path.
pub fn time_step_figure(b: &TimeBench) -> Figure {
    let mut panel = Panel::new(
        "B3: one implicit step of the brake, on its steady state",
        "threads",
        "µs per step",
    );
    panel.hline = Some(0.0);
    for (i, (newton, name)) in [
        (NewtonSystem::Condensed, "condensed Newton"),
        (NewtonSystem::Full, "full Newton"),
    ]
    .into_iter()
    .enumerate()
    {
        let runs: Vec<_> = b.stretch.iter().filter(|p| p.newton == newton).collect();
        panel.series.push(
            Series::new(
                runs.iter().map(|p| p.threads as f64).collect(),
                runs.iter().map(|p| 1e6 * p.per_step_s).collect(),
            )
            .label(name)
            .color(Color::Palette(i))
            .style(LineStyle::Markers)
            .width(5),
        );
    }
    Figure::stacked(vec![panel], 800, 360)
}

/// The dense LU's time on two threads over one, by size.
pub fn lu_threads_figure(rows: &[LuThreads]) -> Figure {
    let mut panel = Panel::new(
        "Dense LU with partial pivoting: time on two threads over one",
        "rows n",
        "time ratio",
    );
    panel.hline = Some(1.0);
    panel.series.push(
        Series::new(
            rows.iter().map(|r| r.n as f64).collect(),
            rows.iter().map(|r| r.threads_s / r.one_thread_s).collect(),
        )
        .label("2 threads / 1 thread")
        .width(2),
    );
    panel.series.push(
        Series::new(
            rows.iter().map(|r| r.n as f64).collect(),
            rows.iter().map(|r| r.threads_s / r.one_thread_s).collect(),
        )
        .style(LineStyle::Markers)
        .width(4),
    );
    Figure::stacked(vec![panel], 800, 360)
}

/// B5: wall time against the unknowns (both logarithmic), one series per p.
pub fn scaling_figure(s: &Scaling) -> Figure {
    let mut panel = Panel::new(
        "B5: GCHBM on generated pad chains, solved points",
        "log10 unknowns",
        "wall time [s]",
    );
    panel.log_y = true;
    for p in 1..=3 {
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .filter(|q| q.p == p && q.outcome == "solved")
            .filter_map(|q| q.wall_time_s.map(|w| ((q.unknowns as f64).log10(), w)))
            .collect();
        if pts.is_empty() {
            continue;
        }
        panel.series.push(
            Series::new(
                pts.iter().map(|q| q.0).collect(),
                pts.iter().map(|q| q.1).collect(),
            )
            .label(format!("p = {p}"))
            .color(Color::Palette(p - 1))
            .style(LineStyle::Markers)
            .width(5),
        );
    }
    Figure::stacked(vec![panel], 800, 360)
}

/// B6: seconds per CEA against the dofs: the dense runs, the sparse runs, and
/// the dense path's estimate for the large model.
pub fn sparse_cea_figure(b: &SparseCeaBench) -> Figure {
    let mut panel = Panel::new(
        "B6: one CEA (statics and modes), dense and sparse",
        "log10 dofs",
        "seconds per CEA",
    );
    panel.log_y = true;
    let x = |dofs: usize| (dofs as f64).log10();
    let dense: Vec<(f64, f64)> = b
        .pairs
        .iter()
        .map(|p| (x(p.dense.dofs), p.dense.wall_per_evaluation_s))
        .collect();
    let mut sparse: Vec<(f64, f64)> = b
        .pairs
        .iter()
        .map(|p| (x(p.sparse.dofs), p.sparse.wall_per_evaluation_s))
        .collect();
    sparse.push((x(b.large.dofs), b.large.wall_per_evaluation_s));
    let estimate = b.large_dense_estimate_s / b.large.evaluations.max(1) as f64;
    let series = [
        (dense, "dense, measured", 0),
        (sparse, "sparse, Craig–Bampton models", 1),
        (
            vec![(x(b.large.dofs), estimate)],
            "dense, estimated at the LU rate",
            2,
        ),
        (
            vec![(x(b.unreduced.dofs), b.unreduced.wall_per_evaluation_s)],
            "sparse, unreduced FE model",
            3,
        ),
    ];
    for (pts, label, color) in series {
        panel.series.push(
            Series::new(
                pts.iter().map(|q| q.0).collect(),
                pts.iter().map(|q| q.1).collect(),
            )
            .label(label)
            .color(Color::Palette(color))
            .style(LineStyle::Markers)
            .width(5),
        );
    }
    Figure::stacked(vec![panel], 800, 360)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::scaling::ScalePoint;

    #[test]
    fn figures_hold_the_measured_points() {
        let rows: Vec<LuThreads> = [(64, 1.0, 2.0), (1000, 4.0, 3.0)]
            .iter()
            .map(|&(n, one, two)| LuThreads {
                n,
                threads: 2,
                one_thread_s: one,
                threads_s: two,
                parallel_chosen: n >= 1000,
            })
            .collect();
        let f = lu_threads_figure(&rows);
        assert_eq!(f.panels[0].series[0].x, [64.0, 1000.0]);
        assert_eq!(f.panels[0].series[0].y, [2.0, 0.75]);
        let point = |p, unknowns, outcome: &str| ScalePoint {
            contacts: 9,
            p,
            nh: 3,
            unknowns,
            outcome: outcome.into(),
            wall_time_s: Some(unknowns as f64 / 100.0),
            peak_memory_mib: None,
            iterations: None,
            stage_times: None,
        };
        let s = Scaling {
            points: vec![
                point(1, 100, "solved"),
                point(1, 1000, "solved"),
                point(2, 227, "timeout"),
            ],
            exponent_in_contacts: vec![],
            exponent_in_nh: vec![],
            exponent_in_unknowns: None,
        };
        let f = scaling_figure(&s);
        assert_eq!(f.panels[0].series.len(), 1, "only p = 1 has solved points");
        assert_eq!(f.panels[0].series[0].x, [2.0, 3.0]);
        assert_eq!(f.panels[0].series[0].y, [1.0, 10.0]);
    }

    #[test]
    fn the_sparse_cea_figure_puts_each_run_at_its_dofs() {
        use crate::bench::sparse_cea::{CeaRun, DenseSparse, LuComparison};
        let run = |dofs: usize, solver: &str, per: f64| CeaRun {
            dofs,
            solver: solver.into(),
            wall_time_s: 10.0 * per,
            evaluations: 10,
            wall_per_evaluation_s: per,
            modes_in_band: 14,
            hopf: vec![],
        };
        let b = SparseCeaBench {
            fmax_hz: 1600.0,
            grid: vec![0.2],
            large: run(10_000, "sparse", 2.0),
            unreduced: run(1000, "sparse", 3.0),
            lu: LuComparison {
                dofs: 100,
                border: 1,
                sparse_lu_s: 1.0,
                bordered_lu_s: 0.1,
                solution_difference: 0.0,
            },
            pairs: vec![DenseSparse {
                dense: run(100, "dense", 0.5),
                sparse: run(100, "sparse", 0.25),
                hopf_difference: None,
                hopf_frequency_difference: None,
            }],
            large_dense_estimate_s: 1000.0,
        };
        let f = sparse_cea_figure(&b);
        let s = &f.panels[0].series;
        assert_eq!((s[0].x.clone(), s[0].y.clone()), (vec![2.0], vec![0.5]));
        assert_eq!(
            (s[1].x.clone(), s[1].y.clone()),
            (vec![2.0, 4.0], vec![0.25, 2.0])
        );
        assert_eq!((s[2].x.clone(), s[2].y.clone()), (vec![4.0], vec![100.0]));
        assert_eq!((s[3].x.clone(), s[3].y.clone()), (vec![3.0], vec![3.0]));
    }
}
