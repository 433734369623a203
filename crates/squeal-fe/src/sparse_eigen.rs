//! Lowest modes of the sparse symmetric generalized eigenproblem `K x = λ M x`.
//!
//! `K` (stiffness) is symmetric positive semi-definite or definite, `M` (mass)
//! is symmetric positive definite; both are given in *full* storage (both
//! triangles) as [`SparseColMat`]s.  The entry point is [`lowest_modes`]
//! (defaults) or [`lowest_modes_with`] (explicit [`LanczosOptions`]).
//!
//! # Method
//!
//! Shift-invert **block Lanczos** in the `M` inner product with full
//! ("twice is enough") reorthogonalization and thick restart:
//!
//! 1. `A = K − σM` is assembled once and factored once with faer's sparse
//!    supernodal Cholesky `LLᵀ` (AMD ordering).  If `A` is not positive
//!    definite (the shift lies above the lowest eigenvalue) the factorization
//!    falls back to faer's sparse LU with partial pivoting; the Lanczos
//!    iteration is unchanged because `S = A⁻¹M` stays self-adjoint in the `M`
//!    inner product.
//! 2. The operator `S x = A⁻¹ M x` is applied to blocks of `b` vectors
//!    (multi right-hand-side triangular solves are much cheaper per column
//!    than single solves, and a block of size `b` resolves eigenvalues of
//!    multiplicity up to `b` — e.g. the six rigid-body modes of a free body,
//!    or the mode pairs of a cyclically symmetric disc — deterministically,
//!    not by round-off).  The start block is `S` applied to a fixed LCG
//!    pseudo-random block, so results are reproducible and the basis lies in
//!    the range of `S`.
//! 3. Every new block is orthogonalized against the whole basis with two
//!    classical Gram–Schmidt passes in the `M` inner product (a third one if
//!    the second pass still removed more than half of the vector), then
//!    `M`-orthonormalized inside the block.  `P = M Q` is stored next to the
//!    basis `Q`, so each basis vector costs exactly one sparse `M` product.
//!    Rank deficiency (invariant subspace / breakdown) is handled by
//!    replacing the deficient column with `S` applied to a fresh random
//!    vector orthogonalized against the basis (zero coupling coefficient).
//! 4. After each block step the projected matrix `H = Qᵀ M S Q` (block
//!    tridiagonal, or arrow-plus-tridiagonal after a restart) is solved
//!    densely; the Ritz residual of `(θ, y)` is `‖B s_last‖`, and a Ritz
//!    value is accepted when it is below `tol · |θ|`.  Eigenvalues are
//!    recovered as `λ = σ + 1/θ`.
//! 5. If the basis reaches `max_dim` columns before the wanted Ritz values
//!    converged, a thick restart keeps the best Ritz vectors plus the
//!    residual block.  The number of restarts is bounded, so the routine
//!    never hangs: it returns [`EigenError::NotConverged`] instead.
//!
//! Very small problems (where the Krylov basis would span a large part of the
//! space anyway) are solved densely.
//!
//! `K` and `M` are assumed symmetric (not checked); `M`'s diagonal must be
//! positive.  A singular `K − σM` (σ on an eigenvalue, e.g. σ = 0 with
//! rigid-body modes) ends in [`EigenError::Breakdown`] or
//! [`EigenError::Factorization`], never in silent garbage.
//!
//! # Performance (2-core AMD EPYC VM, release build, 50 modes, defaults)
//!
//! | problem                                   | n      | nnz(L) | factor | iterations | solves |
//! |-------------------------------------------|--------|--------|--------|------------|--------|
//! | 27-point Q1 cube 37³, Dirichlet           | 50 653 | 42.6 M | 4.4 s  | 9.2 s      | 294    |
//! | free-free hex8 elastic plate 41×41×11 × 3 | 55 473 | 53.6 M | 5.4 s  | 7.8 s      | 210    |
//!
//! The iteration time is dominated by the multi-RHS triangular solves
//! (memory bound on the factor) and the Gram–Schmidt products.
//!
//! ## Why not `faer::matrix_free::eigen::partial_self_adjoint_eigen`?
//!
//! faer's Krylov–Schur routine works in the Euclidean inner product only
//! (the generalized problem would need the `L⁻¹ M L⁻ᵀ` splitting with access
//! to the raw factor and its permutation), it is single-vector (multiple
//! eigenvalues such as rigid-body modes are found only through round-off),
//! its convergence test is absolute rather than relative to `θ`, and its
//! reorthogonalization loop `loop { … converged[i] = r.abs() < f·‖v‖ }` never
//! terminates when the new Lanczos vector is exactly zero (invariant
//! subspace), which is one way to make it "not return in minutes"; it also
//! `panic!()`s when `max_dim ≥ n`.  The own
//! implementation below has bounded work, block handling of multiplicities,
//! explicit breakdown handling and relative residuals.

use std::fmt;
use std::ops::Range;
use std::time::Instant;

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::linalg::evd::{self_adjoint_evd, self_adjoint_evd_scratch, ComputeEigenvectors};
use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::{solve_lower_triangular_in_place, solve_upper_triangular_in_place};
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::linalg::lu::{factorize_symbolic_lu, LuRef, LuSymbolicParams, NumericLu, SymbolicLu};
use faer::sparse::{SparseColMat, SparseColMatRef, SymbolicSparseColMat};
use faer::{Accum, Col, Conj, Mat, MatMut, MatRef, Par, Side};

/// Result of [`lowest_modes`].
#[derive(Debug, Clone)]
pub struct SymmetricModes {
    /// Eigenvalues λ = ω² in ascending order.
    pub eigenvalues: Vec<f64>,
    /// n × count, columns M-orthonormal (xᵢᵀ M xⱼ = δᵢⱼ), sign fixed so the largest-|.| entry of each column is positive.
    pub vectors: faer::Mat<f64>,
    /// Number of operator applications (solves) used.
    pub solves: usize,
}

/// Errors of the sparse generalized eigensolver.
#[derive(Debug, Clone, PartialEq)]
pub enum EigenError {
    /// Inconsistent or invalid input (dimensions, `count`, non-finite shift, options).
    InvalidInput(String),
    /// The mass matrix is not positive definite (non-positive diagonal entry or failed dense Cholesky).
    MassNotPositiveDefinite,
    /// `K − σM` could not be factored, or is numerically singular (shift on an eigenvalue).
    Factorization(String),
    /// The Krylov basis could not be extended (the operator's range is exhausted).
    Breakdown {
        /// Basis size at which the breakdown happened.
        basis: usize,
    },
    /// The wanted Ritz values did not converge within the iteration bounds.
    NotConverged {
        /// Number of wanted eigenvalues.
        wanted: usize,
        /// Number of wanted eigenvalues converged when giving up.
        converged: usize,
        /// Operator applications spent.
        solves: usize,
    },
    /// The dense symmetric eigensolver did not converge.
    DenseEigen,
}

impl fmt::Display for EigenError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidInput(msg) => write!(f, "invalid eigenproblem input: {msg}"),
            Self::MassNotPositiveDefinite => write!(f, "mass matrix is not positive definite"),
            Self::Factorization(msg) => write!(f, "factorization of K - shift*M failed: {msg}"),
            Self::Breakdown { basis } => write!(
                f,
                "Lanczos breakdown: could not extend the Krylov basis beyond {basis} vectors \
                 (K - shift*M numerically singular? e.g. shift = 0 with rigid-body modes)"
            ),
            Self::NotConverged {
                wanted,
                converged,
                solves,
            } => write!(
                f,
                "Lanczos did not converge: {converged} of {wanted} eigenvalues after {solves} solves"
            ),
            Self::DenseEigen => write!(f, "dense symmetric eigensolver did not converge"),
        }
    }
}

impl std::error::Error for EigenError {}

/// Tuning parameters of the shift-invert block Lanczos iteration.
#[derive(Debug, Clone, PartialEq)]
pub struct LanczosOptions {
    /// Block size `b` (≥ 1).  Eigenvalues of multiplicity up to `b` are
    /// resolved without relying on round-off.
    pub block_size: usize,
    /// Relative Ritz residual tolerance: accept `θ` when `‖S y − θ y‖_M ≤ tol·|θ|`.
    pub tol: f64,
    /// Maximum basis size before a thick restart; `None` picks
    /// `max(2·count + 20, count + 40, count + 3·b)` (with `b` the block size).
    pub max_dim: Option<usize>,
    /// Maximum number of thick restarts before giving up.
    pub max_restarts: usize,
    /// Problems with `n ≤ dense_below` (or too small for the Krylov basis)
    /// are solved with the dense generalized eigensolver.
    pub dense_below: usize,
    /// Parallelism for everything (factorization, solves, dense kernels).
    ///
    /// `None` (default): only the numeric factorization is parallel (faer's
    /// global setting), and only when more than two hardware threads are
    /// available.  Measured on the 2-core test machine with `Par::rayon`:
    /// factorization 1.5× slower, multi-RHS supernodal triangular solves
    /// 2.5× slower, and the tall-skinny Gram–Schmidt products `PᵀW`
    /// (55 000 × 120 by 55 000 × 6) 25× slower than sequential.
    pub par: Option<Par>,
}

impl Default for LanczosOptions {
    fn default() -> Self {
        Self {
            block_size: 6,
            tol: 1e-10,
            max_dim: None,
            max_restarts: 50,
            dense_below: 200,
            par: None,
        }
    }
}

