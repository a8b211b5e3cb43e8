//! Implicit static solvers on the particle equations: Newton–Raphson with load stepping,
//! and arc-length continuation through limit points.
//!
//! They solve the same discrete equilibrium `r(q, λ) = 0` as the explicit step — the
//! generalised forces of [`crate::shell`] (the exact variation of the stored energy),
//! the loads at `λ ×` their nominal value, and the effects that give a tangent
//! ([`crate::model::Effect::tangent`]) — for the free DOFs `q` (`dofs`: constraints and
//! linked translations eliminated exactly), with the director updated by finite
//! rotations composed onto the stored orientation. The tangent `K = -∂r/∂q` (`tangent`)
//! is the exact derivative of those forces, assembled on the block pattern of the
//! particle graph and solved by a sparse Cholesky/LU factorisation (`linear`). A model
//! without a tangent is refused with [`ShellError::NoTangent`] (dynamic relaxation
//! handles it); an unconstrained rigid mode the loads push on with
//! [`ShellError::SingularTangent`] naming it.
//!
//! Measured costs against dynamic relaxation: docs/quasistatic.md.

mod arc_length;
mod dofs;
pub(crate) mod linear;
mod modal;
mod solver;
mod tangent;

use std::time::Instant;

pub use arc_length::{ArcLengthParams, ArcLengthPoint, follow};
pub use modal::{ModalParams, Mode, Modes, natural_modes};
pub use solver::{Implicit, ImplicitCost, LinearSolver, NewtonParams};

use super::observer::{Event, Flow};
use super::quasistatic::{LoadPathPoint, QuasiStaticParams, StaticSolver};
use crate::error::{Result, ShellError};
use crate::solve::Simulation;
use solver::{Config, iterate};

/// [`crate::solve::solve`] with an implicit solver (`params.solver` is not
/// [`StaticSolver::Relaxation`]): the converged levels as [`LoadPathPoint`]s, with
/// `steps` counting residual evaluations. Velocities are zeroed; the load factor is
/// restored.
pub(crate) fn solve_path(
    sim: &mut Simulation,
    levels: &[f64],
    params: &QuasiStaticParams,
    observer: &mut impl FnMut(&Simulation, &Event<'_>) -> Flow,
) -> Result<Vec<LoadPathPoint>> {
    params.newton.validate()?;
    let saved_factor = sim.load_factor;
    let result = (|| {
        let start = Instant::now();
        let mut imp = Implicit::new(sim)?;
        imp.set_linear_solver(params.newton.linear_solver);
        let mut path = Vec::with_capacity(levels.len());
        let mut current = sim.load_factor.unwrap_or(0.0);
        let mut t0 = start;
        for &target in levels {
            let before = imp.cost;
            if params.solver == StaticSolver::ArcLength && target != current {
                current = arc_length_towards(sim, current, target, &mut imp)?;
            }
            let (history, _) = reach(&mut imp, sim, current, target, &params.newton)?;
            current = target;
            let cost = imp.cost.since(&before);
            let p = LoadPathPoint {
                load_factor: target,
                steps: cost.residual_evaluations,
                iterations: cost.iterations,
                residual: history.last().copied().unwrap_or(f64::NAN),
                residual_history: history,
                kinetic_energy: 0.0,
                strain_energy: sim.strain_energy(),
                wall_s: t0.elapsed().as_secs_f64(),
                predicted: false,
                cost,
            };
            t0 = Instant::now();
            let flow = observer(sim, &Event::Level(&p))?;
            path.push(p);
            if flow.is_break() {
                break;
            }
        }
        Ok(path)
    })();
    sim.set_load_factor(saved_factor);
    sim.stop_motion();
    result
}

/// Go from the converged state at `from` to equilibrium at `to` by Newton, halving the
/// increment on failure and doubling it again after an increment that took at most five
/// iterations (the first increment is at most twice the last one that converged);
/// returns the last convergence history and the number of increments.
fn reach(
    imp: &mut Implicit,
    sim: &mut Simulation,
    from: f64,
    to: f64,
    params: &NewtonParams,
) -> Result<(Vec<f64>, u32)> {
    let mut base = Config::of(sim);
    let mut lambda0 = from;
    // start from twice the last increment that converged (a level no larger in one go)
    let mut step = match imp.last_increment {
        Some(s) if 2.0 * s < (to - from).abs() => 2.0 * s * (to - from).signum(),
        _ => to - from,
    };
    let mut cuts = 0u32;
    let mut increments = 0u32;
    loop {
        let lambda = if step == 0.0 || (lambda0 + step - to) * step.signum() >= 0.0 {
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
        if let Some(i) = it.as_ref().filter(|i| i.converged) {
            increments += 1;
            imp.last_increment = Some((lambda - lambda0).abs());
            if lambda == to {
                return Ok((i.history.clone(), increments));
            }
            lambda0 = lambda;
            base = Config::of(sim);
            cuts = 0;
            // an easy increment lets the next one grow back
            if i.history.len() <= 6 {
                step *= 2.0;
            }
            continue;
        }
        cuts += 1;
        base.restore(sim);
        if cuts > params.max_cutbacks {
            return Err(ShellError::NotConverged {
                load_factor: lambda,
                steps: imp.cost.iterations,
                residual: it
                    .as_ref()
                    .and_then(|i| i.history.last().copied())
                    .unwrap_or(f64::NAN),
                tolerance: params.tolerance,
            });
        }
        step *= 0.5;
    }
}

/// Arc-length steps from the converged state at `from` until the path passes `to`
/// (first arc length: a quarter of the load increment); returns the load factor
/// reached, from which Newton then goes to `to` itself.
fn arc_length_towards(sim: &mut Simulation, from: f64, to: f64, imp: &mut Implicit) -> Result<f64> {
    let al = ArcLengthParams {
        initial_increment: (to - from) / 4.0,
        ..ArcLengthParams::new()
    };
    let dir = al.initial_increment.signum();
    let before = Config::of(sim);
    let mut last = from;
    let run = arc_length::follow_with(imp, sim, &al, &mut |_, e| {
        if let Event::PathStep(p) = e {
            last = p.load_factor;
            if (p.load_factor - to) * dir >= 0.0 {
                return Ok(std::ops::ControlFlow::Break(()));
            }
        }
        Ok(std::ops::ControlFlow::Continue(()))
    });
    if let Err(e) = run {
        before.restore(sim);
        return Err(e);
    }
    Ok(last)
}
