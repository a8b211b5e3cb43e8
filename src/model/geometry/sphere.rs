//! Spherical zones, caps, hemispheres and sectors.

use std::f64::consts::PI;

use nalgebra::Vector3;

use super::ParticleCloud;
use super::ParticleSet;
use super::annulus::{
    RingGrid, RingNames, RingSurface, angular_range, intervals, positive, ring_grid,
};
use crate::error::{Result, ShellError};

/// Colatitudes within this distance \[rad\] of a pole are snapped to the pole.
const POLE_TOL: f64 = 1e-9;

/// The sphere of radius `r` in `(φ, λ)`.
struct Sphere {
    r: f64,
}

impl RingSurface for Sphere {
    fn point(&self, phi: f64, lam: f64) -> Vector3<f64> {
        self.r * self.normal(phi, lam)
    }
    fn normal(&self, phi: f64, lam: f64) -> Vector3<f64> {
        let (sp, cp) = phi.sin_cos();
        let (sl, cl) = lam.sin_cos();
        Vector3::new(sp * cl, sp * sl, cp)
    }
    fn band(&self, pa: f64, pb: f64) -> f64 {
        // R² (cos pa − cos pb) without cancellation
        2.0 * self.r * self.r * (0.5 * (pa + pb)).sin() * (0.5 * (pb - pa)).sin()
    }
    fn ring_radius(&self, phi: f64) -> f64 {
        self.r * phi.sin()
    }
    fn meridian(&self, pa: f64, pb: f64) -> f64 {
        self.r * (pb - pa)
    }
}

const SPHERE_NAMES: RingNames = RingNames {
    edge_row0: "edge_phi0",
    edge_row1: "edge_phi1",
    edge_angle0: "edge_lon0",
    edge_angle1: "edge_lon1",
    tag_row: ["phi0", "phi1"],
    tag_angle: ["lon0", "lon1"],
    point_row: ["north_pole", "south_pole"],
};

/// Validated zone: `(φ0, φ1, north pole?, south pole?, λ span, full turn?)`.
struct Zone {
    phi0: f64,
    phi1: f64,
    poles: [bool; 2],
    span: f64,
    full: bool,
}

fn zone(radius: f64, phi0: f64, phi1: f64, lon0: f64, lon1: f64) -> Result<Zone> {
    positive(radius, "sphere radius [m]")?;
    if !(phi0.is_finite() && phi1.is_finite()) {
        return Err(ShellError::Geometry(format!(
            "colatitude range must be finite, got [{phi0}, {phi1}]"
        )));
    }
    if !(0.0..=PI).contains(&phi0) || !(0.0..=PI).contains(&phi1) || phi1 <= phi0 {
        return Err(ShellError::Geometry(format!(
            "colatitude range [{phi0}, {phi1}] rad must satisfy 0 ≤ φ0 < φ1 ≤ π"
        )));
    }
    let (span, full) = angular_range(lon0, lon1, "longitude λ")?;
    let north = phi0 <= POLE_TOL;
    let south = phi1 >= PI - POLE_TOL;
    Ok(Zone {
        phi0: if north { 0.0 } else { phi0 },
        phi1: if south { PI } else { phi1 },
        poles: [north, south],
        span,
        full,
    })
}

/// Builds the cloud for a validated zone and adds the `pole` union set.
fn build(
    radius: f64,
    z: &Zone,
    lon0: f64,
    n_lat: usize,
    counts: &[usize],
) -> Result<ParticleCloud> {
    let g = RingGrid {
        u0: z.phi0,
        u1: z.phi1,
        rows: n_lat,
        collapse: z.poles,
        alpha0: lon0,
        span: z.span,
        full: z.full,
        counts,
        names: &SPHERE_NAMES,
    };
    let (mut c, _) = ring_grid(&Sphere { r: radius }, &g)?;
    let mut poles = Vec::new();
    for name in ["north_pole", "south_pole"] {
        if let Some(s) = c.sets.get(name) {
            poles.extend_from_slice(&s.indices);
        }
    }
    if !poles.is_empty() {
        c.insert_set("pole", ParticleSet::points(poles));
    }
    Ok(c)
}

