//! Stability of a periodic steady state (p = 1): its Floquet exponents, by
//! Hill's method on the harmonic-balance linearization, and by the monodromy
//! matrix of the variational equations as an independent check.
//!
//! **Hill's method.** A perturbation q(t) = e^{st} Σ_k q_k e^{ikωt} of the
//! cycle u*(t) obeys M q̈ + (D + C_t(t)) q̇ + (K + K_t(t)) q = 0, with the
//! nonlinear tangents K_t = ∂F_nl/∂u and C_t = ∂F_nl/∂v sampled along the
//! cycle. With their Fourier coefficients K̂_j, Ĉ_j and k, l ∈ −H…H, the
//! block rows are the quadratic eigenproblem
//!
//!   [M (s + ikω)² + D (s + ikω) + K] q_k + Σ_l [K̂_{k−l} + Ĉ_{k−l}(s + ilω)] q_l = 0,
//!
//! linearized to a (2(2H+1)n)² standard eigenproblem, solved in the real basis
//! (1, cos kωt, sin kωt) where its matrix is real. Each exponent
//! appears 2H+1 times, shifted by multiples of iω; of each family the one
//! whose eigenvector is most centred (harmonic centroid k̄ = Σ k‖q_k‖²/Σ‖q_k‖²
//! nearest 0) is kept, 2n in all. One exponent is ≈ 0: the phase shift along
//! the cycle (the trivial multiplier 1); the cycle is stable when every other
//! exponent has a negative real part.
//!
//! **Monodromy.** The state and the fundamental matrix Φ of
//! ẏ = A(t) y, A = [[0, I], [−M⁻¹(K + K_t), −M⁻¹(D + C_t)]] are integrated over
//! one period with Dormand–Prince; the multipliers are the eigenvalues of
//! Φ(T) and the exponents their logarithms over T.

use faer::linalg::solvers::DenseSolveCore;
use faer::{c64, Mat};
use serde::Serialize;

use crate::harmonic_balance::Coefficients;
use crate::time_integration::dopri5::{Dopri5, Dopri5Options, Rhs};
use crate::time_integration::SecondOrderSystem;

/// Floquet exponents and multipliers of a periodic solution.
#[derive(Clone, Debug, Serialize)]
pub struct Floquet {
    /// The 2n exponents [1/s] (real part, imaginary part in (−ω/2, ω/2]).
    pub exponents: Vec<[f64; 2]>,
    /// |multiplier| = e^{Re s·T} of each exponent.
    pub multiplier_moduli: Vec<f64>,
    /// Index of the trivial exponent (the one nearest 0).
    pub trivial: usize,
    /// Largest real part among the non-trivial exponents [1/s].
    pub max_real: f64,
    pub stable: bool,
    /// Modes of the reduced basis ([`hill_modal`]); none for every dof.
    pub basis_modes: Option<usize>,
    /// Hill's growing perturbations (Re s > 0, trivial excluded), most
    /// unstable first, one of each complex pair (Im s > 0): where a torus
    /// would start ([`crate::harmonic_balance::torus_start`]). Empty from the
    /// monodromy matrix.
    #[serde(skip)]
    pub growing: Vec<FloquetMode>,
}

/// A Floquet perturbation q(t) = e^{st} Σ_k q_k e^{ikωt} of a cycle, every
/// dof: `harmonics[k + h]` = q_k for k = −h … h.
#[derive(Clone, Debug)]
pub struct FloquetMode {
    pub exponent: c64,
    pub harmonics: Vec<Vec<c64>>,
}

/// A non-trivial exponent counts as unstable when it grows by more than this
/// per period (|ρ| > 1 + 5e-3). Where a contact opens, Hill's exponents are
/// accurate to a few 1e-3 per period only (the Hoffmann cycle: the trivial
/// exponent came out at 2.9e-3 per period instead of 0), so a tighter bar would
/// call marginal cycles unstable on noise.
pub const GROWTH_PER_PERIOD: f64 = 5e-3;

impl Floquet {
    /// Number of non-trivial exponents that grow by more than
    /// [`GROWTH_PER_PERIOD`] (a complex pair counts 2): a cycle is a valid
    /// component of a torus with q other fundamentals when at most 2q grow
    /// (each other fundamental's mode is one unstable pair about the cycle).
    pub fn unstable_count(&self, omega: f64) -> usize {
        let period = 2.0 * std::f64::consts::PI / omega;
        self.exponents
            .iter()
            .enumerate()
            .filter(|(i, e)| *i != self.trivial && e[0] * period > GROWTH_PER_PERIOD)
            .count()
    }
}

