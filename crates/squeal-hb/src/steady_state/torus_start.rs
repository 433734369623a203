//! The start of a torus (p = 2) from a periodic cycle and one of its growing
//! Floquet perturbations: a multiplier outside the unit circle at a frequency
//! incommensurate with ω₁ means a torus, so p + 1 is tried, starting from
//! that Floquet mode.
//!
//! Near the cycle u*(t), a small torus is the cycle plus ε times the Floquet
//! perturbation q(t) = e^{st} Σ_k q_k e^{ikω₁t} at σ = Re s = 0:
//!
//!   u(t) ≈ u*(t) + 2ε Re Σ_k q_k e^{i(kω₁ + ω₂)t},   ω₂ = Im s + k*ω₁,
//!
//! with k* the perturbation's dominant harmonic (re-indexed to 0, so that the
//! new fundamental e₂ carries most of it). Harmonic m of the cycle goes to the
//! row (m, 0), q_k to (k, 1) and, for k < 0, conj q_k to its representative
//! (−k, −1). The amplitude-controlled Newton then finds the perturbation's
//! growth rate σ₂(A₂) at a fixed amplitude: at small A₂ it is the Floquet
//! exponent's real part, and the torus is where it reaches 0. (On the brake,
//! starting the second fundamental from a CEA mode instead continued the
//! 855 Hz Floquet perturbation, which decays about the squeal cycle, not the
//! 906 Hz one the time integration shows growing.)

use faer::c64;

use super::starts::start_from_coefficients;
use crate::floquet::FloquetMode;
use crate::gchbm::Start;
use crate::problem::HarmonicBalance;
use squeal_core::harmonics::Coefficients;
use squeal_stability::cea::normalizing_factor;

/// The torus start, and the second fundamental's shape for J₂.
#[derive(Clone, Debug)]
pub struct TorusStart {
    pub start: Start,
    /// ω₂ [rad/s].
    pub omega2: f64,
}

/// The perturbation re-indexed to its dominant harmonic and with a positive
/// frequency: (ω₂, Q(k) for k = −h … h, zero where outside the original).
fn centred(mode: &FloquetMode, omega1: f64) -> (f64, Vec<Vec<c64>>) {
    let nb = mode.harmonics.len();
    let h = (nb - 1) / 2;
    let kstar = mode.dominant_harmonic();
    let n = mode.harmonics[h].len();
    let get = |k: i64| -> Vec<c64> {
        let i = k + kstar + h as i64;
        if (0..nb as i64).contains(&i) {
            mode.harmonics[i as usize].clone()
        } else {
            vec![c64::new(0.0, 0.0); n]
        }
    };
    let mut omega2 = mode.frequency(omega1);
    let mut q: Vec<Vec<c64>> = (-(h as i64)..=h as i64).map(get).collect();
    if omega2 < 0.0 {
        // The conjugate perturbation: Q'(k) = conj Q(−k), frequency −ω₂.
        omega2 = -omega2;
        q = (0..nb)
            .map(|i| q[nb - 1 - i].iter().map(|x| x.conj()).collect())
            .collect();
    }
    (omega2, q)
}

