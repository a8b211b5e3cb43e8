//! Sparse direct solution of the tangent system.
//!
//! The tangent `K` is symmetric for the internal forces (the Hessian of the stored
//! energy) and only slightly unsymmetric with hourglass control, follower pressures and
//! moments. Each factorisation therefore first tries faer's supernodal sparse Cholesky
//! `LLᵀ` (approximate minimum degree ordering) of the symmetric part
//! `K_s = (K + Kᵀ)/2` and solves `K x = b` exactly with it as the preconditioner of
//! GMRES (restarted every 30 iterations, to a relative residual of 1e-10; one iteration
//! when `K` is symmetric). When `K_s` is not positive definite (beyond a limit point,
//! during arc-length continuation) or GMRES stalls, it falls back to faer's sparse LU
//! with partial pivoting (COLAMD ordering) of `K` itself. The symbolic analyses are
//! computed once per solve ([`SparseSolver::new`]). A factor is kept from iteration to
//! iteration as long as GMRES with it converges on the *current* exact tangent within
//! a few iterations (the Newton step stays exact; only the factorisation is saved).

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, Lu, SymbolicLlt, SymbolicLu};
use faer::sparse::{Argsort, Pair, SparseColMat, SparseColMatRef, SymbolicSparseColMat};
use faer::{MatMut, Side};

use crate::error::{Result, ShellError};

/// A reusable sparse factorisation of matrices with one fixed pattern.
pub struct SparseSolver {
    ndof: usize,
    symbolic: SymbolicSparseColMat<usize>,
    argsort: Argsort<usize>,
    lu_symbolic: Option<SymbolicLu<usize>>,
    lower: SymbolicSparseColMat<usize>,
    /// For every lower-triangle value: positions of `K(r, c)` and `K(c, r)` in `K`.
    lower_map: Vec<(usize, usize)>,
    /// Symbolic Cholesky of `lower`, computed on the first [`Self::factor`] (an
    /// iterative solve never needs it: its row structure is that of the full factor).
    llt_symbolic: Option<SymbolicLlt<usize>>,
    /// Nonzeros of the assembled matrix (duplicates summed).
    pub nnz: usize,
}

/// A factorisation used as the preconditioner of GMRES.
enum Kind {
    /// Cholesky of the symmetric part.
    Cholesky(Llt<usize, f64>),
    /// LU of `K`.
    Lu(Box<Lu<usize, f64>>),
    /// Incomplete Cholesky IC(0) of the symmetric part.
    Incomplete(IncompleteCholesky),
}

/// An IC(0) factor `L̃` on the lower-triangle pattern (CSC, the diagonal first in every
/// column), see [`SparseSolver::incomplete`].
struct IncompleteCholesky {
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
    /// The diagonal shift `α` the factorisation succeeded with.
    shift: f64,
}

