//! A cycle's Floquet exponents from its monodromy matrix, integrated along
//! the harmonic-balance cycle itself by exponential Gauss collocation: the
//! verdict on every dof, without Hill's truncation of the tangent's
//! harmonics and without a modal basis, at the cost of a few products with
//! the contacts' low-rank coupling per step.
//!
//! **The equation.** About the cycle u*(t) (synthesized from its
//! coefficients, so there is no transient and no drift off the cycle), a
//! perturbation y = (q, q̇) obeys
//!
//!   ẏ = A₀ y − B (G(t) − Ḡ) C y,
//!   A₀ = [[0, I], [−M⁻¹(K + b Ḡ cᵤ), −M⁻¹(D + b Ḡ c_v)]],  B = [0; M⁻¹ b],  C = [cᵤ c_v],
//!
//! with the nonlinear tangents in the factored form ∂F_nl = b G(t) [cᵤ c_v]:
//! for scalar-gap elements (the contacts) b holds each element's force
//! directions, cᵤ its gap direction and G = diag f′(δ(t)), one column per
//! element; otherwise b and c select the nonlinear dofs and G = [K_t C_t]
//! there. Ḡ, G's mean over the cycle, goes into the constant part.
//!
//! **The step.** In A₀'s eigenbasis (A₀ = VΛV⁻¹, η = V⁻¹y, B̃ = V⁻¹B,
//! C̃ = CV) the linear part is exact. The input w = (G − Ḡ)C̃η is collocated
//! at the s = 3 Gauss points c_j of each step and interpolated by its
//! Lagrange polynomial ℓᵢ between them (variation of constants):
//!
//!   η(t₀ + θh) = e^{Λθh} η₀ − h Σᵢ αᵢ(Λh, θ) B̃ wᵢ,
//!   αᵢ(z, θ) = ∫₀^θ e^{z(θ−σ)} ℓᵢ(σ) dσ = Σₖ pᵢₖ θ^{k+1} k! φ_{k+1}(zθ),
//!
//! with ℓᵢ(σ) = Σₖ pᵢₖ σᵏ and φⱼ the exponential integrator's functions.
//! The collocation conditions wⱼ = (G(t₀ + cⱼh) − Ḡ) C̃ η(t₀ + cⱼh) are a
//! linear system of s·r unknowns per column (r inputs: 9 on the brake),
//! whatever the stiffness of A₀. Step boundaries are a uniform grid plus
//! every time a gap crosses 0, where the contact law's slope jumps, so G is
//! smooth within each step and the step keeps its order.
//!
//! **The verdict.** Ψ = η(T) from η(0) = I is the monodromy matrix in the
//! eigenbasis; its eigenvalues (those of Φ(T) = VΨV⁻¹) are the multipliers,
//! and the exponents their logarithms over T, folded into the strip
//! −ω/2 < Im ≤ ω/2. A growing perturbation's harmonics come from one more
//! period of its eigenvector, e^{−st} q(t) sampled on the uniform grid.

use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::{c64, Mat};

use squeal_core::harmonics::Coefficients;
use squeal_core::nonlinear::GapLaw;
use squeal_core::SecondOrderSystem;

use super::{check_frequencies, inverse, verdict, Floquet, FloquetError, FloquetMethod, FloquetMode};

/// Gauss–Legendre nodes on [0, 1] (s = 3: order 6 on smooth steps).
const NODES: [f64; 3] = [
    0.5 - 0.387_298_334_620_741_7, // √15/10
    0.5,
    0.5 + 0.387_298_334_620_741_7,
];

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

/// How the tangents' time dependence enters: G(t) from the cycle.
enum Gain {
    /// One input per scalar-gap element: G = diag f′(δₑ(t)).
    Gaps(Vec<GapLaw>),
    /// The nonlinear dofs: G = [K_t C_t] there (q × 2q with velocity, else q × q).
    Subset { velocity: bool },
}

