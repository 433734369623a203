//! Stability of a periodic steady state (p = 1): its Floquet exponents, by
//! Hill's method on the harmonic-balance linearization, and by the monodromy
//! matrix of the variational equations as an independent check; and of a
//! quasi-periodic one (p ≥ 2, a torus) by the same Hill's method on the
//! hyper-time harmonics.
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
//! **Tori (p ≥ 2).** The same ansatz with q_k over k ∈ ℤᵖ, |k|₁ ≤ H, and
//! ikω replaced by i k·Ω: the blocks are the harmonic set of eq. (14) with
//! both signs, the tangents' coefficients K̂_j, Ĉ_j are taken at every
//! difference j = k − l from samples on the Nτᵖ hyper-time grid, and the
//! real basis is (1, cos k·τ, sin k·τ) over the half set. Each exponent then
//! appears once per block, shifted by i k·Ω; the most centred eigenvector
//! (|k̄| smallest, k̄ the vector centroid) is kept. A torus has p trivial
//! exponents ≈ 0 (the phase shifts along each τⱼ); it is stable when every
//! other exponent has a negative real part. There is no monodromy matrix to
//! check against (the flow on a torus has no period): the check is the
//! union of the single cycles' exponents on uncoupled oscillators
//! (tests/floquet.rs) and time integration from the torus on the brake.
//!
//! **Monodromy.** The state and the fundamental matrix Φ of
//! ẏ = A(t) y, A = [[0, I], [−M⁻¹(K + K_t), −M⁻¹(D + C_t)]] are integrated over
//! one period with Dormand–Prince; the multipliers are the eigenvalues of
//! Φ(T) and the exponents their logarithms over T.

mod collocation;
mod exponential;
mod lyapunov;

use std::collections::HashMap;

use faer::linalg::solvers::DenseSolveCore;
use faer::{c64, Mat};
use rustfft::num_complex::Complex64;
use serde::{Deserialize, Serialize};

use squeal_core::harmonics::{harmonic_count, harmonic_set, Coefficients};
use squeal_core::SecondOrderSystem;
use squeal_time::dopri5::{Dopri5, Dopri5Options, Rhs};

pub use exponential::{collocation_size, exponential_monodromy, ExponentialOptions};
pub use lyapunov::{lyapunov, LyapunovOptions};

/// Floquet exponents and multipliers of a periodic solution.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Floquet {
    /// The 2n exponents [1/s] (real part, imaginary part; for a cycle in
    /// (−ω/2, ω/2], for a torus that of the most centred eigenvector).
    #[serde(deserialize_with = "squeal_core::serde_nan::vec_pair")]
    pub exponents: Vec<[f64; 2]>,
    /// |multiplier| = e^{Re s·T} of each exponent.
    #[serde(deserialize_with = "squeal_core::serde_nan::vec")]
    pub multiplier_moduli: Vec<f64>,
    /// T \[s\]: the period of the lowest fundamental, which the multipliers and
    /// the growth bar refer to.
    pub period: f64,
    /// Indices of the p trivial exponents (the p nearest 0: the phase shift
    /// along each τⱼ).
    pub trivial: Vec<usize>,
    /// Largest real part among the non-trivial exponents [1/s].
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub max_real: f64,
    /// Largest |s| of the trivial exponents [1/s]: 0 for the exact
    /// solution, so this is the computation's own accuracy estimate (tens of
    /// 1/s on the brake, where contacts open: exponents nearer the stability
    /// bar than this do not decide anything).
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub trivial_error: f64,
    pub stable: bool,
    /// Modes of the reduced basis ([`hill_modal`]); none for every dof.
    pub basis_modes: Option<usize>,
    /// How the exponents were computed.
    #[serde(default)]
    pub method: FloquetMethod,
    /// [`FloquetMethod::Lyapunov`] only: the difference [1/s] between the
    /// largest non-trivial exponent's slopes over the averaging window's two
    /// halves.
    #[serde(default)]
    pub window_spread: Option<f64>,
    /// [`FloquetMethod::Lyapunov`] only: the strongest line \[Hz\] of the first
    /// transverse perturbation (the most growing one, once the transient has
    /// turned it there) in the contact gaps.
    #[serde(default)]
    pub growing_frequency_hz: Option<f64>,
    /// Hill's growing perturbations (Re s > 0, trivial excluded), most
    /// unstable first, one of each complex pair (Im s > 0): where a torus
    /// would start ([`crate::steady_state::torus_start`]). Empty from the
    /// monodromy matrix and for tori (p ≥ 2).
    #[serde(skip)]
    pub growing: Vec<FloquetMode>,
}

