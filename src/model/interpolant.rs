//! The first-order-consistent kernel interpolant at a point of the reference surface, and
//! the point-load distribution it defines (docs/theory.md §7).
//!
//! A point force `F` \[N\] at `x_p` has the potential `−F·u_h(x_p)`, where
//!
//! ```text
//! u_h(x_p) = Σ_j N_j u_j,   N_j = w_j c·p_j,   w_j = V0_j W(ρ_j, h_p),
//! p_j = (1, ξ1_j/h_p, ξ2_j/h_p),   ξ_j = (e1·(X_j − x_p), e2·(X_j − x_p)),
//! ρ_j² = |A⁻¹ ξ_j|² + (n·(X_j − x_p))²,
//! M = Σ_j w_j p_j p_jᵀ (3×3),   c = M⁻¹ (1, 0, 0)
//! ```
//!
//! with `A` the support's stretch ([`PointInterpolant::stretch`], `det A = 1`; the ellipse
//! that spans as many particle rows in every direction as the disc `2 h_p` does on a square
//! grid, `A = I` on a layout of one spacing), is the reproducing-kernel
//! (moving-least-squares) interpolant of the nodal values on the reference configuration:
//! `Σ N_j = 1` and `Σ N_j ξ_j = 0`, so it reproduces every field that is linear in the
//! tangent coordinates at `x_p`, on one-sided (edge) and irregular neighbourhoods too. Its
//! variation gives the nodal forces `f_j = N_j F` exactly
//! (work-conjugate: `Σ_j f_j·u_j = F·u_h(x_p)`), with `Σ_j f_j = F`. A point moment `M`
//! gives the torques `N_j M` (the rotations interpolated with the same weights). On a model
//! cut at symmetry planes (mirror particles, or boundary conditions that the builder
//! recognises) the sums run over the particles' images as well, folded back onto them.
//!
//! The default distribution applies the interpolant twice where the load's neighbourhood
//! is full ([`PointInterpolant::smoothed`], [`PointLoadDistribution::Smoothed`]): the
//! interpolant of the kernel-smoothed field, which the nodal gradient's blind odd–even
//! patterns hardly reach.

use std::collections::BTreeMap;

use nalgebra::{Matrix2, Matrix3, Matrix3x2, Vector2, Vector3};

use crate::error::{Result, ShellError};
use crate::shell::ReferenceGeometry;
use crate::sph::Kernel;
use crate::sph::{SymmetryPlane, cell_shape, plane_images, unit_stretch};

/// How a point force or moment given on a particle ([`crate::model::Load::PointForce`],
/// [`crate::model::Load::PointMoment`]) is reduced to nodal forces; a load given at a point
/// ([`crate::model::Load::PointForceAt`], [`crate::model::Load::PointMomentAt`]) uses the
/// same rule, with [`Self::Consistent`] in place of [`Self::Nodal`] (a point between
/// particles has no particle of its own).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
#[non_exhaustive]
pub enum PointLoadDistribution {
    /// The work-conjugate distribution of the kernel interpolant ([`PointInterpolant`]),
    /// one pass: `f_j = N_j F` \[N\], `τ_j = N_j M` \[N·m\] over the particles within the
    /// kernel support `2 h_p` of the load point, `Σ N_j = 1`, `Σ N_j ξ_j = 0`. The displacement
    /// conjugate to the load is `u_h(x_p) = Σ N_j u_j`
    /// ([`crate::output::Probe::PointDisplacement`]).
    Consistent,
    /// The work-conjugate distribution of the interpolant of the kernel-smoothed field
    /// ([`PointInterpolant::smoothed`], `N ∘ N`): `f_k = W̄_k F` over the particles within
    /// `4 h_p`, conjugate displacement `ū_h(x_p) = Σ_k W̄_k u_k`. Like [`Self::Consistent`]
    /// it is exact for linear fields; its transfer function is the square of the single
    /// pass's, so it leaves a sixth as much of the load in the odd–even patterns to which
    /// the nodal gradient is blind on a full neighbourhood (whole clamped plate at 32
    /// intervals: +0.26 % against +5.25 % with one pass). Where the support `2 h_p` of the
    /// point reaches a symmetry edge left as a boundary condition alone
    /// ([`crate::solve::BoundarySymmetry::Condition`],
    /// [`crate::shell::ReferenceGeometry::boundary_planes`]) the single pass is kept: the
    /// rows there are one-sided and see their own displacement, and the second pass only
    /// widened the load (pinched cylinder −7.3 % against −3.0 %; docs/theory.md §7). By
    /// default such an edge is a mirror plane, a full neighbourhood, and the two passes
    /// apply there too.
    #[default]
    Smoothed,
    /// The whole force (moment) on the one particle: `f_p = F`. Its conjugate displacement
    /// is the particle's own `u_p`. On a particle whose neighbourhood is point-symmetric
    /// (`σ_p = Σ_j V0_j g_pj = 0`) its own gradient does not see it, and the load drives the
    /// odd–even mode that only the stabilisation resists (docs/theory.md §7, §10).
    Nodal,
}

