//! # squeal
//!
//! Nonlinear steady-state vibration of friction-excited structures — disc
//! brake squeal — by the Generalized Constrained Harmonic Balance Method of
//! N. Coudeyras, S. Nacivet, J.-J. Sinou, "Periodic and quasi-periodic
//! solutions for multi-instabilities involved in brake squeal", Journal of
//! Sound and Vibration 328 (2009) 520–540 (equation numbers refer to it).

pub use squeal_core::{
    atomic_file, dense_eigen, grid, harmonics, model, nonlinear, profile, shape, system, test_problems,
};
pub use squeal_fe as fe;
pub use squeal_hb as harmonic_balance;
pub use squeal_stability as stability;
pub use squeal_stability::statics;
pub use squeal_study::{comparison, report, study};
pub use squeal_time as time_integration;
pub use squeal_time::response as steady_response;
pub use squeal_time::signal;
