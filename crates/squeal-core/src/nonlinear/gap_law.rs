//! The scalar law f(δ) of a scalar-gap element, evaluated through the
//! element's own interface: the condensed solvers (the harmonic balance on the
//! gaps, the implicit time step on the gaps) work with δ and f(δ) alone.

use super::{ForceElement, ScalarGap};

/// A scalar-gap element as the gap solvers see it: F_local = b · f(δ) with
/// δ = a · u_local − gap on its global `dofs`.
#[derive(Clone, Debug, PartialEq)]
pub struct GapLaw {
    /// Global dofs, in the element's local order.
    pub dofs: Vec<usize>,
    pub a: Vec<f64>,
    pub b: Vec<f64>,
    pub gap: f64,
    /// u_local = (δ + gap)·dir gives the gap δ: dir = a/|a|².
    dir: Vec<f64>,
    /// Local index with b ≠ 0 (f = F_local[lstar]/b[lstar]) and with a ≠ 0.
    lstar: usize,
    lin: usize,
}

/// Elements with at most this many dofs evaluate their law on the stack (it
/// runs in the inner loops of the AFT and of the time step).
const STACK_DOFS: usize = 6;

impl GapLaw {
    /// The law of `e`, when it is a scalar-gap element.
    pub fn of(e: &dyn ForceElement) -> Option<Self> {
        let g: ScalarGap = e.scalar_gap()?;
        let a2: f64 = g.a.iter().map(|x| x * x).sum();
        let lstar = (0..g.b.len()).find(|&l| g.b[l] != 0.0).unwrap_or(0);
        let lin = (0..g.a.len()).find(|&l| g.a[l] != 0.0).unwrap_or(0);
        Some(GapLaw {
            dofs: e.dofs().to_vec(),
            dir: g.a.iter().map(|x| x / a2).collect(),
            a: g.a,
            b: g.b,
            gap: g.gap,
            lstar,
            lin,
        })
    }

    /// δ from the global displacements `u`.
    #[inline]
    pub fn delta(&self, u: &[f64]) -> f64 {
        self.dofs.iter().zip(&self.a).map(|(&d, a)| a * u[d]).sum::<f64>() - self.gap
    }

    /// f(δ) and df/dδ of `e` (the element this law was made of).
    pub fn eval(&self, e: &dyn ForceElement, delta: f64) -> (f64, f64) {
        if let Some(law) = e.gap_law(delta) {
            return law;
        }
        let m = self.dofs.len();
        let eval = |u: &mut [f64], v: &[f64], f: &mut [f64], dfdu: &mut [f64], dfdv: &mut [f64]| {
            for (ui, d) in u.iter_mut().zip(&self.dir) {
                *ui = (delta + self.gap) * d;
            }
            e.tangent(u, v, f, dfdu, dfdv);
            (
                f[self.lstar] / self.b[self.lstar],
                dfdu[self.lstar * m + self.lin] / (self.b[self.lstar] * self.a[self.lin]),
            )
        };
        if m <= STACK_DOFS {
            let (mut u, v, mut f) = ([0.0; STACK_DOFS], [0.0; STACK_DOFS], [0.0; STACK_DOFS]);
            let (mut du, mut dv) = ([0.0; STACK_DOFS * STACK_DOFS], [0.0; STACK_DOFS * STACK_DOFS]);
            eval(
                &mut u[..m],
                &v[..m],
                &mut f[..m],
                &mut du[..m * m],
                &mut dv[..m * m],
            )
        } else {
            let (mut u, v, mut f) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
            let (mut du, mut dv) = (vec![0.0; m * m], vec![0.0; m * m]);
            eval(&mut u, &v, &mut f, &mut du, &mut dv)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nonlinear::contact::{Contact, ContactElement};

    /// A contact seen only through its local forces and tangents: the
    /// generic path of [`GapLaw::eval`].
    #[derive(Debug)]
    struct Generic<'a>(&'a ContactElement);

    impl ForceElement for Generic<'_> {
        fn dofs(&self) -> &[usize] {
            self.0.dofs()
        }
        fn force(&self, u: &[f64], v: &[f64], f: &mut [f64]) {
            self.0.force(u, v, f)
        }
        fn tangent(&self, u: &[f64], v: &[f64], f: &mut [f64], dfdu: &mut [f64], dfdv: &mut [f64]) {
            self.0.tangent(u, v, f, dfdu, dfdv)
        }
    }

    /// f(δ) of the contact's own law (eq. (2)) equals the law recovered
    /// from its local forces and tangents, and δ is the element's
    /// penetration.
    #[test]
    fn the_law_is_the_contact_law() {
        let c = Contact {
            pad_normal: 3,
            disc_normal: Some(0),
            pad_tangent: 2,
            disc_tangent: Some(1),
            kl: 1.8e5,
            knl: 5.0e9,
            sliding: 1.0,
            gap: 1e-5,
        };
        let e = ContactElement::new(&c, 0.4);
        let law = GapLaw::of(&e).expect("a contact is a scalar-gap element");
        let u = [-2e-5, 3e-6, 1e-6, 4e-5];
        let delta = law.delta(&u);
        assert!((delta - (4e-5 + 2e-5 - 1e-5)).abs() < 1e-18);
        for d in [-1e-5, 0.0, 2e-6, 5e-5] {
            let (f, k) = law.eval(&e, d);
            let (fe, ke) = law.eval(&Generic(&e), d);
            assert!(
                (f - fe).abs() <= 1e-12 * fe.abs() && (k - ke).abs() <= 1e-12 * ke.abs(),
                "δ = {d}"
            );
        }
    }
}
