//! Curved shells and general geometry: BENCHMARKS.md 2.1–2.5.
//!
//! Every case is built from the geometry generators, the material, constraints and loads
//! only. Linear cases are solved at a load factor `λ` small enough that geometric
//! non-linearity does not enter (each case states its `λ`; the displacement is divided by
//! it) but not so small that the residual reaches round-off (a relative residual of 1e-5
//! at `λ = 1e-3` is below the round-off floor of a stiff model); the
//! large-deflection case follows a load path of several levels. `CaseOptions.refinement`
//! scales the number of intervals in every direction.

use std::f64::consts::FRAC_PI_2;

use nalgebra::Vector3;

use super::{CaseOptions, Measurement, load_point_displacement, timed};
use shellsph::error::Result;
use shellsph::model::Constraint;
use shellsph::model::cylindrical_panel;
use shellsph::model::twisted_strip;
use shellsph::model::{Load, TimeFunction};
use shellsph::model::{ParticleCloud, rectangle};
use shellsph::solve::ImplicitCost;
use shellsph::solve::Simulation;
use shellsph::solve::SimulationBuilder;
use shellsph::solve::{ArcLengthParams, follow};
use shellsph::solve::{Event, keep_going};
use shellsph::solve::{LoadPathPoint, solve};
use std::ops::ControlFlow;

fn intervals(base: usize, opts: &CaseOptions) -> usize {
    ((base as f64 * opts.refinement).round() as usize).max(1)
}

/// Symmetry on the axial edge `x = const` of a cylindrical panel: the plane normal is `x`,
/// the shell normals follow the arc.
fn axial_symmetry(cloud: &ParticleCloud, set: &str) -> Result<Constraint> {
    let ids = cloud.indices(set)?.to_vec();
    let normals: Vec<_> = ids.iter().map(|&i| cloud.normals[i]).collect();
    Ok(Constraint::symmetry_per_particle(
        ids,
        Vector3::x(),
        &normals,
    ))
}

/// The symmetry planes of a quarter-circle panel `θ ∈ [0, 90°]` about the x axis: the
/// crown line `θ = 0` lies in the plane `y = 0` (shell normal `z`), the edge `θ = 90°` in
/// `z = 0` (shell normal `y`).
fn quarter_arc_symmetry(cloud: &ParticleCloud) -> Result<[Constraint; 2]> {
    Ok([
        Constraint::symmetry(
            cloud.indices("edge_theta0")?.to_vec(),
            Vector3::y(),
            Vector3::z(),
        ),
        Constraint::symmetry(
            cloud.indices("edge_theta1")?.to_vec(),
            Vector3::z(),
            Vector3::y(),
        ),
    ])
}

/// Solve a linear model at load factor `lambda` and return the probe value divided by it.
fn linear_solve(
    sim: &mut Simulation,
    lambda: f64,
    opts: &CaseOptions,
    probe: impl Fn(&Simulation) -> f64,
) -> Result<(f64, LoadPathPoint)> {
    let path = solve(sim, &[lambda], &opts.quasi_static, keep_going)?;
    Ok((probe(sim) / lambda, path[0].clone()))
}

/// The stabilisation's share of the energy at the current state of `sim`.
fn stab(sim: &Simulation) -> f64 {
    sim.stabilisation_fraction()
}

#[allow(clippy::too_many_arguments)]
pub(crate) fn measurement(
    case: &str,
    quantity: impl Into<String>,
    reference: f64,
    measured: f64,
    particles: usize,
    cost: ImplicitCost,
    wall_s: f64,
    stabilisation: f64,
    source: &'static str,
) -> Measurement {
    Measurement {
        case: case.into(),
        quantity: quantity.into(),
        reference,
        measured,
        particles,
        steps: cost.residual_evaluations,
        wall_s,
        stabilisation,
        source,
        cost,
    }
}

