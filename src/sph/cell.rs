//! The shape of a particle's share of the surface: the second moment of its Voronoi cell
//! in its tangent plane, from the offsets of its neighbours (docs/theory.md §7).
//!
//! The cell of a particle among points `ξ_j` (tangent offsets \[m\]) is the set of points
//! closer to it than to any `ξ_j`: the intersection of the half-planes
//! `x·ξ_j <= |ξ_j|²/2`. Its shape tensor is
//!
//! ```text
//! S = 12 J / A,   J = ∫_cell x xᵀ dA,   A = ∫_cell dA      [m²]
//! ```
//!
//! so that a rectangle `a × b` has `S = diag(a², b²)`: on a grid of spacings `dx × dy` the
//! square roots of `S`'s eigenvalues are the spacings along the grid's two directions, on
//! a hexagonal or square grid `S` is isotropic. The cell is built from the offsets *and
//! their point reflections* `−ξ_j`: the cell of a particle on an edge (half its
//! neighbourhood missing) is then the interior half mirrored, not unbounded, and the cell
//! is point-symmetric about the particle (its centroid is the particle, `J` the central
//! moment).

use nalgebra::{Matrix2, Vector2};

/// The point-symmetrised Voronoi cell of the origin among `offsets` and their reflections,
/// as a convex polygon (counter-clockwise vertices \[m\]), or `None` when the offsets do not
/// span the plane (fewer than two independent directions, or only zero offsets).
///
/// Built by clipping the square of half-width `max |ξ_j|` (which holds the cell of a
/// neighbourhood that surrounds the particle) with the strip `|x·ξ_j| <= |ξ_j|²/2` of
/// every offset (Sutherland–Hodgman).
fn voronoi_cell(offsets: &[Vector2<f64>]) -> Option<Vec<Vector2<f64>>> {
    let reach = offsets.iter().map(|x| x.norm()).fold(0.0, f64::max);
    if !(reach > 0.0 && reach.is_finite()) {
        return None;
    }
    let mut poly = vec![
        Vector2::new(-reach, -reach),
        Vector2::new(reach, -reach),
        Vector2::new(reach, reach),
        Vector2::new(-reach, reach),
    ];
    for x in offsets {
        let q = x.norm_squared();
        if q <= 0.0 {
            continue;
        }
        for n in [*x, -*x] {
            poly = clip(&poly, &n, q / 2.0);
            if poly.len() < 3 {
                return None;
            }
        }
    }
    if span_is_degenerate(offsets) {
        return None;
    }
    Some(poly)
}

/// Whether the offsets lie (to rounding) on one line through the origin.
fn span_is_degenerate(offsets: &[Vector2<f64>]) -> bool {
    let m: Matrix2<f64> = offsets.iter().map(|x| x * x.transpose()).sum();
    let e = m.symmetric_eigenvalues();
    let (lo, hi) = (e.min(), e.max());
    !(hi > 0.0 && lo > 1e-10 * hi)
}

/// The part of the convex polygon `poly` where `x·n <= c` (Sutherland–Hodgman, one edge).
fn clip(poly: &[Vector2<f64>], n: &Vector2<f64>, c: f64) -> Vec<Vector2<f64>> {
    let mut out = Vec::with_capacity(poly.len() + 1);
    for (k, a) in poly.iter().enumerate() {
        let b = &poly[(k + 1) % poly.len()];
        let (da, db) = (a.dot(n) - c, b.dot(n) - c);
        if da <= 0.0 {
            out.push(*a);
        }
        if (da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0) {
            out.push(a + (b - a) * (da / (da - db)));
        }
    }
    out
}