/// The method behind a [`Floquet`] verdict.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FloquetMethod {
    /// Hill's method on the harmonic-balance linearization ([`hill`],
    /// [`hill_modal`]).
    #[default]
    Hill,
    /// The monodromy matrix of the variational equations integrated with
    /// the nonlinear trajectory by Dormand–Prince ([`monodromy`]).
    Monodromy,
    /// The monodromy matrix along the harmonic-balance cycle by exponential
    /// collocation ([`exponential_monodromy`]).
    ExponentialMonodromy,
    /// Lyapunov exponents of the variational equations along the solution
    /// by the same collocation ([`lyapunov`]): a torus's verdict.
    Lyapunov,
}

impl FloquetMethod {
    /// The name in reports.
    pub fn label(self) -> &'static str {
        match self {
            FloquetMethod::Hill => "Hill",
            FloquetMethod::Monodromy => "monodromy",
            FloquetMethod::ExponentialMonodromy => "monodromy along the cycle",
            FloquetMethod::Lyapunov => "Lyapunov exponents along the torus",
        }
    }
}

/// A Floquet perturbation q(t) = e^{st} Σ_k q_k e^{ikωt} of a cycle, every
/// dof: `harmonics[k + h]` = q_k for k = −h … h.
#[derive(Clone, Debug)]
pub struct FloquetMode {
    pub exponent: c64,
    pub harmonics: Vec<Vec<c64>>,
}

impl FloquetMode {
    /// k*, the harmonic (−h … h) that holds most of the perturbation.
    pub fn dominant_harmonic(&self) -> i64 {
        let nb = self.harmonics.len();
        let h = (nb - 1) / 2;
        let norm = |v: &[c64]| v.iter().map(|x| x.norm_sqr()).sum::<f64>();
        (0..nb)
            .max_by(|&a, &b| norm(&self.harmonics[a]).total_cmp(&norm(&self.harmonics[b])))
            .unwrap_or(h) as i64
            - h as i64
    }

    /// Im s + k*ω [rad/s] about a cycle of fundamental `omega`: the
    /// perturbation's frequency as the response shows it (of either sign).
    pub fn frequency(&self, omega: f64) -> f64 {
        self.exponent.im + self.dominant_harmonic() as f64 * omega
    }
}

/// A non-trivial exponent counts as unstable when it grows by more than this
/// per period (|ρ| > 1 + 5e-3). Where a contact opens, Hill's exponents are
/// accurate to a few 1e-3 per period only (the Hoffmann cycle: the trivial
/// exponent came out at 2.9e-3 per period instead of 0), so a tighter bar would
/// call marginal cycles unstable on noise.
pub const GROWTH_PER_PERIOD: f64 = 5e-3;

/// The monodromy along the cycle resolves growth to its own accuracy: there an
/// exponent counts as unstable when it grows by more than three times the
/// trivial exponent's distance from 0 per period, and at least by this (on
/// the brake's cycles the trivial exponent is 0.002–0.07 1/s from 0, and a
/// line growing at 5.4 1/s, 4e-3 per period, is what the time integration
/// from the cycle shows).
pub const MONODROMY_GROWTH_FLOOR: f64 = 1e-4;

impl Floquet {
    /// The growth per period of the lowest fundamental above which a
    /// non-trivial exponent counts as unstable: [`GROWTH_PER_PERIOD`] for
    /// Hill's method and the Dopri5 monodromy, the computation's own accuracy
    /// for the monodromy along the cycle (three times its trivial exponent)
    /// and for the Lyapunov exponents along a torus (at least
    /// [`MONODROMY_GROWTH_FLOOR`]).
    pub fn growth_bar(&self) -> f64 {
        match self.method {
            FloquetMethod::ExponentialMonodromy => {
                (3.0 * self.trivial_error * self.period).max(MONODROMY_GROWTH_FLOOR)
            }
            // The larger of the trivial exponents' distance from 0 and the
            // half-windows' difference: on five of the brake's tori it is
            // 0.84–2.8 1/s where the exponent and the growth measured in
            // integrations from the torus differ by 0.07–0.85 1/s.
            FloquetMethod::Lyapunov => {
                let error = self.trivial_error.max(self.window_spread.unwrap_or(0.0));
                (error * self.period).max(MONODROMY_GROWTH_FLOOR)
            }
            FloquetMethod::Hill | FloquetMethod::Monodromy => GROWTH_PER_PERIOD,
        }
    }

