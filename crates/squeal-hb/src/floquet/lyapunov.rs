//! A torus's stability from the Lyapunov exponents of the variational
//! equation integrated along it ([`super::collocation`]: the torus is
//! synthesized from its coefficients, so there is no transient and no drift
//! off it). A torus has no period, so there is no monodromy matrix; the
//! exponents are the growth rates of a few perturbations kept orthonormal
//! (Benettin's method, QR every few steps, the logarithms of R's diagonal
//! summed).
//!
//! **The trivial exponents, identified and removed.** The first p columns
//! start as the torus's tangents ∂y/∂τⱼ: an exact solution's tangents are
//! solutions of the variational equation that neither grow nor decay, so
//! their growth is the p trivial exponents, whose distance from 0 measures
//! the harmonic-balance solution's and the step's accuracy. The other
//! columns are orthonormalized against the torus's own tangents at each
//! time (not against the carried ones, which rounding slowly turns towards
//! the most growing direction: once the window is long enough for that
//! direction to grow by 1/ε_machine, the trivial exponents report it), so
//! they grow as the perturbations transverse to the torus; the largest of
//! those exponents decides.
//!
//! **Accuracy.** After a transient that turns the extra columns towards the
//! most growing directions, each column's accumulated growth over the
//! window is fitted by least squares. The larger of the trivial exponents'
//! distance from 0 and the difference between the two half-windows' slopes
//! is the verdict's accuracy and its bar (at least
//! [`super::MONODROMY_GROWTH_FLOOR`] per period): a torus is reported stable
//! or unstable only where its largest transverse exponent is farther than
//! that from 0. On five of the brake's tori the exponents and the growth of
//! the third line in integrations started on them differ by 0.07–0.85 1/s,
//! within that bound (0.84–2.8 1/s), and every decided verdict agrees with
//! the integrations.
//!
//! **The growing perturbation's frequency.** The first transverse column's
//! contact gaps (or a fixed combination of every dof's displacement) are
//! recorded over the window's second half, its growth removed; their
//! strongest line is the frequency at which the perturbation grows, one of
//! its lines ±f + k·Ω (on the brake within 0.3 Hz of the line that
//! integrations started on the torus grow).

use std::rc::Rc;

use faer::{c64, Mat};

use squeal_core::harmonics::Coefficients;
use squeal_core::SecondOrderSystem;

use super::collocation::{Modal, Propagator, StepShape};
use super::{check_frequencies, Floquet, FloquetError, FloquetMethod};

/// Settings of [`lyapunov`].
#[derive(Clone, Copy, Debug)]
pub struct LyapunovOptions {
    /// Uniform steps per period of the highest fundamental (a step ends
    /// earlier where a gap crosses 0).
    pub steps: usize,
    /// Time discarded first, in periods of the lowest fundamental, while the
    /// extra columns turn towards the most growing directions (slowly where
    /// the largest exponents are close: on the brake's μ = 0.34 torus, whose
    /// third line grows at 0.4 1/s in integrations, 100 periods gave −1.8
    /// 1/s and 400 give −0.45).
    pub transient: usize,
    /// The averaging window, in periods of the lowest fundamental.
    pub window: usize,
    /// Perturbations carried beyond the p tangents.
    pub extra: usize,
    /// Steps between two orthonormalizations.
    pub orthonormalize_every: usize,
    /// M: a step that a gap's crossing of 0 cuts short ends at the nearest
    /// multiple of h/M instead of at the crossing itself, so that its shape
    /// is one of M made once (within h/2M of the kink, where the contact law's
    /// slope jumps). On the brake's μ = 0.28 torus (32 steps per period) 64
    /// fractions and the exact crossings give exponents up to 0.4 1/s apart,
    /// within the window's own spread (0.57 1/s) and as far apart as 256 and
    /// 1024 fractions are, in 1.2 s instead of 2.9 s; 0 ends it at the
    /// crossing.
    pub kink_fractions: usize,
    /// As [`super::ExponentialOptions::max_condition`].
    pub max_condition: f64,
}

