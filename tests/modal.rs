//! Natural modes (`solve::natural_modes`): each mode against the energy it stores and
//! against the explicit dynamics, mass orthogonality, the rigid modes of a free plate,
//! typed errors.

use shellsph::model::rectangle;
use shellsph::prelude::*;
use shellsph::solve::{ModalParams, Mode, natural_modes};

const E: f64 = 1.0e6;
const NU: f64 = 0.3;
const RHO: f64 = 1.0;
const T: f64 = 0.01;

/// A unit square plate on `n × n` intervals at the defaults, clamped along `x = 0` when
/// `clamped`, free otherwise.
fn plate(n: usize, clamped: bool) -> Simulation {
    let cloud = rectangle(1.0, 1.0, n, n).unwrap();
    let mut b = SimulationBuilder::new()
        .particles(cloud.clone())
        .thickness(T)
        .material(SaintVenantKirchhoff::new(E, NU, RHO).unwrap());
    if clamped {
        b = b.constraint(Constraint::clamped(
            cloud.indices("edge_x0").unwrap().to_vec(),
        ));
    }
    b.build().unwrap()
}

/// `φᵀ M ψ` with the lumped mass of the explicit step (`ρ t V0` per translation,
/// `ρ t³/12 V0` per rotation).
fn modal_mass(areas: &[f64], a: &Mode, b: &Mode) -> f64 {
    areas
        .iter()
        .enumerate()
        .map(|(i, v)| {
            RHO * T * v * a.translation[i].dot(&b.translation[i])
                + RHO * T.powi(3) / 12.0 * v * a.rotation[i].dot(&b.rotation[i])
        })
        .sum()
}

#[test]
fn modes_are_mass_orthonormal_and_store_their_eigenvalue_as_energy() {
    let mut sim = plate(10, true);
    let areas = rectangle(1.0, 1.0, 10, 10).unwrap().areas;
    let found = natural_modes(&mut sim, &ModalParams::new().modes(4)).unwrap();
    let modes = &found.modes;
    assert_eq!(modes.len(), 4);
    for (i, a) in modes.iter().enumerate() {
        assert!(a.residual <= 1e-6, "mode {i}: residual {}", a.residual);
        for (j, b) in modes.iter().enumerate() {
            let m = modal_mass(&areas, a, b);
            let want = if i == j { 1.0 } else { 0.0 };
            assert!((m - want).abs() < 1e-8, "φ{i}ᵀ M φ{j} = {m}");
        }
    }
    assert!(modes.windows(2).all(|w| w[0].eigenvalue <= w[1].eigenvalue));
    // the energy a small multiple of each mode stores: ½ ε² ω² (unit modal mass),
    // through the energy functions, not the tangent
    for (k, mode) in modes.iter().enumerate() {
        let mut s = plate(10, true);
        let umax = mode
            .translation
            .iter()
            .map(|u| u.norm())
            .fold(0.0, f64::max);
        let eps = 1e-5 / umax;
        for i in 0..s.len() {
            let x = s.positions()[i] + mode.translation[i] * eps;
            s.set_position(i, x).unwrap();
            s.rotate_particle(i, mode.rotation[i] * eps).unwrap();
        }
        let stored = s.strain_energy() + s.effect_energy();
        let want = 0.5 * eps * eps * mode.eigenvalue;
        assert!(
            (stored / want - 1.0).abs() < 1e-4,
            "mode {k}: stored {stored:e}, ½ ε² ω² = {want:e}"
        );
    }
}

