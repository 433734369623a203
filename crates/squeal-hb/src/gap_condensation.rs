//! The harmonic balance condensed onto the contact gaps (beyond the
//! paper's §4.4): every contact force depends on one scalar gap δᵢ = aᵢ·u − gᵢ
//! and acts along bᵢ, so the unknowns are the n_c gaps' coefficients and the p
//! frequencies, n_c·(2N_c + 1) + p instead of n_nl·(2N_c + 1) + p.
//!
//! Derivation. Per harmonic row h with w = k_h·ω and complex amplitude
//! c = a − i·b, eq. (17) reads Z(w) c + B f̂ = F̂ (eq. 19, F̂ only in h = 0),
//! with B = [b₁ … b_{n_c}] and f̂ the coefficients of the scalar laws. K alone may
//! be singular (the pad of the built-in brake is held normal to the disc only by
//! its contacts), so each law is split about a reference stiffness kᵢ (its
//! tangent at the static state): fᵢ(δ) = kᵢ δ + rᵢ(δ). Then, with
//! Zˢ(w) = K + B k Aᵀ − w²M + i·wD (the CEA's linearization, eq. 6) and
//! F′ = F̂ + B k g,
//!
//!   c = Zˢ⁻¹(F′ − B r̂),   δ̂ = Aᵀc − g = d − H r̂,   H = Aᵀ Zˢ⁻¹ B,
//!
//! with H the n_c × n_c receptance between the contact gaps. The residual is
//! the gap-space form of eq. (17), in force units like the dof condensation:
//!
//!   R = H⁻¹(δ̂ − d) + r̂ = H⁻¹(δ̂ − d) + f̂ − k δ̂,
//!
//! with Jacobian H⁻¹ + (G − k I), G the Galerkin matrix of the sampled slopes
//! (eq. 23), and ∂R/∂ωⱼ = Σ_h k_hj d(H⁻¹)/dw (δ̂ − d) with
//! d(H⁻¹)/dw = −H⁻¹ (dH/dw) H⁻¹ and dH/dw = −Aᵀ Zˢ⁻¹ (dZ/dw) Zˢ⁻¹ B. Every dof
//! is recovered from c = Zˢ⁻¹(F′ − B r̂).
//!
//! The receptance form δ̂ − d + H r̂ = 0 would avoid inverting H but weighs the
//! resonant harmonic's rows by 1/damping: on the Hoffmann model its
//! least-squares solve stalled at J₁ ≈ 0.09 where this form converges in as
//! many iterations as the dof condensation. H is evaluated as a sum over the
//! 2n poles of the linear structure ([`super::modal_receptance`], one
//! eigen-analysis per problem), so an evaluation costs 2n·n_c² per harmonic
//! plus one inverse of H (n_c × n_c); where the modal form would cost more
//! (n_c comparable to n) or fails its check against direct factorizations,
//! one complex LU of Zˢ (n × n) per harmonic.
//! It supports displacement-dependent scalar-gap laws (the contacts); laws that
//! depend on velocity or have no scalar gap keep the dof condensation of
//! [`super::condense`].

use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::{c64, Mat};

use super::aft::Aft;
use super::modal_receptance::ModalReceptance;
use super::problem::{row_frequencies, row_growth, Evaluation, HarmonicBalance, ScalarIo};
use squeal_core::harmonics::harmonic_set;
use squeal_core::nonlinear::GapLaw;
use squeal_core::SecondOrderSystem;

/// Why the gap condensation does not apply.
#[derive(Debug, thiserror::Error)]
pub enum GapError {
    #[error(
        "nonlinear element {0} (dofs {1:?}) has no scalar gap: condense onto the nonlinear dofs instead"
    )]
    NotScalar(usize, Vec<usize>),
    #[error(
        "nonlinear element {0} (dofs {1:?}) depends on velocity: condense onto the nonlinear dofs instead"
    )]
    Velocity(usize, Vec<usize>),
    #[error("the model has no nonlinear elements")]
    Empty,
    #[error("the static tangent K + B k Aᵀ is singular: the linearized structure is not held in place")]
    Singular,
    #[error("the static receptance between the contact gaps is singular: two gaps always move together")]
    Dependent,
}

