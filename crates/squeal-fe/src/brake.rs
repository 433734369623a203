//! The built-in brake: disc and pad meshed from a [`BrakeCase`], assembled,
//! reduced by Craig–Bampton onto their contact and load dofs, and coupled into
//! one reduced model (docs/model-format.md) with the nine contact elements of
//! eqs. (2)–(3), the brake load and Rayleigh damping (paper §2).
//!
//! Supports, which dofs and why:
//! - the disc is clamped on its whole inner cylindrical face (the hub bolts);
//! - the pad is free in the normal direction — it is pressed by the load on four
//!   back-face nodes and held by the contacts, as a piston-pushed pad is;
//! - its in-plane rigid motion is held by the caliper abutment, modelled as
//!   grounded springs on every back-face node along the radial and tangential
//!   directions of the pad centre (total `abutment_stiffness` per direction).
//!   A rigid in-plane hold removes the tangential compliance the friction
//!   coupling needs (see docs/fe-model.md).
//!
//! Reduced dof order: pad [9 contact nodes × (r, θ, z), 4 load-node z dofs,
//! pad modes], then disc [9 contact nodes × (r, θ, z), disc modes]. Contact
//! nodes carry the local cylindrical frame, so the friction acts on one dof (θ).

use std::f64::consts::PI;
use std::time::Instant;

use faer::Mat;

use super::assembly::{
    assemble, cylindrical_frame, nodal_displacements, Assembled, AssemblyError, Component,
};
use super::brake_case::BrakeCase;
use super::craig_bampton::{CraigBampton, ReductionError};
use super::mesh::{cylindrical, uniform, Block, StructuredMesh};
use squeal_core::model::{Contact, Damping, DofLabel, Matrix, Model};

/// The labels of the reduced brake's dofs, as an FE program would number one
/// model of both parts: pad node `i` (0-based) is node `i + 1`, disc node `i`
/// is node `pad_nodes + i + 1`, directions 1–3 in each contact node's
/// cylindrical frame (radial, tangential, axial); the fixed-interface modes of
/// the pad, then of the disc, are internal nodes −1, −2, … with direction 1
/// (as Abaqus labels the generalized dofs of a substructure).
fn brake_labels(
    contact_nodes: &[(usize, usize)],
    load_nodes: &[usize],
    pad_nodes: usize,
    pad_modes: usize,
    disc_modes: usize,
) -> Vec<DofLabel> {
    let node = |i: usize| i as i64 + 1;
    let disc_node = |i: usize| (pad_nodes + i) as i64 + 1;
    let internal = |k: usize| DofLabel::new(-(k as i64) - 1, 1);
    let frame = |n: i64| (1..=3).map(move |d| DofLabel::new(n, d));
    let pad = contact_nodes.iter().flat_map(|&(p, _)| frame(node(p)));
    let piston = load_nodes.iter().map(|&n| DofLabel::new(node(n), 3));
    let disc = contact_nodes.iter().flat_map(|&(_, d)| frame(disc_node(d)));
    pad.chain(piston)
        .chain((0..pad_modes).map(internal))
        .chain(disc)
        .chain((pad_modes..pad_modes + disc_modes).map(internal))
        .collect()
}

/// One reduced component.
#[derive(Clone, Debug)]
pub struct ReducedComponent {
    pub component: Component,
    pub assembled: Assembled,
    pub reduction: CraigBampton,
    /// Offset of its reduced coordinates in the coupled model.
    pub offset: usize,
}

impl ReducedComponent {
    /// Nodal displacements (global frame) of this component from the coupled
    /// reduced coordinates `q` (length = coupled model size).
    pub fn nodal_field(&self, q: &[f64]) -> Vec<[f64; 3]> {
        let r = self.reduction.size();
        let free = self.reduction.expand(&q[self.offset..self.offset + r]);
        nodal_displacements(&self.component, &self.assembled, &free)
    }
}

/// The built brake: the reduced model and everything needed to recover and
/// display FE fields.
#[derive(Clone, Debug)]
pub struct BrakeBuild {
    pub case: BrakeCase,
    pub model: Model,
    pub pad: ReducedComponent,
    pub disc: ReducedComponent,
    /// (pad node, disc node) of each contact element, in model contact order.
    pub contact_nodes: Vec<(usize, usize)>,
    /// Loaded pad back-face nodes.
    pub load_nodes: Vec<usize>,
    /// Wall time of each build step \[s\].
    pub timings: Vec<(String, f64)>,
}

