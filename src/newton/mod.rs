//! Implicit static solvers on the particle equations: Newton–Raphson with load stepping
//! and line search, and arc-length continuation through limit points.
//!
//! They solve the same discrete equilibrium as the explicit step — the generalised forces
//! of [`crate::forces`] (symmetric form: the exact variation of the stored energy),
//! loads, and effects that give a tangent ([`crate::effects::Effect::tangent`]) — for
//! the free DOFs ([`dofs`]: constraints and linked translations eliminated exactly),
//! with the director updated by finite rotations composed onto the stored orientation.
//! The tangent ([`tangent`]) is the exact derivative of those forces, assembled on a
//! two-hop block pattern and factorised by a sparse LU ([`linear`]). A model without a
//! tangent is refused with [`crate::ShellError::NoTangent`] (dynamic relaxation,
//! [`crate::quasistatic`], handles it); an unconstrained rigid mode with
//! [`crate::ShellError::SingularTangent`] naming it.
//!
//! Measured costs against dynamic relaxation: docs/quasistatic.md.

pub mod arc_length;
pub mod dofs;
pub mod linear;
pub mod solver;
pub mod tangent;

use std::time::Instant;

pub use arc_length::{ArcLengthParams, ArcLengthPoint, follow};
pub use solver::{Cost, Implicit, Iterations, NewtonParams, iterate};

use crate::error::{Result, ShellError};
use crate::quasistatic::{LoadPathPoint, QuasiStaticParams, StaticSolver};
use crate::simulation::Simulation;

/// One converged load level of a Newton solve.
#[derive(Debug, Clone, PartialEq)]
pub struct NewtonPoint {
    /// Load factor `λ`.
    pub load_factor: f64,
    /// Relative residual before each iteration of the final attempt, and at the end
    /// (the convergence history).
    pub history: Vec<f64>,
    /// Load increments this level was cut into (1 = solved in one increment).
    pub increments: u32,
    /// Work spent on this level.
    pub cost: Cost,
    /// Strain energy at convergence \[J\].
    pub strain_energy: f64,
    /// Wall time spent on this level \[s\] (the first level includes the set-up).
    pub wall_s: f64,
}

/// Solve for static equilibrium at each load factor of `levels` in turn by
/// Newton–Raphson, each level starting from the previous converged state; a level that
/// does not converge within `params.max_iterations` is reached in halved increments
/// (up to `params.max_cutbacks` halvings). Loads are `λ ×` their nominal value, effects
/// see `λ` ([`crate::effects::StepContext::load_factor`]), as in
/// [`crate::quasistatic::solve`]. Velocities are zeroed; the load factor is restored.
///
/// Errors: [`ShellError::NoTangent`], [`ShellError::SingularTangent`],
/// [`ShellError::NotConverged`] (steps = iterations).
pub fn solve_levels(
    sim: &mut Simulation,
    levels: &[f64],
    params: &NewtonParams,
    mut observer: impl FnMut(&Simulation, &NewtonPoint),
) -> Result<Vec<NewtonPoint>> {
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
    let saved_factor = sim.load_factor;
    let start = Instant::now();
    let result = (|| {
        let mut imp = Implicit::new(sim)?;
        let mut out = Vec::with_capacity(levels.len());
        let mut current = sim.load_factor.unwrap_or(0.0);
        let mut t0 = start;
        for &target in levels {
            let before = imp.cost;
            let (history, increments) = reach(&mut imp, sim, current, target, params)?;
            current = target;
            let p = NewtonPoint {
                load_factor: target,
                history,
                increments,
                cost: imp.cost.since(&before),
                strain_energy: sim.strain_energy(),
                wall_s: t0.elapsed().as_secs_f64(),
            };
            t0 = Instant::now();
            observer(sim, &p);
            out.push(p);
        }
        Ok(out)
    })();
    sim.set_load_factor(saved_factor);
    sim.stop_motion();
    result
}

