//! `squeal solve` end to end: GCHBM against time integration on a contact
//! model whose contact opens over part of the cycle, and bad input.

mod common;
use common::squeal;
use std::path::{Path, PathBuf};

/// The Hoffmann contact model of these tests; its contact opens over part of
/// the cycle.
const HOFFMANN: [&str; 6] = ["--example", "hoffmann", "--set", "knl=5e9", "--mu", "0.21"];

/// A temporary folder with the Hoffmann cycle solved (Nh = 10) into its
/// hb.json; the paths hb.json, time.json and cmp.json in it.
fn hoffmann_cycle() -> (tempfile::TempDir, [PathBuf; 3]) {
    let dir = tempfile::tempdir().unwrap();
    let paths = ["hb.json", "time.json", "cmp.json"].map(|f| dir.path().join(f));
    let hb = paths[0].to_str().unwrap();
    let (code, text) = squeal(&[&["solve"][..], &HOFFMANN, &["--nh", "10", "--json", hb]].concat());
    assert_eq!(code, 0, "{text}");
    (dir, paths)
}

/// `squeal compare` of `hb` and `time` into `cmp`, asserting the fundamental
/// within 1e-4 and peak and RMS displacement within 5e-3; the comparison.
fn assert_agreement(hb: &Path, time: &Path, cmp: &Path) -> serde_json::Value {
    let (code, text) = squeal(&[
        "compare",
        hb.to_str().unwrap(),
        time.to_str().unwrap(),
        "--json",
        cmp.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(code, 0, "{text}");
    let c: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(cmp).unwrap()).unwrap();
    let fe = c["frequencies"][0]["rel_error"].as_f64().unwrap();
    assert!(fe < 1e-4, "frequency error {fe}");
    for key in ["peak", "rms"] {
        let e = c["max"][key].as_f64().unwrap();
        assert!(e < 5e-3, "{key} error {e}");
    }
    c
}

#[test]
fn gchbm_agrees_with_time_integration_on_the_hoffmann_contact_model() {
    let (_dir, [hb, time, cmp]) = hoffmann_cycle();
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&hb).unwrap()).unwrap();
    assert_eq!(v["converged"], true);
    assert_eq!(v["p"], 1);
    assert_eq!(v["coefficients"]["k"].as_array().unwrap().len(), 11);
    assert_eq!(v["coefficients"]["cos"][0].as_array().unwrap().len(), 2);
    assert!(
        v["polish"]["distance"].as_f64().unwrap() < 1e-8,
        "GCHBM vs plain HB: {}",
        v["polish"]
    );
    // The amplitude control brings the start onto the cycle (σ from the CEA
    // real part to 0); GCHBM then confirms it.
    assert_eq!(v["amplitude_control"]["converged"], true);
    let steps = v["amplitude_control"]["steps"].as_array().unwrap();
    assert!(steps.len() >= 2);
    assert!(steps[0]["sigma"][0].as_f64().unwrap() > 0.0);
    assert!(!v["history"].as_array().unwrap().is_empty());
    let (code, text) = squeal(
        &[
            &["integrate"][..],
            &HOFFMANN,
            &[
                "--t-end",
                "12",
                "--fixed-end",
                "--rtol",
                "1e-9",
                "--json",
                time.to_str().unwrap(),
                "-q",
            ],
        ]
        .concat(),
    );
    assert_eq!(code, 0, "{text}");
    let c = assert_agreement(&hb, &time, &cmp);
    assert!(c["max"]["peak_velocity"].as_f64().unwrap() < 1e-2);
}