impl PointLoadDistribution {
    /// The interpolant this distribution loads through at real particle `particle`
    /// (`None` for [`Self::Nodal`]: the particle alone).
    ///
    /// Errors: those of [`PointInterpolant::at_particle`] and [`PointInterpolant::smoothed`].
    pub fn at_particle(
        self,
        geo: &ReferenceGeometry,
        kernel: &dyn Kernel,
        particle: usize,
    ) -> Result<Option<PointInterpolant>> {
        if self == Self::Nodal {
            return Ok(None);
        }
        let ip = PointInterpolant::at_particle(geo, kernel, particle)?;
        self.finish(ip, geo, kernel).map(Some)
    }

    /// The interpolant this distribution loads through at the point `point` \[m\]
    /// ([`Self::Nodal`] reads as [`Self::Consistent`] there).
    ///
    /// Errors: those of [`PointInterpolant::at_point`] and [`PointInterpolant::smoothed`].
    pub fn at_point(
        self,
        geo: &ReferenceGeometry,
        kernel: &dyn Kernel,
        point: Vector3<f64>,
    ) -> Result<PointInterpolant> {
        let ip = PointInterpolant::at_point(geo, kernel, point)?;
        self.finish(ip, geo, kernel)
    }

    /// The single pass `ip` as this distribution uses it: [`Self::Smoothed`] composes it
    /// with the smoothing pass unless its support reaches a symmetry plane given as a
    /// boundary condition ([`ReferenceGeometry::boundary_planes`]), where the single pass
    /// is kept (see [`Self::Smoothed`]).
    fn finish(
        self,
        ip: PointInterpolant,
        geo: &ReferenceGeometry,
        kernel: &dyn Kernel,
    ) -> Result<PointInterpolant> {
        let at_boundary_plane = boundary_planes_within(geo, &ip.point, ip.reach(kernel))
            .next()
            .is_some();
        match self {
            Self::Smoothed if !at_boundary_plane => ip.smoothed(geo, kernel),
            _ => Ok(ip),
        }
    }
}

/// Largest accepted condition number of the interpolant's moment matrix `M` \[-\] (with
/// the offsets scaled by `h_p`, `M` is of order one on any two-dimensional neighbourhood);
/// above it (a neighbourhood that is collinear or a single particle) the interpolant falls
/// back to the Shepard weights `N_j = w_j / Σ_k w_k`, which keep `Σ N_j = 1` but not the
/// first moment ([`PointInterpolant::linear`] is then `false`).
pub const INTERPOLANT_MAX_CONDITION: f64 = 1e6;

/// A point of the reference surface lies on the shell when its distance from the nearest
/// particle `k` is at most this many smoothing lengths `h_k` \[-\], and its distance from
/// `k`'s tangent plane at most [`MAX_NORMAL_OFFSET`] `× h_k`.
pub const MAX_POINT_DISTANCE: f64 = 1.0;

/// See [`MAX_POINT_DISTANCE`] \[-\].
pub const MAX_NORMAL_OFFSET: f64 = 0.25;

/// Largest ratio \[-\] between the two principal spacings of the layout that the
/// interpolant's support follows ([`PointInterpolant::stretch`]); a more stretched cell is
/// read as this ratio about its mean spacing.
pub const MAX_SUPPORT_STRETCH: f64 = 6.0;