/// The `count` lowest eigenpairs of `K x = λ M x` by shift-invert block
/// Lanczos around `shift` (σ), with default [`LanczosOptions`].
///
/// `k` and `m` must be symmetric and stored with both triangles.  Use
/// `shift < 0` below the lowest eigenvalue (e.g. `−(2π·10 Hz)²` for
/// structures with rigid-body modes, λ = 0).  A shift above the lowest
/// eigenvalue is handled through a sparse LU factorization (this relies on
/// `K` being positive semi-definite to certify that no eigenvalue below the
/// converged ones was missed).
pub fn lowest_modes(
    k: faer::sparse::SparseColMatRef<'_, usize, f64>,
    m: faer::sparse::SparseColMatRef<'_, usize, f64>,
    count: usize,
    shift: f64,
) -> Result<SymmetricModes, EigenError> {
    lowest_modes_with(k, m, count, shift, &LanczosOptions::default())
}

/// Like [`lowest_modes`], with explicit iteration options.
pub fn lowest_modes_with(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    count: usize,
    shift: f64,
    opts: &LanczosOptions,
) -> Result<SymmetricModes, EigenError> {
    run(k, m, count, shift, opts, &mut Stats::default())
}

/// Internal timing / iteration statistics (used by the speed probe).
#[derive(Debug, Default, Clone)]
struct Stats {
    assemble_s: f64,
    factor_s: f64,
    solve_s: f64,
    orth_s: f64,
    ritz_s: f64,
    total_s: f64,
    restarts: usize,
    dim: usize,
    lu: bool,
    extra_passes: usize,
    redos: usize,
    replacements: usize,
}

fn run(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    count: usize,
    shift: f64,
    opts: &LanczosOptions,
    stats: &mut Stats,
) -> Result<SymmetricModes, EigenError> {
    let start = Instant::now();
    let n = k.nrows();
    if k.ncols() != n || m.nrows() != n || m.ncols() != n {
        return Err(EigenError::InvalidInput(format!(
            "K is {}x{}, M is {}x{}; both must be square of equal size",
            k.nrows(),
            k.ncols(),
            m.nrows(),
            m.ncols()
        )));
    }
    if count > n {
        return Err(EigenError::InvalidInput(format!(
            "{count} modes requested from a problem with {n} dofs"
        )));
    }
    if !shift.is_finite() {
        return Err(EigenError::InvalidInput(format!("shift {shift} is not finite")));
    }
    if opts.block_size == 0 || opts.tol.is_nan() || opts.tol <= 0.0 {
        return Err(EigenError::InvalidInput(format!(
            "block_size must be >= 1 and tol > 0, got {} and {}",
            opts.block_size, opts.tol
        )));
    }
    if count == 0 {
        return Ok(SymmetricModes {
            eigenvalues: Vec::new(),
            vectors: Mat::zeros(n, 0),
            solves: 0,
        });
    }
    let mass = SymSparse::new(m);
    if !mass.all_finite() || !SymSparse::new(k).all_finite() {
        return Err(EigenError::InvalidInput("non-finite matrix entry".into()));
    }
    mass.check_positive_diagonal()?;

    let b = opts.block_size.min(n);
    let max_dim = opts
        .max_dim
        .unwrap_or_else(|| (2 * count + 20).max(count + 40))
        .max(count + 3 * b);
    if n <= opts.dense_below || max_dim + 2 * b >= n {
        return dense_modes(k, m, count);
    }

    let (factor_par, par, solve_par) = match opts.par {
        Some(p) => (p, p, p),
        None => {
            let hw = std::thread::available_parallelism().map(|t| t.get()).unwrap_or(1);
            let p = if hw > 2 {
                faer::get_global_parallelism()
            } else {
                Par::Seq
            };
            (p, Par::Seq, Par::Seq)
        }
    };
    let t = Instant::now();
    let a = shifted_matrix(k, m, shift);
    stats.assemble_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let factor = Factor::new(a.as_ref(), factor_par)?;
    stats.factor_s = t.elapsed().as_secs_f64();
    stats.lu = !factor.is_definite();
    drop(a);
    let op = ShiftInvert {
        factor,
        mass,
        par,
        solve_par,
    };
    let params = LanczosParams {
        count,
        shift,
        b,
        max_dim,
        tol: opts.tol,
        max_restarts: opts.max_restarts,
    };
    let res = block_lanczos(&op, &params, stats);
    stats.total_s = start.elapsed().as_secs_f64();
    res
}

/// All eigenvalues (ascending) of the dense symmetric-definite pencil
/// `K x = λ M x`, via the Cholesky factor `M = LLᵀ` and a symmetric
/// eigensolver of `L⁻¹ K L⁻ᵀ`.  Only the lower triangles are read.
pub fn dense_reference(k: MatRef<'_, f64>, m: MatRef<'_, f64>) -> Result<Vec<f64>, EigenError> {
    let (vals, _) = dense_generalized(k, m, false)?;
    Ok(vals)
}

// ---------------------------------------------------------------------------
// dense path
// ---------------------------------------------------------------------------

/// Dense generalized eigenproblem; returns ascending eigenvalues and, if
/// requested, the M-orthonormal eigenvectors.
fn dense_generalized(
    k: MatRef<'_, f64>,
    m: MatRef<'_, f64>,
    vectors: bool,
) -> Result<(Vec<f64>, Option<Mat<f64>>), EigenError> {
    let n = k.nrows();
    if k.ncols() != n || m.nrows() != n || m.ncols() != n {
        return Err(EigenError::InvalidInput(format!(
            "K is {}x{}, M is {}x{}; both must be square of equal size",
            k.nrows(),
            k.ncols(),
            m.nrows(),
            m.ncols()
        )));
    }
    let par = faer::get_global_parallelism();
    let llt = m
        .llt(Side::Lower)
        .map_err(|_| EigenError::MassNotPositiveDefinite)?;
    let l = llt.L();
    // C = L⁻¹ K L⁻ᵀ, built from the lower triangle of K.
    let mut c = Mat::<f64>::zeros(n, n);
    for j in 0..n {
        for i in j..n {
            c[(i, j)] = k[(i, j)];
            c[(j, i)] = k[(i, j)];
        }
    }
    solve_lower_triangular_in_place(l, c.as_mut(), par);
    let mut c = c.transpose().to_owned();
    solve_lower_triangular_in_place(l, c.as_mut(), par);
    // The scale-safe symmetric solver of crate::dense_eigen (faer's needs
    // unit-sized entries, and C's are ~ω²).
    if !vectors {
        let vals =
            squeal_core::dense_eigen::symmetric_eigenvalues(c.as_ref()).ok_or(EigenError::DenseEigen)?;
        return Ok((vals, None));
    }
    let (vals, mut x) =
        squeal_core::dense_eigen::symmetric_eigen(c.as_ref()).ok_or(EigenError::DenseEigen)?;
    solve_upper_triangular_in_place(l.transpose(), x.as_mut(), par);
    let vecs = Some(x);
    Ok((vals, vecs))
}

fn dense_modes(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    count: usize,
) -> Result<SymmetricModes, EigenError> {
    let kd = k.to_dense();
    let md = m.to_dense();
    let (vals, vecs) = dense_generalized(kd.as_ref(), md.as_ref(), true)?;
    let all = vecs.ok_or(EigenError::DenseEigen)?;
    let mut vectors = all.as_ref().subcols(0, count).to_owned();
    fix_signs(vectors.as_mut());
    Ok(SymmetricModes {
        eigenvalues: vals[..count].to_vec(),
        vectors,
        solves: 0,
    })
}

/// Flip each column so that its largest-magnitude entry is positive.
fn fix_signs(mut x: MatMut<'_, f64>) {
    for j in 0..x.ncols() {
        let mut col = x.rb_mut().col_mut(j);
        let mut best = 0.0f64;
        let mut sign = 1.0;
        for i in 0..col.nrows() {
            let v = col[i];
            if v.abs() > best {
                best = v.abs();
                sign = v.signum();
            }
        }
        if sign < 0.0 {
            for i in 0..col.nrows() {
                col[i] = -col[i];
            }
        }
    }
}

// ---------------------------------------------------------------------------
// sparse helpers
// ---------------------------------------------------------------------------

/// A symmetric sparse matrix in full CSC storage, applied as a gather
/// (`y_j = Σ_i a_ij x_i`, valid because `A = Aᵀ`).
struct SymSparse<'a> {
    n: usize,
    col_ptr: &'a [usize],
    col_nnz: Option<&'a [usize]>,
    row_idx: &'a [usize],
    val: &'a [f64],
}

impl<'a> SymSparse<'a> {
    fn new(a: SparseColMatRef<'a, usize, f64>) -> Self {
        let sym = a.symbolic();
        Self {
            n: a.ncols(),
            col_ptr: sym.col_ptr(),
            col_nnz: sym.col_nnz(),
            row_idx: sym.row_idx(),
            val: a.val(),
        }
    }

    #[inline]
    fn range(&self, j: usize) -> Range<usize> {
        let start = self.col_ptr[j];
        let end = match self.col_nnz {
            Some(nnz) => start + nnz[j],
            None => self.col_ptr[j + 1],
        };
        start..end
    }

    fn all_finite(&self) -> bool {
        (0..self.n).all(|j| self.val[self.range(j)].iter().all(|v| v.is_finite()))
    }

    fn check_positive_diagonal(&self) -> Result<(), EigenError> {
        for j in 0..self.n {
            let r = self.range(j);
            let diag: f64 = self.row_idx[r.clone()]
                .iter()
                .zip(&self.val[r])
                .filter(|(i, _)| **i == j)
                .map(|(_, v)| *v)
                .sum();
            if diag.is_nan() || diag <= 0.0 {
                return Err(EigenError::MassNotPositiveDefinite);
            }
        }
        Ok(())
    }

