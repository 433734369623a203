//! Amplitude-controlled Newton: the globalization that brings the eq. (38)
//! start to the steady state before the GCHBM least-squares solve (ours; the
//! paper starts its solver from eq. 38 directly).
//!
//! A least-squares solve from eq. (38) can fall into the trivial solution
//! (R = 0 with every harmonic zero, only J₂ violated) or into the basin of
//! another cycle; it did on the lumped models once the problem was condensed
//! onto the contact gaps. Here the amplitude of each fundamental is held
//! instead of being an unknown, which excludes the trivial solution by
//! construction, and a growth rate σⱼ per fundamental takes its place (the
//! complex nonlinear mode of Laxalde & Thouverez, extended to p fundamentals):
//! harmonic k is evaluated at the exponent λ_k = Σⱼ(|kⱼ|σⱼ + i·kⱼωⱼ),
//!
//!   R_σ(z, ω, σ) = 0,   z[sin, eⱼ, iⱼ] = 0 (phase),   z[cos, eⱼ, iⱼ] = Aⱼ (amplitude),
//!
//! a square system in (z, ω, σ) solved by Newton. σⱼ(A) is the rate at which
//! the cycle of amplitudes A would grow: positive below the limit cycle (the
//! unstable mode grows), negative above, the nonlinear counterpart of Re φⱼ.
//! At small A it is the CEA's real part. The outer iteration drives σ(A) to 0:
//! a Newton step in the p amplitudes with dσ/dA from the implicit function
//! theorem on the same factorization, safeguarded so that an amplitude whose
//! cycle still grows is never decreased (and one that decays never
//! increased), and limited to a factor of 2 per step; a step whose σ is far
//! from its linear prediction has jumped to another branch and is halved. At σ = 0 the point is an
//! exact harmonic-balance solution (eq. 17).

use faer::linalg::solvers::Solve;
use faer::{Col, Mat};

use super::gchbm::Start;
pub use super::growth_branch::AmplitudeStep;
use super::growth_branch::{continue_to_steady_state, BranchOptions, BranchPoint};
use super::problem::HarmonicBalance;

/// Settings of the amplitude-controlled Newton.
#[derive(Clone, Debug)]
pub struct AmplitudeOptions {
    /// Inner Newton: converged when ‖R_ξ‖/scale is below this.
    pub tol: f64,
    /// Outer: converged when maxⱼ |σⱼ|/ωⱼ is below this.
    pub sigma_tol: f64,
    pub max_inner: usize,
    pub max_outer: usize,
    /// The first inner solve is at this fraction of the start's amplitudes.
    pub initial_fraction: f64,
}

impl Default for AmplitudeOptions {
    fn default() -> Self {
        AmplitudeOptions {
            tol: 1e-10,
            sigma_tol: 1e-10,
            max_inner: 30,
            max_outer: 60,
            initial_fraction: 0.1,
        }
    }
}

/// The outcome: the start for the GCHBM solve.
#[derive(Clone, Debug)]
pub struct AmplitudeResult {
    pub converged: bool,
    pub start: Start,
    pub history: Vec<AmplitudeStep>,
    pub diagnosis: String,
}

#[derive(Clone)]
struct Inner {
    z: Vec<f64>,
    omega: Vec<f64>,
    sigma: Vec<f64>,
    /// dσ/dA (p × p).
    dsigma: Mat<f64>,
    iterations: usize,
}

/// Indices (cos, sin) in z of the phase unknown of fundamental j.
fn phase_indices(prob: &dyn HarmonicBalance, start: &Start, j: usize) -> (usize, usize) {
    let n = prob.block();
    let r = prob.fundamental_row(j);
    (
        (2 * r - 1) * n + start.phase_dofs[j],
        2 * r * n + start.phase_dofs[j],
    )
}

