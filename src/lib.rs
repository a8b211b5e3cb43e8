#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

// Layers, lowest first; each module imports only from those above it in this list.
pub mod builder;
pub mod cases;
pub mod constraints;
pub mod correction;
pub mod cut;
pub mod effects;
pub mod error;
pub mod forces;
pub mod frame;
pub mod geometry;
pub mod integrator;
pub mod io;
pub mod kernel;
pub mod kinematics;
pub mod loads;
pub mod material;
pub mod neighbours;
pub mod newton;
pub mod parallel;
pub mod pressure;
pub mod probes;
pub mod quasistatic;
#[cfg(feature = "serde")]
pub mod scene;
pub mod simulation;

pub use error::{Result, ShellError};

/// The names most programs need.
pub mod prelude {
    pub use crate::builder::SimulationBuilder;
    pub use crate::constraints::{
        Constraint, ConstraintFrame, Dofs, LinkedTranslation, PrescribedMotion,
    };
    pub use crate::effects::{ArtificialViscosity, Effect, HourglassControl, KelvinVoigtDamping};
    pub use crate::error::{Result, ShellError};
    pub use crate::forces::ForceForm;
    pub use crate::geometry::{ParticleCloud, ParticleSet};
    pub use crate::kernel::KernelKind;
    pub use crate::loads::{Load, TimeFunction};
    pub use crate::material::{Kinematics, SaintVenantKirchhoff};
    pub use crate::parallel::Parallelism;
    pub use crate::pressure::FollowerPressure;
    pub use crate::simulation::{Simulation, SolverParams};
    pub use nalgebra::Vector3;
}
