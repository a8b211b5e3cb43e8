//! Symmetry planes by mirror particles (`SimulationBuilder::symmetry_plane`):
//!
//! * a quarter (or half) model with mirror planes gives, at every symmetric state, the
//!   full model's forces and torques to round-off (the on-plane particles, which carry
//!   half the area, half of them), with first- and second-order gradient correction and
//!   the default stabilisation — and so the same static answer;
//! * its forces are the exact variation of the real particles' energy at any state,
//!   symmetric or not (central differences);
//! * the mirror particles appear in no count or output;
//! * bad planes are typed errors.
//!
//! The force comparisons run with the integration-consistency correction of the weights
//! (the default) and without it: the correction imposes the full model's divergence
//! conditions beside and on the planes (folded through the mirror particles, the
//! component along the plane on it) and weighs each row by its copies in the full model,
//! so the mirror model's corrected weights are the full model's (docs/theory.md §2, §10).

use nalgebra::Vector3;
use shellsph::ShellError;
use shellsph::model::{Constraint, Load, ParticleCloud, TimeFunction};
use shellsph::model::{cylindrical_panel, rectangle};
use shellsph::shell::SaintVenantKirchhoff;
use shellsph::solve::SolverParams;
use shellsph::solve::{BoundarySymmetry, QuasiStaticParams, Simulation, SimulationBuilder};
use shellsph::solve::{keep_going, solve};
use shellsph::sph::GradientCorrection;

fn params(gradient: GradientCorrection, consistency: bool) -> SolverParams {
    SolverParams {
        gradient,
        consistency,
        ..SolverParams::new()
    }
}

/// The builder of the comparisons, with the consistency correction off.
fn builder(cloud: ParticleCloud, gradient: GradientCorrection) -> SimulationBuilder {
    builder_with(cloud, gradient, false)
}

fn builder_with(
    cloud: ParticleCloud,
    gradient: GradientCorrection,
    consistency: bool,
) -> SimulationBuilder {
    SimulationBuilder::new()
        .params(params(gradient, consistency))
        .thickness(0.02)
        .material(SaintVenantKirchhoff::new(1.0e7, 0.3, 1.0).unwrap())
        .particles(cloud)
}

/// A smooth state symmetric about the planes `x = 0.5` and `y = 0.5` (translations even
/// across each plane in the tangential components, odd in the normal one; the rotation
/// vector axial: `θ_g = det(R) R θ`), strong enough that the stabilisation and the
/// non-linear terms count.
fn set_symmetric_state(sim: &mut Simulation) {
    for i in 0..sim.len() {
        let x = sim.reference().position[i];
        let (a, b) = (x.x - 0.5, x.y - 0.5);
        let u = Vector3::new(
            0.01 * a * (1.0 + b * b),
            -0.02 * b * (1.0 + 3.0 * a * a),
            0.03 * (1.0 - 4.0 * a * a) * (1.0 - 2.0 * b * b) + 0.02 * (a * a * b * b),
        );
        sim.set_position(i, x + u).unwrap();
        let th = Vector3::new(
            -0.2 * b * (1.0 + a * a),
            0.15 * a * (1.0 + 2.0 * b * b),
            0.0,
        );
        sim.rotate_particle(i, th).unwrap();
    }
}

/// The particle of `full` at the reference position `x`.
fn find(full: &Simulation, x: &Vector3<f64>) -> usize {
    (0..full.len())
        .find(|&k| (full.reference().position[k] - x).norm() < 1e-9)
        .expect("the quarter's particle exists in the full model")
}

/// The quarter plate `[0, 0.5]²` with planes `x = 0.5`, `y = 0.5` against the full plate
/// `[0, 1]²`, at a symmetric state: forces and torques to 1e-10 of the largest.
fn quarter_forces_match_full(gradient: GradientCorrection, consistency: bool) {
    let (full, quarter) = (rectangle(1.0, 1.0, 12, 12), rectangle(0.5, 0.5, 6, 6));
    forces_match((full.unwrap(), quarter.unwrap()), gradient, consistency);
}