impl Default for LyapunovOptions {
    fn default() -> Self {
        LyapunovOptions {
            steps: 64,
            transient: 400,
            window: 400,
            extra: 4,
            orthonormalize_every: 16,
            kink_fractions: 64,
            max_condition: 1e12,
        }
    }
}

/// The largest Lyapunov exponents of the steady state with every dof's
/// coefficients `c` and fundamentals `omega` [rad/s] (module
/// documentation): `exponents` holds the p trivial ones first (`trivial`),
/// then [`LyapunovOptions::extra`] transverse ones, real (imaginary parts
/// 0); `trivial_error` is the largest trivial exponent's size,
/// `window_spread` the difference between the largest transverse one's
/// slopes over the window's halves and `growing_frequency_hz` the strongest
/// line of the first transverse perturbation.
pub fn lyapunov(
    sys: &SecondOrderSystem,
    c: &Coefficients,
    omega: &[f64],
    opts: &LyapunovOptions,
) -> Result<Floquet, FloquetError> {
    squeal_core::profile::timed(squeal_core::profile::Stage::Floquet, || {
        lyapunov_untimed(sys, c, omega, opts)
    })
}

/// Each column's accumulated growth ln‖·‖ at each orthonormalization in
/// the window.
struct Trace {
    t: Vec<f64>,
    growth: Vec<Vec<f64>>,
}

impl Trace {
    /// The least-squares slope of column `i`'s growth over the samples
    /// `range`: the exponent without the bias of the growth's bounded
    /// oscillation along the torus, which an end-to-end difference over a
    /// time T carries as 1/T.
    fn slope(&self, i: usize, range: std::ops::Range<usize>) -> f64 {
        let n = range.len() as f64;
        let tm = self.t[range.clone()].iter().sum::<f64>() / n;
        let gm = range.clone().map(|k| self.growth[k][i]).sum::<f64>() / n;
        let (mut num, mut den) = (0.0, 0.0);
        for k in range {
            num += (self.t[k] - tm) * (self.growth[k][i] - gm);
            den += (self.t[k] - tm).powi(2);
        }
        num / den
    }

    /// The exponents over the whole window.
    fn exponents(&self) -> Vec<f64> {
        let columns = self.growth.first().map_or(0, Vec::len);
        (0..columns).map(|i| self.slope(i, 0..self.t.len())).collect()
    }

    /// The difference between column `i`'s exponents over the window's two
    /// halves.
    fn spread(&self, i: usize) -> f64 {
        let half = self.t.len() / 2;
        (self.slope(i, 0..half) - self.slope(i, half..self.t.len())).abs()
    }
}

