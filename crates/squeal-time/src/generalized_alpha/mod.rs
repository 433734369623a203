//! The generalized-α method (Chung & Hulbert, J. Appl. Mech. 60, 1993) for
//! M ü + D u̇ + K u + F_nl(u, u̇) = F_out, with a fixed step, Newton iterations on
//! the end-of-step displacement and the exact tangent of the nonlinear forces.
//! Second-order accurate; ρ∞ = 1 is the trapezoidal rule (no numerical
//! damping), smaller ρ∞ damps the highest (unresolved) modes.
//!
//! Two ways to solve the step's nonlinear equations give the same end state
//! to the Newton tolerance:
//! - [`NewtonSystem::Condensed`] (the default): the linear part of the Newton
//!   matrix is factorized once per run; each step is one product with its
//!   inverse times [M D K], and Newton iterates on the dofs of the nonlinear
//!   elements only ([`condensed`]).
//! - [`NewtonSystem::Full`]: Newton on all dofs, with the whole Newton matrix
//!   factorized whenever the tangent is refreshed ([`full`]); the reference the
//!   condensed path is checked against.

pub mod condensed;
pub mod full;

use super::dopri5::IntegrationError;
use squeal_core::SecondOrderSystem;

/// How the step's Newton equations are solved.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NewtonSystem {
    /// Newton on the nonlinear elements' dofs, the linear part condensed.
    #[default]
    Condensed,
    /// Newton on every dof with the full Newton matrix.
    Full,
}

/// Settings.
#[derive(Clone, Debug)]
pub struct GeneralizedAlphaOptions {
    /// Time step \[s\].
    pub h: f64,
    /// Spectral radius at infinite frequency, in [0, 1].
    pub rho_inf: f64,
    /// Newton stops when the update is below `tol` times the step's displacement.
    pub tol: f64,
    pub max_newton: usize,
    /// How the Newton equations are solved.
    pub system: NewtonSystem,
}

impl GeneralizedAlphaOptions {
    pub fn new(h: f64) -> Self {
        GeneralizedAlphaOptions {
            h,
            rho_inf: 1.0,
            tol: 1e-10,
            max_newton: 25,
            system: NewtonSystem::default(),
        }
    }
}

/// The method's constants for one step size: α_m, α_f, β, γ and the Newton
/// matrix coefficients c_m M + c_d D + c_k K.
#[derive(Clone, Copy, Debug)]
pub struct Coefficients {
    pub h: f64,
    pub am: f64,
    pub af: f64,
    pub beta: f64,
    pub gamma: f64,
    /// (1 − α_m) / (β h²).
    pub c_m: f64,
    /// (1 − α_f) γ / (β h).
    pub c_d: f64,
    /// 1 − α_f.
    pub c_k: f64,
    /// κ = β h² α_m / (1 − α_m) − (½ − β) h², and
    pub kappa: f64,
    /// λ = 1 − γ − γ α_m / (1 − α_m): the start state's terms of the step
    /// once the mass term is folded into the Newton matrix.
    pub lambda: f64,
}

impl Coefficients {
    /// The second-order, unconditionally stable choice for ρ∞ (clamped to [0, 1]).
    pub fn new(h: f64, rho_inf: f64) -> Self {
        let rho = rho_inf.clamp(0.0, 1.0);
        let am = (2.0 * rho - 1.0) / (rho + 1.0);
        let af = rho / (rho + 1.0);
        let gamma = 0.5 - am + af;
        let beta = 0.25 * (1.0 - am + af).powi(2);
        Coefficients {
            h,
            am,
            af,
            beta,
            gamma,
            c_m: (1.0 - am) / (beta * h * h),
            c_d: (1.0 - af) * gamma / (beta * h),
            c_k: 1.0 - af,
            kappa: beta * h * h * am / (1.0 - am) - (0.5 - beta) * h * h,
            lambda: 1.0 - gamma - gamma * am / (1.0 - am),
        }
    }

    /// The end-of-step acceleration and velocity of one dof for the end
    /// displacement `x`, from the start (u, v, a).
    #[inline]
    pub fn end_rates(&self, x: f64, u: f64, v: f64, a: f64) -> (f64, f64) {
        let (h, beta, gamma) = (self.h, self.beta, self.gamma);
        let a1 = (x - u - h * v) / (beta * h * h) - (0.5 / beta - 1.0) * a;
        (a1, v + h * ((1.0 - gamma) * a + gamma * a1))
    }
}

/// The state at the start of a step: displacements as deviations `u` from
/// the integrator's `origin` (the absolute displacement is origin + u).
#[derive(Clone, Copy, Debug)]
pub struct StepStart<'a> {
    pub origin: &'a [f64],
    pub u: &'a [f64],
    pub v: &'a [f64],
    pub a: &'a [f64],
}

/// Work counters of a run.
#[derive(Clone, Copy, Debug, Default)]
pub struct Counters {
    pub newton_iterations: usize,
    pub factorizations: usize,
}

