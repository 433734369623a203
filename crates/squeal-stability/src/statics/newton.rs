//! Damped Newton with backtracking line search and load stepping for eq. (4).

use faer::linalg::solvers::Solve;
use faer::{Col, Mat};

use super::{contact_states, ContactState};
use squeal_core::model::Model;
use squeal_core::nonlinear::contact::ContactElement;
use squeal_core::nonlinear::{ForceElement, NonlinearForces};

/// Solver settings.
#[derive(Clone, Debug)]
pub struct StaticOptions {
    /// Converged when ‖R‖ / scale < tol, scale = max(‖F_out‖, ‖K u‖, ‖F_nl‖).
    pub tol: f64,
    /// Newton iterations per load step.
    pub max_iterations: usize,
    /// Most load steps before giving up.
    pub max_load_steps: usize,
}

impl Default for StaticOptions {
    fn default() -> Self {
        StaticOptions {
            tol: 1e-10,
            max_iterations: 60,
            max_load_steps: 200,
        }
    }
}

/// A converged static equilibrium.
#[derive(Clone, Debug)]
pub struct StaticSolution {
    /// U0.
    pub u: Vec<f64>,
    /// Relative residual at U0.
    pub residual: f64,
    /// Newton iterations in all.
    pub iterations: usize,
    /// Load steps taken (1 when the full load converged at once).
    pub load_steps: usize,
    /// Per contact element: status, penetration, forces.
    pub contacts: Vec<ContactState>,
    /// The tangent K + ∂F_nl/∂u at U0 (eq. 6's K + J_nl).
    pub tangent: Mat<f64>,
}

/// The static problem did not converge.
#[derive(Debug, thiserror::Error)]
#[error("static equilibrium (eq. 4) did not converge: relative residual {residual:.3e} after {iterations} Newton iterations and {load_steps} load steps (reached {reached:.1}% of the load). {diagnosis}")]
pub struct StaticError {
    pub residual: f64,
    pub iterations: usize,
    pub load_steps: usize,
    /// Fraction of the load reached, in percent.
    pub reached: f64,
    pub diagnosis: String,
}

struct Problem<'a> {
    k: &'a Mat<f64>,
    fnl: NonlinearForces,
    load: Vec<f64>,
}

impl Problem<'_> {
    /// Residual R = K u + F_nl(u) − λ F_out and its scale.
    fn residual(
        &self,
        u: &[f64],
        lambda: f64,
        r: &mut [f64],
        ws: &mut squeal_core::nonlinear::Workspace,
    ) -> f64 {
        self.fnl.eval(u, &[], r, ws);
        let fnl_norm = norm(r);
        let mut ku_norm = 0.0;
        for (i, (ri, fi)) in r.iter_mut().zip(&self.load).enumerate() {
            let ku: f64 = self.k.row(i).iter().zip(u).map(|(k, x)| k * x).sum();
            ku_norm += ku * ku;
            *ri += ku - lambda * fi;
        }
        let f = lambda * norm(&self.load);
        f.max(ku_norm.sqrt()).max(fnl_norm).max(f64::MIN_POSITIVE)
    }

    fn tangent(&self, u: &[f64], ws: &mut squeal_core::nonlinear::Workspace) -> Mat<f64> {
        let n = u.len();
        let mut f = vec![0.0; n];
        let mut j = Mat::zeros(n, n);
        self.fnl.tangent(u, &[], &mut f, &mut j, None, ws);
        j + self.k
    }
}

fn norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// Solves J x = b; if the factorization gives a non-finite answer (singular J,
/// e.g. every contact open on a floating pad), retries with a Levenberg shift.
fn solve_shifted(j: &Mat<f64>, b: &[f64]) -> Option<Vec<f64>> {
    let n = b.len();
    let rhs = Col::from_fn(n, |i| b[i]);
    let scale = (0..n).map(|i| j[(i, i)].abs()).fold(0.0, f64::max).max(1e-300);
    for shift in [0.0, 1e-10, 1e-6, 1e-3] {
        let mut a = j.clone();
        for i in 0..n {
            a[(i, i)] += shift * scale;
        }
        let x = a.partial_piv_lu().solve(&rhs);
        if x.iter().all(|v| v.is_finite()) {
            return Some(x.iter().copied().collect());
        }
    }
    None
}