/// Go from the converged state at `from` to equilibrium at `to`, halving the increment
/// on failure; returns the last convergence history and the number of increments.
fn reach(
    imp: &mut Implicit,
    sim: &mut Simulation,
    from: f64,
    to: f64,
    params: &NewtonParams,
) -> Result<(Vec<f64>, u32)> {
    let mut base = solver::Config::of(sim);
    let mut lambda0 = from;
    let mut step = to - from;
    let mut cuts = 0u32;
    let mut increments = 0u32;
    loop {
        let lambda = if (lambda0 + step - to) * step.signum() >= 0.0 || step == 0.0 {
            to
        } else {
            lambda0 + step
        };
        sim.set_load_factor(Some(lambda));
        let it = match iterate(imp, sim, params) {
            Ok(i) => Some(i),
            Err(e @ ShellError::NoTangent { .. }) => return Err(e),
            Err(e @ ShellError::SingularTangent { .. }) if imp.cost.tangent_evaluations <= 1 => {
                return Err(e);
            }
            Err(_) => None,
        };
        let ok = it.as_ref().is_some_and(|i| i.converged);
        if ok {
            increments += 1;
            if lambda == to {
                return Ok((it.map(|i| i.history).unwrap_or_default(), increments));
            }
            lambda0 = lambda;
            base = solver::Config::of(sim);
        } else {
            cuts += 1;
            if cuts > params.max_cutbacks {
                let residual = it
                    .as_ref()
                    .and_then(|i| i.history.last().copied())
                    .unwrap_or(f64::NAN);
                base.restore(sim);
                return Err(ShellError::NotConverged {
                    load_factor: lambda,
                    steps: imp.cost.iterations,
                    residual,
                    tolerance: params.tolerance,
                });
            }
            base.restore(sim);
            step *= 0.5;
        }
    }
}

/// [`crate::quasistatic::solve`] with an implicit solver (`params.solver`): the converged
/// levels as [`LoadPathPoint`]s, `steps` counting residual evaluations.
pub(crate) fn solve_path(
    sim: &mut Simulation,
    levels: &[f64],
    params: &QuasiStaticParams,
    mut observer: impl FnMut(&Simulation, &LoadPathPoint),
) -> Result<Vec<LoadPathPoint>> {
    let point = |p: &NewtonPoint, extra: &Cost| LoadPathPoint {
        load_factor: p.load_factor,
        steps: p.cost.residual_evaluations + extra.residual_evaluations,
        iterations: p.cost.iterations + extra.iterations,
        residual: p.history.last().copied().unwrap_or(f64::NAN),
        kinetic_energy: 0.0,
        strain_energy: p.strain_energy,
        wall_s: p.wall_s,
        predicted: false,
    };
    match params.solver {
        StaticSolver::ArcLength => arc_length_levels(sim, levels, params, &mut observer, point),
        _ => {
            let pts = solve_levels(sim, levels, &params.newton, |s, p| {
                observer(s, &point(p, &Cost::default()))
            })?;
            Ok(pts.iter().map(|p| point(p, &Cost::default())).collect())
        }
    }
}

/// Arc-length steps from level to level; each requested level is then reached by
/// Newton iterations at that load factor from the last arc-length point beyond it.
fn arc_length_levels(
    sim: &mut Simulation,
    levels: &[f64],
    params: &QuasiStaticParams,
    observer: &mut impl FnMut(&Simulation, &LoadPathPoint),
    point: impl Fn(&NewtonPoint, &Cost) -> LoadPathPoint,
) -> Result<Vec<LoadPathPoint>> {
    let saved_factor = sim.load_factor;
    let mut out = Vec::new();
    let mut current = sim.load_factor.unwrap_or(0.0);
    let result = (|| {
        for &target in levels {
            let start = Instant::now();
            let mut spent = Cost::default();
            let mut al = ArcLengthParams::new();
            al.initial_increment = (target - current) / 4.0;
            if al.initial_increment != 0.0 {
                let before = solver::Config::of(sim);
                let mut last = current;
                let pts = follow(sim, &al, |s, p| {
                    last = p.load_factor;
                    let _ = s;
                    if (p.load_factor - target) * al.initial_increment.signum() >= 0.0 {
                        std::ops::ControlFlow::Break(())
                    } else {
                        std::ops::ControlFlow::Continue(())
                    }
                });
                match pts {
                    Ok(p) => {
                        for q in &p {
                            spent.iterations += q.cost.iterations;
                            spent.residual_evaluations += q.cost.residual_evaluations;
                        }
                    }
                    Err(e) => {
                        before.restore(sim);
                        return Err(e);
                    }
                }
                current = last;
            }
            sim.set_load_factor(Some(current));
            let mut p = solve_levels(sim, &[target], &params.newton, |_, _| {})?
                .pop()
                .ok_or(ShellError::NotConverged {
                    load_factor: target,
                    steps: 0,
                    residual: f64::NAN,
                    tolerance: params.newton.tolerance,
                })?;
            p.wall_s = start.elapsed().as_secs_f64();
            let lp = point(&p, &spent);
            observer(sim, &lp);
            out.push(lp);
            current = target;
        }
        Ok(())
    })();
    sim.set_load_factor(saved_factor);
    sim.stop_motion();
    result.map(|_| out)
}
