//! The second-order system of eq. (1), M ü + D u̇ + K u + F_nl(u, u̇) = F_out, in
//! the form the integrators need: accelerations (explicit schemes) and the
//! effective tangent (implicit schemes).

use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::Mat;

use crate::model::Model;
use crate::nonlinear::{NonlinearForces, Workspace};

/// M ü + D u̇ + K u + F_nl(u, u̇) = F_out with precomputed M⁻¹ products.
#[derive(Debug)]
pub struct SecondOrderSystem {
    pub m: Mat<f64>,
    pub d: Mat<f64>,
    pub k: Mat<f64>,
    pub f_out: Vec<f64>,
    pub fnl: NonlinearForces,
    /// Row-major n × 2n matrix [M⁻¹K | M⁻¹D].
    minv_kd: Vec<f64>,
    /// M⁻¹ F_out.
    minv_f: Vec<f64>,
    /// Dofs touched by a nonlinear element, and row-major n × n_nl columns of M⁻¹.
    nl_dofs: Vec<usize>,
    minv_nl: Vec<f64>,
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
        let mk = lu.solve(&k);
        let md = lu.solve(&d);
        let mut minv_kd = vec![0.0; n * 2 * n];
        for i in 0..n {
            for j in 0..n {
                minv_kd[i * 2 * n + j] = mk[(i, j)];
                minv_kd[i * 2 * n + n + j] = md[(i, j)];
            }
        }
        let minv_f: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| minv[(i, j)] * f_out[j]).sum())
            .collect();
        let mut nl_dofs: Vec<usize> = fnl.elements().iter().flat_map(|e| e.dofs().to_vec()).collect();
        nl_dofs.sort_unstable();
        nl_dofs.dedup();
        let q = nl_dofs.len();
        let mut minv_nl = vec![0.0; n * q];
        for i in 0..n {
            for (c, &j) in nl_dofs.iter().enumerate() {
                minv_nl[i * q + c] = minv[(i, j)];
            }
        }
        Some(SecondOrderSystem {
            m,
            d,
            k,
            f_out,
            fnl,
            minv_kd,
            minv_f,
            nl_dofs,
            minv_nl,
        })
    }

    /// The system of `model` at friction coefficient `mu`.
    pub fn from_model(model: &Model, mu: f64) -> Option<Self> {
        Self::new(
            model.mass.clone(),
            model.damping_matrix(),
            model.stiffness.clone(),
            model.load_vector(),
            model.nonlinear_forces(mu),
        )
    }

    /// The dofs a nonlinear element touches (sorted).
    pub fn nonlinear_dofs(&self) -> &[usize] {
        &self.nl_dofs
    }

    /// Number of dofs.
    pub fn dofs(&self) -> usize {
        self.m.nrows()
    }

    /// Scratch for [`Self::acceleration`].
    pub fn scratch(&self) -> Scratch {
        Scratch {
            ws: self.fnl.workspace(),
            f: vec![0.0; self.dofs()],
            y: vec![0.0; 2 * self.dofs()],
        }
    }

    /// ü = M⁻¹(F_out − K u − D v − F_nl(u, v)), written into `a`. Allocation free.
    pub fn acceleration(&self, u: &[f64], v: &[f64], a: &mut [f64], s: &mut Scratch) {
        let n = self.dofs();
        s.y[..n].copy_from_slice(u);
        s.y[n..].copy_from_slice(v);
        self.fnl.eval(u, v, &mut s.f, &mut s.ws);
        let q = self.nl_dofs.len();
        for i in 0..n {
            let row = &self.minv_kd[i * 2 * n..(i + 1) * 2 * n];
            let mut acc = self.minv_f[i];
            for (r, y) in row.iter().zip(&s.y) {
                acc -= r * y;
            }
            let nl = &self.minv_nl[i * q..(i + 1) * q];
            for (c, &j) in self.nl_dofs.iter().enumerate() {
                acc -= nl[c] * s.f[j];
            }
            a[i] = acc;
        }
    }
}

/// Scratch space of [`SecondOrderSystem::acceleration`].
#[derive(Clone, Debug)]
pub struct Scratch {
    ws: Workspace,
    f: Vec<f64>,
    y: Vec<f64>,
}