fn lyapunov_untimed(
    sys: &SecondOrderSystem,
    c: &Coefficients,
    omega: &[f64],
    opts: &LyapunovOptions,
) -> Result<Floquet, FloquetError> {
    check_frequencies(c, omega)?;
    let p = omega.len();
    let columns = p + opts.extra;
    if opts.extra == 0 || columns > 2 * sys.dofs() {
        return Err(FloquetError::Integration(format!(
            "{} perturbations beyond the {p} tangents asked for, of at most {}: at least one, and no more than the state has",
            opts.extra,
            2 * sys.dofs() - p.min(2 * sys.dofs())
        )));
    }
    if opts.steps == 0 || opts.window < 2 {
        return Err(FloquetError::Integration(
            "the Lyapunov exponents need at least one step per period and a window of two periods".into(),
        ));
    }
    let prop = Propagator::new(sys, c, omega, opts.max_condition)?;
    let two_pi = 2.0 * std::f64::consts::PI;
    let w_max = omega.iter().copied().fold(0.0, f64::max);
    let lowest = two_pi / omega.iter().copied().fold(f64::INFINITY, f64::min);
    let h = two_pi / w_max / opts.steps as f64;
    let uniform = prop.shape(h);
    let mut eta = start(
        &prop.modal(&tangents(c, omega, 0.0)),
        &random_columns(c.dofs(), opts.extra),
        &prop,
    );
    let t_start = opts.transient as f64 * lowest;
    let t_end = t_start + opts.window as f64 * lowest;
    let mut trace = Trace {
        t: Vec::new(),
        growth: Vec::new(),
    };
    let mut growth = vec![0.0; columns];
    let (mut t, mut since) = (0.0f64, 0usize);
    let mut before = prop.gaps(0.0);
    let mut shapes = ShapeTable::new(opts.kink_fractions);
    let mut record = Record::default();
    let t_record = 0.5 * (t_start + t_end);
    let probes = probes(&prop, c.dofs());
    while t < t_end {
        let after = prop.gaps(t + h);
        let mut at: Vec<f64> = prop
            .crossings(t, t + h, &before, &after)
            .into_iter()
            .map(|x| (x - t) / h)
            .collect();
        at.sort_by(f64::total_cmp);
        let (shape, dt) = shapes.to(&prop, &uniform, &at);
        let kernel = prop.kernel(&shape, t);
        if dt < h {
            t += dt;
            before = prop.gaps(t);
        } else {
            t += h;
            before = after;
        }
        eta = kernel.apply(&eta, faer::Par::Seq);
        if t >= t_record && columns > p {
            let x = probes
                .iter()
                .map(|row| {
                    row.iter()
                        .enumerate()
                        .map(|(k, r)| r.re * eta.re[(k, p)] - r.im * eta.im[(k, p)])
                        .sum()
                })
                .collect();
            record.push(t, growth[p], x);
        }
        since += 1;
        if since < opts.orthonormalize_every && t < t_end {
            continue;
        }
        // The carried tangents' growth is the trivial exponents'; they go on
        // normalized. The other columns are orthonormalized against the
        // torus's own tangents at t, R's diagonal their growth.
        let carried = eta.column_norms();
        let exact = prop.modal(&tangents(c, omega, t));
        let (next, transverse) = advance(&exact, &eta, p);
        let logs: Vec<f64> = carried[..p].iter().map(|x| x.ln()).chain(transverse).collect();
        eta = next;
        if logs.iter().any(|x| !x.is_finite()) {
            return Err(FloquetError::Integration(
                "a perturbation along the torus is not finite".into(),
            ));
        }
        for (g, l) in growth.iter_mut().zip(&logs) {
            *g += l;
        }
        if t >= t_start {
            trace.t.push(t);
            trace.growth.push(growth.clone());
        }
        since = 0;
    }
    if trace.t.len() < 4 {
        return Err(FloquetError::Integration("the window holds too few steps".into()));
    }
    let mut f = verdict(&trace, p, lowest);
    if columns > p {
        f.growing_frequency_hz = record.frequency(f.exponents[p][0], h);
    }
    Ok(f)
}

/// The rows whose real products with a column of η are what the growing
/// perturbation's frequency is read from: the contact gaps where the model
/// has scalar-gap contacts (what the contact sees), else a fixed
/// combination of every dof's displacement (which sees every mode).
fn probes(prop: &Propagator, n: usize) -> Vec<Vec<c64>> {
    let gaps = prop.gap_rows();
    if !gaps.is_empty() {
        return gaps;
    }
    let weights: Vec<f64> = random_columns(n, 1).col(0).iter().take(n).copied().collect();
    vec![prop.displacement_row(&weights)]
}

/// The probes of the first transverse column at each step of the window's
/// second half, with that column's growth accumulated up to then: once the
/// column has turned to the most growing perturbation, the strongest line
/// of its probes is the frequency at which that perturbation grows (one of
/// its lines ±f + k·Ω).
#[derive(Default)]
struct Record {
    t: Vec<f64>,
    growth: Vec<f64>,
    x: Vec<Vec<f64>>,
}

