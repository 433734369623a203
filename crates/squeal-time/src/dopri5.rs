//! Dormand–Prince 5(4) explicit Runge–Kutta pair with FSAL, PI step-size control
//! and 4th-order continuous (dense) output (Hairer, Nørsett & Wanner, *Solving
//! ODEs I*, §II.4–II.6; coefficients of their DOPRI5 code).
//!
//! Written here rather than taken from a crate: the crates that offer it
//! (diffsol has only Tsit45 as explicit method; russell_ode and
//! differential-equations bring their own matrix and vector types) would put a
//! copy between our allocation-free right-hand side and the solver at each of
//! the ~10⁵ stages of a squeal run, and we need step-level control (windows,
//! stationarity checks, resampling from the dense output) anyway. The scheme is
//! validated against analytic solutions (order 5 measured), van der Pol
//! reference values and scipy's DOP853.

/// A first-order right-hand side y' = f(t, y).
pub trait Rhs {
    fn dim(&self) -> usize;
    /// Writes f(t, y) into `dy`.
    fn eval(&mut self, t: f64, y: &[f64], dy: &mut [f64]);
}

/// Tolerances and limits.
#[derive(Clone, Debug)]
pub struct Dopri5Options {
    pub rtol: f64,
    /// Absolute tolerance, per component (length 1 = the same for all).
    pub atol: Vec<f64>,
    /// Largest step (also bounds the dense-output interval).
    pub h_max: f64,
    /// First step (0 = automatic).
    pub h0: f64,
}

impl Default for Dopri5Options {
    fn default() -> Self {
        Dopri5Options {
            rtol: 1e-6,
            atol: vec![1e-9],
            h_max: f64::INFINITY,
            h0: 0.0,
        }
    }
}

/// An integration failure.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum IntegrationError {
    #[error("step size underflow at t = {t:e} (h = {h:e}): the problem is too stiff for the explicit scheme or the solution blows up; try the implicit scheme")]
    StepUnderflow { t: f64, h: f64 },
    #[error("non-finite state at t = {t:e}: the solution diverged")]
    NonFinite { t: f64 },
    #[error("Newton did not converge at t = {t:e} in {iterations} iterations; reduce the time step")]
    Newton { t: f64, iterations: usize },
}

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Component `i` of an absolute tolerance given per component or as one value
/// for all (a free function: `step` holds the stage buffers borrowed).
fn atol_at(atol: &[f64], i: usize) -> f64 {
    if atol.len() == 1 {
        atol[0]
    } else {
        atol[i]
    }
}

/// The integrator state. Each [`Dopri5::step`] takes one accepted step; the
/// dense output then covers [t_prev, t].
#[derive(Clone, Debug)]
pub struct Dopri5 {
    opt: Dopri5Options,
    t: f64,
    t_prev: f64,
    h: f64,
    y: Vec<f64>,
    k: [Vec<f64>; 7],
    ytmp: Vec<f64>,
    ynew: Vec<f64>,
    /// Dense-output coefficients of the last step.
    rc: [Vec<f64>; 5],
    err_old: f64,
    started: bool,
    pub steps: usize,
    pub rejected: usize,
    pub evaluations: usize,
}

impl Dopri5 {
    pub fn new(t0: f64, y0: &[f64], opt: Dopri5Options) -> Self {
        let n = y0.len();
        let z = || vec![0.0; n];
        Dopri5 {
            opt,
            t: t0,
            t_prev: t0,
            h: 0.0,
            y: y0.to_vec(),
            k: [z(), z(), z(), z(), z(), z(), z()],
            ytmp: z(),
            ynew: z(),
            rc: [y0.to_vec(), z(), z(), z(), z()],
            err_old: 1e-4,
            started: false,
            steps: 0,
            rejected: 0,
            evaluations: 0,
        }
    }

    pub fn t(&self) -> f64 {
        self.t
    }
    pub fn y(&self) -> &[f64] {
        &self.y
    }
    /// Start of the last step's interval.
    pub fn t_prev(&self) -> f64 {
        self.t_prev
    }

    fn atol(&self, i: usize) -> f64 {
        atol_at(&self.opt.atol, i)
    }

