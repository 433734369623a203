//! The GCHBM solve (§4.3 of the paper, with the changes of docs/method.md): unknowns are the Fourier
//! coefficients z and the p frequencies ω; equations are the harmonic balance
//! R = 0 (J₁, eq. 24), one phase condition per fundamental, and the p real-part
//! constraints Re φⱼ = 0 (J₂). The over-determined, consistent system is solved
//! by a scaled Levenberg–Marquardt method with the analytic Jacobian.

use faer::linalg::solvers::Solve;
use faer::{c64, Col, Mat};
use serde::Serialize;

use super::constraint::{constraint, ConstraintError, Linearization};
use super::problem::HarmonicBalance;

/// Settings.
#[derive(Clone, Debug)]
pub struct GchbmOptions {
    /// J₁ = ‖R‖ / scale below this (scale = max(‖F̂_out‖, ‖Λz‖, ‖F̂_nl‖)).
    pub eps1: f64,
    /// J₂ = maxⱼ |Re φⱼ| / ωⱼ below this.
    pub eps2: f64,
    pub max_iterations: usize,
    /// The equivalent linearization in J₂.
    pub linearization: Linearization,
}

impl Default for GchbmOptions {
    fn default() -> Self {
        GchbmOptions {
            eps1: 1e-9,
            eps2: 1e-9,
            max_iterations: 200,
            linearization: Linearization::Describing,
        }
    }
}

/// A starting point.
#[derive(Clone, Debug)]
pub struct Start {
    pub z: Vec<f64>,
    pub omega: Vec<f64>,
    /// Shapes of the modes to continue (for the constraint's mode tracking).
    pub shapes: Vec<Vec<c64>>,
    /// Per fundamental, the dof whose eⱼ sine coefficient is held at 0.
    pub phase_dofs: Vec<usize>,
}

/// One iteration of the history (the paper's Figs. 11 and 20).
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Iteration {
    pub iteration: usize,
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub j1: f64,
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub j2: f64,
    #[serde(deserialize_with = "squeal_core::serde_nan::vec")]
    pub real_parts: Vec<f64>,
    #[serde(deserialize_with = "squeal_core::serde_nan::vec")]
    pub frequencies_hz: Vec<f64>,
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub lambda: f64,
}

/// The outcome.
#[derive(Clone, Debug)]
pub struct Solution {
    pub converged: bool,
    pub z: Vec<f64>,
    pub omega: Vec<f64>,
    pub iterations: usize,
    pub j1: f64,
    pub j2: f64,
    pub real_parts: Vec<f64>,
    pub history: Vec<Iteration>,
    /// Why it stopped.
    pub diagnosis: String,
}

struct Point {
    f: Vec<f64>,
    jac: Option<Mat<f64>>,
    j1: f64,
    j2: f64,
    re: Vec<f64>,
    shapes: Vec<Vec<c64>>,
}

/// What stays fixed during a solve: the start (phase dofs), the scales of the
/// residual rows and the linearization.
struct Frame<'a> {
    start: &'a Start,
    r_scale: f64,
    a_scale: f64,
    lin: Linearization,
}

