//! Scene files (feature `serde`): a TOML description of everything the
//! [`SimulationBuilder`] can do, plus output requests, run control and optional expected
//! values for comparison. The format is documented field by field in `docs/scenes.md`.
//!
//! ```
//! # #[cfg(feature = "serde")] {
//! let scene = shellsph::scene::Scene::from_toml_str(r#"
//! name = "tiny"
//! thickness = 0.1
//! [geometry]
//! kind = "rectangle"
//! lx = 1.0
//! ly = 0.2
//! spacing = 0.1
//! [material]
//! youngs_modulus = 1.2e6
//! poisson_ratio = 0.0
//! density = 1.0
//! [[constraint]]
//! kind = "clamped"
//! set = "edge_x0"
//! [run]
//! kind = "dynamic"
//! end_time = 1e-3
//! "#, "tiny.toml")?;
//! let mut sim = scene.build()?;
//! let report = scene.run(&mut sim, |_, _| Ok(()))?;
//! assert!(report.steps > 0);
//! # }
//! # Ok::<(), shellsph::ShellError>(())
//! ```
//!
//! Expected values (`[[expect]]`) are only ever compared against after the run; they never
//! enter the model.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Vector3};
use serde::Deserialize;

use crate::builder::SimulationBuilder;
use crate::constraints::{Constraint, ConstraintFrame, Dofs, LinkedTranslation, PrescribedMotion};
use crate::correction::GradientCorrection;
use crate::effects::{ArtificialViscosity, HourglassControl, KelvinVoigtDamping};
use crate::error::{Result, ShellError};
use crate::forces::ForceForm;
use crate::geometry::{self, ParticleCloud, ParticleSet};
use crate::kernel::KernelKind;
use crate::loads::{Load, TimeFunction};
use crate::material::{Kinematics, SaintVenantKirchhoff};
use crate::pressure::FollowerPressure;
use crate::quasistatic::{LoadPathPoint, QuasiStaticParams, Relaxation, solve};
use crate::simulation::{Simulation, SolverParams};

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
    /// Numerical parameters (every field optional, defaults of [`SolverParams`]).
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
    /// Directory of the scene file (relative mesh paths are resolved against it).
    #[serde(skip)]
    pub base_dir: Option<PathBuf>,
}

/// The particle generator.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum GeometrySpec {
    /// Flat `lx × ly` rectangle in the xy plane, corner at the origin
    /// ([`geometry::rectangle`]); either `nx`, `ny` intervals or a `spacing` \[m\].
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
    /// Cylindrical panel ([`geometry::cylindrical_panel`]), angles in radians.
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
    /// Closed cylinder ([`geometry::cylinder()`]).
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
    /// ([`geometry::spherical_zone`] / [`geometry::spherical_sector_uniform`]).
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
    /// Flat annulus or sector ([`geometry::annulus()`] / [`geometry::annulus_uniform`]).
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
    /// Pre-twisted strip ([`geometry::twisted_strip`]).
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
    /// Triangle mesh given inline ([`geometry::from_triangles`]).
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

/// Material constants.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Young's modulus `E` \[Pa\].
    pub youngs_modulus: f64,
    /// Poisson's ratio `ν` \[-\].
    pub poisson_ratio: f64,
    /// Density `ρ` \[kg/m³\].
    pub density: f64,
}

/// Solver parameters; every absent field keeps the [`SolverParams`] default.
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
    /// `"symmetric"` (default) or `"collocation"`.
    pub force_form: Option<String>,
    /// Kernel-gradient correction: `"cspm"` (default) or `"quadratic"` (second order).
    pub gradient: Option<String>,
    /// Rotary-inertia scale `α ≥ 1`, default 1.
    pub rotary_inertia_scaling: Option<f64>,
    /// Time step / critical estimate, default 0.5.
    pub time_step_safety: Option<f64>,
    /// Largest CSPM condition number, default 1e3.
    pub max_condition: Option<f64>,
    /// Stabilisation coefficient `c_hg` \[-\] (`SolverParams::hourglass`), default
    /// [`crate::effects::DEFAULT_HOURGLASS`]; 0 switches it off. An `[[effect]]` of kind
    /// `"hourglass"` replaces it.
    pub hourglass: Option<f64>,
    /// Mass-proportional damping `c` \[1/s\], default 0.
    pub damping: Option<f64>,
    /// Fixed time step \[s\] (checked against the critical estimate).
    pub time_step: Option<f64>,
    /// Use rayon's thread pool (feature `rayon`), default false.
    #[serde(default)]
    pub parallel: bool,
}

