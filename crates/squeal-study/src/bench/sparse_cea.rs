//! B6: the CEA of a large model.
//!
//! - The reduced brake grown to 10 000 dofs by generated Craig–Bampton modes
//!   above its band (`squeal_fe::brake::with_extra_modes`), swept over 21 μ by
//!   the sparse CEA (target: under a minute), beside the dense path's cost at
//!   the measured LU rate;
//! - one CEA of the built-in brake on a coarser mesh without its reduction
//!   (`squeal_fe::brake::unreduced`: every free FE dof of pad and disc, about
//!   11 000);
//! - the reduced brake (158 dofs) and the brake grown to 600 dofs swept by the
//!   dense and by the sparse CEA over the same band, whose Hopf points must
//!   agree.

use std::time::Instant;

use faer::linalg::solvers::Solve;
use faer::{c64, Col};
use serde::{Deserialize, Serialize};
use squeal_core::model::Model;
use squeal_stability::bordered_lu::BorderedLu;
use squeal_stability::quadratic_eigen::shifted;
use squeal_stability::sparse_cea::{BandOptions, SparseModel};
use squeal_stability::sweep::CeaSolver;
use squeal_stability::{sweep, SweepOptions, SweepResult};

use super::BenchError;

/// The band of B6 \[Hz\]: the brake's two unstable modes and the modes around them.
pub const FMAX_HZ: f64 = 1600.0;

/// The case overrides of B6's large model: the built-in brake on a coarser
/// mesh, whose unreduced FE model has about 11 000 dofs.
pub const COARSE_MESH: [&str; 3] = [
    "mesh.disc_thickness=1",
    "mesh.pad_thickness=1",
    "mesh.disc_angular_coarsening=1.5",
];

/// The size of B6's large reduced model.
pub const LARGE_DOFS: usize = 10_000;

/// The size at which B6 times faer's sparse LU against the bordered LU (the
/// plain LU of a grown brake fills in completely: at 10 000 dofs it would take
/// minutes).
pub const LU_DOFS: usize = 2000;

/// The target of the large model's sweep \[s\].
pub const TARGET_S: f64 = 60.0;

/// The μ grid of B6: 21 values.
pub fn grid() -> Vec<f64> {
    (0..21).map(|k| 0.2 + 0.01 * k as f64).collect()
}

/// A Hopf point as (μ, f \[Hz\]).
type HopfAt = (f64, f64);

/// One sweep's cost and result.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CeaRun {
    pub dofs: usize,
    pub solver: String,
    pub wall_time_s: f64,
    /// CEA evaluations (grid, sub-steps, Hopf bisection).
    pub evaluations: usize,
    pub wall_per_evaluation_s: f64,
    /// Modes in the band at the first μ.
    pub modes_in_band: usize,
    /// (μ, f \[Hz\]) of every Hopf point.
    pub hopf: Vec<(f64, f64)>,
}

/// One factorization of P(σ) = σ²M + σD + K by faer's sparse LU and by the
/// bordered LU that replaces it, and the solves' agreement.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LuComparison {
    pub dofs: usize,
    /// Rows and columns in the bordered LU's dense border.
    pub border: usize,
    pub sparse_lu_s: f64,
    pub bordered_lu_s: f64,
    /// ‖x_bordered − x_sparse‖ / ‖x_sparse‖ for one right-hand side.
    pub solution_difference: f64,
}

/// B6.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SparseCeaBench {
    pub fmax_hz: f64,
    pub grid: Vec<f64>,
    /// The brake grown to [`LARGE_DOFS`], sparse CEA over the grid.
    pub large: CeaRun,
    /// The unreduced coarse brake, one sparse CEA (at the grid's first μ).
    pub unreduced: CeaRun,
    /// The factorization of P(σ) of the brake grown to [`LU_DOFS`].
    pub lu: LuComparison,
    /// Dense against sparse on the reduced brake and on the brake grown to 600 dofs.
    pub pairs: Vec<DenseSparse>,
    /// The dense first-order eigenproblem of the large model at the measured
    /// dense-LU rate: about 25 (2n)³ flops (Hessenberg reduction and QR
    /// iterations) per CEA evaluation, times its evaluations \[s\].
    pub large_dense_estimate_s: f64,
}

