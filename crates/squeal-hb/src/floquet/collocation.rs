//! The propagator of the variational equation along a harmonic-balance
//! solution (a cycle or a torus, synthesized from its coefficients, so there
//! is no transient and no drift off it), by exponential Gauss collocation:
//! what the monodromy along a cycle ([`super::exponential_monodromy`]) and
//! the Lyapunov exponents along a torus ([`super::lyapunov`]) step with.
//!
//! **The equation.** About the solution u*(t), a perturbation y = (q, q̇)
//! obeys
//!
//!   ẏ = A₀ y − B (G(t) − Ḡ) C y,
//!   A₀ = [[0, I], [−M⁻¹(K + b Ḡ cᵤ), −M⁻¹(D + b Ḡ c_v)]],  B = [0; M⁻¹ b],  C = [cᵤ c_v],
//!
//! with the nonlinear tangents in the factored form ∂F_nl = b G(t) [cᵤ c_v]:
//! for scalar-gap elements (the contacts) b holds each element's force
//! directions, cᵤ its gap direction and G = diag f′(δ(t)), one column per
//! element; otherwise b and c select the nonlinear dofs and G = [K_t C_t]
//! there. Ḡ, G's mean over the solution, goes into the constant part.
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
//! whatever the stiffness of A₀. What depends on the step's length only
//! (the αᵢ, the blocks Re C̃ diag(αᵢ) B̃, e^{Λh}) is a [`StepShape`], made
//! once for the uniform steps; what depends on where the step lies (the
//! gains Gⱼ and the factorization of the collocation matrix) is a
//! [`StepKernel`]. Steps end where a gap crosses 0, where the contact law's
//! slope jumps, so G is smooth within each step and the step keeps its
//! order.

use std::rc::Rc;

use faer::linalg::matmul::matmul;
use faer::linalg::solvers::{DenseSolveCore, SolveCore};
use faer::{c64, Accum, Mat, Par};

use squeal_core::harmonics::Coefficients;
use squeal_core::nonlinear::GapLaw;
use squeal_core::SecondOrderSystem;

use super::{grid_phases, inverse, mean_grid, FloquetError};

/// Gauss–Legendre nodes on [0, 1] (s = 3: order 6 on smooth steps).
pub(super) const NODES: [f64; 3] = [
    0.5 - 0.387_298_334_620_741_7, // √15/10
    0.5,
    0.5 + 0.387_298_334_620_741_7,
];

/// How the tangents' time dependence enters: G(t) from the solution.
enum Gain {
    /// One input per scalar-gap element: G = diag f′(δₑ(t)), the gaps from
    /// their own harmonic series.
    Gaps(Vec<GapLaw>, GapSeries),
    /// The nonlinear dofs: G = [K_t C_t] there (q × 2q with velocity, else q × q).
    Subset { velocity: bool },
}

/// Every scalar-gap element's gap δₑ(τ) = Σ_r Aᵣₑ cos k_r·τ + Bᵣₑ sin k_r·τ − gapₑ
/// as a harmonic series of its own: one term per element and harmonic,
/// instead of one per dof the elements read (the gaps are sampled at every
/// step and every crossing of 0 is bisected).
struct GapSeries {
    k: Vec<Vec<i32>>,
    cos: Vec<Vec<f64>>,
    sin: Vec<Vec<f64>>,
    gap: Vec<f64>,
}

impl GapSeries {
    fn new(laws: &[GapLaw], c: &Coefficients) -> Self {
        let project = |rows: &[Vec<f64>]| -> Vec<Vec<f64>> {
            rows.iter()
                .map(|row| {
                    laws.iter()
                        .map(|law| law.dofs.iter().zip(&law.a).map(|(&d, a)| a * row[d]).sum())
                        .collect()
                })
                .collect()
        };
        GapSeries {
            k: c.k.clone(),
            cos: project(&c.cos),
            sin: project(&c.sin),
            gap: laws.iter().map(|law| law.gap).collect(),
        }
    }

