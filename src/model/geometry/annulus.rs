//! Flat annuli, annular sectors and disks in the plane `z = 0`, normal `+z`.
//!
//! This module also hosts the crate-private *ring-grid engine* shared with the cylinder and
//! sphere generators: particles on rows `u = const` of a surface parametrised by
//! `(u, α)`, each row with its own number of intervals in `α`, periodic or bounded in `α`,
//! and optionally collapsed to a single particle at either end row (a pole or a centre).

use std::f64::consts::TAU;

use nalgebra::Vector3;

use super::{ParticleCloud, ParticleSet};
use crate::error::{Result, ShellError};

/// Largest number of particles a generator will produce (a guard against nonsense input
/// such as a spacing of `1e-15` m, which would otherwise exhaust memory): 10 million, about
/// 15 GB once built into a simulation (≈ 1.5 kB per particle with its neighbour list).
pub const MAX_PARTICLES: usize = 10_000_000;

/// Relative tolerance for recognising an angular range as a full turn.
pub(super) const FULL_TURN_TOL: f64 = 1e-9;

/// Checks that `value` is finite and strictly positive; `what` names it in the error.
pub(super) fn positive(value: f64, what: &str) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ShellError::Geometry(format!(
            "{what} must be finite and > 0, got {value}"
        )))
    }
}

/// Validates an angular range `[a0, a1]` \[rad\]: both finite, `a1 > a0`, at most one full
/// turn. Returns `(span, full)`, where `full` says the range is a full turn (to the relative
/// tolerance [`FULL_TURN_TOL`]) and must be treated as periodic.
pub(super) fn angular_range(a0: f64, a1: f64, what: &str) -> Result<(f64, bool)> {
    if !(a0.is_finite() && a1.is_finite()) {
        return Err(ShellError::Geometry(format!(
            "{what} range must be finite, got [{a0}, {a1}]"
        )));
    }
    if a1 <= a0 {
        return Err(ShellError::Geometry(format!(
            "{what} range [{a0}, {a1}] is empty or reversed: the end must exceed the start"
        )));
    }
    let span = a1 - a0;
    if span > TAU * (1.0 + FULL_TURN_TOL) {
        return Err(ShellError::Geometry(format!(
            "{what} range [{a0}, {a1}] spans {span} rad, more than a full turn (2π)"
        )));
    }
    Ok((span, span >= TAU * (1.0 - FULL_TURN_TOL)))
}

/// Number of intervals of size close to `dp` in a length `len` (at least `min`), with the
/// [`MAX_PARTICLES`] guard.
pub(super) fn intervals(len: f64, dp: f64, min: usize) -> Result<usize> {
    let n = (len / dp).round();
    if !(n.is_finite() && n <= MAX_PARTICLES as f64) {
        return Err(ShellError::Geometry(format!(
            "spacing {dp} m is too small for a length of {len} m \
             (more than {MAX_PARTICLES} particles)"
        )));
    }
    Ok((n as usize).max(min))
}

/// `(n_a + 1)(n_b + 1)` particles, or an error if that exceeds [`MAX_PARTICLES`].
pub(super) fn grid_count(n_a: usize, n_b: usize) -> Result<usize> {
    n_a.checked_add(1)
        .zip(n_b.checked_add(1))
        .and_then(|(a, b)| a.checked_mul(b))
        .filter(|&n| n <= MAX_PARTICLES)
        .ok_or_else(|| {
            ShellError::Geometry(format!(
                "{n_a} × {n_b} intervals is more than {MAX_PARTICLES} particles"
            ))
        })
}

