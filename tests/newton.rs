//! The implicit static solver: exact tangent (against central differences), quadratic
//! convergence, agreement with dynamic relaxation, typed errors.

use proptest::prelude::*;
use shellsph::model::{DEFAULT_HOURGLASS, cylindrical_panel, rectangle};
use shellsph::prelude::*;
use shellsph::solve::{Implicit, LinearSolver, NewtonParams, StaticSolver};

/// Solver parameters of these tests: the defaults, with the stabilisation coefficient
/// `hourglass` given.
fn params(hourglass: f64) -> SolverParams {
    SolverParams {
        hourglass,
        ..SolverParams::new()
    }
}

/// `cloud` clamped on the set `root`, a point force on the `first` particle of the set
/// `tip` and a moment (without a drilling part) on the next; `extra` adds to the builder;
/// stabilisation `0` none, `1` the default, `2` the default coefficient with the
/// second-order gradient, `3` the default with the membrane strain-gradient energy
/// (`SolverParams::strain_gradient`).
fn loaded_model(
    cloud: ParticleCloud,
    (root, tip, first): (&str, &str, usize),
    stabilisation: u8,
    extra: impl FnOnce(SimulationBuilder) -> SimulationBuilder,
) -> Simulation {
    let tip_ids = cloud.indices(tip).unwrap().to_vec();
    let n = cloud.normals[tip_ids[first + 1]];
    let m = Vector3::new(0.2, 0.5, 0.1);
    let hourglass = if stabilisation == 0 {
        0.0
    } else {
        SolverParams::new().hourglass
    };
    let b = SimulationBuilder::new()
        .params(SolverParams {
            strain_gradient: stabilisation == 3,
            ..params(hourglass)
        })
        .particles(cloud.clone())
        .thickness(0.05)
        .material(SaintVenantKirchhoff::new(1e5, 0.3, 1.0).unwrap())
        .constraint(Constraint::clamped(cloud.indices(root).unwrap().to_vec()))
        .load(Load::PointForce {
            particle: tip_ids[first],
            force: Vector3::new(0.3, -0.2, 1.0),
            time_function: TimeFunction::Constant,
        })
        .load(Load::PointMoment {
            particle: tip_ids[first + 1],
            moment: m - n * n.dot(&m),
            time_function: TimeFunction::Constant,
        });
    let mut b = extra(b);
    if stabilisation == 2 {
        b = b.effect(
            HourglassControl::new(hourglass)
                .unwrap()
                .with_second_order_gradient(),
        );
    }
    b.build().unwrap()
}

/// A small cantilever strip or curved panel with an end shear, an end moment and
/// optionally a follower pressure; stabilisation as in [`loaded_model`].
fn model(curved: bool, follower: bool, stabilisation: u8) -> Simulation {
    let cloud = if curved {
        cylindrical_panel(2.0, 1.2, 0.0, 0.8, 6, 4).unwrap()
    } else {
        rectangle(1.2, 0.4, 6, 3).unwrap()
    };
    let sets = if curved {
        ("edge_axial0", "edge_axial1", 0)
    } else {
        ("edge_x0", "edge_x1", 0)
    };
    loaded_model(cloud, sets, stabilisation, |b| {
        if follower {
            b.effect(FollowerPressure::new(-2.0, None, TimeFunction::Constant).unwrap())
        } else {
            b
        }
    })
}

/// A deterministic pseudo-random number in [-0.5, 0.5) from a seed and an index.
fn noise(seed: u64, k: u64) -> f64 {
    let mut z = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ k.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 30)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

