//! Both integrators against analytic solutions (with their convergence orders),
//! van der Pol reference values, and each other on a contact model.

use squeal::model::examples;
use squeal::stability::FirstOrder;
use squeal::statics::{solve_static, StaticOptions};
use squeal::system::SecondOrderSystem;
use squeal::test_problems::{van_der_pol, LinearOscillator, VAN_DER_POL_EPS1_MAX_X, VAN_DER_POL_EPS1_PERIOD};
use squeal::time_integration::dopri5::{Dopri5, Dopri5Options, Rhs};
use squeal::time_integration::generalized_alpha::{GeneralizedAlpha, GeneralizedAlphaOptions, NewtonSystem};
use squeal::time_integration::{integrate, Method, RunOptions};

/// First-order form of a SecondOrderSystem for direct Dopri5 use.
struct FirstOrderForm<'a> {
    sys: &'a SecondOrderSystem,
    s: squeal::system::Scratch,
}
impl Rhs for FirstOrderForm<'_> {
    fn dim(&self) -> usize {
        2 * self.sys.dofs()
    }
    fn eval(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        let n = self.sys.dofs();
        dy[..n].copy_from_slice(&y[n..]);
        let (u, v) = y.split_at(n);
        self.sys.acceleration(u, v, &mut dy[n..], &mut self.s);
    }
}

fn osc() -> LinearOscillator {
    LinearOscillator {
        m: 2.0,
        c: 0.8,
        k: 800.0,
        f: 40.0,
        x0: 0.3,
    }
}

#[test]
fn runge_kutta_reproduces_damped_linear_response() {
    let o = osc();
    let sys = o.system();
    for rtol in [1e-6, 1e-9, 1e-12] {
        let opt = Dopri5Options {
            rtol,
            atol: vec![rtol * 1e-2],
            ..Default::default()
        };
        let mut rk = Dopri5::new(0.0, &[o.x0, 0.0], opt);
        let mut rhs = FirstOrderForm {
            sys: &sys,
            s: sys.scratch(),
        };
        while rk.t() < 3.0 {
            rk.step(&mut rhs, 3.0).unwrap();
        }
        let (x, v) = o.exact(3.0);
        let err = (rk.y()[0] - x).abs().max((rk.y()[1] - v).abs() / 20.0);
        // Global error within a modest multiple of the tolerance.
        assert!(err < 200.0 * rtol * 0.3, "rtol {rtol:e}: error {err:e}");
    }
}

fn ga_error(h: f64, rho: f64) -> f64 {
    let o = osc();
    let sys = o.system();
    let mut ga = GeneralizedAlpha::new(
        &sys,
        0.0,
        &[o.x0],
        &[0.0],
        GeneralizedAlphaOptions {
            rho_inf: rho,
            ..GeneralizedAlphaOptions::new(h)
        },
    );
    let steps = (2.0 / h).round() as usize;
    for _ in 0..steps {
        ga.step(&sys).unwrap();
    }
    let (x, _) = o.exact(ga.t);
    (ga.u[0] - x).abs()
}

#[test]
fn generalized_alpha_is_second_order_and_converges() {
    for rho in [1.0, 0.8] {
        let (e1, e2, e3) = (ga_error(2e-3, rho), ga_error(1e-3, rho), ga_error(5e-4, rho));
        let (p1, p2) = ((e1 / e2).log2(), (e2 / e3).log2());
        assert!(
            (p1 - 2.0).abs() < 0.15 && (p2 - 2.0).abs() < 0.15,
            "ρ∞ = {rho}: orders {p1}, {p2}"
        );
        assert!(e3 < 1e-4, "error {e3:e}");
    }
}

