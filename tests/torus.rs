//! The torus reached from a cycle's growing Floquet perturbation (p + 1,
//! started from that Floquet mode) against the torus the
//! build-up reaches from the two modes' own cycles: two independent starts of
//! the same harmonic balance.

use squeal::harmonic_balance::steady_state::{
    solve_steady_state, torus_of_cycle, Condensation, ModeChoice, Settings,
};
use squeal::model::examples;

fn settings(modes: ModeChoice) -> Settings {
    Settings {
        nh: 5,
        modes,
        condense: Condensation::Gaps,
        ..Settings::default()
    }
}

#[test]
fn torus_from_a_growing_floquet_perturbation_is_the_build_up_torus() {
    let model = examples::two_mode();
    let mu = 0.2;
    let mut quiet = |_: &str| {};
    let both = solve_steady_state(&model, mu, &settings(ModeChoice::Auto), &mut quiet).unwrap();
    assert!(both.is_valid() && both.p == 2, "{}", both.solution.diagnosis);
    let pairs = |ss: &squeal::harmonic_balance::steady_state::SteadyState| {
        let mut v: Vec<(f64, f64)> = ss
            .frequencies_hz()
            .into_iter()
            .zip(ss.coefficients.fundamental_amplitudes())
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        v
    };
    let want = pairs(&both);
    // Each mode's own cycle (60.2 and 92.7 Hz at the Hopf points) is
    // Floquet-unstable towards the other mode.
    for f0 in [60.2, 92.7] {
        let s = Settings {
            pass_unstable: false,
            ..settings(ModeChoice::Select(vec![f0]))
        };
        let cycle = solve_steady_state(&model, mu, &s, &mut quiet).unwrap();
        assert!(cycle.is_valid() && cycle.p == 1, "{}", cycle.solution.diagnosis);
        let f = cycle.stability.as_ref().expect("Floquet exponents of the cycle");
        let g = f.growing.first().expect("a growing perturbation");
        assert!(g.exponent.re > 5.0, "{:?}", g.exponent);
        let torus = torus_of_cycle(&model, mu, &settings(ModeChoice::Auto), &cycle, &mut quiet)
            .unwrap()
            .unwrap_or_else(|| panic!("no torus from the cycle of the {f0} Hz mode"));
        assert!(torus.is_valid() && torus.p == 2);
        let (ft, fc) = (torus.frequencies_hz()[0], cycle.frequencies_hz()[0]);
        assert!(
            (ft - fc).abs() < 1e-2 * fc,
            "the cycle's fundamental comes first: {ft} vs {fc} Hz"
        );
        for ((f, a), (fw, aw)) in pairs(&torus).iter().zip(&want) {
            assert!((f - fw).abs() < 1e-9 * fw, "from {f0} Hz: {f} vs {fw} Hz");
            assert!((a - aw).abs() < 1e-6 * aw, "from {f0} Hz: amplitude {a} vs {aw}");
        }
    }
}
