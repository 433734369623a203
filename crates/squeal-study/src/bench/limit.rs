//! The compute limit the benchmarks are measured against: the machine's
//! dense-LU rate, and what one factorization of a solve's Jacobian costs at
//! that rate.

use std::time::Instant;

use serde::{Deserialize, Serialize};
use squeal_core::test_problems::SplitMix;

/// The size of the measured LU.
pub const LU_SIZE: usize = 1000;

/// Seconds and flop rate of one dense LU with partial pivoting of size `n`
/// (best of `repeat`), counted as 2n³/3 flops.
pub fn lu_rate(n: usize, repeat: usize) -> (f64, f64) {
    let mut rng = SplitMix(0x5eed);
    let a = faer::Mat::<f64>::from_fn(n, n, |i, j| {
        rng.next_unit() - 0.5 + if i == j { n as f64 } else { 0.0 }
    });
    let mut best = f64::INFINITY;
    for _ in 0..repeat {
        let t0 = Instant::now();
        let lu = a.partial_piv_lu();
        std::hint::black_box(&lu);
        best = best.min(t0.elapsed().as_secs_f64());
    }
    (best, 2.0 * (n as f64).powi(3) / 3.0 / best)
}

/// The dense-LU rate and B1 against it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct DenseLu {
    pub n: usize,
    pub seconds: f64,
    pub gflops: f64,
    pub b1_unknowns: usize,
    /// One LU of B1's N × N Jacobian at the measured rate \[s\].
    pub b1_one_factorization_s: f64,
    pub b1_wall_per_iteration_over_one_factorization: f64,
}

impl DenseLu {
    /// The limit of a solve of `unknowns` unknowns taking `per_iteration` s
    /// per iteration, at `rate` flop/s (an LU of size [`LU_SIZE`] took `seconds`).
    pub fn new(seconds: f64, rate: f64, unknowns: usize, per_iteration: f64) -> Self {
        let per_factor = 2.0 * (unknowns as f64).powi(3) / 3.0 / rate;
        DenseLu {
            n: LU_SIZE,
            seconds,
            gflops: rate / 1e9,
            b1_unknowns: unknowns,
            b1_one_factorization_s: per_factor,
            b1_wall_per_iteration_over_one_factorization: per_iteration / per_factor,
        }
    }

    /// Its row of the benchmark table.
    pub fn table_row(&self) -> String {
        format!(
            "| dense LU n = {} | {:.1} GFLOP/s | B1: {:.0} × one {}² factorization ({:.2e} s) per iteration |\n",
            self.n,
            self.gflops,
            self.b1_wall_per_iteration_over_one_factorization,
            self.b1_unknowns,
            self.b1_one_factorization_s
        )
    }
}
