//! The inputs of a solve: the settings checked, the statics and the CEA's
//! unstable modes at μ, the modes chosen as fundamentals, the AFT grid and
//! the problem at the chosen condensation level (eqs. 17, 32–36, or the gap
//! condensation).

use squeal_core::model::Model;
use squeal_core::SecondOrderSystem;
use squeal_stability::statics::{solve_static, StaticOptions};

use super::error::{SolveError, MAX_FUNDAMENTALS, MAX_GRID_SAMPLES, MAX_NH};
use super::settings::{Condensation, ModeChoice, Settings};
use crate::condense::Partition;
use crate::constraint::Linearization;
use crate::gap_condensation::GapProblem;
use crate::gchbm::GchbmOptions;
use crate::initialization::{estimate_eta, unstable_start_modes, StartMode};
use crate::problem::HarmonicBalance;
use crate::residual::HbProblem;

/// The problem at a condensation level.
pub fn make_problem<'a>(
    sys: &'a SecondOrderSystem,
    model: &Model,
    u_static: &[f64],
    condense: Condensation,
    p: usize,
    nh: usize,
    n_tau: usize,
) -> Result<Box<dyn HarmonicBalance + 'a>, SolveError> {
    Ok(match condense {
        Condensation::None => Box::new(HbProblem::condensed(
            sys,
            p,
            nh,
            n_tau,
            Partition::full(model.dofs()),
        )),
        Condensation::Nonlinear => Box::new(HbProblem::condensed(
            sys,
            p,
            nh,
            n_tau,
            Partition::new(model.dofs(), &model.nonlinear_dof_list()),
        )),
        Condensation::Gaps => Box::new(GapProblem::new(sys, p, nh, n_tau, u_static)?),
    })
}

/// The default Nτ for Nh: twice what a polynomial law of degree 3 needs
/// (4·Nh). Where contacts open, a solution at 4·Nh was at times too far from
/// the resolved one for the refinement to reach it (two-mode model, μ = 0.3,
/// Nh = 5: Nτ = 32 failed, 64 converged).
pub fn default_n_tau(nh: usize) -> usize {
    (8 * nh).next_power_of_two().max(16)
}

/// What a solve at one μ starts from: the system, the static state, the
/// chosen modes and the scale of the contact penetrations.
pub(super) struct Prepared {
    pub(super) sys: SecondOrderSystem,
    pub(super) u_static: Vec<f64>,
    /// The modes chosen as fundamentals, ascending in frequency.
    pub(super) modes: Vec<StartMode>,
    /// Number of unstable modes at μ.
    pub(super) unstable: usize,
    /// The largest static penetration (1e-3 m without contact): the scale of
    /// the start's amplitudes.
    pub(super) length: f64,
}

/// Checks the settings that do not depend on the model.
pub(super) fn check_settings(s: &Settings, mu: f64) -> Result<(), SolveError> {
    if s.nh == 0 || s.nh > MAX_NH {
        return Err(SolveError::HarmonicOrder {
            nh: s.nh,
            max: MAX_NH,
        });
    }
    if !(mu.is_finite() && mu >= 0.0) {
        return Err(SolveError::FrictionCoefficient { mu });
    }
    Ok(())
}

/// The statics at μ, the system, its unstable modes and the modes chosen
/// from them.
pub(super) fn prepare(model: &Model, mu: f64, s: &Settings) -> Result<Prepared, SolveError> {
    check_settings(s, mu)?;
    let st = solve_static(model, mu, &StaticOptions::default())
        .map_err(|source| SolveError::Statics { mu, source })?;
    let sys = SecondOrderSystem::from_model(model, mu).ok_or(SolveError::SingularMass)?;
    let unstable = unstable_start_modes(&sys, &st.u).map_err(|source| SolveError::Cea { mu, source })?;
    if unstable.is_empty() {
        return Err(SolveError::StableEquilibrium { mu });
    }
    let modes = choose_modes(&unstable, &s.modes, mu)?;
    let length = st
        .contacts
        .iter()
        .map(|c| c.penetration.abs())
        .fold(0.0, f64::max);
    Ok(Prepared {
        sys,
        u_static: st.u,
        unstable: unstable.len(),
        modes,
        length: if length > 0.0 { length } else { 1e-3 },
    })
}