    /// `y = A x`.
    fn apply(&self, x: &[f64], y: &mut [f64]) {
        for (j, yj) in y.iter_mut().enumerate() {
            let r = self.range(j);
            let mut acc = 0.0;
            for (&i, &v) in self.row_idx[r.clone()].iter().zip(&self.val[r]) {
                acc += v * x[i];
            }
            *yj = acc;
        }
    }

    /// `‖A‖₁` (maximum absolute column sum).
    #[cfg(test)]
    fn norm1(&self) -> f64 {
        (0..self.n)
            .map(|j| self.val[self.range(j)].iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max)
    }

    /// `Y = A X` column by column (`X`, `Y` owned, column-contiguous).
    fn apply_mat(&self, x: &Mat<f64>, y: &mut Mat<f64>) {
        for j in 0..x.ncols() {
            self.apply(x.col_as_slice(j), y.col_as_slice_mut(j));
        }
    }
}

/// `K − σM` in full storage with sorted row indices (pattern = union).
fn shifted_matrix(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    shift: f64,
) -> SparseColMat<usize, f64> {
    let n = k.ncols();
    let ks = SymSparse::new(k);
    let ms = SymSparse::new(m);
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::with_capacity(ks.row_idx.len().max(ms.row_idx.len()));
    let mut val = Vec::with_capacity(row_idx.capacity());
    let mut pos = vec![usize::MAX; n];
    let mut entries: Vec<(usize, f64)> = Vec::new();
    col_ptr.push(0);
    for j in 0..n {
        entries.clear();
        let sources = [(&ks, 1.0), (&ms, -shift)];
        for (src, scale) in sources {
            let r = src.range(j);
            for (&i, &v) in src.row_idx[r.clone()].iter().zip(&src.val[r]) {
                if pos[i] == usize::MAX {
                    pos[i] = entries.len();
                    entries.push((i, scale * v));
                } else {
                    entries[pos[i]].1 += scale * v;
                }
            }
        }
        entries.sort_unstable_by_key(|e| e.0);
        for &(i, v) in &entries {
            pos[i] = usize::MAX;
            row_idx.push(i);
            val.push(v);
        }
        col_ptr.push(row_idx.len());
    }
    let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
    SparseColMat::new(symbolic, val)
}

/// Factorization of the shifted matrix `A = K − σM`.
enum Factor {
    /// Supernodal/simplicial `LLᵀ` (A positive definite).
    Llt {
        symbolic: SymbolicCholesky<usize>,
        values: Vec<f64>,
    },
    /// Sparse LU with partial pivoting (A indefinite).
    Lu {
        symbolic: SymbolicLu<usize>,
        numeric: NumericLu<usize, f64>,
    },
}

impl Factor {
    fn new(a: SparseColMatRef<'_, usize, f64>, par: Par) -> Result<Self, EigenError> {
        let symbolic = factorize_symbolic_cholesky(
            a.symbolic(),
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .map_err(|e| EigenError::Factorization(format!("symbolic Cholesky: {e:?}")))?;
        let mut values = Vec::new();
        values
            .try_reserve_exact(symbolic.len_val())
            .map_err(|_| EigenError::Factorization("out of memory for the Cholesky factor".into()))?;
        values.resize(symbolic.len_val(), 0.0);
        let req = symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default());
        let mut buf = MemBuffer::try_new(req)
            .map_err(|_| EigenError::Factorization("out of memory for Cholesky workspace".into()))?;
        let res = symbolic
            .factorize_numeric_llt::<f64>(
                &mut values,
                a,
                Side::Lower,
                LltRegularization::default(),
                par,
                MemStack::new(&mut buf),
                Default::default(),
            )
            .map(|_| ());
        drop(buf);
        match res {
            Ok(()) => {
                if values.iter().all(|v| v.is_finite()) {
                    Ok(Self::Llt { symbolic, values })
                } else {
                    Err(EigenError::Factorization("non-finite Cholesky factor".into()))
                }
            }
            // Non-positive pivot: the shift lies above the lowest eigenvalue.
            Err(_) => {
                drop(values);
                drop(symbolic);
                Self::new_lu(a, par)
            }
        }
    }

    fn new_lu(a: SparseColMatRef<'_, usize, f64>, par: Par) -> Result<Self, EigenError> {
        let symbolic = factorize_symbolic_lu(a.symbolic(), LuSymbolicParams::default())
            .map_err(|e| EigenError::Factorization(format!("symbolic LU: {e:?}")))?;
        let mut numeric = NumericLu::new();
        let req = symbolic.factorize_numeric_lu_scratch::<f64>(par, Default::default());
        let mut buf = MemBuffer::try_new(req)
            .map_err(|_| EigenError::Factorization("out of memory for LU workspace".into()))?;
        symbolic
            .factorize_numeric_lu::<f64>(&mut numeric, a, par, MemStack::new(&mut buf), Default::default())
            .map_err(|e| EigenError::Factorization(format!("LU (singular shifted matrix?): {e:?}")))?;
        Ok(Self::Lu { symbolic, numeric })
    }

    fn is_definite(&self) -> bool {
        matches!(self, Self::Llt { .. })
    }

    fn solve_scratch(&self, ncols: usize, par: Par) -> StackReq {
        match self {
            Self::Llt { symbolic, .. } => symbolic.solve_in_place_scratch::<f64>(ncols, par),
            Self::Lu { symbolic, .. } => symbolic.solve_in_place_scratch::<f64>(ncols, par),
        }
    }

    /// `rhs ← A⁻¹ rhs`.
    fn solve_in_place(&self, rhs: MatMut<'_, f64>, par: Par, stack: &mut MemStack) {
        match self {
            Self::Llt { symbolic, values } => {
                LltRef::new(symbolic, values).solve_in_place_with_conj(Conj::No, rhs, par, stack)
            }
            Self::Lu { symbolic, numeric } => {
                LuRef::new_unchecked(symbolic, numeric).solve_in_place_with_conj(Conj::No, rhs, par, stack)
            }
        }
    }
}

/// `S = (K − σM)⁻¹ M`, self-adjoint in the M inner product.
struct ShiftInvert<'a> {
    factor: Factor,
    mass: SymSparse<'a>,
    /// Parallelism of the dense kernels (Gram–Schmidt, Ritz problem).
    par: Par,
    /// Parallelism of the sparse triangular solves.
    solve_par: Par,
}

// ---------------------------------------------------------------------------
// block Lanczos
// ---------------------------------------------------------------------------

struct LanczosParams {
    count: usize,
    shift: f64,
    b: usize,
    max_dim: usize,
    tol: f64,
    max_restarts: usize,
}

/// Relative size below which a freshly orthogonalized vector counts as
/// linearly dependent on the basis (breakdown).
const BREAKDOWN_TOL: f64 = 1e-12;

/// Deterministic 64-bit LCG (Knuth's MMIX constants).
struct Lcg(u64);

impl Lcg {
    fn fill(&mut self, x: &mut [f64]) {
        for v in x {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            *v = ((self.0 >> 11) as f64) * (2.0 / (1u64 << 53) as f64) - 1.0;
        }
    }
}

#[inline]
fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

#[inline]
fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += alpha * xi;
    }
}

/// All preallocated storage of the iteration (no allocation in the loop).
struct Workspace {
    /// Krylov basis (M-orthonormal), `n × (max_dim + b)`.
    q: Mat<f64>,
    /// `P = M Q`.
    p: Mat<f64>,
    /// Projected matrix `H = Qᵀ M S Q` (lower triangle) plus coupling rows.
    h: Mat<f64>,
    h_scaled: Mat<f64>,
    /// Current block being orthogonalized, `n × b`.
    w: Mat<f64>,
    /// `M w`, `n × b`.
    z: Mat<f64>,
    /// Gram–Schmidt coefficients, `(max_dim + b) × b`.
    coef: Mat<f64>,
    /// Diagonal block accumulator, `b × b`.
    ablk: Mat<f64>,
    /// In-block coupling `B` (W = Q_new B), `b × b`.
    bmat: Mat<f64>,
    /// Single-vector scratch (`n × 1`) for breakdown replacement.
    r: Mat<f64>,
    /// `M r`.
    rz: Mat<f64>,
    /// Coefficients for single-vector orthogonalization.
    rcoef: Mat<f64>,
    /// Restart / extraction scratch, `n × max_dim`.
    tmp: Mat<f64>,
    /// Ritz values.
    theta: Col<f64>,
    /// Ritz vectors of `H`.
    svec: Mat<f64>,
    /// Selected Ritz vectors of `H` (restart / extraction).
    ssel: Mat<f64>,
    /// Ritz residual coefficients `C S`, `b × max_dim`.
    resid: Mat<f64>,
    /// Ritz residual norms.
    res: Vec<f64>,
    /// Ritz indices sorted by decreasing |θ|.
    order: Vec<usize>,
    ss1: Vec<f64>,
    ss2: Vec<f64>,
    nrm: Vec<f64>,
    nb: Vec<f64>,
    solve_buf: MemBuffer,
    evd_buf: MemBuffer,
    rng: Lcg,
    solves: usize,
    /// Diagnostics: third Gram–Schmidt passes, careful in-block redos,
    /// breakdown replacements.
    extra_passes: usize,
    redos: usize,
    replacements: usize,
}

