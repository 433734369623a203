//! The CEA of a large model: sparse M, D and K, the static equilibrium with a
//! sparse LU of K + J_nl, and the complex modes of eqs. (6)–(8) in the band
//! 0 < f ≤ f_max only, by shift-invert Arnoldi on the quadratic problem
//! ([`quadratic_eigen`](crate::quadratic_eigen)) at shifts spread over the band.
//!
//! The dense CEA finds all 2n eigenvalues of the first-order matrix, O(n³); this
//! path costs a few sparse factorizations of σ²M + σD + K_t per μ and finds
//! every eigenvalue s with 0 < Im s ≤ 2π f_max and |Re s| ≤ `strip`·2π f_max:
//! each shift σ_j returns the eigenvalues nearest it, and the count per shift is
//! raised until the discs |s − σ_j| ≤ r_j (r_j: the distance of the farthest one
//! returned) cover that rectangle.

use faer::sparse::{SparseColMat, Triplet};
use faer::{c64, Mat};
use rayon::prelude::*;

use crate::bordered_lu::BorderedLu;

use crate::cea::{CeaError, ComplexMode, Spectrum};
use crate::quadratic_eigen::eigenvalues_near;
use crate::statics::newton::Stiffness;
use squeal_core::model::{Matrix, Model};
use squeal_core::nonlinear::DofSubset;
use squeal_core::shape::normalizing_factor;

/// Models above this many dofs take the sparse CEA by default.
pub const SPARSE_FROM: usize = 2000;

/// How the band is searched.
#[derive(Clone, Debug, PartialEq)]
pub struct BandOptions {
    /// The band's upper frequency \[Hz\].
    pub fmax_hz: f64,
    /// Shifts spread evenly over the band (at least 2).
    pub shifts: usize,
    /// Half-width of the searched strip as a fraction of 2π f_max.
    pub strip: f64,
}

impl BandOptions {
    pub fn new(fmax_hz: f64) -> Self {
        BandOptions {
            fmax_hz,
            shifts: 2,
            strip: 0.05,
        }
    }
}

/// M, D and K of a model in sparse storage.
pub struct SparseModel {
    pub mass: SparseColMat<usize, f64>,
    pub damping: SparseColMat<usize, f64>,
    pub stiffness: SparseColMat<usize, f64>,
    stiffness_entries: Vec<Triplet<usize, usize, f64>>,
    diagonal_scale: f64,
}

fn entries(m: &Matrix) -> Vec<Triplet<usize, usize, f64>> {
    m.entries().map(|(i, j, v)| Triplet::new(i, j, v)).collect()
}

fn sparse(n: usize, t: &[Triplet<usize, usize, f64>]) -> Result<SparseColMat<usize, f64>, CeaError> {
    SparseColMat::try_new_from_triplets(n, n, t).map_err(|_| CeaError::NonFinite)
}

impl SparseModel {
    /// The non-zero entries of the model's matrices.
    pub fn new(model: &Model) -> Result<Self, CeaError> {
        let k = entries(&model.stiffness);
        let diagonal_scale = k
            .iter()
            .filter(|t| t.row == t.col)
            .map(|t| t.val.abs())
            .fold(0.0, f64::max);
        Ok(SparseModel {
            mass: model.mass.to_sparse(),
            damping: model.damping_sparse().to_sparse(),
            stiffness: model.stiffness.to_sparse(),
            stiffness_entries: k,
            diagonal_scale,
        })
    }

    pub fn dofs(&self) -> usize {
        self.mass.nrows()
    }

    /// K + J with J given on the dofs of `sub`, plus `shift` on the diagonal.
    fn with_tangent(
        &self,
        sub: &DofSubset,
        j: &Mat<f64>,
        shift: f64,
    ) -> Result<SparseColMat<usize, f64>, CeaError> {
        let mut t = self.stiffness_entries.clone();
        for (r, &gr) in sub.dofs().iter().enumerate() {
            for (c, &gc) in sub.dofs().iter().enumerate() {
                if j[(r, c)] != 0.0 {
                    t.push(Triplet::new(gr, gc, j[(r, c)]));
                }
            }
        }
        if shift != 0.0 {
            t.extend((0..self.dofs()).map(|i| Triplet::new(i, i, shift)));
        }
        sparse(self.dofs(), &t)
    }
}

impl Stiffness for SparseModel {
    fn dofs(&self) -> usize {
        self.mass.nrows()
    }

