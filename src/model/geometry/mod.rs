//! Particle generators: where the particles sit on the reference mid-surface.
//!
//! Every generator returns a [`ParticleCloud`]: positions, unit normals and per-particle
//! reference areas (the particle measure `V0` of the method, in m²), plus named
//! [`ParticleSet`]s for edges and points of interest so that constraints, loads and probes
//! are written by name. Edge sets carry tributary lengths (m) so that a line load in N/m
//! is integrated exactly along the edge.
//!
//! Particles are placed *on* the boundary (node-at-edge), so essential boundary conditions
//! act on the true boundary; boundary particles get the matching fraction of the interior
//! area (half on an edge, a quarter at a right-angled corner), so the areas sum to the
//! exact surface area.

use std::collections::BTreeMap;

use nalgebra::Vector3;

use crate::error::{Result, ShellError};

mod annulus;
mod cylinder;
#[cfg(feature = "gmsh")]
mod gmsh;
mod mesh;
mod order;
mod sphere;
#[cfg(feature = "stl")]
mod stl;
mod twisted;

pub use annulus::{MAX_PARTICLES, annulus, annulus_uniform};
pub use cylinder::{cylinder, cylindrical_panel, cylindrical_panel_with_spacing};
#[cfg(feature = "gmsh")]
pub use gmsh::read_msh;
pub use mesh::from_triangles;
#[cfg(feature = "obj")]
pub use mesh::{MAX_OBJ_BYTES, read_obj, read_obj_capped};
pub use order::{inverse_permutation, morton_code, morton_order};
pub use sphere::{spherical_sector_uniform, spherical_zone, spherical_zone_uniform};
#[cfg(feature = "stl")]
pub use stl::read_stl;
pub use twisted::{twisted_strip, twisted_strip_with_spacing};

/// A named set of particles, e.g. an edge, with optional tributary lengths.
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct ParticleSet {
    /// Particle indices into the cloud.
    pub indices: Vec<usize>,
    /// For edge sets: the length of edge \[m\] each particle stands for (same order as
    /// `indices`); their sum is the edge length. `None` for point sets.
    pub tributary_lengths: Option<Vec<f64>>,
}

impl ParticleSet {
    /// A point set without tributary lengths.
    pub fn points(indices: Vec<usize>) -> Self {
        Self {
            indices,
            tributary_lengths: None,
        }
    }
    /// An edge set with tributary lengths \[m\].
    pub fn edge(indices: Vec<usize>, lengths: Vec<f64>) -> Self {
        Self {
            indices,
            tributary_lengths: Some(lengths),
        }
    }
    /// Number of particles in the set.
    pub fn len(&self) -> usize {
        self.indices.len()
    }
    /// Whether the set is empty.
    pub fn is_empty(&self) -> bool {
        self.indices.is_empty()
    }
}

/// The particle spacing `dp_i` \[m\] that sets each particle's smoothing length
/// `h_i = (h/dp) · dp_i` (see docs/geometry.md, "Per-particle spacing").
///
/// Two particles interact through the symmetric pair length `h_ij = (h_i + h_j)/2`: they
/// are neighbours when `|X_j - X_i| < 2 h_ij` (the kernel support), and every kernel value
/// and gradient of the pair is evaluated with `h_ij`. With one spacing for all particles
/// `h_ij = h` and nothing differs from a single smoothing length.
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
#[non_exhaustive]
pub enum Spacing {
    /// One spacing \[m\] for every particle (what the regular generators give).
    Uniform(f64),
    /// One spacing \[m\] per particle, in particle order (graded or stretched layouts
    /// whose spacing the user knows).
    PerParticle(Vec<f64>),
    /// Derived by the builder from the layout (the default for hand-made clouds):
    /// `dp_i = max_{j ∈ {i} ∪ N_8(i)} sqrt(V0_j)`, the square root of the largest particle
    /// area among the particle and its eight nearest neighbours. On a regular square grid
    /// this is the grid spacing everywhere: the maximum lets an edge or corner particle,
    /// whose own area is a half or a quarter of a full patch, take its interior
    /// neighbour's value. See [`crate::sph::local_spacing`].
    #[default]
    FromNeighbours,
}

impl From<f64> for Spacing {
    fn from(v: f64) -> Self {
        Spacing::Uniform(v)
    }
}

impl From<Vec<f64>> for Spacing {
    fn from(v: Vec<f64>) -> Self {
        Spacing::PerParticle(v)
    }
}

