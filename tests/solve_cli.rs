//! `squeal solve` end to end: GCHBM against time integration on a contact
//! model whose contact opens over part of the cycle, and bad input.

mod common;
use common::squeal;

#[test]
fn gchbm_agrees_with_time_integration_on_the_hoffmann_contact_model() {
    let dir = tempfile::tempdir().unwrap();
    let (hb, time, cmp) = (
        dir.path().join("hb.json"),
        dir.path().join("time.json"),
        dir.path().join("cmp.json"),
    );
    let model = ["--example", "hoffmann", "--set", "knl=5e9", "--mu", "0.21"];
    let (code, text) = squeal(
        &[
            &["solve"][..],
            &model,
            &["--nh", "10", "--json", hb.to_str().unwrap()],
        ]
        .concat(),
    );
    assert_eq!(code, 0, "{text}");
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
            &model,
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
    let (code, text) = squeal(&[
        "compare",
        hb.to_str().unwrap(),
        time.to_str().unwrap(),
        "--json",
        cmp.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(code, 0, "{text}");
    let c: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&cmp).unwrap()).unwrap();
    let fe = c["frequencies"][0]["rel_error"].as_f64().unwrap();
    assert!(fe < 1e-4, "frequency error {fe}");
    for key in ["peak", "rms"] {
        let e = c["max"][key].as_f64().unwrap();
        assert!(e < 5e-3, "{key} error {e}");
    }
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