/// The factored tangent b G(t) [cᵤ c_v] and its mean Ḡ.
struct Coupling {
    gain: Gain,
    /// Force directions, n × r_in.
    b: Mat<f64>,
    /// Outputs on the displacements and velocities, r_out × n each.
    cu: Mat<f64>,
    cv: Mat<f64>,
    /// The dofs the gain reads (every dof of the nonlinear elements).
    dofs: Vec<usize>,
    mean: Mat<f64>,
}

impl Coupling {
    fn new(sys: &SecondOrderSystem) -> Self {
        let n = sys.dofs();
        let elements = sys.fnl.elements();
        let laws: Option<Vec<GapLaw>> = if sys.fnl.uses_velocity() {
            None
        } else {
            elements.iter().map(|e| GapLaw::of(e.as_ref())).collect()
        };
        let dofs = sys.nonlinear_dofs().to_vec();
        let (gain, b, cu, cv) = match laws {
            Some(laws) => {
                let r = laws.len();
                let (mut b, mut cu) = (Mat::<f64>::zeros(n, r), Mat::<f64>::zeros(r, n));
                for (e, law) in laws.iter().enumerate() {
                    for ((&d, &be), &ae) in law.dofs.iter().zip(&law.b).zip(&law.a) {
                        b[(d, e)] += be;
                        cu[(e, d)] += ae;
                    }
                }
                (Gain::Gaps(laws), b, cu, Mat::zeros(r, n))
            }
            None => {
                let (q, velocity) = (dofs.len(), sys.fnl.uses_velocity());
                let b = Mat::from_fn(n, q, |d, a| if dofs[a] == d { 1.0 } else { 0.0 });
                let r_out = if velocity { 2 * q } else { q };
                let cu = Mat::from_fn(r_out, n, |a, d| if a < q && dofs[a] == d { 1.0 } else { 0.0 });
                let cv = Mat::from_fn(
                    r_out,
                    n,
                    |a, d| if a >= q && dofs[a - q] == d { 1.0 } else { 0.0 },
                );
                (Gain::Subset { velocity }, b, cu, cv)
            }
        };
        let (r_in, r_out) = (b.ncols(), cu.nrows());
        Coupling {
            gain,
            b,
            cu,
            cv,
            dofs,
            mean: Mat::zeros(r_in, r_out),
        }
    }

    /// Every element's gap δ from the displacements `u` on [`Self::dofs`]
    /// (through a vector of every dof, which [`GapLaw::delta`] reads).
    fn gaps(laws: &[GapLaw], dofs: &[usize], u: &[f64], every: &mut [f64]) -> Vec<f64> {
        for (&d, &x) in dofs.iter().zip(u) {
            every[d] = x;
        }
        laws.iter().map(|law| law.delta(every)).collect()
    }

    /// G at phase ωt = `tau` of the cycle `c` (r_in × r_out).
    fn at(&self, sys: &SecondOrderSystem, c: &Coefficients, omega: f64, tau: f64) -> Mat<f64> {
        let (u, v) = c.state_on(&self.dofs, &[tau], &[omega]);
        match &self.gain {
            Gain::Gaps(laws) => {
                let deltas = Self::gaps(laws, &self.dofs, &u, &mut vec![0.0; sys.dofs()]);
                let mut g = Mat::<f64>::zeros(laws.len(), laws.len());
                for (e, ((law, el), delta)) in laws.iter().zip(sys.fnl.elements()).zip(deltas).enumerate() {
                    g[(e, e)] = law.eval(el.as_ref(), delta).1;
                }
                g
            }
            Gain::Subset { velocity } => {
                let q = self.dofs.len();
                let (mut f, mut kt, mut ct) =
                    (vec![0.0; q], Mat::<f64>::zeros(q, q), Mat::<f64>::zeros(q, q));
                let mut ws = sys.fnl.workspace();
                sys.fnl.tangent_subset(
                    sys.nonlinear_subset(),
                    &u,
                    &v,
                    &mut f,
                    &mut kt,
                    velocity.then_some(&mut ct),
                    &mut ws,
                );
                let cols = if *velocity { 2 * q } else { q };
                Mat::from_fn(q, cols, |a, b| if b < q { kt[(a, b)] } else { ct[(a, b - q)] })
            }
        }
    }

