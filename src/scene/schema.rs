//! The scene file's schema: one type per TOML table, deserialised with unknown fields
//! rejected. The format is documented field by field in `docs/scenes.md`.

use std::path::PathBuf;

use serde::Deserialize;

use crate::error::{Result, ShellError};
use crate::model::TimeFunction;
use crate::shell::SaintVenantKirchhoff;

/// A whole scene: model, run control, outputs and expectations.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Scene name (used for output file names).
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Mid-surface particles.
    pub geometry: GeometrySpec,
    /// Uniform shell thickness `t` \[m\].
    pub thickness: f64,
    /// Saint Venant–Kirchhoff material.
    pub material: MaterialSpec,
    /// Numerical parameters (every field optional, defaults of [`SolverParams`](crate::solve::SolverParams)).
    #[serde(default)]
    pub solver: SolverSpec,
    /// Constraints, applied in order.
    #[serde(default)]
    pub constraint: Vec<ConstraintSpec>,
    /// Linked translations.
    #[serde(default)]
    pub linked_translation: Vec<LinkedSpec>,
    /// Loads.
    #[serde(default)]
    pub load: Vec<LoadSpec>,
    /// Optional effects (only those listed are simulated).
    #[serde(default)]
    pub effect: Vec<EffectSpec>,
    /// Initial velocity field (dynamic runs).
    #[serde(default)]
    pub initial_velocity: Option<InitialVelocitySpec>,
    /// Probes: one scalar per probe and record.
    #[serde(default)]
    pub probe: Vec<ProbeSpec>,
    /// Output requests (read by the runner).
    #[serde(default)]
    pub output: OutputSpec,
    /// Run control.
    pub run: RunSpec,
    /// Expected values, compared against after the run.
    #[serde(default)]
    pub expect: Vec<ExpectSpec>,
    /// Resource budgets (defaults of [`super::LimitsSpec`]).
    #[serde(default)]
    pub limits: super::LimitsSpec,
    /// Directory of the scene file (relative mesh paths are resolved against it).
    #[serde(skip)]
    pub base_dir: Option<PathBuf>,
}

/// The particle generator.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
#[non_exhaustive]
pub enum GeometrySpec {
    /// Flat `lx × ly` rectangle in the xy plane, corner at the origin
    /// ([`geometry::rectangle`](crate::model::rectangle)); either `nx`, `ny` intervals or a `spacing` \[m\].
    Rectangle {
        /// Side along x \[m\].
        lx: f64,
        /// Side along y \[m\].
        ly: f64,
        /// Intervals along x.
        nx: Option<usize>,
        /// Intervals along y.
        ny: Option<usize>,
        /// Target spacing \[m\] (intervals = round(side/spacing)).
        spacing: Option<f64>,
    },
    /// Cylindrical panel ([`geometry::cylindrical_panel`](crate::model::cylindrical_panel)), angles in radians.
    CylindricalPanel {
        /// Radius \[m\].
        radius: f64,
        /// Length \[m\].
        length: f64,
        /// Start angle \[rad\].
        theta0: f64,
        /// End angle \[rad\].
        theta1: f64,
        /// Axial intervals.
        n_axial: Option<usize>,
        /// Arc intervals.
        n_arc: Option<usize>,
        /// Target spacing \[m\] instead of intervals.
        spacing: Option<f64>,
    },
    /// Closed cylinder ([`geometry::cylinder()`](crate::model::cylinder)).
    Cylinder {
        /// Radius \[m\].
        radius: f64,
        /// Length \[m\].
        length: f64,
        /// Axial intervals.
        n_axial: usize,
        /// Particles around.
        n_circ: usize,
    },
    /// Spherical zone between colatitudes `phi0`, `phi1` \[rad\]
    /// ([`geometry::spherical_zone`](crate::model::spherical_zone) / [`geometry::spherical_sector_uniform`](crate::model::spherical_sector_uniform)).
    SphericalZone {
        /// Radius \[m\].
        radius: f64,
        /// First colatitude \[rad\].
        phi0: f64,
        /// Second colatitude \[rad\].
        phi1: f64,
        /// First longitude \[rad\], default 0.
        #[serde(default)]
        lon0: f64,
        /// Second longitude \[rad\], default 2π.
        #[serde(default = "tau")]
        lon1: f64,
        /// Latitude intervals.
        n_lat: Option<usize>,
        /// Longitude intervals.
        n_lon: Option<usize>,
        /// Target spacing \[m\] instead of intervals.
        spacing: Option<f64>,
    },
    /// Flat annulus or sector ([`geometry::annulus()`](crate::model::annulus) / [`geometry::annulus_uniform`](crate::model::annulus_uniform)).
    Annulus {
        /// Inner radius \[m\] (0: disk).
        r0: f64,
        /// Outer radius \[m\].
        r1: f64,
        /// Start angle \[rad\], default 0.
        #[serde(default)]
        angle0: f64,
        /// End angle \[rad\], default 2π.
        #[serde(default = "tau")]
        angle1: f64,
        /// Radial intervals.
        n_radial: Option<usize>,
        /// Angular intervals.
        n_angle: Option<usize>,
        /// Target spacing \[m\] instead of intervals.
        spacing: Option<f64>,
    },
    /// Pre-twisted strip ([`geometry::twisted_strip`](crate::model::twisted_strip)).
    TwistedStrip {
        /// Length \[m\].
        length: f64,
        /// Width \[m\].
        width: f64,
        /// Total twist \[rad\].
        twist: f64,
        /// Intervals along the length.
        n_len: Option<usize>,
        /// Intervals across.
        n_width: Option<usize>,
        /// Target spacing \[m\] instead of intervals.
        spacing: Option<f64>,
    },
    /// Triangle mesh given inline ([`geometry::from_triangles`](crate::model::from_triangles)).
    Mesh {
        /// Vertices \[m\].
        vertices: Vec<[f64; 3]>,
        /// Triangles (0-based vertex indices).
        triangles: Vec<[usize; 3]>,
    },
    /// Wavefront OBJ file (feature `obj`), relative to the scene file.
    Obj {
        /// Path of the OBJ file.
        path: PathBuf,
    },
}