/// The quarter `quarter` of `[0, 1]²` with planes `x = 0.5`, `y = 0.5` against the whole
/// `full`, at a symmetric state: forces and torques to 1e-10 of the largest.
fn forces_match(
    (full, quarter): (ParticleCloud, ParticleCloud),
    gradient: GradientCorrection,
    consistency: bool,
) {
    let mut full = builder_with(full, gradient, consistency).build().unwrap();
    let mut quarter = builder_with(quarter, gradient, consistency)
        .symmetry_plane(Vector3::new(0.5, 0.0, 0.0), Vector3::x())
        .symmetry_plane(Vector3::new(0.0, 0.5, 0.0), -Vector3::y() * 3.0)
        .build()
        .unwrap();
    set_symmetric_state(&mut full);
    set_symmetric_state(&mut quarter);
    full.evaluate_forces_now();
    quarter.evaluate_forces_now();
    let (ff, tf) = full.generalised_forces();
    let (fq, tq) = quarter.generalised_forces();
    let fs = ff.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let ts = tf.iter().map(|v| v.norm()).fold(0.0, f64::max);
    assert!(fs > 0.0 && ts > 0.0);
    let mut checked = 0;
    for k in 0..quarter.len() {
        let x = quarter.reference().position[k];
        let j = find(&full, &x);
        let on_x = (x.x - 0.5).abs() < 1e-12;
        let on_y = (x.y - 0.5).abs() < 1e-12;
        // an on-plane particle carries 1/2 (1/4 at the corner) of the full one's area;
        // compare only the components its plane(s) leave free
        let (share, mask) = match (on_x, on_y) {
            (false, false) => (1.0, Vector3::new(1.0, 1.0, 1.0)),
            (true, false) => (0.5, Vector3::new(0.0, 1.0, 1.0)),
            (false, true) => (0.5, Vector3::new(1.0, 0.0, 1.0)),
            (true, true) => (0.25, Vector3::new(0.0, 0.0, 1.0)),
        };
        let df = (fq[k] - ff[j] * share).component_mul(&mask);
        assert!(
            df.norm() <= 1e-10 * fs,
            "{gradient:?} particle {k} at {x:?}: force {:?} vs full {:?} × {share}",
            fq[k],
            ff[j]
        );
        // torques: the free rotation of an on-plane particle is about the plane normal
        // ... and the in-plane axis along the plane; the tilt across it is fixed
        let tmask = match (on_x, on_y) {
            (false, false) => Vector3::new(1.0, 1.0, 1.0),
            (true, false) => Vector3::new(1.0, 0.0, 0.0),
            (false, true) => Vector3::new(0.0, 1.0, 0.0),
            (true, true) => Vector3::zeros(),
        };
        let dt = (tq[k] - tf[j] * share).component_mul(&tmask);
        assert!(
            dt.norm() <= 1e-10 * ts,
            "{gradient:?} particle {k} at {x:?}: torque {:?} vs full {:?} × {share}",
            tq[k],
            tf[j]
        );
        checked += 1;
    }
    assert_eq!(checked, 49);
}

