//! The built brake: Craig–Bampton against the unreduced FE model, per component
//! (frequencies below the cut-off) and coupled (CEA with the same linearized
//! contact), on a coarse mesh of the built-in case so that the full model stays
//! small enough for CI.

use faer::c64;
use faer::sparse::{SparseColMat, Triplet};
use squeal::fe::brake::{build, BrakeBuild, ReducedComponent};
use squeal::fe::brake_case::BrakeCase;
use squeal::fe::quadratic_eigen::eigenvalues_near;
use squeal::fe::sparse_eigen::{dense_reference, lowest_modes};
use squeal::model::Damping;
use squeal::stability::cea::FirstOrder;
use squeal::statics::newton::{solve_static, StaticOptions};

fn coarse() -> BrakeBuild {
    let case = BrakeCase::parse(
        "",
        &[
            "mesh.disc_thickness=1".into(),
            "mesh.pad_thickness=1".into(),
            "mesh.disc_angular_coarsening=1.5".into(),
        ],
    )
    .unwrap();
    build(&case, &mut |_| {}).unwrap()
}

/// Free-interface frequencies of one component: reduced (Tᵀ K T, Tᵀ M T) against
/// the full FE model, in the band up to 5 kHz — the squeal band of the study (the
/// paper's unstable modes lie below 2 kHz), about a third of the ≈ 14 kHz
/// cut-off of 50 fixed-interface modes. Modes between the band and half the
/// cut-off are printed, not asserted: Craig–Bampton accuracy fades towards it.
fn component_check(name: &str, c: &ReducedComponent) {
    let shift = -(2.0 * std::f64::consts::PI * 50.0f64).powi(2);
    let full = lowest_modes(
        c.assembled.stiffness.as_ref(),
        c.assembled.mass.as_ref(),
        25,
        shift,
    )
    .unwrap();
    let red = dense_reference(c.reduction.stiffness.as_ref(), c.reduction.mass.as_ref()).unwrap();
    let cutoff = c.reduction.modal_eigenvalues.last().unwrap().sqrt() / (2.0 * std::f64::consts::PI);
    let hz = |w2: f64| w2.max(0.0).sqrt() / (2.0 * std::f64::consts::PI);
    let mut compared = 0;
    for (i, (&wf, &wr)) in full.eigenvalues.iter().zip(&red).enumerate() {
        let (ff, fr) = (hz(wf), hz(wr));
        if ff > 0.5 * cutoff {
            break;
        }
        let in_band = ff <= 5000.0;
        if ff < 1.0 {
            // A rigid-body mode of the free pad: both must be (near) zero.
            assert!(
                fr < 1.0,
                "{name} mode {i}: rigid in the full model, {fr} Hz reduced"
            );
            continue;
        }
        let err = (fr - ff) / ff;
        println!(
            "{name} mode {i:>2}: full {ff:9.2} Hz, reduced {fr:9.2} Hz, {:+.4} %{}",
            100.0 * err,
            if in_band {
                ""
            } else {
                "  (beyond the band, not asserted)"
            }
        );
        // Craig–Bampton is a Rayleigh–Ritz projection: never below the full model.
        assert!(err > -1e-7, "{name} mode {i}: reduced below full");
        if in_band {
            assert!(
                err < 0.005,
                "{name} mode {i}: {:.3} % above the full model",
                100.0 * err
            );
            compared += 1;
        }
    }
    println!("{name}: cut-off (highest fixed-interface mode) {cutoff:.0} Hz");
    assert!(compared >= 8, "{name}: only {compared} modes in the band");
}

#[test]
fn craig_bampton_components_match_the_full_fe_models() {
    let b = coarse();
    component_check("pad", &b.pad);
    component_check("disc", &b.disc);
}

