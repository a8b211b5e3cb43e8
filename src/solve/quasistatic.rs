//! Quasi-static solutions by dynamic relaxation: the load is stepped through the levels of
//! a load path and at each level the damped explicit dynamics is run until the
//! out-of-balance force has died out. Measured costs of every option: docs/quasistatic.md.
//!
//! Stop rule (METHOD.md §8): a level has converged when the relative residual of the free
//! DOFs, [`Simulation::residual`] (normalised by the loads *and* the effect-borne loads,
//! e.g. a follower pressure), is below `tolerance` **and** the kinetic energy is below
//! `kinetic_tolerance ×` a reference energy — never on a displacement plateau alone. The
//! reference energy is the largest of the current strain energy, the strain energy the
//! level started from, that of the converged levels so far, and the energy of a strain at
//! round-off `ε² E Σ t V0` (so a level at zero load, or a model without load, sitting in
//! its reference state converges at the first check instead of comparing rounding noise
//! with a strain energy of zero). The residual test is also passed when the out-of-balance
//! force is at round-off: no larger than the force change that moving every coordinate by
//! its rounding error `ε|c|` (and every orientation by `ε`) produces, measured by one extra
//! force evaluation every 20 checks while the residual is above `tolerance`. A thin shell
//! under a small load cannot get below that floor (a cantilever at `t/L = 1e-3` with a tip
//! deflection of `L/1000` stalls at a relative residual of 2e-5, the floor measures 7e-5;
//! docs/stability.md, item 9); without this it relaxed to the floor and then ran out its
//! step budget as `NotConverged`.
//!
//! Four relaxation schemes ([`Relaxation`]):
//! * `Viscous` — plain mass-proportional damping `c` (the baseline; `c ≈ 2 ω₁` is
//!   critical for the lowest mode, which the user must know), at `time_step_safety ×` the
//!   a-priori critical step;
//! * `AdaptiveViscous` — mass-proportional damping `c = 2 ω_R` from the Rayleigh quotient
//!   of the current secant stiffness along the displacement of the level (Underwood's
//!   adaptive dynamic relaxation), at `max_time_step_factor ×` the critical step;
//! * `Kinetic` — undamped motion, all velocities zeroed at every kinetic-energy peak;
//! * `Fire` — the FIRE scheme (Bitzek et al. 2006; parameters [`FireParams`]) in
//!   mass-weighted coordinates: velocities are steered toward the force while the power
//!   `f·v` stays positive, and zeroed (with a shorter step) when it turns negative; the step
//!   grows back up to `max_time_step_factor ×` the critical step.
//!
//! Statics do not depend on the inertia, so by default the rotary inertia is balanced
//! against the translational one ([`crate::solve::balanced_rotary_scaling`], times
//! `rotary_inertia_factor`), which lifts the bending bound on the time step; the
//! simulation's own scaling is restored afterwards. The critical step is measured by power
//! iteration (`measured_critical_step`). Optionally each level after the first starts from
//! a linear extrapolation of the two previous converged states (`predictor`) when that
//! lowers the residual.
//!
//! The relaxation is written once against the model's owned particles and its sums
//! (`Relaxable`): the serial [`Simulation`] owns every particle and sums in one sweep; a
//! rank of a `DistributedSimulation` (feature `mpi`) owns its range and continues the
//! sweep of the rank before, so that every sum, every decision and the result are the
//! serial ones to the last bit (src/solve/distributed.rs).

use std::convert::Infallible;
use std::ops::Range;
use std::time::Instant;

use nalgebra::{UnitQuaternion, Vector3};

use super::newton::{ImplicitCost, NewtonParams};
use super::observer::{Event, Flow};
use crate::error::{Result, ShellError};
use crate::solve::Simulation;
use crate::solve::balanced_rotary_scaling;
use crate::solve::tangential_mass_scaling;

/// Residual checks between two measurements of the round-off floor of the residual.
const ROUNDOFF_CHECKS: u64 = 20;

/// The relaxation scheme.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Relaxation {
    /// Mass-proportional damping with a fixed coefficient `c` \[1/s\] at
    /// `time_step_safety ×` the a-priori critical step (plain viscous dynamic relaxation).
    Viscous {
        /// Damping coefficient \[1/s\].
        coefficient: f64,
    },
    /// Adaptive viscous dynamic relaxation (Underwood 1983): mass-proportional damping
    /// `c = 2 ω_R` \[1/s\], re-evaluated every step from the Rayleigh quotient of the
    /// secant stiffness along the displacement `u = q - q₀` since the start of the level,
    /// `ω_R² = uᵀ(f(q₀) - f(q)) / uᵀ M u` (translations and rotation vectors; `f` the total
    /// generalised force, so `f(q₀) - f(q) = K u` for a linear model). Near convergence
    /// `u` is dominated by the slowest mode and `c → 2 ω₁`, critical damping, without the
    /// user knowing `ω₁`. The step is `max_time_step_factor ×` the critical step.
    AdaptiveViscous,
    /// Kinetic damping: velocities zeroed at kinetic-energy peaks.
    Kinetic,
    /// FIRE with the parameters [`QuasiStaticParams::fire`] (the default).
    Fire,
}

/// Parameters of the FIRE scheme (Bitzek et al. 2006; Guénolé et al. 2020 "FIRE 2.0").
///
/// After every step, with power `P = f·v` (forces and torques against velocities and
/// angular velocities):
/// * `P > 0`: `ṽ ← (1 - a) ṽ + a |ṽ| f̃/|f̃|` in mass-weighted coordinates (`ṽ = M^½ v`,
///   `f̃ = M^-½ f`); after more than `n_min` consecutive such steps `Δt ← min(f_inc Δt,
///   Δt_max)` and `a ← f_alpha a`;
/// * `P ≤ 0`: velocities zeroed, `a ← alpha0`, `Δt ← max(f_dec Δt, Δt_min)` (FIRE 2.0 with
///   `initial_delay`: not during the first `n_min` steps of a level), and with
///   `half_step_back` the positions and rotations are moved back by `Δt/2` times the
///   velocities first (FIRE 2.0's correction of the overshoot).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FireParams {
    /// Positive-power steps before the step may grow, `N_min` \[-\].
    pub n_min: u32,
    /// Step growth factor `f_inc` \[-\] (> 1).
    pub f_inc: f64,
    /// Step reduction factor `f_dec` \[-\] in (0, 1).
    pub f_dec: f64,
    /// Initial mixing parameter `α₀` \[-\] in (0, 1).
    pub alpha0: f64,
    /// Mixing decay `f_α` \[-\] in (0, 1].
    pub f_alpha: f64,
    /// No step reduction during the first `n_min` steps of a level (FIRE 2.0).
    pub initial_delay: bool,
    /// Move back half a step on negative power (FIRE 2.0).
    pub half_step_back: bool,
}

