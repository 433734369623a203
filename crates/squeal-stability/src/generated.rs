//! Generated contact models for the benchmarks and tests: chains of Hoffmann
//! pads with a chosen number of unstable modes, and the unstable-mode count
//! and onset μ of a model by its complex eigenvalue analysis.

use faer::Mat;
use squeal_core::model::examples::HoffmannParams;
use squeal_core::model::{Contact, Damping, Matrix, Model};
use squeal_core::test_problems::{random_hoffmann, SplitMix};
use squeal_core::SecondOrderSystem;

use crate::cea::unstable_modes;
use crate::statics::{solve_static, StaticOptions};

/// Number of unstable modes of `model` linearized about its static state at
/// `mu` (0 if the statics fail).
pub fn unstable_count(model: &Model, mu: f64) -> usize {
    let Ok(st) = solve_static(model, mu, &StaticOptions::default()) else {
        return 0;
    };
    let Some(sys) = SecondOrderSystem::from_model(model, mu) else {
        return 0;
    };
    unstable_modes(&sys, &st.u).map_or(0, |m| m.len())
}

/// The smallest μ in [lo, hi] (to 1e-6) from which `count` modes are
/// unstable, by bisection (assumes the count grows with μ, as on the
/// generated models); `None` if fewer are unstable at `hi`.
pub fn onset(model: &Model, count: usize, lo: f64, hi: f64) -> Option<f64> {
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
/// scaling benchmark. μ is 1.2 times pad 0's onset (its own
/// CEA, by bisection); pads 1…unstable−1 are redrawn until their onset is
/// below μ/1.1, the others until it is above 1.3·μ. `None` if the coupled model does not have exactly
/// `unstable` unstable modes.
pub fn pad_chain(count: usize, unstable: usize, seed: u64) -> Option<Model> {
    if count == 0 || unstable == 0 || unstable > count {
        return None;
    }
    let mut rng = SplitMix(seed);
    // Each pad's own onset, by bisection on its CEA.
    let own_onset = |p: &HoffmannParams| onset(&p.model(), 1, 0.0, 5.0);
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
        mass: Matrix::from_dense(&m),
        stiffness: Matrix::from_dense(&k),
        damping: Damping::Matrix(Matrix::from_dense(&d)),
        load,
        mu,
        contacts,
        nonlinear_dofs: None,
        labels: None,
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
