//! Meshless shell-based SPH for thin and thick shells — plates, panels, cylinders,
//! domes — under large deformation.
//!
//! One layer of particles on the mid-surface, five degrees of freedom per particle (three
//! translations, two rotations of the director), Reissner–Mindlin kinematics with
//! transverse shear, a Total Lagrangian formulation with corrected kernel gradients
//! computed once ([`sph::GradientCorrection::Adaptive`]: CSPM next to constraints, second
//! order elsewhere), explicit central-difference time integration ([`solve::Simulation`]),
//! and dynamic relaxation or Newton / arc length for quasi-static answers
//! ([`solve::solve`], [`solve::StaticSolver`]).
//!
//! # A first program
//!
//! A clamped square plate under uniform pressure, solved quasi-statically and written for
//! ParaView (`examples/clamped_plate_paraview.rs` is the same program):
//!
//! ```no_run
//! use shellsph::prelude::*;
//!
//! let plate = shellsph::model::rectangle(1.0, 1.0, 20, 20)?;
//! let mut sim = SimulationBuilder::new()
//!     .particles(plate)
//!     .thickness(0.01)
//!     .material(
//!         SaintVenantKirchhoff::builder()
//!             .youngs_modulus(2.1e11)
//!             .poisson_ratio(0.3)
//!             .density(7850.0)
//!             .build()?,
//!     )
//!     .constraint(Constraint::clamped("boundary")) // a set of the plate, by name
//!     .load(Load::DeadPressure {
//!         pressure: -2.0e4,
//!         particles: Particles::All,
//!         time_function: TimeFunction::Constant,
//!     })
//!     .build()?;
//! let mut out = SeriesWriter::new("out/clamped_plate", "plate")?;
//! for level in [0.25, 0.5, 1.0] {
//!     solve(&mut sim, &[level], &QuasiStaticParams::new(), keep_going)?;
//!     out.write_at(level, &sim)?; // displacement, N, M, Q, von Mises on the surface
//! }
//! # Ok::<(), shellsph::ShellError>(())
//! ```
//!
//! # Layers
//!
//! Lowest first; each imports only from itself and the layers before it:
//!
//! | module | holds |
//! |---|---|
//! | [`error`], [`Parallelism`] | the typed error; serial or parallel loops |
//! | [`sph`] | kernels, CSPM gradient correction, neighbour search, cuts |
//! | [`shell`] | local frames, kinematics, the constitutive law, force passes |
//! | [`model`] | particle geometry and mesh input, loads, constraints, effects |
//! | [`solid`] | a 3-D continuum Total-Lagrangian SPH solid on the same layers |
//! | [`solve`] | parameters, state, integrator, builder, quasi-static solver |
//! | [`output`] | shell result fields, VTU/PVD series, CSV, probes, SVG pictures |
//! | `scene` | TOML scene files (feature `serde`) |
//!
//! [`prelude`] has the names most programs need; [`nalgebra`] is re-exported.
//!
//! # Features
//!
//! All off by default and additive: `rayon` (parallel gather loops, bit-identical to
//! serial; without it [`Parallelism::Rayon`] is rejected by
//! [`SolverParams::validate`](solve::SolverParams::validate)), `obj` (Wavefront OBJ
//! meshes), `stl` and `gmsh` (mesh input), `tracing` (debug events), `serde` (scene
//! files; serde on [`SolverParams`](solve::SolverParams), the material, [`model::Particles`],
//! loads, constraints and checkpoints), `plot` (SVG pictures), `bench-internals` (the
//! solver's passes as methods, for benchmarks only), `full` (all of these), and `mpi` (the
//! explicit step distributed over MPI ranks, `solve::DistributedSimulation`; needs an
//! MPI implementation and libclang on the system, so it is not in `full`).
//!
//! # Documents
//!
//! The repository's `docs/` folder holds the theory as implemented (`docs/theory.md`), the
//! validation against published benchmarks (`docs/validation.md`), accuracy against cost
//! (`docs/accuracy.md`), performance, geometry input and the scene file format.
#![cfg_attr(docsrs, feature(doc_cfg))]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

// The layers, lowest first. A module imports only from its own layer and the layers
// before it in this list (its tests may use anything); `tests/layers.rs` checks it.
//
//   error, parallel  the typed error and the serial/parallel loop helpers: usable by all
//   sph              kernels, CSPM gradient correction, neighbour search, cuts
//   shell            local frames, shell kinematics, the constitutive law, force passes
//   model            particle geometry, loads, constraints, effects, follower pressure
//   solid            the 3-D continuum Total-Lagrangian SPH solid (the shell's reference)
//   solve            simulation state, time integration, builder, quasi-static solver
//   output           VTU/PVD, CSV, SVG pictures, probes
//   scene            scene files (feature `serde`): schema, build, run, expectations
/// A `tracing` event at debug level with the feature `tracing`; nothing otherwise.
macro_rules! trace_event {
    ($($t:tt)*) => {
        #[cfg(feature = "tracing")]
        {
            tracing::debug!($($t)*);
        }
    };
}

pub mod error;
pub mod model;
pub mod output;
pub(crate) mod parallel;
#[cfg(feature = "serde")]
#[cfg_attr(docsrs, doc(cfg(feature = "serde")))]
pub mod scene;
pub mod shell;
pub mod solid;
pub mod solve;
pub mod sph;

pub use error::{Result, ShellError};
/// The linear-algebra crate of the API (vectors, matrices, quaternions), re-exported so
/// that user code uses the same version.
pub use nalgebra;
pub use parallel::{HaloExchange, Parallelism};

/// The names most programs need.
pub mod prelude {
    pub use crate::error::{Result, ShellError};
    pub use crate::model::{
        ArtificialViscosity, Constraint, ConstraintFrame, Dofs, Effect, FollowerPressure,
        HourglassControl, KelvinVoigtDamping, LinkedTranslation, Load, ParticleCloud, ParticleSet,
        Particles, PrescribedMotion, TimeFunction,
    };
    pub use crate::output::{SeriesWriter, ShellFields};
    pub use crate::parallel::Parallelism;
    pub use crate::shell::{Kinematics, MaterialBuilder, SaintVenantKirchhoff};
    pub use crate::solve::{
        BoundarySymmetry, Event, Flow, LoadPathPoint, QuasiStaticParams, Simulation,
        SimulationBuilder, SolverParams, keep_going, solve,
    };
    pub use crate::sph::{GradientCorrection, KernelKind};
    pub use nalgebra::{Point3, UnitQuaternion, Vector3};
}
