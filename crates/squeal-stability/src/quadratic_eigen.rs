//! Complex eigenvalues of the quadratic eigenvalue problem (QEP)
//!
//! ```text
//!     (λ² M + λ D + K) x = 0
//! ```
//!
//! of a disc-brake friction model, nearest a complex shift `σ`.
//!
//! `M` is symmetric positive definite, `D` real (Rayleigh damping), `K` real and
//! **non-symmetric** (stiffness plus linearised friction contact), so the
//! eigenvalues are complex; `Re λ > 0` marks an unstable (squealing) mode.
//!
//! # Linearisation
//!
//! With the state `z = [x; v]`, `v = λ x`, the QEP is equivalent to the
//! first-order (companion) eigenproblem `A z = λ z` with
//!
//! ```text
//!         ⎡   0        I    ⎤
//!     A = ⎣ −M⁻¹K   −M⁻¹D   ⎦          (2n × 2n).
//! ```
//!
//! # Shift-and-invert without forming `A`
//!
//! For `(A − σI) [x; y] = [a; b]` the first block row gives `y = a + σ x`;
//! inserting it into the second block row, multiplied by `M`,
//!
//! ```text
//!     −K x − D (a + σ x) − σ M (a + σ x) = M b
//!     ⇒  P(σ) x = −( M b + (σ M + D) a ),     P(σ) = σ² M + σ D + K,
//!        y = a + σ x.
//! ```
//!
//! So one application of `(A − σI)⁻¹` costs one solve with the complex sparse
//! matrix `P(σ)`, which is factored once (faer's sparse LU with partial
//! pivoting), plus two real sparse products with `M` and `D`.
//!
//! To balance the two halves of the state (for `|λ| ≈ |σ|`, `‖v‖ ≈ |σ| ‖x‖`)
//! Arnoldi actually runs on the similar matrix `Ã = S⁻¹ A S`,
//! `S = diag(I, γ I)`, `γ = |σ|` (or `√(‖K‖₁/‖M‖₁)` for `σ = 0`), whose
//! eigenvalues are those of `A`; `(Ã − σI)⁻¹ [a; b̃] = S⁻¹ (A − σI)⁻¹ [a; γ b̃]`.
//!
//! The Ritz values `ν` of the shift-inverted operator map back as
//! `λ = σ + 1/ν`; the largest `|ν|` are the `λ` nearest `σ`. Every returned
//! pair is verified on the *quadratic* problem through the relative residual
//! `‖(λ²M + λD + K) x‖₂ / (|λ|²‖M‖₁ + |λ|‖D‖₁ + ‖K‖₁)`.

use crate::bordered_lu::BorderedLu;
use faer::linalg::matmul::matmul;
use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, SparseColMatRef, Triplet};
use faer::{c64, Accum, Mat, MatMut, MatRef, Par, Side};
use std::time::{Duration, Instant};

/// relative residual below which an eigenpair counts as converged
pub const CONVERGENCE_TOL: f64 = 1e-8;

/// Eigenpairs of the quadratic problem nearest a shift.
#[derive(Debug, Clone)]
pub struct QuadraticModes {
    /// eigenvalues λ = s (rad/s), complex, sorted by |λ − σ| ascending
    pub eigenvalues: Vec<c64>,
    /// n × count complex right vectors x (displacement part), unit 2-norm
    pub vectors: Mat<c64>,
    /// relative residuals ‖(λ²M+λD+K)x‖ / (|λ|²‖M‖₁+|λ|‖D‖₁+‖K‖₁) per eigenpair
    pub residuals: Vec<f64>,
}

/// Failures of the quadratic eigensolver.
#[derive(Debug, thiserror::Error)]
pub enum QuadraticEigenError {
    /// matrices are not square or not all of the same size, or empty
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    /// `count == 0` or a non-finite shift
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// the sparse LU of `P(σ) = σ²M + σD + K` failed
    #[error("sparse LU of P(σ) failed: {0}")]
    Factorization(String),
    /// solves with `P(σ)` produce non-finite values: `σ` is (numerically) an eigenvalue
    #[error("P(σ) is numerically singular: the shift is (too close to) an eigenvalue")]
    SingularShift,
    /// the dense mass matrix has no Cholesky factor
    #[error("mass matrix is not symmetric positive definite")]
    MassNotPositiveDefinite,
    /// faer's dense eigenvalue solver did not converge
    #[error("dense eigenvalue solver failed: {0}")]
    DenseEigen(String),
    /// Arnoldi produced no eigenpair with residual below [`CONVERGENCE_TOL`]
    #[error("no eigenpair converged (smallest relative residual {best_residual:e})")]
    NoConvergence {
        /// smallest relative residual among the candidate pairs
        best_residual: f64,
    },
}

