//! Hyper-time Alternating Frequency–Time transform (paper §4.2, eq. 23) for one scalar signal on the
//! p-torus:  z̃ --IFFTᵖ--> x(τ) --f--> f(x(τ)) --FFTᵖ--> f̃.
//!
//! Coefficient layout (eqs. 20–22, per scalar): `c = [a_0, a_1, b_1, …, a_Nc, b_Nc]` with
//! `x(τ) = a_0 + Σ_{r≥1} a_r cos(k_r·τ) + b_r sin(k_r·τ)`, `τ ∈ [0, 2π)ᵖ`, where `k_r` is row `r` of the
//! harmonic set passed to [`Aft::new`] (row 0 is the zero vector).
//!
//! The sample grid is `τ_m = 2π m / n_tau` on every axis, `n_tau^p` points stored row-major (last
//! axis fastest). A harmonic `k` is stored in the complex spectrum at the bin `k mod n_tau` (per
//! axis) with amplitude `(a − i b)/2`, and its conjugate at `−k mod n_tau`, because
//! `a cos θ + b sin θ = Re((a − i b) e^{iθ})`.
//!
//! Costs (no benchmarks, just counts; `Ns = n_tau^p` samples): [`Aft::to_samples`] and
//! [`Aft::to_coefficients`] are one p-dimensional complex FFT each, O(Ns log Ns);
//! [`Aft::galerkin`] is one FFT of the gain plus O(p) lookups per matrix entry, i.e.
//! O(Ns log Ns + p·n_coef²) instead of the O(Ns·n_coef²) of forming `P·diag(g)·E` directly.
//! [`Aft::derivative`] and [`Aft::derivative_tau`] are O(p·n_coef) and need no transform.
//!
//! Scratch: all buffers (spectrum, transpose buffer, FFT scratch) live inside [`Aft`] and are sized
//! in [`Aft::new`]; the transform methods take `&mut self` and never allocate. For parallel use,
//! clone one `Aft` per thread (clones share the FFT plans).

use std::fmt;
use std::sync::Arc;

use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};

/// Hyper-time AFT of one scalar signal for a fixed harmonic set and sample grid; see the module
/// documentation for the coefficient layout, grid, costs and scratch policy.
#[derive(Clone)]
pub struct Aft {
    p: usize,
    n_tau: usize,
    n_samples: usize,
    /// Harmonic vectors, flattened: `k_r` is `harm[r*p..(r+1)*p]`, r = 0..=Nc.
    harm: Vec<i32>,
    /// Spectrum bin of `k_r mod n_tau` / `−k_r mod n_tau`.
    pos: Vec<usize>,
    neg: Vec<usize>,
    fwd: Arc<dyn Fft<f64>>,
    inv: Arc<dyn Fft<f64>>,
    buf: Vec<Complex64>,
    work: Vec<Complex64>,
    scratch: Vec<Complex64>,
}

impl fmt::Debug for Aft {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Aft")
            .field("p", &self.p)
            .field("n_tau", &self.n_tau)
            .field("n_samples", &self.n_samples)
            .field("n_coef", &self.n_coef())
            .finish()
    }
}