impl Workspace {
    fn new(op: &ShiftInvert<'_>, b: usize, max_dim: usize) -> Result<Self, EigenError> {
        let n = op.mass.n;
        let cap = max_dim + b;
        let oom = |_| EigenError::Factorization("out of memory for Lanczos workspace".into());
        let solve_buf = MemBuffer::try_new(op.factor.solve_scratch(b, op.solve_par)).map_err(oom)?;
        let evd_buf = MemBuffer::try_new(self_adjoint_evd_scratch::<f64>(
            cap,
            ComputeEigenvectors::Yes,
            op.par,
            Default::default(),
        ))
        .map_err(oom)?;
        Ok(Self {
            q: Mat::zeros(n, cap),
            p: Mat::zeros(n, cap),
            h: Mat::zeros(cap, cap),
            h_scaled: Mat::zeros(cap, cap),
            w: Mat::zeros(n, b),
            z: Mat::zeros(n, b),
            coef: Mat::zeros(cap, b),
            ablk: Mat::zeros(b, b),
            bmat: Mat::zeros(b, b),
            r: Mat::zeros(n, 1),
            rz: Mat::zeros(n, 1),
            rcoef: Mat::zeros(cap, 1),
            tmp: Mat::zeros(n, max_dim),
            theta: Col::zeros(cap),
            svec: Mat::zeros(cap, cap),
            ssel: Mat::zeros(cap, cap),
            resid: Mat::zeros(b, cap),
            res: vec![0.0; cap],
            order: (0..cap).collect(),
            ss1: vec![0.0; b],
            ss2: vec![0.0; b],
            nrm: vec![0.0; b],
            nb: vec![0.0; b],
            solve_buf,
            evd_buf,
            rng: Lcg(0x5EED_1234_ABCD_0001),
            solves: 0,
            extra_passes: 0,
            redos: 0,
            replacements: 0,
        })
    }

    /// `w ← S w`, using `z` as scratch.
    fn apply_operator(&mut self, op: &ShiftInvert<'_>) -> Result<(), EigenError> {
        op.mass.apply_mat(&self.w, &mut self.z);
        op.factor
            .solve_in_place(self.z.as_mut(), op.solve_par, MemStack::new(&mut self.solve_buf));
        self.solves += self.z.ncols();
        self.w.copy_from(&self.z);
        check_finite(&self.w)
    }

    /// One classical Gram–Schmidt pass of all columns of `w` against
    /// `Q[:, 0..basis]` in the M inner product; coefficient squares are
    /// added to `ss`, and coefficient rows `diag` are added to `ablk`.
    fn cgs_block(&mut self, basis: usize, par: Par, diag: Option<usize>, second: bool) {
        let b = self.w.ncols();
        let mut c = self.coef.as_mut().subrows_mut(0, basis);
        matmul(
            c.rb_mut(),
            Accum::Replace,
            self.p.as_ref().subcols(0, basis).transpose(),
            self.w.as_ref(),
            1.0,
            par,
        );
        matmul(
            self.w.as_mut(),
            Accum::Add,
            self.q.as_ref().subcols(0, basis),
            c.rb(),
            -1.0,
            par,
        );
        for i in 0..b {
            let s = c.rb().col(i).squared_norm_l2();
            if second {
                self.ss2[i] += s;
            } else {
                self.ss1[i] += s;
            }
        }
        if let Some(d) = diag {
            for j in 0..b {
                for i in 0..b {
                    self.ablk[(i, j)] += c[(d + i, j)];
                }
            }
        }
    }

    /// Two CGS passes of the single vector `r` against `Q[:, 0..cols]`,
    /// returning the squared norm of the removed coefficients.  With
    /// `inblock = Some((start, i))`, the coefficients of rows `start..cols`
    /// (the already accepted columns of the current block) are added to
    /// `bmat[0..cols - start, i]`.
    fn cgs_single(&mut self, cols: usize, par: Par, inblock: Option<(usize, usize)>) -> f64 {
        let mut removed = 0.0;
        for _ in 0..2 {
            let mut c = self.rcoef.as_mut().subrows_mut(0, cols);
            matmul(
                c.rb_mut(),
                Accum::Replace,
                self.p.as_ref().subcols(0, cols).transpose(),
                self.r.as_ref(),
                1.0,
                par,
            );
            matmul(
                self.r.as_mut(),
                Accum::Add,
                self.q.as_ref().subcols(0, cols),
                c.rb(),
                -1.0,
                par,
            );
            removed += c.rb().col(0).squared_norm_l2();
            if let Some((start, i)) = inblock {
                for l in start..cols {
                    self.bmat[(l - start, i)] += c[(l, 0)];
                }
            }
        }
        removed
    }

    /// Replace basis column `basis + i` by `S·random` orthogonalized against
    /// `Q[:, 0..basis + i]` (breakdown handling).
    fn replace_column(&mut self, op: &ShiftInvert<'_>, basis: usize, i: usize) -> Result<(), EigenError> {
        let col = basis + i;
        self.replacements += 1;
        for _attempt in 0..4 {
            self.rng.fill(self.r.col_as_slice_mut(0));
            op.mass.apply(self.r.col_as_slice(0), self.rz.col_as_slice_mut(0));
            op.factor
                .solve_in_place(self.rz.as_mut(), op.solve_par, MemStack::new(&mut self.solve_buf));
            self.solves += 1;
            self.r.copy_from(&self.rz);
            check_finite(&self.r)?;
            let removed = if col > 0 {
                self.cgs_single(col, op.par, None)
            } else {
                0.0
            };
            op.mass.apply(self.r.col_as_slice(0), self.rz.col_as_slice_mut(0));
            let nrm2 = dot(self.r.col_as_slice(0), self.rz.col_as_slice(0)).max(0.0);
            let before = (removed + nrm2).sqrt();
            let nrm = nrm2.sqrt();
            if nrm > 1e-8 * before && nrm > 0.0 {
                let inv = 1.0 / nrm;
                for (d, s) in self
                    .q
                    .col_as_slice_mut(col)
                    .iter_mut()
                    .zip(self.r.col_as_slice(0))
                {
                    *d = s * inv;
                }
                for (d, s) in self
                    .p
                    .col_as_slice_mut(col)
                    .iter_mut()
                    .zip(self.rz.col_as_slice(0))
                {
                    *d = s * inv;
                }
                return Ok(());
            }
        }
        Err(EigenError::Breakdown { basis: col })
    }

    /// M-orthonormalize the block `w` against `Q[:, 0..basis]` and within
    /// itself; the result goes to `Q[:, basis..basis + b]` (and `P`), the
    /// coupling `W = Q_new B` to `bmat`, and, if `diag` is given, the
    /// coefficients of rows `diag..diag + b` to `ablk`.
    fn extend_basis(
        &mut self,
        op: &ShiftInvert<'_>,
        basis: usize,
        diag: Option<usize>,
    ) -> Result<(), EigenError> {
        let b = self.w.ncols();
        let par = op.par;
        self.bmat.fill(0.0);
        self.ablk.fill(0.0);
        self.ss1.fill(0.0);
        self.ss2.fill(0.0);
        if basis > 0 {
            self.cgs_block(basis, par, diag, false);
            self.cgs_block(basis, par, diag, true);
        }
        op.mass.apply_mat(&self.w, &mut self.z);
        for i in 0..b {
            self.nrm[i] = dot(self.w.col_as_slice(i), self.z.col_as_slice(i))
                .max(0.0)
                .sqrt();
        }
        if basis > 0 {
            // "Twice is enough" unless the second pass removed a large part.
            let again = (0..b).any(|i| self.nrm[i] < 0.5 * (self.ss2[i] + self.nrm[i] * self.nrm[i]).sqrt());
            if again {
                self.extra_passes += 1;
                self.cgs_block(basis, par, diag, true);
                op.mass.apply_mat(&self.w, &mut self.z);
                for i in 0..b {
                    self.nrm[i] = dot(self.w.col_as_slice(i), self.z.col_as_slice(i))
                        .max(0.0)
                        .sqrt();
                }
            }
        }
        for i in 0..b {
            self.nb[i] = (self.ss1[i] + self.ss2[i] + self.nrm[i] * self.nrm[i]).sqrt();
        }

        for i in 0..b {
            let col = basis + i;
            if self.nrm[i] <= BREAKDOWN_TOL * self.nb[i] {
                // Numerically zero: invariant subspace reached for this column.
                for l in 0..b {
                    self.bmat[(l, i)] = 0.0;
                }
                self.replace_column(op, basis, i)?;
                continue;
            }
            let n2 = self.nrm[i];
            // Two MGS passes against the already accepted block columns.
            for _ in 0..2 {
                for l in 0..i {
                    let c = dot(self.p.col_as_slice(basis + l), self.w.col_as_slice(i));
                    axpy(-c, self.q.col_as_slice(basis + l), self.w.col_as_slice_mut(i));
                    axpy(-c, self.p.col_as_slice(basis + l), self.z.col_as_slice_mut(i));
                    self.bmat[(l, i)] += c;
                }
            }
            let mut nrm = dot(self.w.col_as_slice(i), self.z.col_as_slice(i))
                .max(0.0)
                .sqrt();
            if i > 0 && nrm < 0.5 * n2 {
                // Heavy cancellation inside the block: redo this column
                // carefully against the whole basis with a fresh M product.
                self.redos += 1;
                self.r.col_as_slice_mut(0).copy_from_slice(self.w.col_as_slice(i));
                self.cgs_single(col, par, Some((basis, i)));
                self.w.col_as_slice_mut(i).copy_from_slice(self.r.col_as_slice(0));
                op.mass.apply(self.w.col_as_slice(i), self.z.col_as_slice_mut(i));
                nrm = dot(self.w.col_as_slice(i), self.z.col_as_slice(i))
                    .max(0.0)
                    .sqrt();
            }
            if nrm <= BREAKDOWN_TOL * self.nb[i] {
                self.bmat[(i, i)] = 0.0;
                self.replace_column(op, basis, i)?;
                continue;
            }
            self.bmat[(i, i)] = nrm;
            let inv = 1.0 / nrm;
            for (d, s) in self
                .q
                .col_as_slice_mut(col)
                .iter_mut()
                .zip(self.w.col_as_slice(i))
            {
                *d = s * inv;
            }
            for (d, s) in self
                .p
                .col_as_slice_mut(col)
                .iter_mut()
                .zip(self.z.col_as_slice(i))
            {
                *d = s * inv;
            }
        }
        Ok(())
    }