/// A 25 % jittered quarter plate `[0, 0.5]²` (6 × 6 intervals; the particles on a plane
/// moved along it only, the free edges' particles not at all) and the whole plate made of
/// it and its three images (the particles on a plane merged with their images, their
/// areas summed).
fn jittered_quarter_and_whole() -> (ParticleCloud, ParticleCloud) {
    let mut quarter = rectangle(0.5, 0.5, 6, 6).unwrap();
    let dp = 0.5 / 6.0;
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut random = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let on = |c: f64, at: f64| (c - at).abs() < 1e-12;
    for x in &mut quarter.positions {
        let (jx, jy) = (0.25 * dp * random(), 0.25 * dp * random());
        let edge = on(x.x, 0.0) || on(x.y, 0.0);
        if !edge && !on(x.x, 0.5) {
            x.x += jx;
        }
        if !edge && !on(x.y, 0.5) {
            x.y += jy;
        }
    }
    let mut whole = quarter.clone();
    whole.sets.clear();
    whole.triangles.clear();
    (whole.positions, whole.normals, whole.areas) = (Vec::new(), Vec::new(), Vec::new());
    for (x, &a) in quarter.positions.iter().zip(&quarter.areas) {
        let mut images: Vec<Vector3<f64>> = Vec::new();
        for (fx, fy) in [(false, false), (true, false), (false, true), (true, true)] {
            let y = Vector3::new(
                if fx { 1.0 - x.x } else { x.x },
                if fy { 1.0 - x.y } else { x.y },
                0.0,
            );
            if !images.iter().any(|z| (z - y).norm() < 1e-12) {
                images.push(y);
            }
        }
        let share = 4.0 / images.len() as f64;
        for y in images {
            whole.positions.push(y);
            whole.normals.push(Vector3::z());
            whole.areas.push(a * share);
        }
    }
    (whole, quarter)
}

/// The jittered quarter against its whole plate, with the default corrections: there the
/// divergence conditions fail everywhere before the correction, so every particle beside
/// and on the planes is conditioned, and the quarter's weights are still the whole's.
#[test]
fn jittered_quarter_plate_forces_equal_the_whole_plate() {
    let defaults = SolverParams::new();
    assert!(defaults.consistency);
    forces_match(jittered_quarter_and_whole(), defaults.gradient, true);
}

/// Symmetry edges given as boundary conditions become mirror planes by default
/// ([`BoundarySymmetry::Mirror`]): the quarter plate with symmetry constraints on
/// `x = 0.5` and `y = 0.5` has the ghosts and, at a symmetric state, the forces of the one
/// built with those mirror planes, for every gradient correction (the adaptive one too: the
/// rows on a mirror plane are not counted as constrained). As conditions alone it has no
/// ghosts and other forces; a symmetry constraint with particles on both sides of its
/// plane stays a condition.
#[test]
fn symmetry_conditions_become_mirror_planes() {
    let cloud = rectangle(0.5, 0.5, 6, 6).unwrap();
    let on = |axis: usize| -> Vec<usize> {
        (0..cloud.len())
            .filter(|&i| (cloud.positions[i][axis] - 0.5).abs() < 1e-12)
            .collect()
    };
    let conditions = |b: SimulationBuilder| {
        b.constraint(Constraint::symmetry(on(0), Vector3::x(), Vector3::z()))
            .constraint(Constraint::symmetry(on(1), Vector3::y(), Vector3::z()))
    };
    let forces = |sim: &mut Simulation| {
        set_symmetric_state(sim);
        sim.evaluate_forces_now();
        let (f, t) = sim.generalised_forces();
        (f.to_vec(), t.to_vec())
    };
    use GradientCorrection::{Adaptive, Cspm, Quadratic};
    for gradient in [Adaptive, Quadratic, Cspm] {
        let mut converted = conditions(builder(cloud.clone(), gradient))
            .build()
            .unwrap();
        let mut mirrored = builder(cloud.clone(), gradient)
            .symmetry_plane(Vector3::new(0.5, 0.0, 0.0), Vector3::x())
            .symmetry_plane(Vector3::new(0.0, 0.5, 0.0), Vector3::y())
            .build()
            .unwrap();
        let ghosts = mirrored.reference().ghosts().len();
        assert!(ghosts > 0);
        assert_eq!(converted.reference().ghosts().len(), ghosts);
        assert!(converted.reference().boundary_planes.is_empty());
        let (fc, tc) = forces(&mut converted);
        let (fm, tm) = forces(&mut mirrored);
        let scale = fm.iter().chain(&tm).map(|v| v.norm()).fold(0.0, f64::max);
        for (a, b) in fc.iter().zip(&fm).chain(tc.iter().zip(&tm)) {
            assert!(
                (a - b).norm() <= 1e-12 * scale,
                "{gradient:?}: {a:?} vs {b:?}"
            );
        }
        let params = SolverParams {
            boundary_symmetry: BoundarySymmetry::Condition,
            ..params(gradient, false)
        };
        let mut held = conditions(builder(cloud.clone(), gradient).params(params))
            .build()
            .unwrap();
        assert!(held.reference().ghosts().is_empty());
        assert_eq!(held.reference().boundary_planes.len(), 2);
        let (fh, _) = forces(&mut held);
        let differ = fh
            .iter()
            .zip(&fm)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        assert!(differ > 1e-6 * scale, "{gradient:?}: {differ:e}");
    }
    // a "symmetry" along the middle of a whole plate: particles on both sides
    let whole = rectangle(1.0, 1.0, 12, 12).unwrap();
    let middle: Vec<usize> = (0..whole.len())
        .filter(|&i| (whole.positions[i].x - 0.5).abs() < 1e-12)
        .collect();
    let sim = builder(whole, Adaptive)
        .constraint(Constraint::symmetry(middle, Vector3::x(), Vector3::z()))
        .build()
        .unwrap();
    assert!(sim.reference().ghosts().is_empty());
}