impl Aft {
    /// `harmonics`: the harmonic set (row 0 = zero vector, then one of each ±k pair),
    /// p = `harmonics[0].len()`; `n_tau` samples per torus axis.
    ///
    /// # Panics
    /// If the set is empty, p = 0, rows have different lengths, row 0 is not zero, two rows map to
    /// the same or opposite harmonic, or `n_tau < 2·max|k_j| + 1` (the grid could not represent the
    /// set, so the round trip would not be the identity).
    pub fn new(harmonics: &[Vec<i32>], n_tau: usize) -> Self {
        assert!(
            !harmonics.is_empty(),
            "Aft::new: empty harmonic set (row 0 must be the zero vector)"
        );
        let p = harmonics[0].len();
        assert!(
            p >= 1,
            "Aft::new: harmonic vectors must have at least one component (p ≥ 1)"
        );
        for (r, k) in harmonics.iter().enumerate() {
            assert_eq!(
                k.len(),
                p,
                "Aft::new: harmonic {r} has {} components, expected p = {p}",
                k.len()
            );
        }
        assert!(
            harmonics[0].iter().all(|&x| x == 0),
            "Aft::new: row 0 of the harmonic set must be the zero vector, got {:?}",
            harmonics[0]
        );
        let kmax = harmonics
            .iter()
            .flatten()
            .map(|x| x.unsigned_abs() as usize)
            .max()
            .unwrap_or(0);
        assert!(
            n_tau > 2 * kmax,
            "Aft::new: n_tau = {n_tau} samples per axis is too few for max|k_j| = {kmax}; \
             need n_tau ≥ 2·max|k_j| + 1 = {}",
            2 * kmax + 1
        );
        let n_samples = u32::try_from(p)
            .ok()
            .and_then(|pp| n_tau.checked_pow(pp))
            .unwrap_or_else(|| panic!("Aft::new: n_tau^p = {n_tau}^{p} samples overflows usize"));

        let harm: Vec<i32> = harmonics.iter().flatten().copied().collect();
        let bin = |k: &[i32], sign: i32| -> usize {
            k.iter().fold(0usize, |acc, &kj| {
                acc * n_tau + (sign * kj).rem_euclid(n_tau as i32) as usize
            })
        };
        let pos: Vec<usize> = harmonics.iter().map(|k| bin(k, 1)).collect();
        let neg: Vec<usize> = harmonics.iter().map(|k| bin(k, -1)).collect();
        // Every bin must belong to exactly one (harmonic, sign): otherwise the projection would mix
        // two coefficients (duplicate rows, or both k and −k present).
        let mut used: Vec<usize> = pos.iter().chain(&neg[1..]).copied().collect();
        used.sort_unstable();
        for w in used.windows(2) {
            assert!(
                w[0] != w[1],
                "Aft::new: the harmonic set contains a repeated harmonic or both k and −k \
                 (row 0 must be the only zero vector)"
            );
        }

        let mut planner = FftPlanner::<f64>::new();
        let fwd = planner.plan_fft_forward(n_tau);
        let inv = planner.plan_fft_inverse(n_tau);
        let scratch_len = fwd.get_inplace_scratch_len().max(inv.get_inplace_scratch_len());
        let zero = Complex64::new(0.0, 0.0);
        Aft {
            p,
            n_tau,
            n_samples,
            harm,
            pos,
            neg,
            fwd,
            inv,
            buf: vec![zero; n_samples],
            work: vec![zero; n_samples],
            scratch: vec![zero; scratch_len],
        }
    }

    /// Number of fundamental frequencies (torus dimension).
    pub fn p(&self) -> usize {
        self.p
    }

    /// Samples per torus axis.
    pub fn n_tau(&self) -> usize {
        self.n_tau
    }

    /// Coefficients of one scalar signal, 2·Nc + 1.
    pub fn n_coef(&self) -> usize {
        2 * self.pos.len() - 1
    }

    /// Number of grid samples, n_tau^p.
    pub fn n_samples(&self) -> usize {
        self.n_samples
    }

    /// E, row-major n_samples × n_coef: the value of coefficient function c at
    /// sample s (the samples of each unit coefficient vector).
    pub fn basis(&mut self) -> Vec<f64> {
        let (ns, nc) = (self.n_samples(), self.n_coef());
        let mut basis = vec![0.0; ns * nc];
        let (mut unit, mut col) = (vec![0.0; nc], vec![0.0; ns]);
        for c in 0..nc {
            unit.fill(0.0);
            unit[c] = 1.0;
            self.to_samples(&unit, &mut col);
            for s in 0..ns {
                basis[s * nc + c] = col[s];
            }
        }
        basis
    }

    /// Coefficients → samples (inverse p-D FFT, eq. 23 left arrow). `c.len() == n_coef()`,
    /// `x.len() == n_samples()`, samples ordered as in [`Aft::tau`].
    pub fn to_samples(&mut self, c: &[f64], x: &mut [f64]) {
        assert_eq!(c.len(), self.n_coef(), "Aft::to_samples: coefficient length");
        assert_eq!(x.len(), self.n_samples, "Aft::to_samples: sample length");
        self.buf.fill(Complex64::new(0.0, 0.0));
        self.buf[self.pos[0]] = Complex64::new(c[0], 0.0);
        for r in 1..self.pos.len() {
            let z = Complex64::new(0.5 * c[2 * r - 1], -0.5 * c[2 * r]);
            self.buf[self.pos[r]] = z;
            self.buf[self.neg[r]] = z.conj();
        }
        fft_nd(
            &mut self.buf,
            &mut self.work,
            &mut self.scratch,
            self.inv.as_ref(),
            self.n_tau,
        );
        for (xm, z) in x.iter_mut().zip(&self.buf) {
            *xm = z.re;
        }
    }

