//! Floquet stability of periodic steady states: Hill's method against the
//! monodromy matrix of the variational equations, on the Hoffmann contact
//! model's cycle (stable: the time integration reaches it) and on a generated
//! pad with two cycles, of which the time integration reaches only one; and
//! Hill's method on a torus, whose exponents on uncoupled oscillators are
//! those of its cycles; and the monodromy along the harmonic-balance cycle by
//! exponential collocation (`exponential_monodromy`) against Liouville, Hill,
//! the Dopri5 monodromy and its own convergence in the step count, with the
//! growing perturbation it hands to the torus start.

use squeal::harmonic_balance::floquet::{
    exponential_monodromy, hill, monodromy, ExponentialOptions, Floquet, FloquetMode,
};
use squeal::harmonic_balance::steady_state::full_coefficients;
use squeal::harmonic_balance::steady_state::{solve_steady_state, ModeChoice, Settings};
use squeal::harmonic_balance::test_problems::solve_oscillator;
use squeal::harmonic_balance::HbProblem;
use squeal::model::examples::HoffmannParams;
use squeal::model::Model;
use squeal::system::SecondOrderSystem;
use squeal::test_problems::van_der_pol;

fn state_at_zero(c: &squeal::harmonic_balance::Coefficients, omega: f64) -> (Vec<f64>, Vec<f64>) {
    let n = c.dofs();
    let mut u = vec![0.0; n];
    let mut v = vec![0.0; n];
    for (r, k) in c.k.iter().enumerate() {
        for d in 0..n {
            u[d] += c.cos[r][d];
            v[d] += omega * k[0] as f64 * c.sin[r][d];
        }
    }
    (u, v)
}

/// The Hoffmann pad with a contact stiffness of 5e9 N/m, whose contact opens
/// over part of its cycle at μ = 0.21.
fn stiff_hoffmann() -> HoffmannParams {
    let mut hp = HoffmannParams::default();
    hp.set("knl", 5e9).unwrap();
    hp
}

fn show(name: &str, f: &Floquet) {
    eprintln!(
        "{name}: max Re {:.4e}, stable {}, exponents {:?}",
        f.max_real, f.stable, f.exponents
    );
}

/// The exponents of `a` and `b` (all, the trivial one too: which member of
/// a near-zero pair is called trivial can differ) matched greedily; the
/// largest distance between matched pairs.
fn distance(a: &Floquet, b: &Floquet) -> f64 {
    let pick = |f: &Floquet| -> Vec<[f64; 2]> { f.exponents.clone() };
    let (x, mut y) = (pick(a), pick(b));
    let mut worst = 0.0f64;
    for e in x {
        let (j, d) = y
            .iter()
            .enumerate()
            .map(|(j, g)| (j, (e[0] - g[0]).hypot(e[1] - g[1])))
            .min_by(|p, q| p.1.total_cmp(&q.1))
            .unwrap();
        worst = worst.max(d);
        y.remove(j);
    }
    worst
}

/// Hill and monodromy exponents of a model's cycle at μ (Nh harmonics), with
/// the cycle's frequency.
fn both(model: &Model, mu: f64, nh: usize, eta: Option<Vec<f64>>) -> (Floquet, Floquet, f64) {
    let (sys, c, w) = cycle(model, mu, nh, eta);
    let fh = hill(&sys, &c, &[w], nh).unwrap();
    let (u0, v0) = state_at_zero(&c, w);
    let fm = monodromy(&sys, &u0, &v0, w, 1e-10).unwrap();
    show("hill", &fh);
    show("monodromy", &fm);
    (fh, fm, w)
}

