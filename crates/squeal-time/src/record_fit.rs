//! A harmonic-balance start from a time integration's stationary record: the
//! record of every dof fitted by least squares onto the harmonic set (eq. 14)
//! of the fundamentals the record's spectrum shows.
//!
//! This is the p + 1 start where Hill's method cannot give one: on the brake
//! the Floquet exponents of a torus are not accurate enough to name the
//! growing perturbation (docs/method.md, "Tori"), but an integration started
//! on the torus shows it as a new spectral line. The fit turns that record,
//! with the new line as one more fundamental, into every dof's coefficients,
//! which `squeal solve --from-fit` then solves exactly. How well the p
//! fundamentals explain the record is the fit's residual: near 0 for a
//! quasi-periodic record with those fundamentals, large for one that is not.

use squeal_core::harmonics::Coefficients;

/// The fitted start and how well it explains the record.
#[derive(Clone, Debug)]
pub struct RecordFit {
    pub frequencies_hz: Vec<f64>,
    /// Every dof's coefficients on the harmonic set of `frequencies_hz`.
    pub coefficients: Coefficients,
    /// ‖u − fit‖ / ‖u − mean u‖ over the residual dofs: the part of the
    /// vibration the harmonic set does not explain.
    pub residual: f64,
}

/// Fits the records `u[dof][sample]` (rate `fs`, first sample at t = 0) onto
/// the harmonic set of order `nh` of the fundamentals `freqs_hz`; the
/// residual is measured on `residual_dofs` (all dofs when empty; NaN when
/// none of them is in the record). `None` when there is no fundamental or
/// the record has fewer than 4 samples per unknown of one dof's fit.
pub fn fit_record(
    u: &[Vec<f64>],
    fs: f64,
    freqs_hz: &[f64],
    nh: usize,
    residual_dofs: &[usize],
) -> Option<RecordFit> {
    if freqs_hz.is_empty() || nh == 0 || !(fs > 0.0) {
        return None;
    }
    let n = u.first().map_or(0, Vec::len);
    let rows = squeal_core::harmonics::harmonic_count(freqs_hz.len(), nh);
    if n < 4 * (2 * rows + 1) {
        return None;
    }
    let coefficients = Coefficients::fit(u, fs, freqs_hz, nh);
    let omega: Vec<f64> = freqs_hz.iter().map(|f| 2.0 * std::f64::consts::PI * f).collect();
    let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
    let dofs: Vec<usize> = if residual_dofs.is_empty() {
        (0..u.len()).collect()
    } else {
        residual_dofs.iter().copied().filter(|&d| d < u.len()).collect()
    };
    let (mut miss, mut total) = (0.0, 0.0);
    for &d in &dofs {
        let (cs, sn) = coefficients.dof(d);
        let x = squeal_core::harmonics::synthesize(&coefficients.k, &cs, &sn, &omega, &t);
        let mean = u[d].iter().sum::<f64>() / n as f64;
        for (a, b) in u[d].iter().zip(&x) {
            miss += (a - b) * (a - b);
            total += (a - mean) * (a - mean);
        }
    }
    Some(RecordFit {
        frequencies_hz: freqs_hz.to_vec(),
        coefficients,
        residual: if dofs.is_empty() {
            f64::NAN
        } else if total > 0.0 {
            (miss / total).sqrt()
        } else {
            0.0
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A record synthesized from known coefficients on a p = 3 set is fitted
    /// back exactly, with residual ≈ 0; with one fundamental left out the
    /// residual is the left-out part's share.
    #[test]
    fn a_quasi_periodic_record_is_fitted_back() {
        let f = [56.7, 89.68, 51.3];
        let k = squeal_core::harmonics::harmonic_set(3, 2);
        let fs = 2000.0;
        let n = 8000;
        let omega: Vec<f64> = f.iter().map(|x| 2.0 * std::f64::consts::PI * x).collect();
        let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
        let coef = |r: usize, d: usize, s: f64| ((r * 7 + d * 3) as f64 * s).sin() / (1.0 + r as f64);
        let u: Vec<Vec<f64>> = (0..2)
            .map(|d| {
                let cs: Vec<f64> = (0..k.len()).map(|r| coef(r, d, 0.37)).collect();
                let sn: Vec<f64> = (0..k.len())
                    .map(|r| if r == 0 { 0.0 } else { coef(r, d, 0.71) })
                    .collect();
                squeal_core::harmonics::synthesize(&k, &cs, &sn, &omega, &t)
            })
            .collect();
        let fit = fit_record(&u, fs, &f, 2, &[]).expect("a fit");
        assert!(fit.residual < 1e-10, "residual {}", fit.residual);
        for d in 0..2 {
            for r in 0..k.len() {
                assert!((fit.coefficients.cos[r][d] - coef(r, d, 0.37)).abs() < 1e-9);
            }
        }
        let two = fit_record(&u, fs, &f[..2], 2, &[]).expect("a fit");
        assert!(
            two.residual > 0.1,
            "the third fundamental is missing: {}",
            two.residual
        );
        assert!(fit_record(&u, fs, &[], 2, &[]).is_none());
        assert!(fit_record(&[u[0][..20].to_vec()], fs, &f, 2, &[]).is_none());
    }
}
