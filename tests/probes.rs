//! Probes record what they should and reject what does not exist.

use shellsph::model::rectangle;
use shellsph::output::read_csv_file;
use shellsph::output::{Probe, ProbeRecorder};
use shellsph::prelude::*;

#[test]
fn recorder_follows_a_falling_free_plate_and_writes_csv() {
    let plate = rectangle(1.0, 1.0, 8, 8).unwrap();
    let c = plate.indices("centre").unwrap()[0];
    let mut sim = SimulationBuilder::new()
        .particles(plate)
        .thickness(0.02)
        .material(SaintVenantKirchhoff::new(1e6, 0.3, 1.0).unwrap())
        .load(Load::Gravity {
            acceleration: Vector3::new(0.0, 0.0, -10.0),
            time_function: TimeFunction::Constant,
        })
        .build()
        .unwrap();
    let mut rec = ProbeRecorder::new(5);
    rec.add(
        "w",
        Probe::Displacement {
            particle: c,
            component: 2,
        },
        &sim,
    )
    .unwrap();
    rec.add("ke", Probe::KineticEnergy, &sim).unwrap();
    rec.add("work", Probe::ExternalWork, &sim).unwrap();
    sim.run_steps(0).unwrap();
    let dt = sim.time_step();
    sim.run_for(200.0 * dt, |s, e| rec.observe(s, e)).unwrap();
    assert_eq!(rec.len(), 40);
    // free fall: w = -g t²/2, kinetic energy = work of gravity
    let t = sim.time();
    let w = rec.series("w").unwrap();
    assert!((w[w.len() - 1] + 5.0 * t * t).abs() < 1e-9 * (5.0 * t * t) + 1e-15);
    let (ke, work) = (rec.series("ke").unwrap(), rec.series("work").unwrap());
    let k = ke.len() - 1;
    assert!(
        (ke[k] - work[k]).abs() <= 1e-9 * work[k],
        "{} vs {}",
        ke[k],
        work[k]
    );
    let path = std::env::temp_dir().join(format!("shellsph-probes-{}.csv", std::process::id()));
    rec.write_csv(&path).unwrap();
    let (header, rows) = read_csv_file(&path).unwrap();
    std::fs::remove_file(&path).ok();
    assert_eq!(header, vec!["time", "w", "ke", "work"]);
    assert_eq!(rows.len(), 40);
    assert_eq!(rows[39][1], w[39]);
}

#[test]
fn bad_probes_are_errors() {
    let plate = rectangle(1.0, 1.0, 4, 4).unwrap();
    let n = plate.len();
    let sim = SimulationBuilder::new()
        .particles(plate)
        .thickness(0.02)
        .material(SaintVenantKirchhoff::new(1e6, 0.3, 1.0).unwrap())
        .build()
        .unwrap();
    let mut rec = ProbeRecorder::new(1);
    assert!(matches!(
        rec.add(
            "x",
            Probe::Displacement {
                particle: n,
                component: 0
            },
            &sim
        ),
        Err(ShellError::NoSuchParticle { .. })
    ));
    assert!(matches!(
        rec.add(
            "x",
            Probe::Director {
                particle: 0,
                component: 3
            },
            &sim
        ),
        Err(ShellError::InvalidParameter { .. })
    ));
}
