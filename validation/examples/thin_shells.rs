//! Very thin shells with the defaults (issue 10, item 9): a cantilever strip and a clamped
//! square plate at `t/L = 1e-2, 1e-3, 1e-4`, quasi-static with `QuasiStaticParams::new()`
//! and `SimulationBuilder::new()` defaults, against linear theory.
//!
//! ```text
//! cargo run --release --example thin_shells -- [cantilever|plate] [t/L ...] [--before]
//! ```
//!
//! `BUDGET=n` sets the step budget per level (default 2e6); `--before` runs without the
//! shear stabilisation and the tangential mass scaling (the set-up before the fix).

use std::time::Instant;

use shellsph::prelude::*;
use shellsph::solve::keep_going;
use shellsph::solve::{QuasiStaticParams, solve};

/// Cantilever `L = 1`, `b = 0.1`, dp = L/40, `ν = 0`; tip line load giving a beam
/// deflection of `1e-3 L`. Returns (measured, reference, particles, steps).
fn cantilever(tl: f64) -> Result<(f64, f64, usize, u64)> {
    let (l, b, e) = (1.0, 0.1, 1.0e6);
    let t = tl * l;
    let cloud = shellsph::model::rectangle_with_spacing(l, b, l / 40.0)?;
    let tip = cloud.set("edge_x1")?.clone();
    let mid = tip.indices[tip.len() / 2];
    let root = cloud.indices("edge_x0")?.to_vec();
    let ei = e * b * t.powi(3) / 12.0;
    let p = 3.0 * ei * 1e-3 * l / l.powi(3);
    let mut sim = SimulationBuilder::new()
        .params(solver_params())
        .particles(cloud)
        .thickness(t)
        .material(
            SaintVenantKirchhoff::builder()
                .youngs_modulus(e)
                .poisson_ratio(0.0)
                .density(1.0)
                .build()?,
        )
        .constraint(Constraint::clamped(root))
        .load(Load::LineForce {
            set: tip,
            force_per_length: Vector3::new(0.0, 0.0, p / b),
            time_function: TimeFunction::Constant,
        })
        .build()?;
    let reference = p * l.powi(3) / (3.0 * ei) + p * l / (5.0 / 6.0 * e / 2.0 * b * t);
    let steps = relax(&mut sim)?;
    Ok((sim.displacement(mid)?.z, reference, sim.len(), steps))
}

/// Clamped square plate `a = 1`, 24 × 24 intervals, `ν = 0.3`, uniform pressure giving
/// `w/t = 0.05` by the Kirchhoff series `w = 0.00126532 q a⁴/D`.
fn plate(tl: f64) -> Result<(f64, f64, usize, u64)> {
    let (a, e, nu) = (1.0, 1.0e6, 0.3);
    let t = tl * a;
    let cloud = shellsph::model::rectangle(a, a, 24, 24)?;
    let centre = cloud.indices("centre")?[0];
    let d = e * t.powi(3) / (12.0 * (1.0 - nu * nu));
    let reference = 0.05 * t;
    let q = reference * d / (0.001_265_32 * a.powi(4));
    let mut b = SimulationBuilder::new()
        .params(solver_params())
        .particles(cloud.clone())
        .thickness(t)
        .material(
            SaintVenantKirchhoff::builder()
                .youngs_modulus(e)
                .poisson_ratio(nu)
                .density(1.0)
                .build()?,
        );
    for edge in ["edge_x0", "edge_x1", "edge_y0", "edge_y1"] {
        b = b.constraint(Constraint::clamped(cloud.indices(edge)?.to_vec()));
    }
    let mut sim = b
        .load(Load::DeadPressure {
            pressure: -q,
            particles: Particles::All,
            time_function: TimeFunction::Constant,
        })
        .build()?;
    let steps = relax(&mut sim)?;
    Ok((-sim.displacement(centre)?.z, reference, sim.len(), steps))
}

/// Whether `--before` was given: the set-up before issue 10's thin-shell work (no shear
/// stabilisation, no tangential mass scaling; the round-off stop rule stays).
fn before() -> bool {
    std::env::args().any(|a| a == "--before")
}

fn solver_params() -> SolverParams {
    let mut p = SolverParams::new();
    if before() {
        p.shear_stabilisation = 0.0;
    }
    p
}

fn relax(sim: &mut Simulation) -> Result<u64> {
    let budget: u64 = std::env::var("BUDGET")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2_000_000);
    let params = QuasiStaticParams {
        max_steps_per_level: budget,
        scale_tangential_mass: !before(),
        ..QuasiStaticParams::new()
    };
    match solve(sim, &[1.0], &params, keep_going) {
        Ok(path) => Ok(path[0].steps),
        Err(ShellError::NotConverged {
            steps, residual, ..
        }) => {
            println!("  not converged: {steps} steps, residual {residual:.3e}");
            Ok(steps)
        }
        Err(e) => Err(e),
    }
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--before")
        .collect();
    let case = args.first().map_or("cantilever", String::as_str);
    let ratios: Vec<f64> = if args.len() > 1 {
        args[1..].iter().filter_map(|s| s.parse().ok()).collect()
    } else {
        vec![1e-2, 1e-3, 1e-4]
    };
    println!("| case | t/L | particles | steps | wall [s] | measured | reference | error |");
    println!("|---|---|---|---|---|---|---|---|");
    for tl in ratios {
        let start = Instant::now();
        let (w, r, n, steps) = match case {
            "plate" => plate(tl)?,
            _ => cantilever(tl)?,
        };
        println!(
            "| {case} | {tl:e} | {n} | {steps} | {:.1} | {w:.5e} | {r:.5e} | {:+.2} % |",
            start.elapsed().as_secs_f64(),
            100.0 * (w - r) / r
        );
    }
    Ok(())
}