    /// Samples → coefficients: forward p-D FFT and projection on the harmonic set (components
    /// outside the set, including aliases of higher harmonics, are discarded).
    pub fn to_coefficients(&mut self, x: &[f64], c: &mut [f64]) {
        assert_eq!(x.len(), self.n_samples, "Aft::to_coefficients: sample length");
        assert_eq!(c.len(), self.n_coef(), "Aft::to_coefficients: coefficient length");
        for (z, &xm) in self.buf.iter_mut().zip(x) {
            *z = Complex64::new(xm, 0.0);
        }
        fft_nd(
            &mut self.buf,
            &mut self.work,
            &mut self.scratch,
            self.fwd.as_ref(),
            self.n_tau,
        );
        let s = 1.0 / self.n_samples as f64;
        c[0] = self.buf[self.pos[0]].re * s;
        for r in 1..self.pos.len() {
            let z = self.buf[self.pos[r]];
            c[2 * r - 1] = 2.0 * s * z.re;
            c[2 * r] = -2.0 * s * z.im;
        }
    }

    /// Coefficients of ∂x/∂t = Σ_j ω_j ∂x/∂τ_j (τ = ω t, eq. 12): for each harmonic,
    /// `a' = (k·ω) b`, `b' = −(k·ω) a`; the constant term vanishes.
    pub fn derivative(&self, c: &[f64], omega: &[f64], dc: &mut [f64]) {
        assert_eq!(omega.len(), self.p, "Aft::derivative: omega must have p entries");
        self.scaled_derivative(c, dc, |k| {
            k.iter().zip(omega).map(|(&kj, &wj)| kj as f64 * wj).sum()
        });
    }

    /// ∂(derivative)/∂ω_j applied to `c`: the coefficients of ∂x/∂τ_j (`a' = k_j b`, `b' = −k_j a`).
    pub fn derivative_tau(&self, c: &[f64], j: usize, dc: &mut [f64]) {
        assert!(
            j < self.p,
            "Aft::derivative_tau: axis {j} out of range (p = {})",
            self.p
        );
        self.scaled_derivative(c, dc, |k| k[j] as f64);
    }

    fn scaled_derivative(&self, c: &[f64], dc: &mut [f64], freq: impl Fn(&[i32]) -> f64) {
        assert_eq!(c.len(), self.n_coef(), "Aft derivative: coefficient length");
        assert_eq!(dc.len(), self.n_coef(), "Aft derivative: output length");
        dc[0] = 0.0;
        for r in 1..self.pos.len() {
            let w = freq(&self.harm[r * self.p..(r + 1) * self.p]);
            let (a, b) = (c[2 * r - 1], c[2 * r]);
            dc[2 * r - 1] = w * b;
            dc[2 * r] = -w * a;
        }
    }