/// Load factor of the Scordelis–Lo roof's linear solve \[-\]. The roof is not linear at
/// `λ = 0.1` (free-edge deflection 0.03 = 0.12 t): the finite-strain solve there reads 2.0
/// points stiffer than at `λ = 10⁻³` at every refinement (−0.62 against +1.39 % at
/// refinement 1; `λ = 10⁻²` +1.20 %), so at 0.1 the row measured geometric stiffening, not
/// the linear response the reference is. At `10⁻³` the finite and the small-deformation
/// kinematics ([`shellsph::shell::Kinematics::Linear`]) agree to 0.02 points.
pub const ROOF_LOAD_FACTOR: f64 = 1e-3;

/// 2.1 Scordelis–Lo roof, quarter model `x ∈ [0, L/2]`, `θ ∈ [0, 40°]` (R = 25, L = 50,
/// t = 0.25, E = 4.32e8, ν = 0): rigid diaphragm at `x = 0` (`u_y = u_z = 0`), symmetry at
/// `x = L/2` and on the crown line `θ = 0`, free edge `θ = 40°`; self-weight 90 per unit
/// area along `−z`, solved at `λ =` [`ROOF_LOAD_FACTOR`]. Vertical deflection at the
/// mid-point of the free edge (divided by `λ`) against 0.3024. Refinement 1: 32 arc × 46
/// axial intervals (1,551 particles).
pub fn scordelis_lo(opts: &CaseOptions) -> Result<Vec<Measurement>> {
    let n_arc = intervals(32, opts);
    let arc = 25.0 * 40f64.to_radians();
    let n_ax = ((25.0 / (arc / n_arc as f64)).round() as usize).max(1);
    let ((w, n, p, sf), wall) = timed(|| {
        let cloud = cylindrical_panel(25.0, 25.0, 0.0, 40f64.to_radians(), n_ax, n_arc)?;
        let probe = cloud.indices("corner_x1_theta1")?[0];
        let b = SimulationBuilder::new()
            .params(opts.params.clone())
            .thickness(0.25)
            .material(opts.material(4.32e8, 0.0, 1.0)?)
            .constraint(Constraint::rigid_diaphragm(
                cloud.indices("edge_axial0")?.to_vec(),
                Vector3::x(),
            ))
            .constraint(axial_symmetry(&cloud, "edge_axial1")?)
            .constraint(Constraint::symmetry(
                cloud.indices("edge_theta0")?.to_vec(),
                Vector3::y(),
                Vector3::z(),
            ))
            .load(Load::SurfaceTraction {
                traction: Vector3::new(0.0, 0.0, -90.0),
                particles: shellsph::model::Particles::All,
                time_function: TimeFunction::Constant,
            })
            .particles(cloud);
        let mut sim = b.build()?;
        let (w, p) = linear_solve(&mut sim, ROOF_LOAD_FACTOR, opts, |s| {
            -s.displacement(probe).map(|u| u.z).unwrap_or(f64::NAN)
        })?;
        Ok((w, sim.len(), p, stab(&sim)))
    })?;
    Ok(vec![measurement(
        "scordelis_lo",
        "-W_free_edge_mid",
        0.3024,
        w,
        n,
        p.cost,
        wall,
        sf,
        "Belytschko et al. 1985 (shear-flexible value)",
    )])
}