/// van der Pol: by Liouville's formula the exponents sum to the mean of
/// ε(1 − x²) over the cycle, and one is 0, so the other is ε(1 − ⟨x²⟩)
/// exactly (⟨x²⟩ from the coefficients by Parseval). Hill, the Dopri5
/// monodromy and the monodromy along the cycle (generic inputs, with a
/// velocity tangent).
#[test]
fn van_der_pol_exponent_is_the_mean_of_the_negative_damping() {
    use squeal::harmonic_balance::initialization::unstable_start_modes as unstable_modes;
    use squeal::harmonic_balance::steady_state::full_coefficients;
    use squeal::harmonic_balance::{estimate_eta, initial_guess, solve, GchbmOptions, HbProblem};
    for eps in [0.1, 0.5, 1.0] {
        let sys = squeal::test_problems::van_der_pol(eps, &[1.0]);
        let u0 = vec![0.0; 1];
        let modes = unstable_modes(&sys, &u0).unwrap();
        let nh = 21;
        let mut prob = HbProblem::new(&sys, 1, nh, 128);
        let eta = estimate_eta(&mut prob, &u0, &modes[..1], 0, 1.0).unwrap();
        let start = initial_guess(&prob, &u0, &modes[..1], &[eta]);
        let sol = solve(&mut prob, &start, &GchbmOptions::default());
        assert!(sol.converged);
        let c = full_coefficients(&mut prob, &sol.z, &sol.omega);
        let mean_x2: f64 = c.cos[0][0].powi(2)
            + 0.5
                * (1..c.k.len())
                    .map(|r| c.cos[r][0].powi(2) + c.sin[r][0].powi(2))
                    .sum::<f64>();
        let exact = eps * (1.0 - mean_x2);
        let w = sol.omega[0];
        let fh = hill(&sys, &c, &[w], nh).unwrap();
        let (u, v) = state_at_zero(&c, w);
        let fm = monodromy(&sys, &u, &v, w, 1e-11).unwrap();
        // The monodromy integrates its own trajectory (rtol 1e-11) from the
        // harmonic-balance state, so it meets the cycle's value less closely.
        // Along the synthesized cycle the exponents sum to ε(1 − ⟨x²⟩) exactly
        // (Liouville): the collocation's sum is off by its integration error.
        let fe = exponential_monodromy(&sys, &c, w, nh, &options(64)).unwrap();
        let sum: f64 = fe.exponents.iter().map(|e| e[0]).sum();
        assert!(
            (sum - exact).abs() < 1e-8 * eps,
            "ε = {eps}: Σ Re s = {sum} vs {exact}"
        );
        assert!(fe.growing.is_empty());
        // The trivial exponent is 0 within the cycle's own truncation (1.4e-8
        // at ε = 1 for the collocation, which follows the cycle exactly).
        for (name, f, tol) in [
            ("hill", &fh, 1e-8),
            ("monodromy", &fm, 1e-6),
            ("collocation", &fe, 1e-7),
        ] {
            let t = f.exponents[f.trivial[0]];
            assert!(
                t[0].hypot(t[1]) < 1e-7,
                "ε = {eps}, {name}: trivial exponent {t:?}"
            );
            assert!(
                (f.max_real - exact).abs() < tol * eps,
                "ε = {eps}, {name}: {} vs ε(1 − ⟨x²⟩) = {exact}",
                f.max_real
            );
            assert!(f.stable);
        }
    }
}

/// The Hoffmann contact model's cycle (the one the time integration reaches):
/// stable by both methods, the exponents agreeing to 1e-3·ω (the contact
/// opens, so the tangent jumps and both methods converge slowly: the Hill
/// truncation and the harmonic-balance start of the monodromy), and their sum
/// equal to −tr(M⁻¹D) (Liouville; the contact law has no velocity term).
#[test]
fn hill_agrees_with_the_monodromy_matrix_on_the_hoffmann_cycle() {
    let hp = stiff_hoffmann();
    let (fh, fm, w) = both(&hp.model(), 0.21, 10, None);
    assert!(fh.stable && fm.stable);
    let d = distance(&fh, &fm);
    assert!(d < 1e-3 * w, "exponents differ by {d} (ω = {w})");
    let trace = -2.0 * hp.c / hp.m;
    for f in [&fh, &fm] {
        let sum: f64 = f.exponents.iter().map(|e| e[0]).sum();
        assert!((sum - trace).abs() < 1e-6 * w, "Σ Re s = {sum} vs {trace}");
    }
}

