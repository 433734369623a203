//! Starts of a solve other than eq. (38): p single-frequency cycles combined
//! into a p-frequency start (the build-up), any coefficients of every dof
//! turned into a problem's unknowns (a warm start, a fit of a time record),
//! and the coefficients of every dof recovered from a solution.

use faer::c64;
use squeal_core::harmonics::Coefficients;
use squeal_core::model::Model;

use super::error::SolveError;
use super::inputs::{make_problem, Prepared};
use super::settings::Settings;
use super::state::WarmStart;
use crate::gchbm::Start;
use crate::initialization::StartMode;
use crate::problem::{coef_index, HarmonicBalance};

/// Every dof's coefficients of the solution (z, ω) of `prob`.
pub fn full_coefficients(prob: &mut dyn HarmonicBalance, z: &[f64], omega: &[f64]) -> Coefficients {
    let n = prob.system().dofs();
    let zf = prob.recover(z, omega);
    let rows = prob.harmonics().len();
    Coefficients {
        k: prob.harmonics().to_vec(),
        cos: (0..rows)
            .map(|r| (0..n).map(|d| zf[coef_index(r, false) * n + d]).collect())
            .collect(),
        sin: (0..rows)
            .map(|r| {
                (0..n)
                    .map(|d| {
                        if r == 0 {
                            0.0
                        } else {
                            zf[coef_index(r, true) * n + d]
                        }
                    })
                    .collect()
            })
            .collect(),
    }
}

/// A p-frequency start from p single-frequency cycles `cycles[j]` = (z, ω,
/// phase dof) of the p = 1 problem with the same block layout: harmonic m of
/// cycle j goes to the row k = m·eⱼ, the static rows' shifts from `z_static`
/// add up, every mixed harmonic starts at 0.
pub fn combine_cycles(
    prob: &dyn HarmonicBalance,
    z_static: &[f64],
    cycles: &[(Vec<f64>, f64, usize)],
    shapes: Vec<Vec<c64>>,
) -> Start {
    let n = prob.block();
    let mut z = vec![0.0; prob.len()];
    z[..n].copy_from_slice(&z_static[..n]);
    for (zj, _, _) in cycles {
        for i in 0..n {
            z[i] += zj[i] - z_static[i];
        }
    }
    // A cycle whose fundamental is negative at its phase dof is shifted by
    // half a period (harmonic m times (−1)^m), so that every amplitude of the
    // start is positive.
    let flip: Vec<bool> = cycles
        .iter()
        .map(|(zj, _, d)| zj[coef_index(1, false) * n + d] < 0.0)
        .collect();
    for (r, k) in prob.harmonics().iter().enumerate().skip(1) {
        let nonzero: Vec<usize> = (0..k.len()).filter(|&j| k[j] != 0).collect();
        if let [j] = nonzero[..] {
            let m = k[j] as usize;
            let zj = &cycles[j].0;
            let sign = if flip[j] && m % 2 == 1 { -1.0 } else { 1.0 };
            for sine in [false, true] {
                let (dst, src) = (coef_index(r, sine) * n, coef_index(m, sine) * n);
                for i in 0..n {
                    z[dst + i] = sign * zj[src + i];
                }
            }
        }
    }
    Start {
        z,
        omega: cycles.iter().map(|c| c.1).collect(),
        shapes,
        phase_dofs: cycles.iter().map(|c| c.2).collect(),
    }
}