/// Area `A` \[m²\] and second moment `J = ∫ x xᵀ dA` \[m⁴\] about the origin of a simple
/// polygon with counter-clockwise vertices (Green's theorem, exact).
fn polygon_moments(poly: &[Vector2<f64>]) -> (f64, Matrix2<f64>) {
    let (mut area, mut xx, mut yy, mut xy) = (0.0, 0.0, 0.0, 0.0);
    for (k, a) in poly.iter().enumerate() {
        let b = &poly[(k + 1) % poly.len()];
        let c = a.x * b.y - b.x * a.y;
        area += c / 2.0;
        xx += c * (a.x * a.x + a.x * b.x + b.x * b.x) / 12.0;
        yy += c * (a.y * a.y + a.y * b.y + b.y * b.y) / 12.0;
        xy += c * (a.x * b.y + 2.0 * a.x * a.y + 2.0 * b.x * b.y + b.x * a.y) / 24.0;
    }
    (area, Matrix2::new(xx, xy, xy, yy))
}

/// The cell-shape tensor `S = 12 J / A` \[m²\] of a particle at the origin among its
/// neighbours' tangent offsets `offsets` \[m\], or `None` when the offsets do not bound a
/// cell (fewer than two independent directions among them).
///
/// The cell is the particle's Voronoi cell among the offsets and their point reflections
/// `−ξ_j` (the intersection of the strips `|x·ξ_j| <= |ξ_j|²/2`, exact by polygon
/// clipping), so that an edge particle's cell is its interior half mirrored;
/// `J = ∫_cell x xᵀ dA` and `A = ∫_cell dA`. A rectangle `a × b` has `S = diag(a², b²)`: on
/// a grid of spacings `dx × dy` the square roots of `S`'s eigenvalues are the grid's
/// spacings, on square and hexagonal grids `S` is isotropic (docs/theory.md §7).
pub fn cell_shape(offsets: &[Vector2<f64>]) -> Option<Matrix2<f64>> {
    let poly = voronoi_cell(offsets)?;
    let (area, j) = polygon_moments(&poly);
    (area > 0.0).then(|| j * (12.0 / area))
}

