//! The 3-D continuum solid: CSPM linear reproduction, rigid rotations without stress,
//! and the uniform-stretch patch test.

use nalgebra::{Matrix3, Rotation3, Vector3};
use proptest::prelude::*;
use shellsph::prelude::*;
use shellsph::solid::{RelaxParams, Solid, SolidBuilder, SolidCloud, solid_plate_with_counts};

fn steel() -> SaintVenantKirchhoff {
    SaintVenantKirchhoff::new(2.0e11, 0.3, 7800.0).unwrap()
}

/// A small block, its particles moved by up to `jitter` spacings (seeded).
fn block(jitter: f64, seed: u64) -> SolidCloud {
    let mut c = solid_plate_with_counts(0.6, 0.4, 0.3, 6, 4, 3).unwrap();
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    };
    for p in &mut c.positions {
        *p += Vector3::new(next(), next(), next()) * (jitter * 0.1);
    }
    c
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// The corrected 3-D gradient reproduces every linear displacement field exactly, at
    /// every particle, on irregular layouts, edges and corners included.
    #[test]
    fn cspm_3d_reproduces_linear_fields(
        a in proptest::array::uniform9(-0.3f64..0.3),
        c in proptest::array::uniform3(-1.0f64..1.0),
        seed in 0u64..1000,
    ) {
        let cloud = block(0.3, seed);
        let g = Matrix3::from_row_slice(&a);
        let shift = Vector3::from(c);
        let solid = SolidBuilder::new().particles(cloud.clone()).material(steel()).build();
        let mut solid = solid.unwrap();
        let u: Vec<_> = cloud.positions.iter().map(|x| g * x + shift).collect();
        solid.set_displacements(&u).unwrap();
        for f in solid.deformation_gradients() {
            prop_assert!((f - Matrix3::identity() - g).amax() < 1e-11, "{}", f);
        }
    }

    /// A rigid rotation (any angle, any translation) gives zero Green–Lagrange strain,
    /// zero stress, zero stored energy and zero force, hourglass control included.
    #[test]
    fn rigid_rotation_gives_zero_strain_and_stress(
        angles in proptest::array::uniform3(-3.0f64..3.0),
        c in proptest::array::uniform3(-1.0f64..1.0),
        seed in 0u64..1000,
    ) {
        let cloud = block(0.3, seed);
        let r = Rotation3::from_euler_angles(angles[0], angles[1], angles[2]);
        let mut solid = SolidBuilder::new().particles(cloud.clone()).material(steel()).build().unwrap();
        let u: Vec<_> = cloud.positions.iter().map(|x| r * x - x + Vector3::from(c)).collect();
        solid.set_displacements(&u).unwrap();
        for f in solid.deformation_gradients() {
            let e = 0.5 * (f.transpose() * f - Matrix3::identity());
            prop_assert!(e.amax() < 1e-12, "{}", e);
            let (p, _) = shellsph::solid::stress(solid.material(), &f);
            prop_assert!(p.amax() < 1e-12 * 2.0e11 * 10.0, "{}", p);
        }
        // energy against that of a 1e-3 strain
        let scale = 2.0e11 * 1e-6 * cloud.total_volume();
        prop_assert!(solid.strain_energy().abs() < 1e-12 * scale);
        let fmax = solid.forces().iter().map(|f| f.amax()).fold(0.0, f64::max);
        prop_assert!(fmax < 1e-9 * 2.0e11 * 1e-3 * 0.01, "{}", fmax);
    }
}

/// A steel solid on `cloud` at the displacements `u(X)`.
fn steel_under(cloud: &SolidCloud, u: impl Fn(&Vector3<f64>) -> Vector3<f64>) -> Solid {
    let mut solid = SolidBuilder::new()
        .particles(cloud.clone())
        .material(steel())
        .build()
        .unwrap();
    let u: Vec<_> = cloud.positions.iter().map(u).collect();
    solid.set_displacements(&u).unwrap();
    solid
}

/// Whether `x` lies at least `reach` inside the 1.2-cube of [`solid_plate_with_counts`]
/// (`z` about the mid-plane).
fn inside_cube(x: &Vector3<f64>, reach: f64) -> bool {
    x.x > reach && x.x < 1.2 - reach && x.y > reach && x.y < 1.2 - reach && x.z.abs() < 0.6 - reach
}