/// 2.2 Pinched cylinder with rigid end diaphragms, octant `x ∈ [0, L/2]`, `θ ∈ [0, 90°]`
/// (R = 300, L = 600, t = 3, E = 3e6, ν = 0.3): diaphragm at `x = 0`, symmetry at
/// `x = L/2`, `θ = 0` (crown) and `θ = 90°` as boundary conditions (which the builder's
/// default [`shellsph::solve::BoundarySymmetry::Mirror`] makes mirror planes, as
/// [`SimulationBuilder::symmetry_plane`] and [`CaseOptions::mirror_planes`]: the load point
/// gets a full neighbourhood, and a point force on a particle whose own displacement its
/// gradient does not see (`σ_i = 0`) drives the odd–even mode that only the stabilisation
/// resists: +268 / +148 / +88 % at refinement 0.5 / 0.75 / 1 with `c_hg = 0.2` and the
/// load on the particle, like the full model, docs/theory.md §10; +24.4 / +17.0 / +11.6 %
/// with the single-pass consistent load, −10.37 / −4.15 / −1.98 % with the smoothed
/// default, §7); radial load `P/4 = 0.25`
/// inward at the crown
/// of the mid-length section (`λ = 1`, the response is linear at P = 1). Radial
/// displacement conjugate to the load ([`load_point_displacement`]) against 1.8248e-5.
/// Refinement 1: 60 arc × 38 axial intervals (2,379 particles). The row converges from
/// below at order 1.9 to a limit about 0.9 % above the series; at 48 arc intervals
/// (1,568 particles, the stated resolution until the point load's support followed the
/// layout's cell) it reads −2.03 %, just outside the 2 % of the linear cases.
pub fn pinched_cylinder(opts: &CaseOptions) -> Result<Vec<Measurement>> {
    let n = intervals(60, opts);
    let n_ax = ((300.0 / (300.0 * FRAC_PI_2 / n as f64)).round() as usize).max(1);
    let ((w, np, p, sf), wall) = timed(|| {
        let cloud = cylindrical_panel(300.0, 300.0, 0.0, FRAC_PI_2, n_ax, n)?;
        let probe = cloud.indices("corner_x1_theta0")?[0];
        let [crown, side] = quarter_arc_symmetry(&cloud)?;
        let mut b = SimulationBuilder::new()
            .params(opts.params.clone())
            .thickness(3.0)
            .material(opts.material(3.0e6, 0.3, 1.0)?)
            .constraint(Constraint::rigid_diaphragm(
                cloud.indices("edge_axial0")?.to_vec(),
                Vector3::x(),
            ))
            .load(Load::PointForce {
                particle: probe,
                force: Vector3::new(0.0, 0.0, -0.25),
                time_function: TimeFunction::Constant,
            });
        if opts.mirror_planes {
            b = b
                .symmetry_plane(Vector3::new(300.0, 0.0, 0.0), Vector3::x())
                .symmetry_plane(Vector3::zeros(), Vector3::y())
                .symmetry_plane(Vector3::zeros(), Vector3::z());
        } else {
            b = b
                .constraint(axial_symmetry(&cloud, "edge_axial1")?)
                .constraint(crown)
                .constraint(side);
        }
        let mut sim = b.particles(cloud).build()?;
        let (w, p) = linear_solve(&mut sim, 1.0, opts, |s| {
            -load_point_displacement(s, probe, opts).z
        })?;
        Ok((w, sim.len(), p, stab(&sim)))
    })?;
    Ok(vec![measurement(
        "pinched_cylinder",
        "-W_load_point",
        1.8248e-5,
        w,
        np,
        p.cost,
        wall,
        sf,
        "Lindberg, Olson & Cowper series, 164.24 P/(E t)",
    )])
}

/// 2.3 MacNeal–Harder twisted beam, t = 0.32 (L = 12, width 1.1, 90° twist, E = 29e6,
/// ν = 0.22), root clamped, unit tip force spread uniformly over the tip edge, in each of
/// the two root directions: tip-centre displacement along the load against 5.424e-3
/// (load along the root thickness direction `z`) and 1.754e-3 (along the root width
/// direction `y`); `λ = 1`. Refinement 1: 8 × 87 intervals (792 particles).
pub fn twisted_beam(opts: &CaseOptions) -> Result<Vec<Measurement>> {
    let nw = 2 * intervals(4, opts);
    let nl = ((12.0 / (1.1 / nw as f64)).round() as usize).max(1);
    let mut out = Vec::new();
    for (dir, reference, q) in [
        (Vector3::z(), 5.424e-3, "W_tip (load along root z)"),
        (Vector3::y(), 1.754e-3, "V_tip (load along root y)"),
    ] {
        let ((w, np, p, sf), wall) = timed(|| {
            let cloud = twisted_strip(12.0, 1.1, FRAC_PI_2, nl, nw)?;
            let probe = cloud.indices("tip_centre")?[0];
            let tip = cloud.set("tip")?.clone();
            let b = SimulationBuilder::new()
                .params(opts.params.clone())
                .thickness(0.32)
                .material(opts.material(29.0e6, 0.22, 1.0)?)
                .constraint(Constraint::clamped(cloud.indices("root")?.to_vec()))
                .load(Load::LineForce {
                    set: tip,
                    force_per_length: dir / 1.1,
                    time_function: TimeFunction::Constant,
                })
                .particles(cloud);
            let mut sim = b.build()?;
            let (w, p) = linear_solve(&mut sim, 1.0, opts, |s| {
                s.displacement(probe)
                    .map(|u| u.dot(&dir))
                    .unwrap_or(f64::NAN)
            })?;
            Ok((w, sim.len(), p, stab(&sim)))
        })?;
        out.push(measurement(
            "twisted_beam",
            q,
            reference,
            w,
            np,
            p.cost,
            wall,
            sf,
            "MacNeal & Harder 1985",
        ));
    }
    Ok(out)
}

