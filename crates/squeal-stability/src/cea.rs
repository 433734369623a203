//! Complex eigenvalue analysis around the static equilibrium, eqs. (6)–(8):
//! M ü + D u̇ + (K + J_nl(U0)) u = 0 in first-order form, solved by faer's dense
//! non-symmetric eigensolver, with right and (optionally) left eigenvectors.

use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::{c64, Mat};
pub use squeal_core::shape::normalizing_factor;
use squeal_core::SecondOrderSystem;

/// One complex mode λ = a + iω (eq. 8) of the linearized system.
#[derive(Clone, Debug)]
pub struct ComplexMode {
    /// The eigenvalue s = a + iω [1/s], ω > 0.
    pub s: c64,
    /// Displacement part of the right eigenvector, unit 2-norm, largest
    /// component real and positive.
    pub shape: Vec<c64>,
    /// Left eigenvector of the first-order matrix (length 2n) normalized so that
    /// wᵀ x = 1 with x = [shape; s·shape] (no conjugation). Empty if not asked.
    pub left: Vec<c64>,
}

impl ComplexMode {
    /// Natural frequency f = ω / 2π \[Hz\].
    pub fn frequency_hz(&self) -> f64 {
        self.s.im / (2.0 * std::f64::consts::PI)
    }
    /// Real part a [1/s].
    pub fn real_part(&self) -> f64 {
        self.s.re
    }
    /// Modal damping ζ = −2a/ω as defined in the paper after eq. (8).
    pub fn damping_ratio(&self) -> f64 {
        -2.0 * self.s.re / self.s.im
    }
    /// Squeal propensity index α = 200·a/ω [%] (eq. 41).
    pub fn propensity(&self) -> f64 {
        200.0 * self.s.re / self.s.im
    }
}

/// The result of one CEA.
#[derive(Clone, Debug)]
pub struct Spectrum {
    /// Oscillating modes (ω > 0), ascending in frequency.
    pub modes: Vec<ComplexMode>,
    /// Real eigenvalues (overdamped or divergent motion); a positive one is a
    /// divergence (static) instability.
    pub real_eigenvalues: Vec<f64>,
}

/// The CEA failed.
#[derive(Debug, thiserror::Error)]
pub enum CeaError {
    #[error("the mass matrix cannot be factorized")]
    SingularMass,
    #[error("the eigensolver did not converge")]
    NoConvergence,
    #[error("the linearized system has non-finite entries (NaN or Inf)")]
    NonFinite,
}

/// The μ-independent parts of the first-order operator: M⁻¹ and M⁻¹D, and the
/// reference frequency ω_ref used to balance it.
#[derive(Clone, Debug)]
pub struct FirstOrder {
    minv: Mat<f64>,
    minv_d: Mat<f64>,
    omega_ref: f64,
}

impl FirstOrder {
    /// Prepares the operator for mass `m` and damping `d`, balanced for the
    /// stiffness scale of `k`.
    pub fn new(m: &Mat<f64>, d: &Mat<f64>, k: &Mat<f64>) -> Result<Self, CeaError> {
        let n = m.nrows();
        let lu = m.partial_piv_lu();
        let minv = lu.inverse();
        if !minv.col_iter().all(|c| c.iter().all(|v| v.is_finite())) {
            return Err(CeaError::SingularMass);
        }
        let minv_d = lu.solve(d);
        // ω_ref² ≈ mean of the diagonal of M⁻¹K: the similarity v = ω_ref·y puts
        // both blocks of the companion matrix on the same scale.
        let minv_k = lu.solve(k);
        let tr: f64 = (0..n).map(|i| minv_k[(i, i)].abs()).sum::<f64>() / n as f64;
        let omega_ref = if tr > 0.0 && tr.is_finite() {
            tr.sqrt()
        } else {
            1.0
        };
        Ok(FirstOrder {
            minv,
            minv_d,
            omega_ref,
        })
    }

    /// The balancing frequency ω_ref of [`Self::matrix`].
    pub fn omega_ref(&self) -> f64 {
        self.omega_ref
    }

