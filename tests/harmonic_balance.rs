//! GCHBM: Jacobians against finite differences, and the reference oscillators.

use squeal::harmonic_balance::constraint::{constraint, describing_constraint, Linearization};
use squeal::harmonic_balance::initialization::unstable_start_modes as unstable_modes;
use squeal::harmonic_balance::test_problems::solve_oscillator;
use squeal::harmonic_balance::{
    initial_guess, solve, GapProblem, GchbmOptions, HarmonicBalance, HbProblem, StartMode,
};
use squeal::model::examples;
use squeal::statics::{solve_static, StaticOptions};
use squeal::system::SecondOrderSystem;
use squeal::test_problems::{
    circle_oscillator, van_der_pol, TWO_VDP_OMEGA, VAN_DER_POL_EPS1_MAX_X, VAN_DER_POL_EPS1_PERIOD,
};

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    }
}

/// Max relative difference between the analytic Jacobian of R and central
/// differences, over all columns.
fn jacobian_error(prob: &mut dyn HarmonicBalance, z: &[f64], omega: &[f64]) -> f64 {
    let ev = prob.evaluate(z, omega, true);
    let (jz, jw) = (ev.drdz.unwrap(), ev.drdw.unwrap());
    let nz = z.len();
    let scale = (0..nz)
        .flat_map(|r| (0..nz).map(move |c| (r, c)))
        .map(|(r, c)| jz[(r, c)].abs())
        .fold(0.0, f64::max);
    let mut worst: f64 = 0.0;
    for c in 0..nz + omega.len() {
        let (mut zp, mut zm, mut wp, mut wm) = (z.to_vec(), z.to_vec(), omega.to_vec(), omega.to_vec());
        let h = if c < nz {
            1e-7 * (1.0 + z[c].abs())
        } else {
            1e-7 * omega[c - nz]
        };
        if c < nz {
            zp[c] += h;
            zm[c] -= h;
        } else {
            wp[c - nz] += h;
            wm[c - nz] -= h;
        }
        let (rp, rm) = (prob.evaluate(&zp, &wp, false).r, prob.evaluate(&zm, &wm, false).r);
        for r in 0..nz {
            let fd = (rp[r] - rm[r]) / (2.0 * h);
            let an = if c < nz { jz[(r, c)] } else { jw[(r, c - nz)] };
            let colscale = if c < nz {
                scale
            } else {
                scale * z.iter().fold(0.0f64, |m, v| m.max(v.abs())) / omega[c - nz]
            };
            worst = worst.max((fd - an).abs() / colscale.max(1e-300));
        }
    }
    worst
}

/// The eq. (38) start at amplitude `eta`, every unknown moved by up to
/// `noise`·max|z| (seeded), away from the symmetric start.
fn perturbed_start(
    sys: &SecondOrderSystem,
    u0: &[f64],
    prob: &dyn HarmonicBalance,
    eta: f64,
    seed: u64,
    noise: f64,
) -> (Vec<f64>, Vec<f64>) {
    let (mut z, omega, _) = contact_problem_start(sys, u0, prob, eta);
    let mut rng = Rng(seed);
    let zmax = z.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for v in z.iter_mut() {
        *v += noise * zmax * rng.next();
    }
    (z, omega)
}

fn contact_problem_start(
    sys: &SecondOrderSystem,
    u0: &[f64],
    prob: &dyn HarmonicBalance,
    eta: f64,
) -> (Vec<f64>, Vec<f64>, Vec<StartMode>) {
    let modes = unstable_modes(sys, u0).unwrap();
    let p = prob.p();
    let st = initial_guess(prob, u0, &modes[..p], &vec![eta; p]);
    (st.z, st.omega, modes)
}

#[test]
fn residual_jacobian_matches_finite_differences_on_the_contact_model() {
    let model = examples::two_mode();
    let mu = 0.6;
    let st = solve_static(&model, mu, &StaticOptions::default()).unwrap();
    let sys = SecondOrderSystem::from_model(&model, mu).unwrap();
    let mut prob = HbProblem::new(&sys, 2, 3, 16);
    // A large amplitude so that contacts open over part of the torus.
    let (z, omega) = perturbed_start(&sys, &st.u, &prob, 1e-3, 7, 1e-4);
    let err = jacobian_error(&mut prob, &z, &omega);
    assert!(err < 1e-5, "relative Jacobian error {err:e}");
}