/// What a constraint fixes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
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

/// A load: every [`Load`] variant.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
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
pub enum EffectSpec {
    /// [`ArtificialViscosity`].
    ArtificialViscosity {
        /// `α` \[-\], default 1.
        #[serde(default = "one")]
        alpha: f64,
        /// `β` \[-\], default 0.
        #[serde(default)]
        beta: f64,
    },
    /// [`HourglassControl`].
    Hourglass {
        /// `c_hg` \[-\], default 0.03.
        #[serde(default = "c_hg")]
        coefficient: f64,
    },
    /// [`KelvinVoigtDamping`].
    KelvinVoigt {
        /// Retardation time `η` \[s\].
        retardation_time: f64,
    },
    /// [`FollowerPressure`]: `p` \[Pa\] along the current normal on the current area. In a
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
    0.03
}

/// Initial velocity field.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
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
pub enum ProbeQuantity {
    /// `x - X` \[m\] (default).
    #[default]
    Displacement,
    /// `x` \[m\].
    Position,
    /// `|x - p|` \[m\] to the probe's `point` (component ignored).
    DistanceTo,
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
pub enum RunSpec {
    /// Explicit dynamics up to `end_time` \[s\].
    Dynamic {
        /// \[s\]
        end_time: f64,
    },
    /// FIRE / dynamic relaxation through the load factors `levels`; the other fields
    /// override [`QuasiStaticParams`] defaults.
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

/// Something the run reports to its observer.
#[derive(Debug, Clone)]
pub enum RunEvent {
    /// A dynamic step was taken.
    Step,
    /// A quasi-static load level converged.
    Level(LoadPathPoint),
}

/// Recorded values of one probe.
#[derive(Debug, Clone, Default)]
pub struct ProbeSeries {
    /// Probe name.
    pub name: String,
    /// Particle read.
    pub particle: usize,
    /// Times \[s\].
    pub time: Vec<f64>,
    /// Load factors (quasi-static) or the time-function-free value 1 (dynamic).
    pub load_factor: Vec<f64>,
    /// Values.
    pub value: Vec<f64>,
}

/// Outcome of one `[[expect]]`.
#[derive(Debug, Clone)]
pub struct ExpectCheck {
    /// Probe name.
    pub probe: String,
    /// Where it was read (`"P=0.5"`, `"end"`, `"frequency"`).
    pub at: String,
    /// Reference.
    pub reference: f64,
    /// Measured.
    pub measured: f64,
    /// Error (relative or absolute, as specified).
    pub error: f64,
    /// Tolerance.
    pub tolerance: f64,
    /// Whether `error ≤ tolerance`.
    pub passed: bool,
    /// Source of the reference.
    pub source: String,
}

/// What [`Scene::run`] returns.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// Probe records.
    pub probes: Vec<ProbeSeries>,
    /// Quasi-static load path (empty for dynamic runs).
    pub path: Vec<LoadPathPoint>,
    /// Expectation outcomes.
    pub checks: Vec<ExpectCheck>,
    /// Steps taken.
    pub steps: u64,
    /// Wall time of the run \[s\] (set-up excluded).
    pub wall_s: f64,
}

fn line_of(src: &str, offset: usize) -> usize {
    src[..offset.min(src.len())]
        .bytes()
        .filter(|&b| b == b'\n')
        .count()
        + 1
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

fn choose(
    a: Option<usize>,
    b: Option<usize>,
    spacing: Option<f64>,
) -> Result<Option<(usize, usize)>> {
    match (a, b, spacing) {
        (Some(a), Some(b), None) => Ok(Some((a, b))),
        (None, None, Some(_)) => Ok(None),
        _ => Err(ShellError::InvalidParameter {
            name: "geometry",
            value: f64::NAN,
            reason: "give either both interval counts or a spacing, not both",
        }),
    }
}

impl Scene {
    /// Parse a scene from TOML; `path` only names the source in errors. A syntax or
    /// schema error becomes [`ShellError::Parse`] with the 1-based line of the offending
    /// field.
    pub fn from_toml_str(src: &str, path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let mut s: Scene = toml::from_str(src).map_err(|e| ShellError::Parse {
            path: path.display().to_string(),
            line: e.span().map(|r| line_of(src, r.start)).unwrap_or(0),
            message: e.message().to_string(),
        })?;
        s.base_dir = path.parent().map(Path::to_path_buf);
        Ok(s)
    }

    /// Read and parse a scene file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let src = std::fs::read_to_string(path).map_err(|e| ShellError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_toml_str(&src, path)
    }

    /// The particle cloud of `[geometry]`.
    pub fn cloud(&self) -> Result<ParticleCloud> {
        use GeometrySpec as G;
        Ok(match &self.geometry {
            G::Rectangle {
                lx,
                ly,
                nx,
                ny,
                spacing,
            } => match choose(*nx, *ny, *spacing)? {
                Some((a, b)) => geometry::rectangle(*lx, *ly, a, b)?,
                None => geometry::rectangle_with_spacing(*lx, *ly, spacing.unwrap_or(f64::NAN))?,
            },
            G::CylindricalPanel {
                radius,
                length,
                theta0,
                theta1,
                n_axial,
                n_arc,
                spacing,
            } => match choose(*n_axial, *n_arc, *spacing)? {
                Some((a, b)) => {
                    geometry::cylindrical_panel(*radius, *length, *theta0, *theta1, a, b)?
                }
                None => geometry::cylindrical_panel_with_spacing(
                    *radius,
                    *length,
                    *theta0,
                    *theta1,
                    spacing.unwrap_or(f64::NAN),
                )?,
            },
            G::Cylinder {
                radius,
                length,
                n_axial,
                n_circ,
            } => geometry::cylinder(*radius, *length, *n_axial, *n_circ)?,
            G::SphericalZone {
                radius,
                phi0,
                phi1,
                lon0,
                lon1,
                n_lat,
                n_lon,
                spacing,
            } => match choose(*n_lat, *n_lon, *spacing)? {
                Some((a, b)) => {
                    geometry::spherical_zone(*radius, *phi0, *phi1, *lon0, *lon1, a, b)?
                }
                None => geometry::spherical_sector_uniform(
                    *radius,
                    *phi0,
                    *phi1,
                    *lon0,
                    *lon1,
                    spacing.unwrap_or(f64::NAN),
                )?,
            },
            G::Annulus {
                r0,
                r1,
                angle0,
                angle1,
                n_radial,
                n_angle,
                spacing,
            } => match choose(*n_radial, *n_angle, *spacing)? {
                Some((a, b)) => geometry::annulus(*r0, *r1, *angle0, *angle1, a, b)?,
                None => geometry::annulus_uniform(
                    *r0,
                    *r1,
                    *angle0,
                    *angle1,
                    spacing.unwrap_or(f64::NAN),
                )?,
            },
            G::TwistedStrip {
                length,
                width,
                twist,
                n_len,
                n_width,
                spacing,
            } => match choose(*n_len, *n_width, *spacing)? {
                Some((a, b)) => geometry::twisted_strip(*length, *width, *twist, a, b)?,
                None => geometry::twisted_strip_with_spacing(
                    *length,
                    *width,
                    *twist,
                    spacing.unwrap_or(f64::NAN),
                )?,
            },
            G::Mesh {
                vertices,
                triangles,
            } => geometry::from_triangles(vertices, triangles)?,
            G::Obj { path } => {
                let p = match &self.base_dir {
                    Some(d) if path.is_relative() => d.join(path),
                    _ => path.clone(),
                };
                read_obj(&p)?
            }
        })
    }

    /// The [`SolverParams`] of `[solver]`.
    pub fn solver_params(&self) -> Result<SolverParams> {
        let s = &self.solver;
        let mut p = SolverParams::new();
        let word = |name: &'static str| ShellError::InvalidParameter {
            name,
            value: f64::NAN,
            reason: "unknown name",
        };
        if let Some(k) = &s.kernel {
            p.kernel = match k.as_str() {
                "wendland_c2" => KernelKind::WendlandC2,
                "cubic_spline" => KernelKind::CubicSpline,
                _ => return Err(word("kernel (wendland_c2 | cubic_spline)")),
            };
        }
        if let Some(f) = &s.force_form {
            p.force_form = match f.as_str() {
                "symmetric" => ForceForm::Symmetric,
                "collocation" => ForceForm::Collocation,
                _ => return Err(word("force_form (symmetric | collocation)")),
            };
        }
        if let Some(k) = &s.kinematics {
            p.kinematics = match k.as_str() {
                "finite" => Kinematics::Finite,
                "linear" => Kinematics::Linear,
                _ => return Err(word("kinematics (finite | linear)")),
            };
        }
        if let Some(g) = &s.gradient {
            p.gradient = match g.as_str() {
                "quadratic" => GradientCorrection::Quadratic,
                "cspm" => GradientCorrection::Cspm,
                _ => return Err(word("gradient (quadratic | cspm)")),
            };
        }
        if let Some(v) = s.h_over_dp {
            p.h_over_dp = v;
        }
        if let Some(v) = s.hourglass {
            p.hourglass = v;
        }
        if let Some(v) = s.gauss_points {
            p.gauss_points = v;
        }
        if let Some(v) = s.rotary_inertia_scaling {
            p.rotary_inertia_scaling = v;
        }
        if let Some(v) = s.time_step_safety {
            p.time_step_safety = v;
        }
        if let Some(v) = s.max_condition {
            p.max_condition = v;
        }
        if let Some(v) = s.damping {
            p.damping = v;
        }
        if s.parallel {
            #[cfg(feature = "rayon")]
            {
                p.parallelism = crate::parallel::Parallelism::Rayon;
            }
            #[cfg(not(feature = "rayon"))]
            return Err(ShellError::InvalidParameter {
                name: "parallel",
                value: 1.0,
                reason: "needs the `rayon` feature",
            });
        }
        Ok(p)
    }