/// A spherical zone `phi0 ≤ φ ≤ phi1`, `lon0 ≤ λ ≤ lon1` of radius `radius` \[m\] on a
/// **latitude/longitude grid**: `n_lat` colatitude intervals and the same `n_lon`
/// longitude intervals on every ring (the convention, and the ranges that give a
/// hemisphere, a pinched hemisphere, an octant, are below).
///
/// * `phi0`, `phi1`: colatitude range \[rad\] from `+z`, `0 ≤ φ0 < φ1 ≤ π`; `φ0 = 0`
///   (`φ1 = π`) puts a single particle at the north (south) pole.
/// * `lon0`, `lon1`: longitude range \[rad\] from `+x` towards `+y`, at most a full turn; a
///   full turn is periodic (`n_lon` particles per ring), a partial range has `n_lon + 1`
///   particles per ring, both meridian edges included.
/// * `n_lat ≥ 1` (`≥ 2` for a full sphere), `n_lon ≥ 1` (`≥ 3` for a full turn).
///
/// The along-ring spacing `R sin φ Δλ` shrinks towards a pole; prefer
/// [`spherical_zone_uniform`] / [`spherical_sector_uniform`] when a pole is included.
///
/// Named sets:
/// * `edge_phi0`, `edge_phi1`: the bounding rings, present unless collapsed to a pole
///   (tributary arc lengths summing to `R sin φ (λ1 − λ0)`);
/// * `edge_lon0`, `edge_lon1` (partial longitude only): the meridian edges, pole included
///   (tributary lengths summing to `R (φ1 − φ0)`);
/// * `north_pole`, `south_pole`, and `pole` (all pole particles), when present;
/// * `corners`, `corner_{phi0,phi1}_{lon0,lon1}` (partial longitude only; no corners at a
///   pole);
/// * `boundary`: all edge particles once (empty for a closed sphere).
///
/// `spacing` is the smaller of the meridional spacing `R Δφ` and the largest along-ring
/// spacing.
///
/// **Convention.** `φ` \[rad\] is the *colatitude*, the polar angle from the `+z` axis
/// (`φ = 0` is the north pole, `φ = π/2` the equator `z = 0`, `φ = π` the south pole) and
/// `λ` \[rad\] the longitude, measured from `+x` towards `+y`:
///
/// ```text
/// X(φ, λ) = R (sin φ cos λ, sin φ sin λ, cos φ),      n = X / R  (outward radial)
/// ```
///
/// Particles sit on rings `φ = const` at uniform spacing in `φ`, both bounding rings
/// included. A bounding ring at a pole (`φ0 = 0` or `φ1 = π`, to `1e-9` rad) collapses to a
/// single particle at the pole that owns the polar cap `φ < Δφ/2` — no duplicate particles,
/// no degenerate rows. A longitude range of a full turn (to a relative `1e-9`) is periodic
/// with no seam duplicates; otherwise the two meridians `λ0`, `λ1` are edges.
///
/// Each particle's area is the exact area of its dual cell on the sphere,
/// `R² (cos φ_a − cos φ_b)(λ_b − λ_a)`, so the areas sum to the exact zone area
/// `R² (cos φ0 − cos φ1)(λ1 − λ0)` to round-off.
///
/// Two ring layouts:
/// * [`spherical_zone`]: a latitude/longitude grid, the same number of longitude intervals
///   on every ring. Simple, but the along-ring spacing shrinks like `sin φ`, so particles
///   cluster at a pole.
/// * [`spherical_zone_uniform`] / [`spherical_sector_uniform`]: the number of intervals on
///   each ring proportional to its length `R sin φ (λ1 − λ0)`, for a near-uniform spacing
///   `≈ dp` — usually much better for SPH (a well-conditioned, isotropic neighbourhood
///   everywhere, including near a pole).
///
/// # Common sub-models
///
/// | model | `φ0` | `φ1` | `λ0` | `λ1` |
/// |---|---|---|---|---|
/// | hemisphere (dome, pole on top) | 0 | π/2 | 0 | 2π |
/// | pinched hemisphere (18° hole), full | 18° | π/2 | 0 | 2π |
/// | pinched hemisphere, quarter model | 18° | π/2 | 0 | π/2 |
/// | octant (quarter dome with pole) | 0 | π/2 | 0 | π/2 |
/// | full sphere | 0 | π | 0 | 2π |
///
/// ```
/// use shellsph::model::spherical_sector_uniform;
/// use std::f64::consts::FRAC_PI_2;
/// // quarter model of the pinched hemisphere (R = 10, 18° hole): the loads act at the
/// // equator corners `corner_phi1_lon0` (on +x) and `corner_phi1_lon1` (on +y)
/// let c = spherical_sector_uniform(10.0, 18f64.to_radians(), FRAC_PI_2, 0.0, FRAC_PI_2, 0.5)?;
/// let k = c.indices("corner_phi1_lon0")?[0];
/// assert!((c.positions[k] - nalgebra::Vector3::new(10.0, 0.0, 0.0)).norm() < 1e-12);
/// # Ok::<(), shellsph::ShellError>(())
/// ```
pub fn spherical_zone(
    radius: f64,
    phi0: f64,
    phi1: f64,
    lon0: f64,
    lon1: f64,
    n_lat: usize,
    n_lon: usize,
) -> Result<ParticleCloud> {
    let z = zone(radius, phi0, phi1, lon0, lon1)?;
    let min_lat = if z.poles[0] && z.poles[1] { 2 } else { 1 };
    if n_lat < min_lat {
        return Err(ShellError::Geometry(format!(
            "n_lat = {n_lat}: this zone needs at least {min_lat} colatitude interval(s)"
        )));
    }
    let min_lon = if z.full { 3 } else { 1 };
    if n_lon < min_lon {
        return Err(ShellError::Geometry(format!(
            "n_lon = {n_lon}: {} needs at least {min_lon} longitude intervals",
            if z.full {
                "a closed ring"
            } else {
                "a partial longitude range"
            }
        )));
    }
    super::annulus::grid_count(n_lat, n_lon)?;
    build(radius, &z, lon0, n_lat, &vec![n_lon; n_lat + 1])
}