#[test]
fn residual_jacobian_matches_finite_differences_for_velocity_laws() {
    let sys = van_der_pol(0.7, &[1.0, 1.3]);
    let mut prob = HbProblem::new(&sys, 2, 3, 16);
    let mut rng = Rng(11);
    let z: Vec<f64> = (0..prob.len()).map(|_| rng.next()).collect();
    let err = jacobian_error(&mut prob, &z, &[1.05, 1.31]);
    assert!(err < 1e-6, "relative Jacobian error {err:e}");
}

#[test]
fn constraint_gradient_matches_finite_differences() {
    let model = examples::two_mode();
    let mu = 0.6;
    let st = solve_static(&model, mu, &StaticOptions::default()).unwrap();
    let sys = SecondOrderSystem::from_model(&model, mu).unwrap();
    let mut prob = HbProblem::new(&sys, 2, 3, 16);
    check_constraint_gradient(&mut prob, &sys, &st.u, 1e-5);
}

#[test]
fn gap_condensed_constraint_gradient_matches_finite_differences() {
    let model = examples::two_mode();
    let mu = 0.6;
    let st = solve_static(&model, mu, &StaticOptions::default()).unwrap();
    let sys = SecondOrderSystem::from_model(&model, mu).unwrap();
    let mut prob = GapProblem::new(&sys, 2, 3, 16, &st.u).unwrap();
    check_constraint_gradient(&mut prob, &sys, &st.u, 1e-3);
}

/// The describing-function constraint's analytic gradient against central
/// differences at a perturbed eq. (38) start.
fn check_constraint_gradient(
    prob: &mut dyn HarmonicBalance,
    sys: &SecondOrderSystem,
    u0: &[f64],
    noise: f64,
) {
    let (mut z, omega, modes) = contact_problem_start(sys, u0, &*prob, 3e-4);
    let mut rng = Rng(3);
    let zmax = z.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for v in z.iter_mut() {
        *v += noise * zmax * rng.next();
    }
    for (j, mode) in modes.iter().enumerate().take(2) {
        let ev = prob.evaluate(&z, &omega, true);
        let c = describing_constraint(&*prob, &ev, &z, &omega, j, &mode.shape).unwrap();
        let gmax = c.grad_z.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut worst: f64 = 0.0;
        for k in 0..z.len() + 2 {
            let (mut zp, mut zm, mut wp, mut wm) = (z.clone(), z.clone(), omega.clone(), omega.clone());
            let h = if k < z.len() {
                1e-7 * zmax
            } else {
                1e-7 * omega[k - z.len()]
            };
            if k < z.len() {
                zp[k] += h;
                zm[k] -= h;
            } else {
                wp[k - z.len()] += h;
                wm[k - z.len()] -= h;
            }
            let ep = prob.evaluate(&zp, &wp, false);
            let em = prob.evaluate(&zm, &wm, false);
            let fp = describing_constraint(&*prob, &ep, &zp, &wp, j, &modes[j].shape)
                .unwrap()
                .phi
                .re;
            let fm = describing_constraint(&*prob, &em, &zm, &wm, j, &modes[j].shape)
                .unwrap()
                .phi
                .re;
            let fd = (fp - fm) / (2.0 * h);
            let an = if k < z.len() {
                c.grad_z[k]
            } else {
                c.grad_w[k - z.len()]
            };
            let sc = if k < z.len() {
                gmax
            } else {
                gmax * zmax / omega[k - z.len()]
            };
            worst = worst.max((fd - an).abs() / sc);
        }
        assert!(worst < 1e-4, "mode {j}: relative gradient error {worst:e}");
    }
}

/// First-harmonic amplitude of dof d for fundamental j.
fn amplitude(sol: &squeal::harmonic_balance::Solution, n: usize, row: usize, d: usize) -> f64 {
    sol.z[(2 * row - 1) * n + d].hypot(sol.z[(2 * row) * n + d])
}

