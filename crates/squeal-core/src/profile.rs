//! Where a solve's time goes (the per-stage split of `squeal bench`'s B1): wall time
//! accumulated per stage on the calling thread.
//!
//! Each numerical kernel that dominates some part of a solve wraps itself in
//! [`timed`]; a driver calls [`reset`] before and [`snapshot`] after. The
//! counters are thread-local, so solves on other threads (a study's time
//! integrations, parallel sweeps) do not mix in, and nested stages are not
//! counted twice: time spent in an inner stage is taken off the outer one.

use std::cell::RefCell;
use std::time::Instant;

use serde::{Deserialize, Serialize};

/// The stages of a harmonic-balance solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Alternating frequency–time: samples, force laws, coefficients, Galerkin matrices.
    Aft,
    /// The condensation onto the contact gaps or nonlinear dofs: dynamic
    /// stiffness factorizations, receptances and their derivatives.
    Condensation,
    /// The eigen-analysis of J₂'s equivalent linear systems.
    Eigen,
    /// Hill's eigenproblem for the Floquet exponents.
    Floquet,
    /// Factorizations and solves of the Newton / least-squares steps.
    LinearSolve,
}

const STAGES: usize = 5;

impl Stage {
    fn index(self) -> usize {
        self as usize
    }
}

#[derive(Default)]
struct Counters {
    seconds: [f64; STAGES],
    calls: [u64; STAGES],
    /// Stages entered and not yet left, with the time spent in their children.
    stack: Vec<f64>,
}

thread_local! {
    static COUNTERS: RefCell<Counters> = RefCell::new(Counters::default());
}

/// Runs `f`, adding its wall time (less that of nested stages) to `stage`.
pub fn timed<T>(stage: Stage, f: impl FnOnce() -> T) -> T {
    COUNTERS.with(|c| c.borrow_mut().stack.push(0.0));
    let t0 = Instant::now();
    let out = f();
    let dt = t0.elapsed().as_secs_f64();
    COUNTERS.with(|c| {
        let mut c = c.borrow_mut();
        let children = c.stack.pop().unwrap_or(0.0);
        c.seconds[stage.index()] += dt - children;
        c.calls[stage.index()] += 1;
        if let Some(parent) = c.stack.last_mut() {
            *parent += dt;
        }
    });
    out
}

/// Clears this thread's counters.
pub fn reset() {
    COUNTERS.with(|c| *c.borrow_mut() = Counters::default());
}

/// Seconds and calls per stage since the last [`reset`] on this thread.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StageTimes {
    pub aft_s: f64,
    pub condensation_s: f64,
    pub eigen_s: f64,
    pub floquet_s: f64,
    pub linear_solve_s: f64,
    pub aft_calls: u64,
    pub condensation_calls: u64,
    pub eigen_calls: u64,
    pub floquet_calls: u64,
    pub linear_solve_calls: u64,
}

impl StageTimes {
    /// What was spent since `earlier` (a snapshot taken before).
    pub fn since(&self, earlier: &StageTimes) -> StageTimes {
        StageTimes {
            aft_s: self.aft_s - earlier.aft_s,
            condensation_s: self.condensation_s - earlier.condensation_s,
            eigen_s: self.eigen_s - earlier.eigen_s,
            floquet_s: self.floquet_s - earlier.floquet_s,
            linear_solve_s: self.linear_solve_s - earlier.linear_solve_s,
            aft_calls: self.aft_calls - earlier.aft_calls,
            condensation_calls: self.condensation_calls - earlier.condensation_calls,
            eigen_calls: self.eigen_calls - earlier.eigen_calls,
            floquet_calls: self.floquet_calls - earlier.floquet_calls,
            linear_solve_calls: self.linear_solve_calls - earlier.linear_solve_calls,
        }
    }

    /// The sum of the stages.
    pub fn total_s(&self) -> f64 {
        self.aft_s + self.condensation_s + self.eigen_s + self.floquet_s + self.linear_solve_s
    }
}

/// The process's peak resident memory \[MiB\] (VmHWM of /proc/self/status;
/// `None` where that file does not exist).
pub fn peak_memory_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

/// This thread's counters.
pub fn snapshot() -> StageTimes {
    COUNTERS.with(|c| {
        let c = c.borrow();
        let (s, n) = (c.seconds, c.calls);
        StageTimes {
            aft_s: s[0],
            condensation_s: s[1],
            eigen_s: s[2],
            floquet_s: s[3],
            linear_solve_s: s[4],
            aft_calls: n[0],
            condensation_calls: n[1],
            eigen_calls: n[2],
            floquet_calls: n[3],
            linear_solve_calls: n[4],
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spin(seconds: f64) {
        let t0 = Instant::now();
        while t0.elapsed().as_secs_f64() < seconds {
            std::hint::spin_loop();
        }
    }

    #[test]
    fn nested_stages_are_not_counted_twice() {
        reset();
        let t0 = Instant::now();
        timed(Stage::Condensation, || {
            spin(0.02);
            timed(Stage::LinearSolve, || spin(0.03));
        });
        let wall = t0.elapsed().as_secs_f64();
        let t = snapshot();
        assert_eq!((t.condensation_calls, t.linear_solve_calls), (1, 1));
        assert!(t.linear_solve_s >= 0.03 && t.condensation_s >= 0.02, "{t:?}");
        // Outer and inner add up to the wall time once, not 0.03 s more.
        assert!(
            t.total_s() <= wall && wall - t.total_s() < 0.01,
            "{t:?}, wall {wall}"
        );
        reset();
        assert_eq!(snapshot(), StageTimes::default());
    }

    #[test]
    fn peak_memory_grows_with_a_large_allocation() {
        let Some(before) = peak_memory_mib() else {
            return; // not Linux
        };
        let v = vec![1u8; 64 << 20];
        std::hint::black_box(&v);
        let after = peak_memory_mib().unwrap();
        assert!(after >= before && after >= 64.0, "{before} → {after} MiB");
    }

    #[test]
    fn counters_are_per_thread() {
        reset();
        std::thread::spawn(|| timed(Stage::Aft, || spin(0.01)))
            .join()
            .unwrap();
        assert_eq!(snapshot().aft_calls, 0);
    }
}
