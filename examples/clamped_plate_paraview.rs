//! A new user's first program: a clamped square steel plate under uniform pressure,
//! solved quasi-statically in three load steps, written for ParaView (open
//! `out/clamped_plate/plate.pvd`; the frames carry displacement, membrane forces,
//! moments, shear forces and surface von Mises stresses on a triangulated surface).
//!
//! `cargo run --release --example clamped_plate_paraview -- [INTERVALS]` (default 20).

use shellsph::prelude::*;

fn main() -> shellsph::Result<()> {
    let n = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(20);
    let plate = shellsph::model::rectangle(1.0, 1.0, n, n)?; // 1 m × 1 m, n × n intervals
    let centre = plate.indices("centre")?[0];
    let steel = SaintVenantKirchhoff::builder()
        .youngs_modulus(2.1e11) // Pa
        .poisson_ratio(0.3)
        .density(7850.0) // kg/m³
        .build()?;
    let mut sim = SimulationBuilder::new()
        .particles(plate)
        .thickness(0.01) // 10 mm
        .material(steel)
        .constraint(Constraint::clamped("boundary")) // a set of the plate, by name
        .load(Load::DeadPressure {
            pressure: -2.0e4, // Pa
            particles: Particles::All,
            time_function: TimeFunction::Constant,
        })
        .build()?;
    let mut out = SeriesWriter::new("out/clamped_plate", "plate")?;
    out.write_at(0.0, &sim)?;
    for level in [0.25, 0.5, 1.0] {
        solve(&mut sim, &[level], &QuasiStaticParams::new(), keep_going)?;
        out.write_at(level, &sim)?;
    }
    let w = sim.displacement(centre)?.z;
    println!(
        "wrote {} (centre deflection {w:.4e} m)",
        out.pvd_path().display()
    );
    Ok(())
}