/// 2.4 MacNeal–Harder straight cantilever (L = 6, width 0.2, t = 0.1, E = 1e7, ν = 0.3),
/// root clamped, unit tip force spread over the tip edge: displacement along the load of
/// the tip-edge centre for extension (3.0e-5), in-plane shear (0.1081) and out-of-plane
/// shear (0.4321), at `λ = 0.1`.
///
/// Refinement 1: 4 × 120 intervals (605 particles) for extension and out-of-plane shear,
/// 10 × 300 (3,311 particles) for in-plane shear. In-plane shear bends the strip in its
/// own plane, and the nodal quadrature of that bending energy across the width, `Σ V0 y²`
/// with trapezoidal edge areas, overstates `∫ y² dA` by `2/n²` for `n` intervals across
/// (+12.5 % at n = 4, +3.1 % at n = 8, +2.0 % at n = 10; measured at the defaults −2.36 %
/// at n = 8, −1.08 % at n = 12): this quantity needs the width resolved, and it
/// needs second-order gradients at the free edges, which the default
/// [`GradientCorrection::Adaptive`](shellsph::sph::GradientCorrection) gives: with
/// first-order CSPM everywhere the edge fibres' strain is under-read and in-plane
/// bending is 35.6 % too flexible at n = 4. The case runs with `opts.params` as given.
pub fn macneal_harder_straight(opts: &CaseOptions) -> Result<Vec<Measurement>> {
    let mut out = Vec::new();
    for (dir, across, reference, q) in [
        (Vector3::x(), 4, 3.0e-5, "U_tip extension"),
        (Vector3::y(), 10, 0.1081, "V_tip in-plane shear"),
        (Vector3::z(), 4, 0.4321, "W_tip out-of-plane shear"),
    ] {
        let nw = intervals(across, opts);
        let nl = 30 * nw;
        let ((w, np, p, sf), wall) = timed(|| {
            let cloud = rectangle(6.0, 0.2, nl, nw)?;
            let tip = cloud.set("edge_x1")?.clone();
            let b = SimulationBuilder::new()
                .params(opts.params.clone())
                .thickness(0.1)
                .material(opts.material(1.0e7, 0.3, 1.0)?)
                .constraint(Constraint::clamped(cloud.indices("edge_x0")?.to_vec()))
                .load(Load::LineForce {
                    set: tip.clone(),
                    force_per_length: dir / 0.2,
                    time_function: TimeFunction::Constant,
                })
                .particles(cloud);
            let mut sim = b.build()?;
            let centre = tip.indices[tip.len() / 2];
            let (w, p) = linear_solve(&mut sim, 0.1, opts, |s| {
                s.displacement(centre)
                    .map(|u| u.dot(&dir))
                    .unwrap_or(f64::NAN)
            })?;
            Ok((w, sim.len(), p, stab(&sim)))
        })?;
        out.push(measurement(
            "macneal_harder_straight",
            q,
            reference,
            w,
            np,
            p.cost,
            wall,
            sf,
            "MacNeal & Harder 1985",
        ));
    }
    Ok(out)
}

