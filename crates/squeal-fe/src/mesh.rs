//! Structured meshes of 20-node hexahedra: a logical (u, v, w) block of
//! elements, bounded by given grid lines along each axis, mapped to space by a
//! function (identity for a box; (r, θ, z) → (r cos θ, r sin θ, z) for the
//! annular disc and the annular-sector pad). Mid-edge nodes are placed at the
//! mapped parametric midpoints, so curved edges follow the arcs exactly.
//!
//! Nodes live on a doubled lattice (I, J, K), I ∈ 0..=2·n_u: even indices are
//! grid lines, odd ones midpoints; a lattice point is a node unless two or more
//! of its indices are odd (face and body centres, absent in serendipity elements).

use super::hex20::{NATURAL, NODES};

/// A mesh of 20-node hexahedra.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Node coordinates \[m\].
    pub nodes: Vec<[f64; 3]>,
    /// Element connectivity in VTK quadratic-hexahedron order.
    pub elements: Vec<[usize; NODES]>,
    /// Logical parametric coordinates (u, v, w) of each node.
    pub parametric: Vec<[f64; 3]>,
}

/// A structured block: element boundary lines along u, v, w, and whether v wraps
/// around (a full annulus, v = θ over 2π).
#[derive(Clone, Debug)]
pub struct Block {
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    pub w: Vec<f64>,
    /// v is periodic: the last line v\[n\] is the same as v\[0\].
    pub periodic_v: bool,
}

/// A structured mesh together with its lattice, so that nodes can be found by
/// their grid-line indices.
#[derive(Clone, Debug)]
pub struct StructuredMesh {
    pub mesh: Mesh,
    block: Block,
    /// Node number of each lattice point (usize::MAX where there is none).
    lattice: Vec<usize>,
    dims: [usize; 3],
}

impl StructuredMesh {
    /// Meshes `block` and maps every node by `map(u, v, w)`.
    pub fn new(block: Block, map: impl Fn([f64; 3]) -> [f64; 3]) -> Self {
        let nu = block.u.len() - 1;
        let nv = block.v.len() - 1;
        let nw = block.w.len() - 1;
        // Lattice extents: 2n+1 points, or 2n along a periodic axis.
        let dims = [
            2 * nu + 1,
            if block.periodic_v { 2 * nv } else { 2 * nv + 1 },
            2 * nw + 1,
        ];
        let mut lattice = vec![usize::MAX; dims[0] * dims[1] * dims[2]];
        let mut mesh = Mesh::default();
        let at = |lines: &[f64], i: usize| -> f64 {
            if i % 2 == 0 {
                lines[i / 2]
            } else {
                0.5 * (lines[i / 2] + lines[i / 2 + 1])
            }
        };
        for k in 0..dims[2] {
            for j in 0..dims[1] {
                for i in 0..dims[0] {
                    let odd = (i % 2) + (j % 2) + (k % 2);
                    if odd >= 2 {
                        continue;
                    }
                    let p = [at(&block.u, i), at(&block.v, j), at(&block.w, k)];
                    lattice[i + dims[0] * (j + dims[1] * k)] = mesh.nodes.len();
                    mesh.nodes.push(map(p));
                    mesh.parametric.push(p);
                }
            }
        }
        for ek in 0..nw {
            for ej in 0..nv {
                for ei in 0..nu {
                    let mut conn = [0usize; NODES];
                    for (a, c) in NATURAL.iter().enumerate() {
                        let i = (2 * ei as i64 + 1 + c[0] as i64) as usize;
                        let j = ((2 * ej as i64 + 1 + c[1] as i64) as usize) % dims[1];
                        let k = (2 * ek as i64 + 1 + c[2] as i64) as usize;
                        conn[a] = lattice[i + dims[0] * (j + dims[1] * k)];
                    }
                    mesh.elements.push(conn);
                }
            }
        }
        StructuredMesh {
            mesh,
            block,
            lattice,
            dims,
        }
    }

    /// The node on grid lines (iu, iv, iw) (indices into `block.u`, `.v`, `.w`).
    pub fn node_on_lines(&self, iu: usize, iv: usize, iw: usize) -> Option<usize> {
        let (i, j, k) = (2 * iu, 2 * iv, 2 * iw);
        let j = if self.block.periodic_v {
            j % self.dims[1]
        } else {
            j
        };
        if i >= self.dims[0] || j >= self.dims[1] || k >= self.dims[2] {
            return None;
        }
        let n = self.lattice[i + self.dims[0] * (j + self.dims[1] * k)];
        (n != usize::MAX).then_some(n)
    }

    /// Nodes whose parametric coordinate `axis` equals `value` (within `tol`).
    pub fn nodes_where(&self, axis: usize, value: f64, tol: f64) -> Vec<usize> {
        (0..self.mesh.nodes.len())
            .filter(|&n| (self.mesh.parametric[n][axis] - value).abs() <= tol)
            .collect()
    }
}

/// `n` equal intervals of [a, b]: n + 1 lines.
pub fn uniform(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..=n).map(|i| a + (b - a) * i as f64 / n as f64).collect()
}

/// Cylindrical map (r, θ, z) → (r cos θ, r sin θ, z).
pub fn cylindrical(p: [f64; 3]) -> [f64; 3] {
    [p[0] * p[1].cos(), p[0] * p[1].sin(), p[2]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn node_counts_of_a_box_and_of_an_annulus() {
        let b = Block {
            u: uniform(0.0, 1.0, 3),
            v: uniform(0.0, 1.0, 2),
            w: uniform(0.0, 1.0, 1),
            periodic_v: false,
        };
        let s = StructuredMesh::new(b, |p| p);
        // Corners (4·3·2 = 24) + edges along u (3·3·2) + v (4·2·2) + w (4·3·1) = 24+18+16+12.
        assert_eq!(s.mesh.nodes.len(), 70);
        assert_eq!(s.mesh.elements.len(), 6);
        let a = Block {
            u: uniform(0.05, 0.1, 2),
            v: uniform(0.0, 2.0 * std::f64::consts::PI, 8),
            w: uniform(0.0, 0.01, 1),
            periodic_v: true,
        };
        let s = StructuredMesh::new(a, cylindrical);
        // Per w-line: corners 3·8, u-edges 2·8, v-edges 3·8; w-edges 3·8 at mid height.
        assert_eq!(s.mesh.nodes.len(), 2 * (24 + 16 + 24) + 24);
        // Every element references distinct nodes.
        for e in &s.mesh.elements {
            let mut v = e.to_vec();
            v.sort();
            v.dedup();
            assert_eq!(v.len(), 20);
        }
        let n = s.node_on_lines(2, 8, 1).unwrap();
        assert_eq!(n, s.node_on_lines(2, 0, 1).unwrap());
        let p = s.mesh.nodes[n];
        assert!((p[0] - 0.1).abs() < 1e-15 && p[1].abs() < 1e-15 && (p[2] - 0.01).abs() < 1e-15);
    }
}
