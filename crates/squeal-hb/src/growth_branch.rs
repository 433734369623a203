//! Pseudo-arclength continuation of the single-frequency growing-cycle family
//! (ours): the curve of (z, ω, σ) with R_σ(z, ω, σ) = 0 and the phase
//! condition, followed in arclength instead of in amplitude, so that it passes
//! folds where the amplitude turns back (seen on strongly unstable contact
//! pads, where σ(A) folds before reaching 0 as the contact starts to open).
//!
//! Unknowns are scaled, x = (z/A₀, ω/ω₀, σ/ω₀); the step is a tangent
//! predictor and a Newton corrector on the hyperplane orthogonal to the
//! tangent (Keller's pseudo-arclength), with the step length halved on a
//! failed corrector and grown by 1.5 after an easy one. When σ changes sign
//! between two points, the point with σ = 0 is solved for directly: the plain
//! harmonic balance (eq. 17) with the amplitude free.

use faer::linalg::solvers::Solve;
use faer::{Col, Mat};

use super::problem::{coef_index, HarmonicBalance};

/// One point of an amplitude/growth-rate history: an outer step of the
/// amplitude-controlled Newton, or a point of this continuation.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct AmplitudeStep {
    pub amplitudes: Vec<f64>,
    /// Growth rates σⱼ [1/s].
    #[serde(deserialize_with = "squeal_core::serde_nan::vec")]
    pub sigma: Vec<f64>,
    pub frequencies_hz: Vec<f64>,
    pub inner_iterations: usize,
}

/// Settings of the continuation.
#[derive(Clone, Debug)]
pub struct BranchOptions {
    /// Corrector tolerance on ‖R‖/scale.
    pub tol: f64,
    pub max_steps: usize,
    /// First and largest step (in the scaled unknowns).
    pub first_step: f64,
    pub max_step: f64,
    /// Give up once the amplitude leaves [A₀·lo, A₀·hi].
    pub amplitude_range: (f64, f64),
}

impl Default for BranchOptions {
    fn default() -> Self {
        BranchOptions {
            tol: 1e-10,
            max_steps: 300,
            first_step: 0.02,
            max_step: 0.2,
            amplitude_range: (1e-3, 20.0),
        }
    }
}

/// A point of the family.
#[derive(Clone, Debug)]
pub struct BranchPoint {
    pub z: Vec<f64>,
    pub omega: f64,
    pub sigma: f64,
}

/// The system of the family at x (scaled): residual rows R (nz) and the phase
/// row, and its Jacobian (nz + 1) × (nz + 2) in the scaled unknowns.
struct Family<'a> {
    prob: &'a mut dyn HarmonicBalance,
    /// Index of the phase (sine) and amplitude (cosine) unknown.
    si: usize,
    ci: usize,
    a0: f64,
    w0: f64,
}

impl Family<'_> {
    fn unscale(&self, x: &[f64]) -> (Vec<f64>, f64, f64) {
        let nz = self.prob.len();
        let z = x[..nz].iter().map(|v| v * self.a0).collect();
        (z, x[nz] * self.w0, x[nz + 1] * self.w0)
    }

    fn scale(&self, pt: &BranchPoint) -> Vec<f64> {
        pt.z.iter()
            .map(|v| v / self.a0)
            .chain([pt.omega / self.w0, pt.sigma / self.w0])
            .collect()
    }

    /// (F, J, ‖R‖/scale); F is R/scale and the phase row.
    fn eval(&mut self, x: &[f64], jac: bool) -> Option<(Vec<f64>, Option<Mat<f64>>, f64)> {
        let nz = self.prob.len();
        let (z, w, s) = self.unscale(x);
        if !(w > 0.0) {
            return None;
        }
        let ev = self.prob.evaluate_growing(&z, &[w], &[s], jac);
        let rel = ev.r.iter().map(|v| v * v).sum::<f64>().sqrt() / ev.scale;
        if !rel.is_finite() {
            return None;
        }
        let mut f: Vec<f64> = ev.r.iter().map(|v| v / ev.scale).collect();
        f.push(x[self.si]);
        let j = if jac {
            let (jz, jw, js) = (ev.drdz.as_ref()?, ev.drdw.as_ref()?, ev.drds.as_ref()?);
            let mut j = Mat::<f64>::zeros(nz + 1, nz + 2);
            for r in 0..nz {
                for c in 0..nz {
                    j[(r, c)] = jz[(r, c)] * self.a0 / ev.scale;
                }
                j[(r, nz)] = jw[(r, 0)] * self.w0 / ev.scale;
                j[(r, nz + 1)] = js[(r, 0)] * self.w0 / ev.scale;
            }
            j[(nz, self.si)] = 1.0;
            Some(j)
        } else {
            None
        };
        Some((f, j, rel))
    }
}

fn unit(v: Vec<f64>) -> Vec<f64> {
    let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    v.into_iter().map(|x| x / n).collect()
}

