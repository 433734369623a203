//! Every importer against the canonical model: the lumped examples and the
//! built-in brake are written in every format and variant by the small writers
//! of `crates/squeal-import/tests/writers`, with contacts, load and nonlinear
//! dofs named by (node, direction) label, and read back through a model file.
//! The imported model must be the same model: matrices to 1e-12 relative
//! (bit-identical where the format keeps every digit, to the format's own
//! precision where it does not), contacts on the same dofs, Hopf points to
//! 1e-9, and one steady state to solver tolerance.

#[path = "../crates/squeal-import/tests/writers/mod.rs"]
mod writers;

use std::fmt::Write as _;
use std::path::Path;
use std::sync::OnceLock;

use faer::Mat;
use squeal::import::DofLabel;
use squeal::model::Model;
use writers::Written;

/// One format and variant, as a writer of `writers` writes it.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Variant {
    AbaqusMatrixInput,
    AbaqusCoordinate,
    DmigSmall,
    DmigLarge,
    DmigFree,
    DmigLargeSingle,
    Op4Double,
    Op4Single,
    Op4Sparse,
    HarwellBoeing,
    MatrixMarket,
    NpzCsr,
    NpzCsc,
    NpzCoo,
}

const ALL: [Variant; 14] = [
    Variant::AbaqusMatrixInput,
    Variant::AbaqusCoordinate,
    Variant::DmigSmall,
    Variant::DmigLarge,
    Variant::DmigFree,
    Variant::DmigLargeSingle,
    Variant::Op4Double,
    Variant::Op4Single,
    Variant::Op4Sparse,
    Variant::HarwellBoeing,
    Variant::MatrixMarket,
    Variant::NpzCsr,
    Variant::NpzCsc,
    Variant::NpzCoo,
];

impl Variant {
    /// Relative precision of the values the format keeps (0: every bit).
    fn precision(self) -> f64 {
        match self {
            // 8-character fields: 5 or 6 significant digits.
            Variant::DmigSmall => 1e-4,
            // 16-character fields: 11 significant digits or more.
            Variant::DmigLarge => 5e-11,
            // single precision
            Variant::DmigLargeSingle | Variant::Op4Single => 1e-6,
            _ => 0.0,
        }
    }

    /// Whether the format carries its labels (else a label file is written).
    fn labelled(self) -> bool {
        matches!(
            self,
            Variant::AbaqusMatrixInput
                | Variant::DmigSmall
                | Variant::DmigLarge
                | Variant::DmigFree
                | Variant::DmigLargeSingle
        )
    }
}

/// The labels a model's dofs get in the files of variant `v`: its own, or three
/// directions per node; Nastran has no internal nodes, so there the
/// generalized dofs (negative nodes) are scalar points 900 000 + |node|.
fn labels_of(model: &Model, v: Variant) -> Vec<DofLabel> {
    let own = model.labels.clone().unwrap_or_else(|| {
        (0..model.dofs())
            .map(|r| DofLabel::new(r as i64 / 3 + 1, r as u32 % 3 + 1))
            .collect()
    });
    let nastran = matches!(
        v,
        Variant::DmigSmall | Variant::DmigLarge | Variant::DmigFree | Variant::DmigLargeSingle
    );
    own.into_iter()
        .map(|l| {
            if nastran && l.node < 0 {
                DofLabel::new(900_000 - l.node, 0)
            } else {
                l
            }
        })
        .collect()
}

fn entries(m: &Mat<f64>) -> Vec<(usize, usize, f64)> {
    let mut e = Vec::new();
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            if m[(i, j)] != 0.0 {
                e.push((i, j, m[(i, j)]));
            }
        }
    }
    e
}

fn is_symmetric(m: &Mat<f64>) -> bool {
    (0..m.nrows()).all(|i| (0..i).all(|j| m[(i, j)] == m[(j, i)]))
}

