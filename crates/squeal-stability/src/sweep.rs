//! The CEA sweep over the friction coefficient: at each μ the static
//! equilibrium (eq. 4, warm-started from the previous μ), the complex modes
//! (eqs. 6–8), mode tracking with adaptive sub-steps, and Hopf points refined on
//! the tracked real part (the ITP method, bracketed like bisection).

use faer::c64;
use serde::{Deserialize, Serialize};

use super::cea::{CeaError, ComplexMode, FirstOrder, Spectrum};
use super::tracking::{match_modes, predict};
use crate::sparse_cea::{band_modes, BandOptions, SparseModel, SPARSE_FROM};
use crate::statics::newton::{contact_tangent, equilibrium, Equilibrium};
use crate::statics::{solve_static, solve_static_from, StaticError, StaticOptions};
use squeal_core::model::Model;

/// Settings of a sweep.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    /// The μ grid (strictly increasing).
    pub mu: Vec<f64>,
    pub statics: StaticOptions,
    /// Hopf points are refined until the bracket is shorter than this.
    pub hopf_tol: f64,
    /// A match costlier than this triggers a sub-step.
    pub max_match_cost: f64,
    /// Sub-steps split a grid step at most 2^depth times.
    pub max_depth: u32,
    /// The eigensolver of each CEA.
    pub solver: CeaSolver,
}

/// Which eigensolver the CEA uses.
#[derive(Clone, Debug, PartialEq)]
pub enum CeaSolver {
    /// Every mode, from the dense first-order eigenproblem (eqs. 6–8).
    Dense,
    /// The modes of a frequency band, by shift-invert Arnoldi on the sparse
    /// matrices; the statics by sparse LU.
    Sparse(BandOptions),
}

impl CeaSolver {
    /// Dense up to [`SPARSE_FROM`] dofs; above, sparse over the band up to
    /// `fmax_hz` when one is given.
    pub fn auto(dofs: usize, fmax_hz: Option<f64>) -> CeaSolver {
        match fmax_hz {
            Some(f) if dofs > SPARSE_FROM => CeaSolver::Sparse(BandOptions::new(f)),
            _ => CeaSolver::Dense,
        }
    }
}

impl SweepOptions {
    pub fn new(mu: Vec<f64>) -> Self {
        SweepOptions {
            mu,
            statics: StaticOptions::default(),
            hopf_tol: 1e-8,
            max_match_cost: 0.5,
            max_depth: 6,
            solver: CeaSolver::Dense,
        }
    }
}

/// Why a sweep failed.
#[derive(Debug, thiserror::Error)]
pub enum StabilityError {
    #[error("at μ = {mu}: {source}")]
    Statics { mu: f64, source: StaticError },
    #[error("at μ = {mu}: {source}")]
    Cea { mu: f64, source: CeaError },
}

/// Whether a crossing makes the mode unstable or stable again.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Crossing {
    /// Re s becomes positive with increasing μ (a Hopf bifurcation of the
    /// sliding equilibrium).
    Onset,
    /// Re s becomes negative again.
    Restabilization,
}

/// A Hopf point: a tracked mode's real part crosses zero.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct HopfPoint {
    pub mu: f64,
    pub frequency_hz: f64,
    /// Index of the tracked mode (branch).
    pub mode: usize,
    pub kind: Crossing,
    /// Width of the final bracket in μ.
    pub bracket: f64,
}

/// One tracked mode over the grid (NaN where it does not exist).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Branch {
    pub index: usize,
    #[serde(deserialize_with = "squeal_core::serde_nan::vec")]
    pub frequency_hz: Vec<f64>,
    #[serde(deserialize_with = "squeal_core::serde_nan::vec")]
    pub real_part: Vec<f64>,
    /// ζ = −2a/ω.
    #[serde(deserialize_with = "squeal_core::serde_nan::vec")]
    pub damping_ratio: Vec<f64>,
    /// α = 200·a/ω [%] (eq. 41).
    #[serde(deserialize_with = "squeal_core::serde_nan::vec")]
    pub propensity: Vec<f64>,
}

/// Static state summary per grid point.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StaticSummary {
    #[serde(deserialize_with = "squeal_core::serde_nan::f64")]
    pub residual: f64,
    pub iterations: usize,
    pub contacts_closed: usize,
    pub max_penetration: f64,
    /// Largest real eigenvalue (overdamped or divergent motion), if any.
    pub largest_real_eigenvalue: Option<f64>,
}