/// A generated pad with three cycles near 56.2 Hz and 55.3 Hz: the small one
/// (the contact stays closed: both methods agree to 1e-7·ω) and the large one
/// (the contact opens) are stable, the one between them is unstable, by both
/// methods.
#[test]
fn stability_tells_the_coexisting_cycles_of_a_generated_pad_apart() {
    let mut rng = squeal::test_problems::SplitMix(7);
    let hp = squeal::test_problems::random_hoffmann(&mut rng, 1.15);
    let model = hp.model();
    let (fh, fm, w) = both(&model, hp.mu, 10, None);
    assert!(fh.stable && fm.stable);
    assert!(distance(&fh, &fm) < 1e-7 * w);
    let (fh, fm, w) = both(&model, hp.mu, 10, Some(vec![6e-4]));
    assert!(!fh.stable && !fm.stable);
    assert!(distance(&fh, &fm) < 1e-3 * w);
    assert!((fh.max_real - fm.max_real).abs() < 1e-2 * fh.max_real);
    let (fh, fm, _) = both(&model, hp.mu, 10, Some(vec![4e-4]));
    assert!(fh.stable && fm.stable);
    // From the unstable cycle's amplitude, the solver passes it and returns
    // the large stable cycle, listing the one it passed.
    let s = Settings {
        nh: 10,
        modes: ModeChoice::Count(1),
        eta: Some(vec![6e-4]),
        ..Default::default()
    };
    let ss = solve_steady_state(&model, hp.mu, &s, &mut |_| {}).unwrap();
    assert!(ss.is_valid() && ss.stability.as_ref().unwrap().stable);
    assert_eq!(ss.passed.len(), 1);
    assert!(ss.passed[0].max_real > 1.0);
    let f = ss.frequencies_hz()[0];
    assert!((f - 55.296).abs() < 1e-3 * f, "f = {f}");
}

/// The modal Hill problem on a complete basis is the full one; on a partial
/// basis of the two-mode model (7 dofs) the squeal exponents persist.
#[test]
fn modal_hill_on_a_complete_basis_is_the_full_hill() {
    use squeal::harmonic_balance::floquet::hill_modal;
    let model = squeal::model::examples::two_mode();
    let mu = 0.155;
    let s = Settings {
        nh: 5,
        modes: ModeChoice::Count(1),
        ..Default::default()
    };
    let ss = solve_steady_state(&model, mu, &s, &mut |_| {}).unwrap();
    assert!(ss.is_valid());
    let sys = SecondOrderSystem::from_model(&model, mu).unwrap();
    let w = ss.solution.omega[0];
    let full = hill(&sys, &ss.coefficients, &[w], 5).unwrap();
    let modal = hill_modal(&sys, &ss.coefficients, &[w], 5, 7).unwrap();
    show("full", &full);
    show("modal 7", &modal);
    assert!(distance(&full, &modal) < 1e-6 * w);
    let part = hill_modal(&sys, &ss.coefficients, &[w], 5, 5).unwrap();
    show("modal 5", &part);
    assert_eq!(part.stable, full.stable);
    assert!((part.max_real - full.max_real).abs() < 0.05 * full.max_real.abs());
}

/// Coefficients (every dof) and fundamentals of an oscillator's steady state
/// with p fundamentals and Nh harmonics.
fn oscillator_state(
    sys: &SecondOrderSystem,
    p: usize,
    nh: usize,
) -> (squeal::harmonic_balance::Coefficients, Vec<f64>) {
    let sol = solve_oscillator(sys, p, nh, 32);
    assert!(sol.converged, "p = {p}: {}", sol.diagnosis);
    let mut prob = HbProblem::new(sys, p, nh, 32);
    (full_coefficients(&mut prob, &sol.z, &sol.omega), sol.omega)
}

