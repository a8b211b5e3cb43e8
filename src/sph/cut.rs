//! Cuts (slits, cracks) through the sheet: particle pairs whose connecting chord crosses
//! a cut do not interact.

use nalgebra::Vector3;

use crate::error::{Result, ShellError};
use crate::sph::PairFilter;

/// One cut surface (the kinds and their geometry are below).
///
/// A cut is one of
///
/// * [`Cut::Slit`]: a straight slit from `a` to `b` on a surface whose normal at the slit
///   is `normal`. The cut surface is the planar strip swept by the segment `a b` along
///   `±normal` up to `half_depth` on either side, i.e. the part of the plane through `a`
///   with unit normal `m = (b - a) × normal / |(b - a) × normal|` that lies in
///   `0 ≤ s ≤ 1`, `|w| ≤ half_depth`, with `p = a + s (b - a) + w n̂ + 0 m` (`n̂` the part
///   of `normal` perpendicular to `b - a`, normalised). A pair `(X_i, X_j)` crosses it when
///   `X_i` and `X_j` lie on strictly different sides of the plane (`m·(X - a) > 0` against
///   `≤ 0`) and the point where the chord meets the plane lies in that strip. For a flat
///   sheet the depth only has to exceed the sheet's out-of-plane extent; for a curved
///   sheet choose it of the order of the kernel support so that the chord's sagitta is
///   covered.
/// * [`Cut::Surface`]: an arbitrary cut surface given as triangles (e.g. a crack front
///   following a curved shell); a pair crosses it when its chord intersects any triangle
///   (Möller–Trumbore test, end points included).
///
/// Several cuts combine in [`Cuts`]: a pair interacts only if it crosses none. [`Cut`] and
/// [`Cuts`] implement [`PairFilter`], so they are passed to
/// [`crate::solve::SimulationBuilder::pair_filter`].
///
/// **Near a slit tip.** Removing the pairs across a slit leaves each particle on a slit
/// face with a one-sided neighbourhood, which the CSPM correction handles like a free
/// edge (first-order consistency is kept). A particle that is left with too few
/// neighbours in some tangential direction (e.g. a row isolated between two cuts) has a
/// singular or ill-conditioned CSPM matrix; the builder then fails with
/// [`crate::ShellError::IllConditioned`] naming that particle, it never runs with it.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Cut {
    /// A straight slit `a → b` \[m\] swept along `±normal` by `half_depth` \[m\].
    Slit {
        /// First end point \[m\].
        a: Vector3<f64>,
        /// Second end point \[m\].
        b: Vector3<f64>,
        /// Unit plane normal `m` of the cut plane (derived).
        plane_normal: Vector3<f64>,
        /// Unit sweep direction `n̂` (shell normal made perpendicular to `b - a`).
        sweep: Vector3<f64>,
        /// Half extent of the sweep along `n̂` \[m\].
        half_depth: f64,
    },
    /// A cut surface made of triangles (vertex coordinates \[m\]).
    Surface {
        /// Triangles, three vertices each.
        triangles: Vec<[Vector3<f64>; 3]>,
    },
}

fn finite(v: &Vector3<f64>) -> bool {
    v.iter().all(|c| c.is_finite())
}