/// Writes matrix `m` as `stem` in variant `v` into `dir`; returns its TOML value.
fn write_matrix(dir: &Path, stem: &str, v: Variant, m: &Mat<f64>, labels: &[DofLabel]) -> String {
    use writers::{abaqus, harwell_boeing, nastran_dmig as dmig, npz, op4};
    let e = entries(m);
    let w = Written {
        size: m.nrows(),
        entries: &e,
        labels,
        symmetric: is_symmetric(m),
    };
    let name = format!("{}AAX", &stem[..1]);
    let (file, text, format): (String, Vec<u8>, String) = match v {
        Variant::AbaqusMatrixInput => (
            format!("{stem}.mtx"),
            abaqus::write(&w, abaqus::Variant::MatrixInput).into(),
            "abaqus".into(),
        ),
        Variant::AbaqusCoordinate => (
            format!("{stem}.mtx"),
            abaqus::write(&w, abaqus::Variant::Coordinate).into(),
            "abaqus".into(),
        ),
        Variant::DmigSmall | Variant::DmigLarge | Variant::DmigFree | Variant::DmigLargeSingle => {
            let (field, precision) = match v {
                Variant::DmigSmall => (dmig::Field::Small, dmig::Precision::Double),
                Variant::DmigLarge => (dmig::Field::Large, dmig::Precision::Double),
                Variant::DmigFree => (dmig::Field::Free, dmig::Precision::Double),
                _ => (dmig::Field::Large, dmig::Precision::Single),
            };
            let t = dmig::write(&w, &name, field, precision);
            (
                format!("{stem}.pch"),
                t.into(),
                format!("nastran-dmig\", name = \"{name}"),
            )
        }
        Variant::Op4Double => (
            format!("{stem}.op4"),
            op4::write(&w, &name, op4::Precision::Double).into(),
            "op4".into(),
        ),
        Variant::Op4Single => (
            format!("{stem}.op4"),
            op4::write(&w, &name, op4::Precision::Single).into(),
            "op4".into(),
        ),
        Variant::Op4Sparse => (
            format!("{stem}.op4"),
            op4::write_sparse(&w, &name, op4::Precision::Double, true).into(),
            format!("op4\", name = \"{name}"),
        ),
        Variant::HarwellBoeing => (
            format!("{stem}.matrix"),
            harwell_boeing::write(&w).into(),
            "harwell-boeing".into(),
        ),
        Variant::MatrixMarket => {
            let mut b = Vec::new();
            squeal::model::matrix_market::write_matrix_market(
                &mut b,
                m.as_ref(),
                squeal::model::matrix_market::Layout::Coordinate,
                w.symmetric,
            )
            .unwrap();
            (format!("{stem}.mtx"), b, "matrix-market".into())
        }
        Variant::NpzCsr => (
            format!("{stem}.npz"),
            npz::write(&w, npz::Kind::Csr, true),
            "npz".into(),
        ),
        Variant::NpzCsc => (
            format!("{stem}.npz"),
            npz::write(&w, npz::Kind::Csc, false),
            "npz".into(),
        ),
        Variant::NpzCoo => (
            format!("{stem}.npz"),
            npz::write(&w, npz::Kind::Coo, true),
            "npz".into(),
        ),
    };
    std::fs::write(dir.join(&file), text).unwrap();
    let mut value = format!("{{ file = \"{file}\", format = \"{format}\"");
    if !v.labelled() {
        let label_file = format!("{stem}_labels.txt");
        std::fs::write(dir.join(&label_file), label_text(v, labels)).unwrap();
        write!(value, ", labels = \"{label_file}\"").unwrap();
    }
    value.push_str(" }");
    value
}

/// A label file: Ansys's mapping file beside a Harwell–Boeing matrix, squeal's CSV otherwise.
fn label_text(v: Variant, labels: &[DofLabel]) -> String {
    if v != Variant::HarwellBoeing || labels.iter().any(|l| l.dof == 0 || l.dof > 6) {
        return squeal::import::labels::write_csv(labels);
    }
    const DIRECTIONS: [&str; 6] = ["UX", "UY", "UZ", "ROTX", "ROTY", "ROTZ"];
    let mut s = String::from("Matrix Eqn   Node   DOF\n");
    for (i, l) in labels.iter().enumerate() {
        writeln!(
            s,
            "{:>10} {:>8} {:>6}",
            i + 1,
            l.node,
            DIRECTIONS[l.dof as usize - 1]
        )
        .unwrap();
    }
    s
}

fn label(l: DofLabel) -> String {
    format!("{{ node = {}, dof = {} }}", l.node, l.dof)
}