/// Newton on R_σ = 0 at fixed amplitudes, from (z, ω, σ). A fundamental j
/// with `held[j]` false keeps σⱼ = 0 and its amplitude free instead (it is at
/// its own steady state); its column of dσ/dA is 0.
#[allow(clippy::too_many_arguments)]
fn inner_solve(
    prob: &mut dyn HarmonicBalance,
    start: &Start,
    amps: &[f64],
    held: &[bool],
    mut z: Vec<f64>,
    mut omega: Vec<f64>,
    mut sigma: Vec<f64>,
    opt: &AmplitudeOptions,
) -> Option<Inner> {
    let nz = prob.len();
    let p = prob.p();
    let dim = nz + 2 * p;
    let idx: Vec<(usize, usize)> = (0..p).map(|j| phase_indices(&*prob, start, j)).collect();
    for j in 0..p {
        if held[j] {
            z[idx[j].0] = amps[j];
        } else {
            sigma[j] = 0.0;
        }
        z[idx[j].1] = 0.0;
    }
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    for it in 0..opt.max_inner {
        let ev = prob.evaluate_growing(&z, &omega, &sigma, true);
        let rel = norm(&ev.r) / ev.scale;
        if !rel.is_finite() {
            return None;
        }
        let (jz, jw, js) = (ev.drdz.as_ref()?, ev.drdw.as_ref()?, ev.drds.as_ref()?);
        let mut a = Mat::<f64>::zeros(dim, dim);
        for row in 0..nz {
            for c in 0..nz {
                a[(row, c)] = jz[(row, c)];
            }
            for c in 0..p {
                a[(row, nz + c)] = jw[(row, c)];
                a[(row, nz + p + c)] = js[(row, c)];
            }
        }
        for j in 0..p {
            a[(nz + j, idx[j].1)] = 1.0;
            if held[j] {
                a[(nz + p + j, idx[j].0)] = 1.0;
            } else {
                a[(nz + p + j, nz + p + j)] = 1.0;
            }
        }
        let lu = squeal_core::profile::timed(squeal_core::profile::Stage::LinearSolve, || a.partial_piv_lu());
        if rel < opt.tol {
            // dx/dA: J dx = e (amplitude rows), so column j of dσ/dA.
            let mut e = Mat::<f64>::zeros(dim, p);
            for j in (0..p).filter(|&j| held[j]) {
                e[(nz + p + j, j)] = 1.0;
            }
            let sens = lu.solve(&e);
            let dsigma = Mat::from_fn(p, p, |r, c| sens[(nz + p + r, c)]);
            if dsigma.col_iter().any(|c| c.iter().any(|v| !v.is_finite())) {
                return None;
            }
            return Some(Inner {
                z,
                omega,
                sigma,
                dsigma,
                iterations: it,
            });
        }
        let rhs = Col::<f64>::from_fn(dim, |q| if q < nz { -ev.r[q] } else { 0.0 });
        let step = lu.solve(&rhs);
        if step.iter().any(|v| !v.is_finite()) {
            return None;
        }
        // Backtracking on ‖R_σ‖.
        let mut t = 1.0;
        let base = norm(&ev.r);
        loop {
            let zt: Vec<f64> = (0..nz).map(|q| z[q] + t * step[q]).collect();
            let wt: Vec<f64> = (0..p).map(|j| omega[j] + t * step[nz + j]).collect();
            let st: Vec<f64> = (0..p).map(|j| sigma[j] + t * step[nz + p + j]).collect();
            if wt.iter().all(|w| *w > 0.0) {
                let rt = prob.evaluate_growing(&zt, &wt, &st, false).r;
                if norm(&rt) < base {
                    z = zt;
                    omega = wt;
                    sigma = st;
                    break;
                }
            }
            t *= 0.5;
            if t < 1e-4 {
                return None;
            }
        }
    }
    None
}