/// A full-turn spherical zone `phi0 ≤ φ ≤ phi1` (all longitudes) of radius `radius` \[m\]
/// with **near-uniform spacing `≈ dp`** \[m\]: `round(R (φ1 − φ0)/dp)` colatitude intervals
/// and on each ring `round(2π R sin φ / dp)` particles (at least 3), a single particle at
/// an included pole. Same as [`spherical_sector_uniform`] with `λ ∈ [0, 2π]`; see
/// [`spherical_zone`] for the parameters and sets (`edge_phi0`, `edge_phi1`, poles,
/// `boundary`).
///
/// ```
/// use shellsph::model::spherical_zone_uniform;
/// use std::f64::consts::{FRAC_PI_2, PI};
/// // hemisphere dome of radius 10 with spacing ≈ 0.5: area 2πR²
/// let c = spherical_zone_uniform(10.0, 0.0, FRAC_PI_2, 0.5)?;
/// assert!((c.total_area() / (2.0 * PI * 100.0) - 1.0).abs() < 1e-12);
/// assert_eq!(c.indices("pole")?.len(), 1);
/// # Ok::<(), shellsph::ShellError>(())
/// ```
pub fn spherical_zone_uniform(radius: f64, phi0: f64, phi1: f64, dp: f64) -> Result<ParticleCloud> {
    spherical_sector_uniform(radius, phi0, phi1, 0.0, std::f64::consts::TAU, dp)
}

/// A spherical zone or sector `phi0 ≤ φ ≤ phi1`, `lon0 ≤ λ ≤ lon1` of radius `radius` \[m\]
/// with **near-uniform spacing `≈ dp`** \[m\]: `round(R (φ1 − φ0)/dp)` colatitude intervals
/// (at least 1, 2 for a full sphere) and on each ring `round(R sin φ (λ1 − λ0)/dp)`
/// longitude intervals (at least 1 on a partial range, 3 on a full turn), i.e.
/// proportional to the ring's length. See [`spherical_zone`] for the parameters and the
/// named sets, and the classic sub-models.
pub fn spherical_sector_uniform(
    radius: f64,
    phi0: f64,
    phi1: f64,
    lon0: f64,
    lon1: f64,
    dp: f64,
) -> Result<ParticleCloud> {
    let z = zone(radius, phi0, phi1, lon0, lon1)?;
    positive(dp, "spacing dp [m]")?;
    let min_lat = if z.poles[0] && z.poles[1] { 2 } else { 1 };
    let n_lat = intervals(radius * (z.phi1 - z.phi0), dp, min_lat)?;
    let dphi = (z.phi1 - z.phi0) / n_lat as f64;
    let min_lon = if z.full { 3 } else { 1 };
    let counts = (0..=n_lat)
        .map(|i| {
            let phi = if i == n_lat {
                z.phi1
            } else {
                z.phi0 + i as f64 * dphi
            };
            intervals(radius * phi.sin() * z.span, dp, min_lon)
        })
        .collect::<Result<Vec<_>>>()?;
    build(radius, &z, lon0, n_lat, &counts)
}

#[cfg(test)]
mod tests {
    use super::super::annulus::tests::{check_cloud, edge_length, min_distance};
    use super::*;
    use std::f64::consts::{FRAC_PI_2, TAU};

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    fn zone_area(r: f64, p0: f64, p1: f64, span: f64) -> f64 {
        r * r * (p0.cos() - p1.cos()) * span
    }