    /// Rayleigh–Ritz on `H[0..d, 0..d]`; fills `theta`, `svec`, `res` and
    /// `order` (decreasing |θ|).
    fn ritz(&mut self, d: usize, b: usize, par: Par) -> Result<(), EigenError> {
        // faer's dense symmetric eigensolver needs unit-sized entries (see
        // crate::dense_eigen): H holds 1/(λ − σ), often ~1e-8, so solve H/‖H‖.
        let h_scale = self.h.as_ref().submatrix(0, 0, d, d).norm_max();
        let h_scale = if h_scale > 0.0 && h_scale.is_finite() {
            h_scale
        } else {
            1.0
        };
        for j in 0..d {
            for i in 0..d {
                self.h_scaled[(i, j)] = self.h[(i, j)] / h_scale;
            }
        }
        self_adjoint_evd(
            self.h_scaled.as_ref().submatrix(0, 0, d, d),
            self.theta.as_mut().subrows_mut(0, d).as_diagonal_mut(),
            Some(self.svec.as_mut().submatrix_mut(0, 0, d, d)),
            par,
            MemStack::new(&mut self.evd_buf),
            Default::default(),
        )
        .map_err(|_| EigenError::DenseEigen)?;
        for j in 0..d {
            self.theta[j] *= h_scale;
        }
        let mut resid = self.resid.as_mut().subcols_mut(0, d);
        matmul(
            resid.rb_mut(),
            Accum::Replace,
            self.h.as_ref().submatrix(d, 0, b, d),
            self.svec.as_ref().submatrix(0, 0, d, d),
            1.0,
            par,
        );
        for j in 0..d {
            self.res[j] = resid.rb().col(j).norm_l2();
        }
        let theta = &self.theta;
        let order = &mut self.order[..d];
        for (i, o) in order.iter_mut().enumerate() {
            *o = i;
        }
        order.sort_unstable_by(|&x, &y| theta[y].abs().total_cmp(&theta[x].abs()).then(x.cmp(&y)));
        Ok(())
    }

    /// Copy the Ritz vectors `svec[:, sel]` (of `H[0..d, 0..d]`) into `ssel`.
    fn select(&mut self, d: usize, sel: &[usize]) {
        for (c, &s) in sel.iter().enumerate() {
            for i in 0..d {
                self.ssel[(i, c)] = self.svec[(i, s)];
            }
        }
    }
}

fn check_finite(x: &Mat<f64>) -> Result<(), EigenError> {
    for j in 0..x.ncols() {
        if !x.col_as_slice(j).iter().all(|v| v.is_finite()) {
            return Err(EigenError::Factorization(
                "solve produced non-finite values (K - shift*M numerically singular?)".into(),
            ));
        }
    }
    Ok(())
}

fn block_lanczos(
    op: &ShiftInvert<'_>,
    prm: &LanczosParams,
    stats: &mut Stats,
) -> Result<SymmetricModes, EigenError> {
    let b = prm.b;
    let count = prm.count;
    let max_dim = prm.max_dim;
    let par = op.par;
    let definite = op.factor.is_definite();
    let mut ws = Workspace::new(op, b, max_dim)?;

    // Start block: S · (deterministic pseudo-random block).
    for j in 0..b {
        ws.rng.fill(ws.w.col_as_slice_mut(j));
    }
    ws.apply_operator(op)?;
    ws.extend_basis(op, 0, None)?;

    let mut d = 0usize; // processed basis size; current block = [d, d + b)
    let mut restarts = 0usize;
    let mut best_converged = 0usize;
    loop {
        // Expand the current block: W = A⁻¹ (M Q_blk) = A⁻¹ P_blk.
        let t = Instant::now();
        ws.w.copy_from(ws.p.as_ref().subcols(d, b));
        op.factor
            .solve_in_place(ws.w.as_mut(), op.solve_par, MemStack::new(&mut ws.solve_buf));
        ws.solves += b;
        check_finite(&ws.w)?;
        stats.solve_s += t.elapsed().as_secs_f64();
        let t = Instant::now();
        ws.extend_basis(op, d + b, Some(d))?;
        stats.orth_s += t.elapsed().as_secs_f64();
        for j in 0..b {
            for i in j..b {
                ws.h[(d + i, d + j)] = 0.5 * (ws.ablk[(i, j)] + ws.ablk[(j, i)]);
            }
        }
        d += b;
        for j in 0..b {
            for i in 0..b {
                ws.h[(d + i, d - b + j)] = ws.bmat[(i, j)];
            }
        }

        let need_restart = d + b > max_dim;
        if d < count && !need_restart {
            continue;
        }
        let t = Instant::now();
        ws.ritz(d, b, par)?;
        stats.ritz_s += t.elapsed().as_secs_f64();
        stats.dim = d;

        // Longest prefix (in decreasing |θ|) of converged Ritz values.
        let mut prefix = 0usize;
        while prefix < d {
            let i = ws.order[prefix];
            if ws.theta[i] != 0.0 && ws.res[i] <= prm.tol * ws.theta[i].abs() {
                prefix += 1;
            } else {
                break;
            }
        }
        // With an indefinite shifted matrix the converged window
        // [σ − ρ, σ + ρ] must reach down to 0 (K positive semi-definite).
        let covered =
            definite || (prefix > 0 && prm.shift - 1.0 / ws.theta[ws.order[prefix - 1]].abs() <= 0.0);
        best_converged = best_converged.max(prefix.min(count));
        if prefix >= count && covered {
            stats.restarts = restarts;
            stats.extra_passes = ws.extra_passes;
            stats.redos = ws.redos;
            stats.replacements = ws.replacements;
            return extract(&mut ws, op, prm, d, prefix);
        }

        if need_restart {
            if restarts >= prm.max_restarts {
                return Err(EigenError::NotConverged {
                    wanted: count,
                    converged: best_converged,
                    solves: ws.solves,
                });
            }
            restarts += 1;
            let want = if definite { count } else { count.max(prefix + 1) };
            let keep = (want + (max_dim.saturating_sub(want)) / 2)
                .min(max_dim - b)
                .min(d);
            thick_restart(&mut ws, d, b, keep, par);
            d = keep;
        }
    }
}

/// Keep the `keep` Ritz vectors of largest |θ| plus the residual block.
fn thick_restart(ws: &mut Workspace, d: usize, b: usize, keep: usize, par: Par) {
    for c in 0..keep {
        let s = ws.order[c];
        for i in 0..d {
            ws.ssel[(i, c)] = ws.svec[(i, s)];
        }
    }
    let ssel = ws.ssel.as_ref().submatrix(0, 0, d, keep);
    // New coupling rows: C · S_keep.
    matmul(
        ws.resid.as_mut().subcols_mut(0, keep),
        Accum::Replace,
        ws.h.as_ref().submatrix(d, 0, b, d),
        ssel,
        1.0,
        par,
    );
    for basis in [&mut ws.q, &mut ws.p] {
        matmul(
            ws.tmp.as_mut().subcols_mut(0, keep),
            Accum::Replace,
            basis.as_ref().subcols(0, d),
            ssel,
            1.0,
            par,
        );
        basis
            .as_mut()
            .subcols_mut(0, keep)
            .copy_from(ws.tmp.as_ref().subcols(0, keep));
        // Move the residual block; a forward column copy is safe because
        // the destination `keep + j` always lies before the source `d + j`.
        for j in 0..b {
            let (left, right) = basis.as_mut().split_at_col_mut(d + j);
            left.col_mut(keep + j).copy_from(right.col(0));
        }
    }
    ws.h.fill(0.0);
    for c in 0..keep {
        let s = ws.order[c];
        ws.h[(c, c)] = ws.theta[s];
    }
    for j in 0..keep {
        for i in 0..b {
            ws.h[(keep + i, j)] = ws.resid[(i, j)];
        }
    }
}