/// How far the growth rates of `next` (reached by the amplitude step `step`
/// from `cur`) are from their linear prediction σ + (dσ/dA)·ΔA, relative to
/// the size of the change: about 0 along a smooth branch, about 1 when the
/// inner Newton has jumped to another solution at the same amplitudes (seen on
/// lumped contact models: from the squeal cycle to a bouncing one, with the
/// contact open over most of the period). Such a step is halved.
fn prediction_error(cur: &Inner, next: &Inner, step: &[f64]) -> f64 {
    let p = step.len();
    let (mut err, mut size) = (0.0f64, 0.0f64);
    for r in 0..p {
        let lin: f64 = (0..p).map(|c| cur.dsigma[(r, c)] * step[c]).sum();
        err += (next.sigma[r] - cur.sigma[r] - lin).powi(2);
        size += cur.sigma[r].powi(2) + next.sigma[r].powi(2) + lin * lin;
    }
    if size == 0.0 {
        0.0
    } else {
        (err / size).sqrt()
    }
}

impl AmplitudeResult {
    /// A failure: the start itself, with the steps taken and why.
    fn failed(start: &Start, history: Vec<AmplitudeStep>, why: String) -> Self {
        AmplitudeResult {
            converged: false,
            start: start.clone(),
            history,
            diagnosis: why,
        }
    }

    /// One line for progress output: the diagnosis, the step count and the
    /// last growth rates and amplitudes.
    pub fn summary(&self) -> String {
        format!(
            "{} after {} steps{}",
            self.diagnosis,
            self.history.len(),
            self.history
                .last()
                .map(|h| format!(", last σ = {:?} 1/s at A = {:?}", h.sigma, h.amplitudes))
                .unwrap_or_default()
        )
    }
}

/// The result of a converged amplitude control: `start` moved to `cur`.
fn converged(start: &Start, cur: Inner, history: Vec<AmplitudeStep>) -> AmplitudeResult {
    let mut st = start.clone();
    st.z = cur.z;
    st.omega = cur.omega;
    AmplitudeResult {
        converged: true,
        start: st,
        history,
        diagnosis: "converged".into(),
    }
}

