//! The constraint J₂ of eqs. (26)–(30): the p eigenvalues φⱼ of an equivalent
//! linear system that continue the unstable modes must have Re φⱼ = 0.
//!
//! Implemented: the per-mode describing function. Each element's
//! force depends on one scalar input δ = a·u − gap, so κᵢⱼ = F̂ᵢ(eⱼ)/δ̂ᵢ(eⱼ), the
//! ratio of the complex eⱼ-harmonics of force and input, is an exact
//! describing function for fundamental j. The equivalent system of mode j is
//! M, D + Σ (Im κᵢⱼ/ωⱼ) bᵢaᵢᵀ, K + Σ Re κᵢⱼ bᵢaᵢᵀ, whose eigenvalue iωⱼ is exact
//! whenever the harmonic balance holds; so J₂ only excludes the trivial
//! solution and never fights J₁. An element that does not see harmonic eⱼ
//! (|δ̂| negligible) enters with its mean tangent. The gradient of Re φⱼ comes
//! from the analytic eigenvalue sensitivity with the left eigenvector:
//! dφ = −yᵀ(dK + φ dD)ψ with yᵀ(2φM + D)ψ = 1. Only the tracked eigenpair is
//! computed, by Newton from the previous shape
//! ([`squeal_stability::eigenpair`]); the whole first-order spectrum (then
//! y = M⁻ᵀ w_v, w the left vector normalized to wᵀ[ψ; φψ] = 1) only when that
//! fails.

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

use super::problem::{Evaluation, HarmonicBalance, ScalarIo};
use squeal_stability::eigenpair::{self, Eigenpair, EigenpairOptions};
use squeal_stability::{mac, FirstOrder};

/// The equivalent linearization of the contact forces in J₂.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Linearization {
    /// Per mode and element: κ = F̂(eⱼ)/δ̂(eⱼ), the describing function
    /// (consistent with J₁).
    #[default]
    Describing,
    /// Iwan's mean-square equivalent stiffness per element (the paper's):
    /// k = Σ(F − F̄)(δ − δ̄)/Σ(δ − δ̄)² over the hyper-time samples.
    Iwan,
    /// The time-averaged tangent per element: k = mean dF/dδ.
    Tangent,
}

/// Equivalent stiffness per element for the sample-based linearizations and
/// its gradient with respect to z (length N, empty without Jacobian).
fn sample_stiffness(
    prob: &dyn HarmonicBalance,
    io: &ScalarIo,
    lin: Linearization,
    grad: bool,
) -> (f64, Vec<f64>) {
    let ns = io.delta_s.len() as f64;
    let nc = prob.n_coef();
    let n = prob.block();
    let basis = prob.basis();
    let dbar = io.delta_s.iter().sum::<f64>() / ns;
    let fbar = io.f_s.iter().sum::<f64>() / ns;
    // w_s: dk = Σ_s w_s dδ_s.
    let (k, w): (f64, Vec<f64>) = match lin {
        Linearization::Iwan => {
            let v: f64 = io.delta_s.iter().map(|d| (d - dbar).powi(2)).sum();
            let c: f64 = io
                .delta_s
                .iter()
                .zip(&io.f_s)
                .map(|(d, f)| (d - dbar) * (f - fbar))
                .sum();
            if v <= 0.0 {
                // No oscillation of δ: the tangent at the (constant) input.
                let k = io.slope_s.iter().sum::<f64>() / ns;
                (k, vec![0.0; io.delta_s.len()])
            } else {
                let k = c / v;
                let w = (0..io.delta_s.len())
                    .map(|s| {
                        ((io.delta_s[s] - dbar) * io.slope_s[s] + (io.f_s[s] - fbar)
                            - 2.0 * k * (io.delta_s[s] - dbar))
                            / v
                    })
                    .collect();
                (k, w)
            }
        }
        _ => {
            let k = io.slope_s.iter().sum::<f64>() / ns;
            let w = if io.curvature_s.is_empty() {
                vec![]
            } else {
                io.curvature_s.iter().map(|c| c / ns).collect()
            };
            (k, w)
        }
    };
    if !grad || w.is_empty() {
        return (k, Vec::new());
    }
    let mut g = vec![0.0; prob.len()];
    // dδ_s/dz[c·n + pos_l] = a_l E[s][c].
    let mut proj = vec![0.0; nc];
    for (s, ws) in w.iter().enumerate() {
        if *ws == 0.0 {
            continue;
        }
        for c in 0..nc {
            proj[c] += ws * basis[s * nc + c];
        }
    }
    for (l, &zp) in io.zpos.iter().enumerate() {
        for c in 0..nc {
            g[c * n + zp] += io.weights[l] * proj[c];
        }
    }
    (k, g)
}

