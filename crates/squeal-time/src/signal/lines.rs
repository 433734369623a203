//! Extraction of discrete spectral lines from a record that contains one or
//! several incommensurate fundamentals, their harmonics and combination tones.
//!
//! # Method
//!
//! 1. **Detection** (coarse): the record, mean removed, is multiplied by a
//!    Hann window `w_n = sin²(π (n + ½) / N)` and zero-padded to
//!    `N_fft = next_pow2(2N)` (padding ×2 to ×4). A candidate is the largest
//!    local maximum of `|X_k|` further than two Hann half-main-lobes
//!    (`2 fs / N`) from DC, Nyquist and every line already found. Its frequency
//!    is refined by quadratic interpolation of the log-magnitude of the peak
//!    bin and its two neighbours (offset `δ` bins), and its amplitude is
//!    `A = 2 |X_k| / (Σw · W(δ N / N_fft))`, i.e. corrected for the coherent
//!    gain `Σw = N/2` and for the scalloping loss through the Hann kernel
//!    `W(u) = sinc(u) / (1 − u²)`.
//! 2. **Fit** (fine): around each candidate, `f` is refined by a bracketed
//!    Brent (golden-section + parabolic) maximization of the energy explained
//!    by a Hann-weighted least-squares fit of `a cos 2πft + b sin 2πft + c` —
//!    the single-sinusoid fit with the amplitudes eliminated in closed form
//!    (variable projection). The weighting keeps the leakage of the other,
//!    not-yet-modelled components out of the fit.
//! 3. **Deflation**: after each new line, all amplitudes (and a constant) are
//!    re-fitted jointly by weighted linear least squares and the model is
//!    subtracted; detection continues on the residual, so the side lobes of
//!    strong lines are never mistaken for weak lines. Detection stops when
//!    `max_lines` lines are found or the next candidate is below the
//!    amplitude threshold.
//! 4. **Relaxation**: each line's frequency is re-fitted on the record minus
//!    all other lines, followed by a joint amplitude fit, for a few sweeps.
//!
//! For noise-free multi-sine records of a few hundred periods the frequencies
//! come out better than 1e-8 relative and the amplitudes better than 1e-6
//! (typically 1e-10 and 1e-12), limited by round-off; the cost is a few tens
//! of O(N) passes per line (tens of milliseconds for N = 2·10⁴ and a few lines).
//! Phases refer to `t = n / fs` with the first sample at t = 0.

use realfft::RealFftPlanner;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// One sinusoidal component `amplitude · cos(2π frequency_hz · t + phase)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Line {
    pub frequency_hz: f64,
    /// Amplitude A of the sinusoid (half its peak-to-peak value), ≥ 0.
    pub amplitude: f64,
    /// Phase φ in (−π, π], for t = 0 at the first sample.
    pub phase: f64,
}

/// Samples per block of the phasor tables (one exact `sin_cos` per block).
const BLOCK: usize = 256;
/// Lines weaker than this relative to the strongest are never reported (they
/// would be round-off).
const AMPLITUDE_FLOOR: f64 = 1e-9;
/// Relaxation sweeps after detection.
const SWEEPS: usize = 4;

/// The record with its fitting weights and centred time axis.
struct Record<'a> {
    x: &'a [f64],
    fs: f64,
    /// Hann weights, symmetric about the record's centre.
    w: Vec<f64>,
    /// `Σ w`.
    w_sum: f64,
    /// Centred time of sample 0: `−(N − 1) / (2 fs)`.
    t0: f64,
}

/// A line in the centred time frame: `a cos(ω t_c) + b sin(ω t_c)`.
#[derive(Clone, Copy, Debug)]
struct Component {
    f: f64,
    a: f64,
    b: f64,
}

impl Component {
    fn amplitude(&self) -> f64 {
        self.a.hypot(self.b)
    }
}

/// Hann window `sin²(π (n + ½) / N)`: symmetric, positive, `Σ w = N / 2`.
fn hann(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| (PI * (i as f64 + 0.5) / n as f64).sin().powi(2))
        .collect()
}