    /// The phases in (0, 2π) where a gap crosses 0 (the contact law's kink),
    /// found on a grid of `samples` (every gap from one sample of the cycle)
    /// and refined by bisection.
    fn kinks(&self, c: &Coefficients, omega: f64, samples: usize) -> Vec<f64> {
        let Gain::Gaps(laws) = &self.gain else {
            return Vec::new();
        };
        let two_pi = 2.0 * std::f64::consts::PI;
        let n = self.b.nrows();
        let mut every = vec![0.0; n];
        let mut deltas = |tau: f64| -> Vec<f64> {
            let (u, _) = c.state_on(&self.dofs, &[tau], &[omega]);
            Self::gaps(laws, &self.dofs, &u, &mut every)
        };
        let mut out = Vec::new();
        let mut prev = deltas(0.0);
        for i in 1..=samples {
            let tau = two_pi * i as f64 / samples as f64;
            let next = deltas(tau);
            for e in 0..laws.len() {
                if (prev[e] > 0.0) == (next[e] > 0.0) {
                    continue;
                }
                let (mut lo, mut hi) = (two_pi * (i - 1) as f64 / samples as f64, tau);
                let lo_positive = prev[e] > 0.0;
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if (deltas(mid)[e] > 0.0) == lo_positive {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                out.push(0.5 * (lo + hi));
            }
            prev = next;
        }
        out
    }
}

/// φ₀ … φ₃ at z: φ₀ = e^z, φⱼ₊₁ = (φⱼ − 1/j!)/z, by their Taylor series
/// where |z| < 1 (the recurrence cancels there).
fn phi_functions(z: c64) -> [c64; 4] {
    if z.norm() < 1.0 {
        let mut out = [c64::new(0.0, 0.0); 4];
        for (j, o) in out.iter_mut().enumerate() {
            // Σ_m z^m/(m + j)!, 24 terms: below 1e-24 for |z| < 1.
            let mut term = c64::new(1.0 / factorial(j), 0.0);
            let mut sum = term;
            for m in 1..24 {
                term = term * z / (m + j) as f64;
                sum += term;
            }
            *o = sum;
        }
        return out;
    }
    let e0 = z.exp();
    let e1 = (e0 - 1.0) / z;
    let e2 = (e1 - 1.0) / z;
    let e3 = (e2 - 0.5) / z;
    [e0, e1, e2, e3]
}

fn factorial(j: usize) -> f64 {
    (1..=j).map(|x| x as f64).product()
}

/// Monomial coefficients pᵢₖ of the Lagrange polynomials ℓᵢ(σ) = Σₖ pᵢₖ σᵏ
/// on [`NODES`].
fn lagrange() -> [[f64; 3]; 3] {
    let mut p = [[0.0; 3]; 3];
    for (i, row) in p.iter_mut().enumerate() {
        let others: Vec<f64> = (0..3).filter(|&j| j != i).map(|j| NODES[j]).collect();
        let den: f64 = others.iter().map(|cj| NODES[i] - cj).product();
        // (σ − a)(σ − b) = σ² − (a + b)σ + ab.
        row[0] = others[0] * others[1] / den;
        row[1] = -(others[0] + others[1]) / den;
        row[2] = 1.0 / den;
    }
    p
}

/// A block of perturbations in A₀'s eigenbasis: the coordinates η (H × columns)
/// on one eigenvalue of each conjugate pair and on the real ones, as real
/// and imaginary parts. The perturbations are real, so the coordinates on
/// the other member of a pair are the conjugates and need not be carried.
#[derive(Clone)]
struct Modal {
    re: Mat<f64>,
    im: Mat<f64>,
}

/// The propagator of ẏ = A₀y − B(G − Ḡ)Cy in A₀'s eigenbasis.
struct Propagator<'a> {
    sys: &'a SecondOrderSystem,
    c: &'a Coefficients,
    omega: f64,
    coupling: Coupling,
    /// One eigenvalue of each conjugate pair (Im > 0), and the real ones.
    lambda: Vec<c64>,
    /// Their eigenvectors, weighted 2 for a pair and 1 for a real one, so
    /// that y = Re(V η) (2n × H, real and imaginary parts).
    v_re: Mat<f64>,
    v_im: Mat<f64>,
    /// The matching rows of V⁻¹ (H × 2n): the coordinates of the identity.
    v_inv: Modal,
    /// B̃ = V⁻¹[0; M⁻¹b] (H × r_in).
    bt: Mat<c64>,
    /// C̃ = [cᵤ c_v] V, weighted as V (r_out × H).
    ct: Mat<c64>,
    /// C̃[a, k] B̃[k, b] at [a·r_in + b][k]: Re Σₖ of it times αᵢ(λₖh, θ) is a
    /// block of the collocation matrix.
    cb: Vec<Vec<c64>>,
    p: [[f64; 3]; 3],
}