    /// The balanced first-order matrix for the tangent stiffness `kt`:
    /// [[0, ω_ref I], [−M⁻¹K_t/ω_ref, −M⁻¹D]] (similar to [[0, I], [−M⁻¹K_t, −M⁻¹D]]).
    pub fn matrix(&self, kt: &Mat<f64>) -> Mat<f64> {
        let n = kt.nrows();
        let w = self.omega_ref;
        let minv_k = &self.minv * kt;
        let mut a = Mat::zeros(2 * n, 2 * n);
        for i in 0..n {
            a[(i, n + i)] = w;
            for j in 0..n {
                a[(n + i, j)] = -minv_k[(i, j)] / w;
                a[(n + i, n + j)] = -self.minv_d[(i, j)];
            }
        }
        a
    }

    /// Complex modes of M s² + D s + K_t = 0. With `left`, also the left
    /// eigenvectors (rows of the inverse of the right eigenvector matrix).
    pub fn spectrum(&self, kt: &Mat<f64>, left: bool) -> Result<Spectrum, CeaError> {
        let n = kt.nrows();
        if !kt.col_iter().all(|c| c.iter().all(|v| v.is_finite())) {
            return Err(CeaError::NonFinite);
        }
        let a = self.matrix(kt);
        let evd =
            faer::linalg::solvers::Eigen::new_from_real(a.as_ref()).map_err(|_| CeaError::NoConvergence)?;
        let s = evd.S().column_vector();
        let u = evd.U();
        let winv = if left {
            Some(u.partial_piv_lu().inverse())
        } else {
            None
        };
        let w = self.omega_ref;
        let mut modes = Vec::new();
        let mut real = Vec::new();
        for j in 0..2 * n {
            let sj = s[j];
            let mag = sj.norm();
            if sj.im.abs() <= 1e-12 * mag.max(f64::MIN_POSITIVE) {
                real.push(sj.re);
                continue;
            }
            if sj.im < 0.0 {
                continue;
            }
            let mut shape: Vec<c64> = (0..n).map(|i| u[(i, j)]).collect();
            let factor = normalizing_factor(&shape);
            for z in &mut shape {
                *z *= factor;
            }
            let left_vec = match &winv {
                Some(wi) => {
                    // Row j of U⁻¹ is the left vector of the balanced matrix for
                    // the eigenvector column j; map it to the unbalanced state
                    // [u; v] and rescale for the normalized shape.
                    let scale = 1.0 / factor;
                    (0..2 * n)
                        .map(|i| {
                            let t = if i < n { 1.0 } else { 1.0 / w };
                            wi[(j, i)] * scale * t
                        })
                        .collect()
                }
                None => Vec::new(),
            };
            modes.push(ComplexMode {
                s: sj,
                shape,
                left: left_vec,
            });
        }
        modes.sort_by(|a, b| a.s.im.total_cmp(&b.s.im));
        real.sort_by(|a, b| b.total_cmp(a));
        Ok(Spectrum {
            modes,
            real_eigenvalues: real,
        })
    }
}

/// The unstable modes of the linearization of `sys` about (u_static, 0),
/// most unstable first: the CEA of eqs. (6)–(8) including the velocity
/// tangents of the force laws (no left vectors).
pub fn unstable_modes(sys: &SecondOrderSystem, u_static: &[f64]) -> Result<Vec<ComplexMode>, CeaError> {
    let n = sys.dofs();
    let mut f = vec![0.0; n];
    let mut kt = Mat::<f64>::zeros(n, n);
    let mut ct = Mat::<f64>::zeros(n, n);
    let mut ws = sys.fnl.workspace();
    sys.fnl
        .tangent(u_static, &vec![0.0; n], &mut f, &mut kt, Some(&mut ct), &mut ws);
    let k = &sys.k + &kt;
    let d = &sys.d + &ct;
    let fo = FirstOrder::new(&sys.m, &d, &k)?;
    let sp = fo.spectrum(&k, false)?;
    let mut modes: Vec<ComplexMode> = sp.modes.into_iter().filter(|m| m.s.re > 0.0).collect();
    modes.sort_by(|a, b| b.s.re.total_cmp(&a.s.re));
    Ok(modes)
}