/// 2.5 Sze 3.7 pinched semi-cylinder, isotropic, set ii (R = 1.016, L = 3.048, t = 0.03,
/// E = 2.0685e7, ν = 0.3), half model `θ ∈ [0, 90°]`: end `x = 0` clamped, end `x = L`
/// free, crown line `θ = 0` a symmetry plane, straight edge `θ = 90°` a symmetry plane
/// (`u_z = 0`, rotation about `x` fixed); downward force `P/2` (Pmax = 2000) at the crown
/// of the free end. `−W` at `P/Pmax = 0.25, 0.5, 1` against ABAQUS S4R (Sze et al. 2004).
/// Refinement 1: 48 arc × 92 axial intervals (4,557 particles); load path of 5 levels
/// (13 levels give the same answers to 4 digits at 32 arc intervals). The response at
/// `P/Pmax = 0.25` sits on the steep part of the load–deflection curve and converges
/// from above at about first order: +13.7 % at 16 arc intervals, +6.0 % at 32, +4.0 % at
/// 48, +2.6 % at 80 (0.5 and 1.0: +2.9 / +3.0 % at 32, +1.8 / +1.9 % at 48), measured with
/// the load on the particle; the default consistent load reads +6.55 / +4.72 / +3.81 % at
/// 24 / 36 / 48 arc intervals, and with [`CaseOptions::mirror_planes`] +6.05 / +3.68 /
/// +2.80 % (docs/theory.md §7). `−W` is the displacement conjugate to the load.
pub fn sze_pinched_semicylinder(opts: &CaseOptions) -> Result<Vec<Measurement>> {
    let (r, l) = (1.016, 3.048);
    let n_arc = intervals(48, opts);
    let n_ax = ((l / (r * FRAC_PI_2 / n_arc as f64)).round() as usize).max(1);
    let levels = [0.1, 0.25, 0.5, 0.75, 1.0];
    let reference = [(0.25, 0.48537), (0.5, 1.32653), (1.0, 1.71505)];
    let start = std::time::Instant::now();
    let cloud = cylindrical_panel(r, l, 0.0, FRAC_PI_2, n_ax, n_arc)?;
    let probe = cloud.indices("corner_x1_theta0")?[0];
    let [crown, side] = quarter_arc_symmetry(&cloud)?;
    let mut b = SimulationBuilder::new()
        .params(opts.params.clone())
        .thickness(0.03)
        .material(opts.material(2.0685e7, 0.3, 1.0)?)
        .constraint(Constraint::clamped(cloud.indices("edge_axial0")?.to_vec()))
        .load(Load::PointForce {
            particle: probe,
            force: Vector3::new(0.0, 0.0, -1000.0),
            time_function: TimeFunction::Constant,
        });
    if opts.mirror_planes {
        b = b
            .symmetry_plane(Vector3::zeros(), Vector3::y())
            .symmetry_plane(Vector3::zeros(), Vector3::z());
    } else {
        b = b.constraint(crown).constraint(side);
    }
    let mut sim = b.particles(cloud).build()?;
    let mut out = Vec::new();
    let mut wall = start.elapsed().as_secs_f64();
    let mut cost = ImplicitCost::default();
    solve(&mut sim, &levels, &opts.quasi_static, |s, e| {
        let Event::Level(p) = e else {
            return keep_going(s, e);
        };
        wall += p.wall_s;
        cost += p.cost;
        if let Some(&(lf, rf)) = reference
            .iter()
            .find(|(lf, _)| (lf - p.load_factor).abs() < 1e-12)
        {
            let w = -load_point_displacement(s, probe, opts).z;
            out.push(measurement(
                "sze_3_7_pinched_semicylinder",
                format!("-W@P/Pmax={lf}"),
                rf,
                w,
                s.len(),
                cost,
                wall,
                s.stabilisation_fraction(),
                "ABAQUS S4R 40x40 (Sze et al. 2004), set ii",
            ));
            wall = 0.0;
            cost = ImplicitCost::default();
        }
        Ok(ControlFlow::Continue(()))
    })?;
    Ok(out)
}

