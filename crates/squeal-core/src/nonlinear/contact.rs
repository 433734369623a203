//! The contact and friction law of the paper, eqs. (2)–(3), with the sign conventions of docs/model-format.md.
//!
//! Penetration δ = u\[pad_normal\] − u\[disc_normal\] − gap. The contact force is
//! F_c = kl·δ + knl·δ³ for δ > 0 and 0 otherwise (eq. 2); the friction force is
//! μ·F_c·sgn(v_r) with a constant sliding sense (eq. 3). The physical forces are
//! −F_c on the pad normal dof, +F_c on the disc normal dof, +μ·F_c·sliding on the
//! pad tangent dof and −μ·F_c·sliding on the disc tangent dof; the element returns
//! F_nl = −F_phys. So the local force is `b · F_c(a · u − gap)`: a scalar-gap
//! element with a rank-one tangent `b aᵀ · dF_c/dδ` (the pattern of eq. 7).

use super::{ForceElement, ScalarGap};

/// One contact element (eqs. 2–3): a penalty spring with cubic hardening between a
/// pad node and the facing disc node, and Coulomb friction with a constant sliding
/// direction. A missing disc dof means the counterface is rigid ground.
#[derive(Clone, Debug, PartialEq)]
pub struct Contact {
    /// Pad dof along the contact normal (pointing towards the disc).
    pub pad_normal: usize,
    /// Facing disc dof along the same normal; `None` = rigid ground.
    pub disc_normal: Option<usize>,
    /// Pad dof along the sliding direction (friction acts here).
    pub pad_tangent: usize,
    /// Disc dof along the sliding direction; `None` = rigid ground.
    pub disc_tangent: Option<usize>,
    /// Linear contact stiffness kl [N/m].
    pub kl: f64,
    /// Cubic contact stiffness knl [N/m³].
    pub knl: f64,
    /// sgn(v_r): +1 or −1, the sense of the disc's sliding on the pad tangent dof.
    pub sliding: f64,
    /// Initial gap \[m\].
    pub gap: f64,
}

impl Contact {
    /// Every dof this element touches, in the order pad normal, disc normal,
    /// pad tangent, disc tangent (absent ground dofs skipped).
    pub fn dofs(&self) -> Vec<usize> {
        let mut d = vec![self.pad_normal];
        d.extend(self.disc_normal);
        d.push(self.pad_tangent);
        d.extend(self.disc_tangent);
        d
    }
}

/// The normal law of eq. (2) on the scalar penetration δ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactLaw {
    pub kl: f64,
    pub knl: f64,
}

impl ContactLaw {
    /// F_c(δ) (eq. 2).
    #[inline]
    pub fn force(&self, delta: f64) -> f64 {
        if delta > 0.0 {
            delta * (self.kl + self.knl * delta * delta)
        } else {
            0.0
        }
    }

    /// F_c(δ) and dF_c/dδ. At δ ≤ 0 (open, including the kink at 0) both are 0.
    #[inline]
    pub fn force_and_stiffness(&self, delta: f64) -> (f64, f64) {
        if delta > 0.0 {
            let d2 = delta * delta;
            (delta * (self.kl + self.knl * d2), self.kl + 3.0 * self.knl * d2)
        } else {
            (0.0, 0.0)
        }
    }

    /// The penetration δ ≥ 0 at which the contact carries the force `f` ≥ 0: the
    /// real root of knl·δ³ + kl·δ − f = 0 (Cardano; monotone, so unique).
    pub fn penetration_for_force(&self, f: f64) -> f64 {
        if f <= 0.0 {
            return 0.0;
        }
        if self.knl == 0.0 {
            return f / self.kl;
        }
        // δ³ + pδ + q = 0 with p = kl/knl > 0, q = −f/knl: one real root.
        let p = self.kl / self.knl;
        let q = -f / self.knl;
        let s = ((q / 2.0).powi(2) + (p / 3.0).powi(3)).sqrt();
        let root = (-q / 2.0 + s).cbrt() + (-q / 2.0 - s).cbrt();
        // One Newton step removes the cancellation error of Cardano's formula.
        let (g, dg) = (self.force(root) - f, self.kl + 3.0 * self.knl * root * root);
        root - g / dg
    }
}

/// A contact element of eqs. (2)–(3) at a given friction coefficient μ.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactElement {
    dofs: Vec<usize>,
    /// δ = a · u_local − gap.
    a: Vec<f64>,
    /// F_nl,local = b · F_c(δ).
    b: Vec<f64>,
    gap: f64,
    pub law: ContactLaw,
}