/// `prob`'s unknowns from every dof's coefficients, shifted in phase along
/// each τⱼ so that the eⱼ row is real at its largest unknown (that unknown's
/// sine coefficient is the phase condition): τⱼ → τⱼ + θⱼ turns row k's
/// (a, b) into (a cos φ + b sin φ, b cos φ − a sin φ), φ = k·θ.
pub fn start_from_coefficients(
    prob: &dyn HarmonicBalance,
    c: &Coefficients,
    omega: &[f64],
    shapes: Vec<Vec<c64>>,
) -> Start {
    let nf = c.dofs();
    let rows = prob.n_coef();
    let mut full = vec![0.0; rows * nf];
    for (r, k) in c.k.iter().enumerate() {
        // Rows in the problem's harmonic order (the same set, looked up).
        let Some(pr) = prob.harmonics().iter().position(|h| h == k) else {
            continue;
        };
        for d in 0..nf {
            full[coef_index(pr, false) * nf + d] = c.cos[r][d];
            if pr > 0 {
                full[coef_index(pr, true) * nf + d] = c.sin[r][d];
            }
        }
    }
    let mut z = prob.restrict(&full);
    let n = prob.block();
    let p = prob.p();
    let mut theta = vec![0.0; p];
    let mut phase_dofs = Vec::with_capacity(p);
    for (j, th) in theta.iter_mut().enumerate() {
        let r = prob.fundamental_row(j);
        let (ca, cb) = (coef_index(r, false) * n, coef_index(r, true) * n);
        let imax = (0..n)
            .max_by(|&a, &b| z[ca + a].hypot(z[cb + a]).total_cmp(&z[ca + b].hypot(z[cb + b])))
            .unwrap_or(0);
        *th = z[cb + imax].atan2(z[ca + imax]);
        phase_dofs.push(imax);
    }
    for (r, k) in prob.harmonics().iter().enumerate().skip(1) {
        let phi: f64 = k.iter().zip(&theta).map(|(&kj, t)| kj as f64 * t).sum();
        let (sn, cs) = phi.sin_cos();
        let (ca, cb) = (coef_index(r, false) * n, coef_index(r, true) * n);
        for i in 0..n {
            let (a, b) = (z[ca + i], z[cb + i]);
            z[ca + i] = a * cs + b * sn;
            z[cb + i] = b * cs - a * sn;
        }
    }
    for (j, &d) in phase_dofs.iter().enumerate() {
        z[coef_index(prob.fundamental_row(j), true) * n + d] = 0.0;
    }
    Start {
        z,
        omega: omega.to_vec(),
        shapes,
        phase_dofs,
    }
}

/// What [`warm_problem`] sets up.
pub(super) struct WarmProblem<'a> {
    pub(super) prob: Box<dyn HarmonicBalance + 'a>,
    pub(super) modes: Vec<StartMode>,
    pub(super) start: Start,
}