/// `|K v - FD| / |FD|`: the assembled tangent times `v` against the central difference
/// of the residual along `v` (rotations composed onto the orientation), at a random
/// large deformation (displacements of 10 % of the size, rotations of 0.5 rad).
fn tangent_error(sim: &mut Simulation, seed: u64) -> f64 {
    sim.set_load_factor(Some(1.0));
    let mut imp = Implicit::new(sim).unwrap();
    let nd = imp.ndof();
    let rot = imp.rotation_dofs();
    let step: Vec<f64> = (0..nd)
        .map(|g| noise(seed, g as u64) * if rot[g] { 1.0 } else { 0.2 })
        .collect();
    imp.apply(sim, &step, 1.0);
    let mut r0 = vec![0.0; nd];
    imp.residual(sim, &mut r0);
    let v: Vec<f64> = (0..nd as u64).map(|k| noise(seed + 7, k)).collect();
    let kv = imp.tangent_times(sim, &v).unwrap();
    let eps = 1e-5;
    let (mut rp, mut rm) = (vec![0.0; nd], vec![0.0; nd]);
    let saved = sim.checkpoint();
    imp.apply(sim, &v, eps);
    imp.residual_at_fixed_axes(sim, &mut rp);
    sim.restore(&saved).unwrap();
    imp.apply(sim, &v, -eps);
    imp.residual_at_fixed_axes(sim, &mut rm);
    sim.restore(&saved).unwrap();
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
    err / norm
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]
    /// The tangent is the exact derivative of the residual, flat and curved, with a
    /// moment load, a follower pressure and the stabilisation (either gradient, or with the
/// membrane strain-gradient energy).
    #[test]
    fn tangent_is_the_derivative_of_the_residual(
        seed in 0u64..1000,
        curved: bool,
        follower: bool,
        stabilisation in 0u8..4,
    ) {
        let mut sim = model(curved, follower, stabilisation);
        let e = tangent_error(&mut sim, seed);
        prop_assert!(e <= 1e-6, "|Kv - FD| / |FD| = {e:e}");
    }
}

/// The cantilever strip of Sze 3.1 in small: a large end shear.
fn strip(hourglass: f64) -> (Simulation, usize) {
    let cloud = rectangle(2.0, 0.4, 10, 2).unwrap();
    let tip = cloud.set("edge_x1").unwrap().clone();
    let probe = tip.indices[tip.len() / 2];
    let sim = SimulationBuilder::new()
        .params(params(hourglass))
        .particles(cloud.clone())
        .thickness(0.05)
        .material(SaintVenantKirchhoff::new(1e5, 0.0, 1.0).unwrap())
        .constraint(Constraint::clamped(
            cloud.indices("edge_x0").unwrap().to_vec(),
        ))
        .load(Load::LineForce {
            set: tip,
            force_per_length: Vector3::new(0.0, 0.0, 0.05),
            time_function: TimeFunction::Constant,
        })
        .build()
        .unwrap();
    (sim, probe)
}

fn newton() -> QuasiStaticParams {
    QuasiStaticParams {
        solver: StaticSolver::Newton,
        ..QuasiStaticParams::new()
    }
}

/// Newton converges quadratically in the last iterations (residual history) and lands
/// on the relaxation's equilibrium; arc length between the levels lands there too.
#[test]
fn newton_converges_quadratically_to_the_relaxation_answer() {
    let (mut a, probe) = strip(DEFAULT_HOURGLASS);
    let pts = solve(&mut a, &[1.0], &newton(), keep_going).unwrap();
    let h = &pts[0].residual_history;
    assert!(pts[0].iterations > 0);
    assert!(*h.last().unwrap() < 1e-8, "{h:?}");
    // quadratic: once below 0.1, each residual is below 100 × the square of the previous
    let tail: Vec<f64> = h.iter().copied().skip_while(|&r| r > 0.1).collect();
    assert!(tail.len() >= 3, "{h:?}");
    for w in tail.windows(2) {
        assert!(w[1] < 100.0 * w[0] * w[0] + 1e-12, "not quadratic: {h:?}");
    }
    let wn = a.displacement(probe).unwrap();
    assert!(wn.z > 0.1, "large deflection expected, got {}", wn.z);
    let (mut b, _) = strip(DEFAULT_HOURGLASS);
    let qs = QuasiStaticParams {
        tolerance: 1e-7,
        ..QuasiStaticParams::new()
    };
    solve(&mut b, &[1.0], &qs, keep_going).unwrap();
    let wr = b.displacement(probe).unwrap();
    assert!((wn - wr).norm() <= 1e-3 * wr.norm(), "{wn:?} vs {wr:?}");
    let (mut c, _) = strip(DEFAULT_HOURGLASS);
    let qa = QuasiStaticParams {
        solver: StaticSolver::ArcLength,
        ..QuasiStaticParams::new()
    };
    let p = solve(&mut c, &[0.5, 1.0], &qa, keep_going).unwrap();
    assert_eq!(p.len(), 2);
    let wa = c.displacement(probe).unwrap();
    assert!((wa - wn).norm() <= 1e-6 * wn.norm(), "{wa:?} vs {wn:?}");
}