impl ContactElement {
    /// The element of contact `c` with friction coefficient `mu`.
    pub fn new(c: &Contact, mu: f64) -> Self {
        let s = c.sliding;
        // Local order: pad normal, [disc normal], pad tangent, [disc tangent].
        let mut dofs = vec![c.pad_normal];
        let mut a = vec![1.0];
        let mut b = vec![1.0];
        if let Some(dn) = c.disc_normal {
            dofs.push(dn);
            a.push(-1.0);
            b.push(-1.0);
        }
        dofs.push(c.pad_tangent);
        a.push(0.0);
        b.push(-mu * s);
        if let Some(dt) = c.disc_tangent {
            dofs.push(dt);
            a.push(0.0);
            b.push(mu * s);
        }
        ContactElement {
            dofs,
            a,
            b,
            gap: c.gap,
            law: ContactLaw { kl: c.kl, knl: c.knl },
        }
    }

    /// Penetration δ from local displacements.
    #[inline]
    pub fn penetration(&self, u: &[f64]) -> f64 {
        self.a.iter().zip(u).map(|(a, x)| a * x).sum::<f64>() - self.gap
    }
}

impl ForceElement for ContactElement {
    fn dofs(&self) -> &[usize] {
        &self.dofs
    }

    fn force(&self, u: &[f64], _v: &[f64], f: &mut [f64]) {
        let fc = self.law.force(self.penetration(u));
        for (fi, bi) in f.iter_mut().zip(&self.b) {
            *fi = bi * fc;
        }
    }

    fn tangent(&self, u: &[f64], _v: &[f64], f: &mut [f64], dfdu: &mut [f64], dfdv: &mut [f64]) {
        let (fc, k) = self.law.force_and_stiffness(self.penetration(u));
        let m = self.dofs.len();
        for r in 0..m {
            f[r] = self.b[r] * fc;
            for c in 0..m {
                dfdu[r * m + c] = self.b[r] * self.a[c] * k;
            }
        }
        dfdv.fill(0.0);
    }

    fn scalar_gap(&self) -> Option<ScalarGap> {
        Some(ScalarGap {
            a: self.a.clone(),
            b: self.b.clone(),
            gap: self.gap,
        })
    }

    fn gap_law(&self, delta: f64) -> Option<(f64, f64)> {
        Some(self.law.force_and_stiffness(delta))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nonlinear::fd::tangent_error;

    fn contact(ground: bool) -> Contact {
        Contact {
            pad_normal: 0,
            disc_normal: if ground { None } else { Some(2) },
            pad_tangent: 1,
            disc_tangent: if ground { None } else { Some(3) },
            kl: 1.8e5,
            knl: 5.0e9,
            sliding: -1.0,
            gap: 1e-4,
        }
    }

    #[test]
    fn tangent_matches_finite_differences_on_both_sides_of_contact() {
        for ground in [false, true] {
            let e = ContactElement::new(&contact(ground), 0.4);
            let m = e.dofs().len();
            // δ = u0 − u_disc − gap: closed (δ = +2e-4 … 3e-3) and open (δ < 0).
            for delta in [3e-3, 2e-4, 1e-5, -1e-5, -2e-4, -3e-3] {
                let mut u = vec![0.0; m];
                u[0] = delta + 1e-4 + if ground { 0.0 } else { 0.7e-3 };
                if !ground {
                    u[1] = 0.7e-3;
                }
                u[m - 1] = 1e-3;
                assert!((e.penetration(&u) - delta).abs() < 1e-15);
                let h = 1e-9;
                let err = tangent_error(&e, &u, &vec![0.0; m], h);
                assert!(err < 1e-6, "δ = {delta}: relative FD error {err}");
            }
        }
    }

    #[test]
    fn forces_follow_spec_signs() {
        let e = ContactElement::new(&contact(false), 0.3);
        let mut f = [0.0; 4];
        // δ = 1e-3 − 0 − 1e-4 = 9e-4
        e.force(&[1e-3, 0.0, 0.0, 0.0], &[0.0; 4], &mut f);
        let fc = 1.8e5 * 9e-4 + 5e9 * 9e-4f64.powi(3);
        // F_nl = −F_phys: pad normal +Fc, disc normal −Fc, pad tangent −μ Fc s, disc +μ Fc s.
        let s = -1.0;
        let want = [fc, -fc, -0.3 * fc * s, 0.3 * fc * s];
        for (a, b) in f.iter().zip(want) {
            assert!((a - b).abs() < 1e-12 * fc, "{f:?} vs {want:?}");
        }
        e.force(&[0.0, 1e-3, 0.0, 0.0], &[0.0; 4], &mut f);
        assert_eq!(f, [0.0; 4]);
    }

    #[test]
    fn penetration_for_force_inverts_law() {
        let law = ContactLaw { kl: 1.8e5, knl: 5e9 };
        for f in [1e-3, 1.0, 777.0, 7000.0 / 9.0, 1e6] {
            let d = law.penetration_for_force(f);
            assert!((law.force(d) - f).abs() <= 1e-12 * f, "f={f}");
        }
        let lin = ContactLaw { kl: 2.0, knl: 0.0 };
        assert_eq!(lin.penetration_for_force(3.0), 1.5);
    }
}
