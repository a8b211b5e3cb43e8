//! The torque a moment puts on a director: conservative, about the moment's fixed axis.
//!
//! A particle's rotational DOFs turn its director `d` (unit); a turn about `d` itself
//! (drilling) is not a DOF. A moment `m = M ê` (`M = |m|` \[N·m\], `ê` a fixed unit axis)
//! therefore acts through the angle `φ_ê(d)` of the director's projection onto the plane
//! perpendicular to `ê`, with the potential `Π_m = −M φ_ê(d)`. Its torque, the work
//! conjugate of the director's rotation (`δΠ_m = −τ·δθ` for `δd = δθ × d`), is
//!
//! ```text
//! τ = M (ê − c p / |p|²),     c = d·ê,   p = d − c ê   (|p|² = 1 − c²)
//! ```
//!
//! * `τ·d = 0`: nothing of the moment is lost to the missing drilling DOF;
//! * for `d ⟂ ê` (`c = 0`, every moment about an in-surface axis of a shell that bends
//!   about that axis) `τ = m`, the dead moment;
//! * the work `W = M Δφ_ê` does not depend on the path, so a moment load is as
//!   conservative as a dead force — which keeps a strip rolled up by an end moment in its
//!   plane: the projected dead moment `m − d (d·m)` that earlier releases applied is not the
//!   gradient of any potential once `d` leaves the plane perpendicular to `ê` (its work
//!   round a closed path of `d` is `2 M ∮ c dA` on the unit sphere), and from one turn on
//!   the Sze 3.2 roll-up left its plane under it (docs/stability.md, item 2).
//!
//! The torque grows like `M / √(1 − c²)` as `d` turns toward `ê`, where the moment becomes
//! a drilling moment the shell cannot carry: a run stops with
//! [`crate::ShellError::DrillingMoment`] once `|c|` exceeds
//! [`crate::model::MAX_DRILLING_FRACTION`] at any loaded particle.

use nalgebra::{Matrix3, Vector3};

use super::tangent::skew;

/// `|d·ê|` for the moment `m = M ê` on the director `d` \[-\]: 0 when the moment's axis lies
/// in the plane perpendicular to `d`, 1 for a pure drilling moment; 0 for `m = 0`.
pub fn axis_alignment(d: &Vector3<f64>, m: &Vector3<f64>) -> f64 {
    let mm = m.norm();
    if mm > 0.0 { (d.dot(m) / mm).abs() } else { 0.0 }
}

/// The conservative torque `τ = M (ê − c p / |p|²)` \[N·m\] of the moment `m = M ê`
/// \[N·m\] on the unit director `d` (module docs). `τ·d = 0`; `τ = m` for `d ⟂ m`. Zero for
/// `m = 0` and for a director along the axis (`p = 0`), where no finite torque exists: the
/// simulation refuses such a state before ([`crate::ShellError::DrillingMoment`]).
pub fn axial_torque(d: &Vector3<f64>, m: &Vector3<f64>) -> Vector3<f64> {
    match AxisSplit::of(d, m) {
        Some(a) => (a.e - a.p * (a.c / a.p2)) * a.mm,
        None => Vector3::zeros(),
    }
}

/// The Jacobian `∂τ/∂θ` of [`axial_torque`] with respect to a rotation `δθ` of the director
/// (`δd = δθ × d`) \[N·m/rad\]:
///
/// ```text
/// ∂τ/∂θ = (M/|p|²) [p êᵀ + c (I − ê êᵀ) − 2 c p pᵀ/|p|²] [d]×
/// ```
///
/// the Hessian of `−Π_m` restricted to rotations (symmetric on the plane perpendicular to
/// `d`, where the rotational DOFs live). Zero where [`axial_torque`] is zero.
pub fn axial_torque_jacobian(d: &Vector3<f64>, m: &Vector3<f64>) -> Matrix3<f64> {
    let Some(AxisSplit { mm, e, c, p, p2 }) = AxisSplit::of(d, m) else {
        return Matrix3::zeros();
    };
    let b = p * e.transpose() + (Matrix3::identity() - e * e.transpose()) * c
        - p * p.transpose() * (2.0 * c / p2);
    b * skew(d) * (mm / p2)
}

/// The split of a director `d` against the axis of a moment `m = M ê`: `M`, `ê`,
/// `c = d·ê`, `p = d − c ê` and `|p|²`; `None` for `m = 0` or `d` along the axis.
struct AxisSplit {
    mm: f64,
    e: Vector3<f64>,
    c: f64,
    p: Vector3<f64>,
    p2: f64,
}

