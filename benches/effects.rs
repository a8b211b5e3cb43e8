//! Step cost with no optional effect vs each effect on, on a 10k-particle plate
//! (100 × 100 intervals = 10,201 particles, clamped edge, serial).
//!
//! `cargo bench --bench effects`

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use shellsph::model::Constraint;
use shellsph::model::rectangle;
use shellsph::model::{ArtificialViscosity, HourglassControl, KelvinVoigtDamping};
use shellsph::model::{Load, TimeFunction};
use shellsph::shell::SaintVenantKirchhoff;
use shellsph::solve::SimulationBuilder;
use shellsph::solve::{Simulation, SolverParams};

fn plate(extra: impl FnOnce(SimulationBuilder) -> SimulationBuilder, damping: f64) -> Simulation {
    let cloud = rectangle(1.0, 1.0, 100, 100).unwrap();
    let edge = cloud.indices("edge_x0").unwrap().to_vec();
    let b = SimulationBuilder::new()
        .params(SolverParams {
            damping,
            // the bare step: the default stabilisation is measured as its own variant
            hourglass: 0.0,
            ..SolverParams::new()
        })
        .particles(cloud)
        .thickness(0.01)
        .material(
            SaintVenantKirchhoff::builder()
                .youngs_modulus(2.0e11)
                .poisson_ratio(0.3)
                .density(7800.0)
                .build()
                .unwrap(),
        )
        .constraint(Constraint::clamped(edge));
    let mut sim = extra(b).build().unwrap();
    // some motion so that velocity-dependent effects do their full work
    for i in 0..sim.len() {
        let x = sim.reference().position[i];
        sim.set_velocity(i, Vector3::new(1e-3 * x.y, 0.0, 1e-2 * x.x * x.x))
            .unwrap();
    }
    sim.run_steps(5).unwrap();
    sim
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("step_10k_plate");
    g.sample_size(20);
    type Case = (&'static str, Box<dyn Fn() -> Simulation>);
    let cases: Vec<Case> = vec![
        ("none", Box::new(|| plate(|b| b, 0.0))),
        (
            "artificial_viscosity",
            Box::new(|| {
                plate(
                    |b| b.effect(ArtificialViscosity::new(1.0, 1.0).unwrap()),
                    0.0,
                )
            }),
        ),
        (
            "hourglass",
            Box::new(|| plate(|b| b.effect(HourglassControl::new(0.03).unwrap()), 0.0)),
        ),
        (
            "kelvin_voigt",
            Box::new(|| plate(|b| b.effect(KelvinVoigtDamping::new(1e-8).unwrap()), 0.0)),
        ),
        (
            "gravity",
            Box::new(|| {
                plate(
                    |b| {
                        b.load(Load::Gravity {
                            acceleration: Vector3::new(0.0, 0.0, -9.81),
                            time_function: TimeFunction::Constant,
                        })
                    },
                    0.0,
                )
            }),
        ),
        (
            "dead_pressure",
            Box::new(|| {
                plate(
                    |b| {
                        b.load(Load::DeadPressure {
                            pressure: 1e3,
                            particles: shellsph::model::Particles::All,
                            time_function: TimeFunction::Constant,
                        })
                    },
                    0.0,
                )
            }),
        ),
        ("damping", Box::new(|| plate(|b| b, 10.0))),
    ];
    for (name, make) in cases {
        let mut sim = make();
        g.bench_function(name, |bch| bch.iter(|| sim.step().unwrap()));
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
