//! How well a GCHBM solution agrees with a time integration of the same
//! case: fundamentals, lines the solution lacks, peak displacements at the
//! contact dofs, wall times; and whether an integration started on the
//! solution stays on it.

use serde::{Deserialize, Serialize};
use squeal_core::model::Model;

use crate::comparison::Comparison;
use crate::results::{IntegrateFile, SolveFile};

/// A time-integration fundamental whose line reaches this fraction of the
/// strongest line is a mode of the response, which GCHBM must have too;
/// weaker ones (e.g. the ±15 Hz sidebands of a slowly decaying modulation on
/// the brake at μ = 0.25, 4 % of the main line) are reported, not failed.
pub const IN_RESPONSE: f64 = 0.1;

/// Largest envelope spread of an integration that stays on its start.
pub const STAYS_SPREAD: f64 = 0.02;

/// The bar of a case: the fundamentals within this relative error…
pub const FREQUENCY_BAR: f64 = 0.01;
/// …and the peak displacement at the contact dofs within this one.
pub const PEAK_BAR: f64 = 0.05;

/// The agreement of one GCHBM solution with the time integration.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Agreement {
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub mu: f64,
    pub nh: usize,
    pub converged: bool,
    pub p: usize,
    pub gchbm_hz: Vec<f64>,
    pub time_hz: Vec<f64>,
    /// Worst relative error of the GCHBM fundamentals against the nearest
    /// time-integration fundamental.
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub frequency_error: f64,
    /// Time-integration fundamentals that no GCHBM fundamental is within 1 %
    /// of: (frequency \[Hz\], its line's amplitude over the strongest line's,
    /// both the largest over the dofs).
    #[serde(deserialize_with = "squeal_core::serde_nan::vec_tuple")]
    pub unmatched_time_hz: Vec<(f64, f64)>,
    /// Worst relative error of the peak displacement over the contact dofs.
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub peak_error: f64,
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub gchbm_wall_s: f64,
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub time_wall_s: f64,
    pub time_stationary: bool,
    pub iterations: usize,
    /// Newton steps of the amplitude-controlled start of the solution's own
    /// p (on the brake the torus start) before the GCHBM iterations, summed
    /// over its amplitude steps; the build-up of each mode's cycle before it
    /// is not counted.
    pub start_iterations: usize,
    pub floquet_stable: Option<bool>,
    /// The part of the time integration's stationary record that its own
    /// fundamentals do not explain (its fit.json: least squares on their
    /// Nh = 3 harmonic set): a few % for a quasi-periodic record with at
    /// most three fundamentals, tens of % for one that is not, which no
    /// harmonic balance can then agree with.
    pub time_unexplained: Option<f64>,
    pub pass: bool,
}

impl Agreement {
    /// The GCHBM iterations, with the amplitude-controlled start's Newton
    /// steps before them when it had any.
    pub fn iterations_text(&self) -> String {
        if self.start_iterations > 0 {
            format!(
                "{} (after {} Newton steps of the amplitude-controlled start)",
                self.iterations, self.start_iterations
            )
        } else {
            self.iterations.to_string()
        }
    }
}