    /// Every gap at the phases `tau`.
    fn all(&self, tau: &[f64]) -> Vec<f64> {
        let mut out: Vec<f64> = self.gap.iter().map(|g| -g).collect();
        for (r, k) in self.k.iter().enumerate() {
            let phase: f64 = k.iter().zip(tau).map(|(&kj, t)| kj as f64 * t).sum();
            let (sn, cs) = phase.sin_cos();
            for (e, o) in out.iter_mut().enumerate() {
                *o += self.cos[r][e] * cs + self.sin[r][e] * sn;
            }
        }
        out
    }

    /// The gap of element `e` at the phases `tau`.
    fn one(&self, e: usize, tau: &[f64]) -> f64 {
        let mut out = -self.gap[e];
        for (r, k) in self.k.iter().enumerate() {
            let phase: f64 = k.iter().zip(tau).map(|(&kj, t)| kj as f64 * t).sum();
            let (sn, cs) = phase.sin_cos();
            out += self.cos[r][e] * cs + self.sin[r][e] * sn;
        }
        out
    }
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
    fn new(sys: &SecondOrderSystem, c: &Coefficients) -> Self {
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
                let series = GapSeries::new(&laws, c);
                (Gain::Gaps(laws, series), b, cu, Mat::zeros(r, n))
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

    /// G at the hyper-time phases `tau` of the solution `c` with
    /// fundamentals `omega` (r_in × r_out).
    fn at(&self, sys: &SecondOrderSystem, c: &Coefficients, omega: &[f64], tau: &[f64]) -> Mat<f64> {
        match &self.gain {
            Gain::Gaps(laws, series) => {
                let mut g = Mat::<f64>::zeros(laws.len(), laws.len());
                let elements = sys.fnl.elements();
                for (e, (law, delta)) in laws.iter().zip(series.all(tau)).enumerate() {
                    g[(e, e)] = law.eval(elements[e].as_ref(), delta).1;
                }
                g
            }
            Gain::Subset { velocity } => {
                let (u, v) = c.state_on(&self.dofs, tau, omega);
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
pub(super) struct Modal {
    pub(super) re: Mat<f64>,
    pub(super) im: Mat<f64>,
}

impl Modal {
    /// The columns stacked as real vectors [Re η; Im η] (2H × columns): a
    /// norm on the perturbations (the map from y is real-linear and
    /// injective).
    pub(super) fn stacked(&self) -> Mat<f64> {
        let hh = self.re.nrows();
        Mat::from_fn(2 * hh, self.re.ncols(), |r, col| {
            if r < hh {
                self.re[(r, col)]
            } else {
                self.im[(r - hh, col)]
            }
        })
    }

    /// Each column's norm in the sense of [`Self::stacked`].
    pub(super) fn column_norms(&self) -> Vec<f64> {
        (0..self.re.ncols())
            .map(|col| {
                let sq = |m: &Mat<f64>| m.col(col).iter().map(|x| x * x).sum::<f64>();
                (sq(&self.re) + sq(&self.im)).sqrt()
            })
            .collect()
    }

    /// The inverse of [`Self::stacked`].
    pub(super) fn unstacked(x: &Mat<f64>) -> Modal {
        let hh = x.nrows() / 2;
        Modal {
            re: x.subrows(0, hh).to_owned(),
            im: x.subrows(hh, hh).to_owned(),
        }
    }
}

/// The propagator of ẏ = A₀y − B(G − Ḡ)Cy in A₀'s eigenbasis, along the
/// solution with coefficients `c` and fundamentals `omega`.
pub(super) struct Propagator<'a> {
    sys: &'a SecondOrderSystem,
    c: &'a Coefficients,
    pub(super) omega: Vec<f64>,
    coupling: Coupling,
    /// One eigenvalue of each conjugate pair (Im > 0), and the real ones.
    lambda: Vec<c64>,
    /// Their eigenvectors, weighted 2 for a pair and 1 for a real one, so
    /// that y = Re(V η) (2n × H, real and imaginary parts).
    v_re: Mat<f64>,
    v_im: Mat<f64>,
    /// The matching rows of V⁻¹ (H × 2n): the coordinates of the identity.
    pub(super) v_inv: Modal,
    /// B̃ = V⁻¹[0; M⁻¹b] (H × r_in).
    bt: Mat<c64>,
    /// C̃ = [cᵤ c_v] V, weighted as V (r_out × H).
    ct: Mat<c64>,
    /// Row a·r_in + b holds C̃[a, k] B̃[k, b] over k: its products with the
    /// αᵢ(λₖh, cⱼ) are the blocks of the collocation matrix.
    cb: Mat<c64>,
    p: [[f64; 3]; 3],
}

impl<'a> Propagator<'a> {
    /// `max_condition`: the largest condition estimate 2n·max|V|·max|V⁻¹| of
    /// A₀'s eigenbasis (in the scaled state (ω₁u, v)) accepted.
    pub(super) fn new(
        sys: &'a SecondOrderSystem,
        c: &'a Coefficients,
        omega: &[f64],
        max_condition: f64,
    ) -> Result<Self, FloquetError> {
        let n = sys.dofs();
        if c.dofs() != n {
            return Err(FloquetError::Coefficients(format!(
                "{} dofs in the coefficients, {n} in the model",
                c.dofs()
            )));
        }
        let mut coupling = Coupling::new(sys, c);
        coupling.mean = mean_gain(&coupling, sys, c, omega);
        let minv = inverse(&sys.m)?;
        let bg = &coupling.b * &coupling.mean;
        let (ku, kv) = (&sys.k + &bg * &coupling.cu, &sys.d + &bg * &coupling.cv);
        let (mk, md) = (&minv * &ku, &minv * &kv);
        let a0 = Mat::from_fn(2 * n, 2 * n, |r, col| match (r < n, col < n) {
            (true, _) => f64::from(col == r + n),
            (false, true) => -mk[(r - n, col)],
            (false, false) => -md[(r - n, col - n)],
        });
        // The eigenbasis of S A₀ S⁻¹ in the scaled state (ω₁ u, v), S = diag(ω₁I, I),
        // whose parts are alike in size near the solution's frequencies: its basis
        // is far better conditioned than that of (u, v), where every mode's u-part
        // is 1/ω_k of its v-part, and the propagation's rounding reaches y
        // through that condition number.
        let w1 = omega[0];
        let scale = |r: usize| if r < n { w1 } else { 1.0 };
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
        if !(condition <= max_condition) {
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
        let cb = Mat::from_fn(r_out * r_in, hh, |ab, k| ct[(ab / r_in, k)] * bt[(k, ab % r_in)]);
        Ok(Propagator {
            sys,
            c,
            omega: omega.to_vec(),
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

    /// The inputs r (one per contact on the brake).
    pub(super) fn inputs(&self) -> usize {
        self.coupling.b.ncols()
    }

    /// The hyper-time phases ωⱼ t at time `t`.
    fn phases(&self, t: f64) -> Vec<f64> {
        self.omega.iter().map(|w| w * t).collect()
    }

    /// Every scalar-gap element's gap at time `t` (none without them).
    pub(super) fn gaps(&self, t: f64) -> Vec<f64> {
        match &self.coupling.gain {
            Gain::Gaps(_, series) => series.all(&self.phases(t)),
            Gain::Subset { .. } => Vec::new(),
        }
    }

    /// The times in (`t0`, `t1`] where a gap crosses 0 between its values
    /// `before` (at t0) and `after` (at t1), one per element whose sign
    /// differs (a gap that crosses 0 twice within the step is not seen), each bisected to the first time of the new sign (so the
    /// gaps sampled there no longer differ from `after` in sign).
    pub(super) fn crossings(&self, t0: f64, t1: f64, before: &[f64], after: &[f64]) -> Vec<f64> {
        let Gain::Gaps(_, series) = &self.coupling.gain else {
            return Vec::new();
        };
        let mut out = Vec::new();
        for (e, (b, a)) in before.iter().zip(after).enumerate() {
            if (*b > 0.0) == (*a > 0.0) {
                continue;
            }
            let (mut lo, mut hi) = (t0, t1);
            let lo_positive = *b > 0.0;
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if (series.one(e, &self.phases(mid)) > 0.0) == lo_positive {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            out.push(hi);
        }
        out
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
    pub(super) fn modal(&self, y: &Mat<f64>) -> Modal {
        Modal {
            re: &self.v_inv.re * y,
            im: &self.v_inv.im * y,
        }
    }

    /// The rows of C̃ for the scalar-gap elements' gaps (none without them):
    /// Re(row · η) is a column's gap perturbation.
    pub(super) fn gap_rows(&self) -> Vec<Vec<c64>> {
        match self.coupling.gain {
            Gain::Gaps(..) => (0..self.ct.nrows())
                .map(|a| (0..self.ct.ncols()).map(|k| self.ct[(a, k)]).collect())
                .collect(),
            Gain::Subset { .. } => Vec::new(),
        }
    }

    /// rᵀ V on the displacements: the row whose real product with a column
    /// of η is rᵀ q, for the weights `r` of every dof.
    pub(super) fn displacement_row(&self, r: &[f64]) -> Vec<c64> {
        (0..self.lambda.len())
            .map(|k| {
                let (mut re, mut im) = (0.0, 0.0);
                for (d, w) in r.iter().enumerate() {
                    re += w * self.v_re[(d, k)];
                    im += w * self.v_im[(d, k)];
                }
                c64::new(re, im)
            })
            .collect()
    }

    /// The real perturbations y = Re(V η).
    pub(super) fn state(&self, eta: &Modal) -> Mat<f64> {
        &self.v_re * &eta.re - &self.v_im * &eta.im
    }

    /// What a step of length `h` needs wherever it lies.
    pub(super) fn shape(&self, h: f64) -> Rc<StepShape> {
        let hh = self.lambda.len();
        let (r_in, r_out) = (self.bt.ncols(), self.ct.nrows());
        let s = NODES.len();
        let at_nodes: Vec<[Vec<c64>; 3]> = NODES.iter().map(|&cj| self.alpha(h, cj)).collect();
        // Column 3j + i: αᵢ(λh, cⱼ); its product with cb holds every block
        // Re C̃ diag(αᵢ(λh, cⱼ)) B̃.
        let a = Mat::from_fn(hh, s * s, |k, col| at_nodes[col / s][col % s][k]);
        let mut blocks = Mat::<c64>::zeros(self.cb.nrows(), s * s);
        matmul(
            blocks.as_mut(),
            Accum::Replace,
            &self.cb,
            &a,
            c64::new(1.0, 0.0),
            Par::Seq,
        );
        let q = (0..s * s)
            .map(|col| Mat::from_fn(r_out, r_in, |x, y| blocks[(x * r_in + y, col)].re))
            .collect();
        // Block row j of P = C̃ diag(e^{λ cⱼ h}).
        let growth: Vec<Vec<c64>> = NODES
            .iter()
            .map(|cj| self.lambda.iter().map(|l| (l * (cj * h)).exp()).collect())
            .collect();
        let p = Mat::from_fn(s * r_out, hh, |r, col| {
            self.ct[(r % r_out, col)] * growth[r / r_out][col]
        });
        // h diag(αᵢ(λh, 1)) B̃, block column i.
        let end = self.alpha(h, 1.0);
        let bh = |r: usize, col: usize| self.bt[(r, col % r_in)] * end[col / r_in][r] * h;
        Rc::new(StepShape {
            h,
            q,
            p_re: Mat::from_fn(s * r_out, hh, |r, col| p[(r, col)].re),
            p_im: Mat::from_fn(s * r_out, hh, |r, col| p[(r, col)].im),
            bh_re: Mat::from_fn(hh, s * r_in, |r, col| bh(r, col).re),
            bh_im: Mat::from_fn(hh, s * r_in, |r, col| bh(r, col).im),
            decay: self.lambda.iter().map(|l| (l * h).exp()).collect(),
        })
    }

    /// The step of `shape` from time `t0`, for any columns.
    pub(super) fn kernel(&self, shape: &Rc<StepShape>, t0: f64) -> StepKernel {
        let (r_in, s, h) = (self.bt.ncols(), NODES.len(), shape.h);
        // S = I + h [Gⱼ Re(C̃ diag(αᵢ(λh, cⱼ)) B̃)].
        let mut sm = Mat::<f64>::identity(s * r_in, s * r_in);
        let mut gains = Vec::with_capacity(s);
        for (j, cj) in NODES.iter().enumerate() {
            let tau = self.phases(t0 + cj * h);
            let g = self.coupling.at(self.sys, self.c, &self.omega, &tau) - &self.coupling.mean;
            for i in 0..s {
                let dst = sm.submatrix_mut(j * r_in, i * r_in, r_in, r_in);
                matmul(dst, Accum::Add, &g, &shape.q[s * j + i], h, Par::Seq);
            }
            gains.push(g);
        }
        StepKernel {
            shape: Rc::clone(shape),
            gains,
            lu: sm.partial_piv_lu(),
        }
    }
}

/// Ḡ: G's mean over the grid of [`mean_grid`] (any constant would do: Ḡ
/// only splits the tangent between the exact linear part and the collocated
/// input).
fn mean_gain(coupling: &Coupling, sys: &SecondOrderSystem, c: &Coefficients, omega: &[f64]) -> Mat<f64> {
    let p = omega.len();
    let per_phase = mean_grid(p);
    let mut mean = Mat::<f64>::zeros(coupling.b.ncols(), coupling.cu.nrows());
    for tau in grid_phases(p, per_phase) {
        mean += coupling.at(sys, c, omega, &tau);
    }
    mean * (1.0 / per_phase.pow(p as u32) as f64)
}

/// What a step needs that depends on its length h only: the blocks
/// Qⱼᵢ = Re C̃ diag(αᵢ(λh, cⱼ)) B̃ (index 3j + i), P = C̃ diag(e^{λcⱼh})
/// (real and imaginary parts), h diag(αᵢ(λh, 1)) B̃ and e^{λh}.
pub(super) struct StepShape {
    h: f64,
    q: Vec<Mat<f64>>,
    p_re: Mat<f64>,
    p_im: Mat<f64>,
    bh_re: Mat<f64>,
    bh_im: Mat<f64>,
    decay: Vec<c64>,
}

impl StepShape {
    /// The step's length.
    pub(super) fn h(&self) -> f64 {
        self.h
    }
}

/// One step of the collocation, what does not depend on the columns: its
/// shape, the gains Gⱼ − Ḡ at the nodes and the LU of the collocation
/// matrix S.
pub(super) struct StepKernel {
    shape: Rc<StepShape>,
    gains: Vec<Mat<f64>>,
    lu: faer::linalg::solvers::PartialPivLu<f64>,
}

impl StepKernel {
    /// The step on the columns of `eta`: X = Re(Pη), W = S⁻¹[Gⱼ Xⱼ],
    /// η₁ = diag(e^{λh}) η − h Σᵢ diag(αᵢ(λh, 1)) B̃ Wᵢ; four real products
    /// of (s·r) × H × columns, on `par` (sequential for a few columns, where
    /// threads cost more than they share).
    pub(super) fn apply(&self, eta: &Modal, par: Par) -> Modal {
        let sh = &*self.shape;
        let cols = eta.re.ncols();
        let mut x = Mat::<f64>::zeros(sh.p_re.nrows(), cols);
        matmul(x.as_mut(), Accum::Replace, &sh.p_re, &eta.re, 1.0, par);
        matmul(x.as_mut(), Accum::Add, &sh.p_im, &eta.im, -1.0, par);
        let (r_in, r_out) = (self.gains[0].nrows(), self.gains[0].ncols());
        let mut rhs = Mat::<f64>::zeros(self.gains.len() * r_in, cols);
        for (j, g) in self.gains.iter().enumerate() {
            matmul(
                rhs.subrows_mut(j * r_in, r_in),
                Accum::Replace,
                g,
                x.subrows(j * r_out, r_out),
                1.0,
                Par::Seq,
            );
        }
        self.lu.solve_in_place_with_conj(faer::Conj::No, rhs.as_mut());
        let hh = eta.re.nrows();
        let scaled = |r: usize, col: usize| sh.decay[r] * c64::new(eta.re[(r, col)], eta.im[(r, col)]);
        let mut out = Modal {
            re: Mat::from_fn(hh, cols, |r, col| scaled(r, col).re),
            im: Mat::from_fn(hh, cols, |r, col| scaled(r, col).im),
        };
        matmul(out.re.as_mut(), Accum::Add, &sh.bh_re, &rhs, -1.0, par);
        matmul(out.im.as_mut(), Accum::Add, &sh.bh_im, &rhs, -1.0, par);
        out
    }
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
