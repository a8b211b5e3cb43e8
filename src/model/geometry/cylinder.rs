//! Cylindrical panels and closed cylinders with their axis along global `x`.

use nalgebra::Vector3;

use super::annulus::{
    RingGrid, RingNames, RingSurface, angular_range, grid_count, intervals, positive, ring_grid,
};
use super::{ParticleCloud, ParticleSet};
use crate::error::{Result, ShellError};

/// The cylinder of radius `r` in the `(x, θ)` parametrisation of the module docs.
struct Cyl {
    r: f64,
}

impl RingSurface for Cyl {
    fn point(&self, x: f64, t: f64) -> Vector3<f64> {
        let (s, c) = t.sin_cos();
        Vector3::new(x, self.r * s, self.r * c)
    }
    fn normal(&self, _x: f64, t: f64) -> Vector3<f64> {
        let (s, c) = t.sin_cos();
        Vector3::new(0.0, s, c)
    }
    fn band(&self, xa: f64, xb: f64) -> f64 {
        self.r * (xb - xa)
    }
    fn ring_radius(&self, _x: f64) -> f64 {
        self.r
    }
    fn meridian(&self, xa: f64, xb: f64) -> f64 {
        xb - xa
    }
}

const PANEL_NAMES: RingNames = RingNames {
    edge_row0: "edge_axial0",
    edge_row1: "edge_axial1",
    edge_angle0: "edge_theta0",
    edge_angle1: "edge_theta1",
    tag_row: ["x0", "x1"],
    tag_angle: ["theta0", "theta1"],
    point_row: ["unused0", "unused1"],
};

const CLOSED_NAMES: RingNames = RingNames {
    edge_row0: "end0",
    edge_row1: "end1",
    edge_angle0: "unused0",
    edge_angle1: "unused1",
    tag_row: ["x0", "x1"],
    tag_angle: ["unused0", "unused1"],
    point_row: ["unused0", "unused1"],
};