/// Two uncoupled van der Pol oscillators (the p = 2 torus of the reference checks): the torus
/// is the product of the two cycles, so Hill's exponents of the torus are the
/// union of the cycles' own — each cycle's 0 (now one trivial exponent per
/// phase τⱼ) and its ≈ −ε — and the torus is stable.
#[test]
fn torus_exponents_are_the_union_of_its_uncoupled_cycles() {
    let (eps, nh) = (0.1, 5);
    let w = [1.0, 2f64.sqrt()];
    let sys = van_der_pol(eps, &w);
    let (c, omega) = oscillator_state(&sys, 2, nh);
    let torus = hill(&sys, &c, &omega, nh).unwrap();
    show("torus", &torus);
    assert_eq!(torus.exponents.len(), 4);
    assert_eq!(torus.trivial.len(), 2);
    let mut cycles = Vec::new();
    for (j, &wj) in w.iter().enumerate() {
        let one = van_der_pol(eps, &[wj]);
        let (c1, o1) = oscillator_state(&one, 1, nh);
        assert!(
            (o1[0] - omega[j]).abs() < 1e-8,
            "ω_{j}: {} vs {}",
            o1[0],
            omega[j]
        );
        let f = hill(&one, &c1, &o1, nh).unwrap();
        show(&format!("cycle {j}"), &f);
        assert!(
            f.max_real < -0.5 * eps && f.max_real > -1.5 * eps,
            "cycle {j}: {}",
            f.max_real
        );
        cycles.extend(f.exponents);
    }
    let union = Floquet {
        exponents: cycles,
        ..torus.clone()
    };
    let d = distance(&torus, &union);
    assert!(d < 1e-8, "torus vs its cycles: distance {d:e}");
    for &t in &torus.trivial {
        let e = torus.exponents[t];
        assert!(e[0].hypot(e[1]) < 1e-8, "trivial exponent {e:?}");
    }
    assert!(torus.stable && torus.max_real < -0.5 * eps, "{}", torus.max_real);
    assert!(
        torus.accurate_to_the_bar(),
        "trivial error {}",
        torus.trivial_error
    );
}

/// Hill on a torus of coupled modes: the two-mode model's torus at μ = 0.2
/// (its contacts couple the fundamentals, so the tangents have mixed
/// harmonics such as (1, −1)). On a complete modal basis the modal problem
/// gives the full one's exponents; the solve's own report is the full one.
#[test]
fn torus_hill_on_a_complete_modal_basis_is_the_full_one() {
    use squeal::harmonic_balance::floquet::hill_modal;
    let model = squeal::model::examples::two_mode();
    let mu = 0.2;
    let s = Settings {
        nh: 5,
        condense: squeal::harmonic_balance::steady_state::Condensation::Gaps,
        ..Default::default()
    };
    let ss = solve_steady_state(&model, mu, &s, &mut |_| {}).unwrap();
    assert!(ss.is_valid() && ss.p == 2, "{}", ss.solution.diagnosis);
    let sys = SecondOrderSystem::from_model(&model, mu).unwrap();
    let w = &ss.solution.omega;
    let full = hill(&sys, &ss.coefficients, w, 5).unwrap();
    let modal = hill_modal(&sys, &ss.coefficients, w, 5, 7).unwrap();
    show("torus full", &full);
    show("torus modal 7", &modal);
    assert_eq!((full.exponents.len(), full.trivial.len()), (14, 2));
    // One exponent per family on both (before the family test the modal
    // problem kept two copies of the −0.415 1/s family and lost the
    // −0.452 1/s one). Which copy s + i k·Ω represents a family can differ
    // (−1.4534 1/s at 904.7 rad/s on one, at 904.7 + ω₂ on the other), so
    // the real parts are compared; copies differ in them by the truncation.
    let re = |f: &Floquet| {
        let mut r: Vec<f64> = f.exponents.iter().map(|e| e[0]).collect();
        r.sort_by(f64::total_cmp);
        r
    };
    for (a, b) in re(&full).iter().zip(re(&modal)) {
        assert!(
            (a - b).abs() < 1e-3,
            "real parts {:?} vs {:?}",
            re(&full),
            re(&modal)
        );
    }
    let reported = ss
        .stability
        .as_ref()
        .expect("the solve reports the torus's exponents");
    assert!(distance(&full, reported) < 1e-9 * w[0]);
}

fn options(steps: usize) -> ExponentialOptions {
    ExponentialOptions {
        steps,
        ..Default::default()
    }
}

/// A cycle of `model` at μ: (system, coefficients, ω).
fn cycle(
    model: &Model,
    mu: f64,
    nh: usize,
    eta: Option<Vec<f64>>,
) -> (SecondOrderSystem, squeal::harmonic_balance::Coefficients, f64) {
    let s = Settings {
        nh,
        modes: ModeChoice::Count(1),
        eta,
        pass_unstable: false,
        ..Default::default()
    };
    let ss = solve_steady_state(model, mu, &s, &mut |_| {}).unwrap();
    assert!(ss.is_valid(), "{}", ss.solution.diagnosis);
    let sys = SecondOrderSystem::from_model(model, mu).unwrap();
    let w = ss.solution.omega[0];
    (sys, ss.coefficients, w)
}