#[test]
fn van_der_pol_one_harmonic_is_amplitude_two_frequency_one() {
    for eps in [0.1, 1.0, 1.9] {
        let sys = van_der_pol(eps, &[1.0]);
        let sol = solve_oscillator(&sys, 1, 1, 8);
        assert!(sol.converged, "ε = {eps}: {}", sol.diagnosis);
        assert!((sol.omega[0] - 1.0).abs() < 1e-9, "ω = {}", sol.omega[0]);
        assert!(
            (amplitude(&sol, 1, 1, 0) - 2.0).abs() < 1e-8,
            "A = {}",
            amplitude(&sol, 1, 1, 0)
        );
    }
}

#[test]
fn van_der_pol_eps1_period_and_amplitude_with_many_harmonics() {
    let sys = van_der_pol(1.0, &[1.0]);
    let sol = solve_oscillator(&sys, 1, 25, 128);
    assert!(sol.converged, "{}", sol.diagnosis);
    let period = 2.0 * std::f64::consts::PI / sol.omega[0];
    assert!(
        (period - VAN_DER_POL_EPS1_PERIOD).abs() < 1e-7 * VAN_DER_POL_EPS1_PERIOD,
        "T = {period}"
    );
    // max x over a fine grid of one period.
    let k = squeal::harmonics::harmonic_set(1, 25);
    let (c, s): (Vec<f64>, Vec<f64>) = (0..k.len())
        .map(|r| {
            if r == 0 {
                (sol.z[0], 0.0)
            } else {
                (sol.z[2 * r - 1], sol.z[2 * r])
            }
        })
        .unzip();
    let t: Vec<f64> = (0..20000).map(|i| period * i as f64 / 20000.0).collect();
    let x = squeal::harmonics::synthesize(&k, &c, &s, &sol.omega, &t);
    let xmax = x.iter().fold(f64::NEG_INFINITY, |m, &v| m.max(v));
    assert!(
        (xmax - VAN_DER_POL_EPS1_MAX_X).abs() < 1e-6 * VAN_DER_POL_EPS1_MAX_X,
        "max x = {xmax}"
    );
}

#[test]
fn circle_oscillator_is_exactly_cosine_for_any_nh() {
    let omega = 1.7;
    let sys = circle_oscillator(0.4, omega);
    for nh in [1, 3, 6] {
        let sol = solve_oscillator(&sys, 1, nh, 32);
        assert!(sol.converged, "Nh = {nh}: {}", sol.diagnosis);
        assert!(
            (sol.omega[0] - omega).abs() < 1e-10 * omega,
            "Nh = {nh}: ω = {}",
            sol.omega[0]
        );
        assert!((amplitude(&sol, 1, 1, 0) - 1.0).abs() < 1e-10);
        let others: f64 = sol
            .z
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != 1 && *i != 2)
            .map(|(_, v)| v.abs())
            .fold(0.0, f64::max);
        assert!(others < 1e-10, "Nh = {nh}: higher harmonics {others:e}");
    }
}

#[test]
fn two_van_der_pol_oscillators_form_a_torus() {
    let sys = van_der_pol(0.1, &[1.0, 2f64.sqrt()]);
    let sol = solve_oscillator(&sys, 2, 5, 32);
    assert!(sol.converged, "{}", sol.diagnosis);
    for (j, want) in TWO_VDP_OMEGA.iter().enumerate() {
        assert!(
            (sol.omega[j] - want).abs() < 1e-8,
            "Ω_{j} = {} vs {want}",
            sol.omega[j]
        );
    }
}

#[test]
fn condensed_jacobian_matches_finite_differences() {
    let model = examples::two_mode();
    let mu = 0.6;
    let st = solve_static(&model, mu, &StaticOptions::default()).unwrap();
    let sys = SecondOrderSystem::from_model(&model, mu).unwrap();
    let part = squeal::harmonic_balance::Partition::new(7, &model.nonlinear_dof_list());
    assert_eq!(part.linear, vec![6]);
    let mut prob = HbProblem::condensed(&sys, 2, 3, 16, part);
    let (z, omega) = perturbed_start(&sys, &st.u, &prob, 1e-3, 5, 1e-4);
    let err = jacobian_error(&mut prob, &z, &omega);
    assert!(err < 1e-5, "relative Jacobian error {err:e}");
}

