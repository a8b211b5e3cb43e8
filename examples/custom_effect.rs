//! A user-defined effect from outside the crate: an elastic (Winkler) foundation,
//! `f_i = -k V0_i (x_i - X_i)·n0_i n0_i` with foundation modulus `k` [N/m³], implemented
//! through the public [`Effect`] trait and run on a clamped plate under uniform pressure.
//! On the foundation the centre deflection is smaller than without it; the example prints
//! both and the rigid-foundation limit `q/k`.
//!
//! `cargo run --release --example custom_effect [-- INTERVALS]` (default 20 × 20 intervals)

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

fn centre_deflection(n: usize, foundation: Option<f64>) -> Result<f64> {
    let plate = shellsph::model::rectangle(1.0, 1.0, n, n)?;
    let centre = plate.indices("centre")?[0];
    let mut b = SimulationBuilder::new()
        .particles(plate.clone())
        .thickness(0.02)
        .material(
            SaintVenantKirchhoff::builder()
                .youngs_modulus(1.0e6)
                .poisson_ratio(0.3)
                .density(1.0)
                .build()?,
        )
        .load(Load::DeadPressure {
            pressure: -1.0e-2,
            particles: Particles::All,
            time_function: TimeFunction::Constant,
        });
    // clamped edges: the simply supported plate of earlier releases stalls in dynamic
    // relaxation at a relative residual of about 1e-3 (at 8, 10 and 20 intervals; not
    // converged after 2e6 steps), with or without the foundation
    b = b.constraint(Constraint::clamped("boundary"));
    if let Some(k) = foundation {
        b = b.effect(WinklerFoundation::new(k)?);
    }
    let mut sim = b.build()?;
    solve(&mut sim, &[1.0], &QuasiStaticParams::new(), keep_going)?;
    Ok(-sim.displacement(centre)?.z)
}

fn main() -> Result<()> {
    let n = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(20);
    let k = 50.0;
    let free = centre_deflection(n, None)?;
    println!("centre deflection without foundation: {free:.6e} m");
    let founded = centre_deflection(n, Some(k))?;
    println!(
        "centre deflection on a Winkler foundation k = {k} N/m^3: {founded:.6e} m (the foundation alone would settle by q/k = {:.6e} m)",
        1.0e-2 / k
    );
    assert!(founded < free);
    Ok(())
}
