//! Integration-consistent gradient weights: the smallest change of the corrected weights
//! that makes the discrete divergence theorem hold off the boundary (the linear patch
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
//! * makes `e_k = 0` at every particle `k` off the boundary.
//!
//! That is the boundary integral `∮ φ_k ν ds` of nodal integration, in which only the
//! particles whose cells touch the boundary carry one (as in stabilised conforming nodal
//! integration): a particle off the boundary has none, however near the edge it lies.
//! Boundary particles are those with an angular gap of more than [`BOUNDARY_GAP`]
//! between consecutive neighbours (edges, corners, cut faces), constrained particles, and
//! particles on two mirror planes or more; their `e_k` is left free, which is consistent
//! since `Σ_k e_k = 0` for any weights. (The earlier releases imposed `e_k = 0` only at the
//! particles with no boundary particle among their neighbours, leaving the two rows next
//! to every edge unbalanced: docs/theory.md §2 measures the difference.) Where the free
//! weights cannot meet these conditions the correction falls back to that earlier set
//! ([`ConsistencyReport::boundary`]).
//!
//! *Mirror planes.* A model given as one part of a symmetric whole (mirror particles,
//! [`crate::sph::Ghosts`]) gets the whole model's conditions. A mirror neighbour `T(s)` of
//! row `i` stands for the image row `T(i)` holding `s`, so its term is folded onto `e_s`
//! (in the image frame) and `e_k` is the whole model's at every real particle. Beside a
//! plane both components are conditioned; on one plane only the component along it,
//! `(I − m mᵀ) e_k` (`m` the plane's normal in the particle's frame), the other being
//! balanced by the symmetry condition's reaction; a unit diagonal (scaled to the block)
//! there keeps the system definite with that multiplier zero. The weights towards mirror
//! particles are varied like the others, and row `i`'s metric is multiplied by its copies
//! in the whole model (`2^planes` of the planes it lies on), so the least-norm change is
//! the whole model's restricted to symmetric changes: the mirror model's weights are the
//! whole model's (tests/mirror.rs, to 1e-10 of the largest force).
//!
//! With `Π_i` the `μ`-orthogonal projector on the null space of row `i`'s reproducing
//! conditions and `D` the linear map `c ↦ (e_k)_{k conditioned}`, the solution is
//! `c = Π μ Dᵀ λ` with `(D Π μ Dᵀ) λ = −e⁰`, a sparse symmetric positive (semi-)definite
//! system of two unknowns per particle off the boundary (its blocks couple particles two
//! neighbour rings apart), assembled row by row and solved by faer's sparse Cholesky
//! factorisation with one step of iterative refinement. Where `e⁰` is already zero to round-off (point-
//! symmetric layouts: the library's generators) the weights are left bit-for-bit.
//!
//! The system is solved only where it has to be: the conditions imposed are those within
//! [`ACTIVE_RINGS`] neighbour hops of a conditioned particle whose `e⁰_k` exceeds the
//! tolerance, and only the rows whose whole neighbourhood lies in that region are varied,
//! so no condition outside it changes. On a generator's grid the conditions fail only
//! in a band where CSPM rows next to edges and constraints meet second-order rows, and the
//! system is the band's (a clamped 1M-particle plate: 31,552 conditions, 26 s, 2.4 GB peak;
//! the global system ran out of 24 GB); on a jittered layout it is everything.

use nalgebra::{SMatrix, SVector, Vector2, Vector3};

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{SparseColMat, Triplet};
use faer::{MatMut, Side};

use crate::error::{Result, ShellError};

type M5 = SMatrix<f64, 5, 5>;
type V5 = SVector<f64, 5>;

/// Angular gap \[rad\] between consecutive neighbour directions above which a particle is a
/// boundary particle: 2π/3 (an edge has π, a square corner 3π/2; the interior of a 25 %
/// jittered layout at `h/dp = 1.3` stays below π/3).
pub const BOUNDARY_GAP: f64 = 2.0 * std::f64::consts::FRAC_PI_3;