/// One mode's constraint value and gradient.
pub struct ModeConstraint {
    /// The tracked eigenvalue φⱼ of the equivalent system.
    pub phi: c64,
    /// Its mode shape (unit norm).
    pub shape: Vec<c64>,
    /// ∂Re φⱼ/∂z (length N) and ∂Re φⱼ/∂ω (length p); empty without Jacobian.
    pub grad_z: Vec<f64>,
    pub grad_w: Vec<f64>,
}

/// Why the constraint cannot be evaluated.
#[derive(Debug, thiserror::Error)]
pub enum ConstraintError {
    #[error("the equivalent linear system of mode {0} has no oscillating mode")]
    NoMode(usize),
    #[error("eigenvalue analysis of the equivalent system failed: {0}")]
    Cea(String),
    #[error("{0}")]
    Unsupported(String),
}

/// The eigenpair of the equivalent system s²M + sD + K that continues
/// `reference` near `target`, with its left vector y (yᵀ(2sM + D)ψ = 1) when
/// `left`; `j` is the fundamental, for the error. Refined from the reference
/// by [`eigenpair::refine`] (a few complex LUs of size n), or, when that
/// fails, picked from the whole first-order spectrum (near `target`, similar
/// shape).
fn tracked_mode(
    m: &Mat<f64>,
    d: &Mat<f64>,
    k: &Mat<f64>,
    reference: &[c64],
    target: c64,
    left: bool,
    j: usize,
) -> Result<Eigenpair, ConstraintError> {
    if let Ok(ep) = eigenpair::refine(m, d, k, reference, target, &EigenpairOptions::default()) {
        return Ok(ep);
    }
    let sp = FirstOrder::new(m, d, k)
        .and_then(|fo| fo.spectrum(k, left))
        .map_err(|e| ConstraintError::Cea(e.to_string()))?;
    let wj = target.im;
    let best = sp
        .modes
        .iter()
        .min_by(|a, b| {
            let ca_ = (a.s - target).norm() / wj + (1.0 - mac(&a.shape, reference));
            let cb_ = (b.s - target).norm() / wj + (1.0 - mac(&b.shape, reference));
            ca_.total_cmp(&cb_)
        })
        .ok_or(ConstraintError::NoMode(j))?;
    let n = m.nrows();
    let y = if left {
        // y = M⁻ᵀ w_v for the first-order left vector w = [w_u; w_v].
        let wv = faer::Col::<c64>::from_fn(n, |i| best.left[n + i]);
        let mt = Mat::<c64>::from_fn(n, n, |i, kk| c64::new(m[(kk, i)], 0.0));
        let y = mt.partial_piv_lu().solve(&wv);
        (0..n).map(|i| y[i]).collect()
    } else {
        Vec::new()
    };
    Ok(Eigenpair {
        s: best.s,
        shape: best.shape.clone(),
        left: y,
        iterations: 0,
    })
}

/// Re φⱼ and its gradient for fundamental `j`. `eval` must come from
/// `prob.evaluate(z, omega, jacobian)`; the gradient is computed when the
/// evaluation carries the Jacobian. `reference` is the shape of the mode to
/// continue (its previous shape, or the CEA mode at the start).
pub fn describing_constraint(
    prob: &dyn HarmonicBalance,
    eval: &Evaluation,
    z: &[f64],
    omega: &[f64],
    j: usize,
    reference: &[c64],
) -> Result<ModeConstraint, ConstraintError> {
    constraint(prob, eval, z, omega, j, reference, Linearization::Describing)
}