    /// Number of non-trivial exponents that grow by more than
    /// [`Self::growth_bar`] (a complex pair counts 2): a cycle is a valid
    /// component of a torus with q other fundamentals when at most 2q grow
    /// (each other fundamental's mode is one unstable pair about the cycle).
    pub fn unstable_count(&self, omega: f64) -> usize {
        let period = 2.0 * std::f64::consts::PI / omega;
        let bar = self.growth_bar();
        self.exponents
            .iter()
            .enumerate()
            .filter(|(i, e)| !self.trivial.contains(i) && e[0] * period > bar)
            .count()
    }

    /// Whether the trivial exponents lie within the growth bar of 0
    /// ([`GROWTH_PER_PERIOD`] per period of the lowest fundamental), i.e.
    /// whether the computation is accurate enough for its verdict to decide
    /// (true on smooth models, false for Hill on the brake and the two-mode
    /// model, where contacts open).
    pub fn accurate_to_the_bar(&self) -> bool {
        self.trivial_error * self.period <= GROWTH_PER_PERIOD
    }

    /// The verdict as reported for a solution with p fundamentals: a cycle's
    /// always (the mode selection acts on it); a torus's by its Lyapunov
    /// exponents where the largest transverse one is farther from 0 than
    /// [`Self::growth_bar`] (its own accuracy), either way, so that neither
    /// verdict is said within the computation's error; by Hill only where
    /// [`Self::accurate_to_the_bar`].
    pub fn reported_stability(&self, p: usize) -> Option<bool> {
        let decided = match self.method {
            _ if p == 1 => true,
            FloquetMethod::Lyapunov => (self.max_real * self.period).abs() > self.growth_bar(),
            _ => self.accurate_to_the_bar(),
        };
        decided.then_some(self.stable)
    }
}

/// Why the stability could not be computed.
#[derive(Debug, thiserror::Error)]
pub enum FloquetError {
    #[error("{0} frequencies given for coefficients of p = {1}")]
    FrequencyCount(usize, usize),
    #[error("a fundamental frequency of {0} rad/s: each must be finite and positive")]
    Frequency(f64),
    #[error("the coefficients do not fit: {0}")]
    Coefficients(String),
    #[error("the eigensolver did not converge")]
    Eigen,
    #[error("the mass matrix is singular")]
    SingularMass,
    #[error("the linear part's eigenbasis is near-defective (condition {0:.1e})")]
    IllConditioned(f64),
    #[error("the variational equations could not be integrated: {0}")]
    Integration(String),
}

/// Size of the eigenproblem of [`hill`] for p fundamentals: 2(2N_c + 1)n
/// (N_c of eq. 14; 2(2h + 1)n for a cycle).
pub fn hill_size(n: usize, p: usize, h: usize) -> usize {
    2 * (2 * harmonic_count(p, h) + 1) * n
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

/// The stability verdict on 2n exponents of a solution with fundamentals
/// `omega`: the p nearest 0 are trivial; a cycle's exponents are folded into
/// the strip −ω/2 < Im ≤ ω/2.
fn verdict(mut s: Vec<c64>, omega: &[f64]) -> Floquet {
    if let [w] = omega {
        for x in s.iter_mut() {
            let shift = (x.im / w).round();
            x.im -= shift * w;
        }
    }
    let mut by_size: Vec<usize> = (0..s.len()).collect();
    by_size.sort_by(|&a, &b| s[a].norm().total_cmp(&s[b].norm()));
    let trivial: Vec<usize> = by_size.into_iter().take(omega.len()).collect();
    let max_real = s
        .iter()
        .enumerate()
        .filter(|(i, _)| !trivial.contains(i))
        .map(|(_, x)| x.re)
        .fold(f64::NEG_INFINITY, f64::max);
    let trivial_error = trivial.iter().map(|&i| s[i].norm()).fold(0.0, f64::max);
    let w_min = omega.iter().copied().fold(f64::INFINITY, f64::min);
    let period = 2.0 * std::f64::consts::PI / w_min;
    let stable = max_real * period <= GROWTH_PER_PERIOD;
    Floquet {
        exponents: s.iter().map(|x| [x.re, x.im]).collect(),
        multiplier_moduli: s.iter().map(|x| (x.re * period).exp()).collect(),
        period,
        trivial,
        max_real,
        trivial_error,
        stable,
        basis_modes: None,
        method: FloquetMethod::Hill,
        window_spread: None,
        growing_frequency_hz: None,
        growing: Vec::new(),
    }
}

/// The hyper-time phases τ of the nτᵖ grid points (τⱼ = 2π mⱼ/nτ), the
/// first phase fastest.
fn grid_phases(p: usize, n_tau: usize) -> impl Iterator<Item = Vec<f64>> {
    (0..n_tau.pow(p as u32)).map(move |idx| {
        let mut rest = idx;
        (0..p)
            .map(|_| {
                let m = rest % n_tau;
                rest /= n_tau;
                2.0 * std::f64::consts::PI * m as f64 / n_tau as f64
            })
            .collect()
    })
}

/// Points per phase of the grid a solution's mean tangent is taken over:
/// 256 samples of a cycle, 32² of a 2-torus, 8ᵖ above.
fn mean_grid(p: usize) -> usize {
    match p {
        1 => 256,
        2 => 32,
        _ => 8,
    }
}

/// The phases of [`grid_phases`] and (u, v) there, for coefficients with
/// fundamentals `omega`, one point at a time (a p = 3 grid of every dof
/// would not fit in memory at once).
fn sample_torus<'a>(
    c: &'a Coefficients,
    omega: &'a [f64],
    n_tau: usize,
    dofs: &'a [usize],
) -> impl Iterator<Item = (Vec<f64>, Vec<f64>, Vec<f64>)> + 'a {
    grid_phases(omega.len(), n_tau).map(move |tau| {
        let (u, v) = c.state_on(dofs, &tau, omega);
        (tau, u, v)
    })
}