/// The first limit point `(P, −W)` of the hinged roof of [`hinged_roof_snap_through`]
/// solved as a Marguerre shallow shell (Kirchhoff bending, no transverse shear) on conforming
/// C1 Argyris elements by displacement control: `validation/scripts/shallow_shell.py`
/// at 16 × 16 squares (8 × 8 gives 2,235.95 at 10.738, 32 × 32 2,234.96 at 10.745; its
/// `--check`, run by CI, reproduces these values). An independent solution of the same
/// continuum problem, compared against only. Its path passes through the S4R sample the
/// published row gives as the first maximum (`P` = 2,227.1 at `−W` = 11.293, +0.03 %): that
/// sample lies past the maximum, on the flat top of the curve.
pub const SHALLOW_SHELL_LIMIT: (f64, f64) = (2235.19, 10.7441);

/// The nominal centre load of [`hinged_roof_model`] \[N\] (load factor 1).
pub const HINGED_ROOF_LOAD: f64 = 3000.0;

/// The model of [`hinged_roof_snap_through`] at `opts` (the load [`HINGED_ROOF_LOAD`]
/// at factor 1, density 1) and its centre particle.
pub fn hinged_roof_model(opts: &CaseOptions) -> Result<(Simulation, usize)> {
    let (r, l, th, t) = (2540.0, 508.0, 0.1, 12.7);
    let n = ((32.0 * opts.refinement / 2.0).round() as usize).max(2) * 2;
    let cloud = cylindrical_panel(r, l, -th, th, n, n)?;
    let centre = cloud.indices("crown_mid")?[0];
    let sim = SimulationBuilder::new()
        .params(opts.params.clone())
        .thickness(t)
        .material(opts.material(3102.75, 0.3, 1.0)?)
        .constraint(Constraint::pinned(cloud.indices("edge_theta0")?.to_vec()))
        .constraint(Constraint::pinned(cloud.indices("edge_theta1")?.to_vec()))
        .load(Load::PointForce {
            particle: centre,
            force: Vector3::new(0.0, 0.0, -HINGED_ROOF_LOAD),
            time_function: TimeFunction::Constant,
        })
        .particles(cloud)
        .build()?;
    Ok((sim, centre))
}

/// The arc-length parameters [`hinged_roof_snap_through`] follows its path with.
pub fn hinged_roof_arc_length() -> ArcLengthParams {
    ArcLengthParams {
        initial_increment: 0.05,
        max_steps: 200,
        ..ArcLengthParams::new()
    }
}

