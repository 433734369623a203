//! What every solve ends with: the resolution check (the converged point on
//! an AFT grid twice as fine, Nτ doubled while it is not resolved), the plain
//! harmonic-balance polish, every dof's coefficients (eq. 36 or the gap
//! recovery), the Floquet exponents by Hill's method and, for a torus, the
//! eigenvalues of its amplitudes' slow flow.
//!
//! Where the contacts open, the sampled contact law is not smooth and its AFT
//! error decays only like Nτ⁻² (measured on generated Hoffmann pads: 1.6e-4,
//! 2.4e-5, 1.1e-5 at Nτ = 128, 256, 512): a solution converged on a coarse
//! grid can be far from the resolved one, which the check finds.

use squeal_core::harmonics::Coefficients;
use squeal_core::model::Model;
use squeal_core::SecondOrderSystem;

use super::error::SolveError;
use super::inputs::{gchbm_options, make_problem, Prepared};
use super::settings::Settings;
use super::starts::full_coefficients;
use super::state::{Resolution, SteadyState};
use crate::amplitude_control::{amplitude_controlled, slow_flow_jacobian, AmplitudeOptions};
use crate::floquet::{
    exponential_monodromy, hill, hill_modal, hill_size, lyapunov, ExponentialOptions, Floquet,
    LyapunovOptions,
};
use crate::gchbm::{polish, solve, Solution, Start};
use crate::problem::HarmonicBalance;

/// Largest fine-grid relative residual accepted by the resolution check.
pub const RESOLUTION_TOL: f64 = 1e-4;
/// Largest AFT grid (Nτᵖ samples) the resolution check refines to.
pub const MAX_SAMPLES: usize = 1 << 16;
/// Largest Hill eigenproblem (complex, dense) solved for the stability.
pub const MAX_HILL_SIZE: usize = 1200;

/// Floquet exponents of a converged p = 1 solution of `prob` (Hill, every
/// dof), when the eigenproblem is small enough.
pub(super) fn floquet_of(
    prob: &mut dyn HarmonicBalance,
    sys: &SecondOrderSystem,
    nh: usize,
    sol: &Solution,
) -> Option<Floquet> {
    if prob.p() != 1 || !sol.converged {
        return None;
    }
    let c = full_coefficients(prob, &sol.z, &sol.omega);
    floquet_of_solution(sys, nh, &c, &sol.omega)
}

/// Floquet exponents of the cycle or torus with every dof's coefficients `c`
/// and fundamentals `omega`: Hill on every dof where its eigenproblem is
/// within [`MAX_HILL_SIZE`]; above it, a cycle's from its monodromy matrix
/// along the cycle (every dof, about a sixth of the modal Hill's time on the
/// brake, and without its truncation), a torus's from its Lyapunov exponents
/// along the torus (the modal Hill's trivial exponents were thousands of 1/s
/// off 0 on the brake's tori), Hill on the largest modal basis within the
/// size where either fails.
pub fn floquet_of_solution(
    sys: &SecondOrderSystem,
    nh: usize,
    c: &Coefficients,
    omega: &[f64],
) -> Option<Floquet> {
    let p = omega.len();
    if hill_size(sys.dofs(), p, nh) <= MAX_HILL_SIZE {
        return hill(sys, c, omega, nh).ok();
    }
    let along = match omega {
        [w] => exponential_monodromy(sys, c, *w, nh, &ExponentialOptions::default()),
        _ => lyapunov(sys, c, omega, &LyapunovOptions::default()),
    };
    if let Ok(f) = along {
        return Some(f);
    }
    // A basis of fewer modes than 2p cannot hold the p fundamentals'
    // perturbations and their trivial exponents: no verdict.
    let m = MAX_HILL_SIZE / hill_size(1, p, nh);
    (m >= 2 * p)
        .then(|| hill_modal(sys, c, omega, nh, m).ok())
        .flatten()
}

/// The solve's context for its finish: the model, what was prepared at μ,
/// the settings and the Nτ the solution was found on.
#[derive(Clone, Copy)]
pub(super) struct Finish<'a> {
    pub(super) model: &'a Model,
    pub(super) pr: &'a Prepared,
    pub(super) s: &'a Settings,
    pub(super) n_tau: usize,
}