#[test]
fn condensed_and_full_solutions_agree() {
    let model = examples::two_mode();
    let mu = 0.17;
    let st = solve_static(&model, mu, &StaticOptions::default()).unwrap();
    let sys = SecondOrderSystem::from_model(&model, mu).unwrap();
    let modes = unstable_modes(&sys, &st.u).unwrap();
    // The 60 Hz pad mode, started on its large limit cycle.
    let m60: Vec<StartMode> = modes
        .iter()
        .filter(|m| (m.s.im / std::f64::consts::TAU - 60.0).abs() < 2.0)
        .cloned()
        .collect();
    assert_eq!(m60.len(), 1);
    let mut full = HbProblem::new(&sys, 1, 6, 32);
    let start_full = initial_guess(&full, &st.u, &m60, &[3e-3]);
    let tight = GchbmOptions {
        eps1: 1e-12,
        eps2: 1e-12,
        ..Default::default()
    };
    let sf = solve(&mut full, &start_full, &tight);
    assert!(sf.converged, "{}", sf.diagnosis);
    let part = squeal::harmonic_balance::Partition::new(7, &model.nonlinear_dof_list());
    let mut cond = HbProblem::condensed(&sys, 1, 6, 32, part);
    let start_cond = initial_guess(&cond, &st.u, &m60, &[3e-3]);
    let sc = solve(&mut cond, &start_cond, &tight);
    assert!(sc.converged, "{}", sc.diagnosis);
    assert!(
        (sf.omega[0] - sc.omega[0]).abs() < 1e-9 * sf.omega[0],
        "{} vs {}",
        sf.omega[0],
        sc.omega[0]
    );
    let rec = cond.recover(&sc.z, &sc.omega);
    let zn = sf.z.iter().map(|v| v * v).sum::<f64>().sqrt();
    let d =
        sf.z.iter()
            .zip(&rec)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
    assert!(d < 1e-8 * zn, "condensed vs full: {d:e} of {zn:e}");
    // The hub (linear dof 6) moves: the recovery is not trivial.
    let hub = (1..13).map(|c| rec[c * 7 + 6].abs()).fold(0.0, f64::max);
    assert!(hub > 1e-9, "hub amplitude {hub:e}");
    // Condensed onto the contact gaps: same frequency, same coefficients of every dof.
    let mut gaps = GapProblem::new(&sys, 1, 6, 32, &st.u).unwrap();
    assert!(gaps.len() < cond.len());
    let start_gaps = initial_guess(&gaps, &st.u, &m60, &[3e-3]);
    // The least-squares solve alone does not find this cycle from eq. (38) in
    // gap coordinates; the amplitude control, started at the given amplitude,
    // does.
    let opts = squeal::harmonic_balance::AmplitudeOptions {
        initial_fraction: 1.0,
        ..Default::default()
    };
    let ac = squeal::harmonic_balance::amplitude_controlled(&mut gaps, &start_gaps, &opts);
    assert!(ac.converged, "{}", ac.diagnosis);
    let sg = solve(&mut gaps, &ac.start, &tight);
    assert!(sg.converged, "{}", sg.diagnosis);
    // Each solution satisfies the other formulation's residual to 1e-12
    // (checked): they differ only because the phase is pinned on a different
    // unknown (a gap instead of a dof), and with the contact opening between
    // samples the sampled AFT is not exactly invariant to a shift of the
    // orbit against the sample grid. The three levels agree to 1e-9 where the
    // phase unknown is the same (test `amplitude_control_reaches_...`).
    let zr = gaps.restrict(&sf.z);
    let e = HarmonicBalance::evaluate(&mut gaps, &zr, &sf.omega, false);
    let cross = e.r.iter().map(|x| x * x).sum::<f64>().sqrt() / e.scale;
    assert!(cross < 1e-11, "gap residual at the full solution {cross:e}");
    assert!(
        (sf.omega[0] - sg.omega[0]).abs() < 1e-6 * sf.omega[0],
        "{} vs {}",
        sf.omega[0],
        sg.omega[0]
    );
    let rec = gaps.recover(&sg.z, &sg.omega);
    let d =
        sf.z.iter()
            .zip(&rec)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
    assert!(d < 1e-5 * zn, "gap-condensed vs full: {d:e} of {zn:e}");
}

