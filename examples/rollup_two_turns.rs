//! Sze 3.2 taken past one turn: the end moment up to `2 Mmax` (two full coils) and back to
//! zero. Prints per level the steps, the tip's distance from the root over `L` (exact: 0
//! at every integer `M/Mmax`) and its out-of-plane displacement; a run that would drop more
//! than 5 % of the end moment (drilling) stops with `DrillingMoment`.
//!
//! `cargo run --release --example rollup_two_turns [-- STEP [DP]]` (default level step
//! 0.125, particle spacing 0.2)

use std::f64::consts::PI;

use nalgebra::Vector3;
use shellsph::model::rectangle_with_spacing;
use shellsph::prelude::*;
use shellsph::solve::{Event, keep_going};
use shellsph::solve::{QuasiStaticParams, solve};
use std::ops::ControlFlow;

fn main() {
    let step: f64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.125);
    let dp: f64 = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.2);
    let (l, b, t, e) = (12.0, 1.0, 0.1, 1.2e6);
    let ei = e * b * t * t * t / 12.0;
    let m_max = 2.0 * PI * ei / l;
    let cloud = rectangle_with_spacing(l, b, dp).expect("geometry");
    let root = cloud.indices("edge_x0").expect("set").to_vec();
    let tip = cloud.set("edge_x1").expect("set").clone();
    let mid = tip.indices[tip.len() / 2];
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
        .effect(HourglassControl::new(0.03).expect("hourglass"))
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
    let x_root = |y: f64| Vector3::new(0.0, y, 0.0);
    let r = solve(&mut sim, &levels, &QuasiStaticParams::new(), |s, e| {
        let Event::Level(p) = e else {
            return keep_going(s, e);
        };
        let x = s.positions()[mid];
        let u = s.displacement(mid).unwrap_or_default();
        let exact_gap = if (p.load_factor - p.load_factor.round()).abs() < 1e-9 {
            0.0
        } else {
            f64::NAN
        };
        println!(
            "M/Mmax {:6.3}: steps {:7}, |tip-root|/L {:.4e} (exact at integers: {exact_gap}), \
             v_tip/L {:+.3e}, W/L {:+.4}, residual {:.1e}",
            p.load_factor,
            p.steps,
            (x - x_root(x.y)).norm() / l,
            u.y / l,
            u.z / l,
            p.residual
        );
        Ok(ControlFlow::Continue(()))
    });
    match r {
        Ok(path) => println!(
            "done: {} levels, {} steps",
            path.len(),
            path.iter().map(|p| p.steps).sum::<u64>()
        ),
        Err(e) => println!("stopped: {e}"),
    }
}
