//! Neighbour search on the reference configuration and the compact pair list.
//!
//! In a Total Lagrangian scheme neighbourhoods never change, so the search runs exactly
//! once, with a kiddo 6 [`ImmutableKdTree`] (which, unlike the mutable tree, copes with
//! flat point sets such as a plate). Pairs are stored in compressed-sparse-row form:
//! particle `i`'s neighbours are `index[offsets[i]..offsets[i+1]]`, sorted, self excluded.
//! Per pair the list keeps the *volume-weighted corrected kernel gradients* in both
//! directions, `grad[p] = V0_j g_ij` (in `i`'s tangent frame) and
//! `grad_rev[p] = V0_i g_ji` (the reverse pair's `grad`, in `j`'s tangent frame, stored in
//! `i`'s row so that the force pass reads it sequentially). That is all the force passes
//! need: nothing about neighbours is recomputed at run time. (Reference
//! pair distances, needed only when effects are set up, are `|X_j - X_i|`.)
//! A [`PairFilter`] removes pairs, e.g. across a slit or crack.

use kiddo::{ImmutableKdTree, SquaredEuclidean};
use nalgebra::{Matrix2, Vector2, Vector3};

use crate::error::{Result, ShellError};
use crate::sph::Ghosts;
use crate::sph::Kernel;
use crate::sph::consistency::{
    ConsistencyReport, OnPlane, Rows, boundary_shifts, divergence_all, make_consistent,
};
use crate::sph::{
    GradientCorrection, correction_matrix, quadratic_max_condition, quadratic_weights,
    quadratic_weights_at,
};

/// Decides whether two particles interact. Called once per candidate pair during set-up,
/// always with `i < j`, with reference positions. Must be symmetric in meaning.
pub trait PairFilter: Send + Sync {
    /// `true` if particles `i` and `j` at reference positions `xi`, `xj` interact.
    fn interacts(&self, i: usize, j: usize, xi: &Vector3<f64>, xj: &Vector3<f64>) -> bool;
}

/// The filter that keeps every pair.
#[derive(Debug, Clone, Copy, Default)]
pub struct AllPairs;

impl PairFilter for AllPairs {
    fn interacts(&self, _: usize, _: usize, _: &Vector3<f64>, _: &Vector3<f64>) -> bool {
        true
    }
}

impl<F> PairFilter for F
where
    F: Fn(usize, usize, &Vector3<f64>, &Vector3<f64>) -> bool + Send + Sync,
{
    fn interacts(&self, i: usize, j: usize, xi: &Vector3<f64>, xj: &Vector3<f64>) -> bool {
        self(i, j, xi, xj)
    }
}

/// Input of the neighbour set-up: reference geometry of every particle, the real ones
/// first and then the ghosts of `ghosts` (which get no row of their own).
#[derive(Debug, Clone, Copy)]
pub struct SearchInput<'a> {
    /// Reference positions `X` \[m\] (real particles, then ghosts).
    pub positions: &'a [Vector3<f64>],
    /// Reference tangents `e1` of each particle's frame.
    pub e1: &'a [Vector3<f64>],
    /// Reference tangents `e2` of each particle's frame.
    pub e2: &'a [Vector3<f64>],
    /// Particle areas `V0` \[m²\].
    pub areas: &'a [f64],
    /// Smoothing length `h_i` \[m\] of every particle; a pair interacts through
    /// `h_ij = (h_i + h_j)/2` (support radius `kernel.support() * h_ij`).
    pub smoothing: &'a [f64],
    /// Largest accepted condition number of the CSPM moment matrix (the quadratic
    /// correction accepts its square, see [`quadratic_max_condition`]).
    pub max_condition: f64,
    /// How the kernel gradient is corrected.
    pub gradient: GradientCorrection,
    /// Per particle, whether a constraint fixes one of its DOFs (read by
    /// [`GradientCorrection::Adaptive`], which gives such particles on an edge the
    /// second-order weights and keeps CSPM at their unheld neighbours); empty when
    /// nothing is constrained.
    pub constrained: &'a [bool],
    /// Whether to make the weights integration-consistent at interior particles
    /// (`crate::sph::consistency`, docs/theory.md §2).
    pub consistency: bool,
    /// Whether the second-order rows of boundary particles give the gradient inward of the
    /// particle, where the nodal quadrature of the energy needs it
    /// ([`crate::solve::SolverParams::boundary_quadrature`], docs/theory.md §2).
    pub boundary_quadrature: bool,
    /// Distance \[m\] below which two particles count as duplicates.
    pub duplicate_tolerance: f64,
    /// The mirror particles of the symmetry planes (none: `Ghosts { real: n, .. }`).
    pub ghosts: &'a Ghosts,
}