impl Spacing {
    /// The single spacing \[m\] of a uniform layout, `None` otherwise.
    pub fn uniform(&self) -> Option<f64> {
        match self {
            Spacing::Uniform(v) => Some(*v),
            _ => None,
        }
    }
}

/// Particles on a reference mid-surface, ready for the builder.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ParticleCloud {
    /// Reference mid-surface positions `X` \[m\].
    pub positions: Vec<Vector3<f64>>,
    /// Unit reference normals `n0` (exact surface normals where the generator knows them).
    pub normals: Vec<Vector3<f64>>,
    /// Reference areas `V0` \[m²\] (sum = surface area).
    pub areas: Vec<f64>,
    /// Particle spacing `dp` \[m\], one value or one per particle (or derived by the
    /// builder); the smoothing length is `h_i = (h/dp) · dp_i`, see [`Spacing`].
    pub spacing: Spacing,
    /// Named particle sets (edges, points of interest).
    pub sets: BTreeMap<String, ParticleSet>,
    /// Surface triangles over the particles (indices, counter-clockwise about the
    /// normal) where the generator or mesh knows them: [`from_triangles`] keeps its
    /// mesh, [`rectangle`] splits each grid cell in two. The method never uses them; the
    /// output draws them as a surface ([`crate::output::SeriesWriter`]). Empty otherwise.
    pub triangles: Vec<[usize; 3]>,
}