    fn mul(&self, u: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        let k = self.stiffness.as_ref();
        for j in 0..k.ncols() {
            for (i, v) in k.row_idx_of_col(j).zip(k.val_of_col(j)) {
                out[i] += v * u[j];
            }
        }
    }

    fn solve(&self, sub: &DofSubset, j: &Mat<f64>, shift: f64, b: &[f64]) -> Option<Vec<f64>> {
        let a = self.with_tangent(sub, j, shift).ok()?;
        let lu = BorderedLu::new(a.as_ref()).ok()?;
        let mut x = b.to_vec();
        lu.solve_in_place(&mut x);
        x.iter().all(|v| v.is_finite()).then_some(x)
    }

    fn diagonal_scale(&self) -> f64 {
        self.diagonal_scale
    }
}

/// The complex modes in the band of the model linearized with the contact
/// tangent `j` (on the dofs of `sub`): M s² + D s + K + J = 0.
pub fn band_modes(
    sm: &SparseModel,
    sub: &DofSubset,
    j: &Mat<f64>,
    opt: &BandOptions,
) -> Result<Spectrum, CeaError> {
    if !j.col_iter().all(|c| c.iter().all(|v| v.is_finite())) {
        return Err(CeaError::NonFinite);
    }
    let kt = sm.with_tangent(sub, j, 0.0)?;
    let omega_max = 2.0 * std::f64::consts::PI * opt.fmax_hz;
    let shifts = opt.shifts.max(2);
    let h = omega_max / shifts as f64;
    let need = ((0.5 * h).powi(2) + (opt.strip * omega_max).powi(2)).sqrt();
    // The shifts are independent: one task each, merged in shift order.
    let per_shift: Vec<Result<Eigenpairs, CeaError>> = (0..shifts)
        .into_par_iter()
        .map(|k| covering_modes(sm, &kt, c64::new(0.0, h * (k as f64 + 0.5)), need))
        .collect();
    let mut found: Vec<(c64, Vec<c64>)> = Vec::new();
    for pairs in per_shift {
        for (s, x) in pairs? {
            let duplicate = found.iter().any(|(f, _)| (f - s).norm() <= 1e-7 * s.norm());
            if s.im > 0.0 && s.im <= omega_max && !duplicate {
                found.push((s, x));
            }
        }
    }
    let mut modes: Vec<ComplexMode> = found.into_iter().map(|(s, x)| mode(s, x)).collect();
    modes.sort_by(|a, b| a.s.im.total_cmp(&b.s.im));
    Ok(Spectrum {
        modes,
        real_eigenvalues: Vec::new(),
    })
}

/// Eigenvalues with their shapes.
type Eigenpairs = Vec<(c64, Vec<c64>)>;

/// The eigenpairs nearest `sigma`, as many as it takes to reach distance `need`.
fn covering_modes(
    sm: &SparseModel,
    kt: &SparseColMat<usize, f64>,
    sigma: c64,
    need: f64,
) -> Result<Eigenpairs, CeaError> {
    let n = sm.dofs();
    let mut count = 12usize.min(2 * n);
    loop {
        let q = eigenvalues_near(sm.mass.as_ref(), sm.damping.as_ref(), kt.as_ref(), sigma, count)
            .map_err(|_| CeaError::NoConvergence)?;
        // Only converged pairs come back: the disc is proven only when all
        // `count` nearest did (else a nearer, unconverged one may be missing).
        let converged: Vec<usize> = (0..q.eigenvalues.len())
            .filter(|&i| q.residuals[i] <= crate::quadratic_eigen::CONVERGENCE_TOL)
            .collect();
        let reach = converged
            .iter()
            .map(|&i| (q.eigenvalues[i] - sigma).norm())
            .fold(0.0, f64::max);
        let complete = converged.len() == count;
        if (complete && reach >= need) || count >= 2 * n {
            let pairs = converged
                .iter()
                .map(|&i| (q.eigenvalues[i], q.vectors.col(i).iter().copied().collect()))
                .collect();
            return Ok(pairs);
        }
        count = (2 * count).min(2 * n);
    }
}

/// A mode with its shape normalized as the dense CEA's.
fn mode(s: c64, mut shape: Vec<c64>) -> ComplexMode {
    let factor = normalizing_factor(&shape);
    for z in &mut shape {
        *z *= factor;
    }
    ComplexMode {
        s,
        shape,
        left: Vec::new(),
    }
}
