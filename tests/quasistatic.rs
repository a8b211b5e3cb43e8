//! Quasi-static solver: the improved scheme (FIRE, balanced rotary inertia) reaches the same
//! equilibrium as plain viscous dynamic relaxation on a small cantilever, in fewer steps;
//! a too-small step budget gives `NotConverged`; the power-iteration frequency estimate is
//! consistent with the stability of the explicit scheme.

use shellsph::prelude::*;
use shellsph::quasistatic::{QuasiStaticParams, Relaxation, solve};

const L: f64 = 2.0;
const T: f64 = 0.1;
const E: f64 = 1.2e6;
const RHO: f64 = 1.0;

/// A 2 m × 0.5 m cantilever strip (E = 1.2 MPa, t = 0.1 m), clamped at x = 0, with a
/// transverse line force at the tip.
fn cantilever() -> (Simulation, usize) {
    let cloud = shellsph::geometry::rectangle_with_spacing(L, 0.5, 0.1).expect("geometry");
    let root = cloud.indices("edge_x0").expect("set").to_vec();
    let tip = cloud.set("edge_x1").expect("set").clone();
    let probe = tip.indices[tip.len() / 2];
    let sim = SimulationBuilder::new()
        .particles(cloud)
        .thickness(T)
        .material(SaintVenantKirchhoff::new(E, 0.0, RHO).expect("material"))
        .constraint(Constraint::clamped(root))
        .effect(HourglassControl::new(0.03).expect("hourglass"))
        .load(Load::LineForce {
            set: tip,
            force_per_length: Vector3::new(0.0, 0.0, 0.2),
            time_function: TimeFunction::Constant,
        })
        .build()
        .expect("simulation");
    (sim, probe)
}

/// Lowest bending frequency of the clamped strip as a beam, `ω₁ = 1.875² √(EI/(ρ t L⁴))`
/// [rad/s] (per unit width), used only to set the plain scheme's damping `c = 2 ω₁`.
fn omega1() -> f64 {
    1.875_f64.powi(2) * (E * T.powi(3) / 12.0 / (RHO * T * L.powi(4))).sqrt()
}

#[test]
fn improved_relaxation_matches_plain_viscous_in_fewer_steps() {
    let tol = 1e-5;
    let plain = QuasiStaticParams {
        relaxation: Relaxation::Viscous {
            coefficient: 2.0 * omega1(),
        },
        balance_rotary_inertia: false,
        tolerance: tol,
        ..QuasiStaticParams::new()
    };
    let improved = QuasiStaticParams {
        tolerance: tol,
        ..QuasiStaticParams::new()
    };
    let (mut a, probe) = cantilever();
    let pa = solve(&mut a, &[1.0], &plain, |_, _| {}).expect("plain viscous DR converges");
    let (mut b, _) = cantilever();
    let pb = solve(&mut b, &[1.0], &improved, |_, _| {}).expect("FIRE converges");
    let (wa, wb) = (
        a.displacement(probe).expect("probe").z,
        b.displacement(probe).expect("probe").z,
    );
    assert!(wa > 1e-3, "the strip must bend: w = {wa}");
    assert!(
        (wa - wb).abs() <= 1e-3 * wa.abs(),
        "plain {wa} vs improved {wb}"
    );
    assert!(
        pb[0].steps * 3 < pa[0].steps,
        "improved {} steps vs plain {}",
        pb[0].steps,
        pa[0].steps
    );
}

#[test]
fn too_small_budget_is_not_converged() {
    let (mut sim, _) = cantilever();
    let p = QuasiStaticParams {
        max_steps_per_level: 100,
        check_interval: 50,
        ..QuasiStaticParams::new()
    };
    match solve(&mut sim, &[1.0], &p, |_, _| {}) {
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
