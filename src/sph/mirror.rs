//! Symmetry planes by mirror (ghost) particles.
//!
//! A symmetry plane through `p` with unit normal `m` reflects by `R = I - 2 m mᵀ` and
//! `c = 2 (p·m) m`: the image of a point is `R X + c`, of a vector (a normal, a director, a
//! velocity) `R v`, of an axial vector (an angular velocity, a rotation vector)
//! `det(R) R ω = -R ω`. For every particle `s` within the kernel support of the plane a
//! *ghost* `g` is added with `X_g = R X_s + c`, the source's area, thickness and smoothing
//! length and the reflected normal and frame; with several pairwise perpendicular planes
//! the compositions (ghosts of ghosts, e.g. at the corner of a quarter plate) are added
//! too, each an involution `T = R_a R_b ...` (`T² = I`, `Tᵀ = T`). Ghosts are neighbours of
//! the real particles only: they have no neighbour row of their own and carry no energy,
//! mass or force. Their state is the image of their source's.
//!
//! Why this is exact (docs/theory.md §10): with `U = Σ_{i real} V0_i Ψ(F_i)` and `F_i` built
//! from all neighbours, ghosts included (`x_g = T x_s + c_T`, `d_g = T d_s`), the derivative
//! `-∂U/∂x_k` has, besides the usual terms, `-Σ_{i: T(k) ∈ N(i)} T (V0 Pa)_i w_{i,T(k)}`.
//! Because `|X_i - T X_k| = |T X_i - X_k|`, `T(k) ∈ N(i) ⟺ T(i) ∈ N(k)`, so the sum is a
//! gather over `k`'s own ghost neighbours `T(i)` with the conjugate `(V0 Pa)_{T(i)} =
//! T (V0 Pa)_i` and the reverse weight `w_{i,T(k)}` (the gradient in `i`'s row towards
//! `k`'s image): the existing force pass with ghost conjugates and a reverse-pair look-up
//! through the image ([`Ghosts::image_of`]).

use nalgebra::{Matrix3, Vector3};

use crate::error::{Result, ShellError};

/// A plane of mirror symmetry of the model: through `point` \[m\] with unit `normal`
/// (either orientation; the model must lie on one side).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SymmetryPlane {
    /// A point of the plane \[m\].
    pub point: Vector3<f64>,
    /// Unit normal of the plane.
    pub normal: Vector3<f64>,
}

impl SymmetryPlane {
    /// The plane through `point` \[m\] with normal `normal` (normalised here).
    ///
    /// Errors: [`ShellError::InvalidParameter`] for a non-finite point or a zero or
    /// non-finite normal.
    pub fn new(point: Vector3<f64>, normal: Vector3<f64>) -> Result<Self> {
        if !point.iter().all(|c| c.is_finite()) {
            return Err(ShellError::InvalidParameter {
                name: "symmetry plane point",
                value: f64::NAN,
                reason: "must be finite",
            });
        }
        let len = normal.norm();
        if !(len.is_finite() && len > 0.0) {
            return Err(ShellError::InvalidParameter {
                name: "symmetry plane normal",
                value: len,
                reason: "must be finite and non-zero",
            });
        }
        Ok(Self {
            point,
            normal: normal / len,
        })
    }
    /// Signed distance `(X - p)·m` \[m\] of `x` from the plane.
    #[inline]
    pub fn distance(&self, x: &Vector3<f64>) -> f64 {
        (x - self.point).dot(&self.normal)
    }
    /// The reflection `(R, c)`: `R = I - 2 m mᵀ`, `c = 2 (p·m) m`.
    pub fn reflection(&self) -> (Matrix3<f64>, Vector3<f64>) {
        let m = self.normal;
        (
            Matrix3::identity() - m * m.transpose() * 2.0,
            m * (2.0 * self.point.dot(&m)),
        )
    }
}