/// Build the result from the converged Ritz pairs `order[0..prefix]`.
fn extract(
    ws: &mut Workspace,
    op: &ShiftInvert<'_>,
    prm: &LanczosParams,
    d: usize,
    prefix: usize,
) -> Result<SymmetricModes, EigenError> {
    let count = prm.count;
    let n = op.mass.n;
    let mut sel: Vec<usize> = ws.order[..prefix].to_vec();
    let lambda = |theta: f64| prm.shift + 1.0 / theta;
    sel.sort_by(|&x, &y| lambda(ws.theta[x]).total_cmp(&lambda(ws.theta[y])));
    sel.truncate(count);
    ws.select(d, &sel);
    let mut vectors = Mat::<f64>::zeros(n, count);
    matmul(
        vectors.as_mut(),
        Accum::Replace,
        ws.q.as_ref().subcols(0, d),
        ws.ssel.as_ref().submatrix(0, 0, d, count),
        1.0,
        op.par,
    );
    fix_signs(vectors.as_mut());
    Ok(SymmetricModes {
        eigenvalues: sel.iter().map(|&i| lambda(ws.theta[i])).collect(),
        vectors,
        solves: ws.solves,
    })
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // index-heavy finite-element test fixtures
mod tests {
    use super::*;
    use faer::sparse::Triplet;
    use std::time::Instant;

    /// Assemble a CSC matrix from triplets (duplicates are summed).
    fn csc(n: usize, trip: &[Triplet<usize, usize, f64>]) -> SparseColMat<usize, f64> {
        SparseColMat::try_new_from_triplets(n, n, trip).expect("valid triplets")
    }

    /// Scalar Q1 (multi-linear) Laplace stiffness and consistent mass on a
    /// box with `ne[d]` elements of size `h[d]` per direction, homogeneous
    /// Dirichlet boundary (boundary nodes eliminated).  2-D: 4-node quads,
    /// 3-D: 8-node hexahedra (27-point stencil).
    fn scalar_q1_box(ne: &[usize], h: &[f64]) -> (SparseColMat<usize, f64>, SparseColMat<usize, f64>) {
        let dim = ne.len();
        let nodes: Vec<usize> = ne.iter().map(|e| e + 1).collect();
        let total_nodes: usize = nodes.iter().product();
        let mut dof = vec![usize::MAX; total_nodes];
        let mut ndof = 0;
        for (g, slot) in dof.iter_mut().enumerate() {
            let mut rem = g;
            let mut interior = true;
            for d in 0..dim {
                let c = rem % nodes[d];
                rem /= nodes[d];
                interior &= c > 0 && c < ne[d];
            }
            if interior {
                *slot = ndof;
                ndof += 1;
            }
        }
        let ke = |d: usize, a: usize, b: usize| if a == b { 1.0 / h[d] } else { -1.0 / h[d] };
        let me = |d: usize, a: usize, b: usize| if a == b { h[d] / 3.0 } else { h[d] / 6.0 };
        let nloc = 1usize << dim;
        let mut kt = Vec::new();
        let mut mt = Vec::new();
        let total_el: usize = ne.iter().product();
        let mut gl = vec![0usize; nloc];
        for e in 0..total_el {
            let mut rem = e;
            let mut ec = [0usize; 3];
            for d in 0..dim {
                ec[d] = rem % ne[d];
                rem /= ne[d];
            }
            for (a, g) in gl.iter_mut().enumerate() {
                let mut idx = 0;
                let mut stride = 1;
                for d in 0..dim {
                    idx += (ec[d] + ((a >> d) & 1)) * stride;
                    stride *= nodes[d];
                }
                *g = dof[idx];
            }
            for a in 0..nloc {
                for b in 0..nloc {
                    if gl[a] == usize::MAX || gl[b] == usize::MAX {
                        continue;
                    }
                    let mut mass = 1.0;
                    let mut stiff = 0.0;
                    for d in 0..dim {
                        let (ad, bd) = ((a >> d) & 1, (b >> d) & 1);
                        mass *= me(d, ad, bd);
                        let mut t = ke(d, ad, bd);
                        for d2 in (0..dim).filter(|&d2| d2 != d) {
                            t *= me(d2, (a >> d2) & 1, (b >> d2) & 1);
                        }
                        stiff += t;
                    }
                    kt.push(Triplet::new(gl[a], gl[b], stiff));
                    mt.push(Triplet::new(gl[a], gl[b], mass));
                }
            }
        }
        (csc(ndof, &kt), csc(ndof, &mt))
    }

    /// Exact eigenvalues of [`scalar_q1_box`] (tensor products of the 1-D
    /// generalized eigenvalues), ascending.
    fn scalar_q1_exact(ne: &[usize], h: &[f64]) -> Vec<f64> {
        let mu: Vec<Vec<f64>> = ne
            .iter()
            .zip(h)
            .map(|(&e, &hd)| {
                (1..e)
                    .map(|i| {
                        let c = (i as f64 * std::f64::consts::PI / e as f64).cos();
                        6.0 / (hd * hd) * (1.0 - c) / (2.0 + c)
                    })
                    .collect()
            })
            .collect();
        let mut all = vec![0.0];
        for m in &mu {
            all = all.iter().flat_map(|a| m.iter().map(move |b| a + b)).collect();
        }
        all.sort_by(f64::total_cmp);
        all
    }

    /// Trilinear hexahedral linear elasticity (3 dofs per node), free-free
    /// box `lx × ly × lz` with `nx × ny × nz` elements; consistent mass.
    fn elastic_box(
        nel: [usize; 3],
        len: [f64; 3],
        young: f64,
        nu: f64,
        rho: f64,
    ) -> (SparseColMat<usize, f64>, SparseColMat<usize, f64>) {
        let h = [
            len[0] / nel[0] as f64,
            len[1] / nel[1] as f64,
            len[2] / nel[2] as f64,
        ];
        let lam = young * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
        let mu = young / (2.0 * (1.0 + nu));
        let mut dmat = [[0.0; 6]; 6];
        for i in 0..3 {
            for j in 0..3 {
                dmat[i][j] = lam;
            }
            dmat[i][i] = lam + 2.0 * mu;
            dmat[i + 3][i + 3] = mu;
        }
        let g = 1.0 / 3f64.sqrt();
        let det = h[0] * h[1] * h[2] / 8.0;
        let mut ke = [[0.0; 24]; 24];
        let mut me = [[0.0; 8]; 8];
        for gp in 0..8 {
            let xi = [
                if gp & 1 == 0 { -g } else { g },
                if gp & 2 == 0 { -g } else { g },
                if gp & 4 == 0 { -g } else { g },
            ];
            let mut nval = [0.0; 8];
            let mut dn = [[0.0; 3]; 8];
            for a in 0..8 {
                let s = [
                    if a & 1 == 0 { -1.0 } else { 1.0 },
                    if a & 2 == 0 { -1.0 } else { 1.0 },
                    if a & 4 == 0 { -1.0 } else { 1.0 },
                ];
                let f = [1.0 + s[0] * xi[0], 1.0 + s[1] * xi[1], 1.0 + s[2] * xi[2]];
                nval[a] = f[0] * f[1] * f[2] / 8.0;
                dn[a][0] = s[0] * f[1] * f[2] / 8.0 * 2.0 / h[0];
                dn[a][1] = f[0] * s[1] * f[2] / 8.0 * 2.0 / h[1];
                dn[a][2] = f[0] * f[1] * s[2] / 8.0 * 2.0 / h[2];
            }
            let mut bm = [[0.0; 24]; 6];
            for a in 0..8 {
                let (x, y, z) = (dn[a][0], dn[a][1], dn[a][2]);
                bm[0][3 * a] = x;
                bm[1][3 * a + 1] = y;
                bm[2][3 * a + 2] = z;
                bm[3][3 * a] = y;
                bm[3][3 * a + 1] = x;
                bm[4][3 * a + 1] = z;
                bm[4][3 * a + 2] = y;
                bm[5][3 * a] = z;
                bm[5][3 * a + 2] = x;
            }
            let mut db = [[0.0; 24]; 6];
            for i in 0..6 {
                for j in 0..24 {
                    db[i][j] = (0..6).map(|l| dmat[i][l] * bm[l][j]).sum();
                }
            }
            for i in 0..24 {
                for j in 0..24 {
                    ke[i][j] += det * (0..6).map(|l| bm[l][i] * db[l][j]).sum::<f64>();
                }
            }
            for a in 0..8 {
                for b in 0..8 {
                    me[a][b] += det * rho * nval[a] * nval[b];
                }
            }
        }
        let nn = [nel[0] + 1, nel[1] + 1, nel[2] + 1];
        let ndof = 3 * nn[0] * nn[1] * nn[2];
        let mut kt = Vec::with_capacity(nel[0] * nel[1] * nel[2] * 576);
        let mut mt = Vec::with_capacity(nel[0] * nel[1] * nel[2] * 192);
        for ez in 0..nel[2] {
            for ey in 0..nel[1] {
                for ex in 0..nel[0] {
                    let node = |a: usize| {
                        (ex + (a & 1)) + nn[0] * ((ey + ((a >> 1) & 1)) + nn[1] * (ez + ((a >> 2) & 1)))
                    };
                    for a in 0..8 {
                        for b in 0..8 {
                            let (na, nb) = (node(a), node(b));
                            for i in 0..3 {
                                for j in 0..3 {
                                    kt.push(Triplet::new(3 * na + i, 3 * nb + j, ke[3 * a + i][3 * b + j]));
                                }
                                mt.push(Triplet::new(3 * na + i, 3 * nb + i, me[a][b]));
                            }
                        }
                    }
                }
            }
        }
        (csc(ndof, &kt), csc(ndof, &mt))
    }

    fn matvec(a: SparseColMatRef<'_, usize, f64>, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; x.len()];
        SymSparse::new(a).apply(x, &mut y);
        y
    }

    fn norm(x: &[f64]) -> f64 {
        dot(x, x).sqrt()
    }

    /// Relative residuals and the M-orthonormality defect of `modes`.
    ///
    /// Elastic modes: `‖Kx − λMx‖ / ‖Kx‖`.  Rigid-body modes (|λ| ≤ 1e-8·|λ_max|,
    /// where `Kx ≈ 0` makes that ratio meaningless) use the normwise
    /// backward error `‖Kx − λMx‖ / ((‖K‖₁ + |λ|‖M‖₁)‖x‖)`.
    fn quality(
        k: SparseColMatRef<'_, usize, f64>,
        m: SparseColMatRef<'_, usize, f64>,
        modes: &SymmetricModes,
    ) -> (Vec<f64>, f64) {
        let count = modes.eigenvalues.len();
        let x = &modes.vectors;
        let (ks, ms) = (SymSparse::new(k), SymSparse::new(m));
        let (knorm, mnorm) = (ks.norm1(), ms.norm1());
        let top = modes.eigenvalues.iter().fold(0.0f64, |a, l| a.max(l.abs()));
        let mx: Vec<Vec<f64>> = (0..count).map(|j| matvec(m, x.col_as_slice(j))).collect();
        let mut worst_orth = 0.0f64;
        for i in 0..count {
            for (j, mxj) in mx.iter().enumerate() {
                let g = dot(x.col_as_slice(i), mxj) - if i == j { 1.0 } else { 0.0 };
                worst_orth = worst_orth.max(g.abs());
            }
        }
        let res = (0..count)
            .map(|j| {
                let xj = x.col_as_slice(j);
                let kx = matvec(k, xj);
                let lam = modes.eigenvalues[j];
                let r: Vec<f64> = kx.iter().zip(&mx[j]).map(|(a, b)| a - lam * b).collect();
                let denom = if lam.abs() <= 1e-8 * top {
                    (knorm + lam.abs() * mnorm) * norm(xj)
                } else {
                    norm(&kx)
                };
                norm(&r) / denom
            })
            .collect();
        (res, worst_orth)
    }

    /// Check eigenvalues against `reference`, M-orthonormality, residuals
    /// and the sign convention.  Returns the worst relative residual.
    fn check_modes(
        k: SparseColMatRef<'_, usize, f64>,
        m: SparseColMatRef<'_, usize, f64>,
        modes: &SymmetricModes,
        reference: &[f64],
        shift: f64,
    ) -> f64 {
        let count = reference.len();
        assert_eq!(modes.eigenvalues.len(), count);
        assert_eq!(modes.vectors.ncols(), count);
        for (i, (&l, &r)) in modes.eigenvalues.iter().zip(reference).enumerate() {
            // Zero (rigid-body) eigenvalues are compared on the scale of the shift.
            let scale = r.abs().max(shift.abs()).max(1e-300);
            assert!(
                (l - r).abs() <= 1e-9 * scale,
                "eigenvalue {i}: got {l:e}, reference {r:e}, rel err {:e}",
                (l - r).abs() / scale
            );
        }
        assert!(
            modes.eigenvalues.windows(2).all(|w| w[0] <= w[1]),
            "not ascending"
        );
        let (res, orth) = quality(k, m, modes);
        assert!(orth < 1e-10, "M-orthonormality violated: {orth:e}");
        for (j, &r) in res.iter().enumerate() {
            assert!(r < 1e-8, "mode {j}: residual {r:e}");
            let xj = modes.vectors.col_as_slice(j);
            let big = xj
                .iter()
                .copied()
                .fold(0.0f64, |acc, v| if v.abs() > acc.abs() { v } else { acc });
            assert!(big > 0.0, "sign convention violated for mode {j}");
        }
        res.iter().copied().fold(0.0, f64::max)
    }

    #[test]
    fn laplacian_2d_matches_dense_and_exact() {
        let (ne, h) = ([18, 22], [1.0 / 18.0, 1.3 / 22.0]);
        let (k, m) = scalar_q1_box(&ne, &h);
        assert_eq!(k.nrows(), 17 * 21);
        let dense = dense_reference(k.to_dense().as_ref(), m.to_dense().as_ref()).unwrap();
        let exact = scalar_q1_exact(&ne, &h);
        for (d, e) in dense.iter().zip(&exact).take(40) {
            assert!((d - e).abs() <= 1e-10 * e, "dense reference {d} vs exact {e}");
        }
        let modes = lowest_modes(k.as_ref(), m.as_ref(), 20, 0.0).unwrap();
        assert!(modes.solves > 0, "expected the Lanczos path");
        let res = check_modes(k.as_ref(), m.as_ref(), &modes, &dense[..20], 0.0);
        eprintln!(
            "2-D Laplacian n={} solves={} worst residual {res:e}",
            k.nrows(),
            modes.solves
        );
    }

    #[test]
    fn laplacian_1d_with_negative_shift() {
        let (ne, h) = ([400], [1.0 / 400.0]);
        let (k, m) = scalar_q1_box(&ne, &h);
        let exact = scalar_q1_exact(&ne, &h);
        let modes = lowest_modes(k.as_ref(), m.as_ref(), 20, -5.0).unwrap();
        check_modes(k.as_ref(), m.as_ref(), &modes, &exact[..20], -5.0);
    }

    type Problem = (SparseColMat<usize, f64>, SparseColMat<usize, f64>, Vec<f64>);

    /// Free-free elastic block (360 dofs, 6 rigid-body modes) with its dense
    /// reference spectrum, computed once for all tests.
    fn free_block() -> &'static Problem {
        static CELL: std::sync::OnceLock<Problem> = std::sync::OnceLock::new();
        CELL.get_or_init(|| {
            let (k, m) = elastic_box([5, 4, 3], [1.5, 1.0, 0.8], 1.0, 0.3, 1.0);
            let dense = dense_reference(k.to_dense().as_ref(), m.to_dense().as_ref()).unwrap();
            (k, m, dense)
        })
    }

    #[test]
    fn free_free_elastic_block_rigid_modes() {
        let (k, m, dense) = free_block();
        assert_eq!(k.nrows(), 360);
        let top = dense[19];
        assert!(
            dense[..6].iter().all(|l| l.abs() < 1e-10 * top),
            "6 rigid modes expected"
        );
        assert!(dense[6] > 1e-3 * top);
        let shift = -1e-3 * dense[6];
        let modes = lowest_modes(k.as_ref(), m.as_ref(), 20, shift).unwrap();
        assert!(modes.solves > 0);
        let res = check_modes(k.as_ref(), m.as_ref(), &modes, &dense[..20], shift);
        eprintln!("free-free block: solves={} worst residual {res:e}", modes.solves);
        let zeros = modes.eigenvalues.iter().filter(|l| l.abs() < 1e-8 * top).count();
        assert_eq!(zeros, 6);
    }

    /// A block smaller than the rigid-mode multiplicity (3 < 6) still finds
    /// all six (through round-off amplification), and a tiny basis forces
    /// several thick restarts.
    #[test]
    fn small_block_with_restarts() {
        let (k, m, dense) = free_block();
        let shift = -1e-3 * dense[6];
        let opts = LanczosOptions {
            block_size: 3,
            max_dim: Some(35),
            ..LanczosOptions::default()
        };
        let modes = lowest_modes_with(k.as_ref(), m.as_ref(), 20, shift, &opts).unwrap();
        check_modes(k.as_ref(), m.as_ref(), &modes, &dense[..20], shift);
        eprintln!("restarted run: solves={}", modes.solves);
    }

    #[test]
    fn single_vector_lanczos() {
        let (ne, h) = ([24, 30], [1.0 / 24.0, 1.3 / 30.0]);
        let (k, m) = scalar_q1_box(&ne, &h);
        let exact = scalar_q1_exact(&ne, &h);
        let opts = LanczosOptions {
            block_size: 1,
            ..LanczosOptions::default()
        };
        let modes = lowest_modes_with(k.as_ref(), m.as_ref(), 20, 0.0, &opts).unwrap();
        check_modes(k.as_ref(), m.as_ref(), &modes, &exact[..20], 0.0);
    }

    #[test]
    fn zero_shift_with_rigid_modes() {
        // K is singular: whatever the factorization does, the result must be
        // either correct or a clean error — never garbage or a hang.
        let (k, m, dense) = free_block();
        match lowest_modes(k.as_ref(), m.as_ref(), 20, 0.0) {
            Ok(modes) => {
                eprintln!("zero shift: ok, λ[0..7] = {:?}", &modes.eigenvalues[..7]);
                let (res, orth) = quality(k.as_ref(), m.as_ref(), &modes);
                for (l, r) in modes.eigenvalues.iter().zip(dense.iter()).skip(6) {
                    assert!((l - r).abs() <= 1e-9 * r);
                }
                assert!(orth < 1e-8 && res.iter().all(|&r| r < 1e-8), "{orth:e} {res:?}");
            }
            Err(e) => eprintln!("zero shift: {e}"),
        }
    }

    /// Rank-deficient blocks: a column inside the basis span and a column
    /// duplicating a block-mate are both replaced, the basis stays
    /// M-orthonormal and `W = Q_old C + Q_new B` still holds.
    #[test]
    fn breakdown_column_is_replaced() {
        let (k, m) = scalar_q1_box(&[18, 22], &[1.0 / 18.0, 1.3 / 22.0]);
        let n = k.nrows();
        let a = shifted_matrix(k.as_ref(), m.as_ref(), 0.0);
        let op = ShiftInvert {
            factor: Factor::new(a.as_ref(), Par::Seq).unwrap(),
            mass: SymSparse::new(m.as_ref()),
            par: Par::Seq,
            solve_par: Par::Seq,
        };
        let b = 3;
        let mut ws = Workspace::new(&op, b, 30).unwrap();
        for j in 0..b {
            ws.rng.fill(ws.w.col_as_slice_mut(j));
        }
        ws.apply_operator(&op).unwrap();
        ws.extend_basis(&op, 0, None).unwrap();
        assert_eq!(ws.replacements, 0);
        // Column 0 in span(Q_old), column 2 = column 1.
        let mut w0 = Mat::<f64>::zeros(n, b);
        for i in 0..n {
            w0[(i, 0)] = ws.q[(i, 0)] - 2.0 * ws.q[(i, 2)];
        }
        Lcg(7).fill(w0.col_as_slice_mut(1));
        let dup = w0.col_as_slice(1).to_vec();
        w0.col_as_slice_mut(2).copy_from_slice(&dup);
        ws.w.copy_from(&w0);
        ws.extend_basis(&op, b, Some(0)).unwrap();
        assert_eq!(ws.replacements, 2);
        let q = ws.q.as_ref().subcols(0, 2 * b);
        let p = ws.p.as_ref().subcols(0, 2 * b);
        let gram = q.transpose() * p;
        for i in 0..2 * b {
            for j in 0..2 * b {
                let e = gram[(i, j)] - if i == j { 1.0 } else { 0.0 };
                assert!(e.abs() < 1e-12, "gram[{i},{j}] off by {e:e}");
            }
        }
        // P really is M Q.
        for j in 0..2 * b {
            let mq = matvec(m.as_ref(), ws.q.col_as_slice(j));
            let err: f64 = mq
                .iter()
                .zip(ws.p.col_as_slice(j))
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-12 * norm(&mq));
        }
        let c = p.subcols(0, b).transpose() * &w0;
        let recon = q.subcols(0, b) * &c + q.subcols(b, b) * &ws.bmat;
        let err = (&recon - &w0).norm_l2() / w0.norm_l2();
        assert!(err < 1e-10, "W reconstruction error {err:e}");
        assert_eq!(ws.bmat[(0, 0)], 0.0);
        assert_eq!(ws.bmat[(2, 2)], 0.0);
    }

    #[test]
    fn repeated_eigenvalues_square_2d() {
        let (ne, h) = ([26, 26], [1.0 / 26.0, 1.0 / 26.0]);
        let (k, m) = scalar_q1_box(&ne, &h);
        let exact = scalar_q1_exact(&ne, &h);
        // The square has exact pairs λ_ij = λ_ji.
        let pairs = exact[..20]
            .windows(2)
            .filter(|w| (w[1] - w[0]).abs() < 1e-12 * w[1])
            .count();
        assert!(pairs >= 7, "test problem should have pairs, found {pairs}");
        let modes = lowest_modes(k.as_ref(), m.as_ref(), 20, 0.0).unwrap();
        check_modes(k.as_ref(), m.as_ref(), &modes, &exact[..20], 0.0);
    }

    #[test]
    fn repeated_eigenvalues_cube_3d() {
        // Multiplicities 1, 3 and 6 (λ_ijk with all permutations).
        let (ne, h) = ([8, 8, 8], [0.125, 0.125, 0.125]);
        let (k, m) = scalar_q1_box(&ne, &h);
        let exact = scalar_q1_exact(&ne, &h);
        let modes = lowest_modes(k.as_ref(), m.as_ref(), 20, 0.0).unwrap();
        check_modes(k.as_ref(), m.as_ref(), &modes, &exact[..20], 0.0);
    }

    #[test]
    fn shift_above_lowest_eigenvalue_uses_lu() {
        let (ne, h) = ([24, 30], [1.0 / 24.0, 1.3 / 30.0]);
        let (k, m) = scalar_q1_box(&ne, &h);
        let exact = scalar_q1_exact(&ne, &h);
        let shift = 0.5 * (exact[2] + exact[3]);
        let a = shifted_matrix(k.as_ref(), m.as_ref(), shift);
        let factor = Factor::new(a.as_ref(), faer::get_global_parallelism()).unwrap();
        assert!(!factor.is_definite());
        let modes = lowest_modes(k.as_ref(), m.as_ref(), 20, shift).unwrap();
        check_modes(k.as_ref(), m.as_ref(), &modes, &exact[..20], shift);
        // A shift well inside the wanted range: all eigenvalues within
        // |λ − σ| ≤ σ must converge before the lowest ones are certified.
        let shift = 0.5 * (exact[10] + exact[11]);
        let modes = lowest_modes(k.as_ref(), m.as_ref(), 5, shift).unwrap();
        check_modes(k.as_ref(), m.as_ref(), &modes, &exact[..5], shift);
    }

    #[test]
    fn small_problems_and_errors() {
        let (k, m) = scalar_q1_box(&[12, 9], &[1.0 / 12.0, 1.0 / 9.0]);
        let exact = scalar_q1_exact(&[12, 9], &[1.0 / 12.0, 1.0 / 9.0]);
        let modes = lowest_modes(k.as_ref(), m.as_ref(), 5, 0.0).unwrap();
        assert_eq!(modes.solves, 0, "dense path expected");
        check_modes(k.as_ref(), m.as_ref(), &modes, &exact[..5], 0.0);

        let empty = lowest_modes(k.as_ref(), m.as_ref(), 0, 0.0).unwrap();
        assert!(empty.eigenvalues.is_empty());
        assert!(matches!(
            lowest_modes(k.as_ref(), m.as_ref(), k.nrows() + 1, 0.0),
            Err(EigenError::InvalidInput(_))
        ));
        let (k2, _) = scalar_q1_box(&[10, 9], &[0.1, 0.1]);
        assert!(matches!(
            lowest_modes(k2.as_ref(), m.as_ref(), 3, 0.0),
            Err(EigenError::InvalidInput(_))
        ));
        assert!(matches!(
            lowest_modes(k.as_ref(), m.as_ref(), 3, f64::NAN),
            Err(EigenError::InvalidInput(_))
        ));
        // Bounded work: an unreachable tolerance fails instead of hanging.
        let (k3, m3) = scalar_q1_box(&[24, 30], &[1.0 / 24.0, 1.3 / 30.0]);
        let opts = LanczosOptions {
            tol: 1e-300,
            max_restarts: 3,
            ..LanczosOptions::default()
        };
        let err = lowest_modes_with(k3.as_ref(), m3.as_ref(), 20, 0.0, &opts).unwrap_err();
        assert!(matches!(err, EigenError::NotConverged { .. }), "{err}");
        // Negative mass diagonal.
        let neg = csc(
            3,
            &[
                Triplet::new(0, 0, -1.0),
                Triplet::new(1, 1, 1.0),
                Triplet::new(2, 2, 1.0),
            ],
        );
        let id = csc(
            3,
            &[
                Triplet::new(0, 0, 1.0),
                Triplet::new(1, 1, 1.0),
                Triplet::new(2, 2, 1.0),
            ],
        );
        assert_eq!(
            lowest_modes(id.as_ref(), neg.as_ref(), 1, 0.0).unwrap_err(),
            EigenError::MassNotPositiveDefinite
        );
    }

    #[test]
    fn deterministic() {
        let (k, m, _) = free_block();
        let a = lowest_modes(k.as_ref(), m.as_ref(), 20, -1e-4).unwrap();
        let b = lowest_modes(k.as_ref(), m.as_ref(), 20, -1e-4).unwrap();
        assert_eq!(a.solves, b.solves);
        assert_eq!(a.eigenvalues, b.eigenvalues);
    }

    fn probe(
        name: &str,
        k: &SparseColMat<usize, f64>,
        m: &SparseColMat<usize, f64>,
        count: usize,
        shift: f64,
    ) -> SymmetricModes {
        let mut stats = Stats::default();
        let opts = LanczosOptions::default();
        let modes = run(k.as_ref(), m.as_ref(), count, shift, &opts, &mut stats).unwrap();
        eprintln!(
            "{name}: n={} nnz(K)={} | b={} tol={:e}\n  assemble {:.2} s, factorization {:.2} s, solves {:.2} s, orthogonalization {:.2} s, \
             Ritz {:.2} s | total {:.2} s (iterations {:.2} s) | solves={} restarts={} final dim={} lu={}",
            k.nrows(),
            k.val().len(),
            opts.block_size,
            opts.tol,
            stats.assemble_s,
            stats.factor_s,
            stats.solve_s,
            stats.orth_s,
            stats.ritz_s,
            stats.total_s,
            stats.total_s - stats.factor_s - stats.assemble_s,
            modes.solves,
            stats.restarts,
            stats.dim,
            stats.lu
        );
        let (res, orth) = quality(k.as_ref(), m.as_ref(), &modes);
        let (worst, at) = res
            .iter()
            .enumerate()
            .fold((0.0f64, 0usize), |a, (j, &r)| if r > a.0 { (r, j) } else { a });
        eprintln!(
            "  extra GS passes {}, in-block redos {}, breakdown replacements {}",
            stats.extra_passes, stats.redos, stats.replacements
        );
        eprintln!(
            "  λ[0..8] = {:?}\n  λ[{}] = {:e}; worst relative residual {worst:e} (mode {at}); \
             max |XᵀMX − I| = {orth:e}",
            &modes.eigenvalues[..8],
            count - 1,
            modes.eigenvalues[count - 1],
        );
        assert!(worst < 1e-8 && orth < 1e-10);
        modes
    }

    /// `cargo test --release -- --ignored --nocapture`
    #[test]
    #[ignore]
    fn speed_probe_50k() {
        let which = std::env::var("PROBE_WHICH").unwrap_or_else(|_| "cube,plate".into());
        if which.contains("cube") {
            let t = Instant::now();
            let (k, m) = scalar_q1_box(&[38, 38, 38], &[1.0 / 38.0; 3]);
            eprintln!("assembly {:.2} s", t.elapsed().as_secs_f64());
            let modes = probe("27-point Q1 cube 37^3 (Dirichlet)", &k, &m, 50, 0.0);
            let exact = scalar_q1_exact(&[38, 38, 38], &[1.0 / 38.0; 3]);
            for (l, e) in modes.eigenvalues.iter().zip(&exact) {
                assert!((l - e).abs() <= 1e-9 * e, "{l} vs exact {e}");
            }
        }
        if which.contains("plate") {
            let t = Instant::now();
            let (k, m) = elastic_box([40, 40, 10], [1.0, 1.0, 0.25], 1.0, 0.3, 1.0);
            eprintln!("assembly {:.2} s", t.elapsed().as_secs_f64());
            probe("free-free elastic plate 41x41x11 nodes", &k, &m, 50, -1e-4);
        }
        if which.contains("small") {
            let (k, m) = elastic_box([20, 20, 5], [1.0, 1.0, 0.25], 1.0, 0.3, 1.0);
            probe("free-free elastic plate 21x21x6 nodes", &k, &m, 50, -1e-4);
        }
    }
}
