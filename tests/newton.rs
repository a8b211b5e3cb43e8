//! The implicit static solver: exact tangent (against finite differences), quadratic
//! convergence, agreement with dynamic relaxation, typed errors.

use proptest::prelude::*;
use shellsph::newton::{Implicit, NewtonParams, solve_levels};
use shellsph::prelude::*;
use shellsph::quasistatic::{QuasiStaticParams, StaticSolver, solve};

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

/// A cantilever strip under a large end shear: Newton converges quadratically in the
/// last iterations (residual history) and lands on the relaxation's equilibrium.
#[test]
fn newton_converges_quadratically_to_the_relaxation_answer() {
    let build = || {
        let cloud = shellsph::geometry::rectangle(2.0, 0.4, 10, 2).unwrap();
        let tip = cloud.set("edge_x1").unwrap().clone();
        let probe = tip.indices[tip.len() / 2];
        let sim = SimulationBuilder::new()
            .particles(cloud.clone())
            .thickness(0.05)
            .material(SaintVenantKirchhoff::new(1e5, 0.0, 1.0).unwrap())
            .constraint(Constraint::clamped(
                cloud.indices("edge_x0").unwrap().to_vec(),
            ))
            .effect(HourglassControl::new(0.03).unwrap())
            .load(Load::LineForce {
                set: tip,
                force_per_length: Vector3::new(0.0, 0.0, 0.05),
                time_function: TimeFunction::Constant,
            })
            .build()
            .unwrap();
        (sim, probe)
    };
    let (mut a, probe) = build();
    let pts = solve_levels(&mut a, &[1.0], &NewtonParams::new(), |_, _| {}).unwrap();
    let h = &pts[0].history;
    assert!(*h.last().unwrap() < 1e-8, "{h:?}");
    // quadratic: once below 1e-2, each residual is below 100 × the square of the previous
    let tail: Vec<f64> = h.iter().copied().skip_while(|&r| r > 1e-2).collect();
    assert!(tail.len() >= 2, "{h:?}");
    for w in tail.windows(2) {
        assert!(w[1] < 100.0 * w[0] * w[0] + 1e-12, "not quadratic: {h:?}");
    }
    let wn = a.displacement(probe).unwrap();
    assert!(wn.z > 0.1, "large deflection expected, got {}", wn.z);
    let (mut b, _) = build();
    let qs = QuasiStaticParams {
        tolerance: 1e-7,
        ..QuasiStaticParams::new()
    };
    solve(&mut b, &[1.0], &qs, |_, _| {}).unwrap();
    let wr = b.displacement(probe).unwrap();
    assert!((wn - wr).norm() <= 1e-3 * wr.norm(), "{wn:?} vs {wr:?}");
    // and the same through QuasiStaticParams
    let (mut c, _) = build();
    let qn = QuasiStaticParams {
        solver: StaticSolver::Newton,
        ..QuasiStaticParams::new()
    };
    let p = solve(&mut c, &[1.0], &qn, |_, _| {}).unwrap();
    assert!(p[0].iterations > 0);
    assert!((c.displacement(probe).unwrap() - wn).norm() <= 1e-9 * wn.norm());
}

/// An effect without a tangent is refused by name; relaxation still runs it.
#[test]
fn effect_without_tangent_is_a_typed_error() {
    #[derive(Debug)]
    struct Push;
    impl Effect for Push {
        fn name(&self) -> &str {
            "push"
        }
        fn accumulate(
            &self,
            _: &shellsph::effects::StepContext<'_>,
            f: &mut [Vector3<f64>],
            _: &mut [Vector3<f64>],
        ) {
            f[0].z += 1e-3;
        }
    }
    let cloud = shellsph::geometry::rectangle(1.0, 0.4, 5, 2).unwrap();
    let mut sim = SimulationBuilder::new()
        .particles(cloud.clone())
        .thickness(0.05)
        .material(SaintVenantKirchhoff::new(1e5, 0.3, 1.0).unwrap())
        .constraint(Constraint::clamped(
            cloud.indices("edge_x0").unwrap().to_vec(),
        ))
        .effect(Push)
        .build()
        .unwrap();
    let e = solve_levels(&mut sim, &[1.0], &NewtonParams::new(), |_, _| {}).unwrap_err();
    assert!(
        matches!(&e, ShellError::NoTangent { what } if what.contains("push")),
        "{e}"
    );
}

/// A plate pulled in its plane with no in-plane support: the unheld rigid translation
/// is named; the same plate under a transverse load (the mode force-free) solves.
#[test]
fn unheld_rigid_mode_is_named() {
    let build = |load: Vector3<f64>| {
        let cloud = shellsph::geometry::rectangle(1.0, 1.0, 6, 6).unwrap();
        let mut b = SimulationBuilder::new()
            .particles(cloud.clone())
            .thickness(0.05)
            .material(SaintVenantKirchhoff::new(1e5, 0.3, 1.0).unwrap())
            .load(Load::PointForce {
                particle: cloud.indices("centre").unwrap()[0],
                force: load,
                time_function: TimeFunction::Constant,
            });
        for e in ["edge_x0", "edge_x1", "edge_y0", "edge_y1"] {
            // transverse support only
            b = b.constraint(Constraint::new(
                cloud.indices(e).unwrap().to_vec(),
                Dofs {
                    translation: [false, false, true],
                    rotation: [false; 3],
                },
            ));
        }
        b.build().unwrap()
    };
    let mut sim = build(Vector3::new(1e-3, 0.0, 0.0));
    let e = solve_levels(&mut sim, &[1.0], &NewtonParams::new(), |_, _| {}).unwrap_err();
    assert!(
        matches!(&e, ShellError::SingularTangent { mode, .. } if mode.contains("translation along x")),
        "{e}"
    );
    let mut sim = build(Vector3::new(0.0, 0.0, -1e-3));
    let p = solve_levels(&mut sim, &[1.0], &NewtonParams::new(), |_, _| {}).unwrap();
    assert!(p[0].history.last().unwrap() < &1e-5);
}
