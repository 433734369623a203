//! Test problems of the harmonic balance: GCHBM on the oscillators of
//! [`squeal_core::test_problems`].

use squeal_core::SecondOrderSystem;

use crate::gchbm::{solve, GchbmOptions, Solution};
use crate::initialization::unstable_start_modes;
use crate::initialization::{estimate_eta, initial_guess};
use crate::residual::HbProblem;

/// GCHBM on an oscillator about u = 0 (every dof kept): the p lowest
/// unstable modes, η from the one-harmonic estimate, default options.
pub fn solve_oscillator(sys: &SecondOrderSystem, p: usize, nh: usize, n_tau: usize) -> Solution {
    let u0 = vec![0.0; sys.dofs()];
    let modes = unstable_start_modes(sys, &u0).expect("the oscillator has unstable modes");
    let mut modes = modes[..p].to_vec();
    modes.sort_by(|a, b| a.s.im.total_cmp(&b.s.im));
    let mut prob = HbProblem::new(sys, p, nh, n_tau);
    let etas: Vec<f64> = (0..p)
        .map(|j| estimate_eta(&mut prob, &u0, &modes, j, 1.0).expect("eta"))
        .collect();
    let start = initial_guess(&prob, &u0, &modes, &etas);
    solve(&mut prob, &start, &GchbmOptions::default())
}
