//! Quasi-static solver: the default scheme (FIRE, balanced rotary inertia, measured critical
//! step, predictor) reaches the same equilibrium as plain viscous dynamic relaxation on a
//! small cantilever in at least ten times fewer steps, and so do the other schemes; a
//! too-small step budget gives `NotConverged`; the power-iteration frequency estimate is
//! consistent with the stability of the explicit scheme; a follower pressure follows the
//! load factor and counts in the residual's normalisation.

use shellsph::prelude::*;
use shellsph::solve::{Event, keep_going};
use shellsph::solve::{FireParams, QuasiStaticParams, Relaxation, solve};
use std::ops::ControlFlow;

const L: f64 = 2.0;
const T: f64 = 0.1;
const E: f64 = 1.2e6;
const RHO: f64 = 1.0;

/// A 2 m × 0.5 m cantilever strip (E = 1.2 MPa, t = 0.1 m), clamped at x = 0, with a
/// transverse line force at the tip.
fn cantilever() -> (Simulation, usize) {
    cantilever_of(T, 0.2)
}

/// The cantilever with thickness `t` \[m\] and tip line force `q` \[N/m\].
fn cantilever_of(t: f64, q: f64) -> (Simulation, usize) {
    let cloud = shellsph::model::rectangle_with_spacing(L, 0.5, 0.1).expect("geometry");
    let root = cloud.indices("edge_x0").expect("set").to_vec();
    let tip = cloud.set("edge_x1").expect("set").clone();
    let probe = tip.indices[tip.len() / 2];
    let sim = SimulationBuilder::new()
        .particles(cloud)
        .thickness(t)
        .material(SaintVenantKirchhoff::new(E, 0.0, RHO).expect("material"))
        .constraint(Constraint::clamped(root))
        .load(Load::LineForce {
            set: tip,
            force_per_length: Vector3::new(0.0, 0.0, q),
            time_function: TimeFunction::Constant,
        })
        .build()
        .expect("simulation");
    (sim, probe)
}

/// Lowest bending frequency of the clamped strip of thickness `t` as a beam,
/// `ω₁ = 1.875² √(EI/(ρ t L⁴))` [rad/s] (per unit width), used only to set the plain
/// scheme's damping `c = 2 ω₁`.
fn omega1_of(t: f64) -> f64 {
    1.875_f64.powi(2) * (E * t.powi(3) / 12.0 / (RHO * t * L.powi(4))).sqrt()
}

/// Solve the cantilever of thickness `t` and tip load `q` on `levels` with `params`: (tip
/// deflection, total steps).
fn run_of(t: f64, q: f64, levels: &[f64], params: &QuasiStaticParams) -> (f64, u64) {
    let (mut sim, probe) = cantilever_of(t, q);
    let path = solve(&mut sim, levels, params, keep_going).expect("converges");
    let w = sim.displacement(probe).expect("probe").z;
    (w, path.iter().map(|p| p.steps).sum())
}

/// [`run_of`] on the default cantilever.
fn run(levels: &[f64], params: &QuasiStaticParams) -> (f64, u64) {
    run_of(T, 0.2, levels, params)
}

#[test]
fn default_beats_plain_viscous_tenfold_at_the_same_equilibrium() {
    // h/t = 2.6 as on the Sze strips (dp = 0.1, h = 0.13, t = 0.05); tip deflection
    // q L³/(3 EI) ≈ 0.02 m
    let (t, q) = (0.05, 0.1);
    let levels = [0.5, 1.0];
    let plain = QuasiStaticParams::plain_viscous(2.0 * omega1_of(t));
    let (wa, sa) = run_of(t, q, &levels, &plain);
    let (wb, sb) = run_of(t, q, &levels, &QuasiStaticParams::new());
    eprintln!("plain viscous {sa} steps, default {sb} steps");
    assert!(wa > 1e-3, "the strip must bend: w = {wa}");
    assert!(
        (wa - wb).abs() <= 1e-3 * wa.abs(),
        "plain {wa} vs default {wb}"
    );
    assert!(sb * 10 <= sa, "default {sb} steps vs plain {sa}");
}

#[test]
fn every_scheme_reaches_the_same_equilibrium() {
    let (w0, _) = run(&[1.0], &QuasiStaticParams::new());
    for (name, p) in [
        (
            "adaptive viscous",
            QuasiStaticParams {
                relaxation: Relaxation::AdaptiveViscous,
                ..QuasiStaticParams::new()
            },
        ),
        (
            "FIRE 2.0",
            QuasiStaticParams {
                fire: FireParams::fire2(),
                ..QuasiStaticParams::new()
            },
        ),
        (
            "4x rotary inertia, a-priori step",
            QuasiStaticParams {
                rotary_inertia_factor: 4.0,
                measured_critical_step: false,
                ..QuasiStaticParams::new()
            },
        ),
    ] {
        let (w, steps) = run(&[1.0], &p);
        eprintln!("{name}: {steps} steps");
        assert!((w - w0).abs() <= 1e-3 * w0.abs(), "{name}: {w} vs {w0}");
    }
}

#[test]
fn too_small_budget_is_not_converged() {
    let (mut sim, _) = cantilever();
    let p = QuasiStaticParams {
        max_steps_per_level: 100,
        check_interval: 50,
        ..QuasiStaticParams::new()
    };
    match solve(&mut sim, &[1.0], &p, keep_going) {
        Err(ShellError::NotConverged { steps, .. }) => assert_eq!(steps, 100),
        other => panic!("expected NotConverged, got {other:?}"),
    }
}

