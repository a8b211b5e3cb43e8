//! Quasi-static solutions by dynamic relaxation: the load is stepped through the levels of
//! a load path and at each level the damped explicit dynamics is run until the
//! out-of-balance force has died out.
//!
//! Stop rule (METHOD.md §8): a level has converged when the relative residual of the free
//! DOFs, [`Simulation::residual`], is below `tolerance` **and** the kinetic energy is below
//! `kinetic_tolerance ×` the strain energy — never on a displacement plateau alone.
//!
//! Three relaxation schemes ([`Relaxation`]):
//! * `Viscous` — plain mass-proportional damping `c` (the baseline; `c ≈ 2 ω₁` is
//!   critical for the lowest mode, which the user must know);
//! * `Kinetic` — undamped motion, all velocities zeroed at every kinetic-energy peak;
//! * `Fire` — the FIRE scheme (Bitzek et al. 2006) in mass-weighted coordinates:
//!   velocities are steered toward the force while the power `f·v` stays positive, and
//!   zeroed (with a shorter step) when it turns negative; the step grows back up to
//!   `max_time_step_factor ×` the critical estimate.
//!
//! Statics do not depend on the inertia, so by default the rotary inertia is balanced
//! against the translational one ([`crate::integrator::balanced_rotary_scaling`]), which
//! lifts the bending bound on the time step; the simulation's own scaling is restored
//! afterwards.

use std::time::Instant;

use crate::error::{Result, ShellError};
use crate::integrator::balanced_rotary_scaling;
use crate::simulation::Simulation;

/// The relaxation scheme.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Relaxation {
    /// Mass-proportional damping with coefficient `c` \[1/s\].
    Viscous {
        /// Damping coefficient \[1/s\].
        coefficient: f64,
    },
    /// Kinetic damping: velocities zeroed at kinetic-energy peaks.
    Kinetic,
    /// FIRE (the default).
    Fire,
}

/// Parameters of a quasi-static solve.
#[derive(Debug, Clone, PartialEq)]
pub struct QuasiStaticParams {
    /// Relative residual at which a level has converged \[-\]. Default 1e-5.
    pub tolerance: f64,
    /// Kinetic energy at convergence, relative to the strain energy \[-\]. Default 1e-8.
    pub kinetic_tolerance: f64,
    /// Step budget per load level. Default 2,000,000.
    pub max_steps_per_level: u64,
    /// Steps between residual checks. Default 50.
    pub check_interval: u64,
    /// Relaxation scheme. Default [`Relaxation::Fire`].
    pub relaxation: Relaxation,
    /// Balance the rotary inertia against the translational one during the solve.
    /// Default `true`.
    pub balance_rotary_inertia: bool,
    /// FIRE: largest time step as a fraction of the critical step. Default 0.9.
    pub max_time_step_factor: f64,
    /// Measure the critical step `2/ω_max` of the model (with the rotary inertia in force
    /// during the solve) by power iteration ([`Simulation::estimate_max_frequency`], 60
    /// products, about 60 steps' worth of work) at the start of the solve, and use
    /// `min(measured, 1.5 × estimate)` instead of the a-priori estimate
    /// [`Simulation::critical_time_step`] as the critical step bounding FIRE's largest step
    /// (the estimate is conservative by ≈ 25 % on flat strips, see docs/performance.md).
    /// The measurement is about the undeformed state; FIRE's step reduction on negative
    /// power handles stiffening. Default `false`.
    pub measured_critical_step: bool,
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
            balance_rotary_inertia: true,
            max_time_step_factor: 0.9,
            measured_critical_step: false,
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
        if let Relaxation::Viscous { coefficient } = self.relaxation {
            if !(coefficient.is_finite() && coefficient > 0.0) {
                return bad(
                    "coefficient",
                    coefficient,
                    "viscous damping must be finite and > 0",
                );
            }
        }
        Ok(())
    }
}

/// One converged point of the load path.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadPathPoint {
    /// Load factor `λ` (loads are `λ ×` their nominal value).
    pub load_factor: f64,
    /// Steps spent on this level.
    pub steps: u64,
    /// Relative residual reached.
    pub residual: f64,
    /// Kinetic energy at convergence \[J\].
    pub kinetic_energy: f64,
    /// Strain energy at convergence \[J\].
    pub strain_energy: f64,
    /// Wall time spent on this level \[s\].
    pub wall_s: f64,
}

/// Solve for static equilibrium at each load factor of `levels` in turn (each level
/// starts from the previous one), calling `observer` after each converged level.
///
/// Returns [`ShellError::NotConverged`] if a level exhausts its step budget, and
/// [`ShellError::Diverged`] if the solution blows up.
pub fn solve(
    sim: &mut Simulation,
    levels: &[f64],
    params: &QuasiStaticParams,
    mut observer: impl FnMut(&Simulation, &LoadPathPoint),
) -> Result<Vec<LoadPathPoint>> {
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
    let saved_alpha = sim.params.rotary_inertia_scaling;
    let saved_dt = sim.dt;
    let saved_damping = sim.params.damping;
    let saved_factor = sim.load_factor;
    if params.balance_rotary_inertia {
        let t_min = sim
            .geo
            .thickness
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min);
        let alpha = balanced_rotary_scaling(sim.geo.h, t_min).max(saved_alpha);
        sim.set_rotary_scaling(alpha)?;
    }
    let result = solve_levels(sim, levels, params, &mut observer);
    // restore the dynamic set-up whatever happened
    if params.balance_rotary_inertia {
        sim.set_rotary_scaling(saved_alpha)?;
    }
    sim.dt = saved_dt;
    sim.params.damping = saved_damping;
    sim.set_load_factor(saved_factor);
    sim.stop_motion();
    result
}

