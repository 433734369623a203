//! Multi-frequency Fourier coefficients of a steady state (eqs. 10–13) in the
//! result format of `squeal solve`: `k` (one harmonic vector per row, k = 0
//! first, holding the static part), and `cos`/`sin` coefficients per row and
//! dof, with the p fundamental frequencies. Time responses come from
//! [`super::synthesize`].

use faer::linalg::solvers::SolveLstsq;
use faer::Mat;
use serde::{Deserialize, Serialize};

use super::harmonic_set::harmonic_set;

/// What is wrong with the shapes of a set of coefficients.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ShapeError {
    #[error("k, cos and sin must have the same number of rows ({k}, {cos}, {sin})")]
    RowCounts { k: usize, cos: usize, sin: usize },
    #[error("k[{row}] has {len} entries for p = {p} frequencies")]
    HarmonicLength { row: usize, len: usize, p: usize },
    #[error("row {row} of cos/sin has the wrong number of dofs (expected {dofs})")]
    DofCount { row: usize, dofs: usize },
    #[error("cos/sin contain non-finite values")]
    NonFinite,
}

/// U(t) = Σ_r cos\[r\]·cos((k_r·ω) t) + sin\[r\]·sin((k_r·ω) t).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Coefficients {
    pub k: Vec<Vec<i32>>,
    /// cos\[r\]\[dof\].
    pub cos: Vec<Vec<f64>>,
    /// sin\[r\]\[dof\].
    pub sin: Vec<Vec<f64>>,
}

impl Coefficients {
    /// Number of dofs.
    pub fn dofs(&self) -> usize {
        self.cos.first().map_or(0, Vec::len)
    }

    /// Checks the shapes for `p` fundamentals.
    pub fn validate(&self, p: usize) -> Result<(), ShapeError> {
        let n = self.dofs();
        if self.k.is_empty() || self.k.len() != self.cos.len() || self.k.len() != self.sin.len() {
            return Err(ShapeError::RowCounts {
                k: self.k.len(),
                cos: self.cos.len(),
                sin: self.sin.len(),
            });
        }
        if let Some(row) = self.k.iter().position(|k| k.len() != p) {
            return Err(ShapeError::HarmonicLength {
                row,
                len: self.k[row].len(),
                p,
            });
        }
        if let Some(row) = (0..self.k.len()).find(|&r| self.cos[r].len() != n || self.sin[r].len() != n) {
            return Err(ShapeError::DofCount { row, dofs: n });
        }
        if self.cos.iter().chain(&self.sin).flatten().any(|x| !x.is_finite()) {
            return Err(ShapeError::NonFinite);
        }
        Ok(())
    }

    /// The coefficients of one dof, as (cos, sin) columns over the rows.
    pub fn dof(&self, d: usize) -> (Vec<f64>, Vec<f64>) {
        (
            self.cos.iter().map(|r| r[d]).collect(),
            self.sin.iter().map(|r| r[d]).collect(),
        )
    }

    /// (u, u̇) of every dof at the hyper-time phases `tau` (one per
    /// fundamental) for fundamentals `omega` [rad/s]:
    /// u = Σ_k a_k cos k·τ + b_k sin k·τ, u̇ by ∂/∂t = Σⱼ ωⱼ ∂/∂τⱼ.
    /// At τ = 0 this is the state at t = 0.
    pub fn state_at(&self, tau: &[f64], omega: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let all: Vec<usize> = (0..self.dofs()).collect();
        self.state_on(&all, tau, omega)
    }

    /// [`Self::state_at`] on the dofs `dofs` only (in their order).
    pub fn state_on(&self, dofs: &[usize], tau: &[f64], omega: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let n = dofs.len();
        let (mut u, mut v) = (vec![0.0; n], vec![0.0; n]);
        for (r, k) in self.k.iter().enumerate() {
            let phase: f64 = k.iter().zip(tau).map(|(&kj, t)| kj as f64 * t).sum();
            let rate: f64 = k.iter().zip(omega).map(|(&kj, w)| kj as f64 * w).sum();
            let (sn, cs) = phase.sin_cos();
            for (x, &d) in dofs.iter().enumerate() {
                u[x] += self.cos[r][d] * cs + self.sin[r][d] * sn;
                v[x] += rate * (-self.cos[r][d] * sn + self.sin[r][d] * cs);
            }
        }
        (u, v)
    }

