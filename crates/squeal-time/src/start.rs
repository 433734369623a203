//! The start of a time integration: the static equilibrium at μ plus a
//! small perturbation along the unstable CEA modes; or a steady state's own
//! state, to test by integration whether the brake stays on it.

use squeal_core::harmonics::Coefficients;
use squeal_core::model::Model;
use squeal_stability::cea::CeaError;
use squeal_stability::statics::{solve_static, StaticError, StaticOptions};
use squeal_stability::FirstOrder;

/// Why the start of an integration could not be computed.
#[derive(Debug, thiserror::Error)]
pub enum StartError {
    #[error("at μ = {mu}: {source}")]
    Statics { mu: f64, source: StaticError },
    #[error("CEA at μ = {mu}: {source}")]
    Cea { mu: f64, source: CeaError },
}

/// A perturbed static state.
#[derive(Clone, Debug)]
pub struct Start {
    /// Frequencies \[Hz\] of the modes perturbed (the unstable ones; the lowest
    /// mode when none is unstable).
    pub frequencies_hz: Vec<f64>,
    /// Whether those modes are unstable.
    pub unstable: bool,
    /// The static equilibrium U0.
    pub u_static: Vec<f64>,
    pub u0: Vec<f64>,
    pub v0: Vec<f64>,
    /// Perturbation amplitude \[m\].
    pub amplitude: f64,
}

/// U0 + A·Σ Re ψⱼ and A·Σ Re(sⱼψⱼ) over the unstable modes (unit-norm shapes);
/// A defaults to 1e-3 of the largest static penetration (1e-6 m without
/// contact).
pub fn perturbed_start(model: &Model, mu: f64, amplitude: Option<f64>) -> Result<Start, StartError> {
    let st = solve_static(model, mu, &StaticOptions::default())
        .map_err(|source| StartError::Statics { mu, source })?;
    let fo = FirstOrder::new(
        &model.mass.to_dense(),
        &model.damping_matrix(),
        &model.stiffness.to_dense(),
    )
    .map_err(|source| StartError::Cea { mu, source })?;
    let sp = fo
        .spectrum(&st.tangent, false)
        .map_err(|source| StartError::Cea { mu, source })?;
    let unstable: Vec<_> = sp.modes.iter().filter(|m| m.s.re > 0.0).collect();
    let pen = st
        .contacts
        .iter()
        .map(|c| c.penetration.abs())
        .fold(0.0, f64::max);
    let amp = amplitude.unwrap_or(if pen > 0.0 { 1e-3 * pen } else { 1e-6 });
    let n = model.dofs();
    let is_unstable = !unstable.is_empty();
    let along: Vec<_> = if is_unstable {
        unstable
    } else {
        sp.modes.iter().take(1).collect()
    };
    let (mut u0, mut v0) = (st.u.clone(), vec![0.0; n]);
    for m in &along {
        for i in 0..n {
            u0[i] += amp * m.shape[i].re;
            v0[i] += amp * (m.s * m.shape[i]).re;
        }
    }
    Ok(Start {
        frequencies_hz: along.iter().map(|m| m.frequency_hz()).collect(),
        unstable: is_unstable,
        u_static: st.u,
        u0,
        v0,
        amplitude: amp,
    })
}

/// `start` moved onto a steady state: the state at t = 0 of the coefficients
/// `c` (every dof, absolute displacements) with fundamentals `omega`
/// [rad/s], u(0) = Σ_k a_k and u̇(0) = Σ_k (k·Ω) b_k. Integrating from there
/// asks whether the brake stays on that cycle or torus: a torus has no
/// monodromy matrix, so this is its stability check by time integration.
/// The static state and the perturbed modes' frequencies are kept (they set
/// the integrator's reference scales). `None` when `c` is not of this
/// model's dofs or not of p = `omega.len()` fundamentals.
pub fn on_steady_state(mut start: Start, c: &Coefficients, omega: &[f64]) -> Option<Start> {
    if c.dofs() != start.u0.len() || c.validate(omega.len()).is_err() {
        return None;
    }
    let (u, v) = c.state_at(&vec![0.0; omega.len()], omega);
    start.u0 = u;
    start.v0 = v;
    Some(start)
}
