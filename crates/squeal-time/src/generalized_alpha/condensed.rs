//! Newton on the nonlinear elements only: the contact gaps, or the dofs the
//! elements touch.
//!
//! The step's equations are R(x) = S₀ x + b + F_nl(u_f) = 0 for the end
//! displacement x, where S₀ = c_m M + c_d D + c_k K is constant for a fixed
//! step and b collects the start state's terms. With z = −S₀⁻¹ b (the end
//! displacement if the nonlinear forces vanished) the solution is
//! x = z − S₀⁻¹ F_nl, and F_nl lives on few dofs:
//! - **on the gaps** ([`GapNewton`]), when every element is a scalar-gap law
//!   F = B f(δ) of displacement alone (the contacts): δ = d₀ − c_k V f(δ) with
//!   V = Aᵀ S₀⁻¹ B, one unknown per contact;
//! - **on the element dofs** ([`DofNewton`]) otherwise: x_c = z_c − W F_c(x_c)
//!   with W = Eᵀ S₀⁻¹ E on the q dofs the elements touch.
//!
//! A step costs one product of the n × 2n matrix S₀⁻¹ [D K] with the start
//! state (the mass term folds into the other two, see
//! `CondensedNewton::linear_solution`), the small Newton iterations and one
//! product of S₀⁻¹ B (or S₀⁻¹ E) with the forces: nothing of size n is
//! factorized after the first step.
//! (Written here, not taken from a crate: the split into a once-factorized
//! linear part and a small nonlinear one is the method; faer provides the
//! factorizations and products it is built from.)

use faer::linalg::matmul::matmul;
use faer::linalg::solvers::{PartialPivLu, Solve};
use faer::{Accum, Col, ColRef, Mat, Par};

use super::{
    max_abs, rounding_floor, Coefficients, Counters, GeneralizedAlphaOptions, StepFailure, StepStart,
};
use squeal_core::dense_lu::Lu;
use squeal_core::nonlinear::{DofSubset, GapLaw, Workspace};
use squeal_core::SecondOrderSystem;

/// The condensed solver: the linear part and the reduced Newton.
pub struct CondensedNewton {
    /// (S₀⁻¹ [D K])ᵀ, 2n × n, or (S₀⁻¹ K)ᵀ when D = 0: the product runs
    /// over its columns as dot products, a quarter faster than over the
    /// columns of S₀⁻¹ [D K].
    s0_inv_dk_t: Mat<f64>,
    /// Whether D is zero (the product has no D half).
    undamped: bool,
    /// S₀⁻¹ (F_out − K·origin).
    s0_inv_f: Col<f64>,
    /// The start-state vector [w_D; w_K] of [`Self::linear_solution`].
    lin: Col<f64>,
    /// The end displacement without nonlinear forces.
    z: Col<f64>,
    reduced: Reduced,
}

enum Reduced {
    /// No nonlinear element: x = z.
    Linear,
    Gaps(GapNewton),
    Dofs(DofNewton),
}

impl CondensedNewton {
    /// Factorizes S₀ once and forms the products the steps about `origin`
    /// use; Newton runs on the gaps when every element allows it, else on the
    /// element dofs.
    pub fn new(sys: &SecondOrderSystem, co: &Coefficients, origin: &[f64]) -> Self {
        let n = sys.dofs();
        let s0 = Mat::from_fn(n, n, |i, j| {
            co.c_m * sys.m[(i, j)] + co.c_d * sys.d[(i, j)] + co.c_k * sys.k[(i, j)]
        });
        let lu = s0.partial_piv_lu();
        let undamped = sys.d.col_iter().all(|c| c.iter().all(|&x| x == 0.0));
        let blocks = if undamped { 1 } else { 2 };
        let dk = Mat::from_fn(n, blocks * n, |i, j| match (undamped, j / n) {
            (false, 0) => sys.d[(i, j)],
            _ => sys.k[(i, j % n)],
        });
        let reduced = if sys.fnl.elements().is_empty() {
            Reduced::Linear
        } else {
            match GapNewton::new(sys, &lu, origin) {
                Some(g) => Reduced::Gaps(g),
                None => Reduced::Dofs(DofNewton::new(sys, &lu)),
            }
        };
        CondensedNewton {
            s0_inv_dk_t: lu.solve(&dk).transpose().to_owned(),
            undamped,
            s0_inv_f: lu.solve(Col::<f64>::from_fn(n, |i| {
                sys.f_out[i] - (0..n).map(|j| sys.k[(i, j)] * origin[j]).sum::<f64>()
            })),
            lin: Col::zeros(blocks * n),
            z: Col::zeros(n),
            reduced,
        }
    }

