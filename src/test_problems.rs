//! Test problems shared by the tests and the benchmarks: oscillators with known
//! answers (SPEC §6) as [`SecondOrderSystem`]s.

use faer::Mat;

use crate::nonlinear::van_der_pol::VanDerPolDamping;
use crate::nonlinear::NonlinearForces;
use crate::time_integration::SecondOrderSystem;

/// ẍ − ε(1 − x²)ẋ + ω²x = 0 on uncoupled dofs, one per entry of `omega`.
pub fn van_der_pol(epsilon: f64, omega: &[f64]) -> SecondOrderSystem {
    let n = omega.len();
    let mut fnl = NonlinearForces::new(n);
    for i in 0..n {
        fnl.push(Box::new(VanDerPolDamping::new(i, epsilon)));
    }
    SecondOrderSystem::new(
        Mat::identity(n, n),
        Mat::zeros(n, n),
        Mat::from_fn(n, n, |i, j| if i == j { omega[i] * omega[i] } else { 0.0 }),
        vec![0.0; n],
        fnl,
    )
    .expect("identity mass")
}

/// Reference values of van der Pol at ε = 1 (SPEC §6): period and max x.
pub const VAN_DER_POL_EPS1_PERIOD: f64 = 6.663286859;
pub const VAN_DER_POL_EPS1_MAX_X: f64 = 2.008619861;

/// A linear damped oscillator m ẍ + c ẋ + k x = f (one dof) and its exact
/// solution from x(0) = x0, ẋ(0) = 0 (underdamped).
pub struct LinearOscillator {
    pub m: f64,
    pub c: f64,
    pub k: f64,
    pub f: f64,
    pub x0: f64,
}

impl LinearOscillator {
    pub fn system(&self) -> SecondOrderSystem {
        SecondOrderSystem::new(
            Mat::from_fn(1, 1, |_, _| self.m),
            Mat::from_fn(1, 1, |_, _| self.c),
            Mat::from_fn(1, 1, |_, _| self.k),
            vec![self.f],
            NonlinearForces::new(1),
        )
        .expect("positive mass")
    }

    /// (x(t), ẋ(t)).
    pub fn exact(&self, t: f64) -> (f64, f64) {
        let xs = self.f / self.k;
        let wn = (self.k / self.m).sqrt();
        let zeta = self.c / (2.0 * (self.k * self.m).sqrt());
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let a = self.x0 - xs;
        let b = zeta * wn * a / wd;
        let e = (-zeta * wn * t).exp();
        let x = xs + e * (a * (wd * t).cos() + b * (wd * t).sin());
        let v = e
            * ((-zeta * wn) * (a * (wd * t).cos() + b * (wd * t).sin())
                + (-a * wd * (wd * t).sin() + b * wd * (wd * t).cos()));
        (x, v)
    }
}
