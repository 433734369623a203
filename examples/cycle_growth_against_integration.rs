//! The built-in brake's squeal cycle at μ = 0.28 (Nh = 5, gap condensation):
//! its growing Floquet perturbation by the monodromy along the cycle and by
//! the modal Hill, against the growth of the same line in time integrations
//! started on the cycle (implicit, to t = 0.6 and 1.2 s: the line's fitted
//! amplitude over each run's last record, and the rate between them). Run with
//!
//!     cargo run --release --example cycle_growth_against_integration
//!
//! (about a minute).

use std::error::Error;
use std::f64::consts::PI;

use squeal::harmonic_balance::floquet::{exponential_monodromy, hill_modal, ExponentialOptions, Floquet};
use squeal::integrate::{integrate, IntegrateRequest};
use squeal::solve::{solve, SolveRequest, SolveStart};
use squeal::time_integration::Method;
use squeal::{Condensation, ModeChoice, SecondOrderSystem, SolveSettings};

/// The most unstable perturbation's growth rate [1/s] and frequency [Hz]
/// (Im s + k*ω, k* its dominant harmonic).
fn growing(f: &Floquet, omega: f64) -> Option<(f64, f64)> {
    let g = f.growing.first()?;
    Some((g.exponent.re, g.frequency(omega).abs() / (2.0 * PI)))
}

fn main() -> Result<(), Box<dyn Error>> {
    let case = squeal::source::load_case(None, &[])?;
    let model = squeal::source::build_brake(&case, &mut |_| {})?.model;
    let mu = 0.28;
    let settings = SolveSettings {
        nh: 5,
        modes: ModeChoice::Count(1),
        condense: Condensation::Gaps,
        pass_unstable: false,
        ..Default::default()
    };
    let request = SolveRequest {
        mu: Some(mu),
        settings,
        start: SolveStart::Fresh,
    };
    let solved = solve(&model, "brake", &request, &mut |_| {})?;
    let dir = std::env::temp_dir().join("squeal-example-cycle-growth");
    std::fs::create_dir_all(&dir)?;
    let path = dir.join("solve.json");
    squeal::results::write_json(&path, &solved.file)?;
    let ss = &solved.state;
    let w = ss.solution.omega[0];
    println!("cycle at {:.4} Hz, μ = {mu}", w / (2.0 * PI));
    let sys = SecondOrderSystem::from_model(&model, mu).ok_or("singular mass matrix")?;
    let by_monodromy = exponential_monodromy(&sys, &ss.coefficients, w, 5, &ExponentialOptions::default())?;
    let by_hill = hill_modal(&sys, &ss.coefficients, &[w], 5, 54)?;
    let (rate, f_hz) = growing(&by_monodromy, w).ok_or("no growing perturbation")?;
    for (name, f) in [
        ("monodromy along the cycle", &by_monodromy),
        ("modal Hill (54 modes)", &by_hill),
    ] {
        match growing(f, w) {
            Some((r, fr)) => println!(
                "  {name}: grows at {r:.3} 1/s, {fr:.2} Hz (trivial {:.3} 1/s)",
                f.trivial_error
            ),
            None => println!("  {name}: nothing grows"),
        }
    }
    let mut amplitudes = Vec::new();
    for t_end in [0.6, 1.2] {
        let req = IntegrateRequest {
            mu: Some(mu),
            t_end: Some(t_end),
            method: Method::Implicit,
            fixed_end: true,
            from: Some(path.clone()),
            ..Default::default()
        };
        let run = integrate(&model, "brake", &req, &mut |_, _| {}, &mut |_| {})?;
        let line = run
            .file
            .response
            .lines
            .iter()
            .min_by(|a, b| {
                (a.frequency_hz - f_hz)
                    .abs()
                    .total_cmp(&(b.frequency_hz - f_hz).abs())
            })
            .ok_or("no lines")?;
        let a = line.amplitude.iter().copied().fold(0.0, f64::max);
        println!(
            "  integration to {t_end} s: the {:.2} Hz line at {a:.3e} m (record from {:.3} s)",
            line.frequency_hz, run.file.t_steady
        );
        amplitudes.push(a);
    }
    let measured = (amplitudes[1] / amplitudes[0]).ln() / 0.6;
    println!(
        "  its growth rate in the integrations: {measured:.3} 1/s; the monodromy's: {rate:.3} 1/s ({:+.1} %)",
        100.0 * (rate - measured) / measured
    );
    Ok(())
}
