//! The harmonic-balance residual of eq. (17), Λ(ω) z + F̂_nl(z, ω) − F̂_out, with
//! the block dynamic stiffness of eqs. (18)–(19), the nonlinear force
//! coefficients from the hyper-time AFT of eq. (23), and its analytic Jacobian
//! with respect to the coefficients and the fundamental frequencies.
//!
//! Layout: z holds the coefficients as n_coef blocks of n dofs,
//! z[c·n + dof], with c = 0 the constant, c = 2r − 1 the cosine and c = 2r the
//! sine of harmonic r (eq. 20). The unknown vector is x = [z; ω].

use faer::Mat;

use faer::c64;

use super::aft::Aft;
use super::condense::{condensed_harmonic, Partition};
use super::problem::{fundamental_row, row_frequencies, Evaluation, HarmonicBalance, ScalarIo};
use squeal_core::harmonics::harmonic_set;
use squeal_core::nonlinear::ForceElement;
use squeal_core::SecondOrderSystem;

/// The harmonic-balance problem of a system on a harmonic set.
pub struct HbProblem<'a> {
    pub sys: &'a SecondOrderSystem,
    /// Kept (unknown) and condensed (linear) dofs.
    pub part: Partition,
    /// Global dof → position among the kept dofs.
    pos: Vec<Option<usize>>,
    pub harmonics: Vec<Vec<i32>>,
    pub p: usize,
    pub n: usize,
    pub n_coef: usize,
    aft: Aft,
    /// ∂/∂τⱼ on one scalar's coefficients: row-major n_coef × n_coef, per j.
    dtau: Vec<Vec<f64>>,
    /// E: the value of coefficient function c at sample s, row-major Ns × n_coef.
    pub basis: Vec<f64>,
}

impl<'a> HbProblem<'a> {
    /// The problem for `p` fundamentals and order `nh`, with `n_tau` samples per
    /// torus axis, on all dofs.
    pub fn new(sys: &'a SecondOrderSystem, p: usize, nh: usize, n_tau: usize) -> Self {
        Self::condensed(sys, p, nh, n_tau, Partition::full(sys.dofs()))
    }

    /// The problem condensed onto `part.kept` (eqs. 32–36). Every dof of every
    /// nonlinear element must be kept.
    pub fn condensed(sys: &'a SecondOrderSystem, p: usize, nh: usize, n_tau: usize, part: Partition) -> Self {
        let mut pos = vec![None; sys.dofs()];
        for (i, &d) in part.kept.iter().enumerate() {
            pos[d] = Some(i);
        }
        assert!(
            sys.fnl
                .elements()
                .iter()
                .all(|e| e.dofs().iter().all(|&d| pos[d].is_some())),
            "every dof of a nonlinear element must be kept"
        );
        let harmonics = harmonic_set(p, nh);
        let n_coef = 2 * harmonics.len() - 1;
        let mut aft = Aft::new(&harmonics, n_tau);
        let basis = aft.basis();
        let mut dtau = Vec::new();
        for j in 0..p {
            let mut m = vec![0.0; n_coef * n_coef];
            for (r, k) in harmonics.iter().enumerate().skip(1) {
                let kj = k[j] as f64;
                let (ca, cb) = (2 * r - 1, 2 * r);
                // d/dτⱼ (a cos θ + b sin θ) = kⱼ b cos θ − kⱼ a sin θ.
                m[ca * n_coef + cb] = kj;
                m[cb * n_coef + ca] = -kj;
            }
            dtau.push(m);
        }
        HbProblem {
            sys,
            p,
            n: part.kept.len(),
            n_coef,
            harmonics,
            aft,
            dtau,
            basis,
            part,
            pos,
        }
    }