/// Upward zero crossings (linearly interpolated) and maxima (parabola through
/// the top three samples) of a sampled signal.
fn crossings_and_peaks(x: &[f64], fs: f64) -> (Vec<f64>, Vec<f64>) {
    let (mut zc, mut peaks) = (Vec::new(), Vec::new());
    for i in 1..x.len() - 1 {
        if x[i - 1] < 0.0 && x[i] >= 0.0 {
            zc.push((i as f64 - 1.0 + x[i - 1] / (x[i - 1] - x[i])) / fs);
        }
        if x[i] > x[i - 1] && x[i] >= x[i + 1] && x[i] > 0.0 {
            let (a, b, c) = (x[i - 1], x[i], x[i + 1]);
            let d = 0.5 * (a - c) / (a - 2.0 * b + c);
            peaks.push(b - 0.25 * (a - c) * d);
        }
    }
    (zc, peaks)
}

fn vdp_opts(method: Method) -> RunOptions {
    RunOptions {
        method,
        t_end: 120.0,
        fixed_end: true,
        rtol: 1e-11,
        atol: 1e-13,
        omega_ref: 1.0,
        dt: 2e-4,
        rho_inf: 1.0,
        newton: NewtonSystem::Condensed,
        fs: 2000.0,
        window: 40.0,
        stationary_windows: 2,
        stationary_tol: 0.01,
        monitor: vec![],
    }
}

#[test]
fn van_der_pol_period_and_amplitude() {
    let sys = van_der_pol(1.0, &[1.0]);
    for (method, tol_t, tol_x) in [(Method::RungeKutta, 1e-7, 1e-6), (Method::Implicit, 2e-6, 2e-6)] {
        let run = integrate(&sys, &[0.0], &[0.5], &[0.0], &vdp_opts(method), &mut |_| {}).unwrap();
        // Run to the end (fixed_end), the last two 40 s windows are on the
        // limit cycle: the record is reported stationary.
        assert!(run.stationary, "{method:?}: envelope {:?}", run.envelope);
        let x = &run.u[0];
        let (zc, peaks) = crossings_and_peaks(x, run.fs);
        let n = zc.len();
        assert!(n > 8);
        let period = (zc[n - 1] - zc[n - 6]) / 5.0;
        let peak = peaks[peaks.len() - 2];
        assert!(
            (period - VAN_DER_POL_EPS1_PERIOD).abs() < tol_t * VAN_DER_POL_EPS1_PERIOD,
            "{method:?}: T = {period}"
        );
        assert!(
            (peak - VAN_DER_POL_EPS1_MAX_X).abs() < tol_x * VAN_DER_POL_EPS1_MAX_X,
            "{method:?}: max x = {peak}"
        );
    }
}

#[test]
fn integrators_agree_on_the_contact_model() {
    let model = examples::two_mode();
    let mu = 0.6;
    let st = solve_static(&model, mu, &StaticOptions::default()).unwrap();
    let fo = FirstOrder::new(
        &model.mass.to_dense(),
        &model.damping_matrix(),
        &model.stiffness.to_dense(),
    )
    .unwrap();
    let sp = fo.spectrum(&st.tangent, false).unwrap();
    let unstable: Vec<_> = sp.modes.iter().filter(|m| m.s.re > 0.0).collect();
    assert_eq!(unstable.len(), 2);
    let n = model.dofs();
    let amp = 1e-4;
    let mut u0 = st.u.clone();
    let mut v0 = vec![0.0; n];
    for m in &unstable {
        for i in 0..n {
            u0[i] += amp * m.shape[i].re;
            v0[i] += amp * (m.s * m.shape[i]).re;
        }
    }
    let sys = SecondOrderSystem::from_model(&model, mu).unwrap();
    let mut opt = RunOptions {
        method: Method::RungeKutta,
        t_end: 0.25,
        fixed_end: true,
        rtol: 1e-10,
        atol: 1e-14,
        omega_ref: 600.0,
        dt: 2e-6,
        rho_inf: 1.0,
        newton: NewtonSystem::Condensed,
        fs: 5000.0,
        window: 0.05,
        stationary_windows: 2,
        stationary_tol: 0.01,
        monitor: vec![],
    };
    let rk = integrate(&sys, &st.u, &u0, &v0, &opt, &mut |_| {}).unwrap();
    opt.method = Method::Implicit;
    let ga = integrate(&sys, &st.u, &u0, &v0, &opt, &mut |_| {}).unwrap();
    // Still growing at the fixed end: not stationary.
    assert!(!rk.stationary && !ga.stationary, "{:?}", rk.envelope);
    // Vibration grew by orders of magnitude and into the nonlinear range.
    let dev = |u: &[f64]| {
        u.iter()
            .zip(&st.u)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    };
    let scale = dev(&rk.last.u);
    assert!(scale > 10.0 * amp, "no growth: {scale:e}");
    let diff = rk
        .last
        .u
        .iter()
        .zip(&ga.last.u)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(diff < 1e-3 * scale, "RK vs implicit: {diff:e} of {scale:e}");
}

