//! Test problems shared by the tests and the benchmarks: oscillators with known
//! answers (SPEC §6) as [`SecondOrderSystem`]s.

use faer::Mat;

use crate::harmonic_balance::initialization::unstable_modes;
use crate::harmonic_balance::{estimate_eta, initial_guess, solve, GchbmOptions, HbProblem, Solution};
use crate::nonlinear::van_der_pol::VanDerPolDamping;
use crate::nonlinear::NonlinearForces;
use crate::time_integration::SecondOrderSystem;

/// GCHBM on an oscillator about u = 0 (every dof kept): the p lowest
/// unstable modes, η from the one-harmonic estimate, default options.
pub fn solve_oscillator(sys: &SecondOrderSystem, p: usize, nh: usize, n_tau: usize) -> Solution {
    let u0 = vec![0.0; sys.dofs()];
    let modes = unstable_modes(sys, &u0).expect("the oscillator has unstable modes");
    let mut modes = modes[..p].to_vec();
    modes.sort_by(|a, b| a.s.im.total_cmp(&b.s.im));
    let mut prob = HbProblem::new(sys, p, nh, n_tau);
    let etas: Vec<f64> = (0..p)
        .map(|j| estimate_eta(&mut prob, &u0, &modes, j, 1.0).expect("eta"))
        .collect();
    let start = initial_guess(&prob, &u0, &modes, &etas);
    solve(&mut prob, &start, &GchbmOptions::default())
}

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
    use crate::model::{Damping, Model};
    let (ma, mb) = (a.model(), b.model());
    let n = 4;
    let block = |m: &Mat<f64>, o: &Mat<f64>| {
        Mat::from_fn(n, n, |i, j| match (i / 2, j / 2) {
            (0, 0) => m[(i, j)],
            (1, 1) => o[(i - 2, j - 2)],
            _ => 0.0,
        })
    };
    let mut k = block(&ma.stiffness, &mb.stiffness);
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
        mass: block(&ma.mass, &mb.mass),
        stiffness: k,
        damping: Damping::Matrix(block(&ma.damping_matrix(), &mb.damping_matrix())),
        load: vec![(1, a.load), (3, b.load)],
        mu: a.mu,
        contacts,
        nonlinear_dofs: None,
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

/// Number of unstable modes of `model` linearized about its static state at
/// `mu` (0 if the statics fail).
pub fn unstable_count(model: &crate::model::Model, mu: f64) -> usize {
    let Ok(st) = crate::statics::solve_static(model, mu, &crate::statics::StaticOptions::default()) else {
        return 0;
    };
    let Some(sys) = SecondOrderSystem::from_model(model, mu) else {
        return 0;
    };
    crate::harmonic_balance::initialization::unstable_modes(&sys, &st.u).map_or(0, |m| m.len())
}

/// The smallest μ in [lo, hi] (to 1e-6) from which `count` modes are
/// unstable, by bisection (assumes the count grows with μ, as on the
/// generated models); `None` if fewer are unstable at `hi`.
pub fn onset(model: &crate::model::Model, count: usize, lo: f64, hi: f64) -> Option<f64> {
    if unstable_count(model, hi) < count {
        return None;
    }
    let (mut a, mut b) = (lo, hi);
    while b - a > 1e-6 {
        let m = 0.5 * (a + b);
        if unstable_count(model, m) >= count {
            b = m;
        } else {
            a = m;
        }
    }
    Some(b)
}

/// A chain of `count` Hoffmann pads (2 dofs and one contact each, so
/// `count` contact elements), their tangential dofs coupled to the next
/// pad's by a spring of 1 % of k1, with exactly `unstable` of them past their
/// flutter onset at the model's μ: the generated contact models of the
/// scaling benchmark (issue #7's B5). μ is 1.2 times pad 0's onset (its own
/// CEA, by bisection); pads 1…unstable−1 are redrawn until their onset is
/// below μ/1.1, the others until it is above 1.3·μ. `None` if the coupled model does not have exactly
/// `unstable` unstable modes.
pub fn pad_chain(count: usize, unstable: usize, seed: u64) -> Option<crate::model::Model> {
    use crate::model::{Contact, Damping, Model};
    if count == 0 || unstable == 0 || unstable > count {
        return None;
    }
    let mut rng = SplitMix(seed);
    // Each pad's own onset, by bisection on its CEA.
    let own_onset = |p: &crate::model::examples::HoffmannParams| onset(&p.model(), 1, 0.0, 5.0);
    let first = loop {
        let p = random_hoffmann(&mut rng, 1.0);
        if let Some(o) = own_onset(&p) {
            break (p, o);
        }
    };
    let mu = 1.2 * first.1;
    let mut pads = vec![first.0];
    while pads.len() < count {
        let mut p = random_hoffmann(&mut rng, 1.0);
        let Some(o) = own_onset(&p) else { continue };
        let wanted = if pads.len() < unstable {
            o < mu / 1.1
        } else {
            o > 1.3 * mu
        };
        if wanted {
            p.mu = mu;
            pads.push(p);
        }
    }
    let n = 2 * count;
    let (mut m, mut k, mut d) = (
        Mat::<f64>::zeros(n, n),
        Mat::<f64>::zeros(n, n),
        Mat::<f64>::zeros(n, n),
    );
    let (mut load, mut contacts) = (Vec::new(), Vec::<Contact>::new());
    for (i, p) in pads.iter().enumerate() {
        let pm = p.model();
        let dm = pm.damping_matrix();
        let o = 2 * i;
        for r in 0..2 {
            for c in 0..2 {
                m[(o + r, o + c)] = pm.mass[(r, c)];
                k[(o + r, o + c)] = pm.stiffness[(r, c)];
                d[(o + r, o + c)] = dm[(r, c)];
            }
        }
        load.extend(pm.load.iter().map(|&(dof, f)| (dof + o, f)));
        contacts.extend(pm.contacts.iter().map(|c| Contact {
            pad_normal: c.pad_normal + o,
            pad_tangent: c.pad_tangent + o,
            ..c.clone()
        }));
        if i + 1 < count {
            let kc = 0.01 * p.k1;
            let (a, b) = (o, o + 2);
            k[(a, a)] += kc;
            k[(b, b)] += kc;
            k[(a, b)] -= kc;
            k[(b, a)] -= kc;
        }
    }
    let model = Model {
        name: format!("pad-chain-{count}"),
        mass: m,
        stiffness: k,
        damping: Damping::Matrix(d),
        load,
        mu,
        contacts,
        nonlinear_dofs: None,
    };
    (unstable_count(&model, mu) == unstable).then_some(model)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pad_chain_has_the_asked_contacts_and_unstable_modes() {
        for (count, unstable) in [(1, 1), (9, 1), (9, 2), (12, 3)] {
            let m = pad_chain(count, unstable, 42).expect("a model");
            assert_eq!(m.contacts.len(), count);
            assert_eq!(m.dofs(), 2 * count);
            assert_eq!(unstable_count(&m, m.mu), unstable);
        }
        assert!(pad_chain(3, 4, 1).is_none());
    }
}
