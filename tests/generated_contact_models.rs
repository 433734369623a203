//! The GCHBM acceptance check: on lumped contact models generated here from
//! seeds (none of them is in the repo), `squeal solve` gives the fundamentals
//! within 0.5 % and the first-harmonic amplitudes at the contact dofs within
//! 5 % of a long time integration (`squeal integrate`, Dormand–Prince at
//! rtol 1e-9, run to a stationary response), for periodic cases (one
//! Hoffmann pad with an opening contact, p = 1) and quasi-periodic ones (two
//! pads on their own counterfaces, weakly coupled, both past their Hopf
//! points: a 2-torus, p = 2).
//!
//! The built-in two-instability model is checked the same way with `--modes
//! auto`: one frequency between its Hopf points, two beyond (the mode
//! selection by Floquet stability decides p).
//!
//! Amplitudes are compared per contact dof where the time response's line is
//! at least 10 % of its largest contact-dof amplitude, and against 5 % of that
//! largest amplitude elsewhere (a pad barely moving at the other pad's
//! frequency has no meaningful relative error).

mod common;
use common::squeal;

use squeal::model::format::write_model;
use squeal::model::Model;
use squeal::stability::generated::onset;
use squeal::test_problems::{coupled_pads, random_hoffmann, SplitMix};

struct Case {
    name: String,
    model: Model,
    mu: f64,
    p: usize,
    nh: usize,
    /// Pass `--modes auto` (and expect p) instead of `--modes p`.
    auto: bool,
}

/// Hoffmann pads at 1.05 … 1.4 times their Hopf point.
fn periodic_cases(seed: u64, count: usize) -> Vec<Case> {
    let mut rng = SplitMix(seed);
    let mut out = Vec::new();
    while out.len() < count {
        let hp = random_hoffmann(&mut rng, 1.0);
        let model = hp.model();
        let Some(mu0) = onset(&model, 1, 0.0, 1.5) else {
            continue;
        };
        let factor = rng.range(1.05, 1.4);
        out.push(Case {
            name: format!("pad seed {seed} #{}", out.len()),
            model,
            mu: factor * mu0,
            p: 1,
            nh: 10,
            auto: false,
        });
    }
    out
}

/// Two pads (the second lighter, so higher in frequency) coupled by a spring
/// of 2 % of their stiffness, at 1.05 … 1.2 times the second Hopf point.
fn torus_cases(seed: u64, count: usize) -> Vec<Case> {
    let mut rng = SplitMix(seed);
    let mut out = Vec::new();
    while out.len() < count {
        let a = random_hoffmann(&mut rng, 1.0);
        let mut b = random_hoffmann(&mut rng, 1.0);
        b.m *= rng.range(0.4, 0.55);
        let model = coupled_pads(&a, &b, 2e3);
        let Some(mu2) = onset(&model, 2, 0.0, 1.5) else {
            continue;
        };
        let factor = rng.range(1.05, 1.2);
        out.push(Case {
            name: format!("two pads seed {seed} #{}", out.len()),
            model,
            mu: factor * mu2,
            p: 2,
            nh: 5,
            auto: false,
        });
    }
    out
}

fn read(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn check(case: &Case) {
    let dir = tempfile::tempdir().unwrap();
    let written = write_model(&case.model, dir.path(), "generated").unwrap();
    let model = written.toml.to_str().unwrap().to_string();
    let (hb, ti) = (dir.path().join("hb.json"), dir.path().join("ti.json"));
    let mu = format!("{}", case.mu);
    let (code, text) = squeal(&[
        "solve",
        &model,
        "--mu",
        &mu,
        "--nh",
        &case.nh.to_string(),
        "--modes",
        &if case.auto {
            "auto".to_string()
        } else {
            case.p.to_string()
        },
        "--json",
        hb.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(code, 0, "{}: solve at μ = {mu}: {text}", case.name);
    let (code, text) = squeal(&[
        "integrate",
        &model,
        "--mu",
        &mu,
        "--rtol",
        "1e-9",
        "--t-end",
        "60",
        "--json",
        ti.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(code, 0, "{}: integrate at μ = {mu}: {text}", case.name);
    let (h, t) = (read(&hb), read(&ti));
    assert_eq!(h["converged"], true);
    assert_eq!(h["p"], case.p, "{}: {}", case.name, h["selection"]);
    assert_eq!(
        t["stationary"], true,
        "{}: the time response is not stationary",
        case.name
    );
    let contact_dofs: Vec<usize> = case
        .model
        .contacts
        .iter()
        .flat_map(|c| [c.pad_normal, c.pad_tangent])
        .collect();
    let ks = h["coefficients"]["k"].as_array().unwrap();
    let lines = t["lines"].as_array().unwrap();
    for j in 0..case.p {
        let f = h["frequencies_hz"][j].as_f64().unwrap();
        let line = lines
            .iter()
            .min_by(|a, b| {
                let da = (a["frequency_hz"].as_f64().unwrap() - f).abs();
                let db = (b["frequency_hz"].as_f64().unwrap() - f).abs();
                da.total_cmp(&db)
            })
            .unwrap();
        let ft = line["frequency_hz"].as_f64().unwrap();
        let ferr = (f - ft).abs() / ft;
        let row = ks
            .iter()
            .position(|k| {
                k.as_array()
                    .unwrap()
                    .iter()
                    .enumerate()
                    .all(|(i, x)| x.as_i64().unwrap() == i64::from(i == j))
            })
            .unwrap();
        let a_hb: Vec<f64> = contact_dofs
            .iter()
            .map(|&d| {
                let c = h["coefficients"]["cos"][row][d].as_f64().unwrap();
                let s = h["coefficients"]["sin"][row][d].as_f64().unwrap();
                c.hypot(s)
            })
            .collect();
        let a_ti: Vec<f64> = contact_dofs
            .iter()
            .map(|&d| line["amplitude"][d].as_f64().unwrap())
            .collect();
        let big = a_ti.iter().copied().fold(0.0, f64::max);
        let aerr = a_hb
            .iter()
            .zip(&a_ti)
            .map(|(a, b)| (a - b).abs() / if *b >= 0.1 * big { *b } else { big })
            .fold(0.0, f64::max);
        eprintln!(
            "{} μ = {:.4}: f{} GCHBM {f:.4} Hz, TI {ft:.4} Hz ({:.2e}); first-harmonic amplitude error {:.2e}",
            case.name,
            case.mu,
            j + 1,
            ferr,
            aerr
        );
        assert!(ferr < 5e-3, "{}: f{} {f} Hz vs {ft} Hz", case.name, j + 1);
        assert!(
            aerr < 0.05,
            "{}: f{} amplitudes {a_hb:?} vs {a_ti:?}",
            case.name,
            j + 1
        );
    }
}

#[test]
fn periodic_steady_states_of_generated_pads_match_time_integration() {
    for case in periodic_cases(2026, 12) {
        check(&case);
    }
}

#[test]
fn quasi_periodic_steady_states_of_generated_pad_pairs_match_time_integration() {
    for case in torus_cases(1213, 6) {
        check(&case);
    }
}

#[test]
fn two_mode_model_is_periodic_between_its_hopf_points_and_quasi_periodic_beyond() {
    // Hopf points at μ = 0.1476 (92.7 Hz) and 0.1649 (60.2 Hz).
    for (mu, p) in [(0.155, 1), (0.2, 2)] {
        check(&Case {
            name: format!("two-mode μ = {mu}"),
            model: squeal::model::examples::two_mode(),
            mu,
            p,
            nh: 5,
            auto: true,
        });
    }
}