/// Re φⱼ and its gradient with the chosen linearization.
pub fn constraint(
    prob: &dyn HarmonicBalance,
    eval: &Evaluation,
    z: &[f64],
    omega: &[f64],
    j: usize,
    reference: &[c64],
    lin: Linearization,
) -> Result<ModeConstraint, ConstraintError> {
    if lin != Linearization::Describing {
        if let Some(io) = eval.element_io.iter().find(|io| io.uses_velocity) {
            return Err(ConstraintError::Unsupported(format!(
                "the {lin:?} linearization needs displacement-only laws (element on dofs {:?} depends on velocity)",
                io.dofs
            )));
        }
    }
    let (n, nc, p) = (prob.block(), prob.n_coef(), prob.p());
    let sys = prob.system();
    let rj = prob.fundamental_row(j);
    let (ca, cb) = (2 * rj - 1, 2 * rj);
    let wj = omega[j];
    // κ per element and the δ̂ threshold.
    let deltas: Vec<c64> = eval
        .element_io
        .iter()
        .map(|io| {
            let da: f64 = io
                .zpos
                .iter()
                .zip(&io.weights)
                .map(|(&g, &a)| a * z[ca * n + g])
                .sum();
            let db: f64 = io
                .zpos
                .iter()
                .zip(&io.weights)
                .map(|(&g, &a)| a * z[cb * n + g])
                .sum();
            c64::new(da, -db)
        })
        .collect();
    let dmax = deltas.iter().map(|d| d.norm()).fold(0.0, f64::max);
    let with_grad = !eval.element_io.first().is_none_or(|io| io.dfdz.is_empty()) && eval.drdz.is_some();
    let mut kappa = Vec::with_capacity(deltas.len());
    let mut sample_grads: Vec<Vec<f64>> = Vec::new();
    for (io, &dh) in eval.element_io.iter().zip(&deltas) {
        if lin != Linearization::Describing {
            let (k, g) = sample_stiffness(prob, io, lin, with_grad);
            kappa.push((c64::new(k, 0.0), true));
            sample_grads.push(g);
            continue;
        }
        let fh = c64::new(io.f[ca], -io.f[cb]);
        if dh.norm() > 1e-9 * dmax && dmax > 0.0 {
            kappa.push((fh / dh, true));
        } else {
            // Mean tangent: ∂f̂₀/∂δ₀ via an input with a non-zero weight.
            let m = io.zpos.len();
            let l = (0..m).find(|&l| io.weights[l] != 0.0).unwrap_or(0);
            let mean = if io.dfdz.is_empty() {
                0.0
            } else {
                io.dfdz[l * nc] / io.weights[l]
            };
            kappa.push((c64::new(mean, 0.0), false));
        }
    }
    let mut keq = sys.k.clone();
    let mut deq = sys.d.clone();
    for (io, &(k, _)) in eval.element_io.iter().zip(&kappa) {
        for (r, &gr) in io.dofs.iter().enumerate() {
            for (c, &gc) in io.dofs.iter().enumerate() {
                let pbc = io.b[r] * io.a[c];
                keq[(gr, gc)] += k.re * pbc;
                deq[(gr, gc)] += k.im / wj * pbc;
            }
        }
    }
    let target = c64::new(0.0, wj);
    let best = squeal_core::profile::timed(squeal_core::profile::Stage::Eigen, || {
        tracked_mode(&sys.m, &deq, &keq, reference, target, with_grad, j)
    })?;
    let phi = best.s;
    let (mut grad_z, mut grad_w) = (Vec::new(), Vec::new());
    if with_grad {
        grad_z = vec![0.0; prob.len()];
        grad_w = vec![0.0; p];
        let y = &best.left;
        for (e, ((io, &(k, exact)), &dh)) in eval.element_io.iter().zip(&kappa).zip(&deltas).enumerate() {
            if !exact {
                continue; // mean-tangent elements: κ held fixed (see module docs)
            }
            if lin != Linearization::Describing {
                let yb: c64 = io.dofs.iter().zip(&io.b).map(|(&g, &b)| y[g] * b).sum();
                let apsi: c64 = io.dofs.iter().zip(&io.a).map(|(&g, &a)| best.shape[g] * a).sum();
                let beta = -(yb * apsi);
                for (gz, dk) in grad_z.iter_mut().zip(&sample_grads[e]) {
                    *gz += (beta * dk).re;
                }
                continue;
            }
            let yb: c64 = io.dofs.iter().zip(&io.b).map(|(&g, &b)| y[g] * b).sum();
            let apsi: c64 = io.dofs.iter().zip(&io.a).map(|(&g, &a)| best.shape[g] * a).sum();
            let beta = -(yb * apsi);
            // dφ = β (dRe κ + φ d(Im κ)/ωⱼ − φ Im κ dωⱼ/ωⱼ²); dκ = (dF̂ − κ dδ̂)/δ̂.
            let m = io.zpos.len();
            let inv = 1.0 / dh;
            let push = |dk: c64| -> f64 { (beta * (c64::new(dk.re, 0.0) + phi * dk.im / wj)).re };
            for l in 0..m {
                for c in 0..nc {
                    let df = c64::new(
                        io.dfdz[ca * m * nc + l * nc + c],
                        -io.dfdz[cb * m * nc + l * nc + c],
                    );
                    let mut dd = c64::new(0.0, 0.0);
                    if c == ca {
                        dd = c64::new(io.weights[l], 0.0);
                    } else if c == cb {
                        dd = c64::new(0.0, -io.weights[l]);
                    }
                    let dk = (df - k * dd) * inv;
                    grad_z[c * n + io.zpos[l]] += push(dk);
                }
            }
            for jf in 0..p {
                let df = c64::new(io.dfdw[ca * p + jf], -io.dfdw[cb * p + jf]);
                let dk = df * inv;
                grad_w[jf] += push(dk);
            }
            grad_w[j] += (beta * (-phi * k.im / (wj * wj))).re;
        }
    }
    Ok(ModeConstraint {
        phi,
        shape: best.shape.clone(),
        grad_z,
        grad_w,
    })
}
