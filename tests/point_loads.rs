//! Consistent point loads (docs/theory.md §7): the reproducing-kernel weights at a point
//! keep the resultant and its moment, reproduce linear fields, are the work conjugate of
//! the interpolated displacement, fold correctly onto mirror planes, and bad points are
//! typed errors.

use nalgebra::Vector3;
use proptest::prelude::*;
use shellsph::model::{PointInterpolant, PointLoadDistribution, cylindrical_panel, rectangle};
use shellsph::output::Probe;
use shellsph::prelude::*;
use shellsph::solve::{QuasiStaticParams, keep_going, solve};

fn material() -> SaintVenantKirchhoff {
    SaintVenantKirchhoff::new(1e6, 0.3, 1.0).unwrap()
}

/// A flat `[0, lx] × [0, ly]` plate on `nx × ny` intervals, its interior particles moved
/// by up to `jitter` spacings (deterministic pseudo-random), built without loads.
fn plate(nx: usize, jitter: f64, seed: u64) -> Simulation {
    let ny = ((0.8 * nx as f64).round() as usize).max(2);
    let mut cloud = rectangle(1.0, 0.8, nx, ny).unwrap();
    let dp = (1.0 / nx as f64).min(0.8 / ny as f64);
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    for x in cloud.positions.iter_mut() {
        let interior = x.x > 1e-9 && x.x < 1.0 - 1e-9 && x.y > 1e-9 && x.y < 0.8 - 1e-9;
        if interior {
            x.x += jitter * dp * rnd();
            x.y += jitter * dp * rnd();
        }
    }
    SimulationBuilder::new()
        .particles(cloud)
        .thickness(0.01)
        .material(material())
        .build()
        .unwrap()
}

fn interpolant(sim: &Simulation, p: Vector3<f64>) -> PointInterpolant {
    sim.point_interpolant(p).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// `Σ f_j = F` and `Σ (X_j − x_p) × f_j = 0` on regular and jittered flat layouts, at
    /// interior, edge and corner points; linear fields are reproduced exactly.
    #[test]
    fn resultant_moment_and_linear_fields(
        nx in 5usize..14, jitter in 0.0f64..0.3, seed in 0u64..1000,
        px in 0.0f64..1.0, py in 0.0f64..0.8,
        fx in -1.0f64..1.0, fy in -1.0f64..1.0, fz in -1.0f64..1.0,
    ) {
        let sim = plate(nx, jitter, seed);
        let geo = sim.reference();
        let p = Vector3::new(px, py, 0.0);
        let ip = interpolant(&sim, p);
        prop_assert!(ip.linear);
        let f = Vector3::new(fx, fy, fz);
        let forces = ip.forces(&f);
        let sum: Vector3<f64> = forces.iter().sum();
        prop_assert!((sum - f).norm() < 1e-12 * (1.0 + f.norm()), "{sum} vs {f}");
        let moment: Vector3<f64> = ip
            .particles
            .iter()
            .zip(&forces)
            .map(|(&s, fs)| (geo.position[s as usize] - p).cross(fs))
            .sum();
        prop_assert!(moment.norm() < 1e-12 * (1.0 + f.norm()), "moment {moment}");
        // a linear field u = a + B X (B any 3×3) is interpolated exactly
        let a = Vector3::new(0.3, -0.2, 0.1);
        let b = nalgebra::Matrix3::new(0.5, -1.0, 0.0, 2.0, 0.3, 0.0, -0.7, 1.1, 0.0);
        let u: Vec<Vector3<f64>> = geo.position[..sim.len()].iter().map(|x| a + b * x).collect();
        let uh = ip.interpolate(&u);
        prop_assert!((uh - (a + b * p)).norm() < 1e-11, "{uh} vs {}", a + b * p);
    }

    /// The interpolated displacement is the work conjugate of the distributed force:
    /// `Σ_j f_j·u_j = F·u_h(x_p)` for a random nodal field, with and without mirror planes.
    #[test]
    fn work_conjugate(
        seed in 0u64..1000, px in 0.0f64..0.5, py in 0.0f64..0.5,
        fx in -1.0f64..1.0, fy in -1.0f64..1.0, fz in -1.0f64..1.0,
        mx in -1.0f64..1.0, my in -1.0f64..1.0,
    ) {
        let full = plate(9, 0.2, seed);
        let quarter = SimulationBuilder::new()
            .particles(rectangle(0.5, 0.5, 5, 5).unwrap())
            .thickness(0.01)
            .material(material())
            .symmetry_plane(Vector3::new(0.5, 0.0, 0.0), Vector3::x())
            .symmetry_plane(Vector3::new(0.0, 0.5, 0.0), Vector3::y())
            .build()
            .unwrap();
        for sim in [&full, &quarter] {
            let ip = interpolant(sim, Vector3::new(px, py, 0.0));
            let mut s = seed;
            let u: Vec<Vector3<f64>> = (0..sim.len())
                .map(|_| {
                    let mut c = [0.0; 3];
                    for v in c.iter_mut() {
                        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                        *v = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                    }
                    Vector3::from(c)
                })
                .collect();
            let f = Vector3::new(fx, fy, fz);
            let work: f64 = ip.particles.iter().zip(ip.forces(&f)).map(|(&s, fs)| fs.dot(&u[s as usize])).sum();
            prop_assert!((work - f.dot(&ip.interpolate(&u))).abs() < 1e-13);
            let m = Vector3::new(mx, my, 0.0);
            let work: f64 = ip.particles.iter().zip(ip.torques(&m)).map(|(&s, ts)| ts.dot(&u[s as usize])).sum();
            prop_assert!((work - m.dot(&ip.interpolate_axial(&u))).abs() < 1e-13);
        }
    }
}