/// Patch test, uniform stretch: under a displacement `u = ε x` the stress is uniform and
/// the internal force vanishes at every particle with a full neighbourhood.
#[test]
fn uniform_stretch_leaves_the_interior_in_equilibrium() {
    let cloud = solid_plate_with_counts(1.2, 1.2, 1.2, 12, 12, 12).unwrap();
    let eps = 1e-3;
    let solid = steel_under(&cloud, |x| Vector3::new(eps * x.x, 0.0, 0.0));
    // a particle whose neighbours all have full neighbourhoods: two supports inside
    let reach = 4.0 * solid.smoothing_length() + 1e-9;
    let scale = 2.0e11 * eps * 0.01; // a stress times a face of one particle
    let mut interior = 0;
    for (i, x) in cloud.positions.iter().enumerate() {
        if inside_cube(x, reach) {
            interior += 1;
            assert!(
                solid.forces()[i].amax() < 1e-9 * scale,
                "{i}: {}",
                solid.forces()[i]
            );
        }
    }
    assert!(interior > 0);
    for f in solid.deformation_gradients() {
        assert!((f[(0, 0)] - 1.0 - eps).abs() < 1e-12);
    }
}

/// Patch test under load: a bar pulled by a line force on its free end, held on the
/// other end by a roller face (axial translation only) and one pinned line, relaxes to
/// the uniform stretch `ε = σ/E` with the Poisson contraction, up to the surface error
/// of weights that are not integration-consistent (measured +2.3 % on 4 × 5 × 21
/// particles: the shell's integration-consistency correction, `shellsph::sph::consistency`,
/// is two-dimensional and not applied to the solid).
#[test]
fn pulled_bar_relaxes_to_uniform_stretch() {
    let (l, b, t) = (1.0, 0.2, 0.2);
    let cloud = solid_plate_with_counts(l, b, t, 20, 4, 4).unwrap();
    let e = 1.0e6;
    let mat = SaintVenantKirchhoff::new(e, 0.3, 1000.0).unwrap();
    let sigma = 1.0e2;
    let corner = cloud.nearest(Vector3::new(0.0, 0.0, -t / 2.0)).unwrap();
    let mut solid = SolidBuilder::new()
        .particles(cloud.clone())
        .material(mat)
        .constraint(Constraint::new(
            "edge_x0",
            Dofs {
                translation: [true, false, false],
                rotation: [false; 3],
            },
        ))
        .constraint(Constraint::pinned(vec![corner]))
        .constraint(Constraint::new(
            vec![cloud.nearest(Vector3::new(0.0, b, -t / 2.0)).unwrap()],
            Dofs {
                translation: [true, false, true],
                rotation: [false; 3],
            },
        ))
        .load(Load::LineForce {
            set: cloud.sets["edge_x1"].clone(),
            force_per_length: Vector3::new(sigma * t, 0.0, 0.0),
            time_function: TimeFunction::Constant,
        })
        .build()
        .unwrap();
    solid
        .relax(
            1.0,
            &RelaxParams {
                tolerance: 1e-8,
                ..RelaxParams::default()
            },
        )
        .unwrap();
    let eps = sigma / e;
    let tip = cloud.sets["edge_x1"]
        .indices
        .iter()
        .map(|&i| solid.displacements()[i].x)
        .sum::<f64>()
        / cloud.sets["edge_x1"].len() as f64;
    let err = (tip / (eps * l) - 1.0).abs();
    assert!(err < 0.03, "tip {tip} against {}: {err}", eps * l);
}