/// One contact element in gap form.
struct GapElement {
    law: GapLaw,
    /// Reference stiffness kᵢ of the split fᵢ = kᵢδ + rᵢ.
    k_ref: f64,
}

impl std::ops::Deref for GapElement {
    type Target = GapLaw;
    fn deref(&self) -> &GapLaw {
        &self.law
    }
}

/// The static (w = 0) receptance and its recovery data, which do not depend on ω.
struct Static {
    /// H₀⁻¹ (n_c × n_c) and d₀ (n_c).
    hinv: Mat<f64>,
    d: Vec<f64>,
    /// Zˢ(0)⁻¹B (n × n_c) and Zˢ(0)⁻¹F′ (n).
    x: Mat<f64>,
    y: Vec<f64>,
}

/// The harmonic balance on the gaps' coefficients.
pub struct GapProblem<'a> {
    pub sys: &'a SecondOrderSystem,
    pub harmonics: Vec<Vec<i32>>,
    pub p: usize,
    pub n_coef: usize,
    aft: Aft,
    basis: Vec<f64>,
    elements: Vec<GapElement>,
    /// K + B k Aᵀ.
    ks: Mat<f64>,
    /// B (n × n_c) and Aᵀ as rows (n_c × n).
    bmat: Mat<f64>,
    at: Mat<f64>,
    stat: Static,
    /// The receptance as a sum over the structure's poles, when its check
    /// passed ([`super::modal_receptance`]); else one complex LU per harmonic.
    modal: Option<ModalReceptance>,
}

/// Per harmonic row h ≥ 1 at the current ω: the receptance, its derivative and
/// (when asked) Zˢ⁻¹B for recovery.
struct Dynamic {
    /// H⁻¹ and d(H⁻¹)/dλ.
    hinv: Mat<c64>,
    dhinv: Option<Mat<c64>>,
    x: Option<Mat<c64>>,
}