/// Writes `model` in variant `v` with every dof named by label; returns the model file.
fn write_model(dir: &Path, model: &Model, v: Variant) -> std::path::PathBuf {
    let labels = labels_of(model, v);
    let at = |d: usize| label(labels[d]);
    let mut t = String::new();
    writeln!(t, "[model]\nname = \"{}\"", model.name).unwrap();
    writeln!(
        t,
        "mass = {}",
        write_matrix(dir, "MASS", v, &model.mass.to_dense(), &labels)
    )
    .unwrap();
    writeln!(
        t,
        "stiffness = {}",
        write_matrix(dir, "KSTIF", v, &model.stiffness.to_dense(), &labels)
    )
    .unwrap();
    writeln!(
        t,
        "damping = {}",
        write_matrix(dir, "BDAMP", v, &model.damping_matrix(), &labels)
    )
    .unwrap();
    if !model.load.is_empty() {
        let dofs: Vec<String> = model.load.iter().map(|l| at(l.0)).collect();
        let values: Vec<String> = model.load.iter().map(|l| format!("{:?}", l.1)).collect();
        writeln!(
            t,
            "[load]\ndofs = [{}]\nvalues = [{}]",
            dofs.join(", "),
            values.join(", ")
        )
        .unwrap();
    }
    writeln!(t, "[friction]\nmu = {:?}", model.mu).unwrap();
    for c in &model.contacts {
        writeln!(
            t,
            "[[contact]]\npad_normal = {}\npad_tangent = {}",
            at(c.pad_normal),
            at(c.pad_tangent)
        )
        .unwrap();
        if let (Some(n), Some(tg)) = (c.disc_normal, c.disc_tangent) {
            writeln!(t, "disc_normal = {}\ndisc_tangent = {}", at(n), at(tg)).unwrap();
        }
        writeln!(
            t,
            "kl = {:?}\nknl = {:?}\nsliding = {:?}\ngap = {:?}",
            c.kl, c.knl, c.sliding, c.gap
        )
        .unwrap();
    }
    if let Some(nl) = &model.nonlinear_dofs {
        let dofs: Vec<String> = nl.iter().map(|&d| at(d)).collect();
        writeln!(t, "[nonlinear]\ndofs = [{}]", dofs.join(", ")).unwrap();
    }
    let path = dir.join("model.toml");
    std::fs::write(&path, t).unwrap();
    path
}

/// The row of the original model that each row of the imported one is.
fn rows_in_original(original: &Model, imported: &Model, v: Variant) -> Vec<usize> {
    let labels = labels_of(original, v);
    let got = imported
        .labels
        .as_ref()
        .expect("an imported model keeps its labels");
    got.iter()
        .map(|l| {
            labels
                .iter()
                .position(|m| m == l)
                .expect("an imported label is one of the original's")
        })
        .collect()
}

fn max_relative_difference(a: &Mat<f64>, b: &Mat<f64>, perm: &[usize]) -> f64 {
    let scale = (0..b.nrows())
        .flat_map(|i| (0..b.ncols()).map(move |j| (i, j)))
        .map(|(i, j)| b[(i, j)].abs())
        .fold(0.0, f64::max);
    let mut worst = 0.0f64;
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            let e = (a[(i, j)] - b[(perm[i], perm[j])]).abs() / scale;
            worst = worst.max(e);
        }
    }
    worst
}

/// Imports `model` written in `v` and checks it is the same model; returns the import.
fn check_import(model: &Model, v: Variant) -> Model {
    let dir = tempfile::tempdir().unwrap();
    let path = write_model(dir.path(), model, v);
    let imported = Model::read(&path).unwrap_or_else(|e| panic!("{v:?}: {e}"));
    assert_eq!(imported.dofs(), model.dofs(), "{v:?}");
    let perm = rows_in_original(model, &imported, v);
    let bound = v.precision().max(1e-12);
    let damping = model.damping_matrix();
    for (name, a, b) in [
        ("mass", imported.mass.to_dense(), model.mass.to_dense()),
        (
            "stiffness",
            imported.stiffness.to_dense(),
            model.stiffness.to_dense(),
        ),
        ("damping", imported.damping_matrix(), damping.clone()),
    ] {
        let e = max_relative_difference(&a, &b, &perm);
        assert!(e <= bound, "{v:?} {name}: relative difference {e:e} > {bound:e}");
        if v.precision() == 0.0 {
            assert_eq!(e, 0.0, "{v:?} {name}: a lossless format gives every bit back");
        }
    }
    assert_eq!(imported.contacts.len(), model.contacts.len());
    for (c, o) in imported.contacts.iter().zip(&model.contacts) {
        assert_eq!(perm[c.pad_normal], o.pad_normal, "{v:?}");
        assert_eq!(perm[c.pad_tangent], o.pad_tangent, "{v:?}");
        assert_eq!(c.disc_normal.map(|d| perm[d]), o.disc_normal, "{v:?}");
        assert_eq!(c.disc_tangent.map(|d| perm[d]), o.disc_tangent, "{v:?}");
        assert_eq!((c.kl, c.knl, c.sliding, c.gap), (o.kl, o.knl, o.sliding, o.gap));
    }
    let load: Vec<(usize, f64)> = imported.load.iter().map(|&(d, f)| (perm[d], f)).collect();
    assert_eq!(load, model.load, "{v:?}");
    let nl: Option<Vec<usize>> = imported
        .nonlinear_dofs
        .as_ref()
        .map(|d| d.iter().map(|&r| perm[r]).collect());
    assert_eq!(nl, model.nonlinear_dofs, "{v:?}");
    imported
}