/// Why a build failed.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error("{0}: {1}")]
    Assembly(&'static str, AssemblyError),
    #[error("{0}: {1}")]
    Reduction(&'static str, ReductionError),
    #[error("{0}")]
    Geometry(String),
}

/// The grids of both bodies and where the pad lies on the disc grid.
struct Grids {
    pad: Block,
    disc: Block,
    /// Index of the pad's first radial line in the disc's radial lines.
    disc_r_offset: usize,
}

fn grids(case: &BrakeCase) -> Grids {
    let (d, p, m) = (&case.disc, &case.pad, &case.mesh);
    let arc = p.arc_deg.to_radians();
    let t0 = p.centre_deg.to_radians() - 0.5 * arc;
    let pad_r = uniform(p.inner_radius, p.outer_radius, m.pad_radial);
    let pad_t = uniform(t0, t0 + arc, m.pad_tangential);
    let pad = Block {
        u: pad_r.clone(),
        v: pad_t,
        w: uniform(-p.thickness, 0.0, m.pad_thickness),
        periodic_v: false,
    };
    // The disc has its own (coarser or equal) grid under the pad; it only has to
    // pass through the contact nodes.
    let dr = (p.outer_radius - p.inner_radius) / m.disc_radial_under_pad as f64;
    let mut disc_r = Vec::new();
    let tiny = 1e-9;
    if p.inner_radius - d.inner_radius > tiny {
        let n = ((p.inner_radius - d.inner_radius) / dr).ceil().max(1.0) as usize;
        disc_r.extend(uniform(d.inner_radius, p.inner_radius, n).into_iter().take(n));
    }
    let disc_r_offset = disc_r.len();
    disc_r.extend(uniform(p.inner_radius, p.outer_radius, m.disc_radial_under_pad));
    if d.outer_radius - p.outer_radius > tiny {
        let n = ((d.outer_radius - p.outer_radius) / dr).ceil().max(1.0) as usize;
        disc_r.extend(uniform(p.outer_radius, d.outer_radius, n).into_iter().skip(1));
    }
    let dt = arc / m.disc_tangential_under_pad as f64 * m.disc_angular_coarsening;
    let rest = 2.0 * PI - arc;
    let n_rest = (rest / dt).ceil().max(2.0) as usize;
    let mut disc_t = uniform(t0, t0 + arc, m.disc_tangential_under_pad);
    disc_t.extend(uniform(t0 + arc, t0 + 2.0 * PI, n_rest).into_iter().skip(1));
    let disc = Block {
        u: disc_r,
        v: disc_t,
        w: uniform(0.0, d.thickness, m.disc_thickness),
        periodic_v: true,
    };
    Grids {
        pad,
        disc,
        disc_r_offset,
    }
}

/// Builds the reduced brake model of `case`, reporting each step to `progress`.
pub fn build(case: &BrakeCase, progress: &mut dyn FnMut(&str)) -> Result<BrakeBuild, BuildError> {
    case.validate().map_err(|e| BuildError::Geometry(e.to_string()))?;
    let mut timings = Vec::new();
    let mut clock = Instant::now();
    let mut lap = |name: &str, timings: &mut Vec<(String, f64)>| {
        timings.push((name.to_string(), clock.elapsed().as_secs_f64()));
        clock = Instant::now();
    };
    progress("meshing disc and pad");
    let g = grids(case);
    let (p, m) = (&case.pad, &case.mesh);
    let pad_mesh = StructuredMesh::new(g.pad.clone(), cylindrical);
    let disc_mesh = StructuredMesh::new(g.disc.clone(), cylindrical);

    let fr = |f: f64, n: usize| (f * n as f64).round() as usize;
    let mut contact_nodes = Vec::new();
    for &a in &p.contact_fractions {
        for &b in &p.contact_fractions {
            let (ir, it) = (fr(a, m.pad_radial), fr(b, m.pad_tangential));
            let pn = pad_mesh.node_on_lines(ir, it, m.pad_thickness);
            let (jr, jt) = (fr(a, m.disc_radial_under_pad), fr(b, m.disc_tangential_under_pad));
            let dn = disc_mesh.node_on_lines(g.disc_r_offset + jr, jt, 0);
            match (pn, dn) {
                (Some(pn), Some(dn)) => contact_nodes.push((pn, dn)),
                _ => {
                    return Err(BuildError::Geometry(format!(
                        "no node at contact fraction ({a}, {b})"
                    )))
                }
            }
        }
    }
    for &(pn, dn) in &contact_nodes {
        let (a, b) = (pad_mesh.mesh.nodes[pn], disc_mesh.mesh.nodes[dn]);
        let dist = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
        if dist > 1e-9 {
            return Err(BuildError::Geometry(format!(
                "contact nodes do not coincide ({dist:e} m apart)"
            )));
        }
    }
    let mut load_nodes = Vec::new();
    for &a in &p.load_fractions {
        for &b in &p.load_fractions {
            let n = pad_mesh
                .node_on_lines(fr(a, m.pad_radial), fr(b, m.pad_tangential), 0)
                .ok_or_else(|| {
                    BuildError::Geometry(format!("no back-face node at load fraction ({a}, {b})"))
                })?;
            load_nodes.push(n);
        }
    }
    lap("mesh", &mut timings);

    // Pad: cylindrical frames at contact nodes, pad-centre frame on the back face
    // (abutment springs along its radial and tangential axes).
    let back = pad_mesh.nodes_where(2, -p.thickness, 1e-12);
    let mut pad = Component::new(pad_mesh.mesh.clone(), p.material);
    let centre = p.centre_deg.to_radians();
    let centre_frame = cylindrical_frame([centre.cos(), centre.sin(), 0.0]);
    let k_node = p.abutment_stiffness / back.len() as f64;
    for &n in &back {
        pad.frames[n] = Some(centre_frame);
        if k_node > 0.0 {
            pad.springs.push((3 * n, k_node));
            pad.springs.push((3 * n + 1, k_node));
        }
    }
    for &(pn, _) in &contact_nodes {
        pad.frames[pn] = Some(cylindrical_frame(pad.mesh.nodes[pn]));
    }
    let mut disc = Component::new(disc_mesh.mesh.clone(), case.disc.material);
    for n in disc_mesh.nodes_where(0, case.disc.inner_radius, 1e-12) {
        disc.clamp_node(n);
    }
    for &(_, dn) in &contact_nodes {
        disc.frames[dn] = Some(cylindrical_frame(disc.mesh.nodes[dn]));
    }

    progress(&format!(
        "assembling pad ({} dofs) and disc ({} dofs)",
        pad.dofs(),
        disc.dofs()
    ));
    let pad_a = assemble(&pad).map_err(|e| BuildError::Assembly("pad", e))?;
    let disc_a = assemble(&disc).map_err(|e| BuildError::Assembly("disc", e))?;
    lap("assembly", &mut timings);

    let free = |a: &Assembled, d: usize| {
        a.dof_to_free[d].ok_or_else(|| BuildError::Geometry(format!("dof {d} is fixed")))
    };
    let mut pad_boundary = Vec::new();
    for &(pn, _) in &contact_nodes {
        for i in 0..3 {
            pad_boundary.push(free(&pad_a, 3 * pn + i)?);
        }
    }
    for &n in &load_nodes {
        pad_boundary.push(free(&pad_a, 3 * n + 2)?);
    }
    let mut disc_boundary = Vec::new();
    for &(_, dn) in &contact_nodes {
        for i in 0..3 {
            disc_boundary.push(free(&disc_a, 3 * dn + i)?);
        }
    }
    progress(&format!("Craig-Bampton: pad, {} modes", p.modes));
    let pad_r = CraigBampton::reduce(
        pad_a.stiffness.as_ref(),
        pad_a.mass.as_ref(),
        &pad_boundary,
        p.modes,
    )
    .map_err(|e| BuildError::Reduction("pad", e))?;
    lap("pad reduction", &mut timings);
    progress(&format!("Craig-Bampton: disc, {} modes", case.disc.modes));
    let disc_r = CraigBampton::reduce(
        disc_a.stiffness.as_ref(),
        disc_a.mass.as_ref(),
        &disc_boundary,
        case.disc.modes,
    )
    .map_err(|e| BuildError::Reduction("disc", e))?;
    lap("disc reduction", &mut timings);

    // Coupling: block-diagonal matrices, contacts between the boundary dofs.
    let (np, nd) = (pad_r.size(), disc_r.size());
    let n = np + nd;
    let mut k = Mat::<f64>::zeros(n, n);
    let mut mm = Mat::<f64>::zeros(n, n);
    for i in 0..np {
        for j in 0..np {
            k[(i, j)] = pad_r.stiffness[(i, j)];
            mm[(i, j)] = pad_r.mass[(i, j)];
        }
    }
    for i in 0..nd {
        for j in 0..nd {
            k[(np + i, np + j)] = disc_r.stiffness[(i, j)];
            mm[(np + i, np + j)] = disc_r.mass[(i, j)];
        }
    }
    let contacts: Vec<Contact> = (0..contact_nodes.len())
        .map(|c| Contact {
            pad_normal: 3 * c + 2,
            disc_normal: Some(np + 3 * c + 2),
            pad_tangent: 3 * c + 1,
            disc_tangent: Some(np + 3 * c + 1),
            kl: case.contact.kl,
            knl: case.contact.knl,
            sliding: 1.0,
            gap: 0.0,
        })
        .collect();
    let nc = 3 * contact_nodes.len();
    let per_node = case.load.total / load_nodes.len() as f64;
    let load = (0..load_nodes.len()).map(|l| (nc + l, per_node)).collect();
    let nonlinear: Vec<usize> = (0..nc).chain(np..np + nc).collect();
    let model = Model {
        name: case.name.clone(),
        mass: Matrix::from_dense(&mm),
        stiffness: Matrix::from_dense(&k),
        damping: Damping::Rayleigh {
            alpha: case.damping.alpha,
            beta: case.damping.beta,
        },
        load,
        mu: case.contact.mu,
        contacts,
        nonlinear_dofs: Some(nonlinear),
        labels: Some(brake_labels(
            &contact_nodes,
            &load_nodes,
            pad.mesh.nodes.len(),
            pad_r.normal_modes.ncols(),
            disc_r.normal_modes.ncols(),
        )),
    };
    lap("coupling", &mut timings);
    Ok(BrakeBuild {
        case: case.clone(),
        model,
        pad: ReducedComponent {
            component: pad,
            assembled: pad_a,
            reduction: pad_r,
            offset: 0,
        },
        disc: ReducedComponent {
            component: disc,
            assembled: disc_a,
            reduction: disc_r,
            offset: np,
        },
        contact_nodes,
        load_nodes,
        timings,
    })
}

/// Both meshes as one, pad first: points, hex20 cells and a body id per cell
/// (0 = pad, 1 = disc), for VTK output.
#[derive(Clone, Debug)]
pub struct CombinedMesh {
    pub points: Vec<[f64; 3]>,
    pub elements: Vec<[usize; 20]>,
    pub bodies: Vec<i32>,
}

impl BrakeBuild {
    /// The pad and disc meshes as one.
    pub fn combined_mesh(&self) -> CombinedMesh {
        let pm = &self.pad.component.mesh;
        let dm = &self.disc.component.mesh;
        let off = pm.nodes.len();
        let mut points = pm.nodes.clone();
        points.extend(&dm.nodes);
        let mut elements = pm.elements.clone();
        elements.extend(dm.elements.iter().map(|e| e.map(|n| n + off)));
        let mut bodies = vec![0; pm.elements.len()];
        bodies.extend(std::iter::repeat_n(1, dm.elements.len()));
        CombinedMesh {
            points,
            elements,
            bodies,
        }
    }

    /// The FE displacement field (3 values per node of [`Self::combined_mesh`],
    /// global frame) recovered from the coupled reduced coordinates `q`.
    pub fn field(&self, q: &[f64]) -> Vec<f64> {
        let mut out = Vec::new();
        for c in [&self.pad, &self.disc] {
            for u in c.nodal_field(q) {
                out.extend(u);
            }
        }
        out
    }
}

/// What a coupled mode is made of, from its FE recovery: the disc's share of the
/// kinetic energy, its nodal-diameter count and whether it is out-of-plane.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct ModeCharacter {
    /// Share of the modal mass (qᵀ M q) carried by the disc, 0…1.
    pub disc_share: f64,
    /// Nodal diameters n of the disc's out-of-plane motion on its outer edge (the
    /// cos nθ / sin nθ content that dominates), n ≤ 12.
    pub nodal_diameters: usize,
    /// Share of the disc's displacement that is normal to the disc (u_z), 0…1.
    pub out_of_plane: f64,
}