/// An effect without a tangent is refused by name.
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
            _: &shellsph::model::StepContext<'_>,
            f: &mut [Vector3<f64>],
            _: &mut [Vector3<f64>],
        ) {
            f[0].z += 1e-3;
        }
    }
    let cloud = rectangle(1.0, 0.4, 5, 2).unwrap();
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
    let e = solve(&mut sim, &[1.0], &newton(), keep_going).unwrap_err();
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
        let cloud = rectangle(1.0, 1.0, 6, 6).unwrap();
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
    let e = solve(&mut sim, &[1.0], &newton(), keep_going).unwrap_err();
    assert!(
        matches!(&e, ShellError::SingularTangent { mode, .. } if mode.contains("translation along x")),
        "{e}"
    );
    let mut sim = build(Vector3::new(0.0, 0.0, -1e-3));
    let p = solve(&mut sim, &[1.0], &newton(), keep_going).unwrap();
    assert!(p[0].residual < 1e-5);
}

/// Bad Newton parameters are typed errors.
#[test]
fn bad_newton_parameters_are_refused() {
    let (mut sim, _) = strip(DEFAULT_HOURGLASS);
    let mut q = newton();
    q.newton.tolerance = f64::NAN;
    let e = solve(&mut sim, &[1.0], &q, keep_going).unwrap_err();
    assert!(matches!(e, ShellError::InvalidParameter { .. }), "{e}");
    let (mut sim, _) = strip(DEFAULT_HOURGLASS);
    let mut q = newton();
    q.newton.linear_solver = LinearSolver::Iterative {
        tolerance: 0.0,
        max_iterations: 100,
    };
    let e = solve(&mut sim, &[1.0], &q, keep_going).unwrap_err();
    assert!(matches!(e, ShellError::InvalidParameter { .. }), "{e}");
}