fn tau() -> f64 {
    std::f64::consts::TAU
}

/// The `[material]` table: the material type itself, by field name (`youngs_modulus`,
/// `poisson_ratio`, `density`, optional `shear_factor`), checked when the scene is built.
pub type MaterialSpec = SaintVenantKirchhoff;

/// Solver parameters; every absent field keeps the [`SolverParams`](crate::solve::SolverParams) default.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// `"wendland_c2"` (default) or `"cubic_spline"`.
    pub kernel: Option<String>,
    /// `h/dp` \[-\], default 1.3.
    pub h_over_dp: Option<f64>,
    /// Through-thickness integration: 0 = exact closed form (the default), 1–5 Gauss points.
    pub gauss_points: Option<usize>,
    /// Strain measure: `"finite"` (default, Green–Lagrange) or `"linear"`
    /// (small-deformation strain, closed-form resultants; needs `gauss_points = 0`).
    pub kinematics: Option<String>,
    /// Kernel-gradient correction: `"adaptive"` (default: second order in the band along
    /// free and cut edges, CSPM next to the constraints and inside), `"cspm"` or
    /// `"quadratic"` (second order everywhere).
    pub gradient: Option<String>,
    /// Distribution of point forces and moments: `"smoothed"` (default: the
    /// first-order-consistent kernel weights applied twice, `f_k = Σ_j N_j N^(j)_k F`, where
    /// the load's support is a full neighbourhood; once at a symmetry edge left as a
    /// boundary condition alone, `boundary_symmetry = "condition"`; docs/theory.md §7), `"consistent"` (once: `f_j = N_j F`) or
    /// `"nodal"` (all on the particle; for a load given at a point, as `"consistent"`).
    pub point_loads: Option<String>,
    /// Distribution of line forces and moments: `"consistent"` (default: through the
    /// discrete boundary vectors, so that a uniform traction is balanced by a uniform
    /// stress; `model::line_load_weights`, docs/theory.md §7) or `"tributary"` (the edge
    /// set's tributary lengths).
    pub line_loads: Option<String>,
    /// Symmetry edges given as boundary conditions: `"mirror"` (default: mirror particles
    /// across the plane, full neighbourhoods at the edge) or `"condition"` (the condition
    /// alone; `SolverParams::boundary_symmetry`).
    pub boundary_symmetry: Option<String>,
    /// Integration-consistent gradient weights (the linear patch test on irregular layouts),
    /// default `true`; `false` keeps the weights of `gradient` unchanged.
    pub consistency: Option<bool>,
    /// Boundary quadrature (free-edge rows sample the gradient `h/6` inward, the end
    /// correction of the nodal quadrature), default `true`; `false` samples every row at
    /// its particle.
    pub boundary_quadrature: Option<bool>,
    /// Rotary-inertia scale `α ≥ 1`, default 1.
    pub rotary_inertia_scaling: Option<f64>,
    /// Time step / critical estimate, default 0.5.
    pub time_step_safety: Option<f64>,
    /// Largest CSPM condition number, default 1e3.
    pub max_condition: Option<f64>,
    /// Stabilisation coefficient `c_hg` \[-\] (`SolverParams::hourglass`), default
    /// [`crate::model::DEFAULT_HOURGLASS`]; 0 switches it off. An `[[effect]]` of kind
    /// `"hourglass"` replaces it.
    pub hourglass: Option<f64>,
    /// The membrane strain-gradient energy (`SolverParams::strain_gradient`,
    /// [`crate::model::MembraneStrainGradient`]), default `false`.
    pub strain_gradient: Option<bool>,
    /// Transverse-shear stabilisation `α` \[-\] (`SolverParams::shear_stabilisation`),
    /// default [`crate::solve::DEFAULT_SHEAR_STABILISATION`]; 0 switches it off.
    pub shear_stabilisation: Option<f64>,
    /// Mass-proportional damping `c` \[1/s\], default 0.
    pub damping: Option<f64>,
    /// Fixed time step \[s\] (checked against the critical estimate).
    pub time_step: Option<f64>,
    /// Use rayon's thread pool (feature `rayon`), default false.
    #[serde(default)]
    pub parallel: bool,
    /// The static solver of a quasi-static `[run]` (key `static`):
    /// `"relaxation"` (default, dynamic relaxation), `"newton"` (Newton–Raphson with the
    /// exact tangent) or `"arc_length"` (arc length between the levels)
    /// ([`crate::solve::StaticSolver`]).
    #[serde(rename = "static")]
    pub static_solver: Option<String>,
    /// How the implicit solvers solve each step's linear system: `"direct"` (default,
    /// sparse Cholesky/LU) or `"iterative"` (IC(0)-preconditioned GMRES, memory linear in
    /// the particle count) ([`crate::solve::LinearSolver`]).
    pub linear_solver: Option<String>,
}