    /// The [`QuasiStaticParams`] of a quasi-static `[run]` (defaults otherwise).
    pub fn quasi_static_params(&self) -> Result<QuasiStaticParams> {
        let mut q = QuasiStaticParams::new();
        if let RunSpec::QuasiStatic {
            tolerance,
            kinetic_tolerance,
            max_steps_per_level,
            check_interval,
            relaxation,
            viscous_coefficient,
            balance_rotary_inertia,
            max_time_step_factor,
            ..
        } = &self.run
        {
            if let Some(v) = tolerance {
                q.tolerance = *v;
            }
            if let Some(v) = kinetic_tolerance {
                q.kinetic_tolerance = *v;
            }
            if let Some(v) = max_steps_per_level {
                q.max_steps_per_level = *v;
            }
            if let Some(v) = check_interval {
                q.check_interval = *v;
            }
            if let Some(v) = balance_rotary_inertia {
                q.balance_rotary_inertia = *v;
            }
            if let Some(v) = max_time_step_factor {
                q.max_time_step_factor = *v;
            }
            if let Some(r) = relaxation {
                q.relaxation = match r.as_str() {
                    "fire" => Relaxation::Fire,
                    "kinetic" => Relaxation::Kinetic,
                    "viscous" => Relaxation::Viscous {
                        coefficient: viscous_coefficient.unwrap_or(f64::NAN),
                    },
                    _ => {
                        return Err(ShellError::InvalidParameter {
                            name: "relaxation (fire | kinetic | viscous)",
                            value: f64::NAN,
                            reason: "unknown name",
                        });
                    }
                };
            }
        }
        Ok(q)
    }