#[test]
fn solve_rejects_bad_input() {
    for (args, phrase) in [
        (vec!["solve", "--example", "hoffmann", "--nh", "0"], "--nh 0"),
        (
            vec!["solve", "--example", "hoffmann", "--mu", "0.25", "--modes", "2"],
            "there are 1 unstable mode(s)",
        ),
        (
            vec!["solve", "--example", "hoffmann", "--mu", "0.1"],
            "no unstable mode at μ = 0.1",
        ),
        (
            vec!["solve", "--example", "hoffmann", "--mu", "0.25", "--eta", "1,2"],
            "--eta: give 1 positive values",
        ),
        (
            vec![
                "solve",
                "--example",
                "hoffmann",
                "--mu",
                "0.25",
                "--nh",
                "4",
                "--n-tau",
                "5",
            ],
            "--n-tau 5",
        ),
    ] {
        let (code, text) = squeal(&args);
        assert_eq!(code, 2, "{args:?}: {text}");
        assert!(text.contains(phrase), "{args:?}: {text}");
    }
}

#[test]
fn non_convergence_exits_3_with_history() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("nc.json");
    // Far too few iterations.
    let (code, text) = squeal(&[
        "solve",
        "--example",
        "hoffmann",
        "--set",
        "knl=5e9",
        "--mu",
        "0.21",
        "--nh",
        "5",
        "--max-iterations",
        "1",
        "--no-amplitude-control",
        "--json",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 3, "{text}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["converged"], false);
    assert!(!v["history"].as_array().unwrap().is_empty());
}

#[test]
fn solve_out_writes_the_result_the_limit_cycles_and_the_multipliers() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let (code, text) = squeal(&[
        "solve",
        "--example",
        "hoffmann",
        "--set",
        "knl=5e9",
        "--mu",
        "0.21",
        "--nh",
        "8",
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(code, 0, "{text}");
    for f in [
        "solve.json",
        "limit_cycles.png",
        "limit_cycles.svg",
        "floquet.png",
        "floquet.svg",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("solve.json")).unwrap()).unwrap();
    assert_eq!(v["stability"]["stable"], true);
    assert_eq!(v["stability"]["exponents"].as_array().unwrap().len(), 4);
    assert_eq!(v["resolution"]["resolved"], true);
    assert!(v["passed_cycles"].as_array().unwrap().is_empty());
}

/// `integrate --from` starts on the GCHBM cycle: its initial state is the
/// solution's state at t = 0, and with no transient to wait for the envelope
/// test passes at its first chance (5 windows, 4.35 s; from the perturbed
/// equilibrium it takes 8.7 s), with the first test's bars met. A solution
/// of another model is refused.
#[test]
fn integration_from_the_gchbm_cycle_stays_on_it() {
    let (_dir, [hb, time, cmp]) = hoffmann_cycle();
    let (code, text) = squeal(
        &[
            &["integrate"][..],
            &HOFFMANN,
            &["--from", hb.to_str().unwrap(), "--t-end", "6", "--rtol", "1e-9"],
            &["--json", time.to_str().unwrap(), "-q"],
        ]
        .concat(),
    );
    assert_eq!(code, 0, "{text}");
    let read = |p: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let (h, t) = (read(&hb), read(&time));
    assert!(t["started_from"].as_str().unwrap().contains("steady state"));
    assert_eq!(t["stationary"], true);
    let t_end = t["t_end"].as_f64().unwrap();
    assert!(t_end < 4.5, "stationary only at {t_end} s");
    let w = 2.0 * std::f64::consts::PI * h["frequencies_hz"][0].as_f64().unwrap();
    let c = &h["coefficients"];
    for d in 0..2 {
        let (mut u, mut v) = (0.0, 0.0);
        for (r, k) in c["k"].as_array().unwrap().iter().enumerate() {
            u += c["cos"][r][d].as_f64().unwrap();
            v += k[0].as_f64().unwrap() * w * c["sin"][r][d].as_f64().unwrap();
        }
        let (u0, v0) = (
            t["initial_state"]["u"][d].as_f64().unwrap(),
            t["initial_state"]["v"][d].as_f64().unwrap(),
        );
        assert!(
            (u0 - u).abs() <= 1e-12 * u.abs().max(1e-9),
            "dof {d}: u(0) {u0} vs {u}"
        );
        assert!(
            (v0 - v).abs() <= 1e-12 * v.abs().max(1e-6),
            "dof {d}: v(0) {v0} vs {v}"
        );
    }
    assert_agreement(&hb, &time, &cmp);
    let (code, text) = squeal(&[
        "integrate",
        "--example",
        "two-mode",
        "--from",
        hb.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("[coefficients] has 2 dofs, the model 7"), "{text}");
    // On another μ the solution is not a steady state: refused.
    let (code, text) = squeal(
        &[
            &["integrate"][..],
            &HOFFMANN[..4],
            &["--mu", "0.3", "--from", hb.to_str().unwrap(), "-q"],
        ]
        .concat(),
    );
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("was solved at μ = 0.21"), "{text}");
}

/// The GCHBM torus of the two-mode model, integrated from, fitted from the
/// integration's record (fit.json) and solved again from that fit: the same
/// torus, reached from a time integration instead of eq. (38).
#[test]
fn a_solve_from_an_integrations_fit_finds_the_same_torus() {
    let dir = tempfile::tempdir().unwrap();
    let hb = dir.path().join("hb.json");
    let ti = dir.path().join("ti");
    let again = dir.path().join("again.json");
    let two = ["--example", "two-mode"];
    let (code, text) = squeal(
        &[
            &["solve"][..],
            &two,
            &["--mu", "0.2", "--nh", "3", "--json", hb.to_str().unwrap(), "-q"],
        ]
        .concat(),
    );
    assert_eq!(code, 0, "{text}");
    let (code, text) = squeal(
        &[
            &["integrate"][..],
            &two,
            &[
                "--from",
                hb.to_str().unwrap(),
                "--out",
                ti.to_str().unwrap(),
                "-q",
            ],
        ]
        .concat(),
    );
    assert_eq!(code, 0, "{text}");
    let read = |p: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let fit = read(&ti.join("fit.json"));
    assert_eq!(fit["p"], 2);
    assert_eq!(fit["nh"], 3);
    // The record's harmonics above Nh = 3 are what the fit leaves.
    let res = fit["fit_residual"].as_f64().unwrap();
    assert!(res > 0.0 && res < 0.05, "fit residual {res}");
    let (code, text) = squeal(
        &[
            &["solve"][..],
            &two,
            &["--nh", "3", "--from-fit", ti.join("fit.json").to_str().unwrap()],
            &["--json", again.to_str().unwrap(), "-q"],
        ]
        .concat(),
    );
    assert_eq!(code, 0, "{text}");
    let (h, g) = (read(&hb), read(&again));
    assert_eq!(g["converged"], true);
    assert_eq!(g["mu"], 0.2, "μ comes from the fit");
    assert!(g["selection"].as_str().unwrap().contains("time integration"));
    for j in 0..2 {
        let (a, b) = (
            h["frequencies_hz"][j].as_f64().unwrap(),
            g["frequencies_hz"][j].as_f64().unwrap(),
        );
        assert!((a - b).abs() < 1e-8 * a, "fundamental {j}: {a} vs {b}");
    }
    // The fit's own fundamentals are the integration's, off by its accuracy.
    let f0 = fit["frequencies_hz"][0].as_f64().unwrap();
    let h0 = h["frequencies_hz"][0].as_f64().unwrap();
    assert!((f0 - h0).abs() > 1e-9 * h0 && (f0 - h0).abs() < 1e-3 * h0);
    let (ca, cb) = (&h["coefficients"]["cos"], &g["coefficients"]["cos"]);
    assert_eq!(h["coefficients"]["k"], g["coefficients"]["k"]);
    for (ra, rb) in ca.as_array().unwrap().iter().zip(cb.as_array().unwrap()) {
        for (x, y) in ra.as_array().unwrap().iter().zip(rb.as_array().unwrap()) {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!((x - y).abs() < 1e-8, "{x} vs {y}");
        }
    }
    // Refused, with the file or the flag named: another model's solution as
    // --warm (it used to panic), a file that is not a fit, a fit of another
    // model, and --from-fit with --warm or --modes.
    let fit_path = ti.join("fit.json");
    let fit_s = fit_path.to_str().unwrap();
    let hb_s = hb.to_str().unwrap();
    let integrate_json = ti.join("integrate.json");
    let refused: [(Vec<&str>, &str); 5] = [
        (
            vec!["solve", "--example", "hoffmann", "--mu", "0.2", "--warm", hb_s],
            "[coefficients] has 7 dofs, the model 2",
        ),
        (
            [
                &["solve"][..],
                &two,
                &["--from-fit", integrate_json.to_str().unwrap()],
            ]
            .concat(),
            "integrate.json",
        ),
        (
            vec!["solve", "--example", "hoffmann", "--from-fit", fit_s],
            "[coefficients] has 7 dofs, the model 2",
        ),
        (
            [&["solve"][..], &two, &["--from-fit", fit_s, "--warm", hb_s]].concat(),
            "--warm",
        ),
        (
            [&["solve"][..], &two, &["--from-fit", fit_s, "--modes", "1"]].concat(),
            "--modes",
        ),
    ];
    // Another Nh than the fit's is solved, with a note saying so.
    let (code, text) = squeal(
        &[
            &["solve"][..],
            &two,
            &[
                "--nh",
                "4",
                "--from-fit",
                fit_s,
                "--json",
                again.to_str().unwrap(),
            ],
        ]
        .concat(),
    );
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("fitted at Nh = 3; solving at --nh 4"), "{text}");
    for (args, phrase) in &refused {
        let (code, text) = squeal(&[&args[..], &["-q"]].concat());
        assert_eq!(code, 2, "{args:?}: {text}");
        assert!(text.contains(phrase), "{args:?}: no `{phrase}` in {text}");
    }
}