/// A solution and the problem (at its Nτ) it solves.
struct Resolved<'a> {
    prob: Box<dyn HarmonicBalance + 'a>,
    sol: Solution,
    n_tau: usize,
    resolution: Option<Resolution>,
}

impl<'a> Finish<'a> {
    /// The steady state of the GCHBM solution `sol` of `prob` from `start`.
    pub(super) fn run(
        &self,
        prob: Box<dyn HarmonicBalance + 'a>,
        start: Start,
        sol: Solution,
        progress: &mut dyn FnMut(&str),
    ) -> Result<SteadyState, SolveError> {
        let (pr, s) = (self.pr, self.s);
        let Resolved {
            mut prob,
            sol,
            n_tau,
            resolution,
        } = self.resolve(prob, &start, sol, progress)?;
        let p = prob.p();
        let polish_distance = if sol.converged {
            polish(&mut *prob, &sol, &start.phase_dofs).map(|x| x.2)
        } else {
            None
        };
        let coefficients = full_coefficients(&mut *prob, &sol.z, &sol.omega);
        // Cycles and tori alike; a torus's verdict is reported, not acted on.
        let stability = if sol.converged && (p == 1 || s.torus_verdict) {
            floquet_of_solution(&pr.sys, s.nh, &coefficients, &sol.omega)
        } else {
            None
        };
        let slow_flow = slow_flow_eigenvalues(&mut *prob, &start, &sol);
        Ok(SteadyState {
            mu: 0.0,
            p,
            nh: s.nh,
            n_tau,
            unknowns: prob.len() + p,
            harmonic_count: prob.harmonics().len() - 1,
            unstable_modes: pr.unstable,
            modes: pr.modes.clone(),
            etas: Vec::new(),
            build_up: Vec::new(),
            selection: String::new(),
            amplitude: None,
            phase_dofs: start.phase_dofs.clone(),
            solution: sol,
            polish_distance,
            resolution,
            coefficients,
            stability,
            passed: Vec::new(),
            slow_flow,
            wall_time_s: 0.0,
            stage_times: Default::default(),
        })
    }

    /// The resolution check: while the solution's residual on a grid twice
    /// as fine exceeds [`RESOLUTION_TOL`], Nτ is doubled and the solve
    /// repeated from the point (after an amplitude-controlled Newton at the
    /// coarse amplitudes if GCHBM alone fails), up to [`MAX_SAMPLES`].
    fn resolve(
        &self,
        mut prob: Box<dyn HarmonicBalance + 'a>,
        start: &Start,
        mut sol: Solution,
        progress: &mut dyn FnMut(&str),
    ) -> Result<Resolved<'a>, SolveError> {
        let (model, pr, s) = (self.model, self.pr, self.s);
        let p = prob.p();
        let mut n_tau = self.n_tau;
        let mut resolution = None;
        if !(sol.converged && s.resolution_check) {
            return Ok(Resolved {
                prob,
                sol,
                n_tau,
                resolution,
            });
        }
        let mut refinements = 0;
        loop {
            let fine = 2 * n_tau;
            if fine.pow(p as u32) > MAX_SAMPLES {
                // No finer grid within the budget: this one is not checked.
                resolution = Some(Resolution {
                    n_tau,
                    check_n_tau: None,
                    check_j1: None,
                    refinements,
                    resolved: true,
                });
                break;
            }
            let mut fp = make_problem(&pr.sys, model, &pr.u_static, s.condense, p, s.nh, fine)?;
            let ev = fp.evaluate(&sol.z, &sol.omega, false);
            let j1 = ev.r.iter().map(|x| x * x).sum::<f64>().sqrt() / ev.scale;
            let resolved = j1 <= RESOLUTION_TOL;
            resolution = Some(Resolution {
                n_tau,
                check_n_tau: Some(fine),
                check_j1: Some(j1),
                refinements,
                resolved,
            });
            if resolved {
                break;
            }
            progress(&format!(
                "  Nτ = {n_tau} does not resolve the solution (residual {j1:.1e} on Nτ = {fine}): refining"
            ));
            let st = Start {
                z: sol.z.clone(),
                omega: sol.omega.clone(),
                ..start.clone()
            };
            let mut fine_sol = solve(&mut *fp, &st, &gchbm_options(s));
            if !fine_sol.converged && s.amplitude_control {
                // Newton in (z, ω, σ) at the coarse amplitudes first.
                let opts = AmplitudeOptions {
                    initial_fraction: 1.0,
                    ..Default::default()
                };
                let ac = amplitude_controlled(&mut *fp, &st, &opts);
                if ac.converged {
                    fine_sol = solve(&mut *fp, &ac.start, &gchbm_options(s));
                }
            }
            if !fine_sol.converged {
                break;
            }
            sol = fine_sol;
            prob = fp;
            n_tau = fine;
            refinements += 1;
        }
        Ok(Resolved {
            prob,
            sol,
            n_tau,
            resolution,
        })
    }
}