/// The static Newton solver ([`shellsph::solve::SolidNewton`]) and dynamic relaxation
/// find the same equilibrium of a clamped block under a tip load in the nonlinear range
/// (tip deflection about 5 % of the length): the displacements agree to within the
/// relaxation's tolerance, and Newton's residual is below its own.
#[test]
fn newton_agrees_with_relaxation_on_a_block() {
    use shellsph::solve::{SolidNewton, SolidNewtonParams};
    let make = || {
        let cloud = solid_plate_with_counts(1.0, 0.2, 0.2, 10, 2, 3).unwrap();
        let tip = cloud.sets["edge_x1"].clone();
        SolidBuilder::new()
            .particles(cloud)
            .material(SaintVenantKirchhoff::new(1.0e6, 0.3, 1000.0).unwrap())
            .constraint(Constraint::clamped("edge_x0"))
            .load(Load::LineForce {
                set: tip,
                force_per_length: Vector3::new(0.0, 0.0, -100.0),
                time_function: TimeFunction::Constant,
            })
            .build()
            .unwrap()
    };
    let mut relaxed = make();
    let params = RelaxParams {
        tolerance: 1e-7,
        ..RelaxParams::default()
    };
    relaxed.relax(1.0, &params).unwrap();
    let mut solid = make();
    let mut newton = SolidNewton::new(&solid).unwrap();
    let np = SolidNewtonParams {
        increments: 2,
        ..SolidNewtonParams::default()
    };
    let report = newton.solve(&mut solid, 1.0, &np).unwrap();
    println!("{report:?}");
    assert!(report.residual < 1e-8 && solid.residual() < 1e-8);
    assert_eq!(report.increments, 2);
    let umax = relaxed
        .displacements()
        .iter()
        .map(|u| u.norm())
        .fold(0.0, f64::max);
    assert!(umax > 0.04, "{umax}");
    let diff = relaxed
        .displacements()
        .iter()
        .zip(solid.displacements())
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    assert!(
        diff < 1e-4 * umax,
        "max |u_newton - u_relax| = {diff:e}, max |u| = {umax:e}"
    );
}

/// Integration consistency in 3-D (the solid's analogue of the shell's
/// `shellsph_validation::layouts::divergence_residual`): a linear field `u = ε x` gives a
/// constant stress (the corrected gradient reproduces it exactly, hourglass forces
/// vanish), so the force on particle `j` is `T · Σ_i (V_j G_ji − V_i G_ij)`, which the
/// continuum says is zero. On the regular grid it is zero to round-off
/// ([`uniform_stretch_leaves_the_interior_in_equilibrium`]); on a layout jittered by up to
/// 0.15 spacings it is not, since the 3-D weights are not made integration-consistent
/// (the shell's correction `shellsph::sph::consistency` is two-dimensional). Measured
/// here (largest 0.57, mean 0.20: a fifth of a stress times a face on average, which is
/// the 3-D counterpart of the correction the shell has and the solid lacks), in units
/// of a stress times one particle face (`E ε dp²`), over the particles one
/// support inside: the largest and the mean, bounded just above.
#[test]
fn constant_stress_on_an_irregular_interior() {
    let n = 12;
    let mut cloud = solid_plate_with_counts(1.2, 1.2, 1.2, n, n, n).unwrap();
    let mut s: u64 = 12345;
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    };
    for p in &mut cloud.positions {
        *p += Vector3::new(next(), next(), next()) * (0.3 * 0.1);
    }
    let eps = 1e-3;
    let solid = steel_under(&cloud, |x| {
        Vector3::new(eps * x.x, 0.3 * eps * x.y, -0.2 * eps * x.z)
    });
    // the stress is constant everywhere, so a full support of j's own suffices
    let reach = 2.0 * solid.smoothing_length() + 0.02;
    let scale = 2.0e11 * eps * 0.01;
    let (mut worst, mut sum, mut count) = (0.0f64, 0.0, 0);
    for (i, x) in cloud.positions.iter().enumerate() {
        if inside_cube(x, reach) {
            let r = solid.forces()[i].norm() / scale;
            worst = worst.max(r);
            sum += r;
            count += 1;
        }
    }
    assert!(count > 0);
    let mean = sum / count as f64;
    println!("{count} interior particles: largest {worst:.3e}, mean {mean:.3e}");
    for f in solid.deformation_gradients() {
        assert!((f[(0, 0)] - 1.0 - eps).abs() < 1e-12);
    }
    // not zero: the layout is irregular (a regular one gives round-off, tested above)
    assert!(worst > 1e-6, "{worst:e}");
    assert!(
        worst < 1.0 && mean < 1.0,
        "largest {worst:e}, mean {mean:e}"
    );
}