    /// Whether Newton runs on the contact gaps (else on dofs, or not at all).
    pub fn on_gaps(&self) -> bool {
        matches!(self.reduced, Reduced::Gaps(_))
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
        self.linear_solution(co, s);
        let mut x = self.z.clone();
        match &mut self.reduced {
            Reduced::Linear => {}
            Reduced::Gaps(g) => g.solve(sys, co, opt, s, &self.z, &mut x, count)?,
            Reduced::Dofs(d) => d.solve(sys, co, opt, s, &self.z, &mut x, count)?,
        }
        Ok(x.iter().copied().collect())
    }

    /// z = −S₀⁻¹ b. With S₀ = c_m M + c_d D + c_k K the mass term folds into
    /// the other two, so that
    /// z = S₀⁻¹(F_out − K·origin) + (u + h v − κ a) + S₀⁻¹D w_D + S₀⁻¹K w_K with
    /// w_D = −v − (1 − α_f) h λ a and w_K = −u − (1 − α_f)(h v − κ a)
    /// ([`Coefficients::kappa`], [`Coefficients::lambda`]), u the deviation
    /// from the origin: two products of size n², not three, and no
    /// cancellation of the O(u/h²) terms.
    fn linear_solution(&mut self, co: &Coefficients, s: StepStart) {
        let n = s.u.len();
        let (h, c) = (co.h, 1.0 - co.af);
        let k = if self.undamped { 0 } else { n };
        for i in 0..n {
            let (u, v, a) = (s.u[i], s.v[i], s.a[i]);
            if !self.undamped {
                self.lin[i] = -v - c * h * co.lambda * a;
            }
            self.lin[k + i] = -u - c * (h * v - co.kappa * a);
            self.z[i] = self.s0_inv_f[i] + u + h * v - co.kappa * a;
        }
        matmul(
            self.z.as_mat_mut(),
            Accum::Add,
            self.s0_inv_dk_t.transpose(),
            self.lin.as_mat(),
            1.0,
            Par::Seq,
        );
    }
}

/// Newton on the gaps δ (at u_f) of scalar-gap elements.
pub struct GapNewton {
    laws: Vec<GapLaw>,
    /// gap − a·origin: the gap of each law on the deviations.
    gaps: Vec<f64>,
    /// S₀⁻¹ B, n × n_c.
    s0_inv_b: Mat<f64>,
    /// V = Aᵀ S₀⁻¹ B, n_c × n_c.
    v: Mat<f64>,
    delta: Vec<f64>,
    f: Vec<f64>,
    slope: Vec<f64>,
    /// Newton residual and row-major Jacobian, n_c and n_c².
    phi: Vec<f64>,
    jac: Vec<f64>,
}