/// The 12 × 12 plate on `[0, 1]²` and the quarter `[0, 0.5]²` of it that `symmetry`
/// completes, both with the point-load distribution `dist`; the quarter's interpolant at
/// the centre `(0.5, 0.5)` gives each of its particles the full model's load share times
/// its area share (1 inside, ½ on a plane, ¼ at the corner) for a quarter force.
fn assert_quarter_folds_onto_the_full_model(
    dist: PointLoadDistribution,
    boundary: BoundarySymmetry,
    symmetry: impl FnOnce(SimulationBuilder, &ParticleCloud) -> SimulationBuilder,
) {
    let mut params = SolverParams::new();
    params.point_loads = dist;
    params.boundary_symmetry = boundary;
    let full = SimulationBuilder::new()
        .params(params.clone())
        .particles(rectangle(1.0, 1.0, 12, 12).unwrap())
        .thickness(0.01)
        .material(material())
        .build()
        .unwrap();
    let cloud = rectangle(0.5, 0.5, 6, 6).unwrap();
    let quarter = symmetry(SimulationBuilder::new().params(params), &cloud)
        .particles(cloud)
        .thickness(0.01)
        .material(material())
        .build()
        .unwrap();
    let c = Vector3::new(0.5, 0.5, 0.0);
    let f = Vector3::new(0.0, 0.0, -1.0);
    let (ipf, ipq) = (interpolant(&full, c), interpolant(&quarter, c));
    let (ff, fq) = (ipf.forces(&f), ipq.forces(&(f / 4.0)));
    let (gf, gq) = (full.reference(), quarter.reference());
    let mut matched = 0;
    for (k, &s) in ipq.particles.iter().enumerate() {
        let x = gq.position[s as usize];
        let j = ipf
            .particles
            .iter()
            .position(|&t| (gf.position[t as usize] - x).norm() < 1e-9)
            .expect("the quarter's loaded particle is loaded in the full model");
        let share = gq.area[s as usize] / gf.area[ipf.particles[j] as usize];
        assert!(
            (fq[k] - ff[j] * share).norm() < 1e-12,
            "{dist:?}, particle at {x}: {} vs {} × {share}",
            fq[k],
            ff[j]
        );
        matched += 1;
    }
    assert!(matched >= 6, "{matched}");
    // the full model's load is symmetric and sums to F
    let sum: Vector3<f64> = ff.iter().sum();
    assert!((sum - f).norm() < 1e-12);
}

