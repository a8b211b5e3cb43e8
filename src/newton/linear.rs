//! Sparse direct solution of the tangent system (faer's supernodal sparse LU with
//! partial pivoting: the tangent with effects and follower loads is not symmetric).
//!
//! The symbolic structure and its fill-reducing ordering are computed once per solve
//! ([`SparseSolver::new`]); each iteration only refactorises the values.

use faer::MatMut;
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{Argsort, Pair, SparseColMat, SymbolicSparseColMat};

use crate::error::{Result, ShellError};

/// A reusable sparse LU of matrices with one fixed pattern.
pub struct SparseSolver {
    ndof: usize,
    symbolic: SymbolicSparseColMat<usize>,
    argsort: Argsort<usize>,
    lu_symbolic: SymbolicLu<usize>,
    /// Nonzeros of the assembled matrix (duplicates summed).
    pub nnz: usize,
}

/// A factorised tangent.
pub struct Factor {
    lu: Lu<usize, f64>,
    ndof: usize,
}

fn faer_error(what: &str, e: impl std::fmt::Debug) -> ShellError {
    ShellError::NoTangent {
        what: format!("the sparse factorisation ({what}: {e:?})"),
    }
}

impl SparseSolver {
    /// Symbolic analysis of the pattern `entries` (global `(row, col)` of every value,
    /// duplicates allowed and summed) of an `ndof × ndof` matrix.
    pub fn new(ndof: usize, entries: &[(usize, usize)]) -> Result<Self> {
        let pairs: Vec<Pair<usize, usize>> = entries
            .iter()
            .map(|&(row, col)| Pair { row, col })
            .collect();
        let (symbolic, argsort) = SymbolicSparseColMat::try_new_from_indices(ndof, ndof, &pairs)
            .map_err(|e| faer_error("pattern", e))?;
        let lu_symbolic =
            SymbolicLu::try_new(symbolic.as_ref()).map_err(|e| faer_error("symbolic LU", e))?;
        let nnz = symbolic.compute_nnz();
        Ok(Self {
            ndof,
            symbolic,
            argsort,
            lu_symbolic,
            nnz,
        })
    }

    /// Factorise the matrix with `values` (in the order of the `entries` given to
    /// [`Self::new`]).
    pub fn factor(&self, values: &[f64]) -> Result<Factor> {
        let mat = SparseColMat::new_from_argsort(self.symbolic.clone(), &self.argsort, values)
            .map_err(|e| faer_error("values", e))?;
        let lu = Lu::try_new_with_symbolic(self.lu_symbolic.clone(), mat.as_ref())
            .map_err(|e| faer_error("numeric LU", e))?;
        Ok(Factor {
            lu,
            ndof: self.ndof,
        })
    }
}

impl Factor {
    /// Solve `K x = b` in place (`b` becomes `x`).
    pub fn solve(&self, b: &mut [f64]) {
        let m = MatMut::from_column_major_slice_mut(b, self.ndof, 1);
        self.lu.solve_in_place(m);
    }
}

/// `y = K v` for the matrix given by `entries` and `values`.
pub fn matvec(entries: &[(usize, usize)], values: &[f64], v: &[f64], y: &mut [f64]) {
    y.iter_mut().for_each(|c| *c = 0.0);
    for (&(r, c), &k) in entries.iter().zip(values) {
        y[r] += k * v[c];
    }
}