impl IncompleteCholesky {
    /// IC(0) of the lower triangle `(cp, ri, sym)` (CSC, rows sorted, diagonal first).
    fn new(cp: Vec<usize>, ri: Vec<usize>, sym: Vec<f64>) -> Result<Self> {
        let n = cp.len() - 1;
        // row access: for every row j, the (column k < j, value position) of L̃_jk
        let mut row_count = vec![0usize; n + 1];
        for c in 0..n {
            for &r in &ri[cp[c] + 1..cp[c + 1]] {
                row_count[r + 1] += 1;
            }
        }
        for j in 0..n {
            row_count[j + 1] += row_count[j];
        }
        let mut fill = row_count.clone();
        let mut row_entries = vec![(0u32, 0usize); row_count[n]];
        for c in 0..n {
            for (p, &r) in ri.iter().enumerate().take(cp[c + 1]).skip(cp[c] + 1) {
                row_entries[fill[r]] = (c as u32, p);
                fill[r] += 1;
            }
        }
        let diag: Vec<f64> = (0..n).map(|c| sym[cp[c]]).collect();
        let mut mark = vec![usize::MAX; n];
        let mut w = vec![0.0; n];
        let mut values = vec![0.0; sym.len()];
        let mut shift = 0.0;
        'attempt: loop {
            for j in 0..n {
                let (a, b) = (cp[j], cp[j + 1]);
                if ri[a] != j {
                    return Err(faer_error(
                        "incomplete Cholesky",
                        "a column without its diagonal",
                    ));
                }
                for p in a..b {
                    mark[ri[p]] = j;
                    w[ri[p]] = sym[p];
                }
                w[j] += shift * diag[j].abs();
                for &(k, pjk) in &row_entries[row_count[j]..row_count[j + 1]] {
                    let ljk = values[pjk];
                    if ljk == 0.0 {
                        continue;
                    }
                    // rows i >= j of column k: they start at L̃_jk (rows sorted)
                    for q in pjk..cp[k as usize + 1] {
                        let i = ri[q];
                        if mark[i] == j {
                            w[i] -= ljk * values[q];
                        }
                    }
                }
                let d = w[j];
                if d <= 1e-14 * diag[j].abs() || !d.is_finite() {
                    shift = if shift == 0.0 { 1e-4 } else { shift * 10.0 };
                    if shift > 1.0 {
                        return Err(faer_error(
                            "incomplete Cholesky",
                            format!("non-positive pivot at DOF {j} with the largest shift"),
                        ));
                    }
                    mark.iter_mut().for_each(|m| *m = usize::MAX);
                    continue 'attempt;
                }
                let ljj = d.sqrt();
                values[a] = ljj;
                for p in a + 1..b {
                    values[p] = w[ri[p]] / ljj;
                }
            }
            break;
        }
        Ok(Self {
            col_ptr: cp,
            row_idx: ri,
            values,
            shift,
        })
    }

    /// `v ← (L̃ L̃ᵀ)⁻¹ v`: forward then backward substitution, column-oriented.
    fn solve_in_place(&self, v: &mut [f64]) {
        let (cp, ri, lv) = (&self.col_ptr, &self.row_idx, &self.values);
        let n = cp.len() - 1;
        for j in 0..n {
            let yj = v[j] / lv[cp[j]];
            v[j] = yj;
            for p in cp[j] + 1..cp[j + 1] {
                v[ri[p]] -= lv[p] * yj;
            }
        }
        for j in (0..n).rev() {
            let mut s = v[j];
            for p in cp[j] + 1..cp[j + 1] {
                s -= lv[p] * v[ri[p]];
            }
            v[j] = s / lv[cp[j]];
        }
    }
}

/// A factorised tangent (possibly of an earlier iteration: it preconditions GMRES on the
/// current one).
pub struct Factor {
    kind: Kind,
    ndof: usize,
}

/// An assembled tangent matrix (CSC, duplicates summed).
pub struct Tangent {
    k: SparseColMat<usize, f64>,
}

fn faer_error(what: &str, e: impl std::fmt::Debug) -> ShellError {
    ShellError::NoTangent {
        what: format!("the sparse factorisation ({what}: {e:?})"),
    }
}

impl SparseSolver {
    /// Symbolic analysis of the pattern `entries` (global `(row, col)` of every value,
    /// duplicates allowed and summed) of an `ndof × ndof` matrix with a structurally
    /// symmetric pattern.
    pub fn new(ndof: usize, entries: &[(usize, usize)]) -> Result<Self> {
        let pairs: Vec<Pair<usize, usize>> = entries
            .iter()
            .map(|&(row, col)| Pair { row, col })
            .collect();
        let (symbolic, argsort) = SymbolicSparseColMat::try_new_from_indices(ndof, ndof, &pairs)
            .map_err(|e| faer_error("pattern", e))?;
        let nnz = symbolic.compute_nnz();
        // lower triangle and the positions of each entry and its transpose
        let (cp, ri) = (symbolic.col_ptr(), symbolic.row_idx());
        let mut lcp = Vec::with_capacity(ndof + 1);
        let mut lri = Vec::new();
        let mut lower_map = Vec::new();
        lcp.push(0);
        for c in 0..ndof {
            for p in cp[c]..cp[c + 1] {
                let r = ri[p];
                if r >= c {
                    let col_r = &ri[cp[r]..cp[r + 1]];
                    let q = col_r
                        .binary_search(&c)
                        .map_err(|_| faer_error("pattern", "not structurally symmetric"))?;
                    lri.push(r);
                    lower_map.push((p, cp[r] + q));
                }
            }
            lcp.push(lri.len());
        }
        let lower = SymbolicSparseColMat::new_checked(ndof, ndof, lcp, None, lri);
        Ok(Self {
            ndof,
            symbolic,
            argsort,
            lu_symbolic: None,
            lower,
            lower_map,
            llt_symbolic: None,
            nnz,
        })
    }

    /// The matrix with `values` (in the order of the `entries` given to [`Self::new`]).
    pub fn matrix(&self, values: &[f64]) -> Result<Tangent> {
        let k = SparseColMat::new_from_argsort(self.symbolic.clone(), &self.argsort, values)
            .map_err(|e| faer_error("values", e))?;
        Ok(Tangent { k })
    }