impl ParticleCloud {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.positions.len()
    }
    /// Whether the cloud is empty.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }
    /// The named set, or [`ShellError::NoSuchSet`].
    pub fn set(&self, name: &str) -> Result<&ParticleSet> {
        self.sets.get(name).ok_or_else(|| ShellError::NoSuchSet {
            name: name.to_string(),
            known: self.sets.keys().cloned().collect(),
        })
    }
    /// Indices of the named set, or [`ShellError::NoSuchSet`].
    pub fn indices(&self, name: &str) -> Result<&[usize]> {
        Ok(&self.set(name)?.indices)
    }
    /// Sum of the reference areas \[m²\].
    pub fn total_area(&self) -> f64 {
        self.areas.iter().sum()
    }
    /// Index of the particle nearest to `p` (reference configuration), `None` if empty
    /// or if `p` is not finite (a NaN point is near nothing).
    pub fn nearest(&self, p: Vector3<f64>) -> Option<usize> {
        if !p.iter().all(|c| c.is_finite()) {
            return None;
        }
        self.positions
            .iter()
            .enumerate()
            .min_by(|a, b| {
                (a.1 - p)
                    .norm_squared()
                    .total_cmp(&(b.1 - p).norm_squared())
            })
            .map(|(i, _)| i)
    }
    /// The spacing \[m\] of particle `i` as given: the uniform or per-particle value, or
    /// `sqrt(V0_i)` when the spacing is left to the builder ([`Spacing::FromNeighbours`];
    /// the builder's value differs at edges, where it takes the interior neighbour's).
    pub fn spacing_of(&self, i: usize) -> f64 {
        match &self.spacing {
            Spacing::Uniform(v) => *v,
            Spacing::PerParticle(v) => v.get(i).copied().unwrap_or(f64::NAN),
            Spacing::FromNeighbours => self.areas.get(i).map_or(f64::NAN, |a| a.sqrt()),
        }
    }

    /// Moves the cloud rigidly by `motion` (`x ↦ R x + t`): positions move, normals rotate,
    /// areas, spacing, sets and triangles are unchanged.
    ///
    /// ```
    /// use shellsph::nalgebra::{Isometry3, Vector3};
    /// let mut wall = shellsph::model::rectangle(2.0, 1.0, 4, 2)?;
    /// // stand the plate up: rotate +90° about x, then lift it by 1 m
    /// let up = Isometry3::new(Vector3::z(), Vector3::x() * std::f64::consts::FRAC_PI_2);
    /// wall.transform(&up);
    /// assert!((wall.normals[0] - -Vector3::y()).norm() < 1e-12);
    /// assert!((wall.positions[0].z - 1.0).abs() < 1e-12);
    /// # Ok::<(), shellsph::ShellError>(())
    /// ```
    pub fn transform(&mut self, motion: &nalgebra::Isometry3<f64>) {
        for x in &mut self.positions {
            *x = motion.transform_point(&(*x).into()).coords;
        }
        for n in &mut self.normals {
            *n = motion.rotation * *n;
        }
    }

    /// Scales the cloud about the origin by `factor` > 0: positions and spacing by
    /// `factor`, areas by `factor²`, tributary lengths by `factor`.
    ///
    /// # Errors
    ///
    /// [`ShellError::InvalidParameter`] if `factor` is not finite and positive.
    pub fn scale(&mut self, factor: f64) -> Result<()> {
        if !(factor.is_finite() && factor > 0.0) {
            return Err(ShellError::InvalidParameter {
                name: "scale factor",
                value: factor,
                reason: "must be finite and > 0",
            });
        }
        for x in &mut self.positions {
            *x *= factor;
        }
        for a in &mut self.areas {
            *a *= factor * factor;
        }
        self.spacing = match std::mem::take(&mut self.spacing) {
            Spacing::Uniform(v) => Spacing::Uniform(v * factor),
            Spacing::PerParticle(v) => {
                Spacing::PerParticle(v.into_iter().map(|s| s * factor).collect())
            }
            Spacing::FromNeighbours => Spacing::FromNeighbours,
        };
        for s in self.sets.values_mut() {
            if let Some(l) = &mut s.tributary_lengths {
                l.iter_mut().for_each(|l| *l *= factor);
            }
        }
        Ok(())
    }

    /// Appends the particles of `other` (after this cloud's, so its indices shift by
    /// `self.len()`), with its sets renamed `{prefix}{name}` and its triangles renumbered.
    /// The spacing stays uniform where both clouds have the same uniform spacing, is left to
    /// the builder where either cloud leaves it so, and is per particle otherwise. Particles are not fused: two clouds
    /// that share a seam give coincident particles, which the builder rejects
    /// ([`ShellError::DuplicateParticles`]); build a seam from one mesh instead.
    ///
    /// ```
    /// let mut a = shellsph::model::rectangle(1.0, 1.0, 2, 2)?;
    /// let mut b = shellsph::model::rectangle(1.0, 1.0, 2, 2)?;
    /// b.transform(&shellsph::nalgebra::Isometry3::translation(2.0, 0.0, 0.0));
    /// a.merge(b, "right/")?;
    /// assert_eq!(a.len(), 18);
    /// assert_eq!(a.indices("right/corners")?[0], 9);
    /// # Ok::<(), shellsph::ShellError>(())
    /// ```
    ///
    /// # Errors
    ///
    /// [`ShellError::InvalidParameter`] (name `set`) if a renamed set of `other` already
    /// exists in this cloud; the cloud is then unchanged.
    pub fn merge(&mut self, other: ParticleCloud, prefix: &str) -> Result<()> {
        if other
            .sets
            .keys()
            .any(|k| self.sets.contains_key(&format!("{prefix}{k}")))
        {
            return Err(ShellError::InvalidParameter {
                name: "set",
                value: f64::NAN,
                reason: "a set of the merged cloud has the name of an existing set: choose another prefix",
            });
        }
        let offset = self.len();
        self.spacing = match (&self.spacing, &other.spacing) {
            _ if offset == 0 => other.spacing.clone(),
            (Spacing::Uniform(x), Spacing::Uniform(y)) if x == y => Spacing::Uniform(*x),
            (Spacing::FromNeighbours, _) | (_, Spacing::FromNeighbours) => Spacing::FromNeighbours,
            _ => Spacing::PerParticle(
                (0..offset)
                    .map(|i| self.spacing_of(i))
                    .chain((0..other.len()).map(|i| other.spacing_of(i)))
                    .collect(),
            ),
        };
        self.positions.extend(other.positions);
        self.normals.extend(other.normals);
        self.areas.extend(other.areas);
        for (name, mut set) in other.sets {
            set.indices.iter_mut().for_each(|i| *i += offset);
            self.sets.insert(format!("{prefix}{name}"), set);
        }
        self.triangles.extend(
            other
                .triangles
                .into_iter()
                .map(|t| [t[0] + offset, t[1] + offset, t[2] + offset]),
        );
        Ok(())
    }

    /// Add (or replace) a named set.
    pub fn insert_set(&mut self, name: impl Into<String>, set: ParticleSet) {
        self.sets.insert(name.into(), set);
    }
    /// Displace every particle tangentially by a pseudo-random amount of at most
    /// `fraction * spacing_of(i)` (deterministic for a given `seed`), keeping particles flagged
    /// in any edge set fixed so the boundary stays where it is. Normals and areas are kept:
    /// this models irregular particle placement for robustness tests.
    ///
    /// Errors: [`ShellError::InvalidParameter`] unless `0 <= fraction <= 0.5` (beyond half
    /// the spacing particles may swap places or coincide),
    /// [`ShellError::LengthMismatch`] if the normals do not match the positions, and
    /// [`ShellError::NoSuchParticle`] if an edge set names a particle that does not exist;
    /// the cloud is unchanged on error.
    pub fn jitter(&mut self, fraction: f64, seed: u64) -> Result<()> {
        if !(fraction.is_finite() && (0.0..=0.5).contains(&fraction)) {
            return Err(ShellError::InvalidParameter {
                name: "jitter fraction",
                value: fraction,
                reason: "must lie in [0, 0.5] (a fraction of the spacing)",
            });
        }
        if self.normals.len() != self.len() {
            return Err(ShellError::LengthMismatch {
                field: "normals",
                found: self.normals.len(),
                expected: self.len(),
            });
        }
        let mut on_edge = vec![false; self.len()];
        for s in self.sets.values() {
            if s.tributary_lengths.is_some() {
                for &i in &s.indices {
                    *on_edge.get_mut(i).ok_or(ShellError::NoSuchParticle {
                        what: "edge set",
                        particle: i,
                        count: self.len(),
                    })? = true;
                }
            }
        }
        let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let mut next = move || {
            // xorshift64*: deterministic, dependency-free
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
        };
        let amp: Vec<f64> = (0..self.len())
            .map(|i| fraction * self.spacing_of(i))
            .collect();
        for (((x, n), &edge), amp) in self
            .positions
            .iter_mut()
            .zip(&self.normals)
            .zip(&on_edge)
            .zip(amp)
        {
            let (a, b) = (next() * 2.0 - 1.0, next() * 2.0 - 1.0);
            if edge {
                continue;
            }
            let (e1, e2) = crate::shell::tangent_basis(n);
            *x += amp * (a * e1 + b * e2);
        }
        Ok(())
    }
}

