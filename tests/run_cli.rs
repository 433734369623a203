//! `squeal run` on the two-mode model: the whole study writes report.html
//! with every figure it names, the tables and study.json; GCHBM and the time
//! integration agree on the fundamentals; a study killed mid-way and resumed
//! gives the uninterrupted result; an existing study is not overwritten.

mod common;
use common::squeal;
use squeal::study::{StepRequest, StudyFile};
use std::path::Path;

fn read(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn args(out: &Path) -> Vec<String> {
    [
        "run",
        "--example",
        "two-mode",
        "--sweep-mu",
        "0.14:0.26:0.04",
        "--nh-study",
        "2,3",
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn run(a: &[String]) -> (i32, String) {
    squeal(&a.iter().map(String::as_str).collect::<Vec<_>>())
}

/// study.json without what may differ between runs: wall times, the step
/// records (their order depends on the two threads) and resumed flags.
fn results(out: &Path) -> serde_json::Value {
    without_wall_times(read(&out.join("study.json")))
}

fn without_wall_times(mut v: serde_json::Value) -> serde_json::Value {
    let o = v.as_object_mut().unwrap();
    o.remove("wall_time_s");
    o.remove("steps");
    for key in ["agreement", "from_gchbm", "nh_study"] {
        for a in o[key].as_array_mut().unwrap() {
            let a = a.as_object_mut().unwrap();
            a.remove("gchbm_wall_s");
            a.remove("time_wall_s");
        }
    }
    v
}

#[test]
fn the_study_writes_its_report_and_resumes_after_a_kill() {
    use std::time::Duration;
    let dir = tempfile::tempdir().unwrap();
    let full = dir.path().join("full");
    let (code, text) = run(&args(&full));
    assert_eq!(code, 0, "{text}");

    // Every figure the page shows exists, as PNG and SVG, and the page shows
    // each kind the issue lists.
    let html = std::fs::read_to_string(full.join("report.html")).unwrap();
    let mut figures = 0;
    for part in html.split("src=\"").skip(1) {
        let png = &part[..part.find('"').unwrap()];
        assert!(full.join(png).exists(), "{png}");
        assert!(full.join(png.replace(".png", ".svg")).exists(), "{png} (svg)");
        figures += 1;
    }
    for needle in [
        "cea/coalescence.png",
        "sweep/sweep.png",
        "figures/propensity_ratio.png",
        "figures/convergence_case1.png",
        "case1/gchbm/limit_cycles.png",
        "case3/compare/compare_dof",
        "time/mu0.22/psd.png",
        "figures/nh_study.png",
        "nh/nh2/compare/compare_dof",
        "case2/compare_from_gchbm/compare_dof",
    ] {
        assert!(html.contains(needle), "report.html lacks {needle}");
    }
    assert!(figures >= 20, "{figures} figures");
    for t in [
        "paper.csv",
        "cases.csv",
        "nh_study.csv",
        "timing.csv",
        "propensity_ratio.csv",
        "from_gchbm.csv",
    ] {
        let text = std::fs::read_to_string(full.join("tables").join(t)).unwrap();
        assert!(text.lines().count() >= 2, "{t}");
    }

    // The cases: past the second Hopf point (0.1649), on the sweep grid.
    let s = read(&full.join("study.json"));
    let mu: Vec<f64> = s["cases"]["mu"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(mu, [0.18, 0.22, 0.26]);
    for a in s["agreement"].as_array().unwrap() {
        assert_eq!(a["converged"], true, "{a}");
        assert_eq!(a["p"], 2, "{a}");
        // The implicit integration at 96 steps per period shortens periods by
        // ≈ (2π/96)²/12 = 3.6e-4; the fundamentals agree well inside 1 %.
        let fe = a["frequency_error"].as_f64().unwrap();
        assert!(fe < 0.01, "{a}");
        assert!(a["start_iterations"].is_u64(), "{a}");
        assert!(a["unmatched_time_hz"].as_array().unwrap().is_empty(), "{a}");
        assert!(a["peak_error"].as_f64().unwrap().is_finite(), "{a}");
    }
    // Each case integrated again from its own solution: the two-mode
    // model's tori are stable (envelope spreads 0.1–0.9 %, no new line), so
    // the integration stays on each, with the same fundamentals.
    let from = s["from_gchbm"].as_array().unwrap();
    assert_eq!(from.len(), 3);
    for f in from {
        assert!(f["frequency_error"].as_f64().unwrap() < 0.01, "{f}");
        assert!(f["envelope_spread"].as_f64().unwrap() < 0.02, "{f}");
        assert_eq!(f["stays"], true, "{f}");
    }
    let nh: Vec<u64> = s["nh_study"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["nh"].as_u64().unwrap())
        .collect();
    assert_eq!(nh, [2, 3]);
    // Every integration runs to the end; the sweep and every solve judge
    // their tori too.
    let study = StudyFile::read(&full.join("study.json")).unwrap();
    let mut kinds = [0; 3];
    for st in &study.steps {
        match &st.request {
            StepRequest::Integrate { request, .. } => {
                assert!(request.fixed_end, "{st:?}");
                kinds[0] += 1;
            }
            StepRequest::Solve { request, .. } => {
                assert!(request.settings.torus_verdict, "{st:?}");
                kinds[1] += 1;
            }
            StepRequest::Sweep { request } => {
                assert!(request.settings.torus_verdict, "{st:?}");
                kinds[1] += 1;
            }
            _ => kinds[2] += 1,
        }
    }
    assert_eq!(kinds[..2], [6, 6], "{kinds:?}");
    // The numbers are those of the stored study of the same command: no
    // restructuring of the code may change them (only wall times may). One
    // record is held apart: the integration of the μ = 0.26 torus from the
    // equilibrium (50 s, through its growth) is sensitive to rounding, as
    // changing its step by 1e-9 relative moves its fundamentals by 4e-5. Its
    // verdicts are compared exactly and its fundamentals to 1e-4; every
    // other number to 1e-9.
    let stored = without_wall_times(read(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/two-mode-study.json"
    ))));
    let (mut now, mut stored) = (results(&full), stored);
    let (a, b) = (
        now["agreement"][2].as_object_mut().unwrap().clone(),
        stored["agreement"][2].as_object_mut().unwrap().clone(),
    );
    assert_eq!(a["mu"], 0.26);
    for key in ["pass", "converged", "p", "time_stationary"] {
        assert_eq!(a[key], b[key], "agreement[2].{key}");
    }
    let (fa, fb) = (a["time_hz"].as_array().unwrap(), b["time_hz"].as_array().unwrap());
    assert_eq!(fa.len(), fb.len());
    for (x, y) in fa.iter().zip(fb) {
        let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
        assert!((x - y).abs() <= 1e-4 * y, "agreement[2].time_hz: {x} vs {y}");
    }
    now["agreement"].as_array_mut().unwrap().remove(2);
    stored["agreement"].as_array_mut().unwrap().remove(2);
    common::assert_same_numbers(&now, &stored, "study.json");

    // An existing study is not overwritten.
    let (code, text) = run(&args(&full));
    assert_eq!(code, 2, "{text}");
    assert!(
        text.contains("already holds a study") && text.contains("--resume"),
        "{text}"
    );

    // Killed once the first case's GCHBM step has finished, then resumed.
    let killed = dir.path().join("killed");
    common::kill_when_exists(
        &args(&killed),
        &killed.join("steps/case1_gchbm.json"),
        Duration::from_secs(300),
    );
    assert!(!killed.join("report.html").exists(), "killed before the report");
    let (code, text) = run(&[args(&killed), vec!["--resume".into()]].concat());
    assert_eq!(code, 0, "{text}");
    let steps = read(&killed.join("study.json"))["steps"].clone();
    let resumed = steps
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["resumed"] == true)
        .count();
    assert!(
        resumed >= 3,
        "model, cea, sweep and case 1 came from the killed run: {resumed}"
    );
    assert_eq!(
        results(&killed),
        results(&full),
        "a resumed study differs from the uninterrupted one"
    );
}