/// One image transform `X ↦ T X + c` (a reflection or a composition of perpendicular
/// reflections).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Image {
    /// The orthogonal part `T` (symmetric, `T² = I`).
    pub matrix: Matrix3<f64>,
    /// The shift `c` \[m\].
    pub shift: Vector3<f64>,
    /// `det T` (`-1` for one reflection, `+1` for two, ...): axial vectors map by
    /// `det(T) T`.
    pub det: f64,
    /// The planes composed, as bits of their indices.
    pub planes: u32,
}

/// The image transforms of `planes` (at most 32): every non-empty subset of pairwise
/// perpendicular planes (normals within 1e-9 of perpendicular), composed in index order,
/// in the order of the subsets' bit masks — each plane's reflection first, then e.g. the
/// corner image of two.
pub fn plane_images(planes: &[SymmetryPlane]) -> Vec<Image> {
    let mut images = Vec::new();
    for mask in 1u32..(1 << planes.len()) {
        let members: Vec<usize> = (0..planes.len()).filter(|k| mask & (1 << k) != 0).collect();
        let perpendicular = members.iter().all(|&a| {
            members
                .iter()
                .all(|&b| a == b || planes[a].normal.dot(&planes[b].normal).abs() < 1e-9)
        });
        if !perpendicular {
            continue;
        }
        let (mut t, mut c) = (Matrix3::identity(), Vector3::zeros());
        for &k in &members {
            let (r, ck) = planes[k].reflection();
            // X ↦ r (t X + c) + ck
            t = r * t;
            c = r * c + ck;
        }
        images.push(Image {
            matrix: t,
            shift: c,
            det: if members.len() % 2 == 1 { -1.0 } else { 1.0 },
            planes: mask,
        });
    }
    images
}

/// The ghost particles of a set of symmetry planes: ghost `g` (global index `real + g`)
/// is the image [`Self::image`]`[g]` of the real particle [`Self::source`]`[g]`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Ghosts {
    /// Number of real particles `n`; ghosts have global indices `n..n + len`.
    pub real: usize,
    /// Source (real) particle of every ghost.
    pub source: Vec<u32>,
    /// Index into [`Self::images`] of every ghost.
    pub image: Vec<u8>,
    /// The image transforms.
    pub images: Vec<Image>,
    /// Per image, per real particle, the global index of its ghost (`u32::MAX`: none).
    lookup: Vec<Vec<u32>>,
    /// Per real particle, the bits of the planes it lies on.
    on_plane: Vec<u32>,
}

/// A particle lies on a plane when its distance is below this fraction of the smallest
/// smoothing length \[-\].
pub const ON_PLANE_TOLERANCE: f64 = 1e-6;

