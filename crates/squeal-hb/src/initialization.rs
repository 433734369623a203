//! The start of a GCHBM solve (eq. 38): the static part from the equilibrium,
//! the first harmonic of each fundamental from its unstable complex mode,
//! a = 2η·Re Ψⱼ and b = −2η·Im Ψⱼ, and the frequencies from the CEA.
//!
//! Normalization of Ψⱼ: unit 2-norm with its largest component real and
//! positive (as `stability::cea` returns it), so the first-harmonic amplitude of
//! dof d is 2η|Ψⱼ,d| and the sine coefficient of the largest component is 0,
//! which is also the phase condition. η is chosen per mode as the amplitude at
//! which the describing-function equivalent system of that mode alone has
//! Re φⱼ = 0 (a one-harmonic describing-function estimate of the limit cycle).

use faer::c64;
use squeal_core::SecondOrderSystem;
use squeal_stability::cea::{unstable_modes, CeaError};
use squeal_stability::ComplexMode;

use super::constraint::describing_constraint;
use super::gchbm::Start;
use super::problem::HarmonicBalance;

/// An unstable mode to start from.
#[derive(Clone, Debug)]
pub struct StartMode {
    /// CEA eigenvalue (Im = ω).
    pub s: c64,
    /// Unit-norm shape, largest component real positive.
    pub shape: Vec<c64>,
}

impl From<ComplexMode> for StartMode {
    fn from(m: ComplexMode) -> Self {
        StartMode {
            s: m.s,
            shape: m.shape,
        }
    }
}

/// The unstable modes of the linearization of `sys` about (u_static, 0) as
/// starts, most unstable first ([`squeal_stability::unstable_modes`]).
pub fn unstable_start_modes(sys: &SecondOrderSystem, u_static: &[f64]) -> Result<Vec<StartMode>, CeaError> {
    Ok(unstable_modes(sys, u_static)?
        .into_iter()
        .map(StartMode::from)
        .collect())
}

/// z and ω of eq. (38) for amplitudes `etas`: the coefficients of every dof are
/// built first (static part and c = 2η·Ψⱼ on eⱼ), then restricted to the
/// problem's unknowns, and each eⱼ row is rotated so that its largest unknown is
/// real: that unknown's sine coefficient is the phase condition, held at 0.
pub fn initial_guess(
    prob: &dyn HarmonicBalance,
    u_static: &[f64],
    modes: &[StartMode],
    etas: &[f64],
) -> Start {
    let nf = prob.system().dofs();
    let mut full = vec![0.0; prob.n_coef() * nf];
    full[..nf].copy_from_slice(&u_static[..nf]);
    for (j, (m, &eta)) in modes.iter().zip(etas).enumerate() {
        let r = prob.fundamental_row(j);
        for d in 0..nf {
            full[(2 * r - 1) * nf + d] = 2.0 * eta * m.shape[d].re;
            full[(2 * r) * nf + d] = -2.0 * eta * m.shape[d].im;
        }
    }
    let mut z = prob.restrict(&full);
    let n = prob.block();
    let mut phase_dofs = Vec::new();
    for j in 0..modes.len() {
        let r = prob.fundamental_row(j);
        let (ca, cb) = ((2 * r - 1) * n, (2 * r) * n);
        let c = |z: &[f64], i: usize| c64::new(z[ca + i], -z[cb + i]);
        let imax = (0..n)
            .max_by(|&a, &b| c(&z, a).norm().total_cmp(&c(&z, b).norm()))
            .unwrap_or(0);
        let cm = c(&z, imax);
        let rot = if cm.norm() > 0.0 {
            cm.conj() / cm.norm()
        } else {
            c64::new(1.0, 0.0)
        };
        for i in 0..n {
            let v = c(&z, i) * rot;
            z[ca + i] = v.re;
            z[cb + i] = -v.im;
        }
        z[cb + imax] = 0.0;
        phase_dofs.push(imax);
    }
    Start {
        z,
        omega: modes.iter().map(|m| m.s.im).collect(),
        shapes: modes.iter().map(|m| m.shape.clone()).collect(),
        phase_dofs,
    }
}

/// Re φⱼ of mode j alone at amplitude η, and the equivalent system's shape,
/// for the mode that continues `reference`.
fn real_part_at(
    prob: &mut dyn HarmonicBalance,
    u_static: &[f64],
    modes: &[StartMode],
    j: usize,
    eta: f64,
    reference: &[c64],
) -> Option<(f64, Vec<c64>)> {
    let mut etas = vec![0.0; modes.len()];
    etas[j] = eta;
    let st = initial_guess(&*prob, u_static, modes, &etas);
    let ev = prob.evaluate(&st.z, &st.omega, false);
    describing_constraint(&*prob, &ev, &st.z, &st.omega, j, reference)
        .ok()
        .map(|c| (c.phi.re, c.shape))
}

/// The describing-function amplitude estimate η for mode j: scanned on a
/// logarithmic grid over [1e-4, 10]·`length`, refined by bisection; `None` if
/// Re φⱼ does not change sign from + to − on the grid.
pub fn estimate_eta(
    prob: &mut dyn HarmonicBalance,
    u_static: &[f64],
    modes: &[StartMode],
    j: usize,
    length: f64,
) -> Option<f64> {
    let grid: Vec<f64> = (0..=40)
        .map(|i| length * 10f64.powf(-4.0 + 5.0 * i as f64 / 40.0))
        .collect();
    // The mode is followed along η: each point's reference is the shape at
    // the point before (the CEA shape at the first), so the tracked mode is
    // the one continuing the CEA mode even where the equivalent system's
    // shape has moved far from it.
    let mut prev: Option<(f64, f64, Vec<c64>)> = None;
    for &eta in &grid {
        let reference = prev.as_ref().map_or(&modes[j].shape, |p| &p.2);
        let (re, shape) = real_part_at(prob, u_static, modes, j, eta, reference)?;
        if let Some((e0, r0, lo_shape)) = prev {
            if r0 > 0.0 && re <= 0.0 {
                let (mut lo, mut hi) = (e0, eta);
                let mut reference = lo_shape;
                for _ in 0..40 {
                    let mid = (lo * hi).sqrt();
                    match real_part_at(prob, u_static, modes, j, mid, &reference) {
                        Some((r, sh)) if r > 0.0 => {
                            lo = mid;
                            reference = sh;
                        }
                        Some(_) => hi = mid,
                        None => break,
                    }
                }
                return Some((lo * hi).sqrt());
            }
        }
        prev = Some((eta, re, shape));
    }
    None
}
