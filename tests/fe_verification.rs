//! Verification of the FE part against analytic results (docs/validation.md).

use squeal::fe::assembly::{assemble, Component};
use squeal::fe::brake::dominant_nodal_diameters;
use squeal::fe::material::Material;
use squeal::fe::mesh::{uniform, Block, StructuredMesh};
use squeal::fe::sparse_eigen::lowest_modes;

const STEEL: Material = Material {
    young: 2.1e11,
    poisson: 0.3,
    density: 7850.0,
};

/// Cantilever beam L × b × h (x along the length), clamped at x = 0, hex20 mesh.
fn cantilever(l: f64, b: f64, h: f64, n_long: usize, n_cross: usize) -> Component {
    let block = Block {
        u: uniform(0.0, l, n_long),
        v: uniform(0.0, b, n_cross),
        w: uniform(0.0, h, n_cross),
        periodic_v: false,
    };
    let s = StructuredMesh::new(block, |p| p);
    let clamped = s.nodes_where(0, 0.0, 1e-12);
    let mut c = Component::new(s.mesh, STEEL);
    for n in clamped {
        c.clamp_node(n);
    }
    c
}

/// Euler–Bernoulli cantilever: ω_n = (β_n L)² √(EI / (ρ A L⁴)).
fn euler_bernoulli_hz(beta_l: f64, l: f64, b: f64, h: f64, m: &Material) -> f64 {
    let i = b * h.powi(3) / 12.0;
    let a = b * h;
    beta_l * beta_l * (m.young * i / (m.density * a * l.powi(4))).sqrt() / (2.0 * std::f64::consts::PI)
}

#[test]
fn cantilever_bending_matches_euler_bernoulli() {
    // Slender (L/h = 40) so that shear and rotary inertia stay below 0.1 %.
    let (l, b, h) = (0.8, 0.02, 0.02);
    let c = cantilever(l, b, h, 24, 1);
    let a = assemble(&c).unwrap();
    let modes = lowest_modes(a.stiffness.as_ref(), a.mass.as_ref(), 6, 0.0).unwrap();
    let f: Vec<f64> = modes
        .eigenvalues
        .iter()
        .map(|w2| w2.sqrt() / (2.0 * std::f64::consts::PI))
        .collect();
    // Square section: bending modes come in pairs (y and z); torsion lies elsewhere.
    let f1 = euler_bernoulli_hz(1.875_104_068_711_961, l, b, h, &STEEL);
    let f2 = euler_bernoulli_hz(4.694_091_132_974_175, l, b, h, &STEEL);
    for (got, want) in [(f[0], f1), (f[1], f1), (f[2], f2), (f[3], f2)] {
        let err = (got - want).abs() / want;
        println!(
            "cantilever: FE {got:.4} Hz, Euler-Bernoulli {want:.4} Hz, error {:.3} %",
            100.0 * err
        );
        assert!(
            err < 0.01,
            "FE {got} Hz vs Euler-Bernoulli {want} Hz: {:.3} %",
            100.0 * err
        );
    }
}

/// λ² = ω a² √(ρh/D) of the annular plate clamped at r = b, free at r = a, for
/// s = 0 nodal circles and n = 0..=4 nodal diameters, from the exact Bessel
/// determinant of `tests/python/kirchhoff_annular.py` (cross-checked there by an
/// independent Rayleigh–Ritz solution to 1e-14 and against Blevins's table).
fn kirchhoff_lambda2(b_over_a: f64, nu: f64) -> Vec<(usize, f64)> {
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/kirchhoff_annular.py");
    let out = std::process::Command::new("python3")
        .arg(script)
        .args([
            "--b-over-a",
            &b_over_a.to_string(),
            "--nu",
            &nu.to_string(),
            "--n-max",
            "4",
        ])
        .output()
        .expect("python3 runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let mut modes: Vec<(usize, f64)> = v["modes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|m| m["s"] == 0)
        .map(|m| (m["n"].as_u64().unwrap() as usize, m["lambda2"].as_f64().unwrap()))
        .collect();
    modes.sort_by_key(|m| m.0);
    modes
}

