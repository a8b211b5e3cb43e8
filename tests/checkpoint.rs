//! Checkpoint and restart: a run continued from a checkpoint (saved to text and read
//! back) is bit-identical to the uninterrupted run, with velocity-dependent effects,
//! damping, a ramped load and a non-default rotary-inertia scale; a checkpoint of another
//! format version or of another model is refused with a clear error.

use shellsph::model::rectangle;
use shellsph::prelude::*;
use shellsph::solve::{CHECKPOINT_FORMAT, Checkpoint};

fn model() -> Simulation {
    let cloud = rectangle(1.0, 0.4, 10, 4).unwrap();
    let root = cloud.indices("edge_x0").unwrap().to_vec();
    let tip = cloud.set("edge_x1").unwrap().clone();
    let mut sim = SimulationBuilder::new()
        .particles(cloud)
        .thickness(0.02)
        .material(SaintVenantKirchhoff::new(1e6, 0.3, 1.0).unwrap())
        .constraint(Constraint::clamped(root))
        .effect(HourglassControl::new(0.03).unwrap())
        .effect(ArtificialViscosity::new(0.5, 0.0).unwrap())
        .load(Load::LineForce {
            set: tip,
            force_per_length: Vector3::new(0.0, 0.0, 2.0),
            time_function: TimeFunction::Ramp { duration: 5e-3 },
        })
        .build()
        .unwrap();
    sim.set_damping(5.0).unwrap();
    sim.set_rotary_scaling(4.0).unwrap();
    sim
}

fn fingerprint(sim: &mut Simulation) -> (Vec<u64>, Vec<u64>) {
    let s = sim.state();
    let mut a: Vec<u64> =
        s.x.iter()
            .chain(&s.v)
            .chain(&s.omega)
            .chain(&s.d)
            .flat_map(|v| v.iter().map(|c| c.to_bits()).collect::<Vec<_>>())
            .collect();
    a.push(sim.time().to_bits());
    a.push(sim.steps());
    let b = sim.energy_balance();
    let e = [
        b.kinetic,
        b.strain,
        b.external_work,
        b.damping,
        b.stabilisation,
        b.initial,
    ]
    .iter()
    .map(|v| v.to_bits())
    .collect();
    (a, e)
}

#[test]
fn continued_run_is_bit_identical() {
    let mut whole = model();
    whole.run_steps(300).unwrap();
    let saved = whole.checkpoint();
    let text = toml::to_string(&saved).expect("serialise");
    whole.run_steps(300).unwrap();

    let back: Checkpoint = toml::from_str(&text).expect("deserialise");
    assert_eq!(back, saved, "the text form round-trips exactly");
    let mut resumed = model();
    resumed.restore(&back).unwrap();
    resumed.run_steps(300).unwrap();
    assert_eq!(fingerprint(&mut resumed), fingerprint(&mut whole));
    assert!(whole.energy_balance().relative_error() < 1e-3);
}

#[test]
fn incompatible_checkpoints_are_refused() {
    let mut sim = model();
    sim.run_steps(10).unwrap();
    let mut c = sim.checkpoint();
    c.format = CHECKPOINT_FORMAT + 1;
    let e = model().restore(&c).expect_err("format");
    assert!(
        matches!(e, ShellError::IncompatibleCheckpoint { .. }),
        "{e}"
    );
    assert!(e.to_string().contains("cannot be restored"), "{e}");
    // a checkpoint of another model
    let other = SimulationBuilder::new()
        .particles(rectangle(1.0, 0.4, 8, 4).unwrap())
        .thickness(0.02)
        .material(SaintVenantKirchhoff::new(1e6, 0.3, 1.0).unwrap())
        .build()
        .unwrap();
    let e = model().restore(&other.checkpoint()).expect_err("size");
    assert!(matches!(e, ShellError::LengthMismatch { .. }), "{e}");
}
