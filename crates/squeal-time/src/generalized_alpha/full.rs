//! Newton on every dof: the whole Newton matrix c_m M + c_d D + c_k K + the
//! nonlinear tangents is factorized whenever the tangent is refreshed (a
//! modified Newton: the tangent is kept while the iteration contracts fast).

use faer::linalg::matmul::matmul;
use faer::{Accum, Col, Mat, Par};

use super::{
    max_abs, rounding_floor, Coefficients, Counters, GeneralizedAlphaOptions, StepFailure, StepStart,
};
use squeal_core::dense_lu::Lu;
use squeal_core::SecondOrderSystem;

/// The full-Newton solver's factors and scratch.
pub struct FullNewton {
    lu: Option<Lu>,
    kt: Mat<f64>,
    ct: Mat<f64>,
    /// The linear part of the Newton matrix, c_m M + c_d D + c_k K (the
    /// step is fixed, so it is built once).
    s0: Mat<f64>,
    /// (row, column) pairs where a nonlinear element can have a tangent.
    pairs: Vec<(usize, usize)>,
    /// F_out − K·origin: the load on the deviations.
    f_eff: Vec<f64>,
}

impl FullNewton {
    /// Builds the linear part of the Newton matrix for steps about `origin`.
    pub fn new(sys: &SecondOrderSystem, co: &Coefficients, origin: &[f64]) -> Self {
        let n = sys.dofs();
        let s0 = Mat::from_fn(n, n, |i, j| {
            co.c_m * sys.m[(i, j)] + co.c_d * sys.d[(i, j)] + co.c_k * sys.k[(i, j)]
        });
        FullNewton {
            lu: None,
            kt: Mat::zeros(n, n),
            ct: Mat::zeros(n, n),
            s0,
            pairs: sys.fnl.element_dof_pairs(),
            f_eff: (0..n)
                .map(|i| sys.f_out[i] - (0..n).map(|j| sys.k[(i, j)] * origin[j]).sum::<f64>())
                .collect(),
        }
    }

    /// The end-of-step displacement.
    pub fn solve(
        &mut self,
        sys: &SecondOrderSystem,
        co: &Coefficients,
        opt: &GeneralizedAlphaOptions,
        s: StepStart,
        count: &mut Counters,
    ) -> Result<Vec<f64>, StepFailure> {
        let n = sys.dofs();
        let (h, am, af) = (co.h, co.am, co.af);
        let mut ws = sys.fnl.workspace();
        // Predictor: constant acceleration.
        let mut x: Vec<f64> = (0..n)
            .map(|i| s.u[i] + h * s.v[i] + 0.5 * h * h * s.a[i])
            .collect();
        let (mut a1, mut v1, mut uf, mut vf) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut uf_abs = vec![0.0; n];
        let mut fnl = vec![0.0; n];
        let mut refreshed = false;
        let mut prev_norm = f64::INFINITY;
        for it in 0..opt.max_newton {
            for i in 0..n {
                (a1[i], v1[i]) = co.end_rates(x[i], s.u[i], s.v[i], s.a[i]);
                uf[i] = (1.0 - af) * x[i] + af * s.u[i];
                vf[i] = (1.0 - af) * v1[i] + af * s.v[i];
                uf_abs[i] = s.origin[i] + uf[i];
            }
            let need_tangent = self.lu.is_none() || (it > 0 && !refreshed && it % 4 == 0);
            if need_tangent {
                sys.fnl
                    .tangent(&uf_abs, &vf, &mut fnl, &mut self.kt, Some(&mut self.ct), &mut ws);
            } else {
                sys.fnl.eval(&uf_abs, &vf, &mut fnl, &mut ws);
            }
            // R = M a_m + D v_f + K u_f + F_nl − (F_out − K·origin), u_f the
            // deviation, the products by faer's
            // mat-vec, sequential: a parallel product of this size costs more
            // in synchronization than it saves (the LU below is parallel only
            // from `dense_lu::PARALLEL_FROM` rows).
            let amv = Col::<f64>::from_fn(n, |j| (1.0 - am) * a1[j] + am * s.a[j]);
            let (vfc, ufc) = (
                Col::<f64>::from_fn(n, |j| vf[j]),
                Col::<f64>::from_fn(n, |j| uf[j]),
            );
            let mut lin = Col::<f64>::zeros(n);
            for (mat, vec, accum) in [
                (&sys.m, &amv, Accum::Replace),
                (&sys.d, &vfc, Accum::Add),
                (&sys.k, &ufc, Accum::Add),
            ] {
                matmul(lin.as_mat_mut(), accum, mat.as_ref(), vec.as_mat(), 1.0, Par::Seq);
            }
            let r = Col::<f64>::from_fn(n, |i| -(lin[i] + fnl[i] - self.f_eff[i]));
            if need_tangent {
                let mut jac = self.s0.clone();
                for &(i, j) in &self.pairs {
                    jac[(i, j)] += co.c_d * self.ct[(i, j)] + co.c_k * self.kt[(i, j)];
                }
                self.lu = Some(Lu::new(jac.as_ref()));
                count.factorizations += 1;
                refreshed = true;
            }
            let dx = self.lu.as_ref().expect("factorized").solve(r.as_mat());
            let dx = dx.col(0);
            count.newton_iterations += 1;
            let dnorm = max_abs(dx.iter().copied());
            if !dnorm.is_finite() {
                return Err(StepFailure::NonFinite);
            }
            for i in 0..n {
                x[i] += dx[i];
            }
            let step_norm = max_abs((0..n).map(|i| x[i] - s.u[i]));
            if dnorm
                <= (opt.tol * step_norm)
                    .max(rounding_floor(s.origin.iter().zip(x.iter()).map(|(o, x)| o + x)))
            {
                return Ok(x);
            }
            // A slow modified-Newton contraction: refresh the tangent next time.
            if dnorm > 0.5 * prev_norm && !refreshed {
                self.lu = None;
            }
            prev_norm = dnorm;
        }
        Err(StepFailure::NoConvergence(opt.max_newton))
    }
}