/// Lowest FE frequency parameter λ² per nodal-diameter count of a thin annular
/// plate (hex20, one element through the thickness).
fn plate_lambda2(a: f64, b: f64, h: f64, n_r: usize, n_t: usize, mat: &Material) -> Vec<(usize, f64)> {
    use squeal::fe::mesh::cylindrical;
    let block = Block {
        u: uniform(b, a, n_r),
        v: uniform(0.0, 2.0 * std::f64::consts::PI, n_t),
        w: uniform(0.0, h, 1),
        periodic_v: true,
    };
    let s = StructuredMesh::new(block, cylindrical);
    let clamped = s.nodes_where(0, b, 1e-12);
    let edge: Vec<usize> = s
        .nodes_where(0, a, 1e-12)
        .into_iter()
        .filter(|&n| s.mesh.parametric[n][2] == 0.0)
        .collect();
    let mut c = Component::new(s.mesh, *mat);
    for n in clamped {
        c.clamp_node(n);
    }
    let asm = assemble(&c).unwrap();
    let modes = lowest_modes(asm.stiffness.as_ref(), asm.mass.as_ref(), 16, 0.0).unwrap();
    let d = mat.young * h.powi(3) / (12.0 * (1.0 - mat.poisson * mat.poisson));
    let mut best: Vec<Option<f64>> = vec![None; 5];
    for (j, &w2) in modes.eigenvalues.iter().enumerate() {
        let uz: Vec<(usize, f64)> = edge
            .iter()
            .map(|&n| {
                (
                    n,
                    asm.dof_to_free[3 * n + 2].map_or(0.0, |f| modes.vectors[(f, j)]),
                )
            })
            .collect();
        // Bending modes only: in-plane modes have no u_z at the edge.
        let rim: Vec<(f64, f64)> = uz
            .iter()
            .map(|&(node, w)| (c.mesh.nodes[node][1].atan2(c.mesh.nodes[node][0]), w))
            .collect();
        let n = dominant_nodal_diameters(&rim, 7);
        let lambda2 = w2.sqrt() * a * a * (mat.density * h / d).sqrt();
        if n < 5 && best[n].is_none() {
            best[n] = Some(lambda2);
        }
    }
    best.into_iter()
        .enumerate()
        .filter_map(|(n, l)| l.map(|l| (n, l)))
        .collect()
}

#[test]
fn annular_plate_matches_kirchhoff_with_mesh_convergence() {
    // The disc's clamp ratio, thin enough (h/a = 1/70) for Kirchhoff theory to hold
    // to ~0.1 %: shear and rotary inertia scale with (h/a)².
    let (a, b, h) = (0.14, 0.042, 0.002);
    let mat = Material {
        young: 125e9,
        poisson: 0.3,
        density: 7200.0,
    };
    let exact = kirchhoff_lambda2(b / a, 0.3);
    println!("mesh (radial x around) | lambda2 for n = 0..4 (relative error %)");
    let mut last_err = f64::INFINITY;
    for (n_r, n_t) in [(6, 24), (12, 48), (24, 72)] {
        let fe = plate_lambda2(a, b, h, n_r, n_t, &mat);
        let mut worst = 0.0f64;
        let mut row = format!("{n_r:>2} x {n_t:>2} |");
        for &(n, l) in &exact {
            let got = fe.iter().find(|m| m.0 == n).map(|m| m.1).unwrap_or(f64::NAN);
            let err = (got - l).abs() / l;
            worst = worst.max(if err.is_nan() { f64::INFINITY } else { err });
            row += &format!(" {got:.4} ({:+.3})", 100.0 * (got - l) / l);
        }
        println!(
            "{row}   exact: {:?}",
            exact.iter().map(|e| e.1).collect::<Vec<_>>()
        );
        // Converging: each refinement is at least as close as the one before.
        assert!(
            worst <= last_err * 1.05 + 1e-4,
            "mesh {n_r}x{n_t}: worst error {worst} after {last_err}"
        );
        last_err = worst;
    }
    assert!(
        last_err < 0.005,
        "finest mesh: worst error {:.3} % against Kirchhoff",
        100.0 * last_err
    );
}

/// The dense reference solver on an FE pencil with entries ~1e11 (where faer's
/// unscaled symmetric eigensolver returned a spurious negative eigenvalue)
/// against an independent path: the non-symmetric eigenvalues of M⁻¹K.
#[test]
fn dense_reference_survives_fe_scaling() {
    use faer::linalg::solvers::Solve;
    let mut c = cantilever(0.8, 0.02, 0.02, 24, 1);
    c.material.poisson = 0.0;
    let a = assemble(&c).unwrap();
    let (k, m) = (a.stiffness.to_dense(), a.mass.to_dense());
    let sym = squeal::fe::sparse_eigen::dense_reference(k.as_ref(), m.as_ref()).unwrap();
    let e = m.partial_piv_lu().solve(&k).eigen().unwrap();
    let mut gen: Vec<f64> = (0..k.nrows()).map(|i| e.S()[i].re).collect();
    gen.sort_by(f64::total_cmp);
    for i in 0..6 {
        assert!(
            (sym[i] - gen[i]).abs() < 1e-6 * gen[i],
            "eigenvalue {i}: {} vs {}",
            sym[i],
            gen[i]
        );
    }
}