    fn check_sphere(c: &ParticleCloud, r: f64) {
        check_cloud(c);
        for (p, n) in c.positions.iter().zip(&c.normals) {
            assert!((p.norm() - r).abs() < 1e-12 * r);
            assert!((n - p / r).norm() < 1e-12);
        }
    }

    #[test]
    fn partial_zone_grid() {
        let (r, p0, p1, l0, l1) = (2.0, 0.3, 1.2, -0.4, 1.1);
        let c = spherical_zone(r, p0, p1, l0, l1, 6, 8).unwrap();
        check_sphere(&c, r);
        assert_eq!(c.len(), 7 * 9);
        assert!(rel(c.total_area(), zone_area(r, p0, p1, l1 - l0)) < 1e-12);
        assert!(rel(edge_length(&c, "edge_phi0"), r * p0.sin() * (l1 - l0)) < 1e-12);
        assert!(rel(edge_length(&c, "edge_phi1"), r * p1.sin() * (l1 - l0)) < 1e-12);
        assert!(rel(edge_length(&c, "edge_lon0"), r * (p1 - p0)) < 1e-12);
        assert!(rel(edge_length(&c, "edge_lon1"), r * (p1 - p0)) < 1e-12);
        for &k in c.indices("edge_phi1").unwrap() {
            assert!(((c.positions[k].z / r).acos() - p1).abs() < 1e-12);
        }
        for &k in c.indices("edge_lon0").unwrap() {
            let p = c.positions[k];
            assert!((p.y.atan2(p.x) - l0).abs() < 1e-12);
        }
        assert!(c.set("pole").is_err());
        assert_eq!(c.set("corners").unwrap().len(), 4);
        assert_eq!(c.set("boundary").unwrap().len(), 2 * 9 + 2 * 5);
    }

    #[test]
    fn hemisphere_with_pole_grid() {
        let r = 10.0;
        let c = spherical_zone(r, 0.0, FRAC_PI_2, 0.0, TAU, 8, 16).unwrap();
        check_sphere(&c, r);
        assert_eq!(c.len(), 1 + 8 * 16);
        assert!(rel(c.total_area(), 2.0 * PI * r * r) < 1e-12);
        let k = c.indices("pole").unwrap()[0];
        assert_eq!(k, 0);
        assert!((c.positions[k] - Vector3::new(0.0, 0.0, r)).norm() < 1e-12);
        // pole owns the polar cap φ < Δφ/2
        let dphi = FRAC_PI_2 / 8.0;
        assert!(rel(c.areas[k], 2.0 * PI * r * r * (1.0 - (0.5 * dphi).cos())) < 1e-12);
        assert!(c.set("edge_phi0").is_err() && c.set("edge_lon0").is_err());
        assert!(rel(edge_length(&c, "edge_phi1"), TAU * r) < 1e-12);
        assert_eq!(c.set("boundary").unwrap().len(), 16);
    }

    #[test]
    fn full_sphere_has_two_poles_and_no_boundary() {
        let r = 1.5;
        let c = spherical_zone_uniform(r, 0.0, PI, 0.1).unwrap();
        check_sphere(&c, r);
        assert!(rel(c.total_area(), 4.0 * PI * r * r) < 1e-12);
        assert_eq!(c.indices("pole").unwrap().len(), 2);
        let s = c.indices("south_pole").unwrap()[0];
        assert!((c.positions[s] - Vector3::new(0.0, 0.0, -r)).norm() < 1e-12);
        assert!(c.set("boundary").unwrap().is_empty());
        let c = spherical_zone(r, 0.0, PI, 0.0, TAU, 2, 3).unwrap();
        check_sphere(&c, r);
        assert_eq!(c.len(), 5);
        assert!(rel(c.total_area(), 4.0 * PI * r * r) < 1e-12);
    }