/// Largest accepted support radius over the median nearest-neighbour distance \[-\]: 12.
/// A regular grid at the default `h/dp = 1.3` has 2.6, `h/dp = 3` gives 6, a 45 %
/// jitter lowers the median distance to about 0.7 dp; a declared spacing 10× the real one
/// gives 26 (about 2,000 neighbours per particle, nearly all pairs of a small model).
pub const MAX_SUPPORT_OVER_SPACING: f64 = 12.0;

/// [`ShellError::InvalidParameter`] if the kernel support is far larger than the
/// particles' real spacing (median nearest-neighbour distance over a sample of up to 512
/// particles): the declared spacing does not match the particles. Checked before the
/// neighbour lists are built, so a wrong spacing cannot exhaust memory.
fn check_support(tree: &ImmutableKdTree<f64, 3>, pts: &[[f64; 3]], radius: f64) -> Result<()> {
    let n = pts.len();
    if n < 2 {
        return Ok(());
    }
    let stride = n.div_ceil(512).max(1);
    let two = std::num::NonZeroUsize::new(2).expect("2 > 0");
    let mut d: Vec<f64> = (0..n)
        .step_by(stride)
        .filter_map(|i| {
            tree.query(&pts[i])
                .nearest_n::<SquaredEuclidean<f64>>(two)
                .execute()
                .into_iter()
                .map(|r| r.distance.sqrt())
                .find(|&r| r > 0.0)
        })
        .collect();
    if d.is_empty() {
        return Ok(());
    }
    d.sort_unstable_by(f64::total_cmp);
    let median = d[d.len() / 2];
    if radius > MAX_SUPPORT_OVER_SPACING * median {
        return Err(ShellError::InvalidParameter {
            name: "spacing",
            value: radius / median,
            reason: "the kernel support over the median nearest-neighbour distance is above \
                     12: the declared particle spacing is far larger than the particles' real \
                     spacing",
        });
    }
    Ok(())
}

/// Compact (CSR) neighbour list with corrected gradients, built once.
#[derive(Debug, Clone, PartialEq)]
pub struct Neighbours {
    /// Row offsets, `len = n + 1`.
    pub offsets: Vec<usize>,
    /// Neighbour indices, sorted within each row.
    pub index: Vec<u32>,
    /// `V0_j g_ij` [1/m · m² = m] in the tangent frame of the row particle `i`.
    pub grad: Vec<[f64; 2]>,
    /// For pair `p = (i, j)`, the reverse pair's gradient `V0_i g_ji` \[m\] (in `j`'s
    /// tangent frame): `grad[q]` with `q` the position of `i` in `j`'s row.
    pub grad_rev: Vec<[f64; 2]>,
    /// Per particle, the CSPM correction `B_i` (2 × 2).
    pub correction: Vec<Matrix2<f64>>,
    /// Per particle, where its row gives the gradient, relative to the particle, in its
    /// tangent frame \[m\]: zero except at the boundary rows of the boundary quadrature
    /// (docs/theory.md §2), whose weights are exact for quadratic fields at that point.
    pub sample_offset: Vec<Vector2<f64>>,
    /// The mirror particles: an index `j >= len()` in [`Self::index`] is a ghost
    /// ([`crate::sph::Ghosts::of`]).
    pub ghosts: Ghosts,
    /// What the integration-consistency correction did ([`crate::sph::consistency`]);
    /// `None` when it was switched off.
    pub consistency: Option<ConsistencyReport>,
}