/// Generator of `cos(ω t)`, `sin(ω t)` on the sample grid, a block at a time:
/// `cos(ω (t_b + i dt)) = cos(ω t_b) C_i − sin(ω t_b) S_i` with the table
/// `C_i = cos(i ω dt)`, `S_i = sin(i ω dt)`, so that there is no error
/// accumulation and no serial dependency between samples.
struct Phasors {
    omega: f64,
    t0: f64,
    dt: f64,
    c: [f64; BLOCK],
    s: [f64; BLOCK],
}

impl Phasors {
    fn new(f: f64, t0: f64, dt: f64) -> Self {
        let omega = 2.0 * PI * f;
        let (mut c, mut s) = ([0.0; BLOCK], [0.0; BLOCK]);
        for (i, (ci, si)) in c.iter_mut().zip(s.iter_mut()).enumerate() {
            (*si, *ci) = (omega * dt * i as f64).sin_cos();
        }
        Phasors { omega, t0, dt, c, s }
    }

    /// Fills `c`, `s` (at most `BLOCK` long) for the samples from `start` on.
    fn fill(&self, start: usize, c: &mut [f64], s: &mut [f64]) {
        let (s0, c0) = (self.omega * (self.t0 + start as f64 * self.dt)).sin_cos();
        for (((co, so), &ct), &st) in c.iter_mut().zip(s.iter_mut()).zip(&self.c).zip(&self.s) {
            *co = c0 * ct - s0 * st;
            *so = s0 * ct + c0 * st;
        }
    }
}

/// Dot product with four independent accumulators (pipelines well).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    acc[0] + acc[1] + acc[2] + acc[3] + tail
}

/// Solves the symmetric positive (semi)definite system `m y = r` in place by
/// Gaussian elimination with partial pivoting; `None` if singular.
fn solve(m: &mut [f64], r: &mut [f64]) -> Option<Vec<f64>> {
    let p = r.len();
    let scale = (0..p).map(|i| m[i * p + i].abs()).fold(0.0, f64::max);
    if scale <= 0.0 || !scale.is_finite() {
        return None;
    }
    for col in 0..p {
        let piv = (col..p).max_by(|&i, &j| m[i * p + col].abs().total_cmp(&m[j * p + col].abs()))?;
        if m[piv * p + col].abs() <= 1e-13 * scale {
            return None;
        }
        if piv != col {
            for j in 0..p {
                m.swap(col * p + j, piv * p + j);
            }
            r.swap(col, piv);
        }
        for i in col + 1..p {
            let factor = m[i * p + col] / m[col * p + col];
            if factor != 0.0 {
                for j in col..p {
                    m[i * p + j] -= factor * m[col * p + j];
                }
                r[i] -= factor * r[col];
            }
        }
    }
    let mut y = vec![0.0; p];
    for i in (0..p).rev() {
        let tail: f64 = (i + 1..p).map(|j| m[i * p + j] * y[j]).sum();
        y[i] = (r[i] - tail) / m[i * p + i];
    }
    Some(y)
}

impl<'a> Record<'a> {
    fn new(x: &'a [f64], fs: f64) -> Self {
        let n = x.len();
        let w = hann(n);
        let w_sum = w.iter().sum();
        Record {
            x,
            fs,
            w,
            w_sum,
            t0: -((n as f64 - 1.0) / (2.0 * fs)),
        }
    }

    fn len(&self) -> usize {
        self.x.len()
    }

    /// Record duration `N / fs`.
    fn duration(&self) -> f64 {
        self.len() as f64 / self.fs
    }

