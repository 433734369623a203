//! One eigenpair of the quadratic pencil Q(s) = s²M + sD + K, refined from a
//! guess of its shape, with its left vector: what J₂ needs at every GCHBM
//! evaluation (only the p tracked eigenpairs are needed) instead of
//! the whole first-order spectrum.
//!
//! Method: nonlinear inverse iteration with Newton's update of the eigenvalue
//! (Ruhe 1973, "Algorithms for the nonlinear eigenvalue problem", §3). With a
//! normalization vector v (the reference shape) and vᴴx = 1,
//!
//!   u = Q(s)⁻¹ Q′(s) x,   s ← s − 1/(vᴴu),   x ← u/(vᴴu),   Q′(s) = 2sM + D,
//!
//! which is Newton's method on [Q(s)x; vᴴx − 1] = 0 and converges
//! quadratically to a simple eigenvalue. The start is the Rayleigh root: the
//! root of (rᴴMr)s² + (rᴴDr)s + rᴴKr = 0 nearest the target. The left vector
//! comes from one transposed solve with the last factorization (inverse
//! iteration on Qᵀ, whose shift is the converged eigenvalue), normalized to
//! yᵀQ′(s)ψ = 1 so that a perturbation moves the eigenvalue by
//! ds = −yᵀ(dK + s·dD + s²·dM)ψ.
//!
//! faer solves full eigenproblems only; a shift-and-invert eigensolver for one
//! eigenpair of a quadratic pencil is what no crate here offers, so this is
//! written by hand on faer's complex LU.

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

use super::cea::mac;

/// One refined eigenpair.
#[derive(Clone, Debug)]
pub struct Eigenpair {
    /// The eigenvalue [1/s].
    pub s: c64,
    /// The right vector ψ: unit 2-norm, largest component real and positive
    /// (as [`super::ComplexMode::shape`]).
    pub shape: Vec<c64>,
    /// The left vector y: yᵀQ(s) = 0 and yᵀ(2sM + D)ψ = 1.
    pub left: Vec<c64>,
    /// Factorizations used.
    pub iterations: usize,
}

/// How the refinement may fail: the caller falls back to the full spectrum.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EigenpairError {
    #[error("the reference shape is zero or not finite")]
    BadReference,
    #[error("no convergence in {0} iterations")]
    NoConvergence(usize),
    #[error("converged to another mode (MAC {0:.3} with the reference)")]
    OtherMode(f64),
}

/// Settings of [`refine`].
#[derive(Clone, Copy, Debug)]
pub struct EigenpairOptions {
    /// Converged when |Δs| ≤ tol·|s|.
    pub tol: f64,
    pub max_iterations: usize,
    /// The result must have at least this MAC with the reference.
    pub min_mac: f64,
}

impl Default for EigenpairOptions {
    fn default() -> Self {
        EigenpairOptions {
            tol: 1e-13,
            max_iterations: 12,
            min_mac: 0.8,
        }
    }
}

fn q_matrix(m: &Mat<f64>, d: &Mat<f64>, k: &Mat<f64>, s: c64) -> Mat<c64> {
    let s2 = s * s;
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| {
        s2 * m[(i, j)] + s * d[(i, j)] + k[(i, j)]
    })
}

/// (2sM + D)x.
fn q_prime_times(m: &Mat<f64>, d: &Mat<f64>, s: c64, x: &[c64]) -> Mat<c64> {
    let n = x.len();
    Mat::from_fn(n, 1, |i, _| {
        (0..n)
            .map(|j| x[j] * (2.0 * s * m[(i, j)] + d[(i, j)]))
            .sum::<c64>()
    })
}

/// The root of (rᴴMr)s² + (rᴴDr)s + rᴴKr = 0 nearest `target`.
pub fn rayleigh_root(m: &Mat<f64>, d: &Mat<f64>, k: &Mat<f64>, r: &[c64], target: c64) -> Option<c64> {
    let form = |a: &Mat<f64>| -> c64 {
        let n = r.len();
        let mut acc = c64::new(0.0, 0.0);
        for j in 0..n {
            if r[j] == c64::new(0.0, 0.0) {
                continue;
            }
            let col: c64 = (0..n).map(|i| r[i].conj() * a[(i, j)]).sum();
            acc += col * r[j];
        }
        acc
    };
    let (a, b, c) = (form(m), form(d), form(k));
    if a.norm() == 0.0 || !a.re.is_finite() {
        return None;
    }
    let disc = (b * b - 4.0 * a * c).sqrt();
    let r1 = (-b + disc) / (2.0 * a);
    let r2 = (-b - disc) / (2.0 * a);
    let best = if (r1 - target).norm() <= (r2 - target).norm() {
        r1
    } else {
        r2
    };
    (best.re.is_finite() && best.im.is_finite()).then_some(best)
}

