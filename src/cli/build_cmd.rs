//! `squeal model build` and `squeal model case`: the FE brake (disc + pad) →
//! Craig–Bampton → the reduced model files, with VTK files of the mesh and of
//! mode shapes.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use faer::Mat;
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use squeal::atomic_file::write_atomic;
use squeal::fe::brake::{build, BrakeBuild};
use squeal::fe::brake_case::BrakeCase;
use squeal::fe::vtk::{write_pvd, write_vtu, PointField};
use squeal::model::format;
use squeal::stability::cea::FirstOrder;
use squeal::statics::newton::{solve_static, StaticOptions};

use super::output::write_json;
use super::{CmdResult, Failure};

#[derive(Args)]
pub struct BuildArgs {
    /// Brake case file (TOML); default: the built-in paper case (see `squeal model case`).
    #[arg(value_name = "CASE")]
    pub case: Option<PathBuf>,
    /// Override a case parameter, e.g. --set disc.thickness=0.012 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "brake-model")]
    pub out: PathBuf,
    /// Friction coefficient of the complex modes written as VTK (default: the case's μ).
    #[arg(long)]
    pub mu: Option<f64>,
    /// Number of real (frictionless) and complex modes written as VTK files.
    #[arg(long, default_value_t = 12)]
    pub vtk_modes: usize,
    /// Skip the VTK files.
    #[arg(long)]
    pub no_vtk: bool,
    /// No progress display.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Args)]
pub struct CaseArgs {
    /// Write the case here instead of printing it.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

/// Reads a case file (or the built-in one) with overrides.
pub fn load_case(path: Option<&Path>, set: &[String]) -> Result<BrakeCase, Failure> {
    let (text, name) = match path {
        Some(p) => (
            std::fs::read_to_string(p).map_err(|e| {
                Failure::bad_input(anyhow::anyhow!("cannot read the case file {}: {e}", p.display()))
            })?,
            p.display().to_string(),
        ),
        None => (String::new(), "the built-in brake case".to_string()),
    };
    BrakeCase::parse(&text, set).map_err(|e| {
        Failure::bad_input(anyhow::anyhow!(
            "{name}: field `{}`: {} (fix the value; `squeal model case` prints every field with its default)",
            e.field,
            e.message
        ))
    })
}

/// Builds the brake of a case, with a spinner unless `quiet`.
pub fn build_case(case: &BrakeCase, quiet: bool) -> Result<BrakeBuild, Failure> {
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new_spinner()
    };
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {msg}").expect("valid template"),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    let r = build(case, &mut |msg| bar.set_message(msg.to_string()));
    bar.finish_and_clear();
    r.map_err(|e| Failure::bad_input(anyhow::anyhow!("building the brake model failed: {e}")))
}

pub fn case(a: CaseArgs) -> CmdResult {
    let text = format!(
        "# The built-in brake case of squeal (every field optional; lengths in m, angles in deg).\n{}",
        BrakeCase::default().to_toml()
    );
    match a.out {
        Some(p) => write_atomic(&p, |w| w.write_all(text.as_bytes()))
            .map_err(|e| Failure::io(anyhow::anyhow!("cannot write {}: {e}", p.display()))),
        None => {
            print!("{text}");
            Ok(())
        }
    }
}

#[derive(Serialize)]
struct BuildReport<'a> {
    case: &'a BrakeCase,
    dofs: usize,
    nonlinear_dofs: usize,
    fe_nodes: [usize; 2],
    fe_elements: [usize; 2],
    fe_free_dofs: [usize; 2],
    pad_fixed_interface_hz: Vec<f64>,
    disc_fixed_interface_hz: Vec<f64>,
    contact_positions: Vec<[f64; 3]>,
    load_positions: Vec<[f64; 3]>,
    /// The frictionless coupled modes at the static state (μ = 0) below 3 kHz.
    coupled_modes: Vec<CoupledMode>,
    timings_s: Vec<(String, f64)>,
    wall_time_s: f64,
}

#[derive(Serialize)]
struct CoupledMode {
    frequency_hz: f64,
    #[serde(flatten)]
    character: squeal::fe::brake::ModeCharacter,
}

