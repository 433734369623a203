//! The built-in brake's torus at μ (default 0.28; Nh = 5, gap condensation,
//! the modes chosen as `squeal solve --modes auto` does): its Lyapunov
//! verdict, against integrations started on the torus (implicit, to each
//! of the given end times): the strongest line of each run's last record
//! that no combination k₁f₁ + k₂f₂ (|k|₁ ≤ 8) of the torus's fundamentals
//! explains, and the growth rate of that line between the runs. Run with
//!
//!     cargo run --release --example torus_growth_against_integration -- 0.28 1,2,3
//!     cargo run --release --example torus_growth_against_integration -- 0.31 1,2,3 damping.beta=6.1
//!
//! (one to three minutes).

use std::error::Error;
use std::time::Instant;

use squeal::harmonic_balance::floquet::{lyapunov, LyapunovOptions};
use squeal::integrate::{integrate, IntegrateRequest};
use squeal::solve::{solve, SolveRequest, SolveStart};
use squeal::time_integration::Method;
use squeal::{Condensation, ModeChoice, SecondOrderSystem, SolveSettings};

/// Whether `f` [Hz] is within 0.5 Hz of a combination of `fundamentals`.
fn explained(f: f64, fundamentals: &[f64]) -> bool {
    let (f1, f2) = (fundamentals[0], fundamentals[1]);
    (-8i32..=8).any(|k1| {
        let rest = 8 - k1.abs();
        (-rest..=rest).any(|k2| (f - (k1 as f64 * f1 + k2 as f64 * f2).abs()).abs() < 0.5)
    })
}

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().collect();
    let mu: f64 = args.get(1).map_or(Ok(0.28), |s| s.parse())?;
    let ends: Vec<f64> = match args.get(2) {
        Some(s) => s.split(',').map(str::parse).collect::<Result<_, _>>()?,
        None => vec![1.0, 2.0, 3.0],
    };
    let set: Vec<String> = args.get(3).cloned().into_iter().collect();
    let case = squeal::source::load_case(None, &set)?;
    let model = squeal::source::build_brake(&case, &mut |_| {})?.model;
    let settings = SolveSettings {
        nh: 5,
        modes: ModeChoice::Auto,
        condense: Condensation::Gaps,
        ..Default::default()
    };
    let request = SolveRequest {
        mu: Some(mu),
        settings,
        start: SolveStart::Fresh,
    };
    let solved = solve(&model, "brake", &request, &mut |_| {})?;
    let ss = &solved.state;
    let f = ss.frequencies_hz();
    println!("μ = {mu} {set:?}: p = {}, fundamentals {f:.3?} Hz", ss.p);
    if ss.p != 2 {
        return Err("the solve did not end on a torus".into());
    }
    let sys = SecondOrderSystem::from_model(&model, mu).ok_or("singular mass matrix")?;
    let clock = Instant::now();
    let v = lyapunov(
        &sys,
        &ss.coefficients,
        &ss.solution.omega,
        &LyapunovOptions::default(),
    )?;
    let exponents: Vec<f64> = v.exponents.iter().map(|e| e[0]).collect();
    println!(
        "  Lyapunov ({:.2} s): trivial {:.3?}, transverse {:.3?} 1/s, growing at {:.2} Hz; accuracy: trivial {:.3}, half-windows {:.3} 1/s; reported {:?}",
        clock.elapsed().as_secs_f64(),
        &exponents[..2],
        &exponents[2..],
        v.growing_frequency_hz.unwrap_or(f64::NAN),
        v.trivial_error,
        v.window_spread.unwrap_or(f64::NAN),
        v.reported_stability(2)
    );
    let dir = std::env::temp_dir().join("squeal-example-torus-growth");
    std::fs::create_dir_all(&dir)?;
    let path = dir.join("solve.json");
    squeal::results::write_json(&path, &solved.file)?;
    let mut seen: Vec<(f64, f64, f64)> = Vec::new();
    for &t_end in &ends {
        let req = IntegrateRequest {
            mu: Some(mu),
            t_end: Some(t_end),
            method: Method::Implicit,
            fixed_end: true,
            from: Some(path.clone()),
            ..Default::default()
        };
        let run = integrate(&model, "brake", &req, &mut |_, _| {}, &mut |_| {})?;
        let peak = |a: &[f64]| a.iter().copied().fold(0.0, f64::max);
        let lines = &run.file.response.lines;
        let strongest = lines.iter().map(|l| peak(&l.amplitude)).fold(0.0, f64::max);
        match lines.iter().find(|l| !explained(l.frequency_hz, &f)) {
            Some(l) => {
                let a = peak(&l.amplitude);
                println!(
                    "  to {t_end} s: unexplained line {:.2} Hz at {a:.3e} m, {:.2} % of the strongest",
                    l.frequency_hz,
                    100.0 * a / strongest
                );
                seen.push((t_end, l.frequency_hz, a));
            }
            None => println!("  to {t_end} s: every line is a combination of the torus's fundamentals"),
        }
    }
    for w in seen.windows(2) {
        let ((t0, f0, a0), (t1, f1, a1)) = (w[0], w[1]);
        if (f0 - f1).abs() < 2.0 {
            println!(
                "  the {f1:.1} Hz line grows at {:.3} 1/s between {t0} and {t1} s",
                (a1 / a0).ln() / (t1 - t0)
            );
        }
    }
    Ok(())
}