impl<'a> Propagator<'a> {
    fn new(
        sys: &'a SecondOrderSystem,
        c: &'a Coefficients,
        omega: f64,
        opts: &ExponentialOptions,
    ) -> Result<Self, FloquetError> {
        let n = sys.dofs();
        let mut coupling = Coupling::new(sys);
        // Ḡ over 256 samples of the cycle.
        let samples = 256;
        let mut mean = Mat::<f64>::zeros(coupling.b.ncols(), coupling.cu.nrows());
        for i in 0..samples {
            let tau = 2.0 * std::f64::consts::PI * i as f64 / samples as f64;
            mean += coupling.at(sys, c, omega, tau);
        }
        coupling.mean = mean * (1.0 / samples as f64);
        let minv = inverse(&sys.m)?;
        let bg = &coupling.b * &coupling.mean;
        let (ku, kv) = (&sys.k + &bg * &coupling.cu, &sys.d + &bg * &coupling.cv);
        let (mk, md) = (&minv * &ku, &minv * &kv);
        let a0 = Mat::from_fn(2 * n, 2 * n, |r, col| match (r < n, col < n) {
            (true, _) => f64::from(col == r + n),
            (false, true) => -mk[(r - n, col)],
            (false, false) => -md[(r - n, col - n)],
        });
        // The eigenbasis of S A₀ S⁻¹ in the scaled state (ω u, v), S = diag(ωI, I),
        // whose parts are alike in size near the cycle's frequency: its basis is
        // far better conditioned than that of (u, v), where every mode's u-part
        // is 1/ω_k of its v-part, and the propagation's rounding reaches y
        // through that condition number.
        let scale = |r: usize| if r < n { omega } else { 1.0 };
        let a0 = Mat::from_fn(2 * n, 2 * n, |r, col| a0[(r, col)] * scale(r) / scale(col));
        let eig =
            faer::linalg::solvers::Eigen::new_from_real(a0.as_ref()).map_err(|_| FloquetError::Eigen)?;
        let all: Vec<c64> = eig.S().column_vector().iter().copied().collect();
        let v_scaled = eig.U().to_owned();
        let v_inv_scaled = v_scaled.partial_piv_lu().inverse();
        let largest = |m: &Mat<c64>| {
            m.col_iter()
                .flat_map(|c| c.iter().map(|x| x.norm()).collect::<Vec<_>>())
                .fold(0.0, f64::max)
        };
        let condition = largest(&v_scaled) * largest(&v_inv_scaled) * (2 * n) as f64;
        if !(condition <= opts.max_condition) {
            return Err(FloquetError::IllConditioned(condition));
        }
        // Back to (u, v): V = S⁻¹ V_s, V⁻¹ = V_s⁻¹ S.
        let v_all = Mat::from_fn(2 * n, 2 * n, |r, k| v_scaled[(r, k)] / scale(r));
        let v_inv_all = Mat::from_fn(2 * n, 2 * n, |k, col| v_inv_scaled[(k, col)] * scale(col));
        // One of each pair (Im > 0) and the real eigenvalues.
        let keep: Vec<usize> = (0..all.len()).filter(|&k| all[k].im >= 0.0).collect();
        let pairs = keep.iter().filter(|&&k| all[k].im > 0.0).count();
        if 2 * pairs + (keep.len() - pairs) != all.len() {
            return Err(FloquetError::Eigen);
        }
        let weight = |k: usize| if all[k].im > 0.0 { 2.0 } else { 1.0 };
        let lambda: Vec<c64> = keep.iter().map(|&k| all[k]).collect();
        let hh = keep.len();
        let v = Mat::from_fn(2 * n, hh, |r, q| v_all[(r, keep[q])] * weight(keep[q]));
        let v_inv = Mat::from_fn(hh, 2 * n, |q, col| v_inv_all[(keep[q], col)]);
        let minv_b = &minv * &coupling.b;
        let r_in = minv_b.ncols();
        let bt = Mat::from_fn(hh, r_in, |q, col| {
            (0..n).map(|d| v_inv[(q, n + d)] * minv_b[(d, col)]).sum()
        });
        let r_out = coupling.cu.nrows();
        let ct = Mat::from_fn(r_out, hh, |a, q| {
            (0..n)
                .map(|d| v[(d, q)] * coupling.cu[(a, d)] + v[(n + d, q)] * coupling.cv[(a, d)])
                .sum()
        });
        let cb = (0..r_out * r_in)
            .map(|ab| (0..hh).map(|k| ct[(ab / r_in, k)] * bt[(k, ab % r_in)]).collect())
            .collect();
        Ok(Propagator {
            sys,
            c,
            omega,
            coupling,
            lambda,
            v_re: Mat::from_fn(2 * n, hh, |r, q| v[(r, q)].re),
            v_im: Mat::from_fn(2 * n, hh, |r, q| v[(r, q)].im),
            v_inv: Modal {
                re: Mat::from_fn(hh, 2 * n, |q, col| v_inv[(q, col)].re),
                im: Mat::from_fn(hh, 2 * n, |q, col| v_inv[(q, col)].im),
            },
            bt,
            ct,
            cb,
            p: lagrange(),
        })
    }