/// Computes the `count` eigenvalues of `(λ²M + λD + K) x = 0` nearest `shift`
/// by shift-and-invert Arnoldi on the companion linearisation (see the module
/// docs), with right vectors and quadratic residuals.
///
/// Krylov dimension `max(3·count, count + 30)` (at most `2n`); if fewer than
/// `count` of the nearest Ritz pairs have a relative residual below
/// [`CONVERGENCE_TOL`], the Krylov space is extended once to twice that size.
/// Only converged pairs (among the `count` Ritz values nearest `shift`) are
/// returned, so the result may hold fewer than `count` pairs; it is an error
/// only if none converged. Deterministic: fixed start vector, bounded work.
pub fn eigenvalues_near(
    m: SparseColMatRef<'_, usize, f64>,
    d: SparseColMatRef<'_, usize, f64>,
    k: SparseColMatRef<'_, usize, f64>,
    shift: c64,
    count: usize,
) -> Result<QuadraticModes, QuadraticEigenError> {
    let n = check_dims(m.nrows(), m.ncols(), d.nrows(), d.ncols(), k.nrows(), k.ncols())?;
    if count == 0 {
        return Err(QuadraticEigenError::InvalidArgument("count must be ≥ 1".into()));
    }
    if !(shift.re.is_finite() && shift.im.is_finite()) {
        return Err(QuadraticEigenError::InvalidArgument(
            "shift must be finite".into(),
        ));
    }
    let count = count.min(2 * n);

    let norm_m = sparse_norm_1(m);
    let norm_d = sparse_norm_1(d);
    let norm_k = sparse_norm_1(k);
    let gamma = if shift.norm() > 0.0 {
        shift.norm()
    } else if norm_m > 0.0 && norm_k > 0.0 {
        (norm_k / norm_m).sqrt()
    } else {
        1.0
    };

    let mut op = ShiftInvert::new(m, d, k, shift, gamma)?;
    let norms = [norm_m, norm_d, norm_k];
    let (mut cand, _) = krylov_candidates(&op, m, d, k, count, norms)?;
    // The state balance γ should match |λ| of the wanted eigenvalues; for a shift far
    // below them (e.g. σ ≈ 0) redo the Arnoldi run (no refactorisation) with γ set to
    // the geometric mean |λ| of the first run's candidates.
    let logs: Vec<f64> = cand
        .iter()
        .map(|c| c.lambda.norm())
        .filter(|&a| a > 0.0)
        .map(f64::ln)
        .collect();
    if !logs.is_empty() {
        let g = (logs.iter().sum::<f64>() / logs.len() as f64).exp();
        if g > 4.0 * op.gamma || g < 0.25 * op.gamma {
            op.gamma = g;
            let (again, _) = krylov_candidates(&op, m, d, k, count, norms)?;
            if n_converged(&again) >= n_converged(&cand) {
                cand = again;
            }
        }
    }

    let mut good: Vec<RitzPair> = cand
        .iter()
        .filter(|c| c.residual < CONVERGENCE_TOL)
        .cloned()
        .collect();
    if good.is_empty() {
        let best_residual = cand.iter().map(|c| c.residual).fold(f64::INFINITY, f64::min);
        return Err(QuadraticEigenError::NoConvergence { best_residual });
    }
    good.sort_by(|a, b| (a.lambda - shift).norm().total_cmp(&(b.lambda - shift).norm()));

    let mut vectors = Mat::<c64>::zeros(n, good.len());
    for (j, p) in good.iter().enumerate() {
        vectors.col_as_slice_mut(j).copy_from_slice(&p.x);
    }
    Ok(QuadraticModes {
        eigenvalues: good.iter().map(|p| p.lambda).collect(),
        residuals: good.iter().map(|p| p.residual).collect(),
        vectors,
    })
}

/// All `2n` eigenvalues of `(λ²M + λD + K) x = 0` from the dense companion
/// matrix `A = [[0, I], [−M⁻¹K, −M⁻¹D]]` and faer's dense real eigensolver
/// (`M⁻¹` via a dense Cholesky factor). Unordered; O(n³), for tests and
/// small reference models only.
///
/// For accuracy the matrix actually handed to the eigensolver is the scaled
/// `A/γ` similar to `[[0, I], [−M⁻¹K/γ², −M⁻¹D/γ]]` with `γ = √(‖K‖₁/‖M‖₁)`
/// (Fan–Lin–Van Dooren scaling), whose eigenvalues are `μ = λ/γ`: without it
/// `‖A‖ ≈ ω_max²` and eigenvalues in the middle of the spectrum lose several
/// digits (observed: 6e-8 relative on a 200-DOF friction model).
pub fn dense_reference(
    m: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
    k: MatRef<'_, f64>,
) -> Result<Vec<c64>, QuadraticEigenError> {
    let n = check_dims(m.nrows(), m.ncols(), d.nrows(), d.ncols(), k.nrows(), k.ncols())?;
    let llt = m
        .llt(Side::Lower)
        .map_err(|_| QuadraticEigenError::MassNotPositiveDefinite)?;
    let minv_k = llt.solve(k);
    let minv_d = llt.solve(d);
    let norm_1 = |a: MatRef<'_, f64>| {
        (0..a.ncols())
            .map(|j| a.col(j).iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    let (nm, nk) = (norm_1(m), norm_1(k));
    let gamma = if nm > 0.0 && nk > 0.0 {
        (nk / nm).sqrt()
    } else {
        1.0
    };
    let a = Mat::<f64>::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => 0.0,
        (true, false) => f64::from(u8::from(j - n == i)),
        (false, true) => -minv_k[(i - n, j)] / (gamma * gamma),
        (false, false) => -minv_d[(i - n, j - n)] / gamma,
    });
    let mu = a
        .eigenvalues()
        .map_err(|e| QuadraticEigenError::DenseEigen(format!("{e:?}")))?;
    Ok(mu.into_iter().map(|z| z * gamma).collect())
}

