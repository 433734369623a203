//! Bad input: each case exits with code 2, names the file and the
//! field, never panics and leaves no result file behind.

mod common;
use common::squeal;

use std::fs;
use std::path::{Path, PathBuf};

const GOOD_TOML: &str = r#"
[model]
name = "t"
dofs = 2
mass = "M.mtx"
stiffness = "K.mtx"
damping = "D.mtx"

[load]
dofs = [1]
values = [100.0]

[friction]
mu = 0.3

[[contact]]
pad_normal = 1
pad_tangent = 0
kl = 1.0e5
knl = 0.0
sliding = 1
"#;

const EYE: &str = "%%MatrixMarket matrix coordinate real symmetric\n2 2 2\n1 1 1.0\n2 2 1.0\n";
const K: &str = "%%MatrixMarket matrix coordinate real symmetric\n2 2 3\n1 1 1.3e5\n2 1 1.6e4\n2 2 1.7e4\n";
const D: &str = "%%MatrixMarket matrix coordinate real general\n2 2 2\n1 1 2.0\n2 2 2.0\n";

struct Case {
    dir: tempfile::TempDir,
}

impl Case {
    /// A model folder with the good files, then `edit` applied to (toml, M, K, D).
    fn new(edit: impl FnOnce(&mut String, &mut String, &mut String, &mut String)) -> Self {
        let (mut t, mut m, mut k, mut d) = (
            GOOD_TOML.to_string(),
            EYE.to_string(),
            K.to_string(),
            D.to_string(),
        );
        edit(&mut t, &mut m, &mut k, &mut d);
        let dir = tempfile::tempdir().unwrap();
        fs::write(dir.path().join("model.toml"), t).unwrap();
        fs::write(dir.path().join("M.mtx"), m).unwrap();
        fs::write(dir.path().join("K.mtx"), k).unwrap();
        fs::write(dir.path().join("D.mtx"), d).unwrap();
        Case { dir }
    }
    fn model(&self) -> PathBuf {
        self.dir.path().join("model.toml")
    }
}

