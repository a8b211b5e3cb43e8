//! Bad input gets a typed error naming what is wrong, never a panic or a silent NaN.

use nalgebra::Vector3;
use proptest::prelude::*;
use shellsph::model::{Spacing, rectangle};
use shellsph::prelude::*;

fn plate() -> ParticleCloud {
    rectangle(1.0, 1.0, 8, 8).unwrap()
}

fn builder(cloud: ParticleCloud) -> SimulationBuilder {
    SimulationBuilder::new()
        .particles(cloud)
        .thickness(0.01)
        .material(SaintVenantKirchhoff::new(1e6, 0.3, 1.0).unwrap())
}

fn err(b: SimulationBuilder) -> ShellError {
    b.build().expect_err("must be rejected")
}

#[test]
fn no_particles() {
    assert_eq!(err(SimulationBuilder::new()), ShellError::NoParticles);
    assert_eq!(
        err(builder(ParticleCloud {
            spacing: 0.1.into(),
            ..Default::default()
        })),
        ShellError::NoParticles
    );
}

/// Bad spacings (uniform or per particle) are typed errors naming the particle.
#[test]
fn bad_spacings_are_typed_errors() {
    for s in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        let mut c = plate();
        c.spacing = Spacing::Uniform(s);
        assert!(matches!(
            err(builder(c)),
            ShellError::InvalidParameter {
                name: "spacing",
                ..
            }
        ));
    }
    let n = plate().len();
    let per = |k: usize, v: f64| {
        let mut c = plate();
        c.spacing = Spacing::PerParticle((0..n).map(|i| if i == k { v } else { 0.125 }).collect());
        err(builder(c))
    };
    assert!(matches!(
        per(4, f64::NAN),
        ShellError::NonFinite {
            particle: 4,
            field: "spacing"
        }
    ));
    assert!(matches!(
        per(9, f64::INFINITY),
        ShellError::NonFinite { particle: 9, .. }
    ));
    assert!(matches!(
        per(2, 0.0),
        ShellError::NonPositive {
            particle: 2,
            field: "spacing",
            ..
        }
    ));
    assert!(matches!(
        per(6, -1.0),
        ShellError::NonPositive { particle: 6, .. }
    ));
    let mut c = plate();
    c.spacing = Spacing::PerParticle(vec![0.125; n - 1]);
    assert_eq!(
        err(builder(c)),
        ShellError::LengthMismatch {
            field: "spacing",
            found: n - 1,
            expected: n
        }
    );
    // derived spacing on bad areas: the area is named, not the spacing
    let mut c = plate();
    c.spacing = Spacing::FromNeighbours;
    c.areas[11] = f64::NAN;
    assert!(matches!(
        err(builder(c)),
        ShellError::NonFinite {
            particle: 11,
            field: "area"
        }
    ));
}

#[test]
fn non_finite_coordinates_name_the_particle() {
    let mut c = plate();
    c.positions[7].y = f64::NAN;
    assert!(matches!(
        err(builder(c)),
        ShellError::NonFinite {
            particle: 7,
            field: "position"
        }
    ));
    let mut c = plate();
    c.positions[3].x = f64::INFINITY;
    assert!(matches!(
        err(builder(c)),
        ShellError::NonFinite { particle: 3, .. }
    ));
}

#[test]
fn zero_or_non_unit_normals() {
    let mut c = plate();
    c.normals[5] = Vector3::zeros();
    assert!(matches!(
        err(builder(c)),
        ShellError::BadNormal { particle: 5, .. }
    ));
    let mut c = plate();
    c.normals[9] = Vector3::new(0.0, 0.0, 1.1);
    assert!(matches!(
        err(builder(c)),
        ShellError::BadNormal { particle: 9, .. }
    ));
    let mut c = plate();
    c.normals[2].x = f64::NAN;
    assert!(matches!(
        err(builder(c)),
        ShellError::NonFinite {
            particle: 2,
            field: "normal"
        }
    ));
}