/// The kernel interpolant at one point `x_p` of the reference surface, folded onto the real
/// particles: `u_h(x_p) = Σ_s W_s u_s` \[m\] and `θ_h(x_p) = Σ_s Θ_s θ_s`.
///
/// Without symmetry planes `W_s = Θ_s = N_s I`. With them
/// ([`crate::solve::SimulationBuilder::symmetry_plane`]) a mirror particle `g` of source `s`
/// under the image `T` moves as `u_g = T u_s`, `ω_g = det(T) T ω_s`, so
/// `W_s = N_s I + Σ_{g→s} N_g T_g`, `Θ_s = N_s I + Σ_{g→s} N_g det(T_g) T_g` (symmetric:
/// `f_s = W_s F` is the load's force on `s`). Symmetry planes given as boundary conditions
/// ([`crate::shell::ReferenceGeometry::boundary_planes`]) enter the same way: the images
/// `T X_s + c` of the real particles across every such plane the support `2 h_p` crosses
/// (and their compositions for perpendicular planes) are added to the fit with their
/// sources' areas and folded back, so a cut model's weights are the full model's.
#[derive(Debug, Clone, PartialEq)]
pub struct PointInterpolant {
    /// The point `x_p` \[m\].
    pub point: Vector3<f64>,
    /// The nearest real particle (its normal and tangents frame the offsets `ξ`, its
    /// smoothing length is `h_p`).
    pub nearest: usize,
    /// Smoothing length `h_p` \[m\] of the weights (support `2 h_p` in the stretched
    /// distance, see [`Self::stretch`]).
    pub smoothing: f64,
    /// The support's shape in the tangent frame of [`Self::nearest`] \[-\]: the weights
    /// are `w_j = V0_j W(ρ_j, h_p)` with `ρ_j² = |A⁻¹ ξ_j|² + (n·(X_j − x_p))²`, where
    /// `A` (symmetric, `det A = 1`) is [`crate::sph::unit_stretch`] of the kernel-weighted
    /// mean cell shape [`crate::sph::cell_shape`] of the nearest particle and its
    /// neighbours. On a layout of one spacing `A = I`; on a grid of spacings `dx × dy` the
    /// support spans `2 h_p √(dx/dy)` along `x` and `2 h_p √(dy/dx)` along `y`, the same
    /// number of particle rows in both directions as on a square grid (docs/theory.md §7).
    pub stretch: Matrix2<f64>,
    /// The real particles with a nonzero weight, ascending.
    pub particles: Vec<u32>,
    /// `W_s` per listed particle \[-\] (translations).
    pub translation: Vec<Matrix3<f64>>,
    /// `Θ_s` per listed particle \[-\] (rotations, axial vectors).
    pub rotation: Vec<Matrix3<f64>>,
    /// Whether the weights reproduce linear fields (`false`: the Shepard fallback of
    /// [`INTERPOLANT_MAX_CONDITION`], here or, for [`Self::smoothed`], at one of the
    /// support's particles).
    pub linear: bool,
}

/// One particle or image within the support of a point: its real source `s`, the image
/// `T` (identity for the particle itself) with `det T`, its weight `w_j` and basis `p_j`.
struct Contribution {
    source: usize,
    image: Matrix3<f64>,
    det: f64,
    weight: f64,
    basis: Vector3<f64>,
}

/// Weights being folded onto the real particles: per source, `(W_s, Θ_s)`.
type Folded = BTreeMap<u32, (Matrix3<f64>, Matrix3<f64>)>;

/// The folded weights as the interpolant's arrays (particles ascending).
fn unfold(fold: Folded) -> (Vec<u32>, Vec<Matrix3<f64>>, Vec<Matrix3<f64>>) {
    let mut particles = Vec::with_capacity(fold.len());
    let mut translation = Vec::with_capacity(fold.len());
    let mut rotation = Vec::with_capacity(fold.len());
    for (s, (a, b)) in fold {
        particles.push(s);
        translation.push(a);
        rotation.push(b);
    }
    (particles, translation, rotation)
}

/// The symmetry planes given as boundary conditions that lie closer than `reach` \[m\] to
/// `point` (the ones a support of that radius crosses).
fn boundary_planes_within<'a>(
    geo: &'a ReferenceGeometry,
    point: &'a Vector3<f64>,
    reach: f64,
) -> impl Iterator<Item = &'a SymmetryPlane> + 'a {
    geo.boundary_planes
        .iter()
        .filter(move |p| p.distance(point).abs() < reach)
}

