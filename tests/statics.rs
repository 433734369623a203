//! Static equilibrium (eq. 4) against closed forms.

use squeal::model::{Contact, Damping, Matrix, Model};
use squeal::nonlinear::contact::ContactLaw;
use squeal::statics::{solve_static, StaticOptions};

/// A mass on a spring k to ground, pressed by F onto a fixed counterface at
/// gap g through one contact element: k·u + F_c(u − g) = F.
fn one_contact(k: f64, kl: f64, knl: f64, gap: f64, f: f64) -> Model {
    Model {
        name: "one".into(),
        mass: Matrix::from_entries(2, [(0, 0, 1.0), (1, 1, 1.0)]).unwrap(),
        // dof 1: the tangent dof, held by its own spring.
        stiffness: Matrix::from_entries(2, [(0, 0, k), (1, 1, 1e4)]).unwrap(),
        damping: Damping::Rayleigh {
            alpha: 0.0,
            beta: 0.0,
        },
        load: vec![(0, f)],
        mu: 0.4,
        contacts: vec![Contact {
            pad_normal: 0,
            disc_normal: None,
            pad_tangent: 1,
            disc_tangent: None,
            kl,
            knl,
            sliding: -1.0,
            gap,
        }],
        nonlinear_dofs: None,
        labels: None,
    }
}

#[test]
fn floating_pad_carries_the_load_in_the_contact() {
    // k = 0: the pad is held by the contact alone; F_c(δ) = F, solved by Cardano.
    for (kl, knl, f) in [
        (1.8e5, 5e9, 7000.0 / 9.0),
        (1.8e5, 5e9, 7000.0),
        (2e3, 0.0, 10.0),
        (1.0, 1e12, 0.3),
    ] {
        let m = one_contact(0.0, kl, knl, 0.0, f);
        let st = solve_static(&m, 0.4, &StaticOptions::default()).unwrap();
        let law = ContactLaw { kl, knl };
        let delta = law.penetration_for_force(f);
        let c = &st.contacts[0];
        assert!(c.closed);
        assert!(
            (c.penetration - delta).abs() <= 1e-10 * delta,
            "{} vs {delta}",
            c.penetration
        );
        assert!((c.normal_force - f).abs() <= 1e-9 * f);
        // Friction μ·F_c·sliding on the pad tangent; the tangent spring carries it:
        // K_t u_t + F_nl,t = 0 with F_nl,t = −μ F_c s → u_t = μ F_c s / 1e4.
        assert!((c.friction_force - (-0.4 * f)).abs() <= 1e-9 * f);
        assert!((st.u[1] - (-0.4 * f / 1e4)).abs() <= 1e-9 * (0.4 * f / 1e4));
        assert!(st.residual < 1e-10);
    }
}

#[test]
fn spring_with_gap_closes_only_beyond_the_gap() {
    let (k, kl, knl, gap) = (1e4, 2e5, 3e10, 1e-3);
    // F below k·gap: the contact stays open, u = F/k.
    let m = one_contact(k, kl, knl, gap, 5.0);
    let st = solve_static(&m, 0.4, &StaticOptions::default()).unwrap();
    assert!(!st.contacts[0].closed);
    assert!((st.u[0] - 5.0 / k).abs() < 1e-12);
    // F above: k·u + kl·δ + knl·δ³ = F with u = g + δ. Check against a
    // bisection of the scalar equation.
    let f = 120.0;
    let m = one_contact(k, kl, knl, gap, f);
    let st = solve_static(&m, 0.4, &StaticOptions::default()).unwrap();
    let g = |d: f64| k * (gap + d) + kl * d + knl * d * d * d - f;
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) > 0.0 {
            hi = mid
        } else {
            lo = mid
        }
    }
    let delta = 0.5 * (lo + hi);
    assert!(st.contacts[0].closed);
    assert!((st.contacts[0].penetration - delta).abs() < 1e-10 * delta);
    assert!(st.residual < 1e-10);
}

#[test]
fn pad_pulled_away_opens_the_contact() {
    // A negative load on a pad with a spring: open contact, zero contact force.
    let m = one_contact(1e4, 1e5, 0.0, 0.0, -50.0);
    let st = solve_static(&m, 0.4, &StaticOptions::default()).unwrap();
    assert!(!st.contacts[0].closed);
    assert_eq!(st.contacts[0].normal_force, 0.0);
    assert!((st.u[0] + 50.0 / 1e4).abs() < 1e-12);
}
