//! The sparse CEA (sparse statics, shift-invert Arnoldi over a band) against
//! the dense one on models small enough for both: the same static state, every
//! dense mode in the band found with the same eigenvalue, and the same Hopf
//! points. The Arnoldi keeps an eigenpair whose relative residual on the
//! quadratic problem is below 1e-8 (`quadratic_eigen::CONVERGENCE_TOL`), so
//! eigenvalues agree to that order: 1e-7 relative is asserted, and the Hopf
//! points' μ, which moves by Δ(Re s)/(d Re s/dμ), to 1e-6.

use std::sync::OnceLock;

use squeal::model::Model;
use squeal::stability::sparse_cea::{band_modes, BandOptions, SparseModel};
use squeal::stability::sweep::CeaSolver;
use squeal::stability::{sweep, FirstOrder, SweepOptions};
use squeal::statics::newton::{contact_tangent, equilibrium};
use squeal::statics::{solve_static, StaticOptions};

fn brake() -> &'static Model {
    static BRAKE: OnceLock<Model> = OnceLock::new();
    BRAKE.get_or_init(|| {
        let case = squeal::fe::brake_case::BrakeCase::default();
        squeal::fe::brake::build(&case, &mut |_| {}).unwrap().model
    })
}

/// Dense and sparse CEA at `mu`: the statics agree, and the band's modes.
fn compare_at(model: &Model, mu: f64, fmax_hz: f64) -> usize {
    let opt = StaticOptions::default();
    let dense = solve_static(model, mu, &opt).unwrap();
    let sm = SparseModel::new(model).unwrap();
    let sparse = equilibrium(&sm, model, mu, None, &opt).unwrap();
    let scale = dense.u.iter().map(|v| v.abs()).fold(0.0, f64::max);
    for (a, b) in dense.u.iter().zip(&sparse.u) {
        assert!((a - b).abs() <= 1e-9 * scale, "static state: {a} vs {b}");
    }
    let d = model.damping_matrix();
    let fo = FirstOrder::new(&model.mass.to_dense(), &d, &model.stiffness.to_dense()).unwrap();
    let all = fo.spectrum(&dense.tangent, false).unwrap();
    let expected: Vec<_> = all.modes.iter().filter(|m| m.frequency_hz() <= fmax_hz).collect();
    let fnl = model.nonlinear_forces(mu);
    let sub = fnl.subset();
    let j = contact_tangent(&fnl, &sub, &sparse.u, &mut fnl.workspace());
    let band = band_modes(&sm, &sub, &j, &BandOptions::new(fmax_hz)).unwrap();
    assert_eq!(band.modes.len(), expected.len(), "modes in the band at μ = {mu}");
    for (e, s) in expected.iter().zip(&band.modes) {
        let d = (e.s - s.s).norm() / e.s.norm();
        eprintln!("μ = {mu}: {:.3} Hz, |Δs|/|s| = {d:.1e}", e.frequency_hz());
        assert!(d <= 1e-7, "μ = {mu}: {} vs {}", e.s, s.s);
        assert!(
            squeal::stability::mac(&e.shape, &s.shape) > 1.0 - 1e-7,
            "μ = {mu}: shapes"
        );
    }
    expected.len()
}

fn hopf(model: &Model, grid: &str, solver: CeaSolver) -> Vec<(f64, f64)> {
    let opt = SweepOptions {
        solver,
        ..SweepOptions::new(squeal::grid::parse_grid(grid).unwrap())
    };
    let r = sweep(model, &opt, &mut |_, _| {}).unwrap();
    r.hopf.iter().map(|h| (h.mu, h.frequency_hz)).collect()
}

fn assert_same(a: &[(f64, f64)], b: &[(f64, f64)]) {
    assert!(!a.is_empty());
    assert_eq!(a.len(), b.len(), "{a:?} vs {b:?}");
    for (x, y) in a.iter().zip(b) {
        eprintln!(
            "Hopf: Δμ = {:.1e}, Δf/f = {:.1e}",
            (x.0 - y.0).abs(),
            (x.1 - y.1).abs() / x.1
        );
        assert!((x.0 - y.0).abs() <= 1e-6, "μ {} vs {}", x.0, y.0);
        assert!((x.1 - y.1).abs() <= 1e-7 * x.1, "{} Hz vs {} Hz", x.1, y.1);
    }
}