impl GapNewton {
    /// `None` unless every element is a scalar-gap law of displacement alone.
    fn new(sys: &SecondOrderSystem, lu: &PartialPivLu<f64>, origin: &[f64]) -> Option<Self> {
        let elements = sys.fnl.elements();
        if elements.iter().any(|e| e.uses_velocity()) {
            return None;
        }
        let laws: Vec<GapLaw> = elements
            .iter()
            .map(|e| GapLaw::of(e.as_ref()))
            .collect::<Option<_>>()?;
        let (n, nc) = (sys.dofs(), laws.len());
        let mut b = Mat::<f64>::zeros(n, nc);
        for (e, law) in laws.iter().enumerate() {
            for (&d, &be) in law.dofs.iter().zip(&law.b) {
                b[(d, e)] += be;
            }
        }
        let s0_inv_b = lu.solve(&b);
        let v = Mat::from_fn(nc, nc, |r, c| {
            laws[r]
                .dofs
                .iter()
                .zip(&laws[r].a)
                .map(|(&d, a)| a * s0_inv_b[(d, c)])
                .sum()
        });
        Some(GapNewton {
            gaps: laws.iter().map(|l| -l.delta(origin)).collect(),
            laws,
            s0_inv_b,
            v,
            delta: vec![0.0; nc],
            f: vec![0.0; nc],
            slope: vec![0.0; nc],
            phi: vec![0.0; nc],
            jac: vec![0.0; nc * nc],
        })
    }

    /// Laws f(δ) and slopes at the current gaps.
    fn evaluate(&mut self, sys: &SecondOrderSystem) {
        for (e, law) in self.laws.iter().enumerate() {
            (self.f[e], self.slope[e]) = law.eval(sys.fnl.elements()[e].as_ref(), self.delta[e]);
        }
    }

    /// Φ(δ) = δ − d₀ + c_k V f(δ) = 0 from the predictor's gaps; then
    /// x = z − S₀⁻¹ B f(δ).
    #[allow(clippy::too_many_arguments)]
    fn solve(
        &mut self,
        sys: &SecondOrderSystem,
        co: &Coefficients,
        opt: &GeneralizedAlphaOptions,
        s: StepStart,
        z: &Col<f64>,
        x: &mut Col<f64>,
        count: &mut Counters,
    ) -> Result<(), StepFailure> {
        let (h, af, ck) = (co.h, co.af, co.c_k);
        let nc = self.laws.len();
        // δ at u_f = c_k x + α_f u is affine in x: δ(x) = c_k (a·x) + α_f (a·u) − gap.
        let at = |law: &GapLaw, x: &dyn Fn(usize) -> f64| -> f64 {
            law.dofs.iter().zip(&law.a).map(|(&d, a)| a * x(d)).sum()
        };
        let mut d0 = vec![0.0; nc];
        let mut start = vec![0.0; nc];
        for (e, law) in self.laws.iter().enumerate() {
            let (au, gap) = (at(law, &|d| s.u[d]), self.gaps[e]);
            d0[e] = ck * at(law, &|d| z[d]) + af * au - gap;
            start[e] = au - gap;
            let pred = at(law, &|d| s.u[d] + h * s.v[d] + 0.5 * h * h * s.a[d]);
            self.delta[e] = ck * pred + af * au - gap;
        }
        let mut converged = false;
        for _ in 0..opt.max_newton {
            self.evaluate(sys);
            for r in 0..nc {
                let mut vf = 0.0;
                for c in 0..nc {
                    let vrc = ck * self.v[(r, c)];
                    vf += vrc * self.f[c];
                    self.jac[r * nc + c] = vrc * self.slope[c] + f64::from(u8::from(r == c));
                }
                self.phi[r] = self.delta[r] - d0[r] + vf;
            }
            count.newton_iterations += 1;
            if !solve_small(&mut self.jac, &mut self.phi) {
                return Err(StepFailure::NonFinite);
            }
            let dnorm = max_abs(self.phi.iter().copied());
            if !dnorm.is_finite() {
                return Err(StepFailure::NonFinite);
            }
            for e in 0..nc {
                self.delta[e] -= self.phi[e];
            }
            let moved = max_abs((0..nc).map(|e| self.delta[e] - start[e]));
            if dnorm
                <= (opt.tol * moved).max(rounding_floor(
                    self.laws.iter().zip(&self.delta).map(|(l, d)| l.gap + d),
                ))
            {
                converged = true;
                break;
            }
        }
        if !converged {
            return Err(StepFailure::NoConvergence(opt.max_newton));
        }
        self.evaluate(sys);
        let f = ColRef::from_slice(&self.f);
        matmul(
            x.as_mat_mut(),
            Accum::Add,
            self.s0_inv_b.as_ref(),
            f.as_mat(),
            -1.0,
            Par::Seq,
        );
        Ok(())
    }
}