impl<'a> GapProblem<'a> {
    /// The gap problem for `p` fundamentals, order `nh`, `n_tau` samples per axis,
    /// with each law split about its tangent at `u_static`.
    pub fn new(
        sys: &'a SecondOrderSystem,
        p: usize,
        nh: usize,
        n_tau: usize,
        u_static: &[f64],
    ) -> Result<Self, GapError> {
        let n = sys.dofs();
        let list = sys.fnl.elements();
        if list.is_empty() {
            return Err(GapError::Empty);
        }
        let mut elements = Vec::with_capacity(list.len());
        for (i, e) in list.iter().enumerate() {
            let law = GapLaw::of(e.as_ref()).ok_or_else(|| GapError::NotScalar(i, e.dofs().to_vec()))?;
            if e.uses_velocity() {
                return Err(GapError::Velocity(i, e.dofs().to_vec()));
            }
            let k_ref = law.eval(e.as_ref(), law.delta(u_static)).1;
            elements.push(GapElement { law, k_ref });
        }
        let nc_el = elements.len();
        let mut ks = sys.k.clone();
        let mut bmat = Mat::<f64>::zeros(n, nc_el);
        let mut at = Mat::<f64>::zeros(nc_el, n);
        let mut fprime = sys.f_out.clone();
        for (i, el) in elements.iter().enumerate() {
            for (l, &d) in el.dofs.iter().enumerate() {
                bmat[(d, i)] += el.b[l];
                at[(i, d)] += el.a[l];
                fprime[d] += el.b[l] * el.k_ref * el.gap;
            }
        }
        ks += &bmat
            * Mat::<f64>::from_fn(nc_el, nc_el, |i, j| if i == j { elements[i].k_ref } else { 0.0 })
            * &at;
        let lu = ks.partial_piv_lu();
        let x = lu.solve(&bmat);
        let fcol = Mat::<f64>::from_fn(n, 1, |i, _| fprime[i]);
        let ycol = lu.solve(&fcol);
        if !x.col_iter().all(|c| c.iter().all(|v| v.is_finite()))
            || !ycol.col(0).iter().all(|v| v.is_finite())
        {
            return Err(GapError::Singular);
        }
        let hinv0 = (&at * &x).partial_piv_lu().inverse();
        if !hinv0.col_iter().all(|c| c.iter().all(|v| v.is_finite())) {
            return Err(GapError::Dependent);
        }
        let y: Vec<f64> = (0..n).map(|i| ycol[(i, 0)]).collect();
        let ay = &at * &ycol;
        let d0: Vec<f64> = (0..nc_el).map(|i| ay[(i, 0)] - elements[i].gap).collect();
        let harmonics = harmonic_set(p, nh);
        let n_coef = 2 * harmonics.len() - 1;
        let mut aft = Aft::new(&harmonics, n_tau);
        let basis = aft.basis();
        // The modal receptance, checked against direct factorizations at
        // λ = i·w for w = 0.3, 1 and 3 times the spectrum's scale ω_ref.
        let modal = if super::modal_receptance::pays(n, nc_el) {
            ModalReceptance::new(&sys.m, &sys.d, &ks, &at, &bmat, &[0.3, 1.0, 3.0])
        } else {
            None
        };
        Ok(GapProblem {
            sys,
            p,
            n_coef,
            harmonics,
            aft,
            basis,
            elements,
            ks,
            bmat,
            at,
            stat: Static {
                hinv: hinv0,
                d: d0,
                x,
                y,
            },
            modal,
        })
    }

    /// Number of contact elements (the block size).
    pub fn gaps(&self) -> usize {
        self.elements.len()
    }

    /// Zˢ(λ) = Kˢ + λ²M + λD (λ = i·w for a harmonic of frequency w).
    fn zs(&self, lambda: c64) -> Mat<c64> {
        let s = self.sys;
        let l2 = lambda * lambda;
        Mat::from_fn(s.dofs(), s.dofs(), |i, j| {
            l2 * s.m[(i, j)] + lambda * s.d[(i, j)] + self.ks[(i, j)]
        })
    }

    /// Gap stiffnesses H⁻¹ of the harmonic rows h ≥ 1 (index h − 1) at ω and
    /// growth rates σ, with d(H⁻¹)/dλ when asked.
    /// Whether the receptance is evaluated in modal form.
    pub fn modal(&self) -> bool {
        self.modal.is_some()
    }

    /// The same problem with the receptance from factorizations (the other
    /// path, for checking that both give the same answer).
    pub fn with_direct_receptance(mut self) -> Self {
        self.modal = None;
        self
    }

    fn dynamic(&self, omega: &[f64], sigma: &[f64], derivative: bool, recovery: bool) -> Vec<Dynamic> {
        squeal_core::profile::timed(squeal_core::profile::Stage::Condensation, || match &self.modal {
            Some(mr) => self.dynamic_modal(mr, omega, sigma, derivative, recovery),
            None => self.dynamic_direct(omega, sigma, derivative),
        })
    }

    fn dynamic_modal(
        &self,
        mr: &ModalReceptance,
        omega: &[f64],
        sigma: &[f64],
        derivative: bool,
        recovery: bool,
    ) -> Vec<Dynamic> {
        let w = row_frequencies(&self.harmonics, omega);
        let g = row_growth(&self.harmonics, sigma);
        (1..w.len())
            .map(|h| {
                let lambda = c64::new(g[h], w[h]);
                let hinv = mr.h(lambda).partial_piv_lu().inverse();
                // d(H⁻¹)/dλ = −H⁻¹ (dH/dλ) H⁻¹.
                let dhinv = derivative.then(|| -(&hinv * mr.dh(lambda) * &hinv));
                let x = recovery.then(|| mr.x(lambda));
                Dynamic { hinv, dhinv, x }
            })
            .collect()
    }

