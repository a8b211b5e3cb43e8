//! Sze 3.2 taken past one turn: the end moment up to `2 Mmax` (two full coils) and back to
//! zero. The moment is the conservative torque about its fixed axis
//! (`shellsph::model::moment`), so the strip has an equilibrium path to follow at every
//! level. Prints per level the iterations (Newton) or steps (relaxation), the tip's error
//! against the exact coil (`R = EI/M`, tip angle `2π M/Mmax`) over `L`, how far any particle
//! has left the strip's plane, and the residual.
//!
//! `cargo run --release --example rollup_two_turns [-- STEP [DP [SOLVER]]]` (level step in
//! units of Mmax, default 0.25; particle spacing, default 0.2; `newton` (default) or
//! `relaxation`)

use std::f64::consts::PI;
use std::ops::ControlFlow;

use nalgebra::Vector3;
use shellsph::model::rectangle_with_spacing;
use shellsph::prelude::*;
use shellsph::solve::{Event, QuasiStaticParams, StaticSolver, keep_going, solve};

fn main() {
    let arg = |k: usize| std::env::args().nth(k);
    let step: f64 = arg(1).and_then(|s| s.parse().ok()).unwrap_or(0.25);
    let dp: f64 = arg(2).and_then(|s| s.parse().ok()).unwrap_or(0.2);
    let solver = match arg(3).as_deref() {
        None | Some("newton") => StaticSolver::Newton,
        Some("relaxation") => StaticSolver::Relaxation,
        Some(s) => {
            eprintln!("unknown solver `{s}` (newton | relaxation)");
            std::process::exit(2);
        }
    };
    let (l, b, t, e) = (12.0, 1.0, 0.1, 1.2e6);
    let ei = e * b * t * t * t / 12.0;
    let m_max = 2.0 * PI * ei / l;
    let cloud = rectangle_with_spacing(l, b, dp).expect("geometry");
    let root = cloud.indices("edge_x0").expect("set").to_vec();
    let tip = cloud.set("edge_x1").expect("set").clone();
    let mid = tip.indices[tip.len() / 2];
    let y_ref: Vec<f64> = cloud.positions.iter().map(|p| p.y).collect();
    let mut sim = SimulationBuilder::new()
        .particles(cloud)
        .thickness(t)
        .material(
            SaintVenantKirchhoff::builder()
                .youngs_modulus(e)
                .poisson_ratio(0.0)
                .density(1.0)
                .build()
                .expect("material"),
        )
        .constraint(Constraint::clamped(root))
        .load(Load::LineMoment {
            set: tip,
            moment_per_length: Vector3::new(0.0, -m_max / b, 0.0),
            time_function: TimeFunction::Constant,
        })
        .build()
        .expect("simulation");
    let n = (2.0 / step).round() as usize;
    let mut levels: Vec<f64> = (1..=n).map(|k| k as f64 * step).collect();
    levels.extend((0..n).rev().map(|k| k as f64 * step));
    let mut params = QuasiStaticParams::new();
    params.solver = solver;
    let start = std::time::Instant::now();
    let mut worst: f64 = 0.0;
    let r = solve(&mut sim, &levels, &params, |s, e| {
        let Event::Level(p) = e else {
            return keep_going(s, e);
        };
        // the exact coil: radius R = EI/M = L/(2π λ), tip angle 2π λ
        let lambda = p.load_factor;
        let exact = if lambda == 0.0 {
            Vector3::new(l, 0.0, 0.0)
        } else {
            let (r, th) = (l / (2.0 * PI * lambda), 2.0 * PI * lambda);
            Vector3::new(r * th.sin(), 0.0, r * (1.0 - th.cos()))
        };
        let x = s.positions()[mid];
        let err = ((x.x - exact.x).powi(2) + (x.z - exact.z).powi(2)).sqrt() / l;
        worst = worst.max(err);
        let off_plane = s
            .positions()
            .iter()
            .zip(&y_ref)
            .map(|(p, y)| (p.y - y).abs())
            .fold(0.0, f64::max);
        println!(
            "M/Mmax {:6.3}: {:7} steps/residuals, {:3} iterations, tip error {:.3e} L, \
             out of plane {:.1e} L, residual {:.1e}, {:.0} s",
            lambda,
            p.steps,
            p.iterations,
            err,
            off_plane / l,
            p.residual,
            start.elapsed().as_secs_f64()
        );
        Ok(ControlFlow::Continue(()))
    });
    match r {
        Ok(path) => println!(
            "done: {} levels, {} steps/residuals, largest tip error {worst:.3e} L",
            path.len(),
            path.iter().map(|p| p.steps).sum::<u64>()
        ),
        Err(e) => println!("stopped: {e}"),
    }
}