/// Relative tolerance of the solve: the interior residual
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
    /// Source (real particle) of every mirror particle `n + g` (empty without planes).
    pub sources: &'a [u32],
    /// Per real particle: how it lies on the mirror planes (empty without planes: every
    /// particle [`OnPlane::Off`]).
    pub planes: &'a [OnPlane],
}

/// How a real particle lies on the mirror planes, for its divergence condition (module
/// docs, mirror planes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum OnPlane {
    /// On no plane: both components of `e_k` are conditioned.
    Off,
    /// On one plane whose normal lies in the tangent plane, given as the unit vector `m_k`
    /// in the particle's frame: only the component of `e_k` along the plane,
    /// `(I − m_k m_kᵀ) e_k`, is conditioned; the one along `m_k` is balanced by the
    /// symmetry condition's reaction (and zero for symmetric weights).
    Along(Vector2<f64>),
    /// On two planes or more, or on a plane that cuts the tangent plane obliquely: both
    /// components are held by the symmetry conditions (a boundary particle). The number is
    /// the particle's copies in the full model, `2^planes`.
    Held(f64),
}

impl Rows<'_> {
    /// Whether a constraint fixes one of particle `k`'s DOFs.
    fn held(&self, k: usize) -> bool {
        !self.constrained.is_empty() && self.constrained[k]
    }
    /// The real particle a neighbour index stands for (its source for a mirror particle).
    fn real(&self, j: usize) -> usize {
        let n = self.offsets.len() - 1;
        if j < n {
            j
        } else {
            self.sources[j - n] as usize
        }
    }
    /// How real particle `k` lies on the mirror planes.
    fn plane(&self, k: usize) -> OnPlane {
        self.planes.get(k).copied().unwrap_or(OnPlane::Off)
    }
    /// The copies of real particle `k` in the full model: 1 off the planes, 2 on one.
    fn copies(&self, k: usize) -> f64 {
        match self.plane(k) {
            OnPlane::Off => 1.0,
            OnPlane::Along(_) => 2.0,
            OnPlane::Held(c) => c,
        }
    }
    /// The part of a divergence residual (or a multiplier) at particle `k` that is
    /// conditioned: all of it off the planes, the component along the plane on one.
    fn conditioned(&self, k: usize, v: Vector2<f64>) -> Vector2<f64> {
        match self.plane(k) {
            OnPlane::Along(m) => v - m * m.dot(&v),
            _ => v,
        }
    }
}

/// What the correction did, kept in [`crate::sph::Neighbours::consistency`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConsistencyReport {
    /// Particles whose divergence condition `e_k = 0` was imposed.
    pub interior: usize,
    /// Whether the conditions reach the boundary (`e_k = 0` at every particle off it, the
    /// default); `false` when the free weights could not meet them and only the particles
    /// with no boundary particle among their neighbours were conditioned (module docs).
    pub boundary: bool,
    /// `max_k |e_k|` over the conditioned particles before the correction, in units of the mean
    /// magnitude of one term `|V0_i w_ik|` \[-\].
    pub before: f64,
    /// The same after (equal to `before` if nothing was changed) \[-\].
    pub after: f64,
    /// Solves with the factorised system (0: nothing to correct; 2: with one step of
    /// iterative refinement).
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
    transfer_in(r.e1, r.e2, k, i, v)
}

/// [`transfer`] with the frames `e1`, `e2` given.
fn transfer_in(
    e1: &[Vector3<f64>],
    e2: &[Vector3<f64>],
    k: usize,
    i: usize,
    v: &Vector2<f64>,
) -> Vector2<f64> {
    if k == i {
        return *v;
    }
    let g = e1[i] * v.x + e2[i] * v.y;
    Vector2::new(e1[k].dot(&g), e2[k].dot(&g))
}