/// The Fourier coefficients (1/N) Σ_τ x(τ) e^{−i j·τ} at each difference `j`
/// of `samples` on the `grid`ᵖ hyper-time grid in [`sample_torus`] order (the
/// first phase fastest), by one p-dimensional FFT: the same sums as the
/// direct ones, in O(N log N) instead of O(N) per difference.
fn grid_coefficients(samples: &mut [Complex64], grid: usize, diffs: &[Vec<i64>]) -> Vec<c64> {
    let mut planner = rustfft::FftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(grid);
    let mut work = vec![Complex64::new(0.0, 0.0); samples.len()];
    let mut scratch = vec![Complex64::new(0.0, 0.0); fft.get_inplace_scratch_len()];
    crate::aft::fft_nd(samples, &mut work, &mut scratch, fft.as_ref(), grid);
    let total = samples.len() as f64;
    diffs
        .iter()
        .map(|j| {
            let (mut index, mut stride) = (0usize, 1usize);
            for &jd in j {
                index += (jd.rem_euclid(grid as i64) as usize) * stride;
                stride *= grid;
            }
            let x = samples[index] / total;
            c64::new(x.re, x.im)
        })
        .collect()
}

/// Floquet exponents of the steady state with coefficients `c` (every dof)
/// and fundamentals `omega` [rad/s] (one for a cycle, p for a torus) by
/// Hill's method on the harmonics |k|₁ ≤ `h`. The tangents are sampled on a
/// fine grid ([`tangent_grid`]): where a contact opens they jump, and a coarse
/// sampling aliases (on the Hoffmann cycle 128 samples moved the trivial
/// exponent to −1 ± 1.07i, 1024 to 0.16).
pub fn hill(
    sys: &SecondOrderSystem,
    c: &Coefficients,
    omega: &[f64],
    h: usize,
) -> Result<Floquet, FloquetError> {
    hill_in_basis(sys, c, omega, h, None)
}