/// Why the stability could not be computed.
#[derive(Debug, thiserror::Error)]
pub enum FloquetError {
    #[error("Floquet analysis is for periodic solutions (p = 1), not p = {0}")]
    NotPeriodic(usize),
    #[error("the eigensolver did not converge")]
    Eigen,
    #[error("the mass matrix is singular")]
    SingularMass,
    #[error("the variational equations could not be integrated: {0}")]
    Integration(String),
}

/// Size of the complex eigenproblem of [`hill`]: 2(2h + 1)n.
pub fn hill_size(n: usize, h: usize) -> usize {
    2 * (2 * h + 1) * n
}

/// M⁻¹ (dense; M is small or the analysis is dense anyway).
fn inverse(m: &Mat<f64>) -> Result<Mat<f64>, FloquetError> {
    let inv = m.partial_piv_lu().inverse();
    if inv.col_iter().all(|c| c.iter().all(|x| x.is_finite())) {
        Ok(inv)
    } else {
        Err(FloquetError::SingularMass)
    }
}

/// Exponents in the strip −ω/2 < Im ≤ ω/2, with the stability verdict.
fn verdict(mut s: Vec<c64>, omega: f64) -> Floquet {
    for x in s.iter_mut() {
        let shift = (x.im / omega).round();
        x.im -= shift * omega;
    }
    let trivial = (0..s.len())
        .min_by(|&a, &b| s[a].norm().total_cmp(&s[b].norm()))
        .unwrap_or(0);
    let max_real = s
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != trivial)
        .map(|(_, x)| x.re)
        .fold(f64::NEG_INFINITY, f64::max);
    let period = 2.0 * std::f64::consts::PI / omega;
    let stable = max_real * period <= GROWTH_PER_PERIOD;
    Floquet {
        exponents: s.iter().map(|x| [x.re, x.im]).collect(),
        multiplier_moduli: s.iter().map(|x| (x.re * period).exp()).collect(),
        trivial,
        max_real,
        stable,
        basis_modes: None,
        growing: Vec::new(),
    }
}

/// (u, v) at the phases τ_m = 2πm/nτ of a cycle with fundamental ω.
fn sample_cycle(c: &Coefficients, omega: f64, n_tau: usize) -> Vec<(Vec<f64>, Vec<f64>)> {
    let n = c.dofs();
    (0..n_tau)
        .map(|m| {
            let tau = 2.0 * std::f64::consts::PI * m as f64 / n_tau as f64;
            let (mut u, mut v) = (vec![0.0; n], vec![0.0; n]);
            for (r, k) in c.k.iter().enumerate() {
                let kk = k[0] as f64;
                let (sn, cs) = (kk * tau).sin_cos();
                for d in 0..n {
                    u[d] += c.cos[r][d] * cs + c.sin[r][d] * sn;
                    v[d] += omega * kk * (-c.cos[r][d] * sn + c.sin[r][d] * cs);
                }
            }
            (u, v)
        })
        .collect()
}

/// Floquet exponents of the cycle with coefficients `c` (every dof, p = 1)
/// and fundamental `omega` [rad/s] by Hill's method with `h` harmonics. The
/// tangents are sampled at ≥ 1024 phases: where a contact opens they jump, and
/// a coarse sampling aliases (on the Hoffmann cycle 128 samples moved the
/// trivial exponent to −1 ± 1.07i, 1024 to 0.16).
pub fn hill(
    sys: &SecondOrderSystem,
    c: &Coefficients,
    omega: f64,
    h: usize,
) -> Result<Floquet, FloquetError> {
    hill_in_basis(sys, c, omega, h, None)
}