    /// Factorise: Cholesky of the symmetric part if it is positive definite, else LU.
    pub fn factor(&mut self, t: &Tangent) -> Result<Factor> {
        match self.cholesky(t)? {
            Some(f) => Ok(f),
            None => self.lu(t),
        }
    }

    /// Cholesky of the symmetric part `(K + Kᵀ)/2`, or `None` if it is not positive
    /// definite.
    pub fn cholesky(&mut self, t: &Tangent) -> Result<Option<Factor>> {
        if self.llt_symbolic.is_none() {
            self.llt_symbolic = Some(
                SymbolicLlt::try_new(self.lower.as_ref(), Side::Lower)
                    .map_err(|e| faer_error("symbolic Cholesky", e))?,
            );
        }
        let sym = self.symmetric_lower(t);
        let lower = SparseColMatRef::new(self.lower.as_ref(), &sym);
        let symbolic = self.llt_symbolic.clone().expect("set above");
        Ok(Llt::try_new_with_symbolic(symbolic, lower, Side::Lower)
            .ok()
            .map(|llt| Factor {
                kind: Kind::Cholesky(llt),
                ndof: self.ndof,
            }))
    }

    /// The lower triangle of the symmetric part `(K + Kᵀ)/2`, in the order of `lower`.
    fn symmetric_lower(&self, t: &Tangent) -> Vec<f64> {
        let v = t.k.val();
        self.lower_map
            .iter()
            .map(|&(a, b)| 0.5 * (v[a] + v[b]))
            .collect()
    }

    /// Incomplete Cholesky factor without fill, IC(0), of the symmetric part of `K`:
    /// `L̃ L̃ᵀ ≈ K_s` with `L̃` on the lower triangle of `K`'s own pattern (no
    /// ordering, no symbolic factorisation: memory `≈ nnz(K)/2` values, against the
    /// complete factor's fill). Left-looking, column `j`:
    /// `L̃_ij = (K_s,ij − Σ_{k<j} L̃_ik L̃_jk) / L̃_jj` for `(i, j)` in the pattern,
    /// `L̃_jj = √(K_s,jj − Σ_{k<j} L̃_jk²)`; the updates that would fall outside the
    /// pattern are dropped. A pivot that is not positive (IC(0) of a positive definite
    /// matrix can break down) restarts the factorisation of `K_s + α diag(K_s)` with
    /// `α` = 1e-4, 1e-3, … up to 1 (Manteuffel's shift); beyond that
    /// [`ShellError::NoTangent`]. Returns the factor and the shift used.
    ///
    /// Measured (docs/quasistatic.md): thinning the pattern first (leaving out entries
    /// below `10⁻³ √|k_ii k_jj|`) raised the Krylov iterations of a clamped plate from 31
    /// to 1,410; the tangent's whole pattern is kept.
    pub fn incomplete(&self, t: &Tangent) -> Result<(Factor, f64)> {
        let sym = self.symmetric_lower(t);
        let (cp, ri) = (self.lower.col_ptr().to_vec(), self.lower.row_idx().to_vec());
        let ic = IncompleteCholesky::new(cp, ri, sym)?;
        let shift = ic.shift;
        Ok((
            Factor {
                kind: Kind::Incomplete(ic),
                ndof: self.ndof,
            },
            shift,
        ))
    }

    /// LU of `K` itself.
    pub fn lu(&mut self, t: &Tangent) -> Result<Factor> {
        if self.lu_symbolic.is_none() {
            self.lu_symbolic = Some(
                SymbolicLu::try_new(self.symbolic.as_ref())
                    .map_err(|e| faer_error("symbolic LU", e))?,
            );
        }
        let sym = self.lu_symbolic.clone().expect("set above");
        let lu = Lu::try_new_with_symbolic(sym, t.k.as_ref())
            .map_err(|e| faer_error("numeric LU", e))?;
        Ok(Factor {
            kind: Kind::Lu(Box::new(lu)),
            ndof: self.ndof,
        })
    }
}

/// `y = K v` for a CSC matrix.
fn csc_times(k: &SparseColMat<usize, f64>, v: &[f64], y: &mut [f64]) {
    y.iter_mut().for_each(|c| *c = 0.0);
    let (cp, ri, val) = (k.symbolic().col_ptr(), k.symbolic().row_idx(), k.val());
    for c in 0..v.len() {
        let vc = v[c];
        if vc != 0.0 {
            for p in cp[c]..cp[c + 1] {
                y[ri[p]] += val[p] * vc;
            }
        }
    }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|a| a * a).sum::<f64>().sqrt()
}