fn hopf_points(model: &Model, grid: &str) -> Vec<(f64, f64)> {
    let grid = squeal::grid::parse_grid(grid).unwrap();
    let cea =
        squeal::stability::sweep(model, &squeal::stability::SweepOptions::new(grid), &mut |_, _| {}).unwrap();
    cea.hopf.iter().map(|h| (h.mu, h.frequency_hz)).collect()
}

fn assert_same_hopf(a: &[(f64, f64)], b: &[(f64, f64)], what: &str) {
    assert!(!b.is_empty(), "{what}: the original has Hopf points");
    assert_eq!(a.len(), b.len(), "{what}: {a:?} vs {b:?}");
    for (x, y) in a.iter().zip(b) {
        assert!(
            (x.0 - y.0).abs() <= 1e-9 * y.0.abs().max(1.0),
            "{what}: μ {} vs {}",
            x.0,
            y.0
        );
        assert!(
            (x.1 - y.1).abs() <= 1e-9 * y.1,
            "{what}: {} Hz vs {} Hz",
            x.1,
            y.1
        );
    }
}

fn brake() -> &'static Model {
    static BRAKE: OnceLock<Model> = OnceLock::new();
    BRAKE.get_or_init(|| {
        let case = squeal::fe::brake_case::BrakeCase::default();
        squeal::fe::brake::build(&case, &mut |_| {}).unwrap().model
    })
}

#[test]
fn the_lumped_examples_import_in_every_format_to_the_same_model_and_hopf_points() {
    for model in [
        squeal::model::examples::HoffmannParams::default().model(),
        squeal::model::examples::two_mode(),
    ] {
        let reference = hopf_points(&model, "0:1:0.02");
        for v in ALL {
            let imported = check_import(&model, v);
            if v.precision() <= 1e-14 {
                assert_same_hopf(
                    &hopf_points(&imported, "0:1:0.02"),
                    &reference,
                    &format!("{} {v:?}", model.name),
                );
            }
        }
    }
}

#[test]
fn the_brake_imports_in_every_format_to_the_same_model() {
    let model = brake();
    assert!(model.labels.is_some(), "the built-in brake labels its dofs");
    for v in ALL {
        check_import(model, v);
    }
}

#[test]
fn the_brake_from_abaqus_and_nastran_has_the_same_hopf_points() {
    let model = brake();
    let reference = hopf_points(model, "0.2:0.3:0.005");
    for v in [Variant::AbaqusMatrixInput, Variant::DmigFree] {
        let imported = check_import(model, v);
        assert_same_hopf(
            &hopf_points(&imported, "0.2:0.3:0.005"),
            &reference,
            &format!("brake {v:?}"),
        );
    }
}

#[test]
fn a_steady_state_of_an_imported_model_is_the_original_one() {
    let model = squeal::model::examples::two_mode();
    let imported = check_import(&model, Variant::AbaqusMatrixInput);
    let settings = squeal::SolveSettings {
        nh: 5,
        ..Default::default()
    };
    let a = squeal::solve_steady_state(&model, 0.3, &settings, &mut |_| {}).unwrap();
    let b = squeal::solve_steady_state(&imported, 0.3, &settings, &mut |_| {}).unwrap();
    assert!(a.is_valid() && b.is_valid());
    assert_eq!(a.p, b.p);
    for (x, y) in a.frequencies_hz().iter().zip(b.frequencies_hz()) {
        assert!((x - y).abs() <= 1e-8 * x, "{x} Hz vs {y} Hz");
    }
}