impl Neighbours {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.offsets.len() - 1
    }
    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Total number of (directed) pairs.
    pub fn pair_count(&self) -> usize {
        self.index.len()
    }
    /// Pair range of particle `i`.
    pub fn range(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i]..self.offsets[i + 1]
    }
    /// Neighbour indices of particle `i`.
    pub fn of(&self, i: usize) -> &[u32] {
        &self.index[self.range(i)]
    }
    /// The position `q` of the reverse of pair `p = (i, j)`: `i` in `j`'s row for a real
    /// `j`; for a ghost `j = T(s)` the ghost `T(i)` in the source `s`'s row (the pair
    /// `(s, T(i))` is the mirror image of `(i, T(s))`). `None` if the pairs are not
    /// symmetric (an asymmetric [`PairFilter`]).
    pub fn reverse_pair(&self, i: usize, p: usize) -> Option<usize> {
        let j = self.index[p] as usize;
        let n = self.len();
        let (row, target) = if j < n {
            (j, i)
        } else {
            let (s, _) = self.ghosts.of(j);
            (s, self.ghosts.image_of(i, j)?)
        };
        let r = self.range(row);
        self.index[r.clone()]
            .binary_search(&(target as u32))
            .ok()
            .map(|k| r.start + k)
    }
    /// For a value per pair (in row order), the value of each pair's reverse
    /// ([`Self::reverse_pair`]): `out[p] = per_pair[reverse_pair(i, p)]`. `what` names the
    /// caller in the error ([`ShellError::Geometry`]`("{what} is not symmetric")`) when a
    /// pair has no reverse.
    pub(crate) fn reversed<T: Copy>(&self, per_pair: &[T], what: &str) -> Result<Vec<T>> {
        let mut out = Vec::with_capacity(per_pair.len());
        for i in 0..self.len() {
            for p in self.range(i) {
                let q = self
                    .reverse_pair(i, p)
                    .ok_or_else(|| ShellError::Geometry(format!("{what} is not symmetric")))?;
                out.push(per_pair[q]);
            }
        }
        Ok(out)
    }
    /// The discrete boundary vector of every real particle \[m\], in global coordinates:
    ///
    /// `b_k = Q_k Q_kᵀ Σ_{i: k ∈ N(i)} V0_i Q_i w_ik − V0_k Q_k σ_k`,  `σ_k = Σ_j w_kj`,
    ///
    /// with `w_ij = V0_j g_ij` the stored weights ([`Self::grad`]) and `Q_i = [e1_i e2_i]`.
    /// It is the nodal quadrature of `∫ ∇φ_k dA = ∮ φ_k ν ds`, so a constant membrane
    /// stress `P` puts the force `−P b_k` on particle `k` ([`crate::sph::consistency`]
    /// makes it zero off the boundary): on an edge `b_k` is the particle's discrete share
    /// of the boundary times its outward normal, `≈ ds_k ν_k`, which is the length a
    /// traction on that edge must be weighted by for a uniform traction to be balanced by a
    /// uniform stress. A mirror neighbour's term goes to its source, in the image frame, as
    /// in the correction, so a particle on a mirror plane gets the full model's vector.
    /// `areas`, `e1`, `e2` are per particle, real ones first, mirror particles after.
    pub fn boundary_vectors(
        &self,
        areas: &[f64],
        e1: &[Vector3<f64>],
        e2: &[Vector3<f64>],
    ) -> Vec<Vector3<f64>> {
        let e = divergence_all(
            &self.offsets,
            &self.index,
            &self.grad,
            areas,
            (e1, e2),
            |k| self.ghosts.of(k).0,
        );
        e.iter()
            .enumerate()
            .map(|(k, v)| e1[k] * v.x + e2[k] * v.y)
            .collect()
    }
    /// Bytes held by the list.
    pub fn memory_bytes(&self) -> usize {
        self.offsets.len() * 8
            + self.index.len() * (4 + 16 + 16)
            + self.correction.len() * std::mem::size_of::<Matrix2<f64>>()
            + self.sample_offset.len() * std::mem::size_of::<Vector2<f64>>()
    }

    /// Run the search and the CSPM correction.
    ///
    /// Errors: non-finite coordinates ([`ShellError::NonFinite`]), coincident particles
    /// ([`ShellError::DuplicateParticles`]), and particles whose correction matrix is
    /// singular or ill-conditioned ([`ShellError::IllConditioned`]).
    pub fn build(
        input: &SearchInput<'_>,
        kernel: &dyn Kernel,
        filter: &dyn PairFilter,
    ) -> Result<Self> {
        let x = input.positions;
        let total = x.len();
        let ghosts = input.ghosts;
        let n = ghosts.real;
        if n == 0 {
            return Err(ShellError::NoParticles);
        }
        if total != ghosts.total() {
            return Err(ShellError::LengthMismatch {
                field: "positions",
                found: total,
                expected: ghosts.total(),
            });
        }
        for (i, p) in x.iter().enumerate() {
            if !p.iter().all(|c| c.is_finite()) {
                return Err(ShellError::NonFinite {
                    particle: i,
                    field: "position",
                });
            }
        }
        if !input.constrained.is_empty() && input.constrained.len() != n {
            return Err(ShellError::LengthMismatch {
                field: "constrained",
                found: input.constrained.len(),
                expected: n,
            });
        }
        let h = input.smoothing;
        if h.len() != total {
            return Err(ShellError::LengthMismatch {
                field: "smoothing",
                found: h.len(),
                expected: total,
            });
        }
        // symmetric pair smoothing length; (h + h)/2 == h exactly, so a uniform layout is
        // bit-identical to a single smoothing length
        let pair_h = |i: usize, j: usize| 0.5 * (h[i] + h[j]);
        let h_max = h.iter().copied().fold(0.0, f64::max);
        let pts: Vec<[f64; 3]> = x.iter().map(|p| [p.x, p.y, p.z]).collect();
        let tree: ImmutableKdTree<f64, 3> = ImmutableKdTree::new_from_slice(&pts)
            .map_err(|e| ShellError::Geometry(format!("k-d tree construction failed: {e:?}")))?;
        // the declared spacing against the real one: the median smoothing length's support
        let mut hs = h[..n].to_vec();
        hs.sort_unstable_by(f64::total_cmp);
        check_support(&tree, &pts, kernel.support_radius(hs[n / 2]))?;
        let mut offsets = Vec::with_capacity(n + 1);
        offsets.push(0usize);
        let mut index: Vec<u32> = Vec::new();
        let mut distance = Vec::new();
        let mut row: Vec<(u32, f64)> = Vec::new();
        // the particle's own coincident images (on mirror planes), for the Shepard sums
        let mut own_images = vec![0usize; n];
        for (i, pi) in pts[..n].iter().enumerate() {
            row.clear();
            // every j with |X_j - X_i| < support h_ij lies within support (h_i + h_max)/2
            let query = kernel.support_radius(0.5 * (h[i] + h_max));
            let r2 = query * query;
            let found = tree
                .query(pi)
                .within::<SquaredEuclidean<f64>>(r2)
                .unsorted()
                .execute();
            for item in found {
                let j = item.item as usize;
                // a particle's own coincident image has a zero gradient: skipped
                if j == i {
                    continue;
                }
                if ghosts.is_own_image(i, j) {
                    own_images[i] += 1;
                    continue;
                }
                let d = item.distance.sqrt();
                if d <= input.duplicate_tolerance {
                    let b = if j < n { j } else { ghosts.of(j).0 };
                    let (a, b) = (i.min(b), i.max(b));
                    return Err(ShellError::DuplicateParticles { a, b, distance: d });
                }
                if d >= kernel.support_radius(pair_h(i, j)) {
                    continue;
                }
                let keep = if j < n {
                    let (a, b) = (i.min(j), i.max(j));
                    filter.interacts(a, b, &x[a], &x[b])
                } else {
                    // the pair (i, T(s)) and its mirror (T(i), s), both as seen from the
                    // real side: symmetric in (i, s), so the rows stay symmetric
                    let (s, im) = ghosts.of(j);
                    if s == i {
                        true
                    } else {
                        let (xi, xs) = (&x[i], &x[s]);
                        let (ti, ts) = (im.matrix * xi + im.shift, im.matrix * xs + im.shift);
                        let (a, b) = (i.min(s), i.max(s));
                        let (pa, pb, qa, qb) = if i < s {
                            (*xi, ts, ti, *xs)
                        } else {
                            (ts, *xi, *xs, ti)
                        };
                        filter.interacts(a, b, &pa, &pb) && filter.interacts(a, b, &qa, &qb)
                    }
                };
                if keep {
                    row.push((j as u32, d));
                }
            }
            row.sort_unstable_by_key(|p| p.0);
            index.extend(row.iter().map(|p| p.0));
            distance.extend(row.iter().map(|p| p.1));
            offsets.push(index.len());
        }
        // the search structures are not needed any more: free them before the CSPM arrays
        drop(tree);
        drop(pts);
        index.shrink_to_fit();

        // corrected gradients V0_j g_ij per pair (local frame), and the CSPM B_i per particle
        let mut correction = Vec::with_capacity(n);
        let mut g = vec![[0.0; 2]; index.len()];
        let tangential = |i: usize, j: usize| {
            let dx = x[j] - x[i];
            Vector2::new(input.e1[i].dot(&dx), input.e2[i].dot(&dx))
        };
        let grad_w = |i: usize, j: usize, r: f64| {
            // ∇_i W(|X_i - X_j|, h_ij) = W'(r) (X_i - X_j)/r, projected on i's tangent plane
            -kernel.dw_dr(r, pair_h(i, j)) / r * tangential(i, j)
        };
        // the CSPM weight `B_i ∇W V0_j` of pair `p` of row `i`, the start of every fit
        let cspm_weight = |i: usize, b: &Matrix2<f64>, p: usize| {
            let j = index[p] as usize;
            let gij = b * grad_w(i, j, distance[p]) * input.areas[j];
            [gij.x, gij.y]
        };
        // the offset and kernel weight `V0_j W_ij` of pair `p` of row `i` for the quadratic fit
        let fit_pair = |i: usize, p: usize| {
            let j = index[p] as usize;
            let w = input.areas[j] * kernel.w(distance[p], pair_h(i, j));
            (tangential(i, j), w)
        };
        // the particles on an edge (free, cut or constrained): Shepard sum below the
        // threshold; only the adaptive correction reads it
        let source = |j: usize| if j < n { j } else { ghosts.of(j).0 };
        let on_edge: Vec<bool> = if input.gradient == GradientCorrection::Adaptive {
            (0..n)
                .map(|i| {
                    let own = input.areas[i] * kernel.w(0.0, h[i]) * (1 + own_images[i]) as f64;
                    let sum = (offsets[i]..offsets[i + 1]).fold(own, |s, p| {
                        let j = index[p] as usize;
                        s + input.areas[j] * kernel.w(distance[p], pair_h(i, j))
                    });
                    sum < EDGE_SHEPARD_SUM
                })
                .collect()
        } else {
            Vec::new()
        };
        let mut fit: Vec<(Vector2<f64>, f64)> = Vec::new();
        let mut second = vec![false; n];
        for i in 0..n {
            let rg = offsets[i]..offsets[i + 1];
            let pairs = rg.clone().map(|p| {
                let j = index[p] as usize;
                (tangential(i, j), input.areas[j], grad_w(i, j, distance[p]))
            });
            let b = correction_matrix(i, pairs, input.max_condition)?;
            for p in rg.clone() {
                g[p] = cspm_weight(i, &b, p);
            }
            let second_order = match input.gradient {
                GradientCorrection::Cspm => false,
                GradientCorrection::Quadratic => true,
                // second order in the band along edges, at the held particles
                // themselves but not at their unheld neighbours; CSPM there and in the
                // interior
                GradientCorrection::Adaptive => {
                    let c = input.constrained;
                    // a ghost neighbour counts as its source
                    let held = |j: usize| !c.is_empty() && c[source(j)];
                    let beside_held = index[rg.clone()].iter().any(|&j| held(j as usize));
                    let edge = on_edge[i]
                        || index[rg.clone()]
                            .iter()
                            .any(|&j| on_edge[source(j as usize)]);
                    edge && (held(i) || !beside_held)
                }
            };
            if second_order {
                fit.clear();
                fit.extend(rg.clone().map(|p| fit_pair(i, p)));
                let limit = quadratic_max_condition(input.max_condition);
                match quadratic_weights(i, &fit, h[i], limit, &mut g[rg.clone()]) {
                    Ok(()) => second[i] = true,
                    // the adaptive choice keeps the (exact for linear fields) CSPM weights
                    // of a particle whose quadratic fit is ill-conditioned; on error
                    // `quadratic_weights` has not touched them
                    Err(ShellError::IllConditioned { .. })
                        if input.gradient == GradientCorrection::Adaptive => {}
                    Err(e) => return Err(e),
                }
            }
            correction.push(b);
        }
        let mut consistency = None;
        let mut sample_offset = vec![Vector2::zeros(); n];
        if input.consistency || input.boundary_quadrature {
            let mut xi = Vec::with_capacity(index.len());
            let mut w = Vec::with_capacity(index.len());
            for i in 0..n {
                for p in offsets[i]..offsets[i + 1] {
                    let j = index[p] as usize;
                    xi.push(tangential(i, j));
                    w.push(kernel.w(distance[p], pair_h(i, j)));
                }
            }
            let rows = Rows {
                offsets: &offsets,
                index: &index,
                xi: &xi,
                kernel: &w,
                areas: input.areas,
                smoothing: h,
                e1: input.e1,
                e2: input.e2,
                second_order: &second,
                constrained: input.constrained,
                sources: &ghosts.source,
                planes: &on_planes(ghosts, input.e1, input.e2),
            };
            if input.boundary_quadrature {
                // boundary rows sample their gradient inward (docs/theory.md §2)
                let shifts = boundary_shifts(&rows, &g);
                let limit = quadratic_max_condition(input.max_condition);
                for (i, s) in shifts.iter().enumerate() {
                    let Some(s) = s else { continue };
                    let rg = offsets[i]..offsets[i + 1];
                    fit.clear();
                    fit.extend(rg.clone().map(|p| fit_pair(i, p)));
                    let mut row: Vec<[f64; 2]> = rg
                        .clone()
                        .map(|p| cspm_weight(i, &correction[i], p))
                        .collect();
                    // a row whose shifted fit fails keeps its unshifted weights
                    if quadratic_weights_at::<2, 5>(i, &fit, h[i], limit, s, &mut row).is_ok() {
                        g[rg].copy_from_slice(&row);
                        sample_offset[i] = *s;
                    }
                }
            }
            if input.consistency {
                consistency = Some(make_consistent(&rows, &mut g)?);
            }
        }
        drop(distance);
        let mut out = Self {
            offsets,
            index,
            grad: g,
            grad_rev: Vec::new(),
            correction,
            sample_offset,
            ghosts: ghosts.clone(),
            consistency,
        };
        // reverse pairs: j's row entry for i (for a ghost j = T(s): s's entry for T(i))
        out.grad_rev = out.reversed(&out.grad, "pair filter")?;
        Ok(out)
    }
}