/// A cylindrical panel `0 ≤ x ≤ length`, `theta0 ≤ θ ≤ theta1` of radius `radius` \[m\],
/// axis along `x`, `θ` \[rad\] measured from the crown `z = R` towards `+y` (the
/// convention is below), on a regular grid of `n_axial × n_arc` intervals, i.e.
/// `(n_axial + 1)(n_arc + 1)` particles. Normals are outward radial.
///
/// The angular span must be less than a full turn (use [`cylinder`] for a closed tube).
///
/// Named sets:
/// * `edge_axial0`, `edge_axial1`: the curved ends `x = 0` and `x = length` (tributary
///   arc lengths summing to `R (θ1 − θ0)`);
/// * `edge_theta0`, `edge_theta1`: the straight edges `θ = θ0`, `θ = θ1` (tributary
///   lengths summing to `length`);
/// * `boundary` (all edge particles once), `corners` and
///   `corner_x0_theta0`, `corner_x0_theta1`, `corner_x1_theta0`, `corner_x1_theta1`;
/// * `mid_edge_theta0`, `mid_edge_theta1`: the particle at mid-length on each straight
///   edge (grid column `n_axial / 2`, exactly `x = length/2` when `n_axial` is even);
/// * `crown_mid` (only when `θ0 ≤ 0 ≤ θ1`): the particle at mid-length on the grid line
///   nearest to the crown `θ = 0`.
///
/// `spacing` is `min(length / n_axial, R (θ1 − θ0) / n_arc)`.
///
/// # Symmetric sub-models
///
/// The panel always starts at `x = 0`, so a half-length model is simply `length = L/2`
/// with the symmetry plane at `x = length` (`edge_axial1`):
///
/// ```
/// use shellsph::model::cylindrical_panel;
///
/// // Full Scordelis–Lo roof: R = 25, L = 50, θ ∈ [−40°, 40°], diaphragms at both ends;
/// // the reference displacement is at `mid_edge_theta1` (free edge, mid-span).
/// let full = cylindrical_panel(25.0, 50.0, (-40f64).to_radians(), 40f64.to_radians(), 16, 16)?;
/// assert!(full.set("crown_mid").is_ok());
///
/// // Quarter Scordelis–Lo model: x ∈ [0, L/2], θ ∈ [0, 40°]. Diaphragm: `edge_axial0`;
/// // symmetry planes: `edge_axial1` (x = L/2) and `edge_theta0` (θ = 0, the crown line);
/// // free edge: `edge_theta1`; reference point: `corner_x1_theta1`.
/// let quarter = cylindrical_panel(25.0, 25.0, 0.0, 40f64.to_radians(), 8, 8)?;
/// let k = quarter.indices("corner_x1_theta1")?[0];
/// assert!((quarter.positions[k].x - 25.0).abs() < 1e-12);
///
/// // Pinched-cylinder octant: R = 300, L = 600, x ∈ [0, L/2], θ ∈ [0, 90°]. Diaphragm:
/// // `edge_axial0`; symmetry: `edge_axial1`, `edge_theta0` (crown line) and `edge_theta1`
/// // (side line z = 0); the pinching load P/4 acts at `corner_x1_theta0`.
/// let octant = cylindrical_panel(300.0, 300.0, 0.0, 90f64.to_radians(), 10, 10)?;
/// let k = octant.indices("corner_x1_theta0")?[0];
/// assert!((octant.positions[k] - nalgebra::Vector3::new(300.0, 0.0, 300.0)).norm() < 1e-9);
/// # Ok::<(), shellsph::ShellError>(())
/// ```
///
/// **Convention.** A point at axial position `x` \[m\] and angle `θ` \[rad\] is
///
/// ```text
/// X(x, θ) = (x, R sin θ, R cos θ),        n(x, θ) = (0, sin θ, cos θ)  (outward radial)
/// ```
///
/// so the axis is horizontal along `x`, `θ` is measured from the vertical: the crown
/// (top line, `z = R`) is at `θ = 0` and `θ` grows towards `+y` (`θ = 90°` is the side line
/// `y = R, z = 0`, `θ = 180°` the bottom line `z = −R`). This is the Scordelis–Lo roof
/// convention: with gravity along `−z`, a panel `θ ∈ [−40°, 40°]` is the roof.
///
/// Particles sit on a regular `(x, θ)` grid, on the boundary included. The surface metric
/// of a cylinder is constant (`dA = R dθ dx`), so each particle's area is the exact area
/// `R Δθ Δx` of its dual cell (half-width cells on edges, quarter cells at corners) and the
/// areas sum to `R (θ1 − θ0) L` to round-off.
///
/// Symmetric sub-models are obtained by choosing the ranges (examples above).
pub fn cylindrical_panel(
    radius: f64,
    length: f64,
    theta0: f64,
    theta1: f64,
    n_axial: usize,
    n_arc: usize,
) -> Result<ParticleCloud> {
    positive(radius, "cylinder radius [m]")?;
    positive(length, "cylinder length [m]")?;
    let (span, full) = angular_range(theta0, theta1, "panel angle θ")?;
    if full {
        return Err(ShellError::Geometry(format!(
            "panel angle range [{theta0}, {theta1}] is a full turn: use `cylinder` for a \
             closed cylinder (a panel would duplicate the seam particles)"
        )));
    }
    if n_axial == 0 || n_arc == 0 {
        return Err(ShellError::Geometry(format!(
            "a cylindrical panel needs at least one interval each way, got \
             n_axial = {n_axial}, n_arc = {n_arc}"
        )));
    }
    grid_count(n_axial, n_arc)?;
    let counts = vec![n_arc; n_axial + 1];
    let g = RingGrid {
        u0: 0.0,
        u1: length,
        rows: n_axial,
        collapse: [false, false],
        alpha0: theta0,
        span,
        full: false,
        counts: &counts,
        names: &PANEL_NAMES,
    };
    let (mut c, row_start) = ring_grid(&Cyl { r: radius }, &g)?;
    let mid = n_axial / 2;
    c.insert_set("mid_edge_theta0", ParticleSet::points(vec![row_start[mid]]));
    c.insert_set(
        "mid_edge_theta1",
        ParticleSet::points(vec![row_start[mid] + n_arc]),
    );
    if theta0 <= 0.0 && 0.0 <= theta1 {
        let j = ((-theta0 / span) * n_arc as f64).round() as usize;
        c.insert_set(
            "crown_mid",
            ParticleSet::points(vec![row_start[mid] + j.min(n_arc)]),
        );
    }
    Ok(c)
}

/// A cylindrical panel (see [`cylindrical_panel`]) with spacing as close as possible to
/// `dp` \[m\] in both directions (at least one interval each way).
pub fn cylindrical_panel_with_spacing(
    radius: f64,
    length: f64,
    theta0: f64,
    theta1: f64,
    dp: f64,
) -> Result<ParticleCloud> {
    positive(radius, "cylinder radius [m]")?;
    positive(length, "cylinder length [m]")?;
    positive(dp, "spacing dp [m]")?;
    let (span, _) = angular_range(theta0, theta1, "panel angle θ")?;
    let n_axial = intervals(length, dp, 1)?;
    let n_arc = intervals(radius * span, dp, 1)?;
    cylindrical_panel(radius, length, theta0, theta1, n_axial, n_arc)
}