/// The farthest reach \[m\] of a support of radius `radius` in the stretched distance
/// of [`PointInterpolant::stretch`]: `radius` times the stretch's largest eigenvalue.
fn stretched_reach(radius: f64, stretch: &Matrix2<f64>) -> f64 {
    radius * stretch.symmetric_eigenvalues().max()
}

/// The tangent frame `[e1 e2]` of particle `i` (3 × 2).
fn frame(geo: &ReferenceGeometry, i: usize) -> Matrix3x2<f64> {
    Matrix3x2::from_columns(&[geo.e1[i], geo.e2[i]])
}

/// The cell shape `S_i` \[m²\] of real particle `i` in its tangent frame
/// ([`crate::sph::cell_shape`] of its neighbours' tangent offsets, mirror particles
/// included, pairs hidden by a cut left out).
fn particle_cell(geo: &ReferenceGeometry, i: usize) -> Option<Matrix2<f64>> {
    let e = frame(geo, i);
    let nb = &geo.neighbours;
    let offsets: Vec<Vector2<f64>> = nb.index[nb.range(i)]
        .iter()
        .map(|&j| e.transpose() * (geo.position[j as usize] - geo.position[i]))
        .collect();
    cell_shape(&offsets)
}

/// The support's stretch at real particle `i` (see [`PointInterpolant::stretch`]): the unit
/// stretch of the mean cell shape `S̄ = Σ_j w_ij Eᵢᵀ E_j S_j E_jᵀ Eᵢ / Σ_j w_ij` over `i`
/// and its real neighbours (`w_ij = V0_j W(|X_j − X_i|, h_i)`, `E` the tangent frames), the
/// identity where no cell is bounded.
fn support_stretch(geo: &ReferenceGeometry, kernel: &dyn Kernel, i: usize) -> Matrix2<f64> {
    let (ei, h) = (frame(geo, i), geo.smoothing[i]);
    let nb = &geo.neighbours;
    let mut sum = Matrix2::zeros();
    let mut total = 0.0;
    let own = std::iter::once(i as u32);
    for j in own.chain(nb.index[nb.range(i)].iter().copied()) {
        let j = j as usize;
        if j >= geo.len() {
            continue;
        }
        let Some(s) = particle_cell(geo, j) else {
            continue;
        };
        let w = geo.area[j] * kernel.w((geo.position[j] - geo.position[i]).norm(), h);
        let ej = frame(geo, j);
        let m = ei.transpose() * ej;
        sum += m * s * m.transpose() * w;
        total += w;
    }
    if total > 0.0 {
        unit_stretch(&(sum / total), MAX_SUPPORT_STRETCH).unwrap_or_else(Matrix2::identity)
    } else {
        Matrix2::identity()
    }
}

impl PointInterpolant {
    /// The interpolant at real particle `particle`'s reference position.
    ///
    /// Errors: [`ShellError::NoSuchParticle`] for an index out of range.
    pub fn at_particle(
        geo: &ReferenceGeometry,
        kernel: &dyn Kernel,
        particle: usize,
    ) -> Result<Self> {
        if particle >= geo.len() {
            return Err(ShellError::NoSuchParticle {
                what: "point interpolant",
                particle,
                count: geo.len(),
            });
        }
        Self::build(geo, kernel, geo.position[particle], particle)
    }

    /// The interpolant at the point `point` \[m\] of the reference surface.
    ///
    /// Errors: a non-finite point ([`ShellError::InvalidParameter`]); a point farther than
    /// [`MAX_POINT_DISTANCE`] `× h_k` from the nearest particle `k`, or farther than
    /// [`MAX_NORMAL_OFFSET`] `× h_k` from its tangent plane ([`ShellError::PointOffShell`]).
    pub fn at_point(
        geo: &ReferenceGeometry,
        kernel: &dyn Kernel,
        point: Vector3<f64>,
    ) -> Result<Self> {
        if !point.iter().all(|c| c.is_finite()) {
            return Err(ShellError::InvalidParameter {
                name: "point",
                value: point
                    .iter()
                    .copied()
                    .find(|c| !c.is_finite())
                    .unwrap_or(0.0),
                reason: "must be finite",
            });
        }
        let n = geo.len();
        let nearest = (0..n)
            .min_by(|&a, &b| {
                (geo.position[a] - point)
                    .norm_squared()
                    .total_cmp(&(geo.position[b] - point).norm_squared())
            })
            .ok_or(ShellError::NoParticles)?;
        let h = geo.smoothing[nearest];
        let off = point - geo.position[nearest];
        let (distance, normal) = (off.norm(), geo.normal[nearest].dot(&off).abs());
        if !(distance <= MAX_POINT_DISTANCE * h && normal <= MAX_NORMAL_OFFSET * h) {
            return Err(ShellError::PointOffShell {
                point: [point.x, point.y, point.z],
                particle: nearest,
                distance,
                normal_offset: normal,
                smoothing: h,
            });
        }
        Self::build(geo, kernel, point, nearest)
    }