impl Record {
    fn push(&mut self, t: f64, growth: f64, x: Vec<f64>) {
        self.t.push(t);
        self.growth.push(growth);
        self.x.push(x);
    }

    /// The strongest line [Hz] over the probes, their growth at `rate`
    /// [1/s] removed, resampled every `h` (a step cut short at a gap's
    /// crossing makes the samples uneven) by linear interpolation.
    fn frequency(&self, rate: f64, h: f64) -> Option<f64> {
        let (first, last) = (*self.t.first()?, *self.t.last()?);
        let count = ((last - first) / h) as usize;
        if count < 64 {
            return None;
        }
        let scale: Vec<f64> = (0..self.t.len())
            .map(|k| (self.growth[k] - self.growth[0] - rate * (self.t[k] - first)).exp())
            .collect();
        let line = |a: usize| {
            let mut j = 0;
            let uniform: Vec<f64> = (0..count)
                .map(|i| {
                    let t = first + i as f64 * h;
                    while j + 2 < self.t.len() && self.t[j + 1] < t {
                        j += 1;
                    }
                    let (t0, t1) = (self.t[j], self.t[j + 1]);
                    let w = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
                    self.x[j][a] * scale[j] * (1.0 - w) + self.x[j + 1][a] * scale[j + 1] * w
                })
                .collect();
            squeal_time::signal::spectral_lines(&uniform, 1.0 / h, 1, 0.0)
                .first()
                .copied()
        };
        (0..self.x[0].len())
            .filter_map(line)
            .max_by(|a, b| a.amplitude.total_cmp(&b.amplitude))
            .map(|l| l.frequency_hz)
    }
}

/// The shapes of steps cut short by a gap's crossing of 0: exact, or one of
/// M fractions of h, each made when first needed.
struct ShapeTable {
    fractions: usize,
    made: Vec<Option<Rc<StepShape>>>,
}

impl ShapeTable {
    fn new(fractions: usize) -> Self {
        ShapeTable {
            fractions,
            made: vec![None; fractions + 1],
        }
    }

    /// The shape and length of the step from t whose gaps cross 0 at
    /// t + `at`·h, `at` in (0, 1] sorted (none: the uniform step): the step
    /// ends at the first crossing that is not within rounding (exact) or
    /// half a fraction (quantized) of its start, or at t + h.
    fn to(&mut self, prop: &Propagator, uniform: &Rc<StepShape>, at: &[f64]) -> (Rc<StepShape>, f64) {
        let h = uniform.h();
        if self.fractions == 0 {
            return match at.iter().find(|&&a| a > 1e-6) {
                Some(&a) if a < 1.0 - 1e-9 => (prop.shape(a * h), a * h),
                _ => (Rc::clone(uniform), h),
            };
        }
        let m = at
            .iter()
            .map(|a| (a * self.fractions as f64).round() as usize)
            .find(|&m| m > 0)
            .unwrap_or(self.fractions);
        if m >= self.fractions {
            return (Rc::clone(uniform), h);
        }
        let dt = h * m as f64 / self.fractions as f64;
        let shape = self.made[m].get_or_insert_with(|| prop.shape(dt));
        (Rc::clone(shape), dt)
    }
}

/// The Lyapunov verdict from the window's `trace`: the first `p` columns
/// are the trivial exponents.
fn verdict(trace: &Trace, p: usize, period: f64) -> Floquet {
    let lambda = trace.exponents();
    let leading = (p..lambda.len()).max_by(|&a, &b| lambda[a].total_cmp(&lambda[b]));
    let max_real = leading.map_or(f64::NEG_INFINITY, |i| lambda[i]);
    let trivial_error = lambda[..p].iter().map(|x| x.abs()).fold(0.0, f64::max);
    let window_spread = leading.map(|i| trace.spread(i));
    let mut f = Floquet {
        exponents: lambda.iter().map(|&x| [x, 0.0]).collect(),
        multiplier_moduli: lambda.iter().map(|x| (x * period).exp()).collect(),
        period,
        trivial: (0..p).collect(),
        max_real,
        trivial_error,
        stable: false,
        basis_modes: None,
        method: FloquetMethod::Lyapunov,
        window_spread,
        growing_frequency_hz: None,
        growing: Vec::new(),
    };
    f.stable = max_real * period <= f.growth_bar();
    f
}