    fn dynamic_direct(&self, omega: &[f64], sigma: &[f64], derivative: bool) -> Vec<Dynamic> {
        let w = row_frequencies(&self.harmonics, omega);
        let g = row_growth(&self.harmonics, sigma);
        let n = self.sys.dofs();
        let bc = Mat::<c64>::from_fn(n, self.gaps(), |i, j| c64::new(self.bmat[(i, j)], 0.0));
        let atc = Mat::<c64>::from_fn(self.gaps(), n, |i, j| c64::new(self.at[(i, j)], 0.0));
        (1..w.len())
            .map(|h| {
                let lambda = c64::new(g[h], w[h]);
                let lu = self.zs(lambda).partial_piv_lu();
                let x = lu.solve(&bc);
                let hinv = (&atc * &x).partial_piv_lu().inverse();
                let dhinv = derivative.then(|| {
                    let dz = Mat::<c64>::from_fn(n, n, |i, j| {
                        lambda * (2.0 * self.sys.m[(i, j)]) + self.sys.d[(i, j)]
                    });
                    // d(H⁻¹) = −H⁻¹ dH H⁻¹ with dH = −Aᵀ Zˢ⁻¹ dZ Zˢ⁻¹ B (d/dλ).
                    let y = lu.solve(dz * &x);
                    &hinv * (&atc * y) * &hinv
                });
                Dynamic {
                    hinv,
                    dhinv,
                    x: Some(x),
                }
            })
            .collect()
    }

    /// The AFT of element i at the gap coefficients z: samples of δ, f and
    /// df/dδ, and the coefficients f̂ and r̂ = f̂ − kδ̂.
    fn element_aft(&mut self, i: usize, z: &[f64]) -> ElementAft {
        squeal_core::profile::timed(squeal_core::profile::Stage::Aft, || {
            self.element_aft_untimed(i, z)
        })
    }

    fn element_aft_untimed(&mut self, i: usize, z: &[f64]) -> ElementAft {
        let (ng, nc) = (self.gaps(), self.n_coef);
        let ns = self.aft.n_samples();
        let delta: Vec<f64> = (0..nc).map(|c| z[c * ng + i]).collect();
        let mut delta_s = vec![0.0; ns];
        self.aft.to_samples(&delta, &mut delta_s);
        let e = self.sys.fnl.elements()[i].as_ref();
        let el = &self.elements[i];
        let (f_s, slope_s): (Vec<f64>, Vec<f64>) = delta_s.iter().map(|&d| el.eval(e, d)).unzip();
        let mut fhat = vec![0.0; nc];
        self.aft.to_coefficients(&f_s, &mut fhat);
        let rhat = fhat.iter().zip(&delta).map(|(f, d)| f - el.k_ref * d).collect();
        ElementAft {
            delta_s,
            f_s,
            slope_s,
            fhat,
            rhat,
        }
    }
}

/// One element's AFT (see [`GapProblem::element_aft`]).
struct ElementAft {
    delta_s: Vec<f64>,
    f_s: Vec<f64>,
    slope_s: Vec<f64>,
    fhat: Vec<f64>,
    rhat: Vec<f64>,
}

/// Complex amplitude c = a − i·b of row h ≥ 1 of a scalar's coefficients.
fn amplitude(c: &[f64], h: usize) -> c64 {
    c64::new(c[2 * h - 1], -c[2 * h])
}

