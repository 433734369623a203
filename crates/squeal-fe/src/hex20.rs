//! The 20-node serendipity hexahedron: shape functions, isoparametric mapping and
//! the element stiffness and consistent mass of isotropic linear elasticity,
//! integrated by 3 × 3 × 3 Gauss quadrature (exact for the mass of an affine
//! element, full integration of the stiffness).
//!
//! Node order is VTK's quadratic hexahedron (cell type 25): corners 0–7 then the
//! mid-edge nodes 8–19 on edges 0-1, 1-2, 2-3, 3-0, 4-5, 5-6, 6-7, 7-4, 0-4, 1-5,
//! 2-6, 3-7. Element dofs are node-major: dof 3a + i is component i of node a.

use super::material::Material;

/// Number of nodes of the element.
pub const NODES: usize = 20;
/// Number of dofs of the element.
pub const DOFS: usize = 3 * NODES;

/// Natural coordinates (ξ, η, ζ) of the 20 nodes.
pub const NATURAL: [[f64; 3]; NODES] = [
    [-1.0, -1.0, -1.0],
    [1.0, -1.0, -1.0],
    [1.0, 1.0, -1.0],
    [-1.0, 1.0, -1.0],
    [-1.0, -1.0, 1.0],
    [1.0, -1.0, 1.0],
    [1.0, 1.0, 1.0],
    [-1.0, 1.0, 1.0],
    [0.0, -1.0, -1.0],
    [1.0, 0.0, -1.0],
    [0.0, 1.0, -1.0],
    [-1.0, 0.0, -1.0],
    [0.0, -1.0, 1.0],
    [1.0, 0.0, 1.0],
    [0.0, 1.0, 1.0],
    [-1.0, 0.0, 1.0],
    [-1.0, -1.0, 0.0],
    [1.0, -1.0, 0.0],
    [1.0, 1.0, 0.0],
    [-1.0, 1.0, 0.0],
];

/// Shape functions N_a and their natural derivatives ∂N_a/∂ξ_j at a point.
pub fn shape(xi: [f64; 3]) -> ([f64; NODES], [[f64; 3]; NODES]) {
    let mut n = [0.0; NODES];
    let mut dn = [[0.0; 3]; NODES];
    for a in 0..NODES {
        let c = NATURAL[a];
        let zero = c.iter().position(|&v| v == 0.0);
        match zero {
            None => {
                // Corner: N = (1+ξξa)(1+ηηa)(1+ζζa)(ξξa+ηηa+ζζa−2)/8.
                let f = [1.0 + xi[0] * c[0], 1.0 + xi[1] * c[1], 1.0 + xi[2] * c[2]];
                let s = xi[0] * c[0] + xi[1] * c[1] + xi[2] * c[2] - 2.0;
                n[a] = f[0] * f[1] * f[2] * s / 8.0;
                for j in 0..3 {
                    let (p, q) = ((j + 1) % 3, (j + 2) % 3);
                    dn[a][j] = c[j] * f[p] * f[q] * (s + f[j]) / 8.0;
                }
            }
            Some(d) => {
                // Mid-edge node with natural coordinate d = 0:
                // N = (1−ξ_d²)(1+ξ_p c_p)(1+ξ_q c_q)/4.
                let (p, q) = ((d + 1) % 3, (d + 2) % 3);
                let g = 1.0 - xi[d] * xi[d];
                let fp = 1.0 + xi[p] * c[p];
                let fq = 1.0 + xi[q] * c[q];
                n[a] = g * fp * fq / 4.0;
                dn[a][d] = -2.0 * xi[d] * fp * fq / 4.0;
                dn[a][p] = g * c[p] * fq / 4.0;
                dn[a][q] = g * fp * c[q] / 4.0;
            }
        }
    }
    (n, dn)
}

/// The 27 Gauss points and weights of the 3 × 3 × 3 rule.
pub fn gauss_27() -> [([f64; 3], f64); 27] {
    let g = (0.6f64).sqrt();
    let pts = [(-g, 5.0 / 9.0), (0.0, 8.0 / 9.0), (g, 5.0 / 9.0)];
    let mut out = [([0.0; 3], 0.0); 27];
    let mut i = 0;
    for &(x, wx) in &pts {
        for &(y, wy) in &pts {
            for &(z, wz) in &pts {
                out[i] = ([x, y, z], wx * wy * wz);
                i += 1;
            }
        }
    }
    out
}