/// Brings `start` (an eq. 38 start) to the harmonic-balance solution with
/// σ = 0 by amplitude-controlled Newton. On failure the result carries the best
/// point reached (the start itself if nothing converged) and why.
pub fn amplitude_controlled(
    prob: &mut dyn HarmonicBalance,
    start: &Start,
    opt: &AmplitudeOptions,
) -> AmplitudeResult {
    let p = prob.p();
    let n = prob.block();
    let two_pi = 2.0 * std::f64::consts::PI;
    let target: Vec<f64> = (0..p)
        .map(|j| start.z[phase_indices(&*prob, start, j).0])
        .collect();
    let mut history = Vec::new();
    let fail = |history: Vec<AmplitudeStep>, why: String| AmplitudeResult::failed(start, history, why);
    if target.iter().any(|a| !(a.is_finite() && *a > 0.0)) {
        return fail(history, "the start has no amplitude on a fundamental".into());
    }
    // First point: a small cycle, nearly the linear mode.
    let mut amps: Vec<f64> = target.iter().map(|a| a * opt.initial_fraction).collect();
    let (mut lo, mut hi) = (vec![0.0f64; p], vec![f64::INFINITY; p]);
    let rows: Vec<usize> = (0..p).map(|j| prob.fundamental_row(j)).collect();
    let scaled = |z: &[f64], from: &[f64], to: &[f64]| -> Vec<f64> {
        // Harmonic part of the fundamentals' rows scaled by to/from; a start.
        let mut out = z.to_vec();
        for j in 0..p {
            let r = rows[j];
            let f = to[j] / from[j];
            for c in [2 * r - 1, 2 * r] {
                for i in 0..n {
                    out[c * n + i] *= f;
                }
            }
        }
        out
    };
    let z0 = scaled(&start.z, &target, &amps);
    let all = vec![true; p];
    let mut cur = match inner_solve(
        prob,
        start,
        &amps,
        &all,
        z0,
        start.omega.clone(),
        vec![0.0; p],
        opt,
    ) {
        Some(c) => c,
        None => {
            return fail(
                history,
                "the small-amplitude cycle did not converge (the start's mode may not be unstable)".into(),
            )
        }
    };
    // The last point whose cycle still grows (p = 1): where the arclength
    // continuation starts if the amplitude stepping fails.
    let mut last_growing: Option<Inner> = None;
    let past_fold =
        |prob: &mut dyn HarmonicBalance, g: &Option<Inner>, mut history: Vec<AmplitudeStep>, why: String| {
            if let (1, Some(g)) = (p, g) {
                let from = BranchPoint {
                    z: g.z.clone(),
                    omega: g.omega[0],
                    sigma: g.sigma[0],
                };
                if let Some(pt) = continue_to_steady_state(
                    prob,
                    start.phase_dofs[0],
                    &from,
                    &BranchOptions::default(),
                    &mut history,
                ) {
                    let mut st = start.clone();
                    st.z = pt.z;
                    st.omega = vec![pt.omega];
                    return AmplitudeResult {
                        converged: true,
                        start: st,
                        history,
                        diagnosis: format!("converged by arclength continuation past a fold ({why})"),
                    };
                }
            }
            fail(history, why)
        };
    for _ in 0..opt.max_outer {
        if cur.sigma.iter().all(|s| *s > 0.0) {
            last_growing = Some(cur.clone());
        }
        history.push(AmplitudeStep {
            amplitudes: amps.clone(),
            sigma: cur.sigma.clone(),
            frequencies_hz: cur.omega.iter().map(|w| w / two_pi).collect(),
            inner_iterations: cur.iterations,
        });
        if cur
            .sigma
            .iter()
            .zip(&cur.omega)
            .all(|(s, w)| (s / w).abs() < opt.sigma_tol)
        {
            return converged(start, cur, history);
        }
        // Brackets: per amplitude, the largest seen with a growing cycle and
        // the smallest with a decaying one.
        for j in 0..p {
            if cur.sigma[j] > 0.0 {
                lo[j] = lo[j].max(amps[j]);
            } else {
                hi[j] = hi[j].min(amps[j]);
            }
        }
        // Safeguarded Newton step on σ(A) = 0: at most a factor of 2 per
        // amplitude, inside the bracket (else its geometric midpoint).
        let rhs = Col::<f64>::from_fn(p, |j| -cur.sigma[j]);
        let newton: Vec<f64> = cur.dsigma.partial_piv_lu().solve(&rhs).iter().copied().collect();
        let mut da = vec![0.0; p];
        for j in 0..p {
            let grows = cur.sigma[j] > 0.0;
            let mut want = amps[j] + newton[j];
            if !want.is_finite() || (grows && want <= amps[j]) || (!grows && want >= amps[j]) {
                // The Newton step points the wrong way (σ is not monotone here).
                want = if grows { 2.0 * amps[j] } else { 0.5 * amps[j] };
            }
            want = want.clamp(0.5 * amps[j], 2.0 * amps[j]);
            // Brackets are exact for p = 1 only (with p > 1 the other amplitudes move).
            if p == 1 && lo[j] > 0.0 && hi[j].is_finite() && !(want > lo[j] && want < hi[j]) {
                want = (lo[j] * hi[j]).sqrt();
            }
            da[j] = want - amps[j];
        }
        let mut t = 1.0;
        let mut next = None;
        // With p > 1, a step must also reduce the merit Σ(σⱼ/ωⱼ)².
        let merit = |c: &Inner| {
            c.sigma
                .iter()
                .zip(&c.omega)
                .map(|(s, w)| (s / w).powi(2))
                .sum::<f64>()
        };
        let m0 = merit(&cur);
        for halving in 0..12 {
            let trial: Vec<f64> = (0..p).map(|j| amps[j] + t * da[j]).collect();
            let zt = scaled(&cur.z, &amps, &trial);
            if let Some(c) = inner_solve(
                prob,
                start,
                &trial,
                &all,
                zt,
                cur.omega.clone(),
                cur.sigma.clone(),
                opt,
            ) {
                let step: Vec<f64> = (0..p).map(|j| t * da[j]).collect();
                // The shortest steps are taken as they come (a kink of σ(A)
                // where a contact starts to open cannot be resolved further).
                let same_branch = halving >= 10 || prediction_error(&cur, &c, &step) <= 0.5;
                if same_branch && (p == 1 || cur.sigma.iter().all(|s| *s > 0.0) || merit(&c) < m0) {
                    next = Some((trial, c));
                    break;
                }
            }
            t *= 0.5;
        }
        match next {
            Some((a, c)) => {
                amps = a;
                cur = c;
            }
            None => {
                let why = if p > 1 && cur.sigma.iter().any(|s| *s > 0.0) && cur.sigma.iter().any(|s| *s < 0.0)
                {
                    format!(
                        "no {p}-frequency solution near the start: the growth rates stall at σ = {:?} 1/s (one mode suppresses the other: try fewer modes)",
                        cur.sigma
                    )
                } else {
                    "the cycle could not be continued in amplitude (a fold, or Nh too small)".into()
                };
                return past_fold(prob, &last_growing, history, why);
            }
        }
        if amps.iter().zip(&target).any(|(a, t)| *a < 1e-6 * t) {
            return fail(history, "mode vanished: its amplitude went to zero".into());
        }
    }
    let why = format!("σ not driven to 0 in {} amplitude steps", opt.max_outer);
    past_fold(prob, &last_growing, history, why)
}