#[test]
fn sample_based_constraint_gradients_match_finite_differences() {
    let model = examples::two_mode();
    let mu = 0.6;
    let st = solve_static(&model, mu, &StaticOptions::default()).unwrap();
    let sys = SecondOrderSystem::from_model(&model, mu).unwrap();
    let mut prob = HbProblem::new(&sys, 1, 3, 16);
    let (mut z, omega, modes) = contact_problem_start(&sys, &st.u, &prob, 5e-4);
    let mut rng = Rng(9);
    let zmax = z.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for v in z.iter_mut() {
        *v += 1e-4 * zmax * rng.next();
    }
    for lin in [Linearization::Iwan, Linearization::Tangent] {
        let ev = prob.evaluate(&z, &omega, true);
        let c = constraint(&prob, &ev, &z, &omega, 0, &modes[0].shape, lin).unwrap();
        let gmax = c.grad_z.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(gmax > 0.0);
        let mut worst: f64 = 0.0;
        for k in 0..z.len() {
            let (mut zp, mut zm) = (z.clone(), z.clone());
            let h = 1e-7 * zmax;
            zp[k] += h;
            zm[k] -= h;
            let ep = prob.evaluate(&zp, &omega, false);
            let em = prob.evaluate(&zm, &omega, false);
            let fp = constraint(&prob, &ep, &zp, &omega, 0, &modes[0].shape, lin)
                .unwrap()
                .phi
                .re;
            let fm = constraint(&prob, &em, &zm, &omega, 0, &modes[0].shape, lin)
                .unwrap()
                .phi
                .re;
            worst = worst.max(((fp - fm) / (2.0 * h) - c.grad_z[k]).abs() / gmax);
        }
        assert!(worst < 1e-4, "{lin:?}: relative gradient error {worst:e}");
    }
}

#[test]
fn gap_condensed_jacobian_matches_finite_differences() {
    let model = examples::two_mode();
    let mu = 0.6;
    let st = solve_static(&model, mu, &StaticOptions::default()).unwrap();
    let sys = SecondOrderSystem::from_model(&model, mu).unwrap();
    let mut prob = GapProblem::new(&sys, 2, 3, 16, &st.u).unwrap();
    let (z, omega) = perturbed_start(&sys, &st.u, &prob, 1e-3, 9, 1e-2);
    let err = jacobian_error(&mut prob, &z, &omega);
    assert!(err < 1e-5, "relative Jacobian error {err:e}");
}

#[test]
fn gap_jacobian_on_hoffmann_with_opening_contact() {
    let mut hp = examples::HoffmannParams::default();
    hp.set("knl", 5e9).unwrap();
    let model = hp.model();
    let mu = 0.21;
    let st = solve_static(&model, mu, &StaticOptions::default()).unwrap();
    let sys = SecondOrderSystem::from_model(&model, mu).unwrap();
    let mut prob = GapProblem::new(&sys, 1, 10, 64, &st.u).unwrap();
    let (z, omega) = perturbed_start(&sys, &st.u, &prob, 3e-3, 4, 1e-2);
    let err = jacobian_error(&mut prob, &z, &omega);
    assert!(err < 1e-5, "relative Jacobian error {err:e}");
}

/// Max relative error of ∂R/∂σ against central differences at σ = `sigma`.
fn growth_jacobian_error(prob: &mut dyn HarmonicBalance, z: &[f64], omega: &[f64], sigma: &[f64]) -> f64 {
    let ev = prob.evaluate_growing(z, omega, sigma, true);
    let js = ev.drds.unwrap();
    let scale = (0..z.len())
        .flat_map(|r| (0..sigma.len()).map(move |c| (r, c)))
        .map(|(r, c)| js[(r, c)].abs())
        .fold(0.0, f64::max);
    let mut worst: f64 = 0.0;
    for c in 0..sigma.len() {
        let h = 1e-6 * omega[c];
        let (mut sp, mut sm) = (sigma.to_vec(), sigma.to_vec());
        sp[c] += h;
        sm[c] -= h;
        let rp = prob.evaluate_growing(z, omega, &sp, false).r;
        let rm = prob.evaluate_growing(z, omega, &sm, false).r;
        for r in 0..z.len() {
            worst = worst.max(((rp[r] - rm[r]) / (2.0 * h) - js[(r, c)]).abs() / scale);
        }
    }
    worst
}

