//! Hopf points and eigenvalues of `squeal stability` against an independent
//! numpy/scipy computation (`tests/python/independent_cea.py`) on exported
//! models: 1e-4 in μ, 1e-4 relative in frequency. Needs python3 with numpy and
//! scipy (`.ci/run` installs them).

mod common;
use common::{run, squeal_cmd};

use std::path::Path;
use std::process::Command;

fn cross_check(example: &str, set: &[&str], grid: &str) {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut args = vec!["model", "example", example, "--out", d.to_str().unwrap()];
    for s in set {
        args.extend(["--set", s]);
    }
    run(squeal_cmd().args(&args));
    let model = d.join(format!("{example}.toml"));
    let json = d.join("stability.json");
    run(squeal_cmd().args([
        "stability",
        model.to_str().unwrap(),
        "--mu",
        grid,
        "--json",
        json.to_str().unwrap(),
        "-q",
    ]));
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/independent_cea.py");
    let text = run(Command::new("python3").arg(script).arg(&model).arg(&json));
    assert!(text.contains(" 0 failed"), "{text}");
}

#[test]
fn two_mode_model_agrees_with_numpy() {
    cross_check("two-mode", &[], "0:1:0.02");
}

#[test]
fn damped_nonlinear_hoffmann_agrees_with_numpy() {
    cross_check(
        "hoffmann",
        &[
            "k1=8.7e4",
            "k3=1.3e5",
            "alpha1=27",
            "c=3.3",
            "knl=4e9",
            "load=250",
        ],
        "0:1.2:0.05",
    );
}