    /// Weighted least-squares fit of `a cos + b sin + c` at `f` to `r`;
    /// returns the component, the constant and the explained weighted energy.
    fn fit_single(&self, r: &[f64], f: f64) -> Option<(Component, f64, f64)> {
        let ph = Phasors::new(f, self.t0, 1.0 / self.fs);
        let (mut cb, mut sb, mut wc, mut ws) = ([0.0; BLOCK], [0.0; BLOCK], [0.0; BLOCK], [0.0; BLOCK]);
        // Normal matrix of the columns (cos, sin, 1) and right-hand side.
        let (mut cc, mut cs, mut c1, mut ss, mut s1) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let (mut rc, mut rs) = (0.0, 0.0);
        for start in (0..self.len()).step_by(BLOCK) {
            let end = (start + BLOCK).min(self.len());
            let m = end - start;
            ph.fill(start, &mut cb[..m], &mut sb[..m]);
            for i in 0..m {
                wc[i] = self.w[start + i] * cb[i];
                ws[i] = self.w[start + i] * sb[i];
            }
            let (wc, ws, y) = (&wc[..m], &ws[..m], &r[start..end]);
            cc += dot(wc, &cb[..m]);
            cs += dot(wc, &sb[..m]);
            ss += dot(ws, &sb[..m]);
            c1 += dot(&self.w[start..end], &cb[..m]);
            s1 += dot(&self.w[start..end], &sb[..m]);
            rc += dot(wc, y);
            rs += dot(ws, y);
        }
        let (w1, r1) = (self.w_sum, dot(&self.w, r));
        let mut m = [cc, cs, c1, cs, ss, s1, c1, s1, w1];
        let rhs = [rc, rs, r1];
        let y = solve(&mut m, &mut rhs.clone())?;
        let energy = rhs[0] * y[0] + rhs[1] * y[1] + rhs[2] * y[2];
        Some((Component { f, a: y[0], b: y[1] }, y[2], energy))
    }

    /// Maximizes the explained energy of [`Self::fit_single`] on `r` over `f`
    /// by Brent's method in `[f_guess − half_width, f_guess + half_width]`,
    /// moving the bracket (up to a few times) when the optimum is on its edge.
    fn refine(&self, r: &[f64], f_guess: f64, half_width: f64) -> Option<Component> {
        let nyquist = 0.5 * self.fs;
        let margin = 1e-9 * nyquist;
        let mut centre = f_guess;
        let mut best: Option<(Component, f64)> = None;
        for _ in 0..6 {
            let lo = (centre - half_width).max(margin);
            let hi = (centre + half_width).min(nyquist - margin);
            if hi <= lo {
                break;
            }
            // Optimize the offset from the centre, so that Brent's relative
            // tolerance √ε |·| scales with the bracket, not with f itself.
            let objective = |u: f64| {
                self.fit_single(r, centre + u)
                    .map_or(f64::INFINITY, |(_, _, e)| -e)
            };
            let tol = 1e-9 / self.duration();
            let f = centre + brent_min(objective, lo - centre, hi - centre, tol);
            let (comp, _, energy) = self.fit_single(r, f)?;
            if best.is_none_or(|(_, e)| energy > e) {
                best = Some((comp, energy));
            }
            let edge = 1e-3 * (hi - lo);
            let at_lo = f - lo < edge && lo > margin;
            let at_hi = hi - f < edge && hi < nyquist - margin;
            if at_lo || at_hi {
                centre = f + if at_hi {
                    0.9 * half_width
                } else {
                    -0.9 * half_width
                };
            } else {
                break;
            }
        }
        best.map(|(c, _)| c)
    }

