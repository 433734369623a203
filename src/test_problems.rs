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

/// The law F_nl = −ε(1 − x² − ẋ²/ω²)ẋ on one dof: with K = ω², the oscillator
/// ẍ + ω²x − ε(1 − x² − ẋ²/ω²)ẋ = 0 has the exact limit cycle x = cos ωt
/// (SPEC §6), which every Nh must reproduce.
#[derive(Clone, Debug)]
pub struct CircleDamping {
    dof: [usize; 1],
    pub epsilon: f64,
    pub omega: f64,
}

impl crate::nonlinear::ForceElement for CircleDamping {
    fn dofs(&self) -> &[usize] {
        &self.dof
    }
    fn uses_velocity(&self) -> bool {
        true
    }
    fn force(&self, u: &[f64], v: &[f64], f: &mut [f64]) {
        let w2 = self.omega * self.omega;
        f[0] = -self.epsilon * (1.0 - u[0] * u[0] - v[0] * v[0] / w2) * v[0];
    }
    fn tangent(&self, u: &[f64], v: &[f64], f: &mut [f64], dfdu: &mut [f64], dfdv: &mut [f64]) {
        let w2 = self.omega * self.omega;
        self.force(u, v, f);
        dfdu[0] = 2.0 * self.epsilon * u[0] * v[0];
        dfdv[0] = -self.epsilon * (1.0 - u[0] * u[0] - 3.0 * v[0] * v[0] / w2);
    }
}

/// The oscillator of [`CircleDamping`].
pub fn circle_oscillator(epsilon: f64, omega: f64) -> SecondOrderSystem {
    let mut fnl = NonlinearForces::new(1);
    fnl.push(Box::new(CircleDamping {
        dof: [0],
        epsilon,
        omega,
    }));
    SecondOrderSystem::new(
        Mat::identity(1, 1),
        Mat::zeros(1, 1),
        Mat::from_fn(1, 1, |_, _| omega * omega),
        vec![0.0],
        fnl,
    )
    .expect("identity mass")
}

/// Two uncoupled van der Pol oscillators ω = (1, √2), ε = 0.1: a p = 2 torus
/// with Ω = (0.9993755534, 1.4137718163) (SPEC §6).
pub const TWO_VDP_OMEGA: [f64; 2] = [0.9993755534, 1.4137718163];