/// p ≥ 2: the eigenvalues [Re, Im] of the amplitudes' linearized slow flow
/// at a converged torus (empty for a cycle or when not converged).
fn slow_flow_eigenvalues(prob: &mut dyn HarmonicBalance, start: &Start, sol: &Solution) -> Vec<[f64; 2]> {
    if prob.p() < 2 || !sol.converged {
        return Vec::new();
    }
    let at = Start {
        z: sol.z.clone(),
        omega: sol.omega.clone(),
        ..start.clone()
    };
    slow_flow_jacobian(prob, &at, &AmplitudeOptions::default())
        .and_then(|j| j.eigenvalues().ok())
        .map(|ev| ev.iter().map(|e| [e.re, e.im]).collect())
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use crate::steady_state::{solve_steady_state, Settings};
    use squeal_core::model::examples::HoffmannParams;

    fn solve(n_tau: Option<usize>, resolution_check: bool) -> crate::steady_state::SteadyState {
        let model = HoffmannParams::default().model();
        let s = Settings {
            n_tau,
            resolution_check,
            ..Settings::default()
        };
        solve_steady_state(&model, model.mu, &s, &mut |_| {}).unwrap()
    }

    #[test]
    fn a_coarse_grid_is_refined_until_the_solution_is_resolved() {
        // The Hoffmann pad's contact opens over part of the cycle: Nτ = 8
        // leaves a residual of 5e-3 on Nτ = 16 and is doubled four times.
        let coarse = solve(Some(8), true);
        let r = coarse.resolution.as_ref().unwrap();
        assert!(r.resolved && r.refinements >= 2, "{r:?}");
        assert_eq!(coarse.n_tau, r.n_tau);
        assert_eq!(coarse.n_tau, 8 << r.refinements);
        assert!(r.check_j1.unwrap() <= super::RESOLUTION_TOL);
        assert!(coarse.is_valid());
        // The same steady state as from the default grid.
        let fine = solve(None, true);
        let (f1, f2) = (coarse.frequencies_hz()[0], fine.frequencies_hz()[0]);
        assert!((f1 - f2).abs() < 1e-6 * f2, "{f1} vs {f2}");
        // Without the check, the coarse solution stays on its grid.
        let unchecked = solve(Some(8), false);
        assert!(unchecked.resolution.is_none());
        assert_eq!(unchecked.n_tau, 8);
        assert!(unchecked.is_valid());
    }

    #[test]
    fn a_cycle_ends_with_its_floquet_exponents_and_every_dof() {
        let ss = solve(None, true);
        assert_eq!(ss.p, 1);
        assert_eq!(ss.coefficients.dofs(), 2);
        let f = ss.stability.as_ref().expect("a cycle gets Hill's exponents");
        assert!(f.stable, "the Hoffmann pad's cycle is stable: {f:?}");
        assert!(ss.slow_flow.is_empty(), "no slow flow for a cycle");
        assert!(ss.polish_distance.is_some_and(|d| d < 1e-6));
    }
}
