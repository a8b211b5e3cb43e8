//! Shells the validation suite was not built against (issue 14): measured with the
//! defaults, reported in docs/validation.md ("Layout robustness", cases not in the suite),
//! never tuned to.
//!
//! * MacNeal–Harder curved beam (MacNeal & Harder 1985): a quarter ring, inner radius
//!   4.12, outer radius 4.32, thickness 0.1, E = 1e7, ν = 0.25, clamped at `α = 0`, a
//!   unit force spread over the tip edge `α = 90°`, in the plane (radial at the tip,
//!   reference 0.08734) or out of it (0.5022); displacement of the tip-edge centre along
//!   the load. A curved strip a few particles wide, bent in and out of its plane.

use std::f64::consts::FRAC_PI_2;

use nalgebra::Vector3;

use super::{CaseOptions, Measurement, timed};
use shellsph::error::Result;
use shellsph::model::Constraint;
use shellsph::model::annulus;
use shellsph::model::{Load, TimeFunction};
use shellsph::shell::SaintVenantKirchhoff;
use shellsph::solve::{SimulationBuilder, keep_going, solve};

/// MacNeal–Harder curved beam with `across` intervals over the width (the polar grid of
/// [`annulus`], along-ring spacing matched at the mid radius), in-plane and out-of-plane
/// tip loads, solved at `λ = 0.1` (linear regime) and divided by it.
pub fn curved_beam(opts: &CaseOptions, across: usize) -> Result<Vec<Measurement>> {
    let (r0, r1, width, t) = (4.12, 4.32, 0.2, 0.1);
    let rm = 0.5 * (r0 + r1);
    let n_angle = ((rm * FRAC_PI_2 / (width / across as f64)).round() as usize).max(1);
    let mut out = Vec::new();
    for (dir, reference, q) in [
        (Vector3::y(), 0.08734, "in-plane (radial) tip load"),
        (Vector3::z(), 0.5022, "out-of-plane tip load"),
    ] {
        let ((w, n, cost, stabilisation), wall) = timed(|| {
            let cloud = annulus(r0, r1, 0.0, FRAC_PI_2, across, n_angle)?;
            let tip = cloud.set("edge_angle1")?.clone();
            let centre = cloud.nearest(Vector3::new(0.0, rm, 0.0)).unwrap_or(0);
            let b = SimulationBuilder::new()
                .params(opts.params.clone())
                .thickness(t)
                .material(
                    SaintVenantKirchhoff::builder()
                        .youngs_modulus(1.0e7)
                        .poisson_ratio(0.25)
                        .density(1.0)
                        .build()?,
                )
                .constraint(Constraint::clamped(cloud.indices("edge_angle0")?.to_vec()))
                .load(Load::LineForce {
                    set: tip,
                    force_per_length: dir / width,
                    time_function: TimeFunction::Constant,
                })
                .particles(cloud);
            let mut sim = b.build()?;
            let lambda = 0.1;
            let path = solve(&mut sim, &[lambda], &opts.quasi_static, keep_going)?;
            let w = sim.displacement(centre)?.dot(&dir) / lambda;
            Ok((w, sim.len(), path[0].cost, sim.stabilisation_fraction()))
        })?;
        out.push(Measurement {
            case: "macneal_harder_curved".into(),
            quantity: format!("{q}, {across} across"),
            reference,
            measured: w,
            particles: n,
            steps: cost.residual_evaluations,
            wall_s: wall,
            source: "MacNeal & Harder 1985",
            stabilisation,
            cost,
        });
    }
    Ok(out)
}