    #[test]
    fn pinched_hemisphere_uniform() {
        let (r, p0, dp) = (10.0, 18f64.to_radians(), 0.4);
        let c = spherical_zone_uniform(r, p0, FRAC_PI_2, dp).unwrap();
        check_sphere(&c, r);
        assert!(rel(c.total_area(), zone_area(r, p0, FRAC_PI_2, TAU)) < 1e-12);
        assert!(rel(edge_length(&c, "edge_phi0"), TAU * r * p0.sin()) < 1e-12);
        assert!(rel(edge_length(&c, "edge_phi1"), TAU * r) < 1e-12);
        assert_eq!(
            c.set("edge_phi1").unwrap().len(),
            (TAU * r / dp).round() as usize
        );
        assert!(c.set("pole").is_err());
        // quarter model
        let c = spherical_sector_uniform(r, p0, FRAC_PI_2, 0.0, FRAC_PI_2, dp).unwrap();
        check_sphere(&c, r);
        assert!(rel(c.total_area(), zone_area(r, p0, FRAC_PI_2, FRAC_PI_2)) < 1e-12);
        assert!(rel(edge_length(&c, "edge_lon1"), r * (FRAC_PI_2 - p0)) < 1e-12);
        let k = c.indices("corner_phi1_lon1").unwrap()[0];
        assert!((c.positions[k] - Vector3::new(0.0, r, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn octant_uniform_with_pole() {
        let (r, dp) = (1.0, 0.05);
        let c = spherical_sector_uniform(r, 0.0, FRAC_PI_2, 0.0, FRAC_PI_2, dp).unwrap();
        check_sphere(&c, r);
        assert!(rel(c.total_area(), 0.5 * PI * r * r) < 1e-12);
        let pole = c.indices("pole").unwrap()[0];
        assert!(c.indices("edge_lon0").unwrap().contains(&pole));
        assert!(c.indices("edge_lon1").unwrap().contains(&pole));
        assert!(rel(edge_length(&c, "edge_lon0"), 0.5 * PI * r) < 1e-12);
        assert!(rel(edge_length(&c, "edge_phi1"), 0.5 * PI * r) < 1e-12);
        assert_eq!(c.set("corners").unwrap().len(), 2);
    }

    #[test]
    fn uniform_layout_does_not_cluster_at_the_pole() {
        let (r, dp) = (1.0, 0.05);
        let u = spherical_zone_uniform(r, 0.0, FRAC_PI_2, dp).unwrap();
        // every particle's nearest neighbour lies within [0.6, 1.3] dp
        for i in 0..u.len() {
            let d = (0..u.len())
                .filter(|&j| j != i)
                .map(|j| (u.positions[i] - u.positions[j]).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(d > 0.6 * dp && d < 1.3 * dp, "particle {i}: nearest {d}");
        }
        // the lat/long grid with the same equator resolution clusters badly
        let n_lon = (TAU * r / dp).round() as usize;
        let g = spherical_zone(r, 0.0, FRAC_PI_2, 0.0, TAU, 31, n_lon).unwrap();
        assert!(min_distance(&g) < 0.1 * dp);
    }

    #[test]
    fn bad_sphere_is_an_error() {
        let g = |r: Result<ParticleCloud>| matches!(r, Err(ShellError::Geometry(_)));
        assert!(g(spherical_zone(0.0, 0.0, 1.0, 0.0, 1.0, 2, 2)));
        assert!(g(spherical_zone(f64::NAN, 0.0, 1.0, 0.0, 1.0, 2, 2)));
        assert!(g(spherical_zone(1.0, 1.0, 0.5, 0.0, 1.0, 2, 2))); // reversed φ
        assert!(g(spherical_zone(1.0, -0.1, 0.5, 0.0, 1.0, 2, 2))); // φ0 < 0
        assert!(g(spherical_zone(1.0, 0.1, 3.5, 0.0, 1.0, 2, 2))); // φ1 > π
        assert!(g(spherical_zone(1.0, f64::NAN, 1.0, 0.0, 1.0, 2, 2)));
        assert!(g(spherical_zone(1.0, 0.1, 1.0, 1.0, 1.0, 2, 2))); // empty λ
        assert!(g(spherical_zone(1.0, 0.1, 1.0, 0.0, 7.0, 2, 2))); // λ beyond a turn
        assert!(g(spherical_zone(1.0, 0.1, 1.0, 0.0, 1.0, 0, 2))); // n_lat = 0
        assert!(g(spherical_zone(1.0, 0.0, PI, 0.0, TAU, 1, 4))); // two poles, 1 row
        assert!(g(spherical_zone(1.0, 0.1, 1.0, 0.0, 1.0, 2, 0))); // n_lon = 0
        assert!(g(spherical_zone(1.0, 0.1, 1.0, 0.0, TAU, 2, 2))); // closed ring < 3
        assert!(g(spherical_zone(1.0, 0.1, 1.0, 0.0, 1.0, usize::MAX, 2)));
        assert!(g(spherical_zone_uniform(1.0, 0.0, 1.0, 0.0)));
        assert!(g(spherical_zone_uniform(1.0, 0.0, 1.0, -1.0)));
        assert!(g(spherical_sector_uniform(1.0, 0.0, 1.0, 0.0, 1.0, 1e-300)));
    }
}