/// [`hill`] on the perturbations q = Φη in the span of the `m` lowest
/// undamped modes of (K + K̄_t, M), K̄_t the cycle's mean tangent
/// (symmetrized): a (2(2h + 1)m)² eigenproblem instead of (2(2h + 1)n)²,
/// for models too large for the full one (the 158-dof brake). Exponents of
/// modes far above the basis are missing; those of the squeal modes converge
/// as m grows (see docs/method.md).
pub fn hill_modal(
    sys: &SecondOrderSystem,
    c: &Coefficients,
    omega: f64,
    h: usize,
    m: usize,
) -> Result<Floquet, FloquetError> {
    let n = sys.dofs();
    let m = m.min(n);
    // Mean tangent over the cycle.
    let samples = sample_cycle(c, omega, 256);
    let mut kbar = Mat::<f64>::zeros(n, n);
    let (mut f, mut kt) = (vec![0.0; n], Mat::<f64>::zeros(n, n));
    let mut ws = sys.fnl.workspace();
    for (u, v) in &samples {
        sys.fnl.tangent(u, v, &mut f, &mut kt, None, &mut ws);
        kbar += &kt;
    }
    let ks = Mat::from_fn(n, n, |a, b| {
        sys.k[(a, b)] + 0.5 * (kbar[(a, b)] + kbar[(b, a)]) / samples.len() as f64
    });
    // M = LLᵀ; L⁻¹ K_s L⁻ᵀ = V Λ Vᵀ; Φ = L⁻ᵀ V (M-orthonormal).
    let llt = sys
        .m
        .llt(faer::Side::Lower)
        .map_err(|_| FloquetError::SingularMass)?;
    let l = llt.L().to_owned();
    let linv = {
        let lu = l.partial_piv_lu();
        lu.inverse()
    };
    let a = &linv * &ks * linv.transpose();
    let a = Mat::from_fn(n, n, |r, q| 0.5 * (a[(r, q)] + a[(q, r)]));
    let (_, v) = crate::dense_eigen::symmetric_eigen(a.as_ref()).ok_or(FloquetError::Eigen)?;
    let phi_all = linv.transpose() * v;
    let basis = Mat::from_fn(n, m, |r, q| phi_all[(r, q)]);
    let mut f = hill_in_basis(sys, c, omega, h, Some(&basis))?;
    f.basis_modes = Some(m);
    Ok(f)
}

fn hill_in_basis(
    sys: &SecondOrderSystem,
    c: &Coefficients,
    omega: f64,
    h: usize,
    basis: Option<&Mat<f64>>,
) -> Result<Floquet, FloquetError> {
    crate::profile::timed(crate::profile::Stage::Floquet, || {
        hill_in_basis_untimed(sys, c, omega, h, basis)
    })
}