/// [`hill`] on the perturbations q = Φη in the span of the `m` lowest
/// undamped modes of (K + K̄_t, M), K̄_t the solution's mean tangent
/// (symmetrized): a [`hill_size`]`(m, p, h)`² eigenproblem instead of
/// [`hill_size`]`(n, p, h)`², for models too large for the full one (the
/// 158-dof brake). Exponents of modes far above the basis are missing; those
/// of the squeal modes converge as m grows (see docs/method.md).
pub fn hill_modal(
    sys: &SecondOrderSystem,
    c: &Coefficients,
    omega: &[f64],
    h: usize,
    m: usize,
) -> Result<Floquet, FloquetError> {
    let n = sys.dofs();
    let m = m.min(n);
    check_frequencies(c, omega)?;
    // Mean tangent over the cycle or torus.
    let n_mean = mean_grid(omega.len());
    let count = n_mean.pow(omega.len() as u32) as f64;
    // The tangents on the nonlinear dofs only (they vanish elsewhere).
    let sub = sys.nonlinear_subset();
    let (dofs, q) = (sub.dofs(), sub.len());
    let mut kbar_nl = Mat::<f64>::zeros(q, q);
    let (mut f, mut kt) = (vec![0.0; q], Mat::<f64>::zeros(q, q));
    let mut ws = sys.fnl.workspace();
    for (_, u, v) in sample_torus(c, omega, n_mean, dofs) {
        sys.fnl
            .tangent_subset(sub, &u, &v, &mut f, &mut kt, None, &mut ws);
        kbar_nl += &kt;
    }
    let mut kbar = Mat::<f64>::zeros(n, n);
    for a in 0..q {
        for b in 0..q {
            kbar[(dofs[a], dofs[b])] = kbar_nl[(a, b)];
        }
    }
    let ks = Mat::from_fn(n, n, |a, b| {
        sys.k[(a, b)] + 0.5 * (kbar[(a, b)] + kbar[(b, a)]) / count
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
    let (_, v) = squeal_core::dense_eigen::symmetric_eigen(a.as_ref()).ok_or(FloquetError::Eigen)?;
    let phi_all = linv.transpose() * v;
    let basis = Mat::from_fn(n, m, |r, q| phi_all[(r, q)]);
    let mut f = hill_in_basis(sys, c, omega, h, Some(&basis))?;
    f.basis_modes = Some(m);
    Ok(f)
}

fn check_frequencies(c: &Coefficients, omega: &[f64]) -> Result<(), FloquetError> {
    let p = c.k.first().map_or(omega.len(), Vec::len);
    if p != omega.len() || p == 0 {
        return Err(FloquetError::FrequencyCount(omega.len(), p));
    }
    if let Some(w) = omega.iter().find(|w| !(w.is_finite() && **w > 0.0)) {
        return Err(FloquetError::Frequency(*w));
    }
    c.validate(p)
        .map_err(|e| FloquetError::Coefficients(e.to_string()))
}

/// Points per τⱼ of the grid the tangents are sampled on: ≥ 1024 for a
/// cycle; for a torus the finest power of two within 2¹⁴ samples (128² for
/// p = 2, 16³ for p = 3), raised to 4(h + 1) for high orders (the samples
/// are generated one at a time, so a large grid costs time, not memory).
pub fn tangent_grid(p: usize, h: usize) -> usize {
    if p == 1 {
        return (8 * h + 8).next_power_of_two().max(1024);
    }
    let mut n = 2usize;
    while (2 * n).pow(p as u32) <= 1 << 14 {
        n *= 2;
    }
    n.max((4 * h + 4).next_power_of_two())
}

fn hill_in_basis(
    sys: &SecondOrderSystem,
    c: &Coefficients,
    omega: &[f64],
    h: usize,
    basis: Option<&Mat<f64>>,
) -> Result<Floquet, FloquetError> {
    squeal_core::profile::timed(squeal_core::profile::Stage::Floquet, || {
        hill_in_basis_untimed(sys, c, omega, h, basis)
    })
}

/// The Hill blocks: the half set of eq. (14) (k = 0 first) with both signs.
/// Block 0 is k = 0; blocks 2r − 1 and 2r are +k_r and −k_r, which in the
/// real basis are the cos and sin blocks of k_r.
fn hill_blocks(half: &[Vec<i32>]) -> Vec<Vec<i64>> {
    let p = half.first().map_or(0, Vec::len);
    (0..2 * half.len() - 1)
        .map(|b| {
            if b == 0 {
                return vec![0; p];
            }
            let sign = if b % 2 == 1 { 1 } else { -1 };
            half[b.div_ceil(2)].iter().map(|&x| sign * x as i64).collect()
        })
        .collect()
}

fn hill_in_basis_untimed(
    sys: &SecondOrderSystem,
    c: &Coefficients,
    omega: &[f64],
    h: usize,
    basis: Option<&Mat<f64>>,
) -> Result<Floquet, FloquetError> {
    check_frequencies(c, omega)?;
    let p = omega.len();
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
    let half = harmonic_set(p, h);
    let nr = half.len();
    let blocks = hill_blocks(&half);
    let nb = blocks.len();
    // k·Ω of each block.
    let rate: Vec<f64> = blocks
        .iter()
        .map(|k| k.iter().zip(omega).map(|(&kj, w)| kj as f64 * w).sum())
        .collect();
    // The differences j = k − l of the blocks, each once, and which one
    // each (k, l) is.
    let mut diffs: Vec<Vec<i64>> = Vec::new();
    let mut lookup: HashMap<Vec<i64>, usize> = HashMap::new();
    let mut diff_of = vec![0usize; nb * nb];
    for bk in 0..nb {
        for bl in 0..nb {
            let d: Vec<i64> = blocks[bk].iter().zip(&blocks[bl]).map(|(a, b)| a - b).collect();
            let id = match lookup.get(&d) {
                Some(&i) => i,
                None => {
                    lookup.insert(d.clone(), diffs.len());
                    diffs.push(d);
                    diffs.len() - 1
                }
            };
            diff_of[bk * nb + bl] = id;
        }
    }
    let grid = tangent_grid(p, h);
    // Fourier coefficients of the tangents on the nonlinear dofs at the
    // differences j, from the tangents on those dofs only.
    let sub = sys.nonlinear_subset();
    let dofs = sub.dofs().to_vec();
    let q = dofs.len();
    // The tangents are non-zero only between dofs of one element: transform
    // those pairs (as positions in `dofs`), not all q² (q = every dof of a
    // model whose dofs all carry contacts).
    let position = |d: usize| dofs.iter().position(|&x| x == d);
    let pairs: Vec<(usize, usize)> = sys
        .fnl
        .element_dof_pairs()
        .into_iter()
        .filter_map(|(r, c)| Some((position(r)?, position(c)?)))
        .collect();
    let with_velocity = sys.fnl.uses_velocity();
    let samples = grid.pow(p as u32);
    let zero = Complex64::new(0.0, 0.0);
    let mut k_samples = vec![vec![zero; samples]; pairs.len()];
    let mut c_samples = vec![vec![zero; if with_velocity { samples } else { 0 }]; pairs.len()];
    let (mut f, mut kt, mut ct) = (vec![0.0; q], Mat::<f64>::zeros(q, q), Mat::<f64>::zeros(q, q));
    let mut ws = sys.fnl.workspace();
    for (idx, (_, u, v)) in sample_torus(c, omega, grid, &dofs).enumerate() {
        sys.fnl
            .tangent_subset(sub, &u, &v, &mut f, &mut kt, Some(&mut ct), &mut ws);
        for (pi, &(a, b)) in pairs.iter().enumerate() {
            k_samples[pi][idx] = Complex64::new(kt[(a, b)], 0.0);
            if with_velocity {
                c_samples[pi][idx] = Complex64::new(ct[(a, b)], 0.0);
            }
        }
    }
    let mut kh = vec![Mat::<c64>::zeros(q, q); diffs.len()];
    let mut ch = vec![Mat::<c64>::zeros(q, q); diffs.len()];
    for (pi, &(a, b)) in pairs.iter().enumerate() {
        for (ji, x) in grid_coefficients(&mut k_samples[pi], grid, &diffs)
            .into_iter()
            .enumerate()
        {
            kh[ji][(a, b)] = x;
        }
        if with_velocity {
            for (ji, x) in grid_coefficients(&mut c_samples[pi], grid, &diffs)
                .into_iter()
                .enumerate()
            {
                ch[ji][(a, b)] = x;
            }
        }
    }
    // Reduced matrices: ΦᵀXΦ (Φ restricted to the nonlinear dofs for K̂, Ĉ).
    let reduce = |x: &Mat<f64>| phi.transpose() * x * phi;
    let (mr, dr, kr) = (reduce(&sys.m), reduce(&sys.d), reduce(&sys.k));
    let phi_nl = Mat::from_fn(q, m, |a, b| c64::new(phi[(dofs[a], b)], 0.0));
    let khr: Vec<Mat<c64>> = kh.iter().map(|x| phi_nl.transpose() * x * &phi_nl).collect();
    let chr: Vec<Mat<c64>> = ch.iter().map(|x| phi_nl.transpose() * x * &phi_nl).collect();
    let big = nb * m;
    let minv = inverse(&mr)?;
    // M0 and M1 of the quadratic s²M2 + sM1 + M0, M2 = blockdiag(M).
    let mut m0 = Mat::<c64>::zeros(big, big);
    let mut m1 = Mat::<c64>::zeros(big, big);
    for bk in 0..nb {
        let w = rate[bk];
        let iw = c64::new(0.0, w);
        for a in 0..m {
            for b in 0..m {
                let (mm, dd, kk) = (mr[(a, b)], dr[(a, b)], kr[(a, b)]);
                m0[(bk * m + a, bk * m + b)] += c64::new(kk - w * w * mm, w * dd);
                m1[(bk * m + a, bk * m + b)] += iw * (2.0 * mm) + dd;
            }
        }
        for bl in 0..nb {
            let ji = diff_of[bk * nb + bl];
            let il = c64::new(0.0, rate[bl]);
            for a in 0..m {
                for b in 0..m {
                    let (kc, cc) = (khr[ji][(a, b)], chr[ji][(a, b)]);
                    m0[(bk * m + a, bl * m + b)] += kc + cc * il;
                    m1[(bk * m + a, bl * m + b)] += cc;
                }
            }
        }
    }
    // The same pencil in the real basis (1, cos k·τ, sin k·τ), where it is
    // real: a real eigenproblem costs about a quarter of the complex one.
    let (m0, m1) = (to_real_basis(&m0, nr, m), to_real_basis(&m1, nr, m));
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
    let i = c64::new(0.0, 1.0);
    let mut scored: Vec<(f64, usize)> = (0..2 * big)
        .map(|e| {
            // Harmonic k's energy in the exponential basis: with real-basis
            // blocks a_k (cos) and b_k (sin), q_{±k} = (a_k ∓ i b_k)/2; the
            // centroid k̄ = Σ k (‖q_k‖² − ‖q_{−k}‖²) / Σ ‖q‖².
            let mut w: f64 = (0..m).map(|d| u[(d, e)].norm_sqr()).sum();
            let mut wk = vec![0.0; p];
            for (r, k) in half.iter().enumerate().skip(1) {
                let (ba, bb) = ((2 * r - 1) * m, 2 * r * m);
                let (mut ep, mut em) = (0.0, 0.0);
                for d in 0..m {
                    let (av, bv) = (u[(ba + d, e)], u[(bb + d, e)]);
                    ep += ((av - i * bv) * 0.5).norm_sqr();
                    em += ((av + i * bv) * 0.5).norm_sqr();
                }
                w += ep + em;
                for (x, &kj) in wk.iter_mut().zip(k) {
                    *x += kj as f64 * (ep - em);
                }
            }
            let centroid = wk.iter().map(|x| x * x).sum::<f64>().sqrt();
            (centroid / w.max(f64::MIN_POSITIVE), e)
        })
        .collect();
    scored.sort_by(|x, y| x.0.total_cmp(&y.0));
    // Of each family keep one: walking by centroid, on a torus an exponent
    // is skipped when it is a copy of one kept (two copies of one family can
    // be about equally centred there, and a plain "2m most centred" then
    // kept both and lost another family: the two-mode torus on its modal
    // basis). A cycle keeps the 2m most centred, as validated against the
    // monodromy matrix (the copy test there changed the brake's verdicts:
    // at μ = 0.25 its 1271.9 Hz cycle lost its growing 906 Hz perturbation).
    let exp_vector = |e: usize| -> Vec<Vec<c64>> {
        let mut q = vec![vec![c64::new(0.0, 0.0); m]; nb];
        for d in 0..m {
            q[0][d] = u[(d, e)];
        }
        for r in 1..nr {
            let (ba, bb) = ((2 * r - 1) * m, 2 * r * m);
            for d in 0..m {
                let (av, bv) = (u[(ba + d, e)], u[(bb + d, e)]);
                q[2 * r - 1][d] = (av - i * bv) * 0.5;
                q[2 * r][d] = (av + i * bv) * 0.5;
            }
        }
        q
    };
    let block_of: HashMap<&Vec<i64>, usize> = blocks.iter().enumerate().map(|(b, k)| (k, b)).collect();
    let w_min = omega.iter().copied().fold(f64::INFINITY, f64::min);
    let same_family = |a: (c64, &[Vec<c64>]), b: (c64, &[Vec<c64>])| -> bool {
        let (sa, qa) = a;
        let (sb, qb) = b;
        if (sa.re - sb.re).abs() > 0.05 * sa.re.abs().max(sb.re.abs()) + 1e-6 * w_min {
            return false;
        }
        let norm = |q: &[Vec<c64>]| q.iter().flatten().map(|x| x.norm_sqr()).sum::<f64>().sqrt();
        let scale = norm(qa) * norm(qb);
        // A copy with s_b = s_a + i k0·Ω has q_b(k) = q_a(k + k0).
        diffs.iter().any(|k0| {
            let shift: f64 = k0.iter().zip(omega).map(|(&kj, w)| kj as f64 * w).sum();
            if ((sb.im - sa.im) - shift).abs() > 1e-3 * w_min {
                return false;
            }
            let mut dot = c64::new(0.0, 0.0);
            for (bk, k) in blocks.iter().enumerate() {
                let kk: Vec<i64> = k.iter().zip(k0).map(|(a, b)| a + b).collect();
                if let Some(&ba) = block_of.get(&kk) {
                    for d in 0..m {
                        dot += qa[ba][d].conj() * qb[bk][d];
                    }
                }
            }
            dot.norm() > 0.5 * scale
        })
    };
    let mut chosen: Vec<usize> = Vec::with_capacity(2 * m);
    let mut kept: Vec<Vec<Vec<c64>>> = Vec::with_capacity(2 * m);
    for &(_, e) in &scored {
        if chosen.len() == 2 * m {
            break;
        }
        if p == 1 {
            chosen.push(e);
            continue;
        }
        let qe = exp_vector(e);
        if !chosen
            .iter()
            .zip(&kept)
            .any(|(&a, qa)| same_family((s[a], qa), (s[e], &qe)))
        {
            chosen.push(e);
            kept.push(qe);
        }
    }
    let mut f = verdict(chosen.iter().map(|&e| s[e]).collect(), omega);
    if p != 1 {
        return Ok(f);
    }
    // A cycle's growing perturbations in every dof: q_0 = a_0,
    // q_{±k} = (a_k ∓ i b_k)/2 of the real-basis eigenvector, mapped through
    // the basis (for p = 1, half[k] = (k)).
    let to_dofs =
        |x: &[c64]| -> Vec<c64> { (0..n).map(|d| (0..m).map(|b| x[b] * phi[(d, b)]).sum()).collect() };
    for (ci, &e) in chosen.iter().enumerate() {
        if f.trivial.contains(&ci) || s[e].re <= 0.0 || s[e].im <= 0.0 {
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

/// W⁻¹ X W for a Hill matrix X in the exponential basis (blocks of size m
/// ordered as [`hill_blocks`]: k = 0, then +k_r, −k_r for r = 1 … nr − 1):
/// the same operator on the real basis (1, cos k·τ, sin k·τ), blocks ordered
/// a₀, a₁, b₁, … (at the positions of +k_r and −k_r). With
/// q_{±k} = (a_k ∓ i b_k)/2 (the columns, W) and a_k = q_k + q_{−k},
/// b_k = i(q_k − q_{−k}) (the rows, W⁻¹). X maps real functions to real
/// ones, so the result is real; what is left of its imaginary part is
/// rounding.
fn to_real_basis(x: &Mat<c64>, nr: usize, m: usize) -> Mat<f64> {
    let big = (2 * nr - 1) * m;
    let i = c64::new(0.0, 1.0);
    // Columns: Y = X W.
    let mut y = Mat::<c64>::zeros(big, big);
    for r in 0..big {
        for d in 0..m {
            y[(r, d)] = x[(r, d)];
        }
        for k in 1..nr {
            let (pb, mb) = ((2 * k - 1) * m, 2 * k * m);
            for d in 0..m {
                let (p, q) = (x[(r, pb + d)], x[(r, mb + d)]);
                y[(r, pb + d)] = (p + q) * 0.5;
                y[(r, mb + d)] = (q - p) * (i * 0.5);
            }
        }
    }
    // Rows: W⁻¹ Y.
    let mut out = Mat::<f64>::zeros(big, big);
    for c in 0..big {
        for d in 0..m {
            out[(d, c)] = y[(d, c)].re;
        }
        for k in 1..nr {
            let (pb, mb) = ((2 * k - 1) * m, 2 * k * m);
            for d in 0..m {
                let (p, q) = (y[(pb + d, c)], y[(mb + d, c)]);
                out[(pb + d, c)] = (p + q).re;
                out[(mb + d, c)] = (i * (p - q)).re;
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
    ws: squeal_core::nonlinear::Workspace,
    scratch: squeal_core::system::Scratch,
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
    Ok(Floquet {
        method: FloquetMethod::Monodromy,
        ..verdict(s, &[omega])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The FFT coefficients of grid samples equal the direct sums
    /// (1/N) Σ x(τ) e^{−i j·τ} over the grid of `sample_torus`, for a cycle
    /// and a torus, at positive, negative and zero differences.
    #[test]
    fn grid_coefficients_are_the_direct_sums() {
        for (p, grid) in [(1usize, 64usize), (2, 16)] {
            let n = grid.pow(p as u32);
            let x: Vec<f64> = (0..n).map(|i| ((i * 7919) % 113) as f64 / 113.0 - 0.4).collect();
            let diffs: Vec<Vec<i64>> = match p {
                1 => vec![vec![0], vec![1], vec![-3], vec![7]],
                _ => vec![vec![0, 0], vec![1, -2], vec![-3, 4], vec![5, 0], vec![0, -6]],
            };
            let mut samples: Vec<Complex64> = x.iter().map(|&v| Complex64::new(v, 0.0)).collect();
            let fast = grid_coefficients(&mut samples, grid, &diffs);
            for (j, got) in diffs.iter().zip(&fast) {
                let mut direct = c64::new(0.0, 0.0);
                for (idx, &v) in x.iter().enumerate() {
                    let (mut rest, mut phase) = (idx, 0.0);
                    for &jd in j {
                        let m = rest % grid;
                        rest /= grid;
                        phase += jd as f64 * 2.0 * std::f64::consts::PI * m as f64 / grid as f64;
                    }
                    direct += c64::new(phase.cos(), -phase.sin()) * (v / n as f64);
                }
                assert!(
                    (direct - got).norm() < 1e-14,
                    "p = {p}, j = {j:?}: {got} vs {direct}"
                );
            }
        }
    }
}