fn solve_levels(
    sim: &mut Simulation,
    levels: &[f64],
    params: &QuasiStaticParams,
    observer: &mut impl FnMut(&Simulation, &LoadPathPoint),
) -> Result<Vec<LoadPathPoint>> {
    let mut path = Vec::with_capacity(levels.len());
    let estimate = sim.critical_time_step();
    let dt_crit = if params.measured_critical_step
        && !matches!(params.relaxation, Relaxation::Viscous { .. })
    {
        let w = sim.estimate_max_frequency(60)?;
        if w > 0.0 {
            (2.0 / w).min(1.5 * estimate)
        } else {
            estimate
        }
    } else {
        estimate
    };
    let dt0 = sim.params.time_step_safety * estimate;
    for &lambda in levels {
        let start = Instant::now();
        sim.set_load_factor(Some(lambda));
        sim.stop_motion();
        sim.dt = dt0;
        sim.params.damping = match params.relaxation {
            Relaxation::Viscous { coefficient } => coefficient,
            _ => 0.0,
        };
        let mut fire = Fire::new(dt0, params.max_time_step_factor * dt_crit);
        let mut ke_prev = 0.0;
        let mut steps = 0u64;
        loop {
            sim.step()?;
            steps += 1;
            match params.relaxation {
                Relaxation::Viscous { .. } => {}
                Relaxation::Kinetic => {
                    let ke = sim.kinetic_energy();
                    if ke < ke_prev {
                        sim.stop_motion();
                        ke_prev = 0.0;
                    } else {
                        ke_prev = ke;
                    }
                }
                Relaxation::Fire => fire.update(sim),
            }
            if steps % params.check_interval == 0 {
                let r = sim.residual();
                if r < params.tolerance {
                    let ke = sim.kinetic_energy();
                    let se = sim.strain_energy();
                    if ke <= params.kinetic_tolerance * se.abs().max(f64::MIN_POSITIVE) {
                        let p = LoadPathPoint {
                            load_factor: lambda,
                            steps,
                            residual: r,
                            kinetic_energy: ke,
                            strain_energy: se,
                            wall_s: start.elapsed().as_secs_f64(),
                        };
                        observer(sim, &p);
                        path.push(p);
                        break;
                    }
                }
                if steps >= params.max_steps_per_level {
                    return Err(ShellError::NotConverged {
                        load_factor: lambda,
                        steps,
                        residual: r,
                        tolerance: params.tolerance,
                    });
                }
            }
        }
    }
    Ok(path)
}

/// FIRE state (Bitzek et al. 2006, standard parameters).
struct Fire {
    alpha: f64,
    positive_steps: u32,
    dt_max: f64,
    dt_min: f64,
}

impl Fire {
    const N_MIN: u32 = 5;
    const F_INC: f64 = 1.1;
    const F_DEC: f64 = 0.5;
    const ALPHA0: f64 = 0.1;
    const F_ALPHA: f64 = 0.99;

    fn new(dt0: f64, dt_max: f64) -> Self {
        Self {
            alpha: Self::ALPHA0,
            positive_steps: 0,
            dt_max,
            dt_min: 0.02 * dt0,
        }
    }

    /// Mass-weighted FIRE velocity update after a step.
    fn update(&mut self, sim: &mut Simulation) {
        let n = sim.len();
        let (f, t) = (&sim.work.force, &sim.work.torque);
        let s = &sim.state;
        let mut power = 0.0;
        let mut v2 = 0.0; // |ṽ|² = Σ m v² + I ω²
        let mut f2 = 0.0; // |f̃|² = Σ f²/m + τ²/I
        for i in 0..n {
            if sim.inv_mass[i] == 0.0 {
                continue;
            }
            power += f[i].dot(&s.v[i]) + t[i].dot(&s.omega[i]);
            v2 += s.v[i].norm_squared() / sim.inv_mass[i]
                + s.omega[i].norm_squared() / sim.inv_inertia[i];
            f2 += f[i].norm_squared() * sim.inv_mass[i] + t[i].norm_squared() * sim.inv_inertia[i];
        }
        if power > 0.0 {
            if f2 > 0.0 {
                let a = self.alpha;
                let scale = a * (v2 / f2).sqrt();
                let st = &mut sim.state;
                for i in 0..n {
                    st.v[i] = st.v[i] * (1.0 - a) + f[i] * (scale * sim.inv_mass[i]);
                    let w = st.omega[i] * (1.0 - a) + t[i] * (scale * sim.inv_inertia[i]);
                    st.omega[i] = w - st.d[i] * st.d[i].dot(&w);
                }
                let time = st.time;
                sim.constraints.apply(time, &mut st.v, &mut st.omega, &st.d);
            }
            self.positive_steps += 1;
            if self.positive_steps > Self::N_MIN {
                sim.dt = (sim.dt * Self::F_INC).min(self.dt_max);
                self.alpha *= Self::F_ALPHA;
            }
        } else {
            self.positive_steps = 0;
            sim.dt = (sim.dt * Self::F_DEC).max(self.dt_min);
            self.alpha = Self::ALPHA0;
            sim.stop_motion();
        }
    }
}