    /// Galerkin matrix `G = P·diag(g)·E` of a sampled pointwise gain `g` (`g.len() == n_samples()`),
    /// written row-major into `g_out` (n_coef × n_coef); `E` is [`Aft::to_samples`] and `P` is
    /// [`Aft::to_coefficients`] as matrices. For y = f(x) sampled pointwise, ∂ŷ/∂x̂ = G(f'(x(τ))).
    ///
    /// Assembled from ĝ = FFTᵖ(g)/Ns at the bins k_r ± k_s (reduced mod n_tau per axis, which is
    /// exactly the aliasing of the grid sums) by the product-to-sum identities, so it equals the
    /// direct product to rounding.
    pub fn galerkin(&mut self, g: &[f64], g_out: &mut [f64]) {
        let nc = self.n_coef();
        assert_eq!(g.len(), self.n_samples, "Aft::galerkin: gain length");
        assert_eq!(
            g_out.len(),
            nc * nc,
            "Aft::galerkin: output must be n_coef × n_coef"
        );
        for (z, &gm) in self.buf.iter_mut().zip(g) {
            *z = Complex64::new(gm, 0.0);
        }
        fft_nd(
            &mut self.buf,
            &mut self.work,
            &mut self.scratch,
            self.fwd.as_ref(),
            self.n_tau,
        );
        let (p, n) = (self.p, self.n_tau as i32);
        let s = 1.0 / self.n_samples as f64;
        let spec = &self.buf;
        // (1/Ns) Σ_m g_m cos(q·τ_m) = C(q), (1/Ns) Σ_m g_m sin(q·τ_m) = S(q), q = k_r + σ k_s.
        let cs = |kr: &[i32], ks: &[i32], sigma: i32| -> (f64, f64) {
            let idx = kr.iter().zip(ks).fold(0usize, |acc, (&a, &b)| {
                acc * n as usize + (a + sigma * b).rem_euclid(n) as usize
            });
            let z = spec[idx];
            (z.re * s, -z.im * s)
        };
        let nh = self.pos.len();
        for r in 0..nh {
            let kr = &self.harm[r * p..(r + 1) * p];
            // Row weight of P: 1 for the constant, 2 for cos/sin rows; half of it from product-to-sum.
            let h = if r == 0 { 0.5 } else { 1.0 };
            let rc = if r == 0 { 0 } else { 2 * r - 1 };
            for q in 0..nh {
                let ks = &self.harm[q * p..(q + 1) * p];
                let (cp, sp) = cs(kr, ks, 1); // k_r + k_s
                let (cm, sm) = cs(kr, ks, -1); // k_r − k_s
                let qc = if q == 0 { 0 } else { 2 * q - 1 };
                // cos·cos = [cos(−) + cos(+)]/2, cos·sin = [sin(+) − sin(−)]/2
                g_out[rc * nc + qc] = h * (cm + cp);
                if q > 0 {
                    g_out[rc * nc + 2 * q] = h * (sp - sm);
                }
                if r > 0 {
                    // sin·cos = [sin(+) + sin(−)]/2, sin·sin = [cos(−) − cos(+)]/2
                    g_out[2 * r * nc + qc] = h * (sp + sm);
                    if q > 0 {
                        g_out[2 * r * nc + 2 * q] = h * (cm - cp);
                    }
                }
            }
        }
    }

    /// Torus coordinates of grid point `m`: τ_j = 2π m_j / n_tau with `m` row-major (last axis
    /// fastest), the order of the sample slices of [`Aft::to_samples`].
    pub fn tau(&self, m: usize) -> Vec<f64> {
        assert!(
            m < self.n_samples,
            "Aft::tau: sample {m} out of range ({})",
            self.n_samples
        );
        let mut out = vec![0.0; self.p];
        let mut rest = m;
        for t in out.iter_mut().rev() {
            *t = 2.0 * std::f64::consts::PI * (rest % self.n_tau) as f64 / self.n_tau as f64;
            rest /= self.n_tau;
        }
        out
    }
}