/// A closed cylinder `0 ≤ x ≤ length` of radius `radius` \[m\] (axis along `x`, `θ` from the
/// crown `z = R`, see [`cylindrical_panel`]), with `n_axial` axial intervals and
/// `n_circ ≥ 3` particles per ring at `θ_j = 2π j / n_circ` — periodic in `θ`, no
/// duplicate seam particles: `(n_axial + 1) n_circ` particles. Normals are outward radial.
///
/// Named sets: `end0`, `end1` (the rims `x = 0`, `x = length`, tributary arc lengths
/// summing to `2πR`), `boundary` (both rims), `crown_mid` (`θ = 0`, grid column
/// `n_axial / 2`, exactly mid-length when `n_axial` is even) and `invert_mid` (the
/// particle opposite, `θ = 2π ⌊n_circ/2⌋ / n_circ`, exactly `θ = π` when `n_circ` is even):
/// the two load points of the full pinched cylinder.
///
/// `spacing` is `min(length / n_axial, 2πR / n_circ)`.
pub fn cylinder(radius: f64, length: f64, n_axial: usize, n_circ: usize) -> Result<ParticleCloud> {
    positive(radius, "cylinder radius [m]")?;
    positive(length, "cylinder length [m]")?;
    if n_axial == 0 {
        return Err(ShellError::Geometry(
            "a cylinder needs at least one axial interval".into(),
        ));
    }
    if n_circ < 3 {
        return Err(ShellError::Geometry(format!(
            "a closed cylinder needs at least 3 particles per ring, got n_circ = {n_circ}"
        )));
    }
    grid_count(n_axial, n_circ)?;
    let counts = vec![n_circ; n_axial + 1];
    let g = RingGrid {
        u0: 0.0,
        u1: length,
        rows: n_axial,
        collapse: [false, false],
        alpha0: 0.0,
        span: std::f64::consts::TAU,
        full: true,
        counts: &counts,
        names: &CLOSED_NAMES,
    };
    let (mut c, row_start) = ring_grid(&Cyl { r: radius }, &g)?;
    let mid = row_start[n_axial / 2];
    c.insert_set("crown_mid", ParticleSet::points(vec![mid]));
    c.insert_set("invert_mid", ParticleSet::points(vec![mid + n_circ / 2]));
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::super::annulus::tests::{check_cloud, edge_length};
    use super::*;
    use std::f64::consts::PI;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    fn analytic_normal(p: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(0.0, p.y, p.z).normalize()
    }

    #[test]
    fn scordelis_lo_panel() {
        let (r, l) = (25.0, 50.0);
        let (t0, t1) = (-40f64.to_radians(), 40f64.to_radians());
        let c = cylindrical_panel(r, l, t0, t1, 10, 12).unwrap();
        check_cloud(&c);
        assert_eq!(c.len(), 11 * 13);
        assert!(rel(c.total_area(), r * (t1 - t0) * l) < 1e-12);
        for (p, n) in c.positions.iter().zip(&c.normals) {
            assert!((p.y.hypot(p.z) - r).abs() < 1e-12);
            assert!((n - analytic_normal(p)).norm() < 1e-12);
        }
        assert!(rel(edge_length(&c, "edge_axial0"), r * (t1 - t0)) < 1e-12);
        assert!(rel(edge_length(&c, "edge_axial1"), r * (t1 - t0)) < 1e-12);
        assert!(rel(edge_length(&c, "edge_theta0"), l) < 1e-12);
        assert!(rel(edge_length(&c, "edge_theta1"), l) < 1e-12);
        for &k in c.indices("edge_axial1").unwrap() {
            assert_eq!(c.positions[k].x, l);
        }
        for &k in c.indices("edge_theta1").unwrap() {
            let p = c.positions[k];
            assert!((p.y.atan2(p.z) - t1).abs() < 1e-12);
        }
        let k = c.indices("mid_edge_theta1").unwrap()[0];
        let expect = Vector3::new(0.5 * l, r * t1.sin(), r * t1.cos());
        assert!((c.positions[k] - expect).norm() < 1e-12);
        let k = c.indices("crown_mid").unwrap()[0];
        assert!((c.positions[k] - Vector3::new(0.5 * l, 0.0, r)).norm() < 1e-12);
        assert!((c.normals[k] - Vector3::z()).norm() < 1e-15);
        assert_eq!(c.set("boundary").unwrap().len(), 2 * 13 + 2 * 9);
        assert_eq!(c.set("corners").unwrap().len(), 4);
    }

    #[test]
    fn quarter_and_octant_submodels() {
        let c = cylindrical_panel(25.0, 25.0, 0.0, 40f64.to_radians(), 6, 6).unwrap();
        check_cloud(&c);
        let k = c.indices("corner_x1_theta1").unwrap()[0];
        let t1 = 40f64.to_radians();
        assert!(
            (c.positions[k] - Vector3::new(25.0, 25.0 * t1.sin(), 25.0 * t1.cos())).norm() < 1e-12
        );
        // crown on the θ0 edge
        let k = c.indices("crown_mid").unwrap()[0];
        assert!(c.indices("edge_theta0").unwrap().contains(&k));
        let c = cylindrical_panel(300.0, 300.0, 0.0, 0.5 * PI, 8, 8).unwrap();
        check_cloud(&c);
        assert!(rel(c.total_area(), 300.0 * 0.5 * PI * 300.0) < 1e-12);
        let k = c.indices("corner_x1_theta0").unwrap()[0];
        assert!((c.positions[k] - Vector3::new(300.0, 0.0, 300.0)).norm() < 1e-12);
        let k = c.indices("corner_x0_theta1").unwrap()[0];
        assert!((c.positions[k] - Vector3::new(0.0, 300.0, 0.0)).norm() < 1e-9);
        assert!((c.normals[k] - Vector3::y()).norm() < 1e-12);
        // no crown when θ = 0 is outside the range
        let c = cylindrical_panel(1.0, 1.0, 0.2, 0.6, 2, 2).unwrap();
        assert!(c.set("crown_mid").is_err());
        // odd n_axial: mid-edge is the grid column n_axial / 2
        let c = cylindrical_panel(1.0, 3.0, 0.0, 1.0, 3, 2).unwrap();
        let k = c.indices("mid_edge_theta1").unwrap()[0];
        assert!((c.positions[k].x - 1.0).abs() < 1e-12);
    }

    #[test]
    fn panel_with_spacing() {
        let c = cylindrical_panel_with_spacing(2.0, 3.0, 0.0, 1.0, 0.1).unwrap();
        check_cloud(&c);
        assert_eq!(c.len(), 31 * 21);
        assert!(rel(c.total_area(), 2.0 * 3.0) < 1e-12);
    }

    #[test]
    fn closed_cylinder() {
        let (r, l) = (3.0, 10.0);
        let c = cylinder(r, l, 10, 16).unwrap();
        check_cloud(&c);
        assert_eq!(c.len(), 11 * 16);
        assert!(rel(c.total_area(), 2.0 * PI * r * l) < 1e-12);
        assert!(rel(edge_length(&c, "end0"), 2.0 * PI * r) < 1e-12);
        assert!(rel(edge_length(&c, "end1"), 2.0 * PI * r) < 1e-12);
        for (p, n) in c.positions.iter().zip(&c.normals) {
            assert!((n - analytic_normal(p)).norm() < 1e-12);
        }
        assert_eq!(c.set("boundary").unwrap().len(), 32);
        assert!(c.set("edge_theta0").is_err() && c.set("corners").is_err());
        let a = c.positions[c.indices("crown_mid").unwrap()[0]];
        let b = c.positions[c.indices("invert_mid").unwrap()[0]];
        assert!((a - Vector3::new(5.0, 0.0, r)).norm() < 1e-12);
        assert!((b - Vector3::new(5.0, 0.0, -r)).norm() < 1e-12);
    }

    #[test]
    fn bad_cylinder_is_an_error() {
        let g = |r: Result<ParticleCloud>| matches!(r, Err(ShellError::Geometry(_)));
        assert!(g(cylindrical_panel(0.0, 1.0, 0.0, 1.0, 2, 2)));
        assert!(g(cylindrical_panel(1.0, -1.0, 0.0, 1.0, 2, 2)));
        assert!(g(cylindrical_panel(1.0, f64::NAN, 0.0, 1.0, 2, 2)));
        assert!(g(cylindrical_panel(1.0, 1.0, 1.0, 0.5, 2, 2))); // reversed
        assert!(g(cylindrical_panel(1.0, 1.0, f64::NAN, 0.5, 2, 2)));
        assert!(g(cylindrical_panel(1.0, 1.0, 0.0, 2.0 * PI, 2, 2))); // full turn
        assert!(g(cylindrical_panel(1.0, 1.0, 0.0, 7.0, 2, 2))); // beyond a turn
        assert!(g(cylindrical_panel(1.0, 1.0, 0.0, 1.0, 0, 2)));
        assert!(g(cylindrical_panel(1.0, 1.0, 0.0, 1.0, 2, 0)));
        assert!(g(cylindrical_panel(1.0, 1.0, 0.0, 1.0, usize::MAX, 2)));
        assert!(g(cylindrical_panel_with_spacing(1.0, 1.0, 0.0, 1.0, 0.0)));
        assert!(g(cylindrical_panel_with_spacing(
            1.0, 1.0, 0.0, 1.0, 1e-300
        )));
        assert!(g(cylinder(1.0, 1.0, 2, 2))); // n_circ < 3
        assert!(g(cylinder(1.0, 1.0, 0, 8)));
        assert!(g(cylinder(f64::INFINITY, 1.0, 2, 8)));
        assert!(g(cylinder(1.0, 0.0, 2, 8)));
    }
}