#[test]
fn the_first_mode_has_its_period_in_the_explicit_dynamics() {
    // started with the mode's shape as velocity, the plate moves as `sin(ω t)`: its
    // displacement comes back through zero after half a period
    let mut sim = plate(8, true);
    let found = natural_modes(&mut sim, &ModalParams::new().modes(1)).unwrap();
    let mode = &found.modes[0];
    let mut dyn_sim = plate(8, true);
    let amp = 1e-4
        / mode
            .translation
            .iter()
            .map(|u| u.norm())
            .fold(0.0, f64::max);
    for i in 0..dyn_sim.len() {
        dyn_sim.set_velocity(i, mode.translation[i] * amp).unwrap();
        dyn_sim
            .set_angular_velocity(i, mode.rotation[i] * amp)
            .unwrap();
    }
    let probe = (0..dyn_sim.len())
        .max_by(|&a, &b| {
            mode.translation[a]
                .norm()
                .total_cmp(&mode.translation[b].norm())
        })
        .unwrap();
    let dir = mode.translation[probe].normalize();
    let half = std::f64::consts::PI / mode.omega;
    let dt = dyn_sim.time_step();
    // step until the probe's displacement along the mode turns negative
    let mut prev = 0.0;
    let mut crossing = None;
    while dyn_sim.time() < 1.5 * half {
        dyn_sim.step().unwrap();
        let u = dyn_sim.displacement(probe).unwrap().dot(&dir);
        if dyn_sim.time() > 0.5 * half && prev > 0.0 && u <= 0.0 {
            // linear interpolation between the two steps
            crossing = Some(dyn_sim.time() - dt * u / (u - prev));
            break;
        }
        prev = u;
    }
    let t = crossing.expect("the displacement came back through zero");
    assert!(
        (t / half - 1.0).abs() < 1e-4,
        "half period {t:e} s against π/ω = {half:e} s"
    );
}

#[test]
fn a_free_plate_has_six_rigid_modes_below_its_first_flexural_one() {
    let mut sim = plate(8, false);
    let found = natural_modes(&mut sim, &ModalParams::new().modes(7)).unwrap();
    let flexural = found.modes[6].eigenvalue;
    assert!(flexural > 0.0);
    for m in &found.modes[..6] {
        assert!(
            m.eigenvalue.abs() < 1e-8 * flexural,
            "rigid mode at ω² = {:e} against {flexural:e}",
            m.eigenvalue
        );
    }
}

#[test]
fn thin_plates_neither_lock_nor_stall() {
    // the fully clamped plate's first frequency parameter `λ = ω a² √(ρt/D)` at
    // t/a = 1e-2, 1e-3, 1e-4 on 12 × 12 intervals: the stabilised transverse shear keeps
    // it from locking (a locked plate's λ grows like a/t), and the shift-invert iteration
    // converges although `ω²` spans (a/t)² more
    let mut lambdas = Vec::new();
    for t in [1e-2, 1e-3, 1e-4] {
        let cloud = rectangle(1.0, 1.0, 12, 12).unwrap();
        let mut edge: Vec<usize> = ["edge_x0", "edge_x1", "edge_y0", "edge_y1"]
            .iter()
            .flat_map(|s| cloud.indices(s).unwrap().to_vec())
            .collect();
        edge.sort_unstable();
        edge.dedup();
        let mut sim = SimulationBuilder::new()
            .particles(cloud)
            .thickness(t)
            .material(SaintVenantKirchhoff::new(E, NU, RHO).unwrap())
            .constraint(Constraint::clamped(edge))
            .build()
            .unwrap();
        let found = natural_modes(&mut sim, &ModalParams::new().modes(1)).unwrap();
        let d = E * t * t * t / (12.0 * (1.0 - NU * NU));
        let lambda = found.modes[0].omega * (RHO * t / d).sqrt();
        println!(
            "t/a = {t:e}: λ1 = {lambda:.4}, {} iterations",
            found.iterations
        );
        lambdas.push(lambda);
    }
    for l in &lambdas[1..] {
        assert!((l / lambdas[0] - 1.0).abs() < 0.005, "{lambdas:?}");
    }
}