/// Runs `squeal stability MODEL --out OUT` and asserts exit 2, the phrases in
/// the message, and that OUT holds no file.
fn expect_rejected(model: &Path, extra: &[&str], phrases: &[&str]) {
    let out = tempfile::tempdir().unwrap();
    let outdir = out.path().join("results");
    let mut args = vec![
        "stability",
        model.to_str().unwrap(),
        "--mu",
        "0:0.5:0.1",
        "--out",
        outdir.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let (code, err) = squeal(&args);
    assert_eq!(code, 2, "exit code for {phrases:?}: {err}");
    for p in phrases {
        assert!(err.contains(p), "message lacks `{p}`:\n{err}");
    }
    let left = if outdir.exists() {
        fs::read_dir(&outdir).unwrap().count()
    } else {
        0
    };
    assert_eq!(left, 0, "result files were left in {}", outdir.display());
    // `model info` rejects it the same way.
    if extra.is_empty() {
        let (code, _) = squeal(&["model", "info", model.to_str().unwrap()]);
        assert_eq!(code, 2);
    }
}

#[test]
fn good_model_is_accepted() {
    let c = Case::new(|_, _, _, _| {});
    let out = tempfile::tempdir().unwrap();
    let (code, err) = squeal(&[
        "stability",
        c.model().to_str().unwrap(),
        "--mu",
        "0:0.5:0.1",
        "--out",
        out.path().to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.path().join("stability.json").exists());
}

#[test]
fn missing_model_file() {
    expect_rejected(
        Path::new("/nonexistent/model.toml"),
        &[],
        &["/nonexistent/model.toml", "cannot read model file"],
    );
}

#[test]
fn toml_syntax_error() {
    let c = Case::new(|t, _, _, _| *t = t.replace("dofs = 2", "dofs = = 2"));
    expect_rejected(&c.model(), &[], &["model.toml", "line 4"]);
}

#[test]
fn missing_field() {
    let c = Case::new(|t, _, _, _| *t = t.replace("stiffness = \"K.mtx\"\n", ""));
    expect_rejected(&c.model(), &[], &["model.toml", "stiffness"]);
}

#[test]
fn unknown_field_is_a_typo() {
    let c = Case::new(|t, _, _, _| *t = t.replace("stiffness =", "stifness ="));
    expect_rejected(&c.model(), &[], &["model.toml", "stifness"]);
}

#[test]
fn zero_dofs() {
    let c = Case::new(|t, _, _, _| *t = t.replace("dofs = 2", "dofs = 0"));
    expect_rejected(&c.model(), &[], &["model.toml", "model.dofs"]);
}

#[test]
fn missing_matrix_file() {
    let c = Case::new(|t, _, _, _| *t = t.replace("\"M.mtx\"", "\"Mass.mtx\""));
    expect_rejected(&c.model(), &[], &["model.toml", "model.mass", "Mass.mtx"]);
}

#[test]
fn wrong_matrix_size() {
    let c = Case::new(|_, m, _, _| {
        *m = "%%MatrixMarket matrix coordinate real symmetric\n3 3 3\n1 1 1\n2 2 1\n3 3 1\n".into()
    });
    expect_rejected(&c.model(), &[], &["M.mtx", "3×3", "dofs = 2"]);
}

#[test]
fn non_numeric_matrix_entry() {
    let c = Case::new(|_, _, k, _| *k = k.replace("1.6e4", "1.6e4x"));
    expect_rejected(&c.model(), &[], &["K.mtx", "line 4"]);
}

#[test]
fn nan_matrix_entry() {
    let c = Case::new(|_, _, k, _| *k = k.replace("1.7e4", "nan"));
    expect_rejected(&c.model(), &[], &["K.mtx", "line 5"]);
}

#[test]
fn non_symmetric_mass() {
    let c = Case::new(|_, m, _, _| {
        *m = "%%MatrixMarket matrix coordinate real general\n2 2 3\n1 1 1.0\n2 2 1.0\n1 2 0.5\n".into()
    });
    expect_rejected(&c.model(), &[], &["M.mtx", "model.mass", "symmetric"]);
}

#[test]
fn indefinite_mass() {
    let c = Case::new(|_, m, _, _| {
        *m = "%%MatrixMarket matrix coordinate real symmetric\n2 2 2\n1 1 1.0\n2 2 -1.0\n".into()
    });
    expect_rejected(&c.model(), &[], &["M.mtx", "model.mass", "indefinite"]);
}

#[test]
fn dof_out_of_range() {
    let c = Case::new(|t, _, _, _| *t = t.replace("pad_normal = 1", "pad_normal = 7"));
    expect_rejected(
        &c.model(),
        &[],
        &["model.toml", "contact[0].pad_normal", "out of range"],
    );
}

#[test]
fn negative_dof() {
    let c = Case::new(|t, _, _, _| *t = t.replace("dofs = [1]", "dofs = [-1]"));
    expect_rejected(&c.model(), &[], &["model.toml", "load.dofs[0]", "out of range"]);
}

#[test]
fn dof_repeated_in_contact() {
    let c = Case::new(|t, _, _, _| *t = t.replace("pad_tangent = 0", "pad_tangent = 1"));
    expect_rejected(&c.model(), &[], &["model.toml", "contact[0]", "twice"]);
}

#[test]
fn negative_mu_in_file() {
    let c = Case::new(|t, _, _, _| *t = t.replace("mu = 0.3", "mu = -0.3"));
    expect_rejected(&c.model(), &[], &["model.toml", "friction.mu", "negative"]);
}

#[test]
fn negative_contact_stiffness() {
    let c = Case::new(|t, _, _, _| *t = t.replace("kl = 1.0e5", "kl = -1.0e5"));
    expect_rejected(&c.model(), &[], &["model.toml", "contact[0].kl"]);
}

#[test]
fn bad_sliding_sign() {
    let c = Case::new(|t, _, _, _| *t = t.replace("sliding = 1", "sliding = 0.5"));
    expect_rejected(&c.model(), &[], &["model.toml", "contact[0].sliding", "+1 or -1"]);
}

#[test]
fn infinite_load() {
    let c = Case::new(|t, _, _, _| *t = t.replace("values = [100.0]", "values = [inf]"));
    expect_rejected(&c.model(), &[], &["model.toml", "load.values[0]", "finite"]);
}

#[test]
fn load_length_mismatch() {
    let c = Case::new(|t, _, _, _| *t = t.replace("values = [100.0]", "values = [100.0, 3.0]"));
    expect_rejected(&c.model(), &[], &["model.toml", "load.values"]);
}

#[test]
fn both_damping_forms() {
    let c = Case::new(|t, _, _, _| {
        *t = t.replace(
            "damping = \"D.mtx\"",
            "damping = \"D.mtx\"\nrayleigh = { alpha = 0.0, beta = 1.0 }",
        )
    });
    expect_rejected(&c.model(), &[], &["model.toml", "model.damping", "both"]);
}

#[test]
fn no_damping() {
    let c = Case::new(|t, _, _, _| *t = t.replace("damping = \"D.mtx\"\n", ""));
    expect_rejected(&c.model(), &[], &["model.toml", "model.damping", "rayleigh"]);
}

#[test]
fn nonlinear_dofs_missing_a_contact_dof() {
    let c = Case::new(|t, _, _, _| t.push_str("\n[nonlinear]\ndofs = [1]\n"));
    expect_rejected(&c.model(), &[], &["model.toml", "nonlinear.dofs", "dof 0"]);
}

#[test]
fn unsupported_matrix_market_kind() {
    let c = Case::new(|_, _, _, d| *d = d.replace("real general", "complex general"));
    expect_rejected(&c.model(), &[], &["D.mtx", "complex"]);
}

#[test]
fn bad_mu_grid() {
    let c = Case::new(|_, _, _, _| {});
    for (grid, phrase) in [
        ("1:0:0.1", "STOP is below START"),
        ("a:b:c", "not numbers"),
        ("-0.1:0.5:0.1", "≥ 0"),
        ("0:1:0", "STEP must be positive"),
    ] {
        let out = tempfile::tempdir().unwrap();
        let (code, err) = squeal(&[
            "stability",
            c.model().to_str().unwrap(),
            "--mu",
            grid,
            "--out",
            out.path().to_str().unwrap(),
        ]);
        assert_eq!(code, 2, "{grid}: {err}");
        assert!(err.contains("--mu") && err.contains(phrase), "{grid}: {err}");
        assert_eq!(fs::read_dir(out.path()).unwrap().count(), 0);
    }
}

#[test]
fn unknown_example_and_parameter() {
    let (code, err) = squeal(&["stability", "--example", "nope"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("unknown example `nope`") && err.contains("hoffmann"),
        "{err}"
    );
    let (code, err) = squeal(&["stability", "--example", "hoffmann", "--set", "k9=1"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("--set k9=1") && err.contains("unknown parameter"),
        "{err}"
    );
    let (code, err) = squeal(&["stability", "--example", "hoffmann", "--set", "m=-1"]);
    assert_eq!(code, 2);
    assert!(err.contains("mass positive definite"), "{err}");
}

#[test]
fn integrate_and_compare_reject_bad_options() {
    let out = tempfile::tempdir().unwrap();
    let o = out.path().to_str().unwrap();
    for (args, phrase) in [
        (
            vec!["integrate", "--example", "hoffmann", "--mu=-1", "--out", o],
            "--mu -1",
        ),
        (
            vec!["integrate", "--example", "hoffmann", "--dofs", "9", "--out", o],
            "--dofs: dof 9 is out of range",
        ),
        (
            vec!["integrate", "--example", "hoffmann", "--t-end", "0", "--out", o],
            "--t-end 0",
        ),
        (
            vec!["integrate", "--example", "hoffmann", "--rho-inf", "2", "--out", o],
            "--rho-inf 2",
        ),
    ] {
        let (code, err) = squeal(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(phrase), "{args:?}: {err}");
        assert_eq!(fs::read_dir(out.path()).unwrap().count(), 0);
    }
    let junk = out.path().join("junk.json");
    fs::write(&junk, "{\"converged\": true}").unwrap();
    let (code, err) = squeal(&["compare", junk.to_str().unwrap(), "/nonexistent/time.json"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("junk.json") && err.contains("not a solve result"),
        "{err}"
    );
    fs::remove_file(&junk).unwrap();
}

/// More malformed files, each (edit, phrases the message must hold).
#[test]
fn more_malformed_files_are_rejected_with_file_and_field() {
    type Edit = fn(&mut String, &mut String, &mut String, &mut String);
    let cases: [(&str, Edit, &[&str]); 12] = [
        (
            "inf entry",
            |_, _, k, _| *k = k.replace("1.7e4", "inf"),
            &["K.mtx", "line 5", "not a finite number"],
        ),
        (
            "empty matrix file",
            |_, m, _, _| m.clear(),
            &["M.mtx", "the file is empty", "model.mass"],
        ),
        (
            "no Matrix Market banner",
            |_, m, _, _| *m = m.replace("%%MatrixMarket matrix coordinate real symmetric\n", ""),
            &["M.mtx", "line 1", "banner"],
        ),
        (
            "entry index out of range",
            |_, m, _, _| *m = m.replace("2 2 1.0", "3 1 1.0"),
            &["M.mtx", "line 4", "row index `3` is out of range"],
        ),
        (
            "fewer entries than declared",
            |_, m, _, _| *m = m.replace("2 2 2\n", "2 2 3\n"),
            &["M.mtx", "declares 3 value(s)"],
        ),
        (
            "μ is not a number",
            |t, _, _, _| *t = t.replace("mu = 0.3", "mu = \"high\""),
            &["model.toml", "line 14", "expected f64"],
        ),
        (
            "a value beyond the floating-point range",
            |t, _, _, _| *t = t.replace("kl = 1.0e5", "kl = 1.0e400"),
            &["model.toml", "line 19", "overflowed"],
        ),
        (
            "sliding direction 0",
            |t, _, _, _| *t = t.replace("sliding = 1", "sliding = 0"),
            &["model.toml", "contact[0].sliding", "+1 or -1"],
        ),
        (
            "zero contact stiffness",
            |t, _, _, _| *t = t.replace("kl = 1.0e5", "kl = 0.0"),
            &["model.toml", "contact[0].kl", "must be positive"],
        ),
        (
            "softening cubic term",
            |t, _, _, _| *t = t.replace("knl = 0.0", "knl = -1.0e9"),
            &["model.toml", "contact[0].knl", "≥ 0"],
        ),
        (
            "fractional dof count",
            |t, _, _, _| *t = t.replace("dofs = 2", "dofs = 2.5"),
            &["model.toml", "line 4", "expected i64"],
        ),
        (
            "singular mass (a massless dof)",
            |_, m, _, _| *m = "%%MatrixMarket matrix coordinate real symmetric\n2 2 1\n1 1 1.0\n".into(),
            &["M.mtx", "model.mass", "singular or indefinite"],
        ),
    ];
    for (name, edit, phrases) in cases {
        let c = Case::new(edit);
        eprintln!("case: {name}");
        expect_rejected(&c.model(), &[], phrases);
    }
}

/// Case files, the study command and the solver's options: exit 2, the file
/// or option named with the fix, and no output left behind.
#[test]
fn case_files_study_and_solver_options_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let case = |name: &str, text: &str| -> String {
        let p = d.join(name);
        fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let unknown = case("unknown.toml", "[disc]\nthicknes = 0.012\n");
    let negative = case("negative.toml", "[disc]\nthickness = -0.012\n");
    let text = case("text.toml", "[disc]\nthickness = \"thick\"\n");
    let syntax = case("syntax.toml", "[disc\nthickness = 0.012\n");
    let junk = case("junk.json", "{\"frequencies_hz\": [1.0]}");
    // A solution that did not converge, as `squeal solve` writes it.
    let failed = d.join("failed.json").to_str().unwrap().to_string();
    let (code, _) = squeal(&[
        "solve",
        "--example",
        "two-mode",
        "--mu",
        "0.3",
        "--max-iterations",
        "1",
        "--no-amplitude-control",
        "--json",
        &failed,
        "-q",
    ]);
    assert_eq!(code, 3, "one iteration does not converge");
    let out = d.join("out");
    let o = out.to_str().unwrap();
    let two = ["--example", "two-mode"];
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec!["model", "build", &unknown, "--out", o],
            vec!["unknown.toml", "thicknes"],
        ),
        (
            vec!["model", "build", &negative, "--out", o],
            vec!["negative.toml", "disc.thickness"],
        ),
        (
            vec!["model", "build", &text, "--out", o],
            vec!["text.toml", "thickness"],
        ),
        (vec!["model", "build", &syntax, "--out", o], vec!["syntax.toml"]),
        (
            vec!["model", "build", "/nonexistent/case.toml", "--out", o],
            vec!["/nonexistent/case.toml"],
        ),
        (
            vec!["model", "build", "--set", "pad.arc_deg=abc", "--out", o],
            vec!["pad.arc_deg"],
        ),
        (
            [&["solve"], &two[..], &["--nh", "0", "--out", o]].concat(),
            vec!["--nh 0", "at least 1"],
        ),
        (
            [&["solve"], &two[..], &["--modes", "5", "--mu", "0.3", "--out", o]].concat(),
            vec!["--modes 5", "unstable mode"],
        ),
        (
            [&["solve"], &two[..], &["--modes", "many", "--out", o]].concat(),
            vec!["--modes many"],
        ),
        (
            [
                &["solve"],
                &two[..],
                &["--warm", &junk, "--mu", "0.3", "--out", o],
            ]
            .concat(),
            vec!["junk.json", "solution file"],
        ),
        (
            [
                &["solve"],
                &two[..],
                &["--warm", &failed, "--mu", "0.3", "--out", o],
            ]
            .concat(),
            vec!["failed.json", "converged"],
        ),
        (
            [&["solve"], &two[..], &["--from-fit", &junk, "--out", o]].concat(),
            vec!["junk.json", "solution file"],
        ),
        (
            [
                &["solve"],
                &two[..],
                &["--from-fit", "/nonexistent/fit.json", "--out", o],
            ]
            .concat(),
            vec!["/nonexistent/fit.json", "cannot read"],
        ),
        (
            [&["integrate"], &two[..], &["--fit-nh", "0", "--out", o]].concat(),
            vec!["--fit-nh 0"],
        ),
        (
            [&["run"], &two[..], &["--cases", "0.1,0.2", "--out", o]].concat(),
            vec!["--cases", "three"],
        ),
        (
            [&["run"], &two[..], &["--nh", "0", "--out", o]].concat(),
            vec!["--nh"],
        ),
        (
            [&["run"], &two[..], &["--condense", "all", "--out", o]].concat(),
            vec!["--condense all"],
        ),
        (
            [&["run"], &two[..], &["--steps-per-period", "0", "--out", o]].concat(),
            vec!["--steps-per-period"],
        ),
    ];
    for (args, phrases) in &cases {
        let (code, err) = squeal(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        for p in phrases {
            assert!(err.contains(p), "{args:?}: message lacks `{p}`:\n{err}");
        }
        let left = if out.exists() {
            fs::read_dir(&out).unwrap().count()
        } else {
            0
        };
        assert_eq!(left, 0, "{args:?} left files in {o}");
    }
}
