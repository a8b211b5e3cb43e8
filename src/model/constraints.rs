//! Essential boundary conditions per degree of freedom, in the global frame or any user
//! frame.
//!
//! A particle has three translational DOFs and two rotations of the director (the
//! rotation about the director itself, drilling, is no DOF). A constraint fixes
//! translations along chosen axes and rotations about chosen axes of a [`ConstraintFrame`];
//! constrained components of the velocity and angular velocity are held at zero (or at a
//! prescribed value) and never accumulate acceleration. Several constraints on one
//! particle combine: their fixed directions are merged into one orthonormal set.
//!
//! Rotations: the admissible angular velocities of a particle are those perpendicular to
//! its current director `d` (no drilling) *and* to every fixed rotation axis `c_k`. They
//! are obtained by projecting out an orthonormal basis of `span{d, c_1, ...}` built
//! afresh each step (Gram–Schmidt, `d` first). Projecting out `d` and the `c_k` one after
//! the other would not do: once the director has tilted, `I - c cᵀ` puts back a
//! component along `d`, and the constraint reaction then leaks into the free DOFs (a
//! hard simply supported plate then never reaches equilibrium).

use nalgebra::{Matrix3, Vector3};

use crate::error::{Result, ShellError};
use std::collections::BTreeMap;

use crate::model::{ParticleSet, Particles, TimeFunction};
use crate::sph::SymmetryPlane;

/// Which DOFs a constraint fixes, along the axes of its frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct Dofs {
    /// Fix the translation along frame axes 1, 2, 3.
    pub translation: [bool; 3],
    /// Fix the rotation about frame axes 1, 2, 3.
    pub rotation: [bool; 3],
}

impl Dofs {
    /// All five DOFs (clamped).
    pub const CLAMPED: Dofs = Dofs {
        translation: [true; 3],
        rotation: [true; 3],
    };
    /// The three translations (pinned).
    pub const PINNED: Dofs = Dofs {
        translation: [true; 3],
        rotation: [false; 3],
    };
    /// Nothing.
    pub const FREE: Dofs = Dofs {
        translation: [false; 3],
        rotation: [false; 3],
    };
}

/// The axes in which a constraint's DOFs are counted.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
#[non_exhaustive]
pub enum ConstraintFrame {
    /// Global x, y, z.
    Global,
    /// One fixed orthonormal frame for all particles (columns are the axes).
    Fixed(Matrix3<f64>),
    /// One frame per constrained particle (same order as the particle list).
    PerParticle(Vec<Matrix3<f64>>),
    /// Cylindrical about an axis through `origin` along `axis`: axes are
    /// (radial, circumferential, axial) at each particle's reference position.
    Cylindrical {
        /// A point on the axis \[m\].
        origin: Vector3<f64>,
        /// Axis direction (normalised internally).
        axis: Vector3<f64>,
    },
}

/// Prescribed motion of the constrained DOFs: velocity along / angular velocity about a
/// fixed global direction, times a time function.
#[derive(Debug, Clone)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct PrescribedMotion {
    /// Global direction (normalised internally); must be one of the fixed directions.
    pub direction: Vector3<f64>,
    /// Speed \[m/s\] (or angular speed \[rad/s\] when `rotational`) at factor 1.
    pub speed: f64,
    /// Whether this prescribes an angular velocity.
    pub rotational: bool,
    /// Time dependence of the speed.
    pub time_function: TimeFunction,
}

/// A constraint on a set of particles.
#[derive(Debug, Clone)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct Constraint {
    /// Constrained particles: indices or a set name, resolved by the builder.
    pub particles: Particles,
    /// Frame in which `dofs` are counted.
    pub frame: ConstraintFrame,
    /// Fixed DOFs.
    pub dofs: Dofs,
    /// Optional prescribed motion of the fixed DOFs (zero otherwise).
    pub prescribed: Option<PrescribedMotion>,
}

