//! The nonlinear steady sliding equilibrium of eq. (4): K U0 + F_nl(U0) = F_out.
//!
//! [`newton`] solves it by a damped Newton method with backtracking line search
//! and load stepping; [`contact_states`] reports each contact element's status,
//! penetration, normal and friction force at a solution.

pub mod newton;

pub use newton::{solve_static, solve_static_from, StaticError, StaticOptions, StaticSolution};

use serde::Serialize;

use squeal_core::model::Model;
use squeal_core::nonlinear::contact::ContactElement;

/// The state of one contact element at a static solution.
#[derive(Clone, Debug, Serialize, serde::Deserialize, PartialEq)]
pub struct ContactState {
    pub index: usize,
    pub closed: bool,
    /// δ = u\[pad_normal\] − u\[disc_normal\] − gap \[m\] (negative: open).
    pub penetration: f64,
    /// F_c = kl·δ + knl·δ³ \[N\] (eq. 2).
    pub normal_force: f64,
    /// μ·F_c·sliding \[N\], acting on the pad tangent dof (eq. 3).
    pub friction_force: f64,
    /// dF_c/dδ [N/m] at the solution: the contact's tangent stiffness.
    pub tangent_stiffness: f64,
}

/// The state of every contact element of `model` at displacement `u`.
pub fn contact_states(model: &Model, mu: f64, u: &[f64]) -> Vec<ContactState> {
    model
        .contacts
        .iter()
        .enumerate()
        .map(|(index, c)| {
            let e = ContactElement::new(c, mu);
            let local: Vec<f64> = squeal_core::nonlinear::ForceElement::dofs(&e)
                .iter()
                .map(|&d| u[d])
                .collect();
            let delta = e.penetration(&local);
            let (fc, k) = e.law.force_and_stiffness(delta);
            ContactState {
                index,
                closed: delta > 0.0,
                penetration: delta,
                normal_force: fc,
                friction_force: mu * fc * c.sliding,
                tangent_stiffness: k,
            }
        })
        .collect()
}