    /// Joint weighted least-squares fit of a constant and `a_j cos + b_j sin`
    /// at the (fixed) frequencies of `lines`; updates their amplitudes and
    /// returns the constant.
    fn fit_amplitudes(&self, lines: &mut [Component]) -> Option<f64> {
        let m = lines.len();
        let p = 2 * m + 1;
        let phasors: Vec<Phasors> = lines
            .iter()
            .map(|l| Phasors::new(l.f, self.t0, 1.0 / self.fs))
            .collect();
        let mut normal = vec![0.0; p * p];
        let mut rhs = vec![0.0; p];
        let mut basis = vec![0.0; p * BLOCK];
        let mut weighted = vec![0.0; p * BLOCK];
        for start in (0..self.len()).step_by(BLOCK) {
            let end = (start + BLOCK).min(self.len());
            let len = end - start;
            self.fill_basis(&phasors, start, len, &mut basis);
            let w = &self.w[start..end];
            for (wb, b) in weighted.chunks_exact_mut(BLOCK).zip(basis.chunks_exact(BLOCK)) {
                for ((o, &bi), &wi) in wb[..len].iter_mut().zip(&b[..len]).zip(w) {
                    *o = wi * bi;
                }
            }
            // Upper triangle of Bᵀ W B and Bᵀ W x, one contiguous dot product
            // per entry.
            for j in 0..p {
                let wb = &weighted[j * BLOCK..j * BLOCK + len];
                rhs[j] += dot(wb, &self.x[start..end]);
                for k in j..p {
                    normal[j * p + k] += dot(wb, &basis[k * BLOCK..k * BLOCK + len]);
                }
            }
        }
        for j in 0..p {
            for k in 0..j {
                normal[j * p + k] = normal[k * p + j];
            }
        }
        let y = solve(&mut normal, &mut rhs)?;
        for (l, ab) in lines.iter_mut().zip(y[1..].chunks_exact(2)) {
            l.a = ab[0];
            l.b = ab[1];
        }
        Some(y[0])
    }

    /// Basis block: row 0 the constant, rows 2j+1, 2j+2 the cos and sin of
    /// line j, each `BLOCK` long.
    fn fill_basis(&self, phasors: &[Phasors], start: usize, len: usize, basis: &mut [f64]) {
        basis[..len].fill(1.0);
        for (j, ph) in phasors.iter().enumerate() {
            let (head, tail) = basis.split_at_mut((2 * j + 2) * BLOCK);
            ph.fill(
                start,
                &mut head[(2 * j + 1) * BLOCK..(2 * j + 1) * BLOCK + len],
                &mut tail[..len],
            );
        }
    }

    /// `x − constant − Σ lines`, optionally keeping line `keep` in.
    fn residual(&self, lines: &[Component], constant: f64, keep: Option<usize>) -> Vec<f64> {
        let mut r: Vec<f64> = self.x.iter().map(|v| v - constant).collect();
        let (mut cb, mut sb) = ([0.0; BLOCK], [0.0; BLOCK]);
        for (j, l) in lines.iter().enumerate() {
            if Some(j) == keep {
                continue;
            }
            let ph = Phasors::new(l.f, self.t0, 1.0 / self.fs);
            for start in (0..self.len()).step_by(BLOCK) {
                let end = (start + BLOCK).min(self.len());
                let m = end - start;
                ph.fill(start, &mut cb[..m], &mut sb[..m]);
                for ((ri, &c), &s) in r[start..end].iter_mut().zip(&cb[..m]).zip(&sb[..m]) {
                    *ri -= l.a * c + l.b * s;
                }
            }
        }
        r
    }

    /// Converts a centred-frame component to a [`Line`] with t = 0 at sample 0.
    fn to_line(&self, c: &Component) -> Line {
        // a cos(ω t_c) + b sin(ω t_c) = A cos(ω t_c + φ_c), t_c = t + t0.
        let phase_c = (-c.b).atan2(c.a);
        let omega = 2.0 * PI * c.f;
        Line {
            frequency_hz: c.f,
            amplitude: c.amplitude(),
            phase: wrap_phase(phase_c + omega * self.t0),
        }
    }
}

/// Wraps an angle to (−π, π].
fn wrap_phase(p: f64) -> f64 {
    let mut q = p.rem_euclid(2.0 * PI);
    if q > PI {
        q -= 2.0 * PI;
    }
    q
}

