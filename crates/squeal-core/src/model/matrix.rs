//! A model matrix (M, K or D) in compressed sparse column storage: memory in
//! proportion to the stored entries, whatever the size. The dense paths
//! (the dense CEA, the harmonic balance, the time integration) take
//! [`Matrix::to_dense`] of the reduced model; the sparse CEA takes
//! [`Matrix::sparse`].

use std::ops::Index;

use faer::sparse::{SparseColMat, SparseColMatRef, Triplet};
use faer::Mat;

/// A square sparse matrix; every stored position once, columns sorted.
#[derive(Clone, Debug)]
pub struct Matrix(SparseColMat<usize, f64>);

static ZERO: f64 = 0.0;

impl Matrix {
    /// The `n` × `n` matrix of the entries (row, column, value); an entry
    /// given twice is summed. `None` when an index is out of range.
    pub fn from_entries(n: usize, entries: impl IntoIterator<Item = (usize, usize, f64)>) -> Option<Matrix> {
        let t: Vec<Triplet<usize, usize, f64>> = entries
            .into_iter()
            .map(|(i, j, v)| Triplet::new(i, j, v))
            .collect();
        if t.iter().any(|e| e.row >= n || e.col >= n) {
            return None;
        }
        SparseColMat::try_new_from_triplets(n, n, &t).ok().map(Matrix)
    }

    /// The entries of a dense square matrix other than +0.0 (a −0.0 is kept, so
    /// that a written and read model is the same bit for bit).
    pub fn from_dense(m: &Mat<f64>) -> Matrix {
        let entries = squeal_import::Triplets::from_dense(m.as_ref());
        Matrix::from_entries(m.nrows(), entries.iter()).expect("indices of a dense matrix are in range")
    }

    /// The zero `n` × `n` matrix.
    pub fn zeros(n: usize) -> Matrix {
        Matrix::from_entries(n, []).expect("no entry")
    }

    /// Rows (= columns).
    pub fn nrows(&self) -> usize {
        self.0.nrows()
    }

    /// Stored entries.
    pub fn nnz(&self) -> usize {
        self.0.compute_nnz()
    }

    /// The stored entries (row, column, value), column by column.
    pub fn entries(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        let a = self.0.as_ref();
        (0..a.ncols()).flat_map(move |j| {
            a.row_idx_of_col_raw(j)
                .iter()
                .zip(a.val_of_col(j))
                .map(move |(&i, &v)| (i, j, v))
        })
    }

    /// The matrix in faer's sparse storage.
    pub fn sparse(&self) -> SparseColMatRef<'_, usize, f64> {
        self.0.as_ref()
    }

    /// A copy in faer's sparse storage.
    pub fn to_sparse(&self) -> SparseColMat<usize, f64> {
        self.0.clone()
    }

    /// The dense matrix.
    pub fn to_dense(&self) -> Mat<f64> {
        self.0.to_dense()
    }

    /// a·self + b·other (same size).
    pub fn combine(&self, a: f64, other: &Matrix, b: f64) -> Matrix {
        let mine = self.entries().map(|(i, j, v)| (i, j, a * v));
        let theirs = other.entries().map(|(i, j, v)| (i, j, b * v));
        Matrix::from_entries(self.nrows(), mine.chain(theirs).collect::<Vec<_>>()).expect("same size")
    }
}

impl Index<(usize, usize)> for Matrix {
    type Output = f64;

    /// The value at (i, j): a binary search in column j.
    fn index(&self, (i, j): (usize, usize)) -> &f64 {
        let a = self.0.as_ref();
        let rows = a.row_idx_of_col_raw(j);
        match rows.binary_search(&i) {
            Ok(k) => &a.val_of_col(j)[k],
            Err(_) => &ZERO,
        }
    }
}

impl PartialEq for Matrix {
    /// Equal when every position holds the same value (a stored zero equals
    /// one not stored).
    fn eq(&self, other: &Matrix) -> bool {
        self.nrows() == other.nrows()
            && self.entries().all(|(i, j, v)| other[(i, j)] == v)
            && other.entries().all(|(i, j, v)| self[(i, j)] == v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_matrix_keeps_its_entries_and_reads_zero_elsewhere() {
        let m = Matrix::from_entries(3, [(0, 0, 2.0), (2, 1, -1.5), (2, 1, 0.5), (1, 2, -0.0)]).unwrap();
        assert_eq!(m[(0, 0)], 2.0);
        assert_eq!(m[(2, 1)], -1.0, "duplicates are summed");
        assert_eq!(m[(1, 1)], 0.0);
        assert!(m[(1, 2)].is_sign_negative());
        let d = m.to_dense();
        assert_eq!(Matrix::from_dense(&d), m);
        assert!(Matrix::from_entries(2, [(2, 0, 1.0)]).is_none());
        let c = m.combine(2.0, &Matrix::from_entries(3, [(1, 1, 1.0)]).unwrap(), 3.0);
        assert_eq!((c[(0, 0)], c[(1, 1)], c[(2, 1)]), (4.0, 3.0, -2.0));
        assert_ne!(c, m);
    }
}