impl Constraint {
    /// A constraint in the global frame.
    pub fn new(particles: impl Into<Particles>, dofs: Dofs) -> Self {
        Self {
            particles: particles.into(),
            frame: ConstraintFrame::Global,
            dofs,
            prescribed: None,
        }
    }
    /// All five DOFs fixed.
    pub fn clamped(particles: impl Into<Particles>) -> Self {
        Self::new(particles, Dofs::CLAMPED)
    }
    /// The three translations fixed.
    pub fn pinned(particles: impl Into<Particles>) -> Self {
        Self::new(particles, Dofs::PINNED)
    }
    /// Simply supported edge running along `edge` on a surface with normal `normal`:
    /// the translation along `normal` is fixed, and so is the rotation that would tilt the
    /// director along the edge (about `normal × edge`), the *hard* support of
    /// Reissner–Mindlin theory; the rotation about the edge is free. Tangential
    /// translations are free unless `fix_tangential` lists them as `[along edge, across]`.
    pub fn simply_supported(
        particles: impl Into<Particles>,
        edge: Vector3<f64>,
        normal: Vector3<f64>,
        fix_tangential: [bool; 2],
    ) -> Self {
        let s = edge.normalize();
        let n = normal.normalize();
        let c = n.cross(&s);
        let frame = Matrix3::from_columns(&[s, c, n]);
        Self {
            particles: particles.into(),
            frame: ConstraintFrame::Fixed(frame),
            dofs: Dofs {
                translation: [fix_tangential[0], fix_tangential[1], true],
                rotation: [false, true, false],
            },
            prescribed: None,
        }
    }
    /// Symmetry plane with unit normal `plane_normal` for a shell whose reference normal
    /// at the plane is `shell_normal`: the translation across the plane and the rotation
    /// that tilts the director across it (about `shell_normal × plane_normal`) are fixed.
    /// Under the default [`crate::solve::BoundarySymmetry::Mirror`] the builder also makes
    /// the plane a mirror plane (mirror particles give the edge rows full neighbourhoods),
    /// as [`crate::solve::SimulationBuilder::symmetry_plane`] does.
    pub fn symmetry(
        particles: impl Into<Particles>,
        plane_normal: Vector3<f64>,
        shell_normal: Vector3<f64>,
    ) -> Self {
        let m = plane_normal.normalize();
        let a = shell_normal.cross(&m);
        let a = if a.norm() > 1e-12 {
            a.normalize()
        } else {
            crate::shell::tangent_basis(&m).0
        };
        let frame = Matrix3::from_columns(&[m, a, m.cross(&a)]);
        Self {
            particles: particles.into(),
            frame: ConstraintFrame::Fixed(frame),
            dofs: Dofs {
                translation: [true, false, false],
                rotation: [false, true, false],
            },
            prescribed: None,
        }
    }
    /// Rigid diaphragm (a shear diaphragm: rigid in its own plane, flexible out of it) in
    /// the plane with unit normal `plane_normal`: both translations in the plane are fixed,
    /// the translation along `plane_normal` and both director rotations are free. Frame
    /// columns `(a, m × a, m)` with `a` any unit vector in the plane.
    pub fn rigid_diaphragm(particles: impl Into<Particles>, plane_normal: Vector3<f64>) -> Self {
        let m = plane_normal.normalize();
        let (a, b) = crate::shell::tangent_basis(&m);
        Self {
            particles: particles.into(),
            frame: ConstraintFrame::Fixed(Matrix3::from_columns(&[a, b, m])),
            dofs: Dofs {
                translation: [true, true, false],
                rotation: [false; 3],
            },
            prescribed: None,
        }
    }
    /// Symmetry on a curved edge: like [`Constraint::symmetry`] with plane normal
    /// `plane_normal` but with each particle's own reference shell normal (same order as
    /// `particles`), so the fixed rotation `shell_normal_k × plane_normal` follows the
    /// curvature of the edge. Uses [`ConstraintFrame::PerParticle`].
    pub fn symmetry_per_particle(
        particles: impl Into<Particles>,
        plane_normal: Vector3<f64>,
        shell_normals: &[Vector3<f64>],
    ) -> Self {
        let particles = particles.into();
        let m = plane_normal.normalize();
        let frames = shell_normals
            .iter()
            .map(|n| {
                let a = n.cross(&m);
                let a = if a.norm() > 1e-12 {
                    a.normalize()
                } else {
                    crate::shell::tangent_basis(&m).0
                };
                Matrix3::from_columns(&[m, a, m.cross(&a)])
            })
            .collect();
        Self {
            particles,
            frame: ConstraintFrame::PerParticle(frames),
            dofs: Dofs {
                translation: [true, false, false],
                rotation: [false, true, false],
            },
            prescribed: None,
        }
    }
    /// Use another frame.
    #[must_use]
    pub fn in_frame(mut self, frame: ConstraintFrame) -> Self {
        self.frame = frame;
        self
    }
    /// Prescribe a motion of the fixed DOFs.
    #[must_use]
    pub fn with_motion(mut self, motion: PrescribedMotion) -> Self {
        self.prescribed = Some(motion);
        self
    }
}