#[test]
fn growth_rate_jacobian_matches_finite_differences_for_every_condensation() {
    let model = examples::two_mode();
    let mu = 0.6;
    let st = solve_static(&model, mu, &StaticOptions::default()).unwrap();
    let sys = SecondOrderSystem::from_model(&model, mu).unwrap();
    let part = squeal::harmonic_balance::Partition::new(7, &model.nonlinear_dof_list());
    let mut probs: Vec<Box<dyn HarmonicBalance>> = vec![
        Box::new(HbProblem::new(&sys, 2, 3, 16)),
        Box::new(HbProblem::condensed(&sys, 2, 3, 16, part)),
        Box::new(GapProblem::new(&sys, 2, 3, 16, &st.u).unwrap()),
    ];
    for prob in probs.iter_mut() {
        let (z, omega, _) = contact_problem_start(&sys, &st.u, &**prob, 1e-3);
        let sigma = [3.0, -5.0];
        let err = growth_jacobian_error(&mut **prob, &z, &omega, &sigma);
        assert!(err < 1e-6, "∂R/∂σ relative error {err:e}");
        // ∂R/∂z and ∂R/∂ω still match at σ = 0 after the generalization to λ.
        let err = jacobian_error(&mut **prob, &z, &omega);
        assert!(err < 1e-5, "relative Jacobian error {err:e}");
    }
}

/// The amplitude-controlled Newton reaches the same limit cycle from the
/// eq. (38) start on every condensation level, and the GCHBM solve confirms it
/// (J₁, J₂ below tolerance) without further iterations to speak of.
#[test]
fn amplitude_control_reaches_the_same_cycle_on_every_condensation_level() {
    use squeal::harmonic_balance::{amplitude_controlled, AmplitudeOptions};
    let mut hp = examples::HoffmannParams::default();
    hp.set("knl", 5e9).unwrap();
    let model = hp.model();
    let mu = 0.21;
    let st = solve_static(&model, mu, &StaticOptions::default()).unwrap();
    let sys = SecondOrderSystem::from_model(&model, mu).unwrap();
    let modes = unstable_modes(&sys, &st.u).unwrap();
    let n = model.dofs();
    let part = squeal::harmonic_balance::Partition::new(n, &model.nonlinear_dof_list());
    let mut probs: Vec<Box<dyn HarmonicBalance>> = vec![
        Box::new(HbProblem::new(&sys, 1, 10, 64)),
        Box::new(HbProblem::condensed(&sys, 1, 10, 64, part)),
        Box::new(GapProblem::new(&sys, 1, 10, 64, &st.u).unwrap()),
    ];
    let mut results = Vec::new();
    for prob in probs.iter_mut() {
        let start = initial_guess(&**prob, &st.u, &modes[..1], &[3e-3]);
        let ac = amplitude_controlled(&mut **prob, &start, &AmplitudeOptions::default());
        assert!(ac.converged, "{}", ac.diagnosis);
        // σ starts at the CEA real part and ends at 0.
        let first = &ac.history[0];
        assert!(first.sigma[0] > 0.0);
        let last = ac.history.last().unwrap();
        let w_last = last.frequencies_hz[0] * std::f64::consts::TAU;
        assert!(
            last.sigma[0].abs() / w_last < AmplitudeOptions::default().sigma_tol,
            "σ = {} at ω = {w_last}",
            last.sigma[0]
        );
        let sol = solve(&mut **prob, &ac.start, &GchbmOptions::default());
        assert!(sol.converged, "{}", sol.diagnosis);
        assert!(
            sol.iterations <= 3,
            "{} GCHBM iterations after the amplitude control",
            sol.iterations
        );
        results.push((sol.omega[0], prob.recover(&sol.z, &sol.omega)));
    }
    let (w0, z0) = &results[0];
    let zn = z0.iter().map(|v| v * v).sum::<f64>().sqrt();
    for (w, z) in &results[1..] {
        assert!((w - w0).abs() < 1e-9 * w0, "{w} vs {w0}");
        let d = z.iter().zip(z0).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
        assert!(d < 1e-8 * zn, "condensation levels differ by {d:e} of {zn:e}");
    }
    // The cycle the time integration reaches (docs/method.md): 56.05095 Hz.
    let f = w0 / std::f64::consts::TAU;
    assert!((f - 56.05095).abs() < 1e-4 * 56.05, "f = {f}");
}