/// The iterative linear solver (IC(0)-preconditioned GMRES) gives Newton the same
/// equilibrium as the direct factorisation: the large-deflection strip (a nonlinear
/// path, several Newton iterations) and a clamped plate under pressure (linear, thin:
/// `a/t` = 100, the conditioning that makes iterative solvers work hard).
#[test]
fn iterative_linear_solver_lands_on_the_direct_answer() {
    let mut qi = newton();
    qi.newton.linear_solver = LinearSolver::iterative();
    let (mut a, probe) = strip(DEFAULT_HOURGLASS);
    solve(&mut a, &[1.0], &newton(), keep_going).unwrap();
    let (mut b, _) = strip(DEFAULT_HOURGLASS);
    let p = solve(&mut b, &[1.0], &qi, keep_going).unwrap();
    assert!(
        p[0].cost.krylov_iterations > p[0].iterations,
        "{:?}",
        p[0].cost
    );
    let (wa, wb) = (
        a.displacement(probe).unwrap(),
        b.displacement(probe).unwrap(),
    );
    assert!((wa - wb).norm() <= 1e-6 * wa.norm(), "{wa:?} vs {wb:?}");

    let plate = || {
        let cloud = rectangle(1.0, 1.0, 16, 16).unwrap();
        let edges = cloud.indices("boundary").unwrap().to_vec();
        let centre = cloud.nearest(Vector3::new(0.5, 0.5, 0.0)).unwrap();
        let sim = SimulationBuilder::new()
            .particles(cloud)
            .thickness(0.01)
            .material(SaintVenantKirchhoff::new(1e6, 0.3, 1.0).unwrap())
            .constraint(Constraint::clamped(edges))
            .load(Load::DeadPressure {
                pressure: -1e-4,
                particles: Particles::All,
                time_function: TimeFunction::Constant,
            })
            .build()
            .unwrap();
        (sim, centre)
    };
    let (mut c, centre) = plate();
    let pc = solve(&mut c, &[1.0], &newton(), keep_going).unwrap();
    let (mut d, _) = plate();
    let p = solve(&mut d, &[1.0], &qi, keep_going).unwrap();
    // both end at the round-off floor of this thin plate (Newton accepts it)
    let (rc, rd) = (pc[0].residual, p[0].residual);
    assert!(rd < 1e-5 && rd < 10.0 * rc.max(1e-8), "{rd} vs {rc}");
    let (wc, wd) = (
        c.displacement(centre).unwrap(),
        d.displacement(centre).unwrap(),
    );
    assert!(wc.z < 0.0);
    assert!((wc - wd).norm() <= 1e-6 * wc.norm(), "{wc:?} vs {wd:?}");
}

/// `[solver] static = "newton"` in a scene selects the implicit solver: the small-load
/// cantilever scene passes its expectation with it; an unknown name is a typed error.
#[cfg(feature = "serde")]
#[test]
fn scene_selects_the_static_solver() {
    use shellsph::scene::Scene;
    const SRC: &str = include_str!("../scenes/cantilever_small_load.toml");
    let with = |line: &str| SRC.replace("[geometry]", &format!("[solver]\n{line}\n\n[geometry]"));
    let s = Scene::from_toml_str(&with("static = \"newton\""), "x.toml").unwrap();
    assert_eq!(
        s.quasi_static_params().unwrap().solver,
        StaticSolver::Newton
    );
    let mut sim = s.build().unwrap();
    let r = s.run(&mut sim, keep_going).unwrap();
    assert!(r.path[0].iterations > 0 && r.path[0].iterations < 10);
    assert!(r.checks.iter().all(|c| c.passed), "{:?}", r.checks);
    let s = Scene::from_toml_str(&with("static = \"arc_length\""), "x.toml").unwrap();
    assert_eq!(
        s.quasi_static_params().unwrap().solver,
        StaticSolver::ArcLength
    );
    match Scene::from_toml_str(&with("static = \"implicit\""), "x.toml") {
        Err(ShellError::Parse { message, .. }) => assert!(message.contains("static"), "{message}"),
        other => panic!("{:?}", other.err()),
    }
    let s = Scene::from_toml_str(
        &with("static = \"newton\"\nlinear_solver = \"iterative\""),
        "x.toml",
    )
    .unwrap();
    assert_eq!(
        s.quasi_static_params().unwrap().newton.linear_solver,
        LinearSolver::iterative()
    );
    let mut sim = s.build().unwrap();
    let r = s.run(&mut sim, keep_going).unwrap();
    assert!(r.checks.iter().all(|c| c.passed), "{:?}", r.checks);
    match Scene::from_toml_str(&with("linear_solver = \"cg\""), "x.toml") {
        Err(ShellError::Parse { message, .. }) => {
            assert!(message.contains("linear_solver"), "{message}")
        }
        other => panic!("{:?}", other.err()),
    }
}

