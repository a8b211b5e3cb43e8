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
    /// A named particle set does not exist.
    #[error("no particle set named `{0}`")]
    NoSuchSet(String),
    /// A requested time step is above the stable limit.
    #[error("time step {requested:e} s exceeds the stable limit {stable:e} s")]
    TimeStepTooLarge {
        /// The time step asked for.
        requested: f64,
        /// The stable estimate.
        stable: f64,
    },
    /// The solution became non-finite during a run (the run is stopped at once).
    #[error("the solution became non-finite at step {step} (t = {time:e}) at particle {particle}")]
    Diverged {
        /// Step number.
        step: u64,
        /// Simulated time.
        time: f64,
        /// First particle found non-finite.
        particle: usize,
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
    /// The tangent stiffness of a static solve is singular: a rigid-body mode is not held
    /// by any constraint (or the factorisation met a zero pivot).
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
    /// (an effect without [`crate::effects::Effect::tangent`], the collocation force form,
    /// a prescribed motion); dynamic relaxation handles such models.
    #[error("no tangent stiffness for {what}: use the relaxation solver for this model")]
    NoTangent {
        /// What has no tangent.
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
