//! The compute limit the benchmarks are measured against: the machine's
//! dense-LU rate, and what one factorization of a solve's Jacobian costs at
//! that rate.

use std::time::Instant;

use serde::{Deserialize, Serialize};
use squeal_core::dense_lu::{Lu, PARALLEL_FROM};
use squeal_core::test_problems::SplitMix;

/// The size of the measured LU.
pub const LU_SIZE: usize = 1000;

/// The sizes at which one and several threads are compared.
pub const LU_SIZES: [usize; 9] = [32, 64, 158, 256, 384, 512, 768, 1000, 2000];

/// A well-conditioned random n × n matrix.
fn test_matrix(n: usize) -> faer::Mat<f64> {
    let mut rng = SplitMix(0x5eed);
    faer::Mat::<f64>::from_fn(n, n, |i, j| {
        rng.next_unit() - 0.5 + if i == j { n as f64 } else { 0.0 }
    })
}

/// Seconds of one LU of `a` with `par`, best of `repeat`.
fn lu_seconds(a: &faer::Mat<f64>, par: faer::Par, repeat: usize) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..repeat {
        let t0 = Instant::now();
        let lu = Lu::with_par(a.as_ref(), par);
        std::hint::black_box(&lu);
        best = best.min(t0.elapsed().as_secs_f64());
    }
    best
}

/// Seconds and flop rate of one dense LU with partial pivoting of size `n`
/// with the global parallelism (best of `repeat`), counted as 2n³/3 flops.
pub fn lu_rate(n: usize, repeat: usize) -> (f64, f64) {
    let best = lu_seconds(&test_matrix(n), faer::get_global_parallelism(), repeat);
    (best, 2.0 * (n as f64).powi(3) / 3.0 / best)
}

/// One size's LU on one thread and on `threads`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LuThreads {
    pub n: usize,
    pub threads: usize,
    pub one_thread_s: f64,
    pub threads_s: f64,
    /// What [`Lu::new`] picks at this size.
    pub parallel_chosen: bool,
}

/// The LU at each of [`LU_SIZES`] on one thread and on `threads`
/// (best of enough repetitions for about 0.1 s per size).
pub fn lu_threads(threads: usize) -> Vec<LuThreads> {
    LU_SIZES
        .iter()
        .map(|&n| {
            let a = test_matrix(n);
            let once = lu_seconds(&a, faer::Par::Seq, 1);
            let repeat = ((0.05 / once.max(1e-7)) as usize).clamp(3, 2000);
            LuThreads {
                n,
                threads,
                one_thread_s: lu_seconds(&a, faer::Par::Seq, repeat),
                threads_s: lu_seconds(&a, faer::Par::rayon(threads), repeat),
                parallel_chosen: n >= PARALLEL_FROM,
            }
        })
        .collect()
}

/// Their row of the benchmark table.
pub fn lu_threads_row(rows: &[LuThreads]) -> String {
    let cells: Vec<String> = rows
        .iter()
        .map(|r| {
            format!(
                "{}: {:.2}{}",
                r.n,
                r.threads_s / r.one_thread_s,
                if r.parallel_chosen { " (parallel)" } else { "" }
            )
        })
        .collect();
    format!(
        "| dense LU, {} threads over 1, by size | {} | parallel from {} rows |\n",
        rows.first().map_or(2, |r| r.threads),
        cells.join(", "),
        PARALLEL_FROM
    )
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