/// The fundamentals' modes from the unstable ones (most unstable first),
/// ascending in frequency: all of them up to [`MAX_FUNDAMENTALS`], the
/// `Count` most unstable, or the one nearest to each `Select` frequency.
pub(super) fn choose_modes(
    unstable: &[StartMode],
    choice: &ModeChoice,
    mu: f64,
) -> Result<Vec<StartMode>, SolveError> {
    let mut modes = match choice {
        ModeChoice::Auto => unstable[..unstable.len().min(MAX_FUNDAMENTALS)].to_vec(),
        &ModeChoice::Count(p) => {
            if p == 0 || p > unstable.len() {
                return Err(SolveError::ModeCount {
                    asked: p,
                    unstable: unstable.len(),
                    mu,
                });
            }
            if p > MAX_FUNDAMENTALS {
                return Err(SolveError::TooManyFundamentals {
                    asked: p,
                    max: MAX_FUNDAMENTALS,
                });
            }
            unstable[..p].to_vec()
        }
        ModeChoice::Select(freqs) => {
            if freqs.len() > MAX_FUNDAMENTALS {
                return Err(SolveError::TooManyFundamentals {
                    asked: freqs.len(),
                    max: MAX_FUNDAMENTALS,
                });
            }
            let mut chosen: Vec<StartMode> = Vec::new();
            for &f in freqs {
                let w = 2.0 * std::f64::consts::PI * f;
                let m = unstable
                    .iter()
                    .filter(|m| !chosen.iter().any(|c| c.s == m.s))
                    .min_by(|x, y| (x.s.im - w).abs().total_cmp(&(y.s.im - w).abs()))
                    .ok_or(SolveError::SelectionExceedsUnstable {
                        asked: freqs.len(),
                        unstable: unstable.len(),
                        mu,
                    })?;
                chosen.push(m.clone());
            }
            chosen
        }
    };
    modes.sort_by(|x, y| x.s.im.total_cmp(&y.s.im));
    Ok(modes)
}

/// Nτ of a fresh solve with p fundamentals: the settings' or the default,
/// checked against 2·Nh + 1 and the largest grid.
pub(super) fn samples_per_axis(s: &Settings, p: usize) -> Result<usize, SolveError> {
    let n_tau = s.n_tau.unwrap_or_else(|| default_n_tau(s.nh));
    if n_tau < 2 * s.nh + 1 {
        return Err(SolveError::SamplesTooFew {
            n_tau,
            min: 2 * s.nh + 1,
        });
    }
    if n_tau.checked_pow(p as u32).is_none_or(|n| n > MAX_GRID_SAMPLES) {
        return Err(SolveError::SamplesTooMany {
            n_tau,
            p,
            max: MAX_GRID_SAMPLES,
        });
    }
    Ok(n_tau)
}

/// η of eq. (38) per mode: the settings' (checked), or the
/// describing-function estimate of each mode alone (half the penetration
/// scale where it has none).
pub(super) fn start_amplitudes(
    prob: &mut dyn HarmonicBalance,
    pr: &Prepared,
    s: &Settings,
) -> Result<Vec<f64>, SolveError> {
    let p = pr.modes.len();
    match &s.eta {
        None => Ok((0..p)
            .map(|j| estimate_eta(prob, &pr.u_static, &pr.modes, j, pr.length).unwrap_or(0.5 * pr.length))
            .collect()),
        Some(e) if e.len() == p && e.iter().all(|x| x.is_finite() && *x > 0.0) => Ok(e.clone()),
        Some(e) => Err(SolveError::Eta {
            given: e.len(),
            expected: p,
        }),
    }
}