/// The p = 2 start on `prob` from the cycle `cycle` (every dof, fundamental
/// `omega1`) and its Floquet perturbation `mode`, scaled so that the largest
/// first-harmonic amplitude of the new fundamental is `ratio` times the
/// cycle's. `shape1` is the cycle's J₂ reference shape; the new one's is the
/// perturbation's dominant harmonic.
pub fn from_floquet_mode(
    prob: &dyn HarmonicBalance,
    cycle: &Coefficients,
    omega1: f64,
    mode: &FloquetMode,
    ratio: f64,
    shape1: Vec<c64>,
) -> Option<TorusStart> {
    if prob.p() != 2 || cycle.k.first().map(Vec::len) != Some(1) {
        return None;
    }
    let nf = cycle.dofs();
    let (omega2, q) = centred(mode, omega1);
    let h = (q.len() - 1) / 2;
    if q[h].len() != nf || !(omega2.is_finite() && omega2 > 0.0) {
        return None;
    }
    let amp = |c: &[f64], s: &[f64]| c.iter().zip(s).map(|(a, b)| a.hypot(*b)).fold(0.0, f64::max);
    let r1 = cycle.k.iter().position(|k| k[0] == 1)?;
    let a1 = amp(&cycle.cos[r1], &cycle.sin[r1]);
    let a2 = 2.0 * q[h].iter().map(|x| x.norm()).fold(0.0, f64::max);
    if !(a1 > 0.0 && a2 > 0.0) {
        return None;
    }
    let eps = ratio * a1 / a2;
    let mut c = Coefficients {
        k: Vec::new(),
        cos: Vec::new(),
        sin: Vec::new(),
    };
    for k in prob.harmonics() {
        let (k1, k2) = (k[0], k[1]);
        let (cs, sn): (Vec<f64>, Vec<f64>) = match k2 {
            0 => match cycle.k.iter().position(|m| m[0] == k1) {
                Some(r) => (cycle.cos[r].clone(), cycle.sin[r].clone()),
                None => (vec![0.0; nf], vec![0.0; nf]),
            },
            1 | -1 => {
                // (k₁, 1) carries Q(k₁); (k₁, −1), k₁ > 0, carries conj Q(−k₁).
                let kk = if k2 == 1 { k1 } else { -k1 };
                if kk.unsigned_abs() as usize > h {
                    (vec![0.0; nf], vec![0.0; nf])
                } else {
                    let v = &q[(kk + h as i32) as usize];
                    // c = a − ib with c = 2εQ, or its conjugate for k₂ = −1.
                    let sign = if k2 == 1 { -1.0 } else { 1.0 };
                    (
                        v.iter().map(|x| 2.0 * eps * x.re).collect(),
                        v.iter().map(|x| sign * 2.0 * eps * x.im).collect(),
                    )
                }
            }
            _ => (vec![0.0; nf], vec![0.0; nf]),
        };
        c.k.push(k.clone());
        c.cos.push(cs);
        c.sin.push(sn);
    }
    let rot = normalizing_factor(&q[h]);
    let shapes = vec![shape1, q[h].iter().map(|x| x * rot).collect()];
    let start = start_from_coefficients(prob, &c, &[omega1, omega2], shapes);
    Some(TorusStart { start, omega2 })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mode(re: f64, im: f64) -> FloquetMode {
        // h = 1, 2 dofs; the energy at k = +1.
        FloquetMode {
            exponent: c64::new(re, im),
            harmonics: vec![
                vec![c64::new(0.01, 0.0), c64::new(0.0, 0.0)],
                vec![c64::new(0.1, 0.1), c64::new(0.0, 0.05)],
                vec![c64::new(1.0, 0.5), c64::new(0.2, -0.3)],
            ],
        }
    }

    #[test]
    fn centring_moves_the_dominant_harmonic_to_the_fundamental() {
        let w1 = 100.0;
        let (w2, q) = centred(&mode(0.1, -30.0), w1);
        assert!((w2 - 70.0).abs() < 1e-12, "ω₂ = Im s + ω₁ = 70, got {w2}");
        assert_eq!(q[1][0], c64::new(1.0, 0.5));
        assert_eq!(q[0][1], c64::new(0.0, 0.05));
        assert!(q[2].iter().all(|x| x.norm() == 0.0));
    }

    #[test]
    fn a_negative_frequency_is_turned_into_the_conjugate_perturbation() {
        // Im s = −130: ω₂ = −30 → the conjugate at +30 with Q'(k) = conj Q(−k).
        let (w2, q) = centred(&mode(0.1, -130.0), 100.0);
        assert!((w2 - 30.0).abs() < 1e-12);
        assert_eq!(q[1][0], c64::new(1.0, -0.5));
        assert_eq!(q[2][1], c64::new(0.0, -0.05));
        // The same real signal: Q(0) e^{iω₂t} + c.c. is unchanged up to conjugation.
        let t = 0.0123;
        let before = (c64::new(1.0, 0.5) * c64::from_polar(1.0, -30.0 * t)).re;
        let after = (q[1][0] * c64::from_polar(1.0, 30.0 * t)).re;
        assert!((before - after).abs() < 1e-12);
    }
}
