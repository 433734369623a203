//! The sparse LU of a matrix with a few dense rows and columns.
//!
//! faer's sparse LU with partial pivoting sizes its factors by the Cholesky
//! factor of AᵀA (the George–Ng bound), and one dense row of A makes AᵀA dense.
//! A Craig–Bampton model has such rows: through the mass matrix every boundary
//! dof couples to every fixed-interface mode, so σ²M + σD + K of a model with
//! 10 000 modes would be factored as a dense matrix. No crate factors a matrix
//! with a dense border, so this is written here: the dofs are split into the
//! border B (every row or column with more than [`dense_from`] entries) and the
//! interior I, and
//!
//! ```text
//!     A_II  = L U                      (faer's sparse LU)
//!     S     = A_BB − A_BI A_II⁻¹ A_IB  (dense, |B| × |B|, partial-pivoting LU)
//!     S x_B = b_B − A_BI A_II⁻¹ b_I
//!     x_I   = A_II⁻¹ (b_I − A_IB x_B).
//! ```
//!
//! Pivots are chosen inside A_II and inside S, not across them; A_II is a
//! principal block (positive definite for a stiffness, nonsingular away from
//! the interior's own eigenvalues for σ²M + σD + K), and every eigenpair found
//! with this solver is checked on the quadratic problem itself.
//!
//! Cost: one sparse LU of A_II, |B| solves with it and a |B|³ dense LU to factor;
//! two solves with A_II, products with A_IB and A_BI and a |B|² solve per
//! right-hand side.

use faer::linalg::solvers::{PartialPivLu, SolveCore};
use faer::sparse::linalg::matmul::sparse_dense_matmul;
use faer::sparse::linalg::solvers::Lu;
use faer::sparse::{SparseColMat, SparseColMatRef, Triplet};
use faer::traits::math_utils::{neg, one};
use faer::traits::ComplexField;
use faer::{Accum, Conj, Mat, MatMut, Par};

/// A row or column with more entries than this belongs to the border.
pub fn dense_from(n: usize) -> usize {
    (8.0 * (n as f64).sqrt()).max(64.0) as usize
}

/// Why a factorization failed.
#[derive(Debug, thiserror::Error)]
pub enum BorderedLuError {
    #[error("the matrix is not square ({0} × {1})")]
    NotSquare(usize, usize),
    #[error("the sparse LU of the interior block failed: {0}")]
    Interior(String),
}

/// A = [A_II A_IB; A_BI A_BB] factored as the module describes.
pub struct BorderedLu<T: ComplexField> {
    interior: Vec<usize>,
    border: Vec<usize>,
    interior_lu: Option<Lu<usize, T>>,
    /// A_IB, |I| × |B|.
    upper: SparseColMat<usize, T>,
    /// A_BI, |B| × |I|.
    lower: SparseColMat<usize, T>,
    schur: Option<PartialPivLu<T>>,
}

/// Where each dof goes: `(true, k)` the k-th border dof, `(false, k)` the k-th interior one.
fn split(a: SparseColMatRef<'_, usize, impl ComplexField>) -> (Vec<usize>, Vec<usize>, Vec<(bool, usize)>) {
    let n = a.nrows();
    let mut row_count = vec![0usize; n];
    let mut col_count = vec![0usize; n];
    for j in 0..n {
        col_count[j] = a.row_idx_of_col_raw(j).len();
        for &i in a.row_idx_of_col_raw(j) {
            row_count[i] += 1;
        }
    }
    let limit = dense_from(n);
    let (mut interior, mut border, mut place) = (Vec::new(), Vec::new(), Vec::with_capacity(n));
    for i in 0..n {
        if row_count[i] > limit || col_count[i] > limit {
            place.push((true, border.len()));
            border.push(i);
        } else {
            place.push((false, interior.len()));
            interior.push(i);
        }
    }
    (interior, border, place)
}