/// With two mirror planes the quarter plate's distributed load is the full plate's, for
/// the single pass and for the smoothed (two-pass) distribution, whose inner interpolants
/// see the mirror particles too.
#[test]
fn mirror_planes_fold_onto_the_full_model() {
    for dist in [
        PointLoadDistribution::Consistent,
        PointLoadDistribution::Smoothed,
    ] {
        assert_quarter_folds_onto_the_full_model(dist, BoundarySymmetry::Mirror, |b, _| {
            b.symmetry_plane(Vector3::new(0.5, 0.0, 0.0), Vector3::x())
                .symmetry_plane(Vector3::new(0.0, 0.5, 0.0), Vector3::y())
        });
    }
}

/// The symmetry constraints of the quarter `[0, 0.5]²` at its edges `x = 0.5`, `y = 0.5`.
fn symmetry_constraints(b: SimulationBuilder, cloud: &ParticleCloud) -> SimulationBuilder {
    let on = |axis: usize| -> Vec<usize> {
        (0..cloud.len())
            .filter(|&i| (cloud.positions[i][axis] - 0.5).abs() < 1e-12)
            .collect()
    };
    b.constraint(Constraint::symmetry(on(0), Vector3::x(), Vector3::z()))
        .constraint(Constraint::symmetry(on(1), Vector3::y(), Vector3::z()))
}

/// Symmetry edges given as boundary conditions: by default they become mirror planes, and
/// as conditions alone (no mirror particles) the interpolant adds the particles' images
/// across them; either way the load at the corner is the full model's (positive weights
/// spread over the full disk), not the one-sided fit of the quarter disk, whose weights go
/// negative.
#[test]
fn symmetry_constraints_fold_onto_the_full_model() {
    for boundary in [BoundarySymmetry::Mirror, BoundarySymmetry::Condition] {
        assert_quarter_folds_onto_the_full_model(
            PointLoadDistribution::Consistent,
            boundary,
            symmetry_constraints,
        );
    }
    // without the images (a constraint that is not a symmetry: the edges only held
    // against the out-of-plane translation) the corner fit is one-sided
    let cloud = rectangle(0.5, 0.5, 6, 6).unwrap();
    let edge: Vec<usize> = (0..cloud.len())
        .filter(|&i| cloud.positions[i].x > 0.5 - 1e-12 || cloud.positions[i].y > 0.5 - 1e-12)
        .collect();
    let sim = SimulationBuilder::new()
        .particles(cloud)
        .thickness(0.01)
        .material(material())
        .constraint(Constraint::new(
            edge,
            Dofs {
                translation: [false, false, true],
                rotation: [false; 3],
            },
        ))
        .build()
        .unwrap();
    assert!(sim.reference().boundary_planes.is_empty());
    let ip = interpolant(&sim, Vector3::new(0.5, 0.5, 0.0));
    let min = ip
        .translation
        .iter()
        .map(|w| w[(2, 2)])
        .fold(f64::INFINITY, f64::min);
    assert!(min < 0.0, "one-sided weights are all positive: {min}");
}

/// The smoothed distribution (the default) keeps the single pass where its support reaches
/// a symmetry plane left as a boundary condition ([`BoundarySymmetry::Condition`]), and
/// composes two passes elsewhere, on the same model; by default the planes are mirror
/// planes and the corner load is two passes too.
#[test]
fn smoothed_keeps_the_single_pass_at_symmetry_conditions() {
    assert_eq!(
        SolverParams::new().point_loads,
        PointLoadDistribution::Smoothed
    );
    let cloud = rectangle(0.5, 0.5, 6, 6).unwrap();
    let quarter = |boundary_symmetry| {
        let params = SolverParams {
            boundary_symmetry,
            ..SolverParams::new()
        };
        symmetry_constraints(SimulationBuilder::new().params(params), &cloud)
            .particles(cloud.clone())
            .thickness(0.01)
            .material(material())
            .build()
            .unwrap()
    };
    let at_plane = Vector3::new(0.5, 0.5, 0.0);
    let mirrored = quarter(BoundarySymmetry::Mirror);
    let (geo, kernel) = (mirrored.reference(), &mirrored.params().kernel);
    assert!(geo.boundary_planes.is_empty() && !geo.ghosts().is_empty());
    let once = PointInterpolant::at_point(geo, kernel, at_plane).unwrap();
    assert_eq!(
        interpolant(&mirrored, at_plane),
        once.smoothed(geo, kernel).unwrap()
    );
    let quarter = quarter(BoundarySymmetry::Condition);
    let (geo, kernel) = (quarter.reference(), &quarter.params().kernel);
    assert_eq!(geo.boundary_planes.len(), 2);
    let once = |p| PointInterpolant::at_point(geo, kernel, p).unwrap();
    assert_eq!(interpolant(&quarter, at_plane), once(at_plane));
    // away from the planes (farther than the support 2h from both) the two passes
    let inside = Vector3::new(0.0, 0.0, 0.0);
    let smoothed = interpolant(&quarter, inside);
    assert_eq!(smoothed, once(inside).smoothed(geo, kernel).unwrap());
    assert!(smoothed.particles.len() > once(inside).particles.len());
}

