//! Shells the validation suite was not built against (issue 14): measured with the
//! defaults, reported in docs/validation.md ("Layout robustness", cases not in the suite),
//! never tuned to.
//!
//! * MacNeal–Harder curved beam (MacNeal & Harder 1985): a quarter ring, inner radius
//!   4.12, outer radius 4.32, thickness 0.1, E = 1e7, ν = 0.25, clamped at `α = 0`, a
//!   unit force spread over the tip edge `α = 90°`, in the plane (radial at the tip,
//!   reference 0.08734) or out of it (0.5022); displacement of the tip-edge centre along
//!   the load. A curved strip a few particles wide, bent in and out of its plane. The
//!   in-plane load is also compared with the plane-stress elasticity solution of the
//!   curved bar ([`curved_bar_tip_deflection`], 0.08857 for these dimensions), which the
//!   tabulated 0.08734 lies 1.4 % below.
//! * Clamped square plate under a central point load ([`clamped_plate_point_load`]):
//!   Kirchhoff series `w_c = 0.005612 P a²/D` (Timoshenko & Woinowsky-Krieger's
//!   0.00560 to their three digits). As a quarter model ([`clamped_plate_point_load`]) and
//!   as the whole plate with no symmetry at all ([`clamped_plate_point_load_full`]), the
//!   model a user who does not cut at symmetry planes builds.
//! * Hinged spherical panel under a central point load, through its limit point
//!   ([`spherical_panel_point_load`]): a doubly curved shell under large deflection, from
//!   the user's own triangle mesh, against the converged shallow-shell solution
//!   [`SPHERICAL_PANEL_SHALLOW_SHELL`].

use std::f64::consts::FRAC_PI_2;
use std::ops::ControlFlow;

use nalgebra::Vector3;

use super::{CaseOptions, Measurement, load_point_displacement, timed};
use shellsph::error::Result;
use shellsph::model::Constraint;
use shellsph::model::annulus;
use shellsph::model::from_triangles;
use shellsph::model::rectangle;
use shellsph::model::{Load, TimeFunction};
use shellsph::solve::{ArcLengthParams, Event, ImplicitCost, follow};
use shellsph::solve::{SimulationBuilder, keep_going, solve};

/// Tip deflection \[m\] along the load of the plane-stress curved bar of Timoshenko &
/// Goodier (*Theory of Elasticity*, 3rd ed. 1970, §31): a quarter ring of inner radius `a`
/// and outer radius `b` \[m\], thickness `t` \[m\], Young's modulus `e` \[Pa\], fixed at one
/// end and loaded at the other by a radial force `p` \[N\] (the shear traction of the
/// stress function `φ = (A r³ + B/r + D r ln r) sin θ`):
///
/// `δ = −π D / E`,   `D = −(p/t)(a² + b²)/N`,   `N = a² − b² + (a² + b²) ln(b/a)`.
///
/// For the MacNeal–Harder curved beam (`a` = 4.12, `b` = 4.32, `t` = 0.1, `E` = 1e7, unit
/// load) it is 0.08857, against the Euler–Bernoulli curved beam `π p R³/(4 E I)` = 0.08854
/// at the mid radius and the tabulated 0.08734 of MacNeal & Harder (1985), 1.4 % lower.
pub fn curved_bar_tip_deflection(a: f64, b: f64, t: f64, e: f64, p: f64) -> f64 {
    let n = a * a - b * b + (a * a + b * b) * (b / a).ln();
    let d = -(p / t) * (a * a + b * b) / n;
    -std::f64::consts::PI * d / e
}

