//! Condensation of the harmonic balance onto the nonlinear dofs (§4.4,
//! eqs. 32–36), harmonic by harmonic.
//!
//! For harmonic row h with w = k_h·ω, the dynamic stiffness of eq. (19) acts on
//! the complex amplitude c = a − i·b as Z(w) = K − w²M + i·wD (the real form
//! [[A, B], [−B, A]] of eq. 19 with A = Re Z, B = Im Z). The linear dofs L carry
//! no nonlinear force, so c_L = Z_LL⁻¹(F_L − Z_LN c_N) (eq. 36) and the kept
//! dofs N see Z̃ = Z_NN − Z_NL Z_LL⁻¹ Z_LN with load F̃ = F_N − Z_NL Z_LL⁻¹ F_L
//! (eqs. 33–35). With no linear dofs this is eq. (19) itself.

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

use squeal_core::SecondOrderSystem;

/// The kept/linear partition of a system.
#[derive(Clone, Debug)]
pub struct Partition {
    /// Kept dofs (the unknowns), ascending.
    pub kept: Vec<usize>,
    /// Condensed-out (linear) dofs, ascending.
    pub linear: Vec<usize>,
}

impl Partition {
    /// Keeps `kept` (deduplicated, sorted); the rest is linear.
    pub fn new(n: usize, kept: &[usize]) -> Self {
        let mut k = kept.to_vec();
        k.sort_unstable();
        k.dedup();
        let linear = (0..n).filter(|d| k.binary_search(d).is_err()).collect();
        Partition { kept: k, linear }
    }

    /// Keeps everything.
    pub fn full(n: usize) -> Self {
        Partition {
            kept: (0..n).collect(),
            linear: Vec::new(),
        }
    }
}

/// The condensed dynamic stiffness of one harmonic at the exponent λ (λ = i·w
/// for a harmonic of frequency w; λ = σ + i·w with a growth rate σ, see
/// [`super::amplitude_control`]) and its derivative with respect to λ, plus what
/// recovery needs. Z(λ) = K + λ²M + λD, so Z(i·w) = K − w²M + i·wD (eq. 19).
pub struct CondensedHarmonic {
    /// Z̃ (n_N × n_N).
    pub z: Mat<c64>,
    /// dZ̃/dλ.
    pub dz: Mat<c64>,
    /// Z_LL⁻¹ Z_LN (n_L × n_N): c_L = Z_LL⁻¹F_L − S c_N.
    pub s: Mat<c64>,
    /// Z_LL⁻¹ F_L (n_L), zero for a harmonic without load.
    pub zf: Vec<c64>,
    /// Condensed load F̃ (n_N).
    pub f: Vec<c64>,
}

/// Z̃(λ) for the partition; `load` is the complex load of this harmonic on all
/// dofs (only the static harmonic carries F_out).
pub fn condensed_harmonic(
    sys: &SecondOrderSystem,
    part: &Partition,
    lambda: c64,
    load: Option<&[f64]>,
) -> CondensedHarmonic {
    let (kn, ln) = (&part.kept, &part.linear);
    let l2 = lambda * lambda;
    let zmat = |r: &[usize], c: &[usize]| -> Mat<c64> {
        Mat::from_fn(r.len(), c.len(), |i, j| {
            let (a, b) = (r[i], c[j]);
            l2 * sys.m[(a, b)] + lambda * sys.d[(a, b)] + sys.k[(a, b)]
        })
    };
    let dzmat = |r: &[usize], c: &[usize]| -> Mat<c64> {
        Mat::from_fn(r.len(), c.len(), |i, j| {
            let (a, b) = (r[i], c[j]);
            lambda * (2.0 * sys.m[(a, b)]) + sys.d[(a, b)]
        })
    };
    let f_n: Vec<c64> = kn
        .iter()
        .map(|&d| c64::new(load.map_or(0.0, |l| l[d]), 0.0))
        .collect();
    if ln.is_empty() {
        return CondensedHarmonic {
            z: zmat(kn, kn),
            dz: dzmat(kn, kn),
            s: Mat::zeros(0, kn.len()),
            zf: Vec::new(),
            f: f_n,
        };
    }
    let zll = zmat(ln, ln);
    let lu = zll.partial_piv_lu();
    let zln = zmat(ln, kn);
    let znl = zmat(kn, ln);
    let s = lu.solve(&zln);
    // T = Z_NL Z_LL⁻¹ = (Z_LL⁻ᵀ Z_NLᵀ)ᵀ.
    let t = zll
        .transpose()
        .partial_piv_lu()
        .solve(znl.transpose())
        .transpose()
        .to_owned();
    let z = zmat(kn, kn) - &znl * &s;
    let dz = dzmat(kn, kn) - dzmat(kn, ln) * &s - &t * dzmat(ln, kn) + &t * dzmat(ln, ln) * &s;
    let (zf, f) = match load {
        Some(l) => {
            let fl = Mat::from_fn(ln.len(), 1, |i, _| c64::new(l[ln[i]], 0.0));
            let x = lu.solve(&fl);
            let zf: Vec<c64> = (0..ln.len()).map(|i| x[(i, 0)]).collect();
            let tf = &znl * &x;
            (zf, (0..kn.len()).map(|i| f_n[i] - tf[(i, 0)]).collect())
        }
        None => (vec![c64::new(0.0, 0.0); ln.len()], f_n),
    };
    CondensedHarmonic { z, dz, s, zf, f }
}
