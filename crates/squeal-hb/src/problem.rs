//! What the GCHBM solve, its constraint and its start need from a harmonic-balance
//! problem, whatever its unknowns: the dof coefficients of every or of the
//! nonlinear dofs ([`super::residual::HbProblem`], eqs. 17 and 32–36), or the
//! coefficients of the contact gaps ([`super::gap_condensation::GapProblem`]).
//!
//! Unknown layout, common to all: z holds `n_coef` blocks of `block()` scalars,
//! z[c·block + i], with c = 0 the constant, c = 2r − 1 the cosine and c = 2r the
//! sine of harmonic row r (eq. 20); the unknown vector of the solve is x = [z; ω].

use faer::Mat;

use squeal_core::SecondOrderSystem;

/// A scalar-input element seen by the constraint: its force on the model is
/// `b · f(δ)` with `δ = a·u_local − gap`. In the unknowns z, δ's coefficient c is
/// Σₗ weights\[l\]·z[c·block + zpos\[l\]] (minus the gap for c = 0).
pub struct ScalarIo {
    /// Global dofs, and a and b on them (for assembling the equivalent system).
    pub dofs: Vec<usize>,
    pub a: Vec<f64>,
    pub b: Vec<f64>,
    pub gap: f64,
    /// Where δ lives in the unknowns: positions within a block and weights.
    pub zpos: Vec<usize>,
    pub weights: Vec<f64>,
    /// Coefficients of the scalar force f (n_coef).
    pub f: Vec<f64>,
    /// With the Jacobian: ∂f̂/∂(the coefficients at `zpos`), row-major
    /// n_coef × (zpos.len()·n_coef), column = l·n_coef + c; and ∂f̂/∂ω (n_coef × p).
    pub dfdz: Vec<f64>,
    pub dfdw: Vec<f64>,
    /// Hyper-time samples of δ, f and df/dδ (for the sample-based linearizations).
    pub delta_s: Vec<f64>,
    pub f_s: Vec<f64>,
    pub slope_s: Vec<f64>,
    /// d²f/dδ² samples by a central difference of the exact slope (for the
    /// sensitivity of the time-averaged tangent); filled with the Jacobian.
    pub curvature_s: Vec<f64>,
    /// Whether the law depends on velocities.
    pub uses_velocity: bool,
}

/// Residual and optionally Jacobian blocks.
pub struct Evaluation {
    pub r: Vec<f64>,
    /// ∂R/∂z (N × N), present when asked.
    pub drdz: Option<Mat<f64>>,
    /// ∂R/∂ω (N × p), present when asked.
    pub drdw: Option<Mat<f64>>,
    /// ∂R/∂σ (N × p) for the growth rates of
    /// [`HarmonicBalance::evaluate_growing`], present when asked.
    pub drds: Option<Mat<f64>>,
    /// Per element, its scalar input/output structure (see [`ScalarIo`]).
    pub element_io: Vec<ScalarIo>,
    /// Scale of the relative residual J₁ = ‖R‖ / scale (the size of the terms
    /// that balance, so that J₁ is relative).
    pub scale: f64,
}

/// A harmonic-balance problem on a harmonic set.
pub trait HarmonicBalance {
    /// The second-order system of eq. (1) (every dof).
    fn system(&self) -> &SecondOrderSystem;
    /// The harmonic set of eq. (14), row 0 = the zero vector.
    fn harmonics(&self) -> &[Vec<i32>];
    /// Unknowns per coefficient block.
    fn block(&self) -> usize;
    /// Row-major Ns × n_coef: the value of coefficient function c at hyper-time sample s.
    fn basis(&self) -> &[f64];
    /// R(z, ω) and, with `jacobian`, ∂R/∂z and ∂R/∂ω.
    fn evaluate(&mut self, z: &[f64], omega: &[f64], jacobian: bool) -> Evaluation {
        let sigma = vec![0.0; self.p()];
        self.evaluate_growing(z, omega, &sigma, jacobian)
    }
    /// R with growth rates σⱼ: each harmonic row k is evaluated at the complex
    /// exponent λ_k = Σⱼ(|kⱼ|σⱼ + i·kⱼωⱼ) instead of i·k·ω (the slowly growing
    /// or decaying cycle of a complex nonlinear mode; the forces still come from
    /// the periodic AFT). σ = 0 is eq. (17).
    fn evaluate_growing(&mut self, z: &[f64], omega: &[f64], sigma: &[f64], jacobian: bool) -> Evaluation;
    /// The coefficients of every dof of the model (blocks of `system().dofs()`).
    fn recover(&mut self, z: &[f64], omega: &[f64]) -> Vec<f64>;
    /// The unknowns that correspond to coefficients of every dof (the inverse
    /// of [`recover`](Self::recover) on the solution manifold).
    fn restrict(&self, full: &[f64]) -> Vec<f64>;

    /// Number p of fundamentals.
    fn p(&self) -> usize {
        self.harmonics()[0].len()
    }
    /// Coefficients per scalar: 1 + 2·N_c.
    fn n_coef(&self) -> usize {
        2 * self.harmonics().len() - 1
    }
    /// Number of coefficient unknowns N = n_coef·block.
    fn len(&self) -> usize {
        self.n_coef() * self.block()
    }
    /// Whether there are no unknowns.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The row of harmonic eⱼ (the first harmonic of fundamental j).
    fn fundamental_row(&self, j: usize) -> usize {
        fundamental_row(self.harmonics(), j)
    }
}

/// The row of eⱼ in a harmonic set.
pub fn fundamental_row(harmonics: &[Vec<i32>], j: usize) -> usize {
    find_fundamental_row(harmonics, j).expect("eⱼ is in every harmonic set with Nh ≥ 1")
}

pub use squeal_core::harmonics::find_fundamental_row;

/// k·ω of each harmonic row.
pub fn row_frequencies(harmonics: &[Vec<i32>], omega: &[f64]) -> Vec<f64> {
    harmonics
        .iter()
        .map(|k| k.iter().zip(omega).map(|(&a, &w)| a as f64 * w).sum())
        .collect()
}

/// Σⱼ |kⱼ|σⱼ of each harmonic row (the real part of its exponent).
pub fn row_growth(harmonics: &[Vec<i32>], sigma: &[f64]) -> Vec<f64> {
    harmonics
        .iter()
        .map(|k| {
            k.iter()
                .zip(sigma)
                .map(|(&a, &s)| a.unsigned_abs() as f64 * s)
                .sum()
        })
        .collect()
}

/// Row index in z of harmonic `r` (0 = constant), cosine or sine part.
pub fn coef_index(r: usize, sine: bool) -> usize {
    if r == 0 {
        0
    } else if sine {
        2 * r
    } else {
        2 * r - 1
    }
}