/// The largest difference between two states relative to the largest entry.
fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / scale
}

/// The condensed Newton (the linear part factorized once, Newton on the
/// contact dofs) ends where the full Newton ends: on the two-mode contact
/// model through its growth into contact loss, and on van der Pol (a
/// velocity-dependent force). Both paths round the end displacement at
/// ε|x|, and the scheme turns that into an acceleration error ε|x|/(βh²):
/// van der Pol runs at h = 1e-2, where this stays far below the bound (at
/// h = 1e-3 it alone reaches 4e-10 in 1000 steps on either path).
#[test]
fn condensed_newton_ends_where_the_full_newton_ends() {
    let model = examples::two_mode();
    let mu = 0.6;
    let st = solve_static(&model, mu, &StaticOptions::default()).unwrap();
    let sys = SecondOrderSystem::from_model(&model, mu).unwrap();
    let n = model.dofs();
    let u0: Vec<f64> = (0..n).map(|i| st.u[i] + 2e-4 * (1.0 + i as f64).sin()).collect();
    let gap = model.contacts[0].gap;
    let first_open = |u: &[f64]| u.len() == n && u[0] - u[4] < gap;
    let run = |sys: &SecondOrderSystem, u0: &[f64], v0: &[f64], h: f64, steps: usize, system| {
        let opt = GeneralizedAlphaOptions {
            tol: 1e-13,
            system,
            ..GeneralizedAlphaOptions::new(h)
        };
        let mut ga = GeneralizedAlpha::new(sys, 0.0, u0, v0, opt);
        let mut open_steps = 0;
        for _ in 0..steps {
            ga.step(sys).unwrap();
            open_steps += usize::from(first_open(&ga.u));
        }
        (ga, open_steps)
    };
    let (full, open) = run(&sys, &u0, &vec![0.0; n], 2e-5, 5000, NewtonSystem::Full);
    let (cond, _) = run(&sys, &u0, &vec![0.0; n], 2e-5, 5000, NewtonSystem::Condensed);
    assert!(open > 0, "the run must open the first contact");
    assert_eq!(cond.steps, full.steps);
    let (du, dv) = (
        relative_difference(&full.u, &cond.u),
        relative_difference(&full.v, &cond.v),
    );
    assert!(du < 1e-9 && dv < 1e-9, "displacement {du:e}, velocity {dv:e}");
    assert_eq!(cond.factorizations, 1, "the condensed path factorizes once");
    eprintln!("two-mode: displacement {du:e}, velocity {dv:e}");

    let vdp = van_der_pol(1.0, &[1.0]);
    let (full, _) = run(&vdp, &[0.5], &[0.0], 1e-2, 2_000, NewtonSystem::Full);
    let (cond, _) = run(&vdp, &[0.5], &[0.0], 1e-2, 2_000, NewtonSystem::Condensed);
    let (du, dv) = (
        relative_difference(&full.u, &cond.u),
        relative_difference(&full.v, &cond.v),
    );
    eprintln!("van der Pol: displacement {du:e}, velocity {dv:e}");
    assert!(
        du < 1e-9 && dv < 1e-9,
        "van der Pol: displacement {du:e}, velocity {dv:e}"
    );
}
