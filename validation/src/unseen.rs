//! Shells the validation suite was not built against (issue 14): measured with the
//! defaults, reported in docs/validation.md ("Layout robustness", cases not in the suite),
//! never tuned to.
//!
//! * MacNeal–Harder curved beam (MacNeal & Harder 1985): a quarter ring, inner radius
//!   4.12, outer radius 4.32, thickness 0.1, E = 1e7, ν = 0.25, clamped at `α = 0`, a
//!   unit force spread over the tip edge `α = 90°`, in the plane (radial at the tip,
//!   reference 0.08734) or out of it (0.5022); displacement of the tip-edge centre along
//!   the load. A curved strip a few particles wide, bent in and out of its plane.
//! * Clamped square plate under a central point load ([`clamped_plate_point_load`]):
//!   Kirchhoff series `w_c = 0.005612 P a²/D` (Timoshenko & Woinowsky-Krieger's
//!   0.00560 to their three digits). As a quarter model ([`clamped_plate_point_load`]) and
//!   as the whole plate with no symmetry at all ([`clamped_plate_point_load_full`]), the
//!   model a user who does not cut at symmetry planes builds.

use std::f64::consts::FRAC_PI_2;

use nalgebra::Vector3;

use super::{CaseOptions, Measurement, load_point_displacement, timed};
use shellsph::error::Result;
use shellsph::model::Constraint;
use shellsph::model::annulus;
use shellsph::model::rectangle;
use shellsph::model::{Load, TimeFunction};
use shellsph::solve::{SimulationBuilder, keep_going, solve};

/// MacNeal–Harder curved beam with `across` intervals over the width (the polar grid of
/// [`annulus`], along-ring spacing matched at the mid radius), in-plane and out-of-plane
/// tip loads, solved at `λ = 10⁻³` (linear regime: at `λ = 0.1` the in-plane row read 0.17
/// points stiffer, geometric stiffening) and divided by it.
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
                .material(opts.material(1.0e7, 0.25, 1.0)?)
                .constraint(Constraint::clamped(cloud.indices("edge_angle0")?.to_vec()))
                .load(Load::LineForce {
                    set: tip,
                    force_per_length: dir / width,
                    time_function: TimeFunction::Constant,
                })
                .particles(cloud);
            let mut sim = b.build()?;
            let lambda = 1e-3;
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

/// Clamped square plate (`a = 1`, `t/a = 0.01`, `E = 1e7`, `ν = 0.3`) under a central point
/// load `P`, quarter model `[0, a/2]²` with `32 × refinement` intervals each way: the
/// edges `x = a/2`, `y = a/2` clamped, the symmetry lines `x = 0`, `y = 0` as boundary
/// conditions or, with [`CaseOptions::mirror_planes`], as mirror planes; `P/4` at the
/// corner `(0, 0)`, solved at a linear level. `w_c D/(P a²)` against the Kirchhoff series
/// value 0.005612 (Timoshenko & Woinowsky-Krieger 1959, §44, 0.00560 to their three
/// digits). Reissner–Mindlin adds a shear deflection that is logarithmically singular under
/// a true point load, `w_s ≈ P/(2π k G t) ln(a/r)`; at `t/a = 0.01` it is
/// `8.1 (t/a)² ln(a/r) ≈ 0.3 %` of the Kirchhoff value at `r = a/64`, below the
/// discretisation errors measured here.
pub fn clamped_plate_point_load(opts: &CaseOptions) -> Result<Vec<Measurement>> {
    let (a, t, e, nu, p) = (1.0, 0.01, 1.0e7, 0.3, 1.0e-3);
    let d = e * t * t * t / (12.0 * (1.0 - nu * nu));
    let n = ((32.0 * opts.refinement).round() as usize).max(2);
    let ((w, np, cost, stabilisation), wall) = timed(|| {
        let cloud = rectangle(0.5 * a, 0.5 * a, n, n)?;
        let corner = cloud.nearest(Vector3::zeros()).unwrap_or(0);
        let mut b = SimulationBuilder::new()
            .params(opts.params.clone())
            .thickness(t)
            .material(opts.material(e, nu, 1.0)?)
            .constraint(Constraint::clamped(cloud.indices("edge_x1")?.to_vec()))
            .constraint(Constraint::clamped(cloud.indices("edge_y1")?.to_vec()))
            .load(Load::PointForce {
                particle: corner,
                force: Vector3::new(0.0, 0.0, -0.25 * p),
                time_function: TimeFunction::Constant,
            });
        if opts.mirror_planes {
            b = b
                .symmetry_plane(Vector3::zeros(), Vector3::x())
                .symmetry_plane(Vector3::zeros(), Vector3::y());
        } else {
            b = b
                .constraint(Constraint::symmetry(
                    cloud.indices("edge_x0")?.to_vec(),
                    Vector3::x(),
                    Vector3::z(),
                ))
                .constraint(Constraint::symmetry(
                    cloud.indices("edge_y0")?.to_vec(),
                    Vector3::y(),
                    Vector3::z(),
                ));
        }
        let mut sim = b.particles(cloud).build()?;
        let path = solve(&mut sim, &[1.0], &opts.quasi_static, keep_going)?;
        let w = -load_point_displacement(&sim, corner, opts).z;
        Ok((w, sim.len(), path[0].cost, sim.stabilisation_fraction()))
    })?;
    Ok(vec![plate_point_load_measurement(
        "clamped_plate_point_load",
        "w_centre D/(P a^2) (t/a=0.01)",
        w * d / (p * a * a),
        np,
        cost,
        wall,
        stabilisation,
    )])
}