/// A flat rectangular plate or strip `[0, lx] × [0, ly]` in the plane `z = 0`, normal `+z`,
/// on a regular grid of `nx × ny` intervals (so `(nx+1)(ny+1)` particles).
///
/// Named sets: `edge_x0`, `edge_x1` (the edges `x = 0`, `x = lx`), `edge_y0`, `edge_y1`,
/// `boundary` (all edge particles once), `corners`, and `centre` (the particle nearest to
/// the plate centre).
///
/// `spacing` is `Spacing::Uniform(sqrt(dx dy))`, `dx = lx/nx`, `dy = ly/ny`: the geometric
/// mean of the two intervals, which is what the builder derives from the same points given
/// as plain arrays ([`Spacing::FromNeighbours`]), so both build the same model; on square
/// cells it is the interval itself, exactly. (The earlier releases took the smaller
/// interval; then the support `2 (h/dp) dp` reached a single row in the coarse direction
/// below a cell ratio of 0.77 at `h/dp = 1.3`, and the quadratic fits of the rows along
/// those edges were singular: docs/geometry.md §9.)
pub fn rectangle(lx: f64, ly: f64, nx: usize, ny: usize) -> Result<ParticleCloud> {
    if !(lx.is_finite() && lx > 0.0 && ly.is_finite() && ly > 0.0) {
        return Err(ShellError::Geometry(format!(
            "plate sides must be > 0, got {lx} × {ly}"
        )));
    }
    if nx == 0 || ny == 0 {
        return Err(ShellError::Geometry(
            "a plate needs at least one interval each way".into(),
        ));
    }
    annulus::grid_count(nx, ny)?;
    let (dx, dy) = (lx / nx as f64, ly / ny as f64);
    let idx = |i: usize, j: usize| j * (nx + 1) + i;
    let mut c = ParticleCloud {
        spacing: Spacing::Uniform((dx * dy).sqrt()),
        ..Default::default()
    };
    for j in 0..=ny {
        for i in 0..=nx {
            let wx = if i == 0 || i == nx { 0.5 } else { 1.0 };
            let wy = if j == 0 || j == ny { 0.5 } else { 1.0 };
            c.positions
                .push(Vector3::new(i as f64 * dx, j as f64 * dy, 0.0));
            c.normals.push(Vector3::z());
            c.areas.push(wx * wy * dx * dy);
        }
    }
    let edge = |ids: Vec<usize>, d: f64| {
        let n = ids.len();
        let l = (0..n)
            .map(|k| if k == 0 || k + 1 == n { 0.5 * d } else { d })
            .collect();
        ParticleSet::edge(ids, l)
    };
    c.insert_set("edge_x0", edge((0..=ny).map(|j| idx(0, j)).collect(), dy));
    c.insert_set("edge_x1", edge((0..=ny).map(|j| idx(nx, j)).collect(), dy));
    c.insert_set("edge_y0", edge((0..=nx).map(|i| idx(i, 0)).collect(), dx));
    c.insert_set("edge_y1", edge((0..=nx).map(|i| idx(i, ny)).collect(), dx));
    let mut b: Vec<usize> = (0..c.len())
        .filter(|&k| {
            let (i, j) = (k % (nx + 1), k / (nx + 1));
            i == 0 || j == 0 || i == nx || j == ny
        })
        .collect();
    b.sort_unstable();
    c.insert_set("boundary", ParticleSet::points(b));
    c.insert_set(
        "corners",
        ParticleSet::points(vec![idx(0, 0), idx(nx, 0), idx(0, ny), idx(nx, ny)]),
    );
    let centre = c
        .nearest(Vector3::new(0.5 * lx, 0.5 * ly, 0.0))
        .unwrap_or(0);
    c.insert_set("centre", ParticleSet::points(vec![centre]));
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, cc, d) = (idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1));
            c.triangles.push([a, b, cc]);
            c.triangles.push([a, cc, d]);
        }
    }
    Ok(c)
}