/// Brent's minimization of `f` on `[a, b]` (golden section with parabolic
/// steps), to an absolute abscissa tolerance `tol` plus `√ε |x|`.
fn brent_min(mut f: impl FnMut(f64) -> f64, mut a: f64, mut b: f64, tol: f64) -> f64 {
    const GOLD: f64 = 0.381_966_011_250_105_1; // (3 − √5) / 2
    let sqrt_eps = f64::EPSILON.sqrt();
    let mut x = a + GOLD * (b - a);
    let (mut w, mut v) = (x, x);
    let mut fx = f(x);
    let (mut fw, mut fv) = (fx, fx);
    let (mut d, mut e) = (0.0_f64, 0.0_f64);
    for _ in 0..200 {
        let xm = 0.5 * (a + b);
        let tol1 = sqrt_eps * x.abs() + tol / 3.0;
        let tol2 = 2.0 * tol1;
        if (x - xm).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol1 {
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let e_old = e;
            if p.abs() < (0.5 * q * e_old).abs() && p > q * (a - x) && p < q * (b - x) {
                e = d;
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = tol1.copysign(xm - x);
                }
                golden = false;
            }
        }
        if golden {
            e = if x < xm { b - x } else { a - x };
            d = GOLD * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + tol1.copysign(d)
        };
        let fu = f(u);
        if fu <= fx {
            if u < x {
                b = x;
            } else {
                a = x;
            }
            v = w;
            fv = fw;
            w = x;
            fw = fx;
            x = u;
            fx = fu;
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                v = w;
                fv = fw;
                w = u;
                fw = fu;
            } else if fu <= fv || v == x || v == w {
                v = u;
                fv = fu;
            }
        }
    }
    x
}

/// Coarse estimate of the strongest line of a Hann spectrum: frequency by
/// log-magnitude interpolation, amplitude corrected for coherent gain and
/// scalloping.
struct Detector {
    n: usize,
    n_fft: usize,
    fs: f64,
    w: Vec<f64>,
    fft: std::sync::Arc<dyn realfft::RealToComplex<f64>>,
}

impl Detector {
    fn new(n: usize, fs: f64) -> Self {
        let n_fft = (2 * n).next_power_of_two();
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n_fft);
        Detector {
            n,
            n_fft,
            fs,
            w: hann(n),
            fft,
        }
    }

    /// Strongest admissible peak of `r` as `(frequency, amplitude)`; the main
    /// lobes (±2 fs/N) around the frequencies in `exclude` are skipped.
    fn strongest(&self, r: &[f64], exclude: &[f64]) -> Option<(f64, f64)> {
        let m = r.iter().sum::<f64>() / self.n as f64;
        let mut input = self.fft.make_input_vec();
        for ((dst, &v), &w) in input.iter_mut().zip(r).zip(&self.w) {
            *dst = (v - m) * w;
        }
        let mut spec = self.fft.make_output_vec();
        self.fft.process(&mut input, &mut spec).ok()?;
        let mag: Vec<f64> = spec.iter().map(|c| c.norm_sqr().sqrt()).collect();

        let bin_hz = self.fs / self.n_fft as f64;
        let lobe_hz = 2.0 * self.fs / self.n as f64;
        let guard = (lobe_hz / bin_hz).ceil() as usize + 1;
        let last = mag.len() - 1;
        if last < 2 * guard + 2 {
            return None;
        }
        let mut best: Option<usize> = None;
        for k in guard..=last - guard {
            if mag[k] > mag[k - 1]
                && mag[k] >= mag[k + 1]
                && best.is_none_or(|b| mag[k] > mag[b])
                && exclude.iter().all(|&f| (k as f64 * bin_hz - f).abs() > lobe_hz)
            {
                best = Some(k);
            }
        }
        let k = best?;
        let (la, lb, lc) = (mag[k - 1].ln(), mag[k].ln(), mag[k + 1].ln());
        let denom = la - 2.0 * lb + lc;
        let delta = if denom < 0.0 && denom.is_finite() {
            (0.5 * (la - lc) / denom).clamp(-0.5, 0.5)
        } else {
            0.0
        };
        let f = (k as f64 + delta) * bin_hz;
        // The peak bin lies u = δ N / N_fft original bins from the line.
        let u = delta * self.n as f64 / self.n_fft as f64;
        let amplitude = 2.0 * mag[k] / (0.5 * self.n as f64 * hann_kernel(u));
        Some((f, amplitude))
    }
}