#[test]
fn quarter_plate_forces_equal_the_full_plate_cspm() {
    quarter_forces_match_full(GradientCorrection::Cspm, false);
    quarter_forces_match_full(GradientCorrection::Cspm, true);
}

#[test]
fn quarter_plate_forces_equal_the_full_plate_quadratic() {
    quarter_forces_match_full(GradientCorrection::Quadratic, false);
    quarter_forces_match_full(GradientCorrection::Quadratic, true);
}

/// The default gradient correction and the consistency correction: the quarter plate's
/// forces are the full plate's.
#[test]
fn quarter_plate_forces_equal_the_full_plate_defaults() {
    let defaults = SolverParams::new();
    quarter_forces_match_full(defaults.gradient, defaults.consistency);
}

/// The clamped plate under uniform pressure: quarter with two mirror planes against the
/// full plate, both solved by `qs`, with both gradient corrections: every quarter particle
/// moves as its full-plate twin to `tolerance` of the centre deflection.
fn assert_quarter_clamped_plate_deflects_like_the_full_plate(
    qs: &QuasiStaticParams,
    tolerance: f64,
) {
    for gradient in [GradientCorrection::Cspm, GradientCorrection::Quadratic] {
        let load = || Load::SurfaceTraction {
            traction: Vector3::new(0.0, 0.0, -1.0),
            particles: shellsph::model::Particles::All,
            time_function: TimeFunction::Constant,
        };
        let cf = rectangle(1.0, 1.0, 12, 12).unwrap();
        let edge = cf.indices("boundary").unwrap().to_vec();
        let mut full = builder(cf, gradient)
            .constraint(Constraint::clamped(edge))
            .load(load())
            .build()
            .unwrap();
        let cq = rectangle(0.5, 0.5, 6, 6).unwrap();
        let mut clamped = cq.indices("edge_x0").unwrap().to_vec();
        clamped.extend_from_slice(cq.indices("edge_y0").unwrap());
        let mut quarter = builder(cq, gradient)
            .constraint(Constraint::clamped(clamped))
            .symmetry_plane(Vector3::new(0.5, 0.5, 0.0), Vector3::x())
            .symmetry_plane(Vector3::new(0.5, 0.5, 0.0), Vector3::y())
            .load(load())
            .build()
            .unwrap();
        solve(&mut full, &[1.0], qs, keep_going).unwrap();
        solve(&mut quarter, &[1.0], qs, keep_going).unwrap();
        let centre = full.particle_set("centre").unwrap().indices[0];
        let scale = full.displacement(centre).unwrap().z.abs();
        assert!(scale > 0.0);
        for k in 0..quarter.len() {
            let x = quarter.reference().position[k];
            let j = find(&full, &x);
            let (uq, uf) = (
                quarter.displacement(k).unwrap(),
                full.displacement(j).unwrap(),
            );
            assert!(
                (uq - uf).norm() <= tolerance * scale,
                "{gradient:?} particle {k} at {x:?}: {uq:?} vs full {uf:?}"
            );
        }
    }
}

