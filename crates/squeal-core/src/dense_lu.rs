//! Dense LU with partial pivoting whose parallelism follows its size.
//!
//! faer's `PartialPivLu` factorizes with the global parallelism whatever the
//! size. Below about a thousand rows a parallel factorization costs more in
//! synchronization than it saves: `squeal bench` measures both thread counts
//! per size, and on this 2-core machine two threads take 1.3–2.7× the time of
//! one from 64 to 768 rows, 0.98× at 1000 and 0.78× at 2000 (a full-Newton
//! implicit step of the 158-dof brake took 3× longer on two threads than on
//! one with faer's LU). [`Lu::new`] therefore calls faer's kernel
//! sequentially below [`PARALLEL_FROM`] rows and with the global parallelism
//! from there on; [`Lu::with_par`] takes the choice from the caller.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::perm::PermRef;
use faer::{Mat, MatMut, MatRef, Par};

/// The size from which [`Lu::new`] factorizes in parallel.
pub const PARALLEL_FROM: usize = 1000;

/// L and U of P A = L U in one matrix, with the row permutation.
pub struct Lu {
    lu: Mat<f64>,
    fwd: Vec<usize>,
    bwd: Vec<usize>,
    par: Par,
}

/// The parallelism [`Lu::new`] uses for an `n` × `n` matrix.
pub fn par_for(n: usize) -> Par {
    if n < PARALLEL_FROM {
        Par::Seq
    } else {
        faer::get_global_parallelism()
    }
}

impl Lu {
    /// Factorizes the square `a` with the parallelism its size calls for.
    pub fn new(a: MatRef<'_, f64>) -> Self {
        Self::with_par(a, par_for(a.nrows()))
    }

    /// Factorizes the square `a` with `par`.
    pub fn with_par(a: MatRef<'_, f64>, par: Par) -> Self {
        let n = a.nrows();
        assert_eq!(n, a.ncols(), "LU of a non-square matrix");
        let mut lu = a.to_owned();
        let (mut fwd, mut bwd) = (vec![0usize; n], vec![0usize; n]);
        let mut mem = MemBuffer::new(factor::lu_in_place_scratch::<usize, f64>(
            n,
            n,
            par,
            Default::default(),
        ));
        factor::lu_in_place(
            lu.as_mut(),
            &mut fwd,
            &mut bwd,
            par,
            MemStack::new(&mut mem),
            Default::default(),
        );
        Lu { lu, fwd, bwd, par }
    }

    /// Overwrites `rhs` with A⁻¹ rhs.
    pub fn solve_in_place(&self, rhs: MatMut<'_, f64>) {
        let n = self.lu.nrows();
        // SAFETY: fwd and bwd come from faer's factorization and are mutual inverses.
        let perm = unsafe { PermRef::new_unchecked(&self.fwd, &self.bwd, n) };
        let mut mem = MemBuffer::new(solve::solve_in_place_scratch::<usize, f64>(
            n,
            rhs.ncols(),
            self.par,
        ));
        // The unit-lower and upper solves read only their own triangle, so
        // the combined factor serves as both.
        solve::solve_in_place(
            self.lu.as_ref(),
            self.lu.as_ref(),
            perm,
            rhs,
            self.par,
            MemStack::new(&mut mem),
        );
    }

    /// A⁻¹ rhs.
    pub fn solve(&self, rhs: MatRef<'_, f64>) -> Mat<f64> {
        let mut x = rhs.to_owned();
        self.solve_in_place(x.as_mut());
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_problems::SplitMix;
    use faer::linalg::solvers::Solve;

    /// The sequential and the parallel factorization solve a random system
    /// to rounding, and agree with faer's own `PartialPivLu`.
    #[test]
    fn solves_like_faer_partial_piv_lu() {
        let mut rng = SplitMix(7);
        for n in [1, 5, 40, 130] {
            let a = Mat::<f64>::from_fn(n, n, |_, _| rng.next_unit() - 0.5);
            let b = Mat::<f64>::from_fn(n, 3, |_, _| rng.next_unit() - 0.5);
            let reference = a.partial_piv_lu().solve(&b);
            for par in [Par::Seq, Par::rayon(2)] {
                let x = Lu::with_par(a.as_ref(), par).solve(b.as_ref());
                let residual = &a * &x - &b;
                let worst = residual
                    .col_iter()
                    .flat_map(|c| c.iter().copied())
                    .fold(0.0f64, |m, r| m.max(r.abs()));
                assert!(worst < 1e-10, "n = {n}: residual {worst:e}");
                let diff = (&x - &reference).norm_max() / reference.norm_max();
                assert!(diff < 1e-9, "n = {n}: differs from faer's LU by {diff:e}");
            }
        }
    }
}