    /// Build the simulation (geometry, constraints, loads, effects, initial velocity).
    pub fn build(&self) -> Result<Simulation> {
        let cloud = self.cloud()?;
        let sel = |set: &Option<String>,
                   parts: &Option<Vec<usize>>,
                   what: &'static str|
         -> Result<Vec<usize>> {
            let mut ids = Vec::new();
            if let Some(s) = set {
                ids.extend_from_slice(cloud.indices(s)?);
            }
            if let Some(p) = parts {
                ids.extend_from_slice(p);
            }
            if set.is_none() && parts.is_none() {
                return Err(ShellError::InvalidParameter {
                    name: what,
                    value: f64::NAN,
                    reason: "needs `set` or `particles`",
                });
            }
            Ok(ids)
        };
        let m = &self.material;
        let mut b = SimulationBuilder::new()
            .params(self.solver_params()?)
            .particles(cloud.clone())
            .thickness(self.thickness)
            .material(SaintVenantKirchhoff::new(
                m.youngs_modulus,
                m.poisson_ratio,
                m.density,
            )?);
        if let Some(dt) = self.solver.time_step {
            b = b.time_step(dt);
        }
        for c in &self.constraint {
            b = b.constraint(constraint(
                c,
                sel(&c.set, &c.particles, "constraint")?,
                &cloud.normals,
            )?);
        }
        for l in &self.linked_translation {
            b = b.linked_translation(LinkedTranslation {
                particles: sel(&l.set, &l.particles, "linked_translation")?,
                direction: v3(l.direction),
            });
        }
        for e in &self.effect {
            b = match e {
                EffectSpec::FollowerPressure {
                    pressure,
                    set,
                    particles,
                    time_function,
                } => {
                    let ids = if set.is_none() && particles.is_none() {
                        None
                    } else {
                        Some(sel(set, particles, "follower_pressure")?)
                    };
                    b.effect(FollowerPressure::new(
                        *pressure,
                        ids,
                        time_function.to_time_function()?,
                    )?)
                }
                EffectSpec::ArtificialViscosity { alpha, beta } => {
                    b.effect(ArtificialViscosity::new(*alpha, *beta)?)
                }
                EffectSpec::Hourglass { coefficient } => {
                    b.effect(HourglassControl::new(*coefficient)?)
                }
                EffectSpec::KelvinVoigt { retardation_time } => {
                    b.effect(KelvinVoigtDamping::new(*retardation_time)?)
                }
            };
        }
        let one_particle = |p: &Option<usize>, s: &Option<String>| -> Result<usize> {
            match (p, s) {
                (Some(i), None) => Ok(*i),
                (None, Some(s)) => middle(cloud.set(s)?),
                _ => Err(ShellError::InvalidParameter {
                    name: "point load",
                    value: f64::NAN,
                    reason: "needs exactly one of `particle`, `set`",
                }),
            }
        };
        let opt_sel =
            |set: &Option<String>, parts: &Option<Vec<usize>>| -> Result<Option<Vec<usize>>> {
                if set.is_none() && parts.is_none() {
                    Ok(None)
                } else {
                    sel(set, parts, "load").map(Some)
                }
            };
        for l in &self.load {
            let load = match l {
                LoadSpec::PointForce {
                    particle,
                    set,
                    force,
                    time_function,
                } => Load::PointForce {
                    particle: one_particle(particle, set)?,
                    force: v3(*force),
                    time_function: time_function.to_time_function()?,
                },
                LoadSpec::PointMoment {
                    particle,
                    set,
                    moment,
                    time_function,
                } => Load::PointMoment {
                    particle: one_particle(particle, set)?,
                    moment: v3(*moment),
                    time_function: time_function.to_time_function()?,
                },
                LoadSpec::LineForce {
                    set,
                    force_per_length,
                    time_function,
                } => Load::LineForce {
                    set: cloud.set(set)?.clone(),
                    force_per_length: v3(*force_per_length),
                    time_function: time_function.to_time_function()?,
                },
                LoadSpec::LineMoment {
                    set,
                    moment_per_length,
                    time_function,
                } => Load::LineMoment {
                    set: cloud.set(set)?.clone(),
                    moment_per_length: v3(*moment_per_length),
                    time_function: time_function.to_time_function()?,
                },
                LoadSpec::DeadPressure {
                    pressure,
                    set,
                    particles,
                    time_function,
                } => Load::DeadPressure {
                    pressure: *pressure,
                    particles: opt_sel(set, particles)?,
                    time_function: time_function.to_time_function()?,
                },
                LoadSpec::Gravity {
                    acceleration,
                    time_function,
                } => Load::Gravity {
                    acceleration: v3(*acceleration),
                    time_function: time_function.to_time_function()?,
                },
                LoadSpec::SurfaceTraction {
                    traction,
                    set,
                    particles,
                    time_function,
                } => Load::SurfaceTraction {
                    traction: v3(*traction),
                    particles: opt_sel(set, particles)?,
                    time_function: time_function.to_time_function()?,
                },
            };
            b = b.load(load);
        }
        let mut sim = b.build()?;
        match &self.initial_velocity {
            None => {}
            Some(InitialVelocitySpec::Uniform { velocity }) => {
                for i in 0..sim.len() {
                    sim.set_velocity(i, v3(*velocity))?;
                }
            }
            Some(InitialVelocitySpec::CantileverMode {
                length,
                beta,
                amplitude,
                direction,
            }) => {
                let sig = (beta.cosh() + beta.cos()) / (beta.sinh() + beta.sin());
                let dir = v3(*direction);
                for i in 0..sim.len() {
                    let s = beta * sim.reference().position[i].x / length;
                    let phi = (s.cosh() - s.cos()) - sig * (s.sinh() - s.sin());
                    sim.set_velocity(i, dir * (amplitude * phi))?;
                }
            }
        }
        // resolve probes now so that a bad probe fails before a long run
        self.probe_particles(&sim)?;
        Ok(sim)
    }