    /// Least-squares fit of sampled signals `u[dof][sample]` (rate `fs`, first
    /// sample at t = 0) onto the harmonic set (p = `freqs_hz.len()`, order `nh`).
    pub fn fit(u: &[Vec<f64>], fs: f64, freqs_hz: &[f64], nh: usize) -> Self {
        let k = harmonic_set(freqs_hz.len(), nh);
        let n = u.first().map_or(0, Vec::len);
        let w: Vec<f64> = k
            .iter()
            .map(|kr| {
                2.0 * std::f64::consts::PI * kr.iter().zip(freqs_hz).map(|(&a, &f)| a as f64 * f).sum::<f64>()
            })
            .collect();
        // Columns: 1, then cos, sin per non-zero harmonic.
        let m = 2 * k.len() - 1;
        let basis = Mat::from_fn(n, m, |i, j| {
            let t = i as f64 / fs;
            match j {
                0 => 1.0,
                j if j % 2 == 1 => (w[j.div_ceil(2)] * t).cos(),
                j => (w[j / 2] * t).sin(),
            }
        });
        let rhs = Mat::from_fn(n, u.len(), |i, d| u[d][i]);
        let c = basis.qr().solve_lstsq(&rhs);
        let dofs = u.len();
        let mut cos = vec![vec![0.0; dofs]; k.len()];
        let mut sin = vec![vec![0.0; dofs]; k.len()];
        for d in 0..dofs {
            cos[0][d] = c[(0, d)];
            for r in 1..k.len() {
                cos[r][d] = c[(2 * r - 1, d)];
                sin[r][d] = c[(2 * r, d)];
            }
        }
        Coefficients { k, cos, sin }
    }
}

impl Coefficients {
    /// The time-averaged kinetic energy ⟨½ u̇ᵀ M u̇⟩ = Σ_{k≠0} ¼ (k·ω)² (aₖᵀ M aₖ + bₖᵀ M bₖ)
    /// \[J\] of the response with fundamentals `omega` [rad/s]: the "total
    /// amplitude energy" of the μ sweep (paper Fig. 19 c). For the modal
    /// amplitudes of the paper it is the same up to a constant factor.
    pub fn mean_kinetic_energy(&self, omega: &[f64], m: &Mat<f64>) -> f64 {
        let n = self.dofs();
        let quad = |x: &[f64]| -> f64 {
            (0..n)
                .map(|i| x[i] * (0..n).map(|j| m[(i, j)] * x[j]).sum::<f64>())
                .sum()
        };
        self.k
            .iter()
            .enumerate()
            .filter(|(_, k)| k.iter().any(|&x| x != 0))
            .map(|(r, k)| {
                let w: f64 = k.iter().zip(omega).map(|(&a, &b)| a as f64 * b).sum();
                0.25 * w * w * (quad(&self.cos[r]) + quad(&self.sin[r]))
            })
            .sum()
    }

    /// The complex first harmonic c = cos − i·sin of fundamental j over every
    /// dof, at unit 2-norm with its largest component real and positive (the
    /// CEA's normalization); zeros when the row is missing or empty.
    pub fn fundamental_shape(&self, j: usize) -> Vec<faer::c64> {
        let n = self.dofs();
        let Some(r) = super::harmonic_set::find_fundamental_row(&self.k, j) else {
            return vec![faer::c64::new(0.0, 0.0); n];
        };
        let c: Vec<faer::c64> = (0..n)
            .map(|d| faer::c64::new(self.cos[r][d], -self.sin[r][d]))
            .collect();
        let rot = crate::shape::normalizing_factor(&c);
        c.iter().map(|x| x * rot).collect()
    }

    /// Per fundamental j, the largest first-harmonic amplitude (row eⱼ) over the dofs.
    pub fn fundamental_amplitudes(&self) -> Vec<f64> {
        let p = self.k.first().map_or(0, Vec::len);
        (0..p)
            .map(|j| {
                super::harmonic_set::find_fundamental_row(&self.k, j).map_or(0.0, |r| {
                    (0..self.dofs())
                        .map(|d| self.cos[r][d].hypot(self.sin[r][d]))
                        .fold(0.0, f64::max)
                })
            })
            .collect()
    }
}