/// The stabilisation's tangent (the Hessian of its energy, three neighbour hops wide),
/// at fixed seeds for both gradients, flat and curved.
#[test]
fn stabilised_tangent_matches_differences() {
    for (curved, stabilisation) in [(false, 1), (true, 1), (false, 2), (true, 2)] {
        let mut sim = model(curved, true, stabilisation);
        let e = tangent_error(&mut sim, 17);
        assert!(
            e <= 1e-6,
            "curved {curved}, stabilisation {stabilisation}: |Kv - FD| / |FD| = {e:e}"
        );
    }
}

/// Arc length follows the hinged cylindrical roof (Sze et al. 2004, t = 12.7, coarse
/// 16 × 16) through its limit point: the load factor rises, peaks and falls while the
/// centre keeps moving down, and every step converges quadratically (each residual below
/// 100 × the square of the previous once under 0.1, plus a round-off floor of 1e-10: the
/// residual is relative to `|f_ext|`, and the default consistent point load spreads the
/// force over about 20 particles, so `|f_ext|` is about a quarter of the nodal load's and
/// the floor rises with it — measured: 4.2e-4 → 2.0e-8 → 1.4e-11 at step 7, where 1e-11
/// was the floor with the nodal load).
#[test]
fn arc_length_passes_the_limit_point_of_the_hinged_roof() {
    use shellsph::solve::{ArcLengthParams, follow};
    use std::ops::ControlFlow;
    let cloud = cylindrical_panel(2540.0, 508.0, -0.1, 0.1, 16, 16).unwrap();
    let centre = cloud.indices("crown_mid").unwrap()[0];
    let mut sim = SimulationBuilder::new()
        .thickness(12.7)
        .material(SaintVenantKirchhoff::new(3102.75, 0.3, 1.0).unwrap())
        .constraint(Constraint::pinned(
            cloud.indices("edge_theta0").unwrap().to_vec(),
        ))
        .constraint(Constraint::pinned(
            cloud.indices("edge_theta1").unwrap().to_vec(),
        ))
        .load(Load::PointForce {
            particle: centre,
            force: Vector3::new(0.0, 0.0, -3000.0),
            time_function: TimeFunction::Constant,
        })
        .particles(cloud)
        .build()
        .unwrap();
    let mut path: Vec<(f64, f64)> = Vec::new();
    let al = ArcLengthParams {
        initial_increment: 0.05,
        max_steps: 40,
        ..ArcLengthParams::new()
    };
    let pts = follow(&mut sim, &al, |s, e| {
        if let Event::PathStep(p) = e {
            path.push((-s.displacement(centre)?.z, p.load_factor));
            let top = path.iter().map(|q| q.1).fold(f64::MIN, f64::max);
            if p.load_factor < 0.8 * top {
                return Ok(ControlFlow::Break(()));
            }
        }
        Ok(ControlFlow::Continue(()))
    })
    .unwrap();
    let top = (0..path.len())
        .max_by(|&a, &b| path[a].1.total_cmp(&path[b].1))
        .unwrap();
    assert!(top > 2 && top + 1 < path.len(), "no limit point: {path:?}");
    assert!(path[path.len() - 1].1 < 0.8 * path[top].1, "{path:?}");
    assert!(path[..=top].windows(2).all(|w| w[1].0 > w[0].0), "{path:?}");
    // the limit load of this coarse model within 10 % of Sze's 2,226.3 N (at 32 × 32
    // within 3 %, validation/tests)
    let p_top = 3000.0 * path[top].1;
    assert!((p_top - 2226.3).abs() < 0.1 * 2226.3, "limit {p_top}");
    for p in &pts {
        let h = &p.history;
        assert!(*h.last().unwrap() < 1e-8, "step {}: {h:?}", p.step);
        let tail: Vec<f64> = h.iter().copied().skip_while(|&r| r > 0.1).collect();
        for w in tail.windows(2) {
            assert!(w[1] < 100.0 * w[0] * w[0] + 1e-10, "step {}: {h:?}", p.step);
        }
    }
}