/// `--no-torus-hill` skips Hill's method on a torus only: the two-mode torus
/// at μ = 0.2 is the same to round-off without its exponents, and a cycle
/// (Hoffmann) keeps its own.
#[test]
fn no_torus_hill_drops_only_the_torus_exponents() {
    let dir = tempfile::tempdir().unwrap();
    let read = |p: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let mut files = Vec::new();
    for (name, example, mu, extra) in [
        ("with", "two-mode", "0.2", &[][..]),
        ("without", "two-mode", "0.2", &["--no-torus-hill"][..]),
        (
            "cycle",
            "hoffmann",
            "0.21",
            &["--no-torus-hill", "--set", "knl=5e9"][..],
        ),
    ] {
        let f = dir.path().join(format!("{name}.json"));
        let (code, text) = squeal(
            &[
                &["solve", "--example", example, "--mu", mu, "--nh", "3"][..],
                extra,
                &["--json", f.to_str().unwrap(), "-q"],
            ]
            .concat(),
        );
        assert_eq!(code, 0, "{name}: {text}");
        files.push(read(&f));
    }
    let (with, without, cycle) = (&files[0], &files[1], &files[2]);
    assert_eq!((with["p"].as_u64(), without["p"].as_u64()), (Some(2), Some(2)));
    assert!(with["stability"]["exponents"]
        .as_array()
        .is_some_and(|e| !e.is_empty()));
    assert!(without["stability"].is_null(), "{}", without["stability"]);
    for j in 0..2 {
        let (a, b) = (
            with["frequencies_hz"][j].as_f64().unwrap(),
            without["frequencies_hz"][j].as_f64().unwrap(),
        );
        assert!((a - b).abs() <= 1e-12 * a, "fundamental {j}: {a} vs {b}");
    }
    assert_eq!(cycle["p"], 1);
    assert!(cycle["stability"]["exponents"]
        .as_array()
        .is_some_and(|e| !e.is_empty()));
}