impl Ghosts {
    /// The ghosts of the particles at `positions` \[m\] for `planes`: every particle whose
    /// distance from each plane of an image is below `reach` \[m\] (the largest pair
    /// support) gets a ghost under that image. Images are the single planes and the
    /// compositions of pairwise perpendicular planes.
    ///
    /// Errors ([`ShellError::InvalidParameter`], [`ShellError::Geometry`]): particles on
    /// both sides of a plane, a plane no particle is within `reach` of, more than 8
    /// planes, and two coincident planes.
    pub fn new(
        planes: &[SymmetryPlane],
        positions: &[Vector3<f64>],
        reach: f64,
        tolerance: f64,
    ) -> Result<Self> {
        let n = positions.len();
        if planes.is_empty() {
            return Ok(Self {
                real: n,
                ..Self::default()
            });
        }
        if planes.len() > 8 {
            return Err(ShellError::InvalidParameter {
                name: "symmetry planes",
                value: planes.len() as f64,
                reason: "at most 8 symmetry planes",
            });
        }
        // distance of every particle from every plane, oriented towards the model
        let mut dist = vec![vec![0.0; n]; planes.len()];
        let mut on_plane = vec![0u32; n];
        for (k, pl) in planes.iter().enumerate() {
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for x in positions {
                let s = pl.distance(x);
                lo = lo.min(s);
                hi = hi.max(s);
            }
            if lo < -tolerance && hi > tolerance {
                return Err(ShellError::Geometry(format!(
                    "symmetry plane {k} (point {:?}, normal {:?}) has particles on both sides \
                     ({lo:.3e} .. {hi:.3e} m): give only the part of the model on one side",
                    pl.point.as_slice(),
                    pl.normal.as_slice()
                )));
            }
            if lo >= -tolerance && hi <= tolerance {
                return Err(ShellError::Geometry(format!(
                    "symmetry plane {k} contains every particle: the model lies in the plane"
                )));
            }
            let sign = if hi > tolerance { 1.0 } else { -1.0 };
            for (i, x) in positions.iter().enumerate() {
                let s = (sign * pl.distance(x)).max(0.0);
                dist[k][i] = s;
                if s <= tolerance {
                    on_plane[i] |= 1 << k;
                }
            }
            if !dist[k].iter().any(|&s| s < reach) {
                return Err(ShellError::Geometry(format!(
                    "symmetry plane {k} (point {:?}, normal {:?}) is not within the kernel \
                     support ({reach:.3e} m) of any particle: it does not touch the model",
                    pl.point.as_slice(),
                    pl.normal.as_slice()
                )));
            }
        }
        for a in 0..planes.len() {
            for b in 0..a {
                let (pa, pb) = (&planes[a], &planes[b]);
                if pa.normal.cross(&pb.normal).norm() < 1e-9
                    && pa.distance(&pb.point).abs() < tolerance
                {
                    return Err(ShellError::Geometry(format!(
                        "symmetry planes {b} and {a} coincide"
                    )));
                }
            }
        }
        let images = plane_images(planes);
        let mut source = Vec::new();
        let mut image = Vec::new();
        let mut lookup = vec![vec![u32::MAX; n]; images.len()];
        for (m, im) in images.iter().enumerate() {
            for i in 0..n {
                let near = (0..planes.len())
                    .filter(|k| im.planes & (1 << k) != 0)
                    .all(|k| dist[k][i] < reach);
                if near {
                    lookup[m][i] = (n + source.len()) as u32;
                    source.push(i as u32);
                    image.push(m as u8);
                }
            }
        }
        Ok(Self {
            real: n,
            source,
            image,
            images,
            lookup,
            on_plane,
        })
    }

    /// Whether mirror particles realise `planes` exactly for the particles at `positions`
    /// \[m\]: [`Self::new`] accepts them (the model on one side of each, every plane within
    /// `reach` \[m\] of a particle, none coincident) and their images close, that is every
    /// two planes are perpendicular (their compositions are formed) or no particle lies
    /// within `reach` of both (no neighbourhood needs an image of an image that is not
    /// formed, as at the corner of a wedge of 60°).
    pub fn complete(
        planes: &[SymmetryPlane],
        positions: &[Vector3<f64>],
        reach: f64,
        tolerance: f64,
    ) -> bool {
        if Self::new(planes, positions, reach, tolerance).is_err() {
            return false;
        }
        (0..planes.len()).all(|a| {
            (0..a).all(|b| {
                let (pa, pb) = (&planes[a], &planes[b]);
                pa.normal.dot(&pb.normal).abs() < 1e-9
                    || !positions
                        .iter()
                        .any(|x| pa.distance(x).abs() < reach && pb.distance(x).abs() < reach)
            })
        })
    }