fn hill_in_basis_untimed(
    sys: &SecondOrderSystem,
    c: &Coefficients,
    omega: f64,
    h: usize,
    basis: Option<&Mat<f64>>,
) -> Result<Floquet, FloquetError> {
    let p = c.k.first().map_or(1, Vec::len);
    if p != 1 {
        return Err(FloquetError::NotPeriodic(p));
    }
    let n = sys.dofs();
    let identity;
    let phi = match basis {
        Some(b) => b,
        None => {
            identity = Mat::<f64>::identity(n, n);
            &identity
        }
    };
    let m = phi.ncols();
    let n_tau = (8 * h + 8).next_power_of_two().max(1024);
    let samples = sample_cycle(c, omega, n_tau);
    // Fourier coefficients of the tangents on the nonlinear dofs, j = −2h … 2h.
    let dofs = sys.nonlinear_dofs().to_vec();
    let q = dofs.len();
    let nj = 4 * h + 1;
    let mut kh = vec![Mat::<c64>::zeros(q, q); nj];
    let mut ch = vec![Mat::<c64>::zeros(q, q); nj];
    // The tangents are non-zero only between dofs of one element: accumulate
    // those pairs (positions in `dofs`), not all q² (q = every dof of a
    // model whose dofs all carry contacts).
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    for e in sys.fnl.elements() {
        let pos: Vec<usize> = e
            .dofs()
            .iter()
            .filter_map(|d| dofs.iter().position(|x| x == d))
            .collect();
        for &a in &pos {
            for &b in &pos {
                pairs.push((a, b));
            }
        }
    }
    pairs.sort_unstable();
    pairs.dedup();
    let (mut f, mut kt, mut ct) = (vec![0.0; n], Mat::<f64>::zeros(n, n), Mat::<f64>::zeros(n, n));
    let mut ws = sys.fnl.workspace();
    for (s_i, (u, v)) in samples.iter().enumerate() {
        sys.fnl.tangent(u, v, &mut f, &mut kt, Some(&mut ct), &mut ws);
        let tau = 2.0 * std::f64::consts::PI * s_i as f64 / n_tau as f64;
        for (ji, j) in (-(2 * h as i64)..=2 * h as i64).enumerate() {
            let e = c64::new((j as f64 * tau).cos(), -(j as f64 * tau).sin()) / n_tau as f64;
            for &(a, b) in &pairs {
                let (da, db) = (dofs[a], dofs[b]);
                kh[ji][(a, b)] += e * kt[(da, db)];
                ch[ji][(a, b)] += e * ct[(da, db)];
            }
        }
    }
    // Reduced matrices: ΦᵀXΦ (Φ restricted to the nonlinear dofs for K̂, Ĉ).
    let reduce = |x: &Mat<f64>| phi.transpose() * x * phi;
    let (mr, dr, kr) = (reduce(&sys.m), reduce(&sys.d), reduce(&sys.k));
    let phi_nl = Mat::from_fn(q, m, |a, b| c64::new(phi[(dofs[a], b)], 0.0));
    let khr: Vec<Mat<c64>> = kh.iter().map(|x| phi_nl.transpose() * x * &phi_nl).collect();
    let chr: Vec<Mat<c64>> = ch.iter().map(|x| phi_nl.transpose() * x * &phi_nl).collect();
    let nb = 2 * h + 1;
    let big = nb * m;
    let minv = inverse(&mr)?;
    // M0 and M1 of the quadratic s²M2 + sM1 + M0, M2 = blockdiag(M).
    let mut m0 = Mat::<c64>::zeros(big, big);
    let mut m1 = Mat::<c64>::zeros(big, big);
    for bk in 0..nb {
        let k = bk as f64 - h as f64;
        let ik = c64::new(0.0, k * omega);
        for a in 0..m {
            for b in 0..m {
                let (mm, dd, kk) = (mr[(a, b)], dr[(a, b)], kr[(a, b)]);
                m0[(bk * m + a, bk * m + b)] += c64::new(kk - k * k * omega * omega * mm, k * omega * dd);
                m1[(bk * m + a, bk * m + b)] += ik * (2.0 * mm) + dd;
            }
        }
        for bl in 0..nb {
            let l = bl as f64 - h as f64;
            let ji = (bk as i64 - bl as i64 + 2 * h as i64) as usize;
            for a in 0..m {
                for b in 0..m {
                    let (kc, cc) = (khr[ji][(a, b)], chr[ji][(a, b)]);
                    m0[(bk * m + a, bl * m + b)] += kc + cc * c64::new(0.0, l * omega);
                    m1[(bk * m + a, bl * m + b)] += cc;
                }
            }
        }
    }
    // The same pencil in the real basis (1, cos kωt, sin kωt), where it is
    // real: a real eigenproblem costs about a quarter of the complex one.
    let (m0, m1) = (to_real_basis(&m0, h, m), to_real_basis(&m1, h, m));
    // First-order form [[0, I], [−M2⁻¹M0, −M2⁻¹M1]].
    let mut a = Mat::<f64>::zeros(2 * big, 2 * big);
    for i in 0..big {
        a[(i, big + i)] = 1.0;
    }
    for bk in 0..nb {
        for r in 0..m {
            for col in 0..big {
                let (mut x0, mut x1) = (0.0, 0.0);
                for qq in 0..m {
                    let w = minv[(r, qq)];
                    if w != 0.0 {
                        x0 += m0[(bk * m + qq, col)] * w;
                        x1 += m1[(bk * m + qq, col)] * w;
                    }
                }
                a[(big + bk * m + r, col)] = -x0;
                a[(big + bk * m + r, big + col)] = -x1;
            }
        }
    }
    let eig = faer::linalg::solvers::Eigen::new_from_real(a.as_ref()).map_err(|_| FloquetError::Eigen)?;
    let (s, u) = (eig.S().column_vector(), eig.U());
    let mut scored: Vec<(f64, usize)> = (0..2 * big)
        .map(|e| {
            // Harmonic k's energy in the exponential basis: with real-basis
            // blocks a_k (cos) and b_k (sin), q_{±k} = (a_k ∓ i b_k)/2.
            let (mut w, mut wk) = (0.0, 0.0);
            for k in 0..=h {
                let (ep, em) = if k == 0 {
                    ((0..m).map(|d| u[(d, e)].norm_sqr()).sum::<f64>(), 0.0)
                } else {
                    let (ba, bb) = ((2 * k - 1) * m, 2 * k * m);
                    let i = c64::new(0.0, 1.0);
                    let mut ep = 0.0;
                    let mut em = 0.0;
                    for d in 0..m {
                        let (av, bv) = (u[(ba + d, e)], u[(bb + d, e)]);
                        ep += ((av - i * bv) * 0.5).norm_sqr();
                        em += ((av + i * bv) * 0.5).norm_sqr();
                    }
                    (ep, em)
                };
                w += ep + em;
                wk += k as f64 * (ep - em);
            }
            ((wk / w.max(f64::MIN_POSITIVE)).abs(), e)
        })
        .collect();
    scored.sort_by(|x, y| x.0.total_cmp(&y.0));
    let chosen: Vec<usize> = scored.iter().take(2 * m).map(|x| x.1).collect();
    let mut f = verdict(chosen.iter().map(|&e| s[e]).collect(), omega);
    // The growing perturbations in every dof: q_0 = a_0, q_{±k} = (a_k ∓ i b_k)/2
    // of the real-basis eigenvector, mapped through the basis.
    let i = c64::new(0.0, 1.0);
    let to_dofs =
        |x: &[c64]| -> Vec<c64> { (0..n).map(|d| (0..m).map(|b| x[b] * phi[(d, b)]).sum()).collect() };
    for (ci, &e) in chosen.iter().enumerate() {
        if ci == f.trivial || s[e].re <= 0.0 || s[e].im <= 0.0 {
            continue;
        }
        let col = |off: usize| -> Vec<c64> { (0..m).map(|d| u[(off + d, e)]).collect() };
        let mut harmonics = vec![Vec::new(); nb];
        harmonics[h] = to_dofs(&col(0));
        for k in 1..=h {
            let (av, bv) = (col((2 * k - 1) * m), col(2 * k * m));
            let plus: Vec<c64> = av.iter().zip(&bv).map(|(a, b)| (a - i * b) * 0.5).collect();
            let minus: Vec<c64> = av.iter().zip(&bv).map(|(a, b)| (a + i * b) * 0.5).collect();
            harmonics[h + k] = to_dofs(&plus);
            harmonics[h - k] = to_dofs(&minus);
        }
        f.growing.push(FloquetMode {
            exponent: s[e],
            harmonics,
        });
    }
    f.growing.sort_by(|a, b| b.exponent.re.total_cmp(&a.exponent.re));
    Ok(f)
}