impl Default for FireParams {
    fn default() -> Self {
        Self::bitzek2006()
    }
}

impl FireParams {
    /// The original parameters: `N_min = 5`, `f_inc = 1.1`, `f_dec = 0.5`, `α₀ = 0.1`,
    /// `f_α = 0.99`, no FIRE 2.0 corrections.
    pub fn bitzek2006() -> Self {
        Self {
            n_min: 5,
            f_inc: 1.1,
            f_dec: 0.5,
            alpha0: 0.1,
            f_alpha: 0.99,
            initial_delay: false,
            half_step_back: false,
        }
    }
    /// FIRE 2.0 (Guénolé et al. 2020): `N_delay = 20`, `f_inc = 1.1`, `f_dec = 0.5`,
    /// `α₀ = 0.25`, `f_α = 0.99`, initial delay and half step back.
    pub fn fire2() -> Self {
        Self {
            n_min: 20,
            f_inc: 1.1,
            f_dec: 0.5,
            alpha0: 0.25,
            f_alpha: 0.99,
            initial_delay: true,
            half_step_back: true,
        }
    }
    fn validate(&self) -> Result<()> {
        let bad = |name, value, reason| {
            Err(ShellError::InvalidParameter {
                name,
                value,
                reason,
            })
        };
        if !(self.f_inc > 1.0 && self.f_inc.is_finite()) {
            return bad("fire.f_inc", self.f_inc, "must be finite and > 1");
        }
        if !(self.f_dec > 0.0 && self.f_dec < 1.0) {
            return bad("fire.f_dec", self.f_dec, "must lie in (0, 1)");
        }
        if !(self.alpha0 > 0.0 && self.alpha0 < 1.0) {
            return bad("fire.alpha0", self.alpha0, "must lie in (0, 1)");
        }
        if !(self.f_alpha > 0.0 && self.f_alpha <= 1.0) {
            return bad("fire.f_alpha", self.f_alpha, "must lie in (0, 1]");
        }
        Ok(())
    }
}

/// Parameters of a quasi-static solve.
#[derive(Debug, Clone, PartialEq)]
pub struct QuasiStaticParams {
    /// Relative residual at which a level has converged \[-\]. Default 1e-5.
    pub tolerance: f64,
    /// Kinetic energy at convergence, relative to the reference energy of the stop rule (the
    /// module docs) \[-\]. Default 1e-8.
    pub kinetic_tolerance: f64,
    /// Step budget per load level. Default 2,000,000.
    pub max_steps_per_level: u64,
    /// Steps between residual checks. Default 50.
    pub check_interval: u64,
    /// Relaxation scheme. Default [`Relaxation::Fire`].
    pub relaxation: Relaxation,
    /// FIRE parameters (used with [`Relaxation::Fire`]). Default
    /// [`FireParams::bitzek2006`].
    pub fire: FireParams,
    /// Balance the rotary inertia against the translational one during the solve:
    /// `α = rotary_inertia_factor × 1.5 (h/t)²` (never below the simulation's own `α`).
    /// Default `true`.
    pub balance_rotary_inertia: bool,
    /// Multiplier on the balanced rotary-inertia scale \[-\] (> 0; the scale in force never
    /// drops below the simulation's own). Default 1.
    pub rotary_inertia_factor: f64,
    /// Weigh the translational motion tangent to the shell by
    /// `β = `[`tangential_mass_scaling`]`(h, t)` during the solve (and the balanced rotary
    /// inertia by the same `β`), so that the membrane modes no longer bound the step of a
    /// thin shell: without it the step count grows like `L²/(h t)` (a cantilever at
    /// `t/L = 1e-4` did not converge in 6e6 steps). `β = 1` for `t ≥ h/2` and for a curved
    /// reference surface (its inextensional modes move tangentially: weighing that motion
    /// slowed the Scordelis–Lo roof from 10,950 steps to more than 500 s). Default `true`.
    pub scale_tangential_mass: bool,
    /// FIRE and adaptive viscous: (largest) time step as a fraction of the critical step
    /// \[-\]. Default 0.9.
    pub max_time_step_factor: f64,
    /// Measure the critical step `2/ω_max` of the model (with the rotary inertia in force
    /// during the solve) by power iteration ([`Simulation::estimate_max_frequency`], 60
    /// products, about 60 steps' worth of work) at the start of the solve, and use
    /// `min(measured, 1.5 × estimate)` instead of the a-priori estimate
    /// [`Simulation::critical_time_step`] as the critical step bounding FIRE's and adaptive
    /// viscous relaxation's step (the estimate is conservative by ≈ 25 % on flat strips,
    /// see docs/performance.md). The measurement is about the undeformed state; FIRE's step
    /// reduction on negative power handles stiffening. Not used by plain
    /// [`Relaxation::Viscous`]. Default `true`.
    pub measured_critical_step: bool,
    /// Start each level after the first from the linear extrapolation of the two previous
    /// converged states (the initial state counts as the state at `λ = 0` when it is
    /// undeformed and the first level is not 0): `q = q_k + s (q_k - q_{k-1})`,
    /// `s = (λ - λ_k)/(λ_k - λ_{k-1})`, rotations `R = exp(s log(R_k R_{k-1}ᵀ)) R_k`; the
    /// prediction is kept only if its residual is below that of the previous converged
    /// state. Default `false`: on the Sze strips the extrapolated states carry large
    /// membrane and shear residuals (≈ 10⁴ × the load) and are rejected, and accepting them
    /// always cost 8 % more steps (docs/quasistatic.md).
    pub predictor: bool,
    /// Which static solver [`solve`] uses. Default [`StaticSolver::Relaxation`] (the
    /// schemes above); [`StaticSolver::Newton`] and [`StaticSolver::ArcLength`] solve the
    /// same equilibrium implicitly with the exact tangent and refuse models without one
    /// ([`ShellError::NoTangent`]). The relaxation fields above are not used by them.
    pub solver: StaticSolver,
    /// Newton–Raphson parameters (used by [`StaticSolver::Newton`] and, at the requested
    /// levels, by [`StaticSolver::ArcLength`]).
    pub newton: NewtonParams,
}