/// A surface parametrised by `(u, α)` whose rows `u = const` are rings or arcs in `α`.
pub(super) trait RingSurface {
    /// Position of the point `(u, α)` \[m\].
    fn point(&self, u: f64, a: f64) -> Vector3<f64>;
    /// Unit normal at `(u, α)`.
    fn normal(&self, u: f64, a: f64) -> Vector3<f64>;
    /// Exact area per radian of `α` of the band `ua ≤ u ≤ ub` \[m²/rad\].
    fn band(&self, ua: f64, ub: f64) -> f64;
    /// Arc length per radian of `α` along the row `u` \[m/rad\].
    fn ring_radius(&self, u: f64) -> f64;
    /// Exact length of a curve `α = const` from `ua` to `ub` \[m\].
    fn meridian(&self, ua: f64, ub: f64) -> f64;
}

/// Set names used by [`ring_grid`].
pub(super) struct RingNames {
    /// Edge set of the first row (omitted when that row is collapsed).
    pub edge_row0: &'static str,
    /// Edge set of the last row (omitted when that row is collapsed).
    pub edge_row1: &'static str,
    /// Edge set `α = α0` (bounded range only).
    pub edge_angle0: &'static str,
    /// Edge set `α = α1` (bounded range only).
    pub edge_angle1: &'static str,
    /// Tags of the first/last rows in corner names `corner_{row}_{angle}`.
    pub tag_row: [&'static str; 2],
    /// Tags of the two angular edges in corner names.
    pub tag_angle: [&'static str; 2],
    /// Point set of the collapsed first/last row (pole, centre).
    pub point_row: [&'static str; 2],
}

/// Layout of a ring grid: rows `u_i = u0 + i (u1 − u0)/rows`, `i = 0..=rows`.
pub(super) struct RingGrid<'a> {
    /// First row parameter.
    pub u0: f64,
    /// Last row parameter.
    pub u1: f64,
    /// Number of row intervals (at least 1; at least 2 when both ends collapse).
    pub rows: usize,
    /// The first row is a single particle (a pole or centre).
    pub collapse: [bool; 2],
    /// Start of the angular range \[rad\].
    pub alpha0: f64,
    /// Angular span \[rad\].
    pub span: f64,
    /// Periodic in `α` (a full turn: no seam particles at `α0 + span`).
    pub full: bool,
    /// Angular intervals per row (`rows + 1` entries; ignored for collapsed rows).
    pub counts: &'a [usize],
    /// Set names.
    pub names: &'a RingNames,
}

/// Builds a ring-grid cloud. Returns the cloud and the index of the first particle of
/// every row (`rows + 2` entries, the last one being the particle count).
pub(super) fn ring_grid<S: RingSurface>(
    s: &S,
    g: &RingGrid<'_>,
) -> Result<(ParticleCloud, Vec<usize>)> {
    let rows = g.rows;
    if rows == 0 || g.counts.len() != rows + 1 {
        return Err(ShellError::Geometry(
            "a ring grid needs at least one row interval".into(),
        ));
    }
    if g.collapse[0] && g.collapse[1] && rows < 2 {
        return Err(ShellError::Geometry(
            "a surface closed at both ends needs at least two row intervals".into(),
        ));
    }
    let collapsed = |i: usize| (i == 0 && g.collapse[0]) || (i == rows && g.collapse[1]);
    let min_m = if g.full { 3 } else { 1 };
    let mut total = 0usize;
    for i in 0..=rows {
        let np = if collapsed(i) {
            1
        } else {
            let m = g.counts[i];
            if m < min_m {
                return Err(ShellError::Geometry(format!(
                    "row {i} has {m} angular intervals, at least {min_m} are needed{}",
                    if g.full { " on a closed ring" } else { "" }
                )));
            }
            if g.full { m } else { m + 1 }
        };
        total = total
            .checked_add(np)
            .filter(|&t| t <= MAX_PARTICLES)
            .ok_or_else(|| {
                ShellError::Geometry(format!("more than {MAX_PARTICLES} particles requested"))
            })?;
    }

    let du = (g.u1 - g.u0) / rows as f64;
    let u_at = |i: usize| {
        if i == rows {
            g.u1
        } else {
            g.u0 + i as f64 * du
        }
    };
    // dual-cell boundary between rows i-1 and i (same expression from both sides, so the
    // band areas telescope exactly)
    let mid = |i: usize| g.u0 + (i as f64 - 0.5) * du;

    let mut c = ParticleCloud {
        positions: Vec::with_capacity(total),
        normals: Vec::with_capacity(total),
        areas: Vec::with_capacity(total),
        ..Default::default()
    };
    let mut row_start = Vec::with_capacity(rows + 2);
    let mut edge_row = [(Vec::new(), Vec::new()), (Vec::new(), Vec::new())];
    let mut edge_angle = [(Vec::new(), Vec::new()), (Vec::new(), Vec::new())];
    let mut point_row: [Option<usize>; 2] = [None, None];
    let mut arc_max = 0.0f64;
    for i in 0..=rows {
        row_start.push(c.len());
        let u = u_at(i);
        let ua = if i == 0 { g.u0 } else { mid(i) };
        let ub = if i == rows { g.u1 } else { mid(i + 1) };
        let band = s.band(ua, ub);
        let merid = s.meridian(ua, ub);
        if collapsed(i) {
            let k = c.len();
            c.positions.push(s.point(u, g.alpha0));
            c.normals.push(s.normal(u, g.alpha0).normalize());
            c.areas.push(band * g.span);
            point_row[usize::from(i != 0)] = Some(k);
            if !g.full {
                for e in &mut edge_angle {
                    e.0.push(k);
                    e.1.push(merid);
                }
            }
            continue;
        }
        let m = g.counts[i];
        let da = g.span / m as f64;
        arc_max = arc_max.max(s.ring_radius(u) * da);
        let np = if g.full { m } else { m + 1 };
        for j in 0..np {
            let last = !g.full && j == m;
            let a = if last {
                g.alpha0 + g.span
            } else {
                g.alpha0 + j as f64 * da
            };
            let w = if !g.full && (j == 0 || last) {
                0.5 * da
            } else {
                da
            };
            let k = c.len();
            c.positions.push(s.point(u, a));
            c.normals.push(s.normal(u, a).normalize());
            c.areas.push(band * w);
            for (end, e) in edge_row.iter_mut().enumerate() {
                if (end == 0 && i == 0) || (end == 1 && i == rows) {
                    e.0.push(k);
                    e.1.push(s.ring_radius(u) * w);
                }
            }
            if !g.full && j == 0 {
                edge_angle[0].0.push(k);
                edge_angle[0].1.push(merid);
            }
            if last {
                edge_angle[1].0.push(k);
                edge_angle[1].1.push(merid);
            }
        }
    }
    row_start.push(c.len());
    c.spacing = super::Spacing::Uniform(s.meridian(g.u0, g.u0 + du).min(arc_max));

    let n = g.names;
    let mut boundary = Vec::new();
    let row_names = [n.edge_row0, n.edge_row1];
    for (end, (ids, lens)) in edge_row.into_iter().enumerate() {
        if !g.collapse[end] {
            boundary.extend_from_slice(&ids);
            c.insert_set(row_names[end], ParticleSet::edge(ids, lens));
        }
    }
    if !g.full {
        let angle_names = [n.edge_angle0, n.edge_angle1];
        for (side, (ids, lens)) in edge_angle.into_iter().enumerate() {
            boundary.extend_from_slice(&ids);
            c.insert_set(angle_names[side], ParticleSet::edge(ids, lens));
        }
        let mut corners = Vec::new();
        for end in 0..2 {
            if g.collapse[end] {
                continue;
            }
            let r = if end == 0 { 0 } else { rows };
            let ends = [row_start[r], row_start[r + 1] - 1];
            for (&k, tag) in ends.iter().zip(n.tag_angle) {
                c.insert_set(
                    format!("corner_{}_{tag}", n.tag_row[end]),
                    ParticleSet::points(vec![k]),
                );
                corners.push(k);
            }
        }
        corners.sort_unstable();
        corners.dedup();
        c.insert_set("corners", ParticleSet::points(corners));
    }
    for (k, name) in point_row.into_iter().zip(n.point_row) {
        if let Some(k) = k {
            c.insert_set(name, ParticleSet::points(vec![k]));
        }
    }
    boundary.sort_unstable();
    boundary.dedup();
    c.insert_set("boundary", ParticleSet::points(boundary));
    Ok((c, row_start))
}

/// The plane `z = 0` in polar coordinates `(r, α)`.
struct Plane;

impl RingSurface for Plane {
    fn point(&self, r: f64, a: f64) -> Vector3<f64> {
        let (s, c) = a.sin_cos();
        Vector3::new(r * c, r * s, 0.0)
    }
    fn normal(&self, _r: f64, _a: f64) -> Vector3<f64> {
        Vector3::z()
    }
    fn band(&self, ra: f64, rb: f64) -> f64 {
        0.5 * (rb - ra) * (rb + ra)
    }
    fn ring_radius(&self, r: f64) -> f64 {
        r
    }
    fn meridian(&self, ra: f64, rb: f64) -> f64 {
        rb - ra
    }
}

const ANNULUS_NAMES: RingNames = RingNames {
    edge_row0: "inner",
    edge_row1: "outer",
    edge_angle0: "edge_angle0",
    edge_angle1: "edge_angle1",
    tag_row: ["inner", "outer"],
    tag_angle: ["angle0", "angle1"],
    point_row: ["centre", "unused"],
};

/// Validates radii; returns `(r0, disk)` with `r0` snapped to 0 (a disk) when
/// `r0 ≤ 1e-9 r1`.
fn radii(r0: f64, r1: f64) -> Result<(f64, bool)> {
    positive(r1, "outer radius r1 [m]")?;
    if !(r0.is_finite() && r0 >= 0.0) {
        return Err(ShellError::Geometry(format!(
            "inner radius r0 must be finite and >= 0, got {r0}"
        )));
    }
    if r0 >= r1 {
        return Err(ShellError::Geometry(format!(
            "inner radius r0 = {r0} must be smaller than the outer radius r1 = {r1}"
        )));
    }
    let disk = r0 <= 1e-9 * r1;
    Ok((if disk { 0.0 } else { r0 }, disk))
}

/// A flat annulus or annular sector `r0 ≤ r ≤ r1`, `angle0 ≤ α ≤ angle1` in the plane
/// `z = 0`, normal `+z`, on a polar grid with **the same number of angular intervals on
/// every ring** (the convention is below).
///
/// * `r0`, `r1`: inner and outer radius \[m\], `0 ≤ r0 < r1`. `r0 = 0` (or `r0 ≤ 1e-9 r1`)
///   gives a disk or circular sector with a single particle at the centre (no `inner` set).
/// * `angle0`, `angle1`: angular range \[rad\], `angle0 < angle1 ≤ angle0 + 2π`. A full turn
///   (to a relative `1e-9`) gives a closed annulus, periodic in `α` without duplicate seam
///   particles.
/// * `n_radial`: radial intervals (`n_radial + 1` rings, rims included), at least 1.
/// * `n_angle`: angular intervals per ring, at least 1 for a sector and 3 for a full turn
///   (a sector ring has `n_angle + 1` particles, a closed ring `n_angle`).
///
/// Named sets: `inner` (ring `r = r0`, absent for a disk), `outer` (`r = r1`) — both edge
/// sets with tributary arc lengths summing to `r (angle1 − angle0)`; for a sector
/// `edge_angle0`, `edge_angle1` (the radial edges, tributary lengths summing to `r1 − r0`),
/// `corners` and `corner_{inner,outer}_{angle0,angle1}` (no `inner` corners for a disk);
/// `centre` for a disk; `boundary` (all edge particles once).
///
/// `spacing` is the smaller of the radial spacing and the largest along-ring spacing.
///
/// ```
/// use shellsph::model::annulus;
/// use std::f64::consts::PI;
/// // a quarter annulus 1 ≤ r ≤ 2, 0 ≤ α ≤ 90°
/// let c = annulus(1.0, 2.0, 0.0, 0.5 * PI, 4, 8).unwrap();
/// assert!((c.total_area() - 0.5 * (4.0 - 1.0) * 0.5 * PI).abs() < 1e-12);
/// ```
///
/// A point is `(r cos α, r sin α, 0)`: `r` is the distance from the origin \[m\] and `α` the
/// polar angle \[rad\], measured from `+x` towards `+y`. Particles sit on rings at uniform
/// radial spacing, including the inner and outer rims, and (for a sector) on the two
/// straight radial edges. Two ring layouts are offered:
///
/// * [`annulus`]: the same number of angular intervals on every ring (a polar grid; the
///   along-ring spacing grows with `r`);
/// * [`annulus_uniform`]: the number of intervals on each ring proportional to its
///   circumference, so the spacing is near-uniform (`≈ dp`) everywhere — usually the better
///   choice for SPH.
///
/// Each particle's area is the exact area of its dual cell `[r_a, r_b] × [α_a, α_b]`,
/// `½ (r_b² − r_a²)(α_b − α_a)`, so the areas sum to the exact area `½ (r1² − r0²)(α1 − α0)`
/// to round-off.
pub fn annulus(
    r0: f64,
    r1: f64,
    angle0: f64,
    angle1: f64,
    n_radial: usize,
    n_angle: usize,
) -> Result<ParticleCloud> {
    let (r0, disk) = radii(r0, r1)?;
    let (span, full) = angular_range(angle0, angle1, "angle")?;
    if n_radial == 0 {
        return Err(ShellError::Geometry(
            "an annulus needs at least one radial interval".into(),
        ));
    }
    let min_m = if full { 3 } else { 1 };
    if n_angle < min_m {
        return Err(ShellError::Geometry(format!(
            "n_angle = {n_angle}: {} needs at least {min_m} angular intervals",
            if full {
                "a closed annulus"
            } else {
                "an annular sector"
            }
        )));
    }
    grid_count(n_radial, n_angle)?;
    let counts = vec![n_angle; n_radial + 1];
    let g = RingGrid {
        u0: r0,
        u1: r1,
        rows: n_radial,
        collapse: [disk, false],
        alpha0: angle0,
        span,
        full,
        counts: &counts,
        names: &ANNULUS_NAMES,
    };
    Ok(ring_grid(&Plane, &g)?.0)
}

/// A flat annulus or annular sector (see [`annulus`] for the geometry, parameters and
/// sets) with **near-uniform spacing `≈ dp` \[m\]**: `round((r1 − r0)/dp)` radial intervals
/// (at least 1) and on each ring `round(r (angle1 − angle0)/dp)` angular intervals (at
/// least 1 on a sector, 3 on a closed ring), i.e. proportional to the ring's length.
///
/// ```
/// use shellsph::model::annulus_uniform;
/// use std::f64::consts::TAU;
/// // a closed annulus 0.5 ≤ r ≤ 1 with spacing ≈ 0.05 m
/// let c = annulus_uniform(0.5, 1.0, 0.0, TAU, 0.05).unwrap();
/// assert!((c.total_area() - 0.5 * (1.0 - 0.25) * TAU).abs() < 1e-12);
/// assert!(c.set("outer").is_ok() && c.set("edge_angle0").is_err());
/// ```
pub fn annulus_uniform(
    r0: f64,
    r1: f64,
    angle0: f64,
    angle1: f64,
    dp: f64,
) -> Result<ParticleCloud> {
    let (r0, disk) = radii(r0, r1)?;
    let (span, full) = angular_range(angle0, angle1, "angle")?;
    positive(dp, "spacing dp [m]")?;
    let rows = intervals(r1 - r0, dp, 1)?;
    let dr = (r1 - r0) / rows as f64;
    let min_m = if full { 3 } else { 1 };
    let counts = (0..=rows)
        .map(|i| {
            let r = if i == rows { r1 } else { r0 + i as f64 * dr };
            intervals(r * span, dp, min_m)
        })
        .collect::<Result<Vec<_>>>()?;
    let g = RingGrid {
        u0: r0,
        u1: r1,
        rows,
        collapse: [disk, false],
        alpha0: angle0,
        span,
        full,
        counts: &counts,
        names: &ANNULUS_NAMES,
    };
    Ok(ring_grid(&Plane, &g)?.0)
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Minimum pairwise distance (brute force).
    pub(crate) fn min_distance(c: &ParticleCloud) -> f64 {
        let mut d = f64::INFINITY;
        for i in 0..c.len() {
            for j in i + 1..c.len() {
                d = d.min((c.positions[i] - c.positions[j]).norm());
            }
        }
        d
    }

    /// Sum of the tributary lengths of an edge set.
    pub(crate) fn edge_length(c: &ParticleCloud, name: &str) -> f64 {
        c.set(name)
            .unwrap()
            .tributary_lengths
            .as_ref()
            .unwrap()
            .iter()
            .sum()
    }

    /// Common checks: unit normals, positive areas, no duplicates, consistent sets.
    pub(crate) fn check_cloud(c: &ParticleCloud) {
        assert_eq!(c.positions.len(), c.normals.len());
        assert_eq!(c.positions.len(), c.areas.len());
        assert!(c.spacing_of(0) > 0.0 && c.spacing_of(0).is_finite());
        for (i, n) in c.normals.iter().enumerate() {
            assert!((n.norm() - 1.0).abs() < 1e-12, "normal {i} not unit");
            assert!(c.areas[i] > 0.0, "area {i} not positive");
        }
        assert!(
            min_distance(c) > 0.1 * c.spacing_of(0),
            "duplicate particles"
        );
        for (name, s) in &c.sets {
            assert!(
                s.indices.iter().all(|&k| k < c.len()),
                "set {name} out of range"
            );
            if let Some(l) = &s.tributary_lengths {
                assert_eq!(l.len(), s.len(), "set {name}");
                assert!(l.iter().all(|&x| x > 0.0), "set {name}");
            }
            let mut ids = s.indices.clone();
            ids.sort_unstable();
            ids.dedup();
            assert_eq!(ids.len(), s.len(), "set {name} repeats a particle");
        }
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn sector_fixed_grid() {
        let (r0, r1, a0, a1) = (0.5, 2.0, 0.3, 1.9);
        let c = annulus(r0, r1, a0, a1, 6, 10).unwrap();
        check_cloud(&c);
        assert_eq!(c.len(), 7 * 11);
        assert!(rel(c.total_area(), 0.5 * (r1 * r1 - r0 * r0) * (a1 - a0)) < 1e-12);
        assert!(rel(edge_length(&c, "inner"), r0 * (a1 - a0)) < 1e-12);
        assert!(rel(edge_length(&c, "outer"), r1 * (a1 - a0)) < 1e-12);
        assert!(rel(edge_length(&c, "edge_angle0"), r1 - r0) < 1e-12);
        assert!(rel(edge_length(&c, "edge_angle1"), r1 - r0) < 1e-12);
        for &k in c.indices("inner").unwrap() {
            assert!((c.positions[k].norm() - r0).abs() < 1e-12);
        }
        for &k in c.indices("edge_angle1").unwrap() {
            let p = c.positions[k];
            assert!((p.y.atan2(p.x) - a1).abs() < 1e-12);
        }
        let k = c.indices("corner_outer_angle1").unwrap()[0];
        assert!((c.positions[k] - Vector3::new(r1 * a1.cos(), r1 * a1.sin(), 0.0)).norm() < 1e-12);
        assert_eq!(c.set("corners").unwrap().len(), 4);
        assert_eq!(c.set("boundary").unwrap().len(), 2 * 11 + 2 * 5);
        assert!(c.normals.iter().all(|n| (n - Vector3::z()).norm() < 1e-15));
    }

    #[test]
    fn closed_uniform_annulus() {
        let (r0, r1, dp) = (0.4, 1.0, 0.05);
        let c = annulus_uniform(r0, r1, 0.0, 2.0 * PI, dp).unwrap();
        check_cloud(&c);
        assert!(rel(c.total_area(), PI * (r1 * r1 - r0 * r0)) < 1e-12);
        assert!(rel(edge_length(&c, "inner"), 2.0 * PI * r0) < 1e-12);
        assert!(rel(edge_length(&c, "outer"), 2.0 * PI * r1) < 1e-12);
        assert!(c.set("edge_angle0").is_err() && c.set("corners").is_err());
        // ring counts ∝ circumference: the outer ring has ~2πr1/dp particles
        assert_eq!(
            c.set("outer").unwrap().len(),
            (2.0 * PI * r1 / dp).round() as usize
        );
        assert_eq!(
            c.set("inner").unwrap().len(),
            (2.0 * PI * r0 / dp).round() as usize
        );
        assert_eq!(
            c.set("boundary").unwrap().len(),
            c.set("inner").unwrap().len() + c.set("outer").unwrap().len()
        );
        // near-uniform: nearest-neighbour distances stay within a narrow band around dp
        assert!(min_distance(&c) > 0.7 * dp);
    }

    #[test]
    fn disk_and_circular_sector() {
        let c = annulus_uniform(0.0, 1.0, 0.0, 2.0 * PI, 0.1).unwrap();
        check_cloud(&c);
        assert!(rel(c.total_area(), PI) < 1e-12);
        let k = c.indices("centre").unwrap()[0];
        assert_eq!(c.positions[k], Vector3::zeros());
        assert!(c.set("inner").is_err());
        let c = annulus(0.0, 1.0, 0.0, 0.5 * PI, 5, 6).unwrap();
        check_cloud(&c);
        assert!(rel(c.total_area(), 0.25 * PI) < 1e-12);
        assert!(rel(edge_length(&c, "edge_angle0"), 1.0) < 1e-12);
        assert!(c.indices("edge_angle0").unwrap().contains(&0));
        assert!(c.indices("edge_angle1").unwrap().contains(&0));
        assert_eq!(c.set("corners").unwrap().len(), 2);
        assert_eq!(c.len(), 1 + 5 * 7);
    }

    #[test]
    fn bad_annulus_is_an_error() {
        let g = |r: Result<ParticleCloud>| matches!(r, Err(ShellError::Geometry(_)));
        assert!(g(annulus(1.0, 0.5, 0.0, 1.0, 2, 2))); // r0 >= r1
        assert!(g(annulus(-0.1, 0.5, 0.0, 1.0, 2, 2))); // r0 < 0
        assert!(g(annulus(0.1, f64::NAN, 0.0, 1.0, 2, 2)));
        assert!(g(annulus(0.1, 1.0, 1.0, 1.0, 2, 2))); // empty angle range
        assert!(g(annulus(0.1, 1.0, 0.0, f64::INFINITY, 2, 2)));
        assert!(g(annulus(0.1, 1.0, 0.0, 7.0, 2, 2))); // more than a turn
        assert!(g(annulus(0.1, 1.0, 0.0, 1.0, 0, 2))); // no radial interval
        assert!(g(annulus(0.1, 1.0, 0.0, 1.0, 2, 0))); // no angular interval
        assert!(g(annulus(0.1, 1.0, 0.0, TAU, 2, 2))); // closed ring needs 3
        assert!(g(annulus(0.1, 1.0, 0.0, 1.0, usize::MAX, 2)));
        assert!(g(annulus_uniform(0.1, 1.0, 0.0, 1.0, 0.0)));
        assert!(g(annulus_uniform(0.1, 1.0, 0.0, 1.0, 1e-300)));
    }
}