/// Tolerance of [`boundary_symmetry_planes`] \[-\]: the directions of a symmetry
/// constraint (the plane normal at every particle, the fixed rotation axis against the
/// shell normal) must agree or be perpendicular to within this cosine, and its particles
/// lie within this many smoothing lengths of one plane.
pub const SYMMETRY_PLANE_TOLERANCE: f64 = 1e-6;

/// How far the shell normal at a symmetry constraint's particles may lean towards the
/// plane normal, as the cosine `|m·n_k|` \[-\] ([`boundary_symmetry_planes`]). A mirror-
/// symmetric shell crosses its plane at a right angle, but a normal estimated from a
/// triangle mesh at an edge (the fan of triangles on one side only) leans by about half the
/// angle the surface turns over one spacing: 1.6e-2 on the dome of docs/validation.md's
/// layout table at about 1,300 particles. 0.1 (5.7°) accepts such estimates and refuses a
/// plane that cuts the shell obliquely.
pub const SYMMETRY_NORMAL_TOLERANCE: f64 = 0.1;

/// The symmetry plane that one constraint imposes as a boundary condition, if it is one.
///
/// A constraint is one when it fixes exactly the translation along an axis `m` and the
/// rotation about an axis `a` of its frame (no prescribed motion), the same `m` at every
/// one of its particles, with `m ⟂ n_k` (within [`SYMMETRY_NORMAL_TOLERANCE`]) and
/// `a ⟂ n_k` at each (the rotation held is the tilt of the director across the plane), and
/// its particles lie in one plane with normal `m` (within [`SYMMETRY_PLANE_TOLERANCE`]
/// `× h_k`): [`Constraint::symmetry`],
/// [`Constraint::symmetry_per_particle`] and any constraint with the same effect. Those
/// are the kinematic conditions of mirror symmetry about that plane, so the model is one
/// side of a symmetric whole; the plane goes through the constraint's first particle.
///
/// `positions`, `normals` and `smoothing` are the reference positions \[m\], unit normals and
/// smoothing lengths \[m\] of the real particles (one each). Errors: an unknown set name
/// ([`ShellError::NoSuchSet`]).
pub fn constraint_symmetry_plane(
    c: &Constraint,
    sets: &BTreeMap<String, ParticleSet>,
    positions: &[Vector3<f64>],
    normals: &[Vector3<f64>],
    smoothing: &[f64],
) -> Result<Option<SymmetryPlane>> {
    let tol = SYMMETRY_PLANE_TOLERANCE;
    let n = positions.len();
    let pattern = c.dofs.translation == [true, false, false]
        && c.dofs.rotation == [false, true, false]
        && c.prescribed.is_none();
    if !pattern {
        return Ok(None);
    }
    let ids = c.particles.resolve(n, sets)?;
    let in_range = ids
        .iter()
        .all(|&k| k < n && k < normals.len() && k < smoothing.len());
    let (Some(&first), true) = (ids.first(), in_range) else {
        return Ok(None);
    };
    let frame = |idx: usize| -> Option<Matrix3<f64>> {
        match &c.frame {
            ConstraintFrame::Global => Some(Matrix3::identity()),
            ConstraintFrame::Fixed(f) => Some(*f),
            ConstraintFrame::PerParticle(f) => f.get(idx).copied(),
            ConstraintFrame::Cylindrical { .. } => None,
        }
    };
    let Some(f0) = frame(0) else {
        return Ok(None);
    };
    let Ok(plane) = SymmetryPlane::new(positions[first], f0.column(0).into_owned()) else {
        return Ok(None);
    };
    let m = plane.normal;
    let symmetric = ids.iter().enumerate().all(|(idx, &k)| {
        let Some(f) = frame(idx) else { return false };
        let (mk, a) = (f.column(0).normalize(), f.column(1).normalize());
        mk.dot(&m) >= 1.0 - tol
            && mk.dot(&normals[k]).abs() <= SYMMETRY_NORMAL_TOLERANCE
            && a.dot(&normals[k]).abs() <= tol
            && plane.distance(&positions[k]).abs() <= tol * smoothing[k]
    });
    Ok(symmetric.then_some(plane))
}

