use squeal_stability::sparse_cea::BandOptions;
use squeal_stability::sweep::CeaSolver;
use squeal_stability::{sweep, SweepOptions};
use squeal_study::source::{build_brake, load_case};
use std::time::Instant;
fn main() {
    let dofs: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(10000);
    let npts: usize = std::env::args().nth(2).map(|s| s.parse().unwrap()).unwrap_or(3);
    let case = load_case(None, &[]).unwrap();
    let b = build_brake(&case, &mut |_| {}).unwrap();
    let t = Instant::now();
    let model = squeal_fe::brake::with_extra_modes(&b, dofs);
    eprintln!("grown to {} in {:.2}s", model.dofs(), t.elapsed().as_secs_f64());
    let grid: Vec<f64> = (0..npts).map(|k| 0.2 + 0.01 * k as f64).collect();
    let shifts: usize = std::env::var("SHIFTS")
        .ok()
        .map(|s| s.parse().unwrap())
        .unwrap_or(4);
    let opt = SweepOptions {
        solver: CeaSolver::Sparse(BandOptions {
            shifts,
            ..BandOptions::new(1600.0)
        }),
        ..SweepOptions::new(grid)
    };
    let t = Instant::now();
    let r = sweep(&model, &opt, &mut |i, n| {
        eprintln!("  {i}/{n} {:.1}s", t.elapsed().as_secs_f64())
    })
    .unwrap();
    eprintln!(
        "sweep {:.2}s, {} evaluations, hopf {:?}",
        t.elapsed().as_secs_f64(),
        r.evaluations,
        r.hopf.iter().map(|h| (h.mu, h.frequency_hz)).collect::<Vec<_>>()
    );
}
