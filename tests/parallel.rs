//! Serial and `Parallelism::Rayon` runs must be bit-identical: every per-particle loop is a
//! gather (each particle writes only its own slot), so both perform the same floating-point
//! operations in the same order.
#![cfg(feature = "rayon")]

use shellsph::prelude::*;

/// A clamped, pressure-loaded and tip-loaded plate with hourglass control and artificial
/// viscosity, large enough (> several rayon chunks) that the parallel loops really split.
fn loaded_plate(par: Parallelism, kinematics: Kinematics) -> Simulation {
    let cloud = shellsph::model::rectangle(1.0, 0.5, 60, 30).expect("geometry");
    let clamped = cloud.indices("edge_x0").expect("set").to_vec();
    let tip = cloud.indices("edge_x1").expect("set")[5];
    let params = SolverParams {
        parallelism: par,
        kinematics,
        damping: 2.0,
        ..SolverParams::new()
    };
    SimulationBuilder::new()
        .params(params)
        .particles(cloud)
        .thickness(0.02)
        .material(SaintVenantKirchhoff::new(1.0e7, 0.3, 1000.0).expect("material"))
        .constraint(Constraint::clamped(clamped))
        .load(Load::DeadPressure {
            pressure: -50.0,
            particles: Particles::All,
            time_function: TimeFunction::Constant,
        })
        .load(Load::PointForce {
            particle: tip,
            force: Vector3::new(0.0, 3.0, -20.0),
            time_function: TimeFunction::Constant,
        })
        .effect(ArtificialViscosity::new(1.0, 0.0).expect("viscosity"))
        .build()
        .expect("simulation")
}

#[test]
fn serial_and_rayon_runs_are_bit_identical() {
    bit_identical(Kinematics::Finite);
}

/// The same with small-deformation kinematics (the other stress-pass law).
#[test]
fn serial_and_rayon_linear_runs_are_bit_identical() {
    bit_identical(Kinematics::Linear);
}

fn bit_identical(kinematics: Kinematics) {
    let mut serial = loaded_plate(Parallelism::Serial, kinematics);
    let mut rayon = loaded_plate(Parallelism::Rayon, kinematics);
    assert!(serial.len() > 1000);
    let steps = 400;
    serial.run_steps(steps).expect("serial run");
    rayon.run_steps(steps).expect("rayon run");
    // the plate must actually have moved, or the comparison says nothing
    let tip_moved = (0..serial.len())
        .map(|i| serial.displacement(i).expect("particle").norm())
        .fold(0.0, f64::max);
    assert!(
        tip_moved > 1e-6,
        "plate did not deform: max |u| = {tip_moved:e}"
    );
    for i in 0..serial.len() {
        for k in 0..3 {
            assert_eq!(
                serial.positions()[i][k].to_bits(),
                rayon.positions()[i][k].to_bits(),
                "x[{i}][{k}]"
            );
            assert_eq!(
                serial.directors()[i][k].to_bits(),
                rayon.directors()[i][k].to_bits(),
                "d[{i}][{k}]"
            );
            assert_eq!(
                serial.velocities()[i][k].to_bits(),
                rayon.velocities()[i][k].to_bits(),
                "v[{i}][{k}]"
            );
        }
    }
    assert_eq!(
        serial.strain_energy().to_bits(),
        rayon.strain_energy().to_bits()
    );
}