/// The GCHBM options of the settings: the tolerances default to 1e-9 with
/// the describing-function linearization, and to the paper's 0.01 with the
/// others (which cannot meet J₁ and J₂ exactly together).
pub(super) fn gchbm_options(s: &Settings) -> GchbmOptions {
    let loose = if s.linearization == Linearization::Describing {
        1e-9
    } else {
        1e-2
    };
    GchbmOptions {
        eps1: s.eps1.unwrap_or(loose),
        eps2: s.eps2.unwrap_or(loose),
        max_iterations: s.max_iterations,
        linearization: s.linearization,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::c64;

    fn mode(re: f64, f_hz: f64) -> StartMode {
        StartMode {
            s: c64::new(re, 2.0 * std::f64::consts::PI * f_hz),
            shape: vec![c64::new(1.0, 0.0)],
        }
    }

    /// Most unstable first, as the CEA hands them over.
    fn unstable() -> Vec<StartMode> {
        vec![
            mode(3.0, 900.0),
            mode(2.0, 1500.0),
            mode(1.0, 400.0),
            mode(0.5, 2000.0),
        ]
    }

    fn freqs(m: &[StartMode]) -> Vec<f64> {
        m.iter()
            .map(|m| (m.s.im / (2.0 * std::f64::consts::PI)).round())
            .collect()
    }

    #[test]
    fn auto_takes_the_three_most_unstable_in_frequency_order() {
        let m = choose_modes(&unstable(), &ModeChoice::Auto, 0.3).unwrap();
        assert_eq!(freqs(&m), vec![400.0, 900.0, 1500.0]);
    }

    #[test]
    fn a_count_takes_the_most_unstable_and_is_bounded() {
        let m = choose_modes(&unstable(), &ModeChoice::Count(2), 0.3).unwrap();
        assert_eq!(freqs(&m), vec![900.0, 1500.0]);
        assert!(matches!(
            choose_modes(&unstable(), &ModeChoice::Count(0), 0.3),
            Err(SolveError::ModeCount {
                asked: 0,
                unstable: 4,
                ..
            })
        ));
        assert!(matches!(
            choose_modes(&unstable()[..2], &ModeChoice::Count(3), 0.3),
            Err(SolveError::ModeCount {
                asked: 3,
                unstable: 2,
                ..
            })
        ));
        assert!(matches!(
            choose_modes(&unstable(), &ModeChoice::Count(4), 0.3),
            Err(SolveError::TooManyFundamentals { asked: 4, max: 3 })
        ));
    }

    #[test]
    fn a_selection_takes_the_nearest_mode_once() {
        let m = choose_modes(&unstable(), &ModeChoice::Select(vec![1900.0, 1000.0]), 0.3).unwrap();
        assert_eq!(freqs(&m), vec![900.0, 2000.0]);
        // Two frequencies near one mode: the second gets the next nearest.
        let m = choose_modes(&unstable(), &ModeChoice::Select(vec![910.0, 905.0]), 0.3).unwrap();
        assert_eq!(freqs(&m), vec![400.0, 900.0]);
        assert!(matches!(
            choose_modes(&unstable()[..1], &ModeChoice::Select(vec![900.0, 1500.0]), 0.3),
            Err(SolveError::SelectionExceedsUnstable {
                asked: 2,
                unstable: 1,
                ..
            })
        ));
        assert!(matches!(
            choose_modes(&unstable(), &ModeChoice::Select(vec![1.0; 4]), 0.3),
            Err(SolveError::TooManyFundamentals { asked: 4, .. })
        ));
    }

    #[test]
    fn settings_out_of_range_are_refused_with_their_values() {
        let s = |nh| Settings {
            nh,
            ..Settings::default()
        };
        assert!(matches!(
            check_settings(&s(0), 0.3),
            Err(SolveError::HarmonicOrder { nh: 0, max: 64 })
        ));
        assert!(matches!(
            check_settings(&s(65), 0.3),
            Err(SolveError::HarmonicOrder { nh: 65, .. })
        ));
        assert!(matches!(
            check_settings(&s(3), -0.1),
            Err(SolveError::FrictionCoefficient { .. })
        ));
        assert!(check_settings(&s(64), f64::NAN).is_err());
        assert!(check_settings(&s(64), 0.0).is_ok());
    }

    #[test]
    fn the_grid_is_the_default_or_checked() {
        assert_eq!(default_n_tau(1), 16);
        assert_eq!(default_n_tau(3), 32);
        assert_eq!(default_n_tau(5), 64);
        let s = |nh, n_tau| Settings {
            nh,
            n_tau,
            ..Settings::default()
        };
        assert_eq!(samples_per_axis(&s(5, None), 2).unwrap(), 64);
        assert!(matches!(
            samples_per_axis(&s(5, Some(10)), 1),
            Err(SolveError::SamplesTooFew { n_tau: 10, min: 11 })
        ));
        assert!(matches!(
            samples_per_axis(&s(5, Some(256)), 3),
            Err(SolveError::SamplesTooMany { n_tau: 256, p: 3, .. })
        ));
        assert_eq!(samples_per_axis(&s(5, Some(128)), 3).unwrap(), 128);
    }

    #[test]
    fn tolerances_follow_the_linearization() {
        let o = gchbm_options(&Settings::default());
        assert_eq!((o.eps1, o.eps2), (1e-9, 1e-9));
        let o = gchbm_options(&Settings {
            linearization: Linearization::Iwan,
            eps2: Some(1e-3),
            ..Settings::default()
        });
        assert_eq!((o.eps1, o.eps2), (1e-2, 1e-3));
    }
}
