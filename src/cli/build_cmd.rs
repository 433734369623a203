//! `squeal model build` and `squeal model case`: the FE brake (disc + pad) →
//! Craig–Bampton → the reduced model files, with VTK files of the mesh and of
//! mode shapes.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use squeal::atomic_file::write_atomic;
use squeal::build::{write_build, BuildWriteError, VtkRequest};
use squeal::fe::brake::BrakeBuild;
use squeal::fe::brake_case::BrakeCase;
use squeal::source::{build_brake, load_case};

use super::errors::{case_failure, file_failure};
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

/// Builds the brake of a case, with a spinner unless `quiet`.
fn build_case(case: &BrakeCase, quiet: bool) -> Result<BrakeBuild, Failure> {
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new_spinner()
    };
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {msg}").expect("valid template"),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    let r = build_brake(case, &mut |msg| bar.set_message(msg.to_string()));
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

pub fn run(a: BuildArgs) -> CmdResult {
    let start = Instant::now();
    let case = load_case(a.case.as_deref(), &a.set).map_err(case_failure)?;
    if let Some(mu) = a.mu.filter(|mu| !(mu.is_finite() && *mu >= 0.0)) {
        return Err(Failure::bad_input(anyhow::anyhow!(
            "--mu {mu}: μ must be a non-negative number"
        )));
    }
    let b = build_case(&case, a.quiet)?;
    let vtk = (!a.no_vtk).then(|| VtkRequest {
        modes: a.vtk_modes,
        mu: a.mu.unwrap_or(case.contact.mu),
    });
    let w = write_build(&b, &case, &a.out, vtk, start).map_err(|e| match e {
        BuildWriteError::File(f) => file_failure(f),
        e => Failure::not_converged(e),
    })?;
    if !a.quiet {
        let r = &w.report;
        println!(
            "brake model: {} dofs ({} nonlinear) from {} + {} FE dofs (pad + disc), built in {:.1} s",
            r.dofs, r.nonlinear_dofs, r.fe_free_dofs[0], r.fe_free_dofs[1], r.wall_time_s
        );
        println!("wrote {}", w.model.display());
        if let (Some((dir, real, complex)), Some(v)) = (&w.vtk, vtk) {
            println!(
                "wrote {} (mesh, {real} real modes, {complex} complex modes at μ = {}; the .pvd 'time' is the frequency in Hz)",
                dir.display(),
                v.mu
            );
        }
    }
    Ok(())
}

/// The stem a model file gets from its name.
pub fn stem_of(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() {
        "model".into()
    } else {
        s
    }
}

/// Writes `model` into `out` as `stem` and names the files.
pub fn write_model(model: &squeal::Model, out: &Path, stem: &str) -> CmdResult {
    let w = model.write(out, stem).map_err(|e| {
        Failure::io(anyhow::anyhow!(
            "cannot write the model into {}: {e}",
            out.display()
        ))
    })?;
    println!("wrote {}", w.toml.display());
    for m in &w.matrices {
        println!("wrote {}", m.display());
    }
    Ok(())
}
