//! Sparse assembly of a component's stiffness and mass (faer `SparseColMat`,
//! both triangles stored), with local nodal frames, Dirichlet conditions by
//! elimination and grounded springs.
//!
//! Global dof 3n + i is component i of node n, in the global frame unless node n
//! has a local frame, in which case it is component i along that frame's axis i.

use faer::sparse::{SparseColMat, Triplet};
use rayon::prelude::*;

use super::hex20::{self, DOFS, NODES};
use super::material::Material;
use super::mesh::Mesh;

/// A local nodal frame: rows are the local axes e₁, e₂, e₃ in global coordinates
/// (orthonormal). u_global = Σ_k u_local,k e_k.
pub type Frame = [[f64; 3]; 3];

/// The stiffness and mass triplets of one element.
type ElementTriplets = (Vec<Triplet<usize, usize, f64>>, Vec<Triplet<usize, usize, f64>>);

/// One elastic body ready to assemble.
#[derive(Clone, Debug)]
pub struct Component {
    pub mesh: Mesh,
    pub material: Material,
    /// Local frame per node (`None` = global frame).
    pub frames: Vec<Option<Frame>>,
    /// Fixed (Dirichlet, zero) dofs, by global dof number.
    pub fixed: Vec<bool>,
    /// Grounded springs (global dof, stiffness N/m).
    pub springs: Vec<(usize, f64)>,
}

impl Component {
    /// A component with global frames everywhere, nothing fixed and no springs.
    pub fn new(mesh: Mesh, material: Material) -> Self {
        let n = mesh.nodes.len();
        Component {
            mesh,
            material,
            frames: vec![None; n],
            fixed: vec![false; 3 * n],
            springs: Vec::new(),
        }
    }

    /// Number of global dofs (3 per node).
    pub fn dofs(&self) -> usize {
        3 * self.mesh.nodes.len()
    }

    /// Fixes all three dofs of `node`.
    pub fn clamp_node(&mut self, node: usize) {
        for i in 0..3 {
            self.fixed[3 * node + i] = true;
        }
    }
}

/// The assembled component on its free dofs.
#[derive(Clone, Debug)]
pub struct Assembled {
    pub stiffness: SparseColMat<usize, f64>,
    pub mass: SparseColMat<usize, f64>,
    /// Global dof of each free dof.
    pub free_to_dof: Vec<usize>,
    /// Free index of each global dof (`None` if fixed).
    pub dof_to_free: Vec<Option<usize>>,
}

/// Why a component could not be assembled.
#[derive(Debug, thiserror::Error)]
pub enum AssemblyError {
    #[error(
        "element {element} is inverted or degenerate (Jacobian determinant {det_j:e}): check the geometry"
    )]
    Distorted { element: usize, det_j: f64 },
    #[error("assembly failed: {0}")]
    Sparse(String),
}