#[test]
fn non_positive_thickness_or_area() {
    let mut c = plate();
    c.areas[4] = 0.0;
    assert!(matches!(
        err(builder(c)),
        ShellError::NonPositive {
            particle: 4,
            field: "area",
            ..
        }
    ));
    let n = plate().len();
    let mut t = vec![0.01; n];
    t[11] = -0.01;
    assert!(matches!(
        err(builder(plate()).thicknesses(t)),
        ShellError::NonPositive {
            particle: 11,
            field: "thickness",
            ..
        }
    ));
    assert!(matches!(
        err(builder(plate()).thicknesses(vec![0.01; 3])),
        ShellError::LengthMismatch { .. }
    ));
}

#[test]
fn bad_material_parameters() {
    for (e, nu, rho, name) in [
        (0.0, 0.3, 1.0, "youngs_modulus"),
        (-1.0, 0.3, 1.0, "youngs_modulus"),
        (1.0, 0.5, 1.0, "poisson_ratio"),
        (1.0, -1.0, 1.0, "poisson_ratio"),
        (1.0, 0.3, 0.0, "density"),
        (1.0, 0.3, f64::NAN, "density"),
    ] {
        match SaintVenantKirchhoff::new(e, nu, rho) {
            Err(ShellError::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
            other => panic!("expected InvalidParameter({name}), got {other:?}"),
        }
    }
    let bad = SaintVenantKirchhoff {
        youngs_modulus: -5.0,
        poisson_ratio: 0.3,
        density: 1.0,
        shear_factor: 5.0 / 6.0,
    };
    assert!(matches!(
        err(builder(plate()).material(bad)),
        ShellError::InvalidParameter {
            name: "youngs_modulus",
            ..
        }
    ));
}

#[test]
fn duplicate_particles() {
    let mut c = plate();
    c.positions[10] = c.positions[11];
    assert!(matches!(
        err(builder(c)),
        ShellError::DuplicateParticles { a: 10, b: 11, .. }
    ));
}

#[test]
fn too_few_neighbours_is_ill_conditioned_and_names_the_particle() {
    // a single row of particles: every correction matrix is singular
    let c = rectangle(1.0, 1.0, 10, 1).unwrap();
    let mut one_row = c.clone();
    one_row.positions.truncate(11);
    one_row.normals.truncate(11);
    one_row.areas.truncate(11);
    one_row.sets.clear();
    one_row.triangles.clear();
    assert!(matches!(
        err(builder(one_row)),
        ShellError::IllConditioned { particle: 0, .. }
    ));
    // an isolated particle far away from a plate
    let mut c = plate();
    c.positions.push(Vector3::new(50.0, 0.0, 0.0));
    c.normals.push(Vector3::z());
    c.areas.push(0.01);
    let n = c.len() - 1;
    match err(builder(c)) {
        ShellError::IllConditioned {
            particle,
            neighbours,
            ..
        } => {
            assert_eq!(particle, n);
            assert_eq!(neighbours, 0);
        }
        e => panic!("{e:?}"),
    }
}

#[test]
fn constraints_and_loads_on_missing_particles() {
    let n = plate().len();
    assert!(matches!(
        err(builder(plate()).constraint(Constraint::clamped(vec![n + 3]))),
        ShellError::NoSuchParticle {
            what: "constraint",
            ..
        }
    ));
    let l = Load::PointForce {
        particle: n,
        force: Vector3::z(),
        time_function: TimeFunction::Constant,
    };
    assert!(matches!(
        err(builder(plate()).load(l)),
        ShellError::NoSuchParticle { what: "load", .. }
    ));
    let l = Load::PointForce {
        particle: 0,
        force: Vector3::new(f64::NAN, 0.0, 0.0),
        time_function: TimeFunction::Constant,
    };
    assert!(matches!(
        err(builder(plate()).load(l)),
        ShellError::InvalidParameter { .. }
    ));
    let l = Load::LineForce {
        set: ParticleSet::points(vec![0, 1]),
        force_per_length: Vector3::z(),
        time_function: TimeFunction::Constant,
    };
    assert!(
        matches!(
            err(builder(plate()).load(l)),
            ShellError::InvalidParameter { .. }
        ),
        "line load on a set without lengths"
    );
    let l = Load::Gravity {
        acceleration: Vector3::z(),
        time_function: TimeFunction::Ramp { duration: 0.0 },
    };
    assert!(matches!(
        err(builder(plate()).load(l)),
        ShellError::InvalidParameter {
            name: "ramp duration",
            ..
        }
    ));
    let sim = builder(plate()).build().unwrap();
    assert!(matches!(
        sim.displacement(n),
        Err(ShellError::NoSuchParticle { .. })
    ));
    assert!(matches!(
        sim.particle_set("no such set"),
        Err(ShellError::NoSuchSet { .. })
    ));
}

#[test]
fn time_step_above_the_stable_limit() {
    let sim = builder(plate()).build().unwrap();
    let stable = sim.critical_time_step();
    match err(builder(plate()).time_step(1.5 * stable)) {
        ShellError::TimeStepTooLarge {
            requested,
            stable: s,
        } => {
            assert!(requested > s);
            assert_eq!(s, stable);
        }
        e => panic!("{e:?}"),
    }
    let mut sim = builder(plate()).build().unwrap();
    assert!(sim.set_time_step(0.5 * stable).is_ok());
    assert!(matches!(
        sim.set_time_step(-1.0),
        Err(ShellError::InvalidParameter { .. })
    ));
    assert!(matches!(
        sim.set_time_step(f64::NAN),
        Err(ShellError::InvalidParameter { .. })
    ));
    assert!(matches!(
        sim.set_time_step(2.0 * stable),
        Err(ShellError::TimeStepTooLarge { .. })
    ));
}

#[test]
fn bad_solver_parameters() {
    let p = SolverParams {
        gauss_points: 7,
        ..SolverParams::new()
    };
    assert!(matches!(
        err(builder(plate()).params(p)),
        ShellError::InvalidParameter {
            name: "gauss_points",
            ..
        }
    ));
    let p = SolverParams {
        h_over_dp: f64::NAN,
        ..SolverParams::new()
    };
    assert!(matches!(
        err(builder(plate()).params(p)),
        ShellError::InvalidParameter {
            name: "h_over_dp",
            ..
        }
    ));
    let p = SolverParams {
        rotary_inertia_scaling: 0.5,
        ..SolverParams::new()
    };
    assert!(matches!(
        err(builder(plate()).params(p)),
        ShellError::InvalidParameter { .. }
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Arbitrary (mostly garbage) particle arrays: `build` answers Ok or a typed error and
    /// never panics; a built simulation takes a step without NaN or reports `Diverged`.
    #[test]
    fn arbitrary_input_never_panics(
        pts in prop::collection::vec(prop::array::uniform3(prop_oneof![-2.0f64..2.0, Just(f64::NAN), Just(0.0)]), 0..40),
        nz in prop_oneof![Just(1.0f64), Just(0.0), -1.0f64..1.0],
        area in prop_oneof![Just(0.01f64), Just(0.0), -1.0f64..1.0],
        t in prop_oneof![Just(0.01f64), Just(-0.1), 0.0f64..0.1],
        spacing_mode in 0usize..7,
    ) {
        let n = pts.len();
        let spacing = match spacing_mode {
            0 => Spacing::Uniform(0.1),
            1 => Spacing::Uniform(0.0),
            2 => Spacing::Uniform(f64::INFINITY),
            3 => Spacing::FromNeighbours,
            4 => Spacing::PerParticle(vec![0.1; n]),
            5 => Spacing::PerParticle((0..n).map(|i| if i == 3 { f64::NAN } else { 0.1 }).collect()),
            _ => Spacing::PerParticle(vec![0.1; n + 1]),
        };
        let cloud = ParticleCloud {
            positions: pts.iter().map(|p| Vector3::from(*p)).collect(),
            normals: vec![Vector3::new(0.0, 0.0, nz); n],
            areas: vec![area; n],
            spacing,
            ..Default::default()
        };
        let r = SimulationBuilder::new().particles(cloud).thickness(t).material(SaintVenantKirchhoff::new(1e6, 0.3, 1.0).unwrap()).build();
        if let Ok(mut sim) = r {
            match sim.step() {
                Ok(()) => prop_assert!(sim.positions().iter().all(|x| x.iter().all(|c| c.is_finite()))),
                Err(e) => { let diverged = matches!(e, ShellError::Diverged { .. }); prop_assert!(diverged, "unexpected error {:?}", e) }
            }
        }
    }
}

#[test]
fn a_triangle_naming_a_missing_particle_is_rejected() {
    let mut c = plate();
    let n = c.len();
    c.triangles.push([0, 1, n]);
    assert_eq!(
        err(builder(c)),
        ShellError::NoSuchParticle {
            what: "triangle",
            particle: n,
            count: n,
        }
    );
}

/// Input accepted before with a wrong effect is now rejected when the simulation is
/// built (issue 10, item 8): a prescribed motion along a free DOF (it was added to the
/// free motion every half step), a ramp of zero duration on a prescribed motion, a NaN
/// tributary length of a line load, a moment about the reference normal (drilling: it was
/// silently dropped).
#[test]
fn wrong_effect_input_is_rejected_at_build() {
    let c = plate();
    let edge = c.indices("edge_x0").unwrap().to_vec();
    let motion = |tf| PrescribedMotion {
        direction: Vector3::new(1.0, 0.0, 0.0),
        speed: 1e-3,
        rotational: false,
        time_function: tf,
    };
    // z fixed only, motion along free x
    let only_z = Dofs {
        translation: [false, false, true],
        rotation: [false; 3],
    };
    let e = err(builder(plate()).constraint(
        Constraint::new(edge.clone(), only_z).with_motion(motion(TimeFunction::Constant)),
    ));
    assert!(
        matches!(e, ShellError::Geometry(ref m) if m.contains("free DOF")),
        "{e}"
    );
    // along a fixed DOF it is fine
    builder(plate())
        .constraint(
            Constraint::new(edge.clone(), Dofs::PINNED).with_motion(motion(TimeFunction::Constant)),
        )
        .build()
        .unwrap();
    let e = err(builder(plate()).constraint(
        Constraint::new(edge.clone(), Dofs::PINNED)
            .with_motion(motion(TimeFunction::Ramp { duration: 0.0 })),
    ));
    assert!(matches!(e, ShellError::InvalidParameter { .. }), "{e}");
    let mut set = c.set("edge_x1").unwrap().clone();
    set.tributary_lengths.as_mut().unwrap()[2] = f64::NAN;
    let e = err(builder(plate()).load(Load::LineForce {
        set,
        force_per_length: Vector3::new(0.0, 0.0, 1.0),
        time_function: TimeFunction::Constant,
    }));
    assert!(
        matches!(
            e,
            ShellError::InvalidParameter {
                name: "tributary length",
                ..
            }
        ),
        "{e}"
    );
    let e = err(builder(plate()).load(Load::PointMoment {
        particle: 3,
        moment: Vector3::new(0.0, 0.1, 1.0),
        time_function: TimeFunction::Constant,
    }));
    assert!(matches!(e, ShellError::DrillingMoment { .. }), "{e}");
    assert!(e.to_string().contains("99.5 %"), "{e}");
}

/// A moment is carried whole while the directors turn toward its axis (the conservative
/// torque of `model::moment`, no drilling part), and the run stops with `DrillingMoment`
/// once a loaded director comes within 25.8° of the axis (issue 10, item 2: at 1.25 × Mmax
/// of the Sze 3.2 roll-up about 63 % of the end moment used to be dropped silently).
#[test]
fn a_moment_turning_into_drilling_stops_the_run() {
    let run = |angle: f64| {
        let c = plate();
        let edge = c.indices("edge_x0").unwrap().to_vec();
        let tip = c.set("edge_x1").unwrap().clone();
        let ids = tip.indices.clone();
        let mut sim = builder(c)
            .constraint(Constraint::clamped(edge))
            .load(Load::LineMoment {
                set: tip,
                moment_per_length: Vector3::new(0.0, 1e-3, 0.0),
                time_function: TimeFunction::Constant,
            })
            .build()
            .unwrap();
        sim.run_steps(5).unwrap();
        // turn the tip directors about x, toward the moment axis y
        for &i in &ids {
            sim.rotate_particle(i, Vector3::new(angle, 0.0, 0.0))
                .unwrap();
        }
        let r = sim.step();
        (r, ids, sim)
    };
    // 30°: |d·ŷ| = 0.5, the moment is carried: torque perpendicular to the director, of
    // magnitude M/cos 30°
    let (r, ids, sim) = run(std::f64::consts::FRAC_PI_6);
    r.expect("a moment 30° off the surface is carried");
    let d = sim.directors()[ids[0]];
    let m = Vector3::new(0.0, 1e-3, 0.0);
    let t = shellsph::model::moment::axial_torque(&d, &m);
    assert!(t.dot(&d).abs() < 1e-15 * t.norm().max(1e-300) + 1e-18);
    let c = d.y.abs();
    assert!((t.norm() - 1e-3 / (1.0 - c * c).sqrt()).abs() < 1e-12);
    // 70°: |d·ŷ| ≈ 0.94 > 0.9
    let (r, _, _) = run(70f64.to_radians());
    match r.expect_err("drilling") {
        ShellError::DrillingMoment { fraction, step, .. } => {
            assert!(fraction > 0.9 && fraction <= 0.95, "{fraction}");
            assert_eq!(step, 6);
        }
        e => panic!("{e}"),
    }
}

/// `Diverged` names where the blow-up started (issue 10, item 8: a NaN load on particle
/// 111 used to be reported at particle 67, the first non-finite one in index order).
#[test]
fn diverged_names_the_origin_of_the_blow_up() {
    let c = rectangle(1.0, 1.0, 16, 16).unwrap();
    let edge = c.indices("edge_x0").unwrap().to_vec();
    let loaded = 8 * 17 + 11;
    let mut sim = builder(c)
        .constraint(Constraint::clamped(edge))
        .load(Load::PointForce {
            particle: loaded,
            force: Vector3::new(0.0, 0.0, 1.0),
            time_function: TimeFunction::custom(|t| if t > 0.0 { f64::NAN } else { 0.0 }),
        })
        .build()
        .unwrap();
    let mut e = None;
    for _ in 0..5 {
        if let Err(err) = sim.step() {
            e = Some(err);
            break;
        }
    }
    match e {
        Some(ShellError::Diverged { particle, .. }) => assert_eq!(particle, loaded),
        other => panic!("{other:?}"),
    }
}

/// A declared spacing far from the particles' real one is rejected before the neighbour
/// lists are built (issue 10, item 8: 10× was accepted, nearly all pairs interacted and
/// the answer was 12 % off); ±45 % jitter and h/dp = 3 stay accepted.
#[test]
fn declared_spacing_must_match_the_particles() {
    let mut c = rectangle(1.0, 1.0, 20, 20).unwrap();
    c.spacing = Spacing::Uniform(10.0 * c.spacing_of(0));
    let e = err(builder(c));
    assert!(
        matches!(
            e,
            ShellError::InvalidParameter {
                name: "spacing",
                ..
            }
        ),
        "{e}"
    );
    let mut c = rectangle(1.0, 1.0, 20, 20).unwrap();
    c.jitter(0.45, 3).unwrap();
    builder(c).build().unwrap();
    let params = SolverParams {
        h_over_dp: 3.0,
        ..SolverParams::new()
    };
    builder(rectangle(1.0, 1.0, 20, 20).unwrap())
        .params(params)
        .build()
        .unwrap();
}