/// Newton iterations at load factor λ from `u`. Returns (converged, residual, iterations).
fn newton(p: &Problem, u: &mut [f64], lambda: f64, opt: &StaticOptions) -> (bool, f64, usize) {
    let n = u.len();
    let mut ws = p.fnl.workspace();
    let mut r = vec![0.0; n];
    let mut trial = vec![0.0; n];
    let mut rt = vec![0.0; n];
    let mut scale = p.residual(u, lambda, &mut r, &mut ws);
    let mut rel = norm(&r) / scale;
    for it in 0..opt.max_iterations {
        if rel < opt.tol {
            return (true, rel, it);
        }
        let j = p.tangent(u, &mut ws);
        let neg: Vec<f64> = r.iter().map(|v| -v).collect();
        let Some(du) = solve_shifted(&j, &neg) else {
            return (false, rel, it);
        };
        // Backtracking on ‖R‖ (Armijo with c = 1e-4); the piecewise law makes
        // full steps overshoot when a contact changes status.
        let r0 = norm(&r);
        let mut alpha = 1.0;
        let mut accepted = false;
        for _ in 0..40 {
            for i in 0..n {
                trial[i] = u[i] + alpha * du[i];
            }
            let s = p.residual(&trial, lambda, &mut rt, &mut ws);
            let rn = norm(&rt);
            if rn.is_finite() && rn <= (1.0 - 1e-4 * alpha) * r0 {
                u.copy_from_slice(&trial);
                r.copy_from_slice(&rt);
                scale = s;
                accepted = true;
                break;
            }
            alpha *= 0.5;
        }
        if !accepted {
            return (false, rel, it + 1);
        }
        rel = norm(&r) / scale;
    }
    (rel < opt.tol, rel, opt.max_iterations)
}

/// Static equilibrium of `model` at friction coefficient `mu`, started from the
/// linear solution with every contact closed.
pub fn solve_static(model: &Model, mu: f64, opt: &StaticOptions) -> Result<StaticSolution, StaticError> {
    let n = model.dofs();
    // Closed-contact predictor: (K + Σ kl b aᵀ) u = F_out + Σ kl b gap.
    let mut kc = model.stiffness.clone();
    let mut rhs = model.load_vector();
    for c in &model.contacts {
        let e = ContactElement::new(c, mu);
        let g = e.scalar_gap().expect("contact elements have a scalar gap");
        let d = e.dofs();
        for (r, &gr) in d.iter().enumerate() {
            rhs[gr] += c.kl * g.b[r] * g.gap;
            for (col, &gc) in d.iter().enumerate() {
                kc[(gr, gc)] += c.kl * g.b[r] * g.a[col];
            }
        }
    }
    let u0 = solve_shifted(&kc, &rhs).unwrap_or_else(|| vec![0.0; n]);
    solve_static_from(model, mu, &u0, opt)
}

/// Static equilibrium started from `guess` (e.g. the solution at a nearby μ).
pub fn solve_static_from(
    model: &Model,
    mu: f64,
    guess: &[f64],
    opt: &StaticOptions,
) -> Result<StaticSolution, StaticError> {
    let p = Problem {
        k: &model.stiffness,
        fnl: model.nonlinear_forces(mu),
        load: model.load_vector(),
    };
    let mut u = guess.to_vec();
    let (ok, mut res, mut iters) = newton(&p, &mut u, 1.0, opt);
    let mut steps = 1;
    if !ok {
        // Load stepping from the unloaded state, adapting the increment.
        u.fill(0.0);
        let (mut lambda, mut dl) = (0.0f64, 0.125f64);
        steps = 0;
        while lambda < 1.0 {
            if steps >= opt.max_load_steps || dl < 1e-6 {
                return Err(StaticError {
                    residual: res,
                    iterations: iters,
                    load_steps: steps,
                    reached: 100.0 * lambda,
                    diagnosis: "The tangent stiffness may be singular (a body held only by open contacts) or the friction may make the sliding equilibrium unstable statically (divergence); check the load direction and the contact normals.".into(),
                });
            }
            let target = (lambda + dl).min(1.0);
            let mut trial = u.clone();
            let (ok, r, it) = newton(&p, &mut trial, target, opt);
            iters += it;
            steps += 1;
            res = r;
            if ok {
                u = trial;
                lambda = target;
                dl *= 2.0;
            } else {
                dl *= 0.5;
            }
        }
    }
    let mut ws = p.fnl.workspace();
    let tangent = p.tangent(&u, &mut ws);
    Ok(StaticSolution {
        contacts: contact_states(model, mu, &u),
        u,
        residual: res,
        iterations: iters,
        load_steps: steps,
        tangent,
    })
}