/// Refines the eigenpair of s²M + sD + K whose shape continues `reference`,
/// starting from the Rayleigh root nearest `target`.
pub fn refine(
    m: &Mat<f64>,
    d: &Mat<f64>,
    k: &Mat<f64>,
    reference: &[c64],
    target: c64,
    opts: &EigenpairOptions,
) -> Result<Eigenpair, EigenpairError> {
    let n = reference.len();
    let vv: f64 = reference.iter().map(|z| z.norm_sqr()).sum();
    if !(vv > 0.0) || !vv.is_finite() {
        return Err(EigenpairError::BadReference);
    }
    let v = reference;
    let mut s = rayleigh_root(m, d, k, reference, target).ok_or(EigenpairError::BadReference)?;
    let mut x: Vec<c64> = v.iter().map(|z| z / vv).collect();
    let vh = |u: &[c64]| -> c64 { v.iter().zip(u).map(|(a, b)| a.conj() * b).sum() };
    let mut iterations = 0;
    // The factorization at the last shift, once converged.
    let mut converged_lu = None;
    while iterations < opts.max_iterations {
        iterations += 1;
        let lu = q_matrix(m, d, k, s).partial_piv_lu();
        let u = lu.solve(q_prime_times(m, d, s, &x));
        let u: Vec<c64> = (0..n).map(|i| u[(i, 0)]).collect();
        let vu = vh(&u);
        if !(vu.norm() > 0.0) || !u.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
            // Q(s) singular to working precision: s is the eigenvalue and the
            // last x its vector; a relative nudge keeps the factorization regular.
            if iterations > 1 {
                s += s * 1e-12;
                continue;
            }
            return Err(EigenpairError::NoConvergence(iterations));
        }
        let ds = 1.0 / vu;
        s -= ds;
        x = u.iter().map(|z| z / vu).collect();
        if ds.norm() <= opts.tol * s.norm() {
            converged_lu = Some(lu);
            break;
        }
    }
    let lu = converged_lu.ok_or(EigenpairError::NoConvergence(iterations))?;
    // The shape as ComplexMode's: unit norm, largest component real positive.
    let (imax, _) = x.iter().enumerate().fold(
        (0, -1.0),
        |acc, (i, z)| if z.norm() > acc.1 { (i, z.norm()) } else { acc },
    );
    let nrm = x.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
    let factor = (x[imax] / x[imax].norm()).conj() / nrm;
    let shape: Vec<c64> = x.iter().map(|z| z * factor).collect();
    let mc = mac(&shape, reference);
    if mc < opts.min_mac {
        return Err(EigenpairError::OtherMode(mc));
    }
    // Left vector: Q(s')ᵀ y = shape with s' the last shift (|s − s'| ≤ tol·|s|).
    let rhs = Mat::from_fn(n, 1, |i, _| shape[i]);
    let y = lu.solve_transpose(rhs);
    let qp = q_prime_times(m, d, s, &shape);
    let norm: c64 = (0..n).map(|i| y[(i, 0)] * qp[(i, 0)]).sum();
    if !(norm.norm() > 0.0) || !norm.re.is_finite() {
        return Err(EigenpairError::NoConvergence(iterations));
    }
    let left: Vec<c64> = (0..n).map(|i| y[(i, 0)] / norm).collect();
    Ok(Eigenpair {
        s,
        shape,
        left,
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::FirstOrder;
    use squeal_core::test_problems::SplitMix;

    /// A non-symmetric pencil like a brake's: symmetric M, K plus a
    /// non-symmetric friction coupling, proportional-plus-random damping.
    fn pencil(n: usize, seed: u64) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
        let mut rng = SplitMix(seed);
        let m = Mat::from_fn(n, n, |i, j| if i == j { rng.range(0.5, 2.0) } else { 0.0 });
        let mut k = Mat::<f64>::zeros(n, n);
        for i in 0..n {
            k[(i, i)] += 2.0e6 * (1.0 + i as f64);
            if i + 1 < n {
                k[(i, i + 1)] -= 0.6e6;
                k[(i + 1, i)] -= 0.6e6;
                k[(i, i)] += 0.6e6;
                k[(i + 1, i + 1)] += 0.6e6;
            }
        }
        // Friction-like coupling: a non-symmetric rank-one part.
        k[(0, n - 1)] += 0.8e6;
        k[(n - 1, 0)] -= 0.8e6;
        let d = Mat::from_fn(n, n, |i, j| {
            1e-5 * k[(i, j)] + if i == j { rng.range(0.0, 2.0) } else { 0.0 }
        });
        (m, d, k)
    }

    #[test]
    fn every_mode_matches_the_full_spectrum_from_a_perturbed_shape() {
        let (m, d, k) = pencil(12, 7);
        let sp = FirstOrder::new(&m, &d, &k).unwrap().spectrum(&k, true).unwrap();
        let mut rng = SplitMix(3);
        let n = m.nrows();
        let minv_t = Mat::from_fn(n, n, |i, j| c64::new(m[(j, i)], 0.0)).partial_piv_lu();
        for mode in &sp.modes {
            // The shape with 5 % noise, and a target 3 % off.
            let guess: Vec<c64> = mode
                .shape
                .iter()
                .map(|z| z + c64::new(rng.range(-0.05, 0.05), rng.range(-0.05, 0.05)) / (n as f64).sqrt())
                .collect();
            let ep = refine(&m, &d, &k, &guess, mode.s * 1.03, &EigenpairOptions::default()).unwrap();
            assert!(
                (ep.s - mode.s).norm() < 1e-10 * mode.s.norm(),
                "{} vs {}",
                ep.s,
                mode.s
            );
            assert!(ep.iterations <= 8, "{} iterations", ep.iterations);
            for (a, b) in ep.shape.iter().zip(&mode.shape) {
                assert!((a - b).norm() < 1e-8, "shape {a} vs {b}");
            }
            // The full spectrum's left vector in second-order form: y = M⁻ᵀ w_v.
            let wv = Mat::from_fn(n, 1, |i, _| mode.left[n + i]);
            let y = minv_t.solve(wv);
            let ymax = (0..n).map(|i| y[(i, 0)].norm()).fold(0.0, f64::max);
            for i in 0..n {
                assert!(
                    (ep.left[i] - y[(i, 0)]).norm() < 1e-7 * ymax,
                    "left {i}: {} vs {}",
                    ep.left[i],
                    y[(i, 0)]
                );
            }
        }
    }

    #[test]
    fn left_vector_gives_the_eigenvalue_derivative() {
        let (m, d, k) = pencil(10, 11);
        let sp = FirstOrder::new(&m, &d, &k).unwrap().spectrum(&k, false).unwrap();
        let mode = &sp.modes[4];
        let opts = EigenpairOptions::default();
        let ep = refine(&m, &d, &k, &mode.shape, mode.s, &opts).unwrap();
        // Perturb K at one non-symmetric entry and D at another.
        let (h, hd) = (1e-3 * 1e6, 1e-3);
        let mut k2 = k.clone();
        k2[(2, 5)] += h;
        let mut d2 = d.clone();
        d2[(3, 1)] += hd;
        let fd_k = (refine(&m, &d, &k2, &ep.shape, ep.s, &opts).unwrap().s - ep.s) / h;
        let fd_d = (refine(&m, &d2, &k, &ep.shape, ep.s, &opts).unwrap().s - ep.s) / hd;
        let an_k = -(ep.left[2] * ep.shape[5]);
        let an_d = -(ep.left[3] * ep.shape[1]) * ep.s;
        assert!((fd_k - an_k).norm() < 1e-4 * an_k.norm(), "{fd_k} vs {an_k}");
        assert!((fd_d - an_d).norm() < 1e-4 * an_d.norm(), "{fd_d} vs {an_d}");
    }

    #[test]
    fn a_zero_reference_or_a_blend_of_two_modes_is_refused() {
        let (m, d, k) = pencil(8, 5);
        let sp = FirstOrder::new(&m, &d, &k).unwrap().spectrum(&k, false).unwrap();
        // A zero reference is refused.
        let zero = vec![c64::new(0.0, 0.0); 8];
        assert_eq!(
            refine(&m, &d, &k, &zero, sp.modes[0].s, &EigenpairOptions::default()).unwrap_err(),
            EigenpairError::BadReference
        );
        // An even blend of two modes converges to one of them, whose MAC with
        // the blend is near 1/2: refused at min_mac = 0.8.
        let blend: Vec<c64> = sp.modes[2]
            .shape
            .iter()
            .zip(&sp.modes[3].shape)
            .map(|(a, b)| a + b)
            .collect();
        let e = refine(&m, &d, &k, &blend, sp.modes[2].s, &EigenpairOptions::default()).unwrap_err();
        assert!(matches!(e, EigenpairError::OtherMode(c) if c < 0.8), "{e:?}");
    }
}
