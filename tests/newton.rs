//! The implicit static solver: exact tangent (against finite differences), quadratic
//! convergence, agreement with dynamic relaxation, typed errors.

use proptest::prelude::*;
use shellsph::newton::{Implicit, NewtonParams, solve_levels};
use shellsph::prelude::*;

/// A small cantilever strip or curved panel with hourglass control, an end shear, an
/// end moment and optionally a follower pressure.
fn model(curved: bool, follower: bool) -> Simulation {
    let cloud = if curved {
        shellsph::geometry::cylinder::cylindrical_panel(2.0, 1.2, 0.0, 0.8, 6, 4).unwrap()
    } else {
        shellsph::geometry::rectangle(1.2, 0.4, 6, 3).unwrap()
    };
    let root = if curved { "edge_axial0" } else { "edge_x0" };
    let tip = if curved { "edge_axial1" } else { "edge_x1" };
    let tip_ids = cloud.indices(tip).unwrap().to_vec();
    let mut b = SimulationBuilder::new()
        .particles(cloud.clone())
        .thickness(0.05)
        .material(SaintVenantKirchhoff::new(1e5, 0.3, 1.0).unwrap())
        .constraint(Constraint::clamped(cloud.indices(root).unwrap().to_vec()))
        .effect(HourglassControl::new(0.03).unwrap())
        .load(Load::PointForce {
            particle: tip_ids[0],
            force: Vector3::new(0.3, -0.2, 1.0),
            time_function: TimeFunction::Constant,
        })
        .load(Load::PointMoment {
            particle: tip_ids[1],
            moment: Vector3::new(0.2, 0.5, 0.1),
            time_function: TimeFunction::Constant,
        });
    if follower {
        b = b.effect(FollowerPressure::new(-2.0, None, TimeFunction::Constant).unwrap());
    }
    b.build().unwrap()
}

/// A deterministic pseudo-random number in [-0.5, 0.5) from a seed and an index.
fn noise(seed: u64, k: u64) -> f64 {
    let mut z = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ k.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 30)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

/// `K v` of the assembled tangent against the central difference of the residual along
/// `v` (with rotations composed onto the orientation), at a random deformed state.
fn tangent_matches_differences(seed: u64, curved: bool, follower: bool) {
    let mut sim = model(curved, follower);
    sim.set_load_factor(Some(1.0));
    let mut imp = Implicit::new(&mut sim).unwrap();
    let nd = imp.ndof();
    // a large deformation: displacements of 10 % of the size, rotations of 0.5 rad
    let q0: Vec<f64> = (0..nd as u64).map(|k| noise(seed, k)).collect();
    let scale: Vec<f64> = (0..sim.len())
        .flat_map(|m| {
            imp.dofs
                .local(m)
                .map(|(_, _, rot)| if rot { 1.0 } else { 0.2 })
                .collect::<Vec<_>>()
        })
        .collect();
    let mut order = vec![0.0; nd];
    for m in 0..sim.len() {
        for (k, (g, _, _)) in imp.dofs.local(m).enumerate() {
            let _ = k;
            order[g] = 1.0;
        }
    }
    let _ = order;
    let step: Vec<f64> = q0.iter().zip(&scale).map(|(a, s)| a * s).collect();
    imp.apply(&mut sim, &step, 1.0);
    let mut r0 = vec![0.0; nd];
    imp.residual(&mut sim, &mut r0);
    let v: Vec<f64> = (0..nd as u64).map(|k| noise(seed + 7, k)).collect();
    let kv = imp.tangent_times(&sim, &v).unwrap();
    let eps = 1e-5;
    let (mut rp, mut rm) = (vec![0.0; nd], vec![0.0; nd]);
    let x0 = sim.positions().to_vec();
    let save = |s: &Simulation| (s.positions().to_vec(), s.state().rotation.clone());
    let (xs, qs) = save(&sim);
    imp.apply(&mut sim, &v, eps);
    imp.residual(&mut sim, &mut rp);
    restore(&mut sim, &xs, &qs);
    imp.apply(&mut sim, &v, -eps);
    imp.residual(&mut sim, &mut rm);
    restore(&mut sim, &xs, &qs);
    let _ = x0;
    let fd: Vec<f64> = rp
        .iter()
        .zip(&rm)
        .map(|(p, m)| -(p - m) / (2.0 * eps))
        .collect();
    let err = kv
        .iter()
        .zip(&fd)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt();
    let norm = fd.iter().map(|a| a * a).sum::<f64>().sqrt();
    assert!(err <= 1e-6 * norm, "|Kv - FD| = {err:e}, |FD| = {norm:e}");
}

fn restore(sim: &mut Simulation, x: &[Vector3<f64>], q: &[nalgebra::UnitQuaternion<f64>]) {
    for i in 0..sim.len() {
        sim.set_position(i, x[i]).unwrap();
        let dq = q[i] * sim.state().rotation[i].inverse();
        sim.rotate_particle(i, dq.scaled_axis()).unwrap();
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(6))]
    /// The tangent is the exact derivative of the residual, flat and curved, with
    /// hourglass control, a moment and a follower pressure.
    #[test]
    fn tangent_is_the_derivative_of_the_residual(seed in 0u64..1000, curved: bool, follower: bool) {
        tangent_matches_differences(seed, curved, follower);
    }
}