/// Newton on the dofs the elements touch, with the exact Jacobian.
pub struct DofNewton {
    sub: DofSubset,
    /// G = S₀⁻¹ E, n × q.
    g: Mat<f64>,
    /// W = Eᵀ S₀⁻¹ E, q × q.
    w: Mat<f64>,
    fc: Vec<f64>,
    kt: Mat<f64>,
    ct: Mat<f64>,
    ws: Workspace,
}

impl DofNewton {
    fn new(sys: &SecondOrderSystem, lu: &PartialPivLu<f64>) -> Self {
        let n = sys.dofs();
        let sub = sys.fnl.subset();
        let q = sub.len();
        let e = Mat::from_fn(n, q, |i, c| if sub.dofs()[c] == i { 1.0 } else { 0.0 });
        let g = lu.solve(&e);
        let w = Mat::from_fn(q, q, |r, c| g[(sub.dofs()[r], c)]);
        DofNewton {
            g,
            w,
            fc: vec![0.0; q],
            kt: Mat::zeros(q, q),
            ct: Mat::zeros(q, q),
            ws: sys.fnl.workspace(),
            sub,
        }
    }

    /// (u_f, v_f) on the subset's dofs for its end displacements `xc`
    /// (deviations; u_f is returned absolute, for the force laws).
    fn interpolated(&self, co: &Coefficients, s: StepStart, xc: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let af = co.af;
        self.sub
            .dofs()
            .iter()
            .zip(xc)
            .map(|(&g, &x)| {
                let (_, v1) = co.end_rates(x, s.u[g], s.v[g], s.a[g]);
                (
                    s.origin[g] + (1.0 - af) * x + af * s.u[g],
                    (1.0 - af) * v1 + af * s.v[g],
                )
            })
            .unzip()
    }

    /// H(x_c) = x_c − z_c + W F_c(x_c) = 0 from the constant-acceleration
    /// predictor; then x = z − G F_c.
    #[allow(clippy::too_many_arguments)]
    fn solve(
        &mut self,
        sys: &SecondOrderSystem,
        co: &Coefficients,
        opt: &GeneralizedAlphaOptions,
        s: StepStart,
        z: &Col<f64>,
        x: &mut Col<f64>,
        count: &mut Counters,
    ) -> Result<(), StepFailure> {
        let h = co.h;
        let dofs = self.sub.dofs().to_vec();
        let q = dofs.len();
        let mut xc: Vec<f64> = dofs
            .iter()
            .map(|&g| s.u[g] + h * s.v[g] + 0.5 * h * h * s.a[g])
            .collect();
        let mut converged = false;
        for _ in 0..opt.max_newton {
            let (uf, vf) = self.interpolated(co, s, &xc);
            sys.fnl.tangent_subset(
                &self.sub,
                &uf,
                &vf,
                &mut self.fc,
                &mut self.kt,
                Some(&mut self.ct),
                &mut self.ws,
            );
            let f = ColRef::from_slice(&self.fc);
            let mut hres = Col::<f64>::from_fn(q, |r| xc[r] - z[dofs[r]]);
            matmul(
                hres.as_mat_mut(),
                Accum::Add,
                self.w.as_ref(),
                f.as_mat(),
                1.0,
                Par::Seq,
            );
            let tangent = Mat::from_fn(q, q, |r, c| co.c_k * self.kt[(r, c)] + co.c_d * self.ct[(r, c)]);
            let mut jac = Mat::<f64>::identity(q, q);
            matmul(
                jac.as_mut(),
                Accum::Add,
                self.w.as_ref(),
                tangent.as_ref(),
                1.0,
                Par::Seq,
            );
            let dx = Lu::new(jac.as_ref()).solve(hres.as_mat());
            let dx = dx.col(0);
            count.newton_iterations += 1;
            let dnorm = max_abs(dx.iter().copied());
            if !dnorm.is_finite() {
                return Err(StepFailure::NonFinite);
            }
            for r in 0..q {
                xc[r] -= dx[r];
            }
            let step_norm = max_abs(dofs.iter().zip(&xc).map(|(&g, &x)| x - s.u[g]));
            if dnorm
                <= (opt.tol * step_norm).max(rounding_floor(
                    dofs.iter().zip(&xc).map(|(&g, x)| s.origin[g] + x),
                ))
            {
                converged = true;
                break;
            }
        }
        if !converged {
            return Err(StepFailure::NoConvergence(opt.max_newton));
        }
        let (uf, vf) = self.interpolated(co, s, &xc);
        sys.fnl
            .eval_subset(&self.sub, &uf, &vf, &mut self.fc, &mut self.ws);
        let f = ColRef::from_slice(&self.fc);
        matmul(
            x.as_mat_mut(),
            Accum::Add,
            self.g.as_ref(),
            f.as_mat(),
            -1.0,
            Par::Seq,
        );
        Ok(())
    }
}

