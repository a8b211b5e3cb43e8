//! Orthonormal frames and rotations: the smallest building blocks of shell kinematics.
//!
//! [`tangent_basis`] builds `{e1, e2}` from a unit normal with the branch-free construction
//! of Duff et al. (2017, "Building an orthonormal basis, revisited"), which is continuous
//! and well-conditioned for every `n` including `n = -z` (where the naive cross product
//! with a fixed axis flips or degenerates).

use nalgebra::{Matrix3, Vector3};

/// Two unit tangents `(e1, e2)` with `e1 × e2 = n` for a unit normal `n`.
///
/// For `n = +z` this gives `e1 = +x`, `e2 = +y`.
pub fn tangent_basis(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let sign = 1.0f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    let e1 = Vector3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
    let e2 = Vector3::new(b, sign + n.y * n.y * a, -n.y);
    (e1, e2)
}

/// The frame matrix `Q = [e1 e2 n]` (columns), a proper rotation.
pub fn frame_matrix(n: &Vector3<f64>) -> Matrix3<f64> {
    let (e1, e2) = tangent_basis(n);
    Matrix3::from_columns(&[e1, e2, *n])
}

/// Rotate `v` by the rotation vector `theta` (axis × angle, rad) with Rodrigues' formula.
///
/// Exact for any angle; accurate for tiny angles (series for `|theta| < 1e-4`).
pub fn rotate(v: &Vector3<f64>, theta: &Vector3<f64>) -> Vector3<f64> {
    let a2 = theta.norm_squared();
    let (s, c) = if a2 < 1e-8 {
        // sin(a)/a and (1 - cos a)/a^2 by their series
        (1.0 - a2 / 6.0, 0.5 - a2 / 24.0)
    } else {
        let a = a2.sqrt();
        (a.sin() / a, (1.0 - a.cos()) / a2)
    };
    let cr = theta.cross(v);
    v + s * cr + c * theta.cross(&cr)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn basis_is_orthonormal_and_right_handed_everywhere() {
        let dirs = [
            Vector3::z(),
            -Vector3::z(),
            Vector3::x(),
            -Vector3::y(),
            Vector3::new(1e-12, 0.0, -1.0).normalize(),
            Vector3::new(0.3, -0.4, -0.866).normalize(),
        ];
        for n in dirs {
            let (e1, e2) = tangent_basis(&n);
            assert_relative_eq!(e1.norm(), 1.0, epsilon = 1e-12);
            assert_relative_eq!(e2.norm(), 1.0, epsilon = 1e-12);
            assert_relative_eq!(e1.dot(&n), 0.0, epsilon = 1e-12);
            assert_relative_eq!(e1.cross(&e2), n, epsilon = 1e-12);
        }
        let (e1, e2) = tangent_basis(&Vector3::z());
        assert_relative_eq!(e1, Vector3::x());
        assert_relative_eq!(e2, Vector3::y());
    }

    #[test]
    fn rodrigues_matches_rotation_matrix() {
        let th = Vector3::new(0.3, -1.2, 2.0);
        let v = Vector3::new(1.0, 2.0, -0.5);
        let r = nalgebra::Rotation3::from_scaled_axis(th);
        assert_relative_eq!(rotate(&v, &th), r * v, epsilon = 1e-12);
        let tiny = Vector3::new(1e-7, 0.0, 2e-7);
        let r = nalgebra::Rotation3::from_scaled_axis(tiny);
        assert_relative_eq!(rotate(&v, &tiny), r * v, epsilon = 1e-15);
    }
}