/// How every real particle lies on the mirror planes of `ghosts`, for the divergence
/// conditions (empty without planes): on one plane whose normal `m` lies in the tangent
/// plane (`|Q_kᵀ m| ≥` [`PLANE_IN_TANGENT`]), the in-frame normal; on two planes or more,
/// or on an oblique one, held.
fn on_planes(ghosts: &Ghosts, e1: &[Vector3<f64>], e2: &[Vector3<f64>]) -> Vec<OnPlane> {
    if ghosts.is_empty() {
        return Vec::new();
    }
    (0..ghosts.real)
        .map(|k| {
            let bits = ghosts.planes_of(k);
            if bits == 0 {
                return OnPlane::Off;
            }
            let along = ghosts.single_plane_normal(k).and_then(|m| {
                let t = Vector2::new(e1[k].dot(&m), e2[k].dot(&m));
                (t.norm() >= PLANE_IN_TANGENT).then(|| t.normalize())
            });
            match along {
                Some(t) => OnPlane::Along(t),
                None => OnPlane::Held(f64::from(1u32 << bits.count_ones())),
            }
        })
        .collect()
}

/// Length of a mirror plane's normal projected on the tangent plane of a particle on it
/// above which the plane counts as meeting the shell at right angles (the symmetry
/// condition then holds only the normal component of the particle's divergence residual,
/// [`crate::sph::ConsistencyReport`]) \[-\]: the cosine of 2.6°.
const PLANE_IN_TANGENT: f64 = 0.999;