/// Solves the small dense system `a x = b` in place (`a` row-major n × n, `b`
/// becomes x) by Gaussian elimination with partial pivoting; false if `a` is
/// singular. Written here because the Newton systems on the gaps have about
/// ten unknowns and are solved millions of times: a general LU's allocation
/// and dispatch cost more than the elimination itself at that size.
fn solve_small(a: &mut [f64], b: &mut [f64]) -> bool {
    let n = b.len();
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| a[i * n + k].abs().total_cmp(&a[j * n + k].abs()))
            .expect("k < n");
        let pivot = a[p * n + k];
        if pivot == 0.0 || !pivot.is_finite() {
            return false;
        }
        if p != k {
            for c in 0..n {
                a.swap(k * n + c, p * n + c);
            }
            b.swap(k, p);
        }
        for i in k + 1..n {
            let l = a[i * n + k] / pivot;
            if l != 0.0 {
                for c in k + 1..n {
                    a[i * n + c] -= l * a[k * n + c];
                }
                b[i] -= l * b[k];
            }
        }
    }
    for k in (0..n).rev() {
        let tail: f64 = (k + 1..n).map(|c| a[k * n + c] * b[c]).sum();
        b[k] = (b[k] - tail) / a[k * n + k];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::solve_small;

    /// The small solve against a known solution, with a row exchange forced
    /// by a zero leading pivot, and a singular matrix refused.
    #[test]
    fn small_solve_recovers_a_known_solution() {
        let n = 5;
        let x: Vec<f64> = (0..n).map(|i| 1.0 + i as f64 * 0.5).collect();
        let a0: Vec<f64> = (0..n * n)
            .map(|k| {
                let (i, j) = (k / n, k % n);
                if i == 0 && j == 0 {
                    0.0
                } else {
                    1.0 / (1.0 + i as f64 + 2.0 * j as f64) + f64::from(u8::from(i == j))
                }
            })
            .collect();
        let mut b: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| a0[i * n + j] * x[j]).sum())
            .collect();
        let mut a = a0.clone();
        assert!(solve_small(&mut a, &mut b));
        for (xi, bi) in x.iter().zip(&b) {
            assert!((xi - bi).abs() < 1e-13, "{xi} vs {bi}");
        }
        let mut singular = vec![1.0, 2.0, 2.0, 4.0];
        assert!(!solve_small(&mut singular, &mut [1.0, 1.0]));
    }
}