/// The Hoffmann cycle (its contact opens): the exponents' sum is −tr(M⁻¹D)
/// (Liouville, exact for a monodromy matrix: the contact law has no
/// velocity term) to 1e-9·ω, the exponents agree with the Dopri5 monodromy
/// and with Hill to 1e-3·ω, 64 and 256 steps agree to 1e-8·ω, and all call
/// the cycle stable.
#[test]
fn hoffmann_cycle_agrees_with_hill_and_dopri5() {
    let hp = stiff_hoffmann();
    let (sys, c, w) = cycle(&hp.model(), 0.21, 10, None);
    let fe = exponential_monodromy(&sys, &c, w, 10, &options(64)).unwrap();
    let fine = exponential_monodromy(&sys, &c, w, 10, &options(256)).unwrap();
    let fh = hill(&sys, &c, &[w], 10).unwrap();
    let (u0, v0) = state_at_zero(&c, w);
    let fm = monodromy(&sys, &u0, &v0, w, 1e-10).unwrap();
    let trace = -2.0 * hp.c / hp.m;
    let sum: f64 = fe.exponents.iter().map(|e| e[0]).sum();
    assert!((sum - trace).abs() < 1e-9 * w, "Σ Re s = {sum} vs {trace}");
    assert!(
        distance(&fe, &fine) < 1e-8 * w,
        "64 vs 256 steps: {}",
        distance(&fe, &fine)
    );
    assert!(distance(&fe, &fm) < 1e-3 * w, "vs Dopri5: {}", distance(&fe, &fm));
    assert!(distance(&fe, &fh) < 1e-3 * w, "vs Hill: {}", distance(&fe, &fh));
    assert!(fe.stable && fh.stable && fm.stable);
    // Along the exact cycle the trivial exponent is 0; what is left is the
    // harmonic-balance cycle's own error, smaller than Hill's.
    assert!(
        fe.trivial_error < fh.trivial_error,
        "{} vs {}",
        fe.trivial_error,
        fh.trivial_error
    );
}

/// The physical frequency of a Floquet perturbation, Im s + k*ω with k* its
/// dominant harmonic, and its harmonics as one vector from k* on.
fn physical(mode: &FloquetMode, omega: f64) -> (f64, Vec<faer::c64>) {
    let h = (mode.harmonics.len() - 1) / 2;
    let k = (mode.dominant_harmonic() + h as i64) as usize;
    (mode.frequency(omega), mode.harmonics[k].clone())
}

/// The generated pad's three coexisting cycles: stable, unstable and stable
/// by the collocation as by Hill, with exponents within 1e-3·ω; on the
/// unstable one both find one growing perturbation with the same growth
/// rate (1 %), physical frequency (1e-6·ω) and dominant harmonic's shape.
#[test]
fn the_generated_pads_cycles_and_their_growing_perturbation() {
    let mut rng = squeal::test_problems::SplitMix(7);
    let hp = squeal::test_problems::random_hoffmann(&mut rng, 1.15);
    let model = hp.model();
    for (eta, stable) in [(None, true), (Some(vec![6e-4]), false), (Some(vec![4e-4]), true)] {
        let (sys, c, w) = cycle(&model, hp.mu, 10, eta.clone());
        let fe = exponential_monodromy(&sys, &c, w, 10, &options(64)).unwrap();
        let fh = hill(&sys, &c, &[w], 10).unwrap();
        assert_eq!((fe.stable, fh.stable), (stable, stable), "η = {eta:?}");
        assert!(
            distance(&fe, &fh) < 1e-3 * w,
            "η = {eta:?}: {}",
            distance(&fe, &fh)
        );
        assert_eq!(fe.growing.len(), fh.growing.len(), "η = {eta:?}");
        for (a, b) in fe.growing.iter().zip(&fh.growing) {
            assert!((a.exponent.re - b.exponent.re).abs() < 1e-2 * b.exponent.re.abs());
            let ((fa, qa), (fb, qb)) = (physical(a, w), physical(b, w));
            assert!((fa - fb).abs() < 1e-6 * w, "frequency {fa} vs {fb}");
            let dot: faer::c64 = qa.iter().zip(&qb).map(|(x, y)| x.conj() * y).sum();
            let cos = dot.norm() / (norm2(&qa) * norm2(&qb));
            assert!(cos > 0.999, "shapes: |cos| = {cos}");
        }
    }
}