/// Whether two symmetry planes are one: parallel (within [`SYMMETRY_PLANE_TOLERANCE`]) and
/// apart by less than that tolerance of `length` \[m\] (the model's largest smoothing
/// length, whatever particle a constraint happens to start with).
pub fn same_symmetry_plane(a: &SymmetryPlane, b: &SymmetryPlane, length: f64) -> bool {
    let tol = SYMMETRY_PLANE_TOLERANCE;
    let c = a.normal.dot(&b.normal);
    (c.abs() - 1.0).abs() <= tol && a.distance(&b.point).abs() <= tol * length
}

/// The symmetry planes that the constraints impose as boundary conditions
/// ([`constraint_symmetry_plane`] of each). Planes that are also mirror planes of the
/// model (`mirror`, with ghost particles) and repeated planes ([`same_symmetry_plane`]
/// within the largest `h`) are listed once, or not at all for the mirrored ones.
///
/// `positions`, `normals` and `smoothing` are the reference positions \[m\], unit normals and
/// smoothing lengths \[m\] of the real particles. Errors: an unknown set name
/// ([`ShellError::NoSuchSet`]).
pub fn boundary_symmetry_planes(
    constraints: &[Constraint],
    sets: &BTreeMap<String, ParticleSet>,
    positions: &[Vector3<f64>],
    normals: &[Vector3<f64>],
    smoothing: &[f64],
    mirror: &[SymmetryPlane],
) -> Result<Vec<SymmetryPlane>> {
    let h_max = smoothing.iter().copied().fold(0.0, f64::max);
    let mut out: Vec<SymmetryPlane> = Vec::new();
    for c in constraints {
        if let Some(plane) = constraint_symmetry_plane(c, sets, positions, normals, smoothing)?
            && !mirror
                .iter()
                .chain(&out)
                .any(|p| same_symmetry_plane(p, &plane, h_max))
        {
            out.push(plane);
        }
    }
    Ok(out)
}

/// A linked DOF: the translations of a set of particles along `direction` are tied
/// together so the set moves as one along it (e.g. the edge of a plate that may move
/// in-plane but must stay straight). The common velocity is the mass-weighted mean; the
/// residual of the group is the sum of its forces along `direction`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct LinkedTranslation {
    /// Particles moving together: indices or a set name, resolved by the builder.
    pub particles: Particles,
    /// Global direction (normalised internally).
    pub direction: Vector3<f64>,
}

/// Constraints resolved per particle: projectors onto the free DOFs.
#[derive(Debug, Clone, Default)]
pub struct ResolvedConstraints {
    /// Constrained particles (each once).
    pub particle: Vec<u32>,
    /// Projector onto the free translations, `I - Σ c cᵀ`.
    pub free_translation: Vec<Matrix3<f64>>,
    /// Fixed rotation axes (orthonormal), `rotation_count[k]` of them are used.
    pub rotation_axes: Vec<[Vector3<f64>; 3]>,
    /// Number of fixed rotation axes per constrained particle.
    pub rotation_count: Vec<u8>,
    /// Prescribed motions: (particle, direction, speed, rotational, time function).
    pub prescribed: Vec<(u32, Vector3<f64>, f64, bool, TimeFunction)>,
    /// Linked translations: (particles, unit direction, mass fractions `m_i / Σ m`).
    pub linked: Vec<(Vec<u32>, Vector3<f64>, Vec<f64>)>,
}

fn merge(dirs: &mut Vec<Vector3<f64>>, c: Vector3<f64>) {
    let mut v = c;
    for d in dirs.iter() {
        v -= d * d.dot(&v);
    }
    if v.norm() > 1e-9 {
        dirs.push(v.normalize());
    }
}

