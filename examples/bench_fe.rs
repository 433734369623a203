//! FE benchmarks: building the default brake model, and the sparse
//! eigensolver on an 86 400-dof disc. Run with
//!
//!     cargo run --release --example bench_fe
//!
//! Prints wall times measured in this run (the machines are shared: compare
//! the ratios, not the absolute numbers, across runs).

use std::time::Instant;

use squeal::fe::assembly::{assemble, Component};
use squeal::fe::brake::build;
use squeal::fe::brake_case::BrakeCase;
use squeal::fe::mesh::{cylindrical, uniform, Block, StructuredMesh};
use squeal::fe::sparse_eigen::lowest_modes;

fn main() {
    let case = BrakeCase::default();
    let t = Instant::now();
    let b = build(&case, &mut |_| {}).expect("the default case builds");
    let total = t.elapsed().as_secs_f64();
    println!(
        "default brake model: {} dofs from {} + {} FE dofs, built in {total:.2} s",
        b.model.dofs(),
        b.pad.assembled.free_to_dof.len(),
        b.disc.assembled.free_to_dof.len()
    );
    for (step, s) in &b.timings {
        println!("  {step:<16} {s:8.3} s  ({:4.1} %)", 100.0 * s / total);
    }

    // A refined disc: clamped annulus, 20 × 96 × 3 hex20 (86 400 free dofs), 50 modes.
    let d = &case.disc;
    let block = Block {
        u: uniform(d.inner_radius, d.outer_radius, 20),
        v: uniform(0.0, 2.0 * std::f64::consts::PI, 96),
        w: uniform(0.0, d.thickness, 3),
        periodic_v: true,
    };
    let s = StructuredMesh::new(block, cylindrical);
    let clamped = s.nodes_where(0, d.inner_radius, 1e-12);
    let mut c = Component::new(s.mesh, d.material);
    for n in clamped {
        c.clamp_node(n);
    }
    let t = Instant::now();
    let a = assemble(&c).expect("assembles");
    let t_asm = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let modes = lowest_modes(a.stiffness.as_ref(), a.mass.as_ref(), 50, 0.0).expect("converges");
    let t_eig = t.elapsed().as_secs_f64();
    println!(
        "disc of {} free dofs: assembly {t_asm:.2} s, 50 lowest modes {t_eig:.2} s ({} solves), f1 = {:.1} Hz, f50 = {:.1} Hz",
        a.free_to_dof.len(),
        modes.solves,
        modes.eigenvalues[0].sqrt() / (2.0 * std::f64::consts::PI),
        modes.eigenvalues[49].sqrt() / (2.0 * std::f64::consts::PI)
    );
}