    /// Error-weighted RMS norm.
    fn wnorm(&self, x: &[f64], y: &[f64]) -> f64 {
        let n = x.len();
        let s: f64 = (0..n)
            .map(|i| {
                let sc = self.atol(i) + self.opt.rtol * y[i].abs();
                (x[i] / sc).powi(2)
            })
            .sum();
        (s / n as f64).sqrt()
    }

    /// Initial step (Hairer's HINIT).
    fn initial_step<R: Rhs>(&mut self, rhs: &mut R) -> f64 {
        let d0 = self.wnorm(&self.y, &self.y);
        let d1 = self.wnorm(&self.k[0], &self.y);
        let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        h0 = h0.min(self.opt.h_max);
        for i in 0..self.y.len() {
            self.ytmp[i] = self.y[i] + h0 * self.k[0][i];
        }
        let mut f1 = std::mem::take(&mut self.k[1]);
        rhs.eval(self.t + h0, &self.ytmp, &mut f1);
        self.evaluations += 1;
        let diff: Vec<f64> = f1.iter().zip(&self.k[0]).map(|(a, b)| a - b).collect();
        self.k[1] = f1;
        let d2 = self.wnorm(&diff, &self.y) / h0;
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(0.2)
        };
        (100.0 * h0).min(h1).min(self.opt.h_max)
    }

    /// Takes one accepted step, not beyond `t_stop`.
    pub fn step<R: Rhs>(&mut self, rhs: &mut R, t_stop: f64) -> Result<(), IntegrationError> {
        let n = self.y.len();
        if !self.started {
            let mut k0 = std::mem::take(&mut self.k[0]);
            rhs.eval(self.t, &self.y, &mut k0);
            self.k[0] = k0;
            self.evaluations += 1;
            self.h = if self.opt.h0 > 0.0 {
                self.opt.h0
            } else {
                self.initial_step(rhs)
            };
            self.started = true;
        }
        loop {
            let mut h = self.h.min(self.opt.h_max);
            // Stretch a step that would leave less than 1 % of itself to t_stop.
            let last = self.t + 1.01 * h >= t_stop;
            if last {
                h = t_stop - self.t;
            }
            if h.abs() <= 1e-14 * self.t.abs().max(1.0) {
                return Err(IntegrationError::StepUnderflow { t: self.t, h });
            }
            let t = self.t;
            let [k1, k2, k3, k4, k5, k6, k7] = &mut self.k;
            let y = &self.y;
            let yt = &mut self.ytmp;
            for i in 0..n {
                yt[i] = y[i] + h * A21 * k1[i];
            }
            rhs.eval(t + C2 * h, yt, k2);
            for i in 0..n {
                yt[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
            }
            rhs.eval(t + C3 * h, yt, k3);
            for i in 0..n {
                yt[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
            }
            rhs.eval(t + C4 * h, yt, k4);
            for i in 0..n {
                yt[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
            }
            rhs.eval(t + C5 * h, yt, k5);
            for i in 0..n {
                yt[i] = y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
            }
            rhs.eval(t + h, yt, k6);
            let yn = &mut self.ynew;
            for i in 0..n {
                yn[i] = y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
            }
            rhs.eval(t + h, yn, k7);
            self.evaluations += 6;
            // Error estimate, scaled by max(|y|, |y_new|).
            let mut s = 0.0;
            for i in 0..n {
                let e = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
                let sc = atol_at(&self.opt.atol, i) + self.opt.rtol * y[i].abs().max(yn[i].abs());
                s += (e / sc).powi(2);
            }
            let err = (s / n as f64).sqrt();
            if !err.is_finite() {
                if h < 1e-300 {
                    return Err(IntegrationError::NonFinite { t });
                }
                self.h = 0.1 * h;
                self.rejected += 1;
                continue;
            }
            // PI controller (Hairer: β = 0.04, exponent 0.2 − 0.75β).
            let fac11 = err.powf(0.17);
            let mut fac = fac11 / self.err_old.powf(0.04) / 0.9;
            fac = fac.clamp(1.0 / 10.0, 5.0);
            if err <= 1.0 {
                self.err_old = err.max(1e-4);
                // Dense output coefficients.
                for i in 0..n {
                    let ydiff = yn[i] - y[i];
                    let bspl = h * k1[i] - ydiff;
                    self.rc[0][i] = y[i];
                    self.rc[1][i] = ydiff;
                    self.rc[2][i] = bspl;
                    self.rc[3][i] = ydiff - h * k7[i] - bspl;
                    self.rc[4][i] =
                        h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
                }
                std::mem::swap(k1, k7);
                std::mem::swap(&mut self.y, &mut self.ynew);
                if self.y.iter().any(|v| !v.is_finite()) {
                    return Err(IntegrationError::NonFinite { t: t + h });
                }
                self.t_prev = t;
                self.t = if last { t_stop } else { t + h };
                self.h = h / fac;
                if last {
                    // Do not let the shortened last step shrink the next one.
                    self.h = self.h.max(h);
                }
                self.steps += 1;
                return Ok(());
            }
            self.rejected += 1;
            self.h = h / (fac11 / 0.9).min(5.0);
        }
    }

    /// Dense output y(t) for t in [t_prev, t] of the last step, into `out`.
    pub fn dense(&self, t: f64, out: &mut [f64]) {
        let h = self.t - self.t_prev;
        let th = if h > 0.0 { (t - self.t_prev) / h } else { 1.0 };
        let th1 = 1.0 - th;
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.rc[0][i]
                + th * (self.rc[1][i] + th1 * (self.rc[2][i] + th * (self.rc[3][i] + th1 * self.rc[4][i])));
        }
    }

    /// Dense output of one component.
    pub fn dense_component(&self, t: f64, i: usize) -> f64 {
        let h = self.t - self.t_prev;
        let th = if h > 0.0 { (t - self.t_prev) / h } else { 1.0 };
        let th1 = 1.0 - th;
        self.rc[0][i]
            + th * (self.rc[1][i] + th1 * (self.rc[2][i] + th * (self.rc[3][i] + th1 * self.rc[4][i])))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y'' = −y as a first-order system: y = (cos t, −sin t).
    struct Harmonic;
    impl Rhs for Harmonic {
        fn dim(&self) -> usize {
            2
        }
        fn eval(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
            dy[0] = y[1];
            dy[1] = -y[0];
        }
    }

    fn error_at(h: f64) -> f64 {
        let opt = Dopri5Options {
            rtol: 1.0,
            atol: vec![1e10],
            h_max: h,
            h0: h,
        };
        let mut s = Dopri5::new(0.0, &[1.0, 0.0], opt);
        while s.t() < 10.0 {
            s.step(&mut Harmonic, 10.0).unwrap();
        }
        (s.y()[0] - 10f64.cos()).abs().max((s.y()[1] + 10f64.sin()).abs())
    }

    #[test]
    fn fixed_step_convergence_order_is_five() {
        let (e1, e2) = (error_at(0.1), error_at(0.05));
        let order = (e1 / e2).log2();
        assert!(
            (order - 5.0).abs() < 0.3,
            "observed order {order} ({e1:e}, {e2:e})"
        );
    }

    #[test]
    fn adaptive_meets_tolerance_and_dense_output_is_accurate() {
        let opt = Dopri5Options {
            rtol: 1e-10,
            atol: vec![1e-12],
            ..Default::default()
        };
        let mut s = Dopri5::new(0.0, &[1.0, 0.0], opt);
        let mut worst: f64 = 0.0;
        let mut out = [0.0; 2];
        while s.t() < 20.0 {
            s.step(&mut Harmonic, 20.0).unwrap();
            for j in 1..4 {
                let t = s.t_prev() + (s.t() - s.t_prev()) * j as f64 / 4.0;
                s.dense(t, &mut out);
                worst = worst.max((out[0] - t.cos()).abs());
            }
        }
        assert!((s.t() - 20.0).abs() < 1e-15);
        assert!((s.y()[0] - 20f64.cos()).abs() < 1e-8, "end error");
        assert!(worst < 1e-7, "dense output error {worst:e}");
    }
}