    /// The coefficients of every dof from the kept ones (eq. 36), in the same
    /// block layout with blocks of all n dofs.
    pub fn recover(&self, z: &[f64], omega: &[f64]) -> Vec<f64> {
        let (nk, nf) = (self.n, self.sys.dofs());
        let w = self.frequencies(omega);
        let mut full = vec![0.0; self.n_coef * nf];
        for h in 0..self.harmonics.len() {
            let (ra, rb) = if h == 0 {
                (0, None)
            } else {
                (2 * h - 1, Some(2 * h))
            };
            for (i, &d) in self.part.kept.iter().enumerate() {
                full[ra * nf + d] = z[ra * nk + i];
                if let Some(rb) = rb {
                    full[rb * nf + d] = z[rb * nk + i];
                }
            }
            if self.part.linear.is_empty() {
                continue;
            }
            let ch = condensed_harmonic(
                self.sys,
                &self.part,
                c64::new(0.0, w[h]),
                (h == 0).then_some(&self.sys.f_out[..]),
            );
            for (l, &d) in self.part.linear.iter().enumerate() {
                let mut cl = ch.zf[l];
                for i in 0..nk {
                    cl -= ch.s[(l, i)] * c64::new(z[ra * nk + i], rb.map_or(0.0, |rb| -z[rb * nk + i]));
                }
                full[ra * nf + d] = cl.re;
                if let Some(rb) = rb {
                    full[rb * nf + d] = -cl.im;
                }
            }
        }
        full
    }

    /// Number of coefficient unknowns N = n_coef·n.
    pub fn len(&self) -> usize {
        self.n_coef * self.n
    }

    /// Whether the problem has no unknowns.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Row index in z of harmonic `r` (0 = constant), cosine or sine part.
    pub fn coef_index(r: usize, sine: bool) -> usize {
        super::problem::coef_index(r, sine)
    }

    /// The row of harmonic eⱼ (the first harmonic of fundamental j).
    pub fn fundamental_row(&self, j: usize) -> usize {
        fundamental_row(&self.harmonics, j)
    }

    /// k·ω of each harmonic row.
    fn frequencies(&self, omega: &[f64]) -> Vec<f64> {
        row_frequencies(&self.harmonics, omega)
    }

    /// Velocity coefficients of one scalar: Σⱼ ωⱼ ∂/∂τⱼ.
    fn velocity(&self, c: &[f64], omega: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for j in 0..self.p {
            let m = &self.dtau[j];
            for r in 0..self.n_coef {
                let row = &m[r * self.n_coef..(r + 1) * self.n_coef];
                out[r] += omega[j] * row.iter().zip(c).map(|(a, b)| a * b).sum::<f64>();
            }
        }
    }

    /// The derivative operator Σⱼ ωⱼ ∂/∂τⱼ as a row-major matrix.
    fn velocity_matrix(&self, omega: &[f64]) -> Vec<f64> {
        let mut m = vec![0.0; self.n_coef * self.n_coef];
        for j in 0..self.p {
            for (x, d) in m.iter_mut().zip(&self.dtau[j]) {
                *x += omega[j] * d;
            }
        }
        m
    }

    /// R(z, ω) and, with `jacobian`, ∂R/∂z and ∂R/∂ω.
    pub fn evaluate(&mut self, z: &[f64], omega: &[f64], jacobian: bool) -> Evaluation {
        self.evaluate_growing(z, omega, &vec![0.0; self.p], jacobian)
    }