/// The nodal-diameter count n ≤ `n_max` of an out-of-plane field w(θ) sampled as
/// (θ, w) pairs around a circle: the n with the largest Fourier amplitude
/// (a₀ = |Σw|/N, aₙ = 2√((Σw cos nθ)² + (Σw sin nθ)²)/N).
pub fn dominant_nodal_diameters(samples: &[(f64, f64)], n_max: usize) -> usize {
    let amplitude = |n: usize| {
        let (mut c, mut s) = (0.0, 0.0);
        for &(t, w) in samples {
            c += w * (n as f64 * t).cos();
            s += w * (n as f64 * t).sin();
        }
        (c * c + s * s).sqrt() * if n == 0 { 1.0 } else { 2.0 }
    };
    (0..=n_max)
        .max_by(|&a, &b| amplitude(a).total_cmp(&amplitude(b)))
        .unwrap_or(0)
}

impl BrakeBuild {
    /// The character of a coupled mode with reduced shape `q` (real part of a complex mode).
    pub fn mode_character(&self, q: &[f64]) -> ModeCharacter {
        let energy = |c: &ReducedComponent| {
            let r = c.reduction.size();
            let qc = &q[c.offset..c.offset + r];
            let mut e = 0.0;
            for i in 0..r {
                for j in 0..r {
                    e += qc[i] * c.reduction.mass[(i, j)] * qc[j];
                }
            }
            e.abs()
        };
        let (ep, ed) = (energy(&self.pad), energy(&self.disc));
        let u = self.disc.nodal_field(q);
        let nodes = &self.disc.component.mesh.nodes;
        let par = &self.disc.component.mesh.parametric;
        let ro = self.case.disc.outer_radius;
        let (mut uz2, mut u2) = (0.0, 0.0);
        for v in &u {
            uz2 += v[2] * v[2];
            u2 += v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        }
        let edge: Vec<usize> = (0..nodes.len())
            .filter(|&n| (par[n][0] - ro).abs() < 1e-12)
            .collect();
        let rim: Vec<(f64, f64)> = edge.iter().map(|&k| (par[k][1], u[k][2])).collect();
        let nodal_diameters = dominant_nodal_diameters(&rim, 12);
        ModeCharacter {
            disc_share: if ep + ed > 0.0 { ed / (ep + ed) } else { 0.0 },
            nodal_diameters,
            out_of_plane: if u2 > 0.0 { uz2 / u2 } else { 0.0 },
        }
    }
}

