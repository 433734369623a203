//! The time-integration run: from an initial state, integrate until
//! the vibration envelope is stationary (RMS over successive windows), with a
//! cap on simulated time, keeping the last stationary stretch sampled
//! uniformly for spectra, limit cycles and amplitudes.

use std::time::Instant;

use super::dopri5::{Dopri5, Dopri5Options, IntegrationError, Rhs};
use super::generalized_alpha::{GeneralizedAlpha, GeneralizedAlphaOptions, NewtonSystem};
use squeal_core::system::{Scratch, SecondOrderSystem};

/// Which scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Dormand–Prince 5(4), adaptive, dense output.
    RungeKutta,
    /// Generalized-α, fixed step, Newton with exact tangent.
    Implicit,
}

/// Settings of a run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    pub method: Method,
    /// Cap on simulated time \[s\].
    pub t_end: f64,
    /// Integrate exactly to `t_end`, without the stationarity stop.
    pub fixed_end: bool,
    pub rtol: f64,
    /// Absolute tolerance on displacements \[m\]; velocities use atol·ω_ref.
    pub atol: f64,
    /// Reference angular frequency for the velocity tolerance and defaults.
    pub omega_ref: f64,
    /// Step of the implicit scheme \[s\].
    pub dt: f64,
    /// ρ∞ of the implicit scheme.
    pub rho_inf: f64,
    /// How the implicit scheme solves its Newton equations.
    pub newton: NewtonSystem,
    /// Sampling rate of the recorded signals \[Hz\] (RK; the implicit scheme
    /// records every step).
    pub fs: f64,
    /// Length of one envelope window \[s\].
    pub window: f64,
    /// Stationary when this many successive window RMS values agree…
    pub stationary_windows: usize,
    /// …within this relative spread.
    pub stationary_tol: f64,
    /// Dofs whose deviation forms the monitored envelope (default all).
    pub monitor: Vec<usize>,
}

/// The state at one time.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct State {
    pub t: f64,
    pub u: Vec<f64>,
    pub v: Vec<f64>,
}

/// What a run produced.
#[derive(Clone, Debug)]
pub struct Run {
    pub initial: State,
    pub last: State,
    /// Whether the stationarity test passed: at the stop, or with
    /// `fixed_end` over the last windows (false: stopped at `t_end` unsettled).
    pub stationary: bool,
    /// Start of the recorded stationary stretch \[s\].
    pub t_steady: f64,
    /// Sampling rate of the record \[Hz\].
    pub fs: f64,
    /// Recorded displacements: `u[dof][sample]`.
    pub u: Vec<Vec<f64>>,
    /// Recorded velocities: `v[dof][sample]`.
    pub v: Vec<Vec<f64>>,
    /// Window RMS of the monitored envelope, one per window.
    pub envelope: Vec<f64>,
    pub steps: usize,
    pub rejected: usize,
    pub evaluations: usize,
    /// Wall time of the integration alone \[s\].
    pub wall_time_s: f64,
}

/// y = [u − u_ref; v]: integrating the deviation from the static state makes
/// the error control see the vibration, not the static offset.
struct Deviation<'a> {
    sys: &'a SecondOrderSystem,
    u_ref: &'a [f64],
    s: Scratch,
    u: Vec<f64>,
}

impl Rhs for Deviation<'_> {
    fn dim(&self) -> usize {
        2 * self.sys.dofs()
    }
    fn eval(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        let n = self.sys.dofs();
        for i in 0..n {
            self.u[i] = self.u_ref[i] + y[i];
        }
        dy[..n].copy_from_slice(&y[n..]);
        let (vel, acc) = (&y[n..], &mut dy[n..]);
        self.sys.acceleration(&self.u, vel, acc, &mut self.s);
    }
}

/// Ring buffer of sample frames [u − u_ref | v].
struct Record {
    n: usize,
    cap: usize,
    data: Vec<f64>,
    len: usize,
    head: usize,
}

impl Record {
    fn new(n: usize, cap: usize) -> Self {
        Record {
            n,
            cap,
            data: vec![0.0; cap * 2 * n],
            len: 0,
            head: 0,
        }
    }
    fn push(&mut self, y: &[f64]) {
        let w = 2 * self.n;
        self.data[self.head * w..(self.head + 1) * w].copy_from_slice(y);
        self.head = (self.head + 1) % self.cap;
        self.len = (self.len + 1).min(self.cap);
    }
    fn unroll(&self, u_ref: &[f64]) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
        let (n, w) = (self.n, 2 * self.n);
        let start = (self.head + self.cap - self.len) % self.cap;
        let mut u = vec![Vec::with_capacity(self.len); n];
        let mut v = vec![Vec::with_capacity(self.len); n];
        for k in 0..self.len {
            let f = &self.data[((start + k) % self.cap) * w..][..w];
            for i in 0..n {
                u[i].push(u_ref[i] + f[i]);
                v[i].push(f[n + i]);
            }
        }
        (u, v)
    }
}

/// Envelope monitor: RMS and peak of ‖deviation over monitored dofs‖ per
/// window. Both must settle: the RMS of a long window averages out a slow beat
/// (a decaying transient of a stable mode), its peak does not.
struct Monitor {
    dofs: Vec<usize>,
    per_window: usize,
    acc: f64,
    max: f64,
    count: usize,
    windows: Vec<f64>,
    peaks: Vec<f64>,
}