/// A rectangular grid with spacing as close as possible to `dp` \[m\] (at least one
/// interval each way); see [`rectangle`].
pub fn rectangle_with_spacing(lx: f64, ly: f64, dp: f64) -> Result<ParticleCloud> {
    if !(dp.is_finite() && dp > 0.0) {
        return Err(ShellError::Geometry(format!(
            "spacing must be > 0, got {dp}"
        )));
    }
    let nx = annulus::intervals(lx, dp, 1)?;
    let ny = annulus::intervals(ly, dp, 1)?;
    rectangle(lx, ly, nx, ny)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plate_areas_sum_to_surface() {
        let c = rectangle(2.0, 1.0, 8, 5).unwrap();
        assert_eq!(c.len(), 9 * 6);
        assert!((c.total_area() - 2.0).abs() < 1e-12);
        let e = c.set("edge_x1").unwrap();
        let l: f64 = e.tributary_lengths.as_ref().unwrap().iter().sum();
        assert!((l - 1.0).abs() < 1e-12);
        assert_eq!(c.set("boundary").unwrap().len(), 2 * 9 + 2 * 4);
    }

    /// `jitter` checks its inputs and leaves the cloud alone on error (it used to index
    /// with the set indices unchecked and panic).
    #[test]
    fn jitter_rejects_bad_input_without_panicking() {
        let mut c = rectangle(1.0, 1.0, 4, 4).unwrap();
        let before = c.clone();
        for f in [f64::NAN, -0.1, 0.6, f64::INFINITY] {
            assert!(matches!(
                c.jitter(f, 1),
                Err(ShellError::InvalidParameter { .. })
            ));
        }
        c.insert_set("bad", ParticleSet::edge(vec![3, 99], vec![0.5, 0.5]));
        assert!(matches!(
            c.jitter(0.25, 1),
            Err(ShellError::NoSuchParticle { particle: 99, .. })
        ));
        c.sets.remove("bad");
        assert_eq!(c, before);
        c.normals.pop();
        assert!(matches!(
            c.jitter(0.25, 1),
            Err(ShellError::LengthMismatch { .. })
        ));
        let mut ok = before.clone();
        ok.jitter(0.45, 3).unwrap();
        assert_ne!(ok, before);
    }

    /// A non-finite point is near no particle (it used to read particle 0).
    #[test]
    fn nearest_to_nan_is_none() {
        let c = rectangle(1.0, 1.0, 4, 4).unwrap();
        assert_eq!(c.nearest(Vector3::new(f64::NAN, 0.0, 0.0)), None);
        assert_eq!(c.nearest(Vector3::new(1.0, 1.0, 0.0)), Some(c.len() - 1));
    }

    #[test]
    fn bad_plate_is_an_error() {
        // particle cap before any allocation (these aborted on allocation)
        assert!(rectangle_with_spacing(1.0, 1.0, 1e-6).is_err());
        assert!(rectangle_with_spacing(1.0, 1.0, 1e-300).is_err());
        assert!(rectangle(1.0, 1.0, 1_000_000, 1_000_000).is_err());
        assert!(rectangle(1.0, 1.0, usize::MAX, 2).is_err());
        assert!(rectangle(0.0, 1.0, 2, 2).is_err());
        assert!(rectangle(1.0, f64::NAN, 2, 2).is_err());
        assert!(rectangle(1.0, 1.0, 0, 2).is_err());
    }
}