    /// αᵢ(λh, θ) for every eigenvalue λ, i = 0 … 2.
    fn alpha(&self, h: f64, theta: f64) -> [Vec<c64>; 3] {
        let mut out: [Vec<c64>; 3] = Default::default();
        for o in out.iter_mut() {
            o.reserve(self.lambda.len());
        }
        for &l in &self.lambda {
            let ph = phi_functions(l * (h * theta));
            for (i, o) in out.iter_mut().enumerate() {
                let mut a = c64::new(0.0, 0.0);
                for k in 0..3 {
                    a += ph[k + 1] * (self.p[i][k] * theta.powi(k as i32 + 1) * factorial(k));
                }
                o.push(a);
            }
        }
        out
    }

    /// The coordinates of the real perturbations `y` (2n × columns).
    fn modal(&self, y: &Mat<f64>) -> Modal {
        Modal {
            re: &self.v_inv.re * y,
            im: &self.v_inv.im * y,
        }
    }

    /// The real perturbations y = Re(V η).
    fn state(&self, eta: &Modal) -> Mat<f64> {
        &self.v_re * &eta.re - &self.v_im * &eta.im
    }

    /// The step of length `h` from time `t0`, for any columns.
    fn kernel(&self, t0: f64, h: f64) -> StepKernel {
        let hh = self.lambda.len();
        let (r_in, r_out) = (self.bt.ncols(), self.ct.nrows());
        let s = NODES.len();
        // Block row j of P = C̃ diag(e^{λ cⱼ h}).
        let p = Mat::from_fn(s * r_out, hh, |r, col| {
            self.ct[(r % r_out, col)] * (self.lambda[col] * (NODES[r / r_out] * h)).exp()
        });
        // S = I + h [Gⱼ Re(C̃ diag(αᵢ(λh, cⱼ)) B̃)].
        let mut sm = Mat::<f64>::identity(s * r_in, s * r_in);
        let mut gains = Vec::with_capacity(s);
        for (j, cj) in NODES.iter().enumerate() {
            let g = self
                .coupling
                .at(self.sys, self.c, self.omega, self.omega * (t0 + cj * h))
                - &self.coupling.mean;
            for (i, ai) in self.alpha(h, *cj).iter().enumerate() {
                let q = Mat::from_fn(r_out, r_in, |a, b| {
                    self.cb[a * r_in + b]
                        .iter()
                        .zip(ai)
                        .map(|(x, y)| (x * y).re)
                        .sum::<f64>()
                });
                let mut dst = sm.submatrix_mut(j * r_in, i * r_in, r_in, r_in);
                dst += faer::Scale(h) * (&g * &q);
            }
            gains.push(g);
        }
        // h diag(αᵢ(λh, 1)) B̃, block column i.
        let end = self.alpha(h, 1.0);
        let bh = |r: usize, col: usize| self.bt[(r, col % r_in)] * end[col / r_in][r] * h;
        StepKernel {
            p_re: Mat::from_fn(s * r_out, hh, |r, col| p[(r, col)].re),
            p_im: Mat::from_fn(s * r_out, hh, |r, col| p[(r, col)].im),
            gains,
            lu: sm.partial_piv_lu(),
            bh_re: Mat::from_fn(hh, s * r_in, |r, col| bh(r, col).re),
            bh_im: Mat::from_fn(hh, s * r_in, |r, col| bh(r, col).im),
            decay: self.lambda.iter().map(|l| (l * h).exp()).collect(),
        }
    }