#[test]
fn the_two_mode_models_band_and_hopf_points_are_the_dense_ones() {
    let model = squeal::model::examples::two_mode();
    for mu in [0.0, 0.15, 0.3] {
        assert!(compare_at(&model, mu, 150.0) >= 2);
    }
    let sparse = CeaSolver::Sparse(BandOptions::new(150.0));
    assert_same(
        &hopf(&model, "0:0.5:0.02", CeaSolver::Dense),
        &hopf(&model, "0:0.5:0.02", sparse),
    );
}

#[test]
fn the_brakes_band_and_hopf_points_are_the_dense_ones() {
    let model = brake();
    for mu in [0.2, 0.3] {
        assert!(compare_at(model, mu, 2000.0) >= 5);
    }
    let sparse = CeaSolver::Sparse(BandOptions::new(2000.0));
    assert_same(
        &hopf(model, "0.22:0.27:0.01", CeaSolver::Dense),
        &hopf(model, "0.22:0.27:0.01", sparse),
    );
}

#[test]
fn a_brake_grown_by_generated_modes_keeps_its_band_and_hopf_points_on_both_paths() {
    let case = squeal::fe::brake_case::BrakeCase::default();
    let build = squeal::fe::brake::build(&case, &mut |_| {}).unwrap();
    let model = squeal::fe::brake::with_extra_modes(&build, 300);
    assert_eq!(model.dofs(), 300);
    let report = squeal::model::checks::run(&model);
    assert!(
        report
            .iter()
            .all(|c| c.severity != squeal::model::checks::Severity::Fail),
        "the grown mass stays positive definite"
    );
    assert!(compare_at(&model, 0.25, 1600.0) >= 5);
    let sparse = CeaSolver::Sparse(BandOptions::new(1600.0));
    let grown = hopf(&model, "0.22:0.27:0.01", CeaSolver::Dense);
    assert_same(&grown, &hopf(&model, "0.22:0.27:0.01", sparse));
    // Modes far above the band barely move the band's Hopf points.
    let base = hopf(&build.model, "0.22:0.27:0.01", CeaSolver::Dense);
    assert_eq!(grown.len(), base.len());
    for (g, b) in grown.iter().zip(&base) {
        assert!((g.0 - b.0).abs() < 0.01, "grown {} vs reduced {}", g.0, b.0);
    }
}

/// A model larger than a dense reader would take: the two-mode model beside a
/// chain of 21 000 stiff dofs (unit masses, a stiffness of 4·10¹² N/m on the
/// diagonal and −10¹² between neighbours: every chain mode between 220 and
/// 390 kHz, far above the band) that does not touch it; more rows than the
/// dense Matrix Market reader takes (20 000). It is written and
/// read back in sparse storage unchanged, and its sparse CEA over the band
/// gives the two-mode model's Hopf points.
#[test]
fn a_21_000_dof_model_is_held_sparse_and_keeps_the_small_models_hopf_points() {
    use squeal::model::Matrix;
    let base = squeal::model::examples::two_mode();
    let (n0, extra) = (base.dofs(), 21_000);
    let n = n0 + extra;
    let chain = |m: &Matrix, diagonal: f64, coupling: f64| {
        let mut t: Vec<(usize, usize, f64)> = m.entries().collect();
        for k in n0..n {
            t.push((k, k, diagonal));
            if k + 1 < n && coupling != 0.0 {
                t.push((k, k + 1, coupling));
                t.push((k + 1, k, coupling));
            }
        }
        Matrix::from_entries(n, t).unwrap()
    };
    let model = Model {
        name: "two-mode-beside-a-chain".into(),
        mass: chain(&base.mass, 1.0, 0.0),
        stiffness: chain(&base.stiffness, 4e12, -1e12),
        ..base.clone()
    };
    assert_eq!(model.mass.nnz(), base.mass.nnz() + extra);
    let dir = tempfile::tempdir().unwrap();
    let written = model.write(dir.path(), "large").unwrap();
    let read = Model::read(&written.toml).unwrap();
    assert_eq!(read.dofs(), n);
    assert!(read == model, "written and read back unchanged");
    let sparse = CeaSolver::Sparse(BandOptions::new(150.0));
    assert_same(
        &hopf(&base, "0:0.5:0.05", CeaSolver::Dense),
        &hopf(&read, "0:0.5:0.05", sparse),
    );
}