/// On a curved shell the resultant is exact, and so is the moment about `x_p` of a force
/// along the normal; a tangential force has the moment `δ n × F` with the offset
/// `δ = Σ N_j n·(X_j − x_p) = O(κ h²)` of the interpolated point.
#[test]
fn curved_shell_resultant_and_moment() {
    let r = 2.0;
    let sim = SimulationBuilder::new()
        .particles(cylindrical_panel(r, 1.0, 0.0, 1.0, 12, 24).unwrap())
        .thickness(0.01)
        .material(material())
        .build()
        .unwrap();
    let geo = sim.reference();
    let i = sim.len() / 2 + 3;
    let ip = PointInterpolant::at_particle(geo, &sim.params().kernel, i).unwrap();
    let (p, n) = (geo.position[i], geo.normal[i]);
    for f in [n * 2.0, geo.e1[i] * 1.5 + n * 0.3] {
        let forces = ip.forces(&f);
        let sum: Vector3<f64> = forces.iter().sum();
        assert!((sum - f).norm() < 1e-12, "{sum} vs {f}");
        let moment: Vector3<f64> = ip
            .particles
            .iter()
            .zip(&forces)
            .map(|(&s, fs)| (geo.position[s as usize] - p).cross(fs))
            .sum();
        let delta: f64 = ip
            .particles
            .iter()
            .zip(&ip.translation)
            .map(|(&s, w)| w[(0, 0)] * n.dot(&(geo.position[s as usize] - p)))
            .sum();
        let h = geo.smoothing[i];
        assert!(delta.abs() < h * h / r, "δ = {delta}, h²/R = {}", h * h / r);
        assert!((moment - (n * delta).cross(&f)).norm() < 1e-12, "{moment}");
    }
}

/// A point load's build-time distribution is what `Consistent` and `Smoothed` say, `Nodal`
/// keeps it on the particle, and the probe reads the conjugate displacement.
#[test]
fn builder_distributions_and_probe() {
    let cloud = rectangle(1.0, 1.0, 10, 10).unwrap();
    let centre = cloud.indices("centre").unwrap()[0];
    let run = |dist: PointLoadDistribution| {
        let mut params = SolverParams::new();
        params.point_loads = dist;
        let mut sim = SimulationBuilder::new()
            .params(params)
            .particles(cloud.clone())
            .thickness(0.02)
            .material(material())
            .constraint(Constraint::clamped("boundary"))
            .load(Load::PointForce {
                particle: centre,
                force: Vector3::new(0.0, 0.0, -1e-3),
                time_function: TimeFunction::Constant,
            })
            .build()
            .unwrap();
        solve(&mut sim, &[1.0], &QuasiStaticParams::new(), keep_going).unwrap();
        sim
    };
    let (c, m, n) = (
        run(PointLoadDistribution::Consistent),
        run(PointLoadDistribution::Smoothed),
        run(PointLoadDistribution::Nodal),
    );
    // the spread loads move the centre less than a nodal one, the smoothed least
    let uz = |s: &Simulation, i: usize| s.displacement(i).unwrap().z;
    assert!(uz(&m, centre) > uz(&c, centre) && uz(&c, centre) > uz(&n, centre));
    // the probe is the interpolant of the nodal displacements, under either distribution
    for s in [&c, &m] {
        let x = s.reference().position[centre];
        let ip = s.point_interpolant(x).unwrap();
        let probe = Probe::PointDisplacement {
            point: x,
            component: 2,
        };
        probe.validate(s).unwrap();
        let expected = ip.interpolate(&s.displacements()).z;
        assert!((probe.read(s) - expected).abs() <= 1e-15 * expected.abs().max(1e-30));
        assert_eq!(s.point_load_displacement(centre).unwrap().z, expected);
    }
    // the centre of the 10 × 10 plate is farther than 4h from its edges: the smoothed
    // interpolant there is the composition of two passes
    let x = m.reference().position[centre];
    let (geo, kernel) = (m.reference(), &m.params().kernel);
    let once = PointInterpolant::at_point(geo, kernel, x).unwrap();
    assert_eq!(
        m.point_interpolant(x).unwrap(),
        once.smoothed(geo, kernel).unwrap()
    );
    assert_eq!(c.point_interpolant(x).unwrap(), once);
    assert_eq!(
        n.point_load_displacement(centre).unwrap(),
        n.displacement(centre).unwrap()
    );
}