/// The tangent at x: J t = 0, t·t_prev = 1, normalized.
fn tangent(j: &Mat<f64>, prev: &[f64]) -> Option<Vec<f64>> {
    let (m, n) = (j.nrows(), j.ncols());
    let a = Mat::from_fn(n, n, |r, c| if r < m { j[(r, c)] } else { prev[c] });
    let rhs = Col::from_fn(n, |r| if r == m { 1.0 } else { 0.0 });
    let t: Vec<f64> = squeal_core::profile::timed(squeal_core::profile::Stage::LinearSolve, || {
        a.partial_piv_lu().solve(&rhs)
    })
    .iter()
    .copied()
    .collect();
    t.iter().all(|v| v.is_finite()).then(|| unit(t))
}

/// Newton on F(x) = 0 plus `extra` (one more row: g·x = c), from x. Returns
/// the point, the Jacobian of F there (for the next tangent) and the
/// iteration count.
fn correct(
    fam: &mut Family,
    mut x: Vec<f64>,
    g: &[f64],
    c: f64,
    tol: f64,
) -> Option<(Vec<f64>, Mat<f64>, usize)> {
    let n = x.len();
    for it in 0..12 {
        let (f, j, rel) = fam.eval(&x, true)?;
        let j = j?;
        let gx: f64 = g.iter().zip(&x).map(|(a, b)| a * b).sum::<f64>() - c;
        if rel < tol && gx.abs() < 1e-12 {
            return Some((x, j, it));
        }
        let m = f.len();
        let a = Mat::from_fn(n, n, |r, col| if r < m { j[(r, col)] } else { g[col] });
        let rhs = Col::from_fn(n, |r| if r < m { -f[r] } else { -gx });
        let dx = squeal_core::profile::timed(squeal_core::profile::Stage::LinearSolve, || {
            a.partial_piv_lu().solve(&rhs)
        });
        if dx.iter().any(|v| !v.is_finite()) {
            return None;
        }
        for (xi, d) in x.iter_mut().zip(dx.iter()) {
            *xi += d;
        }
    }
    None
}

/// Follows the family from `from` (a point with σ > 0, amplitude growing
/// along `+` the amplitude unknown `ci`) until σ = 0, and returns that point
/// with the history of the points passed; `None` if the family leaves the
/// amplitude range or the step collapses first.
pub fn continue_to_steady_state(
    prob: &mut dyn HarmonicBalance,
    phase_dof: usize,
    from: &BranchPoint,
    opt: &BranchOptions,
    history: &mut Vec<AmplitudeStep>,
) -> Option<BranchPoint> {
    let n = prob.block();
    let r1 = prob.fundamental_row(0);
    let (ci, si) = (
        coef_index(r1, false) * n + phase_dof,
        coef_index(r1, true) * n + phase_dof,
    );
    let a0 = from.z[ci].abs();
    if !(a0 > 0.0) {
        return None;
    }
    let mut fam = Family {
        prob,
        si,
        ci,
        a0,
        w0: from.omega,
    };
    let nx = fam.prob.len() + 2;
    let mut x = fam.scale(from);
    let (_, j, _) = fam.eval(&x, true)?;
    // Initial orientation: amplitude increasing (in the sign of A₀).
    let mut seed = vec![0.0; nx];
    seed[fam.ci] = from.z[ci].signum();
    let mut t = tangent(j.as_ref()?, &seed)?;
    let mut h = opt.first_step;
    let sigma_of = |x: &[f64], w0: f64| x[x.len() - 1] * w0;
    for _ in 0..opt.max_steps {
        let pred: Vec<f64> = x.iter().zip(&t).map(|(a, b)| a + h * b).collect();
        let c: f64 = t.iter().zip(&pred).map(|(a, b)| a * b).sum();
        match correct(&mut fam, pred, &t, c, opt.tol) {
            Some((xn, jn, its)) => {
                let (zn, wn, sn) = fam.unscale(&xn);
                history.push(AmplitudeStep {
                    amplitudes: vec![zn[fam.ci]],
                    sigma: vec![sn],
                    frequencies_hz: vec![wn / std::f64::consts::TAU],
                    inner_iterations: its,
                });
                let amp = (zn[fam.ci] / a0).abs();
                if amp < opt.amplitude_range.0 || amp > opt.amplitude_range.1 {
                    return None;
                }
                if sigma_of(&x, fam.w0) > 0.0 && sn <= 0.0 {
                    // σ = 0 between x and xn: the plain harmonic balance
                    // with the amplitude free, from the interpolated point.
                    let s0 = sigma_of(&x, fam.w0);
                    let theta = s0 / (s0 - sn);
                    let mut xi: Vec<f64> = x.iter().zip(&xn).map(|(a, b)| a + theta * (b - a)).collect();
                    let ns = nx - 1;
                    xi[ns] = 0.0;
                    let mut g = vec![0.0; nx];
                    g[ns] = 1.0;
                    let (xs, _, _) = correct(&mut fam, xi, &g, 0.0, opt.tol)?;
                    let (z, omega, sigma) = fam.unscale(&xs);
                    return Some(BranchPoint { z, omega, sigma });
                }
                t = tangent(&jn, &t)?;
                x = xn;
                if its <= 3 {
                    h = (1.5 * h).min(opt.max_step);
                }
            }
            None => {
                h *= 0.5;
                if h < 1e-6 {
                    return None;
                }
            }
        }
    }
    None
}
