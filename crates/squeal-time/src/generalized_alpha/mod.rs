//! The generalized-α method (Chung & Hulbert, J. Appl. Mech. 60, 1993) for
//! M ü + D u̇ + K u + F_nl(u, u̇) = F_out, with a fixed step, Newton iterations on
//! the end-of-step displacement and the exact tangent of the nonlinear forces.
//! Second-order accurate; ρ∞ = 1 is the trapezoidal rule (no numerical
//! damping), smaller ρ∞ damps the highest (unresolved) modes.

use faer::linalg::matmul::matmul;
use faer::linalg::solvers::Solve;
use faer::{Accum, Col, Mat, Par};

use super::dopri5::IntegrationError;
use squeal_core::SecondOrderSystem;

/// Settings.
#[derive(Clone, Debug)]
pub struct GeneralizedAlphaOptions {
    /// Time step \[s\].
    pub h: f64,
    /// Spectral radius at infinite frequency, in [0, 1].
    pub rho_inf: f64,
    /// Newton stops when the update is below `tol` times the step's displacement.
    pub tol: f64,
    pub max_newton: usize,
}

impl GeneralizedAlphaOptions {
    pub fn new(h: f64) -> Self {
        GeneralizedAlphaOptions {
            h,
            rho_inf: 1.0,
            tol: 1e-10,
            max_newton: 25,
        }
    }
}

/// The integrator state.
pub struct GeneralizedAlpha {
    opt: GeneralizedAlphaOptions,
    am: f64,
    af: f64,
    beta: f64,
    gamma: f64,
    pub t: f64,
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
    lu: Option<faer::linalg::solvers::PartialPivLu<f64>>,
    pub steps: usize,
    pub newton_iterations: usize,
    pub factorizations: usize,
    kt: Mat<f64>,
    ct: Mat<f64>,
    /// The linear part of the Newton matrix, c_m M + c_d D + (1 − α_f) K (the
    /// step is fixed, so it is built once).
    s0: Mat<f64>,
    /// (row, column) pairs where a nonlinear element can have a tangent.
    pairs: Vec<(usize, usize)>,
    /// Newton-matrix coefficients of the damping and stiffness terms,
    /// (1 − α_f) γ / (β h) and 1 − α_f (fixed with the step).
    c_d: f64,
    c_k: f64,
}

impl GeneralizedAlpha {
    /// Starts at (t0, u0, v0); the initial acceleration comes from the equation.
    pub fn new(
        sys: &SecondOrderSystem,
        t0: f64,
        u0: &[f64],
        v0: &[f64],
        opt: GeneralizedAlphaOptions,
    ) -> Self {
        let n = sys.dofs();
        let rho = opt.rho_inf.clamp(0.0, 1.0);
        let am = (2.0 * rho - 1.0) / (rho + 1.0);
        let af = rho / (rho + 1.0);
        let gamma = 0.5 - am + af;
        let beta = 0.25 * (1.0 - am + af).powi(2);
        let mut a = vec![0.0; n];
        let mut s = sys.scratch();
        sys.acceleration(u0, v0, &mut a, &mut s);
        let h = opt.h;
        let (c_m, c_d, c_k) = (
            (1.0 - am) / (beta * h * h),
            (1.0 - af) * gamma / (beta * h),
            1.0 - af,
        );
        let s0 = Mat::from_fn(n, n, |i, j| {
            c_m * sys.m[(i, j)] + c_d * sys.d[(i, j)] + c_k * sys.k[(i, j)]
        });
        let pairs = sys.fnl.element_dof_pairs();
        GeneralizedAlpha {
            opt,
            am,
            af,
            beta,
            gamma,
            t: t0,
            u: u0.to_vec(),
            v: v0.to_vec(),
            a,
            lu: None,
            steps: 0,
            newton_iterations: 0,
            factorizations: 0,
            kt: Mat::zeros(n, n),
            ct: Mat::zeros(n, n),
            s0,
            pairs,
            c_d,
            c_k,
        }
    }

    /// Step size.
    pub fn h(&self) -> f64 {
        self.opt.h
    }