/// The result of a sweep.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SweepResult {
    pub mu: Vec<f64>,
    pub modes: Vec<Branch>,
    pub hopf: Vec<HopfPoint>,
    pub statics: Vec<StaticSummary>,
    /// CEA evaluations in all (grid, sub-steps, Hopf refinement).
    pub evaluations: usize,
}

impl SweepResult {
    /// Branches that are unstable (Re > 0) somewhere on the grid.
    pub fn unstable_modes(&self) -> Vec<usize> {
        self.modes
            .iter()
            .filter(|b| b.real_part.iter().any(|&r| r > 0.0))
            .map(|b| b.index)
            .collect()
    }
}

/// Real part above which a mode counts as unstable: relative to |s| so that the
/// rounding noise of an undamped system (Re ≈ 1e-14·|s|) is not a crossing.
fn unstable(s: c64) -> bool {
    s.re > 1e-9 * s.norm()
}

/// The operators of one eigensolver, built once per sweep.
enum Backend {
    Dense(FirstOrder),
    Sparse(Box<SparseModel>, BandOptions),
}

impl Backend {
    fn new(model: &Model, solver: &CeaSolver) -> Result<Backend, CeaError> {
        Ok(match solver {
            CeaSolver::Dense => {
                let d = model.damping_matrix();
                Backend::Dense(FirstOrder::new(
                    &model.mass.to_dense(),
                    &d,
                    &model.stiffness.to_dense(),
                )?)
            }
            CeaSolver::Sparse(band) => Backend::Sparse(Box::new(SparseModel::new(model)?), band.clone()),
        })
    }
}

struct Analyzer<'a> {
    model: &'a Model,
    backend: Backend,
    statics: StaticOptions,
    evaluations: usize,
}

impl Analyzer<'_> {
    fn at(&mut self, mu: f64, guess: Option<&[f64]>) -> Result<(Equilibrium, Spectrum), StabilityError> {
        self.evaluations += 1;
        let statics = |source| StabilityError::Statics { mu, source };
        let cea = |source| StabilityError::Cea { mu, source };
        match &self.backend {
            Backend::Dense(first_order) => {
                let st = match guess {
                    Some(g) => solve_static_from(self.model, mu, g, &self.statics)
                        .or_else(|_| solve_static(self.model, mu, &self.statics)),
                    None => solve_static(self.model, mu, &self.statics),
                }
                .map_err(statics)?;
                let sp = first_order.spectrum(&st.tangent, false).map_err(cea)?;
                Ok((st.into(), sp))
            }
            Backend::Sparse(sm, band) => {
                let st = equilibrium(sm.as_ref(), self.model, mu, guess, &self.statics)
                    .or_else(|_| equilibrium(sm.as_ref(), self.model, mu, None, &self.statics))
                    .map_err(statics)?;
                let fnl = self.model.nonlinear_forces(mu);
                let sub = fnl.subset();
                let j = contact_tangent(&fnl, &sub, &st.u, &mut fnl.workspace());
                let sp = band_modes(sm, &sub, &j, band).map_err(cea)?;
                Ok((st, sp))
            }
        }
    }
}

struct BranchState {
    history: Vec<Option<c64>>,
    last: ComplexMode,
    last_mu: f64,
    prev: Option<(f64, c64)>,
}