/// MacNeal–Harder curved beam with `across` intervals over the width (the polar grid of
/// [`annulus`], along-ring spacing matched at the mid radius), in-plane and out-of-plane
/// tip loads, solved at `λ = 10⁻³` (linear regime: at `λ = 0.1` the in-plane row read 0.17
/// points stiffer, geometric stiffening) and divided by it. Three measurements: in-plane
/// against MacNeal & Harder's 0.08734, out-of-plane against their 0.5022, and the
/// in-plane deflection again against the plane-stress elasticity solution
/// ([`curved_bar_tip_deflection`]).
pub fn curved_beam(opts: &CaseOptions, across: usize) -> Result<Vec<Measurement>> {
    let (r0, r1, width, t, e) = (4.12, 4.32, 0.2, 0.1, 1.0e7);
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
                .material(opts.material(e, 0.25, 1.0)?)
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
    // the in-plane run (the first), its unit tip force against the closed form
    let mut elasticity = out[0].clone();
    elasticity.quantity = format!("in-plane (radial) tip load, {across} across, vs elasticity");
    elasticity.reference = curved_bar_tip_deflection(r0, r1, t, e, 1.0);
    elasticity.source = "Timoshenko & Goodier 1970, §31 (plane-stress curved bar)";
    out.push(elasticity);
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

/// The loads \[N\] at which [`spherical_panel_point_load`] reads the centre deflection.
pub const SPHERICAL_PANEL_LOADS: [f64; 3] = [1000.0, 2000.0, 3000.0];

/// The hinged spherical panel of [`spherical_panel_point_load`] solved as a Marguerre
/// shallow shell (Kirchhoff bending, no transverse shear) on conforming C1 Argyris
/// elements by displacement control (`validation/scripts/shallow_shell.py panel`, 32 × 32
/// squares; 16 × 16 gives 1.6911 / 3.7788 / 6.6312 / 4,038.29, within 0.05 %, and its
/// `--check`, run by CI, reproduces these values from it): the centre deflection \[mm\]
/// at the loads of [`SPHERICAL_PANEL_LOADS`], then the first limit load \[N\] (at
/// `−W` = 14.57). An independent solution of the same continuum problem without transverse
/// shear, compared against only: the shell's shear adds 1.4 to 2.0 points to the errors of
/// these deflections and takes 0.9 from the limit load's (measured at 32 intervals against
/// the same run with the shear stiffness scaled by 100).
pub const SPHERICAL_PANEL_SHALLOW_SHELL: [f64; 4] = [1.6919, 3.7804, 6.6337, 4038.04];

/// A doubly curved shell through a limit point, built as a user would from a triangle
/// mesh: the material, thickness and plan of the hinged roof
/// ([`crate::curved::hinged_roof_snap_through`]: `E` = 3102.75, `ν` = 0.3, `t` = 12.7, plan
/// 508 × 508) curved as a sphere of radius 2540 (rise 25.5 at the corners, 12.7 at the
/// edge midpoints), all four edges hinged (translations held), a downward point load at
/// the centre. The mesh has its vertices on the sphere above an `n × n` grid of the plan
/// (`n` even; [`from_triangles`]: one particle per vertex, normals and areas from the
/// triangles). Measured: the centre deflection (the displacement conjugate to the load)
/// at the loads of [`SPHERICAL_PANEL_LOADS`] by load control ([`solve`] with
/// `opts.quasi_static`), and the first maximum of the load on the path followed by arc
/// length ([`follow`]); all against [`SPHERICAL_PANEL_SHALLOW_SHELL`]. The deflection at the limit, which the flat top makes
/// ill-conditioned (docs/quasistatic.md), is not compared.
pub fn spherical_panel_point_load(opts: &CaseOptions, n: usize) -> Result<Vec<Measurement>> {
    let (radius, half, t, p_ref) = (2540.0_f64, 254.0_f64, 12.7, 5000.0);
    let n = n.max(2) + n % 2;
    let start = std::time::Instant::now();
    let mut vertices = Vec::with_capacity((n + 1) * (n + 1));
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (
                -half + 2.0 * half * i as f64 / n as f64,
                -half + 2.0 * half * j as f64 / n as f64,
            );
            vertices.push([x, y, (radius * radius - x * x - y * y).sqrt() - radius]);
        }
    }
    let mut triangles = Vec::with_capacity(2 * n * n);
    for j in 0..n {
        for i in 0..n {
            let v = j * (n + 1) + i;
            triangles.push([v, v + 1, v + n + 2]);
            triangles.push([v, v + n + 2, v + n + 1]);
        }
    }
    let cloud = from_triangles(&vertices, &triangles)?;
    let centre = (n / 2) * (n + 1) + n / 2;
    let build = || {
        SimulationBuilder::new()
            .params(opts.params.clone())
            .thickness(t)
            .material(opts.material(3102.75, 0.3, 1.0)?)
            .constraint(Constraint::pinned("boundary"))
            .load(Load::PointForce {
                particle: centre,
                force: Vector3::new(0.0, 0.0, -p_ref),
                time_function: TimeFunction::Constant,
            })
            .particles(cloud.clone())
            .build()
    };
    // the deflections: load control to the loads of SPHERICAL_PANEL_LOADS
    let mut sim = build()?;
    let levels = SPHERICAL_PANEL_LOADS.map(|p| p / p_ref);
    let mut deflections = Vec::new();
    let mut cost = ImplicitCost::default();
    solve(&mut sim, &levels, &opts.quasi_static, |s, e| {
        if let Event::Level(p) = e {
            cost += p.cost;
            deflections.push(-load_point_displacement(s, centre, opts).z);
        }
        keep_going(s, e)
    })?;
    // the limit load: arc length, (W, λ) along the path, stopped three samples past the
    // first maximum (the path dips by only 6 % after it and stiffens, the panel inverted)
    let mut sim = build()?;
    let al = ArcLengthParams {
        initial_increment: 0.05,
        max_steps: 200,
        ..ArcLengthParams::new()
    };
    let mut path: Vec<(f64, f64)> = vec![(0.0, 0.0)];
    let first_maximum =
        |path: &[(f64, f64)]| (1..path.len() - 1).find(|&i| path[i + 1].1 < path[i].1);
    follow(&mut sim, &al, |s, e| {
        if let Event::PathStep(p) = e {
            cost += p.cost;
            path.push((-load_point_displacement(s, centre, opts).z, p.load_factor));
            let past = first_maximum(&path).is_some_and(|k| path.len() > k + 3);
            if past || path[path.len() - 1].0 > 4.0 * t {
                return Ok(ControlFlow::Break(()));
            }
        }
        Ok(ControlFlow::Continue(()))
    })?;
    let k = first_maximum(&path).unwrap_or(0);
    if k < 2 || k + 2 >= path.len() {
        return Err(shellsph::ShellError::NotConverged {
            load_factor: path[path.len() - 1].1,
            steps: cost.iterations,
            residual: f64::NAN,
            tolerance: al.tolerance,
        });
    }
    let (_, lam) = crate::curved::path_maximum(&path, k);
    let wall = start.elapsed().as_secs_f64();
    let source = "Marguerre shallow shell, Argyris C1 elements, converged \
                  (validation/scripts/shallow_shell.py panel)";
    let stab = sim.stabilisation_fraction();
    let row = |quantity: String, reference: f64, measured: f64| {
        crate::curved::measurement(
            "hinged spherical panel",
            quantity,
            reference,
            measured,
            sim.len(),
            cost,
            wall,
            stab,
            source,
        )
    };
    let mut out: Vec<Measurement> = SPHERICAL_PANEL_LOADS
        .iter()
        .zip(SPHERICAL_PANEL_SHALLOW_SHELL)
        .zip(deflections)
        .map(|((load, reference), w)| {
            row(
                format!("-W_centre at P = {load}, {n} intervals"),
                reference,
                w,
            )
        })
        .collect();
    out.push(row(
        format!("P_limit, {n} intervals"),
        SPHERICAL_PANEL_SHALLOW_SHELL[3],
        lam * p_ref,
    ));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::curved_bar_tip_deflection;

    /// The elasticity solution of the curved bar tends to the Euler–Bernoulli curved beam
    /// `π p R³/(4 E I)` as the bar gets slender (relative difference of order `(h/R)²`),
    /// and gives 0.08857 for the MacNeal–Harder dimensions.
    #[test]
    fn curved_bar_tends_to_the_curved_beam() {
        let (e, t, p) = (1.0e7, 0.1, 1.0);
        for (r, h) in [(4.22, 0.2), (10.0, 0.1), (10.0, 1.0)] {
            let (a, b) = (r - h / 2.0, r + h / 2.0);
            let beam = std::f64::consts::PI * p * r * r * r / (4.0 * e * t * h * h * h / 12.0);
            let exact = curved_bar_tip_deflection(a, b, t, e, p);
            let rel = (exact / beam - 1.0).abs();
            assert!(
                rel < 2.0 * (h / r) * (h / r),
                "R {r}, h {h}: {exact} vs {beam}"
            );
        }
        let m = curved_bar_tip_deflection(4.12, 4.32, 0.1, 1.0e7, 1.0);
        assert!((m - 0.08857).abs() < 1e-5, "{m}");
    }
}