    /// The particle each probe reads.
    pub fn probe_particles(&self, sim: &Simulation) -> Result<Vec<usize>> {
        self.probe
            .iter()
            .map(|p| {
                let i = match (&p.particle, &p.set, &p.nearest) {
                    (Some(i), None, None) => *i,
                    (None, Some(s), None) => middle(sim.set(s)?)?,
                    (None, None, Some(x)) => {
                        let x = v3(*x);
                        let r = &sim.reference().position;
                        (0..r.len())
                            .min_by(|&a, &b| (r[a] - x).norm().total_cmp(&(r[b] - x).norm()))
                            .unwrap_or(0)
                    }
                    _ => {
                        return Err(ShellError::InvalidParameter {
                            name: "probe",
                            value: f64::NAN,
                            reason: "needs exactly one of `particle`, `set`, `nearest`",
                        });
                    }
                };
                if i >= sim.len() {
                    return Err(ShellError::NoSuchParticle {
                        what: "probe",
                        particle: i,
                        count: sim.len(),
                    });
                }
                if !matches!(p.component.as_str(), "x" | "y" | "z" | "norm") {
                    return Err(ShellError::InvalidParameter {
                        name: "probe component (x | y | z | norm)",
                        value: f64::NAN,
                        reason: "unknown name",
                    });
                }
                if p.quantity == ProbeQuantity::DistanceTo && p.point.is_none() {
                    return Err(ShellError::InvalidParameter {
                        name: "probe point",
                        value: f64::NAN,
                        reason: "distance_to needs `point`",
                    });
                }
                Ok(i)
            })
            .collect()
    }