impl Cut {
    /// A straight slit from `a` to `b` \[m\] in a sheet with normal `normal` at the slit,
    /// swept by `half_depth` \[m\] (> 0) on either side of the sheet.
    ///
    /// Errors ([`ShellError::Geometry`]): non-finite input, `a = b`, `normal` parallel to
    /// `b - a` or zero, `half_depth` not finite and > 0.
    pub fn slit(
        a: Vector3<f64>,
        b: Vector3<f64>,
        normal: Vector3<f64>,
        half_depth: f64,
    ) -> Result<Self> {
        if !(finite(&a) && finite(&b) && finite(&normal)) {
            return Err(ShellError::Geometry(
                "slit end points and normal must be finite".into(),
            ));
        }
        if !(half_depth.is_finite() && half_depth > 0.0) {
            return Err(ShellError::Geometry(format!(
                "slit half depth must be finite and > 0, got {half_depth}"
            )));
        }
        let ab = b - a;
        let len = ab.norm();
        if len == 0.0 {
            return Err(ShellError::Geometry("slit end points coincide".into()));
        }
        let t = ab / len;
        let n = normal - t * t.dot(&normal);
        if n.norm() < 1e-9 * normal.norm().max(f64::MIN_POSITIVE) || normal.norm() == 0.0 {
            return Err(ShellError::Geometry(
                "slit normal is zero or parallel to the slit".into(),
            ));
        }
        let sweep = n.normalize();
        let plane_normal = t.cross(&sweep);
        Ok(Cut::Slit {
            a,
            b,
            plane_normal,
            sweep,
            half_depth,
        })
    }

    /// A cut surface from `vertices` \[m\] and `triangles` (vertex indices).
    ///
    /// Errors ([`ShellError::Geometry`]): no triangles, an index out of range, a
    /// non-finite vertex, or a degenerate (zero-area) triangle.
    pub fn surface(vertices: &[Vector3<f64>], triangles: &[[usize; 3]]) -> Result<Self> {
        if triangles.is_empty() {
            return Err(ShellError::Geometry(
                "a cut surface needs at least one triangle".into(),
            ));
        }
        let mut out = Vec::with_capacity(triangles.len());
        for (k, t) in triangles.iter().enumerate() {
            let mut v = [Vector3::zeros(); 3];
            for (c, &i) in t.iter().enumerate() {
                let p = vertices.get(i).ok_or_else(|| {
                    ShellError::Geometry(format!(
                        "cut triangle {k} refers to vertex {i} of {}",
                        vertices.len()
                    ))
                })?;
                if !finite(p) {
                    return Err(ShellError::Geometry(format!(
                        "cut vertex {i} is not finite"
                    )));
                }
                v[c] = *p;
            }
            if (v[1] - v[0]).cross(&(v[2] - v[0])).norm() == 0.0 {
                return Err(ShellError::Geometry(format!(
                    "cut triangle {k} is degenerate"
                )));
            }
            out.push(v);
        }
        Ok(Cut::Surface { triangles: out })
    }

    /// Whether the chord `xi → xj` crosses this cut.
    pub fn crosses(&self, xi: &Vector3<f64>, xj: &Vector3<f64>) -> bool {
        match self {
            Cut::Slit {
                a,
                b,
                plane_normal,
                sweep,
                half_depth,
            } => {
                let si = plane_normal.dot(&(xi - a));
                let sj = plane_normal.dot(&(xj - a));
                if (si > 0.0) == (sj > 0.0) {
                    return false;
                }
                // chord meets the plane at p = xi + (xj - xi) si / (si - sj)
                let p = xi + (xj - xi) * (si / (si - sj));
                let ab = b - a;
                let s = (p - a).dot(&ab) / ab.norm_squared();
                let w = (p - a).dot(sweep);
                (0.0..=1.0).contains(&s) && w.abs() <= *half_depth
            }
            Cut::Surface { triangles } => {
                triangles.iter().any(|t| segment_hits_triangle(xi, xj, t))
            }
        }
    }
}

/// Möller–Trumbore: does the segment `p → q` meet the closed triangle `t`?
fn segment_hits_triangle(p: &Vector3<f64>, q: &Vector3<f64>, t: &[Vector3<f64>; 3]) -> bool {
    let dir = q - p;
    let e1 = t[1] - t[0];
    let e2 = t[2] - t[0];
    let h = dir.cross(&e2);
    let det = e1.dot(&h);
    let scale = e1.norm() * e2.norm() * dir.norm();
    if det.abs() <= 1e-14 * scale {
        return false; // chord parallel to the triangle's plane
    }
    let inv = 1.0 / det;
    let s = p - t[0];
    let u = inv * s.dot(&h);
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let qv = s.cross(&e1);
    let v = inv * dir.dot(&qv);
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    let r = inv * e2.dot(&qv);
    (0.0..=1.0).contains(&r)
}