/// The built brake without its Craig–Bampton reduction: every free FE dof of
/// pad and disc, with the same contacts, load and damping. Its matrices are
/// those of the assembly; a model of this size (about 11 000 dofs for the
/// built-in case) is for the sparse CEA.
pub fn unreduced(b: &BrakeBuild) -> Model {
    let np = b.pad.assembled.free_to_dof.len();
    let n = np + b.disc.assembled.free_to_dof.len();
    // Reduced row → full row, for the physical (boundary) dofs the contacts and the load use.
    let mut map = vec![0; b.model.dofs()];
    for (j, &f) in b.pad.reduction.boundary.iter().enumerate() {
        map[b.pad.offset + j] = f;
    }
    for (j, &f) in b.disc.reduction.boundary.iter().enumerate() {
        map[b.disc.offset + j] = np + f;
    }
    let (mut stiffness, mut mass) = (Vec::new(), Vec::new());
    for (c, off) in [(&b.pad, 0), (&b.disc, np)] {
        for (a, out) in [
            (&c.assembled.stiffness, &mut stiffness),
            (&c.assembled.mass, &mut mass),
        ] {
            out.extend(a.triplet_iter().map(|t| (off + t.row, off + t.col, *t.val)));
        }
    }
    let stiffness = Matrix::from_entries(n, stiffness).expect("component dofs lie in the model");
    let mass = Matrix::from_entries(n, mass).expect("component dofs lie in the model");
    let contacts = b
        .model
        .contacts
        .iter()
        .map(|c| Contact {
            pad_normal: map[c.pad_normal],
            disc_normal: c.disc_normal.map(|d| map[d]),
            pad_tangent: map[c.pad_tangent],
            disc_tangent: c.disc_tangent.map(|d| map[d]),
            ..c.clone()
        })
        .collect();
    Model {
        name: format!("{}-unreduced", b.model.name),
        mass,
        stiffness,
        damping: b.model.damping.clone(),
        load: b.model.load.iter().map(|&(d, f)| (map[d], f)).collect(),
        mu: b.model.mu,
        contacts,
        nonlinear_dofs: None,
        labels: None,
    }
}

