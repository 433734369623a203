//! # squeal
//!
//! Nonlinear steady-state vibration of disc brakes that squeal. Friction
//! couples modes of disc and pad until they go unstable; the complex
//! eigenvalue analysis (CEA) says which modes are unstable, and the
//! Generalized Constrained Harmonic Balance Method (GCHBM) of
//! N. Coudeyras, S. Nacivet, J.-J. Sinou, "Periodic and quasi-periodic
//! solutions for multi-instabilities involved in brake squeal", Journal of
//! Sound and Vibration 328 (2009) 520–540, computes the periodic or
//! quasi-periodic vibration they settle on: its frequencies, its amplitudes,
//! which modes are in it. Equation numbers in this documentation refer to
//! that paper.
//!
//! A model from a file, the CEA over μ, one steady state and its
//! frequencies:
//!
//! ```
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! # let dir = tempfile::tempdir()?;
//! # squeal::model::examples::two_mode().write(dir.path(), "two-mode")?;
//! # let path = dir.path().join("two-mode.toml");
//! let model = squeal::Model::read(&path)?;
//! let grid = squeal::grid::parse_grid("0:0.5:0.01")?;
//! let cea = squeal::stability::sweep(&model, &squeal::stability::SweepOptions::new(grid), &mut |_, _| {})?;
//! for h in &cea.hopf {
//!     println!("Hopf point: μ = {:.4}, {:.1} Hz ({:?})", h.mu, h.frequency_hz, h.kind);
//! }
//! let settings = squeal::SolveSettings { nh: 5, ..Default::default() };
//! let ss = squeal::solve_steady_state(&model, 0.3, &settings, &mut |_| {})?;
//! println!("p = {}, f = {:?} Hz, converged: {}", ss.p, ss.frequencies_hz(), ss.is_valid());
//! assert!(ss.is_valid() && ss.p == 2);
//! # Ok(())
//! # }
//! ```
//!
//! The crates behind it, one per stage of the pipeline, each using only
//! those before it:
//!
//! | module | crate | what |
//! |---|---|---|
//! | [`import`](mod@import) | `squeal-import` | readers of the matrix files FE programs write (Abaqus, Nastran, Ansys, scipy), with the node and direction of every row |
//! | [`model`], [`nonlinear`], [`system`], [`harmonics`], [`grid`] | `squeal-core` | the reduced model and its files, the force laws, eq. (1) as a system, Fourier coefficients |
//! | [`statics`], [`stability`] | `squeal-stability` | the sliding equilibrium, the CEA, tracked modes, Hopf points |
//! | [`time_integration`], [`signal`] | `squeal-time` | explicit and implicit integration, spectra and lines |
//! | [`harmonic_balance`] | `squeal-hb` | the GCHBM, Floquet stability, mode selection, continuation |
//! | [`fe`] | `squeal-fe` | the parametric FE brake and its Craig–Bampton reduction |
//! | [`results`], [`solve`], [`sweep`], [`map`](mod@map), [`integrate`], [`compare`], [`cea`], [`build`], [`study`], [`bench`](mod@bench), [`report`] | `squeal-study` | the same as result files, the §5 study and its report, the benchmarks |

pub use squeal_core::{
    atomic_file, dense_eigen, grid, harmonics, model, nonlinear, profile, serde_nan, shape, system,
    test_problems,
};
pub use squeal_fe as fe;
pub use squeal_hb as harmonic_balance;
pub use squeal_import as import;
pub use squeal_stability as stability;
pub use squeal_stability::statics;
pub use squeal_study::{
    bench, build, cea, compare, comparison, integrate, map, report, results, solve, source, study, sweep,
};
pub use squeal_time as time_integration;
pub use squeal_time::response as steady_response;
pub use squeal_time::signal;

pub use squeal_core::{Coefficients, Model, SecondOrderSystem};
pub use squeal_hb::continuation;
pub use squeal_hb::steady_state::{
    solve_steady_state, Condensation, ModeChoice, Settings as SolveSettings, SolveError, SteadyState,
};
pub use squeal_study::study::{run_study, StudySettings, StudySource};
