//! Craig–Bampton reduction of one component onto its boundary dofs plus its
//! lowest fixed-interface modes:
//!
//!   u = T q,  T = [[I, 0], [Ψ, Φ]],  Ψ = −K_II⁻¹ K_IB (static constraint modes),
//!   Φ: the lowest modes of (K_II, M_II) (boundary fixed), M_II-orthonormal,
//!
//! with the reduced matrices K_r = Tᵀ K T and M_r = Tᵀ M T. The boundary dofs
//! stay physical, so contact elements and loads act on them unchanged, and the
//! displacement of every FE dof is recovered from q by T (eq.-free: this is the
//! reduction the paper's §2 describes).

use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, SparseColMatRef, Triplet};
use faer::{Mat, MatRef, Par, Side};

use super::sparse_eigen::{lowest_modes, EigenError};

/// A reduced component.
#[derive(Clone, Debug)]
pub struct CraigBampton {
    /// Boundary dofs (indices into the component's free dofs), in reduced order.
    pub boundary: Vec<usize>,
    /// Interior dofs (indices into the free dofs), the row order of Ψ and Φ.
    pub interior: Vec<usize>,
    /// Static constraint modes Ψ (n_I × n_B).
    pub constraint_modes: Mat<f64>,
    /// Fixed-interface modes Φ (n_I × n_m), M_II-orthonormal.
    pub normal_modes: Mat<f64>,
    /// Eigenvalues ω² of the fixed-interface modes.
    pub modal_eigenvalues: Vec<f64>,
    /// Reduced stiffness Tᵀ K T ((n_B + n_m)²), boundary first.
    pub stiffness: Mat<f64>,
    /// Reduced mass Tᵀ M T.
    pub mass: Mat<f64>,
}

/// Why a reduction failed.
#[derive(Debug, thiserror::Error)]
pub enum ReductionError {
    #[error("boundary dof {0} is out of range or repeated")]
    BadBoundary(usize),
    #[error("the interior stiffness K_II is singular or indefinite (is the component held by its boundary and supports?): {0}")]
    Singular(String),
    #[error("fixed-interface modes: {0}")]
    Eigen(#[from] EigenError),
    #[error("asked for {asked} fixed-interface modes but the interior has only {available} dofs")]
    TooManyModes { asked: usize, available: usize },
}

impl CraigBampton {
    /// Reduces (K, M) (free dofs, both triangles stored) onto `boundary` plus
    /// `modes` fixed-interface modes.
    pub fn reduce(
        k: SparseColMatRef<'_, usize, f64>,
        m: SparseColMatRef<'_, usize, f64>,
        boundary: &[usize],
        modes: usize,
    ) -> Result<CraigBampton, ReductionError> {
        let n = k.nrows();
        let mut slot = vec![None; n];
        for (j, &b) in boundary.iter().enumerate() {
            if b >= n || slot[b].is_some() {
                return Err(ReductionError::BadBoundary(b));
            }
            slot[b] = Some(Place::Boundary(j));
        }
        let mut interior = Vec::with_capacity(n - boundary.len());
        for d in 0..n {
            if slot[d].is_none() {
                slot[d] = Some(Place::Interior(interior.len()));
                interior.push(d);
            }
        }
        let ni = interior.len();
        let nb = boundary.len();
        if modes > ni {
            return Err(ReductionError::TooManyModes {
                asked: modes,
                available: ni,
            });
        }
        let slot: Vec<Place> = slot.into_iter().map(|s| s.expect("every dof placed")).collect();
        let (k_ii, k_ib) = split(k, &slot, ni, nb);
        let (m_ii, _) = split(m, &slot, ni, nb);

        // Ψ = −K_II⁻¹ K_IB.
        let llt = k_ii
            .sp_cholesky(Side::Lower)
            .map_err(|e| ReductionError::Singular(format!("{e:?}")))?;
        let mut psi = k_ib;
        llt.solve_in_place(psi.as_mut());
        psi *= faer::Scale(-1.0);

        let fixed = lowest_modes(k_ii.as_ref(), m_ii.as_ref(), modes, 0.0)?;
        let phi = fixed.vectors;

        // T on the free dofs (rows in free order), then K_r = Tᵀ K T, M_r = Tᵀ M T.
        let r = nb + modes;
        let mut t = Mat::<f64>::zeros(n, r);
        for (d, s) in slot.iter().enumerate() {
            match *s {
                Place::Boundary(j) => t[(d, j)] = 1.0,
                Place::Interior(i) => {
                    for j in 0..nb {
                        t[(d, j)] = psi[(i, j)];
                    }
                    for j in 0..modes {
                        t[(d, nb + j)] = phi[(i, j)];
                    }
                }
            }
        }
        let stiffness = project(k, t.as_ref());
        let mass = project(m, t.as_ref());
        Ok(CraigBampton {
            boundary: boundary.to_vec(),
            interior,
            constraint_modes: psi,
            normal_modes: phi,
            modal_eigenvalues: fixed.eigenvalues,
            stiffness,
            mass,
        })
    }

    /// Number of reduced coordinates (boundary dofs + modes).
    pub fn size(&self) -> usize {
        self.boundary.len() + self.normal_modes.ncols()
    }

    /// Free-dof displacement u = T q from reduced coordinates q.
    pub fn expand(&self, q: &[f64]) -> Vec<f64> {
        let nb = self.boundary.len();
        let nm = self.normal_modes.ncols();
        let n = nb + self.interior.len();
        let mut u = vec![0.0; n];
        for (j, &b) in self.boundary.iter().enumerate() {
            u[b] = q[j];
        }
        for (i, &d) in self.interior.iter().enumerate() {
            let mut v = 0.0;
            for j in 0..nb {
                v += self.constraint_modes[(i, j)] * q[j];
            }
            for j in 0..nm {
                v += self.normal_modes[(i, j)] * q[nb + j];
            }
            u[d] = v;
        }
        u
    }
}

#[derive(Clone, Copy, Debug)]
enum Place {
    Boundary(usize),
    Interior(usize),
}

/// K_II (sparse) and K_IB (dense) of a matrix partitioned by `slot`.
fn split(
    a: SparseColMatRef<'_, usize, f64>,
    slot: &[Place],
    ni: usize,
    nb: usize,
) -> (SparseColMat<usize, f64>, Mat<f64>) {
    let mut tii = Vec::new();
    let mut ib = Mat::<f64>::zeros(ni, nb);
    for c in 0..a.ncols() {
        let rows = a.row_idx_of_col_raw(c);
        let vals = a.val_of_col(c);
        for (&r, &v) in rows.iter().zip(vals) {
            match (slot[r], slot[c]) {
                (Place::Interior(i), Place::Interior(j)) => tii.push(Triplet::new(i, j, v)),
                (Place::Interior(i), Place::Boundary(j)) => ib[(i, j)] += v,
                _ => {}
            }
        }
    }
    let ii = SparseColMat::try_new_from_triplets(ni, ni, &tii).expect("indices in range by construction");
    (ii, ib)
}

/// Tᵀ A T, symmetrized.
fn project(a: SparseColMatRef<'_, usize, f64>, t: MatRef<'_, f64>) -> Mat<f64> {
    let mut at = Mat::<f64>::zeros(a.nrows(), t.ncols());
    faer::sparse::linalg::matmul::sparse_dense_matmul(
        at.as_mut(),
        faer::Accum::Replace,
        a,
        t,
        1.0,
        Par::rayon(0),
    );
    let p = t.transpose() * &at;
    let r = p.nrows();
    Mat::from_fn(r, r, |i, j| 0.5 * (p[(i, j)] + p[(j, i)]))
}
