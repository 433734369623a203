//! Built-in lumped models, generated in the interchange format, for fast tests of
//! every stage: the Hoffmann-type 2-dof mode-coupling model and a
//! 6-dof model with two friction instabilities at incommensurate frequencies.

use faer::Mat;

use super::{Contact, Damping, Matrix, Model};

/// Names of the built-in examples.
pub const NAMES: [&str; 2] = ["hoffmann", "two-mode"];

/// A parameter the Hoffmann example does not have.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("unknown parameter `{key}` of the hoffmann example (m, k1, k2, k3, alpha1, alpha2 [deg], c, knl, load, mu)")]
pub struct UnknownParameter {
    pub key: String,
}

/// Parameters of the Hoffmann-type model: a pad of mass `m` held by two springs
/// k1, k2 at angles α1, α2 \[rad\] to the sliding (x) direction, pressed with force
/// `load` onto a rigid, sliding counterface through the contact spring k3
/// (a contact element with kl = k3 and cubic term `knl`), with viscous damping
/// `c` on both dofs. Dof 0 = x (tangent), dof 1 = y (normal).
#[derive(Clone, Debug, PartialEq)]
pub struct HoffmannParams {
    pub m: f64,
    pub k1: f64,
    pub k2: f64,
    pub k3: f64,
    pub alpha1: f64,
    pub alpha2: f64,
    pub c: f64,
    pub knl: f64,
    pub load: f64,
    pub mu: f64,
}

impl Default for HoffmannParams {
    fn default() -> Self {
        HoffmannParams {
            m: 1.0,
            k1: 1.0e5,
            k2: 5.0e4,
            k3: 1.0e5,
            alpha1: 20f64.to_radians(),
            alpha2: 160f64.to_radians(),
            c: 2.0,
            knl: 0.0,
            load: 100.0,
            mu: 0.3,
        }
    }
}

impl HoffmannParams {
    /// The stiffness entries k11, k12, k22 of the pad (k22 includes k3).
    pub fn k_entries(&self) -> (f64, f64, f64) {
        let (c1, s1) = (self.alpha1.cos(), self.alpha1.sin());
        let (c2, s2) = (self.alpha2.cos(), self.alpha2.sin());
        let k11 = self.k1 * c1 * c1 + self.k2 * c2 * c2;
        let k12 = self.k1 * s1 * c1 + self.k2 * s2 * c2;
        let k22 = self.k1 * s1 * s1 + self.k2 * s2 * s2 + self.k3;
        (k11, k12, k22)
    }

    /// Undamped flutter onset μ = [(k11 − k22)² + 4 k12²] / (4 k12 k3).
    pub fn critical_mu_undamped(&self) -> f64 {
        let (k11, k12, k22) = self.k_entries();
        ((k11 - k22).powi(2) + 4.0 * k12 * k12) / (4.0 * k12 * self.k3)
    }

    /// Flutter onset with equal damping c on both dofs (D = c·I, M = m·I): the
    /// eigenvalues κ = a ± ib of K give s = iω when b² = c²·a/m, so
    /// μ = [(k11 − k22)²/4 + k12² + c²(k11 + k22)/(2m)] / (k12 k3).
    pub fn critical_mu_damped(&self) -> f64 {
        let (k11, k12, k22) = self.k_entries();
        ((k11 - k22).powi(2) / 4.0 + k12 * k12 + self.c * self.c * (k11 + k22) / (2.0 * self.m))
            / (k12 * self.k3)
    }

    /// Sets one parameter by name (angles in degrees). Errors name the key.
    pub fn set(&mut self, key: &str, value: f64) -> Result<(), UnknownParameter> {
        match key {
            "m" => self.m = value,
            "k1" => self.k1 = value,
            "k2" => self.k2 = value,
            "k3" => self.k3 = value,
            "alpha1" => self.alpha1 = value.to_radians(),
            "alpha2" => self.alpha2 = value.to_radians(),
            "c" => self.c = value,
            "knl" => self.knl = value,
            "load" => self.load = value,
            "mu" => self.mu = value,
            _ => return Err(UnknownParameter { key: key.to_string() }),
        }
        Ok(())
    }