/// The amplitude of fundamental `j` at which its growth rate σⱼ vanishes while
/// every other fundamental stays at its own steady state (σ = 0, amplitude
/// free): a scalar root search on σⱼ(Aⱼ) from the start's Aⱼ, by Newton with
/// dσⱼ/dAⱼ from the factorization, inside a bracket once σⱼ has changed sign,
/// at most a factor of 2 per step before. This is how a torus is reached from
/// a cycle and one growing perturbation of it ([`crate::steady_state::torus_start`]): with
/// p amplitudes stepped together (as [`amplitude_controlled`] does) the brake's
/// torus stalled, the cycle's growth rate turning negative as soon as the
/// perturbation took energy from it.
pub fn settle_one_amplitude(
    prob: &mut dyn HarmonicBalance,
    start: &Start,
    j: usize,
    opt: &AmplitudeOptions,
) -> AmplitudeResult {
    let p = prob.p();
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut history = Vec::new();
    let fail = |history: Vec<AmplitudeStep>, why: String| AmplitudeResult::failed(start, history, why);
    let ci = phase_indices(&*prob, start, j).0;
    let a0 = start.z[ci];
    if !(a0.is_finite() && a0 > 0.0) || j >= p {
        return fail(history, "the start has no amplitude on the fundamental".into());
    }
    let held: Vec<bool> = (0..p).map(|i| i == j).collect();
    let (n, r) = (prob.block(), prob.fundamental_row(j));
    // The start's z with row eⱼ scaled from amplitude `from` to `to`.
    let scaled = |z: &[f64], from: f64, to: f64| -> Vec<f64> {
        let mut out = z.to_vec();
        for c in [2 * r - 1, 2 * r] {
            for i in 0..n {
                out[c * n + i] *= to / from;
            }
        }
        out
    };
    let solve_at = |prob: &mut dyn HarmonicBalance, a: f64, from: &Inner, a_from: f64| {
        let mut sigma = from.sigma.clone();
        sigma[j] = from.sigma[j];
        inner_solve(
            prob,
            start,
            &vec_with(p, j, a),
            &held,
            scaled(&from.z, a_from, a),
            from.omega.clone(),
            sigma,
            opt,
        )
    };
    let Some(mut cur) = inner_solve(
        prob,
        start,
        &vec_with(p, j, a0),
        &held,
        start.z.clone(),
        start.omega.clone(),
        vec![0.0; p],
        opt,
    ) else {
        return fail(history, "the start did not converge at its amplitude".into());
    };
    let mut a = a0;
    let (mut lo, mut hi) = (0.0f64, f64::INFINITY);
    for _ in 0..opt.max_outer {
        history.push(AmplitudeStep {
            amplitudes: vec_with(p, j, a),
            sigma: cur.sigma.clone(),
            frequencies_hz: cur.omega.iter().map(|w| w / two_pi).collect(),
            inner_iterations: cur.iterations,
        });
        let sj = cur.sigma[j];
        if (sj / cur.omega[j]).abs() < opt.sigma_tol {
            return converged(start, cur, history);
        }
        if sj > 0.0 {
            lo = lo.max(a);
        } else {
            hi = hi.min(a);
        }
        let grows = sj > 0.0;
        let mut want = a - sj / cur.dsigma[(j, j)];
        if !want.is_finite() || (grows && want <= a) || (!grows && want >= a) {
            want = if grows { 2.0 * a } else { 0.5 * a };
        }
        want = want.clamp(0.5 * a, 2.0 * a);
        if lo > 0.0 && hi.is_finite() && !(want > lo && want < hi) {
            want = (lo * hi).sqrt();
        }
        let mut next = None;
        let mut t = 1.0;
        for halving in 0..8 {
            let trial = a + t * (want - a);
            if let Some(c) = solve_at(prob, trial, &cur, a) {
                let step = vec_with(p, j, trial - a);
                if halving >= 6 || prediction_error(&cur, &c, &step) <= 0.5 {
                    next = Some((trial, c));
                    break;
                }
            }
            t *= 0.5;
        }
        let Some((an, c)) = next else {
            return fail(
                history,
                format!("the growth rate could not be followed past A = {a:.3e} (σ = {sj:.3e} 1/s)"),
            );
        };
        a = an;
        cur = c;
        if a < 1e-3 * a0 {
            return fail(history, "mode vanished: it decays at every amplitude".into());
        }
    }
    fail(
        history,
        format!("σ not driven to 0 in {} amplitude steps", opt.max_outer),
    )
}

