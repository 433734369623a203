//! Damped Newton with backtracking line search and load stepping for eq. (4).

use faer::linalg::solvers::Solve;
use faer::{Col, Mat};

use super::{contact_states, ContactState};
use squeal_core::model::Model;
use squeal_core::nonlinear::contact::ContactElement;
use squeal_core::nonlinear::{DofSubset, ForceElement, NonlinearForces};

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

/// The linear part K of eq. (4) as the Newton iteration uses it: products,
/// and solves with K plus a tangent that lives on the contact dofs. Dense for
/// the models the solvers hold as dense matrices, sparse for large models.
pub trait Stiffness {
    /// Number of dofs.
    fn dofs(&self) -> usize;
    /// out = K u.
    fn mul(&self, u: &[f64], out: &mut [f64]);
    /// Solves (K + J + shift·I) x = b, with J given on the dofs of `sub`
    /// (`j` of its size squared); `None` when the factorization fails or the
    /// answer is not finite.
    fn solve(&self, sub: &DofSubset, j: &Mat<f64>, shift: f64, b: &[f64]) -> Option<Vec<f64>>;
    /// Largest |K_ii|, the scale of the Levenberg shifts.
    fn diagonal_scale(&self) -> f64;
}

/// A dense stiffness matrix.
pub struct DenseStiffness<'a>(pub &'a Mat<f64>);

impl Stiffness for DenseStiffness<'_> {
    fn dofs(&self) -> usize {
        self.0.nrows()
    }

    fn mul(&self, u: &[f64], out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.0.row(i).iter().zip(u).map(|(k, x)| k * x).sum();
        }
    }

    fn solve(&self, sub: &DofSubset, j: &Mat<f64>, shift: f64, b: &[f64]) -> Option<Vec<f64>> {
        let mut a = self.0.clone();
        for (r, &gr) in sub.dofs().iter().enumerate() {
            for (c, &gc) in sub.dofs().iter().enumerate() {
                a[(gr, gc)] += j[(r, c)];
            }
        }
        for i in 0..a.nrows() {
            a[(i, i)] += shift;
        }
        let rhs = Col::from_fn(b.len(), |i| b[i]);
        let x = a.partial_piv_lu().solve(&rhs);
        let finite = x.iter().all(|v| v.is_finite());
        finite.then(|| x.iter().copied().collect())
    }

    fn diagonal_scale(&self) -> f64 {
        (0..self.0.nrows())
            .map(|i| self.0[(i, i)].abs())
            .fold(0.0, f64::max)
    }
}

struct Problem<'a> {
    k: &'a dyn Stiffness,
    fnl: NonlinearForces,
    sub: DofSubset,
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
        let mut ku = vec![0.0; u.len()];
        self.k.mul(u, &mut ku);
        for ((ri, fi), k) in r.iter_mut().zip(&self.load).zip(&ku) {
            *ri += k - lambda * fi;
        }
        let f = lambda * norm(&self.load);
        f.max(norm(&ku)).max(fnl_norm).max(f64::MIN_POSITIVE)
    }
}

/// ∂F_nl/∂u at `u` (every dof) on the dofs of `sub` (from `fnl.subset()`):
/// the contact tangent J of K + J, of the subset's size squared.
pub fn contact_tangent(
    fnl: &NonlinearForces,
    sub: &DofSubset,
    u: &[f64],
    ws: &mut squeal_core::nonlinear::Workspace,
) -> Mat<f64> {
    let m = sub.len();
    let us: Vec<f64> = sub.dofs().iter().map(|&d| u[d]).collect();
    let mut f = vec![0.0; m];
    let mut j = Mat::zeros(m, m);
    fnl.tangent_subset(sub, &us, &[], &mut f, &mut j, None, ws);
    j
}