/// W⁻¹ X W for a Hill matrix X in the exponential basis (blocks k = −h…h of
/// size m): the same operator on the real basis (1, cos kτ, sin kτ), blocks
/// ordered a₀, a₁, b₁, …, a_h, b_h. With q_{±k} = (a_k ∓ i b_k)/2 (the
/// columns, W) and a_k = q_k + q_{−k}, b_k = i(q_k − q_{−k}) (the rows, W⁻¹).
/// X maps real functions to real ones, so the result is real; what is left of
/// its imaginary part is rounding.
fn to_real_basis(x: &Mat<c64>, h: usize, m: usize) -> Mat<f64> {
    let nb = 2 * h + 1;
    let big = nb * m;
    let i = c64::new(0.0, 1.0);
    // Exponential block of harmonic k (−h ≤ k ≤ h).
    let eb = |k: i64| ((k + h as i64) as usize) * m;
    // Columns: Y = X W.
    let mut y = Mat::<c64>::zeros(big, big);
    for r in 0..big {
        for d in 0..m {
            y[(r, d)] = x[(r, eb(0) + d)];
        }
        for k in 1..=h as i64 {
            let (rb, sb) = ((2 * k as usize - 1) * m, 2 * k as usize * m);
            for d in 0..m {
                let (p, q) = (x[(r, eb(k) + d)], x[(r, eb(-k) + d)]);
                y[(r, rb + d)] = (p + q) * 0.5;
                y[(r, sb + d)] = (q - p) * (i * 0.5);
            }
        }
    }
    // Rows: W⁻¹ Y.
    let mut out = Mat::<f64>::zeros(big, big);
    for c in 0..big {
        for d in 0..m {
            out[(d, c)] = y[(eb(0) + d, c)].re;
        }
        for k in 1..=h as i64 {
            let (rb, sb) = ((2 * k as usize - 1) * m, 2 * k as usize * m);
            for d in 0..m {
                let (p, q) = (y[(eb(k) + d, c)], y[(eb(-k) + d, c)]);
                out[(rb + d, c)] = (p + q).re;
                out[(sb + d, c)] = (i * (p - q)).re;
            }
        }
    }
    out
}

