//! A user-defined effect from outside the crate: an elastic (Winkler) foundation,
//! `f_i = -k V0_i (x_i - X_i)·n0_i n0_i` with foundation modulus `k` [N/m³], implemented
//! through the public [`Effect`] trait and run on a simply supported plate under uniform
//! pressure. For a Winkler-supported plate the centre deflection is smaller than without
//! foundation; the example prints both and the rigid-foundation limit `q/k`.
//!
//! `cargo run --release --example custom_effect`

use nalgebra::Vector3;
use shellsph::model::{SetupContext, StepContext};
use shellsph::prelude::*;
use shellsph::solve::keep_going;
use shellsph::solve::{QuasiStaticParams, solve};

/// Winkler foundation under every particle.
#[derive(Debug, Clone)]
struct WinklerFoundation {
    /// Foundation modulus `k` [N/m³].
    modulus: f64,
    /// `k V0_i` [N/m] per particle, filled in `init`.
    stiffness: Vec<f64>,
    normal: Vec<Vector3<f64>>,
    reference: Vec<Vector3<f64>>,
}

impl WinklerFoundation {
    fn new(modulus: f64) -> Result<Self> {
        if !(modulus.is_finite() && modulus >= 0.0) {
            return Err(ShellError::InvalidParameter {
                name: "foundation modulus",
                value: modulus,
                reason: "must be finite and >= 0",
            });
        }
        Ok(Self {
            modulus,
            stiffness: vec![],
            normal: vec![],
            reference: vec![],
        })
    }
}

impl Effect for WinklerFoundation {
    fn name(&self) -> &str {
        "winkler_foundation"
    }
    fn init(&mut self, ctx: &SetupContext<'_>) -> Result<()> {
        let g = ctx.geometry;
        self.stiffness = g.area.iter().map(|a| self.modulus * a).collect();
        self.normal = g.normal.clone();
        self.reference = g.position.clone();
        Ok(())
    }
    fn accumulate(
        &self,
        ctx: &StepContext<'_>,
        force: &mut [Vector3<f64>],
        _torque: &mut [Vector3<f64>],
    ) {
        for (i, f) in force.iter_mut().enumerate() {
            let n = self.normal[i];
            *f -= n * (self.stiffness[i] * (ctx.x[i] - self.reference[i]).dot(&n));
        }
    }
}

fn centre_deflection(foundation: Option<f64>) -> Result<f64> {
    let plate = shellsph::model::rectangle(1.0, 1.0, 20, 20)?;
    let centre = plate.indices("centre")?[0];
    let mut b = SimulationBuilder::new()
        .particles(plate.clone())
        .thickness(0.02)
        .material(SaintVenantKirchhoff::new(1.0e6, 0.3, 1.0)?)
        .load(Load::DeadPressure {
            pressure: -1.0e-2,
            particles: None,
            time_function: TimeFunction::Constant,
        });
    for (name, dir) in [
        ("edge_x0", Vector3::y()),
        ("edge_x1", Vector3::y()),
        ("edge_y0", Vector3::x()),
        ("edge_y1", Vector3::x()),
    ] {
        b = b.constraint(Constraint::simply_supported(
            plate.indices(name)?.to_vec(),
            dir,
            Vector3::z(),
            [false, false],
        ));
    }
    if let Some(k) = foundation {
        b = b.effect(WinklerFoundation::new(k)?);
    }
    let mut sim = b.build()?;
    solve(&mut sim, &[1.0], &QuasiStaticParams::new(), keep_going)?;
    Ok(-sim.displacement(centre)?.z)
}

fn main() -> Result<()> {
    let k = 50.0;
    let free = centre_deflection(None)?;
    let founded = centre_deflection(Some(k))?;
    println!("centre deflection without foundation: {free:.6e} m");
    println!(
        "centre deflection on a Winkler foundation k = {k} N/m^3: {founded:.6e} m (the foundation alone would settle by q/k = {:.6e} m)",
        1.0e-2 / k
    );
    assert!(founded < free);
    Ok(())
}