fn norm2(v: &[faer::c64]) -> f64 {
    v.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt()
}

/// Lyapunov exponents with the trivial ones first, the rest sorted
/// descending.
fn lyapunov_spectrum(f: &Floquet) -> (Vec<f64>, Vec<f64>) {
    let p = f.trivial.len();
    let mut rest: Vec<f64> = f.exponents[p..].iter().map(|e| e[0]).collect();
    rest.sort_by(|a, b| b.total_cmp(a));
    (f.exponents[..p].iter().map(|e| e[0]).collect(), rest)
}

/// Two uncoupled van der Pol oscillators (ω = 1, √2, ε = 0.1) beside a linear
/// oscillator ẍ + c ẋ + 1.7² x = 0 at rest: the torus of the first two, with
/// every perturbation carried (2 tangents and 4 more = all 6 dimensions).
/// The Lyapunov exponents are the trivial 0, 0, each cycle's non-trivial
/// Floquet exponent (Hill, on each cycle alone) and the linear oscillator's
/// −c/2 twice: with c = 0.04 the torus is stable, with c = −0.04 it is
/// unstable, each to 1e-3 of ε; the most growing transverse perturbation is
/// the linear oscillator's, at its damped frequency (1e-4).
#[test]
fn lyapunov_exponents_along_a_torus_are_those_of_its_parts() {
    use squeal::harmonic_balance::floquet::{lyapunov, FloquetMethod, LyapunovOptions};
    use squeal::nonlinear::{van_der_pol::VanDerPolDamping, NonlinearForces};
    let (eps, nh) = (0.1, 5);
    let w = [1.0, 2f64.sqrt()];
    let (c2, omega) = oscillator_state(&van_der_pol(eps, &w), 2, nh);
    // The same torus with the third dof at rest.
    let pad = |rows: &[Vec<f64>]| -> Vec<Vec<f64>> {
        rows.iter().map(|r| [r.as_slice(), &[0.0]].concat()).collect()
    };
    let c3 = squeal::harmonic_balance::Coefficients {
        k: c2.k.clone(),
        cos: pad(&c2.cos),
        sin: pad(&c2.sin),
    };
    let cycle_exponents: Vec<f64> = w
        .iter()
        .map(|&wj| {
            let one = van_der_pol(eps, &[wj]);
            let (c1, o1) = oscillator_state(&one, 1, nh);
            hill(&one, &c1, &o1, nh).unwrap().max_real
        })
        .collect();
    for c in [0.04, -0.04] {
        let mut fnl = NonlinearForces::new(3);
        for i in 0..2 {
            fnl.push(Box::new(VanDerPolDamping::new(i, eps)));
        }
        let sys = SecondOrderSystem::new(
            faer::Mat::identity(3, 3),
            faer::Mat::from_fn(3, 3, |i, j| if i == 2 && j == 2 { c } else { 0.0 }),
            faer::Mat::from_fn(3, 3, |i, j| {
                if i == j {
                    [1.0, 2.0, 1.7f64.powi(2)][i]
                } else {
                    0.0
                }
            }),
            vec![0.0; 3],
            fnl,
        )
        .unwrap();
        let opts = LyapunovOptions {
            extra: 4,
            ..Default::default()
        };
        let f = lyapunov(&sys, &c3, &omega, &opts).unwrap();
        show(&format!("c = {c}"), &f);
        assert_eq!(f.method, FloquetMethod::Lyapunov);
        let (trivial, rest) = lyapunov_spectrum(&f);
        let mut expected = vec![-c / 2.0, -c / 2.0, cycle_exponents[0], cycle_exponents[1]];
        expected.sort_by(|a, b| b.total_cmp(a));
        for x in &trivial {
            assert!(x.abs() < 1e-3 * eps, "trivial {trivial:?}");
        }
        for (x, e) in rest.iter().zip(&expected) {
            assert!((x - e).abs() < 1e-3 * eps, "c = {c}: {rest:?} vs {expected:?}");
        }
        assert_eq!(f.stable, c > 0.0, "c = {c}: max {}", f.max_real);
        // The most growing transverse perturbation is the linear oscillator's
        // free vibration, at its damped frequency.
        let damped_hz = (1.7f64.powi(2) - c * c / 4.0).sqrt() / (2.0 * std::f64::consts::PI);
        let f_hz = f.growing_frequency_hz.expect("a frequency");
        assert!(
            (f_hz - damped_hz).abs() < 1e-4 * damped_hz,
            "c = {c}: {f_hz} Hz vs {damped_hz}"
        );
        assert_eq!(f.reported_stability(2), Some(c > 0.0));
    }
}

