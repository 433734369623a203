//! Test problems shared by the tests and the benchmarks: oscillators with known
//! answers (van der Pol, a linear oscillator, a circle oscillator, two coupled
//! Hoffmann pads) as [`SecondOrderSystem`]s or [`Model`](crate::model::Model)s,
//! and a seeded generator of Hoffmann pads.

use faer::Mat;

use crate::nonlinear::van_der_pol::VanDerPolDamping;
use crate::nonlinear::NonlinearForces;
use crate::system::SecondOrderSystem;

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

/// Reference values of van der Pol at ε = 1 : period and max x.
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
/// , which every Nh must reproduce.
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
/// with Ω = (0.9993755534, 1.4137718163) .
pub const TWO_VDP_OMEGA: [f64; 2] = [0.9993755534, 1.4137718163];

/// Two Hoffmann-type pads, each pressed onto its own rigid sliding counterface,
/// with their tangential dofs coupled by a spring `kc` (4 dofs: pad A x = 0,
/// y = 1, pad B x = 2, y = 3). Each pad flutters from its own Hopf point at its
/// own frequency; with a weak `kc` the two limit cycles persist together as a
/// stable 2-torus, the quasi-periodic reference case of the GCHBM (p = 2). The
/// friction coefficient is `a.mu`.
pub fn coupled_pads(
    a: &crate::model::examples::HoffmannParams,
    b: &crate::model::examples::HoffmannParams,
    kc: f64,
) -> crate::model::Model {
    use crate::model::{Damping, Matrix, Model};
    let (ma, mb) = (a.model(), b.model());
    let n = 4;
    let block = |m: &Mat<f64>, o: &Mat<f64>| {
        Mat::from_fn(n, n, |i, j| match (i / 2, j / 2) {
            (0, 0) => m[(i, j)],
            (1, 1) => o[(i - 2, j - 2)],
            _ => 0.0,
        })
    };
    let mut k = block(&ma.stiffness.to_dense(), &mb.stiffness.to_dense());
    k[(0, 0)] += kc;
    k[(2, 2)] += kc;
    k[(0, 2)] -= kc;
    k[(2, 0)] -= kc;
    let mut contacts = ma.contacts.clone();
    contacts.extend(mb.contacts.iter().map(|c| crate::model::Contact {
        pad_normal: c.pad_normal + 2,
        pad_tangent: c.pad_tangent + 2,
        ..c.clone()
    }));
    Model {
        name: "coupled-pads".into(),
        mass: Matrix::from_dense(&block(&ma.mass.to_dense(), &mb.mass.to_dense())),
        stiffness: Matrix::from_dense(&k),
        damping: Damping::Matrix(Matrix::from_dense(&block(
            &ma.damping_matrix(),
            &mb.damping_matrix(),
        ))),
        load: vec![(1, a.load), (3, b.load)],
        mu: a.mu,
        contacts,
        nonlinear_dofs: None,
        labels: None,
    }
}

/// A deterministic generator of uniform numbers (SplitMix64), for test models
/// generated from a seed.
pub struct SplitMix(pub u64);

impl SplitMix {
    /// The next number in [0, 1).
    pub fn next_unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A number uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_unit()
    }
}

/// A Hoffmann pad with parameters drawn around the default (contact with cubic
/// hardening that opens over part of a cycle), at `mu_factor` times its damped
/// flutter onset. Used to generate contact models that are not in the repo.
pub fn random_hoffmann(rng: &mut SplitMix, mu_factor: f64) -> crate::model::examples::HoffmannParams {
    let mut p = crate::model::examples::HoffmannParams {
        m: rng.range(0.6, 1.6),
        k1: rng.range(0.8e5, 1.2e5),
        k2: rng.range(4.0e4, 6.0e4),
        k3: rng.range(0.8e5, 1.2e5),
        alpha1: rng.range(15.0, 25.0).to_radians(),
        alpha2: rng.range(155.0, 165.0).to_radians(),
        c: rng.range(1.0, 3.0),
        knl: rng.range(2e9, 8e9),
        load: rng.range(60.0, 140.0),
        mu: 0.0,
    };
    p.mu = mu_factor * p.critical_mu_damped();
    p
}
