//! Mode tracking along a parameter: each new spectrum is matched to the branches
//! of the previous one by a minimum-cost assignment whose cost combines
//! eigenvalue continuity (against a linear predictor) and the MAC of the
//! shapes, so that crossing and coalescing modes keep their identity.

use faer::c64;

use super::assignment::assign;
use super::cea::{mac, ComplexMode};

/// Relative eigenvalue distance that costs as much as a MAC drop of 1.
const EIGEN_SCALE: f64 = 0.02;

/// Matching cost between a branch (its last mode and predicted eigenvalue) and
/// a candidate mode.
pub fn cost(last: &ComplexMode, predicted: c64, candidate: &ComplexMode) -> f64 {
    let ds = (predicted - candidate.s).norm() / predicted.norm().max(f64::MIN_POSITIVE);
    ds / EIGEN_SCALE + (1.0 - mac(&last.shape, &candidate.shape))
}

/// Matches `candidates` to branches given by their last modes and predicted
/// eigenvalues. Returns, per branch, the index of its candidate (or `None`) and
/// the largest cost of a made match.
pub fn match_modes(
    last: &[&ComplexMode],
    predicted: &[c64],
    candidates: &[ComplexMode],
) -> (Vec<Option<usize>>, f64) {
    let cost_matrix: Vec<Vec<f64>> = last
        .iter()
        .zip(predicted)
        .map(|(l, &p)| candidates.iter().map(|c| cost(l, p, c)).collect())
        .collect();
    let a = assign(&cost_matrix);
    let worst = a
        .iter()
        .enumerate()
        .filter_map(|(i, j)| j.map(|j| cost_matrix[i][j]))
        .fold(0.0, f64::max);
    (a, worst)
}

/// Linear predictor s(μ) from two earlier points (or constant from one).
pub fn predict(prev: Option<(f64, c64)>, last: (f64, c64), mu: f64) -> c64 {
    match prev {
        Some((mu0, s0)) if (last.0 - mu0).abs() > 0.0 => {
            let t = (mu - last.0) / (last.0 - mu0);
            last.1 + (last.1 - s0) * t
        }
        _ => last.1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mode(f: f64, re: f64, shape: [f64; 2]) -> ComplexMode {
        ComplexMode {
            s: c64::new(re, f),
            shape: shape.iter().map(|&x| c64::new(x, 0.0)).collect(),
            left: vec![],
        }
    }

    #[test]
    fn crossing_modes_keep_identity_by_shape() {
        // Two uncoupled modes whose frequencies cross: sorting by frequency would
        // swap them; shape continuity must not.
        let a = mode(10.0, -0.1, [1.0, 0.0]);
        let b = mode(10.4, -0.1, [0.0, 1.0]);
        let after = [mode(10.1, -0.1, [0.0, 1.0]), mode(10.3, -0.1, [1.0, 0.0])];
        let (m, _) = match_modes(&[&a, &b], &[c64::new(-0.1, 10.3), c64::new(-0.1, 10.1)], &after);
        assert_eq!(m, vec![Some(1), Some(0)]);
    }

    #[test]
    fn predictor_extrapolates_linearly() {
        let p = predict(Some((0.0, c64::new(0.0, 1.0))), (0.1, c64::new(0.1, 1.2)), 0.2);
        assert!((p - c64::new(0.2, 1.4)).norm() < 1e-12);
    }
}