    /// The model.
    pub fn model(&self) -> Model {
        let (k11, k12, k22) = self.k_entries();
        let stiffness = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 0) => k11,
            (1, 1) => k22 - self.k3,
            _ => k12,
        });
        Model {
            name: "hoffmann".into(),
            mass: Matrix::from_dense(&Mat::from_fn(2, 2, |i, j| if i == j { self.m } else { 0.0 })),
            stiffness: Matrix::from_dense(&stiffness),
            damping: Damping::Matrix(Matrix::from_dense(&Mat::from_fn(2, 2, |i, j| {
                if i == j {
                    self.c
                } else {
                    0.0
                }
            }))),
            load: vec![(1, self.load)],
            mu: self.mu,
            contacts: vec![Contact {
                pad_normal: 1,
                disc_normal: None,
                pad_tangent: 0,
                disc_tangent: None,
                kl: self.k3,
                knl: self.knl,
                sliding: 1.0,
                gap: 0.0,
            }],
            nonlinear_dofs: None,
            labels: None,
        }
    }
}

/// Two Hoffmann-type pads of different size on one flexible disc (7 dofs):
/// pad A (dofs 0 = x, 1 = y), pad B (dofs 2 = x, 3 = y), disc (dof 4 = normal,
/// dof 5 = tangential) and a hub (dof 6, linear: no contact touches it) that
/// carries the disc, each pad pressed onto the disc by one contact element
/// with cubic hardening. The two pads flutter at incommensurate frequencies
/// (ratio ≈ 1.6), each from its own Hopf point, both unstable up to μ = 1.
pub fn two_mode() -> Model {
    let n = 7;
    let mut k = Mat::<f64>::zeros(n, n);
    let mut m = Mat::<f64>::zeros(n, n);
    let add_pad = |k: &mut Mat<f64>, x: usize, y: usize, k1: f64, k2: f64, a1: f64, a2: f64| {
        for (kk, a) in [(k1, a1), (k2, a2)] {
            let (c, s) = (f64::cos(a), f64::sin(a));
            k[(x, x)] += kk * c * c;
            k[(x, y)] += kk * s * c;
            k[(y, x)] += kk * s * c;
            k[(y, y)] += kk * s * s;
        }
    };
    add_pad(
        &mut k,
        0,
        1,
        1.0e5,
        5.0e4,
        20f64.to_radians(),
        160f64.to_radians(),
    );
    add_pad(
        &mut k,
        2,
        3,
        1.0e5,
        6.0e4,
        25f64.to_radians(),
        155f64.to_radians(),
    );
    // Disc: stiff normal and tangential suspension (its modes near 230 Hz).
    k[(4, 4)] += 2.0e7;
    k[(5, 5)] += 2.0e7;
    // Hub: on a spring to ground, coupled to the disc's normal dof.
    let (k_hub, k_link) = (1.0e7, 5.0e6);
    k[(6, 6)] += k_hub + k_link;
    k[(4, 4)] += k_link;
    k[(4, 6)] -= k_link;
    k[(6, 4)] -= k_link;
    for (d, mass) in [
        (0, 1.0),
        (1, 1.0),
        (2, 0.4),
        (3, 0.4),
        (4, 10.0),
        (5, 10.0),
        (6, 4.0),
    ] {
        m[(d, d)] = mass;
    }
    let contact = |pn: usize, pt: usize, kl: f64| Contact {
        pad_normal: pn,
        disc_normal: Some(4),
        pad_tangent: pt,
        disc_tangent: Some(5),
        kl,
        knl: 5.0e9,
        sliding: 1.0,
        gap: 0.0,
    };
    Model {
        name: "two-mode".into(),
        mass: Matrix::from_dense(&m),
        stiffness: Matrix::from_dense(&k),
        // ζ ≈ 0.3 % near 60 Hz (Rayleigh: β dominates at low frequency).
        damping: Damping::Rayleigh {
            alpha: 1.0e-6,
            beta: 0.8,
        },
        load: vec![(1, 200.0), (3, 150.0), (4, -350.0)],
        mu: 0.6,
        contacts: vec![contact(1, 0, 1.0e5), contact(3, 2, 9.0e4)],
        nonlinear_dofs: None,
        labels: None,
    }
}

/// A built-in example by name.
pub fn by_name(name: &str) -> Option<Model> {
    match name {
        "hoffmann" => Some(HoffmannParams::default().model()),
        "two-mode" => Some(two_mode()),
        _ => None,
    }
}