impl Monitor {
    fn push(&mut self, y: &[f64]) -> bool {
        let sq = self.dofs.iter().map(|&d| y[d] * y[d]).sum::<f64>();
        self.acc += sq;
        self.max = self.max.max(sq.sqrt());
        self.count += 1;
        if self.count == self.per_window {
            self.windows.push((self.acc / self.count as f64).sqrt());
            self.peaks.push(self.max);
            self.acc = 0.0;
            self.max = 0.0;
            self.count = 0;
            return true;
        }
        false
    }
    fn stationary(&self, k: usize, tol: f64) -> bool {
        let settled = |series: &[f64]| {
            if series.len() < k + 1 {
                return false;
            }
            let last = &series[series.len() - k..];
            let mean = last.iter().sum::<f64>() / k as f64;
            let (lo, hi) = last
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
            mean > 0.0 && (hi - lo) <= tol * mean || mean < 1e-300
        };
        settled(&self.windows) && settled(&self.peaks)
    }
}

/// Integrates `sys` from (u0, v0) at t = 0, deviations measured from `u_ref`.
pub fn integrate(
    sys: &SecondOrderSystem,
    u_ref: &[f64],
    u0: &[f64],
    v0: &[f64],
    opt: &RunOptions,
    progress: &mut dyn FnMut(f64),
) -> Result<Run, IntegrationError> {
    let n = sys.dofs();
    let clock = Instant::now();
    let fs = match opt.method {
        Method::RungeKutta => opt.fs,
        Method::Implicit => 1.0 / opt.dt,
    };
    let per_window = ((opt.window * fs).round() as usize).max(8);
    let cap = per_window * opt.stationary_windows.max(1);
    let mut record = Record::new(n, cap);
    let monitor_dofs = if opt.monitor.is_empty() {
        (0..n).collect()
    } else {
        opt.monitor.clone()
    };
    let mut mon = Monitor {
        dofs: monitor_dofs,
        per_window,
        acc: 0.0,
        max: 0.0,
        count: 0,
        windows: Vec::new(),
        peaks: Vec::new(),
    };
    let mut y: Vec<f64> = u0
        .iter()
        .zip(u_ref)
        .map(|(a, b)| a - b)
        .chain(v0.iter().copied())
        .collect();
    let initial = State {
        t: 0.0,
        u: u0.to_vec(),
        v: v0.to_vec(),
    };
    let mut stationary = false;
    let mut sample = 0usize;
    let dt_s = 1.0 / fs;
    record.push(&y);
    mon.push(&y);
    let (steps, rejected, evaluations, t_last);
    let mut last_report = 0.0;
    match opt.method {
        Method::RungeKutta => {
            let mut atol = vec![opt.atol; n];
            atol.extend(std::iter::repeat_n(opt.atol * opt.omega_ref, n));
            // h_max = 1/fs keeps the dense-output interpolation well inside its accuracy.
            let mut rk = Dopri5::new(
                0.0,
                &y,
                Dopri5Options {
                    rtol: opt.rtol,
                    atol,
                    h_max: f64::INFINITY,
                    h0: 0.0,
                },
            );
            let mut rhs = Deviation {
                sys,
                u_ref,
                s: sys.scratch(),
                u: vec![0.0; n],
            };
            'outer: while rk.t() < opt.t_end {
                rk.step(&mut rhs, opt.t_end)?;
                while (sample + 1) as f64 * dt_s <= rk.t() + 1e-15 * rk.t() {
                    sample += 1;
                    rk.dense(sample as f64 * dt_s, &mut y);
                    record.push(&y);
                    if mon.push(&y)
                        && !opt.fixed_end
                        && mon.stationary(opt.stationary_windows, opt.stationary_tol)
                    {
                        stationary = true;
                        break 'outer;
                    }
                }
                if rk.t() - last_report > 0.01 * opt.t_end {
                    last_report = rk.t();
                    progress(rk.t());
                }
            }
            let t_stop = if stationary { sample as f64 * dt_s } else { rk.t() };
            if !stationary {
                y.copy_from_slice(rk.y());
            }
            steps = rk.steps;
            rejected = rk.rejected;
            evaluations = rk.evaluations;
            t_last = t_stop;
        }
        Method::Implicit => {
            let mut ga = GeneralizedAlpha::about(
                sys,
                u_ref,
                0.0,
                u0,
                v0,
                GeneralizedAlphaOptions {
                    rho_inf: opt.rho_inf,
                    system: opt.newton,
                    ..GeneralizedAlphaOptions::new(opt.dt)
                },
            );
            let total = (opt.t_end / opt.dt).round() as usize;
            for k in 0..total {
                ga.step(sys)?;
                for i in 0..n {
                    y[i] = ga.u[i] - u_ref[i];
                    y[n + i] = ga.v[i];
                }
                record.push(&y);
                if mon.push(&y)
                    && !opt.fixed_end
                    && mon.stationary(opt.stationary_windows, opt.stationary_tol)
                {
                    stationary = true;
                    break;
                }
                if k % 1000 == 0 {
                    progress(ga.t);
                }
            }
            steps = ga.steps;
            rejected = 0;
            evaluations = ga.newton_iterations;
            t_last = ga.t;
        }
    }
    progress(t_last);
    // Run to the end: the same test on the last windows says whether the
    // record is stationary.
    if opt.fixed_end {
        stationary = mon.stationary(opt.stationary_windows, opt.stationary_tol);
    }
    let (u, v) = record.unroll(u_ref);
    let t_steady = t_last - (record.len.saturating_sub(1)) as f64 * dt_s;
    let last = State {
        t: t_last,
        u: (0..n).map(|i| u_ref[i] + y[i]).collect(),
        v: y[n..].to_vec(),
    };
    Ok(Run {
        initial,
        last,
        stationary,
        t_steady,
        fs,
        u,
        v,
        envelope: mon.windows,
        steps,
        rejected,
        evaluations,
        wall_time_s: clock.elapsed().as_secs_f64(),
    })
}