/// Why an element cannot be integrated.
#[derive(Debug, Clone, PartialEq)]
pub struct DistortedElement {
    /// The smallest Jacobian determinant met at a Gauss point.
    pub det_j: f64,
}

/// Element stiffness and consistent mass (row-major DOFS × DOFS) of an isotropic
/// elastic hexahedron with nodal coordinates `x`:
/// K_ab,ij = ∫ (λ N_a,i N_b,j + μ N_a,j N_b,i + μ δ_ij ∇N_a·∇N_b) dV,
/// M_ab,ij = ρ δ_ij ∫ N_a N_b dV.
pub fn element_matrices(
    x: &[[f64; 3]; NODES],
    material: &Material,
) -> Result<(Vec<f64>, Vec<f64>), DistortedElement> {
    let (lambda, mu) = material.lame();
    let rho = material.density;
    let mut k = vec![0.0; DOFS * DOFS];
    let mut m = vec![0.0; DOFS * DOFS];
    for (xi, w) in gauss_27() {
        let (n, dn) = shape(xi);
        // Jacobian J_ij = ∂x_j/∂ξ_i.
        let mut jac = [[0.0; 3]; 3];
        for a in 0..NODES {
            for i in 0..3 {
                for j in 0..3 {
                    jac[i][j] += dn[a][i] * x[a][j];
                }
            }
        }
        let det = jac[0][0] * (jac[1][1] * jac[2][2] - jac[1][2] * jac[2][1])
            - jac[0][1] * (jac[1][0] * jac[2][2] - jac[1][2] * jac[2][0])
            + jac[0][2] * (jac[1][0] * jac[2][1] - jac[1][1] * jac[2][0]);
        if !(det > 0.0) {
            return Err(DistortedElement { det_j: det });
        }
        let inv = invert3(&jac, det);
        // Cartesian derivatives ∂N_a/∂x_j = Σ_i (J⁻¹)_ji ∂N_a/∂ξ_i.
        let mut g = [[0.0; 3]; NODES];
        for a in 0..NODES {
            for j in 0..3 {
                g[a][j] = inv[j][0] * dn[a][0] + inv[j][1] * dn[a][1] + inv[j][2] * dn[a][2];
            }
        }
        let dv = w * det;
        for a in 0..NODES {
            for b in 0..NODES {
                let dot = g[a][0] * g[b][0] + g[a][1] * g[b][1] + g[a][2] * g[b][2];
                let mass = rho * n[a] * n[b] * dv;
                for i in 0..3 {
                    let row = (3 * a + i) * DOFS + 3 * b;
                    for j in 0..3 {
                        let mut v = lambda * g[a][i] * g[b][j] + mu * g[a][j] * g[b][i];
                        if i == j {
                            v += mu * dot;
                        }
                        k[row + j] += v * dv;
                    }
                    m[row + i] += mass;
                }
            }
        }
    }
    Ok((k, m))
}