    /// The current value of probe `k` reading particle `i`.
    pub fn probe_value(&self, sim: &Simulation, k: usize, i: usize) -> f64 {
        let p = &self.probe[k];
        let x = sim.positions()[i];
        let v = match p.quantity {
            ProbeQuantity::Displacement => x - sim.reference().position[i],
            ProbeQuantity::Position => x,
            ProbeQuantity::DistanceTo => {
                return p.scale * (x - v3(p.point.unwrap_or_default())).norm();
            }
        };
        p.scale
            * match p.component.as_str() {
                "x" => v.x,
                "y" => v.y,
                "norm" => v.norm(),
                _ => v.z,
            }
    }

    /// Run the scene on `sim` (from [`Self::build`]): dynamics to `end_time` or the
    /// quasi-static load path, recording the probes (every `probe_every` steps, or per
    /// level) and calling `observer` after each step / level; then compare the
    /// `[[expect]]` entries. An observer error stops the run and is returned.
    pub fn run(
        &self,
        sim: &mut Simulation,
        mut observer: impl FnMut(&Simulation, &RunEvent) -> Result<()>,
    ) -> Result<RunReport> {
        let ids = self.probe_particles(sim)?;
        let mut series: Vec<ProbeSeries> = self
            .probe
            .iter()
            .zip(&ids)
            .map(|(p, &i)| ProbeSeries {
                name: p.name.clone(),
                particle: i,
                ..Default::default()
            })
            .collect();
        let record = |sim: &Simulation, series: &mut [ProbeSeries], lf: f64| {
            for (k, s) in series.iter_mut().enumerate() {
                s.time.push(sim.time());
                s.load_factor.push(lf);
                s.value.push(self.probe_value(sim, k, s.particle));
            }
        };
        let start = std::time::Instant::now();
        let steps0 = sim.steps();
        let mut failure: Option<ShellError> = None;
        let mut path = Vec::new();
        match &self.run {
            RunSpec::Dynamic { end_time } => {
                if !(end_time.is_finite() && *end_time > 0.0) {
                    return Err(ShellError::InvalidParameter {
                        name: "end_time",
                        value: *end_time,
                        reason: "must be finite and > 0",
                    });
                }
                record(sim, &mut series, 1.0);
                let every = self.output.probe_every.max(1);
                sim.run_until(*end_time, |s| {
                    if s.steps() % every == 0 {
                        record(s, &mut series, 1.0);
                    }
                    match observer(s, &RunEvent::Step) {
                        Ok(()) => ControlFlow::Continue(()),
                        Err(e) => {
                            failure = Some(e);
                            ControlFlow::Break(())
                        }
                    }
                })?;
            }
            RunSpec::QuasiStatic { levels, .. } => {
                let q = self.quasi_static_params()?;
                let mut level_done = |s: &Simulation, p: &LoadPathPoint| {
                    record(s, &mut series, p.load_factor);
                    if failure.is_none() {
                        if let Err(e) = observer(s, &RunEvent::Level(p.clone())) {
                            failure = Some(e);
                        }
                    }
                };
                path = solve(sim, levels, &q, &mut level_done)?;
            }
        }
        if let Some(e) = failure {
            return Err(e);
        }
        let checks = self.check(&series)?;
        Ok(RunReport {
            probes: series,
            path,
            checks,
            steps: sim.steps() - steps0,
            wall_s: start.elapsed().as_secs_f64(),
        })
    }

