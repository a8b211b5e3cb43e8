//! Arc-length continuation (Crisfield's cylindrical arc length) through limit points and
//! snap-backs, with automatic step-length control.
//!
//! The load factor `λ` becomes an unknown. With `Δq`, `Δλ` the increments of the current
//! step from the last converged point, each iteration solves, with one factorisation of
//! the tangent `K`, `K δq_r = r` (the out-of-balance force) and `K δq_t = f` (the load
//! pattern `f = ∂r/∂λ = r(λ + 1) - r(λ)`, exact since loads and follower pressures are
//! linear in `λ`), and takes `δq = δq_r + δλ δq_t` with `δλ` the root of
//! `|Δq + δq|² = Δl²` closest in direction to `Δq` (the angle criterion, which follows
//! snap-backs). The norm weights rotations by the smoothing length `h` squared (so that
//! both parts are lengths). The predictor of a step is `Δq = Δλ δq_t` with the sign of
//! `Δλ` that continues the previous step's direction. The arc length is scaled after
//! every converged step by `sqrt(N_d / N)` (`N` iterations taken, `N_d` desired, growth
//! clamped to [0.5, 2]) and halved when a step fails (no real root, no convergence).

use std::time::Instant;

use super::solver::{Config, Implicit, ImplicitCost};
use crate::error::{Result, ShellError};
use crate::solve::Simulation;
use crate::solve::{Event, Flow};

/// Parameters of an arc-length solve.
#[derive(Debug, Clone, PartialEq)]
pub struct ArcLengthParams {
    /// Load-factor increment `Δλ` of the first step \[-\]; sets the first arc length.
    /// Default 0.05.
    pub initial_increment: f64,
    /// Relative residual at which a step has converged, normalised by the load pattern
    /// at `λ = 1` \[-\]. Default 1e-8.
    pub tolerance: f64,
    /// Accepted residual once it has stopped falling (round-off floor) \[-\]. Default 1e-5.
    pub floor_tolerance: f64,
    /// Desired iterations per step `N_d`. Default 5.
    pub desired_iterations: u32,
    /// Iterations before a step is retried with half the arc length. Default 20.
    pub max_iterations: u32,
    /// Largest arc length over the first one \[-\]. Default 10.
    pub max_growth: f64,
    /// Halvings of the arc length in a row before giving up. Default 12.
    pub max_cutbacks: u32,
    /// Steps to take at most. Default 500.
    pub max_steps: u32,
    /// How each iteration's linear system is solved (as
    /// [`crate::solve::NewtonParams::linear_solver`]). Default
    /// [`crate::solve::LinearSolver::Direct`].
    pub linear_solver: super::LinearSolver,
}

impl Default for ArcLengthParams {
    fn default() -> Self {
        Self::new()
    }
}

impl ArcLengthParams {
    /// The defaults listed on each field.
    pub fn new() -> Self {
        Self {
            initial_increment: 0.05,
            tolerance: 1e-8,
            floor_tolerance: 1e-5,
            desired_iterations: 5,
            max_iterations: 20,
            max_growth: 10.0,
            max_cutbacks: 12,
            max_steps: 500,
            linear_solver: super::LinearSolver::Direct,
        }
    }
    fn validate(&self) -> Result<()> {
        self.linear_solver.validate()?;
        for (name, v) in [
            ("arc_length.initial_increment", self.initial_increment),
            ("arc_length.tolerance", self.tolerance),
            ("arc_length.floor_tolerance", self.floor_tolerance),
            ("arc_length.max_growth", self.max_growth),
        ] {
            if !(v.is_finite() && v != 0.0) || (name != "arc_length.initial_increment" && v < 0.0) {
                return Err(ShellError::InvalidParameter {
                    name,
                    value: v,
                    reason: "must be finite and non-zero (and > 0 unless an increment)",
                });
            }
        }
        if self.desired_iterations == 0 || self.max_iterations == 0 {
            return Err(ShellError::InvalidParameter {
                name: "arc_length iterations",
                value: 0.0,
                reason: "must be >= 1",
            });
        }
        Ok(())
    }
}

/// One converged point of an arc-length path.
#[derive(Debug, Clone, PartialEq)]
pub struct ArcLengthPoint {
    /// Step number (1-based).
    pub step: u32,
    /// Load factor `λ` reached.
    pub load_factor: f64,
    /// Arc length of this step (weighted DOF norm) \[m\].
    pub arc_length: f64,
    /// Relative residual before each iteration and at the end.
    pub history: Vec<f64>,
    /// Work spent on this step (failed attempts included).
    pub cost: ImplicitCost,
    /// Wall time of this step \[s\].
    pub wall_s: f64,
}