/// One model by both paths.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct DenseSparse {
    pub dense: CeaRun,
    pub sparse: CeaRun,
    /// Largest |Δμ| between the Hopf points of the two (none when they found
    /// different numbers of them).
    pub hopf_difference: Option<f64>,
    /// Largest relative difference of the Hopf frequencies.
    pub hopf_frequency_difference: Option<f64>,
}

fn run(model: &Model, solver: CeaSolver, grid: Vec<f64>, name: &str) -> Result<CeaRun, BenchError> {
    let opt = SweepOptions {
        solver: solver.clone(),
        ..SweepOptions::new(grid)
    };
    let t0 = Instant::now();
    let r: SweepResult = sweep(model, &opt, &mut |_, _| {}).map_err(|e| BenchError::Part {
        name: "B6",
        message: format!("{name}: {e}"),
    })?;
    let wall = t0.elapsed().as_secs_f64();
    let in_band = r
        .modes
        .iter()
        .filter(|b| b.frequency_hz.first().is_some_and(|f| *f <= FMAX_HZ))
        .count();
    Ok(CeaRun {
        dofs: model.dofs(),
        solver: match solver {
            CeaSolver::Dense => "dense".into(),
            CeaSolver::Sparse(_) => "sparse".into(),
        },
        wall_time_s: wall,
        evaluations: r.evaluations,
        wall_per_evaluation_s: wall / r.evaluations.max(1) as f64,
        modes_in_band: in_band,
        hopf: r.hopf.iter().map(|h| (h.mu, h.frequency_hz)).collect(),
    })
}

fn pair(model: &Model, band: &CeaSolver) -> Result<DenseSparse, BenchError> {
    let dense = run(model, CeaSolver::Dense, grid(), "dense")?;
    let sparse = run(model, band.clone(), grid(), "sparse")?;
    let same = dense.hopf.len() == sparse.hopf.len();
    let worst = |f: &dyn Fn(&HopfAt, &HopfAt) -> f64| {
        same.then(|| {
            dense
                .hopf
                .iter()
                .zip(&sparse.hopf)
                .map(|(a, b)| f(a, b))
                .fold(0.0, f64::max)
        })
    };
    Ok(DenseSparse {
        hopf_difference: worst(&|a, b| (a.0 - b.0).abs()),
        hopf_frequency_difference: worst(&|a, b| (a.1 - b.1).abs() / a.1),
        dense,
        sparse,
    })
}

/// Runs B6 on the built brake `build` and the brake `coarse` built on the
/// coarse mesh of [`COARSE_MESH`]; `lu_rate` is the dense-LU rate \[flop/s\].
pub fn run_b6(
    build: &squeal_fe::brake::BrakeBuild,
    coarse: &squeal_fe::brake::BrakeBuild,
    lu_rate: f64,
    progress: &mut dyn FnMut(&str),
) -> Result<SparseCeaBench, BenchError> {
    let band = CeaSolver::Sparse(BandOptions::new(FMAX_HZ));
    let model = squeal_fe::brake::with_extra_modes(build, LARGE_DOFS);
    progress(&format!(
        "B6: the brake grown to {} dofs, sparse CEA over {} μ",
        model.dofs(),
        grid().len()
    ));
    let large = run(&model, band.clone(), grid(), "large, sparse")?;
    drop(model);
    let model = squeal_fe::brake::unreduced(coarse);
    progress(&format!(
        "B6: the unreduced coarse brake, {} dofs, one sparse CEA",
        model.dofs()
    ));
    let unreduced = run(&model, band.clone(), grid()[..1].to_vec(), "unreduced, sparse")?;
    drop(model);
    progress(&format!(
        "B6: one LU of σ²M + σD + K at {LU_DOFS} dofs, sparse and bordered"
    ));
    let lu = compare_lu(&squeal_fe::brake::with_extra_modes(build, LU_DOFS))?;
    let mut pairs = Vec::new();
    for dofs in [build.model.dofs(), 600] {
        progress(&format!(
            "B6: the brake at {dofs} dofs, dense and sparse CEA over {} μ",
            grid().len()
        ));
        pairs.push(pair(&squeal_fe::brake::with_extra_modes(build, dofs), &band)?);
    }

    let n = 2.0 * large.dofs as f64;
    Ok(SparseCeaBench {
        fmax_hz: FMAX_HZ,
        grid: grid(),
        large_dense_estimate_s: 25.0 * n * n * n / lu_rate * large.evaluations as f64,
        large,
        unreduced,
        lu,
        pairs,
    })
}