/// The Shepard sum `S_i = V0_i W(0, h_i) + Σ_{j ∈ N(i)} V0_j W(|X_i − X_j|, h_ij)` below
/// which [`GradientCorrection::Adaptive`] counts a particle as on an edge. `S_i` is a
/// quadrature of the kernel's unit integral over the part of the support that holds
/// particles: about 1 where the support is full, on any layout, about 1/2 on a straight
/// edge and 1/4 at a right-angled corner. Measured on the clamped plate's five layouts of
/// `shellsph_validation::layouts` (generator, graded, stretched 3:1, 25 % jittered,
/// triangle mesh) at 20 and 40 intervals: 0.95–1.08 three spacings and more from the edges,
/// 0.24–0.56 on the edges, 0.69–1.01 one spacing in (where it falls below the threshold the
/// band reaches one row further). A particle's coincident images on mirror planes count
/// with it, so a mirror plane is not an edge.
pub const EDGE_SHEPARD_SUM: f64 = 0.75;

/// Number of nearest neighbours [`local_spacing`] looks at: eight, so that a particle on an
/// edge along the fine direction of a grid stretched up to 3:1 reaches the interior row
/// (its four nearest lie on the edge itself, at ±dp_f and ±2 dp_f, all with half areas).
pub const LOCAL_SPACING_NEIGHBOURS: usize = 8;