/// The problem at the warm start's p, Nh and Nτ, its J₂ modes and its start.
/// J₂ continues the warm point's own modes: at a harmonic-balance solution
/// the eⱼ row of every dof is the describing-function system's eigenvector
/// for iωⱼ (module docs of `constraint`), a fundamental need not be one of
/// the CEA's unstable modes (the brake's torus carries the 897 Hz mode,
/// stable at the equilibrium), and the fundamentals need not be in
/// frequency order.
pub(super) fn warm_problem<'a>(
    pr: &'a Prepared,
    model: &Model,
    s: &Settings,
    warm: &WarmStart,
) -> Result<WarmProblem<'a>, SolveError> {
    let p = warm.frequencies_hz.len();
    let prob = make_problem(&pr.sys, model, &pr.u_static, s.condense, p, s.nh, warm.n_tau)?;
    let omega: Vec<f64> = warm
        .frequencies_hz
        .iter()
        .map(|f| 2.0 * std::f64::consts::PI * f)
        .collect();
    let shapes: Vec<Vec<c64>> = (0..p).map(|j| warm.coefficients.fundamental_shape(j)).collect();
    let modes: Vec<StartMode> = shapes
        .iter()
        .zip(&omega)
        .map(|(sh, &w)| StartMode {
            s: c64::new(0.0, w),
            shape: sh.clone(),
        })
        .collect();
    let start = start_from_coefficients(&*prob, &warm.coefficients, &omega, shapes);
    Ok(WarmProblem { prob, modes, start })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::residual::HbProblem;
    use squeal_core::harmonics::{harmonic_set, synthesize};
    use squeal_core::test_problems::van_der_pol;

    #[test]
    fn coefficients_become_unknowns_shifted_to_the_phase_condition() {
        // x(t) = A cos(ωt + φ) + B cos(2ωt + ψ) on a 2-dof system, dof 1 the larger.
        let sys = van_der_pol(0.1, &[1.0, 1.0]);
        let prob = HbProblem::new(&sys, 1, 2, 16);
        let (a, phi, b, psi): (f64, f64, f64, f64) = (0.7, 0.9, 0.2, -0.4);
        let k = harmonic_set(1, 2);
        let c = Coefficients {
            k: k.clone(),
            cos: vec![
                vec![0.1, 0.3],
                vec![0.5 * a * phi.cos(), a * phi.cos()],
                vec![0.0, b * psi.cos()],
            ],
            sin: vec![
                vec![0.0, 0.0],
                vec![-0.5 * a * phi.sin(), -a * phi.sin()],
                vec![0.0, -b * psi.sin()],
            ],
        };
        let w = 2.0;
        let st = start_from_coefficients(&prob, &c, &[w], Vec::new());
        assert_eq!(st.phase_dofs, vec![1]);
        let n = prob.block();
        let row1 = coef_index(prob.fundamental_row(0), true) * n;
        assert_eq!(
            st.z[row1 + 1],
            0.0,
            "the phase condition holds at the largest dof"
        );
        assert!((st.z[coef_index(1, false) * n + 1] - a).abs() < 1e-14);
        // The start is the same signal shifted in time by θ/ω, θ = −φ.
        let shift = -phi / w;
        for d in 0..2 {
            let cs: Vec<f64> = (0..3).map(|r| st.z[coef_index(r, false) * n + d]).collect();
            let sn: Vec<f64> = (0..3)
                .map(|r| {
                    if r == 0 {
                        0.0
                    } else {
                        st.z[coef_index(r, true) * n + d]
                    }
                })
                .collect();
            let t = [0.0, 0.3, 1.1, 2.5];
            let shifted: Vec<f64> = t.iter().map(|x| x + shift).collect();
            let xc = c.dof(d);
            let original = synthesize(&k, &xc.0, &xc.1, &[w], &shifted);
            let started = synthesize(&k, &cs, &sn, &[w], &t);
            for (u, v) in original.iter().zip(&started) {
                assert!((u - v).abs() < 1e-13, "dof {d}: {u} vs {v}");
            }
        }
    }

    #[test]
    fn cycles_combine_into_the_rows_of_their_own_fundamental() {
        let sys = van_der_pol(0.1, &[1.0, 1.5]);
        let one = HbProblem::new(&sys, 1, 2, 16);
        let two = HbProblem::new(&sys, 2, 2, 16);
        let n = one.block();
        let len = one.len();
        let static_z: Vec<f64> = (0..two.len()).map(|i| if i < n { 0.5 } else { 0.0 }).collect();
        let mut z1: Vec<f64> = (0..len).map(|i| 1.0 + i as f64).collect();
        let z2: Vec<f64> = (0..len).map(|i| 10.0 + i as f64).collect();
        // Cycle 1's fundamental is negative at its phase dof: shifted by half a period.
        z1[coef_index(1, false) * n] = -3.0;
        let st = combine_cycles(
            &two,
            &static_z,
            &[(z1.clone(), 1.0, 0), (z2.clone(), 1.5, 1)],
            Vec::new(),
        );
        assert_eq!(st.omega, vec![1.0, 1.5]);
        assert_eq!(st.phase_dofs, vec![0, 1]);
        for i in 0..n {
            assert_eq!(st.z[i], 0.5 + (z1[i] - 0.5) + (z2[i] - 0.5), "static shifts add");
        }
        for (r, k) in two.harmonics().iter().enumerate().skip(1) {
            for sine in [false, true] {
                let dst = &st.z[coef_index(r, sine) * n..][..n];
                let expected: Vec<f64> = match k[..] {
                    [m, 0] => {
                        let sign = if m % 2 == 1 { -1.0 } else { 1.0 };
                        z1[coef_index(m as usize, sine) * n..][..n]
                            .iter()
                            .map(|x| sign * x)
                            .collect()
                    }
                    [0, m] => z2[coef_index(m as usize, sine) * n..][..n].to_vec(),
                    _ => vec![0.0; n],
                };
                assert_eq!(dst, &expected[..], "row {k:?}, sine {sine}");
            }
        }
    }

    #[test]
    fn every_dof_is_recovered_from_the_unknowns_of_the_full_problem() {
        let sys = van_der_pol(0.1, &[1.0, 1.5]);
        let mut prob = HbProblem::new(&sys, 1, 2, 16);
        let z: Vec<f64> = (0..prob.len()).map(|i| 0.1 * i as f64).collect();
        let c = full_coefficients(&mut prob, &z, &[1.0]);
        assert_eq!(c.k, harmonic_set(1, 2));
        let n = prob.block();
        for r in 0..3 {
            for d in 0..2 {
                assert_eq!(c.cos[r][d], z[coef_index(r, false) * n + d]);
                let s = if r == 0 {
                    0.0
                } else {
                    z[coef_index(r, true) * n + d]
                };
                assert_eq!(c.sin[r][d], s);
            }
        }
    }
}