/// Whether particle `i` has an angular gap above [`BOUNDARY_GAP`] among its neighbours.
fn has_gap(r: &Rows<'_>, i: usize) -> bool {
    let rg = r.offsets[i]..r.offsets[i + 1];
    if rg.len() < 3 {
        return true;
    }
    let mut ang: Vec<f64> = r.xi[rg].iter().map(|x| x.y.atan2(x.x)).collect();
    widest_gap(&mut ang).0 > BOUNDARY_GAP
}

/// The widest gap \[rad\] between the directions `ang` (angles in a tangent plane, at
/// least one; sorted in place) and the angle of its bisector \[rad\].
pub(crate) fn widest_gap(ang: &mut [f64]) -> (f64, f64) {
    ang.sort_unstable_by(f64::total_cmp);
    let last = ang[ang.len() - 1];
    let (mut gap, mut from) = (ang[0] + std::f64::consts::TAU - last, last);
    for w in ang.windows(2) {
        if w[1] - w[0] > gap {
            (gap, from) = (w[1] - w[0], w[0]);
        }
    }
    (gap, from + 0.5 * gap)
}

/// Neighbour hops around a particle whose divergence condition fails within which the
/// conditions are imposed and the rows varied (a row is varied only if its whole
/// neighbourhood is within them, so nothing outside changes). The conditions couple
/// particles two hops apart; three hops leave every failing condition a full ring of
/// varied rows around the rows it needs. Measured against the global least-norm solution
/// (every condition, every row; with the conditions of the earlier release, before they
/// reached the boundary): the Scordelis–Lo roof's deflection on its five
/// layouts moves by 0 to 2.3e-5 relative, and the set-up of a clamped 40k-particle plate
/// (conditions failing only where CSPM rows next to the edge meet second-order ones)
/// takes 0.8 s instead of 15.7 s.
pub const ACTIVE_RINGS: usize = 3;

/// Slot of each flagged particle's two unknowns (`usize::MAX` for the others), and their count.
fn slots(flag: &[bool]) -> (Vec<usize>, usize) {
    let mut slot = vec![usize::MAX; flag.len()];
    let mut m = 0;
    for (k, &f) in flag.iter().enumerate() {
        if f {
            slot[k] = m;
            m += 1;
        }
    }
    (slot, m)
}

/// The divergence residual `e_k` at the flagged (`interior`) particles, into `out` by slot:
/// [`divergence_all`]'s, mirror terms folded onto their sources, and of it the part that
/// is conditioned ([`OnPlane`]).
fn divergence(
    r: &Rows<'_>,
    interior: &[bool],
    slot: &[usize],
    grad: &[[f64; 2]],
    out: &mut [Vector2<f64>],
) {
    let e = divergence_all(r.offsets, r.index, grad, r.areas, (r.e1, r.e2), |k| {
        r.real(k)
    });
    for (k, ek) in e.into_iter().enumerate().filter(|(k, _)| interior[*k]) {
        out[slot[k]] = r.conditioned(k, ek);
    }
}