/// The solution `g` against the integration `t` and their comparison `c`
/// (each `None` when missing), at harmonic order `nh`; `time_unexplained`
/// from the integration's fit.
pub fn agreement(
    g: Option<&SolveFile>,
    t: Option<&IntegrateFile>,
    time_unexplained: Option<f64>,
    c: Option<&Comparison>,
    contact_dofs: &[usize],
    nh: usize,
) -> Agreement {
    let gchbm_hz = g.map(|g| g.frequencies_hz.clone()).unwrap_or_default();
    let time_hz = t.map(|t| t.response.frequencies_hz.clone()).unwrap_or_default();
    let frequency_error = gchbm_hz
        .iter()
        .map(|f| {
            time_hz
                .iter()
                .map(|ft| ((f - ft) / ft).abs())
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max);
    let unmatched_time_hz = unmatched(&gchbm_hz, t);
    // A mode in the response: a line of at least IN_RESPONSE of the strongest.
    // (NaN, a line not found: counted as a mode.)
    let missing_mode = unmatched_time_hz
        .iter()
        .any(|u| u.1 >= IN_RESPONSE || u.1.is_nan());
    let peak_error = c.map_or(f64::NAN, |c| {
        c.dofs
            .iter()
            .filter(|e| contact_dofs.contains(&e.dof))
            .map(|e| e.peak)
            .fold(0.0, f64::max)
    });
    let converged = g.is_some_and(|g| g.converged);
    let frequency_error = if c.is_some() { frequency_error } else { f64::NAN };
    let p = g.map_or(0, |g| g.p);
    Agreement {
        mu: g.map(|g| g.mu).or(t.map(|t| t.mu)).unwrap_or(f64::NAN),
        nh,
        converged,
        p,
        pass: converged
            && c.is_some()
            && frequency_error <= FREQUENCY_BAR
            && peak_error <= PEAK_BAR
            && !missing_mode,
        gchbm_hz,
        time_hz,
        frequency_error,
        unmatched_time_hz,
        peak_error,
        gchbm_wall_s: g.map_or(f64::NAN, |g| g.wall_time_s),
        time_wall_s: t.map_or(f64::NAN, |t| t.wall_time_s),
        time_stationary: t.is_some_and(|t| t.stationary),
        iterations: g.map_or(0, |g| g.iterations),
        start_iterations: g.map_or(0, SolveFile::start_iterations),
        floquet_stable: g.and_then(|g| g.stability.as_ref().and_then(|f| f.reported_stability(p))),
        time_unexplained,
    }
}

/// The integration's fundamentals that no GCHBM fundamental is within 1 % of,
/// with their line's amplitude over the strongest line's.
fn unmatched(gchbm_hz: &[f64], t: Option<&IntegrateFile>) -> Vec<(f64, f64)> {
    let Some(t) = t else { return Vec::new() };
    // Line amplitude (largest over the dofs) by frequency.
    let lines: Vec<(f64, f64)> = t
        .response
        .lines
        .iter()
        .map(|l| (l.frequency_hz, l.amplitude.iter().copied().fold(0.0, f64::max)))
        .collect();
    let strongest = lines.iter().map(|l| l.1).fold(0.0, f64::max);
    let relative = |f: f64| {
        lines
            .iter()
            .find(|l| (l.0 - f).abs() <= 1e-9 * f.abs().max(1.0))
            .map_or(f64::NAN, |l| l.1 / strongest)
    };
    t.response
        .frequencies_hz
        .iter()
        .copied()
        .filter(|ft| !gchbm_hz.iter().any(|f| ((f - ft) / ft).abs() < 0.01))
        .map(|f| (f, relative(f)))
        .collect()
}

/// The integration from a case's own GCHBM solution: does the brake stay on
/// it, and how do the two agree there?
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FromSolution {
    #[serde(flatten)]
    pub agreement: Agreement,
    /// (max − min) / mean of the window RMS over the whole integration.
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub envelope_spread: f64,
    /// The integration has no fundamental that GCHBM lacks whose line
    /// reaches [`IN_RESPONSE`] of the strongest, and its envelope spreads by
    /// at most [`STAYS_SPREAD`]: the solution is a stable steady state of the
    /// full model, as far as the run's length resolves (a weaker line or a
    /// slower drift is not decided).
    pub stays: bool,
}

/// Whether the integration `t` from a solution stays on it.
pub fn from_solution(agreement: Agreement, t: &IntegrateFile) -> FromSolution {
    let envelope_spread = t.envelope_spread();
    let new_mode = agreement
        .unmatched_time_hz
        .iter()
        .any(|u| u.1 >= IN_RESPONSE || u.1.is_nan());
    let stays = !agreement.time_hz.is_empty() && !new_mode && envelope_spread <= STAYS_SPREAD;
    FromSolution {
        agreement,
        envelope_spread,
        stays,
    }
}

/// The normal dofs of the contacts, pad and disc, sorted.
pub fn contact_dofs(model: &Model) -> Vec<usize> {
    let mut d: Vec<usize> = model
        .contacts
        .iter()
        .flat_map(|c| [Some(c.pad_normal), c.disc_normal])
        .flatten()
        .collect();
    d.sort_unstable();
    d.dedup();
    d
}