impl ResolvedConstraints {
    /// Resolve constraints and linked translations (set names among `sets`); `mass`
    /// \[kg\] weights the common velocity of a linked set (momentum is kept).
    pub fn resolve_with_links(
        constraints: &[Constraint],
        links: &[LinkedTranslation],
        sets: &BTreeMap<String, ParticleSet>,
        x0: &[Vector3<f64>],
        mass: &[f64],
    ) -> Result<Self> {
        let n = x0.len();
        let mut trans: Vec<Vec<Vector3<f64>>> = vec![Vec::new(); n];
        let mut rot: Vec<Vec<Vector3<f64>>> = vec![Vec::new(); n];
        let mut touched = vec![false; n];
        let mut out = Self::default();
        for c in constraints {
            let particles = c.particles.resolve(n, sets)?;
            if let ConstraintFrame::PerParticle(f) = &c.frame
                && f.len() != particles.len()
            {
                return Err(ShellError::LengthMismatch {
                    field: "constraint frames",
                    found: f.len(),
                    expected: particles.len(),
                });
            }
            for (k, &i) in particles.iter().enumerate() {
                if i >= n {
                    return Err(ShellError::NoSuchParticle {
                        what: "constraint",
                        particle: i,
                        count: n,
                    });
                }
                let q = match &c.frame {
                    ConstraintFrame::Global => Matrix3::identity(),
                    ConstraintFrame::Fixed(m) => *m,
                    ConstraintFrame::PerParticle(f) => f[k],
                    ConstraintFrame::Cylindrical { origin, axis } => {
                        let a = axis.normalize();
                        let r = x0[i] - origin;
                        let rad = r - a * a.dot(&r);
                        if rad.norm() < 1e-12 {
                            return Err(ShellError::Geometry(format!(
                                "particle {i} lies on the axis of a cylindrical constraint frame"
                            )));
                        }
                        let er = rad.normalize();
                        Matrix3::from_columns(&[er, a.cross(&er), a])
                    }
                };
                if !q.iter().all(|v| v.is_finite())
                    || (q.transpose() * q - Matrix3::identity()).norm() > 1e-6
                {
                    return Err(ShellError::Geometry(
                        "a constraint frame is not orthonormal".into(),
                    ));
                }
                touched[i] = true;
                for a in 0..3 {
                    if c.dofs.translation[a] {
                        merge(&mut trans[i], q.column(a).into());
                    }
                    if c.dofs.rotation[a] {
                        merge(&mut rot[i], q.column(a).into());
                    }
                }
                if let Some(m) = &c.prescribed {
                    let dir = m.direction.normalize();
                    if !dir.iter().all(|v| v.is_finite()) || !m.speed.is_finite() {
                        return Err(ShellError::InvalidParameter {
                            name: "prescribed motion",
                            value: m.speed,
                            reason: "direction and speed must be finite, direction non-zero",
                        });
                    }
                    if let TimeFunction::Ramp { duration } | TimeFunction::SmoothRamp { duration } =
                        &m.time_function
                        && !(duration.is_finite() && *duration > 0.0)
                    {
                        return Err(ShellError::InvalidParameter {
                            name: "prescribed motion ramp duration",
                            value: *duration,
                            reason: "must be finite and > 0",
                        });
                    }
                    out.prescribed.push((
                        i as u32,
                        dir,
                        m.speed,
                        m.rotational,
                        m.time_function.clone(),
                    ));
                }
            }
        }
        for l in links {
            let dir = l.direction.normalize();
            if !dir.iter().all(|v| v.is_finite()) {
                return Err(ShellError::InvalidParameter {
                    name: "linked direction",
                    value: f64::NAN,
                    reason: "must be finite and non-zero",
                });
            }
            let particles = l.particles.resolve(n, sets)?;
            let mut ids = Vec::with_capacity(particles.len());
            for &i in &particles {
                if i >= n {
                    return Err(ShellError::NoSuchParticle {
                        what: "linked translation",
                        particle: i,
                        count: n,
                    });
                }
                ids.push(i as u32);
            }
            if ids.is_empty() {
                return Err(ShellError::InvalidParameter {
                    name: "linked translation",
                    value: 0.0,
                    reason: "needs at least one particle",
                });
            }
            let total: f64 = ids.iter().map(|&i| mass[i as usize]).sum();
            let w = ids.iter().map(|&i| mass[i as usize] / total).collect();
            out.linked.push((ids, dir, w));
        }
        // a prescribed motion acts only along a DOF a constraint fixes (along a free DOF it
        // would be added on top of the free motion every half step)
        for (p, dir, _, rotational, _) in &out.prescribed {
            let i = *p as usize;
            let fixed = if *rotational { &rot[i] } else { &trans[i] };
            let off = fixed.iter().fold(*dir, |r, c| r - c * c.dot(dir)).norm();
            if off > 1e-6 {
                return Err(ShellError::Geometry(format!(
                    "particle {i}: the prescribed {} is not along a fixed DOF of its \
                     constraints ({:.0} % of it lies along free DOFs); fix that DOF in the \
                     same constraint",
                    if *rotational {
                        "angular velocity"
                    } else {
                        "velocity"
                    },
                    100.0 * off
                )));
            }
        }
        for i in 0..n {
            if touched[i] {
                let proj = |dirs: &[Vector3<f64>]| {
                    dirs.iter()
                        .fold(Matrix3::identity(), |p, c| p - c * c.transpose())
                };
                out.particle.push(i as u32);
                out.free_translation.push(proj(&trans[i]));
                let mut axes = [Vector3::zeros(); 3];
                for (k, a) in rot[i].iter().enumerate() {
                    axes[k] = *a;
                }
                out.rotation_axes.push(axes);
                out.rotation_count.push(rot[i].len() as u8);
            }
        }
        Ok(out)
    }