/// A warm start from every dof's coefficients (the μ continuation's
/// predictor) undoes any phase shift of the solution: from the cycle shifted
/// by an arbitrary phase, the start is again an exact harmonic-balance
/// solution with its phase condition met, on every condensation level.
#[test]
fn warm_start_from_phase_shifted_coefficients_is_a_solution() {
    use squeal::harmonic_balance::steady_state::{
        full_coefficients, solve_steady_state, start_from_coefficients, ModeChoice, Settings,
    };
    let mut hp = examples::HoffmannParams::default();
    hp.set("knl", 5e9).unwrap();
    let model = hp.model();
    let mu = 0.21;
    let s = Settings {
        nh: 8,
        modes: ModeChoice::Count(1),
        n_tau: Some(256),
        resolution_check: false,
        ..Default::default()
    };
    let ss = solve_steady_state(&model, mu, &s, &mut |_| {}).unwrap();
    assert!(ss.is_valid());
    // Shift τ by θ: row k's (a, b) → (a cos kθ + b sin kθ, b cos kθ − a sin kθ).
    let theta = 1.234;
    let mut c = ss.coefficients.clone();
    for (r, k) in c.k.clone().iter().enumerate() {
        let (sn, cs) = (k[0] as f64 * theta).sin_cos();
        for d in 0..c.dofs() {
            let (a, b) = (c.cos[r][d], c.sin[r][d]);
            c.cos[r][d] = a * cs + b * sn;
            c.sin[r][d] = b * cs - a * sn;
        }
    }
    let st = solve_static(&model, mu, &StaticOptions::default()).unwrap();
    let sys = SecondOrderSystem::from_model(&model, mu).unwrap();
    let n = model.dofs();
    let part = squeal::harmonic_balance::Partition::new(n, &model.nonlinear_dof_list());
    let mut probs: Vec<Box<dyn HarmonicBalance>> = vec![
        Box::new(HbProblem::new(&sys, 1, 8, 256)),
        Box::new(HbProblem::condensed(&sys, 1, 8, 256, part)),
        Box::new(GapProblem::new(&sys, 1, 8, 256, &st.u).unwrap()),
    ];
    for prob in probs.iter_mut() {
        let start = start_from_coefficients(&**prob, &c, &ss.solution.omega, vec![]);
        let ev = prob.evaluate(&start.z, &start.omega, false);
        let j1 = ev.r.iter().map(|x| x * x).sum::<f64>().sqrt() / ev.scale;
        assert!(j1 < 1e-8, "relative residual {j1:e} of the warm start");
        let row = prob.fundamental_row(0);
        let blk = prob.block();
        assert_eq!(start.z[2 * row * blk + start.phase_dofs[0]], 0.0);
        assert!(start.z[(2 * row - 1) * blk + start.phase_dofs[0]] > 0.0);
        // And it recovers the unshifted solution's coefficients up to the phase.
        let back = full_coefficients(&mut **prob, &start.z, &start.omega);
        let a0: f64 = (0..n).map(|d| back.cos[1][d].hypot(back.sin[1][d])).sum();
        let a1: f64 = (0..n)
            .map(|d| ss.coefficients.cos[1][d].hypot(ss.coefficients.sin[1][d]))
            .sum();
        assert!((a0 - a1).abs() < 1e-9 * a1);
    }
}

/// Largest entry difference of two matrices relative to the largest entry.
fn mat_rel_diff(a: &faer::Mat<f64>, b: &faer::Mat<f64>) -> f64 {
    let (mut d, mut m) = (0.0f64, 0.0f64);
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            d = d.max((a[(i, j)] - b[(i, j)]).abs());
            m = m.max(a[(i, j)].abs());
        }
    }
    d / m.max(f64::MIN_POSITIVE)
}

fn vec_rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let d = a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    d / a
        .iter()
        .fold(0.0f64, |m, x| m.max(x.abs()))
        .max(f64::MIN_POSITIVE)
}

