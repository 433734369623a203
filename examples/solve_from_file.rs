//! One steady state of a model file: the CEA's unstable modes at μ, then the
//! GCHBM steady state, its frequencies and amplitudes. Run with
//!
//!     cargo run --release --example solve_from_file -- MODEL.toml [MU]
//!
//! Without arguments the built-in two-mode model is written to a temporary
//! folder and solved at μ = 0.3.

use std::error::Error;
use std::path::PathBuf;

use squeal::{solve_steady_state, Model, SolveSettings};

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = match args.first() {
        Some(p) => PathBuf::from(p),
        None => {
            let dir = std::env::temp_dir().join("squeal-example-solve");
            squeal::model::examples::two_mode().write(&dir, "two-mode")?;
            dir.join("two-mode.toml")
        }
    };
    let mu: f64 = args.get(1).map_or(Ok(0.3), |m| m.parse())?;
    let model = Model::read(&path)?;
    println!(
        "{}: {} dofs, {} contacts",
        path.display(),
        model.dofs(),
        model.contacts.len()
    );

    let settings = SolveSettings {
        nh: 5,
        ..SolveSettings::default()
    };
    let ss = solve_steady_state(&model, mu, &settings, &mut |line| eprintln!("{line}"))?;
    println!(
        "μ = {mu}: {} unstable mode(s) at the equilibrium",
        ss.unstable_modes
    );
    println!("steady state: {}", ss.diagnosis());
    let amplitudes = ss.coefficients.fundamental_amplitudes();
    for (f, a) in ss.frequencies_hz().iter().zip(&amplitudes) {
        println!("  fundamental {f:9.3} Hz, largest first-harmonic amplitude {a:.3e} m");
    }
    if let Some(fl) = &ss.stability {
        println!("  largest Floquet exponent {:.3e} 1/s", fl.max_real);
    }
    Ok(())
}
