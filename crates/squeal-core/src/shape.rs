//! The normalization of complex mode shapes shared by the complex eigenvalue
//! analysis and the harmonic balance: unit 2-norm, largest component real and
//! positive.

use faer::c64;

/// The factor that brings a mode shape to the convention of
/// a complex mode shape (the CEA's modes, the fundamentals of a steady state): unit 2-norm, largest component real and positive
/// (1 for a zero shape).
pub fn normalizing_factor(shape: &[c64]) -> c64 {
    let big = shape
        .iter()
        .copied()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap_or(c64::new(0.0, 0.0));
    let nrm = shape.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
    if nrm == 0.0 {
        return c64::new(1.0, 0.0);
    }
    big.conj() / (big.norm() * nrm)
}
