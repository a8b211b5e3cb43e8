//! Typed errors for everything a user can get wrong.
//!
//! Every fallible public function returns [`Result<T>`]. The library never panics on
//! user input and never lets a NaN through silently: bad input is reported with the
//! index of the offending particle, load or constraint wherever one exists.

use thiserror::Error;

/// Result alias used throughout the crate.
pub type Result<T> = std::result::Result<T, ShellError>;

/// Everything that can go wrong when setting up or running a shell simulation.
///
/// The enum is `#[non_exhaustive]`: new variants may be added in minor releases.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ShellError {
    /// The particle set is empty.
    #[error("no particles were given")]
    NoParticles,
    /// Arrays describing the particles have different lengths.
    #[error("array `{field}` has {found} entries, expected {expected} (one per particle)")]
    LengthMismatch {
        /// Name of the offending array.
        field: &'static str,
        /// Its length.
        found: usize,
        /// The number of particles.
        expected: usize,
    },
    /// A coordinate, normal, area or thickness is NaN or infinite.
    #[error("particle {particle}: {field} is not finite")]
    NonFinite {
        /// Particle index.
        particle: usize,
        /// Which field.
        field: &'static str,
    },
    /// A normal is zero or not of unit length (tolerance 1e-6).
    #[error("particle {particle}: normal has length {length}, expected 1")]
    BadNormal {
        /// Particle index.
        particle: usize,
        /// Its length.
        length: f64,
    },
    /// A thickness or area is not strictly positive.
    #[error("particle {particle}: {field} = {value} must be > 0")]
    NonPositive {
        /// Particle index.
        particle: usize,
        /// `"area"` or `"thickness"`.
        field: &'static str,
        /// Offending value.
        value: f64,
    },
    /// Two particles share the same reference position.
    #[error("particles {a} and {b} coincide (distance {distance:e})")]
    DuplicateParticles {
        /// First particle.
        a: usize,
        /// Second particle.
        b: usize,
        /// Their distance.
        distance: f64,
    },
    /// A material or numerical parameter is outside its admissible range.
    #[error("parameter `{name}` = {value} is invalid: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Offending value.
        value: f64,
        /// What the admissible range is.
        reason: &'static str,
    },
    /// The CSPM correction matrix of a particle is singular or ill-conditioned:
    /// the particle has too few (or collinear) neighbours.
    #[error(
        "particle {particle}: CSPM correction matrix is ill-conditioned \
         (condition number {condition:e}, {neighbours} neighbours); \
         increase h/dp or check the particle spacing"
    )]
    IllConditioned {
        /// Particle index.
        particle: usize,
        /// Number of neighbours found within the kernel support.
        neighbours: usize,
        /// Estimated 2-norm condition number (infinite when singular).
        condition: f64,
    },
    /// A constraint, load or probe refers to a particle that does not exist.
    #[error("{what} refers to particle {particle}, but there are only {count} particles")]
    NoSuchParticle {
        /// What referred to it (`"constraint"`, `"load"`, ...).
        what: &'static str,
        /// The index given.
        particle: usize,
        /// The number of particles.
        count: usize,
    },
    /// A point load or point probe at a point that is not on the shell: farther than
    /// [`crate::model::MAX_POINT_DISTANCE`] `× h` from the nearest particle, or farther than
    /// [`crate::model::MAX_NORMAL_OFFSET`] `× h` from its tangent plane.
    #[error(
        "point ({}, {}, {}) is not on the shell: {distance:e} m from the nearest particle {particle} and {normal_offset:e} m off its tangent plane (smoothing length {smoothing:e} m)",
        point[0], point[1], point[2]
    )]
    PointOffShell {
        /// The point \[m\].
        point: [f64; 3],
        /// The nearest particle.
        particle: usize,
        /// Distance from it \[m\].
        distance: f64,
        /// Distance from its tangent plane \[m\].
        normal_offset: f64,
        /// Its smoothing length `h` \[m\].
        smoothing: f64,
    },
    /// A named particle set does not exist.
    #[error("no particle set named `{name}` (known sets: {})", known.join(", "))]
    NoSuchSet {
        /// The name asked for.
        name: String,
        /// The sets that exist, in name order.
        known: Vec<String>,
    },
    /// A requested time step is above the stable limit.
    #[error("time step {requested:e} s exceeds the stable limit {stable:e} s")]
    TimeStepTooLarge {
        /// The time step asked for.
        requested: f64,
        /// The stable estimate.
        stable: f64,
    },
    /// The solution became non-finite during a run (the run is stopped at once).
    #[error(
        "the solution became non-finite at step {step} (t = {time:e}), spreading from \
         particle {particle}"
    )]
    Diverged {
        /// Step number.
        step: u64,
        /// Simulated time.
        time: f64,
        /// Where the blow-up started: of the particles whose position turned non-finite
        /// (else whose velocity did), the one nearest (in the reference configuration) to
        /// their centroid.
        particle: usize,
    },
    /// A loaded particle's director has turned to within `acos(limit)` of its moment's axis
    /// (`|d·ê|` above [`crate::model::MAX_DRILLING_FRACTION`]): the moment is becoming a
    /// drilling moment, which the 5-DOF shell cannot carry (its conservative torque
    /// `M/√(1 − c²)`, [`crate::model::moment`], grows without bound). Also at build, for a
    /// moment given (nearly) along the reference normal.
    #[error(
        "load `{load}`: a loaded director lies {:.1} % along its moment's axis at step {step} \
         (t = {time:e}), above the limit {:.0} %: a moment about the director is a drilling \
         moment the shell cannot carry; apply it about an in-surface axis",
        100.0 * fraction,
        100.0 * limit
    )]
    DrillingMoment {
        /// Name of the load.
        load: String,
        /// Step number.
        step: u64,
        /// Simulated time \[s\].
        time: f64,
        /// The largest `|d·ê|` of the load's directors and moment axes \[-\].
        fraction: f64,
        /// The limit, [`crate::model::MAX_DRILLING_FRACTION`] \[-\].
        limit: f64,
    },
    /// An energy check of a dynamic run ([`crate::solve::EnergyBalance`]) failed: the balance is off, or
    /// the stabilisation (hourglass) energy is too large a part of the strain energy. The
    /// run is unstable or unsound although every value is still finite (it is stopped at
    /// once).
    #[error(
        "energy check failed at step {step} (t = {time:e}): {what} is {:.3} % (limit {:.3} %); \
         fastest particle {particle}: reduce the time step or the load rate, or refine",
        100.0 * relative_error,
        100.0 * tolerance
    )]
    EnergyImbalance {
        /// Step number.
        step: u64,
        /// Simulated time \[s\].
        time: f64,
        /// Which check: `"the balance error over the largest energy"` or
        /// `"the stabilisation energy over the strain energy"`.
        what: &'static str,
        /// The measured ratio \[-\].
        relative_error: f64,
        /// The tolerance in force \[-\].
        tolerance: f64,
        /// The particle with the largest speed `|v| + h |ω|`, where the blow-up is.
        particle: usize,
    },
    /// The time step in use is above the critical step re-estimated at the deformed state
    /// by more than `solve::CRITICAL_STEP_MARGIN` (checked every 64 steps of a dynamic run; see
    /// [`crate::solve::Simulation::deformed_critical_time_step`]).
    #[error(
        "at step {step} (t = {time:e}) the time step {time_step:e} s exceeds the critical \
         step {critical:e} s of the deformed state (largest stretch {stretch:.3} at particle \
         {particle}); the run is unstable or needs a smaller step"
    )]
    CriticalStepExceeded {
        /// Step number.
        step: u64,
        /// Simulated time \[s\].
        time: f64,
        /// The time step in use \[s\].
        time_step: f64,
        /// The re-estimated critical step \[s\].
        critical: f64,
        /// The largest principal stretch of the membrane deformation \[-\].
        stretch: f64,
        /// The particle with that stretch.
        particle: usize,
    },
    /// A scene would need more of a resource than its `[limits]` allow (checked before the
    /// resource is used).
    #[error(
        "the scene needs about {estimate:.3e} {what}, above the limit of {limit}; \
         raise `limits.{field}` in the scene if this is intended"
    )]
    ResourceLimit {
        /// What is counted (`"particles"`, `"steps"`, ...).
        what: &'static str,
        /// The estimate.
        estimate: f64,
        /// The limit in force.
        limit: u64,
        /// The `[limits]` field that sets it.
        field: &'static str,
    },
    /// A checkpoint of another layout version was given to
    /// [`crate::solve::Simulation::restore`].
    #[error(
        "checkpoint format {found} (written by shellsph {written_by}) cannot be restored: \
         this version reads format {expected}; re-run from the start or restore with the \
         version that wrote it"
    )]
    IncompatibleCheckpoint {
        /// Format found in the checkpoint.
        found: u32,
        /// Format this version reads.
        expected: u32,
        /// Crate version recorded in the checkpoint (at most 64 characters).
        written_by: String,
    },
    /// A quasi-static solve did not converge within its step budget.
    #[error(
        "quasi-static solve did not converge at load factor {load_factor} after {steps} steps \
         (relative residual {residual:e}, tolerance {tolerance:e})"
    )]
    NotConverged {
        /// Load factor being solved for.
        load_factor: f64,
        /// Steps spent.
        steps: u64,
        /// Relative residual reached.
        residual: f64,
        /// Tolerance asked for.
        tolerance: f64,
    },
    /// [`crate::solve::natural_modes`] did not reach its tolerances within
    /// `ModalParams::max_iterations` subspace iterations.
    #[error(
        "natural modes did not converge in {iterations} subspace iterations (last eigenvalue \
         change or mode residual {residual:e}, tolerance {tolerance:e}): raise \
         ModalParams::max_iterations"
    )]
    ModesNotConverged {
        /// Subspace iterations spent.
        iterations: usize,
        /// The last relative eigenvalue change, or the worst mode residual once the
        /// eigenvalues had settled.
        residual: f64,
        /// The tolerance it missed.
        tolerance: f64,
    },
    /// The tangent stiffness of a static solve is singular: a rigid-body mode is not held
    /// by any constraint while the loads push on it, or the factorisation met a zero
    /// pivot (a mechanism).
    #[error(
        "singular tangent stiffness: {mode} of particles {particles:?}{more} is not held by any \
         constraint (add a constraint on these DOFs)"
    )]
    SingularTangent {
        /// The unheld mode, e.g. `"translation along x"` or `"rotation about z"`.
        mode: String,
        /// The particles it moves (the first few).
        particles: Vec<usize>,
        /// `""` or `" and N more"` when the list is cut.
        more: String,
    },
    /// A Newton or arc-length solve was asked for a model whose tangent is not available
    /// (an effect whose `tangent` returns `false`, a prescribed motion); dynamic
    /// relaxation handles such models.
    #[error("no tangent stiffness for {what}: use the relaxation solver for this model")]
    NoTangent {
        /// What has no tangent.
        what: String,
    },
    /// The distributed driver (feature `mpi`, `solve::DistributedSimulation`) was
    /// given a model it cannot run distributed, or asked for something it does not do.
    #[error("not supported in a distributed run: {what}")]
    NotDistributed {
        /// What is not supported (and what to do instead).
        what: String,
    },
    /// A geometry description is invalid (degenerate or non-manifold mesh, bad ranges, ...).
    #[error("invalid geometry: {0}")]
    Geometry(String),
    /// Reading or writing a file failed.
    #[error("i/o error on `{path}`: {message}")]
    Io {
        /// The file.
        path: String,
        /// The operating-system message.
        message: String,
    },
    /// A scene or input file could not be parsed.
    #[error("{path}:{line}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// 1-based line number (0 when unknown).
        line: usize,
        /// What is wrong, naming the field.
        message: String,
    },
    /// Drawing a picture failed inside the plotting library (feature `plot`).
    #[error("plotting failed: {0}")]
    Plot(String),
}