#[test]
fn a_quarter_plate_on_mirror_planes_has_the_whole_plates_symmetric_modes() {
    // the simply supported plate: its first mode (1, 1) is even about both middle lines,
    // so the quarter model with mirror particles there is the same discrete system (with
    // one gradient correction for every row and no consistency correction, as in
    // tests/mirror.rs: the defaults' adaptive rows and integration-consistent weights
    // see the plane's half-area rows differently, 0.06 % in ω² here)
    let params = || SolverParams {
        gradient: GradientCorrection::Cspm,
        consistency: false,
        ..SolverParams::new()
    };
    let ss = |b: SimulationBuilder, cloud: &ParticleCloud, edges: &[(&str, Vector3<f64>)]| {
        edges.iter().fold(b, |b, (name, dir)| {
            b.constraint(Constraint::simply_supported(
                cloud.indices(name).unwrap().to_vec(),
                *dir,
                Vector3::z(),
                [false, false],
            ))
        })
    };
    let material = || SaintVenantKirchhoff::new(E, NU, RHO).unwrap();
    let whole = rectangle(1.0, 1.0, 16, 16).unwrap();
    let b = SimulationBuilder::new()
        .params(params())
        .particles(whole.clone())
        .thickness(T)
        .material(material());
    let mut sim = ss(
        b,
        &whole,
        &[
            ("edge_x0", Vector3::y()),
            ("edge_x1", Vector3::y()),
            ("edge_y0", Vector3::x()),
            ("edge_y1", Vector3::x()),
        ],
    )
    .build()
    .unwrap();
    let quarter = rectangle(0.5, 0.5, 8, 8).unwrap();
    let b = SimulationBuilder::new()
        .params(params())
        .particles(quarter.clone())
        .thickness(T)
        .material(material())
        .symmetry_plane(Vector3::new(0.5, 0.0, 0.0), Vector3::x())
        .symmetry_plane(Vector3::new(0.0, 0.5, 0.0), Vector3::y());
    let mut part = ss(
        b,
        &quarter,
        &[("edge_x0", Vector3::y()), ("edge_y0", Vector3::x())],
    )
    .build()
    .unwrap();
    // the whole plate's lowest non-rigid mode (simple supports leave the in-plane
    // motion free) against the quarter's
    let first = |s: &mut Simulation| {
        natural_modes(s, &ModalParams::new().modes(4))
            .unwrap()
            .modes
            .iter()
            .map(|m| m.eigenvalue)
            .find(|&w2| w2 > 1.0)
            .unwrap()
    };
    let (w_whole, w_part) = (first(&mut sim), first(&mut part));
    assert!(
        (w_part / w_whole - 1.0).abs() < 1e-8,
        "ω² {w_part:e} (quarter) against {w_whole:e} (whole)"
    );
}

#[test]
fn a_modal_solve_out_of_iterations_says_so() {
    let mut sim = plate(6, true);
    let r = natural_modes(
        &mut sim,
        &ModalParams {
            max_iterations: 1,
            ..ModalParams::new()
        },
    );
    assert!(
        matches!(r, Err(ShellError::ModesNotConverged { iterations: 1, .. })),
        "{r:?}"
    );
}

#[test]
fn bad_modal_input_is_a_typed_error() {
    let mut sim = plate(4, true);
    let is_param = |r: Result<_>, name: &str| match r {
        Err(ShellError::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
        other => panic!("expected InvalidParameter {name}, got {other:?}"),
    };
    is_param(
        natural_modes(&mut sim, &ModalParams::new().modes(0)),
        "modes",
    );
    is_param(
        natural_modes(&mut sim, &ModalParams::new().modes(100_000)),
        "modes",
    );
    is_param(
        natural_modes(
            &mut sim,
            &ModalParams {
                tolerance: f64::NAN,
                ..ModalParams::new()
            },
        ),
        "modal tolerance",
    );
    is_param(
        natural_modes(
            &mut sim,
            &ModalParams {
                max_residual: -1.0,
                ..ModalParams::new()
            },
        ),
        "modal max_residual",
    );
    // a prescribed motion has no modes about it
    let cloud = rectangle(1.0, 1.0, 4, 4).unwrap();
    let root = cloud.indices("edge_x0").unwrap().to_vec();
    let mut moving = SimulationBuilder::new()
        .particles(cloud)
        .thickness(T)
        .material(SaintVenantKirchhoff::new(E, NU, RHO).unwrap())
        .constraint(Constraint::clamped(root).with_motion(PrescribedMotion {
            direction: Vector3::z(),
            speed: 1.0,
            rotational: false,
            time_function: TimeFunction::Constant,
        }))
        .build()
        .unwrap();
    assert!(matches!(
        natural_modes(&mut moving, &ModalParams::new()),
        Err(ShellError::NoTangent { .. })
    ));
}