    /// Project an angular velocity (or torque) `w` of constrained particle number `k`
    /// (director `d`) onto the admissible rotations: perpendicular to `d` and to every
    /// fixed axis.
    #[inline]
    pub fn project_rotation(&self, k: usize, d: &Vector3<f64>, w: Vector3<f64>) -> Vector3<f64> {
        let n = self.rotation_count[k] as usize;
        if n == 0 {
            return w;
        }
        let mut basis = [*d, Vector3::zeros(), Vector3::zeros()];
        let mut m = 1;
        for c in &self.rotation_axes[k][..n] {
            let mut b = *c;
            for e in &basis[..m] {
                b -= e * e.dot(&b);
            }
            let len = b.norm();
            if len > 1e-9 && m < 3 {
                basis[m] = b / len;
                m += 1;
            }
        }
        if m == 3 {
            return Vector3::zeros();
        }
        let mut out = w;
        for e in &basis[..m] {
            out -= e * e.dot(&out);
        }
        out
    }

    /// Project velocities and angular velocities onto the free DOFs, then add the
    /// prescribed motions at time `t`; `d` are the current directors.
    pub fn apply(
        &self,
        t: f64,
        v: &mut [Vector3<f64>],
        omega: &mut [Vector3<f64>],
        d: &[Vector3<f64>],
    ) {
        for (k, &p) in self.particle.iter().enumerate() {
            let i = p as usize;
            v[i] = self.free_translation[k] * v[i];
            omega[i] = self.project_rotation(k, &d[i], omega[i]);
        }
        for (ids, dir, w) in &self.linked {
            // members share the momentum-weighted mean velocity along dir
            let mean = ids
                .iter()
                .zip(w)
                .map(|(&i, w)| w * v[i as usize].dot(dir))
                .sum::<f64>();
            for &i in ids {
                let vi = &mut v[i as usize];
                *vi += dir * (mean - vi.dot(dir));
            }
        }
        for (p, dir, speed, rotational, tf) in &self.prescribed {
            let i = *p as usize;
            let s = speed * tf.at(t);
            if *rotational {
                omega[i] += dir * s;
            } else {
                v[i] += dir * s;
            }
        }
    }