    /// Number of ghosts.
    pub fn len(&self) -> usize {
        self.source.len()
    }
    /// Whether there are no ghosts (no symmetry plane).
    pub fn is_empty(&self) -> bool {
        self.source.is_empty()
    }
    /// Real particles plus ghosts.
    pub fn total(&self) -> usize {
        self.real + self.source.len()
    }
    /// `(source, image)` of the global index `j >= real`.
    #[inline]
    pub fn of(&self, j: usize) -> (usize, &Image) {
        let g = j - self.real;
        (
            self.source[g] as usize,
            &self.images[self.image[g] as usize],
        )
    }
    /// An index for the image `images[image]` of real particle `s` whether or not that
    /// ghost exists: `real + len + image · real + s` (past the ghosts). The tangent of a
    /// term that reaches an image of a particle beyond the ghosts' band (the
    /// stabilisation's `F_g = T F_s T` of a ghost reads its source's whole row) names it
    /// so; [`Self::resolve`] reads it back.
    #[inline]
    pub fn virtual_index(&self, s: usize, image: usize) -> usize {
        self.total() + image * self.real + s
    }
    /// `(source, image)` of an index: `(p, None)` for a real particle, the ghost's source
    /// and image for `real ≤ p < real + len`, and the pair of [`Self::virtual_index`]
    /// beyond.
    #[inline]
    pub fn resolve(&self, p: usize) -> (usize, Option<&Image>) {
        if p < self.real {
            (p, None)
        } else if p < self.total() {
            let (s, im) = self.of(p);
            (s, Some(im))
        } else {
            let v = p - self.total();
            (v % self.real, Some(&self.images[v / self.real]))
        }
    }
    /// The index of the image with the plane bits `planes` in [`Self::images`] (the
    /// images of perpendicular planes compose by the exclusive or of their bits), `None`
    /// for `0` (the identity) or a composition that is not formed.
    pub fn image_with_planes(&self, planes: u32) -> Option<usize> {
        self.images.iter().position(|im| im.planes == planes)
    }
    /// The global index of the ghost of real particle `i` under the image of ghost `j`
    /// (`j >= real`), if it exists.
    #[inline]
    pub fn image_of(&self, i: usize, j: usize) -> Option<usize> {
        let m = self.image[j - self.real] as usize;
        let k = self.lookup[m][i];
        (k != u32::MAX).then_some(k as usize)
    }
    /// The bits of the planes real particle `i` lies on (within the tolerance of
    /// [`Self::new`]).
    pub fn planes_of(&self, i: usize) -> u32 {
        self.on_plane.get(i).copied().unwrap_or(0)
    }
    /// The unit normal of the plane real particle `i` lies on, when it lies on exactly
    /// one (from its reflection `T = I − 2 m mᵀ`: `m mᵀ = (I − T)/2`).
    pub(crate) fn single_plane_normal(&self, i: usize) -> Option<Vector3<f64>> {
        let bits = self.planes_of(i);
        if bits.count_ones() != 1 {
            return None;
        }
        let im = &self.images[self.image_with_planes(bits)?];
        let mm = (Matrix3::identity() - im.matrix) * 0.5;
        let c = (0..3).max_by(|&a, &b| mm[(a, a)].total_cmp(&mm[(b, b)]))?;
        Some(mm.column(c) / mm[(c, c)].sqrt())
    }
    /// Whether `j` is a ghost of real particle `i` that coincides with it (`i` on every
    /// plane of the image): such a pair has zero gradient and is skipped.
    #[inline]
    pub fn is_own_image(&self, i: usize, j: usize) -> bool {
        if j < self.real {
            return false;
        }
        let (s, im) = self.of(j);
        s == i && self.on_plane[i] & im.planes == im.planes
    }