/// Where each boundary row samples its strain (docs/theory.md §2, boundary quadrature):
/// for a second-order particle `k` with an angular gap ([`BOUNDARY_GAP`]) and no DOF
/// held by a constraint, the shift `s_k = −V0_k e_k / (3 |e_k|²)` \[m\] in `k`'s frame,
/// `None` for every other particle. A held particle samples at itself: the constraint
/// fixes its own values (a clamp its director), and a sample `h/6` inward would read
/// the slope there against the director at the particle, a spurious transverse shear
/// `κ h/6` (40 % more energy than `½ D κ²` in the clamped row of a plate bent to
/// `w = ½ κ x²`, the field of tests/held_rows.rs, which checks the unshifted row).
///
/// `e_k = Q_kᵀ Σ_i V0_i Q_i w_ik − V0_k σ_k` is the nodal quadrature of `∫ ∇φ_k dA =
/// ∮ φ_k ν ds`: at a boundary particle about `ds_k ν_k`, its share of the boundary times
/// the outward normal. Its cell then reaches `V0_k / ds_k` inward, its centroid lies at
/// `−V0_k e_k / (2 |e_k|²)`, and two thirds of that is where a sample removes the
/// `O(h²)` end error of the nodal (trapezoidal) quadrature `Σ_k V0_k ψ_k`: with
/// Euler–Maclaurin, `T − ∫ψ = (h²/12) [∂_ν ψ]` at each edge, and an edge row of weight
/// `h/2` sampled `h/6` inward takes `(h/2)(h/6) ∂_ν ψ` off it. On a straight edge of the
/// generators' grids `s = h/6` exactly; at a corner, where `e_k` is the sum of two
/// edges' shares, it is half of the two edges' shifts.
///
/// A mirror neighbour `k = T(s)` (index `>= n`, its source `s`) in row `i` stands for
/// the image row `T(i)` holding `s`: its term goes to `e_s`, in the image frame (the
/// frames are reflected with the particles), so that `e_s` is that of the full model.
pub(crate) fn boundary_shifts(r: &Rows<'_>, grad: &[[f64; 2]]) -> Vec<Option<Vector2<f64>>> {
    let n = r.offsets.len() - 1;
    let e = divergence_all(r.offsets, r.index, grad, r.areas, (r.e1, r.e2), |k| {
        r.real(k)
    });
    (0..n)
        .map(|k| {
            let e2 = e[k].norm_squared();
            (r.second_order[k] && e2 > 0.0 && has_gap(r, k) && !r.held(k))
                .then(|| -e[k] * (r.areas[k] / (3.0 * e2)))
        })
        .collect()
}

/// `e_k` of every real particle, in its own tangent frame \[m²\] (module docs): the
/// weights `grad` per pair of the CSR rows `offsets`, `index`, areas and frames real
/// particles first, mirror particles after. A mirror neighbour `k` (index `>= n`) of row
/// `i` stands for the image row `T(i)` holding its source `source(k)`, so its term goes to
/// the source, in the image frame (the frames are reflected with the particles): the
/// source's `e` is the full model's.
pub(crate) fn divergence_all(
    offsets: &[usize],
    index: &[u32],
    grad: &[[f64; 2]],
    areas: &[f64],
    (e1, e2): (&[Vector3<f64>], &[Vector3<f64>]),
    source: impl Fn(usize) -> usize,
) -> Vec<Vector2<f64>> {
    let n = offsets.len() - 1;
    let mut e = vec![Vector2::zeros(); n];
    for i in 0..n {
        let rg = offsets[i]..offsets[i + 1];
        for (&k, g) in index[rg.clone()].iter().zip(&grad[rg]) {
            let k = k as usize;
            let w = Vector2::new(g[0], g[1]);
            let target = if k < n { k } else { source(k) };
            e[target] += transfer_in(e1, e2, k, i, &w) * areas[i];
            e[i] -= w * areas[i];
        }
    }
    e
}

/// Correct `grad` (`w_ij` per pair, in the row's frame) in place; see the module docs.
///
/// A row whose reproducing conditions cannot be kept with a change (its moment matrix in
/// the `μ` norm is singular: fewer neighbours than conditions) is held fixed. Errors with
/// [`ShellError::Geometry`] when the system is singular (conditions that the free weights
/// cannot satisfy, or dependent ones, also with the earlier set alone) or the residual
/// after the solve exceeds
/// [`CONSISTENCY_TOLERANCE`].
pub(crate) fn make_consistent(r: &Rows<'_>, grad: &mut [[f64; 2]]) -> Result<ConsistencyReport> {
    let start = grad.to_vec();
    solve_conditions(r, grad, true).or_else(|_| {
        // conditions next to the boundary that the free weights cannot meet: the
        // particles with no boundary particle among their neighbours alone
        grad.copy_from_slice(&start);
        solve_conditions(r, grad, false)
    })
}

