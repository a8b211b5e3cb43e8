//! serde on the user-facing parameter types (feature `serde`): parameters, material,
//! particle selections, loads and constraints round-trip through JSON and TOML, unknown
//! or missing keys are errors, and a simulation built from the deserialised values is the
//! same simulation.
#![cfg(feature = "serde")]

use shellsph::model::{ConstraintFrame, Dofs, PrescribedMotion};
use shellsph::prelude::*;

fn json<T: serde::Serialize + serde::de::DeserializeOwned>(v: &T) -> T {
    serde_json::from_str(&serde_json::to_string(v).expect("serialise")).expect("deserialise")
}

fn steel() -> SaintVenantKirchhoff {
    SaintVenantKirchhoff::builder()
        .youngs_modulus(2.1e11)
        .poisson_ratio(0.3)
        .density(7850.0)
        .build()
        .unwrap()
}

#[test]
fn solver_params_round_trip_and_default_every_missing_field() {
    let mut p = SolverParams::new();
    p.h_over_dp = 1.5;
    p.kernel = KernelKind::CubicSpline;
    p.gradient = GradientCorrection::Quadratic;
    assert_eq!(json(&p), p);
    let t: SolverParams = toml::from_str("h_over_dp = 1.5\nkernel = \"cubic_spline\"").unwrap();
    let mut expected = SolverParams::new();
    expected.h_over_dp = 1.5;
    expected.kernel = KernelKind::CubicSpline;
    assert_eq!(t, expected);
    assert!(toml::from_str::<SolverParams>("h_over_dq = 1.5").is_err());
}

#[test]
fn material_is_read_by_name_and_rejects_unknown_or_missing_constants() {
    let m: SaintVenantKirchhoff =
        toml::from_str("youngs_modulus = 2.1e11\npoisson_ratio = 0.3\ndensity = 7850.0").unwrap();
    assert_eq!(m, steel());
    assert_eq!(json(&m), m);
    // a misspelt or a missing constant never passes
    assert!(
        toml::from_str::<SaintVenantKirchhoff>(
            "young = 2.1e11\npoisson_ratio = 0.3\ndensity = 1.0"
        )
        .is_err()
    );
    assert!(
        toml::from_str::<SaintVenantKirchhoff>("youngs_modulus = 2.1e11\ndensity = 1.0").is_err()
    );
}

#[test]
fn loads_constraints_and_selections_round_trip() {
    let loads = [
        Load::DeadPressure {
            pressure: -2.0e4,
            particles: "centre".into(),
            time_function: TimeFunction::Ramp { duration: 0.1 },
        },
        Load::SurfaceTraction {
            traction: Vector3::new(0.0, 1.0, -2.0),
            particles: vec![0, 3].into(),
            time_function: TimeFunction::Constant,
        },
        Load::Gravity {
            acceleration: Vector3::new(0.0, 0.0, -9.81),
            time_function: TimeFunction::SmoothRamp { duration: 1.0 },
        },
    ];
    for l in &loads {
        assert_eq!(format!("{:?}", json(l)), format!("{l:?}"));
    }
    let constraints = [
        Constraint::clamped("edge_x0"),
        Constraint::simply_supported([1, 2], Vector3::x(), Vector3::z(), [true, false]),
        Constraint::new(Particles::All, Dofs::FREE)
            .in_frame(ConstraintFrame::Cylindrical {
                origin: Vector3::zeros(),
                axis: Vector3::z(),
            })
            .with_motion(PrescribedMotion {
                direction: Vector3::z(),
                speed: 1.0,
                rotational: false,
                time_function: TimeFunction::Constant,
            }),
    ];
    for c in &constraints {
        assert_eq!(format!("{:?}", json(c)), format!("{c:?}"));
    }
    // a closure is not data
    assert!(serde_json::to_string(&TimeFunction::custom(|t| t)).is_err());
}

#[test]
fn a_simulation_from_deserialised_parts_is_the_same_simulation() {
    let plate = shellsph::model::rectangle(1.0, 1.0, 6, 6).unwrap();
    let params = SolverParams::new();
    let constraint = Constraint::clamped("boundary");
    let load = Load::DeadPressure {
        pressure: -1.0e4,
        particles: Particles::All,
        time_function: TimeFunction::Constant,
    };
    let run = |p: SolverParams, m: SaintVenantKirchhoff, c: Constraint, l: Load| {
        let mut sim = SimulationBuilder::new()
            .particles(plate.clone())
            .thickness(0.01)
            .params(p)
            .material(m)
            .constraint(c)
            .load(l)
            .build()
            .unwrap();
        sim.run_steps(20).unwrap();
        sim.displacements()
    };
    let direct = run(params.clone(), steel(), constraint.clone(), load.clone());
    let read = run(
        json(&params),
        json(&steel()),
        json(&constraint),
        json(&load),
    );
    assert!(direct.iter().any(|u| u.z != 0.0));
    assert_eq!(direct, read);
}