/// Modal assurance criterion |aᴴb|² / (|a|²|b|²) of two complex shapes.
pub fn mac(a: &[c64], b: &[c64]) -> f64 {
    let mut dot = c64::new(0.0, 0.0);
    let (mut na, mut nb) = (0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        dot += x.conj() * y;
        na += x.norm_sqr();
        nb += y.norm_sqr();
    }
    if na == 0.0 || nb == 0.0 {
        0.0
    } else {
        dot.norm_sqr() / (na * nb)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn left_vectors_are_biorthonormal_and_satisfy_eigen_equation() {
        // A damped, non-symmetric 3-dof system.
        let m = Mat::from_fn(3, 3, |i, j| if i == j { 1.0 + i as f64 } else { 0.0 });
        let k = Mat::from_fn(3, 3, |i, j| match (i, j) {
            (0, 0) => 400.0,
            (1, 1) => 900.0,
            (2, 2) => 1600.0,
            (0, 1) => -50.0,
            (1, 0) => 80.0,
            (1, 2) => 30.0,
            (2, 1) => -20.0,
            _ => 0.0,
        });
        let d = Mat::from_fn(3, 3, |i, j| if i == j { 0.3 } else { 0.05 });
        let fo = FirstOrder::new(&m, &d, &k).unwrap();
        let sp = fo.spectrum(&k, true).unwrap();
        assert_eq!(sp.modes.len(), 3);
        for md in &sp.modes {
            // (M s² + D s + K) ψ = 0
            let mut res = 0.0f64;
            for i in 0..3 {
                let mut r = c64::new(0.0, 0.0);
                for j in 0..3 {
                    r += (md.s * md.s * m[(i, j)] + md.s * d[(i, j)] + k[(i, j)]) * md.shape[j];
                }
                res = res.max(r.norm());
            }
            assert!(res < 1e-9 * 1600.0, "residual {res}");
            // wᵀ [ψ; sψ] = 1 and wᵀ A = s wᵀ on the unbalanced A.
            let x: Vec<c64> = md
                .shape
                .iter()
                .copied()
                .chain(md.shape.iter().map(|z| md.s * z))
                .collect();
            let dot: c64 = md.left.iter().zip(&x).map(|(a, b)| a * b).sum();
            assert!((dot - c64::new(1.0, 0.0)).norm() < 1e-9, "wᵀx = {dot}");
            let minv_k = Mat::from_fn(3, 3, |i, j| k[(i, j)] / m[(i, i)]);
            let minv_d = Mat::from_fn(3, 3, |i, j| d[(i, j)] / m[(i, i)]);
            for col in 0..6 {
                // (wᵀA)_col
                let mut v = c64::new(0.0, 0.0);
                for row in 0..6 {
                    let a = match (row < 3, col < 3) {
                        (true, true) => 0.0,
                        (true, false) => {
                            if row == col - 3 {
                                1.0
                            } else {
                                0.0
                            }
                        }
                        (false, true) => -minv_k[(row - 3, col)],
                        (false, false) => -minv_d[(row - 3, col - 3)],
                    };
                    v += md.left[row] * a;
                }
                assert!((v - md.s * md.left[col]).norm() < 1e-8 * (1.0 + md.left[col].norm() * md.s.norm()));
            }
        }
    }

    #[test]
    fn mac_is_one_for_scaled_vectors_and_zero_for_orthogonal() {
        let a = [c64::new(1.0, 2.0), c64::new(-0.5, 0.1)];
        let b: Vec<c64> = a.iter().map(|z| z * c64::new(0.3, -4.0)).collect();
        assert!((mac(&a, &b) - 1.0).abs() < 1e-14);
        assert_eq!(
            mac(
                &[c64::new(1.0, 0.0), c64::new(0.0, 0.0)],
                &[c64::new(0.0, 0.0), c64::new(1.0, 0.0)]
            ),
            0.0
        );
    }
}