    /// R with growth rates σ (see [`super::amplitude_control`]): harmonic k has
    /// the exponent λ_k = Σⱼ(|kⱼ|σⱼ + i·kⱼωⱼ); with the Jacobian, `drds` holds
    /// ∂R/∂σ. σ = 0 is eq. (17).
    pub fn evaluate_growing(
        &mut self,
        z: &[f64],
        omega: &[f64],
        sigma: &[f64],
        jacobian: bool,
    ) -> Evaluation {
        let (n, nc) = (self.n, self.n_coef);
        let big = self.len();
        let sys = self.sys;
        let w = self.frequencies(omega);
        let growth = super::problem::row_growth(&self.harmonics, sigma);
        let mut r = vec![0.0; big];
        let mut drdz = jacobian.then(|| Mat::<f64>::zeros(big, big));
        let mut drdw = jacobian.then(|| Mat::<f64>::zeros(big, self.p));
        let mut drds = jacobian.then(|| Mat::<f64>::zeros(big, self.p));
        // Linear part per harmonic through the (condensed) complex dynamic
        // stiffness: c = a − i·b, R_cos = Re(Z̃c), R_sin = −Im(Z̃c).
        let mut lin_norm = 0.0f64;
        let kept = &self.part.kept;
        for h in 0..self.harmonics.len() {
            let wk = w[h];
            let ch = condensed_harmonic(
                sys,
                &self.part,
                c64::new(growth[h], wk),
                (h == 0).then_some(&sys.f_out[..]),
            );
            let (ra, rb) = if h == 0 {
                (0, None)
            } else {
                (2 * h - 1, Some(2 * h))
            };
            let c: Vec<c64> = (0..n)
                .map(|i| c64::new(z[ra * n + i], rb.map_or(0.0, |rb| -z[rb * n + i])))
                .collect();
            for i in 0..n {
                let mut zc = c64::new(0.0, 0.0);
                let (mut kz, mut mz) = (0.0, 0.0);
                for j in 0..n {
                    zc += ch.z[(i, j)] * c[j];
                    // Term sizes for the scale (the sum vanishes at resonance).
                    kz += sys.k[(kept[i], kept[j])] * c[j].norm();
                    mz += wk * wk * sys.m[(kept[i], kept[j])] * c[j].norm();
                }
                lin_norm += kz * kz + mz * mz;
                r[ra * n + i] = zc.re - ch.f[i].re;
                if let Some(rb) = rb {
                    r[rb * n + i] = -zc.im + ch.f[i].im;
                }
            }
            if let (Some(jz), Some(jw)) = (drdz.as_mut(), drdw.as_mut()) {
                for i in 0..n {
                    for j in 0..n {
                        let zz = ch.z[(i, j)];
                        jz[(ra * n + i, ra * n + j)] = zz.re;
                        if let Some(rb) = rb {
                            jz[(ra * n + i, rb * n + j)] = zz.im;
                            jz[(rb * n + i, ra * n + j)] = -zz.im;
                            jz[(rb * n + i, rb * n + j)] = zz.re;
                        }
                    }
                }
                if h > 0 {
                    let rb = 2 * h;
                    let js = drds.as_mut().expect("with the Jacobian");
                    for jf in 0..self.p {
                        let kj = self.harmonics[h][jf] as f64;
                        if kj == 0.0 {
                            continue;
                        }
                        for i in 0..n {
                            // dZ/dλ·c; ∂λ/∂ωⱼ = i·kⱼ, ∂λ/∂σⱼ = |kⱼ|.
                            let mut dzc = c64::new(0.0, 0.0);
                            for j in 0..n {
                                dzc += ch.dz[(i, j)] * c[j];
                            }
                            let dw = c64::new(0.0, kj) * dzc;
                            jw[(ra * n + i, jf)] = dw.re;
                            jw[(rb * n + i, jf)] = -dw.im;
                            js[(ra * n + i, jf)] = kj.abs() * dzc.re;
                            js[(rb * n + i, jf)] = -kj.abs() * dzc.im;
                        }
                    }
                }
            }
        }
        // Nonlinear forces through the AFT, element by element.
        let ns = self.aft.n_samples();
        let vmat = jacobian.then(|| self.velocity_matrix(omega));
        let mut fnl_norm = 0.0f64;
        let mut element_io = Vec::new();
        let elements: Vec<&dyn ForceElement> = sys.fnl.elements().iter().map(|e| e.as_ref()).collect();
        for e in elements {
            let d = e.dofs().to_vec();
            let m = d.len();
            let uses_v = e.uses_velocity();
            // Local coefficients and samples.
            let mut us = vec![vec![0.0; ns]; m];
            let mut vs = vec![vec![0.0; ns]; m];
            let mut cbuf = vec![0.0; nc];
            let mut vbuf = vec![0.0; nc];
            let mut local_coef = vec![vec![0.0; nc]; m];
            let zp: Vec<usize> = d.iter().map(|&g| self.pos[g].expect("kept")).collect();
            for (l, &g) in zp.iter().enumerate() {
                for c in 0..nc {
                    cbuf[c] = z[c * n + g];
                }
                local_coef[l].copy_from_slice(&cbuf);
                self.aft.to_samples(&cbuf, &mut us[l]);
                if uses_v {
                    self.velocity(&cbuf, omega, &mut vbuf);
                    self.aft.to_samples(&vbuf, &mut vs[l]);
                }
            }
            // Sample the law.
            let mut fs = vec![vec![0.0; ns]; m];
            let mut ku = vec![vec![vec![0.0; ns]; m]; m];
            let mut kv = vec![vec![vec![0.0; ns]; m]; m];
            let (mut ul, mut vl, mut fl) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
            let (mut dfdu, mut dfdv) = (vec![0.0; m * m], vec![0.0; m * m]);
            for s in 0..ns {
                for l in 0..m {
                    ul[l] = us[l][s];
                    vl[l] = vs[l][s];
                }
                e.tangent(&ul, &vl, &mut fl, &mut dfdu, &mut dfdv);
                for a in 0..m {
                    fs[a][s] = fl[a];
                    for b in 0..m {
                        ku[a][b][s] = dfdu[a * m + b];
                        kv[a][b][s] = dfdv[a * m + b];
                    }
                }
            }
            // Scalar structure: a contact's gap, or a one-dof element's own dof.
            let (sa, sb, sgap) = match e.scalar_gap() {
                Some(g) => (g.a, g.b, g.gap),
                None => {
                    let unit: Vec<f64> = (0..m).map(|l| if l == 0 { 1.0 } else { 0.0 }).collect();
                    (unit.clone(), unit, 0.0)
                }
            };
            let lstar = (0..m).find(|&l| sb[l] != 0.0).unwrap_or(0);
            let mut io = ScalarIo {
                dofs: d.clone(),
                zpos: zp.clone(),
                weights: sa.clone(),
                a: sa,
                b: sb.clone(),
                gap: sgap,
                f: Vec::new(),
                dfdz: Vec::new(),
                dfdw: Vec::new(),
                delta_s: Vec::new(),
                f_s: Vec::new(),
                slope_s: Vec::new(),
                curvature_s: Vec::new(),
                uses_velocity: uses_v,
            };
            if jacobian {
                io.dfdz = vec![0.0; nc * m * nc];
                io.dfdw = vec![0.0; nc * self.p];
            }
            let mut fcoef = vec![vec![0.0; nc]; m];
            for a in 0..m {
                self.aft.to_coefficients(&fs[a], &mut fcoef[a]);
                for c in 0..nc {
                    r[c * n + zp[a]] += fcoef[a][c];
                    fnl_norm += fcoef[a][c] * fcoef[a][c];
                }
            }
            if let (Some(jz), Some(jw), Some(vm)) = (drdz.as_mut(), drdw.as_mut(), vmat.as_ref()) {
                let mut g = vec![0.0; nc * nc];
                let mut gv = vec![0.0; nc * nc];
                for a in 0..m {
                    for b in 0..m {
                        let any_u = ku[a][b].iter().any(|&x| x != 0.0);
                        let any_v = uses_v && kv[a][b].iter().any(|&x| x != 0.0);
                        if any_u {
                            self.aft.galerkin(&ku[a][b], &mut g);
                            for rr in 0..nc {
                                for cc in 0..nc {
                                    jz[(rr * n + zp[a], cc * n + zp[b])] += g[rr * nc + cc];
                                    if a == lstar {
                                        io.dfdz[rr * m * nc + b * nc + cc] += g[rr * nc + cc] / sb[a];
                                    }
                                }
                            }
                        }
                        if any_v {
                            // ∂F̂/∂v̂ · ∂v̂/∂ẑ with v̂ = V(ω) ẑ; ∂F̂/∂ωⱼ = G_v T_j ẑ.
                            self.aft.galerkin(&kv[a][b], &mut gv);
                            for rr in 0..nc {
                                for cc in 0..nc {
                                    let mut acc = 0.0;
                                    for q in 0..nc {
                                        acc += gv[rr * nc + q] * vm[q * nc + cc];
                                    }
                                    jz[(rr * n + zp[a], cc * n + zp[b])] += acc;
                                    if a == lstar {
                                        io.dfdz[rr * m * nc + b * nc + cc] += acc / sb[a];
                                    }
                                }
                            }
                            for jf in 0..self.p {
                                let t = &self.dtau[jf];
                                for rr in 0..nc {
                                    let mut acc = 0.0;
                                    for q in 0..nc {
                                        let tz: f64 =
                                            (0..nc).map(|cc| t[q * nc + cc] * local_coef[b][cc]).sum();
                                        acc += gv[rr * nc + q] * tz;
                                    }
                                    jw[(rr * n + zp[a], jf)] += acc;
                                    if a == lstar {
                                        io.dfdw[rr * self.p + jf] += acc / sb[a];
                                    }
                                }
                            }
                        }
                    }
                }
            }
            io.f = fcoef[lstar].iter().map(|x| x / sb[lstar]).collect();
            let lin = (0..m).find(|&l| io.a[l] != 0.0).unwrap_or(0);
            io.delta_s = (0..ns)
                .map(|s| (0..m).map(|l| io.a[l] * us[l][s]).sum::<f64>() - io.gap)
                .collect();
            io.f_s = fs[lstar].iter().map(|x| x / sb[lstar]).collect();
            io.slope_s = ku[lstar][lin]
                .iter()
                .map(|x| x / (sb[lstar] * io.a[lin]))
                .collect();
            if jacobian {
                // Shift δ by ±h along a (δ changes by h when u moves by h·a/|a|²).
                let a2: f64 = io.a.iter().map(|x| x * x).sum();
                let dmax = io.delta_s.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                let h = 1e-6 * dmax.max(1e-12);
                io.curvature_s = (0..ns)
                    .map(|s| {
                        let mut sl = [0.0; 2];
                        for (k, sign) in [1.0, -1.0].iter().enumerate() {
                            for l in 0..m {
                                ul[l] = us[l][s] + sign * h * io.a[l] / a2;
                                vl[l] = vs[l][s];
                            }
                            e.tangent(&ul, &vl, &mut fl, &mut dfdu, &mut dfdv);
                            sl[k] = dfdu[lstar * m + lin] / (sb[lstar] * io.a[lin]);
                        }
                        (sl[0] - sl[1]) / (2.0 * h)
                    })
                    .collect();
            }
            element_io.push(io);
        }
        let load: f64 = sys.f_out.iter().map(|x| x * x).sum::<f64>().sqrt();
        let scale = load
            .max(lin_norm.sqrt())
            .max(fnl_norm.sqrt())
            .max(f64::MIN_POSITIVE);
        Evaluation {
            r,
            drdz,
            drdw,
            drds,
            element_io,
            scale,
        }
    }
}

impl HarmonicBalance for HbProblem<'_> {
    fn system(&self) -> &SecondOrderSystem {
        self.sys
    }
    fn harmonics(&self) -> &[Vec<i32>] {
        &self.harmonics
    }
    fn block(&self) -> usize {
        self.n
    }
    fn basis(&self) -> &[f64] {
        &self.basis
    }
    fn evaluate_growing(&mut self, z: &[f64], omega: &[f64], sigma: &[f64], jacobian: bool) -> Evaluation {
        HbProblem::evaluate_growing(self, z, omega, sigma, jacobian)
    }
    fn recover(&mut self, z: &[f64], omega: &[f64]) -> Vec<f64> {
        HbProblem::recover(self, z, omega)
    }
    fn restrict(&self, full: &[f64]) -> Vec<f64> {
        let nf = self.sys.dofs();
        let mut z = vec![0.0; self.len()];
        for c in 0..self.n_coef {
            for (i, &d) in self.part.kept.iter().enumerate() {
                z[c * self.n + i] = full[c * nf + d];
            }
        }
        z
    }
}
