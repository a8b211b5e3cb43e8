//! Where a jittered layout's softness comes from (issue 14; docs/geometry.md §9): one shell
//! of [`shellsph_validation::layouts`] solved by Newton on its unjittered rows, on the 25 %
//! jittered layout, and on layouts jittered only in zones (near the edges, inside, near
//! one edge); the gap to the unjittered rows under the stabilisation coefficient, the
//! smoothing length and three set-up options; and the energy that a prescribed smooth
//! inextensional bending field stores on both layouts. Prints markdown tables; no
//! document is written.
//!
//! ```text
//! cargo run --release --example jitter_zones                  # the roof, refinement 1, 25 %
//! cargo run --release --example jitter_zones -- pinched 1 0.25  # another case (substring)
//! ```

use nalgebra::Vector3;
use shellsph::error::{Result, ShellError};
use shellsph::prelude::*;
use shellsph::sph::GradientCorrection;
use shellsph_validation::CaseOptions;
use shellsph_validation::layouts::{Edge, JitterZone, LayoutCase, Surface, cases};

/// Newton at the defaults of `CaseOptions::new()` otherwise.
fn newton() -> CaseOptions {
    let mut opts = CaseOptions::new();
    opts.quasi_static.solver = shellsph::solve::StaticSolver::Newton;
    opts
}

/// The measured quantity of `case` on its layout jittered by `fraction` in `zone`, and
/// the number of particles that moved from `rows` (the unjittered positions).
fn measure(
    case: &LayoutCase,
    rows: &[Vector3<f64>],
    refinement: f64,
    fraction: f64,
    zone: JitterZone,
    opts: &CaseOptions,
) -> Result<(f64, usize)> {
    let cloud = case.cloud_jittered_in(refinement, fraction, zone)?;
    let moved = rows
        .iter()
        .zip(&cloud.positions)
        .filter(|(a, b)| (*a - *b).norm() > 0.0)
        .count();
    Ok((case.run(cloud, opts)?.0, moved))
}

/// `100 (a/b − 1)` \[%\].
fn pct(a: f64, b: f64) -> f64 {
    100.0 * (a / b - 1.0)
}