/// Bad points and loads are typed errors at build (or probe validation), never a panic
/// or a NaN.
#[test]
fn bad_points_are_typed_errors() {
    let sim = plate(8, 0.0, 1);
    let far = Vector3::new(5.0, 5.0, 0.0);
    let above = Vector3::new(0.5, 0.4, 0.05);
    for p in [far, above] {
        match sim.point_interpolant(p) {
            Err(ShellError::PointOffShell { distance, .. }) => assert!(distance > 0.0),
            other => panic!("{other:?}"),
        }
    }
    match sim.point_interpolant(Vector3::new(f64::NAN, 0.0, 0.0)) {
        Err(ShellError::InvalidParameter { name, .. }) => assert_eq!(name, "point"),
        other => panic!("{other:?}"),
    }
    let probe = Probe::PointDisplacement {
        point: far,
        component: 2,
    };
    assert!(matches!(
        probe.validate(&sim),
        Err(ShellError::PointOffShell { .. })
    ));
    assert!(probe.read(&sim).is_nan());
    let bad_component = Probe::PointDisplacement {
        point: Vector3::new(0.5, 0.4, 0.0),
        component: 3,
    };
    assert!(matches!(
        bad_component.validate(&sim),
        Err(ShellError::InvalidParameter { .. })
    ));
    let build = |l: Load| {
        SimulationBuilder::new()
            .particles(rectangle(1.0, 1.0, 6, 6).unwrap())
            .thickness(0.01)
            .material(material())
            .load(l)
            .build()
    };
    let tf = TimeFunction::Constant;
    assert!(matches!(
        build(Load::PointForceAt {
            point: far,
            force: Vector3::z(),
            time_function: tf.clone()
        }),
        Err(ShellError::PointOffShell { .. })
    ));
    assert!(matches!(
        build(Load::PointForceAt {
            point: Vector3::new(0.5, 0.5, 0.0),
            force: Vector3::new(f64::INFINITY, 0.0, 0.0),
            time_function: tf.clone()
        }),
        Err(ShellError::InvalidParameter { .. })
    ));
    assert!(matches!(
        build(Load::PointMomentAt {
            point: Vector3::new(0.5, f64::NAN, 0.0),
            moment: Vector3::x(),
            time_function: tf.clone()
        }),
        Err(ShellError::InvalidParameter { .. })
    ));
    assert!(matches!(
        build(Load::PointForce {
            particle: 10_000,
            force: Vector3::z(),
            time_function: tf
        }),
        Err(ShellError::NoSuchParticle { .. })
    ));
    assert!(matches!(
        PointInterpolant::at_particle(sim.reference(), &sim.params().kernel, 10_000),
        Err(ShellError::NoSuchParticle { .. })
    ));
}

/// A point moment between particles bends a cantilever strip like the same moment on
/// the nearest particle: the rotation interpolated at the point follows `M L/(E I)`.
#[test]
fn point_moment_at_a_point_bends_the_strip() {
    let (e, t, b, l) = (1e6, 0.01, 0.2, 1.0);
    let m = 1e-4;
    let mut sim = SimulationBuilder::new()
        .particles(rectangle(l, b, 20, 4).unwrap())
        .thickness(t)
        .material(material())
        .constraint(Constraint::clamped("edge_x0"))
        .load(Load::PointMomentAt {
            point: Vector3::new(0.975, 0.1, 0.0),
            moment: Vector3::new(0.0, -m, 0.0),
            time_function: TimeFunction::Constant,
        })
        .build()
        .unwrap();
    solve(&mut sim, &[1.0], &QuasiStaticParams::new(), keep_going).unwrap();
    // beam: tip deflection of a moment at x = a ≈ L is M a²/(2 E I), E I = E b t³/12
    let ei = e * b * t * t * t / 12.0;
    let w = sim
        .point_interpolant(Vector3::new(0.975, 0.1, 0.0))
        .unwrap();
    let w = sim.interpolated_displacement(&w).z;
    let beam = m * 0.975 * 0.975 / (2.0 * ei);
    println!("w {w:e}, beam {beam:e}");
    assert!(
        w.is_finite() && (w / beam - 1.0).abs() < 0.05,
        "{w} vs {beam}"
    );
}