/// Both relaxed to a tight tolerance: to 1e-6 of the centre deflection.
#[test]
fn quarter_clamped_plate_deflects_like_the_full_plate() {
    let qs = QuasiStaticParams {
        tolerance: 1e-9,
        ..QuasiStaticParams::new()
    };
    assert_quarter_clamped_plate_deflects_like_the_full_plate(&qs, 1e-6);
}

/// A cylindrical panel `θ ∈ [0, 40°]` with the mirror plane `y = 0` (the crown line)
/// against the full panel `θ ∈ [-40°, 40°]` at a state symmetric about `y = 0`.
#[test]
fn half_cylindrical_panel_forces_equal_the_full_panel() {
    let defaults = SolverParams::new().gradient;
    let cases = [
        (GradientCorrection::Cspm, false),
        (GradientCorrection::Quadratic, false),
        (defaults, true),
    ];
    for (gradient, consistency) in cases {
        let (r, l) = (1.0, 0.8);
        let t40 = 40f64.to_radians();
        let full_cloud = cylindrical_panel(r, l, -t40, t40, 8, 16).unwrap();
        let mut full = builder_with(full_cloud, gradient, consistency)
            .build()
            .unwrap();
        let half_cloud = cylindrical_panel(r, l, 0.0, t40, 8, 8).unwrap();
        let mut half = builder_with(half_cloud, gradient, consistency)
            .symmetry_plane(Vector3::zeros(), Vector3::y())
            .build()
            .unwrap();
        for sim in [&mut full, &mut half] {
            for i in 0..sim.len() {
                let x = sim.reference().position[i];
                // even in y except u_y (odd); rotation axial: θ_x, θ_z odd, θ_y even
                let u = Vector3::new(
                    0.01 * x.x * x.y * x.y,
                    0.02 * x.y * (1.0 + x.x),
                    -0.03 * (x.x * (l - x.x)) * (1.0 - x.y * x.y),
                );
                sim.set_position(i, x + u).unwrap();
                let th = Vector3::new(0.1 * x.y, 0.2 * (x.x - 0.4) * (1.0 + x.y * x.y), 0.05 * x.y);
                sim.rotate_particle(i, th).unwrap();
            }
            sim.evaluate_forces_now();
        }
        let (ff, tf) = full.generalised_forces();
        let (fh, th) = half.generalised_forces();
        let fs = ff.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let ts = tf.iter().map(|v| v.norm()).fold(0.0, f64::max);
        for k in 0..half.len() {
            let x = half.reference().position[k];
            let j = find(&full, &x);
            let on = x.y.abs() < 1e-9;
            let (share, fm, tm) = if on {
                (
                    0.5,
                    Vector3::new(1.0, 0.0, 1.0),
                    Vector3::new(0.0, 1.0, 0.0),
                )
            } else {
                (
                    1.0,
                    Vector3::new(1.0, 1.0, 1.0),
                    Vector3::new(1.0, 1.0, 1.0),
                )
            };
            let df = (fh[k] - ff[j] * share).component_mul(&fm);
            let dt = (th[k] - tf[j] * share).component_mul(&tm);
            assert!(
                df.norm() <= 1e-10 * fs,
                "{gradient:?} {k} {x:?}: {:?} vs {:?}",
                fh[k],
                ff[j]
            );
            assert!(
                dt.norm() <= 1e-10 * ts,
                "{gradient:?} {k} {x:?}: {:?} vs {:?}",
                th[k],
                tf[j]
            );
        }
    }
}

fn total_energy(sim: &mut Simulation) -> f64 {
    sim.strain_energy() + sim.effect_energy()
}

