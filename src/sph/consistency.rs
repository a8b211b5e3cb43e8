//! Integration-consistent gradient weights: the smallest change of the corrected weights
//! that makes the discrete divergence theorem hold at interior particles (the linear patch
//! test of the symmetric force form), computed once on the reference configuration.
//!
//! With the weights `w_ij = V0_j g_ij` (in `i`'s tangent frame, `Q_i = [e1_i e2_i]`) and
//! `σ_i = Σ_j w_ij`, a constant stress `P` puts on particle `k` the force `−P e_k` with
//!
//! `e_k = Q_kᵀ Σ_{i: k ∈ N(i)} V0_i Q_i w_ik − V0_k σ_k`   \[m²\],
//!
//! the nodal quadrature of `∫ ∇φ_k dA`, which is zero in the continuum for every `k` whose
//! shape function vanishes on the boundary. A layout without point symmetry (jittered,
//! graded) leaves `e_k ≠ 0`, and the patch test fails. Because the stored energy
//! `Π = Σ_i V0_i Ψ(A_i, D_i, d_i)` is built from the weights, *any* change of the weights
//! keeps the force its exact variation and the stiffness symmetric; this module finds the
//! change `c_ij` of least norm `Σ_ij |c_ij|² / μ_ij`, `μ_ij = V0_j W_ij / h_i²`, that
//!
//! * keeps every reproducing condition of row `i`: `Σ_j c_ij p_kᵀ(ξ_ij) = 0` for the
//!   linear monomials `p = (ξ1, ξ2)/h` (all rows) and the quadratic ones
//!   `(ξ1², ξ1ξ2, ξ2²)/h²` (the rows with second-order weights), so that
//!   `Σ_j ξ_ij ⊗ w_ij = I` (and the quadratic exactness) is untouched;
//! * makes `e_k = 0` at every interior particle `k`.
//!
//! Interior means: not a boundary particle and no boundary particle among its neighbours
//! (a boundary particle's row contains `k`, so `φ_k ≠ 0` on the boundary and `e_k` is the
//! boundary integral `∮ φ_k ν ds`, not zero). Boundary particles are those with an angular
//! gap of more than [`BOUNDARY_GAP`] between consecutive neighbours (edges, corners, cut
//! faces), constrained particles, and particles with mirror neighbours; their `e_k` is left
//! free, which is consistent since `Σ_k e_k = 0` for any weights.
//!
//! With `Π_i` the `μ`-orthogonal projector on the null space of row `i`'s reproducing
//! conditions and `D` the linear map `c ↦ (e_k)_{k interior}`, the solution is
//! `c = Π μ Dᵀ λ` with `(D Π μ Dᵀ) λ = −e⁰`, a sparse symmetric positive (semi-)definite
//! system of two unknowns per interior particle, solved by Jacobi-preconditioned conjugate
//! gradients (no matrix is formed). Where `e⁰` is already zero to round-off (point-
//! symmetric layouts: the library's generators) the weights are left bit-for-bit.

use nalgebra::{SMatrix, SVector, Vector2, Vector3};

use crate::error::{Result, ShellError};

type M5 = SMatrix<f64, 5, 5>;
type V5 = SVector<f64, 5>;

/// Angular gap \[rad\] between consecutive neighbour directions above which a particle is a
/// boundary particle: 2π/3 (an edge has π, a square corner 3π/2; the interior of a 25 %
/// jittered layout at `h/dp = 1.3` stays below π/3).
pub const BOUNDARY_GAP: f64 = 2.0 * std::f64::consts::FRAC_PI_3;

/// Relative tolerance of the conjugate-gradient solve: the interior residual
/// `max_k |e_k|` after the correction over the mean magnitude of one term
/// `|V0_i w_ik|` \[-\].
pub const CONSISTENCY_TOLERANCE: f64 = 1e-11;

