//! The FE brake of a case written out: the reduced model (TOML + Matrix
//! Market), the case, `build.json` with the frictionless coupled modes, and
//! VTK files of the mesh, the real modes and the complex modes at μ.

use std::path::{Path, PathBuf};
use std::time::Instant;

use faer::Mat;
use squeal_core::atomic_file::write_atomic;
use squeal_core::model::format;
use squeal_fe::brake::BrakeBuild;
use squeal_fe::brake_case::BrakeCase;
use squeal_fe::vtk::{write_pvd, write_vtu, PointField};
use squeal_stability::cea::FirstOrder;
use squeal_stability::statics::{solve_static, StaticOptions};

use crate::results::{BuildFile, CoupledMode, ResultFileError};

/// The VTK files to write: how many real and complex modes, and the μ of
/// the complex ones.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VtkRequest {
    pub modes: usize,
    pub mu: f64,
}

/// Why the written build failed.
#[derive(Debug, thiserror::Error)]
pub enum BuildWriteError {
    #[error(transparent)]
    File(#[from] ResultFileError),
    /// The statics or the eigen-analysis of the mode shapes failed.
    #[error("{what}: {message}")]
    Modes { what: &'static str, message: String },
}

/// What was written.
pub struct Written {
    pub report: BuildFile,
    /// The model file.
    pub model: PathBuf,
    /// The VTK folder, with the numbers of real and complex modes in it.
    pub vtk: Option<(PathBuf, usize, usize)>,
}

/// Writes the brake `b` of `case` into `out` (file stem `brake`), with VTK
/// files when asked; `start` is when the build began (for its wall time).
pub fn write_build(
    b: &BrakeBuild,
    case: &BrakeCase,
    out: &Path,
    vtk: Option<VtkRequest>,
    start: Instant,
) -> Result<Written, BuildWriteError> {
    let real_modes = frictionless_modes(b)?;
    let w = format::write_model(&b.model, out, "brake").map_err(|source| ResultFileError::Write {
        path: out.to_path_buf(),
        source,
    })?;
    let case_path = out.join("case.toml");
    write_atomic(&case_path, |f| f.write_all(case.to_toml().as_bytes())).map_err(|source| {
        ResultFileError::Write {
            path: case_path.clone(),
            source,
        }
    })?;
    let report = report(b, case, &real_modes, start);
    report.write(&out.join("build.json"))?;
    let vtk = match vtk {
        Some(v) => {
            let dir = out.join("vtk");
            let (real, complex) = write_shapes(b, &real_modes, v, &dir)?;
            Some((dir, real, complex))
        }
        None => None,
    };
    Ok(Written {
        report,
        model: w.toml,
        vtk,
    })
}

fn report(b: &BrakeBuild, case: &BrakeCase, real_modes: &[(f64, Vec<f64>)], start: Instant) -> BuildFile {
    let hz = |w2: &[f64]| {
        w2.iter()
            .map(|v| v.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
            .collect()
    };
    BuildFile {
        case: case.clone(),
        dofs: b.model.dofs(),
        nonlinear_dofs: b.model.nonlinear_dof_list().len(),
        fe_nodes: [
            b.pad.component.mesh.nodes.len(),
            b.disc.component.mesh.nodes.len(),
        ],
        fe_elements: [
            b.pad.component.mesh.elements.len(),
            b.disc.component.mesh.elements.len(),
        ],
        fe_free_dofs: [
            b.pad.assembled.free_to_dof.len(),
            b.disc.assembled.free_to_dof.len(),
        ],
        pad_fixed_interface_hz: hz(&b.pad.reduction.modal_eigenvalues),
        disc_fixed_interface_hz: hz(&b.disc.reduction.modal_eigenvalues),
        contact_positions: b
            .contact_nodes
            .iter()
            .map(|&(p, _)| b.pad.component.mesh.nodes[p])
            .collect(),
        load_positions: b
            .load_nodes
            .iter()
            .map(|&n| b.pad.component.mesh.nodes[n])
            .collect(),
        coupled_modes: real_modes
            .iter()
            .take_while(|(f, _)| *f <= 3000.0)
            .map(|(f, q)| CoupledMode {
                frequency_hz: *f,
                character: b.mode_character(q),
            })
            .collect(),
        timings_s: b.timings.clone(),
        wall_time_s: start.elapsed().as_secs_f64(),
    }
}

/// Frictionless coupled modes at the static equilibrium (μ = 0), undamped:
/// (frequency, real reduced shape), ascending in frequency.
fn frictionless_modes(b: &BrakeBuild) -> Result<Vec<(f64, Vec<f64>)>, BuildWriteError> {
    let model = &b.model;
    let zero = Mat::<f64>::zeros(model.dofs(), model.dofs());
    let err = |e: &dyn std::fmt::Display| BuildWriteError::Modes {
        what: "frictionless modes",
        message: e.to_string(),
    };
    let s0 = solve_static(model, 0.0, &StaticOptions::default()).map_err(|e| err(&e))?;
    let fo =
        FirstOrder::new(&model.mass.to_dense(), &zero, &model.stiffness.to_dense()).map_err(|e| err(&e))?;
    let spec = fo.spectrum(&s0.tangent, false).map_err(|e| err(&e))?;
    Ok(spec
        .modes
        .iter()
        .map(|m| (m.frequency_hz(), m.shape.iter().map(|c| c.re).collect()))
        .collect())
}

/// Writes mesh.vtu, the first `v.modes` of the frictionless `real_modes` and
/// the complex CEA modes at `v.mu`, with a .pvd of each family (its 'time'
/// is the frequency in Hz); returns the numbers of real and complex modes.
fn write_shapes(
    b: &BrakeBuild,
    real_modes: &[(f64, Vec<f64>)],
    v: VtkRequest,
    dir: &Path,
) -> Result<(usize, usize), BuildWriteError> {
    let mesh = b.combined_mesh();
    let io = |p: &Path, source: std::io::Error| ResultFileError::Write {
        path: p.to_path_buf(),
        source,
    };
    let vtu = |path: &Path, fields: &[PointField<'_>]| {
        write_atomic(path, |w| {
            write_vtu(&mut &mut *w, &mesh.points, &mesh.elements, &mesh.bodies, fields)
        })
        .map_err(|e| io(path, e))
    };
    vtu(&dir.join("mesh.vtu"), &[])?;
    let model = &b.model;
    let d = model.damping_matrix();
    let err = |e: &dyn std::fmt::Display| BuildWriteError::Modes {
        what: "mode shapes",
        message: e.to_string(),
    };
    let smu = solve_static(model, v.mu, &StaticOptions::default()).map_err(|e| err(&e))?;
    let cea =
        FirstOrder::new(&model.mass.to_dense(), &d, &model.stiffness.to_dense()).map_err(|e| err(&e))?;
    let spec = cea.spectrum(&smu.tangent, false).map_err(|e| err(&e))?;
    let mut real_entries = Vec::new();
    for (i, (f, q)) in real_modes.iter().take(v.modes).enumerate() {
        let u = b.field(q);
        let name = format!("real_mode_{i:02}.vtu");
        vtu(
            &dir.join(&name),
            &[PointField {
                name: "displacement",
                components: 3,
                values: &u,
            }],
        )?;
        real_entries.push((*f, name));
    }
    let mut complex_entries = Vec::new();
    for (i, m) in spec.modes.iter().take(v.modes).enumerate() {
        let re: Vec<f64> = m.shape.iter().map(|c| c.re).collect();
        let im: Vec<f64> = m.shape.iter().map(|c| c.im).collect();
        let (ur, ui) = (b.field(&re), b.field(&im));
        let amp: Vec<f64> = ur
            .chunks(3)
            .zip(ui.chunks(3))
            .map(|(a, c)| (0..3).map(|k| a[k] * a[k] + c[k] * c[k]).sum::<f64>().sqrt())
            .collect();
        let name = format!("complex_mode_{i:02}.vtu");
        vtu(
            &dir.join(&name),
            &[
                PointField {
                    name: "real",
                    components: 3,
                    values: &ur,
                },
                PointField {
                    name: "imag",
                    components: 3,
                    values: &ui,
                },
                PointField {
                    name: "amplitude",
                    components: 1,
                    values: &amp,
                },
            ],
        )?;
        complex_entries.push((m.frequency_hz(), name));
    }
    for (file, entries) in [
        ("real_modes.pvd", &real_entries),
        ("complex_modes.pvd", &complex_entries),
    ] {
        let e: Vec<(f64, &str)> = entries.iter().map(|(f, n)| (*f, n.as_str())).collect();
        let p = dir.join(file);
        write_atomic(&p, |w| write_pvd(&mut &mut *w, &e)).map_err(|x| io(&p, x))?;
    }
    Ok((real_entries.len(), complex_entries.len()))
}
