//! Hill's exponents of the built-in brake's torus against the modal basis
//! size m and the Hill harmonic order h (the table in docs/method.md, "Tori").
//! Run with
//!
//!     cargo run --release --example torus_hill_convergence -- 0.29 3:24,3:40,4:24
//!
//! (μ, then h:m pairs). Prints the trivial exponents and the largest others.
use std::time::Instant;

use squeal::fe::brake::build;
use squeal::fe::brake_case::BrakeCase;
use squeal::harmonic_balance::floquet::hill_modal;
use squeal::harmonic_balance::steady_state::{solve_steady_state, Condensation, Settings};
use squeal::system::SecondOrderSystem;

fn main() {
    let mu: f64 = std::env::args().nth(1).map_or(0.29, |s| s.parse().unwrap());
    let case = BrakeCase::default();
    let b = build(&case, &mut |_| {}).expect("builds");
    let s = Settings {
        condense: Condensation::Gaps,
        ..Default::default()
    };
    let ss = solve_steady_state(&b.model, mu, &s, &mut |m| eprintln!("{m}")).expect("solve");
    println!(
        "p = {}, f = {:?}",
        ss.p,
        ss.solution
            .omega
            .iter()
            .map(|w| w / std::f64::consts::TAU)
            .collect::<Vec<_>>()
    );
    let sys = SecondOrderSystem::from_model(&b.model, mu).unwrap();
    let hm: Vec<(usize, usize)> = std::env::args().nth(2).map_or(vec![(3, 24), (3, 40)], |a| {
        a.split(',')
            .map(|x| {
                let (h, m) = x.split_once(':').unwrap();
                (h.parse().unwrap(), m.parse().unwrap())
            })
            .collect()
    });
    for (h, m) in hm {
        let t = Instant::now();
        let f = hill_modal(&sys, &ss.coefficients, &ss.solution.omega, h, m).unwrap();
        let mut e: Vec<[f64; 2]> = f.exponents.clone();
        e.sort_by(|a, b| b[0].total_cmp(&a[0]));
        println!(
            "h = {h}, m = {m}: {:.2} s, stable {}, max_real {:.3}, trivial {:?}, top {:?}",
            t.elapsed().as_secs_f64(),
            f.stable,
            f.max_real,
            f.trivial.iter().map(|&i| f.exponents[i]).collect::<Vec<_>>(),
            e.iter()
                .take(8)
                .map(|x| (
                    format!("{:.3}", x[0]),
                    format!("{:.2} Hz", x[1] / std::f64::consts::TAU)
                ))
                .collect::<Vec<_>>()
        );
    }
}