    /// Compare the `[[expect]]` entries with recorded probe series.
    pub fn check(&self, series: &[ProbeSeries]) -> Result<Vec<ExpectCheck>> {
        self.expect
            .iter()
            .map(|e| {
                let s = series.iter().find(|s| s.name == e.probe).ok_or(
                    ShellError::InvalidParameter {
                        name: "expect.probe",
                        value: f64::NAN,
                        reason: "names no probe of the scene",
                    },
                )?;
                let (at, measured) = match (e.measure, e.at_load_factor) {
                    (Measure::Frequency, _) => ("frequency".to_string(), frequency(s)),
                    (Measure::Value, Some(lf)) => {
                        let k = s
                            .load_factor
                            .iter()
                            .position(|&l| (l - lf).abs() <= 1e-12 * lf.abs().max(1.0));
                        (format!("P={lf}"), k.map(|k| s.value[k]).unwrap_or(f64::NAN))
                    }
                    (Measure::Value, None) => (
                        "end".to_string(),
                        s.value.last().copied().unwrap_or(f64::NAN),
                    ),
                };
                let error = if e.absolute {
                    (measured - e.reference).abs()
                } else {
                    (measured - e.reference).abs() / e.reference.abs()
                };
                Ok(ExpectCheck {
                    probe: e.probe.clone(),
                    at,
                    reference: e.reference,
                    measured,
                    error,
                    tolerance: e.tolerance,
                    passed: error <= e.tolerance,
                    source: e.source.clone(),
                })
            })
            .collect()
    }
}