/// With mirror planes the forces and torques are `-∂(U + Π_hg)/∂q` of the real
/// particles' energy at an arbitrary (non-symmetric, roughened) state: central
/// differences on a quarter of a cylindrical panel with two perpendicular planes
/// (`y = 0` and `x = 0.5`; ghosts of ghosts at the corner).
#[test]
fn forces_with_mirror_planes_are_the_exact_variation_of_the_energy() {
    for gradient in [GradientCorrection::Cspm, GradientCorrection::Quadratic] {
        let cloud = cylindrical_panel(1.0, 0.5, 0.0, 0.7, 4, 6).unwrap();
        let mut sim = SimulationBuilder::new()
            .params(SolverParams {
                hourglass: 1.0,
                ..params(gradient, false)
            })
            .particles(cloud)
            .thickness(0.05)
            .material(SaintVenantKirchhoff::new(1.0e6, 0.3, 1.0).unwrap())
            .symmetry_plane(Vector3::zeros(), Vector3::y())
            .symmetry_plane(Vector3::new(0.5, 0.0, 0.0), Vector3::x())
            .build()
            .unwrap();
        assert!(sim.reference().ghosts().images.len() == 3);
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for i in 0..sim.len() {
            let x = sim.reference().position[i];
            let u = Vector3::new(
                0.05 * (2.0 * x.y).sin() + 0.01 * rnd(),
                0.03 * (1.5 * x.x).cos() + 0.01 * rnd(),
                0.08 * x.x * x.y + 0.01 * rnd(),
            );
            sim.set_position(i, x + u).unwrap();
            sim.rotate_particle(
                i,
                Vector3::new(0.2 * x.y + 0.05 * rnd(), 0.1 * rnd(), 0.3 * rnd()),
            )
            .unwrap();
        }
        assert!(sim.effect_energy() > 1e-3 * sim.strain_energy());
        sim.evaluate_forces_now();
        let (f, t) = sim.generalised_forces();
        let (f, t) = (f.to_vec(), t.to_vec());
        let scale = f.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let tscale = t.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let eps = 1e-6;
        let n = sim.len();
        let on_both = (0..n)
            .filter(|&i| {
                let x = sim.reference().position[i];
                x.y.abs() < 1e-12 && (x.x - 0.5).abs() < 1e-12
            })
            .count();
        assert_eq!(on_both, 1);
        for i in 0..n {
            let x = sim.positions()[i];
            for a in 0..3 {
                let mut e = Vector3::zeros();
                e[a] = eps;
                sim.set_position(i, x + e).unwrap();
                let up = total_energy(&mut sim);
                sim.set_position(i, x - e).unwrap();
                let dn = total_energy(&mut sim);
                sim.set_position(i, x).unwrap();
                let fd = -(up - dn) / (2.0 * eps);
                assert!(
                    (fd - f[i][a]).abs() <= 1e-6 * scale,
                    "{gradient:?} particle {i} axis {a}: force {:e} vs -dE/dx {fd:e}",
                    f[i][a]
                );
            }
            let d = sim.directors()[i];
            let a1 = d.cross(&Vector3::new(0.3, -0.5, 0.8)).normalize();
            for axis in [a1, d.cross(&a1)] {
                sim.rotate_particle(i, axis * eps).unwrap();
                let up = total_energy(&mut sim);
                sim.rotate_particle(i, -axis * (2.0 * eps)).unwrap();
                let dn = total_energy(&mut sim);
                sim.rotate_particle(i, axis * eps).unwrap();
                let fd = -(up - dn) / (2.0 * eps);
                let tq = t[i].dot(&axis);
                assert!(
                    (fd - tq).abs() <= 1e-6 * tscale,
                    "{gradient:?} particle {i}: torque {tq:e} vs -dE/dθ {fd:e}"
                );
            }
        }
    }
}