/// The static solver of [`solve`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum StaticSolver {
    /// Dynamic relaxation ([`QuasiStaticParams::relaxation`]): needs no tangent.
    #[default]
    Relaxation,
    /// Newton–Raphson with load stepping: each level from the previous converged state,
    /// `K Δq = r` with the exact tangent `K = -∂r/∂q` until the relative residual is
    /// below [`NewtonParams::tolerance`]; a level that fails is reached in halved
    /// increments.
    Newton,
    /// Arc-length continuation ([`crate::solve::follow`]) from level to level, each level
    /// then reached by Newton at its load factor: the answers of `Newton` on paths
    /// without limit points; to trace a path through limit points call
    /// [`crate::solve::follow`] itself.
    ArcLength,
}

impl StaticSolver {
    /// The scene-file name: `"relaxation"`, `"newton"` or `"arc_length"`.
    pub fn name(self) -> &'static str {
        match self {
            StaticSolver::Relaxation => "relaxation",
            StaticSolver::Newton => "newton",
            StaticSolver::ArcLength => "arc_length",
        }
    }
}

impl Default for QuasiStaticParams {
    fn default() -> Self {
        Self::new()
    }
}

impl QuasiStaticParams {
    /// The defaults listed on each field.
    pub fn new() -> Self {
        Self {
            tolerance: 1e-5,
            kinetic_tolerance: 1e-8,
            max_steps_per_level: 2_000_000,
            check_interval: 50,
            relaxation: Relaxation::Fire,
            fire: FireParams::bitzek2006(),
            balance_rotary_inertia: true,
            rotary_inertia_factor: 1.0,
            scale_tangential_mass: true,
            max_time_step_factor: 0.9,
            measured_critical_step: true,
            predictor: false,
            solver: StaticSolver::Relaxation,
            newton: NewtonParams::new(),
        }
    }
    /// Plain viscous dynamic relaxation, the baseline of docs/quasistatic.md: fixed
    /// damping `c` \[1/s\] (critical for the lowest mode at `c = 2 ω₁`), physical rotary
    /// inertia, the a-priori step at `time_step_safety`, no predictor.
    pub fn plain_viscous(coefficient: f64) -> Self {
        Self {
            relaxation: Relaxation::Viscous { coefficient },
            balance_rotary_inertia: false,
            scale_tangential_mass: false,
            measured_critical_step: false,
            predictor: false,
            ..Self::new()
        }
    }
    fn validate(&self) -> Result<()> {
        let bad = |name, value, reason| {
            Err(ShellError::InvalidParameter {
                name,
                value,
                reason,
            })
        };
        if !(self.tolerance > 0.0 && self.tolerance.is_finite()) {
            return bad("tolerance", self.tolerance, "must be finite and > 0");
        }
        if !(self.kinetic_tolerance > 0.0 && self.kinetic_tolerance.is_finite()) {
            return bad(
                "kinetic_tolerance",
                self.kinetic_tolerance,
                "must be finite and > 0",
            );
        }
        if self.check_interval == 0 {
            return bad("check_interval", 0.0, "must be >= 1");
        }
        if !(self.max_time_step_factor > 0.0 && self.max_time_step_factor <= 1.0) {
            return bad(
                "max_time_step_factor",
                self.max_time_step_factor,
                "must lie in (0, 1]",
            );
        }
        if !(self.rotary_inertia_factor.is_finite() && self.rotary_inertia_factor > 0.0) {
            return bad(
                "rotary_inertia_factor",
                self.rotary_inertia_factor,
                "must be finite and > 0",
            );
        }
        if let Relaxation::Viscous { coefficient } = self.relaxation
            && !(coefficient.is_finite() && coefficient > 0.0)
        {
            return bad(
                "coefficient",
                coefficient,
                "viscous damping must be finite and > 0",
            );
        }
        self.fire.validate()
    }
}

/// One converged point of the load path.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadPathPoint {
    /// Load factor `λ` (loads are `λ ×` their nominal value).
    pub load_factor: f64,
    /// Steps spent on this level; for the implicit solvers the residual (force)
    /// evaluations, of which an explicit step also costs one.
    pub steps: u64,
    /// Newton iterations (tangent solves) of this level; 0 for relaxation.
    pub iterations: u64,
    /// Relative residual reached.
    pub residual: f64,
    /// The relative residual before each Newton iteration of the last increment of this
    /// level and at its end (the convergence history); empty for relaxation.
    pub residual_history: Vec<f64>,
    /// Kinetic energy at convergence \[J\].
    pub kinetic_energy: f64,
    /// Strain energy at convergence \[J\].
    pub strain_energy: f64,
    /// Wall time spent on this level \[s\].
    pub wall_s: f64,
    /// Whether the level started from the predictor's extrapolation.
    pub predicted: bool,
    /// Work spent on this level (tangent evaluations, factorisations and their time for
    /// the implicit solvers; for relaxation only the residual evaluations).
    pub cost: ImplicitCost,
}

