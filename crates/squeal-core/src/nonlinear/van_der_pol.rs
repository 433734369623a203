//! The nonlinear damping of the van der Pol test oscillators:
//! ẍ − ε(1 − x²)ẋ + ω²x = 0 has F_nl = −ε(1 − x²)ẋ on its dof. A velocity
//! dependent law, to show and test that such laws plug into [`ForceElement`].

use super::ForceElement;

/// F_nl = −ε(1 − x²)ẋ on one dof.
#[derive(Clone, Debug, PartialEq)]
pub struct VanDerPolDamping {
    dof: [usize; 1],
    pub epsilon: f64,
}

impl VanDerPolDamping {
    pub fn new(dof: usize, epsilon: f64) -> Self {
        VanDerPolDamping { dof: [dof], epsilon }
    }
}

impl ForceElement for VanDerPolDamping {
    fn dofs(&self) -> &[usize] {
        &self.dof
    }

    fn uses_velocity(&self) -> bool {
        true
    }

    fn force(&self, u: &[f64], v: &[f64], f: &mut [f64]) {
        f[0] = -self.epsilon * (1.0 - u[0] * u[0]) * v[0];
    }

    fn tangent(&self, u: &[f64], v: &[f64], f: &mut [f64], dfdu: &mut [f64], dfdv: &mut [f64]) {
        self.force(u, v, f);
        dfdu[0] = 2.0 * self.epsilon * u[0] * v[0];
        dfdv[0] = -self.epsilon * (1.0 - u[0] * u[0]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nonlinear::fd::tangent_error;

    #[test]
    fn tangent_matches_finite_differences() {
        let e = VanDerPolDamping::new(0, 0.7);
        for (x, v) in [(0.3, -1.2), (2.0, 0.5), (-1.5, 3.0)] {
            let err = tangent_error(&e, &[x], &[v], 1e-6);
            assert!(err < 1e-8, "x={x}, v={v}: {err}");
        }
    }
}
