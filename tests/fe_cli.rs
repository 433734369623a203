//! `squeal model build` / `squeal model case` end to end: the files written, the
//! model read back, determinism, and bad input.

mod common;
use common::squeal;

const COARSE: [&str; 6] = [
    "--set",
    "mesh.disc_thickness=1",
    "--set",
    "mesh.pad_thickness=1",
    "--set",
    "mesh.disc_angular_coarsening=1.5",
];

fn build_into(dir: &std::path::Path, extra: &[&str]) -> String {
    let mut args = vec!["model", "build", "--out", dir.to_str().unwrap(), "--quiet"];
    args.extend(COARSE);
    args.extend(extra);
    let (code, text) = squeal(&args);
    assert_eq!(code, 0, "{text}");
    text
}

#[test]
fn build_writes_the_model_case_and_vtk_files_and_is_deterministic() {
    let t = tempfile::tempdir().unwrap();
    let a = t.path().join("a");
    build_into(&a, &["--vtk-modes", "2"]);
    for f in [
        "brake.toml",
        "brake_K.mtx",
        "brake_M.mtx",
        "case.toml",
        "build.json",
        "vtk/mesh.vtu",
        "vtk/real_mode_00.vtu",
        "vtk/real_mode_01.vtu",
        "vtk/complex_mode_01.vtu",
        "vtk/real_modes.pvd",
        "vtk/complex_modes.pvd",
    ] {
        assert!(a.join(f).is_file(), "missing {f}");
    }
    let vtu = std::fs::read_to_string(a.join("vtk/complex_mode_00.vtu")).unwrap();
    assert!(vtu.contains("Name=\"real\"") && vtu.contains("Name=\"imag\"") && vtu.contains("NumberOfCells"));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("build.json")).unwrap()).unwrap();
    assert_eq!(report["dofs"], 158);
    assert_eq!(report["nonlinear_dofs"], 54);
    let model = squeal::model::format::read_model(&a.join("brake.toml")).unwrap();
    assert_eq!(model.dofs(), 158);
    assert_eq!(model.contacts.len(), 9);
    let total: f64 = model.load.iter().map(|l| l.1).sum();
    assert!((total - 7000.0).abs() < 1e-9);
    let (code, text) = squeal(&["model", "info", a.join("brake.toml").to_str().unwrap()]);
    assert_eq!(code, 0, "{text}");
    assert!(!text.contains("[FAIL]"), "{text}");
    // Read back, it is the model built in memory: its labelled rows keep
    // their order (sorted by label instead, every matrix row had moved while
    // the contacts still named the old rows, and the statics failed).
    let sets: Vec<String> = COARSE.iter().skip(1).step_by(2).map(|s| s.to_string()).collect();
    let case = squeal::source::load_case(None, &sets).unwrap();
    let built = squeal::source::build_brake(&case, &mut |_| {}).unwrap().model;
    assert!(
        built.mass.to_dense() == model.mass.to_dense(),
        "the mass matrix read back differs"
    );
    assert!(
        built.stiffness.to_dense() == model.stiffness.to_dense(),
        "the stiffness matrix read back differs"
    );
    assert_eq!(built.contacts, model.contacts);
    assert_eq!(built.load, model.load);

    // The written case rebuilds the same model, byte for byte.
    let b = t.path().join("b");
    let (code, text) = squeal(&[
        "model",
        "build",
        a.join("case.toml").to_str().unwrap(),
        "--out",
        b.to_str().unwrap(),
        "--no-vtk",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{text}");
    for f in ["brake.toml", "brake_K.mtx", "brake_M.mtx"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f} differs"
        );
    }
}

#[test]
fn case_prints_every_field_and_parses_back() {
    let (code, text) = squeal(&["model", "case"]);
    assert_eq!(code, 0);
    for key in [
        "[disc]",
        "[pad]",
        "abutment_stiffness",
        "contact_fractions",
        "[damping]",
        "[mesh]",
    ] {
        assert!(text.contains(key), "{key} missing from\n{text}");
    }
    let body: String = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .collect::<Vec<_>>()
        .join("\n");
    let case = squeal::fe::brake_case::BrakeCase::parse(&body, &[]).unwrap();
    assert_eq!(case, squeal::fe::brake_case::BrakeCase::default());
}

#[test]
fn bad_cases_name_the_field_and_write_nothing() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("out");
    let o = out.to_str().unwrap();
    let bad_file = t.path().join("bad.toml");
    std::fs::write(&bad_file, "[disc]\nthickness = \"thick\"\n").unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["model", "build", "--out", o, "--set", "disc.thicknes=0.01"],
            "disc.thicknes",
        ),
        (
            vec!["model", "build", "--out", o, "--set", "pad.thickness=-0.006"],
            "pad.thickness",
        ),
        (
            vec![
                "model",
                "build",
                "--out",
                o,
                "--set",
                "pad.contact_fractions=[0.2,0.5,0.8]",
            ],
            "pad.contact_fractions",
        ),
        (
            vec!["model", "build", "--out", o, "--set", "disc.material.poisson=0.5"],
            "disc.material",
        ),
        (
            vec!["model", "build", "--out", o, "--set", "pad.outer_radius=0.2"],
            "pad",
        ),
        (
            vec!["model", "build", "--out", o, "--set", "mesh.pad_radial=0"],
            "mesh.pad_radial",
        ),
        (
            vec!["model", "build", "--out", o, "--set", "disc.modes"],
            "disc.modes",
        ),
        (
            vec!["model", "build", "/nonexistent/case.toml", "--out", o],
            "/nonexistent/case.toml",
        ),
        (
            vec!["model", "build", bad_file.to_str().unwrap(), "--out", o],
            "disc.thickness",
        ),
        (vec!["model", "build", "--out", o, "--mu=-1"], "--mu"),
    ];
    for (args, needle) in cases {
        let (code, text) = squeal(&args);
        assert_eq!(code, 2, "{args:?}: {text}");
        assert!(
            text.contains(needle),
            "{args:?}: message does not name `{needle}`: {text}"
        );
        assert!(!out.exists(), "{args:?} left {}", out.display());
    }
}