fn evaluate(
    prob: &mut dyn HarmonicBalance,
    x: &[f64],
    fr: &Frame,
    shapes: &[Vec<c64>],
    jac: bool,
) -> Result<Point, ConstraintError> {
    let nz = prob.len();
    let p = prob.p();
    let n = prob.block();
    let (z, omega) = x.split_at(nz);
    let ev = prob.evaluate(z, omega, jac);
    let m = nz + 2 * p;
    let mut f = vec![0.0; m];
    for i in 0..nz {
        f[i] = ev.r[i] / fr.r_scale;
    }
    let mut re = Vec::with_capacity(p);
    let mut new_shapes = Vec::with_capacity(p);
    let mut jm = jac.then(|| Mat::<f64>::zeros(m, nz + p));
    if let (Some(j), Some(dz), Some(dw)) = (jm.as_mut(), ev.drdz.as_ref(), ev.drdw.as_ref()) {
        for r in 0..nz {
            for c in 0..nz {
                j[(r, c)] = dz[(r, c)] / fr.r_scale;
            }
            for c in 0..p {
                j[(r, nz + c)] = dw[(r, c)] / fr.r_scale;
            }
        }
    }
    for jf in 0..p {
        let row = prob.fundamental_row(jf);
        let idx = (2 * row) * n + fr.start.phase_dofs[jf];
        f[nz + jf] = z[idx] / fr.a_scale;
        if let Some(j) = jm.as_mut() {
            j[(nz + jf, idx)] = 1.0 / fr.a_scale;
        }
        let c = constraint(&*prob, &ev, z, omega, jf, &shapes[jf], fr.lin)?;
        // Scaled by the start's ωⱼ, not the current one: dividing by the
        // current ωⱼ would let ωⱼ → ∞ satisfy the row on the trivial solution.
        let w0 = fr.start.omega[jf];
        f[nz + p + jf] = c.phi.re / w0;
        if let Some(j) = jm.as_mut() {
            for (k, g) in c.grad_z.iter().enumerate() {
                j[(nz + p + jf, k)] = g / w0;
            }
            for (k, g) in c.grad_w.iter().enumerate() {
                j[(nz + p + jf, nz + k)] = g / w0;
            }
        }
        re.push(c.phi.re);
        new_shapes.push(c.shape);
    }
    let j1 = ev.r.iter().map(|x| x * x).sum::<f64>().sqrt() / ev.scale;
    let j2 = re
        .iter()
        .zip(omega)
        .map(|(r, w)| (r / w).abs())
        .fold(0.0, f64::max);
    Ok(Point {
        f,
        jac: jm,
        j1,
        j2,
        re,
        shapes: new_shapes,
    })
}

fn norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// Solves from `start`.
pub fn solve(prob: &mut dyn HarmonicBalance, start: &Start, opt: &GchbmOptions) -> Solution {
    let nz = prob.len();
    let p = prob.p();
    let mut x: Vec<f64> = start.z.iter().chain(&start.omega).copied().collect();
    let r_scale = prob.evaluate(&start.z, &start.omega, false).scale;
    let a_scale = {
        let n = prob.block();
        start.z[n..]
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()))
            .max(f64::MIN_POSITIVE)
    };
    let frame = Frame {
        start,
        r_scale,
        a_scale,
        lin: opt.linearization,
    };
    let mut shapes = start.shapes.clone();
    let mut history = Vec::new();
    let two_pi = 2.0 * std::f64::consts::PI;
    let fail = |x: Vec<f64>, history: Vec<Iteration>, it: usize, why: String| {
        let last = history.last().cloned();
        Solution {
            converged: false,
            omega: x[nz..].to_vec(),
            z: x[..nz].to_vec(),
            iterations: it,
            j1: last.as_ref().map_or(f64::NAN, |l| l.j1),
            j2: last.as_ref().map_or(f64::NAN, |l| l.j2),
            real_parts: last.map_or(vec![], |l| l.real_parts),
            history,
            diagnosis: why,
        }
    };
    let mut pt = match evaluate(prob, &x, &frame, &shapes, true) {
        Ok(p) => p,
        Err(e) => return fail(x, history, 0, e.to_string()),
    };
    let mut lambda = 1e-3;
    let mut dscale = vec![0.0f64; nz + p];
    for it in 0..=opt.max_iterations {
        history.push(Iteration {
            iteration: it,
            j1: pt.j1,
            j2: pt.j2,
            real_parts: pt.re.clone(),
            frequencies_hz: x[nz..].iter().map(|w| w / two_pi).collect(),
            lambda,
        });
        if pt.j1 < opt.eps1 && pt.j2 < opt.eps2 {
            return Solution {
                converged: true,
                z: x[..nz].to_vec(),
                omega: x[nz..].to_vec(),
                iterations: it,
                j1: pt.j1,
                j2: pt.j2,
                real_parts: pt.re.clone(),
                history,
                diagnosis: "converged".into(),
            };
        }
        if it == opt.max_iterations {
            break;
        }
        let j = pt.jac.as_ref().expect("jacobian");
        let jt = j.transpose();
        let jtj = squeal_core::profile::timed(squeal_core::profile::Stage::LinearSolve, || jt * j);
        let g = jt * Col::<f64>::from_fn(pt.f.len(), |i| pt.f[i]);
        for k in 0..nz + p {
            dscale[k] = dscale[k].max(jtj[(k, k)].sqrt()).max(1e-300);
        }
        let cost0 = norm(&pt.f);
        let mut accepted = false;
        for _ in 0..30 {
            let mut a = jtj.clone();
            for k in 0..nz + p {
                a[(k, k)] += lambda * dscale[k] * dscale[k];
            }
            let step = squeal_core::profile::timed(squeal_core::profile::Stage::LinearSolve, || {
                a.partial_piv_lu().solve(-&g)
            });
            if step.iter().any(|v| !v.is_finite()) {
                lambda *= 10.0;
                continue;
            }
            let trial: Vec<f64> = x.iter().zip(step.iter()).map(|(a, b)| a + b).collect();
            if trial[nz..].iter().any(|w| *w <= 0.0) {
                lambda *= 4.0;
                continue;
            }
            match evaluate(prob, &trial, &frame, &shapes, false) {
                Ok(tp) if norm(&tp.f) < cost0 => {
                    x = trial;
                    lambda = (lambda / 3.0).max(1e-12);
                    accepted = true;
                    break;
                }
                _ => lambda *= 4.0,
            }
        }
        if !accepted {
            return fail(x, history, it + 1, "stalled: no step reduces the residual (initial amplitude too far, or Nh too small for this response)".into());
        }
        pt = match evaluate(prob, &x, &frame, &shapes, true) {
            Ok(p) => p,
            Err(e) => return fail(x, history, it + 1, e.to_string()),
        };
        shapes = pt.shapes.clone();
        if pt.f.iter().any(|v| !v.is_finite()) {
            return fail(x, history, it + 1, "non-finite residual".into());
        }
    }
    fail(
        x,
        history,
        opt.max_iterations,
        format!("no convergence in {} iterations", opt.max_iterations),
    )
}

