//! A cycle's Floquet exponents from its monodromy matrix, integrated along
//! the harmonic-balance cycle itself by exponential Gauss collocation
//! ([`super::collocation`]): the verdict on every dof, without Hill's
//! truncation of the tangent's harmonics and without a modal basis, at the
//! cost of a few products with the contacts' low-rank coupling per step.
//!
//! Step boundaries are a uniform grid plus every time a gap crosses 0
//! (found on a grid 16 times as fine and bisected). Ψ = η(T) from η(0) = I
//! is the monodromy matrix in the eigenbasis; its eigenvalues (those of
//! Φ(T) = VΨV⁻¹) are the multipliers, and the exponents their logarithms
//! over T, folded into the strip −ω/2 < Im ≤ ω/2. A growing perturbation's
//! harmonics come from one more period of its eigenvector, e^{−st} q(t)
//! sampled on the uniform grid.

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

use squeal_core::harmonics::Coefficients;
use squeal_core::SecondOrderSystem;

use super::collocation::{Modal, Propagator, StepKernel};
use super::{check_frequencies, verdict, Floquet, FloquetError, FloquetMethod, FloquetMode};

/// Settings of [`exponential_monodromy`].
#[derive(Clone, Copy, Debug)]
pub struct ExponentialOptions {
    /// Uniform steps per period (each is split further where a gap crosses 0).
    pub steps: usize,
    /// Largest condition estimate 2n·max|V|·max|V⁻¹| of A₀'s eigenbasis (in
    /// the scaled state (ωu, v)) accepted: the basis is near-defective close
    /// to a coalescence of modes, and the propagation's rounding reaches the
    /// exponents through this factor (the brake's is 1.5e6; in (u, v) it was
    /// 2.5e12, and its trivial exponent came out 0.2 1/s from 0 instead of
    /// 0.002).
    pub max_condition: f64,
}

impl Default for ExponentialOptions {
    fn default() -> Self {
        ExponentialOptions {
            steps: 64,
            max_condition: 1e12,
        }
    }
}

/// The step boundaries over one period of the cycle: `steps` uniform ones
/// (flagged true), with the gaps' crossings of 0 inserted (one within
/// 1e-9 T of another boundary is merged into it).
fn grid(prop: &Propagator, steps: usize) -> Vec<(f64, bool)> {
    let period = 2.0 * std::f64::consts::PI / prop.omega[0];
    let mut t: Vec<(f64, bool)> = (0..=steps)
        .map(|i| (period * i as f64 / steps as f64, true))
        .collect();
    let fine = 16 * steps;
    let at = |i: usize| period * i as f64 / fine as f64;
    let mut before = prop.gaps(0.0);
    for i in 1..=fine {
        let after = prop.gaps(at(i));
        for x in prop.crossings(at(i - 1), at(i), &before, &after) {
            if x < period {
                t.push((x, false));
            }
        }
        before = after;
    }
    t.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out: Vec<(f64, bool)> = Vec::with_capacity(t.len());
    for (x, uniform) in t {
        match out.last_mut() {
            Some(last) if x - last.0 < 1e-9 * period => last.1 |= uniform,
            _ => out.push((x, uniform)),
        }
    }
    out
}

/// The steps over one period on the grid of [`grid`], each with whether it
/// starts at a uniform boundary; the uniform steps share one shape.
fn kernels(prop: &Propagator, steps: usize) -> Vec<(StepKernel, bool)> {
    let period = 2.0 * std::f64::consts::PI / prop.omega[0];
    let uniform = prop.shape(period / steps as f64);
    grid(prop, steps)
        .windows(2)
        .map(|w| {
            let h = w[1].0 - w[0].0;
            let shape = if (h - period / steps as f64).abs() < 1e-12 * period {
                std::rc::Rc::clone(&uniform)
            } else {
                prop.shape(h)
            };
            (prop.kernel(&shape, w[0].0), w[0].1)
        })
        .collect()
}

/// `eta` carried over one period by `kernels`; with `record`, the
/// perturbations at each uniform boundary from t = 0 on (t = T excluded).
fn period(
    prop: &Propagator,
    kernels: &[(StepKernel, bool)],
    mut eta: Modal,
    record: bool,
) -> (Modal, Vec<Mat<f64>>) {
    let mut samples = Vec::new();
    for (k, uniform) in kernels {
        if record && *uniform {
            samples.push(prop.state(&eta));
        }
        eta = k.apply(&eta, faer::get_global_parallelism());
    }
    (eta, samples)
}

/// The collocation steps of one period of [`exponential_monodromy`] on the
/// cycle (uniform ones and those the gaps' crossings of 0 add), and the
/// inputs r: what its cost is counted from.
pub fn collocation_size(
    sys: &SecondOrderSystem,
    c: &Coefficients,
    omega: f64,
    opts: &ExponentialOptions,
) -> (usize, usize) {
    match Propagator::new(sys, c, &[omega], opts.max_condition) {
        Ok(prop) => (grid(&prop, opts.steps).len() - 1, prop.inputs()),
        Err(_) => (opts.steps, 0),
    }
}