/// Arnoldi with dimension `max(3·count, count+30)`, extended once to twice that if
/// not all of the `count` nearest Ritz pairs converged.
fn krylov_candidates(
    op: &ShiftInvert<'_>,
    m: SparseColMatRef<'_, usize, f64>,
    d: SparseColMatRef<'_, usize, f64>,
    k: SparseColMatRef<'_, usize, f64>,
    count: usize,
    norms: [f64; 3],
) -> Result<(Vec<RitzPair>, KrylovInfo), QuadraticEigenError> {
    let nn = 2 * m.nrows();
    let m0 = (3 * count).max(count + 30).min(nn);
    let m_max = (2 * m0).min(nn);
    let mut arnoldi = Arnoldi::new(nn, m_max);
    arnoldi.extend(op, m0)?;
    let mut cand = ritz_pairs(&arnoldi, m, d, k, op.sigma, op.gamma, count, norms)?;
    if n_converged(&cand) < cand.len() && !arnoldi.broke_down && arnoldi.dim() < m_max {
        arnoldi.extend(op, m_max)?;
        cand = ritz_pairs(&arnoldi, m, d, k, op.sigma, op.gamma, count, norms)?;
    }
    let info = KrylovInfo {
        dim: arnoldi.dim(),
        apply_time: arnoldi.apply_time,
        orth_time: arnoldi.orth_time,
    };
    Ok((cand, info))
}

/// diagnostics of one Arnoldi run (read by the speed probe)
#[cfg_attr(not(test), allow(dead_code))]
struct KrylovInfo {
    dim: usize,
    apply_time: Duration,
    orth_time: Duration,
}

fn n_converged(c: &[RitzPair]) -> usize {
    c.iter().filter(|p| p.residual < CONVERGENCE_TOL).count()
}

fn check_dims(
    mr: usize,
    mc: usize,
    dr: usize,
    dc: usize,
    kr: usize,
    kc: usize,
) -> Result<usize, QuadraticEigenError> {
    if mr == 0 || [mc, dr, dc, kr, kc].iter().any(|&s| s != mr) {
        return Err(QuadraticEigenError::Dimension(format!(
            "M is {mr}×{mc}, D is {dr}×{dc}, K is {kr}×{kc}; need equal non-empty square"
        )));
    }
    Ok(mr)
}

/// ‖A‖₁ = max column sum of |a_ij|
fn sparse_norm_1(a: SparseColMatRef<'_, usize, f64>) -> f64 {
    (0..a.ncols())
        .map(|j| a.val_of_col(j).iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// y += alpha · A x for real sparse A and complex x, y
fn spmv_acc(a: SparseColMatRef<'_, usize, f64>, alpha: c64, x: &[c64], y: &mut [c64]) {
    let sym = a.symbolic();
    for (j, &xj) in x.iter().enumerate().take(a.ncols()) {
        let s = alpha * xj;
        if s == c64::new(0.0, 0.0) {
            continue;
        }
        for (&i, &v) in sym.row_idx_of_col_raw(j).iter().zip(a.val_of_col(j)) {
            y[i] += s * v;
        }
    }
}

fn norm2(a: &[c64]) -> f64 {
    a.iter().map(|z| z.re * z.re + z.im * z.im).sum::<f64>().sqrt()
}

/// P(σ) = σ²M + σD + K, assembled.
pub fn shifted(
    m: SparseColMatRef<'_, usize, f64>,
    d: SparseColMatRef<'_, usize, f64>,
    k: SparseColMatRef<'_, usize, f64>,
    sigma: c64,
) -> Result<SparseColMat<usize, c64>, QuadraticEigenError> {
    let n = m.nrows();
    let mut trip = Vec::with_capacity(m.compute_nnz() + d.compute_nnz() + k.compute_nnz());
    for (a, f) in [(m, sigma * sigma), (d, sigma), (k, c64::new(1.0, 0.0))] {
        trip.extend(a.triplet_iter().map(|t| Triplet::new(t.row, t.col, f * *t.val)));
    }
    SparseColMat::<usize, c64>::try_new_from_triplets(n, n, &trip)
        .map_err(|e| QuadraticEigenError::Factorization(format!("assembly: {e:?}")))
}

/// The operator `(Ã − σI)⁻¹` with `Ã = S⁻¹AS`, `S = diag(I, γI)`, applied through one
/// solve with the factored `P(σ) = σ²M + σD + K`.
struct ShiftInvert<'a> {
    m: SparseColMatRef<'a, usize, f64>,
    d: SparseColMatRef<'a, usize, f64>,
    sigma: c64,
    gamma: f64,
    lu: BorderedLu<c64>,
}

impl<'a> ShiftInvert<'a> {
    fn new(
        m: SparseColMatRef<'a, usize, f64>,
        d: SparseColMatRef<'a, usize, f64>,
        k: SparseColMatRef<'a, usize, f64>,
        sigma: c64,
        gamma: f64,
    ) -> Result<Self, QuadraticEigenError> {
        let p = shifted(m, d, k, sigma)?;
        let lu =
            BorderedLu::new(p.as_ref()).map_err(|e| QuadraticEigenError::Factorization(e.to_string()))?;
        Ok(Self {
            m,
            d,
            sigma,
            gamma,
            lu,
        })
    }

    /// out = (Ã − σI)⁻¹ input, both of length 2n (`out` is overwritten)
    fn apply(&self, input: &[c64], out: &mut [c64]) -> Result<(), QuadraticEigenError> {
        let n = self.m.nrows();
        let (a, bt) = input.split_at(n);
        let (x, y) = out.split_at_mut(n);
        // b = γ b̃ ;  rhs = −(M b + (σM + D) a) = −M (b + σ a) − D a
        for i in 0..n {
            y[i] = bt[i] * self.gamma + self.sigma * a[i];
        }
        x.fill(c64::new(0.0, 0.0));
        spmv_acc(self.m, c64::new(-1.0, 0.0), y, x);
        spmv_acc(self.d, c64::new(-1.0, 0.0), a, x);
        self.lu.solve_in_place(x);
        // y = (a + σ x) / γ
        let inv_gamma = 1.0 / self.gamma;
        for i in 0..n {
            y[i] = (a[i] + self.sigma * x[i]) * inv_gamma;
        }
        if out.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
            Ok(())
        } else {
            Err(QuadraticEigenError::SingularShift)
        }
    }
}

