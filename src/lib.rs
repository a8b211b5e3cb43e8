#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

// Layers, lowest first; each module imports only from those above it in this list.
pub mod error;
pub mod frame;
pub mod kernel;
pub mod correction;
pub mod neighbours;
pub mod geometry;
pub mod kinematics;
pub mod material;
pub mod parallel;
pub mod forces;
pub mod effects;
pub mod loads;
pub mod constraints;
pub mod integrator;
pub mod simulation;
pub mod builder;
pub mod quasistatic;
pub mod cases;
pub mod io;

pub use error::{Result, ShellError};

/// The names most programs need.
pub mod prelude {
    pub use crate::builder::SimulationBuilder;
    pub use crate::constraints::{Constraint, ConstraintFrame, Dofs, LinkedTranslation, PrescribedMotion};
    pub use crate::effects::{ArtificialViscosity, Effect, HourglassControl};
    pub use crate::error::{Result, ShellError};
    pub use crate::forces::ForceForm;
    pub use crate::geometry::{ParticleCloud, ParticleSet};
    pub use crate::kernel::KernelKind;
    pub use crate::loads::{Load, TimeFunction};
    pub use crate::material::SaintVenantKirchhoff;
    pub use crate::parallel::Parallelism;
    pub use crate::simulation::{Simulation, SolverParams};
    pub use nalgebra::Vector3;
}