/// What a constraint fixes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum ConstraintKind {
    /// All DOFs fixed.
    Clamped,
    /// Translations fixed.
    Pinned,
    /// Hard simple support (`edge`, `normal`, `fix_tangential`).
    SimplySupported,
    /// Symmetry plane (`plane_normal`, and `shell_normal`; without `shell_normal` each
    /// particle's own reference normal is used, for curved edges).
    Symmetry,
    /// Rigid diaphragm in the plane with normal `plane_normal`: the in-plane
    /// translations are fixed, the out-of-plane one and the rotations free.
    RigidDiaphragm,
    /// Any DOFs (`translation`, `rotation`) in a `frame`.
    Custom,
}

/// A constraint on a named set or an index list.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstraintSpec {
    /// Kind.
    pub kind: ConstraintKind,
    /// Named particle set of the geometry (e.g. `"edge_x0"`).
    pub set: Option<String>,
    /// Explicit particle indices (instead of, or in addition to, `set`).
    pub particles: Option<Vec<usize>>,
    /// `simply_supported`: edge direction.
    pub edge: Option<[f64; 3]>,
    /// `simply_supported`: surface normal, default `[0, 0, 1]`.
    pub normal: Option<[f64; 3]>,
    /// `simply_supported`: also fix `[along edge, across edge]`, default both false.
    pub fix_tangential: Option<[bool; 2]>,
    /// `symmetry`: plane normal.
    pub plane_normal: Option<[f64; 3]>,
    /// `symmetry`: shell normal at the plane (default: each particle's reference normal).
    pub shell_normal: Option<[f64; 3]>,
    /// `custom`: fixed translations along the frame axes.
    pub translation: Option<[bool; 3]>,
    /// `custom`: fixed rotations about the frame axes.
    pub rotation: Option<[bool; 3]>,
    /// `custom`: the frame, default global.
    pub frame: Option<FrameSpec>,
    /// Optional prescribed motion of the fixed DOFs.
    pub motion: Option<MotionSpec>,
}