/// Scenes accept `[solver] point_loads`.
#[cfg(feature = "serde")]
#[test]
fn scenes_parse_point_loads() {
    let src = include_str!("../scenes/sze_3_1_end_shear.toml");
    let with = |v: &str| {
        src.replace(
            "[geometry]",
            &format!("[solver]\npoint_loads = \"{v}\"\n\n[geometry]"),
        )
    };
    let s = shellsph::scene::Scene::from_toml_str(&with("nodal"), "x.toml").unwrap();
    assert_eq!(
        s.solver_params().unwrap().point_loads,
        PointLoadDistribution::Nodal
    );
    let s = shellsph::scene::Scene::from_toml_str(&with("lumped"), "x.toml").unwrap();
    assert!(matches!(
        s.solver_params(),
        Err(ShellError::InvalidParameter { .. })
    ));
}

/// The interpolant's weights at the centre of an `nx × ny` unit plate given through the
/// user's path (spacing derived), keyed by grid offset `(a, b)` from the centre particle,
/// with the support's stretch.
fn centre_weights(
    nx: usize,
    ny: usize,
    dist: PointLoadDistribution,
) -> (
    std::collections::BTreeMap<(i64, i64), f64>,
    nalgebra::Matrix2<f64>,
) {
    let mut cloud = rectangle(1.0, 1.0, nx, ny).unwrap();
    cloud.spacing = shellsph::model::Spacing::FromNeighbours;
    let mut params = SolverParams::new();
    params.point_loads = dist;
    let sim = SimulationBuilder::new()
        .params(params)
        .particles(cloud)
        .thickness(0.01)
        .material(material())
        .build()
        .unwrap();
    let ip = sim.point_interpolant(Vector3::new(0.5, 0.5, 0.0)).unwrap();
    let x = &sim.reference().position;
    let (dx, dy) = (1.0 / nx as f64, 1.0 / ny as f64);
    let weights = ip
        .particles
        .iter()
        .zip(&ip.translation)
        .map(|(&s, w)| {
            let r = x[s as usize] - Vector3::new(0.5, 0.5, 0.0);
            (
                ((r.x / dx).round() as i64, (r.y / dy).round() as i64),
                w[(2, 2)],
            )
        })
        .collect();
    (weights, ip.stretch)
}

/// On a grid stretched 3:1 the support is the ellipse whose stretch is the cells' shape,
/// `A = diag(√(dx/dy), √(dy/dx))`, and the weights are the square grid's, offset for offset
/// (grid index `(a, b)` from the load), for one pass and for two: the load spans as many
/// particle rows along the coarse direction as along the fine one.
#[test]
fn stretched_grid_weights_are_the_square_grids() {
    for dist in [
        PointLoadDistribution::Consistent,
        PointLoadDistribution::Smoothed,
    ] {
        let (square, id) = centre_weights(32, 32, dist);
        let (stretched, a) = centre_weights(48, 16, dist);
        assert!((id - nalgebra::Matrix2::identity()).norm() < 1e-12, "{id}");
        let want = nalgebra::Matrix2::new(1.0 / 3f64.sqrt(), 0.0, 0.0, 3f64.sqrt());
        assert!((a - want).norm() < 1e-12, "{a}");
        assert_eq!(
            square.keys().collect::<Vec<_>>(),
            stretched.keys().collect::<Vec<_>>(),
            "{dist:?}"
        );
        for (k, w) in &square {
            assert!(
                (w - stretched[k]).abs() < 1e-12,
                "{dist:?} {k:?}: {w} vs {}",
                stretched[k]
            );
        }
    }
}