/// The built brake's reduced model grown to `dofs` dofs by generated
/// fixed-interface modes above its band, as a Craig–Bampton reduction that kept
/// many more modes would be: half for the pad, half for the disc, unit modal
/// mass, frequencies spread evenly from 1.5 to 15 times the component's highest
/// kept mode, each coupled to its component's boundary dofs through the mass
/// matrix by a deterministic pseudo-random vector. The couplings are scaled so
/// that the boundary mass's Schur complement keeps at least half its smallest
/// eigenvalue: the mass matrix stays positive definite. For the benchmarks of
/// the sparse CEA.
pub fn with_extra_modes(b: &BrakeBuild, dofs: usize) -> Model {
    let base = &b.model;
    let n0 = base.dofs();
    let extra = dofs.saturating_sub(n0);
    let mut model = base.clone();
    model.name = format!("{}-{}dofs", base.name, n0 + extra);
    model.labels = None;
    let (mut mass, mut stiffness): (Vec<_>, Vec<_>) =
        (base.mass.entries().collect(), base.stiffness.entries().collect());
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let parts = [&b.pad, &b.disc];
    let scales = parts.map(|c| coupling_scale(base, c.offset, c.reduction.boundary.len(), extra.div_ceil(2)));
    for k in 0..extra {
        let c = parts[k % 2];
        let nb = c.reduction.boundary.len();
        let kept = c.reduction.normal_modes.ncols();
        let omega_top = (0..kept)
            .map(|m| base.stiffness[(c.offset + nb + m, c.offset + nb + m)])
            .fold(0.0, f64::max)
            .sqrt();
        let share = (k / 2) as f64 / (extra / 2).max(1) as f64;
        let row = n0 + k;
        mass.push((row, row, 1.0));
        stiffness.push((row, row, (omega_top * (1.5 + 13.5 * share)).powi(2)));
        let scale = scales[k % 2];
        for i in 0..nb {
            let v = scale * next() / (nb as f64).sqrt();
            mass.push((c.offset + i, row, v));
            mass.push((row, c.offset + i, v));
        }
    }
    model.mass = Matrix::from_entries(n0 + extra, mass).expect("generated rows lie in the model");
    model.stiffness = Matrix::from_entries(n0 + extra, stiffness).expect("generated rows lie in the model");
    if let Some(nl) = &mut model.nonlinear_dofs {
        nl.sort_unstable();
    }
    model
}

/// The coupling size that keeps M_bb − Σ m mᵀ ≥ ½ λ_min(M_bb − M_bm M_mb) for
/// `count` generated modes of a component whose boundary rows start at `offset`.
fn coupling_scale(model: &Model, offset: usize, nb: usize, count: usize) -> f64 {
    let n = model.dofs();
    let modal: Vec<usize> = (0..n).filter(|&j| j < offset || j >= offset + nb).collect();
    let schur = Mat::<f64>::from_fn(nb, nb, |i, j| {
        let coupled: f64 = modal
            .iter()
            .map(|&m| model.mass[(offset + i, m)] * model.mass[(m, offset + j)] / model.mass[(m, m)])
            .sum();
        model.mass[(offset + i, offset + j)] - coupled
    });
    let lambda_min = schur
        .self_adjoint_eigenvalues(faer::Side::Lower)
        .map(|e| e.into_iter().fold(f64::INFINITY, f64::min))
        .unwrap_or(0.0)
        .max(0.0);
    // Each generated column has |m|² ≤ scale², and Σ m mᵀ ≤ count·scale².
    (0.5 * lambda_min / count.max(1) as f64).sqrt()
}