/// The unit-determinant stretch `A = S^{1/2} / det(S)^{1/4}` of a cell-shape tensor `S`
/// (symmetric positive definite), with its eigenvalue ratio capped at `max_ratio`
/// (`>= 1`): distances measured as `|A⁻¹ ξ|` count the cell's own spacings in every
/// direction alike (on a `dx × dy` grid `A = diag(√(dx/dy), √(dy/dx))`). `None` for a
/// tensor that is not positive definite or not finite.
pub fn unit_stretch(shape: &Matrix2<f64>, max_ratio: f64) -> Option<Matrix2<f64>> {
    if !shape.iter().all(|v| v.is_finite()) {
        return None;
    }
    let eig = nalgebra::SymmetricEigen::new(*shape);
    let (l1, l2) = (eig.eigenvalues[0], eig.eigenvalues[1]);
    if !(l1 > 0.0 && l2 > 0.0) {
        return None;
    }
    // spacings along the two principal directions, their ratio capped about their mean
    let (mut s1, mut s2) = (l1.sqrt(), l2.sqrt());
    let cap = max_ratio.max(1.0);
    let ratio = s1 / s2;
    if ratio > cap {
        let g = (s1 * s2).sqrt();
        (s1, s2) = (g * cap.sqrt(), g / cap.sqrt());
    } else if ratio < 1.0 / cap {
        let g = (s1 * s2).sqrt();
        (s1, s2) = (g / cap.sqrt(), g * cap.sqrt());
    }
    let g = (s1 * s2).sqrt();
    let d = Matrix2::new(s1 / g, 0.0, 0.0, s2 / g);
    Some(eig.eigenvectors * d * eig.eigenvectors.transpose())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// The offsets of the grid neighbours within `radius` of a grid point, spacings
    /// `dx × dy`, rotated by `angle`, keeping only those with `keep`.
    fn grid(
        dx: f64,
        dy: f64,
        radius: f64,
        angle: f64,
        keep: impl Fn(i32, i32) -> bool,
    ) -> Vec<Vector2<f64>> {
        let rot = nalgebra::Rotation2::new(angle);
        let mut out = Vec::new();
        for i in -10..=10 {
            for j in -10..=10 {
                let x = Vector2::new(i as f64 * dx, j as f64 * dy);
                if (i, j) != (0, 0) && x.norm() < radius && keep(i, j) {
                    out.push(rot * x);
                }
            }
        }
        out
    }

    #[test]
    fn a_rectangular_grid_cell_has_the_grid_spacings() {
        let s = cell_shape(&grid(3.0, 1.0, 4.6, 0.0, |_, _| true)).unwrap();
        assert_relative_eq!(s, Matrix2::new(9.0, 0.0, 0.0, 1.0), epsilon = 1e-12);
        let a = unit_stretch(&s, 10.0).unwrap();
        assert_relative_eq!(
            a,
            Matrix2::new(3f64.sqrt(), 0.0, 0.0, 1.0 / 3f64.sqrt()),
            epsilon = 1e-12
        );
    }

    #[test]
    fn the_shape_turns_with_the_layout() {
        let angle = 0.4;
        let s = cell_shape(&grid(2.0, 1.0, 3.0, angle, |_, _| true)).unwrap();
        let r = nalgebra::Rotation2::new(angle).into_inner();
        let expected = r * Matrix2::new(4.0, 0.0, 0.0, 1.0) * r.transpose();
        assert_relative_eq!(s, expected, epsilon = 1e-12);
    }

    #[test]
    fn edge_and_corner_cells_are_the_interior_cell() {
        let interior = cell_shape(&grid(2.0, 1.0, 3.0, 0.0, |_, _| true)).unwrap();
        let edge = cell_shape(&grid(2.0, 1.0, 3.0, 0.0, |i, _| i >= 0)).unwrap();
        let corner = cell_shape(&grid(2.0, 1.0, 3.0, 0.0, |i, j| i >= 0 && j >= 0)).unwrap();
        assert_relative_eq!(edge, interior, epsilon = 1e-12);
        assert_relative_eq!(corner, interior, epsilon = 1e-12);
    }

    #[test]
    fn a_hexagonal_cell_is_isotropic() {
        let mut offsets = Vec::new();
        for i in -4..=4 {
            for j in -4..=4 {
                let x = Vector2::new(i as f64 + 0.5 * j as f64, j as f64 * 0.75f64.sqrt());
                if (i, j) != (0, 0) && x.norm() < 2.5 {
                    offsets.push(x);
                }
            }
        }
        let s = cell_shape(&offsets).unwrap();
        assert_relative_eq!(s[(0, 0)], s[(1, 1)], epsilon = 1e-12);
        assert!(s[(0, 1)].abs() < 1e-12);
        let a = unit_stretch(&s, 10.0).unwrap();
        assert_relative_eq!(a, Matrix2::identity(), epsilon = 1e-12);
    }

    #[test]
    fn collinear_or_empty_offsets_bound_no_cell() {
        assert!(cell_shape(&[]).is_none());
        assert!(cell_shape(&[Vector2::zeros()]).is_none());
        let line: Vec<_> = (1..5)
            .map(|k| Vector2::new(k as f64, 2.0 * k as f64))
            .collect();
        assert!(cell_shape(&line).is_none());
    }

    #[test]
    fn the_stretch_ratio_is_capped_about_the_mean_spacing() {
        let a = unit_stretch(&Matrix2::new(100.0, 0.0, 0.0, 1.0), 4.0).unwrap();
        assert_relative_eq!(a, Matrix2::new(2.0, 0.0, 0.0, 0.5), epsilon = 1e-12);
        assert!(unit_stretch(&Matrix2::new(1.0, 0.0, 0.0, -1.0), 4.0).is_none());
        assert!(unit_stretch(&Matrix2::new(f64::NAN, 0.0, 0.0, 1.0), 4.0).is_none());
    }

    #[test]
    fn polygon_moments_of_a_unit_square_about_its_corner() {
        let sq = [
            Vector2::new(0.0, 0.0),
            Vector2::new(1.0, 0.0),
            Vector2::new(1.0, 1.0),
            Vector2::new(0.0, 1.0),
        ];
        let (a, j) = polygon_moments(&sq);
        assert_relative_eq!(a, 1.0, epsilon = 1e-15);
        assert_relative_eq!(
            j,
            Matrix2::new(1.0 / 3.0, 0.25, 0.25, 1.0 / 3.0),
            epsilon = 1e-15
        );
    }
}