/// A level whose residual cannot go below its round-off floor converges by the measured
/// floor (`Simulation::roundoff_residual`), not by a fixed relative tolerance: a very thin
/// cantilever (`t/L = 1e-3`) under an end shear for `w ≈ L/1000` has a relative floor above
/// the `floor_tolerance` of 1e-5. Before, Newton halved the increment ten times and
/// stopped with `NotConverged` (the relaxation solver already measured its floor). The
/// answer is beam theory's within 2 %.
#[test]
fn newton_accepts_the_measured_roundoff_floor() {
    let (l, b, t, e): (f64, f64, f64, f64) = (1.0, 0.1, 1e-3, 1e7);
    let cloud = rectangle(l, b, 40, 4).unwrap();
    let tip = cloud.set("edge_x1").unwrap().clone();
    let probe = tip.indices[tip.len() / 2];
    let ei = e * b * t.powi(3) / 12.0;
    let p = 1e-3 * 3.0 * ei / l.powi(3);
    let mut sim = SimulationBuilder::new()
        .particles(cloud.clone())
        .thickness(t)
        .material(SaintVenantKirchhoff::new(e, 0.0, 1.0).unwrap())
        .constraint(Constraint::clamped(
            cloud.indices("edge_x0").unwrap().to_vec(),
        ))
        .load(Load::LineForce {
            set: tip,
            force_per_length: Vector3::new(0.0, 0.0, p / b),
            time_function: TimeFunction::Constant,
        })
        .build()
        .unwrap();
    let pts = solve(&mut sim, &[1.0], &newton(), keep_going).unwrap();
    let h = &pts[0].residual_history;
    println!("residual history {h:?}");
    // the premise: the floor is above the fixed relative floor tolerance
    assert!(
        pts[0].residual > NewtonParams::new().floor_tolerance,
        "{h:?}"
    );
    let w = sim.displacement(probe).unwrap().z;
    let beam = p * l.powi(3) / (3.0 * ei);
    println!("w = {w:e}, beam {beam:e}");
    assert!((w - beam).abs() < 0.02 * beam, "{w} vs {beam}");
}

/// A quarter of a plate or of a curved panel cut at two perpendicular mirror planes
/// (`SimulationBuilder::symmetry_plane`), its far edge clamped, a point force and a
/// moment on it (off the planes); stabilisation as in [`loaded_model`].
fn mirror_model(curved: bool, stabilisation: u8) -> Simulation {
    // the panel's axis is x, its arc over [0, 0.4] rad from the crown at y = 0
    let cloud = if curved {
        cylindrical_panel(2.0, 0.6, 0.0, 0.4, 5, 5).unwrap()
    } else {
        rectangle(0.6, 0.6, 5, 5).unwrap()
    };
    let sets = if curved {
        ("edge_axial1", "edge_theta1", 1)
    } else {
        ("edge_x1", "edge_y1", 1)
    };
    loaded_model(cloud, sets, stabilisation, |b| {
        // x = 0, and y = 0: the plate's edge, the panel's crown line
        b.symmetry_plane(Vector3::zeros(), Vector3::x())
            .symmetry_plane(Vector3::zeros(), Vector3::y())
    })
}

/// With mirror particles the tangent is still the exact derivative of the residual: every
/// ghost block folded onto its source (translations by `T`, rotations by `det(T) T`),
/// the stabilisation's pairs across the planes included.
#[test]
fn tangent_with_mirror_planes_is_the_derivative_of_the_residual() {
    for curved in [false, true] {
        for stabilisation in 0u8..4 {
            for seed in [3u64, 17] {
                let mut sim = mirror_model(curved, stabilisation);
                assert!(sim.reference().has_ghosts());
                let e = tangent_error(&mut sim, seed);
                println!("curved {curved}, stabilisation {stabilisation}, seed {seed}: {e:e}");
                assert!(
                    e <= 1e-6,
                    "curved {curved}, stabilisation {stabilisation}: |Kv - FD| / |FD| = {e:e}"
                );
            }
        }
    }
}
