//! External loads and their time functions.
//!
//! Every load is reduced at build time to a sparse list of nodal forces \[N\] and moments
//! \[N·m\] (a line load in N/m becomes forces weighted by the tributary lengths of the
//! edge particles, a pressure in Pa becomes `p V0 n0`, gravity `ρ t V0 g`), scaled at run
//! time by its [`TimeFunction`] — or, in a quasi-static solve, by the load factor. A scene
//! without a load therefore spends nothing on loads. A moment `m` acts on the rotational
//! DOFs as the conservative torque about its fixed axis ([`crate::model::moment`]:
//! `τ = |m| (ê − c p/|p|²)`, `c = d·ê`, `p = d − c ê`, the dead moment while `d ⟂ m`),
//! which has no drilling part; a run stops with [`crate::ShellError::DrillingMoment`]
//! when a director turns to within `acos(`[`MAX_DRILLING_FRACTION`]`)` of a moment's axis,
//! where the moment becomes a drilling moment the 5-DOF shell cannot carry (a moment is
//! never dropped silently).

use std::fmt;
use std::sync::Arc;

use nalgebra::Vector3;

use super::moment::{axial_torque, axis_alignment};

/// Largest `|d·ê|` between a loaded particle's director `d` and the axis `ê` of its moment
/// before the run stops with [`crate::ShellError::DrillingMoment`] \[-\]: 0.9, i.e. the
/// director kept at least 25.8° away from the axis, where the conservative torque
/// `M/√(1 − c²)` ([`crate::model::moment`]) has grown to 2.3 × the moment. The name is
/// kept from releases that dropped the drilling part of a moment instead.
pub const MAX_DRILLING_FRACTION: f64 = 0.9;

/// Scalar factor applied to a load as a function of time `t` \[s\].
#[derive(Clone, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
#[non_exhaustive]
pub enum TimeFunction {
    /// `1` for all `t`.
    #[default]
    Constant,
    /// Linear ramp from `0` at `t = 0` to `1` at `t = duration`, then `1`.
    Ramp {
        /// Ramp duration \[s\] (> 0).
        duration: f64,
    },
    /// Smooth ramp `(1 - cos(π t / duration)) / 2` up to `duration`, then `1`
    /// (no jump in the load rate: fewer transients).
    SmoothRamp {
        /// Ramp duration \[s\] (> 0).
        duration: f64,
    },
    /// Any user function of time (not serialisable: serialising it is an error).
    #[cfg_attr(feature = "serde", serde(skip))]
    Custom(Arc<dyn Fn(f64) -> f64 + Send + Sync>),
}

impl fmt::Debug for TimeFunction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Constant => write!(f, "Constant"),
            Self::Ramp { duration } => write!(f, "Ramp {{ duration: {duration} }}"),
            Self::SmoothRamp { duration } => write!(f, "SmoothRamp {{ duration: {duration} }}"),
            Self::Custom(_) => write!(f, "Custom(..)"),
        }
    }
}

impl TimeFunction {
    /// Wrap a closure.
    pub fn custom(f: impl Fn(f64) -> f64 + Send + Sync + 'static) -> Self {
        Self::Custom(Arc::new(f))
    }
    /// The factor at time `t` \[s\].
    pub fn at(&self, t: f64) -> f64 {
        match self {
            Self::Constant => 1.0,
            Self::Ramp { duration } => (t / duration).clamp(0.0, 1.0),
            Self::SmoothRamp { duration } => {
                let s = (t / duration).clamp(0.0, 1.0);
                0.5 * (1.0 - (std::f64::consts::PI * s).cos())
            }
            Self::Custom(f) => f(t),
        }
    }
}

/// A load reduced to nodal forces and torques, scaled by a time function.
#[derive(Debug, Clone)]
pub struct NodalLoad {
    /// A name for reports.
    pub name: String,
    /// Loaded particles.
    pub particles: Vec<u32>,
    /// Force on each listed particle at factor 1 \[N\].
    pub force: Vec<Vector3<f64>>,
    /// Torque on each listed particle at factor 1 \[N·m\] (empty if the load has none).
    pub torque: Vec<Vector3<f64>>,
    /// Time dependence.
    pub time_function: TimeFunction,
}

impl NodalLoad {
    /// Add `factor ×` this load into the force and torque accumulators; each moment acts
    /// as its conservative torque at the current director `d`
    /// ([`crate::model::moment::axial_torque`], no drilling part).
    pub fn accumulate(
        &self,
        factor: f64,
        d: &[Vector3<f64>],
        force: &mut [Vector3<f64>],
        torque: &mut [Vector3<f64>],
    ) {
        for (k, &p) in self.particles.iter().enumerate() {
            let i = p as usize;
            force[i] += self.force[k] * factor;
            if let Some(m) = self.torque.get(k) {
                torque[i] += axial_torque(&d[i], &(m * factor));
            }
        }
    }

