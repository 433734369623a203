//! The receptance between the contact gaps in modal form: one eigen-analysis
//! of the linear structure, then every harmonic's receptance H(λ) and its
//! λ-derivative by a sum over poles instead of a complex LU of size n per
//! harmonic and evaluation (with factorizations, the condensation was a quarter
//! of a brake solve).
//!
//! With the balanced first-order matrix Â = [[0, ω_r I], [−M⁻¹Kˢ/ω_r, −M⁻¹D]]
//! of Zˢ(λ) = λ²M + λD + Kˢ, eigenvalues s_r and eigenvectors U (Â = U S U⁻¹),
//! the state y = [u; u̇/ω_r] driven by a force f obeys ẏ = Ây + [0; M⁻¹f/ω_r],
//! so
//!
//!   Zˢ(λ)⁻¹ = U_u (λ − S)⁻¹ (U⁻¹)_v M⁻¹ / ω_r,
//!   H(λ) = Aᵀ Zˢ⁻¹ B = Σ_r P_r Q_r / (λ − s_r),   dH/dλ = −Σ_r P_r Q_r / (λ − s_r)²,
//!
//! with P = Aᵀ U_u (n_c × 2n) and Q = (U⁻¹)_v M⁻¹ B / ω_r (2n × n_c). The sum
//! is over all 2n poles, so it is exact, not a modal truncation; its accuracy
//! is that of the eigenvector matrix, which is checked against direct
//! factorizations when it is built ([`ModalReceptance::new`] declines when they
//! differ, and the caller keeps the factorizations).

use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::{c64, Mat};

use squeal_stability::FirstOrder;

/// Largest relative difference from the direct receptance accepted at the
/// check points.
pub const CHECK_TOL: f64 = 1e-9;

/// H(λ) = Σ P_r Q_r/(λ − s_r) for the gaps, and Zˢ⁻¹B for recovering every dof.
pub struct ModalReceptance {
    poles: Vec<c64>,
    /// Aᵀ U_u (n_c × 2n).
    p: Mat<c64>,
    /// (U⁻¹)_v M⁻¹ B / ω_r (2n × n_c).
    q: Mat<c64>,
    /// U_u (n × 2n).
    u: Mat<c64>,
    /// The worst relative difference from the direct receptance at the checks.
    pub check_error: f64,
}

/// Aᵀ Zˢ(λ)⁻¹ B by a complex LU (the reference).
fn direct(m: &Mat<f64>, d: &Mat<f64>, ks: &Mat<f64>, at: &Mat<f64>, b: &Mat<f64>, lambda: c64) -> Mat<c64> {
    let n = m.nrows();
    let l2 = lambda * lambda;
    let z = Mat::<c64>::from_fn(n, n, |i, j| l2 * m[(i, j)] + lambda * d[(i, j)] + ks[(i, j)]);
    let bc = Mat::<c64>::from_fn(n, b.ncols(), |i, j| c64::new(b[(i, j)], 0.0));
    let atc = Mat::<c64>::from_fn(at.nrows(), n, |i, j| c64::new(at[(i, j)], 0.0));
    atc * z.partial_piv_lu().solve(&bc)
}

fn max_abs(a: &Mat<c64>) -> f64 {
    a.col_iter()
        .flat_map(|c| c.iter().map(|v| v.norm()).collect::<Vec<_>>())
        .fold(0.0, f64::max)
}

/// Whether the modal form is cheaper than factorizations for n dofs and n_c
/// gaps: per harmonic it costs 2n·n_c² complex multiply-adds for H (and as
/// many for dH/dλ), a complex LU about (2/3)n³ + 2n²n_c.
pub fn pays(n: usize, nc: usize) -> bool {
    let (n, nc) = (n as f64, nc as f64);
    4.0 * n * nc * nc < 2.0 / 3.0 * n.powi(3) + 2.0 * n * n * nc
}