/// The clamped plate's measurement: `measured` is `w_c D/(P a²)` against the Kirchhoff
/// series 0.005612.
fn plate_point_load_measurement(
    case: &str,
    quantity: &str,
    measured: f64,
    particles: usize,
    cost: shellsph::solve::ImplicitCost,
    wall_s: f64,
    stabilisation: f64,
) -> Measurement {
    Measurement {
        case: case.into(),
        quantity: quantity.into(),
        reference: 0.005612,
        measured,
        particles,
        steps: cost.residual_evaluations,
        wall_s,
        source: "Kirchhoff series (Timoshenko & Woinowsky-Krieger 1959)",
        stabilisation,
        cost,
    }
}

/// The clamped square plate of [`clamped_plate_point_load`] as the whole plate, no
/// symmetry used: `2 n × 2 n` intervals (`n = 32 × refinement`, the quarter's count), all
/// four edges clamped, the point force on the centre particle, where the neighbourhood is
/// full (the quarter model's load sits at the corner of two symmetry edges). The same
/// reference, read the same way (the displacement conjugate to the load).
pub fn clamped_plate_point_load_full(opts: &CaseOptions) -> Result<Vec<Measurement>> {
    let n = 2 * ((32.0 * opts.refinement).round() as usize).max(2);
    clamped_plate_point_load_on(opts, rectangle(1.0, 1.0, n, n)?, "whole plate")
}

/// The whole clamped plate of [`clamped_plate_point_load_full`] on the particles `cloud`
/// (a unit square with the sets `boundary` and `centre`, e.g. a stretched grid from
/// [`rectangle`] given through the user's path with [`shellsph::model::Spacing::FromNeighbours`]);
/// `label` names the layout in the quantity.
pub fn clamped_plate_point_load_on(
    opts: &CaseOptions,
    cloud: shellsph::model::ParticleCloud,
    label: &str,
) -> Result<Vec<Measurement>> {
    let (a, t, e, nu, p) = (1.0, 0.01, 1.0e7, 0.3, 1.0e-3);
    let d = e * t * t * t / (12.0 * (1.0 - nu * nu));
    let ((w, np, cost, stabilisation), wall) = timed(|| {
        let centre = cloud.indices("centre")?[0];
        let mut sim = SimulationBuilder::new()
            .params(opts.params.clone())
            .thickness(t)
            .material(opts.material(e, nu, 1.0)?)
            .constraint(Constraint::clamped("boundary"))
            .load(Load::PointForce {
                particle: centre,
                force: Vector3::new(0.0, 0.0, -p),
                time_function: TimeFunction::Constant,
            })
            .particles(cloud)
            .build()?;
        let path = solve(&mut sim, &[1.0], &opts.quasi_static, keep_going)?;
        let w = -load_point_displacement(&sim, centre, opts).z;
        Ok((w, sim.len(), path[0].cost, sim.stabilisation_fraction()))
    })?;
    Ok(vec![plate_point_load_measurement(
        "clamped_plate_point_load_full",
        &format!("w_centre D/(P a^2) (t/a=0.01), {label}"),
        w * d / (p * a * a),
        np,
        cost,
        wall,
        stabilisation,
    )])
}
