//! Layer 4, solving: the solver parameters, the evolving state, explicit central-difference
//! time integration with its stable time step, the simulation, its builder and the
//! quasi-static solvers (dynamic relaxation; Newton–Raphson and arc length with the exact
//! tangent).

mod builder;
mod checkpoint;
mod decomposition;
#[cfg(feature = "mpi")]
mod distributed;
mod energy;
mod integrator;
mod newton;
mod observer;
mod params;
mod quasistatic;
mod simulation;
mod solid_static;
mod state;

pub use crate::parallel::Parallelism;
pub use builder::{SimulationBuilder, Thickness};
pub use checkpoint::{CHECKPOINT_FORMAT, Checkpoint};
pub use decomposition::Decomposition;
#[cfg(feature = "mpi")]
#[cfg_attr(docsrs, doc(cfg(feature = "mpi")))]
pub use distributed::DistributedSimulation;
pub use energy::{
    DEFAULT_ENERGY_TOLERANCE, DEFAULT_STABILISATION_TOLERANCE, ENERGY_CHECK_INTERVAL, EnergyBalance,
};
pub use integrator::{
    balanced_rotary_scaling, critical_time_step, tangential_mass_scaling, time_step_bounds,
};
pub use newton::{
    ArcLengthParams, ArcLengthPoint, Implicit, ImplicitCost, LinearSolver, ModalParams, Mode,
    Modes, NewtonParams, follow, natural_modes,
};
pub use observer::{Event, Flow, keep_going};
pub use params::{BoundarySymmetry, DEFAULT_SHEAR_STABILISATION, SolverParams};
pub use quasistatic::{
    FireParams, LoadPathPoint, QuasiStaticParams, Relaxation, StaticSolver, solve,
};
pub use simulation::{CRITICAL_STEP_MARGIN, Simulation};
pub use solid_static::{SolidNewton, SolidNewtonParams, SolidNewtonReport};
pub use state::State;
pub(crate) use state::Work;
