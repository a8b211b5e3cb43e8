#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

// The layers, lowest first. A module imports only from its own layer and the layers
// before it in this list (its tests may use anything); `tests/layers.rs` checks it.
//
//   error, parallel  the typed error and the serial/parallel loop helpers: usable by all
//   sph              kernels, CSPM gradient correction, neighbour search, cuts
//   shell            local frames, shell kinematics, the constitutive law, force passes
//   model            particle geometry, loads, constraints, effects, follower pressure
//   solve            simulation state, time integration, builder, quasi-static solver
//   output           VTU/PVD, CSV, SVG pictures, probes
//   scene            scene files (feature `serde`): schema, build, run, expectations
pub mod error;
pub mod model;
pub mod output;
pub(crate) mod parallel;
#[cfg(feature = "serde")]
pub mod scene;
pub mod shell;
pub mod solve;
pub mod sph;

pub use error::{Result, ShellError};
pub use parallel::Parallelism;

/// The names most programs need.
pub mod prelude {
    pub use crate::error::{Result, ShellError};
    pub use crate::model::{
        ArtificialViscosity, Constraint, ConstraintFrame, Dofs, Effect, FollowerPressure,
        HourglassControl, KelvinVoigtDamping, LinkedTranslation, Load, ParticleCloud, ParticleSet,
        PrescribedMotion, TimeFunction,
    };
    pub use crate::parallel::Parallelism;
    pub use crate::shell::{ForceForm, Kinematics, SaintVenantKirchhoff};
    pub use crate::solve::{Simulation, SimulationBuilder, SolverParams};
    pub use crate::sph::KernelKind;
    pub use nalgebra::Vector3;
}