fn norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// Solves (K + J) x = b; if the factorization gives a non-finite answer
/// (singular, e.g. every contact open on a floating pad), retries with a
/// Levenberg shift.
fn solve_shifted(k: &dyn Stiffness, sub: &DofSubset, j: &Mat<f64>, b: &[f64]) -> Option<Vec<f64>> {
    let scale = k.diagonal_scale().max(1e-300);
    [0.0, 1e-10, 1e-6, 1e-3]
        .into_iter()
        .find_map(|shift| k.solve(sub, j, shift * scale, b))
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
        let j = contact_tangent(&p.fnl, &p.sub, u, &mut ws);
        let neg: Vec<f64> = r.iter().map(|v| -v).collect();
        let Some(du) = solve_shifted(p.k, &p.sub, &j, &neg) else {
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

/// A converged static equilibrium without its tangent (the sparse path's result).
#[derive(Clone, Debug)]
pub struct Equilibrium {
    pub u: Vec<f64>,
    pub residual: f64,
    pub iterations: usize,
    pub load_steps: usize,
    pub contacts: Vec<ContactState>,
}

impl From<StaticSolution> for Equilibrium {
    fn from(s: StaticSolution) -> Self {
        Equilibrium {
            u: s.u,
            residual: s.residual,
            iterations: s.iterations,
            load_steps: s.load_steps,
            contacts: s.contacts,
        }
    }
}

/// Static equilibrium of `model` at friction coefficient `mu`, started from the
/// linear solution with every contact closed.
pub fn solve_static(model: &Model, mu: f64, opt: &StaticOptions) -> Result<StaticSolution, StaticError> {
    let dense = model.stiffness.to_dense();
    let eq = equilibrium(&DenseStiffness(&dense), model, mu, None, opt)?;
    Ok(with_tangent(model, mu, eq))
}

/// Static equilibrium started from `guess` (e.g. the solution at a nearby μ).
pub fn solve_static_from(
    model: &Model,
    mu: f64,
    guess: &[f64],
    opt: &StaticOptions,
) -> Result<StaticSolution, StaticError> {
    let dense = model.stiffness.to_dense();
    let eq = equilibrium(&DenseStiffness(&dense), model, mu, Some(guess), opt)?;
    Ok(with_tangent(model, mu, eq))
}

/// The dense tangent K + ∂F_nl/∂u at the equilibrium.
fn with_tangent(model: &Model, mu: f64, eq: Equilibrium) -> StaticSolution {
    let fnl = model.nonlinear_forces(mu);
    let n = model.dofs();
    let mut f = vec![0.0; n];
    let mut j = Mat::zeros(n, n);
    fnl.tangent(&eq.u, &[], &mut f, &mut j, None, &mut fnl.workspace());
    StaticSolution {
        tangent: j + model.stiffness.to_dense(),
        u: eq.u,
        residual: eq.residual,
        iterations: eq.iterations,
        load_steps: eq.load_steps,
        contacts: eq.contacts,
    }
}

/// The closed-contact predictor: (K + Σ kl b aᵀ) u = F_out + Σ kl b gap.
fn predictor(k: &dyn Stiffness, model: &Model, mu: f64, sub: &DofSubset) -> Vec<f64> {
    let mut rhs = model.load_vector();
    let mut j = Mat::zeros(sub.len(), sub.len());
    for c in &model.contacts {
        let e = ContactElement::new(c, mu);
        let g = e.scalar_gap().expect("contact elements have a scalar gap");
        let at: Vec<usize> = e
            .dofs()
            .iter()
            .map(|d| sub.position(*d).expect("a contact dof is in the subset"))
            .collect();
        for (r, &gr) in e.dofs().iter().enumerate() {
            rhs[gr] += c.kl * g.b[r] * g.gap;
            for col in 0..at.len() {
                j[(at[r], at[col])] += c.kl * g.b[r] * g.a[col];
            }
        }
    }
    solve_shifted(k, sub, &j, &rhs).unwrap_or_else(|| vec![0.0; model.dofs()])
}

/// Static equilibrium of `model` at `mu` with the stiffness `k` (dense or
/// sparse), from `guess` or from the closed-contact predictor.
pub fn equilibrium(
    k: &dyn Stiffness,
    model: &Model,
    mu: f64,
    guess: Option<&[f64]>,
    opt: &StaticOptions,
) -> Result<Equilibrium, StaticError> {
    let fnl = model.nonlinear_forces(mu);
    let p = Problem {
        k,
        sub: fnl.subset(),
        fnl,
        load: model.load_vector(),
    };
    let mut u = match guess {
        Some(g) => g.to_vec(),
        None => predictor(k, model, mu, &p.sub),
    };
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
    Ok(Equilibrium {
        contacts: contact_states(model, mu, &u),
        u,
        residual: res,
        iterations: iters,
        load_steps: steps,
    })
}