/// Runs the sweep. `progress(done, total)` is called after each grid point.
pub fn sweep(
    model: &Model,
    opt: &SweepOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<SweepResult, StabilityError> {
    let backend = Backend::new(model, &opt.solver).map_err(|source| StabilityError::Cea {
        mu: opt.mu.first().copied().unwrap_or(0.0),
        source,
    })?;
    let mut an = Analyzer {
        model,
        backend,
        statics: opt.statics.clone(),
        evaluations: 0,
    };
    let total = opt.mu.len();
    let mut statics = Vec::with_capacity(total);
    let summary = |st: &Equilibrium, sp: &Spectrum| StaticSummary {
        residual: st.residual,
        iterations: st.iterations,
        contacts_closed: st.contacts.iter().filter(|c| c.closed).count(),
        max_penetration: st
            .contacts
            .iter()
            .map(|c| c.penetration)
            .fold(f64::NEG_INFINITY, f64::max),
        largest_real_eigenvalue: sp.real_eigenvalues.first().copied(),
    };
    let Some(&mu0) = opt.mu.first() else {
        return Ok(SweepResult {
            mu: vec![],
            modes: vec![],
            hopf: vec![],
            statics,
            evaluations: 0,
        });
    };
    let (st, sp) = an.at(mu0, None)?;
    statics.push(summary(&st, &sp));
    let mut u = st.u;
    let mut branches: Vec<BranchState> = sp
        .modes
        .into_iter()
        .map(|m| BranchState {
            history: vec![Some(m.s)],
            last: m,
            last_mu: mu0,
            prev: None,
        })
        .collect();
    let mut hopf = Vec::new();
    progress(1, total);
    let mut cur = mu0;
    for (k, &target) in opt.mu.iter().enumerate().skip(1) {
        let min_step = (target - cur) / f64::from(1u32 << opt.max_depth);
        let mut stack = vec![target];
        while let Some(&t) = stack.last() {
            let (st, sp) = an.at(t, Some(&u))?;
            let last: Vec<&ComplexMode> = branches.iter().map(|b| &b.last).collect();
            let pred: Vec<c64> = branches
                .iter()
                .map(|b| predict(b.prev, (b.last_mu, b.last.s), t))
                .collect();
            let (assignment, worst) = match_modes(&last, &pred, &sp.modes);
            if worst > opt.max_match_cost && t - cur > 1.5 * min_step {
                stack.push(0.5 * (cur + t));
                continue;
            }
            stack.pop();
            // Crossings of Re s = 0 within (cur, t]: refine each.
            let lo: Vec<Option<ComplexMode>> = branches.iter().map(|b| Some(b.last.clone())).collect();
            let hi: Vec<Option<ComplexMode>> = assignment
                .iter()
                .map(|j| j.map(|j| sp.modes[j].clone()))
                .collect();
            for (bi, j) in assignment.iter().enumerate() {
                let Some(j) = *j else { continue };
                let (a, b) = (unstable(branches[bi].last.s), unstable(sp.modes[j].s));
                if a != b {
                    let kind = if b {
                        Crossing::Onset
                    } else {
                        Crossing::Restabilization
                    };
                    hopf.push(refine(
                        &mut an,
                        bi,
                        kind,
                        (cur, lo.clone()),
                        (t, hi.clone()),
                        &u,
                        opt,
                    )?);
                }
            }
            let mut taken = vec![false; sp.modes.len()];
            for (bi, j) in assignment.iter().enumerate() {
                if let Some(j) = *j {
                    taken[j] = true;
                    let b = &mut branches[bi];
                    b.prev = Some((b.last_mu, b.last.s));
                    b.last = sp.modes[j].clone();
                    b.last_mu = t;
                }
            }
            for (j, m) in sp.modes.into_iter().enumerate() {
                if !taken[j] {
                    branches.push(BranchState {
                        history: vec![None; k],
                        last: m,
                        last_mu: t,
                        prev: None,
                    });
                }
            }
            if stack.is_empty() {
                // A branch has a value at t iff it was matched or born at t.
                for b in branches.iter_mut() {
                    b.history.push((b.last_mu == t).then_some(b.last.s));
                }
                statics.push(summary(
                    &st,
                    &Spectrum {
                        modes: vec![],
                        real_eigenvalues: sp.real_eigenvalues.clone(),
                    },
                ));
            }
            u = st.u;
            cur = t;
        }
        progress(k + 1, total);
    }
    hopf.sort_by(|a: &HopfPoint, b| a.mu.total_cmp(&b.mu));
    let two_pi = 2.0 * std::f64::consts::PI;
    let modes = branches
        .iter()
        .enumerate()
        .map(|(index, b)| {
            let col = |f: &dyn Fn(c64) -> f64| {
                b.history
                    .iter()
                    .map(|s| s.map_or(f64::NAN, f))
                    .collect::<Vec<f64>>()
            };
            Branch {
                index,
                frequency_hz: col(&|s| s.im / two_pi),
                real_part: col(&|s| s.re),
                damping_ratio: col(&|s| -2.0 * s.re / s.im),
                propensity: col(&|s| 200.0 * s.re / s.im),
            }
        })
        .collect();
    Ok(SweepResult {
        mu: opt.mu.clone(),
        modes,
        hopf,
        statics,
        evaluations: an.evaluations,
    })
}

/// The crossing of branch `b` between `lo` and `hi`, where every branch's mode
/// is known at both ends, by the ITP method (interpolate, truncate, project:
/// I. F. D. Oliveira and R. H. C. Takahashi, ACM Trans. Math. Softw. 47 (1),
/// 2020) on g(μ) = Re s − 10⁻⁹|s|, the quantity whose sign [`unstable`] reads:
/// superlinear on a smooth g, and never more than one CEA beyond bisection's
/// count. At each new μ all modes are matched against the straight line between
/// their end values, so the branch keeps its identity even through a
/// coalescence.
fn refine(
    an: &mut Analyzer,
    b: usize,
    kind: Crossing,
    lo: (f64, Vec<Option<ComplexMode>>),
    hi: (f64, Vec<Option<ComplexMode>>),
    u: &[f64],
    opt: &SweepOptions,
) -> Result<HopfPoint, StabilityError> {
    let (mut mu_lo, mut m_lo) = lo;
    let (mut mu_hi, mut m_hi) = hi;
    let mut u = u.to_vec();
    let g = |m: &Option<ComplexMode>| m.as_ref().map(|m| m.s.re - 1e-9 * m.s.norm());
    let (mut g_lo, mut g_hi) = (g(&m_lo[b]), g(&m_hi[b]));
    let eps = 0.5 * opt.hopf_tol;
    let kappa = 0.2 / (mu_hi - mu_lo);
    let budget = ((mu_hi - mu_lo) / (2.0 * eps)).log2().ceil().max(0.0) as i32 + 1;
    let mut step = 0;
    while mu_hi - mu_lo > opt.hopf_tol {
        let width = mu_hi - mu_lo;
        let half = 0.5 * (mu_lo + mu_hi);
        let mid = match (g_lo, g_hi) {
            (Some(a), Some(c)) if a != c && (a - c).is_finite() => {
                let falsi = mu_lo + width * a / (a - c);
                let delta = kappa * width * width;
                let toward = (half - falsi).signum();
                let truncated = if delta <= (half - falsi).abs() {
                    falsi + toward * delta
                } else {
                    half
                };
                let radius = eps * 2f64.powi(budget - step) - 0.5 * width;
                if (truncated - half).abs() <= radius {
                    truncated
                } else {
                    half - toward * radius
                }
            }
            _ => half,
        };
        step += 1;
        let t = (mid - mu_lo) / width;
        let (st, sp) = an.at(mid, Some(&u))?;
        u = st.u;
        // Branches known on the lo side take part in the matching.
        let idx: Vec<usize> = (0..m_lo.len()).filter(|&i| m_lo[i].is_some()).collect();
        let last: Vec<&ComplexMode> = idx.iter().map(|&i| m_lo[i].as_ref().unwrap()).collect();
        let pred: Vec<c64> = idx
            .iter()
            .map(|&i| {
                let a = m_lo[i].as_ref().unwrap().s;
                let h = m_hi[i].as_ref().map_or(a, |m| m.s);
                a + (h - a) * t
            })
            .collect();
        let (assignment, _) = match_modes(&last, &pred, &sp.modes);
        let mut m_mid: Vec<Option<ComplexMode>> = vec![None; m_lo.len()];
        for (k, &i) in idx.iter().enumerate() {
            m_mid[i] = assignment[k].map(|j| sp.modes[j].clone());
        }
        let Some(mb) = m_mid[b].as_ref() else {
            break; // the mode left the oscillating spectrum: keep the bracket
        };
        let is_unstable = unstable(mb.s);
        let past = match kind {
            Crossing::Onset => is_unstable,
            Crossing::Restabilization => !is_unstable,
        };
        let g_mid = g(&m_mid[b]);
        if past {
            mu_hi = mid;
            m_hi = m_mid;
            g_hi = g_mid;
        } else {
            mu_lo = mid;
            m_lo = m_mid;
            g_lo = g_mid;
        }
    }
    let s = m_hi[b]
        .as_ref()
        .or(m_lo[b].as_ref())
        .map(|m| m.s)
        .unwrap_or_default();
    Ok(HopfPoint {
        mu: 0.5 * (mu_lo + mu_hi),
        frequency_hz: s.im / (2.0 * std::f64::consts::PI),
        mode: b,
        kind,
        bracket: mu_hi - mu_lo,
    })
}
