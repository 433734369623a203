//! B1's cycle verdict: the Floquet exponents of the brake's squeal cycle by
//! the monodromy along the cycle (the path the solve takes on the brake)
//! against the modal Hill it replaces, in one run, with the collocation's
//! own convergence (four times the steps) and its flop floor.

use std::time::Instant;

use serde::{Deserialize, Serialize};
use squeal_core::{Model, SecondOrderSystem};
use squeal_hb::floquet::{
    collocation_size, exponential_monodromy, hill_modal, hill_size, ExponentialOptions, Floquet,
};
use squeal_hb::steady_state::{solve_steady_state, ModeChoice, Settings, MAX_HILL_SIZE};

use super::BenchError;

/// One method's verdict and time.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Verdict {
    pub seconds: f64,
    pub max_real: f64,
    pub trivial_error: f64,
    pub stable: bool,
    /// The most unstable perturbation's growth rate [1/s] and physical
    /// frequency \[Hz\] (Im s + k*ω, k* its dominant harmonic), if any.
    pub growing: Option<[f64; 2]>,
}

/// The cycle verdict benchmark.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CycleVerdictBench {
    pub mu: f64,
    pub frequency_hz: f64,
    pub dofs: usize,
    pub hill_modes: usize,
    pub hill_size: usize,
    pub hill: Verdict,
    pub monodromy: Verdict,
    /// The monodromy at four times the steps: its convergence.
    pub monodromy_fine: Verdict,
    pub steps: usize,
    pub inputs: usize,
    /// The flops of the collocation's products and of Φ(T)'s eigenvalues.
    pub flops: f64,
    pub hill_over_monodromy: f64,
}

fn verdict(f: &Floquet, seconds: f64, omega: f64) -> Verdict {
    let growing = f.growing.first().map(|g| {
        [
            g.exponent.re,
            g.frequency(omega).abs() / (2.0 * std::f64::consts::PI),
        ]
    });
    Verdict {
        seconds,
        max_real: f.max_real,
        trivial_error: f.trivial_error,
        stable: f.stable,
        growing,
    }
}

fn part_error(message: impl std::fmt::Display) -> BenchError {
    BenchError::Part {
        name: "B1 cycle verdict",
        message: message.to_string(),
    }
}

/// The most unstable mode's cycle at `mu` with `settings`, judged by both.
pub fn run(model: &Model, mu: f64, settings: &Settings) -> Result<CycleVerdictBench, BenchError> {
    let s = Settings {
        modes: ModeChoice::Count(1),
        pass_unstable: false,
        ..settings.clone()
    };
    let ss = solve_steady_state(model, mu, &s, &mut |_| {}).map_err(part_error)?;
    if !ss.is_valid() {
        return Err(part_error(format!("no cycle: {}", ss.solution.diagnosis)));
    }
    let sys =
        SecondOrderSystem::from_model(model, mu).ok_or_else(|| part_error("the mass matrix is singular"))?;
    let (c, w, nh) = (&ss.coefficients, ss.solution.omega[0], s.nh);
    let m = MAX_HILL_SIZE / hill_size(1, 1, nh);
    let t0 = Instant::now();
    let fh = hill_modal(&sys, c, &[w], nh, m).map_err(part_error)?;
    let hill = verdict(&fh, t0.elapsed().as_secs_f64(), w);
    let opts = ExponentialOptions::default();
    let t0 = Instant::now();
    let fe = exponential_monodromy(&sys, c, w, nh, &opts).map_err(part_error)?;
    let monodromy = verdict(&fe, t0.elapsed().as_secs_f64(), w);
    let fine_opts = ExponentialOptions {
        steps: 4 * opts.steps,
        ..opts
    };
    let t0 = Instant::now();
    let ff = exponential_monodromy(&sys, c, w, nh, &fine_opts).map_err(part_error)?;
    let monodromy_fine = verdict(&ff, t0.elapsed().as_secs_f64(), w);
    let (steps, inputs) = collocation_size(&sys, c, w, &opts);
    let nn = 2.0 * sys.dofs() as f64;
    // Per step four real products of (3r) × (2n/2) × 2n; then the
    // eigenvalues of the 2n × 2n monodromy matrix (about 10 (2n)³).
    let flops = steps as f64 * 4.0 * 2.0 * (3 * inputs) as f64 * (nn / 2.0) * nn + 10.0 * nn.powi(3);
    Ok(CycleVerdictBench {
        mu,
        frequency_hz: w / (2.0 * std::f64::consts::PI),
        dofs: sys.dofs(),
        hill_modes: m,
        hill_size: hill_size(m, 1, nh),
        hill_over_monodromy: hill.seconds / monodromy.seconds,
        hill,
        monodromy,
        monodromy_fine,
        steps,
        inputs,
        flops,
    })
}

/// Its rows of the benchmark table; `rate` the measured dense-LU flop/s.
pub fn table(b: &CycleVerdictBench, rate: Option<f64>) -> String {
    let show = |v: &Verdict| {
        let growing = v.growing.map_or("none growing".to_string(), |g| {
            format!("growing {:.3} 1/s at {:.1} Hz", g[0], g[1])
        });
        format!(
            "{:.3} s, max Re {:.4} 1/s, trivial {:.3} 1/s, {}, {growing}",
            v.seconds,
            v.max_real,
            v.trivial_error,
            if v.stable { "stable" } else { "unstable" }
        )
    };
    let floor = rate.map_or(String::new(), |r| {
        format!(
            "; floor {:.3} s at the LU rate ({:.2} GFLOP)",
            b.flops / r,
            b.flops / 1e9
        )
    });
    format!(
        "| B1 cycle verdict, {:.1} Hz cycle, {} dofs: monodromy along the cycle ({} steps, {} inputs) | {}{floor} | {:.1} × faster than Hill |\n\
         | B1 cycle verdict: modal Hill ({} modes, {}²) | {} | |\n\
         | B1 cycle verdict: monodromy, 4 × the steps | {} | |\n",
        b.frequency_hz,
        b.dofs,
        b.steps,
        b.inputs,
        show(&b.monodromy),
        b.hill_over_monodromy,
        b.hill_modes,
        b.hill_size,
        show(&b.hill),
        show(&b.monodromy_fine),
    )
}
