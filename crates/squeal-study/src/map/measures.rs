//! What a map shows of each point: the peak vibration of the contacts' gap,
//! the dominant fundamental, and the CEA's squeal propensity.

use std::f64::consts::TAU;

use squeal_core::harmonics::Coefficients;
use squeal_core::model::Model;
use squeal_stability::sweep::CeaSolver;
use squeal_stability::{sweep, SweepOptions};

use crate::results::SweepPointFile;

/// Phases per fundamental on which a steady state is sampled for its peak:
/// the hyper-time grid has this to the power p points.
fn phases(p: usize) -> usize {
    match p {
        1 => 256,
        2 => 48,
        _ => 16,
    }
}

/// The peak contact displacement of a sweep point: 0 for a point without a
/// steady state, else [`peak_contact_displacement`] of its coefficients.
pub fn point_peak(model: &Model, pt: &SweepPointFile) -> f64 {
    match pt.coefficients.as_ref().filter(|_| pt.solved() && pt.p > 0) {
        Some(c) => peak_contact_displacement(model, c, pt.p),
        None => 0.0,
    }
}

/// max over the contacts and over the (hyper-)period of |δ − δ̄|, δ the
/// normal gap coordinate (pad minus disc) and δ̄ its mean: the amplitude of
/// the contacts' vibration \[m\], sampled on 256, 48 or 16 phases per
/// fundamental (p = 1, 2, 3) of the p-frequency coefficients `c`.
pub fn peak_contact_displacement(model: &Model, c: &Coefficients, p: usize) -> f64 {
    let mut dofs = Vec::with_capacity(2 * model.contacts.len());
    for ct in &model.contacts {
        dofs.push(ct.pad_normal);
        dofs.extend(ct.disc_normal);
    }
    let gaps = |u: &[f64]| -> Vec<f64> {
        let mut out = Vec::with_capacity(model.contacts.len());
        let mut i = 0;
        for ct in &model.contacts {
            let disc = if ct.disc_normal.is_some() { u[i + 1] } else { 0.0 };
            out.push(u[i] - disc);
            i += 1 + usize::from(ct.disc_normal.is_some());
        }
        out
    };
    // Only displacements are needed: the rates do not enter.
    let omega = vec![0.0; p];
    let zero_row = c.k.iter().position(|k| k.iter().all(|&x| x == 0));
    let mean = gaps(
        &dofs
            .iter()
            .map(|&d| zero_row.map_or(0.0, |r| c.cos[r][d]))
            .collect::<Vec<_>>(),
    );
    let n = phases(p);
    let total = n.pow(p as u32);
    let mut tau = vec![0.0; p];
    let mut peak: f64 = 0.0;
    for flat in 0..total {
        let mut rest = flat;
        for t in tau.iter_mut() {
            *t = TAU * (rest % n) as f64 / n as f64;
            rest /= n;
        }
        let (u, _) = c.state_on(&dofs, &tau, &omega);
        for (g, m) in gaps(&u).iter().zip(&mean) {
            peak = peak.max((g - m).abs());
        }
    }
    peak
}

/// The fundamental with the largest first-harmonic amplitude \[Hz\]; NaN for
/// a point without a steady state.
pub fn dominant_frequency(pt: &SweepPointFile) -> f64 {
    if !pt.solved() {
        return f64::NAN;
    }
    pt.fundamental_amplitudes
        .iter()
        .zip(&pt.frequencies_hz)
        .max_by(|a, b| a.0.total_cmp(b.0))
        .map_or(f64::NAN, |(_, &f)| f)
}

/// At each μ of `mu`, the CEA's largest α = 200·a/ω \[%\] over the tracked
/// modes (eq. 41 of the paper): positive when the sliding equilibrium is
/// unstable, the larger the stronger. NaN everywhere when the CEA fails
/// (the steady states then say why).
pub fn propensity(model: &Model, mu: &[f64]) -> Vec<f64> {
    let options = SweepOptions {
        solver: CeaSolver::auto(model.dofs(), None),
        ..SweepOptions::new(mu.to_vec())
    };
    match sweep(model, &options, &mut |_, _| {}) {
        Ok(r) => (0..mu.len())
            .map(|i| {
                r.modes
                    .iter()
                    .map(|b| b.propensity[i])
                    .filter(|a| a.is_finite())
                    .fold(f64::NAN, f64::max)
            })
            .collect(),
        Err(_) => vec![f64::NAN; mu.len()],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use squeal_core::model::examples::two_mode;

    /// Coefficients with δ of contact 0 = a cos τ₁ + b sin 2τ₁ (p = 1) or
    /// a cos τ₁ + b cos τ₂ (p = 2), on a static offset.
    fn coefficients(model: &Model, p: usize, a: f64, b: f64) -> Coefficients {
        let ct = &model.contacts[0];
        let n = model.dofs();
        let row = |v: f64, d: usize| {
            let mut r = vec![0.0; n];
            r[d] = v;
            r
        };
        let k = match p {
            1 => vec![vec![0], vec![1], vec![2]],
            _ => vec![vec![0, 0], vec![1, 0], vec![0, 1]],
        };
        let (cos, sin) = match p {
            1 => (
                vec![row(-3e-4, ct.pad_normal), row(a, ct.pad_normal), row(0.0, 0)],
                vec![row(0.0, 0), row(0.0, 0), row(b, ct.pad_normal)],
            ),
            _ => (
                vec![
                    row(-3e-4, ct.pad_normal),
                    row(a, ct.pad_normal),
                    row(b, ct.pad_normal),
                ],
                vec![row(0.0, 0); 3],
            ),
        };
        Coefficients { k, cos, sin }
    }

    #[test]
    fn the_peak_of_two_phase_locked_lines_is_found_on_the_grid() {
        let model = two_mode();
        let (a, b) = (2e-5, 7e-6);
        // max over τ of |a cos τ + b sin 2τ|, by a 10⁶-point scan.
        let exact = (0..1_000_000)
            .map(|i| {
                let t = TAU * i as f64 / 1e6;
                (a * t.cos() + b * (2.0 * t).sin()).abs()
            })
            .fold(0.0, f64::max);
        let peak = peak_contact_displacement(&model, &coefficients(&model, 1, a, b), 1);
        assert!((peak - exact).abs() < 1e-3 * exact, "{peak} vs {exact}");
    }

    #[test]
    fn the_peak_on_a_torus_is_the_sum_of_the_amplitudes() {
        let model = two_mode();
        let peak = peak_contact_displacement(&model, &coefficients(&model, 2, 2e-5, 7e-6), 2);
        // Both cosines are 1 at τ = (0, 0), a grid point.
        assert!((peak - 2.7e-5).abs() < 1e-15, "{peak}");
    }
}