/// In-place p-dimensional FFT of the row-major `n^p` array `buf` (p implied by its length), one
/// axis at a time. The last axis is contiguous; for the others each block of `n` hyper-rows is
/// transposed into `work` so that its lines become contiguous, transformed in one batched call and
/// transposed back.
pub(crate) fn fft_nd(
    buf: &mut [Complex64],
    work: &mut [Complex64],
    scratch: &mut [Complex64],
    fft: &dyn Fft<f64>,
    n: usize,
) {
    if n == 1 {
        return;
    }
    let total = buf.len();
    fft.process_with_scratch(buf, scratch);
    let mut stride = n;
    while stride < total {
        let block = n * stride;
        for (bc, wc) in buf.chunks_exact_mut(block).zip(work.chunks_exact_mut(block)) {
            for t in 0..n {
                for i in 0..stride {
                    wc[i * n + t] = bc[t * stride + i];
                }
            }
            fft.process_with_scratch(wc, scratch);
            for t in 0..n {
                for i in 0..stride {
                    bc[t * stride + i] = wc[i * n + t];
                }
            }
        }
        stride = block;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Local copy of the eq. (14) rule (Σ|k_j| ≤ Nh, one of each ±k pair, zero first), in an order
    /// different from `harmonic_set` on purpose: `Aft` must not depend on the ordering.
    fn hset(p: usize, nh: usize) -> Vec<Vec<i32>> {
        let nh = nh as i32;
        let mut out = vec![vec![0; p]];
        let mut k = vec![-nh; p];
        loop {
            let order: i32 = k.iter().map(|x| x.abs()).sum();
            if order <= nh && k.iter().copied().find(|&x| x != 0).is_some_and(|f| f > 0) {
                out.push(k.clone());
            }
            let mut d = p;
            loop {
                if d == 0 {
                    return out;
                }
                d -= 1;
                k[d] += 1;
                if k[d] <= nh {
                    break;
                }
                k[d] = -nh;
            }
        }
    }

    /// Deterministic pseudo-random numbers in [−1, 1).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        }
        fn vec(&mut self, n: usize) -> Vec<f64> {
            (0..n).map(|_| self.next()).collect()
        }
    }

    /// Direct evaluation of the truncated series at an arbitrary τ.
    fn eval(h: &[Vec<i32>], c: &[f64], tau: &[f64]) -> f64 {
        let mut x = c[0];
        for (r, k) in h.iter().enumerate().skip(1) {
            let th: f64 = k.iter().zip(tau).map(|(&kj, &tj)| kj as f64 * tj).sum();
            x += c[2 * r - 1] * th.cos() + c[2 * r] * th.sin();
        }
        x
    }

    fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
        assert_eq!(a.len(), b.len());
        a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
    }

    /// The naive oracle: basis values ψ_r(τ_m), then G[i][j] = w_i/Ns Σ_m ψ_i g_m ψ_j.
    fn galerkin_naive(aft: &Aft, h: &[Vec<i32>], g: &[f64]) -> Vec<f64> {
        let nc = aft.n_coef();
        let ns = aft.n_samples();
        let basis: Vec<Vec<f64>> = (0..ns)
            .map(|m| {
                let tau = aft.tau(m);
                let mut v = vec![1.0; nc];
                for (r, k) in h.iter().enumerate().skip(1) {
                    let th: f64 = k.iter().zip(&tau).map(|(&kj, &tj)| kj as f64 * tj).sum();
                    v[2 * r - 1] = th.cos();
                    v[2 * r] = th.sin();
                }
                v
            })
            .collect();
        let mut out = vec![0.0; nc * nc];
        for i in 0..nc {
            let w = if i == 0 { 1.0 } else { 2.0 } / ns as f64;
            for j in 0..nc {
                out[i * nc + j] = w * (0..ns).map(|m| basis[m][i] * g[m] * basis[m][j]).sum::<f64>();
            }
        }
        out
    }

    #[test]
    fn round_trip_p1_p2_p3() {
        let mut rng = Lcg(1);
        for (p, nhs) in [
            (1usize, &[0usize, 1, 2, 5, 8][..]),
            (2, &[1, 2, 3, 5]),
            (3, &[1, 2, 3]),
        ] {
            for &nh in nhs {
                let h = hset(p, nh);
                for n_tau in [2 * nh + 1, 2 * nh + 2, 4 * nh + 3] {
                    let mut aft = Aft::new(&h, n_tau);
                    assert_eq!(aft.p(), p);
                    assert_eq!(aft.n_coef(), 2 * h.len() - 1);
                    assert_eq!(aft.n_samples(), n_tau.pow(p as u32));
                    let c = rng.vec(aft.n_coef());
                    let mut x = vec![0.0; aft.n_samples()];
                    let mut c2 = vec![0.0; aft.n_coef()];
                    aft.to_samples(&c, &mut x);
                    aft.to_coefficients(&x, &mut c2);
                    let e = max_abs_diff(&c, &c2);
                    assert!(e < 1e-13, "p={p} nh={nh} n_tau={n_tau}: round trip error {e:e}");
                }
            }
        }
    }

    #[test]
    fn samples_match_direct_evaluation_p2() {
        let h = hset(2, 3);
        let mut rng = Lcg(7);
        for n_tau in [7, 8, 12] {
            let mut aft = Aft::new(&h, n_tau);
            let c = rng.vec(aft.n_coef());
            let mut x = vec![0.0; aft.n_samples()];
            aft.to_samples(&c, &mut x);
            for (m, &xm) in x.iter().enumerate() {
                let tau = aft.tau(m);
                // Row-major, last axis fastest.
                assert!((tau[0] - 2.0 * PI * (m / n_tau) as f64 / n_tau as f64).abs() < 1e-15);
                assert!((tau[1] - 2.0 * PI * (m % n_tau) as f64 / n_tau as f64).abs() < 1e-15);
                let d = (xm - eval(&h, &c, &tau)).abs();
                assert!(d < 1e-13, "n_tau={n_tau} m={m}: |Δ| = {d:e}");
            }
        }
    }

    #[test]
    fn single_known_harmonic_p2() {
        // x = 0.5 + 2 cos(τ1 − 2τ2) − 3 sin(τ1 − 2τ2): checks sign conventions and bin placement.
        let h = hset(2, 3);
        let r = h.iter().position(|k| k == &vec![1, -2]).unwrap();
        let mut aft = Aft::new(&h, 9);
        let mut c = vec![0.0; aft.n_coef()];
        c[0] = 0.5;
        c[2 * r - 1] = 2.0;
        c[2 * r] = -3.0;
        let mut x = vec![0.0; aft.n_samples()];
        aft.to_samples(&c, &mut x);
        for (m, &xm) in x.iter().enumerate() {
            let t = aft.tau(m);
            let th = t[0] - 2.0 * t[1];
            assert!((xm - (0.5 + 2.0 * th.cos() - 3.0 * th.sin())).abs() < 1e-13);
        }
        // Forward transform of directly evaluated samples recovers the coefficients.
        let xs: Vec<f64> = (0..aft.n_samples())
            .map(|m| {
                let t = aft.tau(m);
                0.5 + 2.0 * (t[0] - 2.0 * t[1]).cos() - 3.0 * (t[0] - 2.0 * t[1]).sin()
            })
            .collect();
        let mut c2 = vec![0.0; aft.n_coef()];
        aft.to_coefficients(&xs, &mut c2);
        assert!(max_abs_diff(&c, &c2) < 1e-13);
    }

    #[test]
    fn cubic_law_is_exact_on_a_sufficient_grid() {
        // x: p = 2, Nh = 1 (5 coefficients); y = x³ lives in Nh = 3, so n_tau ≥ 3·2·1 + 1 = 7 is
        // alias-free for the projection on the Nh = 3 set.
        let h3 = hset(2, 3);
        let idx = |k: [i32; 2]| h3.iter().position(|v| v[..] == k[..]).unwrap();
        let mut rng = Lcg(11);
        let mut c = vec![0.0; 2 * h3.len() - 1];
        for k in [[0, 0], [1, 0], [0, 1]] {
            let r = idx(k);
            if r == 0 {
                c[0] = rng.next();
            } else {
                c[2 * r - 1] = rng.next();
                c[2 * r] = rng.next();
            }
        }
        // x³ projected on the set `h` with `n_tau` samples per axis (x is synthesised exactly).
        let cubed = |h: &[Vec<i32>], n_tau: usize| {
            let mut aft = Aft::new(h, n_tau);
            let mut x = vec![0.0; aft.n_samples()];
            for (m, xm) in x.iter_mut().enumerate() {
                *xm = eval(&h3, &c, &aft.tau(m));
            }
            let y: Vec<f64> = x.iter().map(|v| v * v * v).collect();
            let mut cy = vec![0.0; aft.n_coef()];
            aft.to_coefficients(&y, &mut cy);
            cy
        };
        let fine = cubed(&h3, 41);
        for n_tau in [7, 8, 10] {
            let e = max_abs_diff(&cubed(&h3, n_tau), &fine);
            assert!(e < 1e-12, "n_tau={n_tau}: {e:e}");
        }
        // Projection on the Nh = 1 set alone: the fine-grid values of its harmonics, and a grid
        // that is too coarse for x³ (n_tau = 3: (3,0) aliases onto (0,0)) must differ.
        let h1 = hset(2, 1);
        let fine1: Vec<f64> = std::iter::once(fine[0])
            .chain(h1[1..].iter().flat_map(|k| {
                let r = idx([k[0], k[1]]);
                [fine[2 * r - 1], fine[2 * r]]
            }))
            .collect();
        for n_tau in [5, 7, 9] {
            let e = max_abs_diff(&cubed(&h1, n_tau), &fine1);
            assert!(e < 1e-12, "Nh = 1 projection, n_tau={n_tau}: {e:e}");
        }
        assert!(max_abs_diff(&cubed(&h1, 3), &fine1) > 1e-3);

        // Analytic expansion for x = A cos τ1 + B cos τ2.
        let (a, b) = (0.7, -1.3);
        let mut cx = vec![0.0; 2 * h3.len() - 1];
        cx[2 * idx([1, 0]) - 1] = a;
        cx[2 * idx([0, 1]) - 1] = b;
        let mut aft = Aft::new(&h3, 7);
        let mut x = vec![0.0; aft.n_samples()];
        aft.to_samples(&cx, &mut x);
        let y: Vec<f64> = x.iter().map(|v| v * v * v).collect();
        let mut cy = vec![0.0; aft.n_coef()];
        aft.to_coefficients(&y, &mut cy);
        let mut expect = vec![0.0; aft.n_coef()];
        let mut put = |k: [i32; 2], v: f64| expect[2 * idx(k) - 1] += v;
        put([1, 0], 0.75 * a * a * a + 1.5 * a * b * b);
        put([3, 0], 0.25 * a * a * a);
        put([0, 1], 0.75 * b * b * b + 1.5 * a * a * b);
        put([0, 3], 0.25 * b * b * b);
        put([2, 1], 0.75 * a * a * b);
        put([2, -1], 0.75 * a * a * b);
        put([1, 2], 0.75 * a * b * b);
        put([1, -2], 0.75 * a * b * b);
        let e = max_abs_diff(&cy, &expect);
        assert!(e < 1e-12, "analytic x³ expansion: {e:e}");
    }

    #[test]
    fn galerkin_equals_naive_product() {
        let mut rng = Lcg(3);
        // Includes minimal grids where k_r ± k_s alias (n_tau = 2Nh + 1) and even n_tau.
        for (p, nh, n_tau) in [
            (1, 4, 9),
            (1, 3, 12),
            (2, 2, 5),
            (2, 3, 8),
            (2, 2, 11),
            (3, 1, 3),
            (3, 2, 6),
        ] {
            let h = hset(p, nh);
            let mut aft = Aft::new(&h, n_tau);
            let g = rng.vec(aft.n_samples());
            let nc = aft.n_coef();
            let mut fast = vec![f64::NAN; nc * nc];
            aft.galerkin(&g, &mut fast);
            let slow = galerkin_naive(&aft, &h, &g);
            let e = max_abs_diff(&fast, &slow);
            assert!(e < 1e-12, "p={p} nh={nh} n_tau={n_tau}: {e:e}");
        }
    }

    #[test]
    fn galerkin_of_constant_gain_is_scaled_identity() {
        let h = hset(2, 2);
        let mut aft = Aft::new(&h, 5);
        let nc = aft.n_coef();
        let mut gm = vec![0.0; nc * nc];
        aft.galerkin(&vec![2.5; aft.n_samples()], &mut gm);
        for i in 0..nc {
            for j in 0..nc {
                let want = if i == j { 2.5 } else { 0.0 };
                assert!(
                    (gm[i * nc + j] - want).abs() < 1e-13,
                    "({i},{j}) = {}",
                    gm[i * nc + j]
                );
            }
        }
    }

    #[test]
    fn galerkin_is_the_jacobian_of_the_aft_map() {
        let f = |x: f64| x * x * x + 0.5 * x.max(0.0).powi(2);
        let df = |x: f64| 3.0 * x * x + x.max(0.0);
        let mut rng = Lcg(5);
        for (p, nh, n_tau) in [(1, 3, 16), (2, 2, 9), (2, 3, 7), (3, 1, 5)] {
            let h = hset(p, nh);
            let mut aft = Aft::new(&h, n_tau);
            let nc = aft.n_coef();
            let ns = aft.n_samples();
            let mut c = rng.vec(nc);
            c[0] += 0.3;
            let mut x = vec![0.0; ns];
            let mut y = vec![0.0; ns];
            let mut cy = vec![0.0; nc];
            let mut map = |aft: &mut Aft, c: &[f64], out: &mut [f64]| {
                aft.to_samples(c, &mut x);
                for (ym, &xm) in y.iter_mut().zip(&x) {
                    *ym = f(xm);
                }
                aft.to_coefficients(&y, out);
            };
            let mut xs = vec![0.0; ns];
            aft.to_samples(&c, &mut xs);
            let g: Vec<f64> = xs.iter().map(|&v| df(v)).collect();
            let mut jac = vec![0.0; nc * nc];
            aft.galerkin(&g, &mut jac);
            let scale = jac.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let hstep = 1e-6;
            let (mut cp, mut cm) = (vec![0.0; nc], vec![0.0; nc]);
            for j in 0..nc {
                let mut c2 = c.clone();
                c2[j] += hstep;
                map(&mut aft, &c2, &mut cp);
                c2[j] -= 2.0 * hstep;
                map(&mut aft, &c2, &mut cm);
                for i in 0..nc {
                    let fd = (cp[i] - cm[i]) / (2.0 * hstep);
                    let e = (fd - jac[i * nc + j]).abs() / scale;
                    assert!(
                        e < 1e-6,
                        "p={p} nh={nh} ({i},{j}): fd {fd} vs G {}",
                        jac[i * nc + j]
                    );
                }
            }
            map(&mut aft, &c, &mut cy);
            assert!(cy.iter().all(|v| v.is_finite()));
        }
    }

    #[test]
    fn derivative_matches_time_finite_difference() {
        let mut rng = Lcg(9);
        for (p, nh, omega) in [
            (1, 4, vec![1.7]),
            (2, 3, vec![1.0, 2.0f64.sqrt()]),
            (3, 2, vec![0.9, 1.3, 2.2]),
        ] {
            let h = hset(p, nh);
            let aft = Aft::new(&h, 2 * nh + 1);
            let c = rng.vec(aft.n_coef());
            let mut dc = vec![0.0; aft.n_coef()];
            aft.derivative(&c, &omega, &mut dc);
            assert_eq!(dc[0], 0.0);
            let xt = |t: f64| {
                let tau: Vec<f64> = omega.iter().map(|w| w * t).collect();
                eval(&h, &c, &tau)
            };
            let ht = 1e-5;
            for &t in &[0.0, 0.37, 2.9, 11.3] {
                let fd = (xt(t + ht) - xt(t - ht)) / (2.0 * ht);
                let tau: Vec<f64> = omega.iter().map(|w| w * t).collect();
                let an = eval(&h, &dc, &tau);
                assert!(
                    (fd - an).abs() < 1e-6 * (1.0 + an.abs()),
                    "p={p} t={t}: fd {fd} vs {an}"
                );
            }
            // derivative_tau: ∂x/∂τ_j, and Σ_j ω_j ∂x/∂τ_j = derivative.
            let mut sum = vec![0.0; aft.n_coef()];
            let mut dj = vec![0.0; aft.n_coef()];
            let tau0: Vec<f64> = (0..p).map(|j| 0.4 + 0.7 * j as f64).collect();
            for (j, w) in omega.iter().enumerate() {
                aft.derivative_tau(&c, j, &mut dj);
                for (s, d) in sum.iter_mut().zip(&dj) {
                    *s += w * d;
                }
                let (mut tp, mut tm) = (tau0.clone(), tau0.clone());
                tp[j] += ht;
                tm[j] -= ht;
                let fd = (eval(&h, &c, &tp) - eval(&h, &c, &tm)) / (2.0 * ht);
                let an = eval(&h, &dj, &tau0);
                assert!(
                    (fd - an).abs() < 1e-6 * (1.0 + an.abs()),
                    "p={p} j={j}: fd {fd} vs {an}"
                );
            }
            assert!(max_abs_diff(&sum, &dc) < 1e-14);
        }
    }

    #[test]
    fn set_ordering_is_irrelevant_and_tau_is_row_major() {
        // Ordering of the set must not matter: reversed non-zero rows give the permuted coefficients.
        let h = hset(2, 2);
        let mut hr = vec![h[0].clone()];
        hr.extend(h[1..].iter().rev().cloned());
        let mut a1 = Aft::new(&h, 6);
        let mut a2 = Aft::new(&hr, 6);
        let mut rng = Lcg(13);
        let x = rng.vec(a1.n_samples());
        let (mut c1, mut c2) = (vec![0.0; a1.n_coef()], vec![0.0; a2.n_coef()]);
        a1.to_coefficients(&x, &mut c1);
        a2.to_coefficients(&x, &mut c2);
        let nh = h.len();
        assert_eq!(c1[0], c2[0]);
        for r in 1..nh {
            let r2 = nh - r;
            assert!((c1[2 * r - 1] - c2[2 * r2 - 1]).abs() < 1e-15);
            assert!((c1[2 * r] - c2[2 * r2]).abs() < 1e-15);
        }
        assert_eq!(a1.tau(0), vec![0.0, 0.0]);
        assert!((a1.tau(1)[1] - PI / 3.0).abs() < 1e-15 && a1.tau(1)[0] == 0.0);
        assert!((a1.tau(6)[0] - PI / 3.0).abs() < 1e-15 && a1.tau(6)[1] == 0.0);
    }

    #[test]
    #[should_panic(expected = "need n_tau ≥ 2·max|k_j| + 1 = 7")]
    fn too_coarse_grid_panics() {
        Aft::new(&hset(2, 3), 6);
    }

    #[test]
    #[should_panic(expected = "both k and −k")]
    fn opposite_pair_panics() {
        Aft::new(&[vec![0, 0], vec![1, 0], vec![-1, 0]], 5);
    }

    #[test]
    #[should_panic(expected = "row 0")]
    fn nonzero_first_row_panics() {
        Aft::new(&[vec![1], vec![2]], 7);
    }
}