/// Weighted dot product: translations as they are, rotations times `h²`.
fn dot(w: &[f64], a: &[f64], b: &[f64]) -> f64 {
    w.iter().zip(a).zip(b).map(|((w, a), b)| w * a * b).sum()
}

/// Follow the equilibrium path from the current state and load factor (0 if none is
/// set) by arc-length steps, calling `observer` with [`Event::PathStep`] after every
/// converged step, until it returns `Ok(ControlFlow::Break(()))` (or an error, which is
/// returned) or `params.max_steps` steps are taken. Loads and effects are scaled by `λ`
/// as in [`crate::solve::solve`]; the load factor stays set to the last `λ` (also the
/// last point's [`ArcLengthPoint::load_factor`]), velocities are zeroed.
///
/// # Errors
///
/// [`ShellError::InvalidParameter`] for bad parameters, [`ShellError::NoTangent`] and
/// [`ShellError::SingularTangent`] as for the Newton solver
/// ([`crate::solve::StaticSolver::Newton`]), [`ShellError::NotConverged`] when the arc
/// length has been halved `max_cutbacks` times in a row (the state is then the last
/// converged point).
pub fn follow(
    sim: &mut Simulation,
    params: &ArcLengthParams,
    mut observer: impl FnMut(&Simulation, &Event<'_>) -> Flow,
) -> Result<Vec<ArcLengthPoint>> {
    params.validate()?;
    let mut imp = Implicit::new(sim)?;
    imp.set_linear_solver(params.linear_solver);
    let out = follow_with(&mut imp, sim, params, &mut observer);
    sim.stop_motion();
    out
}

/// [`follow`] with the solver workspace `imp` of this model.
pub(super) fn follow_with(
    imp: &mut Implicit,
    sim: &mut Simulation,
    params: &ArcLengthParams,
    observer: &mut impl FnMut(&Simulation, &Event<'_>) -> Flow,
) -> Result<Vec<ArcLengthPoint>> {
    params.validate()?;
    let nd = imp.ndof();
    let h = sim.geo.h;
    let mut w = vec![1.0; nd];
    for m in 0..sim.len() {
        for (g, _, rot) in imp.dofs().local(m) {
            if rot {
                w[g] = h * h;
            }
        }
    }
    let mut lambda = sim.load_factor.unwrap_or(0.0);
    let mut out = Vec::new();
    let mut dl: Option<f64> = None;
    let mut dl_max = f64::INFINITY;
    let mut prev: Option<Vec<f64>> = None;
    let (mut r, mut r1, mut f) = (vec![0.0; nd], vec![0.0; nd], vec![0.0; nd]);
    // the load pattern at λ = 1 in the reference state: the residual's scale
    sim.set_load_factor(Some(lambda + 1.0));
    imp.residual(sim, &mut r1);
    sim.set_load_factor(Some(lambda));
    imp.residual(sim, &mut r);
    let scale = {
        let d: Vec<f64> = r1.iter().zip(&r).map(|(a, b)| a - b).collect();
        let s = dot(&inv_weights(&w, h), &d, &d).sqrt();
        if s > 0.0 { s } else { 1.0 }
    };
    let rel_of = |r: &[f64]| dot(&inv_weights(&w, h), r, r).sqrt() / scale;
    for step in 1..=params.max_steps {
        let start = Instant::now();
        let before = imp.cost;
        let base = Config::of(sim);
        let lambda0 = lambda;
        let mut cuts = 0u32;
        let (history, dq_total) = loop {
            base.restore(sim);
            lambda = lambda0;
            // load pattern and tangent at the converged point
            load_pattern(imp, sim, lambda, &mut r, &mut r1, &mut f);
            let (mut dqt, _) = imp.newton_step(sim, &f)?;
            let nt = dot(&w, &dqt, &dqt).sqrt();
            let len = *dl.get_or_insert_with(|| {
                let l = params.initial_increment.abs() * nt;
                dl_max = params.max_growth * l;
                l
            });
            let sign = match &prev {
                Some(p) if dot(&w, p, &dqt) < 0.0 => -1.0,
                Some(_) => 1.0,
                None => params.initial_increment.signum(),
            };
            let dlam = sign * len / nt;
            dqt.iter_mut().for_each(|v| *v *= dlam);
            let mut dq = dqt;
            imp.apply(sim, &dq, 1.0);
            lambda += dlam;
            let mut history = Vec::new();
            let mut converged = false;
            for _ in 0..params.max_iterations {
                load_pattern(imp, sim, lambda, &mut r, &mut r1, &mut f);
                let rel = rel_of(&r);
                history.push(rel);
                let n = history.len();
                if rel < params.tolerance
                    || (n >= 2
                        && imp.at_floor(
                            sim,
                            rel,
                            [history[0], history[n - 2]],
                            params.floor_tolerance,
                        ))
                {
                    converged = true;
                    break;
                }
                if !rel.is_finite() {
                    break;
                }
                let (dqr, tangent) = match imp.newton_step(sim, &r) {
                    Ok(v) => v,
                    Err(_) => break,
                };
                let mut dqt = f.clone();
                imp.solve_with(&tangent, &mut dqt)?;
                // |Δq + δq_r + δλ δq_t|² = Δl²
                let base_v: Vec<f64> = dq.iter().zip(&dqr).map(|(a, b)| a + b).collect();
                let a = dot(&w, &dqt, &dqt);
                let b = 2.0 * dot(&w, &base_v, &dqt);
                let c = dot(&w, &base_v, &base_v) - len * len;
                let disc = b * b - 4.0 * a * c;
                if !(disc >= 0.0 && a > 0.0) {
                    break;
                }
                let sq = disc.sqrt();
                let roots = [(-b + sq) / (2.0 * a), (-b - sq) / (2.0 * a)];
                let score = |dl: f64| -> f64 {
                    dq.iter()
                        .zip(&base_v)
                        .zip(&dqt)
                        .zip(&w)
                        .map(|(((d, bv), t), w)| w * d * (bv + dl * t))
                        .sum()
                };
                let dlam = if score(roots[0]) >= score(roots[1]) {
                    roots[0]
                } else {
                    roots[1]
                };
                let delta: Vec<f64> = dqr.iter().zip(&dqt).map(|(a, t)| a + dlam * t).collect();
                imp.apply(sim, &delta, 1.0);
                dq.iter_mut().zip(&delta).for_each(|(d, e)| *d += e);
                lambda += dlam;
            }
            if converged {
                break (history, dq);
            }
            cuts += 1;
            if cuts > params.max_cutbacks {
                base.restore(sim);
                sim.set_load_factor(Some(lambda0));
                return Err(ShellError::NotConverged {
                    load_factor: lambda,
                    steps: imp.cost.iterations,
                    residual: history.last().copied().unwrap_or(f64::NAN),
                    tolerance: params.tolerance,
                });
            }
            dl = Some(len * 0.5);
        };
        let len = dl.unwrap_or(0.0);
        let n = history.len().max(1) as f64;
        let grow = (params.desired_iterations as f64 / n)
            .sqrt()
            .clamp(0.5, 2.0);
        dl = Some((len * grow).min(dl_max));
        prev = Some(dq_total);
        let p = ArcLengthPoint {
            step,
            load_factor: lambda,
            arc_length: len,
            history,
            cost: imp.cost.since(&before),
            wall_s: start.elapsed().as_secs_f64(),
        };
        let flow = observer(sim, &Event::PathStep(&p))?;
        out.push(p);
        if flow.is_break() {
            break;
        }
    }
    Ok(out)
}

/// `1/w` per DOF with the rotation weight `h²` turned into `1/h²` (residual torques over
/// `h` have the units of force).
fn inv_weights(w: &[f64], h: f64) -> Vec<f64> {
    w.iter()
        .map(|&v| if v == 1.0 { 1.0 } else { 1.0 / (h * h) })
        .collect()
}

/// The residual `r` at `λ` and the load pattern `f = r(λ + 1) - r(λ)` (the state's
/// forces are left evaluated at `λ`).
fn load_pattern(
    imp: &mut Implicit,
    sim: &mut Simulation,
    lambda: f64,
    r: &mut [f64],
    r1: &mut [f64],
    f: &mut [f64],
) {
    sim.set_load_factor(Some(lambda + 1.0));
    imp.residual(sim, r1);
    sim.set_load_factor(Some(lambda));
    imp.residual(sim, r);
    for ((f, a), b) in f.iter_mut().zip(r1.iter()).zip(r.iter()) {
        *f = a - b;
    }
}