/// The mirror particles are not particles of the model: counts, state and outputs hold
/// the real ones only; the on-plane particles get the symmetry condition.
#[test]
fn mirror_particles_appear_in_no_count_or_output() {
    let cloud = rectangle(0.5, 0.5, 6, 6).unwrap();
    let n = cloud.len();
    let mut sim = builder(cloud, GradientCorrection::Cspm)
        .symmetry_plane(Vector3::new(0.5, 0.0, 0.0), Vector3::x())
        .symmetry_plane(Vector3::new(0.0, 0.5, 0.0), Vector3::y())
        .load(Load::SurfaceTraction {
            traction: Vector3::new(0.0, 0.0, -1.0),
            particles: shellsph::model::Particles::All,
            time_function: TimeFunction::Constant,
        })
        .build()
        .unwrap();
    assert!(!sim.reference().ghosts().is_empty());
    assert_eq!(sim.len(), n);
    assert_eq!(sim.reference().len(), n);
    sim.run_steps(5).unwrap();
    assert_eq!(sim.positions().len(), n);
    assert_eq!(sim.state().x.len(), n);
    assert_eq!(sim.displacements().len(), n);
    assert_eq!(sim.stresses().len(), n);
    assert_eq!(sim.resultants().len(), n);
    assert_eq!(sim.generalised_forces().0.len(), n);
    // the corner on both planes moves only along z; an on-plane particle not across it
    let (x, d) = (sim.positions(), sim.directors());
    let corner = n - 1;
    assert!((x[corner].x - 0.5).abs() < 1e-15 && (x[corner].y - 0.5).abs() < 1e-15);
    assert!(d[corner].x.abs() < 1e-15 && d[corner].y.abs() < 1e-15);
    let on_x = 3 * 7 + 6; // grid point (6, 3): on x = 0.5
    assert!((sim.reference().position[on_x].x - 0.5).abs() < 1e-15);
    assert!((x[on_x].x - 0.5).abs() < 1e-15 && d[on_x].x.abs() < 1e-15);
    // the Newton solver takes the model too (its tangent folds the ghosts onto their
    // sources); this quarter is held by its planes only, so it finds the free translation
    // along z and names it, in the real particles' numbering
    let qs = QuasiStaticParams {
        solver: shellsph::solve::StaticSolver::Newton,
        ..QuasiStaticParams::new()
    };
    let e = solve(&mut sim, &[1.0], &qs, keep_going).unwrap_err();
    assert!(
        matches!(&e, ShellError::SingularTangent { mode, .. } if mode.contains("along z")),
        "{e}"
    );
}

#[test]
fn bad_symmetry_planes_are_typed_errors() {
    let mk = |p: Vector3<f64>, m: Vector3<f64>| {
        builder(rectangle(0.5, 0.5, 4, 4).unwrap(), GradientCorrection::Cspm)
            .symmetry_plane(p, m)
            .build()
            .unwrap_err()
    };
    let o = Vector3::zeros();
    assert!(matches!(
        mk(o, Vector3::zeros()),
        ShellError::InvalidParameter { .. }
    ));
    assert!(matches!(
        mk(o, Vector3::new(f64::NAN, 0.0, 1.0)),
        ShellError::InvalidParameter { .. }
    ));
    assert!(matches!(
        mk(Vector3::new(f64::INFINITY, 0.0, 0.0), Vector3::x()),
        ShellError::InvalidParameter { .. }
    ));
    // a plane through the middle of the model, far from it, or containing it
    assert!(matches!(
        mk(Vector3::new(0.25, 0.0, 0.0), Vector3::x()),
        ShellError::Geometry(_)
    ));
    assert!(matches!(
        mk(Vector3::new(3.0, 0.0, 0.0), Vector3::x()),
        ShellError::Geometry(_)
    ));
    assert!(matches!(mk(o, Vector3::z()), ShellError::Geometry(_)));
}

/// The same quarter clamped plate solved by Newton–Raphson, whose tangent folds every
/// mirror particle's block onto its source: the full plate's deflection (also by Newton)
/// to 1e-9 of its centre deflection, with both gradient corrections and the default
/// stabilisation.
#[test]
fn quarter_clamped_plate_by_newton_deflects_like_the_full_plate() {
    let qs = QuasiStaticParams {
        solver: shellsph::solve::StaticSolver::Newton,
        ..QuasiStaticParams::new()
    };
    assert_quarter_clamped_plate_deflects_like_the_full_plate(&qs, 1e-9);
}