/// Arnoldi factorisation `Op V_j = V_{j+1} H_j` with MGS + one full re-orthogonalisation pass.
struct Arnoldi {
    /// basis, nn × (m_max + 1); the first `dim() + 1` columns are valid (or `dim()` after breakdown)
    v: Mat<c64>,
    /// Hessenberg, (m_max + 1) × m_max
    h: Mat<c64>,
    /// number of completed Arnoldi steps
    steps: usize,
    broke_down: bool,
    /// wall time in operator applications / in Gram–Schmidt (diagnostics)
    apply_time: Duration,
    orth_time: Duration,
}

impl Arnoldi {
    fn new(nn: usize, m_max: usize) -> Self {
        let mut v = Mat::<c64>::zeros(nn, m_max + 1);
        // deterministic start vector from a 64-bit LCG (Knuth's MMIX constants)
        let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut next = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            ((state >> 11) as f64) * (1.0 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let v0 = v.col_as_slice_mut(0);
        for z in v0.iter_mut() {
            let re = next();
            let im = next();
            *z = c64::new(re, im);
        }
        let nrm = norm2(v0);
        v0.iter_mut().for_each(|z| *z /= nrm);
        Self {
            v,
            h: Mat::zeros(m_max + 1, m_max),
            steps: 0,
            broke_down: false,
            apply_time: Duration::ZERO,
            orth_time: Duration::ZERO,
        }
    }

    fn dim(&self) -> usize {
        self.steps
    }

    fn extend(&mut self, op: &ShiftInvert<'_>, target: usize) -> Result<(), QuadraticEigenError> {
        let nn = self.v.nrows();
        let target = target.min(self.h.ncols());
        let mut w = vec![c64::new(0.0, 0.0); nn];
        while self.steps < target && !self.broke_down {
            let j = self.steps;
            let t0 = Instant::now();
            op.apply(self.v.col_as_slice(j), &mut w)?;
            let t1 = Instant::now();
            self.apply_time += t1 - t0;
            let norm_in = norm2(&w);
            // classical Gram–Schmidt twice (CGS2: as stable as MGS with
            // re-orthogonalization, in matrix–vector products)
            let basis = self.v.as_ref().subcols(0, j + 1);
            let mut c = Mat::<c64>::zeros(j + 1, 1);
            for _pass in 0..2 {
                let wm = MatRef::from_column_major_slice(&w, nn, 1);
                matmul(
                    c.as_mut(),
                    Accum::Replace,
                    basis.adjoint(),
                    wm,
                    c64::new(1.0, 0.0),
                    Par::Seq,
                );
                let wm = MatMut::from_column_major_slice_mut(&mut w, nn, 1);
                matmul(wm, Accum::Add, basis, c.as_ref(), c64::new(-1.0, 0.0), Par::Seq);
                for i in 0..=j {
                    self.h[(i, j)] += c[(i, 0)];
                }
            }
            let beta = norm2(&w);
            self.orth_time += t1.elapsed();
            self.h[(j + 1, j)] = c64::new(beta, 0.0);
            self.steps += 1;
            if beta <= 1e-13 * norm_in || beta == 0.0 {
                // invariant subspace: the Ritz values of H_j are exact
                self.broke_down = true;
                break;
            }
            let inv = 1.0 / beta;
            for (dst, src) in self.v.col_as_slice_mut(j + 1).iter_mut().zip(&w) {
                *dst = src * inv;
            }
        }
        Ok(())
    }
}

#[derive(Debug, Clone)]
struct RitzPair {
    lambda: c64,
    x: Vec<c64>,
    residual: f64,
}

/// The `count` Ritz pairs with largest |ν| (λ nearest σ), mapped to the QEP, with
/// displacement vectors and quadratic residuals.
#[allow(clippy::too_many_arguments)]
fn ritz_pairs(
    arn: &Arnoldi,
    m: SparseColMatRef<'_, usize, f64>,
    d: SparseColMatRef<'_, usize, f64>,
    k: SparseColMatRef<'_, usize, f64>,
    sigma: c64,
    gamma: f64,
    count: usize,
    norms: [f64; 3],
) -> Result<Vec<RitzPair>, QuadraticEigenError> {
    let dim = arn.dim();
    let n = m.nrows();
    let hm = arn.h.as_ref().submatrix(0, 0, dim, dim);
    let evd = hm
        .eigen()
        .map_err(|e| QuadraticEigenError::DenseEigen(format!("{e:?}")))?;
    let nu = evd.S().column_vector();
    let mut order: Vec<usize> = (0..dim).filter(|&i| nu[i].norm() > 0.0).collect();
    order.sort_by(|&a, &b| nu[b].norm().total_cmp(&nu[a].norm()));
    order.truncate(count);

    // Ritz vectors z = V y for the selected ν (one gemm)
    let y = Mat::<c64>::from_fn(dim, order.len(), |i, j| evd.U()[(i, order[j])]);
    let z = arn.v.as_ref().subcols(0, dim) * y.as_ref();

    let mut out = Vec::with_capacity(order.len());
    let mut r = vec![c64::new(0.0, 0.0); n];
    for (j, &idx) in order.iter().enumerate() {
        let lambda = sigma + c64::new(1.0, 0.0) / nu[idx];
        let zc = z.col_as_slice(j);
        let scale = norms[0] * lambda.norm_sqr() + norms[1] * lambda.norm() + norms[2];
        // two estimates of x: the displacement block, and the (scaled) velocity block / λ
        let top = zc[..n].to_vec();
        let bottom: Vec<c64> = zc[n..].iter().map(|v| v * gamma / lambda).collect();
        let mut best: Option<RitzPair> = None;
        for mut x in [top, bottom] {
            let nrm = norm2(&x);
            if nrm == 0.0 || !nrm.is_finite() {
                continue;
            }
            x.iter_mut().for_each(|v| *v /= nrm);
            r.fill(c64::new(0.0, 0.0));
            spmv_acc(m, lambda * lambda, &x, &mut r);
            spmv_acc(d, lambda, &x, &mut r);
            spmv_acc(k, c64::new(1.0, 0.0), &x, &mut r);
            let residual = if scale > 0.0 { norm2(&r) / scale } else { norm2(&r) };
            if best.as_ref().is_none_or(|b| residual < b.residual) {
                best = Some(RitzPair { lambda, x, residual });
            }
        }
        if let Some(b) = best {
            out.push(b);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::linalg::solvers::DenseSolveCore;

    fn to_sparse(a: MatRef<'_, f64>) -> SparseColMat<usize, f64> {
        let mut t = Vec::new();
        for j in 0..a.ncols() {
            for i in 0..a.nrows() {
                if a[(i, j)] != 0.0 {
                    t.push(Triplet::new(i, j, a[(i, j)]));
                }
            }
        }
        SparseColMat::try_new_from_triplets(a.nrows(), a.ncols(), &t).unwrap()
    }

    /// Two fixed–fixed chains of `nc` masses each: "normal" DOFs x_i (k = 1e7 N/m) and
    /// "tangential" DOFs y_i (k = 1.37e7 N/m), so the two branches of frequencies
    /// interlace. At a few contact nodes a grounded spring k_c inclined at 15° couples
    /// x_i and y_i symmetrically, and friction adds the non-symmetric entry
    /// `K[y_i][x_i] −= μ k_c` (k_ij ≠ k_ji) — Hoffmann-type mode-coupling flutter.
    /// Rayleigh damping `D = αM + βK₀` on the symmetric part. n = 2·nc.
    fn friction_model(nc: usize) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
        let n = 2 * nc;
        let (kc, mu) = (3.0e6, 0.4);
        let mass = 0.01;
        let (alpha, beta) = (2.0, 2.0e-8);
        let mut m = Mat::<f64>::zeros(n, n);
        let mut k0 = Mat::<f64>::zeros(n, n);
        for (off, ks) in [(0usize, 1.0e7), (nc, 1.37e7)] {
            for i in 0..nc {
                let g = 1.0 + 0.2 * (i as f64 / nc as f64);
                m[(off + i, off + i)] = mass * g;
                k0[(off + i, off + i)] += 2.0 * ks * g;
                if i + 1 < nc {
                    k0[(off + i, off + i + 1)] = -ks * g;
                    k0[(off + i + 1, off + i)] = -ks * g;
                }
            }
        }
        let contacts: Vec<usize> = (nc / 7..nc).step_by((nc / 6).max(1)).collect();
        let (c, sn) = (15f64.to_radians().cos(), 15f64.to_radians().sin());
        for &i in &contacts {
            // grounded inclined contact spring on (x_i, y_i)
            let (a, b) = (i, nc + i);
            k0[(a, a)] += kc * c * c;
            k0[(b, b)] += kc * sn * sn;
            k0[(a, b)] += kc * c * sn;
            k0[(b, a)] += kc * c * sn;
        }
        let d = Mat::<f64>::from_fn(n, n, |i, j| alpha * m[(i, j)] + beta * k0[(i, j)]);
        let mut k = k0.clone();
        for &i in &contacts {
            // friction: tangential force on y_i from normal x_i
            k[(nc + i, i)] -= mu * kc;
        }
        (m, d, k)
    }
    fn nearest(vals: &[c64], sigma: c64, count: usize) -> Vec<c64> {
        let mut v = vals.to_vec();
        v.sort_by(|a, b| (a - sigma).norm().total_cmp(&(b - sigma).norm()));
        v.truncate(count);
        v
    }

    #[test]
    fn matches_dense_reference_including_unstable_modes() {
        let n = 200;
        let (m, d, k) = friction_model(n / 2);
        let dense = dense_reference(m.as_ref(), d.as_ref(), k.as_ref()).unwrap();
        // the friction coupling must have produced flutter (Re λ > 0)
        let unstable: Vec<c64> = dense
            .iter()
            .copied()
            .filter(|l| l.re > 1e-6 * l.norm() && l.im > 0.0)
            .collect();
        assert!(!unstable.is_empty(), "test model has no unstable eigenvalue");
        // aim the shift at the most unstable mode's frequency, purely imaginary as in use
        let most = unstable
            .iter()
            .copied()
            .max_by(|a, b| a.re.total_cmp(&b.re))
            .unwrap();
        let sigma = c64::new(0.0, most.im * 1.01);

        let (ms, ds, ks) = (
            to_sparse(m.as_ref()),
            to_sparse(d.as_ref()),
            to_sparse(k.as_ref()),
        );
        let count = 10;
        let res = eigenvalues_near(ms.as_ref(), ds.as_ref(), ks.as_ref(), sigma, count).unwrap();
        assert_eq!(res.eigenvalues.len(), count);
        assert_eq!(res.vectors.ncols(), count);
        let want = nearest(&dense, sigma, count);
        let mut max_rel = 0.0f64;
        for (got, want) in res.eigenvalues.iter().zip(&want) {
            let rel = (got - want).norm() / want.norm();
            assert!(rel < 1e-9, "λ = {got} vs dense {want}: rel {rel:e}");
            max_rel = max_rel.max(rel);
        }
        for (j, r) in res.residuals.iter().enumerate() {
            assert!(*r < 1e-9, "residual {j}: {r:e}");
            let nrm = norm2(res.vectors.col_as_slice(j));
            assert!((nrm - 1.0).abs() < 1e-12);
        }
        // the unstable eigenvalue is found, with the right real part
        let found = res
            .eigenvalues
            .iter()
            .min_by(|a, b| (*a - most).norm().total_cmp(&(*b - most).norm()))
            .unwrap();
        assert!(found.re > 0.0, "unstable mode {most} not found (nearest {found})");
        assert!(
            (found.re - most.re).abs() < 1e-9 * most.norm(),
            "Re λ = {} vs dense {}",
            found.re,
            most.re
        );
        let n_unstable = res.eigenvalues.iter().filter(|l| l.re > 0.0).count();
        eprintln!(
            "σ = {sigma:.1}, most unstable {most:.4}, {n_unstable} unstable of {count}; \
             max |Δλ|/|λ| vs dense {max_rel:e}, max residual {:e}",
            res.residuals.iter().copied().fold(0.0, f64::max)
        );
    }

    #[test]
    fn shift_invert_operator_matches_dense_inverse() {
        let n = 12;
        let (m, d, k) = friction_model(n / 2);
        let sigma = c64::new(-150.0, 4.0e4);
        let (ms, ds, ks) = (
            to_sparse(m.as_ref()),
            to_sparse(d.as_ref()),
            to_sparse(k.as_ref()),
        );
        // dense complex A − σI
        let llt = m.llt(Side::Lower).unwrap();
        let minv_k = llt.solve(&k);
        let minv_d = llt.solve(&d);
        let a_sig = Mat::<c64>::from_fn(2 * n, 2 * n, |i, j| {
            let a = match (i < n, j < n) {
                (true, true) => 0.0,
                (true, false) => f64::from(u8::from(j - n == i)),
                (false, true) => -minv_k[(i - n, j)],
                (false, false) => -minv_d[(i - n, j - n)],
            };
            c64::new(a, 0.0) - if i == j { sigma } else { c64::new(0.0, 0.0) }
        });
        let inv = a_sig.partial_piv_lu().inverse();
        let input: Vec<c64> = (0..2 * n)
            .map(|i| c64::new((i as f64 * 0.37).sin(), (i as f64 * 0.11).cos()))
            .collect();
        for gamma in [1.0, sigma.norm()] {
            let op = ShiftInvert::new(ms.as_ref(), ds.as_ref(), ks.as_ref(), sigma, gamma).unwrap();
            let mut out = vec![c64::new(0.0, 0.0); 2 * n];
            op.apply(&input, &mut out).unwrap();
            // reference: S⁻¹ (A − σI)⁻¹ S input, S = diag(I, γI)
            let s_in: Vec<c64> = input
                .iter()
                .enumerate()
                .map(|(i, v)| if i < n { *v } else { v * gamma })
                .collect();
            let mut want = vec![c64::new(0.0, 0.0); 2 * n];
            for (i, w) in want.iter_mut().enumerate() {
                let mut acc = c64::new(0.0, 0.0);
                for (j, s) in s_in.iter().enumerate() {
                    acc += inv[(i, j)] * s;
                }
                *w = if i < n { acc } else { acc / gamma };
            }
            let err: Vec<c64> = out.iter().zip(&want).map(|(a, b)| a - b).collect();
            let rel = norm2(&err) / norm2(&want);
            assert!(rel < 1e-10, "γ = {gamma}: relative difference {rel:e}");
        }
    }

    #[test]
    fn zero_shift_finds_lowest_modes() {
        // σ = 0 is far below |λ|: exercises the adaptive state balance γ
        let (m, d, k) = friction_model(60);
        let dense = dense_reference(m.as_ref(), d.as_ref(), k.as_ref()).unwrap();
        let (ms, ds, ks) = (
            to_sparse(m.as_ref()),
            to_sparse(d.as_ref()),
            to_sparse(k.as_ref()),
        );
        let zero = c64::new(0.0, 0.0);
        let res = eigenvalues_near(ms.as_ref(), ds.as_ref(), ks.as_ref(), zero, 8).unwrap();
        assert_eq!(res.eigenvalues.len(), 8);
        // the lowest modes come in conjugate pairs with equal |λ|: compare as sets
        for got in &res.eigenvalues {
            let best = dense
                .iter()
                .map(|w| (got - w).norm() / w.norm())
                .fold(f64::INFINITY, f64::min);
            assert!(best < 1e-9, "λ = {got}: no dense match ({best:e})");
        }
        let want = nearest(&dense, zero, 8);
        let got_max = res.eigenvalues.iter().map(|l| l.norm()).fold(0.0, f64::max);
        let want_max = want.iter().map(|l| l.norm()).fold(0.0, f64::max);
        assert!((got_max - want_max).abs() < 1e-9 * want_max);
        assert!(
            res.residuals.iter().all(|&r| r < CONVERGENCE_TOL),
            "{:?}",
            res.residuals
        );
    }

    #[test]
    fn rejects_bad_input() {
        let (m, d, k) = friction_model(5);
        let (ms, ds, ks) = (
            to_sparse(m.as_ref()),
            to_sparse(d.as_ref()),
            to_sparse(k.as_ref()),
        );
        let z = c64::new(0.0, 1.0);
        assert!(matches!(
            eigenvalues_near(ms.as_ref(), ds.as_ref(), ks.as_ref(), z, 0),
            Err(QuadraticEigenError::InvalidArgument(_))
        ));
        let small = to_sparse(Mat::<f64>::identity(3, 3).as_ref());
        assert!(matches!(
            eigenvalues_near(ms.as_ref(), small.as_ref(), ks.as_ref(), z, 3),
            Err(QuadraticEigenError::Dimension(_))
        ));
        // count larger than 2n is clamped, and the tiny problem is solved completely
        let all = eigenvalues_near(ms.as_ref(), ds.as_ref(), ks.as_ref(), z, 100).unwrap();
        assert_eq!(all.eigenvalues.len(), 20);
    }

    type Triple = (
        SparseColMat<usize, f64>,
        SparseColMat<usize, f64>,
        SparseColMat<usize, f64>,
    );

    /// 3-D lattice, 3 DOF per node, 27-node coupling (the pattern of assembled 8-node
    /// bricks, ~81 entries per row), lumped mass, grounded bottom face, Rayleigh
    /// damping, and friction on the top (contact) face: `K[x_p][z_p] += μ k_c`.
    /// `periodic_x` closes the lattice in x (an annulus, i.e. disc-like).
    fn grid_model(nx: usize, ny: usize, nz: usize, periodic_x: bool) -> Triple {
        let node = |i: usize, j: usize, l: usize| (l * ny + j) * nx + i;
        let n = 3 * nx * ny * nz;
        let ks = 1.0e8;
        let mass = 0.5;
        let (alpha, beta) = (5.0, 1.0e-8);
        let (mut mt, mut dt, mut kt) = (Vec::new(), Vec::new(), Vec::new());
        for l in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let p = node(i, j, l);
                    let mut diag = 0.0;
                    for dl in -1i64..=1 {
                        for dj in -1i64..=1 {
                            for di in -1i64..=1 {
                                if (di, dj, dl) == (0, 0, 0) {
                                    continue;
                                }
                                let mut ii = i as i64 + di;
                                if periodic_x {
                                    ii = ii.rem_euclid(nx as i64);
                                }
                                let (jj, ll) = (j as i64 + dj, l as i64 + dl);
                                if ii < 0 || jj < 0 || ll < 0 {
                                    continue;
                                }
                                let (ii, jj, ll) = (ii as usize, jj as usize, ll as usize);
                                if ii >= nx || jj >= ny || ll >= nz {
                                    continue;
                                }
                                let q = node(ii, jj, ll);
                                let w = ks / (di * di + dj * dj + dl * dl) as f64;
                                diag += w;
                                for c in 0..3 {
                                    kt.push(Triplet::new(3 * p + c, 3 * q + c, -w));
                                    dt.push(Triplet::new(3 * p + c, 3 * q + c, -beta * w));
                                    // symmetric cross coupling between DOF directions
                                    let c2 = (c + 1) % 3;
                                    let x = 0.05 * w * (di * dj + dj * dl + dl * di) as f64;
                                    kt.push(Triplet::new(3 * p + c, 3 * q + c2, x));
                                    kt.push(Triplet::new(3 * p + c2, 3 * q + c, x));
                                }
                            }
                        }
                    }
                    for c in 0..3 {
                        let kd = diag * 1.01 + if l == 0 { 10.0 * ks } else { 0.0 };
                        kt.push(Triplet::new(3 * p + c, 3 * p + c, kd));
                        dt.push(Triplet::new(3 * p + c, 3 * p + c, alpha * mass + beta * kd));
                        mt.push(Triplet::new(3 * p + c, 3 * p + c, mass));
                    }
                    if l == nz - 1 {
                        kt.push(Triplet::new(3 * p, 3 * p + 2, 0.4 * ks));
                    }
                }
            }
        }
        let mk = |t: &[Triplet<usize, usize, f64>]| {
            SparseColMat::<usize, f64>::try_new_from_triplets(n, n, t).unwrap()
        };
        (mk(&mt), mk(&dt), mk(&kt))
    }

    fn probe(name: &str, (m, d, k): Triple, count: usize) {
        let n = m.nrows();
        let sigma = c64::new(0.0, 2.0 * std::f64::consts::PI * 1200.0);
        eprintln!(
            "--- {name}: n = {n}, nnz(K) = {}, σ = {sigma:.1}, count = {count}",
            k.compute_nnz()
        );
        let norms = [
            sparse_norm_1(m.as_ref()),
            sparse_norm_1(d.as_ref()),
            sparse_norm_1(k.as_ref()),
        ];

        let t0 = Instant::now();
        let op = ShiftInvert::new(m.as_ref(), d.as_ref(), k.as_ref(), sigma, sigma.norm()).unwrap();
        let t_fact = t0.elapsed();
        let x = vec![c64::new(1.0, 0.5); 2 * n];
        let mut y = vec![c64::new(0.0, 0.0); 2 * n];
        let t1 = Instant::now();
        for _ in 0..3 {
            op.apply(&x, &mut y).unwrap();
        }
        let t_apply = t1.elapsed() / 3;
        let t2 = Instant::now();
        let (cand, info) = krylov_candidates(&op, m.as_ref(), d.as_ref(), k.as_ref(), count, norms).unwrap();
        let t_kry = t2.elapsed();
        let conv: Vec<&RitzPair> = cand.iter().filter(|c| c.residual < CONVERGENCE_TOL).collect();
        eprintln!("  assemble P(σ) + sparse LU (symbolic + numeric): {t_fact:.2?}");
        eprintln!("  one application of (A−σI)⁻¹: {t_apply:.1?}");
        eprintln!(
            "  Arnoldi {} steps + Ritz + residuals: {t_kry:.2?} (solves {:.2?}, Gram–Schmidt {:.2?})",
            info.dim, info.apply_time, info.orth_time
        );
        eprintln!(
            "  total ≈ {:.2?}; {} of {count} converged, max residual {:e}",
            t_fact + t_kry,
            conv.len(),
            conv.iter().map(|c| c.residual).fold(0.0, f64::max)
        );
        let (lo, hi) = conv.iter().fold((f64::INFINITY, 0.0f64), |(a, b), c| {
            let f = c.lambda.im / (2.0 * std::f64::consts::PI);
            (a.min(f), b.max(f))
        });
        eprintln!(
            "  frequencies {lo:.0}–{hi:.0} Hz, {} with Re λ > 0",
            conv.iter().filter(|c| c.lambda.re > 0.0).count()
        );
        assert!(!conv.is_empty());
    }

    #[test]
    #[ignore = "speed probe: cargo test --release -- --ignored --nocapture"]
    fn speed_probe_30k() {
        // disc-like: annulus 120 (circumferential, periodic) × 17 (radial) × 5 (thickness)
        probe("annulus 120×17×5 ×3 DOF", grid_model(120, 17, 5, true), 30);
        // worst case for fill: a cube
        probe("cube 22×22×21 ×3 DOF", grid_model(22, 22, 21, false), 30);
    }
}