    /// Project generalised forces onto the free DOFs (for residuals); `d` are the
    /// current directors.
    pub fn project_forces(
        &self,
        f: &mut [Vector3<f64>],
        tq: &mut [Vector3<f64>],
        d: &[Vector3<f64>],
    ) {
        for (k, &p) in self.particle.iter().enumerate() {
            let i = p as usize;
            f[i] = self.free_translation[k] * f[i];
            tq[i] = self.project_rotation(k, &d[i], tq[i]);
        }
        for (ids, dir, w) in &self.linked {
            // the group's net force along dir, shared out by mass: zero at equilibrium
            let total = ids.iter().map(|&i| f[i as usize].dot(dir)).sum::<f64>();
            for (&i, w) in ids.iter().zip(w) {
                let fi = &mut f[i as usize];
                *fi += dir * (total * w - fi.dot(dir));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 5 × 5 grid on `z = 0`, spacing 1, `h` 1.3 except at one particle (0.4), so that
    /// a tolerance read off one particle's `h` would differ from the model's.
    fn grid() -> (Vec<Vector3<f64>>, Vec<Vector3<f64>>, Vec<f64>) {
        let mut x = Vec::new();
        for j in 0..5 {
            for i in 0..5 {
                x.push(Vector3::new(i as f64, j as f64, 0.0));
            }
        }
        let n = vec![Vector3::z(); x.len()];
        let mut h = vec![1.3; x.len()];
        h[0] = 0.4;
        (x, n, h)
    }

    fn edge_x0() -> Vec<usize> {
        (0..5).map(|j| 5 * j).collect()
    }

    #[test]
    fn a_symmetry_constraint_is_a_plane_and_other_edges_are_not() {
        let (x, n, h) = grid();
        let sets = BTreeMap::new();
        let sym = Constraint::symmetry(edge_x0(), Vector3::x(), Vector3::z());
        let planes =
            boundary_symmetry_planes(std::slice::from_ref(&sym), &sets, &x, &n, &h, &[]).unwrap();
        assert_eq!(planes.len(), 1);
        assert!((planes[0].normal.x.abs() - 1.0).abs() < 1e-12);
        assert!(planes[0].distance(&Vector3::new(0.0, 3.0, 0.0)).abs() < 1e-12);
        // the same plane twice (two constraints on parts of one edge), and the plane
        // again shifted by less than the tolerance of the largest h: listed once
        let mut shifted = x.clone();
        for k in edge_x0().into_iter().skip(3) {
            shifted[k].x += 0.5 * SYMMETRY_PLANE_TOLERANCE;
        }
        let halves = [
            Constraint::symmetry(
                Particles::indices(vec![0, 5, 10]),
                Vector3::x(),
                Vector3::z(),
            ),
            Constraint::symmetry(Particles::indices(vec![15, 20]), Vector3::x(), Vector3::z()),
        ];
        let planes = boundary_symmetry_planes(&halves, &sets, &shifted, &n, &h, &[]).unwrap();
        assert_eq!(planes.len(), 1);
        // a plane that is a mirror plane of the model is not listed again
        let mirror = [SymmetryPlane::new(Vector3::zeros(), -Vector3::x()).unwrap()];
        let planes = boundary_symmetry_planes(&[sym], &sets, &x, &n, &h, &mirror).unwrap();
        assert!(planes.is_empty());
        // clamped and simply supported edges, and a "symmetry" whose particles are not
        // in one plane, are not symmetry planes
        // normals that lean towards the plane normal as a mesh estimate does (1.6e-2) are
        // accepted; a plane cutting the shell at 45° is not
        let lean = |c: f64| -> Vec<Vector3<f64>> {
            edge_x0()
                .iter()
                .map(|_| Vector3::new(c, 0.0, (1.0 - c * c).sqrt()))
                .collect()
        };
        let mut leaning = n.clone();
        for (k, nk) in edge_x0().into_iter().zip(lean(0.016)) {
            leaning[k] = nk;
        }
        let sym_mesh = Constraint::symmetry_per_particle(edge_x0(), Vector3::x(), &lean(0.016));
        let planes = boundary_symmetry_planes(&[sym_mesh], &sets, &x, &leaning, &h, &[]).unwrap();
        assert_eq!(planes.len(), 1);
        let mut oblique = n.clone();
        for (k, nk) in edge_x0().into_iter().zip(lean(0.5f64.sqrt())) {
            oblique[k] = nk;
        }
        let sym_45 =
            Constraint::symmetry_per_particle(edge_x0(), Vector3::x(), &lean(0.5f64.sqrt()));
        let planes = boundary_symmetry_planes(&[sym_45], &sets, &x, &oblique, &h, &[]).unwrap();
        assert!(planes.is_empty());
        let clamped = Constraint::clamped(edge_x0());
        let bent = Constraint::symmetry(
            Particles::indices(vec![0, 6, 10]),
            Vector3::x(),
            Vector3::z(),
        );
        let tilted = Constraint::symmetry(edge_x0(), Vector3::new(1.0, 0.0, 1.0), Vector3::z());
        let none =
            boundary_symmetry_planes(&[clamped, bent, tilted], &sets, &x, &n, &h, &[]).unwrap();
        assert!(none.is_empty(), "{none:?}");
    }

    #[test]
    fn an_unknown_set_is_an_error() {
        let (x, n, h) = grid();
        let sym = Constraint::symmetry(Particles::set("nowhere"), Vector3::x(), Vector3::z());
        let err = boundary_symmetry_planes(&[sym], &BTreeMap::new(), &x, &n, &h, &[]);
        assert!(matches!(err, Err(ShellError::NoSuchSet { .. })), "{err:?}");
    }
}