/// The receptance in modal form and by factorizations are two paths to the
/// same gap problem: residual, Jacobians (with growth rates) and the recovered
/// dofs agree to rounding, and so does a GCHBM solve (identical
/// results whichever path produced them).
#[test]
fn modal_and_factorized_receptances_give_the_same_problem() {
    use squeal::harmonic_balance::amplitude_control::{amplitude_controlled, AmplitudeOptions};
    use squeal::harmonic_balance::gchbm::{solve, GchbmOptions, Start};
    let model = examples::two_mode();
    let mu = 0.6;
    let st = solve_static(&model, mu, &StaticOptions::default()).unwrap();
    let sys = SecondOrderSystem::from_model(&model, mu).unwrap();
    let mut modal = GapProblem::new(&sys, 2, 3, 16, &st.u).unwrap();
    assert!(modal.modal(), "the two-mode model should take the modal path");
    let mut direct = GapProblem::new(&sys, 2, 3, 16, &st.u)
        .unwrap()
        .with_direct_receptance();
    assert!(!direct.modal());
    let (z, omega) = perturbed_start(&sys, &st.u, &modal, 1e-3, 9, 1e-2);
    let sigma = [3.0, -2.0];
    let a = modal.evaluate_growing(&z, &omega, &sigma, true);
    let b = direct.evaluate_growing(&z, &omega, &sigma, true);
    assert!(
        vec_rel_diff(&a.r, &b.r) < 1e-10,
        "residual {:e}",
        vec_rel_diff(&a.r, &b.r)
    );
    for (name, x, y) in [
        ("dR/dz", a.drdz.as_ref(), b.drdz.as_ref()),
        ("dR/dω", a.drdw.as_ref(), b.drdw.as_ref()),
        ("dR/dσ", a.drds.as_ref(), b.drds.as_ref()),
    ] {
        let e = mat_rel_diff(x.unwrap(), y.unwrap());
        assert!(e < 1e-9, "{name}: {e:e}");
    }
    let (fa, fb) = (modal.recover(&z, &omega), direct.recover(&z, &omega));
    assert!(
        vec_rel_diff(&fa, &fb) < 1e-10,
        "recovery {:e}",
        vec_rel_diff(&fa, &fb)
    );
    // The amplitude control and one GCHBM solve on each path from the same
    // eq. (38) start, on the Hoffmann pad with an opening contact.
    let mut hp = examples::HoffmannParams::default();
    hp.set("knl", 5e9).unwrap();
    let model = hp.model();
    let st = solve_static(&model, 0.21, &StaticOptions::default()).unwrap();
    let sys = SecondOrderSystem::from_model(&model, 0.21).unwrap();
    let mut modal = GapProblem::new(&sys, 1, 10, 64, &st.u).unwrap();
    assert!(modal.modal());
    let mut direct = GapProblem::new(&sys, 1, 10, 64, &st.u)
        .unwrap()
        .with_direct_receptance();
    let modes = unstable_modes(&sys, &st.u).unwrap();
    let start: Start =
        squeal::harmonic_balance::initialization::initial_guess(&modal, &st.u, &modes[..1], &[3e-3]);
    let opts = AmplitudeOptions::default();
    let (aa, ab) = (
        amplitude_controlled(&mut modal, &start, &opts),
        amplitude_controlled(&mut direct, &start, &opts),
    );
    assert!(
        aa.converged && ab.converged,
        "{} / {}",
        aa.diagnosis,
        ab.diagnosis
    );
    assert_eq!(aa.history.len(), ab.history.len());
    let (sa, sb) = (
        solve(&mut modal, &aa.start, &GchbmOptions::default()),
        solve(&mut direct, &ab.start, &GchbmOptions::default()),
    );
    assert!(
        sa.converged && sb.converged,
        "{} / {}",
        sa.diagnosis,
        sb.diagnosis
    );
    assert_eq!(sa.iterations, sb.iterations);
    for (wa, wb) in sa.omega.iter().zip(&sb.omega) {
        assert!((wa - wb).abs() < 1e-9 * wa, "{wa} vs {wb}");
    }
    assert!(
        vec_rel_diff(&sa.z, &sb.z) < 1e-7,
        "z {:e}",
        vec_rel_diff(&sa.z, &sb.z)
    );
}