/// Frame of a custom constraint.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
#[non_exhaustive]
pub enum FrameSpec {
    /// Global axes.
    Global,
    /// Fixed orthonormal axes (three column vectors).
    Fixed {
        /// The axes.
        axes: [[f64; 3]; 3],
    },
    /// Cylindrical (radial, circumferential, axial).
    Cylindrical {
        /// A point on the axis \[m\].
        origin: [f64; 3],
        /// Axis direction.
        axis: [f64; 3],
    },
}

/// Prescribed motion of fixed DOFs.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionSpec {
    /// Global direction.
    pub direction: [f64; 3],
    /// Speed \[m/s\] or angular speed \[rad/s\].
    pub speed: f64,
    /// Whether angular, default false.
    #[serde(default)]
    pub rotational: bool,
    /// Time function, default constant.
    #[serde(default)]
    pub time_function: TimeFunctionSpec,
}

/// A linked translation.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkedSpec {
    /// Named set.
    pub set: Option<String>,
    /// Explicit indices.
    pub particles: Option<Vec<usize>>,
    /// Direction along which the set moves as one.
    pub direction: [f64; 3],
}

/// Time dependence of a load.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
#[non_exhaustive]
pub enum TimeFunctionSpec {
    /// 1.
    #[default]
    Constant,
    /// Linear ramp over `duration` \[s\].
    Ramp {
        /// \[s\]
        duration: f64,
    },
    /// `(1 - cos(π t/duration))/2` ramp.
    SmoothRamp {
        /// \[s\]
        duration: f64,
    },
    /// Piecewise linear through `(times[k], values[k])`, constant outside.
    Table {
        /// Increasing times \[s\].
        times: Vec<f64>,
        /// Factors \[-\].
        values: Vec<f64>,
    },
}

impl TimeFunctionSpec {
    /// The [`TimeFunction`].
    pub fn to_time_function(&self) -> Result<TimeFunction> {
        Ok(match self {
            Self::Constant => TimeFunction::Constant,
            Self::Ramp { duration } => TimeFunction::Ramp {
                duration: *duration,
            },
            Self::SmoothRamp { duration } => TimeFunction::SmoothRamp {
                duration: *duration,
            },
            Self::Table { times, values } => {
                let bad = |reason| {
                    Err(ShellError::InvalidParameter {
                        name: "time table",
                        value: times.len() as f64,
                        reason,
                    })
                };
                if times.is_empty() || times.len() != values.len() {
                    return bad("needs as many values as times, at least one");
                }
                if times
                    .windows(2)
                    .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
                    || times.iter().chain(values).any(|v| !v.is_finite())
                {
                    return bad("times must increase and all entries be finite");
                }
                let (t, v) = (times.clone(), values.clone());
                TimeFunction::custom(move |x| {
                    let k = t.partition_point(|&ti| ti <= x);
                    if k == 0 {
                        v[0]
                    } else if k == t.len() {
                        v[k - 1]
                    } else {
                        let s = (x - t[k - 1]) / (t[k] - t[k - 1]);
                        v[k - 1] + s * (v[k] - v[k - 1])
                    }
                })
            }
        })
    }
}

