//! Layer 6, scene files (feature `serde`): a TOML description of everything the
//! [`SimulationBuilder`](crate::solve::SimulationBuilder) can do, plus output requests, run control and optional expected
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
//! let report = scene.run(&mut sim, shellsph::solve::keep_going)?;
//! assert!(report.steps > 0);
//! # }
//! # Ok::<(), shellsph::ShellError>(())
//! ```
//!
//! Expected values (`[[expect]]`) are only ever compared against after the run; they never
//! enter the model.

mod build;
mod expect;
mod limits;
mod run;
mod schema;

pub use expect::ExpectCheck;
pub use limits::{
    LimitsSpec, MAX_MESSAGE, MAX_SCENE_FILE_BYTES, bounded, probe_file_stem, valid_file_stem,
};
pub use run::{MAX_KEPT_RECORDS, ProbeSeries, RunReport, probe_csv_stem};
pub use schema::{
    ConstraintKind, ConstraintSpec, EffectSpec, ExpectSpec, FrameSpec, GeometrySpec,
    InitialVelocitySpec, LinkedSpec, LoadSpec, MaterialSpec, Measure, MotionSpec, OutputSpec,
    ProbeQuantity, ProbeSpec, RunSpec, Scene, SolverSpec, TimeFunctionSpec,
};