impl AxisSplit {
    fn of(d: &Vector3<f64>, m: &Vector3<f64>) -> Option<Self> {
        let mm = m.norm();
        if mm == 0.0 {
            return None;
        }
        let e = m / mm;
        let c = d.dot(&e);
        let p = d - e * c;
        let p2 = p.norm_squared();
        (p2 > f64::EPSILON).then_some(Self { mm, e, c, p, p2 })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// The angle of `d`'s projection onto the plane perpendicular to `e`, measured from
    /// the projection of `r` (a reference direction perpendicular to `e`).
    fn phi(d: &Vector3<f64>, e: &Vector3<f64>, r: &Vector3<f64>) -> f64 {
        let s = e.cross(r);
        d.dot(&s).atan2(d.dot(r))
    }

    fn rotate(d: &Vector3<f64>, w: &Vector3<f64>) -> Vector3<f64> {
        nalgebra::Rotation3::new(*w) * d
    }

    fn directors() -> Vec<Vector3<f64>> {
        [
            (0.0, 0.0, 1.0),
            (0.3, -0.2, 0.9),
            (-0.7, 0.5, 0.2),
            (0.1, 0.8, -0.4),
        ]
        .iter()
        .map(|&(x, y, z)| Vector3::new(x, y, z).normalize())
        .collect()
    }

    #[test]
    fn torque_is_the_dead_moment_for_an_in_plane_axis_and_never_drills() {
        let d = Vector3::z();
        let m = Vector3::new(0.0, -2.5, 0.0);
        assert_relative_eq!(axial_torque(&d, &m), m, epsilon = 1e-15);
        let m = Vector3::new(0.4, -2.5, 1.3);
        for d in directors() {
            let t = axial_torque(&d, &m);
            assert!(t.dot(&d).abs() < 1e-13, "{}", t.dot(&d));
            let c = axis_alignment(&d, &m);
            assert_relative_eq!(
                t.norm(),
                m.norm() / (1.0 - c * c).sqrt(),
                max_relative = 1e-12
            );
        }
        assert_eq!(axial_torque(&d, &Vector3::zeros()), Vector3::zeros());
        assert_eq!(
            axial_torque(&d, &Vector3::new(0.0, 0.0, 3.0)),
            Vector3::zeros()
        );
    }

    /// `τ·δθ = M δφ` for small rotations: the torque is the gradient of `−Π_m`.
    #[test]
    fn torque_is_the_work_conjugate_of_the_axis_angle() {
        let m = Vector3::new(0.4, -2.5, 1.3);
        let e = m.normalize();
        let r = e.cross(&Vector3::x()).normalize();
        let h = 1e-6;
        for d in directors() {
            let t = axial_torque(&d, &m);
            for w in [Vector3::x(), Vector3::y(), Vector3::z()] {
                let dp = phi(&rotate(&d, &(w * h)), &e, &r);
                let dm = phi(&rotate(&d, &(-w * h)), &e, &r);
                let fd = m.norm() * (dp - dm) / (2.0 * h);
                assert_relative_eq!(t.dot(&w), fd, epsilon = 1e-7, max_relative = 1e-7);
            }
        }
    }

    #[test]
    fn jacobian_matches_central_differences() {
        let m = Vector3::new(0.4, -2.5, 1.3);
        let h = 1e-6;
        for d in directors() {
            let j = axial_torque_jacobian(&d, &m);
            for (k, w) in [Vector3::x(), Vector3::y(), Vector3::z()]
                .iter()
                .enumerate()
            {
                let tp = axial_torque(&rotate(&d, &(w * h)), &m);
                let tm = axial_torque(&rotate(&d, &(-w * h)), &m);
                let fd = (tp - tm) / (2.0 * h);
                assert_relative_eq!(j.column(k).into_owned(), fd, epsilon = 1e-6);
            }
        }
    }

    /// On the plane of the rotational DOFs the Jacobian is symmetric (a Hessian).
    #[test]
    fn jacobian_is_symmetric_on_the_rotational_dofs() {
        let m = Vector3::new(0.4, -2.5, 1.3);
        for d in directors() {
            let j = axial_torque_jacobian(&d, &m);
            let a = d.cross(&Vector3::new(0.3, 0.1, -0.2)).normalize();
            let b = d.cross(&a);
            assert_relative_eq!(a.dot(&(j * b)), b.dot(&(j * a)), epsilon = 1e-12);
        }
    }
}