/// The unreduced coupled FE model: both components' free dofs, the contact tangent
/// of the reduced model's static state mapped onto the physical contact dofs.
fn full_coupled(b: &BrakeBuild, tangent: &faer::Mat<f64>) -> [SparseColMat<usize, f64>; 3] {
    let model = &b.model;
    let np_full = b.pad.assembled.free_to_dof.len();
    let n = np_full + b.disc.assembled.free_to_dof.len();
    // Reduced index → full index, for the physical (boundary) dofs.
    let mut map = vec![None; model.dofs()];
    for (j, &f) in b.pad.reduction.boundary.iter().enumerate() {
        map[b.pad.offset + j] = Some(f);
    }
    for (j, &f) in b.disc.reduction.boundary.iter().enumerate() {
        map[b.disc.offset + j] = Some(np_full + f);
    }
    let (mut tk, mut tm) = (Vec::new(), Vec::new());
    for (c, off) in [(&b.pad, 0), (&b.disc, np_full)] {
        for (a, t) in [(&c.assembled.stiffness, &mut tk), (&c.assembled.mass, &mut tm)] {
            for col in 0..a.ncols() {
                for (&r, &v) in a.row_idx_of_col_raw(col).iter().zip(a.val_of_col(col)) {
                    t.push(Triplet::new(off + r, off + col, v));
                }
            }
        }
    }
    let m = SparseColMat::try_new_from_triplets(n, n, &tm).unwrap();
    let Damping::Rayleigh { alpha, beta } = model.damping else {
        panic!("Rayleigh damping expected")
    };
    let mut td: Vec<Triplet<usize, usize, f64>> = tk
        .iter()
        .map(|t| Triplet::new(t.row, t.col, alpha * t.val))
        .collect();
    td.extend(tm.iter().map(|t| Triplet::new(t.row, t.col, beta * t.val)));
    let d = SparseColMat::try_new_from_triplets(n, n, &td).unwrap();
    // Contact tangent J = K_t − K: nonzero only among contact dofs.
    for i in 0..model.dofs() {
        for j in 0..model.dofs() {
            let v = tangent[(i, j)] - model.stiffness[(i, j)];
            if v.abs() > 1e-9 * model.stiffness[(i, i)].abs().max(1.0) {
                let (Some(fi), Some(fj)) = (map[i], map[j]) else {
                    panic!("contact tangent on a modal dof ({i}, {j})")
                };
                tk.push(Triplet::new(fi, fj, v));
            }
        }
    }
    let kt = SparseColMat::try_new_from_triplets(n, n, &tk).unwrap();
    [m, d, kt]
}

#[test]
fn reduced_cea_matches_the_unreduced_coupled_model() {
    let b = coarse();
    let model = &b.model;
    let mu = 0.6;
    let s = solve_static(model, mu, &StaticOptions::default()).unwrap();
    let fo = FirstOrder::new(
        &model.mass.to_dense(),
        &model.damping_matrix(),
        &model.stiffness.to_dense(),
    )
    .unwrap();
    let spec = fo.spectrum(&s.tangent, false).unwrap();
    let unstable: Vec<c64> = spec.modes.iter().filter(|m| m.s.re > 0.0).map(|m| m.s).collect();
    assert!(
        !unstable.is_empty(),
        "the coarse brake has no unstable mode at μ = {mu}"
    );
    let [m, d, kt] = full_coupled(&b, &s.tangent);
    println!("full coupled model: {} dofs", m.nrows());
    let unstable_shapes: Vec<Vec<c64>> = spec
        .modes
        .iter()
        .filter(|m| m.s.re > 0.0)
        .map(|m| m.shape.clone())
        .collect();
    for (sr, shape) in unstable.into_iter().zip(unstable_shapes) {
        let full = eigenvalues_near(m.as_ref(), d.as_ref(), kt.as_ref(), sr, 4).unwrap();
        let sf = full.eigenvalues[0];
        // Recovery: the reduced mode expanded to every FE dof (u = T q) is the full
        // model's mode (MAC ≈ 1).
        let re: Vec<f64> = shape.iter().map(|c| c.re).collect();
        let im: Vec<f64> = shape.iter().map(|c| c.im).collect();
        let mut expanded = Vec::new();
        for c in [&b.pad, &b.disc] {
            let r = c.reduction.size();
            let (xr, xi) = (
                c.reduction.expand(&re[c.offset..c.offset + r]),
                c.reduction.expand(&im[c.offset..c.offset + r]),
            );
            expanded.extend(xr.iter().zip(&xi).map(|(&a, &b)| c64::new(a, b)));
        }
        let (mut dot, mut nf, mut ne) = (c64::new(0.0, 0.0), 0.0, 0.0);
        for (i, e) in expanded.iter().enumerate() {
            let f = full.vectors[(i, 0)];
            dot += f.conj() * e;
            nf += f.norm_sqr();
            ne += e.norm_sqr();
        }
        let mac = dot.norm_sqr() / (nf * ne);
        println!("  MAC(expanded reduced mode, full mode) = {mac:.8}");
        assert!(
            mac > 0.999,
            "recovered shape differs from the full model's: MAC {mac}"
        );
        let rel = (sf - sr).norm() / sr.norm();
        println!(
            "unstable mode: reduced {:.3} Hz Re {:+.3}/s, full {:.3} Hz Re {:+.3}/s, |Δs|/|s| = {:.2e}",
            sr.im / (2.0 * std::f64::consts::PI),
            sr.re,
            sf.im / (2.0 * std::f64::consts::PI),
            sf.re,
            rel
        );
        assert!(rel < 0.01, "reduced {sr:?} vs full {sf:?}");
        assert!(
            sf.re > 0.0,
            "the full model is stable where the reduced one is not: {sf:?}"
        );
    }
}