/// Normalized magnitude of the Hann window's transform at `u` bins from the
/// centre, `sinc(u) / (1 − u²)`.
fn hann_kernel(u: f64) -> f64 {
    if u.abs() < 1e-8 {
        return 1.0;
    }
    let pu = PI * u;
    (pu.sin() / pu) / (1.0 - u * u)
}

/// The discrete spectral lines of `x` (sampled at `fs` Hz), strongest first:
/// at most `max_lines`, each with an amplitude of at least
/// `min_rel_amplitude` × that of the strongest (and never below 1e-9 × it).
///
/// See the [module documentation](self) for the method: Hann-windowed FFT
/// detection with log-quadratic interpolation, then deflation and a
/// Hann-weighted least-squares fit of each line with a Brent refinement of
/// its frequency. A constant offset is fitted, never reported. Lines closer
/// than about `2 fs / N` (two Hann half-lobes) to each other, to DC or to
/// Nyquist are not resolved.
///
/// Returns an empty vector if `x` has fewer than 16 samples, a non-finite
/// sample, `fs` is not finite and positive, or `max_lines == 0`.
pub fn spectral_lines(x: &[f64], fs: f64, max_lines: usize, min_rel_amplitude: f64) -> Vec<Line> {
    if x.len() < 16 || !(fs.is_finite() && fs > 0.0) || max_lines == 0 || x.iter().any(|v| !v.is_finite()) {
        return Vec::new();
    }
    let rel = if min_rel_amplitude.is_finite() {
        min_rel_amplitude.max(AMPLITUDE_FLOOR)
    } else {
        1.0
    };
    let rec = Record::new(x, fs);
    let det = Detector::new(x.len(), fs);
    let bin = fs / x.len() as f64;

    let mut lines: Vec<Component> = Vec::new();
    let mut constant = super::stats::mean(x);
    let mut residual: Vec<f64> = x.iter().map(|v| v - constant).collect();
    while lines.len() < max_lines {
        let found: Vec<f64> = lines.iter().map(|l| l.f).collect();
        let Some((f0, a0)) = det.strongest(&residual, &found) else {
            break;
        };
        let strongest = lines.iter().map(Component::amplitude).fold(0.0, f64::max);
        // Coarse amplitudes are good to a few per cent: keep a margin.
        if a0 < 0.5 * rel * strongest || a0 == 0.0 {
            break;
        }
        let Some(new) = rec.refine(&residual, f0, 0.5 * bin) else {
            break;
        };
        if lines.iter().any(|l| (l.f - new.f).abs() < bin) {
            break; // the fit slid back onto a known line: nothing new here
        }
        lines.push(new);
        let mut trial = lines.clone();
        match rec.fit_amplitudes(&mut trial) {
            Some(c) => {
                lines = trial;
                constant = c;
            }
            None => {
                lines.pop();
                break;
            }
        }
        residual = rec.residual(&lines, constant, None);
    }

    for _ in 0..SWEEPS {
        let mut change: f64 = 0.0;
        for i in 0..lines.len() {
            let partial = rec.residual(&lines, constant, Some(i));
            if let Some(c) = rec.refine(&partial, lines[i].f, 0.05 * bin) {
                if lines
                    .iter()
                    .enumerate()
                    .all(|(j, l)| j == i || (l.f - c.f).abs() >= bin)
                {
                    change = change.max(((c.f - lines[i].f) / bin).abs());
                    lines[i] = c;
                }
            }
        }
        let mut trial = lines.clone();
        if let Some(c) = rec.fit_amplitudes(&mut trial) {
            lines = trial;
            constant = c;
        }
        if change < 1e-6 {
            break;
        }
    }

    let strongest = lines.iter().map(Component::amplitude).fold(0.0, f64::max);
    let mut out: Vec<Line> = lines
        .iter()
        .filter(|l| l.amplitude() >= rel * strongest)
        .map(|l| rec.to_line(l))
        .collect();
    out.sort_by(|p, q| q.amplitude.total_cmp(&p.amplitude));
    out.truncate(max_lines);
    out
}