impl ModalReceptance {
    /// The modal form for M, D, Kˢ with gap rows `at` (n_c × n) and force
    /// columns `b` (n × n_c); `None` when the eigen-analysis fails or its
    /// receptance differs from the direct one by more than [`CHECK_TOL`] at
    /// λ = i·f·ω_ref for each f in `checks` (ω_ref the first-order matrix's
    /// balancing frequency, the spectrum's scale).
    pub fn new(
        m: &Mat<f64>,
        d: &Mat<f64>,
        ks: &Mat<f64>,
        at: &Mat<f64>,
        b: &Mat<f64>,
        checks: &[f64],
    ) -> Option<Self> {
        let n = m.nrows();
        let fo = FirstOrder::new(m, d, ks).ok()?;
        let a = fo.matrix(ks);
        let evd = faer::linalg::solvers::Eigen::new_from_real(a.as_ref()).ok()?;
        let s = evd.S().column_vector();
        let uf = evd.U();
        let uinv = uf.partial_piv_lu().inverse();
        let minv_b = m.partial_piv_lu().solve(b);
        let w = fo.omega_ref();
        let nc = b.ncols();
        let u = Mat::<c64>::from_fn(n, 2 * n, |i, r| uf[(i, r)]);
        let atc = Mat::<c64>::from_fn(at.nrows(), n, |i, j| c64::new(at[(i, j)], 0.0));
        let p = &atc * &u;
        let mb = Mat::<c64>::from_fn(n, nc, |i, j| c64::new(minv_b[(i, j)] / w, 0.0));
        let uv = Mat::<c64>::from_fn(2 * n, n, |r, j| uinv[(r, n + j)]);
        let q = uv * mb;
        let poles: Vec<c64> = (0..2 * n).map(|r| s[r]).collect();
        if !poles.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
            return None;
        }
        let mut mr = ModalReceptance {
            poles,
            p,
            q,
            u,
            check_error: 0.0,
        };
        for &f in checks {
            let lambda = c64::new(0.0, f * w);
            let h0 = direct(m, d, ks, at, b, lambda);
            let h1 = mr.h(lambda);
            let err = max_abs(&(&h1 - &h0)) / max_abs(&h0).max(f64::MIN_POSITIVE);
            if !(err <= CHECK_TOL) {
                return None;
            }
            mr.check_error = mr.check_error.max(err);
        }
        Some(mr)
    }

    /// Σ_r P_r Q_r · c_r for weights c (n_c × n_c).
    fn sum(&self, weights: impl Fn(c64) -> c64) -> Mat<c64> {
        let nc = self.p.nrows();
        let mut h = Mat::<c64>::zeros(nc, nc);
        for (r, &s) in self.poles.iter().enumerate() {
            let c = weights(s);
            for j in 0..nc {
                let qj = self.q[(r, j)] * c;
                for i in 0..nc {
                    h[(i, j)] += self.p[(i, r)] * qj;
                }
            }
        }
        h
    }

    /// H(λ) = Aᵀ Zˢ(λ)⁻¹ B.
    pub fn h(&self, lambda: c64) -> Mat<c64> {
        self.sum(|s| 1.0 / (lambda - s))
    }

    /// dH/dλ.
    pub fn dh(&self, lambda: c64) -> Mat<c64> {
        self.sum(|s| {
            let r = 1.0 / (lambda - s);
            -(r * r)
        })
    }

    /// Zˢ(λ)⁻¹ B (n × n_c).
    pub fn x(&self, lambda: c64) -> Mat<c64> {
        let scaled = Mat::<c64>::from_fn(self.poles.len(), self.q.ncols(), |r, j| {
            self.q[(r, j)] / (lambda - self.poles[r])
        });
        &self.u * scaled
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use squeal_core::test_problems::SplitMix;

    /// M, D, K, Aᵀ, B.
    type Structure = (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>);

    /// A non-symmetric damped structure with three "gaps".
    fn structure(n: usize) -> Structure {
        let mut rng = SplitMix(17);
        let m = Mat::from_fn(n, n, |i, j| if i == j { rng.range(0.5, 2.0) } else { 0.0 });
        let mut k = Mat::<f64>::zeros(n, n);
        for i in 0..n {
            k[(i, i)] += 1.0e6 * (1.0 + i as f64);
            if i + 1 < n {
                k[(i, i + 1)] -= 0.4e6;
                k[(i + 1, i)] -= 0.3e6;
            }
        }
        let d = Mat::from_fn(n, n, |i, j| {
            2e-5 * k[(i, j)].abs() + if i == j { 1.0 } else { 0.0 }
        });
        let at = Mat::from_fn(3, n, |i, j| {
            if j == 2 * i || j == 2 * i + 1 {
                1.0 - j as f64 * 0.1
            } else {
                0.0
            }
        });
        let b = Mat::from_fn(n, 3, |i, j| {
            if i == 2 * j {
                1.0
            } else if i == 2 * j + 3 {
                0.3
            } else {
                0.0
            }
        });
        (m, d, k, at, b)
    }

    #[test]
    fn receptance_and_its_derivative_match_direct_factorizations() {
        let (m, d, k, at, b) = structure(10);
        let checks = [0.25];
        let mr = ModalReceptance::new(&m, &d, &k, &at, &b, &checks).expect("modal form");
        for lambda in [
            c64::new(0.0, 1200.0),
            c64::new(15.0, 2500.0),
            c64::new(-3.0, 40.0),
        ] {
            let h0 = direct(&m, &d, &k, &at, &b, lambda);
            let err = max_abs(&(&mr.h(lambda) - &h0)) / max_abs(&h0);
            assert!(err < 1e-10, "H at {lambda}: {err:e}");
            let e = 1e-4 * lambda.norm();
            let (hp, hm) = (
                direct(&m, &d, &k, &at, &b, lambda + e),
                direct(&m, &d, &k, &at, &b, lambda - e),
            );
            let fd = Mat::<c64>::from_fn(3, 3, |i, j| (hp[(i, j)] - hm[(i, j)]) / (2.0 * e));
            let err = max_abs(&(&mr.dh(lambda) - &fd)) / max_abs(&fd);
            assert!(err < 1e-6, "dH at {lambda}: {err:e}");
            // Zˢ⁻¹B: its gap rows are H.
            let x = mr.x(lambda);
            let atc = Mat::<c64>::from_fn(3, 10, |i, j| c64::new(at[(i, j)], 0.0));
            let err = max_abs(&(&(atc * &x) - &h0)) / max_abs(&h0);
            assert!(err < 1e-10, "X at {lambda}: {err:e}");
        }
    }

    #[test]
    fn a_defective_structure_is_declined() {
        // M = I, D = 2I, K = [[1, 1], [0, 1]]: each dof's s² + 2s + 1 has the
        // double root −1 and the coupling chains them, so Â has one eigenvalue
        // of multiplicity 4 and a singular eigenvector matrix.
        let m = Mat::<f64>::identity(2, 2);
        let d = Mat::from_fn(2, 2, |i, j| if i == j { 2.0 } else { 0.0 });
        let k = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 0) | (1, 1) => 1.0,
            (0, 1) => 1.0,
            _ => 0.0,
        });
        let at = Mat::<f64>::identity(2, 2);
        let b = Mat::<f64>::identity(2, 2);
        let checks = [0.7, 2.0];
        assert!(ModalReceptance::new(&m, &d, &k, &at, &b, &checks).is_none());
    }
}
