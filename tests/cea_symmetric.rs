//! The CEA of an undamped, frictionless model equals the generalized symmetric
//! eigenproblem (K + J_nl) φ = ω² M φ, solved independently by Cholesky of M and
//! a symmetric eigensolver.

use faer::{Mat, Side};
use squeal::model::examples;
use squeal::stability::FirstOrder;
use squeal::statics::{solve_static, StaticOptions};

#[test]
fn undamped_frictionless_cea_equals_symmetric_eigenproblem() {
    let mut model = examples::two_mode();
    model.damping = squeal::model::Damping::Rayleigh {
        alpha: 0.0,
        beta: 0.0,
    };
    let st = solve_static(&model, 0.0, &StaticOptions::default()).unwrap();
    let kt = &st.tangent;
    let n = model.dofs();
    let fo = FirstOrder::new(
        &model.mass.to_dense(),
        &Mat::zeros(n, n),
        &model.stiffness.to_dense(),
    )
    .unwrap();
    let sp = fo.spectrum(kt, false).unwrap();
    assert_eq!(sp.modes.len(), n);

    // Independent: L⁻¹ K L⁻ᵀ with M = L Lᵀ.
    let l = model.mass.to_dense().llt(Side::Lower).unwrap();
    let lmat = l.L().to_owned();
    let linv = lmat.as_ref().partial_piv_lu();
    use faer::linalg::solvers::{DenseSolveCore, Solve};
    let li = linv.inverse();
    let a = &li * kt * li.transpose();
    let a = Mat::from_fn(n, n, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]));
    let ev = a.self_adjoint_eigenvalues(Side::Lower).unwrap();
    let _ = linv.solve(Mat::<f64>::identity(n, n));
    for (m, lam) in sp.modes.iter().zip(&ev) {
        let w = lam.sqrt();
        assert!((m.s.im - w).abs() < 1e-9 * w, "ω {} vs {}", m.s.im, w);
        assert!(m.s.re.abs() < 1e-9 * w, "undamped mode has Re {}", m.s.re);
    }
}