impl<T: ComplexField> BorderedLu<T> {
    /// Factors the square sparse matrix `a`.
    pub fn new(a: SparseColMatRef<'_, usize, T>) -> Result<Self, BorderedLuError> {
        if a.nrows() != a.ncols() {
            return Err(BorderedLuError::NotSquare(a.nrows(), a.ncols()));
        }
        let (interior, border, place) = split(a);
        let (ni, nb) = (interior.len(), border.len());
        let mut blocks: [Vec<Triplet<usize, usize, T>>; 3] = [Vec::new(), Vec::new(), Vec::new()];
        let mut corner = Mat::<T>::zeros(nb, nb);
        for j in 0..a.ncols() {
            let (cb, cj) = place[j];
            for (&i, v) in a.row_idx_of_col_raw(j).iter().zip(a.val_of_col(j)) {
                let (rb, ri) = place[i];
                match (rb, cb) {
                    (false, false) => blocks[0].push(Triplet::new(ri, cj, v.clone())),
                    (false, true) => blocks[1].push(Triplet::new(ri, cj, v.clone())),
                    (true, false) => blocks[2].push(Triplet::new(ri, cj, v.clone())),
                    (true, true) => corner[(ri, cj)] = corner[(ri, cj)].clone() + v.clone(),
                }
            }
        }
        let assemble = |r: usize, c: usize, t: &[Triplet<usize, usize, T>]| {
            SparseColMat::try_new_from_triplets(r, c, t)
                .map_err(|e| BorderedLuError::Interior(format!("{e:?}")))
        };
        let interior_lu = if ni > 0 {
            let lu = assemble(ni, ni, &blocks[0])?.sp_lu();
            Some(lu.map_err(|e| BorderedLuError::Interior(e.to_string()))?)
        } else {
            None
        };
        let upper = assemble(ni, nb, &blocks[1])?;
        let lower = assemble(nb, ni, &blocks[2])?;
        let schur = (nb > 0).then(|| {
            // S = A_BB − A_BI (A_II⁻¹ A_IB)
            if let Some(lu) = &interior_lu {
                let mut x = upper.to_dense();
                lu.solve_in_place_with_conj(Conj::No, x.as_mut());
                sparse_dense_matmul(
                    corner.as_mut(),
                    Accum::Add,
                    lower.as_ref(),
                    x.as_ref(),
                    neg(&one::<T>()),
                    Par::Seq,
                );
            }
            corner.partial_piv_lu()
        });
        Ok(BorderedLu {
            interior,
            border,
            interior_lu,
            upper,
            lower,
            schur,
        })
    }

    /// The number of border dofs.
    pub fn border_len(&self) -> usize {
        self.border.len()
    }

    /// Overwrites `x` (length n) with A⁻¹ x.
    pub fn solve_in_place(&self, x: &mut [T]) {
        let (ni, nb) = (self.interior.len(), self.border.len());
        let mut xi = Mat::<T>::from_fn(ni, 1, |k, _| x[self.interior[k]].clone());
        let mut xb = Mat::<T>::from_fn(nb, 1, |k, _| x[self.border[k]].clone());
        if let Some(lu) = &self.interior_lu {
            lu.solve_in_place_with_conj(Conj::No, xi.as_mut());
        }
        if let Some(s) = &self.schur {
            let minus = neg(&one::<T>());
            sparse_dense_matmul(
                xb.as_mut(),
                Accum::Add,
                self.lower.as_ref(),
                xi.as_ref(),
                minus.clone(),
                Par::Seq,
            );
            s.solve_in_place_with_conj(Conj::No, xb.as_mut());
            if let Some(lu) = &self.interior_lu {
                let mut correction = Mat::<T>::zeros(ni, 1);
                sparse_dense_matmul(
                    correction.as_mut(),
                    Accum::Replace,
                    self.upper.as_ref(),
                    xb.as_ref(),
                    one::<T>(),
                    Par::Seq,
                );
                lu.solve_in_place_with_conj(Conj::No, correction.as_mut());
                subtract(xi.as_mut(), &correction);
            }
        }
        for (k, &g) in self.interior.iter().enumerate() {
            x[g] = xi[(k, 0)].clone();
        }
        for (k, &g) in self.border.iter().enumerate() {
            x[g] = xb[(k, 0)].clone();
        }
    }
}