impl Factor {
    /// Whether the factor is a Cholesky factor of the symmetric part (else an LU).
    pub fn is_cholesky(&self) -> bool {
        matches!(self.kind, Kind::Cholesky(..))
    }

    /// Solve in place: `v` becomes `M⁻¹ v` for this factor `M`.
    pub(crate) fn apply(&self, v: &mut [f64]) {
        match &self.kind {
            Kind::Cholesky(llt) => {
                llt.solve_in_place(MatMut::from_column_major_slice_mut(v, self.ndof, 1))
            }
            Kind::Lu(lu) => lu.solve_in_place(MatMut::from_column_major_slice_mut(v, self.ndof, 1)),
            Kind::Incomplete(ic) => ic.solve_in_place(v),
        }
    }
}

/// Solve `K x = b` (`b` becomes `x`) by right-preconditioned restarted GMRES with the
/// factor `m` (of `K`, of its symmetric part, or of an earlier tangent), starting from
/// `x = M⁻¹ b`, to a relative residual of 1e-10 in at most `max_iterations` Krylov
/// iterations. Returns the iterations taken, or `None` if the tolerance was not
/// reached (then `b` holds the best iterate).
pub fn gmres(m: &Factor, t: &Tangent, b: &mut [f64], max_iterations: usize) -> Option<usize> {
    gmres_with(m, t, b, max_iterations, 30, 1e-10)
}

/// [`gmres`] restarted every `restart` iterations, to the relative residual `tol`
/// (`|b − K x| ≤ tol |b|`).
pub fn gmres_with(
    m: &Factor,
    t: &Tangent,
    b: &mut [f64],
    max_iterations: usize,
    restart: usize,
    tol: f64,
) -> Option<usize> {
    #[allow(non_snake_case)]
    let (RESTART, TOL) = (restart.max(1), tol);
    let k = &t.k;
    let n = b.len();
    let rhs = b.to_vec();
    let bn = norm(&rhs);
    if bn == 0.0 {
        return Some(0);
    }
    let mut x = rhs.clone();
    m.apply(&mut x);
    let mut r = vec![0.0; n];
    let mut kx = vec![0.0; n];
    let mut total = 0usize;
    loop {
        csc_times(k, &x, &mut kx);
        for i in 0..n {
            r[i] = rhs[i] - kx[i];
        }
        let beta = norm(&r);
        if beta <= TOL * bn {
            b.copy_from_slice(&x);
            return Some(total);
        }
        if total >= max_iterations || !beta.is_finite() {
            b.copy_from_slice(&x);
            return None;
        }
        // Arnoldi on K M⁻¹
        let mut v: Vec<Vec<f64>> = vec![r.iter().map(|a| a / beta).collect()];
        let mut z: Vec<Vec<f64>> = Vec::new();
        let mut hmat = vec![vec![0.0; RESTART]; RESTART + 1];
        let (mut cs, mut sn) = (vec![0.0; RESTART], vec![0.0; RESTART]);
        let mut g = vec![0.0; RESTART + 1];
        g[0] = beta;
        let mut used = 0;
        for j in 0..RESTART.min(max_iterations - total) {
            let mut zj = v[j].clone();
            m.apply(&mut zj);
            let mut w = vec![0.0; n];
            csc_times(k, &zj, &mut w);
            z.push(zj);
            for (i, vi) in v.iter().enumerate() {
                let hij: f64 = w.iter().zip(vi).map(|(a, b)| a * b).sum();
                hmat[i][j] = hij;
                w.iter_mut().zip(vi).for_each(|(a, b)| *a -= hij * b);
            }
            let hn = norm(&w);
            hmat[j + 1][j] = hn;
            for i in 0..j {
                let t = cs[i] * hmat[i][j] + sn[i] * hmat[i + 1][j];
                hmat[i + 1][j] = -sn[i] * hmat[i][j] + cs[i] * hmat[i + 1][j];
                hmat[i][j] = t;
            }
            let den = (hmat[j][j] * hmat[j][j] + hmat[j + 1][j] * hmat[j + 1][j]).sqrt();
            cs[j] = hmat[j][j] / den;
            sn[j] = hmat[j + 1][j] / den;
            hmat[j][j] = den;
            hmat[j + 1][j] = 0.0;
            g[j + 1] = -sn[j] * g[j];
            g[j] *= cs[j];
            used = j + 1;
            total += 1;
            if g[j + 1].abs() <= TOL * bn || hn == 0.0 {
                break;
            }
            v.push(w.iter().map(|a| a / hn).collect());
        }
        let mut y = vec![0.0; used];
        for i in (0..used).rev() {
            let s: f64 = (i + 1..used).map(|k| hmat[i][k] * y[k]).sum();
            y[i] = (g[i] - s) / hmat[i][i];
        }
        for (zi, yi) in z.iter().zip(&y) {
            x.iter_mut().zip(zi).for_each(|(a, b)| *a += yi * b);
        }
    }
}