/// What the correction needs of each row, in the row particle's tangent frame.
pub(crate) struct Rows<'a> {
    /// CSR offsets (real particles).
    pub offsets: &'a [usize],
    /// Neighbour indices (`>= n` are mirror particles).
    pub index: &'a [u32],
    /// Tangential offsets `ξ_ij` \[m\] per pair.
    pub xi: &'a [Vector2<f64>],
    /// Kernel values `W_ij` \[1/m²\] per pair.
    pub kernel: &'a [f64],
    /// Areas `V0` \[m²\] (real particles first).
    pub areas: &'a [f64],
    /// Smoothing lengths `h_i` \[m\].
    pub smoothing: &'a [f64],
    /// Tangent frames `e1`, `e2` (real particles first).
    pub e1: &'a [Vector3<f64>],
    /// See `e1`.
    pub e2: &'a [Vector3<f64>],
    /// Per real particle: its weights are second order (quadratic exactness to keep).
    pub second_order: &'a [bool],
    /// Per real particle: a constraint holds one of its DOFs (may be empty).
    pub constrained: &'a [bool],
}

/// Outcome of [`make_consistent`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Report {
    /// Interior particles whose divergence condition was imposed.
    pub interior: usize,
    /// `max_k |e_k|` over the mean term, before.
    pub before: f64,
    /// The same after (equal to `before` if nothing was changed).
    pub after: f64,
    /// Conjugate-gradient iterations (0: nothing to correct).
    pub iterations: usize,
}

/// Per row: the `μ`-weighted moment matrix inverse of its reproducing conditions (zero-padded
/// to 5 × 5 for the linear rows), or `None` when the row is held fixed.
struct RowProjector {
    minv: Option<M5>,
}

fn basis(xi: &Vector2<f64>, h: f64, quadratic: bool) -> V5 {
    let (a, b) = (xi.x / h, xi.y / h);
    if quadratic {
        V5::new(a, b, a * a, a * b, b * b)
    } else {
        V5::new(a, b, 0.0, 0.0, 0.0)
    }
}

/// `R_kᵢ v = Q_kᵀ Q_i v`: a tangent vector of `i`'s frame expressed in `k`'s.
fn transfer(r: &Rows<'_>, k: usize, i: usize, v: &Vector2<f64>) -> Vector2<f64> {
    if k == i {
        return *v;
    }
    let g = r.e1[i] * v.x + r.e2[i] * v.y;
    Vector2::new(r.e1[k].dot(&g), r.e2[k].dot(&g))
}

/// Whether particle `i` has an angular gap above [`BOUNDARY_GAP`] among its neighbours.
fn has_gap(r: &Rows<'_>, i: usize) -> bool {
    let rg = r.offsets[i]..r.offsets[i + 1];
    if rg.len() < 3 {
        return true;
    }
    let mut ang: Vec<f64> = r.xi[rg].iter().map(|x| x.y.atan2(x.x)).collect();
    ang.sort_unstable_by(f64::total_cmp);
    let wrap = ang[0] + std::f64::consts::TAU - ang[ang.len() - 1];
    ang.windows(2).map(|w| w[1] - w[0]).fold(wrap, f64::max) > BOUNDARY_GAP
}