#[test]
fn measured_critical_step_bounds_the_stable_step() {
    let (mut sim, _) = cantilever();
    let w = sim.estimate_max_frequency(80).expect("power iteration");
    let measured = 2.0 / w;
    let estimate = sim.critical_time_step();
    eprintln!(
        "omega_max = {w:e} rad/s, 2/omega_max = {measured:e} s, METHOD.md estimate = {estimate:e} s"
    );
    assert!(w.is_finite() && w > 0.0);
    // the a-priori bound must be on the safe side of the measured critical step
    assert!(
        estimate <= 1.05 * measured,
        "estimate {estimate:e} above measured {measured:e}"
    );
    // and a run at the largest step the simulation accepts stays bounded (undamped)
    let (mut s, _) = cantilever();
    s.set_time_step(estimate)
        .expect("the estimate itself is accepted");
    s.run_steps(3000).expect("stable at the critical estimate");
    assert!(s.kinetic_energy().is_finite());
}

/// A 1 m × 1 m plate (12 × 12 intervals, t = 0.02, E = 1e7) clamped all round under a
/// follower pressure `p` alone (no `Load`).
fn pressurised_plate(p: f64) -> (Simulation, usize) {
    let c = shellsph::model::rectangle(1.0, 1.0, 12, 12).expect("geometry");
    let centre = c.indices("centre").expect("set")[0];
    let boundary = c.indices("boundary").expect("set").to_vec();
    let sim = SimulationBuilder::new()
        .particles(c)
        .thickness(0.02)
        .material(SaintVenantKirchhoff::new(1e7, 0.3, 1.0).expect("material"))
        .constraint(Constraint::clamped(boundary))
        .effect(FollowerPressure::new(p, None, TimeFunction::Constant).expect("pressure"))
        .build()
        .expect("simulation");
    (sim, centre)
}

#[test]
fn follower_pressure_counts_in_the_residual_and_follows_the_load_factor() {
    let p = 50.0;
    // undeformed and at rest: no internal force, so the relative residual is exactly
    // |f_ext| / |f_ext| = 1 when the pressure counts as an external load
    let (mut sim, centre) = pressurised_plate(p);
    sim.set_load_factor(Some(1.0));
    let r = sim.residual();
    assert!((r - 1.0).abs() < 1e-12, "relative residual at rest = {r}");
    // the load factor reaches the effect: at λ = 0 the pressure is off
    sim.set_load_factor(Some(0.0));
    let r0 = sim.residual();
    assert!(
        r0 < 1e-20,
        "absolute residual with the pressure scaled to 0: {r0}"
    );
    // p at λ = 0.5 (via 0.25) is the same equilibrium as p/2 at λ = 1, with the default
    // relative tolerance
    let mut half = 0.0;
    solve(&mut sim, &[0.25, 0.5], &QuasiStaticParams::new(), |s, e| {
        let Event::Level(l) = e else {
            return keep_going(s, e);
        };
        if l.load_factor == 0.5 {
            half = s.displacement(centre).expect("probe").z;
        }
        Ok(ControlFlow::Continue(()))
    })
    .expect("converges");
    let (mut other, _) = pressurised_plate(0.5 * p);
    solve(&mut other, &[1.0], &QuasiStaticParams::new(), keep_going).expect("converges");
    let w = other.displacement(centre).expect("probe").z;
    eprintln!("w(p, λ = 0.5) = {half}, w(p/2, λ = 1) = {w}");
    assert!(w > 1e-4, "the plate must deflect: {w}");
    assert!((half - w).abs() <= 1e-3 * w, "{half} vs {w}");
}

/// A level at zero load, before and after a loaded one, and a model with no load at all
/// converge at once (they used to burn the whole step budget: the kinetic-energy test was
/// relative to a strain energy of zero).
#[test]
fn zero_load_levels_converge() {
    let params = QuasiStaticParams {
        max_steps_per_level: 20_000,
        ..QuasiStaticParams::new()
    };
    let (mut sim, probe) = cantilever();
    let mut loaded = 0.0;
    let path = solve(&mut sim, &[0.0, 1.0, 0.0], &params, |s, e| {
        if let Event::Level(l) = e
            && l.load_factor == 1.0
        {
            loaded = s.displacement(probe).expect("probe").z;
        }
        Ok(ControlFlow::Continue(()))
    })
    .expect("converges");
    println!("{:?}", path.iter().map(|p| p.steps).collect::<Vec<_>>());
    assert!(path[0].steps <= 100, "{path:?}");
    // back at rest to the accuracy the stop rule gives a loaded level (the 1e-3 of the
    // path-independence test above), relative to the loaded deflection
    let w = sim.displacement(probe).unwrap().z;
    assert!(loaded.abs() > 1e-3 * L, "the strip must deflect: {loaded}");
    assert!(
        w.abs() < 1e-3 * loaded.abs(),
        "back at rest: {w} (loaded {loaded})"
    );
    // no load at all
    let cloud = shellsph::model::rectangle_with_spacing(L, 0.5, 0.1).expect("geometry");
    let root = cloud.indices("edge_x0").expect("set").to_vec();
    let mut sim = SimulationBuilder::new()
        .particles(cloud)
        .thickness(T)
        .material(SaintVenantKirchhoff::new(E, 0.0, RHO).expect("material"))
        .constraint(Constraint::clamped(root))
        .build()
        .expect("simulation");
    let path = solve(&mut sim, &[1.0], &params, keep_going).expect("converges");
    assert!(path[0].steps <= 100, "{path:?}");
}