    /// One step of size h.
    pub fn step(&mut self, sys: &SecondOrderSystem) -> Result<(), IntegrationError> {
        let n = sys.dofs();
        let h = self.opt.h;
        let (am, af, beta, gamma) = (self.am, self.af, self.beta, self.gamma);
        let mut ws = sys.fnl.workspace();
        // Predictor: constant acceleration.
        let mut x: Vec<f64> = (0..n)
            .map(|i| self.u[i] + h * self.v[i] + 0.5 * h * h * self.a[i])
            .collect();
        let (mut a1, mut v1, mut uf, mut vf) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut fnl = vec![0.0; n];
        let mut refreshed = false;
        let mut prev_norm = f64::INFINITY;
        let (c_d, c_k) = (self.c_d, self.c_k);
        for it in 0..self.opt.max_newton {
            for i in 0..n {
                a1[i] = (x[i] - self.u[i] - h * self.v[i]) / (beta * h * h) - (0.5 / beta - 1.0) * self.a[i];
                v1[i] = self.v[i] + h * ((1.0 - gamma) * self.a[i] + gamma * a1[i]);
                uf[i] = (1.0 - af) * x[i] + af * self.u[i];
                vf[i] = (1.0 - af) * v1[i] + af * self.v[i];
            }
            let need_tangent = self.lu.is_none() || (it > 0 && !refreshed && it % 4 == 0);
            if need_tangent {
                sys.fnl
                    .tangent(&uf, &vf, &mut fnl, &mut self.kt, Some(&mut self.ct), &mut ws);
            } else {
                sys.fnl.eval(&uf, &vf, &mut fnl, &mut ws);
            }
            // R = M a_m + D v_f + K u_f + F_nl − F_out, the products by faer's
            // mat-vec (a scalar loop over (i, j) was half of the step's time).
            // The products are sequential: a parallel product of this size
            // costs more in synchronization than it saves. (The LU below
            // follows faer's global parallelism; `squeal run` sets it to
            // sequential while its integrations share the cores.)
            let amv = Col::<f64>::from_fn(n, |j| (1.0 - am) * a1[j] + am * self.a[j]);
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
            let r = Col::<f64>::from_fn(n, |i| -(lin[i] + fnl[i] - sys.f_out[i]));
            if need_tangent {
                let mut jac = self.s0.clone();
                for &(i, j) in &self.pairs {
                    jac[(i, j)] += c_d * self.ct[(i, j)] + c_k * self.kt[(i, j)];
                }
                self.lu = Some(jac.partial_piv_lu());
                self.factorizations += 1;
                refreshed = true;
            }
            let dx = self.lu.as_ref().expect("factorized").solve(&r);
            self.newton_iterations += 1;
            let dnorm = dx.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if !dnorm.is_finite() {
                return Err(IntegrationError::NonFinite { t: self.t + h });
            }
            for i in 0..n {
                x[i] += dx[i];
            }
            let step_norm = (0..n).fold(0.0f64, |m, i| m.max((x[i] - self.u[i]).abs()));
            // Rounding floor: updates at the level of the last bits of x.
            let floor = 8.0 * f64::EPSILON * x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if dnorm <= (self.opt.tol * step_norm).max(floor) {
                for i in 0..n {
                    a1[i] =
                        (x[i] - self.u[i] - h * self.v[i]) / (beta * h * h) - (0.5 / beta - 1.0) * self.a[i];
                    v1[i] = self.v[i] + h * ((1.0 - gamma) * self.a[i] + gamma * a1[i]);
                }
                self.u = x;
                self.v = v1;
                self.a = a1;
                self.t += h;
                self.steps += 1;
                return Ok(());
            }
            // A slow modified-Newton contraction: refresh the tangent next time.
            if dnorm > 0.5 * prev_norm && !refreshed {
                self.lu = None;
            }
            prev_norm = dnorm;
        }
        Err(IntegrationError::Newton {
            t: self.t + h,
            why: format!(
                "no convergence in {} iterations; reduce the time step",
                self.opt.max_newton
            ),
        })
    }
}