    /// The step boundaries over one period: `steps` uniform ones (flagged
    /// true), with the kinks inserted (one within 1e-9 T of another boundary
    /// is merged into it).
    fn grid(&self, steps: usize) -> Vec<(f64, bool)> {
        let period = 2.0 * std::f64::consts::PI / self.omega;
        let mut t: Vec<(f64, bool)> = (0..=steps)
            .map(|i| (period * i as f64 / steps as f64, true))
            .collect();
        for tau in self.coupling.kinks(self.c, self.omega, 16 * steps) {
            t.push((tau / self.omega, false));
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

    /// The steps over one period on the grid of [`Self::grid`], each with
    /// whether it starts at a uniform boundary.
    fn kernels(&self, steps: usize) -> Vec<(StepKernel, bool)> {
        self.grid(steps)
            .windows(2)
            .map(|w| (self.kernel(w[0].0, w[1].0 - w[0].0), w[0].1))
            .collect()
    }

    /// `eta` carried over one period by `kernels`; with `record`, the
    /// perturbations at each uniform boundary from t = 0 on (t = T excluded).
    fn period(&self, kernels: &[(StepKernel, bool)], mut eta: Modal, record: bool) -> (Modal, Vec<Mat<f64>>) {
        let mut samples = Vec::new();
        for (k, uniform) in kernels {
            if record && *uniform {
                samples.push(self.state(&eta));
            }
            eta = k.apply(&eta);
        }
        (eta, samples)
    }
}

/// One step of the collocation, what does not depend on the columns:
/// P (real and imaginary parts), the gains Gⱼ − Ḡ at the nodes, the LU of
/// the collocation matrix S, h diag(αᵢ(λh, 1)) B̃ and e^{λh}.
struct StepKernel {
    p_re: Mat<f64>,
    p_im: Mat<f64>,
    gains: Vec<Mat<f64>>,
    lu: faer::linalg::solvers::PartialPivLu<f64>,
    bh_re: Mat<f64>,
    bh_im: Mat<f64>,
    decay: Vec<c64>,
}

impl StepKernel {
    /// The step on the columns of `eta`: X = Re(Pη), W = S⁻¹[Gⱼ Xⱼ],
    /// η₁ = diag(e^{λh}) η − h Σᵢ diag(αᵢ(λh, 1)) B̃ Wᵢ; four real products
    /// of (s·r) × H × columns.
    fn apply(&self, eta: &Modal) -> Modal {
        let x = &self.p_re * &eta.re - &self.p_im * &eta.im;
        let (r_in, r_out) = (self.gains[0].nrows(), self.gains[0].ncols());
        let mut rhs = Mat::<f64>::zeros(self.gains.len() * r_in, eta.re.ncols());
        for (j, g) in self.gains.iter().enumerate() {
            rhs.subrows_mut(j * r_in, r_in)
                .copy_from(g * x.subrows(j * r_out, r_out));
        }
        let w = self.lu.solve(&rhs);
        let (hh, cols) = (eta.re.nrows(), eta.re.ncols());
        let scaled = |r: usize, col: usize| self.decay[r] * c64::new(eta.re[(r, col)], eta.im[(r, col)]);
        Modal {
            re: Mat::from_fn(hh, cols, |r, col| scaled(r, col).re) - &self.bh_re * &w,
            im: Mat::from_fn(hh, cols, |r, col| scaled(r, col).im) - &self.bh_im * &w,
        }
    }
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
    let coupling = Coupling::new(sys);
    let kinks = coupling.kinks(c, omega, 16 * opts.steps).len();
    (opts.steps + kinks, coupling.b.ncols())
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
    let prop = Propagator::new(sys, c, omega, opts)?;
    let kernels = prop.kernels(opts.steps);
    let (eta, _) = prop.period(&kernels, prop.v_inv.clone(), false);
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
    let (_, samples) = prop.period(kernels, prop.modal(&parts), true);
    let (n, count) = (nn / 2, samples.len() as f64);
    let period = 2.0 * std::f64::consts::PI / prop.omega;
    let mut harmonics = vec![vec![c64::new(0.0, 0.0); n]; 2 * h + 1];
    for (j, y) in samples.iter().enumerate() {
        let t = period * j as f64 / count;
        for (kk, q) in harmonics.iter_mut().enumerate() {
            let k = kk as f64 - h as f64;
            let w = (-(s + c64::new(0.0, k * prop.omega)) * t).exp() / count;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// φⱼ by series and by recurrence agree where both are accurate, and
    /// φⱼ(0) = 1/j!.
    #[test]
    fn phi_functions_are_continuous_across_the_switch() {
        for z in [
            c64::new(0.999_999, 0.0),
            c64::new(0.0, 0.999_999),
            c64::new(-0.7, 0.7),
        ] {
            let below = phi_functions(z);
            let above = phi_functions(z * 1.000_002);
            for j in 0..4 {
                assert!((below[j] - above[j]).norm() < 1e-5 * below[j].norm(), "φ{j}({z})");
            }
        }
        let zero = phi_functions(c64::new(0.0, 0.0));
        for (j, x) in zero.iter().enumerate() {
            assert!((x.re - 1.0 / factorial(j)).abs() < 1e-16 && x.im == 0.0);
        }
        // φ₁(z) = (e^z − 1)/z at a point of the series branch.
        let z = c64::new(0.3, -0.4);
        assert!((phi_functions(z)[1] - (z.exp() - 1.0) / z).norm() < 1e-15);
    }

    /// The Lagrange polynomials are 1 at their own node and 0 at the others.
    #[test]
    fn lagrange_polynomials_interpolate() {
        let p = lagrange();
        for (i, row) in p.iter().enumerate() {
            for (j, &cj) in NODES.iter().enumerate() {
                let v = row[0] + row[1] * cj + row[2] * cj * cj;
                assert!((v - f64::from(i == j)).abs() < 1e-13);
            }
        }
    }
}
