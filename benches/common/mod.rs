//! The plate the benches share.

use shellsph::prelude::*;

/// A unit square plate on `side × side` intervals (`(side+1)²` particles), `t = 0.01`,
/// `E = 1e6`, `ν = 0.3`, `ρ = 1`, clamped along `x = 0`: the builder, for a bench to add
/// its parameters and loads to.
pub fn cantilever_plate(side: usize) -> SimulationBuilder {
    let cloud = shellsph::model::rectangle(1.0, 1.0, side, side).expect("plate geometry");
    let clamped = cloud.indices("edge_x0").expect("edge set").to_vec();
    SimulationBuilder::new()
        .particles(cloud)
        .thickness(0.01)
        .material(
            SaintVenantKirchhoff::builder()
                .youngs_modulus(1.0e6)
                .poisson_ratio(0.3)
                .density(1.0)
                .build()
                .expect("material"),
        )
        .constraint(Constraint::clamped(clamped))
}
