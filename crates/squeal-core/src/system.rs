//! The second-order system of eq. (1), M ü + D u̇ + K u + F_nl(u, u̇) = F_out, in
//! the form the integrators need: accelerations (explicit schemes) and the
//! effective tangent (implicit schemes).

use faer::linalg::matmul::matmul;
use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::{Accum, Col, ColMut, ColRef, Mat, Par};

use crate::model::Model;
use crate::nonlinear::{DofSubset, NonlinearForces, Workspace};

/// M ü + D u̇ + K u + F_nl(u, u̇) = F_out with precomputed M⁻¹ products.
#[derive(Debug)]
pub struct SecondOrderSystem {
    pub m: Mat<f64>,
    pub d: Mat<f64>,
    pub k: Mat<f64>,
    pub f_out: Vec<f64>,
    pub fnl: NonlinearForces,
    /// [M⁻¹K | M⁻¹D]ᵀ, 2n × n: the product with [u; v] runs over its columns
    /// as dot products.
    minv_kd_t: Mat<f64>,
    /// M⁻¹ F_out.
    minv_f: Col<f64>,
    /// The dofs touched by a nonlinear element, and the columns of M⁻¹ at them.
    nl: DofSubset,
    minv_nl: Mat<f64>,
}

impl SecondOrderSystem {
    /// A system from its matrices and nonlinear forces. Fails if M is singular.
    pub fn new(m: Mat<f64>, d: Mat<f64>, k: Mat<f64>, f_out: Vec<f64>, fnl: NonlinearForces) -> Option<Self> {
        let n = m.nrows();
        let lu = m.partial_piv_lu();
        let minv = lu.inverse();
        if !minv.col_iter().all(|c| c.iter().all(|x| x.is_finite())) {
            return None;
        }
        let (mk, md) = (lu.solve(&k), lu.solve(&d));
        let minv_kd_t = Mat::from_fn(2 * n, n, |j, i| if j < n { mk[(i, j)] } else { md[(i, j - n)] });
        let minv_f = lu.solve(Col::<f64>::from_fn(n, |i| f_out[i]));
        let nl = fnl.subset();
        let minv_nl = Mat::from_fn(n, nl.len(), |i, c| minv[(i, nl.dofs()[c])]);
        Some(SecondOrderSystem {
            m,
            d,
            k,
            f_out,
            fnl,
            minv_kd_t,
            minv_f,
            nl,
            minv_nl,
        })
    }

    /// The system of `model` at friction coefficient `mu`.
    pub fn from_model(model: &Model, mu: f64) -> Option<Self> {
        Self::new(
            model.mass.to_dense(),
            model.damping_matrix(),
            model.stiffness.to_dense(),
            model.load_vector(),
            model.nonlinear_forces(mu),
        )
    }

    /// The dofs a nonlinear element touches (sorted).
    pub fn nonlinear_dofs(&self) -> &[usize] {
        self.nl.dofs()
    }

    /// The nonlinear dofs as the subset the force laws evaluate on.
    pub fn nonlinear_subset(&self) -> &DofSubset {
        &self.nl
    }

    /// Number of dofs.
    pub fn dofs(&self) -> usize {
        self.m.nrows()
    }

    /// Scratch for [`Self::acceleration`].
    pub fn scratch(&self) -> Scratch {
        let q = self.nl.len();
        Scratch {
            ws: self.fnl.workspace(),
            y: Col::zeros(2 * self.dofs()),
            u: vec![0.0; q],
            v: vec![0.0; q],
            f: vec![0.0; q],
        }
    }

    /// ü = M⁻¹(F_out − K u − D v − F_nl(u, v)), written into `a`. Allocation
    /// free; the products are sequential (a parallel product of this size
    /// costs more in synchronization than it saves).
    pub fn acceleration(&self, u: &[f64], v: &[f64], a: &mut [f64], s: &mut Scratch) {
        let n = self.dofs();
        for i in 0..n {
            s.y[i] = u[i];
            s.y[n + i] = v[i];
        }
        for (c, &g) in self.nl.dofs().iter().enumerate() {
            s.u[c] = u[g];
            s.v[c] = v[g];
        }
        self.fnl.eval_subset(&self.nl, &s.u, &s.v, &mut s.f, &mut s.ws);
        if n <= SMALL_PRODUCT {
            self.small_products(a, s);
        } else {
            self.faer_products(a, s);
        }
    }

    /// The products of [`Self::acceleration`] by faer, after the forces are
    /// in `s.f`.
    fn faer_products(&self, a: &mut [f64], s: &Scratch) {
        let mut acc = ColMut::from_slice_mut(a);
        acc.copy_from(&self.minv_f);
        matmul(
            acc.as_mut().as_mat_mut(),
            Accum::Add,
            self.minv_kd_t.transpose(),
            s.y.as_mat(),
            -1.0,
            Par::Seq,
        );
        let f = ColRef::from_slice(&s.f);
        matmul(
            acc.as_mat_mut(),
            Accum::Add,
            self.minv_nl.as_ref(),
            f.as_mat(),
            -1.0,
            Par::Seq,
        );
    }
}

/// Up to this many dofs [`SecondOrderSystem::acceleration`] forms its
/// products by plain dot products: faer's product costs a fixed overhead per
/// call that a 7-dof model's whole right-hand side does not repay (25 % slower
/// Runge–Kutta on the two-mode model, `squeal bench` B4).
const SMALL_PRODUCT: usize = 32;

impl SecondOrderSystem {
    /// The products of [`Self::acceleration`] for a small model, after the
    /// forces are in `s.f`.
    fn small_products(&self, a: &mut [f64], s: &Scratch) {
        let (n, q) = (self.dofs(), s.f.len());
        for i in 0..n {
            let col = self.minv_kd_t.col(i);
            let mut x = self.minv_f[i];
            for j in 0..2 * n {
                x -= col[j] * s.y[j];
            }
            for c in 0..q {
                x -= self.minv_nl[(i, c)] * s.f[c];
            }
            a[i] = x;
        }
    }
}

/// Scratch space of [`SecondOrderSystem::acceleration`].
#[derive(Clone, Debug)]
pub struct Scratch {
    ws: Workspace,
    y: Col<f64>,
    u: Vec<f64>,
    v: Vec<f64>,
    f: Vec<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::examples::two_mode;

    /// The dot-product path of a small model and faer's products give the
    /// same acceleration, with the contacts closed and open.
    #[test]
    fn small_and_faer_products_agree() {
        let sys = SecondOrderSystem::from_model(&two_mode(), 0.3).unwrap();
        let n = sys.dofs();
        let mut s = sys.scratch();
        for scale in [1e-6, -1e-3] {
            let u: Vec<f64> = (0..n).map(|i| scale * (1.0 + i as f64).sin()).collect();
            let v: Vec<f64> = (0..n).map(|i| 1e3 * scale * (2.0 + i as f64).cos()).collect();
            let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
            sys.acceleration(&u, &v, &mut a, &mut s);
            sys.faer_products(&mut b, &s);
            let top = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            assert!(top > 0.0);
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).abs() <= 1e-12 * top, "{x} vs {y}");
            }
        }
    }
}
