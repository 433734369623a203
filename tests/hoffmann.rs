//! The Hoffmann-type mode-coupling model: the CEA sweep's Hopf point
//! against the analytic flutter onset, undamped and with equal damping, for
//! parameter sets generated here (none of them is the built-in default).

use squeal::model::examples::HoffmannParams;
use squeal::stability::{sweep, Crossing, SweepOptions};
use squeal::test_problems::SplitMix;

/// Parameter sets whose flutter onset lies in (0.05, 1.5).
fn parameter_sets(seed: u64, count: usize, damped: bool) -> Vec<HoffmannParams> {
    let mut rng = SplitMix(seed);
    let mut out = Vec::new();
    while out.len() < count {
        let p = HoffmannParams {
            m: rng.range(0.2, 3.0),
            k1: rng.range(5e4, 2e5),
            k2: rng.range(2e4, 1e5),
            k3: rng.range(5e4, 2e5),
            alpha1: rng.range(10.0, 40.0).to_radians(),
            alpha2: rng.range(140.0, 170.0).to_radians(),
            c: if damped { rng.range(0.5, 8.0) } else { 0.0 },
            knl: rng.range(0.0, 1e9),
            load: rng.range(10.0, 500.0),
            mu: 0.3,
        };
        let (_, k12, _) = p.k_entries();
        let mu_c = if damped {
            p.critical_mu_damped()
        } else {
            p.critical_mu_undamped()
        };
        if k12 > 0.0 && mu_c > 0.05 && mu_c < 1.5 {
            out.push(p);
        }
    }
    out
}

fn check(p: &HoffmannParams, expected: f64, tol: f64) {
    // The contact is linear in the CEA only if knl = 0; the analytic formula
    // assumes the tangent k3, so use knl = 0 for the comparison.
    let mut p = p.clone();
    p.knl = 0.0;
    let model = p.model();
    let hi = (expected * 1.5).min(2.0);
    let n = 40;
    let grid: Vec<f64> = (0..=n).map(|i| hi * i as f64 / n as f64).collect();
    let r = sweep(&model, &SweepOptions::new(grid), &mut |_, _| {}).expect("sweep");
    let onsets: Vec<_> = r.hopf.iter().filter(|h| h.kind == Crossing::Onset).collect();
    assert_eq!(
        onsets.len(),
        1,
        "{p:?}: expected one Hopf point, got {:?}",
        r.hopf
    );
    let err = (onsets[0].mu - expected).abs();
    assert!(
        err < tol,
        "{p:?}: Hopf μ {} vs analytic {expected} (error {err:e})",
        onsets[0].mu
    );
    // At the Hopf point the flutter frequency is ω² = (k11 + k22)/(2m) for the
    // undamped case (the double eigenvalue of K/m).
    if p.c == 0.0 {
        let (k11, _, k22) = p.k_entries();
        let f = ((k11 + k22) / (2.0 * p.m)).sqrt() / (2.0 * std::f64::consts::PI);
        assert!(
            (onsets[0].frequency_hz - f).abs() < 1e-3 * f,
            "frequency {} vs {f}",
            onsets[0].frequency_hz
        );
    }
}

#[test]
fn undamped_flutter_onset_matches_formula() {
    for p in parameter_sets(0x5EED_0001, 6, false) {
        check(&p, p.critical_mu_undamped(), 1e-6);
    }
}

#[test]
fn equally_damped_flutter_onset_matches_formula() {
    for p in parameter_sets(0x5EED_0002, 6, true) {
        check(&p, p.critical_mu_damped(), 1e-6);
    }
}

#[test]
fn damping_raises_the_onset() {
    let p = HoffmannParams {
        c: 5.0,
        ..Default::default()
    };
    assert!(p.critical_mu_damped() > p.critical_mu_undamped());
}