/// Assembles K and M of `component` (eq.-free: standard Galerkin FE), on the free dofs.
pub fn assemble(component: &Component) -> Result<Assembled, AssemblyError> {
    let ndof = component.dofs();
    let mut dof_to_free = vec![None; ndof];
    let mut free_to_dof = Vec::new();
    for d in 0..ndof {
        if !component.fixed[d] {
            dof_to_free[d] = Some(free_to_dof.len());
            free_to_dof.push(d);
        }
    }
    let mesh = &component.mesh;
    // Element matrices in parallel, scattered as triplets per element.
    let blocks: Vec<Result<ElementTriplets, AssemblyError>> = mesh
        .elements
        .par_iter()
        .enumerate()
        .map(|(e, conn)| {
            let mut x = [[0.0; 3]; NODES];
            for a in 0..NODES {
                x[a] = mesh.nodes[conn[a]];
            }
            let (mut k, mut m) =
                hex20::element_matrices(&x, &component.material).map_err(|d| AssemblyError::Distorted {
                    element: e,
                    det_j: d.det_j,
                })?;
            rotate_to_frames(&mut k, conn, &component.frames);
            rotate_to_frames(&mut m, conn, &component.frames);
            let mut tk = Vec::with_capacity(DOFS * DOFS);
            let mut tm = Vec::with_capacity(DOFS * DOFS);
            for r in 0..DOFS {
                let Some(fr) = dof_to_free[3 * conn[r / 3] + r % 3] else {
                    continue;
                };
                for c in 0..DOFS {
                    let Some(fc) = dof_to_free[3 * conn[c / 3] + c % 3] else {
                        continue;
                    };
                    let kv = k[r * DOFS + c];
                    if kv != 0.0 {
                        tk.push(Triplet::new(fr, fc, kv));
                    }
                    let mv = m[r * DOFS + c];
                    if mv != 0.0 {
                        tm.push(Triplet::new(fr, fc, mv));
                    }
                }
            }
            Ok((tk, tm))
        })
        .collect();
    let mut tk = Vec::new();
    let mut tm = Vec::new();
    for b in blocks {
        let (k, m) = b?;
        tk.extend(k);
        tm.extend(m);
    }
    for &(d, s) in &component.springs {
        if let Some(f) = dof_to_free[d] {
            tk.push(Triplet::new(f, f, s));
        }
    }
    let n = free_to_dof.len();
    let stiffness = SparseColMat::try_new_from_triplets(n, n, &tk)
        .map_err(|e| AssemblyError::Sparse(format!("{e:?}")))?;
    let mass = SparseColMat::try_new_from_triplets(n, n, &tm)
        .map_err(|e| AssemblyError::Sparse(format!("{e:?}")))?;
    Ok(Assembled {
        stiffness,
        mass,
        free_to_dof,
        dof_to_free,
    })
}

/// Element matrix A (global frame) → Qᵀ A Q for the nodes with a local frame,
/// Q block-diagonal with the 3 × 3 blocks [e₁ e₂ e₃] (columns).
fn rotate_to_frames(a: &mut [f64], conn: &[usize; NODES], frames: &[Option<Frame>]) {
    for (slot, &node) in conn.iter().enumerate() {
        let Some(f) = frames[node] else { continue };
        // Columns: A[:, 3s..3s+3] ← A[:, 3s..3s+3] · Q.
        for r in 0..DOFS {
            let row = &mut a[r * DOFS + 3 * slot..r * DOFS + 3 * slot + 3];
            let old = [row[0], row[1], row[2]];
            for k in 0..3 {
                row[k] = old[0] * f[k][0] + old[1] * f[k][1] + old[2] * f[k][2];
            }
        }
        // Rows: A[3s..3s+3, :] ← Qᵀ · A[3s..3s+3, :].
        for c in 0..DOFS {
            let old = [
                a[(3 * slot) * DOFS + c],
                a[(3 * slot + 1) * DOFS + c],
                a[(3 * slot + 2) * DOFS + c],
            ];
            for k in 0..3 {
                a[(3 * slot + k) * DOFS + c] = old[0] * f[k][0] + old[1] * f[k][1] + old[2] * f[k][2];
            }
        }
    }
}

/// A vector on the free dofs → nodal displacements in the global frame.
pub fn nodal_displacements(component: &Component, assembled: &Assembled, free: &[f64]) -> Vec<[f64; 3]> {
    let mut out = vec![[0.0; 3]; component.mesh.nodes.len()];
    for (n, u) in out.iter_mut().enumerate() {
        let mut local = [0.0; 3];
        for i in 0..3 {
            if let Some(f) = assembled.dof_to_free[3 * n + i] {
                local[i] = free[f];
            }
        }
        *u = match component.frames[n] {
            None => local,
            Some(f) => {
                let mut g = [0.0; 3];
                for k in 0..3 {
                    for j in 0..3 {
                        g[j] += local[k] * f[k][j];
                    }
                }
                g
            }
        };
    }
    out
}

/// The cylindrical frame (e_r, e_θ, e_z) at a point.
pub fn cylindrical_frame(p: [f64; 3]) -> Frame {
    let t = p[1].atan2(p[0]);
    [[t.cos(), t.sin(), 0.0], [-t.sin(), t.cos(), 0.0], [0.0, 0.0, 1.0]]
}