/// The spacing `dp_i` \[m\] of every particle derived from the layout:
///
/// `dp_i = max_{j ∈ {i} ∪ N_k(i)} sqrt(V0_j)`, `k =` [`LOCAL_SPACING_NEIGHBOURS`],
///
/// the square root of the largest particle area among the particle and its `k` nearest
/// neighbours (reference positions). On a regular square grid of spacing `dp` this is
/// `dp` at every particle: an edge particle (area `dp²/2`) and a corner particle
/// (`dp²/4`) both have an interior particle among their nearest neighbours. On a
/// graded layout it follows the grading (biased by at most two rows' steps towards
/// the coarser side); on a stretched layout `dx × dy` it is the geometric mean
/// `sqrt(dx dy)`, at its edges too (with four neighbours an edge along the fine direction
/// took `sqrt(1/2)` of it, and a quarter plate with mirror planes on a 48 × 16 grid read
/// +27.3 % against the whole plate's +13.1 % under a central point load; with eight
/// +12.8 %).
///
/// Errors: [`ShellError::NoParticles`], non-finite positions or areas
/// ([`ShellError::NonFinite`]), areas `<= 0` ([`ShellError::NonPositive`]), and
/// [`ShellError::LengthMismatch`] when `areas` and `positions` differ in length.
pub fn local_spacing(positions: &[Vector3<f64>], areas: &[f64]) -> Result<Vec<f64>> {
    let n = positions.len();
    if n == 0 {
        return Err(ShellError::NoParticles);
    }
    if areas.len() != n {
        return Err(ShellError::LengthMismatch {
            field: "areas",
            found: areas.len(),
            expected: n,
        });
    }
    for (i, (p, &a)) in positions.iter().zip(areas).enumerate() {
        if !p.iter().all(|c| c.is_finite()) {
            return Err(ShellError::NonFinite {
                particle: i,
                field: "position",
            });
        }
        if !a.is_finite() {
            return Err(ShellError::NonFinite {
                particle: i,
                field: "area",
            });
        }
        if a <= 0.0 {
            return Err(ShellError::NonPositive {
                particle: i,
                field: "area",
                value: a,
            });
        }
    }
    let pts: Vec<[f64; 3]> = positions.iter().map(|p| [p.x, p.y, p.z]).collect();
    let tree: ImmutableKdTree<f64, 3> = ImmutableKdTree::new_from_slice(&pts)
        .map_err(|e| ShellError::Geometry(format!("k-d tree construction failed: {e:?}")))?;
    let k = std::num::NonZeroUsize::new((LOCAL_SPACING_NEIGHBOURS + 1).min(n))
        .unwrap_or(std::num::NonZeroUsize::MIN);
    Ok(pts
        .iter()
        .map(|p| {
            tree.query(p)
                .nearest_n::<SquaredEuclidean<f64>>(k)
                .execute()
                .iter()
                .map(|q| areas[q.item as usize])
                .fold(0.0, f64::max)
                .sqrt()
        })
        .collect())
}

/// Sum of the weighted gradients `σ_i = Σ_j V0_j g_ij` per particle (zero in the interior
/// of a regular grid, non-zero near edges).
pub fn gradient_sums(nb: &Neighbours) -> Vec<Vector2<f64>> {
    (0..nb.len())
        .map(|i| {
            nb.grad[nb.range(i)]
                .iter()
                .fold(Vector2::zeros(), |s, g| s + Vector2::new(g[0], g[1]))
        })
        .collect()
}