/// A load: every [`Load`](crate::model::Load) variant.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
#[non_exhaustive]
pub enum LoadSpec {
    /// Force \[N\] on one particle.
    PointForce {
        /// Particle index.
        particle: Option<usize>,
        /// Or the middle particle of a named set.
        set: Option<String>,
        /// \[N\]
        force: [f64; 3],
        /// Default constant.
        #[serde(default)]
        time_function: TimeFunctionSpec,
    },
    /// Moment \[N·m\] on one particle.
    PointMoment {
        /// Particle index.
        particle: Option<usize>,
        /// Or the middle particle of a named set.
        set: Option<String>,
        /// \[N·m\]
        moment: [f64; 3],
        /// Default constant.
        #[serde(default)]
        time_function: TimeFunctionSpec,
    },
    /// Force per length \[N/m\] on an edge set.
    LineForce {
        /// Edge set name.
        set: String,
        /// \[N/m\]
        force_per_length: [f64; 3],
        /// Default constant.
        #[serde(default)]
        time_function: TimeFunctionSpec,
    },
    /// Moment per length \[N·m/m\] on an edge set.
    LineMoment {
        /// Edge set name.
        set: String,
        /// \[N\]
        moment_per_length: [f64; 3],
        /// Default constant.
        #[serde(default)]
        time_function: TimeFunctionSpec,
    },
    /// Dead pressure \[Pa\] along the reference normals (all particles by default).
    DeadPressure {
        /// \[Pa\]
        pressure: f64,
        /// Named set (default all).
        set: Option<String>,
        /// Or explicit indices.
        particles: Option<Vec<usize>>,
        /// Default constant.
        #[serde(default)]
        time_function: TimeFunctionSpec,
    },
    /// Gravity \[m/s²\].
    Gravity {
        /// \[m/s²\]
        acceleration: [f64; 3],
        /// Default constant.
        #[serde(default)]
        time_function: TimeFunctionSpec,
    },
    /// Surface traction \[Pa\] in a fixed global direction.
    SurfaceTraction {
        /// \[Pa\]
        traction: [f64; 3],
        /// Named set (default all).
        set: Option<String>,
        /// Or explicit indices.
        particles: Option<Vec<usize>>,
        /// Default constant.
        #[serde(default)]
        time_function: TimeFunctionSpec,
    },
}

/// An optional effect.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
#[non_exhaustive]
pub enum EffectSpec {
    /// [`ArtificialViscosity`](crate::model::ArtificialViscosity).
    ArtificialViscosity {
        /// `α` \[-\], default 1.
        #[serde(default = "one")]
        alpha: f64,
        /// `β` \[-\], default 0.
        #[serde(default)]
        beta: f64,
    },
    /// [`HourglassControl`](crate::model::HourglassControl).
    Hourglass {
        /// `c_hg` \[-\], default [`crate::model::DEFAULT_HOURGLASS`].
        #[serde(default = "c_hg")]
        coefficient: f64,
    },
    /// [`KelvinVoigtDamping`](crate::model::KelvinVoigtDamping).
    KelvinVoigt {
        /// Retardation time `η` \[s\].
        retardation_time: f64,
    },
    /// [`FollowerPressure`](crate::model::FollowerPressure): `p` \[Pa\] along the current normal on the current area. In a
    /// quasi-static run it is scaled by the load factor like the loads.
    FollowerPressure {
        /// \[Pa\], positive along `+n`.
        pressure: f64,
        /// Named set (default all).
        set: Option<String>,
        /// Or explicit indices.
        particles: Option<Vec<usize>>,
        /// Default constant.
        #[serde(default)]
        time_function: TimeFunctionSpec,
    },
}

fn one() -> f64 {
    1.0
}
fn c_hg() -> f64 {
    crate::model::DEFAULT_HOURGLASS
}

/// Initial velocity field.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
#[non_exhaustive]
pub enum InitialVelocitySpec {
    /// Uniform velocity \[m/s\] on all particles.
    Uniform {
        /// \[m/s\]
        velocity: [f64; 3],
    },
    /// First Euler–Bernoulli clamped-free mode along global x from `x = 0`:
    /// `v = amplitude φ(β x/L) direction`, `φ(s) = cosh s - cos s - σ (sinh s - sin s)`,
    /// `σ = (cosh β + cos β)/(sinh β + sin β)`.
    CantileverMode {
        /// Beam length `L` \[m\].
        length: f64,
        /// Mode constant `β` \[-\] (1.8751041 for the first mode).
        beta: f64,
        /// Velocity scale \[m/s\].
        amplitude: f64,
        /// Direction of the velocity.
        direction: [f64; 3],
    },
}

