//! `squeal integrate` against scipy's DOP853 on an exported model, and
//! `squeal compare` end to end on a harmonic fit of a time response.

mod common;
use common::{run, squeal_cmd as squeal};

use std::path::Path;
use std::process::Command;

use squeal::harmonic_balance::Coefficients;

#[test]
fn runge_kutta_matches_scipy_dop853_on_the_contact_model() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    run(squeal().args(["model", "example", "two-mode", "--out", d.to_str().unwrap()]));
    let model = d.join("two-mode.toml");
    let json = d.join("rk.json");
    run(squeal()
        .args([
            "integrate",
            model.to_str().unwrap(),
            "--mu",
            "0.6",
            "--t-end",
            "0.3",
            "--fixed-end",
            "--rtol",
            "1e-10",
        ])
        .args(["--json", json.to_str().unwrap(), "-q"]));
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/scipy_integrate.py");
    let text = run(Command::new("python3").arg(script).args([
        "check",
        model.to_str().unwrap(),
        json.to_str().unwrap(),
        "--tol",
        "1e-6",
    ]));
    assert!(text.contains(" 0 failed"), "{text}");
}

#[test]
fn compare_reports_small_errors_for_a_fit_and_large_ones_for_a_distortion() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let time = d.join("time.json");
    // A long run so that the transient has decayed from the record.
    run(squeal()
        .args([
            "integrate",
            "--example",
            "hoffmann",
            "--set",
            "knl=5e9",
            "--mu",
            "0.21",
            "--t-end",
            "12",
            "--fixed-end",
        ])
        .args(["--rtol", "1e-9", "--json", time.to_str().unwrap(), "-q"]));
    let t: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&time).unwrap()).unwrap();
    let f0 = t["frequencies_hz"][0].as_f64().unwrap();
    let sig = &t["signals"];
    let dofs: Vec<usize> = serde_json::from_value(sig["dofs"].clone()).unwrap();
    let u: Vec<Vec<f64>> = serde_json::from_value(sig["u"].clone()).unwrap();
    let fs = sig["fs"].as_f64().unwrap();
    // Signals are stored in the order of `dofs` (pad normal 1, pad tangent 0).
    let mut by_dof = vec![Vec::new(); 2];
    for (i, &dof) in dofs.iter().enumerate() {
        by_dof[dof] = u[i].clone();
    }
    let coef = Coefficients::fit(&by_dof, fs, &[f0], 10);
    let write_hb = |c: &Coefficients, name: &str| {
        let v = serde_json::json!({ "converged": true, "mu": 0.21, "frequencies_hz": [f0], "coefficients": c, "wall_time_s": 0.01 });
        let p = d.join(name);
        std::fs::write(&p, serde_json::to_string(&v).unwrap()).unwrap();
        p
    };
    let good = write_hb(&coef, "hb.json");
    let cmp = d.join("cmp.json");
    let out = d.join("figs");
    run(squeal().args([
        "compare",
        good.to_str().unwrap(),
        time.to_str().unwrap(),
        "--json",
        cmp.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]));
    let c: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&cmp).unwrap()).unwrap();
    for key in ["peak", "rms", "peak_velocity", "rms_velocity"] {
        let e = c["max"][key].as_f64().unwrap();
        assert!(e < 0.01, "{key}: {e}");
    }
    assert!(c["frequencies"][0]["rel_error"].as_f64().unwrap() < 1e-6);
    assert!(out.join("compare_dof1.png").exists() && out.join("compare_dof0.svg").exists());
    // Every dynamic coefficient scaled by 1.1: RMS errors of 10 %.
    let mut bad = coef.clone();
    for r in 1..bad.k.len() {
        for x in bad.cos[r].iter_mut().chain(bad.sin[r].iter_mut()) {
            *x *= 1.1;
        }
    }
    let badp = write_hb(&bad, "bad.json");
    run(squeal().args([
        "compare",
        badp.to_str().unwrap(),
        time.to_str().unwrap(),
        "--json",
        cmp.to_str().unwrap(),
        "-q",
    ]));
    let c: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&cmp).unwrap()).unwrap();
    let e = c["max"]["rms"].as_f64().unwrap();
    assert!((e - 0.1).abs() < 0.01, "rms error {e}");
    // A non-converged solution is refused.
    let nc = d.join("nc.json");
    std::fs::write(
        &nc,
        std::fs::read_to_string(&good)
            .unwrap()
            .replace("\"converged\":true", "\"converged\":false"),
    )
    .unwrap();
    let o = squeal()
        .args(["compare", nc.to_str().unwrap(), time.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("converged"));
}