    fn build(
        geo: &ReferenceGeometry,
        kernel: &dyn Kernel,
        point: Vector3<f64>,
        nearest: usize,
    ) -> Result<Self> {
        let h = geo.smoothing[nearest];
        let (e1, e2, n0) = (geo.e1[nearest], geo.e2[nearest], geo.normal[nearest]);
        let stretch = support_stretch(geo, kernel, nearest);
        let inv = stretch.try_inverse().unwrap_or_else(Matrix2::identity);
        let reach = kernel.support_radius(h);
        let total = geo.position.len();
        // the particles, the mirror ghosts folded onto their sources, and the images across
        // the boundary symmetry planes the support reaches
        let ghosts = geo.ghosts();
        let mut near: Vec<Contribution> = Vec::new();
        let mut m = Matrix3::zeros();
        let mut add = |s: usize, (t, det): (Matrix3<f64>, f64), x: Vector3<f64>, area: f64| {
            let r = x - point;
            let xi = inv * Vector2::new(e1.dot(&r), e2.dot(&r));
            let d = (xi.norm_squared() + n0.dot(&r).powi(2)).sqrt();
            if d >= reach {
                return;
            }
            let w = area * kernel.w(d, h);
            if w <= 0.0 {
                return;
            }
            let p = Vector3::new(1.0, e1.dot(&r) / h, e2.dot(&r) / h);
            m += p * p.transpose() * w;
            near.push(Contribution {
                source: s,
                image: t,
                det,
                weight: w,
                basis: p,
            });
        };
        for j in 0..total {
            let (s, t) = if j < geo.len() {
                (j, (Matrix3::identity(), 1.0))
            } else {
                let (s, im) = ghosts.of(j);
                (s, (im.matrix, im.det))
            };
            add(s, t, geo.position[j], geo.area[j]);
        }
        // the boundary planes the support crosses, and their perpendicular compositions
        let widest = stretched_reach(reach, &stretch);
        let crossed: Vec<SymmetryPlane> = boundary_planes_within(geo, &point, widest)
            .copied()
            .collect();
        for im in plane_images(&crossed) {
            for j in 0..geo.len() {
                let x = im.matrix * geo.position[j] + im.shift;
                add(j, (im.matrix, im.det), x, geo.area[j]);
            }
        }
        let sum: f64 = near.iter().map(|q| q.weight).sum();
        if !(sum > 0.0 && sum.is_finite()) {
            return Err(ShellError::PointOffShell {
                point: [point.x, point.y, point.z],
                particle: nearest,
                distance: (point - geo.position[nearest]).norm(),
                normal_offset: geo.normal[nearest]
                    .dot(&(point - geo.position[nearest]))
                    .abs(),
                smoothing: h,
            });
        }
        let eig = m.symmetric_eigenvalues();
        let (lo, hi) = (eig.min(), eig.max());
        let c = (lo > 0.0 && hi / lo <= INTERPOLANT_MAX_CONDITION)
            .then(|| m.cholesky().map(|ch| ch.solve(&Vector3::x())))
            .flatten();
        let linear = c.is_some();
        let mut fold = Folded::new();
        for q in &near {
            let nj = match &c {
                Some(c) => q.weight * c.dot(&q.basis),
                None => q.weight / sum,
            };
            let e = fold
                .entry(q.source as u32)
                .or_insert((Matrix3::zeros(), Matrix3::zeros()));
            e.0 += q.image * nj;
            e.1 += q.image * (q.det * nj);
        }
        let (particles, translation, rotation) = unfold(fold);
        Ok(Self {
            point,
            nearest,
            smoothing: h,
            stretch,
            particles,
            translation,
            rotation,
            linear,
        })
    }