/// Interior energy density of the inextensional hoop bending `R → R/(1 + c)` (arc
/// lengths kept, the director the exact normal) over the exact `½ D (c/R)²`, on the
/// cylinder of `case` (thickness `t` \[m\], `ν = 0`) with its layout jittered by
/// `fraction`, no constraints: `Σ V0 Ψ / Σ V0` over the particles two mean smoothing
/// lengths from every edge.
fn hoop_bending_density(
    case: &LayoutCase,
    t: f64,
    refinement: f64,
    fraction: f64,
    params: SolverParams,
) -> Result<f64> {
    let Surface::Cylinder { r, length, angle } = case.surface else {
        return Err(ShellError::Geometry("hoop bending needs a cylinder".into()));
    };
    let (e, c) = (4.32e8, 1e-3);
    let cloud = case.cloud_jittered_in(refinement, fraction, JitterZone::All)?;
    let pos = cloud.positions.clone();
    let mut sim = SimulationBuilder::new()
        .params(params)
        .thickness(t)
        .material(SaintVenantKirchhoff::new(e, 0.0, 1.0)?)
        .particles(cloud)
        .build()?;
    let n = pos.len();
    let h = sim.reference().smoothing.iter().sum::<f64>() / n as f64;
    let rp = r / (1.0 + c);
    let mut inner = Vec::new();
    for (i, p) in pos.iter().enumerate() {
        let th = p.y.atan2(p.z);
        let tp = th * r / rp;
        sim.set_position(i, Vector3::new(p.x, rp * tp.sin(), rp * tp.cos() + r - rp))?;
        let (d, now) = (Vector3::new(0.0, tp.sin(), tp.cos()), sim.directors()[i]);
        let axis = now.cross(&d);
        let s = axis.norm();
        if s > 0.0 {
            sim.rotate_particle(i, axis / s * s.atan2(now.dot(&d)))?;
        }
        let edge = [p.x, length - p.x, r * th, r * (angle - th)];
        if edge.iter().all(|&x| x > 2.0 * h) {
            inner.push(i);
        }
    }
    sim.strain_energy();
    let (st, area) = (sim.stresses(), &sim.reference().area);
    let energy: f64 = inner.iter().map(|&i| st[i].energy).sum();
    let a: f64 = inner.iter().map(|&i| area[i]).sum();
    Ok(energy / a / (0.5 * e * t.powi(3) / 12.0 * (c / r).powi(2)))
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let numbers: Vec<f64> = args.iter().filter_map(|a| a.parse().ok()).collect();
    let name = args
        .iter()
        .find(|a| a.parse::<f64>().is_err())
        .map(String::as_str)
        .unwrap_or("scordelis");
    let refinement = numbers.first().copied().unwrap_or(1.0);
    let fraction = numbers.get(1).copied().unwrap_or(0.25);
    let case = cases()
        .into_iter()
        .find(|c| c.name.contains(name))
        .ok_or_else(|| ShellError::Geometry(format!("no layout case matches {name}")))?;
    let opts = newton();
    let unjittered = case.cloud_jittered_in(refinement, 0.0, JitterZone::All)?;
    let (rows, n) = (unjittered.positions.clone(), unjittered.positions.len());
    let base = case.run(unjittered, &opts)?.0;
    let reference = case.reference.unwrap_or(base);
    println!(
        "# {} ({}), refinement {refinement}, {n} particles, jitter {:.0} %, Newton\n",
        case.name,
        case.quantity,
        100.0 * fraction
    );
    println!(
        "## Zones\n\n| jittered zone | particles moved | measured | vs reference | vs unjittered |"
    );
    println!("|---|---|---|---|---|");
    println!(
        "| none (the unjittered rows) | 0 | {base:.6e} | {:+.2} % | – |",
        pct(base, reference)
    );
    let zones: [(&str, JitterZone); 12] = [
        ("all", JitterZone::All),
        ("depth ≥ 2 from every edge", JitterZone::Inside(2)),
        ("depth ≥ 4", JitterZone::Inside(4)),
        ("depth ≥ 6", JitterZone::Inside(6)),
        ("depth < 2 from some edge", JitterZone::NearEdges(2)),
        ("depth < 4 from some edge", JitterZone::NearEdges(4)),
        ("depth < 4 from u0", JitterZone::NearEdge(Edge::U0, 4)),
        ("depth < 4 from u1", JitterZone::NearEdge(Edge::U1, 4)),
        ("depth < 4 from v0", JitterZone::NearEdge(Edge::V0, 4)),
        ("depth < 4 from v1", JitterZone::NearEdge(Edge::V1, 4)),
        ("depth < 2 from v1", JitterZone::NearEdge(Edge::V1, 2)),
        ("depth < 3 from v1", JitterZone::NearEdge(Edge::V1, 3)),
    ];
    for (label, zone) in zones {
        let (v, moved) = measure(&case, &rows, refinement, fraction, zone, &opts)?;
        println!(
            "| {label} | {moved} | {v:.6e} | {:+.2} % | {:+.2} points |",
            pct(v, reference),
            pct(v, reference) - pct(base, reference)
        );
    }
    // the gap (jittered − unjittered) under the options that trade with it
    println!(
        "\n## The gap under the options\n\n| setting | unjittered | jittered | gap [points] |\n|---|---|---|---|"
    );
    let mut settings: Vec<(String, CaseOptions)> = Vec::new();
    for c_hg in [0.2, 1.0, 3.0, 10.0] {
        let mut o = newton();
        o.params.hourglass = c_hg;
        settings.push((format!("c_hg = {c_hg}"), o));
    }
    for h in [1.2, 1.5, 1.7] {
        let mut o = newton();
        o.params.h_over_dp = h;
        settings.push((format!("h/dp = {h}"), o));
    }
    let mut o = newton();
    o.params.shear_stabilisation = 0.0;
    settings.push(("shear stabilisation α = 0".into(), o));
    let mut o = newton();
    o.params.boundary_quadrature = false;
    settings.push(("no boundary quadrature".into(), o));
    let mut o = newton();
    o.params.consistency = false;
    settings.push(("no integration consistency".into(), o));
    let mut o = newton();
    o.params.gradient = GradientCorrection::Cspm;
    settings.push(("CSPM everywhere".into(), o));
    for (label, o) in &settings {
        let (a, _) = measure(&case, &rows, refinement, 0.0, JitterZone::All, o)?;
        let (b, _) = measure(&case, &rows, refinement, fraction, JitterZone::All, o)?;
        println!(
            "| {label} | {:+.2} % | {:+.2} % | {:+.2} |",
            pct(a, reference),
            pct(b, reference),
            pct(b, reference) - pct(a, reference)
        );
    }
    // the cylinders' thicknesses (the roof's and the pinched cylinder's models)
    let thickness = match case.name {
        "scordelis_lo" => Some(0.25),
        "pinched_cylinder" => Some(3.0),
        _ => None,
    };
    if let Some(t) = thickness {
        println!(
            "\n## A smooth field's energy\n\nInextensional hoop bending `R → R/(1 + 1e-3)`, director the exact normal, \
             thickness {t}, no constraints: interior energy density over `½ D (c/R)²`.\n\n\
             | gradient, shear | unjittered | jittered |\n|---|---|---|"
        );
        for (label, gradient, alpha) in [
            ("default (adaptive), α default", None, None),
            ("default (adaptive), shear off (α = 1e6)", None, Some(1e6)),
            (
                "second order everywhere, α default",
                Some(GradientCorrection::Quadratic),
                None,
            ),
        ] {
            let mut p = SolverParams::new();
            if let Some(g) = gradient {
                p.gradient = g;
            }
            if let Some(a) = alpha {
                p.shear_stabilisation = a;
            }
            let a = hoop_bending_density(&case, t, refinement, 0.0, p.clone())?;
            let b = hoop_bending_density(&case, t, refinement, fraction, p)?;
            println!("| {label} | {a:.4} | {b:.4} |");
        }
    }
    Ok(())
}