enum Solver {
    Full(Box<full::FullNewton>),
    Condensed(Box<condensed::CondensedNewton>),
}

/// The integrator state.
///
/// The step works on deviations from an origin (the static state, when
/// [`GeneralizedAlpha::about`] is given one): the scheme turns the rounding of
/// the end displacement, ε|x|, into an acceleration error ε|x|/(βh²) and a
/// velocity error ε|x|γ/(βh), so x is kept as small as the vibration, not as
/// large as the static deflection.
pub struct GeneralizedAlpha {
    opt: GeneralizedAlphaOptions,
    co: Coefficients,
    origin: Vec<f64>,
    /// Displacements from the origin.
    y: Vec<f64>,
    pub t: f64,
    /// Displacements (origin + deviation).
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
    pub steps: usize,
    pub newton_iterations: usize,
    pub factorizations: usize,
    solver: Solver,
}

impl GeneralizedAlpha {
    /// Starts at (t0, u0, v0); the initial acceleration comes from the equation.
    pub fn new(
        sys: &SecondOrderSystem,
        t0: f64,
        u0: &[f64],
        v0: &[f64],
        opt: GeneralizedAlphaOptions,
    ) -> Self {
        Self::about(sys, &vec![0.0; sys.dofs()], t0, u0, v0, opt)
    }

    /// As [`Self::new`], stepping the deviations from `origin` (the static
    /// state): the same equations, with less rounding in the velocities.
    pub fn about(
        sys: &SecondOrderSystem,
        origin: &[f64],
        t0: f64,
        u0: &[f64],
        v0: &[f64],
        opt: GeneralizedAlphaOptions,
    ) -> Self {
        let n = sys.dofs();
        let co = Coefficients::new(opt.h, opt.rho_inf);
        let mut a = vec![0.0; n];
        let mut s = sys.scratch();
        sys.acceleration(u0, v0, &mut a, &mut s);
        let (solver, factorizations) = match opt.system {
            NewtonSystem::Full => (Solver::Full(Box::new(full::FullNewton::new(sys, &co, origin))), 0),
            NewtonSystem::Condensed => (
                Solver::Condensed(Box::new(condensed::CondensedNewton::new(sys, &co, origin))),
                1,
            ),
        };
        GeneralizedAlpha {
            opt,
            co,
            origin: origin.to_vec(),
            y: u0.iter().zip(origin).map(|(u, o)| u - o).collect(),
            t: t0,
            u: u0.to_vec(),
            v: v0.to_vec(),
            a,
            steps: 0,
            newton_iterations: 0,
            factorizations,
            solver,
        }
    }

    /// Step size.
    pub fn h(&self) -> f64 {
        self.opt.h
    }

    /// One step of size h.
    pub fn step(&mut self, sys: &SecondOrderSystem) -> Result<(), IntegrationError> {
        let start = StepStart {
            origin: &self.origin,
            u: &self.y,
            v: &self.v,
            a: &self.a,
        };
        let mut count = Counters::default();
        let solved = match &mut self.solver {
            Solver::Full(s) => s.solve(sys, &self.co, &self.opt, start, &mut count),
            Solver::Condensed(s) => s.solve(sys, &self.co, &self.opt, start, &mut count),
        };
        self.newton_iterations += count.newton_iterations;
        self.factorizations += count.factorizations;
        let x = solved.map_err(|e| e.at(self.t + self.opt.h))?;
        let n = sys.dofs();
        let (mut a1, mut v1) = (vec![0.0; n], vec![0.0; n]);
        for i in 0..n {
            (a1[i], v1[i]) = self.co.end_rates(x[i], self.y[i], self.v[i], self.a[i]);
            self.u[i] = self.origin[i] + x[i];
        }
        self.y = x;
        self.v = v1;
        self.a = a1;
        self.t += self.opt.h;
        self.steps += 1;
        Ok(())
    }
}

/// Why a step's Newton iteration failed (the time is added by the caller).
#[derive(Clone, Debug, PartialEq)]
pub enum StepFailure {
    /// An update was not finite.
    NonFinite,
    /// No convergence in this many iterations.
    NoConvergence(usize),
}

impl StepFailure {
    fn at(self, t: f64) -> IntegrationError {
        match self {
            StepFailure::NonFinite => IntegrationError::NonFinite { t },
            StepFailure::NoConvergence(iterations) => IntegrationError::Newton { t, iterations },
        }
    }
}

/// The largest absolute entry.
fn max_abs(x: impl IntoIterator<Item = f64>) -> f64 {
    x.into_iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// Rounding floor of a Newton update: the level of the last bits of the
/// absolute displacements `levels` (origin + deviation, or gap + δ).
fn rounding_floor(levels: impl IntoIterator<Item = f64>) -> f64 {
    8.0 * f64::EPSILON * max_abs(levels)
}