/// Frequency \[Hz\] from the first two sign changes of a record after its first two
/// samples (linear interpolation of each crossing): `f = 1 / (2 (t₂ - t₁))`. NaN if the
/// record crosses zero fewer than twice.
pub fn frequency(s: &ProbeSeries) -> f64 {
    let mut crossings = Vec::new();
    for k in 2..s.value.len() {
        let (prev, w) = (s.value[k - 1], s.value[k]);
        if prev > 0.0 && w <= 0.0 || prev < 0.0 && w >= 0.0 {
            let dt = s.time[k] - s.time[k - 1];
            crossings.push(s.time[k] - dt * w / (w - prev));
            if crossings.len() == 2 {
                return 0.5 / (crossings[1] - crossings[0]);
            }
        }
    }
    f64::NAN
}

fn middle(set: &ParticleSet) -> Result<usize> {
    set.indices
        .get(set.len() / 2)
        .copied()
        .ok_or(ShellError::InvalidParameter {
            name: "set",
            value: 0.0,
            reason: "is empty",
        })
}

fn constraint(c: &ConstraintSpec, ids: Vec<usize>, normals: &[Vector3<f64>]) -> Result<Constraint> {
    let need = |v: Option<[f64; 3]>, name: &'static str| {
        v.map(v3).ok_or(ShellError::InvalidParameter {
            name,
            value: f64::NAN,
            reason: "is required for this constraint kind",
        })
    };
    let mut k = match c.kind {
        ConstraintKind::Clamped => Constraint::clamped(ids),
        ConstraintKind::Pinned => Constraint::pinned(ids),
        ConstraintKind::SimplySupported => Constraint::simply_supported(
            ids,
            need(c.edge, "edge")?,
            c.normal.map(v3).unwrap_or(Vector3::z()),
            c.fix_tangential.unwrap_or([false, false]),
        ),
        ConstraintKind::Symmetry => match c.shell_normal {
            Some(n) => Constraint::symmetry(ids, need(c.plane_normal, "plane_normal")?, v3(n)),
            None => {
                let own = ids
                    .iter()
                    .map(|&i| {
                        normals.get(i).copied().ok_or(ShellError::NoSuchParticle {
                            what: "constraint",
                            particle: i,
                            count: normals.len(),
                        })
                    })
                    .collect::<Result<Vec<_>>>()?;
                Constraint::symmetry_per_particle(ids, need(c.plane_normal, "plane_normal")?, &own)
            }
        },
        ConstraintKind::RigidDiaphragm => {
            Constraint::rigid_diaphragm(ids, need(c.plane_normal, "plane_normal")?)
        }
        ConstraintKind::Custom => {
            let dofs = Dofs {
                translation: c.translation.unwrap_or([false; 3]),
                rotation: c.rotation.unwrap_or([false; 3]),
            };
            let frame = match &c.frame {
                None | Some(FrameSpec::Global) => ConstraintFrame::Global,
                Some(FrameSpec::Fixed { axes }) => {
                    ConstraintFrame::Fixed(Matrix3::from_columns(&[
                        v3(axes[0]),
                        v3(axes[1]),
                        v3(axes[2]),
                    ]))
                }
                Some(FrameSpec::Cylindrical { origin, axis }) => ConstraintFrame::Cylindrical {
                    origin: v3(*origin),
                    axis: v3(*axis),
                },
            };
            Constraint::new(ids, dofs).in_frame(frame)
        }
    };
    if let Some(m) = &c.motion {
        k = k.with_motion(PrescribedMotion {
            direction: v3(m.direction),
            speed: m.speed,
            rotational: m.rotational,
            time_function: m.time_function.to_time_function()?,
        });
    }
    Ok(k)
}

#[cfg(feature = "obj")]
fn read_obj(p: &Path) -> Result<ParticleCloud> {
    geometry::read_obj(p)
}

#[cfg(not(feature = "obj"))]
fn read_obj(p: &Path) -> Result<ParticleCloud> {
    Err(ShellError::Io {
        path: p.display().to_string(),
        message: "reading OBJ meshes needs the `obj` feature".into(),
    })
}