/// Floquet exponents of the cycle with every dof's coefficients `c` and
/// fundamental `omega` [rad/s], from its monodromy matrix along the cycle
/// (module documentation); the growing perturbations' harmonics for k = −h … h.
pub fn exponential_monodromy(
    sys: &SecondOrderSystem,
    c: &Coefficients,
    omega: f64,
    h: usize,
    opts: &ExponentialOptions,
) -> Result<Floquet, FloquetError> {
    squeal_core::profile::timed(squeal_core::profile::Stage::Floquet, || {
        exponential_monodromy_untimed(sys, c, omega, h, opts)
    })
}

fn exponential_monodromy_untimed(
    sys: &SecondOrderSystem,
    c: &Coefficients,
    omega: f64,
    h: usize,
    opts: &ExponentialOptions,
) -> Result<Floquet, FloquetError> {
    check_frequencies(c, &[omega])?;
    if opts.steps == 0 {
        return Err(FloquetError::Integration(
            "the monodromy needs at least one step per period".into(),
        ));
    }
    let prop = Propagator::new(sys, c, &[omega], opts.max_condition)?;
    let kernels = kernels(&prop, opts.steps);
    let (eta, _) = period(&prop, &kernels, prop.v_inv.clone(), false);
    let phi = prop.state(&eta);
    if !phi.col_iter().all(|col| col.iter().all(|x| x.is_finite())) {
        return Err(FloquetError::Integration(
            "the monodromy matrix is not finite".into(),
        ));
    }
    let mult = phi.eigenvalues().map_err(|_| FloquetError::Eigen)?;
    let period = 2.0 * std::f64::consts::PI / omega;
    let s: Vec<c64> = mult
        .iter()
        .map(|m| c64::new(m.norm().max(f64::MIN_POSITIVE).ln() / period, m.arg() / period))
        .collect();
    let mut f = Floquet {
        method: FloquetMethod::ExponentialMonodromy,
        ..verdict(s, &[omega])
    };
    f.stable = f.max_real * f.period <= f.growth_bar();
    for i in 0..mult.len() {
        let e = f.exponents[i];
        if f.trivial.contains(&i) || e[0] <= 0.0 || e[1] <= 0.0 {
            continue;
        }
        if let Some(harmonics) = growing_harmonics(&prop, &kernels, &phi, mult[i], c64::new(e[0], e[1]), h) {
            f.growing.push(FloquetMode {
                exponent: c64::new(e[0], e[1]),
                harmonics,
            });
        }
    }
    f.growing.sort_by(|a, b| b.exponent.re.total_cmp(&a.exponent.re));
    Ok(f)
}

/// q_k, k = −h … h, of the Floquet perturbation e^{st} Σ_k q_k e^{ikωt} of
/// multiplier `rho` (exponent `s`): its eigenvector of `phi` carried over a
/// period, e^{−st} q(t) sampled on the uniform boundaries and transformed.
fn growing_harmonics(
    prop: &Propagator,
    kernels: &[(StepKernel, bool)],
    phi: &Mat<f64>,
    rho: c64,
    s: c64,
    h: usize,
) -> Option<Vec<Vec<c64>>> {
    let y0 = eigenvector(phi, rho)?;
    let nn = phi.nrows();
    let parts = Mat::from_fn(nn, 2, |r, col| if col == 0 { y0[r].re } else { y0[r].im });
    let (_, samples) = period(prop, kernels, prop.modal(&parts), true);
    let (n, count) = (nn / 2, samples.len() as f64);
    let omega = prop.omega[0];
    let period = 2.0 * std::f64::consts::PI / omega;
    let mut harmonics = vec![vec![c64::new(0.0, 0.0); n]; 2 * h + 1];
    for (j, y) in samples.iter().enumerate() {
        let t = period * j as f64 / count;
        for (kk, q) in harmonics.iter_mut().enumerate() {
            let k = kk as f64 - h as f64;
            let w = (-(s + c64::new(0.0, k * omega)) * t).exp() / count;
            for (d, qd) in q.iter_mut().enumerate() {
                *qd += c64::new(y[(d, 0)], y[(d, 1)]) * w;
            }
        }
    }
    Some(harmonics)
}

/// The eigenvector of `phi` for its eigenvalue `rho`, by three steps of
/// inverse iteration.
fn eigenvector(phi: &Mat<f64>, rho: c64) -> Option<Vec<c64>> {
    let nn = phi.nrows();
    let shift = rho * (1.0 + 1e-10) + c64::new(1e-14, 0.0);
    let a = Mat::from_fn(nn, nn, |r, col| {
        c64::new(phi[(r, col)], 0.0) - if r == col { shift } else { c64::new(0.0, 0.0) }
    });
    let lu = a.partial_piv_lu();
    let mut x = Mat::from_fn(nn, 1, |r, _| c64::new(1.0 + (r % 7) as f64 * 0.1, 0.0));
    for _ in 0..3 {
        x = lu.solve(&x);
        let norm = x.col(0).iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        x = faer::Scale(c64::new(1.0 / norm, 0.0)) * &x;
    }
    Some(x.col(0).iter().copied().collect())
}