/// Polishes a single line near `f_guess`: Hann-weighted least-squares fit of
/// `A cos 2πft + B sin 2πft + C` with the frequency refined by Brent's method
/// (golden section + parabolic steps) on the explained energy. The guess
/// should be within about two bins (`2 fs / N`, the Hann main lobe) of the
/// line: a scan over ±2 bins picks the start, and the Brent bracket of
/// ±½ bin around it is moved if the optimum lies on its edge. Other components of `x` bias the result only through the Hann
/// leakage, i.e. negligibly if they are a few bins away; for several strong
/// lines prefer [`spectral_lines`], which fits them jointly.
///
/// Returns NaN fields if `x` has fewer than 4 samples, `fs` is not finite and
/// positive, or `f_guess` is not inside (0, fs/2).
pub fn refine_line(x: &[f64], fs: f64, f_guess: f64) -> Line {
    let nan = Line {
        frequency_hz: f64::NAN,
        amplitude: f64::NAN,
        phase: f64::NAN,
    };
    if x.len() < 4 || !(fs.is_finite() && fs > 0.0) || !(f_guess > 0.0 && f_guess < 0.5 * fs) {
        return nan;
    }
    let rec = Record::new(x, fs);
    let bin = fs / x.len() as f64;
    // Coarse scan of the explained energy over ±2 bins (the Hann main lobe)
    // so that the Brent bracket cannot settle on a side lobe.
    let mut start = f_guess;
    let mut best = f64::NEG_INFINITY;
    for i in -8..=8 {
        let f = f_guess + 0.25 * bin * f64::from(i);
        if f > 0.0 && f < 0.5 * fs {
            if let Some((_, _, e)) = rec.fit_single(x, f) {
                if e > best {
                    best = e;
                    start = f;
                }
            }
        }
    }
    match rec.refine(x, start, 0.5 * bin) {
        Some(c) => rec.to_line(&c),
        None => nan,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn multisine(parts: &[(f64, f64, f64)], fs: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                parts
                    .iter()
                    .map(|&(f, a, p)| a * (2.0 * PI * f * t + p).cos())
                    .sum()
            })
            .collect()
    }

    fn lcg_noise(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s = s
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect()
    }

    /// Phase difference wrapped to (−π, π].
    fn dphase(a: f64, b: f64) -> f64 {
        wrap_phase(a - b).abs()
    }

    fn check(lines: &[Line], parts: &[(f64, f64, f64)], f_tol: f64, a_tol: f64, p_tol: f64) {
        assert_eq!(lines.len(), parts.len(), "{lines:?}");
        for (l, &(f, a, p)) in lines.iter().zip(parts) {
            assert!(((l.frequency_hz - f) / f).abs() < f_tol, "{l:?} vs f = {f}");
            assert!(((l.amplitude - a) / a).abs() < a_tol, "{l:?} vs A = {a}");
            assert!(dphase(l.phase, p) < p_tol, "{l:?} vs φ = {p}");
        }
    }

    /// 60.3 Hz, 93.7 Hz and the 2·60.3 harmonic; 200 periods of the lowest,
    /// fs = 50 × the highest. Parts sorted by decreasing amplitude.
    fn paper_case() -> (Vec<(f64, f64, f64)>, f64, usize) {
        let parts = vec![(60.3, 1.0, 0.3), (93.7, 0.45, -1.1), (120.6, 0.12, 2.0)];
        let fs: f64 = 50.0 * 120.6;
        let n = (200.0 / 60.3 * fs).round() as usize;
        (parts, fs, n)
    }

    #[test]
    fn incommensurate_lines_meet_the_accuracy_target() {
        let (parts, fs, n) = paper_case();
        let x = multisine(&parts, fs, n);
        let lines = spectral_lines(&x, fs, 10, 1e-3);
        // Target: 1e-4 in frequency, 1 % in amplitude; noise-free data does
        // far better.
        check(&lines, &parts, 1e-4, 0.01, 1e-2);
        check(&lines, &parts, 1e-8, 1e-6, 1e-5);
        // max_lines truncates to the strongest; the threshold drops the weak.
        assert_eq!(spectral_lines(&x, fs, 2, 1e-3).len(), 2);
        let strong = spectral_lines(&x, fs, 10, 0.2);
        check(&strong, &parts[..2], 1e-4, 0.01, 1e-2);
    }

    #[test]
    fn offset_noise_and_weak_combination_tone() {
        let (mut parts, fs, n) = paper_case();
        // A weak combination tone f2 − f1 = 33.4 Hz at 0.5 % of the strongest.
        parts.push((93.7 - 60.3, 0.005, 0.7));
        let noise = lcg_noise(n, 99);
        let x: Vec<f64> = multisine(&parts, fs, n)
            .iter()
            .zip(&noise)
            .map(|(v, e)| 2.5 + v + 0.005 * e)
            .collect();
        let lines = spectral_lines(&x, fs, 8, 2e-3);
        check(&lines, &parts, 1e-4, 0.01, 0.05);
    }

    #[test]
    fn coarse_detection_alone_is_within_target() {
        // The interpolated, scalloping-corrected Hann peak, before any fit.
        let (_, fs, n) = paper_case();
        let det = Detector::new(n, fs);
        let fft_bin = fs / det.n_fft as f64;
        // Lines at eighths of a padded bin: uncorrected scalloping would
        // cost up to 4 % here.
        let mut worst = 0.0_f64;
        for j in 0..8 {
            let f0 = 60.3 + fft_bin * f64::from(j) / 8.0;
            let x = multisine(&[(f0, 1.0, 0.4)], fs, n);
            let (f, a) = det.strongest(&x, &[]).unwrap();
            assert!(((f - f0) / f0).abs() < 1e-4, "{f} vs {f0}");
            assert!((a - 1.0).abs() < 0.01, "{a} at {f0}");
            worst = worst.max((a - 1.0).abs());
        }
        assert!(worst < 2e-3, "{worst}");
        // The Hann kernel: 1 at the centre, −1.42 dB at half a bin, zero at 2.
        assert_eq!(hann_kernel(0.0), 1.0);
        assert!((hann_kernel(0.5) - 0.848_826_363).abs() < 1e-8);
        assert!(hann_kernel(2.0).abs() < 1e-12);
    }

    #[test]
    fn refine_line_from_a_poor_guess() {
        let fs = 1000.0;
        let n = 4000;
        let x: Vec<f64> = multisine(&[(47.123, 0.8, -2.5)], fs, n)
            .iter()
            .map(|v| v + 0.3)
            .collect();
        let bin = fs / n as f64;
        for guess in [47.123 - 0.7 * bin, 47.123 + 1.8 * bin, 47.123 + 0.01 * bin] {
            let l = refine_line(&x, fs, guess);
            assert!(((l.frequency_hz - 47.123) / 47.123).abs() < 1e-9, "{l:?}");
            assert!((l.amplitude - 0.8).abs() < 1e-8, "{l:?}");
            assert!(dphase(l.phase, -2.5) < 1e-6, "{l:?}");
        }
        assert!(refine_line(&x, fs, 0.0).frequency_hz.is_nan());
        assert!(refine_line(&x[..3], fs, 40.0).amplitude.is_nan());
    }

    #[test]
    fn degenerate_inputs() {
        assert!(spectral_lines(&[0.0; 1000], 100.0, 5, 0.01).is_empty());
        assert!(spectral_lines(&[1.0; 8], 100.0, 5, 0.01).is_empty());
        let mut x = multisine(&[(10.0, 1.0, 0.0)], 100.0, 1000);
        assert_eq!(spectral_lines(&x, 100.0, 0, 0.01).len(), 0);
        assert_eq!(spectral_lines(&x, 100.0, 5, 0.01).len(), 1);
        x[3] = f64::INFINITY;
        assert!(spectral_lines(&x, 100.0, 5, 0.01).is_empty());
        assert_eq!(wrap_phase(3.0 * PI), PI);
        assert!((wrap_phase(-3.5 * PI) - 0.5 * PI).abs() < 1e-12);
    }
}