/// `y = K v` for the matrix given by `entries` and `values`.
pub fn matvec(entries: &[(usize, usize)], values: &[f64], v: &[f64], y: &mut [f64]) {
    y.iter_mut().for_each(|c| *c = 0.0);
    for (&(r, c), &k) in entries.iter().zip(values) {
        y[r] += k * v[c];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A symmetric positive definite matrix: the 2-D five-point Laplacian of an `m × m`
    /// grid plus `s` on the diagonal, as `(row, col)` entries and values.
    fn laplacian(m: usize, s: f64) -> (usize, Vec<(usize, usize)>, Vec<f64>) {
        let n = m * m;
        let (mut e, mut v) = (Vec::new(), Vec::new());
        for a in 0..m {
            for b in 0..m {
                let i = a * m + b;
                e.push((i, i));
                v.push(4.0 + s);
                for (da, db) in [(0i64, 1i64), (1, 0), (0, -1), (-1, 0)] {
                    let (x, y) = (a as i64 + da, b as i64 + db);
                    if (0..m as i64).contains(&x) && (0..m as i64).contains(&y) {
                        e.push((i, x as usize * m + y as usize));
                        v.push(-1.0);
                    }
                }
            }
        }
        (n, e, v)
    }

    /// On a tridiagonal matrix IC(0) has no fill to drop: it is the exact Cholesky
    /// factor, and one application solves the system.
    #[test]
    fn incomplete_cholesky_is_exact_without_fill() {
        let n = 50;
        let (mut e, mut v) = (Vec::new(), Vec::new());
        for i in 0..n {
            e.push((i, i));
            v.push(2.5);
            if i + 1 < n {
                e.extend([(i, i + 1), (i + 1, i)]);
                v.extend([-1.0, -1.0]);
            }
        }
        let s = SparseSolver::new(n, &e).unwrap();
        let t = s.matrix(&v).unwrap();
        let (f, shift) = s.incomplete(&t).unwrap();
        assert_eq!(shift, 0.0);
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.3).sin()).collect();
        let mut b = vec![0.0; n];
        matvec(&e, &v, &x, &mut b);
        f.apply(&mut b);
        for (a, c) in b.iter().zip(&x) {
            assert!((a - c).abs() < 1e-12, "{a} vs {c}");
        }
    }

    /// IC(0) preconditions GMRES on the 2-D Laplacian: the solution to the tolerance in
    /// far fewer iterations than the unknowns, and the same solution as the direct
    /// factorisation.
    #[test]
    fn incomplete_cholesky_preconditions_gmres() {
        let (n, e, v) = laplacian(30, 1e-3);
        let mut s = SparseSolver::new(n, &e).unwrap();
        let t = s.matrix(&v).unwrap();
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.17).cos()).collect();
        let mut b = vec![0.0; n];
        matvec(&e, &v, &x, &mut b);
        let mut bi = b.clone();
        let (f, _) = s.incomplete(&t).unwrap();
        let k = gmres_with(&f, &t, &mut bi, 500, 60, 1e-10).expect("converges");
        assert!(k > 1 && k < 120, "{k} iterations");
        let direct = s.factor(&t).unwrap();
        let mut bd = b.clone();
        gmres(&direct, &t, &mut bd, 5).expect("direct");
        for ((a, c), d) in bi.iter().zip(&bd).zip(&x) {
            assert!((a - c).abs() < 1e-7 && (c - d).abs() < 1e-7, "{a} {c} {d}");
        }
    }

    /// A matrix that is not positive definite breaks IC(0) down at every shift up to
    /// the largest: a typed error, not a NaN factor.
    #[test]
    fn incomplete_cholesky_of_an_indefinite_matrix_is_an_error() {
        let e = vec![(0, 0), (0, 1), (1, 0), (1, 1)];
        let v = vec![1.0, 3.0, 3.0, 1.0];
        let s = SparseSolver::new(2, &e).unwrap();
        let t = s.matrix(&v).unwrap();
        assert!(matches!(
            s.incomplete(&t),
            Err(ShellError::NoTangent { .. })
        ));
    }
}