/// Frictionless coupled modes at the static equilibrium (μ = 0), undamped:
/// (frequency, real reduced shape), ascending in frequency.
fn frictionless_modes(b: &BrakeBuild) -> Result<Vec<(f64, Vec<f64>)>, Failure> {
    let model = &b.model;
    let zero = Mat::<f64>::zeros(model.dofs(), model.dofs());
    let err = |e: &dyn std::fmt::Display| Failure::not_converged(anyhow::anyhow!("frictionless modes: {e}"));
    let s0 = solve_static(model, 0.0, &StaticOptions::default()).map_err(|e| err(&e))?;
    let fo = FirstOrder::new(&model.mass, &zero, &model.stiffness).map_err(|e| err(&e))?;
    let spec = fo.spectrum(&s0.tangent, false).map_err(|e| err(&e))?;
    Ok(spec
        .modes
        .iter()
        .map(|m| (m.frequency_hz(), m.shape.iter().map(|c| c.re).collect()))
        .collect())
}

pub fn run(a: BuildArgs) -> CmdResult {
    let start = Instant::now();
    let case = load_case(a.case.as_deref(), &a.set)?;
    if let Some(mu) = a.mu {
        if !(mu.is_finite() && mu >= 0.0) {
            return Err(Failure::bad_input(anyhow::anyhow!(
                "--mu {mu}: μ must be a non-negative number"
            )));
        }
    }
    let b = build_case(&case, a.quiet)?;
    let real_modes = frictionless_modes(&b)?;
    let stem = "brake";
    let w = format::write_model(&b.model, &a.out, stem).map_err(|e| {
        Failure::io(anyhow::anyhow!(
            "cannot write the model into {}: {e}",
            a.out.display()
        ))
    })?;
    let case_path = a.out.join("case.toml");
    write_atomic(&case_path, |f| f.write_all(case.to_toml().as_bytes()))
        .map_err(|e| Failure::io(anyhow::anyhow!("cannot write {}: {e}", case_path.display())))?;
    let hz = |w2: &[f64]| {
        w2.iter()
            .map(|v| v.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
            .collect()
    };
    let report = BuildReport {
        case: &case,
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
    };
    write_json(&a.out.join("build.json"), &report)?;
    if !a.quiet {
        println!(
            "brake model: {} dofs ({} nonlinear) from {} + {} FE dofs (pad + disc), built in {:.1} s",
            report.dofs,
            report.nonlinear_dofs,
            report.fe_free_dofs[0],
            report.fe_free_dofs[1],
            report.wall_time_s
        );
        println!("wrote {}", w.toml.display());
    }
    if !a.no_vtk {
        write_shapes(
            &b,
            &real_modes,
            a.mu.unwrap_or(case.contact.mu),
            a.vtk_modes,
            &a.out.join("vtk"),
            a.quiet,
        )?;
    }
    Ok(())
}

/// Writes mesh.vtu, the first `count` of the frictionless `real_modes` and the
/// complex CEA modes at μ.
fn write_shapes(
    b: &BrakeBuild,
    real_modes: &[(f64, Vec<f64>)],
    mu: f64,
    count: usize,
    dir: &Path,
    quiet: bool,
) -> CmdResult {
    let mesh = b.combined_mesh();
    let io = |p: &Path, e: std::io::Error| Failure::io(anyhow::anyhow!("cannot write {}: {e}", p.display()));
    let vtu = |path: &Path, fields: &[PointField<'_>]| {
        write_atomic(path, |w| {
            write_vtu(&mut &mut *w, &mesh.points, &mesh.elements, &mesh.bodies, fields)
        })
        .map_err(|e| io(path, e))
    };
    vtu(&dir.join("mesh.vtu"), &[])?;
    let model = &b.model;
    let d = model.damping_matrix();
    let cea_err = |e: &dyn std::fmt::Display| Failure::not_converged(anyhow::anyhow!("mode shapes: {e}"));
    let smu = solve_static(model, mu, &StaticOptions::default()).map_err(|e| cea_err(&e))?;
    let cea = FirstOrder::new(&model.mass, &d, &model.stiffness).map_err(|e| cea_err(&e))?;
    let spec = cea.spectrum(&smu.tangent, false).map_err(|e| cea_err(&e))?;
    let mut real_entries = Vec::new();
    for (i, (f, q)) in real_modes.iter().take(count).enumerate() {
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
    for (i, m) in spec.modes.iter().take(count).enumerate() {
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
    if !quiet {
        println!(
            "wrote {} (mesh, {} real modes, {} complex modes at μ = {mu}; the .pvd 'time' is the frequency in Hz)",
            dir.display(),
            real_entries.len(),
            complex_entries.len()
        );
    }
    Ok(())
}