/// A p-vector with `v` at `j` and 0 elsewhere.
fn vec_with(p: usize, j: usize, v: f64) -> Vec<f64> {
    (0..p).map(|i| if i == j { v } else { 0.0 }).collect()
}

/// The linearized slow flow of the fundamentals' amplitudes about a
/// steady state `at` (σ = 0; z, ω and the phase unknowns of a solution):
/// with dAⱼ/dt = σⱼ(A)·Aⱼ (each fundamental grows at its own rate, the
/// averaging picture of the growing-cycle family), its Jacobian is
/// diag(A)·dσ/dA, here from one Newton solve with every amplitude held.
/// Its eigenvalues say whether amplitude perturbations of a torus decay
/// (Re < 0) and at which modulation frequency (Im): a cheap stability check
/// for p ≥ 2, where Hill's method does not apply. `None` when the solve fails.
pub fn slow_flow_jacobian(
    prob: &mut dyn HarmonicBalance,
    at: &Start,
    opt: &AmplitudeOptions,
) -> Option<Mat<f64>> {
    let p = prob.p();
    let amps: Vec<f64> = (0..p).map(|j| at.z[phase_indices(&*prob, at, j).0]).collect();
    let all = vec![true; p];
    let c = inner_solve(
        prob,
        at,
        &amps,
        &all,
        at.z.clone(),
        at.omega.clone(),
        vec![0.0; p],
        opt,
    )?;
    Some(Mat::from_fn(p, p, |r, k| amps[r] * c.dsigma[(r, k)]))
}