    /// The interpolant of the kernel-smoothed field, `N ∘ N`: `ū_h(x_p) = Σ_j W_j ū_j` with
    /// every particle's smoothed value `ū_j = Σ_k W^(j)_k u_k` read by this interpolant's
    /// rule at its own reference position `X_j` (images and folding as there), so
    /// `W̄_k = Σ_j W_j W^(j)_k` and `Θ̄_k = Σ_j Θ_j Θ^(j)_k`. Both factors reproduce linear
    /// fields, so the composition does too (`Σ_k W̄_k = I` without symmetry planes, the
    /// first moment zero); it spreads over `4 h` and its transfer function is the square of
    /// the single pass's, which on a grid leaves 2.6 % of the load in the line odd–even
    /// modes (16 % with one pass; docs/theory.md §7, [`PointLoadDistribution::Smoothed`]).
    /// Cost: one more interpolant per particle of the support.
    ///
    /// Errors: those of [`Self::at_particle`] for the support's particles.
    pub fn smoothed(&self, geo: &ReferenceGeometry, kernel: &dyn Kernel) -> Result<Self> {
        let mut fold = Folded::new();
        let mut linear = self.linear;
        for ((&j, wj), tj) in self
            .particles
            .iter()
            .zip(&self.translation)
            .zip(&self.rotation)
        {
            let inner = Self::at_particle(geo, kernel, j as usize)?;
            linear &= inner.linear;
            for ((&k, wk), tk) in inner
                .particles
                .iter()
                .zip(&inner.translation)
                .zip(&inner.rotation)
            {
                let e = fold
                    .entry(k)
                    .or_insert((Matrix3::zeros(), Matrix3::zeros()));
                e.0 += wj * wk;
                e.1 += tj * tk;
            }
        }
        let (particles, translation, rotation) = unfold(fold);
        Ok(Self {
            point: self.point,
            nearest: self.nearest,
            smoothing: self.smoothing,
            stretch: self.stretch,
            particles,
            translation,
            rotation,
            linear,
        })
    }

    /// The farthest the support reaches from the point \[m\]: `2 h_p` (the kernel's
    /// support radius) times the largest eigenvalue of [`Self::stretch`] (for
    /// [`Self::smoothed`], the reach of the first pass).
    pub fn reach(&self, kernel: &dyn Kernel) -> f64 {
        stretched_reach(kernel.support_radius(self.smoothing), &self.stretch)
    }

    /// `Σ_s W_s v_s`: the interpolated value at the point of a nodal (translational) field
    /// `v` over the real particles (displacements \[m\], velocities \[m/s\], ...). Entries
    /// beyond `v.len()` are skipped.
    pub fn interpolate(&self, v: &[Vector3<f64>]) -> Vector3<f64> {
        self.particles
            .iter()
            .zip(&self.translation)
            .filter_map(|(&s, w)| v.get(s as usize).map(|x| w * x))
            .sum()
    }

    /// `Σ_s Θ_s θ_s`: the interpolated value of a nodal axial field (rotations,
    /// angular velocities \[rad/s\]).
    pub fn interpolate_axial(&self, v: &[Vector3<f64>]) -> Vector3<f64> {
        self.particles
            .iter()
            .zip(&self.rotation)
            .filter_map(|(&s, w)| v.get(s as usize).map(|x| w * x))
            .sum()
    }

    /// The nodal forces `f_s = W_s F` \[N\] of a point force `F` \[N\] at the point, the
    /// variation of the potential `−F·u_h(x_p)`, one per [`Self::particles`].
    pub fn forces(&self, force: &Vector3<f64>) -> Vec<Vector3<f64>> {
        self.translation
            .iter()
            .map(|w| w.transpose() * force)
            .collect()
    }

    /// The nodal torques `τ_s = Θ_s M` \[N·m\] of a point moment `M` \[N·m\] at the point.
    pub fn torques(&self, moment: &Vector3<f64>) -> Vec<Vector3<f64>> {
        self.rotation
            .iter()
            .map(|w| w.transpose() * moment)
            .collect()
    }
}
