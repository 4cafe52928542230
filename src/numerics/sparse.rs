//! Sparse LU solves of a square system whose sparsity pattern is fixed at construction.
//!
//! The symbolic analysis (fill-reducing ordering, elimination structure) is done once; each
//! [`SparseLu::solve`] refactorizes numerically with faer's sparse LU (partial pivoting).
use faer::MatMut;
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{Argsort, Pair, SparseColMat, SymbolicSparseColMat};
use thiserror::Error;

/// Failure of a sparse factorization or solve.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SolveError {
    #[error("sparse pattern rejected: {0}")]
    Pattern(String),
    #[error("LU factorization failed: {0}")]
    Factorization(String),
    #[error("linear solve produced a non-finite value (singular or ill-conditioned system)")]
    NonFinite,
}

/// A reusable sparse LU for one sparsity pattern given as (row, col) entries (duplicates add).
pub struct SparseLu {
    n: usize,
    symbolic: SymbolicSparseColMat<usize>,
    argsort: Argsort<usize>,
    lu_symbolic: SymbolicLu<usize>,
}

impl SparseLu {
    /// Analyses the pattern of an `n × n` matrix; `entries` fixes the order of the values later
    /// passed to [`SparseLu::solve`].
    pub fn new(n: usize, entries: &[(usize, usize)]) -> Result<Self, SolveError> {
        let pairs: Vec<Pair<usize, usize>> = entries
            .iter()
            .map(|&(row, col)| Pair { row, col })
            .collect();
        let (symbolic, argsort) = SymbolicSparseColMat::try_new_from_indices(n, n, &pairs)
            .map_err(|e| SolveError::Pattern(format!("{e:?}")))?;
        let lu_symbolic = SymbolicLu::try_new(symbolic.as_ref())
            .map_err(|e| SolveError::Pattern(format!("{e:?}")))?;
        Ok(Self {
            n,
            symbolic,
            argsort,
            lu_symbolic,
        })
    }

    /// Solves A x = b in place (`rhs` holds b on entry, x on exit); `values[k]` belongs to
    /// `entries[k]` of [`SparseLu::new`].
    pub fn solve(&self, values: &[f64], rhs: &mut [f64]) -> Result<(), SolveError> {
        self.factor(values)?.solve(rhs, 1)
    }

    /// The numeric factorization of the matrix with `values`, kept for repeated solves.
    pub fn factor(&self, values: &[f64]) -> Result<SparseFactor, SolveError> {
        let mat = SparseColMat::new_from_argsort(self.symbolic.clone(), &self.argsort, values)
            .map_err(|e| SolveError::Factorization(format!("{e:?}")))?;
        let lu = Lu::try_new_with_symbolic(self.lu_symbolic.clone(), mat.as_ref())
            .map_err(|e| SolveError::Factorization(format!("{e:?}")))?;
        Ok(SparseFactor { n: self.n, lu })
    }
}

/// A factored sparse matrix, for repeated solves.
pub struct SparseFactor {
    n: usize,
    lu: Lu<usize, f64>,
}

impl std::fmt::Debug for SparseFactor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "SparseFactor(n = {})", self.n)
    }
}

impl SparseFactor {
    /// Solves A X = B in place for `k` right-hand sides stored column by column in `rhs`.
    pub fn solve(&self, rhs: &mut [f64], k: usize) -> Result<(), SolveError> {
        self.lu
            .solve_in_place(MatMut::from_column_major_slice_mut(rhs, self.n, k));
        if rhs.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(SolveError::NonFinite)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_small_nonsymmetric_system_with_duplicates() {
        // A = [[4, 1, 0], [2, 5, 1], [0, 1, 3]] with the (0,0) entry split in two.
        let entries = [
            (0, 0),
            (0, 0),
            (0, 1),
            (1, 0),
            (1, 1),
            (1, 2),
            (2, 1),
            (2, 2),
        ];
        let values = [3.0, 1.0, 1.0, 2.0, 5.0, 1.0, 1.0, 3.0];
        let lu = SparseLu::new(3, &entries).unwrap();
        let x = [1.0, -2.0, 0.5];
        let mut b = [
            4.0 * x[0] + x[1],
            2.0 * x[0] + 5.0 * x[1] + x[2],
            x[1] + 3.0 * x[2],
        ];
        lu.solve(&values, &mut b).unwrap();
        for k in 0..3 {
            assert!((b[k] - x[k]).abs() < 1e-14);
        }
    }
}
