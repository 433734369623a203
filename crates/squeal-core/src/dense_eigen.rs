//! Dense symmetric eigenproblems made scale-safe.
//!
//! faer 0.24's `self_adjoint_eigen` loses accuracy on matrices whose entries are
//! far from unit size: on an FE pencil reduced to C = L⁻¹ K L⁻ᵀ (entries
//! ~1e12) it returned a spurious eigenvalue −2.8e5 next to the true lowest one
//! 2.69e4, and at entries ~1e-25 every eigenvalue was wrong, while the same
//! matrix scaled to unit size gave all of them to 1e-9 (probe in
//! `tests/fe_verification.rs`). So every symmetric eigensolve here scales the
//! matrix by its largest entry first and scales the eigenvalues back.

use faer::{Mat, MatRef, Side};

/// Largest absolute entry of `a` (1 for a zero matrix).
fn scale_of(a: MatRef<'_, f64>) -> f64 {
    let mut s = 0.0f64;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            s = s.max(a[(i, j)].abs());
        }
    }
    if s > 0.0 && s.is_finite() {
        s
    } else {
        1.0
    }
}

/// Eigenvalues (ascending) of the symmetric matrix `a` (lower triangle read).
pub fn symmetric_eigenvalues(a: MatRef<'_, f64>) -> Option<Vec<f64>> {
    let s = scale_of(a);
    let scaled = Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)] / s);
    let mut v = scaled.self_adjoint_eigenvalues(Side::Lower).ok()?;
    for x in v.iter_mut() {
        *x *= s;
    }
    v.sort_by(f64::total_cmp);
    Some(v)
}

/// Eigenvalues (ascending) and orthonormal eigenvectors (columns) of the
/// symmetric matrix `a` (lower triangle read).
pub fn symmetric_eigen(a: MatRef<'_, f64>) -> Option<(Vec<f64>, Mat<f64>)> {
    let s = scale_of(a);
    let scaled = Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)] / s);
    let e = scaled.self_adjoint_eigen(Side::Lower).ok()?;
    let d = e.S().column_vector();
    let n = a.nrows();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&x, &y| d[x].total_cmp(&d[y]));
    let vals = order.iter().map(|&i| d[i] * s).collect();
    let u = e.U();
    let vecs = Mat::from_fn(n, n, |i, j| u[(i, order[j])]);
    Some((vals, vecs))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A symmetric matrix with known spectrum: Q diag(λ) Qᵀ with Q a product of
    /// Givens rotations.
    fn known(lams: &[f64]) -> Mat<f64> {
        let n = lams.len();
        let mut q = Mat::<f64>::identity(n, n);
        for k in 0..n - 1 {
            let (c, s) = ((0.3 + k as f64).cos(), (0.3 + k as f64).sin());
            for i in 0..n {
                let (a, b) = (q[(i, k)], q[(i, k + 1)]);
                q[(i, k)] = c * a - s * b;
                q[(i, k + 1)] = s * a + c * b;
            }
        }
        let d = Mat::from_fn(n, n, |i, j| if i == j { lams[i] } else { 0.0 });
        &q * &d * q.transpose()
    }

    #[test]
    fn eigenvalues_are_right_at_any_scale() {
        for scale in [1e-25, 1e-12, 1.0, 1e12, 1e20] {
            let lams: Vec<f64> = (1..=40).map(|i| scale * (i as f64).powi(4)).collect();
            let a = known(&lams);
            let v = symmetric_eigenvalues(a.as_ref()).unwrap();
            for (got, want) in v.iter().zip(&lams) {
                assert!(
                    (got - want).abs() <= 1e-8 * lams[39],
                    "scale {scale}: {got} vs {want}"
                );
            }
            let (v2, x) = symmetric_eigen(a.as_ref()).unwrap();
            assert_eq!(v, v2);
            let r = &a * &x - &x * Mat::from_fn(40, 40, |i, j| if i == j { v2[i] } else { 0.0 });
            assert!(r.norm_max() <= 1e-8 * lams[39]);
        }
    }
}