/// The hinged cylindrical roof of Sabir & Lock (1972) as tabulated by Sze, Liu & Lo
/// (2004): `R = 2540`, straight edges of length `L = 508` hinged (translations fixed,
/// rotations free), curved edges free, `θ ∈ [−0.1, 0.1]` rad, `t = 12.7`,
/// `E = 3102.75`, `ν = 0.3`, a point load `P` (downward) at the centre. The load–
/// deflection path is followed by arc length ([`shellsph::solve::follow`]) through its
/// limit point, whatever `opts.quasi_static` says (load control cannot pass it); the
/// limit load and the centre deflection there (the vertex of the parabola `P(W)` through
/// the three highest points of the path) are compared with the first maximum of Sze's
/// table, `P = 0.7421 × 3000 = 2226.3` at `−W = 11.293` (ABAQUS S4R), and with the limit
/// point of the converged shallow-shell solution [`SHALLOW_SHELL_LIMIT`]. Full model, an
/// even number `32 × refinement` of intervals each way (1,089 particles at refinement 1).
pub fn hinged_roof_snap_through(opts: &CaseOptions) -> Result<Vec<Measurement>> {
    let t = 12.7;
    let p_ref = HINGED_ROOF_LOAD;
    let start = std::time::Instant::now();
    let (mut sim, centre) = hinged_roof_model(opts)?;
    let al = hinged_roof_arc_length();
    // (W, λ) along the path; stop once it has come down to 80 % of its maximum
    let mut path: Vec<(f64, f64)> = vec![(0.0, 0.0)];
    let mut cost = ImplicitCost::default();
    follow(&mut sim, &al, |s, e| {
        if let Event::PathStep(p) = e {
            cost += p.cost;
            let w = -load_point_displacement(s, centre, opts).z;
            path.push((w, p.load_factor));
            let top = path.iter().map(|q| q.1).fold(f64::MIN, f64::max);
            if p.load_factor < 0.8 * top || w > 3.0 * t {
                return Ok(ControlFlow::Break(()));
            }
        }
        Ok(ControlFlow::Continue(()))
    })?;
    let k = (0..path.len())
        .max_by(|&a, &b| path[a].1.total_cmp(&path[b].1))
        .unwrap_or(0);
    if k == 0 || k + 1 >= path.len() {
        return Err(shellsph::ShellError::NotConverged {
            load_factor: path[path.len() - 1].1,
            steps: cost.iterations,
            residual: f64::NAN,
            tolerance: al.tolerance,
        });
    }
    let (w, lam) = path_maximum(&path, k);
    let wall = start.elapsed().as_secs_f64();
    let s4r = "ABAQUS S4R (Sze, Liu & Lo 2004, hinged roof t = 12.7, first maximum)";
    let shallow = "Marguerre shallow shell, Argyris C1 elements, converged \
                   (validation/scripts/shallow_shell.py)";
    let stab = sim.stabilisation_fraction();
    let row = |quantity: &str, reference: f64, measured: f64, source| {
        measurement(
            "hinged_roof_snap_through",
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
    Ok(vec![
        row("P_limit", 0.7421 * p_ref, lam * p_ref, s4r),
        row("-W_centre@P_limit", 11.293, w, s4r),
        row(
            "P_limit vs shallow shell",
            SHALLOW_SHELL_LIMIT.0,
            lam * p_ref,
            shallow,
        ),
        row(
            "-W_centre@P_limit vs shallow shell",
            SHALLOW_SHELL_LIMIT.1,
            w,
            shallow,
        ),
    ])
}

/// The maximum `(x, y)` of the polynomial interpolating the path samples `k − 2 … k + 2`
/// (those that exist; at least `k − 1 … k + 1`), `y` the largest sample at `k`, searched
/// between the samples `k − 1` and `k + 1`. The arc length grows along the path, so the
/// three samples around the maximum of the hinged roof lie about 15 % of `W` apart at
/// refinement 1, and a parabola through them put `W` at the limit 0.5 points low (against
/// the same path sampled at a fixed arc length, 4× the steps); the quartic through five
/// is within 0.1 point of it.
pub fn path_maximum(path: &[(f64, f64)], k: usize) -> (f64, f64) {
    let pts = &path[k.saturating_sub(2)..(k + 3).min(path.len())];
    let eval = |x: f64| -> f64 {
        pts.iter()
            .enumerate()
            .map(|(i, &(xi, yi))| {
                pts.iter()
                    .enumerate()
                    .filter(|&(j, _)| j != i)
                    .fold(yi, |acc, (_, &(xj, _))| acc * (x - xj) / (xi - xj))
            })
            .sum()
    };
    let (a, b) = (path[k - 1].0, path[k + 1].0);
    let n = 20_000;
    (0..=n)
        .map(|i| {
            let x = a + (b - a) * i as f64 / n as f64;
            (x, eval(x))
        })
        .filter(|p| p.1.is_finite())
        .fold(path[k], |best, p| if p.1 > best.1 { p } else { best })
}

#[cfg(test)]
mod tests {
    use super::path_maximum;

    /// Samples of a skewed peak `y = x e^{−x}` (maximum 1/e at 1) spaced as the hinged
    /// roof's path is around its limit: the interpolated maximum is far closer than the
    /// largest sample, in both coordinates.
    #[test]
    fn path_maximum_of_a_skewed_peak() {
        let f = |x: f64| x * (-x).exp();
        let path: Vec<(f64, f64)> = [0.2, 0.45, 0.75, 1.15, 1.5, 1.9]
            .iter()
            .map(|&x| (x, f(x)))
            .collect();
        let (x, y) = path_maximum(&path, 3);
        let top = (-1f64).exp();
        assert!((x - 1.0).abs() < 0.03, "{x}");
        assert!((y - top).abs() < 1e-3 * top, "{y}");
        assert!((y - top).abs() < 0.1 * (path[3].1 - top).abs());
    }
}
