//! A model written and read back is identical and gives identical results.

use squeal::model::{examples, format, Matrix};
use squeal::stability::{sweep, SweepOptions};

#[test]
fn examples_round_trip_bit_identically() {
    for name in examples::NAMES {
        let model = examples::by_name(name).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let w = format::write_model(&model, dir.path(), name).unwrap();
        let back = format::read_model(&w.toml).unwrap();
        assert_eq!(model, back, "{name}");
        // Written again: the same bytes.
        let dir2 = tempfile::tempdir().unwrap();
        let w2 = format::write_model(&back, dir2.path(), name).unwrap();
        assert_eq!(std::fs::read(&w.toml).unwrap(), std::fs::read(&w2.toml).unwrap());
        for (a, b) in w.matrices.iter().zip(&w2.matrices) {
            assert_eq!(std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
        }
        let grid: Vec<f64> = (0..=20).map(|i| i as f64 * 0.05).collect();
        let r1 = sweep(&model, &SweepOptions::new(grid.clone()), &mut |_, _| {}).unwrap();
        let r2 = sweep(&back, &SweepOptions::new(grid), &mut |_, _| {}).unwrap();
        assert_eq!(
            serde_json::to_string(&r1).unwrap(),
            serde_json::to_string(&r2).unwrap()
        );
    }
}

#[test]
fn awkward_values_round_trip() {
    let mut model = examples::two_mode();
    let (mut m, mut k) = (model.mass.to_dense(), model.stiffness.to_dense());
    m[(4, 4)] = 1.0 / 3.0;
    k[(0, 0)] = 1.0e5 / 7.0;
    model.mass = Matrix::from_dense(&m);
    model.stiffness = Matrix::from_dense(&k);
    model.contacts[0].gap = 1e-310; // subnormal
    model.contacts[1].knl = 7.0e300;
    model.mu = 0.1 + 0.2;
    model.nonlinear_dofs = Some(vec![5, 4, 3, 2, 1, 0]);
    model.damping = squeal::model::Damping::Matrix(Matrix::from_dense(&model.damping_matrix()));
    let dir = tempfile::tempdir().unwrap();
    let w = format::write_model(&model, dir.path(), "awkward").unwrap();
    let back = format::read_model(&w.toml).unwrap();
    assert_eq!(model, back);
}