    /// Extend `out` to `real + len` points: `out[..real] = x`, ghosts `T x_s + c`.
    pub fn extend_points(&self, x: &[Vector3<f64>], out: &mut Vec<Vector3<f64>>) {
        out.clear();
        out.extend_from_slice(x);
        out.extend(self.source.iter().zip(&self.image).map(|(&s, &m)| {
            let im = &self.images[m as usize];
            im.matrix * x[s as usize] + im.shift
        }));
    }
    /// Extend `out` with vectors (`T v_s`; `axial`: `det(T) T v_s`).
    pub fn extend_vectors(&self, v: &[Vector3<f64>], axial: bool, out: &mut Vec<Vector3<f64>>) {
        out.clear();
        out.extend_from_slice(v);
        out.extend(self.source.iter().zip(&self.image).map(|(&s, &m)| {
            let im = &self.images[m as usize];
            let r = im.matrix * v[s as usize];
            if axial { r * im.det } else { r }
        }));
    }
    /// Extend `out` with a per-particle scalar copied from the source.
    pub fn extend_scalars(&self, v: &[f64], out: &mut Vec<f64>) {
        out.clear();
        out.extend_from_slice(v);
        out.extend(self.source.iter().map(|&s| v[s as usize]));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_planes_are_rejected() {
        let o = Vector3::zeros();
        assert!(SymmetryPlane::new(o, Vector3::zeros()).is_err());
        assert!(SymmetryPlane::new(o, Vector3::new(f64::NAN, 0.0, 1.0)).is_err());
        assert!(SymmetryPlane::new(Vector3::new(f64::INFINITY, 0.0, 0.0), Vector3::x()).is_err());
        let x = vec![Vector3::new(-1.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0)];
        let pl = SymmetryPlane::new(o, Vector3::x()).unwrap();
        assert!(Ghosts::new(&[pl], &x, 0.5, 1e-9).is_err());
        let far = SymmetryPlane::new(Vector3::new(-5.0, 0.0, 0.0), Vector3::x()).unwrap();
        assert!(Ghosts::new(&[far], &x, 0.5, 1e-9).is_err());
    }

    #[test]
    fn images_close_for_perpendicular_or_apart_planes_only() {
        // a strip 0 ≤ x ≤ 1 of particles 0.1 apart on y = 0 .. 0.3
        let x: Vec<_> = (0..11)
            .flat_map(|a| (0..4).map(move |b| Vector3::new(a as f64 * 0.1, b as f64 * 0.1, 0.0)))
            .collect();
        let px = SymmetryPlane::new(Vector3::zeros(), Vector3::x()).unwrap();
        let py = SymmetryPlane::new(Vector3::zeros(), Vector3::y()).unwrap();
        let far = SymmetryPlane::new(Vector3::new(1.0, 0.0, 0.0), Vector3::x()).unwrap();
        let wedge = SymmetryPlane::new(Vector3::zeros(), Vector3::new(1.0, 1.0, 0.0)).unwrap();
        let mid = SymmetryPlane::new(Vector3::new(0.5, 0.0, 0.0), Vector3::x()).unwrap();
        assert!(Ghosts::complete(&[px, py], &x, 0.25, 1e-9));
        // parallel and apart by more than the reach: no particle needs both
        assert!(Ghosts::complete(&[px, far], &x, 0.25, 1e-9));
        // the same two planes with a reach across the whole strip
        assert!(!Ghosts::complete(&[px, far], &x, 1.5, 1e-9));
        // oblique planes that meet at the model: the corner images are not formed
        assert!(!Ghosts::complete(&[py, wedge], &x, 0.25, 1e-9));
        // particles on both sides
        assert!(!Ghosts::complete(&[mid], &x, 0.25, 1e-9));
    }

    #[test]
    fn corner_images_compose_and_invert() {
        let x: Vec<_> = (0..4)
            .flat_map(|a| (0..4).map(move |b| Vector3::new(a as f64 * 0.1, b as f64 * 0.1, 0.0)))
            .collect();
        let px = SymmetryPlane::new(Vector3::zeros(), Vector3::x()).unwrap();
        let py = SymmetryPlane::new(Vector3::zeros(), -Vector3::y()).unwrap();
        let g = Ghosts::new(&[px, py], &x, 0.25, 1e-9).unwrap();
        assert_eq!(g.images.len(), 3);
        let mut pts = Vec::new();
        g.extend_points(&x, &mut pts);
        for (j, p) in pts.iter().enumerate().skip(g.real) {
            let (s, im) = g.of(j);
            // T² = I and the image of the source is the ghost
            assert!((im.matrix * im.matrix - Matrix3::identity()).norm() < 1e-15);
            assert!((im.matrix * x[s] + im.shift - p).norm() < 1e-15);
            // beyond every plane of its image (plane 0: x = 0, plane 1: y = 0)
            assert!(im.planes & 1 == 0 || p.x <= 0.0);
            assert!(im.planes & 2 == 0 || p.y <= 0.0);
        }
        // particle 0 sits on both planes: all its images coincide with it
        assert_eq!(g.planes_of(0), 3);
        for m in 0..3 {
            let k = g.lookup[m][0] as usize;
            assert!(g.is_own_image(0, k));
        }
    }
}