/// The carried columns for the next stretch: the first p (the carried
/// tangents) normalized, the others Q of the QR of [T | them] without T's
/// columns, T the torus's tangents `exact` (orthonormal in the norm of
/// [`Modal::stacked`], and orthogonal to T); with the logarithms of the
/// others' R diagonal, their growth since the last orthonormalization.
fn advance(exact: &Modal, carried: &Modal, p: usize) -> (Modal, Vec<f64>) {
    let columns = carried.re.ncols();
    let x = exact.stacked();
    let y = carried.stacked();
    let both = Mat::from_fn(x.nrows(), columns, |r, col| {
        if col < p {
            x[(r, col)]
        } else {
            y[(r, col)]
        }
    });
    let qr = both.qr();
    let r = qr.thin_R();
    let logs = (p..columns).map(|i| r[(i, i)].abs().ln()).collect();
    let q = qr.compute_thin_Q();
    let norms = carried.column_norms();
    // Q's columns with R's diagonal made positive, so that a column goes on
    // without a change of sign.
    let next = Mat::from_fn(x.nrows(), columns, |row, col| {
        if col < p {
            y[(row, col)] / norms[col]
        } else {
            q[(row, col)] * r[(col, col)].signum()
        }
    });
    (Modal::unstacked(&next), logs)
}

/// The first columns: the tangents `exact`, then the perturbations
/// `random` (2n × extra, in y) orthonormalized against them.
fn start(exact: &Modal, random: &Mat<f64>, prop: &Propagator) -> Modal {
    let p = exact.re.ncols();
    let r = prop.modal(random);
    let join = |a: &Mat<f64>, b: &Mat<f64>| {
        Mat::from_fn(a.nrows(), p + b.ncols(), |row, col| {
            if col < p {
                a[(row, col)]
            } else {
                b[(row, col - p)]
            }
        })
    };
    let carried = Modal {
        re: join(&exact.re, &r.re),
        im: join(&exact.im, &r.im),
    };
    advance(exact, &carried, p).0
}

/// ∂y/∂τⱼ, y = (u, u̇), of the torus with coefficients `c` at time `t`
/// (phases τ = ωt), 2n × p: u = Σ a cos k·τ + b sin k·τ gives
/// ∂u/∂τⱼ = Σ kⱼ (b cos − a sin), ∂u̇/∂τⱼ = −Σ kⱼ (k·ω)(a cos + b sin).
fn tangents(c: &Coefficients, omega: &[f64], t: f64) -> Mat<f64> {
    let (n, p) = (c.dofs(), omega.len());
    let mut y = Mat::<f64>::zeros(2 * n, p);
    for (r, k) in c.k.iter().enumerate() {
        let rate: f64 = k.iter().zip(omega).map(|(&kj, w)| kj as f64 * w).sum();
        let (sn, cs) = (rate * t).sin_cos();
        for (j, &kj) in k.iter().enumerate() {
            let kj = kj as f64;
            if kj == 0.0 {
                continue;
            }
            for d in 0..n {
                let (a, b) = (c.cos[r][d], c.sin[r][d]);
                y[(d, j)] += kj * (b * cs - a * sn);
                y[(n + d, j)] -= kj * rate * (a * cs + b * sn);
            }
        }
    }
    y
}

/// `extra` fixed pseudo-random perturbations of every dof, both halves
/// (2n × extra).
fn random_columns(n: usize, extra: usize) -> Mat<f64> {
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    Mat::from_fn(2 * n, extra, |_, _| {
        // SplitMix64: reproducible, with no dependence on a crate's stream.
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    })
}