/// Inverse of a 3 × 3 matrix with known determinant.
fn invert3(a: &[[f64; 3]; 3], det: f64) -> [[f64; 3]; 3] {
    let mut inv = [[0.0; 3]; 3];
    inv[0][0] = (a[1][1] * a[2][2] - a[1][2] * a[2][1]) / det;
    inv[0][1] = (a[0][2] * a[2][1] - a[0][1] * a[2][2]) / det;
    inv[0][2] = (a[0][1] * a[1][2] - a[0][2] * a[1][1]) / det;
    inv[1][0] = (a[1][2] * a[2][0] - a[1][0] * a[2][2]) / det;
    inv[1][1] = (a[0][0] * a[2][2] - a[0][2] * a[2][0]) / det;
    inv[1][2] = (a[0][2] * a[1][0] - a[0][0] * a[1][2]) / det;
    inv[2][0] = (a[1][0] * a[2][1] - a[1][1] * a[2][0]) / det;
    inv[2][1] = (a[0][1] * a[2][0] - a[0][0] * a[2][1]) / det;
    inv[2][2] = (a[0][0] * a[1][1] - a[0][1] * a[1][0]) / det;
    inv
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_cube(scale: [f64; 3]) -> [[f64; 3]; NODES] {
        let mut x = [[0.0; 3]; NODES];
        for a in 0..NODES {
            for j in 0..3 {
                x[a][j] = 0.5 * (NATURAL[a][j] + 1.0) * scale[j];
            }
        }
        x
    }

    #[test]
    fn shape_functions_interpolate_and_sum_to_one() {
        for a in 0..NODES {
            let (n, _) = shape(NATURAL[a]);
            for b in 0..NODES {
                let want = if a == b { 1.0 } else { 0.0 };
                assert!((n[b] - want).abs() < 1e-14, "N_{b}(node {a}) = {}", n[b]);
            }
        }
        let (n, dn) = shape([0.3, -0.7, 0.1]);
        assert!((n.iter().sum::<f64>() - 1.0).abs() < 1e-14);
        for j in 0..3 {
            assert!(dn.iter().map(|d| d[j]).sum::<f64>().abs() < 1e-13);
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let p = [0.21, -0.43, 0.67];
        let (_, dn) = shape(p);
        let h = 1e-6;
        for j in 0..3 {
            let mut a = p;
            let mut b = p;
            a[j] += h;
            b[j] -= h;
            let (na, _) = shape(a);
            let (nb, _) = shape(b);
            for n in 0..NODES {
                let fd = (na[n] - nb[n]) / (2.0 * h);
                assert!(
                    (fd - dn[n][j]).abs() < 1e-8,
                    "node {n} dir {j}: {fd} vs {}",
                    dn[n][j]
                );
            }
        }
    }

    #[test]
    fn mass_is_total_mass_and_rigid_modes_are_free_of_strain() {
        let mat = Material {
            young: 2e11,
            poisson: 0.3,
            density: 7800.0,
        };
        let x = unit_cube([0.2, 0.1, 0.05]);
        let (k, m) = element_matrices(&x, &mat).unwrap();
        // Total mass per direction: Σ_ab M_ab,xx = ρ V.
        let mut total = 0.0;
        for a in 0..NODES {
            for b in 0..NODES {
                total += m[(3 * a) * DOFS + 3 * b];
            }
        }
        assert!((total - 7800.0 * 0.2 * 0.1 * 0.05).abs() < 1e-10 * total);
        // Rigid translations and an infinitesimal rotation give zero force.
        let modes: [fn([f64; 3]) -> [f64; 3]; 4] = [
            |_| [1.0, 0.0, 0.0],
            |_| [0.0, 1.0, 0.0],
            |p| [-p[1], p[0], 0.0],
            |p| [0.0, -p[2], p[1]],
        ];
        let kmax = k.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        for mode in modes {
            let u: Vec<f64> = (0..DOFS).map(|d| mode(x[d / 3])[d % 3]).collect();
            for r in 0..DOFS {
                let f: f64 = (0..DOFS).map(|c| k[r * DOFS + c] * u[c]).sum();
                assert!(f.abs() < 1e-9 * kmax, "rigid mode force {f}");
            }
        }
        // Symmetry.
        for r in 0..DOFS {
            for c in 0..DOFS {
                assert!((k[r * DOFS + c] - k[c * DOFS + r]).abs() < 1e-9 * kmax);
            }
        }
    }

    #[test]
    fn uniform_strain_energy_is_exact() {
        // Uniaxial stress state u_x = e·x, u_y = −ν e y, u_z = −ν e z: energy = E e² V / 2.
        let mat = Material {
            young: 1e9,
            poisson: 0.25,
            density: 1.0,
        };
        let x = unit_cube([0.3, 0.2, 0.1]);
        let (k, _) = element_matrices(&x, &mat).unwrap();
        let e = 1e-3;
        let u: Vec<f64> = (0..DOFS)
            .map(|d| {
                let p = x[d / 3];
                match d % 3 {
                    0 => e * p[0],
                    1 => -0.25 * e * p[1],
                    _ => -0.25 * e * p[2],
                }
            })
            .collect();
        let mut energy = 0.0;
        for r in 0..DOFS {
            for c in 0..DOFS {
                energy += 0.5 * u[r] * k[r * DOFS + c] * u[c];
            }
        }
        let want = 0.5 * 1e9 * e * e * 0.3 * 0.2 * 0.1;
        assert!((energy - want).abs() < 1e-10 * want, "{energy} vs {want}");
    }

    #[test]
    fn inverted_element_is_reported() {
        let mat = Material {
            young: 1e9,
            poisson: 0.25,
            density: 1.0,
        };
        let mut x = unit_cube([1.0, 1.0, 1.0]);
        for p in x.iter_mut() {
            p[2] = -p[2];
        }
        assert!(element_matrices(&x, &mat).is_err());
    }
}