/// What a probe measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum ProbeQuantity {
    /// `x - X` \[m\] (default).
    #[default]
    Displacement,
    /// `x` \[m\].
    Position,
    /// `|x - p|` \[m\] to the probe's `point` (component ignored).
    DistanceTo,
    /// The displacement \[m\] conjugate to a point load at the probe's particle
    /// ([`Simulation::point_load_displacement`](crate::solve::Simulation::point_load_displacement)):
    /// under consistent point loads (the default) the interpolant `u_h(X_i) = Σ_s W_s u_s`
    /// at its reference position, under nodal ones its own `x − X`. The quantity a
    /// point-load benchmark compares (docs/theory.md §7); each read rebuilds the weights.
    PointDisplacement,
}

/// A scalar read from one particle.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeSpec {
    /// Name (CSV column, expectations refer to it).
    pub name: String,
    /// Particle index.
    pub particle: Option<usize>,
    /// Or the middle entry (`indices[len/2]`) of a named set.
    pub set: Option<String>,
    /// Or the particle nearest to a reference point \[m\].
    pub nearest: Option<[f64; 3]>,
    /// Quantity, default displacement.
    #[serde(default)]
    pub quantity: ProbeQuantity,
    /// `"x"`, `"y"`, `"z"` or `"norm"` (default `"z"`).
    #[serde(default = "z")]
    pub component: String,
    /// `distance_to`: the point \[m\].
    pub point: Option<[f64; 3]>,
    /// Scale applied to the value (e.g. -1, or D/(q a⁴)), default 1.
    #[serde(default = "one")]
    pub scale: f64,
}

fn z() -> String {
    "z".into()
}

/// Output requests (used by the `shellsph` runner).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Dynamic runs: a VTU frame every this many steps (0: first and last only). Default 0.
    #[serde(default)]
    pub vtu_every: u64,
    /// Quasi-static runs: a VTU frame per converged load level. Default true.
    #[serde(default = "yes")]
    pub vtu_per_level: bool,
    /// Dynamic runs: probes recorded every this many steps. Default 1.
    #[serde(default = "one_u")]
    pub probe_every: u64,
}

fn yes() -> bool {
    true
}
fn one_u() -> u64 {
    1
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            vtu_every: 0,
            vtu_per_level: true,
            probe_every: 1,
        }
    }
}

/// Run control.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
#[non_exhaustive]
pub enum RunSpec {
    /// Explicit dynamics up to `end_time` \[s\].
    Dynamic {
        /// \[s\]
        end_time: f64,
    },
    /// FIRE / dynamic relaxation through the load factors `levels`; the other fields
    /// override [`QuasiStaticParams`](crate::solve::QuasiStaticParams) defaults.
    QuasiStatic {
        /// Load factors, in order.
        levels: Vec<f64>,
        /// Relative residual, default 1e-5.
        tolerance: Option<f64>,
        /// Kinetic/strain energy at convergence, default 1e-8.
        kinetic_tolerance: Option<f64>,
        /// Step budget per level, default 2e6.
        max_steps_per_level: Option<u64>,
        /// Steps between checks, default 50.
        check_interval: Option<u64>,
        /// `"fire"` (default), `"kinetic"` or `"viscous"`.
        relaxation: Option<String>,
        /// Viscous relaxation coefficient \[1/s\].
        viscous_coefficient: Option<f64>,
        /// Balance rotary inertia, default true.
        balance_rotary_inertia: Option<bool>,
        /// FIRE largest step / critical, default 0.9.
        max_time_step_factor: Option<f64>,
    },
}

/// How an expectation reduces a probe's record to one number.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Measure {
    /// The value (at `at_load_factor`, or at the end of the run).
    #[default]
    Value,
    /// Frequency \[Hz\] from the first two zero crossings of the record (half a period).
    Frequency,
}

/// An expected value (comparison only).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExpectSpec {
    /// Probe name.
    pub probe: String,
    /// Quasi-static: the load level; absent = end of run.
    pub at_load_factor: Option<f64>,
    /// Reduction, default value.
    #[serde(default)]
    pub measure: Measure,
    /// Reference value.
    pub reference: f64,
    /// Tolerance: relative `|m - r|/|r|` unless `absolute`.
    pub tolerance: f64,
    /// Absolute tolerance, default false.
    #[serde(default)]
    pub absolute: bool,
    /// Where the reference comes from.
    #[serde(default)]
    pub source: String,
}