impl HarmonicBalance for GapProblem<'_> {
    fn system(&self) -> &SecondOrderSystem {
        self.sys
    }
    fn harmonics(&self) -> &[Vec<i32>] {
        &self.harmonics
    }
    fn block(&self) -> usize {
        self.gaps()
    }
    fn basis(&self) -> &[f64] {
        &self.basis
    }

    fn evaluate_growing(&mut self, z: &[f64], omega: &[f64], sigma: &[f64], jacobian: bool) -> Evaluation {
        let (ng, nc, p) = (self.gaps(), self.n_coef, self.p);
        let big = nc * ng;
        let rows = self.harmonics.len();
        let dynamic = self.dynamic(omega, sigma, jacobian, false);
        // Per element: δ coefficients, r̂ = f̂ − kδ̂ and (with the Jacobian) G − kI.
        let mut rhat = Vec::with_capacity(ng);
        let mut grad: Vec<Vec<f64>> = Vec::new();
        let mut element_io = Vec::with_capacity(ng);
        for i in 0..ng {
            let ElementAft {
                delta_s: ds,
                f_s: fs,
                slope_s: ss,
                fhat,
                rhat: ri,
            } = self.element_aft(i, z);
            rhat.push(ri);
            let k = self.elements[i].k_ref;
            let mut g = Vec::new();
            let mut curvature = Vec::new();
            if jacobian {
                g = vec![0.0; nc * nc];
                squeal_core::profile::timed(squeal_core::profile::Stage::Aft, || {
                    self.aft.galerkin(&ss, &mut g)
                });
                let dmax = ds.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                let hstep = 1e-6 * dmax.max(1e-12);
                let e = self.sys.fnl.elements()[i].as_ref();
                let el = &self.elements[i];
                curvature = ds
                    .iter()
                    .map(|&d| (el.eval(e, d + hstep).1 - el.eval(e, d - hstep).1) / (2.0 * hstep))
                    .collect();
            }
            let el = &self.elements[i];
            element_io.push(ScalarIo {
                dofs: el.dofs.clone(),
                a: el.a.clone(),
                b: el.b.clone(),
                gap: el.gap,
                zpos: vec![i],
                weights: vec![1.0],
                f: fhat,
                dfdz: g.clone(),
                dfdw: if jacobian { vec![0.0; nc * p] } else { Vec::new() },
                delta_s: ds,
                f_s: fs,
                slope_s: ss,
                curvature_s: curvature,
                uses_velocity: false,
            });
            if jacobian {
                for c in 0..nc {
                    g[c * nc + c] -= k;
                }
                grad.push(g);
            }
        }
        // R = H⁻¹(δ̂ − d) + r̂, row by row.
        let mut r = vec![0.0; big];
        let (mut hnorm, mut fnorm) = (0.0f64, 0.0f64);
        for i in 0..ng {
            let mut hd = 0.0;
            for e in 0..ng {
                hd += self.stat.hinv[(i, e)] * (z[e] - self.stat.d[e]);
            }
            r[i] = hd + rhat[i][0];
            hnorm += hd * hd;
        }
        for h in 1..rows {
            let dy = &dynamic[h - 1];
            let (ca, cb) = (2 * h - 1, 2 * h);
            for i in 0..ng {
                let mut hd = c64::new(0.0, 0.0);
                for e in 0..ng {
                    hd += dy.hinv[(i, e)] * c64::new(z[ca * ng + e], -z[cb * ng + e]);
                }
                let v = hd + amplitude(&rhat[i], h);
                r[ca * ng + i] = v.re;
                r[cb * ng + i] = -v.im;
                hnorm += hd.norm_sqr();
            }
        }
        for io in &element_io {
            fnorm += io.f.iter().map(|x| x * x).sum::<f64>();
        }
        let scale = hnorm.max(fnorm).sqrt().max(f64::MIN_POSITIVE);
        let (mut drdz, mut drdw, mut drds) = (None, None, None);
        if jacobian {
            let mut jz = Mat::<f64>::zeros(big, big);
            let mut jw = Mat::<f64>::zeros(big, p);
            let mut js = Mat::<f64>::zeros(big, p);
            // H⁻¹ in real block form, harmonic by harmonic.
            for i in 0..ng {
                for e in 0..ng {
                    jz[(i, e)] = self.stat.hinv[(i, e)];
                    for h in 1..rows {
                        let hc = dynamic[h - 1].hinv[(i, e)];
                        let (ca, cb) = (2 * h - 1, 2 * h);
                        jz[(ca * ng + i, ca * ng + e)] = hc.re;
                        jz[(ca * ng + i, cb * ng + e)] = hc.im;
                        jz[(cb * ng + i, ca * ng + e)] = -hc.im;
                        jz[(cb * ng + i, cb * ng + e)] = hc.re;
                    }
                }
            }
            // G − kI of each element on its own coefficients.
            for (e, ge) in grad.iter().enumerate() {
                for rr in 0..nc {
                    for c in 0..nc {
                        jz[(rr * ng + e, c * ng + e)] += ge[rr * nc + c];
                    }
                }
            }
            for h in 1..rows {
                let dh = dynamic[h - 1].dhinv.as_ref().expect("derivative");
                let (ca, cb) = (2 * h - 1, 2 * h);
                for jf in 0..p {
                    let kj = self.harmonics[h][jf] as f64;
                    if kj == 0.0 {
                        continue;
                    }
                    for i in 0..ng {
                        let mut v = c64::new(0.0, 0.0);
                        for e in 0..ng {
                            v += dh[(i, e)] * c64::new(z[ca * ng + e], -z[cb * ng + e]);
                        }
                        // ∂λ/∂ωⱼ = i·kⱼ, ∂λ/∂σⱼ = |kⱼ|.
                        let dw = c64::new(0.0, kj) * v;
                        jw[(ca * ng + i, jf)] = dw.re;
                        jw[(cb * ng + i, jf)] = -dw.im;
                        js[(ca * ng + i, jf)] = kj.abs() * v.re;
                        js[(cb * ng + i, jf)] = -kj.abs() * v.im;
                    }
                }
            }
            drdz = Some(jz);
            drdw = Some(jw);
            drds = Some(js);
        }
        Evaluation {
            r,
            drdz,
            drdw,
            drds,
            element_io,
            scale,
        }
    }

    fn recover(&mut self, z: &[f64], omega: &[f64]) -> Vec<f64> {
        let (ng, nc) = (self.gaps(), self.n_coef);
        let n = self.sys.dofs();
        let rhat: Vec<Vec<f64>> = (0..ng).map(|i| self.element_aft(i, z).rhat).collect();
        let mut full = vec![0.0; nc * n];
        for d in 0..n {
            let mut v = self.stat.y[d];
            for e in 0..ng {
                v -= self.stat.x[(d, e)] * rhat[e][0];
            }
            full[d] = v;
        }
        let dynamic = self.dynamic(omega, &vec![0.0; self.p], false, true);
        for h in 1..self.harmonics.len() {
            let x = dynamic[h - 1].x.as_ref().expect("recovery");
            for d in 0..n {
                let mut v = c64::new(0.0, 0.0);
                for e in 0..ng {
                    v -= x[(d, e)] * amplitude(&rhat[e], h);
                }
                full[(2 * h - 1) * n + d] = v.re;
                full[2 * h * n + d] = -v.im;
            }
        }
        full
    }

    fn restrict(&self, full: &[f64]) -> Vec<f64> {
        let (ng, nc) = (self.gaps(), self.n_coef);
        let n = self.sys.dofs();
        let mut z = vec![0.0; nc * ng];
        for (i, el) in self.elements.iter().enumerate() {
            for c in 0..nc {
                z[c * ng + i] = el.dofs.iter().zip(&el.a).map(|(&d, a)| a * full[c * n + d]).sum();
            }
            z[i] -= el.gap;
        }
        z
    }
}