fn subtract<T: ComplexField>(mut a: MatMut<'_, T>, b: &Mat<T>) {
    for i in 0..b.nrows() {
        a[(i, 0)] = a[(i, 0)].clone() - b[(i, 0)].clone();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::c64;

    /// A deterministic value in (−1, 1).
    fn noise(i: usize, j: usize) -> f64 {
        let x = ((i * 7919 + j * 104_729 + 13) % 10_007) as f64 / 10_007.0;
        2.0 * x - 1.0
    }

    /// An n × n matrix with `dense` full rows and columns (an arrow), a
    /// diagonally dominant tridiagonal interior and an unsymmetric part.
    fn arrow(n: usize, dense: usize) -> Vec<(usize, usize, f64)> {
        let mut t = Vec::new();
        for i in 0..n {
            t.push((i, i, 4.0 + noise(i, i)));
            if i + 1 < n {
                t.push((i, i + 1, noise(i, i + 1)));
                t.push((i + 1, i, 0.5 * noise(i + 1, i)));
            }
        }
        for b in 0..dense {
            for j in 0..n {
                if (j as isize - b as isize).abs() > 1 {
                    t.push((b, j, 0.1 * noise(b, j)));
                    t.push((j, b, 0.1 * noise(j, b)));
                }
            }
        }
        t
    }

    fn check<T>(n: usize, dense: usize, scale: T, expect_border: usize)
    where
        T: ComplexField<Real = f64> + Copy + std::ops::Mul<f64, Output = T>,
    {
        let trip: Vec<Triplet<usize, usize, T>> = arrow(n, dense)
            .into_iter()
            .map(|(i, j, v)| Triplet::new(i, j, scale * v))
            .collect();
        let a = SparseColMat::try_new_from_triplets(n, n, &trip).unwrap();
        let lu = BorderedLu::new(a.as_ref()).unwrap();
        assert_eq!(lu.border_len(), expect_border);
        let b: Vec<T> = (0..n).map(|i| scale * noise(i, 3 * i + 1)).collect();
        let mut x = b.clone();
        lu.solve_in_place(&mut x);
        // ‖A x − b‖ against ‖b‖, and against the dense LU's solution.
        let dense_a = a.to_dense();
        let bm = Mat::from_fn(n, 1, |i, _| b[i]);
        let reference = dense_a.partial_piv_lu().solve(&bm);
        let xm = Mat::from_fn(n, 1, |i, _| x[i]);
        let residual = (&dense_a * &xm - &bm).norm_l2() / bm.norm_l2();
        let difference = (&xm - &reference).norm_l2() / reference.norm_l2();
        assert!(residual < 1e-13, "residual {residual:e}");
        assert!(difference < 1e-12, "against the dense LU {difference:e}");
    }

    use faer::linalg::solvers::Solve;

    #[test]
    fn arrow_matrices_are_solved_through_their_border() {
        check(400, 5, 1.0f64, 5);
        check(400, 5, c64::new(0.3, -2.0), 5);
    }

    #[test]
    fn a_matrix_without_dense_rows_has_no_border() {
        check(400, 0, 1.0f64, 0);
        check(400, 0, c64::new(1.0, 1.0), 0);
    }

    #[test]
    fn a_dense_matrix_is_all_border() {
        check(100, 100, 1.0f64, 100);
        check(100, 100, c64::new(0.0, 1.0), 100);
    }

    #[test]
    fn a_rectangular_matrix_is_refused() {
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(3, 4, &[Triplet::new(0, 0, 1.0)]).unwrap();
        assert!(matches!(
            BorderedLu::new(a.as_ref()),
            Err(BorderedLuError::NotSquare(3, 4))
        ));
    }
}