/// Solve for static equilibrium at each load factor of `levels` in turn (each level
/// starts from the previous one, or from the predictor), calling `observer` after each
/// converged level with [`Event::Level`] (see [`Flow`]: `Ok(ControlFlow::Break(()))`
/// stops after that level and returns the path so far, an error stops and is returned).
/// The load factor replaces the time functions of the loads and is handed to the effects
/// ([`crate::model::StepContext::load_factor`]).
///
/// ```
/// use std::ops::ControlFlow;
/// use shellsph::prelude::*;
/// use shellsph::solve::Event;
/// let strip = shellsph::model::rectangle(1.0, 0.1, 20, 2)?;
/// let root = strip.indices("edge_x0")?.to_vec();
/// let mut sim = SimulationBuilder::new()
///     .particles(strip)
///     .thickness(0.01)
///     .material(
///         SaintVenantKirchhoff::builder()
///             .youngs_modulus(2.0e11)
///             .poisson_ratio(0.3)
///             .density(7800.0)
///             .build()?,
///     )
///     .constraint(Constraint::clamped(root))
///     .load(Load::Gravity { acceleration: -9.81 * Vector3::z(), time_function: TimeFunction::Constant })
///     .build()?;
/// let path = solve(&mut sim, &[0.5, 1.0], &QuasiStaticParams::new(), |_, e| {
///     if let Event::Level(p) = e {
///         println!("λ = {}: {} steps", p.load_factor, p.steps);
///     }
///     Ok(ControlFlow::Continue(()))
/// })?;
/// assert_eq!(path.len(), 2);
/// # Ok::<(), shellsph::ShellError>(())
/// ```
///
/// # Errors
///
/// [`ShellError::InvalidParameter`] for bad parameters or a non-finite load factor,
/// [`ShellError::NotConverged`] if a level exhausts its step budget,
/// [`ShellError::Diverged`] if the solution blows up, and any error of the observer. The
/// dynamic set-up (time step, damping, rotary inertia, load factor) is restored whatever
/// happens.
pub fn solve(
    sim: &mut Simulation,
    levels: &[f64],
    params: &QuasiStaticParams,
    mut observer: impl FnMut(&Simulation, &Event<'_>) -> Flow,
) -> Result<Vec<LoadPathPoint>> {
    check_inputs(levels, params)?;
    if params.solver != StaticSolver::Relaxation {
        return super::newton::solve_path(sim, levels, params, &mut observer);
    }
    relax(sim, levels, params, &mut observer)
}

/// [`ShellError::InvalidParameter`] for bad parameters or a non-finite load factor.
pub(crate) fn check_inputs(levels: &[f64], params: &QuasiStaticParams) -> Result<()> {
    params.validate()?;
    for &l in levels {
        if !l.is_finite() {
            return Err(ShellError::InvalidParameter {
                name: "load factor",
                value: l,
                reason: "must be finite",
            });
        }
    }
    Ok(())
}

/// What dynamic relaxation needs of a model: the serial [`Simulation`] (every particle,
/// every sum one sweep in particle order), or one rank of a distributed run (the particles
/// it owns, every sum the same sweep continued from rank to rank, so that it is the serial
/// sum to the last bit). The relaxation ([`relax`]) and the quantities it reduces
/// ([`kinetic_energy_of`], [`strain_energy_of`], [`residual_norms_of`],
/// [`roundoff_residual_of`], [`max_frequency_of`]) are written once against this.
pub(crate) trait Relaxable {
    /// Errors of a force evaluation ([`Infallible`] for the serial model).
    type Error: IntoShellError;
    /// The model (on a rank: current for the owned particles and the `x`, `d` of the halo).
    fn sim(&self) -> &Simulation;
    /// The model, mutably.
    fn sim_mut(&mut self) -> &mut Simulation;
    /// The particles whose updates and sums are this process's.
    fn owned(&self) -> Range<usize>;
    /// `K` sums over every particle of the model, each a left fold in particle order
    /// started from `init`: `fold(range, carry)` continues the folds `carry` over the
    /// particles `range` (the serial model calls it once over everything).
    fn ordered_sum<const K: usize>(
        &self,
        init: [f64; K],
        fold: impl Fn(Range<usize>, [f64; K]) -> [f64; K],
    ) -> [f64; K];
    /// The largest of `local` over the processes (exact in any order).
    fn global_max(&self, local: f64) -> f64;
    /// Whether `local` holds on any process.
    fn any(&self, local: bool) -> bool;
    /// The forces at the current state, evaluated if they are stale.
    fn current_forces(&mut self) -> std::result::Result<(), Self::Error>;
    /// Evaluate the forces at the current state (the state was changed by hand).
    fn fresh_forces(&mut self) -> std::result::Result<(), Self::Error>;
    /// One explicit step ([`Simulation::step`]).
    fn relax_step(&mut self) -> Result<()>;
}

impl Relaxable for Simulation {
    type Error = Infallible;
    fn sim(&self) -> &Simulation {
        self
    }
    fn sim_mut(&mut self) -> &mut Simulation {
        self
    }
    fn owned(&self) -> Range<usize> {
        0..self.len()
    }
    fn ordered_sum<const K: usize>(
        &self,
        init: [f64; K],
        fold: impl Fn(Range<usize>, [f64; K]) -> [f64; K],
    ) -> [f64; K] {
        fold(0..self.len(), init)
    }
    fn global_max(&self, local: f64) -> f64 {
        local
    }
    fn any(&self, local: bool) -> bool {
        local
    }
    fn current_forces(&mut self) -> std::result::Result<(), Infallible> {
        self.ensure_forces();
        Ok(())
    }
    fn fresh_forces(&mut self) -> std::result::Result<(), Infallible> {
        self.evaluate_forces();
        Ok(())
    }
    fn relax_step(&mut self) -> Result<()> {
        self.step()
    }
}

/// A force evaluation's error as a [`ShellError`] (none for the serial model).
pub(crate) trait IntoShellError {
    /// The error as a [`ShellError`].
    fn into_shell(self) -> ShellError;
}

impl IntoShellError for Infallible {
    fn into_shell(self) -> ShellError {
        match self {}
    }
}

impl IntoShellError for ShellError {
    fn into_shell(self) -> ShellError {
        self
    }
}

/// The start of a sum as `Iterator::sum` starts it (`-0.0`, so that `-0.0 + x == x`).
const SUM0: f64 = -0.0;

/// `carry + a₀ + a₁ + ...`, left to right: [`Iterator::sum`] continued from `carry`.
fn add_from(carry: f64, terms: impl Iterator<Item = f64>) -> f64 {
    terms.fold(carry, |a, b| a + b)
}

/// Kinetic energy `Σ ½ v·M v + ½ I ω²` \[J\] of the whole model.
pub(crate) fn kinetic_energy_of<R: Relaxable>(r: &R) -> f64 {
    let sim = r.sim();
    let s = &sim.state;
    let [k] = r.ordered_sum([SUM0], |range, [k]| {
        [add_from(
            k,
            range.map(|i| {
                0.5 * (s.v[i].dot(&sim.mass_times(i, s.v[i]))
                    + s.omega[i].norm_squared() / sim.inv_inertia[i])
            }),
        )]
    });
    k
}

/// Strain energy `Σ V0 Ψ` \[J\] of the whole model at the current state.
pub(crate) fn strain_energy_of<R: Relaxable>(r: &mut R) -> std::result::Result<f64, R::Error> {
    r.current_forces()?;
    let stress = &r.sim().work.stress;
    let [e] = r.ordered_sum([SUM0], |range, [e]| {
        [add_from(e, stress[range].iter().map(|s| s.energy))]
    });
    Ok(e)
}

/// The norms of [`Simulation::residual`] of the whole model: out-of-balance
/// `sqrt(Σ|f|² + Σ|τ/h|²)` and load `sqrt(Σ|f_ext|² + Σ|τ_ext/h|²)` on the free DOFs \[N\].
pub(crate) fn residual_norms_of<R: Relaxable>(
    r: &mut R,
) -> std::result::Result<(f64, f64), R::Error> {
    r.current_forces()?;
    let sim = r.sim();
    let h = sim.geo.h;
    let mut f = sim.work.force.clone();
    let mut t = sim.work.torque.clone();
    sim.constraints.project_forces(&mut f, &mut t, &sim.state.d);
    let (mut fe, mut te) = (
        vec![Vector3::zeros(); sim.len()],
        vec![Vector3::zeros(); sim.len()],
    );
    for l in &sim.loads {
        l.accumulate(sim.load_scale(l), &sim.state.d, &mut fe, &mut te);
    }
    if !sim.effects.is_empty() {
        let m = sim.mirrored(&sim.state);
        let ctx = sim.context_for(&sim.state, m.as_ref());
        for e in &sim.effects {
            e.external_load(&ctx, &mut fe, &mut te);
        }
    }
    sim.constraints
        .project_forces(&mut fe, &mut te, &sim.state.d);
    let norm2 = |v: &[Vector3<f64>], range: Range<usize>, carry: f64| {
        add_from(carry, v[range].iter().map(|v| v.norm_squared()))
    };
    let [f2, t2, fe2, te2] = r.ordered_sum([SUM0; 4], |range, [a, b, c, d]| {
        [
            norm2(&f, range.clone(), a),
            norm2(&t, range.clone(), b),
            norm2(&fe, range.clone(), c),
            norm2(&te, range, d),
        ]
    });
    let r2 = f2 + t2 / (h * h);
    let e2 = fe2 + te2 / (h * h);
    Ok((r2.sqrt(), e2.sqrt()))
}

/// The relative residual [`Simulation::residual`] of the whole model.
pub(crate) fn residual_of<R: Relaxable>(r: &mut R) -> Result<f64> {
    let (res, e) = residual_norms_of(r).map_err(IntoShellError::into_shell)?;
    Ok(if e > 0.0 { res / e } else { res })
}

/// The configuration (positions, rotations, directors) a probe perturbs and puts back:
/// [`roundoff_residual_of`] and [`max_frequency_of`] evaluate forces at nearby states
/// and must leave the model as they found it.
struct Configuration {
    x: Vec<Vector3<f64>>,
    rotation: Vec<UnitQuaternion<f64>>,
    d: Vec<Vector3<f64>>,
}

impl Configuration {
    fn save(sim: &Simulation) -> Self {
        Self {
            x: sim.state.x.clone(),
            rotation: sim.state.rotation.clone(),
            d: sim.state.d.clone(),
        }
    }

    /// Puts the configuration back; the forces held are then stale.
    fn restore(self, sim: &mut Simulation) {
        sim.state.x = self.x;
        sim.state.rotation = self.rotation;
        sim.state.d = self.d;
        sim.work.ready = false;
    }
}

/// A well-mixed 64-bit hash of a particle index `i` and a component `k` (the first two
/// rounds of SplitMix64 with the first shift `shift`), for deterministic probe vectors.
fn index_hash(i: usize, k: usize, shift: u32) -> u64 {
    let z = (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (k as u64).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    (z ^ (z >> shift)).wrapping_mul(0x94D0_49BB_1331_11EB)
}

/// The round-off floor of the residual of the whole model
/// ([`Simulation::roundoff_residual`]) \[N\].
pub(crate) fn roundoff_residual_of<R: Relaxable>(r: &mut R) -> std::result::Result<f64, R::Error> {
    r.current_forces()?;
    let owned = r.owned();
    let sim = r.sim_mut();
    let n = sim.len();
    let (f0, t0) = (sim.work.force.clone(), sim.work.torque.clone());
    let saved = Configuration::save(sim);
    let sign = |i: usize, k: usize| {
        if (index_hash(i, k, 31) >> 40) & 1 == 0 {
            -1.0
        } else {
            1.0
        }
    };
    let eps = f64::EPSILON;
    for i in owned.clone() {
        let x = &mut sim.state.x[i];
        for k in 0..3 {
            x[k] += x[k] * eps * sign(i, k);
        }
        let w = Vector3::new(sign(i, 3), sign(i, 4), sign(i, 5)) * eps;
        let q = UnitQuaternion::from_scaled_axis(w) * saved.rotation[i];
        sim.state.rotation[i] = q;
        sim.state.d[i] = q * sim.geo.normal[i];
    }
    r.fresh_forces()?;
    let sim = r.sim_mut();
    let (mut df, mut dt) = (vec![Vector3::zeros(); n], vec![Vector3::zeros(); n]);
    for i in owned {
        df[i] = sim.work.force[i] - f0[i];
        dt[i] = sim.work.torque[i] - t0[i];
    }
    saved.restore(sim);
    sim.constraints
        .project_forces(&mut df, &mut dt, &sim.state.d);
    let h = sim.geo.h;
    let [a, b] = r.ordered_sum([SUM0; 2], |range, [a, b]| {
        [
            add_from(a, df[range.clone()].iter().map(|v| v.norm_squared())),
            add_from(b, dt[range].iter().map(|v| v.norm_squared())),
        ]
    });
    Ok((a + b / (h * h)).sqrt())
}

/// [`Simulation::estimate_max_frequency`] of the whole model \[rad/s\].
pub(crate) fn max_frequency_of<R: Relaxable>(r: &mut R, iterations: usize) -> Result<f64> {
    if iterations == 0 {
        return Err(ShellError::InvalidParameter {
            name: "iterations",
            value: 0.0,
            reason: "must be >= 1",
        });
    }
    r.current_forces().map_err(IntoShellError::into_shell)?;
    let owned = r.owned();
    let sim = r.sim();
    let n = sim.len();
    let (f0, t0) = (sim.work.force.clone(), sim.work.torque.clone());
    let saved = Configuration::save(sim);
    // deterministic, well-mixed start vector (a hash of the index)
    let hash = |i: usize, k: usize| {
        let z = index_hash(i, k, 30);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let h = sim.geo.h;
    let mut u: Vec<Vector3<f64>> = (0..n)
        .map(|i| Vector3::new(hash(i, 0), hash(i, 1), hash(i, 2)))
        .collect();
    let mut w: Vec<Vector3<f64>> = (0..n)
        .map(|i| Vector3::new(hash(i, 3), hash(i, 4), hash(i, 5)) / h)
        .collect();
    sim.project_free(&mut u, &mut w);
    let mnorm = |r: &R, u: &[Vector3<f64>], w: &[Vector3<f64>]| -> f64 {
        let s = r.sim();
        let [m] = r.ordered_sum([SUM0], |range, [m]| {
            [add_from(
                m,
                range.map(|i| {
                    u[i].dot(&s.mass_times(i, u[i])) + w[i].norm_squared() / s.inv_inertia[i]
                }),
            )]
        });
        m.sqrt()
    };
    let mut omega2 = 0.0;
    let mut result = Ok(());
    for _ in 0..iterations {
        let norm = mnorm(r, &u, &w);
        if !(norm > 0.0 && norm.is_finite()) {
            break;
        }
        u.iter_mut().for_each(|v| *v /= norm);
        w.iter_mut().for_each(|v| *v /= norm);
        // perturbation small against the smoothing length and against one radian
        let umax = r.global_max(
            owned
                .clone()
                .map(|i| u[i].norm().max(w[i].norm() * h))
                .fold(0.0, f64::max),
        );
        let eps = 1e-7 * h / umax;
        let sim = r.sim_mut();
        for i in owned.clone() {
            sim.state.x[i] = saved.x[i] + u[i] * eps;
            let q = UnitQuaternion::from_scaled_axis(w[i] * eps) * saved.rotation[i];
            sim.state.rotation[i] = q;
            sim.state.d[i] = q * sim.geo.normal[i];
        }
        r.fresh_forces().map_err(IntoShellError::into_shell)?;
        let sim = r.sim();
        let (f1, t1) = (&sim.work.force, &sim.work.torque);
        // b = M⁻¹ K u
        let (mut bu, mut bw) = (vec![Vector3::zeros(); n], vec![Vector3::zeros(); n]);
        for i in owned.clone() {
            bu[i] = -sim.inv_mass_times(i, f1[i] - f0[i]) / eps;
            bw[i] = -(t1[i] - t0[i]) * (sim.inv_inertia[i] / eps);
        }
        let finite = |v: &Vector3<f64>| v.iter().all(|c| c.is_finite());
        let bad = owned.clone().any(|i| !finite(&bu[i]) || !finite(&bw[i]));
        if r.any(bad) {
            let s = &r.sim().state;
            result = Err(ShellError::Diverged {
                step: s.step,
                time: s.time,
                particle: 0,
            });
            break;
        }
        let sim = r.sim_mut();
        sim.state.d.clone_from(&saved.d);
        sim.project_free(&mut bu, &mut bw);
        // Rayleigh quotient uᵀ M b / uᵀ M u with |u|_M = 1
        let s = r.sim();
        let [o2] = r.ordered_sum([SUM0], |range, [o]| {
            [add_from(
                o,
                range.map(|i| {
                    u[i].dot(&s.mass_times(i, bu[i])) + w[i].dot(&bw[i]) / s.inv_inertia[i]
                }),
            )]
        });
        omega2 = o2;
        u = bu;
        w = bw;
    }
    saved.restore(r.sim_mut());
    result?;
    Ok(omega2.max(0.0).sqrt())
}

/// Dynamic relaxation through `levels` ([`solve`] with [`StaticSolver::Relaxation`],
/// inputs checked): the dynamic set-up is changed for the solve and restored whatever
/// happens. The observer's `Break` holds if any process asks for it.
pub(crate) fn relax<R: Relaxable>(
    r: &mut R,
    levels: &[f64],
    params: &QuasiStaticParams,
    observer: &mut impl FnMut(&R, &Event<'_>) -> Flow,
) -> Result<Vec<LoadPathPoint>> {
    let sim = r.sim_mut();
    let saved_alpha = sim.params.rotary_inertia_scaling;
    let saved_dt = sim.dt;
    let saved_damping = sim.params.damping;
    let saved_factor = sim.load_factor;
    let t_min = sim
        .geo
        .thickness
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min);
    // flat reference only: on a curved shell the lowest (inextensional) modes carry as much
    // tangential as normal motion, and weighing it slowed the Scordelis–Lo roof from
    // 10,950 steps to more than 500 s
    let beta = if params.scale_tangential_mass && sim.geo.flat {
        tangential_mass_scaling(sim.geo.h, t_min)
    } else {
        1.0
    };
    if params.balance_rotary_inertia {
        let alpha =
            (params.rotary_inertia_factor * beta * balanced_rotary_scaling(sim.geo.h, t_min))
                .max(saved_alpha);
        sim.set_rotary_scaling(alpha)?;
    }
    sim.tangential_mass = beta;
    // relaxation removes kinetic energy by hand: no energy-balance check meanwhile
    let saved_checking = std::mem::replace(&mut sim.energy.checking, false);
    let result = solve_levels(r, levels, params, observer);
    let sim = r.sim_mut();
    sim.energy.checking = saved_checking;
    // restore the dynamic set-up whatever happened
    if params.balance_rotary_inertia {
        sim.set_rotary_scaling(saved_alpha)?;
    }
    sim.tangential_mass = 1.0;
    sim.dt = saved_dt;
    sim.params.damping = saved_damping;
    sim.set_load_factor(saved_factor);
    sim.stop_motion();
    result
}

/// A converged configuration: load factor, positions, orientations.
struct Snapshot {
    load_factor: f64,
    x: Vec<Vector3<f64>>,
    rotation: Vec<UnitQuaternion<f64>>,
}

impl Snapshot {
    fn of(sim: &Simulation, load_factor: f64) -> Self {
        Self {
            load_factor,
            x: sim.state.x.clone(),
            rotation: sim.state.rotation.clone(),
        }
    }
    /// Put this configuration into the simulation (at rest).
    fn restore(&self, sim: &mut Simulation) {
        sim.state.x.clone_from(&self.x);
        sim.state.rotation.clone_from(&self.rotation);
        for i in 0..sim.len() {
            sim.state.d[i] = sim.state.rotation[i] * sim.geo.normal[i];
        }
        sim.stop_motion();
        sim.work.ready = false;
    }
}

/// Move the simulation to the linear extrapolation to `lambda` of the last two snapshots
/// if that lowers the residual; returns whether it did.
fn predict<R: Relaxable>(r: &mut R, history: &[Snapshot], lambda: f64) -> Result<bool> {
    let [a, b] = match history {
        [.., a, b] => [a, b],
        _ => return Ok(false),
    };
    let span = b.load_factor - a.load_factor;
    if span == 0.0 {
        return Ok(false);
    }
    let s = (lambda - b.load_factor) / span;
    let r_current = residual_of(r)?;
    let sim = r.sim_mut();
    let current = Snapshot::of(sim, b.load_factor);
    for i in 0..sim.len() {
        sim.state.x[i] = b.x[i] + (b.x[i] - a.x[i]) * s;
        let step = b.rotation[i] * a.rotation[i].inverse();
        let q = UnitQuaternion::from_scaled_axis(step.scaled_axis() * s) * b.rotation[i];
        sim.state.rotation[i] = q;
        sim.state.d[i] = q * sim.geo.normal[i];
    }
    sim.stop_motion();
    sim.work.ready = false;
    let r_pred = residual_of(r)?;
    if r_pred.is_finite() && r_pred < r_current {
        Ok(true)
    } else {
        current.restore(r.sim_mut());
        Ok(false)
    }
}

/// Whether the whole model is in its reference configuration.
fn undeformed<R: Relaxable>(r: &R) -> bool {
    let (sim, owned) = (r.sim(), r.owned());
    let s = &sim.state;
    let here = owned
        .clone()
        .all(|i| s.x[i] == sim.geo.position[i] && s.d[i] == sim.geo.normal[i]);
    !r.any(!here)
}

fn solve_levels<R: Relaxable>(
    r: &mut R,
    levels: &[f64],
    params: &QuasiStaticParams,
    observer: &mut impl FnMut(&R, &Event<'_>) -> Flow,
) -> Result<Vec<LoadPathPoint>> {
    let mut path = Vec::with_capacity(levels.len());
    let sim = r.sim();
    // the a-priori estimate knows the rotary inertia in force, not the tangential mass:
    // its membrane bound grows by sqrt(β)
    let estimate = sim.critical_time_step() * sim.tangential_mass.sqrt();
    let plain = matches!(params.relaxation, Relaxation::Viscous { .. });
    let dt_crit = if params.measured_critical_step && !plain {
        let w = max_frequency_of(r, 60)?;
        if w > 0.0 {
            (2.0 / w).min(1.5 * estimate)
        } else {
            estimate
        }
    } else {
        estimate
    };
    let sim = r.sim();
    let dt0 = sim.params.time_step_safety * estimate;
    let dt_max = params.max_time_step_factor * dt_crit;
    let mut history: Vec<Snapshot> = Vec::new();
    if params.predictor && undeformed(r) && levels.first().is_some_and(|&l| l != 0.0) {
        history.push(Snapshot::of(r.sim(), 0.0));
    }
    let sim = r.sim();
    let mut adaptive = AdaptiveDamping::default();
    // largest strain energy of the converged levels so far [J], never below the energy of
    // a strain at round-off, `ε² E Σ t V0` (a zero-load level in the reference state has
    // strain energy ~1e-60 J and rounding forces that keep its kinetic energy above 1e-8 of it)
    let roundoff = f64::EPSILON
        * f64::EPSILON
        * sim.material.youngs_modulus
        * (0..sim.len())
            .map(|i| sim.geo.thickness[i] * sim.geo.area[i])
            .sum::<f64>();
    let mut path_energy: f64 = roundoff;
    for &lambda in levels {
        let start = Instant::now();
        let sim = r.sim_mut();
        sim.set_load_factor(Some(lambda));
        sim.stop_motion();
        // the strain energy the level starts from: what unloading has to get rid of
        let start_energy = strain_energy_of(r)
            .map_err(IntoShellError::into_shell)?
            .abs();
        let predicted = params.predictor && predict(r, &history, lambda)?;
        let sim = r.sim_mut();
        sim.dt = match params.relaxation {
            Relaxation::Viscous { .. } => dt0,
            Relaxation::AdaptiveViscous => dt_max,
            Relaxation::Kinetic | Relaxation::Fire => dt0.min(dt_max),
        };
        sim.params.damping = match params.relaxation {
            Relaxation::Viscous { coefficient } => coefficient,
            _ => 0.0,
        };
        if params.relaxation == Relaxation::AdaptiveViscous {
            adaptive.start(r)?;
        }
        let mut fire = Fire::new(params.fire, dt0.min(dt_max), dt_max);
        let mut ke_prev = 0.0;
        let mut steps = 0u64;
        let mut floor: Option<f64> = None;
        loop {
            r.relax_step()?;
            steps += 1;
            match params.relaxation {
                Relaxation::Viscous { .. } => {}
                Relaxation::AdaptiveViscous => adaptive.update(r),
                Relaxation::Kinetic => {
                    let ke = kinetic_energy_of(r);
                    if ke < ke_prev {
                        r.sim_mut().stop_motion();
                        ke_prev = 0.0;
                    } else {
                        ke_prev = ke;
                    }
                }
                Relaxation::Fire => fire.update(r),
            }
            if steps.is_multiple_of(params.check_interval) {
                let (r_abs, load) = residual_norms_of(r).map_err(IntoShellError::into_shell)?;
                let res = if load > 0.0 { r_abs / load } else { r_abs };
                if !res.is_finite() {
                    let s = &r.sim().state;
                    return Err(ShellError::Diverged {
                        step: s.step,
                        time: s.time,
                        particle: 0,
                    });
                }
                // the round-off floor, measured again every 20 checks while it matters
                if res >= params.tolerance
                    && (floor.is_none()
                        || steps.is_multiple_of(ROUNDOFF_CHECKS * params.check_interval))
                {
                    floor = Some(roundoff_residual_of(r).map_err(IntoShellError::into_shell)?);
                }
                if res < params.tolerance || floor.is_some_and(|f| r_abs <= f) {
                    let ke = kinetic_energy_of(r);
                    let se = strain_energy_of(r).map_err(IntoShellError::into_shell)?;
                    let reference = se.abs().max(start_energy).max(path_energy);
                    if ke <= params.kinetic_tolerance * reference {
                        path_energy = path_energy.max(se.abs());
                        let p = LoadPathPoint {
                            load_factor: lambda,
                            steps,
                            iterations: 0,
                            residual: res,
                            residual_history: Vec::new(),
                            kinetic_energy: ke,
                            strain_energy: se,
                            wall_s: start.elapsed().as_secs_f64(),
                            predicted,
                            cost: ImplicitCost {
                                residual_evaluations: steps,
                                ..ImplicitCost::default()
                            },
                        };
                        trace_event!(
                            load_factor = p.load_factor,
                            steps = p.steps,
                            residual = p.residual,
                            "quasi-static level converged"
                        );
                        let flow = observer(r, &Event::Level(&p))?;
                        path.push(p);
                        if r.any(flow.is_break()) {
                            return Ok(path);
                        }
                        break;
                    }
                }
                if steps >= params.max_steps_per_level {
                    return Err(ShellError::NotConverged {
                        load_factor: lambda,
                        steps,
                        residual: res,
                        tolerance: params.tolerance,
                    });
                }
            }
        }
        if params.predictor {
            history.push(Snapshot::of(r.sim(), lambda));
            if history.len() > 2 {
                history.remove(0);
            }
        }
    }
    Ok(path)
}

/// State of [`Relaxation::AdaptiveViscous`]: the configuration and the generalised
/// forces at the start of the level.
#[derive(Default)]
struct AdaptiveDamping {
    x0: Vec<Vector3<f64>>,
    q0: Vec<UnitQuaternion<f64>>,
    f0: Vec<Vector3<f64>>,
    t0: Vec<Vector3<f64>>,
}

impl AdaptiveDamping {
    fn start<R: Relaxable>(&mut self, r: &mut R) -> Result<()> {
        r.current_forces().map_err(IntoShellError::into_shell)?; // forces at the start of the level
        let sim = r.sim_mut();
        self.x0.clone_from(&sim.state.x);
        self.q0.clone_from(&sim.state.rotation);
        self.f0.clone_from(&sim.work.force);
        self.t0.clone_from(&sim.work.torque);
        sim.params.damping = 0.0;
        Ok(())
    }
    /// `c = 2 sqrt(uᵀ(f₀ - f) / uᵀMu)`; unchanged while the quotient is not positive.
    fn update<R: Relaxable>(&mut self, r: &mut R) {
        let sim = r.sim();
        let s = &sim.state;
        let (f, t) = (&sim.work.force, &sim.work.torque);
        let [num, den] = r.ordered_sum([0.0, 0.0], |range, [mut num, mut den]| {
            for i in range {
                if sim.inv_mass[i] == 0.0 {
                    continue;
                }
                let u = s.x[i] - self.x0[i];
                let th = (s.rotation[i] * self.q0[i].inverse()).scaled_axis();
                num += u.dot(&(self.f0[i] - f[i])) + th.dot(&(self.t0[i] - t[i]));
                den += u.dot(&sim.mass_times(i, u)) + th.norm_squared() / sim.inv_inertia[i];
            }
            [num, den]
        });
        if num > 0.0 && den > 0.0 {
            r.sim_mut().params.damping = 2.0 * (num / den).sqrt();
        }
    }
}

/// FIRE state.
struct Fire {
    p: FireParams,
    alpha: f64,
    positive_steps: u32,
    steps: u64,
    dt_max: f64,
    dt_min: f64,
}

impl Fire {
    fn new(p: FireParams, dt0: f64, dt_max: f64) -> Self {
        Self {
            p,
            alpha: p.alpha0,
            positive_steps: 0,
            steps: 0,
            dt_max,
            dt_min: 0.02 * dt0,
        }
    }

    /// Mass-weighted FIRE velocity update after a step.
    ///
    /// The power `P = f·v` and the norms `|ṽ|²`, `|f̃|²` are sums over the whole model
    /// ([`Relaxable::ordered_sum`]: on every rank of a distributed run the serial sums to the
    /// last bit, so every rank takes the serial decisions); the velocities are updated
    /// over the particles of this process.
    fn update<R: Relaxable>(&mut self, r: &mut R) {
        self.steps += 1;
        let owned = r.owned();
        let sim = r.sim();
        let (f, t) = (&sim.work.force, &sim.work.torque);
        let s = &sim.state;
        // power, |ṽ|² = Σ m v² + I ω², |f̃|² = Σ f²/m + τ²/I
        let [power, v2, f2] = r.ordered_sum([0.0; 3], |range, [mut power, mut v2, mut f2]| {
            for i in range {
                if sim.inv_mass[i] == 0.0 {
                    continue;
                }
                power += f[i].dot(&s.v[i]) + t[i].dot(&s.omega[i]);
                v2 += s.v[i].dot(&sim.mass_times(i, s.v[i]))
                    + s.omega[i].norm_squared() / sim.inv_inertia[i];
                f2 += f[i].dot(&sim.inv_mass_times(i, f[i]))
                    + t[i].norm_squared() * sim.inv_inertia[i];
            }
            [power, v2, f2]
        });
        let sim = r.sim_mut();
        if power > 0.0 {
            if f2 > 0.0 {
                let a = self.alpha;
                let scale = a * (v2 / f2).sqrt();
                let (f, t) = (&sim.work.force, &sim.work.torque);
                let pull: Vec<Vector3<f64>> = owned
                    .clone()
                    .map(|i| sim.inv_mass_times(i, f[i]) * scale)
                    .collect();
                let st = &mut sim.state;
                for (i, pull) in owned.zip(pull) {
                    st.v[i] = st.v[i] * (1.0 - a) + pull;
                    let w = st.omega[i] * (1.0 - a) + t[i] * (scale * sim.inv_inertia[i]);
                    st.omega[i] = w - st.d[i] * st.d[i].dot(&w);
                }
                let time = st.time;
                sim.constraints.apply(time, &mut st.v, &mut st.omega, &st.d);
            }
            self.positive_steps += 1;
            if self.positive_steps > self.p.n_min {
                sim.dt = (sim.dt * self.p.f_inc).min(self.dt_max);
                self.alpha *= self.p.f_alpha;
            }
        } else {
            trace_event!(step = self.steps, dt = sim.dt, "FIRE restart (power <= 0)");
            self.positive_steps = 0;
            if self.p.half_step_back {
                let h = 0.5 * sim.dt;
                let st = &mut sim.state;
                for i in owned {
                    st.x[i] -= st.v[i] * h;
                    let q = UnitQuaternion::from_scaled_axis(-st.omega[i] * h) * st.rotation[i];
                    st.rotation[i] = q;
                    st.d[i] = q * sim.geo.normal[i];
                }
                sim.work.ready = false;
            }
            if !(self.p.initial_delay && self.steps <= u64::from(self.p.n_min)) {
                sim.dt = (sim.dt * self.p.f_dec).max(self.dt_min);
            }
            self.alpha = self.p.alpha0;
            sim.stop_motion();
        }
    }
}
