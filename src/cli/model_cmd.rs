//! `squeal model …`: inspect, export and generate models.

use std::path::PathBuf;

use clap::{Args, Subcommand};
use squeal::model::checks::Severity;
use squeal::results::ModelInfoFile;

use super::build_cmd::{stem_of, write_model};
use super::errors::{file_failure, source_failure};
use super::source::ModelSource;
use super::CmdResult;

#[derive(Subcommand)]
pub enum ModelCommand {
    /// Sizes, contact elements, load and checks (symmetry and definiteness of M,
    /// symmetry of K and D, dof ranges, duplicate dofs).
    Info(InfoArgs),
    /// Read a model and write it back in the canonical interchange format.
    Export(ExportArgs),
    /// Write a built-in example model (hoffmann, two-mode) as model files.
    Example(ExampleArgs),
    /// Build the FE brake (disc + pad, 20-node hexahedra), reduce it by Craig–Bampton
    /// and write the reduced model, the case and VTK files of the mesh and mode shapes.
    /// Without CASE, the built-in paper case.
    Build(super::build_cmd::BuildArgs),
    /// Print (or write) the built-in brake case with every field and its default.
    Case(super::build_cmd::CaseArgs),
}

#[derive(Args)]
pub struct InfoArgs {
    #[command(flatten)]
    source: ModelSource,
    /// Also write the information as JSON.
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
}

#[derive(Args)]
pub struct ExportArgs {
    #[command(flatten)]
    source: ModelSource,
    /// Output folder.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// File stem of the written files (default: the model name).
    #[arg(long, value_name = "STEM")]
    name: Option<String>,
}

#[derive(Args)]
pub struct ExampleArgs {
    /// hoffmann or two-mode.
    name: String,
    /// Output folder.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Override a parameter, e.g. --set k1=1.2e5 (hoffmann: m, k1, k2, k3,
    /// alpha1, alpha2 [deg], c, knl, load, mu).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

pub fn run(cmd: ModelCommand) -> CmdResult {
    match cmd {
        ModelCommand::Info(a) => info(a),
        ModelCommand::Build(a) => super::build_cmd::run(a),
        ModelCommand::Case(a) => super::build_cmd::case(a),
        ModelCommand::Export(a) => {
            let model = a.source.load()?;
            let stem = a.name.unwrap_or_else(|| stem_of(&model.name));
            write_model(&model, &a.out, &stem)
        }
        ModelCommand::Example(a) => {
            let model = squeal::source::example(&a.name, &a.set, &mut |_| {}).map_err(source_failure)?;
            write_model(&model, &a.out, &a.name)
        }
    }
}

fn info(a: InfoArgs) -> CmdResult {
    let model = a.source.load()?;
    let (info, checks) = ModelInfoFile::of(&model);
    println!(
        "model       {} ({})",
        if model.name.is_empty() {
            "(unnamed)"
        } else {
            &model.name
        },
        a.source.describe()
    );
    println!(
        "dofs        {} = {} nonlinear + {} linear",
        info.dofs, info.nonlinear_dofs, info.linear_dofs
    );
    println!("friction    μ = {}", model.mu);
    println!("damping     {}", info.damping);
    println!(
        "load        {} dofs, total {:.6e} N",
        model.load.len(),
        info.total_load
    );
    for (d, v) in &model.load {
        println!("            dof {d:>5}  {v:>14.6e} N");
    }
    print_contacts(&model);
    println!("checks");
    for c in &checks {
        let tag = match c.severity {
            Severity::Pass => "pass",
            Severity::Warn => "WARN",
            Severity::Fail => "FAIL",
        };
        println!("  [{tag}] {:<24} {}", c.name, c.detail);
        if let (Some(h), true) = (c.hint, c.severity != Severity::Pass) {
            println!("         fix: {h}");
        }
    }
    if let Some(p) = &a.json {
        info.write(p).map_err(file_failure)?;
    }
    Ok(())
}

fn print_contacts(model: &squeal::Model) {
    println!("contacts    {}", model.contacts.len());
    if model.contacts.is_empty() {
        return;
    }
    println!(
        "            {:>3} {:>6} {:>6} {:>6} {:>6} {:>11} {:>11} {:>4} {:>10}",
        "#", "pad_n", "disc_n", "pad_t", "disc_t", "kl [N/m]", "knl [N/m³]", "sgn", "gap [m]"
    );
    let g = |d: Option<usize>| d.map_or("ground".to_string(), |d| d.to_string());
    for (i, c) in model.contacts.iter().enumerate() {
        println!(
            "            {:>3} {:>6} {:>6} {:>6} {:>6} {:>11.4e} {:>11.4e} {:>+4} {:>10.3e}",
            i,
            c.pad_normal,
            g(c.disc_normal),
            c.pad_tangent,
            g(c.disc_tangent),
            c.kl,
            c.knl,
            c.sliding as i32,
            c.gap
        );
    }
}