/// Correct `grad` (`w_ij` per pair, in the row's frame) in place; see the module docs.
///
/// A row whose reproducing conditions cannot be kept with a change (its moment matrix in
/// the `μ` norm is singular: fewer neighbours than conditions) is held fixed. Errors with
/// [`ShellError::Geometry`] when the conjugate-gradient solve does not reach
/// [`CONSISTENCY_TOLERANCE`] (conditions that the free weights cannot satisfy).
pub(crate) fn make_consistent(r: &Rows<'_>, grad: &mut [[f64; 2]]) -> Result<Report> {
    let n = r.offsets.len() - 1;
    let range = |i: usize| r.offsets[i]..r.offsets[i + 1];
    // boundary particles and the interior
    let held = |k: usize| !r.constrained.is_empty() && r.constrained[k];
    let boundary: Vec<bool> = (0..n)
        .map(|i| held(i) || r.index[range(i)].iter().any(|&j| j as usize >= n) || has_gap(r, i))
        .collect();
    let interior: Vec<bool> = (0..n)
        .map(|k| !boundary[k] && !r.index[range(k)].iter().any(|&j| boundary[j as usize]))
        .collect();
    // slot of each interior particle's two unknowns
    let mut slot = vec![usize::MAX; n];
    let mut m = 0;
    for k in 0..n {
        if interior[k] {
            slot[k] = m;
            m += 1;
        }
    }
    // metric μ_ij = V0_j W_ij / h_i² per pair (zero for mirror neighbours: not varied)
    let mu: Vec<f64> = (0..n)
        .flat_map(|i| {
            range(i).map(move |p| {
                let j = r.index[p] as usize;
                if j >= n {
                    0.0
                } else {
                    r.areas[j] * r.kernel[p] / (r.smoothing[i] * r.smoothing[i])
                }
            })
        })
        .collect();
    let projectors: Vec<RowProjector> = (0..n)
        .map(|i| {
            let q = r.second_order[i];
            let mut mm = M5::zeros();
            for p in range(i) {
                let b = basis(&r.xi[p], r.smoothing[i], q);
                mm += b * b.transpose() * mu[p];
            }
            let k = if q { 5 } else { 2 };
            let block = mm.view((0, 0), (k, k)).clone_owned();
            let minv = block.cholesky().map(|c| {
                let inv = c.inverse();
                let mut out = M5::zeros();
                out.view_mut((0, 0), (k, k)).copy_from(&inv);
                out
            });
            RowProjector { minv }
        })
        .collect();
    // the residual e_k at interior particles, and the size of one term
    let residual = |grad: &[[f64; 2]], out: &mut [Vector2<f64>]| {
        out.iter_mut().for_each(|v| *v = Vector2::zeros());
        for i in 0..n {
            for p in range(i) {
                let k = r.index[p] as usize;
                let w = Vector2::new(grad[p][0], grad[p][1]);
                if k < n && interior[k] {
                    out[slot[k]] += transfer(r, k, i, &w) * r.areas[i];
                }
                if interior[i] {
                    out[slot[i]] -= w * r.areas[i];
                }
            }
        }
    };
    let (mut terms, mut count) = (0.0, 0usize);
    for i in 0..n {
        for p in range(i) {
            terms += r.areas[i] * grad[p][0].hypot(grad[p][1]);
            count += 1;
        }
    }
    let scale = if count > 0 { terms / count as f64 } else { 1.0 };
    let max_norm = |v: &[Vector2<f64>]| v.iter().map(|x| x.norm()).fold(0.0, f64::max);
    let mut e0 = vec![Vector2::zeros(); m];
    residual(grad, &mut e0);
    let before = max_norm(&e0) / scale;
    let untouched = Report {
        interior: m,
        before,
        after: before,
        iterations: 0,
    };
    if m == 0 || before <= CONSISTENCY_TOLERANCE {
        return Ok(untouched);
    }
    // c = Π μ Dᵀ λ, per row
    let apply_adjoint = |lambda: &[Vector2<f64>], c: &mut [[f64; 2]]| {
        for i in 0..n {
            let rg = range(i);
            let pr = &projectors[i];
            let Some(minv) = pr.minv.as_ref() else {
                c[rg].iter_mut().for_each(|v| *v = [0.0; 2]);
                continue;
            };
            let q = r.second_order[i];
            let h = r.smoothing[i];
            let li = if interior[i] {
                lambda[slot[i]]
            } else {
                Vector2::zeros()
            };
            // t = μ Dᵀ λ, s = B t (one 5-vector per component)
            let (mut s0, mut s1) = (V5::zeros(), V5::zeros());
            for p in rg.clone() {
                let j = r.index[p] as usize;
                let mut y = -li;
                if j < n && interior[j] {
                    y += transfer(r, i, j, &lambda[slot[j]]);
                }
                let t = y * (r.areas[i] * mu[p]);
                c[p] = [t.x, t.y];
                let b = basis(&r.xi[p], h, q);
                s0 += b * t.x;
                s1 += b * t.y;
            }
            let (u0, u1) = (minv * s0, minv * s1);
            for p in rg {
                let b = basis(&r.xi[p], h, q);
                c[p][0] -= mu[p] * b.dot(&u0);
                c[p][1] -= mu[p] * b.dot(&u1);
            }
        }
    };
    // Jacobi preconditioner: the diagonal of D μ Dᵀ (the projector left out)
    let mut diag = vec![0.0; m];
    for i in 0..n {
        for p in range(i) {
            let k = r.index[p] as usize;
            let a2 = r.areas[i] * r.areas[i] * mu[p];
            if k < n && interior[k] {
                diag[slot[k]] += a2;
            }
            if interior[i] {
                diag[slot[i]] += a2;
            }
        }
    }
    if diag.iter().any(|&d| !(d > 0.0)) {
        return Err(ShellError::Geometry(
            "integration consistency: an interior particle has no free weight".into(),
        ));
    }
    // preconditioned conjugate gradients on S λ = −e⁰, S = D Π μ Dᵀ
    let dot = |a: &[Vector2<f64>], b: &[Vector2<f64>]| -> f64 {
        a.iter().zip(b).map(|(x, y)| x.dot(y)).sum()
    };
    let mut c = vec![[0.0; 2]; grad.len()];
    let mut lambda = vec![Vector2::zeros(); m];
    let mut res: Vec<Vector2<f64>> = e0.iter().map(|v| -v).collect();
    let mut z: Vec<Vector2<f64>> = res.iter().zip(&diag).map(|(v, d)| v / *d).collect();
    let mut dir = z.clone();
    let mut rz = dot(&res, &z);
    let mut sd = vec![Vector2::zeros(); m];
    let target = CONSISTENCY_TOLERANCE * scale;
    let max_iterations = 20 * m + 100;
    let mut iterations = 0;
    while max_norm(&res) > target {
        if iterations >= max_iterations || !rz.is_finite() {
            return Err(ShellError::Geometry(format!(
                "integration consistency: conjugate gradients stopped after {iterations} \
                 iterations at a residual of {:e} terms",
                max_norm(&res) / scale
            )));
        }
        apply_adjoint(&dir, &mut c);
        residual(&c, &mut sd);
        let curv = dot(&dir, &sd);
        if !(curv > 0.0) {
            return Err(ShellError::Geometry(
                "integration consistency: the divergence conditions are dependent".into(),
            ));
        }
        let alpha = rz / curv;
        for k in 0..m {
            lambda[k] += dir[k] * alpha;
            res[k] -= sd[k] * alpha;
            z[k] = res[k] / diag[k];
        }
        let rz_new = dot(&res, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        for k in 0..m {
            dir[k] = z[k] + dir[k] * beta;
        }
        iterations += 1;
    }
    apply_adjoint(&lambda, &mut c);
    for (g, d) in grad.iter_mut().zip(&c) {
        g[0] += d[0];
        g[1] += d[1];
    }
    let mut e1 = vec![Vector2::zeros(); m];
    residual(grad, &mut e1);
    Ok(Report {
        interior: m,
        before,
        after: max_norm(&e1) / scale,
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ring of six neighbours around particle 0 and a ring around each of them, all with
    /// zero kernel weight (every pair at the support radius): no weight may change, and the
    /// interior condition that cannot be met is a typed error, not a panic or NaN.
    #[test]
    fn conditions_without_free_weights_are_an_error() {
        // a hexagonal patch: 0 at the centre, 1..=6 around, 7..=18 outside
        let mut pts = vec![Vector2::zeros()];
        for k in 0..6 {
            let a = k as f64 * std::f64::consts::FRAC_PI_3;
            pts.push(Vector2::new(a.cos(), a.sin()));
        }
        for k in 0..12 {
            let a = k as f64 * std::f64::consts::PI / 6.0;
            let r = if k % 2 == 0 { 2.0 } else { 3f64.sqrt() };
            pts.push(Vector2::new(r * a.cos(), r * a.sin()));
        }
        let n = pts.len();
        let (mut offsets, mut index, mut xi) = (vec![0], Vec::new(), Vec::new());
        for i in 0..n {
            for j in 0..n {
                let d = pts[j] - pts[i];
                if j != i && d.norm() < 1.01 {
                    index.push(j as u32);
                    xi.push(d);
                }
            }
            offsets.push(index.len());
        }
        let kernel = vec![0.0; index.len()];
        let e1 = vec![Vector3::x(); n];
        let e2 = vec![Vector3::y(); n];
        // a deliberately inconsistent weight set: the centre's row biased along +x
        let mut grad: Vec<[f64; 2]> = xi.iter().map(|x| [x.x, x.y]).collect();
        for g in &mut grad[offsets[0]..offsets[1]] {
            g[0] += 0.3;
        }
        let rows = Rows {
            offsets: &offsets,
            index: &index,
            xi: &xi,
            kernel: &kernel,
            areas: &vec![1.0; n],
            smoothing: &vec![1.0; n],
            e1: &e1,
            e2: &e2,
            second_order: &vec![false; n],
            constrained: &[],
        };
        let before = grad.clone();
        let e = make_consistent(&rows, &mut grad).unwrap_err();
        assert!(matches!(e, ShellError::Geometry(_)), "{e}");
        assert_eq!(grad, before);
    }
}