impl PairFilter for Cut {
    fn interacts(&self, _: usize, _: usize, xi: &Vector3<f64>, xj: &Vector3<f64>) -> bool {
        !self.crosses(xi, xj)
    }
}

/// Several cuts: a pair interacts only if its chord crosses none of them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Cuts(pub Vec<Cut>);

impl Cuts {
    /// No cuts yet.
    pub fn new() -> Self {
        Self(Vec::new())
    }
    /// Add a cut.
    #[must_use]
    pub fn with(mut self, c: Cut) -> Self {
        self.0.push(c);
        self
    }
}

impl PairFilter for Cuts {
    fn interacts(&self, _: usize, _: usize, xi: &Vector3<f64>, xj: &Vector3<f64>) -> bool {
        !self.0.iter().any(|c| c.crosses(xi, xj))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::annulus_uniform;
    use crate::model::rectangle;
    use crate::shell::SaintVenantKirchhoff;
    use crate::solve::SimulationBuilder;
    use std::f64::consts::TAU;

    /// Slit along +x from r = 0.9 to r = 2.1 (beyond both rims); the annulus sector
    /// leaves a gap of 2 g radians around α = 0.
    fn slit_annulus() -> (crate::model::ParticleCloud, Cut) {
        let g = 1e-3;
        let c = annulus_uniform(1.0, 2.0, g, TAU - g, 0.1).unwrap();
        let cut = Cut::slit(
            Vector3::new(0.9, 0.0, 0.0),
            Vector3::new(2.1, 0.0, 0.0),
            Vector3::z(),
            1.0,
        )
        .unwrap();
        (c, cut)
    }

    #[test]
    fn no_pair_crosses_a_radial_slit_and_others_are_kept() {
        let (c, cut) = slit_annulus();
        let sim = SimulationBuilder::new()
            .particles(c.clone())
            .thickness(0.05)
            .material(
                SaintVenantKirchhoff::builder()
                    .youngs_modulus(1e6)
                    .poisson_ratio(0.3)
                    .density(1.0)
                    .build()
                    .unwrap(),
            )
            .pair_filter(cut.clone())
            .build()
            .unwrap();
        let nb = &sim.reference().neighbours;
        let x = &c.positions;
        let h = sim.reference().h;
        let support = 2.0 * h; // Wendland C2 support radius
        let (mut kept, mut expected_kept) = (0usize, 0usize);
        for i in 0..x.len() {
            let row = nb.of(i);
            for j in 0..x.len() {
                if i == j || (x[j] - x[i]).norm() >= support {
                    continue;
                }
                // crossing the slit = straddling y = 0 on the +x side
                let crosses = x[i].x > 0.0 && x[j].x > 0.0 && (x[i].y > 0.0) != (x[j].y > 0.0);
                let present = row.binary_search(&(j as u32)).is_ok();
                assert_eq!(present, !crosses, "pair {i}-{j} at {:?} {:?}", x[i], x[j]);
                if !crosses {
                    expected_kept += 1;
                }
                if present {
                    kept += 1;
                }
            }
        }
        assert_eq!(kept, expected_kept);
        assert_eq!(kept, nb.pair_count());
        // pairs across y = 0 on the -x side (no slit there) are kept
        let across_left = (0..x.len())
            .flat_map(|i| nb.of(i).iter().map(move |&j| (i, j as usize)))
            .filter(|&(i, j)| x[i].x < 0.0 && (x[i].y > 0.0) != (x[j].y > 0.0))
            .count();
        assert!(across_left > 0);
    }

    #[test]
    fn several_cuts_and_surface_cuts_combine() {
        let (c, cut) = slit_annulus();
        // the same slit as two triangles of a vertical quad
        let v = [
            Vector3::new(0.9, 0.0, -1.0),
            Vector3::new(2.1, 0.0, -1.0),
            Vector3::new(2.1, 0.0, 1.0),
            Vector3::new(0.9, 0.0, 1.0),
        ];
        let surf = Cut::surface(&v, &[[0, 1, 2], [0, 2, 3]]).unwrap();
        let other = Cut::slit(
            Vector3::new(-0.9, 0.0, 0.0),
            Vector3::new(-2.1, 0.0, 0.0),
            Vector3::z(),
            1.0,
        )
        .unwrap();
        let both = Cuts::new().with(cut.clone()).with(other.clone());
        let x = &c.positions;
        for i in 0..x.len() {
            for j in (i + 1)..x.len() {
                if (x[j] - x[i]).norm() > 0.3 {
                    continue;
                }
                let (a, b) = (&x[i], &x[j]);
                assert_eq!(
                    cut.interacts(i, j, a, b),
                    surf.interacts(i, j, a, b),
                    "{a:?} {b:?}"
                );
                let expect = cut.interacts(i, j, a, b) && other.interacts(i, j, a, b);
                assert_eq!(both.interacts(i, j, a, b), expect);
            }
        }
        // a pair straddling y = 0 at x < 0 crosses only `other`
        let (a, b) = (
            Vector3::new(-1.5, -0.05, 0.0),
            Vector3::new(-1.5, 0.05, 0.0),
        );
        assert!(cut.interacts(0, 1, &a, &b));
        assert!(!both.interacts(0, 1, &a, &b));
    }

    #[test]
    fn an_isolated_row_is_reported_ill_conditioned() {
        // two slits isolate the row y = 0.3 of a 10 x 6 plate: its particles see neighbours
        // only along x, so their CSPM matrix is singular
        let c = rectangle(1.0, 0.6, 10, 6).unwrap();
        let cuts = Cuts::new()
            .with(
                Cut::slit(
                    Vector3::new(-1.0, 0.25, 0.0),
                    Vector3::new(2.0, 0.25, 0.0),
                    Vector3::z(),
                    1.0,
                )
                .unwrap(),
            )
            .with(
                Cut::slit(
                    Vector3::new(-1.0, 0.35, 0.0),
                    Vector3::new(2.0, 0.35, 0.0),
                    Vector3::z(),
                    1.0,
                )
                .unwrap(),
            );
        let err = SimulationBuilder::new()
            .particles(c)
            .thickness(0.01)
            .material(
                SaintVenantKirchhoff::builder()
                    .youngs_modulus(1e6)
                    .poisson_ratio(0.3)
                    .density(1.0)
                    .build()
                    .unwrap(),
            )
            .pair_filter(cuts)
            .build()
            .unwrap_err();
        assert!(matches!(err, ShellError::IllConditioned { .. }), "{err:?}");
    }

    #[test]
    fn bad_cuts_are_errors() {
        let o = Vector3::zeros();
        assert!(Cut::slit(o, o, Vector3::z(), 1.0).is_err());
        assert!(Cut::slit(o, Vector3::x(), Vector3::x(), 1.0).is_err());
        assert!(Cut::slit(o, Vector3::x(), Vector3::z(), 0.0).is_err());
        assert!(Cut::slit(o, Vector3::new(f64::NAN, 0.0, 0.0), Vector3::z(), 1.0).is_err());
        assert!(Cut::surface(&[o, Vector3::x(), Vector3::y()], &[[0, 1, 3]]).is_err());
        assert!(Cut::surface(&[o, Vector3::x(), Vector3::x() * 2.0], &[[0, 1, 2]]).is_err());
        assert!(Cut::surface(&[], &[]).is_err());
    }
}