/// The built-in case (the README's main job) keeps the calibrated pattern of
/// docs/fe-model.md: 158 dofs, 54 nonlinear; two Hopf points below μ = 0.3 (a
/// pad-dominated pair near 1290 Hz, then the disc's 2-nodal-diameter pair near
/// 856 Hz), and two unstable modes at μ = 1.
#[test]
fn built_in_case_keeps_its_calibrated_coalescence_pattern() {
    use squeal::stability::sweep::{sweep, Crossing, SweepOptions};
    let b = build(&BrakeCase::default(), &mut |_| {}).unwrap();
    assert_eq!(b.model.dofs(), 158);
    assert_eq!(b.model.nonlinear_dof_list().len(), 54);
    let mu: Vec<f64> = (0..=20).map(|i| i as f64 * 0.05).collect();
    let r = sweep(&b.model, &SweepOptions::new(mu), &mut |_, _| {}).unwrap();
    for h in &r.hopf {
        println!(
            "{:?} μ = {:.4} f = {:.1} Hz mode {}",
            h.kind, h.mu, h.frequency_hz, h.mode
        );
    }
    let onsets: Vec<_> = r.hopf.iter().filter(|h| h.kind == Crossing::Onset).collect();
    assert!(onsets.len() >= 2, "{:?}", r.hopf);
    let (h1, h2) = (onsets[0], onsets[1]);
    // Documented values (docs/fe-model.md): 0.232 @ 1290.4 Hz and 0.253 @ 856.4 Hz.
    assert!(
        (h1.mu - 0.232).abs() < 0.005 && (h1.frequency_hz - 1290.4).abs() < 0.01 * 1290.4,
        "{h1:?}"
    );
    assert!(
        (h2.mu - 0.253).abs() < 0.005 && (h2.frequency_hz - 856.4).abs() < 0.01 * 856.4,
        "{h2:?}"
    );
    let last = r
        .modes
        .iter()
        .filter(|m| m.real_part.last().is_some_and(|&re| re > 0.0))
        .count();
    assert_eq!(last, 2, "unstable modes at μ = 1");
}

/// A pad finer than the disc under it: the nine contact node pairs still coincide
/// and the reduced model keeps its size.
#[test]
fn pad_and_disc_grids_are_independent_but_share_the_contacts() {
    let case = BrakeCase::parse(
        "",
        &[
            "mesh.pad_radial=12".into(),
            "mesh.pad_tangential=12".into(),
            "mesh.pad_thickness=1".into(),
            "mesh.disc_thickness=1".into(),
        ],
    )
    .unwrap();
    let b = build(&case, &mut |_| {}).unwrap();
    assert_eq!(b.model.dofs(), 158);
    assert_eq!(b.pad.component.mesh.elements.len(), 144);
    for &(p, d) in &b.contact_nodes {
        let (x, y) = (b.pad.component.mesh.nodes[p], b.disc.component.mesh.nodes[d]);
        assert!((0..3).all(|i| (x[i] - y[i]).abs() < 1e-12), "{x:?} vs {y:?}");
    }
}