/// On a cycle (p = 1) the Lyapunov exponents are the real parts of the
/// Floquet exponents: the Hoffmann cycle's full spectrum (4 columns) against
/// its monodromy along the cycle. Both integrate along the harmonic-balance
/// cycle, which is exact only to its truncation: the monodromy's trivial
/// exponent is 0.064 1/s from 0 and its real pair (0.064, −2.064) sums to the
/// −2 1/s of the exact (0, −2), while the Lyapunov exponents transverse to
/// the cycle's own tangent are −1.002, −1.002 and −1.990. So they agree to
/// 1.5 times the monodromy's trivial error (and 5e-3 1/s, the window's
/// statistics), and the Lyapunov verdict's own accuracy estimate (its
/// trivial exponent, 0.18 1/s) covers the difference.
#[test]
fn lyapunov_exponents_of_a_cycle_are_its_floquet_exponents_real_parts() {
    use squeal::harmonic_balance::floquet::{lyapunov, LyapunovOptions};
    let hp = stiff_hoffmann();
    let (sys, c, w) = cycle(&hp.model(), 0.21, 10, None);
    let fe = exponential_monodromy(&sys, &c, w, 10, &options(64)).unwrap();
    // The transverse exponents −1 and −2.06 1/s part at a rate of 1 1/s:
    // 10 s of transient and a 50 s window.
    let periods = |seconds: f64| (seconds * w / (2.0 * std::f64::consts::PI)) as usize;
    let opts = LyapunovOptions {
        extra: 3,
        transient: periods(10.0),
        window: periods(50.0),
        ..Default::default()
    };
    let fl = lyapunov(&sys, &c, &[w], &opts).unwrap();
    show("monodromy", &fe);
    show("Lyapunov", &fl);
    let (trivial, rest) = lyapunov_spectrum(&fl);
    let mut expected: Vec<f64> = (0..fe.exponents.len())
        .filter(|i| !fe.trivial.contains(i))
        .map(|i| fe.exponents[i][0])
        .collect();
    expected.sort_by(|a, b| b.total_cmp(a));
    let tol = 1.5 * fe.trivial_error + 5e-3;
    for (x, e) in rest.iter().zip(&expected) {
        assert!((x - e).abs() < tol, "{rest:?} vs {expected:?}");
        assert!((x - e).abs() < fl.trivial_error, "trivial {trivial:?}");
    }
    assert_eq!(fl.stable, fe.stable);
}

/// Bad requests to the Lyapunov verdict are errors, not panics or verdicts:
/// no transverse perturbation, more perturbations than the state has, a
/// fundamental that is not positive, coefficients of another model.
#[test]
fn lyapunov_refuses_what_it_cannot_judge() {
    use squeal::harmonic_balance::floquet::{lyapunov, LyapunovOptions};
    let sys = van_der_pol(0.1, &[1.0, 2f64.sqrt()]);
    let (c, omega) = oscillator_state(&sys, 2, 5);
    let with = |extra| LyapunovOptions {
        extra,
        ..Default::default()
    };
    assert!(lyapunov(&sys, &c, &omega, &with(0)).is_err());
    assert!(
        lyapunov(&sys, &c, &omega, &with(3)).is_err(),
        "2 tangents + 3 > 4 dimensions"
    );
    assert!(lyapunov(&sys, &c, &[omega[0], 0.0], &with(2)).is_err());
    assert!(lyapunov(&sys, &c, &[omega[0], f64::NAN], &with(2)).is_err());
    let other = van_der_pol(0.1, &[1.0, 2f64.sqrt(), 3.0]);
    assert!(lyapunov(&other, &c, &omega, &with(2)).is_err());
    assert!(lyapunov(&sys, &c, &omega, &with(2)).is_ok());
}