    /// The largest [`axis_alignment`] `|d·ê|` of this load's moments with the current
    /// directors `d` \[-\] (0 for a load without moments): how close a loaded director
    /// has come to its moment's axis, checked against [`MAX_DRILLING_FRACTION`].
    pub fn drilling_fraction(&self, d: &[Vector3<f64>]) -> f64 {
        self.torque
            .iter()
            .zip(&self.particles)
            .map(|(m, &i)| axis_alignment(&d[i as usize], m))
            .fold(0.0, f64::max)
    }

    /// Power of the load `Σ f·v + τ·ω` \[W\] at factor 1, with the torques `τ` of the
    /// moments at the directors `d`.
    pub fn power(&self, v: &[Vector3<f64>], omega: &[Vector3<f64>], d: &[Vector3<f64>]) -> f64 {
        let mut p = 0.0;
        for (k, &i) in self.particles.iter().enumerate() {
            let i = i as usize;
            p += self.force[k].dot(&v[i]);
            if let Some(m) = self.torque.get(k) {
                p += axial_torque(&d[i], m).dot(&omega[i]);
            }
        }
        p
    }
}

/// A load as the user states it; reduced to nodal forces and moments by the builder.
#[derive(Debug, Clone)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
#[non_exhaustive]
pub enum Load {
    /// Force \[N\] at one particle, distributed by
    /// [`crate::solve::SolverParams::point_loads`]: by default
    /// ([`PointLoadDistribution::Consistent`](crate::model::PointLoadDistribution)) as the
    /// work-conjugate `f_j = N_j F` of the kernel interpolant at the particle
    /// ([`crate::model::PointInterpolant`]), with `Nodal` all on the particle.
    PointForce {
        /// Particle index.
        particle: usize,
        /// Global force vector \[N\].
        force: Vector3<f64>,
        /// Time dependence.
        time_function: TimeFunction,
    },
    /// Force \[N\] at a point `x_p` of the reference surface (not necessarily a particle),
    /// always distributed consistently: `f_j = N_j F` with the weights of
    /// [`crate::model::PointInterpolant::at_point`] (`Σ f_j = F`). Errors at build: a
    /// non-finite point, a point off the shell ([`crate::ShellError::PointOffShell`]).
    PointForceAt {
        /// The point \[m\] (reference configuration).
        point: Vector3<f64>,
        /// Global force vector \[N\].
        force: Vector3<f64>,
        /// Time dependence.
        time_function: TimeFunction,
    },
    /// Moment \[N·m\] at a point `x_p` of the reference surface, `τ_j = N_j M` (as
    /// [`Self::PointForceAt`]).
    PointMomentAt {
        /// The point \[m\] (reference configuration).
        point: Vector3<f64>,
        /// Global moment vector \[N·m\].
        moment: Vector3<f64>,
        /// Time dependence.
        time_function: TimeFunction,
    },
    /// Force per unit length \[N/m\] along an edge set (which must carry tributary lengths).
    LineForce {
        /// The edge set.
        set: crate::model::ParticleSet,
        /// Global force per unit length \[N/m\].
        force_per_length: Vector3<f64>,
        /// Time dependence.
        time_function: TimeFunction,
    },
    /// Moment \[N·m\] at one particle's rotational DOFs, distributed like
    /// [`Self::PointForce`] (`τ_j = N_j M`).
    PointMoment {
        /// Particle index.
        particle: usize,
        /// Global moment vector \[N·m\].
        moment: Vector3<f64>,
        /// Time dependence.
        time_function: TimeFunction,
    },
    /// Moment per unit length \[N·m/m\] along an edge set.
    LineMoment {
        /// The edge set.
        set: crate::model::ParticleSet,
        /// Global moment per unit length \[N\].
        moment_per_length: Vector3<f64>,
        /// Time dependence.
        time_function: TimeFunction,
    },
    /// Dead pressure \[Pa\] along the reference normal `n0` on the selected particles:
    /// `f = p V0 n0`.
    DeadPressure {
        /// Pressure \[Pa\] (positive along `+n0`).
        pressure: f64,
        /// Loaded particles ([`Particles::All`](crate::model::Particles::All), indices or
        /// a set name).
        particles: crate::model::Particles,
        /// Time dependence.
        time_function: TimeFunction,
    },
    /// Gravity: `f = ρ t V0 g` on every particle.
    Gravity {
        /// Acceleration \[m/s²\].
        acceleration: Vector3<f64>,
        /// Time dependence.
        time_function: TimeFunction,
    },
    /// Dead traction per unit reference area \[N/m²\] in a fixed global direction (e.g. a
    /// self-weight given per area) on the selected particles.
    SurfaceTraction {
        /// Traction \[N/m²\].
        traction: Vector3<f64>,
        /// Loaded particles ([`Particles::All`](crate::model::Particles::All), indices or
        /// a set name).
        particles: crate::model::Particles,
        /// Time dependence.
        time_function: TimeFunction,
    },
}