/// The plain harmonic balance at a GCHBM solution: Newton on R = 0 with the
/// phase conditions only (no J₂), started from `sol`. Returns the polished z, ω
/// and the relative distance ‖x_polished − x‖ / ‖x‖, or `None` if Newton fails.
pub fn polish(
    prob: &mut dyn HarmonicBalance,
    sol: &Solution,
    phase_dofs: &[usize],
) -> Option<(Vec<f64>, Vec<f64>, f64)> {
    let nz = prob.len();
    let (n, p) = (prob.block(), prob.p());
    let mut x: Vec<f64> = sol.z.iter().chain(&sol.omega).copied().collect();
    let x0 = x.clone();
    for _ in 0..30 {
        let (z, w) = x.split_at(nz);
        let ev = prob.evaluate(z, w, true);
        let rel = norm(&ev.r) / ev.scale;
        let (dz, dw) = (ev.drdz?, ev.drdw?);
        // Square system: R (N rows) and the p phase rows.
        let mut a = Mat::<f64>::zeros(nz + p, nz + p);
        let mut rhs = Col::<f64>::zeros(nz + p);
        for r in 0..nz {
            for c in 0..nz {
                a[(r, c)] = dz[(r, c)];
            }
            for c in 0..p {
                a[(r, nz + c)] = dw[(r, c)];
            }
            rhs[r] = -ev.r[r];
        }
        for j in 0..p {
            let idx = 2 * prob.fundamental_row(j) * n + phase_dofs[j];
            a[(nz + j, idx)] = 1.0;
            rhs[nz + j] = -z[idx];
        }
        if rel < 1e-12 {
            let d = x
                .iter()
                .zip(&x0)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt()
                / norm(&x0);
            return Some((x[..nz].to_vec(), x[nz..].to_vec(), d));
        }
        let step = squeal_core::profile::timed(squeal_core::profile::Stage::LinearSolve, || {
            a.partial_piv_lu().solve(&rhs)
        });
        if step.iter().any(|v| !v.is_finite()) {
            return None;
        }
        for (xi, s) in x.iter_mut().zip(step.iter()) {
            *xi += s;
        }
    }
    None
}