/// [`make_consistent`] with the conditions at every particle off the boundary (`reach`)
/// or only at those with no boundary particle among their neighbours.
fn solve_conditions(r: &Rows<'_>, grad: &mut [[f64; 2]], reach: bool) -> Result<ConsistencyReport> {
    let n = r.offsets.len() - 1;
    let range = |i: usize| r.offsets[i]..r.offsets[i + 1];
    // boundary particles and the interior
    let boundary: Vec<bool> = (0..n)
        .map(|i| r.held(i) || matches!(r.plane(i), OnPlane::Held(_)) || has_gap(r, i))
        .collect();
    let interior_all: Vec<bool> = (0..n)
        .map(|k| {
            !boundary[k]
                && (reach
                    || !r.index[range(k)]
                        .iter()
                        .any(|&j| boundary[r.real(j as usize)]))
        })
        .collect();
    let (mut terms, mut count) = (0.0, 0usize);
    for i in 0..n {
        for p in range(i) {
            terms += r.areas[i] * grad[p][0].hypot(grad[p][1]);
            count += 1;
        }
    }
    let scale = if count > 0 { terms / count as f64 } else { 1.0 };
    let max_norm = |v: &[Vector2<f64>]| v.iter().map(|x| x.norm()).fold(0.0, f64::max);
    // the divergence residual at every conditioned particle, to find where it is not zero
    let (slot_all, m_all) = slots(&interior_all);
    let mut e_all = vec![Vector2::zeros(); m_all];
    divergence(r, &interior_all, &slot_all, grad, &mut e_all);
    let before = max_norm(&e_all) / scale;
    // the active region: ACTIVE_RINGS neighbour hops around every conditioned particle whose
    // condition fails; only its conditions are imposed and only the rows whose whole
    // neighbourhood lies in it are varied, so that nothing outside changes
    let source: Vec<bool> = (0..n)
        .map(|k| interior_all[k] && e_all[slot_all[k]].norm() > CONSISTENCY_TOLERANCE * scale)
        .collect();
    let mut active = source;
    for _ in 0..ACTIVE_RINGS {
        let prev = active.clone();
        for (i, _) in prev.iter().enumerate().filter(|(_, a)| **a) {
            for &j in &r.index[range(i)] {
                active[r.real(j as usize)] = true;
            }
        }
    }
    let varied: Vec<bool> = (0..n)
        .map(|i| {
            active[i]
                && r.index[range(i)]
                    .iter()
                    .all(|&j| active[r.real(j as usize)])
        })
        .collect();
    let interior: Vec<bool> = (0..n).map(|k| interior_all[k] && active[k]).collect();
    let (slot, m) = slots(&interior);
    // metric μ_ij = c_i V0_j W_ij / h_i² per pair, with c_i the row's copies in the full
    // model (so that a mirror model's least-norm change is the full model's)
    let mu: Vec<f64> = (0..n)
        .flat_map(|i| {
            range(i).map(move |p| {
                let j = r.index[p] as usize;
                r.copies(i) * r.areas[j] * r.kernel[p] / (r.smoothing[i] * r.smoothing[i])
            })
        })
        .collect();
    let projectors: Vec<RowProjector> = (0..n)
        .map(|i| {
            if !varied[i] {
                return RowProjector { minv: None };
            }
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
    let residual = |grad: &[[f64; 2]], out: &mut [Vector2<f64>]| {
        divergence(r, &interior, &slot, grad, out);
    };
    // the imposed conditions' residuals are those already computed for every interior
    // particle (the same sums, in the same order)
    let e0: Vec<Vector2<f64>> = (0..n)
        .filter(|&k| interior[k])
        .map(|k| e_all[slot_all[k]])
        .collect();
    drop(e_all);
    let untouched = ConsistencyReport {
        interior: m,
        boundary: reach,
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
                let s = r.real(j);
                if interior[s] {
                    y += transfer(r, i, j, &lambda[slot[s]]);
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
    // S = D Π μ Dᵀ, assembled row by row: with G_i the columns of D for row i's
    // variables, S_i = G_i μ G_iᵀ − (G_i μ Bᵀ) M⁻¹ (B μ G_iᵀ), per 2 × 2 block (k, l ≤ k)
    let mut blocks: Vec<std::collections::HashMap<usize, [[f64; 2]; 2]>> =
        vec![std::collections::HashMap::new(); m];
    // (interior slot, pair or usize::MAX, the conditioned particle)
    let mut local: Vec<(usize, usize, usize)> = Vec::new();
    for i in 0..n {
        let Some(minv) = projectors[i].minv.as_ref() else {
            continue;
        };
        let (q, h) = (r.second_order[i], r.smoothing[i]);
        let rg = range(i);
        // the constraints row i's variables enter: i itself, and its interior neighbours
        local.clear();
        if interior[i] {
            local.push((slot[i], usize::MAX, i));
        }
        for p in rg.clone() {
            let s = r.real(r.index[p] as usize);
            if interior[s] {
                local.push((slot[s], p, s));
            }
        }
        let nl = local.len();
        if nl == 0 {
            continue;
        }
        // column of D for variable (p, component a), restricted to the local constraints:
        // V0_i R_ji e_a at j's slot (its source's for a mirror particle), −V0_i e_a at
        // i's, each projected on what is conditioned there
        let col = |p: usize, a: usize, out: &mut [f64]| {
            out.iter_mut().for_each(|v| *v = 0.0);
            let j = r.index[p] as usize;
            let mut e = Vector2::zeros();
            e[a] = r.areas[i];
            for (l, &(_, lp, k)) in local.iter().enumerate() {
                let t = if lp == usize::MAX {
                    -e
                } else if lp == p {
                    transfer(r, j, i, &e)
                } else {
                    continue;
                };
                let t = r.conditioned(k, t);
                out[2 * l] += t.x;
                out[2 * l + 1] += t.y;
            }
        };
        let mut sl = nalgebra::DMatrix::<f64>::zeros(2 * nl, 2 * nl);
        let mut y = [
            nalgebra::DMatrix::<f64>::zeros(2 * nl, 5),
            nalgebra::DMatrix::<f64>::zeros(2 * nl, 5),
        ];
        let mut g = vec![0.0; 2 * nl];
        for p in rg {
            if mu[p] == 0.0 {
                continue;
            }
            let bp = basis(&r.xi[p], h, q);
            for (a, ya) in y.iter_mut().enumerate() {
                col(p, a, &mut g);
                for (u, &gu) in g.iter().enumerate() {
                    if gu == 0.0 {
                        continue;
                    }
                    for (v, &gv) in g.iter().enumerate() {
                        sl[(u, v)] += mu[p] * gu * gv;
                    }
                    for (c, &b) in bp.iter().enumerate() {
                        ya[(u, c)] += mu[p] * gu * b;
                    }
                }
            }
        }
        let minv = nalgebra::DMatrix::from_column_slice(5, 5, minv.as_slice());
        for ya in &y {
            sl -= ya * &minv * ya.transpose();
        }
        for (lk, &(k, _, _)) in local.iter().enumerate() {
            for (ll, &(l, _, _)) in local.iter().enumerate() {
                if l > k {
                    continue;
                }
                let blk = blocks[k].entry(l).or_insert([[0.0; 2]; 2]);
                for (a, row) in blk.iter_mut().enumerate() {
                    for (b, v) in row.iter_mut().enumerate() {
                        *v += sl[(2 * lk + a, 2 * ll + b)];
                    }
                }
            }
        }
    }
    // on a plane only the component along it is conditioned: the normal one's row and
    // column are zero, and a unit diagonal (scaled to the block) there makes the system
    // definite with that multiplier zero
    for k in (0..n).filter(|&k| interior[k]) {
        if let OnPlane::Along(m) = r.plane(k) {
            let blk = blocks[slot[k]].entry(slot[k]).or_insert([[0.0; 2]; 2]);
            let d = blk[0][0] + blk[1][1];
            let d = if d > 0.0 { d } else { 1.0 };
            for (a, row) in blk.iter_mut().enumerate() {
                for (b, v) in row.iter_mut().enumerate() {
                    *v += d * m[a] * m[b];
                }
            }
        }
    }
    // lower triangle as triplets, then a sparse Cholesky factorisation (faer)
    let mut triplets = Vec::new();
    for (k, row) in blocks.iter().enumerate() {
        for (&l, blk) in row {
            for (a, vals) in blk.iter().enumerate() {
                for (b, &v) in vals.iter().enumerate() {
                    let (rr, cc) = (2 * k + a, 2 * l + b);
                    if rr >= cc {
                        triplets.push(Triplet::new(rr, cc, v));
                    }
                }
            }
        }
    }
    drop(blocks);
    let singular = |what: &str| {
        ShellError::Geometry(format!(
            "integration consistency: the divergence conditions \
             are dependent or cannot be met by the free weights ({what})"
        ))
    };
    let lower = SparseColMat::<usize, f64>::try_new_from_triplets(2 * m, 2 * m, &triplets)
        .map_err(|e| singular(&format!("{e:?}")))?;
    drop(triplets);
    let symbolic = SymbolicLlt::try_new(lower.symbolic(), Side::Lower)
        .map_err(|e| singular(&format!("{e:?}")))?;
    let llt = Llt::try_new_with_symbolic(symbolic, lower.as_ref(), Side::Lower)
        .map_err(|e| singular(&format!("{e:?}")))?;
    let solve = |e: &[Vector2<f64>]| -> Vec<Vector2<f64>> {
        let mut v: Vec<f64> = e.iter().flat_map(|x| [-x.x, -x.y]).collect();
        llt.solve_in_place(MatMut::from_column_major_slice_mut(&mut v, 2 * m, 1));
        let mut out: Vec<Vector2<f64>> = v
            .chunks_exact(2)
            .map(|c| Vector2::new(c[0], c[1]))
            .collect();
        for k in (0..n).filter(|&k| interior[k]) {
            out[slot[k]] = r.conditioned(k, out[slot[k]]);
        }
        out
    };
    let mut c = vec![[0.0; 2]; grad.len()];
    let mut lambda = solve(&e0);
    // one step of iterative refinement against the round-off of the factorisation
    apply_adjoint(&lambda, &mut c);
    let mut e = vec![Vector2::zeros(); m];
    residual(&c, &mut e);
    for (ek, e0k) in e.iter_mut().zip(&e0) {
        *ek += e0k;
    }
    let iterations = if max_norm(&e) / scale > CONSISTENCY_TOLERANCE {
        for (l, d) in lambda.iter_mut().zip(solve(&e)) {
            *l += d;
        }
        2
    } else {
        1
    };
    apply_adjoint(&lambda, &mut c);
    for (g, d) in grad.iter_mut().zip(&c) {
        g[0] += d[0];
        g[1] += d[1];
    }
    let mut e1 = vec![Vector2::zeros(); m];
    residual(grad, &mut e1);
    let after = max_norm(&e1) / scale;
    // written so that a NaN residual is rejected too
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(after <= CONSISTENCY_TOLERANCE) {
        return Err(singular(&format!(
            "residual {after:e} terms after the solve"
        )));
    }
    Ok(ConsistencyReport {
        interior: m,
        boundary: reach,
        before,
        after,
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
            sources: &[],
            planes: &[],
        };
        let before = grad.clone();
        let e = make_consistent(&rows, &mut grad).unwrap_err();
        assert!(matches!(e, ShellError::Geometry(_)), "{e}");
        assert_eq!(grad, before);
    }
}