/// The variational equations of `sys` along its own trajectory.
struct Variational<'a> {
    sys: &'a SecondOrderSystem,
    minv: Mat<f64>,
    kt: Mat<f64>,
    ct: Mat<f64>,
    f: Vec<f64>,
    a: Vec<f64>,
    /// −M⁻¹[K + K_t, D + C_t] (n × 2n), rebuilt at every evaluation.
    bmat: Mat<f64>,
    ws: crate::nonlinear::Workspace,
    scratch: crate::time_integration::system::Scratch,
}

impl Rhs for Variational<'_> {
    fn dim(&self) -> usize {
        let n2 = 2 * self.sys.dofs();
        n2 + n2 * n2
    }

    fn eval(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        let n = self.sys.dofs();
        let n2 = 2 * n;
        let (u, v) = (&y[..n], &y[n..n2]);
        dy[..n].copy_from_slice(v);
        self.sys.acceleration(u, v, &mut self.a, &mut self.scratch);
        dy[n..n2].copy_from_slice(&self.a);
        self.sys
            .fnl
            .tangent(u, v, &mut self.f, &mut self.kt, Some(&mut self.ct), &mut self.ws);
        // B = −M⁻¹[K + K_t, D + C_t] (n × 2n); Φ' = [[0, I], B] Φ, column-major Φ.
        let bmat = &mut self.bmat;
        for r in 0..n {
            for c in 0..n {
                let (mut sk, mut sd) = (0.0, 0.0);
                for q in 0..n {
                    let w = self.minv[(r, q)];
                    sk += w * (self.sys.k[(q, c)] + self.kt[(q, c)]);
                    sd += w * (self.sys.d[(q, c)] + self.ct[(q, c)]);
                }
                bmat[(r, c)] = -sk;
                bmat[(r, n + c)] = -sd;
            }
        }
        for col in 0..n2 {
            let phi = &y[n2 + col * n2..n2 + (col + 1) * n2];
            let out = &mut dy[n2 + col * n2..n2 + (col + 1) * n2];
            out[..n].copy_from_slice(&phi[n..]);
            for r in 0..n {
                out[n + r] = (0..n2).map(|c| bmat[(r, c)] * phi[c]).sum();
            }
        }
    }
}

/// Floquet exponents from the monodromy matrix: the state (u₀, v₀) of the
/// cycle and Φ = I integrated over one period T = 2π/ω at tolerance `rtol`.
pub fn monodromy(
    sys: &SecondOrderSystem,
    u0: &[f64],
    v0: &[f64],
    omega: f64,
    rtol: f64,
) -> Result<Floquet, FloquetError> {
    let n = sys.dofs();
    let n2 = 2 * n;
    let minv = inverse(&sys.m)?;
    let mut rhs = Variational {
        sys,
        minv,
        kt: Mat::zeros(n, n),
        ct: Mat::zeros(n, n),
        f: vec![0.0; n],
        a: vec![0.0; n],
        bmat: Mat::zeros(n, 2 * n),
        ws: sys.fnl.workspace(),
        scratch: sys.scratch(),
    };
    let mut y0 = vec![0.0; n2 + n2 * n2];
    y0[..n].copy_from_slice(u0);
    y0[n..n2].copy_from_slice(v0);
    for i in 0..n2 {
        y0[n2 + i * n2 + i] = 1.0;
    }
    let scale = u0.iter().chain(v0).fold(0.0f64, |m, x| m.max(x.abs())).max(1e-12);
    let period = 2.0 * std::f64::consts::PI / omega;
    let opt = Dopri5Options {
        rtol,
        atol: vec![rtol * scale.min(1.0)],
        h_max: period / 50.0,
        h0: 0.0,
    };
    let mut ode = Dopri5::new(0.0, &y0, opt);
    while ode.t() < period {
        ode.step(&mut rhs, period)
            .map_err(|e| FloquetError::Integration(e.to_string()))?;
    }
    let y = ode.y();
    let phi = Mat::from_fn(n2, n2, |r, c| y[n2 + c * n2 + r]);
    let mult = phi.eigenvalues().map_err(|_| FloquetError::Eigen)?;
    let s: Vec<c64> = mult
        .iter()
        .map(|m| c64::new(m.norm().ln() / period, m.arg() / period))
        .collect();
    Ok(verdict(s, omega))
}