/// Times one factorization of P(σ) at σ = i·2π·f_max/2 both ways.
fn compare_lu(model: &Model) -> Result<LuComparison, BenchError> {
    let fail = |message: String| BenchError::Part { name: "B6", message };
    let sm = SparseModel::new(model).map_err(|e| fail(e.to_string()))?;
    let sigma = c64::new(0.0, std::f64::consts::PI * FMAX_HZ);
    let n = sm.dofs();
    let p = shifted(
        sm.mass.as_ref(),
        sm.damping.as_ref(),
        sm.stiffness.as_ref(),
        sigma,
    )
    .map_err(|e| fail(e.to_string()))?;
    let b = Col::<c64>::from_fn(n, |i| c64::new(1.0 + (i % 7) as f64, -((i % 3) as f64)));
    let t0 = Instant::now();
    let plain = p.sp_lu().map_err(|e| fail(e.to_string()))?;
    let sparse_lu_s = t0.elapsed().as_secs_f64();
    let x_plain = plain.solve(&b);
    let t0 = Instant::now();
    let bordered = BorderedLu::new(p.as_ref()).map_err(|e| fail(e.to_string()))?;
    let bordered_lu_s = t0.elapsed().as_secs_f64();
    let mut x = b.iter().copied().collect::<Vec<_>>();
    bordered.solve_in_place(&mut x);
    let diff = Col::<c64>::from_fn(n, |i| x[i] - x_plain[i]);
    Ok(LuComparison {
        dofs: n,
        border: bordered.border_len(),
        sparse_lu_s,
        bordered_lu_s,
        solution_difference: diff.norm_l2() / x_plain.norm_l2(),
    })
}

/// B6's rows of the bench table.
pub fn table(b: &SparseCeaBench) -> String {
    let l = &b.large;
    let mut t = format!(
        "| B6 sparse CEA, brake grown to {} dofs, {} μ, band 0–{} Hz | {:.1} s ({} CEAs, {:.2} s each; target < {TARGET_S} s: {}) | dense estimate / sparse = {:.0} |\n",
        l.dofs,
        b.grid.len(),
        b.fmax_hz,
        l.wall_time_s,
        l.evaluations,
        l.wall_per_evaluation_s,
        if l.wall_time_s < TARGET_S { "met" } else { "not met" },
        b.large_dense_estimate_s / l.wall_time_s,
    );
    let u = &b.unreduced;
    t += &format!(
        "| B6 one sparse CEA, unreduced coarse brake, {} dofs | {:.1} s, {} modes in the band | |\n",
        u.dofs, u.wall_time_s, u.modes_in_band
    );
    let lu = &b.lu;
    t += &format!(
        "| B6 one LU of σ²M + σD + K, {} dofs (border {}) | sparse LU {:.2} s, bordered {:.3} s, solutions differ by {:.1e} | sparse / bordered = {:.0} |\n",
        lu.dofs, lu.border, lu.sparse_lu_s, lu.bordered_lu_s, lu.solution_difference, lu.sparse_lu_s / lu.bordered_lu_s
    );
    for p in &b.pairs {
        t += &format!(
            "| B6 dense vs sparse, {} dofs | {:.1} s vs {:.1} s; Hopf μ differ by {} | dense / sparse = {:.2} |\n",
            p.dense.dofs,
            p.dense.wall_time_s,
            p.sparse.wall_time_s,
            p.hopf_difference.map_or("(different counts)".to_string(), |d| format!("{d:.1e}")),
            p.dense.wall_time_s / p.sparse.wall_time_s,
        );
    }
    t
}
